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

/// Where the name `path` lands once written: its folder resolved as [`resolved`] does, its
/// last component left as it is (a link there is a name to replace, never followed).
pub fn resolved_name(path: &Path) -> PathBuf {
    let Some(name) = path.file_name() else {
        return resolved(path);
    };
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty());
    resolved(parent.unwrap_or(Path::new("."))).join(name)
}

/// Whether writing the name `out` would replace the file `input` (as read, links followed):
/// the same name, or the same file under another name (a hard link).
pub fn replaces(out: &Path, input: &Path) -> bool {
    let name = resolved_name(out);
    if name == resolved_name(input) || name == resolved(input) {
        return true;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(o), Ok(i)) = (std::fs::symlink_metadata(&name), std::fs::metadata(input)) {
            return o.is_file() && o.dev() == i.dev() && o.ino() == i.ino();
        }
    }
    false
}

/// Refuses `path` if writing it would replace one of `inputs`, if something is at its name
/// and `force` is off, or if what is there is neither a file nor a link (a folder, a device, a
/// pipe), even with `force`. A link at the name is judged as a name: `--force` replaces the
/// link, never what it points to.
pub fn check_new(path: &Path, inputs: &[&Path], force: bool) -> anyhow::Result<()> {
    if path.as_os_str().to_string_lossy().ends_with('/') || path.file_name().is_none() {
        bail!(
            "{}: names a folder; give the path of a file to write",
            path.display()
        );
    }
    if let Some(i) = inputs.iter().find(|i| replaces(path, i)) {
        bail!(
            "{}: this output is also an input ({}); write the output elsewhere",
            path.display(),
            i.display()
        );
    }
    let Ok(meta) = std::fs::symlink_metadata(resolved_name(path)) else {
        return Ok(());
    };
    if !meta.is_file() && !meta.is_symlink() {
        bail!(
            "{}: {} is there, not a regular file; give the path of a file to write",
            path.display(),
            kind_of(&meta)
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

/// The outputs a command was given (`(flag, path)`, those not given left out).
pub fn given<'a>(flags: &[(&'a str, Option<&'a Path>)]) -> Vec<(&'a str, &'a Path)> {
    flags
        .iter()
        .filter_map(|&(flag, p)| p.map(|p| (flag, p)))
        .collect()
}

/// Refuses two outputs of one command on one file (`(flag, path)` pairs), before any work.
pub fn check_distinct(outputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    for (i, (fa, a)) in outputs.iter().enumerate() {
        if let Some((fb, _)) = outputs[i + 1..].iter().find(|(_, b)| replaces(a, b)) {
            bail!(
                "{}: given as two outputs ({fa} and {fb}); give each output a file of its own",
                a.display()
            );
        }
    }
    Ok(())
}

/// Refuses a folder of outputs that holds one of `inputs` (its charts or tables could take an
/// input's name), or that already holds files, unless `force`.
pub fn check_folder(dir: &Path, inputs: &[&Path], force: bool) -> anyhow::Result<()> {
    let folder = resolved(dir);
    let inside = |p: PathBuf| p.parent() == Some(folder.as_path());
    if let Some(i) = inputs
        .iter()
        .find(|i| inside(resolved_name(i)) || inside(resolved(i)))
    {
        bail!(
            "{}: the folder of outputs holds an input ({}); choose another folder",
            dir.display(),
            i.display()
        );
    }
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

/// Writes `bytes` as the file `path` the one way every output is written ([`NewFile`]),
/// after [`check_new`].
pub fn write_new(path: &Path, bytes: &[u8], inputs: &[&Path], force: bool) -> anyhow::Result<()> {
    use std::io::Write;
    check_new(path, inputs, force)?;
    let mut file = NewFile::create(path, force)?;
    file.file()
        .write_all(bytes)
        .map_err(|e| file.failed("cannot write", e))?;
    file.commit()
}

/// The one way a file is written: a new hidden file created in its target's folder (created
/// new, so never through a link), written, synced and renamed into place by
/// [`NewFile::commit`]. Without `replace`, the rename refuses to replace anything; a failure
/// or a drop before the commit removes the hidden file; the target's name is locked
/// ([`OutputLock`]) all the while.
#[derive(Debug)]
pub struct NewFile {
    temp: tempfile::NamedTempFile,
    target: PathBuf,
    replace: bool,
    _lock: OutputLock,
}

impl NewFile {
    /// Starts writing `target` (its folder created): locks its name, creates the hidden file.
    pub fn create(target: &Path, replace: bool) -> anyhow::Result<Self> {
        let lock = OutputLock::acquire(target)?;
        let temp = hidden_temp(target)?;
        Ok(NewFile {
            temp,
            target: target.to_path_buf(),
            replace,
            _lock: lock,
        })
    }

    /// The file to write.
    pub fn file(&mut self) -> &mut std::fs::File {
        self.temp.as_file_mut()
    }

    /// The file asked for.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// An error of writing it, naming the target (the hidden file is removed when dropped).
    pub fn failed(&self, what: &str, e: impl Into<anyhow::Error>) -> anyhow::Error {
        io_error(&self.target, what, e)
    }

    /// Syncs the written file and renames it into place.
    pub fn commit(self) -> anyhow::Result<()> {
        let NewFile {
            temp,
            target,
            replace,
            _lock,
        } = self;
        temp.as_file()
            .sync_all()
            .map_err(|e| io_error(&target, "cannot write", e))?;
        place_hidden(temp.into_temp_path(), &target, replace)?;
        sync_folder(&resolved_name(&target));
        Ok(())
    }
}

/// Renames the hidden file `temp` to `target`'s name, refusing to replace anything there
/// unless `replace` (a failure removes the hidden file).
fn place_hidden(temp: tempfile::TempPath, target: &Path, replace: bool) -> anyhow::Result<()> {
    let name = resolved_name(target);
    let placed = if replace {
        temp.persist(&name)
    } else {
        temp.persist_noclobber(&name)
    };
    placed.map_err(|e| placed_error(target, e.error))
}

/// The error of a rename into place.
fn placed_error(target: &Path, e: std::io::Error) -> anyhow::Error {
    if e.kind() == std::io::ErrorKind::AlreadyExists {
        anyhow::anyhow!(
            "{}: the file appeared while it was written; choose another output, or add --force to replace it",
            target.display()
        )
    } else {
        io_error(target, "cannot rename the finished file into place", e)
    }
}

/// A one-line error about `path`: what failed, and why in the system's words.
pub(crate) fn io_error(path: &Path, what: &str, e: impl Into<anyhow::Error>) -> anyhow::Error {
    let e: anyhow::Error = e.into();
    let full = e
        .downcast_ref::<std::io::Error>()
        .is_some_and(|e| e.raw_os_error() == Some(28) || e.raw_os_error() == Some(27));
    let fix = if full {
        "; free space (or raise the file-size limit) or write elsewhere"
    } else {
        ""
    };
    anyhow::anyhow!("{}: {what}: {e}{fix}", path.display())
}

/// A new hidden file beside `target`'s name, in its resolved folder (created if missing):
/// `.NAME.XXXXXX.tmp`, created new with the permissions a plain file gets.
fn hidden_temp(target: &Path) -> anyhow::Result<tempfile::NamedTempFile> {
    create_parent(target)?;
    let name = resolved_name(target);
    let dir = name.parent().unwrap_or(Path::new("."));
    let prefix = format!(".{}.", file_name(&name));
    let mut b = tempfile::Builder::new();
    b.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir)
        .map_err(|e| io_error(target, "cannot create a file in its folder", e))
}

/// Syncs the folder holding `path`, so that a rename into it survives a crash.
fn sync_folder(path: &Path) {
    if let Some(dir) = path.parent()
        && let Ok(d) = std::fs::File::open(dir)
    {
        let _ = d.sync_all();
    }
}

/// The last component of `path`, as text.
fn file_name(path: &Path) -> String {
    path.file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned())
}

/// Removes the hidden files a killed writer of `name` left (its lock is held by this process,
/// so no live writer owns them): `.NAME.XXXXXX.tmp`, and `.NAME.tmp-PID` of older versions.
fn remove_orphans(name: &Path) {
    let (Some(dir), stem) = (name.parent(), format!(".{}.", file_name(name))) else {
        return;
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let n = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = n.strip_prefix(&stem) else {
            continue;
        };
        let fresh = rest
            .strip_suffix(".tmp")
            .is_some_and(|r| r.len() == 6 && r.chars().all(|c| c.is_ascii_alphanumeric()));
        let old = rest
            .strip_prefix("tmp-")
            .is_some_and(|r| !r.is_empty() && r.chars().all(|c| c.is_ascii_digit()));
        if (fresh || old) && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// `dir/name` + `suffix`, as a hidden file.
fn sibling(path: &Path, suffix: &str) -> PathBuf {
    path.with_file_name(format!(".{}{suffix}", file_name(path)))
}

/// The name a run file has while it is written, and keeps if the run does not complete:
/// `runs/x.mcap` → `runs/x.partial.mcap`. A target has one partial file.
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

/// The target whose partial file `partial` is named as (`x.partial.mcap` → `x.mcap`; also
/// `x.partial-N.mcap`, as versions before one partial file per target named a resumed one).
pub fn target_of_partial(partial: &Path) -> Option<PathBuf> {
    let name = partial.file_name()?.to_string_lossy().into_owned();
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) if !s.is_empty() => (s.to_string(), Some(e.to_string())),
        _ => (name.clone(), None),
    };
    let try_one = |stem: &str, ext: Option<&str>| -> Option<String> {
        let (base, tag) = stem.rsplit_once('.')?;
        let numbered = tag
            .strip_prefix("partial-")
            .is_some_and(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()));
        (!base.is_empty() && (tag == "partial" || numbered)).then(|| match ext {
            Some(e) => format!("{base}.{e}"),
            None => base.to_string(),
        })
    };
    try_one(&stem, ext.as_deref())
        .or_else(|| try_one(&name, None))
        .map(|t| partial.with_file_name(t))
}

