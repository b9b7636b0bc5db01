//! Random numerical constants: Ferreira's Dc domain and each gene's array of constants.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::error::GepError;
use crate::rng::Prng;

/// Settings of the random numerical constants (RNC) of a genome.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RncConfig {
    /// Constants per gene (the Dc symbols index this array). Ferreira uses 10.
    pub count: usize,
    /// Smallest constant drawn.
    pub min: f64,
    /// Largest constant drawn.
    pub max: f64,
    /// Draw whole numbers only.
    pub integer: bool,
}

impl Default for RncConfig {
    fn default() -> Self {
        RncConfig {
            count: 10,
            min: -1.0,
            max: 1.0,
            integer: false,
        }
    }
}

impl RncConfig {
    /// Checks the range and count.
    pub fn check(&self) -> Result<(), GepError> {
        if self.count == 0 || self.count > u16::MAX as usize {
            return Err(GepError::Genome(
                "random constants: count must be between 1 and 65535".into(),
            ));
        }
        if !(self.min.is_finite() && self.max.is_finite() && self.min <= self.max) {
            return Err(GepError::Genome(format!(
                "random constants: range [{}, {}] must be finite with min <= max",
                self.min, self.max
            )));
        }
        Ok(())
    }

    /// Draws one constant.
    pub fn draw(&self, rng: &mut Prng) -> f64 {
        if self.integer {
            let (lo, hi) = (self.min.ceil() as i64, self.max.floor() as i64);
            if lo > hi {
                return self.min;
            }
            rng.random_range(lo..=hi) as f64
        } else if self.min == self.max {
            self.min
        } else {
            rng.random_range(self.min..=self.max)
        }
    }
}
