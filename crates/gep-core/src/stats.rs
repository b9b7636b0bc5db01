//! Per-generation records of a run and the summary statistics they use.

use serde::{Deserialize, Serialize};

use crate::chromosome::Chromosome;

/// Mutation effect of one generation (the study's protocol): each individual that mutation
/// changed, scored just before and just after mutation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MutationEffect {
    /// Mutants whose fitness rose.
    pub positive: usize,
    /// Mutants whose fitness stayed the same.
    pub neutral: usize,
    /// Mutants whose fitness fell.
    pub negative: usize,
    /// Sum of (after − before) over the mutants.
    pub total_effect: f64,
}

impl MutationEffect {
    /// Number of mutants scored.
    pub fn count(&self) -> usize {
        self.positive + self.neutral + self.negative
    }

    /// Mean of (after − before), 0 when no mutant.
    pub fn mean_effect(&self) -> f64 {
        if self.count() == 0 {
            0.0
        } else {
            self.total_effect / self.count() as f64
        }
    }

    /// Adds one mutant's scores.
    pub fn add(&mut self, before: f64, after: f64) {
        let d = after - before;
        if d > 0.0 {
            self.positive += 1;
        } else if d < 0.0 {
            self.negative += 1;
        } else {
            self.neutral += 1;
        }
        if d.is_finite() {
            self.total_effect += d;
        }
    }
}

/// What the engine records of each generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    /// Generation number; 0 is the initial population.
    pub generation: usize,
    /// Best fitness.
    pub best: f64,
    /// Mean fitness of the population.
    pub mean: f64,
    /// Median fitness of the population.
    pub median: f64,
    /// Worst fitness.
    pub worst: f64,
    /// Index of the best individual.
    pub best_index: usize,
    /// The best chromosome.
    pub best_chromosome: Chromosome,
    /// The best chromosome in Karva notation.
    pub best_karva: String,
    /// The best phenotype as an expression.
    pub best_expression: String,
    /// ORF length of each gene of the best individual.
    pub best_orf_lengths: Vec<usize>,
    /// Mean phenotype size (sum of ORF lengths) over the population.
    pub mean_size: f64,
    /// Individuals with at least one one-node gene (a terminal root).
    pub terminal_roots: usize,
    /// Evaluations as the study counts them: population × generations so far.
    pub evaluations: u64,
    /// Evaluations actually computed so far (the cache skips clones and neutral mutants).
    pub computed: u64,
    /// Individuals at or above the success threshold, when one is set.
    pub successes: usize,
    /// How many individuals carry each linking symbol (mgGEP-LE).
    pub linker_usage: Vec<usize>,
    /// The same among successful individuals.
    pub linker_usage_successful: Vec<usize>,
    /// Mutation effect, when the protocol is on.
    pub mutation_effect: Option<MutationEffect>,
}

/// Arithmetic mean (0 for no values).
pub fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        0.0
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

/// Sample standard deviation (n − 1; 0 for fewer than two values).
pub fn std_dev(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    let m = mean(values);
    (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (values.len() - 1) as f64).sqrt()
}

/// Quantile `q` in [0, 1] by linear interpolation between order statistics (NumPy's and R's
/// default, type 7); NaN for no values.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    quantile_sorted(&v, q)
}

/// [`quantile`] of values already sorted ascending.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// Median (quantile 0.5).
pub fn median(values: &[f64]) -> f64 {
    quantile(values, 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_numpy_linear() {
        // numpy.percentile([1, 2, 3, 4], [25, 50, 75]) = 1.75, 2.5, 3.25
        let v = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(quantile(&v, 0.25), 1.75);
        assert_eq!(median(&v), 2.5);
        assert_eq!(quantile(&v, 0.75), 3.25);
        assert_eq!(median(&[7.0]), 7.0);
        assert!(median(&[]).is_nan());
        assert_eq!(mean(&[1.0, 2.0, 6.0]), 3.0);
        assert!((std_dev(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]) - 2.138_089_935).abs() < 1e-9);
    }

    #[test]
    fn mutation_effect_counts_signs() {
        let mut e = MutationEffect::default();
        e.add(1.0, 3.0);
        e.add(2.0, 2.0);
        e.add(5.0, 1.0);
        e.add(5.0, 1.0);
        assert_eq!((e.positive, e.neutral, e.negative), (1, 1, 2));
        assert_eq!(e.mean_effect(), (2.0 - 4.0 - 4.0) / 4.0);
    }
}