/// Whether `path` is named like a partial run file of `target`.
fn is_partial_of(path: &Path, target: &Path) -> bool {
    target_of_partial(path).is_some_and(|t| resolved_name(&t) == resolved_name(target))
}

/// An exclusive claim on an output's name for as long as it is held: a second gepbot process
/// that would write the same name, with or without `--force`, is refused instead of replacing
/// what this one writes. The claim is an OS lock on an empty hidden file beside the name
/// (`.x.mcap.lock`, opened without following a link), released when the process ends however
/// it ends, and removed when the claim is dropped. Within one process a name is claimed once
/// and shared.
#[derive(Clone, Debug)]
pub struct OutputLock {
    _held: std::sync::Arc<HeldLock>,
}

#[derive(Debug)]
struct HeldLock {
    file: std::fs::File,
    path: PathBuf,
}

/// The names this process holds, by lock file.
static HELD: std::sync::Mutex<Vec<(PathBuf, std::sync::Weak<HeldLock>)>> =
    std::sync::Mutex::new(Vec::new());

impl OutputLock {
    /// Claims the name `target` (creating the folder it goes into), or says that another
    /// process holds it; then removes what killed writers of it left.
    pub fn acquire(target: &Path) -> anyhow::Result<Self> {
        create_parent(target)?;
        let name = resolved_name(target);
        let path = sibling(&name, ".lock");
        let mut held = HELD.lock().unwrap_or_else(|e| e.into_inner());
        held.retain(|(_, w)| w.strong_count() > 0);
        if let Some(l) = held
            .iter()
            .find(|(p, _)| *p == path)
            .and_then(|(_, w)| w.upgrade())
        {
            return Ok(OutputLock { _held: l });
        }
        let file = open_lock(target, &path)?;
        let lock = std::sync::Arc::new(HeldLock { file, path });
        held.push((lock.path.clone(), std::sync::Arc::downgrade(&lock)));
        drop(held);
        remove_orphans(&name);
        Ok(OutputLock { _held: lock })
    }
}

