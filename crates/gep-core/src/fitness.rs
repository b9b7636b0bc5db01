//! The problem a user solves: scoring an expressed individual.

use crate::phenotype::Phenotype;
use crate::rng::Prng;

/// What an evaluation is given besides the phenotype.
pub struct EvalContext {
    /// A stream of its own, derived from (seed, generation, individual).
    pub rng: Prng,
    /// The generation being evaluated.
    pub generation: usize,
    /// The individual's index in the population.
    pub individual: usize,
}

/// A problem: scores one expressed individual (higher is better).
pub trait Problem: Sync {
    /// The individual's fitness (non-finite values count as the worst fitness).
    fn evaluate(&self, phenotype: &Phenotype, ctx: &mut EvalContext) -> f64;

    /// Whether the same phenotype always gets the same fitness; enables the fitness cache.
    fn is_deterministic(&self) -> bool {
        true
    }

    /// The fitness cache's key: equal keys must mean equal fitness. The default is the
    /// phenotype's code ([`Phenotype::key`]); a problem that knows which programs behave the
    /// same in it (the same move for every input its world can give) returns a key of that
    /// behaviour, so neutral variants are not evaluated again.
    fn key(&self, phenotype: &Phenotype) -> Vec<u64> {
        phenotype.key()
    }
}

impl<P: Problem + ?Sized> Problem for &P {
    fn evaluate(&self, phenotype: &Phenotype, ctx: &mut EvalContext) -> f64 {
        (**self).evaluate(phenotype, ctx)
    }
    fn is_deterministic(&self) -> bool {
        (**self).is_deterministic()
    }
    fn key(&self, phenotype: &Phenotype) -> Vec<u64> {
        (**self).key(phenotype)
    }
}
