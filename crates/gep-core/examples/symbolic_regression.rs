//! Symbolic regression of Ferreira's sextic polynomial x⁶ − 2x⁴ + x² from 20 random points
//! in [−1, 1], with F = {+, −, ×, ÷}, T = {x}, three genes linked by addition, evaluated
//! column-wise (every node over all 20 cases at once).
//!
//! `cargo run --release -p gep-core --example symbolic_regression [seed]`

use gep_core::*;
use rand::{RngExt, SeedableRng};

/// Arithmetic with protected division (x / 0 = 1), one case or one column at a time.
pub struct Arith;

/// +, −, ×, protected ÷ by function index.
#[inline]
fn apply(f: FunctionId, x: f64, y: f64) -> f64 {
    match f.0 {
        0 => x + y,
        1 => x - y,
        2 => x * y,
        _ if y == 0.0 => 1.0,
        _ => x / y,
    }
}

impl Primitives for Arith {
    type Value = f64;
    type Env = f64;
    fn terminal(&self, _t: TerminalId, x: &f64) -> f64 {
        *x
    }
    fn constant(&self, c: f64) -> f64 {
        c
    }
    fn symbol_of(&self, _value: &f64) -> Option<Symbol> {
        None
    }
    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> f64 {
        apply(f, a.get(0), a.get(1))
    }
}

impl BatchPrimitives for Arith {
    type Cases = [f64];
    fn terminal_column(&self, _t: TerminalId, xs: &[f64], out: &mut [f64]) {
        out.copy_from_slice(xs);
    }
    fn function_column(&self, f: FunctionId, children: &[f64], out: &mut [f64]) {
        let (a, b) = children.split_at(out.len());
        for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
            *o = apply(f, x, y);
        }
    }
}

/// The fitness cases and the fitness: Σ max(0, M − 1000·|error|) over the cases, a hit within
/// the precision counting as M; M = 100 per case, so 2000 is a perfect score (Ferreira's
/// M − |error| made steeper, since the sextic stays below 0.15 on [−1, 1]).
pub struct Sextic {
    xs: Vec<f64>,
    ys: Vec<f64>,
}

/// Points per case of full marks.
pub const M: f64 = 100.0;
/// An absolute error at most this counts as exact.
pub const PRECISION: f64 = 1e-4;

impl Sextic {
    /// 20 points drawn uniformly from [−1, 1] with `seed`.
    pub fn new(seed: u64) -> Self {
        let mut rng = Prng::seed_from_u64(seed);
        let xs: Vec<f64> = (0..20).map(|_| rng.random_range(-1.0..=1.0)).collect();
        let ys = xs
            .iter()
            .map(|x: &f64| x.powi(6) - 2.0 * x.powi(4) + x.powi(2))
            .collect();
        Sextic { xs, ys }
    }

    /// The best possible fitness.
    pub fn max_fitness(&self) -> f64 {
        M * self.xs.len() as f64
    }
}

impl Problem for Sextic {
    fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
        thread_local! {
            // the column buffer, reused by every evaluation on this thread
            static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        SCRATCH.with_borrow_mut(|scratch| self.score(p, scratch))
    }
}

impl Sextic {
    fn score(&self, p: &Phenotype, scratch: &mut Vec<f64>) -> f64 {
        let out = p.eval_columns(&Arith, &self.xs[..], self.xs.len(), scratch);
        out.iter()
            .zip(&self.ys)
            .map(|(o, y)| {
                let err = (o - y).abs();
                // an infinite or NaN error scores 0 too: max(−∞, 0) = max(NaN, 0) = 0
                if err <= PRECISION {
                    M
                } else {
                    (M - 1000.0 * err).max(0.0)
                }
            })
            .sum()
    }
}

/// The alphabet, genome and engine settings of this example.
pub fn engine(seed: u64, generations: usize) -> Engine<Sextic> {
    let alphabet = Alphabet::builder()
        .function("+", 2)
        .function("-", 2)
        .function("*", 2)
        .function("/", 2)
        .terminal("x", TerminalKind::Input)
        .build()
        .expect("a valid alphabet");
    let plus = alphabet.symbol("+").expect("+ is in the alphabet");
    let genome = Genome::new(
        alphabet,
        7,
        3,
        Linking::Fixed(LinkerTemplate::fold("+", plus, 3)),
    )
    .expect("a valid genome");
    let problem = Sextic::new(2001);
    let config = EngineConfig {
        population: 100,
        generations,
        target: Some(problem.max_fitness()),
        rates: Rates {
            mutation: MutationRate::Rate(0.044),
            one_point: 0.3,
            two_point: 0.3,
            ..Rates::default()
        },
        ..EngineConfig::default()
    };
    Engine::builder(genome, problem, config, seed)
        .build()
        .expect("valid settings")
}

/// `--time SEED...`: each seed's whole run of 100 generations without the early stop, timed
/// (the peer comparison of benches/peer/compare.sh); prints `seed seconds best`.
fn time_runs(seeds: &[u64]) {
    for &seed in seeds {
        let mut engine = engine(seed, 100);
        let mut config = engine.config().clone();
        config.target = None;
        let genome = engine.genome().clone();
        engine = Engine::builder(genome, Sextic::new(2001), config, seed)
            .build()
            .expect("valid settings");
        let start = std::time::Instant::now();
        let last = engine.run(|_| {}).expect("at least one generation");
        println!(
            "{seed} {:.6} {:.2}",
            start.elapsed().as_secs_f64(),
            last.best
        );
    }
}

/// `--cases`: the fitness cases, one `x y` pair a line in shortest round-trip form, and the
/// fitness's constants (so that a peer implementation scores the very same problem).
fn print_cases() {
    let problem = Sextic::new(2001);
    println!("# M {M:?} precision {PRECISION:?} penalty 1000.0 per unit of error");
    for (x, y) in problem.xs.iter().zip(&problem.ys) {
        println!("{x:?} {y:?}");
    }
}

#[allow(dead_code)]
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--cases") {
        print_cases();
        return;
    }
    if args.first().map(String::as_str) == Some("--time") {
        let seeds: Vec<u64> = args[1..].iter().filter_map(|s| s.parse().ok()).collect();
        time_runs(if seeds.is_empty() { &[1, 2, 3] } else { &seeds });
        return;
    }
    let seed = args.first().and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut engine = engine(seed, 1000);
    let last = engine
        .run(|r| {
            if r.generation % 50 == 0 {
                println!(
                    "generation {:4}  best {:8.2}  mean {:8.2}",
                    r.generation, r.best, r.mean
                );
            }
        })
        .expect("at least one generation");
    println!(
        "generation {}: best fitness {} of {}",
        last.generation,
        last.best,
        engine.problem().max_fitness()
    );
    println!("best expression: {}", last.best_expression);
    println!("best chromosome: {}", last.best_karva);
}
