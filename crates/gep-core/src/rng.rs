//! The named pseudo-random generator and the derivation of independent streams from
//! (seed, generation, individual, purpose), so results never depend on thread scheduling.

use rand::SeedableRng;

/// The generator every random draw of gep-core uses.
pub type Prng = rand_pcg::Pcg64Mcg;

/// What a random stream is for; each purpose gets a stream of its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// Creating the initial population.
    Init = 1,
    /// Selecting parents.
    Selection = 2,
    /// Point mutation.
    Mutation = 3,
    /// IS transposition.
    Is = 4,
    /// RIS transposition.
    Ris = 5,
    /// Gene transposition.
    GeneTransposition = 6,
    /// One-point recombination.
    OnePoint = 7,
    /// Two-point recombination.
    TwoPoint = 8,
    /// Gene recombination.
    GeneRecombination = 9,
    /// Random-constant operators (constant mutation, Dc transposition).
    Constants = 10,
    /// Scoring an individual.
    Evaluation = 11,
    /// The extra scorings of the mutation-effect protocol.
    MutationEffect = 12,
    /// Anything a user derives for their own needs.
    User = 13,
    /// Inversion.
    Inversion = 14,
    /// Dc-specific inversion.
    DcInversion = 15,
    /// The random partner of the odd one out in recombination.
    Pairing = 16,
}

/// SplitMix64's finaliser: a strong 64-bit mix.
#[inline]
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seed derived from a base seed and a path of indices.
pub fn derive_seed(seed: u64, path: &[u64]) -> u64 {
    path.iter().fold(mix(seed), |h, &p| mix(h ^ mix(p)))
}

/// The stream for one purpose of one individual in one generation.
pub fn stream(seed: u64, generation: u64, individual: u64, purpose: Purpose) -> Prng {
    Prng::seed_from_u64(derive_seed(seed, &[generation, individual, purpose as u64]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: u64 = stream(7, 1, 2, Purpose::Mutation).random();
        let b: u64 = stream(7, 1, 2, Purpose::Mutation).random();
        let c: u64 = stream(7, 1, 3, Purpose::Mutation).random();
        let d: u64 = stream(7, 1, 2, Purpose::Is).random();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
        assert_ne!(derive_seed(1, &[0, 1]), derive_seed(1, &[1, 0]));
    }
}
