//! One module per subcommand, each with a `run` that turns its arguments into a request to
//! the library modules and their results into output.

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

pub use gepbot::signals::Outcome;
