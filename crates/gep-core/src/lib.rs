//! # gep-core: Gene Expression Programming
//!
//! A complete implementation of Ferreira's Gene Expression Programming (GEP): typed
//! alphabets, genes with head and tail, Karva decoding, multigenic chromosomes with every
//! kind of linking (independent outputs, a fixed linker, evolved linkers of mgGEP-LE, the
//! regulator gene of mgGEP-RG, and homeotic genes calling automatically defined functions),
//! all of Ferreira's operators (inversion included), random numerical constants, roulette and
//! tournament selection with elitism, and a generational engine whose results depend only
//! on its seed, never on the number of threads.
//!
//! ## Brief overview
//! - [`Alphabet`] types the symbols; [`Genome`] fixes head length, gene count and
//!   [`Linking`]; [`Chromosome`] is the genotype.
//! - [`Phenotype::express`] decodes a chromosome once (Karva, breadth-first); evaluation
//!   goes through the user's [`Primitives`] (lazy arguments) or [`BatchPrimitives`]
//!   (column-wise over all fitness cases).
//! - A [`Problem`] scores phenotypes; the [`Engine`] evolves a population and emits one
//!   [`GenerationRecord`] per generation.
//!
//! ## Karva notation (Ferreira 2001)
//! ```
//! use gep_core::*;
//!
//! // F = {+, *}, T = {a, b, c, 2}, h = 4: gene +*ab2abc2 → ORF +*ab2 → (b·2)+a
//! let alphabet = Alphabet::builder()
//!     .function("+", 2).function("*", 2)
//!     .terminal("a", TerminalKind::Input).terminal("b", TerminalKind::Input)
//!     .terminal("c", TerminalKind::Input).terminal("2", TerminalKind::Constant(2.0))
//!     .build()?;
//! let genome = Genome::new(alphabet, 4, 1, Linking::Independent)?;
//! let chromosome = Chromosome::parse("+*ab2abc2", &genome, vec![])?;
//! let phenotype = Phenotype::express(&genome, &LinkerPrograms::new(&genome), &chromosome);
//! assert_eq!(phenotype.orf_len(0), 5);
//! assert_eq!(phenotype.expression(genome.alphabet()), "((b * 2) + a)");
//! assert_eq!(phenotype.prefix(genome.alphabet()), "+(*(b, 2), a)");
//!
//! // The meaning of the symbols: f64 arithmetic over (a, b, c).
//! struct Arith;
//! impl Primitives for Arith {
//!     type Value = f64;
//!     type Env = [f64; 3];
//!     // the constant 2 never comes here: it is evaluated by `constant(2.0)`
//!     fn terminal(&self, t: TerminalId, env: &[f64; 3]) -> f64 { env[t.0 as usize] }
//!     fn constant(&self, c: f64) -> f64 { c }
//!     fn function(&self, f: FunctionId, args: &Args<'_, Self>) -> f64 {
//!         match f.0 { 0 => args.get(0) + args.get(1), _ => args.get(0) * args.get(1) }
//!     }
//!     // numbers name no symbol (only a regulator gene of mgGEP-RG asks)
//!     fn symbol_of(&self, _v: &f64) -> Option<Symbol> { None }
//! }
//! assert_eq!(phenotype.eval(&Arith, &[1.0, 3.0, 0.0]), 7.0);
//! # Ok::<(), gep_core::GepError>(())
//! ```
//!
//! ## Embedding: evolve a solution to your own problem
//! ```
//! use gep_core::*;
//!
//! // Find f(x) = x² + x from five points, with F = {+, -, *}, T = {x}.
//! #[derive(Clone, Copy)]
//! enum Op { Add, Sub, Mul }
//! // functions are looked up by name: reordering the alphabet cannot change their meaning
//! struct Arith(FunctionTable<Op>);
//! impl Primitives for Arith {
//!     type Value = f64;
//!     type Env = f64;
//!     fn terminal(&self, _t: TerminalId, x: &f64) -> f64 { *x }
//!     fn constant(&self, c: f64) -> f64 { c }
//!     fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> f64 {
//!         match self.0[f] {
//!             Op::Add => a.get(0) + a.get(1),
//!             Op::Sub => a.get(0) - a.get(1),
//!             Op::Mul => a.get(0) * a.get(1),
//!         }
//!     }
//!     fn symbol_of(&self, _v: &f64) -> Option<Symbol> { None }
//! }
//! struct Fit(Arith);
//! impl Problem for Fit {
//!     fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
//!         let xs = [-2.0, -1.0, 0.5, 1.0, 3.0];
//!         xs.iter().map(|&x| {
//!             let err = (p.eval(&self.0, &x) - (x * x + x)).abs();
//!             if err < 0.01 { 100.0 } else { (100.0 - err).max(0.0) }
//!         }).sum()
//!     }
//! }
//! let alphabet = Alphabet::builder()
//!     .function("+", 2).function("-", 2).function("*", 2)
//!     .terminal("x", TerminalKind::Input).build()?;
//! let ops = FunctionTable::new(&alphabet, [("+", Op::Add), ("-", Op::Sub), ("*", Op::Mul)])?;
//! let fit = Fit(Arith(ops));
//! let genome = Genome::new(alphabet, 4, 2, Linking::Fixed(
//!     LinkerTemplate::fold("+", Symbol(0), 2)))?;
//! let config = EngineConfig { population: 50, generations: 50, target: Some(500.0),
//!                             ..EngineConfig::default() };
//! let mut engine = Engine::builder(genome, fit, config, 42).build()?;
//! let last = engine.run(|_record| {}).unwrap();
//! assert_eq!(last.best, 500.0, "best: {}", last.best_expression);
//! # Ok::<(), gep_core::GepError>(())
//! ```
#![deny(missing_docs)]

/// The README's quick start, compiled and run as a doc test.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod alphabet;
pub mod analysis;
pub mod chromosome;
pub mod coevolution;
pub mod constants;
pub mod engine;
pub mod error;
pub mod eval;
pub mod fitness;
pub mod gene;
pub mod genome;
pub mod gp;
pub mod initialization;
pub mod karva;
pub mod linking;
pub mod operators;
pub mod phenotype;
pub mod rng;
pub mod selection;
pub mod semantics;
pub mod shared;
pub mod stats;

pub use alphabet::{
    Alphabet, AlphabetBuilder, FunctionId, Symbol, SymbolKind, TerminalId, TerminalKind,
};
pub use chromosome::Chromosome;
pub use constants::RncConfig;
pub use engine::{Engine, EngineBuilder, EngineConfig, Pairing, Variation};
pub use error::GepError;
pub use eval::{Args, BatchPrimitives, Primitives};
pub use fitness::{EvalContext, Problem};
pub use gene::{GeneLayout, Region};
pub use genome::Genome;
pub use initialization::Initialization;
pub use karva::Op;
pub use linking::{LinkerTemplate, Linking, RegulatorRule, TemplateNode};
pub use operators::{MutationRate, Rates};
pub use phenotype::{LinkerPrograms, OutputForm, Phenotype};
/// Drawing from a [`Prng`] (`random_range`, `random_bool`) without a direct `rand` dependency.
pub use rand::RngExt;
/// Seeding a [`Prng`] (`Prng::seed_from_u64`) without a direct `rand` dependency.
pub use rand::SeedableRng;
pub use rng::{Prng, Purpose};
pub use selection::{Selection, TournamentSize};
pub use semantics::{FunctionTable, TerminalTable};
pub use shared::SharedBehaviours;
pub use stats::{GenerationRecord, MutationEffect};
