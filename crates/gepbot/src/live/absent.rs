//! The live view of a build without the `live` feature: `--live` is refused by name, and
//! nothing else of a run changes.

use std::sync::Arc;

use anyhow::bail;

use crate::experiment::Task;

/// The live view, which this build has none of (no value of it exists).
pub enum Live {}

impl Live {
    /// Refuses `--live`: this build has no live view.
    pub fn start(addr: &str, _name: &str, _quiet: bool) -> anyhow::Result<Arc<Live>> {
        bail!(
            "--live {addr}: this build of gepbot has no live view (build the gepbot library with its `live` feature, as the gepbot binary is)"
        )
    }

    /// Whether a client watches (never: no value exists).
    pub fn watched(&self) -> bool {
        match *self {}
    }

    /// Logs one message (never called: no value exists).
    pub fn log(&self, _topic: &str, _schema: &str, _log_ns: u64, _data: &[u8]) {
        match *self {}
    }

    /// Plays the episode of `best` (never called: no value exists).
    pub fn show_best(
        &self,
        _prefix: &str,
        _task: &Task,
        _best: gep_sim::network::Controller<'_>,
        _key: gep_sim::continuous::NoiseKey,
    ) -> anyhow::Result<()> {
        match *self {}
    }

    /// Stops playing an episode (never called: no value exists).
    pub fn forget(&self, _key: &str) {
        match *self {}
    }
}
