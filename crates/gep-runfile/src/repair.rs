//! Repair: what the reader uses of a run file (typically the partial file of a killed run,
//! which has no footer, or a damaged one) rewritten as a finished MCAP file with its summary,
//! chunk indexes and statistics, so that every MCAP reader opens it. A run the reader cuts
//! at damage is cut there in the repaired file too (its later generations and its end left
//! out), and the file records what was dropped and cut ([`RepairRecord`]).

use std::path::{Path, PathBuf};

use anyhow::anyhow;
use serde::Deserialize;

use crate::files;
use crate::reader::RunFile;
pub use crate::repair_record::RepairRecord;
use crate::scan::{Cut, Damage, Message, each_message};
use crate::topics::{CONFIG, RunTopic, TeamTopic};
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
    /// Runs that reached their summary (a run cut at damage did not).
    pub finished: usize,
    /// Runs the file was started with.
    pub runs: usize,
    /// The runs cut at damage, by run index: each holds only the generations before its cut.
    pub cut: Vec<(usize, Cut)>,
    /// Bytes after the end of the finished input, ignored.
    pub trailing: u64,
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
    files::check_new(out, &[input], force)?;
    let new = files::NewFile::create(out, force)?;
    let buf = crate::reader::read_run_file(input)?;
    let file = RunFile::from_bytes(&buf).map_err(|e| anyhow!("{}: {e}", input.display()))?;
    let (messages, scan) = copy(&buf, new, &file)?;
    Ok(Repaired {
        messages,
        truncated: scan.truncated,
        dropped: scan.damaged,
        orphans: scan.orphans,
        finished: file.runs.iter().filter(|r| r.summary.is_some()).count(),
        runs: file.config.seeds.len(),
        cut: cuts(&file),
        trailing: scan.trailing,
    })
}

/// The runs of `file` cut at damage (in it, or in the file it was repaired from).
fn cuts(file: &RunFile) -> Vec<(usize, Cut)> {
    (file.runs.iter())
        .filter_map(|r| Some((r.run, r.cut.clone()?)))
        .collect()
}

/// The generation of a generation, best or partners message.
#[derive(Deserialize)]
struct Generation {
    generation: usize,
}

/// Whether `m` is a message the reader uses of `file`: every message of a run that is not
/// cut; of a cut run, its generations before the cut (not its end or replay); of a
/// co-evolved team-run, the partners the reader keeps, and its end only if the reader
/// keeps the team it ended with.
fn kept(file: &RunFile, m: &Message) -> bool {
    let generation = || {
        serde_json::from_slice::<Generation>(m.data)
            .ok()
            .map(|g| g.generation)
    };
    if let Some((k, kind)) = RunTopic::parse(m.topic) {
        let Some(r) = file.runs.iter().find(|r| r.run == k) else {
            return false;
        };
        return match (&r.cut, kind) {
            (None, _) => true,
            (Some(c), RunTopic::Evolution | RunTopic::Best) => {
                generation().is_some_and(|g| g < c.generation)
            }
            (Some(_), _) => false,
        };
    }
    if let Some((k, kind)) = TeamTopic::parse(m.topic) {
        let Some(t) = file.teams.iter().find(|t| t.team == k) else {
            return false;
        };
        return match kind {
            TeamTopic::Partners => generation().is_some_and(|g| g < t.partners.len()),
            TeamTopic::Summary => t.summary.is_some(),
        };
    }
    // a replay's scene, under `/run<k>/` or `/team<k>/`: kept with the run's (team's) end
    let owner = |prefix: &str| -> Option<usize> {
        let rest = m.topic.strip_prefix(prefix)?;
        rest.split_once('/')?.0.parse().ok()
    };
    if let Some(k) = owner("/run") {
        return file.runs.iter().any(|r| r.run == k && r.cut.is_none());
    }
    if let Some(k) = owner("/team") {
        return file
            .teams
            .iter()
            .any(|t| t.team == k && t.summary.is_some());
    }
    true
}

/// Copies every complete message the reader uses but the config message (which `RunWriter`
/// writes first), then records what was dropped and cut.
fn copy(
    buf: &[u8],
    new: files::NewFile,
    file: &RunFile,
) -> anyhow::Result<(usize, crate::scan::Scan)> {
    let mut w = RunWriter::create_new(new, &file.config)?;
    for a in &file.attachments {
        w.attach_file(&a.name, &a.media_type, &a.data)?;
    }
    let mut n = 1;
    let scan = each_message(buf, |m| {
        if m.topic == CONFIG || !kept(file, m) {
            return Ok(());
        }
        w.raw(m.topic, m.schema, m.log_time, m.data.to_vec())?;
        n += 1;
        Ok(())
    })?;
    let record = RepairRecord {
        ended_early: scan.truncated,
        dropped: scan.damaged.clone(),
        cut: cuts(file),
        trailing: scan.trailing,
    };
    w.finish_with(record.to_metadata()?)?;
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
