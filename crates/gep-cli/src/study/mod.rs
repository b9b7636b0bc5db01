//! `gepbot study`: the whole study of SPEC §4 in one command: its plan, the runs on this
//! machine or as a Slurm job array, and its report.

pub mod plan;
pub mod report;
pub mod run;
pub mod slurm;