/// Opens and locks the lock file `path` of `target`: never through a link, and only an empty
/// file of one name (what a gepbot lock is), so no other file is ever locked or removed.
fn open_lock(target: &Path, path: &Path) -> anyhow::Result<std::fs::File> {
    let mut options = std::fs::File::options();
    options.create(true).truncate(false).write(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // a pipe planted at the name must not block the open (it is refused below)
        options.custom_flags(libc_o_nofollow() | rustix::fs::OFlags::NONBLOCK.bits() as i32);
    }
    let file = options.open(path).map_err(|e| {
        let there = std::fs::symlink_metadata(path);
        if there.as_ref().is_ok_and(|m| m.is_symlink()) {
            anyhow::anyhow!(
                "{}: a link is where gepbot keeps its lock of {}; remove the link",
                path.display(),
                target.display()
            )
        } else if there.as_ref().is_ok_and(|m| !m.is_file()) {
            anyhow::anyhow!(
                "{}: not a gepbot lock file ({} is there); remove it to write {}",
                path.display(),
                there.as_ref().map_or("something", kind_of),
                target.display()
            )
        } else {
            io_error(path, "cannot create the lock file", e)
        }
    })?;
    let meta = file
        .metadata()
        .map_err(|e| io_error(path, "cannot read the lock file", e))?;
    if !meta.is_file() || meta.len() > 0 || nlink(&meta) > 1 {
        bail!(
            "{}: not a gepbot lock file (it holds data or has other names); remove it to write {}",
            path.display(),
            target.display()
        );
    }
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
        Err(std::fs::TryLockError::Error(e)) => return Err(io_error(path, "cannot lock", e)),
    }
    // the lock file may have been removed by the process that held it just before:
    // then this lock guards nothing, and the output belongs to whoever made a new one
    if !same_open_file(&file, path) {
        return Err(held());
    }
    Ok(file)
}

