//! Selection: roulette wheel (fitness-proportional) and tournament, with elitism done by the
//! engine.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::error::GepError;
use crate::rng::Prng;

/// Tournament size: a number of individuals or a fraction of the population.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TournamentSize {
    /// This many contestants.
    Absolute(usize),
    /// This fraction of the population (at least 1 contestant).
    Fraction(f64),
}

/// How parents are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Selection {
    /// Fitness-proportional, as in Ferreira's GEP: the raw fitness when none is negative;
    /// otherwise every fitness is shifted by the minimum (the worst gets weight 0).
    #[default]
    Roulette,
    /// Fitness-proportional with negative fitness unviable: weight max(f, 0) (uniform if all
    /// weights are 0).
    #[serde(rename = "roulette-clipped", alias = "roulette_clipped")]
    RouletteClipped,
    /// Fitness-proportional after Goldberg's linear scaling of the shifted fitness: the best
    /// gets `factor` times the mean weight (weights clipped at 0), so outliers at the bottom
    /// do not flatten the wheel.
    ScaledRoulette {
        /// Expected copies of the best individual (Goldberg's C_mult; 1.2 to 2 is usual).
        factor: f64,
    },
    /// The best of randomly drawn contestants (with replacement).
    Tournament(TournamentSize),
}

impl Selection {
    /// Checks the parameters.
    pub fn check(&self) -> Result<(), GepError> {
        match self {
            Selection::Tournament(TournamentSize::Absolute(0)) => Err(GepError::Parameter {
                key: "selection.tournament",
                reason: "size must be at least 1".into(),
            }),
            Selection::Tournament(TournamentSize::Fraction(f)) if !(*f > 0.0 && *f <= 1.0) => {
                Err(GepError::Parameter {
                    key: "selection.tournament",
                    reason: format!("fraction {f} must be in (0, 1]"),
                })
            }
            Selection::ScaledRoulette { factor } if !(*factor >= 1.0 && factor.is_finite()) => {
                Err(GepError::Parameter {
                    key: "selection.factor",
                    reason: format!("{factor} must be at least 1"),
                })
            }
            _ => Ok(()),
        }
    }

    /// Chooses `count` parents (indices into `fitness`).
    pub fn select(&self, fitness: &[f64], count: usize, rng: &mut Prng) -> Vec<usize> {
        match *self {
            Selection::Roulette => roulette(&proportional(fitness), count, rng),
            Selection::RouletteClipped => roulette(&clipped(fitness), count, rng),
            Selection::ScaledRoulette { factor } => {
                roulette(&scaled(&shifted(fitness), factor), count, rng)
            }
            Selection::Tournament(size) => {
                let k = match size {
                    TournamentSize::Absolute(k) => k,
                    TournamentSize::Fraction(f) => (f * fitness.len() as f64).round() as usize,
                }
                .max(1);
                tournament(fitness, k, count, rng)
            }
        }
    }
}

/// The best `count` individuals, best first (ties keep population order).
pub fn elite(fitness: &[f64], count: usize) -> Vec<usize> {
    let better = |a: &usize, b: &usize| {
        rank(fitness[*b])
            .total_cmp(&rank(fitness[*a]))
            .then(a.cmp(b))
    };
    let mut idx: Vec<usize> = (0..fitness.len()).collect();
    if count < idx.len() {
        // the order is total (ties go to the lower index), so the best `count` are the same
        // whether the rest is sorted or not
        idx.select_nth_unstable_by(count, better);
        idx.truncate(count);
    }
    idx.sort_unstable_by(better);
    idx
}

/// Fitness used for comparisons: non-finite values rank lowest.
#[inline]
pub fn rank(f: f64) -> f64 {
    if f.is_finite() { f } else { f64::MIN }
}

/// Roulette weights: the raw fitness when none is negative, else [`shifted`].
fn proportional(fitness: &[f64]) -> Vec<f64> {
    if fitness.iter().all(|&f| !f.is_finite() || f >= 0.0) {
        clipped(fitness)
    } else {
        shifted(fitness)
    }
}

/// Weights max(f, 0); non-finite values get weight 0.
fn clipped(fitness: &[f64]) -> Vec<f64> {
    fitness
        .iter()
        .map(|&f| if f.is_finite() { f.max(0.0) } else { 0.0 })
        .collect()
}

/// Fitness shifted so the lowest finite value is 0; non-finite values get weight 0.
fn shifted(fitness: &[f64]) -> Vec<f64> {
    let min = fitness
        .iter()
        .copied()
        .filter(|f| f.is_finite())
        .fold(f64::INFINITY, f64::min);
    fitness
        .iter()
        .map(|&f| if f.is_finite() { f - min } else { 0.0 })
        .collect()
}

/// Goldberg's linear scaling of non-negative weights: the mean is kept, the best becomes
/// `factor` × the mean, and negative results are clipped to 0.
fn scaled(w: &[f64], factor: f64) -> Vec<f64> {
    let n = w.len() as f64;
    let avg = w.iter().sum::<f64>() / n;
    let max = w.iter().copied().fold(0.0, f64::max);
    if max - avg <= f64::EPSILON * max.abs().max(1.0) {
        return w.to_vec();
    }
    let a = (factor - 1.0) * avg / (max - avg);
    let b = avg * (1.0 - a);
    w.iter().map(|&f| (a * f + b).max(0.0)).collect()
}

