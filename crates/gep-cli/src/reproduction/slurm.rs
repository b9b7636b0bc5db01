//! The study as a Slurm job array: `study.sbatch` (one task per run set and shard, each a
//! plain `gepbot evolve --shard i/n`) and `report.sbatch`, which task 0 submits to run after
//! every task succeeded.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;

use super::plan::RunSet;
use super::run::shard_file;

/// A word for bash: quoted unless it is plainly safe.
fn quote(w: &str) -> String {
    let safe = |c: char| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c);
    if !w.is_empty() && w.chars().all(safe) {
        w.to_string()
    } else {
        format!("'{}'", w.replace('\'', r"'\''"))
    }
}

fn words(ws: &[String]) -> String {
    ws.iter().map(|w| quote(w)).collect::<Vec<_>>().join(" ")
}

/// Where the study's Slurm files go, with absolute paths for the compute nodes.
pub struct Cluster {
    /// The gepbot binary.
    pub exe: PathBuf,
    /// The study folder.
    pub dir: PathBuf,
    /// The configs folder.
    pub configs: PathBuf,
    /// The `gepbot study` flags that fix the plan (`--scale`, `--only`).
    pub plan_flags: Vec<String>,
    /// CPUs per task.
    pub cpus: usize,
    /// Shards per run set (at most its runs).
    pub shards: usize,
}

/// The tasks: (output file, `i/n`, evolve flags) of every run set still to run.
pub fn tasks(c: &Cluster, sets: &[&RunSet]) -> Vec<(PathBuf, String, Vec<String>)> {
    let runs = c.dir.join("runs");
    let mut out = Vec::new();
    for set in sets {
        let n = c.shards.clamp(1, set.runs);
        for i in 0..n {
            out.push((
                shard_file(&runs, set, i, n),
                format!("{i}/{n}"),
                set.evolve_words(&c.configs),
            ));
        }
    }
    out
}

/// The text of `study.sbatch` for these tasks.
pub fn array_script(c: &Cluster, tasks: &[(PathBuf, String, Vec<String>)]) -> String {
    let d = quote(&c.dir.display().to_string());
    let mut s = String::new();
    let _ = writeln!(
        s,
        "#!/usr/bin/env bash
# The study as a Slurm job array, written by `gepbot study --slurm`: one task per run set and
# shard, each a plain `gepbot evolve --shard i/n` into runs/NAME.shard-I-of-N.mcap. A task skips
# a finished file and resumes a partial one, so the array can be submitted again after a failure.
# Task 0 submits report.sbatch, which runs once every task has succeeded.
# Submit with: sbatch {d}/study.sbatch
#SBATCH --job-name=gepbot-study
#SBATCH --array=0-{}
#SBATCH --cpus-per-task={}
#SBATCH --output={d}/slurm/task-%A_%a.log
set -euo pipefail
B={}
D={d}
evolve() {{ # OUT SHARD FLAGS...
  local out=$1 shard=$2
  shift 2
  [[ -s $out ]] && return 0
  local part=${{out%.mcap}}.partial.mcap resume=()
  [[ -s $part ]] && resume=(--resume \"$part\")
  \"$B\" evolve \"$@\" --shard \"$shard\" --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --quiet \"${{resume[@]}}\" --out \"$out\"
}}
if [[ $SLURM_ARRAY_TASK_ID == 0 ]]; then
  sbatch --dependency=afterok:\"$SLURM_ARRAY_JOB_ID\" \"$D/report.sbatch\"
fi
case $SLURM_ARRAY_TASK_ID in",
        tasks.len().saturating_sub(1),
        c.cpus,
        quote(&c.exe.display().to_string()),
    );
    for (k, (out, shard, flags)) in tasks.iter().enumerate() {
        let rel = out
            .strip_prefix(&c.dir)
            .unwrap_or(out)
            .display()
            .to_string();
        let _ = writeln!(
            s,
            "{k}) evolve \"$D\"/{} {shard} {} ;;",
            quote(&rel),
            words(flags)
        );
    }
    s.push_str("*) echo \"no task $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n");
    s
}

/// The text of `report.sbatch`: `gepbot study --report-only` over the shards.
pub fn report_script(c: &Cluster) -> String {
    let d = quote(&c.dir.display().to_string());
    let mut flags = vec![
        "study".to_string(),
        "--report-only".into(),
        c.dir.display().to_string(),
        "--configs".into(),
        c.configs.display().to_string(),
    ];
    flags.extend(c.plan_flags.iter().cloned());
    format!(
        "#!/usr/bin/env bash
# The study's report over the shards of study.sbatch (submitted by its task 0).
#SBATCH --job-name=gepbot-study-report
#SBATCH --output={d}/slurm/report-%j.log
set -euo pipefail
exec {} {}
",
        quote(&c.exe.display().to_string()),
        words(&flags)
    )
}

/// Writes `study.sbatch` and `report.sbatch` into the study folder; the number of tasks.
pub fn write(c: &Cluster, sets: &[&RunSet]) -> anyhow::Result<usize> {
    let t = tasks(c, sets);
    let logs = c.dir.join("slurm");
    std::fs::create_dir_all(&logs)
        .with_context(|| format!("{}: cannot create the folder", logs.display()))?;
    for (name, text) in [
        ("study.sbatch", array_script(c, &t)),
        ("report.sbatch", report_script(c)),
    ] {
        // the scripts are derived from the plan: rewriting them loses nothing
        gep_runfile::files::write_new(&c.dir.join(name), text.as_bytes(), &[], true)?;
    }
    Ok(t.len())
}

/// `path` made absolute (for scripts run on other nodes).
pub fn absolute(path: &Path) -> anyhow::Result<PathBuf> {
    std::fs::canonicalize(path)
        .with_context(|| format!("{}: cannot resolve the path", path.display()))
}