/// `O_NOFOLLOW`: open fails on a link.
#[cfg(unix)]
fn libc_o_nofollow() -> i32 {
    rustix::fs::OFlags::NOFOLLOW.bits() as i32
}

#[cfg(unix)]
fn nlink(meta: &std::fs::Metadata) -> u64 {
    use std::os::unix::fs::MetadataExt;
    meta.nlink()
}

#[cfg(not(unix))]
fn nlink(_: &std::fs::Metadata) -> u64 {
    1
}

impl Drop for HeldLock {
    fn drop(&mut self) {
        // removed while still held, so no other process can take a lock on a removed file
        if same_open_file(&self.file, &self.path) {
            let _ = std::fs::remove_file(&self.path);
        }
        let _ = self.file.unlock();
    }
}

/// Whether `path` still names the open `file`.
#[cfg(unix)]
fn same_open_file(file: &std::fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::symlink_metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_open_file(_: &std::fs::File, path: &Path) -> bool {
    path.exists()
}

/// Renames `from` to `to`, refusing to replace anything at `to` unless `replace`.
fn rename(from: &Path, to: &Path, replace: bool) -> std::io::Result<()> {
    if replace {
        return std::fs::rename(from, to);
    }
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        match renameat_with(CWD, from, CWD, to, RenameFlags::NOREPLACE) {
            Ok(()) => return Ok(()),
            Err(rustix::io::Errno::INVAL | rustix::io::Errno::NOSYS) => {}
            Err(e) => return Err(e.into()),
        }
    }
    std::fs::hard_link(from, to)?;
    std::fs::remove_file(from)
}

