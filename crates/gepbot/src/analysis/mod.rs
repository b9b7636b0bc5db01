//! The study's analyses of recorded runs, shared by `report`, `generalize` and `study`: the
//! runs of an experiment read back, their statistics, the comparison of two experiments and
//! the generalization test. No command in here: commands only print what these compute.

pub mod generalization;
pub mod runs;
pub mod statistics;
pub mod teams;
pub mod transfer;

pub use runs::{ExperimentRuns, load, load_parts};
pub use statistics::{Comparison, HeadRow, Statistics, compare, curves, run_averages, statistics};
