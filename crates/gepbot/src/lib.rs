//! gepbot's library: everything the `gepbot` binary runs (config → engine → evaluation in a
//! world → records → files, and the analyses, reports and exports of those files), for the
//! binary (`gep-cli`, which adds only its command line and printing), the Python package
//! (`python/`) and other tools to call alike. The map of the code: docs/ARCHITECTURE.md.

pub mod analysis;
pub mod codegen;
pub mod coevolve;
pub mod config;
pub mod controller;
pub mod evolution;
pub mod experiment;
pub mod limits;
pub mod live;
#[cfg(test)]
mod malformed_inputs;
pub mod neural;
pub mod output;
pub mod plots;
pub mod replay;
pub mod reproduction;
pub mod resolve;
pub mod run_end;
pub mod sampling;
pub mod signals;
pub mod simulate;
pub mod slots;
pub mod tidy_csv;
pub mod worlds;
