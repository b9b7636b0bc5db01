//! The compute time of a study's run set on the machine that ran it, kept beside its run
//! file (`runs/NAME.timing.toml`): run files hold no clock, so that a run is the same bytes
//! on any machine, and the report's time per run reads this instead.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// What one `gepbot study` measured of a run set it ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetTiming {
    /// The runs it ran (of a resumed set, those its partial file did not hold finished).
    pub runs: usize,
    /// The seconds its runs held one of the study's compute slots (one per core), summed.
    pub core_seconds: f64,
    /// The study's compute slots (its threads).
    pub threads: usize,
    /// Whether it continued a partial file: the time is then that of the runs it ran, one
    /// of which may have been begun before.
    pub resumed: bool,
}

impl SetTiming {
    /// Seconds of one core per run.
    pub fn per_run(&self) -> f64 {
        self.core_seconds / self.runs.max(1) as f64
    }
}

/// The timing file of run set `name` under `runs`.
pub fn path(runs: &Path, name: &str) -> PathBuf {
    runs.join(format!("{name}.timing.toml"))
}

/// Records `t` for run set `name`; a timing file already there (of an earlier run of a
/// set since removed) is kept and a line says so, since no result depends on it.
pub fn record(runs: &Path, name: &str, t: &SetTiming) {
    let p = path(runs, name);
    let text = format!(
        "# gepbot study: the compute time of run set {name} on the machine that ran it\n{}",
        toml::to_string(t).unwrap_or_default()
    );
    if let Err(e) = gep_runfile::files::write_new(&p, text.as_bytes(), &[], false) {
        eprintln!("study: the time of {name} is not recorded: {e:#}");
    }
}

/// The timing recorded for run set `name`, if any can be read (a timing file is a note,
/// not a result: one that does not parse is left out of the report, never trusted).
pub fn read(runs: &Path, name: &str) -> Option<SetTiming> {
    let text = gep_runfile::files::read_text(&path(runs, name), 4096, "timing file").ok()?;
    let t: SetTiming = toml::from_str(&text).ok()?;
    (t.core_seconds.is_finite() && t.core_seconds >= 0.0 && t.runs > 0).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recorded_timing_reads_back_and_is_never_replaced() {
        let dir = std::env::temp_dir().join(format!("gepbot-timing-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t = SetTiming {
            runs: 4,
            core_seconds: 10.0,
            threads: 2,
            resumed: false,
        };
        record(&dir, "a", &t);
        assert_eq!(read(&dir, "a"), Some(t.clone()));
        assert_eq!(read(&dir, "a").unwrap().per_run(), 2.5);
        let later = SetTiming {
            core_seconds: 99.0,
            ..t.clone()
        };
        record(&dir, "a", &later);
        assert_eq!(read(&dir, "a"), Some(t));
        std::fs::write(path(&dir, "b"), "runs = 0\ncore_seconds = 1.0\n").unwrap();
        assert_eq!(read(&dir, "b"), None);
        assert_eq!(read(&dir, "missing"), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
