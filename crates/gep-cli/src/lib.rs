//! gepbot's library: everything the `gepbot` binary runs (config → engine → evaluation in a
//! world → records → files, and the analyses, reports and exports of those files), for the
//! binary and for the Python package (`python/`) to call alike. The map of the code:
//! docs/ARCHITECTURE.md.

pub mod analysis;
pub mod cli;
pub mod codegen;
pub mod coevolve;
pub mod commands;
pub mod config;
pub mod controller;
pub mod evolution;
pub mod experiment;
pub mod limits;
pub mod live;
#[cfg(test)]
mod malformed_inputs;
pub mod output;
pub mod plots;
pub mod reproduction;
pub mod sampling;
pub mod signals;
pub mod simulate;
pub mod slots;
pub mod tables;
