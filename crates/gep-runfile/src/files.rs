//! Output files that never destroy a user's results: an existing file is replaced only when
//! the user says `--force` (and only a regular file), no output may be one of the command's
//! inputs, and a file appears under its name only once it is complete (it is written beside it
//! first, then renamed). A target is judged where the filesystem will put it: `nx/../a` is
//! `a` once `nx/` is created, and a symbolic link is followed.

use std::path::{Component, Path, PathBuf};

use anyhow::{Context, bail};

/// Where `path` lands once written: absolute, every existing symbolic link along it resolved,
/// and `..` applied to what precedes it (a folder that does not exist yet is created before
/// the file is written, so `nx/..` is the folder `nx` is created in).
pub fn resolved(path: &Path) -> PathBuf {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            c => {
                out.push(c);
                let link = std::fs::symlink_metadata(&out).is_ok_and(|m| m.is_symlink());
                if let Some(real) = link.then(|| std::fs::canonicalize(&out).ok()).flatten() {
                    out = real;
                }
            }
        }
    }
    out
}

/// Whether two paths name the same file (or would, once created): the same resolved path,
/// or the same file under two names (a hard link).
pub fn same_file(a: &Path, b: &Path) -> bool {
    let (x, y) = (resolved(a), resolved(b));
    x == y || same_inode(&x, &y)
}

