//! `gepbot study`: the whole study in one command (every experiment of its chapters 3-5, as
//! `plan/chapter3.rs` .. `plan/chapter5.rs` list them, with the configs of `configs/`): its
//! plan, the runs on this machine or as a Slurm job array, and its report.

pub mod plan;
pub mod report;
pub mod run;
pub mod slurm;
