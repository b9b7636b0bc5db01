//! Noise of a continuous world, as ARGoS and Enki offer it: on each sensor reading (Gaussian,
//! absolute and relative to the reading; uniform) and on each wheel's speed. A controller is
//! scored over `trials` noisy trials; the noise of a trial comes from a stream derived from
//! (seed, generation, start, trial), the same for every controller of a generation (common
//! random numbers), so equal controllers get equal fitness and a run stays a pure function of
//! its config and seed.

use gep_core::{Prng, Purpose, rng::GenerationStreams};
use rand_distr::{Distribution, StandardNormal, Uniform};
use serde::{Deserialize, Serialize};

use super::sensors::TableSpec;
use crate::error::SimError;

/// How a controller's trials combine into its fitness (`noise.aggregate`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Aggregate {
    /// The mean fitness over the trials.
    #[default]
    Mean,
    /// The worst trial's fitness (a robust controller).
    Min,
}

/// The noise of a world and the trials that score a controller under it (`[noise]`); all
/// zero by default: no noise, one trial, the study's world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Noise {
    /// Noisy trials of every start that score a controller. Default 1.
    pub trials: usize,
    /// How the trials combine: `mean` (default) or `min`.
    pub aggregate: Aggregate,
    /// Standard deviation (m) of Gaussian noise added to each reading.
    pub sensor_gaussian: f32,
    /// Standard deviation of Gaussian noise relative to the reading (0.1: 10% of it).
    pub sensor_relative: f32,
    /// Half-width (m) of uniform noise added to each reading.
    pub sensor_uniform: f32,
    /// Standard deviation (m/s) of Gaussian noise added to each wheel's speed.
    pub wheel_gaussian: f32,
    /// Standard deviation of Gaussian noise relative to each wheel's speed (and an instant
    /// turn's angle).
    pub wheel_relative: f32,
    /// Trials of a controller scored after its run (generalization, the reality gap).
    /// Default 10.
    pub test_trials: usize,
    /// The sample files that sensors of kind `sampled` read (evorobotpy2's format).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table: Option<TableSpec>,
}

impl Default for Noise {
    fn default() -> Self {
        Noise {
            trials: 1,
            aggregate: Aggregate::Mean,
            sensor_gaussian: 0.0,
            sensor_relative: 0.0,
            sensor_uniform: 0.0,
            wheel_gaussian: 0.0,
            wheel_relative: 0.0,
            test_trials: 10,
            table: None,
        }
    }
}

impl Noise {
    /// Whether any kind of noise is on.
    pub fn is_on(&self) -> bool {
        self.sensors_on() || self.wheels_on()
    }

    fn sensors_on(&self) -> bool {
        self.sensor_gaussian > 0.0 || self.sensor_relative > 0.0 || self.sensor_uniform > 0.0
    }

    fn wheels_on(&self) -> bool {
        self.wheel_gaussian > 0.0 || self.wheel_relative > 0.0
    }

    /// The same noise scored over `trials` trials.
    pub fn with_trials(&self, trials: usize) -> Noise {
        Noise {
            trials,
            ..self.clone()
        }
    }

    /// Checks every value; the error names the key (under `noise.`) and the fix.
    pub fn check(&self) -> Result<(), SimError> {
        let bad = |key, reason: String| Err(SimError::Setting { key, reason });
        let amounts = [
            ("noise.sensor_gaussian", self.sensor_gaussian, "m"),
            (
                "noise.sensor_relative",
                self.sensor_relative,
                "(a fraction)",
            ),
            ("noise.sensor_uniform", self.sensor_uniform, "m"),
            ("noise.wheel_gaussian", self.wheel_gaussian, "m/s"),
            ("noise.wheel_relative", self.wheel_relative, "(a fraction)"),
        ];
        for (key, v, unit) in amounts {
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    key,
                    format!("{v} must be an amount {unit}, 0 (no noise) or more, e.g. 0.05"),
                );
            }
        }
        for (key, n) in [
            ("noise.trials", self.trials),
            ("noise.test_trials", self.test_trials),
        ] {
            if n == 0 || n > 1000 {
                return bad(key, format!("{n} must be 1 to 1000 trials"));
            }
        }
        if self.trials > 1 && !self.is_on() {
            return bad(
                "noise.trials",
                format!(
                    "{} trials without noise are {} equal trials (noise.sensor_gaussian, noise.sensor_relative, noise.sensor_uniform, noise.wheel_gaussian and noise.wheel_relative are all 0); set a noise amount (e.g. sensor_gaussian = 0.05) or trials = 1",
                    self.trials, self.trials
                ),
            );
        }
        Ok(())
    }
}