/// Where a run file is written and what becomes of it. It is written as a new hidden file;
/// once it holds every record of the file it continues (at once for a fresh run) it is renamed
/// to the target's one partial file, `x.partial.mcap`, which a killed run leaves readable and
/// resumable; once complete, that is renamed to the target. Both names are claimed by this
/// process all the while.
#[derive(Debug)]
pub struct RunOutput {
    /// The file the user asked for.
    pub target: PathBuf,
    /// The target's partial file.
    pub partial: PathBuf,
    /// A partial file of the same target under an older name that this run resumes and
    /// makes redundant.
    pub supersedes: Option<PathBuf>,
    force: bool,
    /// Whether the partial file is what this run resumes.
    continued: bool,
    /// Whether the partial name may be replaced (`--force`, or it is what this run resumes,
    /// or it holds nothing).
    replace_partial: bool,
    place: std::sync::Mutex<Place>,
    _locks: [OutputLock; 2],
}

/// Where a run file's bytes are seen.
#[derive(Debug)]
enum Place {
    /// Not created yet.
    Nowhere,
    /// Under a hidden name, removed unless published.
    Hidden(tempfile::TempPath, std::fs::File),
    /// Under the partial name.
    Partial(std::fs::File),
    /// Under the target's name.
    Done,
}

impl RunOutput {
    /// Plans the output of `evolve`: claims the target and its partial name, then refuses an
    /// existing target or partial file (unless `force`, or the partial file is what `resume`
    /// continues) and any output that would replace an input.
    pub fn plan(
        target: &Path,
        inputs: &[&Path],
        resume: Option<&Path>,
        force: bool,
    ) -> anyhow::Result<Self> {
        let mut all: Vec<&Path> = inputs.to_vec();
        all.extend(resume);
        check_new(target, &all, force)?;
        let partial = partial_path(target);
        let locks = [OutputLock::acquire(target)?, OutputLock::acquire(&partial)?];
        if let Some(i) = inputs.iter().find(|i| replaces(&partial, i)) {
            bail!(
                "{}: the partial file of {} is also an input ({}); write the output elsewhere",
                partial.display(),
                target.display(),
                i.display()
            );
        }
        let continued = resume.is_some_and(|r| replaces(&partial, r));
        let there = std::fs::symlink_metadata(resolved_name(&partial)).ok();
        if let Some(meta) = &there
            && !meta.is_file()
            && !meta.is_symlink()
        {
            bail!(
                "{}: {} is where the partial file of {} goes; remove it or write elsewhere",
                partial.display(),
                kind_of(meta),
                target.display()
            );
        }
        let empty = there.as_ref().is_some_and(|m| m.is_file()) && crate::holds_nothing(&partial);
        if there.is_some() && !force && !continued && !empty {
            bail!(
                "{}: a partial file of an earlier run of {} exists; continue it with `gepbot evolve --resume {}`, or add --force to discard it",
                partial.display(),
                target.display(),
                crate::shell::path(&partial)
            );
        }
        let supersedes = resume
            .filter(|r| !continued && is_partial_of(r, target))
            .map(Path::to_path_buf);
        Ok(RunOutput {
            target: target.to_path_buf(),
            partial,
            supersedes,
            force,
            continued,
            replace_partial: force || continued || empty,
            place: std::sync::Mutex::new(Place::Nowhere),
            _locks: locks,
        })
    }

    /// Creates the hidden file the run is written to; returns it to write.
    pub fn begin(&self) -> anyhow::Result<std::fs::File> {
        let (file, path) = hidden_temp(&self.partial)?.into_parts();
        let writer = file
            .try_clone()
            .map_err(|e| io_error(&self.partial, "cannot open", e))?;
        *self.place() = Place::Hidden(path, file);
        Ok(writer)
    }

    fn place(&self) -> std::sync::MutexGuard<'_, Place> {
        self.place.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Whether this run continues the partial file (it is what `--resume` gave).
    pub fn continues(&self) -> bool {
        self.continued
    }

