//! One module per subcommand, each with a `run` returning `anyhow::Result`.

pub mod check;
pub mod evolve;
pub mod export;
pub mod generalize;
pub mod repair;
pub mod replay;
pub mod report;
pub mod sample;
pub mod study;
pub mod worlds;

/// How a command ended when it did not fail.
pub enum Outcome {
    /// It finished.
    Done,
    /// A signal stopped it after closing its files; the exit code (128 + the signal).
    Interrupted(u8),
}
