//! Behaviours shared by the engines of one problem: a behaviour whose fitness one run has
//! computed is not computed again by another run of the same experiment. A problem whose
//! fitness is a function of its behaviour key ([`Problem::behaviour_key`]) gives the same
//! fitness whichever run computed it, so sharing changes no result, only the work.
//!
//! [`Problem::behaviour_key`]: crate::Problem::behaviour_key

use std::collections::HashMap;
use std::sync::RwLock;

use foldhash::fast::FixedState;

/// The fitness of behaviours met by any of the engines that share it, up to a memory budget
/// (it forgets them all and starts again when full).
///
/// ```
/// use std::sync::Arc;
/// use gep_core::SharedBehaviours;
/// let shared = Arc::new(SharedBehaviours::new(1 << 20));
/// shared.remember([(&[1u64, 2, 3][..], 0.5)]);
/// assert_eq!(shared.fitness(&[1, 2, 3]), Some(0.5));
/// assert_eq!(shared.fitness(&[4]), None);
/// ```
#[derive(Debug)]
pub struct SharedBehaviours {
    budget: usize,
    remembered: RwLock<Remembered>,
}

/// The behaviours remembered and the bytes they take.
#[derive(Debug, Default)]
struct Remembered {
    fitness: HashMap<Vec<u64>, f64, FixedState>,
    bytes: usize,
}

/// Bytes a remembered behaviour costs beyond its key's words (map entry, vector header).
const ENTRY: usize = 64;

/// Keys longer than this many words are neither remembered nor looked up: behaviours that
/// large seldom come back, and hashing and copying them costs more than it saves.
pub const LONGEST_KEY: usize = 256;

impl SharedBehaviours {
    /// An empty memory of at most about `budget` bytes.
    pub fn new(budget: usize) -> Self {
        SharedBehaviours {
            budget,
            remembered: RwLock::default(),
        }
    }

    /// The fitness of behaviour `key`, if an engine has computed it.
    pub fn fitness(&self, key: &[u64]) -> Option<f64> {
        if key.len() > LONGEST_KEY {
            return None;
        }
        let r = self.remembered.read().unwrap_or_else(|e| e.into_inner());
        r.fitness.get(key).copied()
    }

    /// Remembers computed behaviours and their fitness.
    pub fn remember<'k>(&self, computed: impl IntoIterator<Item = (&'k [u64], f64)>) {
        let mut r = self.remembered.write().unwrap_or_else(|e| e.into_inner());
        for (key, f) in computed {
            if key.len() > LONGEST_KEY || r.fitness.contains_key(key) {
                continue;
            }
            let cost = key.len() * 8 + ENTRY;
            if r.bytes + cost > self.budget {
                *r = Remembered::default();
            }
            r.fitness.insert(key.to_vec(), f);
            r.bytes += cost;
        }
    }

    /// Number of behaviours remembered now.
    pub fn len(&self) -> usize {
        let r = self.remembered.read().unwrap_or_else(|e| e.into_inner());
        r.fitness.len()
    }

    /// Whether none is remembered.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_memory_forgets_and_starts_again() {
        // room for two keys of 2 words
        let shared = SharedBehaviours::new(2 * (16 + ENTRY));
        shared.remember([(&[1u64, 1][..], 1.0), (&[2, 2][..], 2.0)]);
        assert_eq!(shared.len(), 2);
        shared.remember([(&[2u64, 2][..], 9.0)]);
        // a known key is kept as it was, not counted twice
        assert_eq!((shared.len(), shared.fitness(&[2, 2])), (2, Some(2.0)));
        shared.remember([(&[7u64; LONGEST_KEY + 1][..], 7.0)]);
        assert_eq!(shared.fitness(&[7; LONGEST_KEY + 1]), None);
        shared.remember([(&[3u64, 3][..], 3.0)]);
        assert_eq!(shared.len(), 1);
        assert_eq!(shared.fitness(&[1, 1]), None);
        assert_eq!(shared.fitness(&[3, 3]), Some(3.0));
    }
}