/// Which draw of the noise an evaluation sees: every controller scored with the same key
/// meets the same noise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoiseKey {
    /// The run's seed.
    pub seed: u64,
    /// The generation (or [`NoiseKey::TEST`] for a test after the run).
    pub generation: u64,
}

impl NoiseKey {
    /// The generation of tests after a run: streams no generation of evolution draws.
    pub const TEST: u64 = u64::MAX;

    /// The noise of a test of a run seeded with `seed`, after its evolution.
    pub fn test(seed: u64) -> Self {
        NoiseKey {
            seed,
            generation: Self::TEST,
        }
    }
}

/// The noise of one trial from one start, drawn step by step; every step draws the same
/// numbers whatever the controller reads, so equal controllers meet equal noise.
pub struct NoiseDraw<'n> {
    noise: &'n Noise,
    rng: Prng,
    /// The uniform noise of the readings, when there is some.
    uniform: Option<Uniform<f32>>,
}

impl<'n> NoiseDraw<'n> {
    /// The draw of trial `trial` from start `start` under `key`.
    pub fn new(noise: &'n Noise, key: NoiseKey, start: usize, trial: usize) -> Self {
        let index = ((start as u64) << 32) | trial as u64;
        let rng = GenerationStreams::new(key.seed, key.generation)
            .individual(index)
            .stream(Purpose::Noise);
        let u = noise.sensor_uniform;
        let uniform = (u > 0.0)
            .then(|| Uniform::new_inclusive(-u, u).ok())
            .flatten();
        NoiseDraw {
            noise,
            rng,
            uniform,
        }
    }

    #[inline(always)]
    fn normal(&mut self) -> f32 {
        StandardNormal.sample(&mut self.rng)
    }

    /// Adds this step's noise to the readings of the sensors in `used` (bit i: sensor i),
    /// each kept within [0, its range]; the noise of all 8 is drawn either way.
    #[inline]
    pub fn readings(&mut self, readings: &mut [f32], ranges: &[f32; 8], used: u8) {
        if !self.noise.sensors_on() {
            return;
        }
        let n = self.noise;
        for (i, (r, &range)) in readings.iter_mut().zip(ranges).enumerate() {
            let mut e = 0.0;
            if n.sensor_gaussian > 0.0 {
                e += n.sensor_gaussian * self.normal();
            }
            if n.sensor_relative > 0.0 {
                e += n.sensor_relative * *r * self.normal();
            }
            if let Some(u) = &self.uniform {
                e += u.sample(&mut self.rng);
            }
            if used & (1 << i) != 0 {
                *r = (*r + e).clamp(0.0, range);
            }
        }
    }