/// Spins the wheel `count` times over non-negative weights (uniform if all are 0).
fn roulette(weights: &[f64], count: usize, rng: &mut Prng) -> Vec<usize> {
    let mut cumulative = Vec::with_capacity(weights.len());
    let mut total = 0.0;
    for &w in weights {
        total += w;
        cumulative.push(total);
    }
    (0..count)
        .map(|_| {
            if total > 0.0 && total.is_finite() {
                let u = rng.random::<f64>() * total;
                cumulative
                    .partition_point(|&c| c <= u)
                    .min(weights.len() - 1)
            } else {
                rng.random_range(0..weights.len())
            }
        })
        .collect()
}

fn tournament(fitness: &[f64], k: usize, count: usize, rng: &mut Prng) -> Vec<usize> {
    (0..count)
        .map(|_| {
            let mut best = rng.random_range(0..fitness.len());
            for _ in 1..k {
                let c = rng.random_range(0..fitness.len());
                if rank(fitness[c]) > rank(fitness[best]) {
                    best = c;
                }
            }
            best
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn roulette_is_fitness_proportional() {
        let mut rng = Prng::seed_from_u64(1);
        // shifted weights 0, 1, 3
        let picks = Selection::Roulette.select(&[-1.0, 0.0, 2.0], 40_000, &mut rng);
        let share = |i| picks.iter().filter(|&&p| p == i).count() as f64 / 40_000.0;
        assert_eq!(share(0), 0.0);
        assert!((share(1) - 0.25).abs() < 0.02, "{}", share(1));
        assert!((share(2) - 0.75).abs() < 0.02);
    }

    #[test]
    fn roulette_of_non_negative_fitness_uses_the_raw_fitness() {
        let mut rng = Prng::seed_from_u64(5);
        let n = 60_000;
        let picks = Selection::Roulette.select(&[1.0, 2.0, 3.0], n, &mut rng);
        let share = |i| picks.iter().filter(|&&p| p == i).count() as f64 / n as f64;
        for (i, want) in [1.0 / 6.0, 2.0 / 6.0, 3.0 / 6.0].into_iter().enumerate() {
            // 4 standard errors of a share near 1/2 at n = 60,000 is about 0.008
            assert!((share(i) - want).abs() < 0.008, "{i}: {}", share(i));
        }
        assert!(share(0) > 0.0, "the worst individual can be drawn");
    }

    #[test]
    fn clipped_roulette_makes_negative_fitness_unviable() {
        let mut rng = Prng::seed_from_u64(6);
        let picks = Selection::RouletteClipped.select(&[-50.0, 1.0, 3.0], 40_000, &mut rng);
        let share = |i| picks.iter().filter(|&&p| p == i).count() as f64 / 40_000.0;
        assert_eq!(share(0), 0.0);
        assert!((share(1) - 0.25).abs() < 0.01, "{}", share(1));
        let picks = Selection::RouletteClipped.select(&[-3.0, -1.0], 4000, &mut rng);
        let zeros = picks.iter().filter(|&&p| p == 0).count();
        assert!(
            (1800..2200).contains(&zeros),
            "all unviable: uniform, {zeros}"
        );
    }

    #[test]
    fn linear_scaling_gives_the_best_factor_times_the_mean() {
        // shifted weights 0, 1, 1, 10: mean 3; scaled so the best gets 2 × 3 = 6
        let w = scaled(&shifted(&[-5.0, -4.0, -4.0, 5.0]), 2.0);
        let mean = w.iter().sum::<f64>() / 4.0;
        assert!((mean - 3.0).abs() < 1e-12);
        assert!((w[3] - 6.0).abs() < 1e-12);
        assert!(w[0] < w[1] && w[0] >= 0.0);
        let mut rng = Prng::seed_from_u64(4);
        let picks = Selection::ScaledRoulette { factor: 2.0 }.select(
            &[-5.0, -4.0, -4.0, 5.0],
            20_000,
            &mut rng,
        );
        let best = picks.iter().filter(|&&p| p == 3).count() as f64 / 20_000.0;
        assert!((best - 0.5).abs() < 0.02, "{best}");
        assert!(Selection::ScaledRoulette { factor: 0.5 }.check().is_err());
    }

    #[test]
    fn roulette_of_equal_fitness_is_uniform() {
        let mut rng = Prng::seed_from_u64(2);
        let picks = Selection::Roulette.select(&[5.0; 4], 8000, &mut rng);
        for i in 0..4 {
            let n = picks.iter().filter(|&&p| p == i).count();
            assert!((1800..2200).contains(&n), "{n}");
        }
    }

    #[test]
    fn tournament_of_whole_population_picks_the_best_mostly() {
        let mut rng = Prng::seed_from_u64(3);
        let f = [1.0, 9.0, f64::NAN, 3.0];
        let picks = Selection::Tournament(TournamentSize::Absolute(8)).select(&f, 200, &mut rng);
        // the best is among 8 draws with replacement from 4 with probability 1 − (3/4)^8 ≈ 0.9
        let best = picks.iter().filter(|&&p| p == 1).count();
        assert!((165..=195).contains(&best), "{best}");
        assert!(
            !picks.contains(&2),
            "NaN wins only if every contestant is NaN"
        );
    }

    #[test]
    fn elite_orders_best_first_and_ranks_nan_last() {
        assert_eq!(elite(&[1.0, f64::NAN, 4.0, 4.0], 3), vec![2, 3, 0]);
        assert!(
            Selection::Tournament(TournamentSize::Fraction(0.0))
                .check()
                .is_err()
        );
        assert!(
            Selection::Tournament(TournamentSize::Fraction(0.05))
                .check()
                .is_ok()
        );
    }
}