#[cfg(unix)]
fn same_inode(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_inode(_: &Path, _: &Path) -> bool {
    false
}

/// The most bytes a config or a world file may have: 1 MiB (the largest shipped config has
/// 8 KiB; a world of 10 000 obstacles fits).
pub const MAX_TEXT_FILE: u64 = 1 << 20;

/// The most bytes a run file may have: 16 GiB, hundreds of times the largest run file of the
/// study at full scale (tens of MB); `evolve` refuses a run set whose records would be larger
/// (a run file is read whole into memory).
pub const MAX_RUN_FILE: u64 = 16 << 30;

/// What is at `meta` when it is not a regular file, in words.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a folder";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a pipe (FIFO)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// A size in words: bytes, KiB, MiB or GiB (`1 MiB`, `2.5 GiB`).
pub fn size_words(bytes: u64) -> String {
    for (unit, shift) in [("GiB", 30), ("MiB", 20), ("KiB", 10)] {
        if bytes >= 1 << shift {
            return if bytes.is_multiple_of(1 << shift) {
                format!("{} {unit}", bytes >> shift)
            } else {
                format!("{:.1} {unit}", bytes as f64 / (1u64 << shift) as f64)
            };
        }
    }
    format!("{bytes} bytes")
}

/// Reads the regular file `path` whole, at most `limit` bytes of it; `what` names it in the
/// errors (`"config"`, `"world file"`, `"run file"`). What is not a regular file (a folder, a
/// device such as /dev/zero, a pipe) is refused before it is opened, so a pipe never blocks
/// and a device is never read; a file of more than `limit` bytes (or one that grows past it
/// while read) is refused. Every error is one line naming the file, what it is, and the fix.
pub fn read_bounded(path: &Path, limit: u64, what: &str) -> anyhow::Result<Vec<u8>> {
    use std::io::Read;
    let file_of = if what.ends_with("file") {
        what.to_string()
    } else {
        format!("{what} file")
    };
    let not_regular = |meta: &std::fs::Metadata| {
        anyhow::anyhow!(
            "{}: the {what} is {}, not a regular file; give the path of a {file_of}",
            path.display(),
            kind_of(meta)
        )
    };
    let too_big = |size: Option<u64>| {
        let has = size.map_or("more".to_string(), |s| format!("{}, more", size_words(s)));
        anyhow::anyhow!(
            "{}: the {what} has {has} than the {} a {what} may have; give the path of a {file_of}",
            path.display(),
            size_words(limit)
        )
    };
    let meta = std::fs::metadata(path)
        .with_context(|| format!("{}: cannot read the {what}", path.display()))?;
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    if meta.len() > limit {
        return Err(too_big(Some(meta.len())));
    }
    let file = std::fs::File::open(path)
        .with_context(|| format!("{}: cannot read the {what}", path.display()))?;
    // the path may have been replaced between the two looks: judge what was opened
    let opened = file
        .metadata()
        .with_context(|| format!("{}: cannot read the {what}", path.display()))?;
    if !opened.is_file() {
        return Err(not_regular(&opened));
    }
    let mut buf = Vec::with_capacity(opened.len().min(limit) as usize);
    file.take(limit.saturating_add(1))
        .read_to_end(&mut buf)
        .with_context(|| format!("{}: cannot read the {what}", path.display()))?;
    if buf.len() as u64 > limit {
        return Err(too_big(None));
    }
    Ok(buf)
}

/// [`read_bounded`] for a text file (a config, a world file): its bytes as UTF-8.
pub fn read_text(path: &Path, limit: u64, what: &str) -> anyhow::Result<String> {
    String::from_utf8(read_bounded(path, limit, what)?).map_err(|e| {
        anyhow::anyhow!(
            "{}: the {what} is not UTF-8 text (byte {}); give the path of a TOML file",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })
}

/// Refuses `path` if it is one of `inputs`, if something is there and `force` is off, or if
/// what is there is not a regular file (a folder, a device, a pipe), even with `force`.
pub fn check_new(path: &Path, inputs: &[&Path], force: bool) -> anyhow::Result<()> {
    if let Some(i) = inputs.iter().find(|i| same_file(path, i)) {
        bail!(
            "{}: this output is also an input ({}); write the output elsewhere",
            path.display(),
            i.display()
        );
    }
    let there = resolved(path);
    let Ok(meta) = std::fs::symlink_metadata(&there) else {
        return Ok(());
    };
    if !meta.is_file() {
        bail!(
            "{}: not a regular file (a folder, a device or a pipe is there); give the path of a file to write",
            path.display()
        );
    }
    if !force {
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

/// An output claimed by this process and the hidden file it is written as meanwhile (unique
/// to the process, so that no other file, a partial run file included, is touched).
#[derive(Debug)]
pub struct Claimed {
    /// The file asked for.
    pub target: PathBuf,
    /// The file written meanwhile.
    pub temp: PathBuf,
    _lock: OutputLock,
}

impl Claimed {
    /// Refuses `target` as [`check_new`] does, then claims it.
    pub fn new(target: &Path, inputs: &[&Path], force: bool) -> anyhow::Result<Self> {
        check_new(target, inputs, force)?;
        let lock = OutputLock::acquire(target)?;
        Ok(Claimed {
            target: target.to_path_buf(),
            temp: sibling(target, &format!(".tmp-{}", std::process::id())),
            _lock: lock,
        })
    }

    /// Renames the finished temporary file into place.
    pub fn complete(self) -> anyhow::Result<()> {
        rename_into_place(&self.temp, &self.target)
    }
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

/// An exclusive claim on an output for as long as it is held: a second gepbot process that
/// would write the same file is refused instead of corrupting it. The claim is an OS lock on
/// a hidden file beside the output (`.x.mcap.lock`), released when the process ends however it
/// ends, and removed when the claim is dropped.
#[derive(Debug)]
pub struct OutputLock {
    file: std::fs::File,
    path: PathBuf,
}

impl OutputLock {
    /// Claims `target` (creating the folder it goes into), or says that another process holds it.
    pub fn acquire(target: &Path) -> anyhow::Result<Self> {
        create_parent(target)?;
        let path = sibling(&resolved(target), ".lock");
        let file = std::fs::File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .with_context(|| format!("{}: cannot create the lock file", path.display()))?;
        let held = || {
            anyhow::anyhow!(
                "{}: another gepbot process is writing it (it holds {}); wait for it to end, or write elsewhere",
                target.display(),
                path.display()
            )
        };
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => return Err(held()),
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("{}: cannot lock", path.display()));
            }
        }
        // the lock file may have been removed by the process that held it just before:
        // then this lock guards nothing, and the output belongs to whoever made a new one
        if !same_open_file(&file, &path) {
            return Err(held());
        }
        Ok(OutputLock { file, path })
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // removed while still held, so no other process can take a lock on a removed file
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// Whether `path` still names the open `file`.
#[cfg(unix)]
fn same_open_file(file: &std::fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_open_file(_: &std::fs::File, path: &Path) -> bool {
    path.exists()
}

/// Where a run file is written and what becomes of it: written as `temp`, renamed to
/// `target` once complete, claimed by this process all the while.
#[derive(Clone, Debug)]
pub struct RunOutput {
    /// The file the user asked for.
    pub target: PathBuf,
    /// The file written meanwhile; it stays if the run does not complete.
    pub temp: PathBuf,
    /// A partial file of the same target that this run resumes and makes redundant.
    pub supersedes: Option<PathBuf>,
    /// This process's claim on the target (and so on its partial files).
    pub lock: std::sync::Arc<OutputLock>,
}

impl RunOutput {
    /// Plans the output of `evolve`: claims the target, then refuses an existing target or
    /// partial file (unless `force`) and any output equal to an input.
    pub fn plan(
        target: &Path,
        inputs: &[&Path],
        resume: Option<&Path>,
        force: bool,
    ) -> anyhow::Result<Self> {
        let mut all: Vec<&Path> = inputs.to_vec();
        all.extend(resume);
        check_new(target, &all, force)?;
        let lock = std::sync::Arc::new(OutputLock::acquire(target)?);
        let temp = (0..100)
            .map(|n| partial_numbered(target, n))
            .find(|p| !all.iter().any(|i| same_file(p, i)))
            .context("too many partial files beside the output")?;
        if std::fs::symlink_metadata(resolved(&temp)).is_ok() && !force {
            let regular = std::fs::symlink_metadata(&temp).is_ok_and(|m| m.is_file());
            if regular && crate::holds_nothing(&temp) {
                // killed (or out of space) before its first record: nothing to keep, and
                // nothing a resume could continue
                std::fs::remove_file(&temp).with_context(|| {
                    format!("{}: cannot remove the empty partial file", temp.display())
                })?;
            } else {
                bail!(
                    "{}: a partial file of an earlier run of {} exists; continue it with --resume {}, or add --force to discard it",
                    temp.display(),
                    target.display(),
                    crate::shell::path(&temp)
                );
            }
        }
        let supersedes = resume
            .filter(|r| is_partial_of(r, target))
            .map(Path::to_path_buf);
        create_parent(target)?;
        Ok(RunOutput {
            target: target.to_path_buf(),
            temp,
            supersedes,
            lock,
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
    fn a_target_is_judged_where_the_filesystem_puts_it() {
        let dir = std::env::temp_dir().join(format!("gepbot-paths-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("real")).unwrap();
        let old = dir.join("old.mcap");
        std::fs::write(&old, b"results").unwrap();
        // through a folder that does not exist yet
        let tricky = dir.join("nx/../old.mcap");
        assert_eq!(resolved(&tricky), resolved(&old));
        assert!(check_new(&tricky, &[], false).is_err());
        assert!(check_new(&dir.join("nx/../new.mcap"), &[], false).is_ok());
        assert!(
            check_new(&tricky, &[&old], true).is_err(),
            "an input, even with force"
        );
        #[cfg(unix)]
        {
            // through a symbolic link, a dangling one, and a hard link
            std::os::unix::fs::symlink(dir.join("real"), dir.join("link")).unwrap();
            std::fs::write(dir.join("real/a.mcap"), b"a").unwrap();
            assert!(check_new(&dir.join("link/a.mcap"), &[], false).is_err());
            assert!(check_new(&dir.join("link/../old.mcap"), &[], false).is_err());
            std::os::unix::fs::symlink(dir.join("gone"), dir.join("dangling")).unwrap();
            assert!(check_new(&dir.join("dangling"), &[], false).is_err());
            std::fs::hard_link(&old, dir.join("hard.mcap")).unwrap();
            assert!(same_file(&dir.join("hard.mcap"), &old));
        }
        // a folder is never replaced, even with force
        let e = check_new(&dir.join("real"), &[], true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a regular file"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn only_a_regular_file_within_its_limit_is_read() {
        let dir = std::env::temp_dir().join(format!("gepbot-read-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("c.toml");
        std::fs::write(&file, b"0123456789").unwrap();
        assert_eq!(read_bounded(&file, 10, "config").unwrap(), b"0123456789");
        assert_eq!(read_text(&file, 10, "config").unwrap(), "0123456789");
        let e = read_bounded(&file, 9, "config").unwrap_err().to_string();
        assert!(
            e.contains("c.toml: the config has 10 bytes, more than the 9 bytes"),
            "{e}"
        );
        let e = read_bounded(&dir, 1 << 20, "config")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("the config is a folder, not a regular file"),
            "{e}"
        );
        let e = format!(
            "{:#}",
            read_bounded(&dir.join("no"), 10, "run file").unwrap_err()
        );
        assert!(e.contains("no: cannot read the run file: "), "{e}");
        std::fs::write(&file, [b'a', 0xff, b'b']).unwrap();
        let e = read_text(&file, 10, "world file").unwrap_err().to_string();
        assert!(e.contains("not UTF-8 text (byte 1)"), "{e}");
        #[cfg(unix)]
        {
            // a device is never read, a pipe never opened (opening it would wait for a writer)
            let e = read_bounded(Path::new("/dev/zero"), 1 << 20, "run file")
                .unwrap_err()
                .to_string();
            assert!(e.contains("/dev/zero: the run file is a device"), "{e}");
            let fifo = dir.join("fifo");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                let e = read_bounded(&fifo, 1 << 20, "config")
                    .unwrap_err()
                    .to_string();
                assert!(e.contains("the config is a pipe (FIFO)"), "{e}");
            }
        }
        // a file whose size the system does not tell (as /proc's) is still bounded
        if let Ok(m) = std::fs::metadata("/proc/self/status")
            && m.len() == 0
        {
            let e = read_bounded(Path::new("/proc/self/status"), 8, "config").unwrap_err();
            assert!(e.to_string().contains("has more than the 8 bytes"), "{e}");
        }
        assert_eq!(size_words(1 << 20), "1 MiB");
        assert_eq!(size_words(3 << 29), "1.5 GiB");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_output_is_claimed_by_one_writer_at_a_time() {
        let dir = std::env::temp_dir().join(format!("gepbot-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let target = dir.join("sub/x.mcap");
        let first = RunOutput::plan(&target, &[], None, false).unwrap();
        let lock_file = dir.join("sub/.x.mcap.lock");
        assert!(lock_file.exists());
        // a second writer, even with --force and through another spelling of the path
        let e = RunOutput::plan(&dir.join("sub/../sub/x.mcap"), &[], None, true).unwrap_err();
        assert!(e.to_string().contains("another gepbot process"), "{e}");
        drop(first);
        assert!(!lock_file.exists(), "the claim is removed with it");
        assert!(RunOutput::plan(&target, &[], None, false).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_partial_file_that_holds_nothing_does_not_block_a_fresh_start() {
        let dir = std::env::temp_dir().join(format!("gepbot-empty-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("x.mcap");
        let partial = partial_path(&target);
        for nothing in [&b""[..], &mcap::MAGIC[..3], mcap::MAGIC] {
            std::fs::write(&partial, nothing).unwrap();
            let plan = RunOutput::plan(&target, &[], None, false).unwrap();
            assert_eq!(plan.temp, partial);
            assert!(!partial.exists(), "removed");
        }
        // one that holds something, or is not a file of its own, still blocks it
        std::fs::write(&partial, b"results").unwrap();
        let e = RunOutput::plan(&target, &[], None, false).unwrap_err();
        assert!(e.to_string().contains("--resume"), "{e}");
        #[cfg(unix)]
        {
            std::fs::write(dir.join("empty"), b"").unwrap();
            std::fs::remove_file(&partial).unwrap();
            std::os::unix::fs::symlink(dir.join("empty"), &partial).unwrap();
            assert!(RunOutput::plan(&target, &[], None, false).is_err());
            assert!(dir.join("empty").exists());
        }
        std::fs::remove_dir_all(&dir).unwrap();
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
