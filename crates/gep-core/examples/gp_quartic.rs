//! Koza's quartic x⁴ + x³ + x² + x with tree GP ([`gep_core::gp`]): 20 points evenly spaced in
//! [−1, 1], F = {+, −, ×, protected ÷}, T = {x}, population 500, 50 generations, ramped
//! half-and-half (depths 2-6), tournament 7, 90% subtree crossover (90% of points at functions),
//! depth limit 17, no mutation, no elitism: the set-up of DEAP's `gp` module that
//! `benches/peer/gp_compare.sh` runs beside it.
//!
//! `cargo run --release -p gep-core --example gp_quartic [SEED...]` prints, per seed, the
//! seed, the run's seconds, the best-of-run error (Σ |error|), its hits (errors ≤ 0.01) and
//! whether all 20 points are hits.

use std::sync::Arc;

use gep_core::gp::{self, GpConfig, TreeGp};
use gep_core::*;

/// +, −, ×, protected ÷ (x / 0 = 1), as in the sextic example.
#[path = "symbolic_regression.rs"]
#[allow(dead_code)]
mod sextic;
use sextic::Arith;

/// The fitness cases.
struct Quartic {
    xs: Vec<f64>,
}

/// An error at most this is a hit.
const HIT: f64 = 0.01;

impl Quartic {
    fn new() -> Self {
        Quartic {
            xs: (0..20).map(|i| -1.0 + 2.0 * i as f64 / 19.0).collect(),
        }
    }

    /// Σ |error| and the hits of a program, evaluated column-wise (every node over the 20
    /// points at once).
    fn errors(&self, p: &Phenotype) -> (f64, usize) {
        thread_local! {
            // the column buffer, reused by every evaluation on this thread
            static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        SCRATCH.with_borrow_mut(|scratch| {
            let out = p.eval_columns(&Arith, &self.xs[..], self.xs.len(), scratch);
            let mut sum = 0.0;
            let mut hits = 0;
            for (&o, &x) in out.iter().zip(&self.xs) {
                let e = (o - (x.powi(4) + x.powi(3) + x * x + x)).abs();
                let e = if e.is_finite() { e } else { 1e12 };
                sum += e;
                hits += usize::from(e <= HIT);
            }
            (sum, hits)
        })
    }
}

impl Problem for Quartic {
    /// Minus Koza's raw fitness (the engine maximises).
    fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
        -self.errors(p).0
    }
}

fn main() {
    let seeds: Vec<u64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let alphabet = Alphabet::builder()
        .function("+", 2)
        .function("-", 2)
        .function("*", 2)
        .function("/", 2)
        .terminal("x", TerminalKind::Input)
        .build()
        .expect("a valid alphabet");
    let config = GpConfig {
        max_nodes: 2000,
        max_depth: 17,
        ..GpConfig::default()
    };
    let genome = gp::carrier(alphabet, &config).expect("valid limits");
    let engine_config = EngineConfig {
        population: 500,
        generations: 50,
        selection: Selection::Tournament(TournamentSize::Absolute(7)),
        elitism: 0,
        ..EngineConfig::default()
    };
    let variation = Arc::new(TreeGp::new(config));
    for seed in if seeds.is_empty() { vec![1] } else { seeds } {
        let start = std::time::Instant::now();
        let mut engine =
            Engine::builder(genome.clone(), Quartic::new(), engine_config.clone(), seed)
                .variation(variation.clone())
                .build()
                .expect("valid settings");
        let mut best: Option<(f64, Chromosome)> = None;
        engine.run(|r| {
            if best.as_ref().is_none_or(|b| r.best > b.0) {
                best = Some((r.best, r.best_chromosome.clone()));
            }
        });
        let seconds = start.elapsed().as_secs_f64();
        let (_, c) = best.expect("at least one generation");
        let (error, hits) = engine.problem().errors(&engine.express(&c));
        println!("{seed} {seconds:.6} {error:.6} {hits} {}", hits == 20);
    }
}
