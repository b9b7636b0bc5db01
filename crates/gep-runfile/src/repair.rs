//! Repair: every complete message of a run file (typically the partial file of a killed run,
//! which has no footer) rewritten as a finished MCAP file with its summary, chunk indexes and
//! statistics, so that every MCAP reader opens it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::anyhow;

use crate::files;
use crate::reader::RunFile;
use crate::scan::{Damage, each_message};
use crate::topics::CONFIG;
use crate::writer::{RunWriter, Sink};

/// What a repair kept.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Repaired {
    /// Messages written, the config message included.
    pub messages: usize,
    /// Whether the input ended early (a killed run).
    pub truncated: bool,
    /// The damaged chunks and unreadable bytes left out (the intact chunks after them are kept).
    pub dropped: Vec<Damage>,
    /// Messages left out because their channel was declared in a damaged chunk.
    pub orphans: usize,
    /// Runs that reached their summary.
    pub finished: usize,
    /// Runs the file was started with.
    pub runs: usize,
}

/// `x.partial.mcap` → `x.repaired.mcap`; `x.mcap` → `x.repaired.mcap`.
pub fn repaired_path(file: &Path) -> PathBuf {
    let stem = file
        .file_stem()
        .map_or("run".into(), |s| s.to_string_lossy().into_owned());
    let stem = stem
        .strip_suffix(".partial")
        .or_else(|| stem.rsplit_once(".partial-").map(|(s, _)| s))
        .unwrap_or(&stem)
        .to_string();
    file.with_file_name(format!("{stem}.repaired.mcap"))
}

/// Repairs `input` into `out` (refused if it exists, unless `force`), written beside it and
/// renamed into place once complete.
pub fn repair(input: &Path, out: &Path, force: bool) -> anyhow::Result<Repaired> {
    let claimed = files::Claimed::new(out, &[input], force)?;
    let buf = crate::reader::read_run_file(input)?;
    let file = RunFile::from_bytes(&buf).map_err(|e| anyhow!("{}: {e}", input.display()))?;
    let (messages, scan) = copy(&buf, &claimed.temp, &file)?;
    claimed.complete()?;
    Ok(Repaired {
        messages,
        truncated: scan.truncated,
        dropped: scan.damaged,
        orphans: scan.orphans,
        finished: file.runs.iter().filter(|r| r.summary.is_some()).count(),
        runs: file.config.seeds.len(),
    })
}

/// Copies every complete message but the config message (which `RunWriter` writes first).
fn copy(buf: &[u8], temp: &Path, file: &RunFile) -> anyhow::Result<(usize, crate::scan::Scan)> {
    let mut w = RunWriter::create(temp, &file.config)?;
    for a in &file.attachments {
        w.attach_file(&a.name, &a.media_type, &a.data)?;
    }
    let mut n = 1;
    let scan = each_message(buf, |m| {
        if m.topic == CONFIG {
            return Ok(());
        }
        w.raw(m.topic, m.schema, m.log_time, m.data.to_vec())?;
        n += 1;
        Ok(())
    })?;
    let mut meta = BTreeMap::new();
    meta.insert("repaired".to_string(), "true".to_string());
    meta.insert("ended_early".to_string(), scan.truncated.to_string());
    if !scan.damaged.is_empty() {
        let dropped: Vec<String> = scan.damaged.iter().map(ToString::to_string).collect();
        meta.insert("dropped".to_string(), dropped.join("; "));
    }
    w.finish_with(meta)?;
    Ok((n, scan))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repaired_names_drop_partial() {
        assert_eq!(
            repaired_path(Path::new("runs/x.partial.mcap")),
            Path::new("runs/x.repaired.mcap")
        );
        assert_eq!(
            repaired_path(Path::new("x.partial-2.mcap")),
            Path::new("x.repaired.mcap")
        );
        assert_eq!(
            repaired_path(Path::new("a/x.mcap")),
            Path::new("a/x.repaired.mcap")
        );
    }
}
