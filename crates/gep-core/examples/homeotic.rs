//! Homeotic genes (Ferreira's automatically defined functions): two conventional genes are
//! ADFs over x, one homeotic gene combines them with {+, −, ×} and may call each ADF several
//! times. The target y = (x² + x)² + (x² + x) = x⁴ + 2x³ + 2x² + x is one reused factor u = x² + x
//! (u² + u); the same budget is given to plain mgGEP (three genes of the same head linked by +)
//! for comparison. Measured over seeds 1-10 (300 generations): both solve it in 10 of 10 runs,
//! homeotic genes at median generation 41, plain mgGEP at 16: a fixed + over three genes
//! already suffices here, and the homeotic gene's larger search space costs generations. The
//! homeotic cell is the one that can express the reuse (u appears three times in one ADF).
//!
//! `cargo run --release -p gep-core --example homeotic [seeds]`

use gep_core::*;

#[derive(Clone, Copy)]
enum Op {
    Add,
    Sub,
    Mul,
}

/// Arithmetic over x, dispatched by name.
pub struct Arith(FunctionTable<Op>);

impl Primitives for Arith {
    type Value = f64;
    type Env = f64;
    fn terminal(&self, _t: TerminalId, x: &f64) -> f64 {
        *x
    }
    fn constant(&self, c: f64) -> f64 {
        c
    }
    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> f64 {
        match self.0[f] {
            Op::Add => a.get(0) + a.get(1),
            Op::Sub => a.get(0) - a.get(1),
            Op::Mul => a.get(0) * a.get(1),
        }
    }
    fn symbol_of(&self, _v: &f64) -> Option<Symbol> {
        None
    }
}

/// Ferreira's fitness over 20 points in [−2, 2]: 100 per case less the absolute error, a hit
/// within 0.01 scoring 100; 2000 is a perfect score.
pub struct Factor(pub Arith);

/// The target.
pub fn target(x: f64) -> f64 {
    let u = x * x + x;
    u * u + u
}

impl Problem for Factor {
    fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
        (0..20)
            .map(|i| {
                let x = -2.0 + 4.0 * i as f64 / 19.0;
                let err = (p.eval(&self.0, &x) - target(x)).abs();
                if err < 0.01 {
                    100.0
                } else {
                    (100.0 - err).max(0.0)
                }
            })
            .sum()
    }
}

fn alphabet(homeotic: bool) -> Alphabet {
    let mut b = Alphabet::builder()
        .function("+", 2)
        .function("-", 2)
        .function("*", 2)
        .terminal("x", TerminalKind::Input);
    if homeotic {
        b = b
            .linker_terminal("A1", TerminalKind::Gene(0))
            .linker_terminal("A2", TerminalKind::Gene(1));
    }
    b.build().expect("a valid alphabet")
}

/// An engine on the factor problem: homeotic (2 ADFs + 1 cell) or plain mgGEP (3 genes + ).
pub fn engine(homeotic: bool, seed: u64, generations: usize) -> Engine<Factor> {
    let a = alphabet(homeotic);
    let ops = FunctionTable::new(&a, [("+", Op::Add), ("-", Op::Sub), ("*", Op::Mul)]).unwrap();
    let functions: Vec<Symbol> = ["+", "-", "*"]
        .iter()
        .map(|f| a.symbol(f).unwrap())
        .collect();
    let linking = if homeotic {
        Linking::Homeotic {
            cells: 1,
            functions,
        }
    } else {
        Linking::Fixed(LinkerTemplate::fold("+", functions[0], 3))
    };
    let genome = Genome::new(a, 5, 3, linking).expect("a valid genome");
    let config = EngineConfig {
        population: 100,
        generations,
        target: Some(2000.0),
        rates: Rates {
            mutation: MutationRate::Rate(0.044),
            ..Rates::default()
        },
        ..EngineConfig::default()
    };
    Engine::builder(genome, Factor(Arith(ops)), config, seed)
        .build()
        .expect("valid settings")
}

#[allow(dead_code)]
fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    for (name, homeotic) in [
        ("homeotic genes (2 ADFs + 1 cell)", true),
        ("plain mgGEP (3 genes, +)", false),
    ] {
        let mut solved = Vec::new();
        for seed in 1..=seeds {
            let mut e = engine(homeotic, seed, 300);
            let last = e.run(|_| {}).expect("a generation");
            if last.best >= 2000.0 {
                solved.push(last.generation);
            }
        }
        solved.sort();
        println!(
            "{name}: {} of {seeds} runs solve it in 300 generations; median generation {:?}",
            solved.len(),
            solved.get(solved.len() / 2)
        );
    }
}
