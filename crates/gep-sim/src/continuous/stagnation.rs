//! The stagnation rule of the study's later chapters, offered to every continuous task: an
//! episode whose odometry grows by less than `distance` within `seconds` ends with `penalty`.

use serde::{Deserialize, Serialize};

/// A stagnation rule (`[task] stagnation = { seconds = 5, distance = 0.01, penalty = -50 }`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StagnationRule {
    /// Length of the window (s).
    pub seconds: f32,
    /// Odometry the robot must add within the window (m).
    pub distance: f32,
    /// Added to the fitness when the rule ends the episode.
    pub penalty: f64,
}

impl StagnationRule {
    /// The study's rule: < 1 cm of odometry in 5 s ends the evaluation with eq. 3.3's −50.
    pub fn study() -> Self {
        StagnationRule {
            seconds: 5.0,
            distance: 0.01,
            penalty: -50.0,
        }
    }
}

/// Whether a task ends stagnant episodes (`[task] stagnation = "none"` or a rule table).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "StagnationText", into = "StagnationText")]
pub enum Stagnation {
    /// No stagnation rule (`"none"`).
    #[default]
    None,
    /// The rule.
    Rule(StagnationRule),
}

impl Stagnation {
    /// The rule, if any.
    pub fn rule(&self) -> Option<StagnationRule> {
        match self {
            Stagnation::None => None,
            Stagnation::Rule(r) => Some(*r),
        }
    }
}

/// How [`Stagnation`] is written: the word `"none"` or a rule table.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged)]
pub enum StagnationText {
    /// A word (only `"none"` is one).
    Word(String),
    /// A rule table.
    Rule(StagnationRule),
}

impl TryFrom<StagnationText> for Stagnation {
    type Error = String;
    fn try_from(t: StagnationText) -> Result<Self, String> {
        match t {
            StagnationText::Word(w) if w == "none" => Ok(Stagnation::None),
            StagnationText::Word(w) => Err(format!(
                "stagnation {w:?}: write \"none\" or {{ seconds = 5.0, distance = 0.01, penalty = -50.0 }}"
            )),
            StagnationText::Rule(r) => Ok(Stagnation::Rule(r)),
        }
    }
}

impl From<Stagnation> for StagnationText {
    fn from(s: Stagnation) -> Self {
        match s {
            Stagnation::None => StagnationText::Word("none".into()),
            Stagnation::Rule(r) => StagnationText::Rule(r),
        }
    }
}

/// The odometry of the last window's steps.
pub(crate) struct StagnationWatch {
    distance: f32,
    ring: Vec<f32>,
    steps: usize,
}

impl StagnationWatch {
    /// A watch of `rule` for control step `dt`.
    pub(crate) fn new(rule: &StagnationRule, dt: f32) -> Self {
        let window = ((rule.seconds / dt).round() as usize).max(1);
        StagnationWatch {
            distance: rule.distance,
            ring: vec![0.0; window],
            steps: 0,
        }
    }

    /// Records the odometry after a step; true when the window has passed with less than
    /// the rule's distance added.
    #[inline]
    pub(crate) fn stagnant(&mut self, odometry: f32) -> bool {
        let w = self.ring.len();
        let slot = self.steps % w;
        // the odometry `w` steps ago (0 before the first step)
        let before = if self.steps >= w {
            self.ring[slot]
        } else {
            0.0
        };
        self.ring[slot] = odometry;
        self.steps += 1;
        self.steps >= w && odometry - before < self.distance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_window_without_progress_is_stagnant() {
        let rule = StagnationRule::study();
        let mut w = StagnationWatch::new(&rule, 0.05);
        // 1 mm a step: 10 cm in 100 steps, never stagnant
        assert!((1..=300).all(|s| !w.stagnant(s as f32 * 0.001)));
        // then 0.05 mm a step: 5 mm in 100 steps
        let base = 0.3;
        let end = (1..=200)
            .position(|s| w.stagnant(base + s as f32 * 0.000_05))
            .unwrap();
        assert!((80..=100).contains(&end), "{end}");
    }
}
