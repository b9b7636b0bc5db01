//! `gepbot study`: the flags as a request to [`gepbot::reproduction`].

use std::path::PathBuf;

use super::Outcome;
use crate::cli::StudyArgs;
use gepbot::reproduction::{Studied, StudyRequest, study};

/// Runs the command.
pub fn run(a: StudyArgs) -> anyhow::Result<Outcome> {
    let request = StudyRequest {
        folder: a.folder.or(a.out).unwrap_or_else(|| PathBuf::from("study")),
        only: a.only,
        beyond: a.beyond,
        scale: a.scale,
        threads: a.threads,
        configs: a.configs,
        slurm: a.slurm,
        shards: a.shards,
        report_only: a.report_only,
        quiet: a.quiet,
        live: a.live,
        json: a.json,
    };
    let studied = study(&request)?;
    if let (true, Studied::Reported(results)) = (a.json, &studied) {
        println!("{}", serde_json::to_string_pretty(results)?);
    }
    Ok(studied.outcome())
}
