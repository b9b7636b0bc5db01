//! Stop requests: SIGINT (Ctrl-C) and SIGTERM (Slurm's `scancel` and time limits) ask a run to
//! finish the generation in flight and close its file; a second signal ends the process at
//! once (the file stays readable and repairable). SIGXFSZ is caught so that a file-size limit
//! becomes a write error with a message instead of killing the process.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use signal_hook::consts::{SIGINT, SIGTERM, SIGXFSZ};

/// Whether, and by which signal, the user asked the process to stop.
#[derive(Clone)]
pub struct Stop {
    asked: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
}

impl Stop {
    /// Installs the handlers (once per process; later calls share the first one's state).
    pub fn install() -> anyhow::Result<Self> {
        static STOP: OnceLock<Stop> = OnceLock::new();
        if let Some(stop) = STOP.get() {
            return Ok(stop.clone());
        }
        let stop = Stop {
            asked: Arc::new(AtomicBool::new(false)),
            signal: Arc::new(AtomicUsize::new(0)),
        };
        for sig in [SIGINT, SIGTERM] {
            // the second signal finds the flag set and exits at once
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, stop.asked.clone())?;
            signal_hook::flag::register_usize(sig, stop.signal.clone(), sig as usize)?;
            signal_hook::flag::register(sig, stop.asked.clone())?;
        }
        signal_hook::flag::register(SIGXFSZ, Arc::new(AtomicBool::new(false)))?;
        Ok(STOP.get_or_init(|| stop).clone())
    }

    /// Forgets a stop asked for earlier: a process that goes on after a stopped run (the
    /// Python package's interpreter) starts its next run unstopped, and a later signal is
    /// again a first one.
    pub fn clear(&self) {
        self.asked.store(false, Ordering::SeqCst);
        self.signal.store(0, Ordering::SeqCst);
    }

    /// Whether a stop was asked for.
    pub fn requested(&self) -> bool {
        self.asked.load(Ordering::SeqCst)
    }

    /// The exit code of a stopped process: 128 + the signal (130 for SIGINT, 143 for SIGTERM).
    pub fn exit_code(&self) -> u8 {
        match self.signal.load(Ordering::SeqCst) {
            0 => 130,
            s => (128 + s).min(255) as u8,
        }
    }

    /// The signal's name.
    pub fn name(&self) -> &'static str {
        match self.signal.load(Ordering::SeqCst) as i32 {
            SIGTERM => "SIGTERM",
            _ => "SIGINT",
        }
    }
}

/// How a command ended when it did not fail.
pub enum Outcome {
    /// It finished.
    Done,
    /// A signal stopped it after closing its files; the exit code (128 + the signal).
    Interrupted(u8),
}
