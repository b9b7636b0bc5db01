//! The study as a Slurm job array: `study.sbatch` (one task per run set and shard, each a
//! plain `gepbot evolve --shard i/n`) and `report.sbatch`, which task 0 submits to run after
//! every task succeeded.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use super::plan::RunSet;
use super::run::shard_file;
use crate::output::{terminal, terminal_path};
use gep_runfile::shell::{self, needs_escape};

/// A word of a script, quoted as every command gepbot prints is ([`shell::word`]); refused
/// (naming `what`) when it holds a control character or an invisible direction mark, which
/// would break out of the script's comments into a command or hide what it runs.
fn script_word(word: &str, what: &str) -> anyhow::Result<String> {
    if word.chars().any(needs_escape) {
        bail!(
            "{}: a control character (a line break, an escape) in the path, which a Slurm script cannot hold; rename it or choose another folder",
            terminal(what)
        );
    }
    Ok(shell::word(word))
}

/// A path as a word of a script (`script_word`); a path that is not UTF-8 text is refused.
pub fn script_path(path: &Path) -> anyhow::Result<String> {
    let Some(text) = path.to_str() else {
        bail!(
            "{}: the path is not UTF-8 text, which a Slurm script cannot hold; rename it or choose another folder",
            terminal_path(path)
        );
    };
    script_word(text, text)
}

/// Flags as words of a script.
fn words(ws: &[String]) -> anyhow::Result<String> {
    let quoted: Vec<String> = ws
        .iter()
        .map(|w| script_word(w, w))
        .collect::<Result<_, _>>()?;
    Ok(quoted.join(" "))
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
pub fn array_script(
    c: &Cluster,
    tasks: &[(PathBuf, String, Vec<String>)],
) -> anyhow::Result<String> {
    let d = script_path(&c.dir)?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "#!/usr/bin/env bash
# The study as a Slurm job array, written by `gepbot study --slurm`: one task per run set and
# shard, each a plain `gepbot evolve --shard i/n` into runs/NAME.shard-I-of-N.mcap. A task skips
# a finished file and resumes a partial one, so the array can be submitted again after a failure.
# Task 0 submits report.sbatch, which runs once every task has succeeded.
# Submit with: sbatch {}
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
        script_path(&c.dir.join("study.sbatch"))?,
        tasks.len().saturating_sub(1),
        c.cpus,
        script_path(&c.exe)?,
    );
    for (k, (out, shard, flags)) in tasks.iter().enumerate() {
        let rel = out.strip_prefix(&c.dir).unwrap_or(out);
        let _ = writeln!(
            s,
            "{k}) evolve \"$D\"/{} {} {} ;;",
            script_path(rel)?,
            script_word(shard, shard)?,
            words(flags)?
        );
    }
    s.push_str("*) echo \"no task $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n");
    Ok(s)
}

/// The text of `report.sbatch`: `gepbot study --report-only` over the shards.
pub fn report_script(c: &Cluster) -> anyhow::Result<String> {
    let d = script_path(&c.dir)?;
    let mut flags = vec![
        "study".to_string(),
        "--report-only".into(),
        d.clone(),
        "--configs".into(),
        script_path(&c.configs)?,
    ];
    for f in &c.plan_flags {
        flags.push(script_word(f, f)?);
    }
    Ok(format!(
        "#!/usr/bin/env bash
# The study's report over the shards of study.sbatch (submitted by its task 0).
#SBATCH --job-name=gepbot-study-report
#SBATCH --output={d}/slurm/report-%j.log
set -euo pipefail
exec {} {}
",
        script_path(&c.exe)?,
        flags.join(" ")
    ))
}

/// Writes `study.sbatch` and `report.sbatch` into the study folder; the number of tasks.
pub fn write(c: &Cluster, sets: &[&RunSet]) -> anyhow::Result<usize> {
    let t = tasks(c, sets);
    let scripts = [
        ("study.sbatch", array_script(c, &t)?),
        ("report.sbatch", report_script(c)?),
    ];
    let logs = c.dir.join("slurm");
    std::fs::create_dir_all(&logs)
        .with_context(|| format!("{}: cannot create the folder", logs.display()))?;
    for (name, text) in scripts {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_a_script_cannot_hold_is_refused_naming_it() {
        assert_eq!(script_path(Path::new("/a/b")).unwrap(), "/a/b");
        assert_eq!(script_path(Path::new("/my runs")).unwrap(), "'/my runs'");
        for bad in ["/a\nb", "/a\rb", "/a\u{1b}b", "/a\u{202e}b", "/a\u{0}b"] {
            let e = script_path(Path::new(bad)).unwrap_err().to_string();
            assert!(e.contains("control character"), "{e}");
            assert!(!e.chars().any(needs_escape), "{e:?}");
        }
        #[cfg(unix)]
        {
            use std::os::unix::ffi::OsStrExt;
            let p = Path::new(std::ffi::OsStr::from_bytes(b"/a\xffb"));
            let e = script_path(p).unwrap_err().to_string();
            assert!(e.contains("not UTF-8"), "{e}");
        }
    }
}