    /// Whether the file is seen under the partial name (or the target's) yet.
    pub fn published(&self) -> bool {
        matches!(*self.place(), Place::Partial(_) | Place::Done)
    }

    /// Renames the hidden file to the partial name (what was written reaches the disk first).
    pub fn publish(&self) -> anyhow::Result<()> {
        let mut place = self.place();
        let Place::Hidden(..) = &*place else {
            return Ok(());
        };
        let Place::Hidden(path, file) = std::mem::replace(&mut *place, Place::Nowhere) else {
            unreachable!("matched above")
        };
        file.sync_data()
            .map_err(|e| io_error(&self.partial, "cannot write", e))?;
        place_hidden(path, &self.partial, self.replace_partial)?;
        *place = Place::Partial(file);
        Ok(())
    }

    /// Renames the finished file into place (through the partial name or straight from the
    /// hidden one) and removes the older partial file it continued.
    pub fn complete(&self) -> anyhow::Result<()> {
        let mut place = self.place();
        match std::mem::replace(&mut *place, Place::Done) {
            Place::Hidden(path, file) => {
                file.sync_all()
                    .map_err(|e| io_error(&self.target, "cannot write", e))?;
                place_hidden(path, &self.target, self.force)?;
                // the partial file it continued is all in the finished one
                if self.continued {
                    let _ = std::fs::remove_file(resolved_name(&self.partial));
                }
            }
            Place::Partial(file) => {
                file.sync_all()
                    .map_err(|e| io_error(&self.partial, "cannot write", e))?;
                let from = resolved_name(&self.partial);
                if !same_open_file(&file, &from) {
                    bail!(
                        "{}: replaced by another program while this run wrote it; its results are lost, run again",
                        self.partial.display()
                    );
                }
                rename(&from, &resolved_name(&self.target), self.force).map_err(|e| {
                    placed_error(&self.target, e)
                        .context(format!("{} is kept", self.partial.display()))
                })?;
            }
            other => {
                *place = other;
                return Ok(());
            }
        }
        sync_folder(&resolved_name(&self.target));
        if let Some(old) = &self.supersedes {
            // its every record is in the finished file
            let _ = std::fs::remove_file(resolved_name(old));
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
        let partial_lock = dir.join("sub/.x.partial.mcap.lock");
        assert!(lock_file.exists() && partial_lock.exists());
        drop(first);
        assert!(!lock_file.exists(), "the claim is removed with it");
        // another process's claim (an OS lock on the lock file, as another gepbot takes it)
        // refuses a second writer, even with --force and through another spelling of the path,
        // and so does its claim of the partial name
        for held in [&lock_file, &partial_lock] {
            let other = std::fs::File::create(held).unwrap();
            other.try_lock().unwrap();
            let e = RunOutput::plan(&dir.join("sub/../sub/x.mcap"), &[], None, true).unwrap_err();
            assert!(e.to_string().contains("another gepbot process"), "{e}");
            drop(other);
            std::fs::remove_file(held).unwrap();
        }
        // within one process, a name is claimed once and shared
        let a = OutputLock::acquire(&target).unwrap();
        let b = OutputLock::acquire(&target).unwrap();
        drop(a);
        assert!(lock_file.exists(), "still held by the second");
        drop(b);
        assert!(!lock_file.exists());
        assert!(RunOutput::plan(&target, &[], None, false).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_partial_file_that_holds_nothing_does_not_block_a_fresh_start() {
        use std::io::Write;
        let dir = std::env::temp_dir().join(format!("gepbot-empty-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("x.mcap");
        let partial = partial_path(&target);
        for nothing in [&b""[..], &mcap::MAGIC[..3], mcap::MAGIC] {
            std::fs::write(&partial, nothing).unwrap();
            let plan = RunOutput::plan(&target, &[], None, false).unwrap();
            assert_eq!(plan.partial, partial);
            // replaced once the new run is seen under the partial name
            let mut f = plan.begin().unwrap();
            f.write_all(b"new").unwrap();
            plan.publish().unwrap();
            assert_eq!(std::fs::read(&partial).unwrap(), b"new");
            std::fs::remove_file(&partial).unwrap();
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
    fn a_resumed_partial_file_is_replaced_only_once_the_new_one_is_seen() {
        use std::io::Write;
        let dir = std::env::temp_dir().join(format!("gepbot-files-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("x.mcap");
        let partial = partial_path(&target);
        std::fs::write(&partial, b"old").unwrap();
        assert!(RunOutput::plan(&target, &[], None, false).is_err());
        let plan = RunOutput::plan(&target, &[], Some(&partial), false).unwrap();
        assert_eq!(
            plan.supersedes, None,
            "the partial file is continued in place"
        );
        let mut f = plan.begin().unwrap();
        f.write_all(b"new").unwrap();
        // until published, the old partial file is what a kill leaves
        assert_eq!(std::fs::read(&partial).unwrap(), b"old");
        assert!(!plan.published());
        plan.publish().unwrap();
        assert_eq!(std::fs::read(&partial).unwrap(), b"new");
        plan.complete().unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert!(!partial.exists());
        drop(plan);
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
        assert_eq!(left.len(), 1, "only the target: {left:?}");
        assert!(check_new(&target, &[], false).is_err());
        assert!(check_new(&target, &[], true).is_ok());
        assert!(check_new(&target, &[&target], true).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    #[cfg(unix)]
    fn a_new_file_replaces_a_link_never_what_it_points_to() {
        use std::io::Write;
        let dir = std::env::temp_dir().join(format!("gepbot-newfile-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let victim = dir.join("victim");
        std::fs::write(&victim, b"kept").unwrap();
        let out = dir.join("out.svg");
        std::os::unix::fs::symlink(&victim, &out).unwrap();
        // without force the rename refuses to replace the link
        let mut f = NewFile::create(&out, false).unwrap();
        f.file().write_all(b"chart").unwrap();
        let e = f.commit().unwrap_err().to_string();
        assert!(e.contains("appeared while it was written"), "{e}");
        // with force the link is replaced
        write_new(&out, b"chart", &[], true).unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"kept");
        assert!(std::fs::symlink_metadata(&out).unwrap().is_file());
        // a hard link at the name: replaced, its other name keeps its bytes
        std::fs::remove_file(&out).unwrap();
        std::fs::hard_link(&victim, &out).unwrap();
        write_new(&out, b"chart", &[], true).unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"kept");
        // a hard link to an input is the input
        std::fs::remove_file(&out).unwrap();
        std::fs::hard_link(&victim, &out).unwrap();
        let e = check_new(&out, &[&victim], true).unwrap_err().to_string();
        assert!(e.contains("also an input"), "{e}");
        // a link at the lock name is refused, and nothing is created where it points
        let other = dir.join("other.txt");
        std::os::unix::fs::symlink(dir.join("gone/x"), dir.join(".other.txt.lock")).unwrap();
        let e = write_new(&other, b"x", &[], false).unwrap_err().to_string();
        assert!(e.contains("a link is where gepbot keeps its lock"), "{e}");
        assert!(!dir.join("gone").exists() && !other.exists());
        // no hidden file is left by any of it
        let hidden: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(hidden.is_empty(), "{hidden:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_target_of_a_partial_file_is_its_name_without_partial() {
        assert_eq!(
            target_of_partial(Path::new("runs/x.partial.mcap")),
            Some(PathBuf::from("runs/x.mcap"))
        );
        assert_eq!(
            target_of_partial(Path::new("x.partial-3.mcap")),
            Some(PathBuf::from("x.mcap"))
        );
        assert_eq!(
            target_of_partial(Path::new("x.partial")),
            Some(PathBuf::from("x"))
        );
        assert_eq!(target_of_partial(Path::new("x.mcap")), None);
        assert_eq!(target_of_partial(Path::new(".partial.mcap")), None);
    }
}
