//! The 6-multiplexer: two address bits a0, a1 select one of four data bits d0..d3. All 64
//! cases are evaluated at once as the bits of a `u64`, one bit per case.
//!
//! `cargo run --release -p gep-core --example multiplexer [seed]`

use gep_core::*;

/// Boolean functions over 64 cases at once: And, Or, Not, If.
pub struct Bits;

/// Column of terminal `t` (a0, a1, d0..d3): bit i of the mask is its value in case i.
pub fn column(t: usize) -> u64 {
    (0..64u64).fold(0, |m, i| m | (((i >> t) & 1) << i))
}

/// The output the multiplexer must give in every case.
pub fn target() -> u64 {
    (0..64u64).fold(0, |m, i| {
        let address = (i & 3) as usize;
        m | (((i >> (2 + address)) & 1) << i)
    })
}

impl Primitives for Bits {
    type Value = u64;
    type Env = [u64; 6];
    fn terminal(&self, t: TerminalId, cols: &[u64; 6]) -> u64 {
        cols[t.0 as usize]
    }
    fn constant(&self, c: f64) -> u64 {
        if c != 0.0 { u64::MAX } else { 0 }
    }
    fn symbol_of(&self, _value: &u64) -> Option<Symbol> {
        None
    }
    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> u64 {
        match f.0 {
            0 => a.get(0) & a.get(1),
            1 => a.get(0) | a.get(1),
            2 => !a.get(0),
            _ => {
                let c = a.get(0);
                (c & a.get(1)) | (!c & a.get(2))
            }
        }
    }
}

/// Fitness = cases right (64 is a solution).
pub struct Multiplexer {
    columns: [u64; 6],
    target: u64,
}

impl Default for Multiplexer {
    fn default() -> Self {
        Multiplexer {
            columns: std::array::from_fn(column),
            target: target(),
        }
    }
}

impl Problem for Multiplexer {
    fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
        let out = p.eval(&Bits, &self.columns);
        64.0 - (out ^ self.target).count_ones() as f64
    }
}

/// The alphabet, genome and engine settings of this example.
pub fn engine(seed: u64, generations: usize) -> Engine<Multiplexer> {
    let mut b = Alphabet::builder()
        .function("And", 2)
        .function("Or", 2)
        .function("Not", 1)
        .function("If", 3);
    for t in ["a0", "a1", "d0", "d1", "d2", "d3"] {
        b = b.terminal(t, TerminalKind::Input);
    }
    let alphabet = b.build().expect("a valid alphabet");
    let linker = LinkerTemplate::parse("If", "If(g1, g2, g3)", &alphabet).expect("a valid linker");
    let genome = Genome::new(alphabet, 6, 3, Linking::Fixed(linker)).expect("a valid genome");
    let config = EngineConfig {
        population: 100,
        generations,
        target: Some(64.0),
        // hits out of 64 are all positive and close together (a random program gets about
        // 32): a raw-fitness roulette wheel barely prefers the best, a tournament does
        selection: Selection::Tournament(TournamentSize::Absolute(3)),
        ..EngineConfig::default()
    };
    Engine::builder(genome, Multiplexer::default(), config, seed)
        .build()
        .expect("valid settings")
}

#[allow(dead_code)]
fn main() {
    let seed = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let mut engine = engine(seed, 500);
    let last = engine.run(|_| {}).expect("at least one generation");
    println!(
        "generation {}: {} of 64 cases right",
        last.generation, last.best
    );
    println!("best expression: {}", last.best_expression);
    println!("best chromosome: {}", last.best_karva);
    println!(
        "evaluations: {} (computed {})",
        last.evaluations, last.computed
    );
}