    /// The velocities (v, ω) and instant turn the wheels carry out this step when commanded
    /// `v`, `omega` and `turn` on a robot of `wheel_base`.
    #[inline]
    pub fn wheels(&mut self, v: f32, omega: f32, turn: f32, wheel_base: f32) -> (f32, f32, f32) {
        if !self.noise.wheels_on() {
            return (v, omega, turn);
        }
        let n = self.noise;
        let half = 0.5 * omega * wheel_base;
        let (mut left, mut right) = (v - half, v + half);
        for w in [&mut left, &mut right] {
            let mut e = 0.0;
            if n.wheel_gaussian > 0.0 {
                e += n.wheel_gaussian * self.normal();
            }
            if n.wheel_relative > 0.0 {
                e += n.wheel_relative * *w * self.normal();
            }
            *w += e;
        }
        let turn = if n.wheel_relative > 0.0 {
            turn * (1.0 + n.wheel_relative * self.normal())
        } else {
            turn
        };
        (0.5 * (left + right), (right - left) / wheel_base, turn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noisy() -> Noise {
        Noise {
            sensor_gaussian: 0.05,
            sensor_relative: 0.1,
            sensor_uniform: 0.02,
            wheel_gaussian: 0.1,
            wheel_relative: 0.05,
            ..Noise::default()
        }
    }

    #[test]
    fn a_draw_is_a_function_of_its_key_start_and_trial() {
        let n = noisy();
        let key = NoiseKey {
            seed: 7,
            generation: 3,
        };
        let draw = |key, start, trial| {
            let mut d = NoiseDraw::new(&n, key, start, trial);
            let mut r = [0.7f32; 8];
            d.readings(&mut r, &[1.5; 8], u8::MAX);
            let w = d.wheels(1.0, 0.5, 0.3, 0.6);
            (r, w)
        };
        assert_eq!(draw(key, 1, 2), draw(key, 1, 2));
        assert_ne!(draw(key, 1, 2), draw(key, 2, 1));
        assert_ne!(draw(key, 0, 0), draw(key, 0, 1));
        let other = NoiseKey {
            generation: 4,
            ..key
        };
        assert_ne!(draw(key, 0, 0), draw(other, 0, 0));
    }

    #[test]
    fn readings_stay_within_range_and_no_noise_changes_nothing() {
        let n = noisy();
        let mut d = NoiseDraw::new(&n, NoiseKey::default(), 0, 0);
        let mut moved = 0;
        for _ in 0..1000 {
            let mut r = [0.0, 0.01, 0.5, 1.0, 1.49, 1.5, 0.2, 0.3];
            let before = r;
            d.readings(&mut r, &[1.5; 8], u8::MAX);
            assert!(r.iter().all(|&x| (0.0..=1.5).contains(&x)), "{r:?}");
            moved += r.iter().zip(before).filter(|(a, b)| **a != *b).count();
        }
        assert!(moved > 7000, "{moved}");
        let quiet = Noise::default();
        let mut d = NoiseDraw::new(&quiet, NoiseKey::default(), 0, 0);
        let mut r = [0.3f32; 8];
        d.readings(&mut r, &[1.5; 8], u8::MAX);
        assert_eq!(r, [0.3; 8]);
        assert_eq!(d.wheels(1.0, 0.5, 0.2, 0.6), (1.0, 0.5, 0.2));
    }

    #[test]
    fn gaussian_noise_has_its_standard_deviation() {
        let n = Noise {
            sensor_gaussian: 0.1,
            ..Noise::default()
        };
        let mut d = NoiseDraw::new(&n, NoiseKey::default(), 0, 0);
        let mut sum = 0.0f64;
        let mut sq = 0.0f64;
        let count = 8 * 5000;
        for _ in 0..5000 {
            let mut r = [10.0f32; 8];
            d.readings(&mut r, &[20.0; 8], u8::MAX);
            for x in r {
                let e = f64::from(x) - 10.0;
                sum += e;
                sq += e * e;
            }
        }
        let mean = sum / count as f64;
        let sd = (sq / count as f64 - mean * mean).sqrt();
        assert!(mean.abs() < 0.005, "{mean}");
        assert!((sd - 0.1).abs() < 0.005, "{sd}");
    }

    #[test]
    fn check_names_the_key_of_a_bad_value() {
        let bad = |n: Noise| match n.check() {
            Err(SimError::Setting { key, .. }) => key,
            other => panic!("{other:?}"),
        };
        let n = Noise {
            sensor_gaussian: -0.1,
            ..Noise::default()
        };
        assert_eq!(bad(n), "noise.sensor_gaussian");
        let n = Noise {
            wheel_relative: f32::NAN,
            ..Noise::default()
        };
        assert_eq!(bad(n), "noise.wheel_relative");
        let n = Noise {
            trials: 0,
            ..noisy()
        };
        assert_eq!(bad(n), "noise.trials");
        let n = Noise {
            trials: 4,
            ..Noise::default()
        };
        assert_eq!(bad(n), "noise.trials");
        assert!(noisy().check().is_ok());
        assert!(Noise::default().check().is_ok());
    }
}
