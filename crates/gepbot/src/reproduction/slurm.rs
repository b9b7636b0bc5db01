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

/// The text of a path for a script; a path that is not UTF-8 text is refused.
fn path_text(path: &Path) -> anyhow::Result<&str> {
    path.to_str().ok_or_else(|| {
        anyhow::anyhow!(
            "{}: the path is not UTF-8 text, which a Slurm script cannot hold; rename it or choose another folder",
            terminal_path(path)
        )
    })
}

/// A path as a word of a script (`script_word`); a path that is not UTF-8 text is refused.
pub fn script_path(path: &Path) -> anyhow::Result<String> {
    let text = path_text(path)?;
    script_word(text, text)
}

/// A folder as the start of an `#SBATCH --output` file name pattern, to which the caller
/// appends `/NAME-%A_%a.log`. Slurm reads such a line twice: sbatch splits it into words
/// (double or single quotes group, a backslash escapes the next character even inside quotes,
/// an unquoted `#` starts a comment), then expands the file name pattern (`%j`, `%A`, `%a`, ...;
/// `%%` is a `%`). So every `%` of the folder is doubled and the folder is put in double quotes
/// when it holds a space, a quote or a `#`. A backslash anywhere in a pattern turns all its
/// `%` expansion off (the tasks' `%A_%a` with it), so a folder with one is refused, as is one
/// that `script_path` refuses.
fn sbatch_folder(dir: &Path) -> anyhow::Result<String> {
    let text = path_text(dir)?;
    script_word(text, text)?;
    if text.contains('\\') {
        bail!(
            "{}: a backslash in the path, which turns off the %A and %a of Slurm's log file names (#SBATCH --output); rename it or choose another folder",
            terminal(text)
        );
    }
    let pattern = text.replace('%', "%%");
    if pattern
        .chars()
        .any(|c| c.is_whitespace() || "'\"#".contains(c))
    {
        Ok(format!("\"{}\"", pattern.replace('"', "\\\"")))
    } else {
        Ok(pattern)
    }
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
    let logs = sbatch_folder(&c.dir)?;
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
#SBATCH --output={logs}/slurm/task-%A_%a.log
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
#SBATCH --output={}/slurm/report-%j.log
set -euo pipefail
exec {} {}
",
        sbatch_folder(&c.dir)?,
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

    /// The first word of `line` as sbatch's `#SBATCH` parser reads it: quotes group, a
    /// backslash escapes the next character (inside quotes too), an unquoted `#` ends it.
    fn sbatch_word(line: &str) -> String {
        let (mut out, mut quote, mut escaped) = (String::new(), None, false);
        for c in line.trim_start().chars() {
            match (escaped, quote, c) {
                (true, _, c) => {
                    out.push(c);
                    escaped = false;
                }
                (_, _, '\\') => escaped = true,
                (_, Some(q), c) if c == q => quote = None,
                (_, Some(_), c) => out.push(c),
                (_, None, '"' | '\'') => quote = Some(c),
                (_, None, c) if c.is_whitespace() || c == '#' => break,
                (_, None, c) => out.push(c),
            }
        }
        out
    }

    /// A Slurm file name pattern expanded for job 77, array job 70, task 3.
    fn expand(pattern: &str) -> String {
        let mut out = String::new();
        let mut chars = pattern.chars();
        while let Some(c) = chars.next() {
            if c != '%' {
                out.push(c);
                continue;
            }
            match chars.next() {
                None | Some('%') => out.push('%'),
                Some('j') => out.push_str("77"),
                Some('A') => out.push_str("70"),
                Some('a') => out.push('3'),
                Some(other) => panic!("no test for %{other}"),
            }
        }
        out
    }

    /// The log file an `#SBATCH --output=` line of `script` names, as Slurm reads it.
    fn log_of(script: &str) -> String {
        let line = script
            .lines()
            .find_map(|l| l.strip_prefix("#SBATCH --output="))
            .unwrap_or_else(|| panic!("no --output line in {script}"));
        expand(&sbatch_word(line))
    }

    fn cluster(dir: &str) -> Cluster {
        Cluster {
            exe: "/opt/gepbot".into(),
            dir: dir.into(),
            configs: "/opt/configs".into(),
            plan_flags: vec![],
            cpus: 1,
            shards: 1,
        }
    }

    #[test]
    fn a_percent_in_the_folder_is_not_a_slurm_pattern() {
        for dir in ["/s/100%j", "/s/%A %a", "/s/my study's #2 \"x\"", "/s/plain"] {
            let c = cluster(dir);
            let array = array_script(&c, &[]).unwrap();
            assert_eq!(
                log_of(&array),
                format!("{dir}/slurm/task-70_3.log"),
                "{array}"
            );
            let report = report_script(&c).unwrap();
            assert_eq!(
                log_of(&report),
                format!("{dir}/slurm/report-77.log"),
                "{report}"
            );
            // the shell lines keep the folder as it is
            assert!(
                array.contains(&format!("\nD={}\n", shell::word(dir))),
                "{array}"
            );
        }
        let array = array_script(&cluster("/s/100%j"), &[]).unwrap();
        assert!(
            array.contains("#SBATCH --output=/s/100%%j/slurm/task-%A_%a.log\n"),
            "{array}"
        );
        assert!(array.contains("\nD=/s/100%j\n"), "{array}");
    }

    #[test]
    fn a_backslash_in_the_folder_is_refused_for_the_slurm_logs() {
        let e = array_script(&cluster("/s/a\\b"), &[])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("/s/a\\b: a backslash"), "{e}");
        assert!(e.contains("#SBATCH --output"), "{e}");
    }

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
