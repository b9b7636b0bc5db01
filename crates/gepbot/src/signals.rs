//! Stop requests: SIGINT (Ctrl-C) and SIGTERM (Slurm's `scancel` and time limits) ask a run to
//! finish the generation in flight and close its file; a second signal ends the process at
//! once (the file stays readable and repairable). SIGXFSZ is caught so that a file-size limit
//! becomes a write error with a message instead of killing the process.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use signal_hook::consts::{SIGINT, SIGTERM, SIGXFSZ};

/// Whether, and by which signal, the user asked the process to stop.
#[derive(Clone)]
pub struct Stop {
    asked: Arc<AtomicBool>,
    signal: Arc<AtomicUsize>,
    /// Whether a run is listening: the CLI always is; the Python package only during a call
    /// (between calls a signal is the interpreter's own: SIGINT its KeyboardInterrupt, SIGTERM
    /// the default end).
    armed: Arc<AtomicBool>,
}

impl Stop {
    /// Installs the handlers, armed (once per process; later calls share the first one's
    /// state and leave its arming as it is).
    pub fn install() -> anyhow::Result<Self> {
        static STOP: Mutex<Option<Stop>> = Mutex::new(None);
        let mut installed = STOP.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(stop) = installed.as_ref() {
            return Ok(stop.clone());
        }
        let stop = Stop {
            asked: Arc::new(AtomicBool::new(false)),
            signal: Arc::new(AtomicUsize::new(0)),
            armed: Arc::new(AtomicBool::new(true)),
        };
        for sig in [SIGINT, SIGTERM] {
            let (asked, signal, armed) =
                (stop.asked.clone(), stop.signal.clone(), stop.armed.clone());
            let handler = move || {
                if !armed.load(Ordering::SeqCst) {
                    // nothing runs: the process's own handling (Python's is called after this
                    // one; with none, SIGTERM ends the process as by default)
                    if sig == SIGTERM {
                        let _ = signal_hook::low_level::emulate_default_handler(sig);
                    }
                    return;
                }
                if asked.swap(true, Ordering::SeqCst) {
                    // the second signal of a run ends the process at once
                    signal_hook::low_level::exit(128 + sig);
                }
                signal.store(sig as usize, Ordering::SeqCst);
            };
            // SAFETY: the handler only touches atomics and calls async-signal-safe functions
            // (`emulate_default_handler`, `exit`, which is `_exit`).
            unsafe { signal_hook::low_level::register(sig, handler) }?;
        }
        signal_hook::flag::register(SIGXFSZ, Arc::new(AtomicBool::new(false)))?;
        *installed = Some(stop.clone());
        Ok(stop)
    }

    /// Forgets a stop asked for earlier: a process that goes on after a stopped run (the
    /// Python package's interpreter) starts its next run unstopped, and a later signal is
    /// again a first one.
    pub fn clear(&self) {
        self.asked.store(false, Ordering::SeqCst);
        self.signal.store(0, Ordering::SeqCst);
    }

    /// Whether signals stop the run (`true`) or are the process's own (`false`).
    pub fn arm(&self, armed: bool) {
        self.armed.store(armed, Ordering::SeqCst);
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
