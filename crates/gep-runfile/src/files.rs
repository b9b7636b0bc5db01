//! Output files that never destroy a user's results: an existing file is replaced only when
//! the user says `--force`, no output may be one of the command's inputs, and a file appears
//! under its name only once it is complete (it is written beside it first, then renamed).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

/// Whether two paths name the same file (or would, once created).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => absolute(a) == absolute(b),
    }
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Refuses `path` if it is one of `inputs`, or exists and `force` is off.
pub fn check_new(path: &Path, inputs: &[&Path], force: bool) -> anyhow::Result<()> {
    if let Some(i) = inputs.iter().find(|i| same_file(path, i)) {
        bail!(
            "{}: this output is also an input ({}); write the output elsewhere",
            path.display(),
            i.display()
        );
    }
    if path.exists() && !force {
        bail!(
            "{}: the file exists; choose another output, or add --force to replace it",
            path.display()
        );
    }
    Ok(())
}

/// Refuses a folder of outputs that already holds files, unless `force`.
pub fn check_folder(dir: &Path, force: bool) -> anyhow::Result<()> {
    let used = std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some());
    if used && !force {
        bail!(
            "{}: the folder is not empty; choose a new folder, or add --force to replace its charts",
            dir.display()
        );
    }
    Ok(())
}

/// Creates the folder a file goes into.
pub fn create_parent(path: &Path) -> anyhow::Result<()> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create the folder", dir.display())),
        None => Ok(()),
    }
}

/// Writes `bytes` to `path` through a temporary file beside it (see [`check_new`]).
pub fn write_new(path: &Path, bytes: &[u8], inputs: &[&Path], force: bool) -> anyhow::Result<()> {
    check_new(path, inputs, force)?;
    create_parent(path)?;
    let temp = sibling(path, &format!(".tmp-{}", std::process::id()));
    std::fs::write(&temp, bytes).with_context(|| format!("{}: cannot write", temp.display()))?;
    rename_into_place(&temp, path)
}

/// Renames a finished `temp` file to `path`.
pub fn rename_into_place(temp: &Path, path: &Path) -> anyhow::Result<()> {
    std::fs::rename(temp, path).with_context(|| {
        format!(
            "{}: cannot rename {} into place",
            path.display(),
            temp.display()
        )
    })
}

/// `dir/name` + `suffix`, as a hidden file.
fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy());
    path.with_file_name(format!(".{name}{suffix}"))
}

/// The name a run file has while it is written, and keeps if the run does not complete:
/// `runs/x.mcap` → `runs/x.partial.mcap`.
pub fn partial_path(target: &Path) -> PathBuf {
    partial_numbered(target, 0)
}

fn partial_numbered(target: &Path, n: usize) -> PathBuf {
    let stem = target
        .file_stem()
        .map_or("run".into(), |s| s.to_string_lossy());
    let tag = if n == 0 {
        "partial".to_string()
    } else {
        format!("partial-{n}")
    };
    match target.extension() {
        Some(e) => target.with_file_name(format!("{stem}.{tag}.{}", e.to_string_lossy())),
        None => target.with_file_name(format!("{stem}.{tag}")),
    }
}

/// Whether `path` is named like a partial run file of `target`.
fn is_partial_of(path: &Path, target: &Path) -> bool {
    (0..100).any(|n| same_file(path, &partial_numbered(target, n)))
}

/// Where a run file is written and what becomes of it: written as `temp`, renamed to
/// `target` once complete.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// The file the user asked for.
    pub target: PathBuf,
    /// The file written meanwhile; it stays if the run does not complete.
    pub temp: PathBuf,
    /// A partial file of the same target that this run resumes and makes redundant.
    pub supersedes: Option<PathBuf>,
}

impl RunOutput {
    /// Plans the output of `evolve`: refuses an existing target or partial file (unless
    /// `force`) and any output equal to an input.
    pub fn plan(
        target: &Path,
        inputs: &[&Path],
        resume: Option<&Path>,
        force: bool,
    ) -> anyhow::Result<Self> {
        let mut all: Vec<&Path> = inputs.to_vec();
        all.extend(resume);
        check_new(target, &all, force)?;
        let temp = (0..100)
            .map(|n| partial_numbered(target, n))
            .find(|p| !all.iter().any(|i| same_file(p, i)))
            .context("too many partial files beside the output")?;
        if temp.exists() && !force {
            bail!(
                "{}: a partial file of an earlier run of {} exists; continue it with --resume {}, or add --force to discard it",
                temp.display(),
                target.display(),
                temp.display()
            );
        }
        let supersedes = resume
            .filter(|r| is_partial_of(r, target))
            .map(Path::to_path_buf);
        create_parent(target)?;
        Ok(RunOutput {
            target: target.to_path_buf(),
            temp,
            supersedes,
        })
    }

    /// Renames the finished file into place and removes the partial file it continued.
    pub fn complete(&self) -> anyhow::Result<()> {
        std::fs::rename(&self.temp, &self.target).with_context(|| {
            format!(
                "{}: cannot rename the finished {} into place (it is kept)",
                self.target.display(),
                self.temp.display()
            )
        })?;
        if let Some(old) = &self.supersedes {
            // its every record is in the finished file
            let _ = std::fs::remove_file(old);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_names_say_so() {
        assert_eq!(
            partial_path(Path::new("runs/x.mcap")),
            Path::new("runs/x.partial.mcap")
        );
        assert_eq!(partial_path(Path::new("x")), Path::new("x.partial"));
        assert_eq!(
            partial_numbered(Path::new("a/b.mcap"), 2),
            Path::new("a/b.partial-2.mcap")
        );
    }

    #[test]
    fn a_resumed_partial_file_is_not_overwritten_while_read() {
        let dir = std::env::temp_dir().join(format!("gepbot-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("x.mcap");
        let partial = partial_path(&target);
        std::fs::write(&partial, b"old").unwrap();
        assert!(RunOutput::plan(&target, &[], None, false).is_err());
        let plan = RunOutput::plan(&target, &[], Some(&partial), false).unwrap();
        assert_ne!(plan.temp, partial);
        assert_eq!(plan.supersedes.as_deref(), Some(partial.as_path()));
        std::fs::write(&plan.temp, b"new").unwrap();
        plan.complete().unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert!(!partial.exists());
        assert!(check_new(&target, &[], false).is_err());
        assert!(check_new(&target, &[], true).is_ok());
        assert!(check_new(&target, &[&target], true).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
