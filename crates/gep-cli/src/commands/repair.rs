//! `gepbot repair`: rewrites every complete message of a run file (typically the partial file
//! of a killed run, which has no footer) as a finished MCAP file with its summary, chunk
//! indexes and statistics, so that every MCAP reader opens it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};

use crate::cli::RepairArgs;
use crate::files;
use crate::record::{CONFIG_TOPIC, ConfigMessage, RunFile, RunWriter, Sink, each_message};

/// `x.partial.mcap` → `x.repaired.mcap`; `x.mcap` → `x.repaired.mcap`.
fn default_out(file: &Path) -> PathBuf {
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

/// Runs the command.
pub fn run(a: RepairArgs) -> anyhow::Result<()> {
    let out = a.out.clone().unwrap_or_else(|| default_out(&a.file));
    files::check_new(&out, &[&a.file], a.force)?;
    let buf = std::fs::read(&a.file)
        .with_context(|| format!("{}: cannot read the run file", a.file.display()))?;
    let file = RunFile::from_bytes(&buf).map_err(|e| anyhow!("{}: {e}", a.file.display()))?;
    let temp = files::partial_path(&out);
    let (messages, truncated) = copy(&buf, &temp, &file.config)?;
    files::rename_into_place(&temp, &out)?;
    let finished = file.runs.iter().filter(|r| r.summary.is_some()).count();
    println!(
        "{} → {}: {messages} messages kept{}, {finished} of {} run(s) finished",
        a.file.display(),
        out.display(),
        if truncated {
            " (the file ended early)"
        } else {
            ""
        },
        file.config.seeds.len()
    );
    Ok(())
}

/// Copies every complete message but the config message (which `RunWriter` writes first).
fn copy(buf: &[u8], temp: &Path, config: &ConfigMessage) -> anyhow::Result<(usize, bool)> {
    let mut w = RunWriter::create(temp, config)?;
    let mut n = 1;
    let truncated = each_message(buf, |m| {
        if m.topic == CONFIG_TOPIC {
            return Ok(());
        }
        w.raw(m.topic, m.schema, m.log_time, m.data.to_vec())?;
        n += 1;
        Ok(())
    })?;
    let mut meta = BTreeMap::new();
    meta.insert("repaired".to_string(), "true".to_string());
    meta.insert("ended_early".to_string(), truncated.to_string());
    w.finish_with(meta)?;
    Ok((n, truncated))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repaired_names_drop_partial() {
        assert_eq!(
            default_out(Path::new("runs/x.partial.mcap")),
            Path::new("runs/x.repaired.mcap")
        );
        assert_eq!(
            default_out(Path::new("x.partial-2.mcap")),
            Path::new("x.repaired.mcap")
        );
        assert_eq!(
            default_out(Path::new("a/x.mcap")),
            Path::new("a/x.repaired.mcap")
        );
    }
}
