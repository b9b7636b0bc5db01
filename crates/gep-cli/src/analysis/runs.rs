//! The runs of one experiment as read back from its run files: merged by seed, checked to
//! be one experiment, cut to a generation arm, with what of them is incomplete.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use gep_runfile::{RunData, RunFile};

use crate::config::Config;
use crate::experiment::resolve;

/// The runs of one experiment, merged from its files.
pub struct ExperimentRuns {
    /// Label (the config's name).
    pub label: String,
    /// The files read.
    pub files: Vec<PathBuf>,
    /// The runs, by seed.
    pub runs: Vec<RunData>,
    /// The success predicate.
    pub success: f64,
    /// Names of the linking set (mgGEP-LE), in symbol order.
    pub linkers: Vec<String>,
    /// Head length of the genes.
    pub head: usize,
    /// What is scored (see `Task::task_name`).
    pub task: &'static str,
    /// Genes per chromosome.
    pub genes: usize,
    /// Why the runs are not all complete: runs that end early, runs missing.
    pub incomplete: Vec<String>,
}

/// Reads and merges the files of one experiment (a duplicate seed or a different config is
/// an error), keeping only the first `generations` generations of each run when given (the
/// 200-generation arm of a 500-generation run); statistics of the final population and of
/// the run's end (phenotype lengths, test worlds, gene shares) are then left out.
pub fn load(files: &[PathBuf], generations: Option<usize>) -> anyhow::Result<ExperimentRuns> {
    load_parts(files, generations, true)
}

/// As [`load`]; unless `chromosomes`, without the chromosomes (best of every generation,
/// final populations), which no table needs.
pub fn load_parts(
    files: &[PathBuf],
    generations: Option<usize>,
    chromosomes: bool,
) -> anyhow::Result<ExperimentRuns> {
    let first = files.first().ok_or_else(|| anyhow!("no run file given"))?;
    let mut config_text = None;
    let mut runs: Vec<RunData> = Vec::new();
    let mut seeds: BTreeMap<u64, PathBuf> = BTreeMap::new();
    let mut incomplete = Vec::new();
    for f in files {
        let file = RunFile::read_parts(f, chromosomes)?;
        incomplete.extend(partial_runs(f, &file, generations));
        match &config_text {
            None => config_text = Some(file.config.config.clone()),
            Some(c) if *c != file.config.config => bail!(
                "{}: a different experiment than {} (the configs differ); pass it with --compare",
                f.display(),
                first.display()
            ),
            _ => {}
        }
        for mut r in file.runs {
            if let Some(n) = generations
                && r.generations.len() > n
            {
                r.generations.truncate(n);
                r.population = None;
                r.summary = None;
            }
            if r.generations.is_empty() {
                continue;
            }
            if let Some(other) = seeds.insert(r.seed, f.clone()) {
                bail!(
                    "{}: run seed {} is also in {}; each seed may appear once",
                    f.display(),
                    r.seed,
                    other.display()
                );
            }
            runs.push(r);
        }
    }
    let text = config_text.unwrap_or_default();
    let config =
        Config::parse(&text).map_err(|e| anyhow!("{}: recorded config: {e}", first.display()))?;
    let exp = resolve(&config, Path::new("."))
        .map_err(|e| anyhow!("{}: recorded config: {e}", first.display()))?;
    if runs.is_empty() {
        bail!("{}: no finished generation in the file(s)", first.display());
    }
    runs.sort_by_key(|r| r.seed);
    Ok(ExperimentRuns {
        label: config.display_name(first),
        files: files.to_vec(),
        runs,
        success: exp.task.success(),
        linkers: config.algorithm.set.clone(),
        head: config.algorithm.head,
        task: exp.task.task_name(),
        genes: exp.genome.genes(),
        incomplete,
    })
}

/// What of a file's runs is incomplete: damaged chunks (with their offsets), runs that end
/// early (no summary, or stopped by a signal) and runs of its seeds that are missing.
fn partial_runs(f: &Path, file: &RunFile, generations: Option<usize>) -> Vec<String> {
    let mut notes: Vec<String> = file
        .damaged
        .iter()
        .map(|d| format!("{}: damaged: {d}; its records are left out", f.display()))
        .collect();
    for r in &file.runs {
        let reached = r.generations.last().map_or(0, |g| g.generation + 1);
        let cut = generations.is_some_and(|n| reached >= n);
        let stopped = r.summary.as_ref().is_none_or(|s| s.interrupted);
        if stopped && !cut {
            notes.push(format!(
                "{}: run {} ends early, after {reached} generation(s)",
                f.display(),
                r.run
            ));
        }
    }
    let missing: Vec<String> = file
        .config
        .seeds
        .iter()
        .filter(|(k, _)| {
            !file
                .runs
                .iter()
                .any(|r| r.run == *k && !r.generations.is_empty())
        })
        .map(|(k, _)| k.to_string())
        .collect();
    if !missing.is_empty() {
        notes.push(format!(
            "{}: run(s) {} have no generation",
            f.display(),
            missing.join(", ")
        ));
    }
    notes
}
