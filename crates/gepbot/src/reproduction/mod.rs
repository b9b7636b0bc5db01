//! The whole study in one call (every experiment of its chapters 3-5, as
//! `plan/chapter3.rs` .. `plan/chapter5.rs` list them, with the configs of `configs/`): its
//! plan, the runs on this machine or as a Slurm job array, and its report.

pub mod document;
mod loaded;
pub mod plan;
pub mod published;
pub mod results;
pub mod run;
pub mod slurm;
pub mod timing;

use std::path::PathBuf;

use anyhow::{Context, bail};

use crate::output::{shell_path, terminal_path};
use crate::signals::Outcome;
use plan::RunSet;
pub use results::StudyResults;
use run::{State, Timing, duration, run_all, survey};

/// The most CPUs a Slurm task may ask for (`--threads` with `--slurm`, the job's
/// `--cpus-per-task`): more than the largest cluster nodes have (2 × 192 cores with two
/// hardware threads each is 768), so a typing slip is refused here, not by `sbatch`.
pub const MAX_SLURM_CPUS: usize = 1024;

/// What to run of the study, and where.
#[derive(Clone, Debug)]
pub struct StudyRequest {
    /// The study folder (runs/, REPORT.md, plots/, csv/).
    pub folder: PathBuf,
    /// Only these experiments (with the run sets their tables need); empty: the study's own.
    pub only: Vec<String>,
    /// The experiments beyond the study too (its further work: the reality gap, teams, ...).
    pub beyond: bool,
    /// Runs and generations of every experiment times this.
    pub scale: f64,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// The folder of the experiment configs.
    pub configs: PathBuf,
    /// Write a Slurm job array instead of running.
    pub slurm: bool,
    /// Shards per run set in the Slurm array.
    pub shards: usize,
    /// Only write the report from the run files already there.
    pub report_only: bool,
    /// No progress lines.
    pub quiet: bool,
    /// Serve the run sets in flight live to Foxglove on this address.
    pub live: Option<String>,
    /// The caller prints the results as JSON on stdout: this module's lines for stdout (the
    /// timing table, the report's path) go to stderr.
    pub json: bool,
}

/// How a study ended.
#[derive(Debug)]
pub enum Studied {
    /// The report was written from these results.
    Reported(Box<StudyResults>),
    /// A Slurm job array was written (or there was nothing left to run on the cluster).
    Scripted,
    /// A signal stopped it; the exit code.
    Interrupted(u8),
}

impl Studied {
    /// As the outcome of a command.
    pub fn outcome(&self) -> Outcome {
        match self {
            Studied::Interrupted(code) => Outcome::Interrupted(*code),
            _ => Outcome::Done,
        }
    }
}

/// The time of each experiment and the wall time of the whole as a Markdown table (what the
/// performance budget is checked against).
fn timing_table(timings: &[Timing], wall: f64) -> String {
    let mut s =
        String::from("| experiment | run sets run | runs | wall time |\n|---|---|---|---|\n");
    for t in timings {
        s.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            t.id,
            t.sets,
            t.runs,
            duration(t.seconds)
        ));
    }
    let runs: usize = timings.iter().map(|t| t.runs).sum();
    let sets: usize = timings.iter().map(|t| t.sets).sum();
    s.push_str(&format!("| all | {sets} | {runs} | {} |\n", duration(wall)));
    s.push_str(
        "(run sets run side by side: an experiment's time is its runs' compute time over the cores)\n",
    );
    s
}

/// The flags that fix the plan, for scripts that must make the same one.
fn plan_flags(a: &StudyRequest) -> Vec<String> {
    let mut f = vec!["--scale".to_string(), a.scale.to_string()];
    if !a.only.is_empty() {
        f.push("--only".into());
        f.extend(a.only.iter().cloned());
    }
    if a.beyond {
        f.push("--beyond".into());
    }
    f
}

/// Runs the study `a` asks for: every run set not finished in its folder (or a Slurm job
/// array for them), then its report; its results.
pub fn study(a: &StudyRequest) -> anyhow::Result<Studied> {
    // lines meant for stdout, on stderr when stdout carries JSON
    let say = |line: String| {
        if a.json {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    };
    let dir = a.folder.clone();
    // threads of this machine, or the CPUs of a Slurm task on a cluster node
    match a.threads {
        Some(t) if a.slurm => crate::evolution::check_threads(
            t,
            MAX_SLURM_CPUS,
            "the CPUs a Slurm task can have on one node",
        )?,
        Some(t) => {
            let (max, per) = crate::evolution::max_threads();
            crate::evolution::check_threads(t, max, &per)?
        }
        None => {}
    }
    if !a.configs.is_dir() {
        bail!(
            "--configs {}: no such folder; run from the gepbot repository or give --configs DIR",
            a.configs.display()
        );
    }
    let plan = plan::plan(&a.configs, a.scale)?;
    let exps = plan::select(&plan, &a.only, a.beyond)?;
    let sets = plan::needed(&plan, &exps);
    let runs = dir.join("runs");
    if a.slurm {
        let exe = std::env::current_exe().context("cannot find the gepbot binary")?;
        // a path the scripts cannot hold is refused before any folder is made
        let folder = std::path::absolute(&dir).unwrap_or_else(|_| dir.clone());
        for p in [&exe, &folder, &slurm::absolute(&a.configs)?] {
            slurm::script_path(p)?;
        }
        std::fs::create_dir_all(&runs)
            .with_context(|| format!("{}: cannot create the folder", runs.display()))?;
        let cluster = slurm::Cluster {
            exe,
            dir: slurm::absolute(&dir)?,
            configs: slurm::absolute(&a.configs)?,
            plan_flags: plan_flags(a),
            cpus: a.threads.unwrap_or(1),
            shards: a.shards,
        };
        let todo: Vec<&RunSet> = survey(&sets, &runs, &a.configs)?
            .into_iter()
            .filter(|f| !matches!(f.state, State::Done(_)))
            .map(|f| f.set)
            .collect();
        if todo.is_empty() {
            say(format!(
                "every run set is finished; write the report with: gepbot study --report-only {}",
                shell_path(&dir)
            ));
            return Ok(Studied::Scripted);
        }
        let n = slurm::write(&cluster, &todo)?;
        say(format!(
            "{}: {n} task(s) for {} run set(s); submit with: sbatch {}",
            terminal_path(&dir.join("study.sbatch")),
            todo.len(),
            shell_path(&cluster.dir.join("study.sbatch"))
        ));
        return Ok(Studied::Scripted);
    }
    // one study at a time in a folder: a second one is refused instead of racing the first
    let _claim = gep_runfile::files::OutputLock::acquire(&dir.join("REPORT.md"))?;
    if !a.report_only {
        crate::evolution::thread_pool(a.threads)?;
        std::fs::create_dir_all(&runs)
            .with_context(|| format!("{}: cannot create the folder", runs.display()))?;
        let live = a
            .live
            .as_deref()
            .map(|addr| crate::live::Live::start(addr, "gepbot study", a.quiet))
            .transpose()?;
        match run_all(&sets, &exps, &runs, &a.configs, a.quiet, live.as_deref())? {
            Err(code) => return Ok(Studied::Interrupted(code)),
            Ok((timings, wall)) => {
                if !a.quiet {
                    say(timing_table(&timings, wall).trim_end().to_string());
                }
            }
        }
    }
    let results = results::compute(&plan, &exps, &dir, &a.configs, (&a.only, a.beyond))?;
    let path = document::write(&dir, &results)?;
    if !a.quiet {
        say(format!("report: {}", terminal_path(&path)));
    }
    Ok(Studied::Reported(Box::new(results)))
}
