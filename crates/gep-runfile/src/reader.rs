//! The reader of run files: every complete message of a finished or killed file, with a
//! bounded allocation whatever the bytes claim.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::anyhow;

use crate::files::{MAX_RUN_FILE, read_bounded};
use crate::records::{
    BestMessage, ConfigMessage, GenerationMessage, PopulationMessage, PopulationSizes,
    SummaryMessage,
};
use crate::scan::{Damage, each_message};
use crate::topics::{CONFIG as CONFIG_TOPIC, RunTopic};

/// The bytes of the run file `path`: a regular file of at most [`MAX_RUN_FILE`] bytes (a
/// device, a pipe or a folder is refused before it is opened).
pub fn read_run_file(path: &Path) -> anyhow::Result<Vec<u8>> {
    read_bounded(path, MAX_RUN_FILE, "run file")
}

/// One run as read back.
#[derive(Clone, Debug, Default)]
pub struct RunData {
    /// Run index.
    pub run: usize,
    /// Seed.
    pub seed: u64,
    /// Statistics, by generation.
    pub generations: Vec<GenerationMessage>,
    /// Best chromosome, by generation.
    pub best: Vec<BestMessage>,
    /// The final population, if the run finished.
    pub population: Option<PopulationMessage>,
    /// The summary, if the run finished.
    pub summary: Option<SummaryMessage>,
}

/// A run file as read back.
#[derive(Clone, Debug)]
pub struct RunFile {
    /// The config message.
    pub config: ConfigMessage,
    /// The runs, by index.
    pub runs: Vec<RunData>,
    /// Whether the file ended early (a killed process); what was there is kept.
    pub truncated: bool,
    /// The damaged chunks and unreadable bytes skipped (their records are missing).
    pub damaged: Vec<Damage>,
}

impl RunFile {
    /// Reads a gepbot run file; a truncated file yields every complete chunk.
    pub fn read(path: &Path) -> anyhow::Result<RunFile> {
        Self::read_parts(path, true)
    }

    /// Reads a gepbot run file; unless `chromosomes`, without the best chromosome of every
    /// generation and the final population's chromosomes (the tables need neither, and they
    /// are most of a long run's records).
    pub fn read_parts(path: &Path, chromosomes: bool) -> anyhow::Result<RunFile> {
        let buf = read_run_file(path)?;
        Self::parse(&buf, chromosomes).map_err(|e| anyhow!("{}: {e}", path.display()))
    }

    /// Only the header of a run file (its config message, the first one written), without
    /// parsing the records after it.
    pub fn read_config(path: &Path) -> anyhow::Result<ConfigMessage> {
        /// Ends the reading once the header is found.
        #[derive(Debug)]
        struct Found;
        impl std::fmt::Display for Found {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("header found")
            }
        }
        impl std::error::Error for Found {}
        let buf = read_run_file(path)?;
        let mut config: Option<ConfigMessage> = None;
        let read = each_message(&buf, |m| {
            if m.topic != CONFIG_TOPIC {
                return Ok(());
            }
            config =
                Some(serde_json::from_slice(m.data).map_err(|e| {
                    anyhow!("message on {CONFIG_TOPIC} is not valid gepbot JSON: {e}")
                })?);
            Err(anyhow::Error::new(Found))
        });
        match read {
            Err(e) if !e.is::<Found>() => Err(anyhow!("{}: {e}", path.display())),
            _ => config.ok_or_else(|| {
                anyhow!("{}: an MCAP file but not a gepbot run file (no {CONFIG_TOPIC} message); give a file written by `gepbot evolve`", path.display())
            }),
        }
    }

    /// Parses run-file bytes.
    pub fn from_bytes(buf: &[u8]) -> anyhow::Result<RunFile> {
        Self::parse(buf, true)
    }

    /// Parses run-file bytes, the chromosomes only if `chromosomes`.
    fn parse(buf: &[u8], chromosomes: bool) -> anyhow::Result<RunFile> {
        let mut config: Option<ConfigMessage> = None;
        let mut runs: BTreeMap<usize, RunData> = BTreeMap::new();
        let scan = each_message(buf, |m| {
            let topic = m.topic;
            let data = m.data;
            let bad =
                |e: serde_json::Error| anyhow!("message on {topic} is not valid gepbot JSON: {e}");
            if topic == CONFIG_TOPIC {
                config = Some(serde_json::from_slice(data).map_err(bad)?);
                return Ok(());
            }
            let Some((run, kind)) = RunTopic::parse(topic) else {
                return Ok(());
            };
            let entry = runs.entry(run).or_insert_with(|| RunData {
                run,
                ..RunData::default()
            });
            match kind {
                RunTopic::Evolution => {
                    let g: GenerationMessage = serde_json::from_slice(data).map_err(bad)?;
                    entry.seed = g.seed;
                    entry.generations.push(g);
                }
                RunTopic::Best if chromosomes => {
                    entry.best.push(serde_json::from_slice(data).map_err(bad)?)
                }
                RunTopic::Population if chromosomes => {
                    entry.population = Some(serde_json::from_slice(data).map_err(bad)?)
                }
                RunTopic::Population => {
                    let p: PopulationSizes = serde_json::from_slice(data).map_err(bad)?;
                    entry.population = Some(p.into());
                }
                RunTopic::Summary => {
                    entry.summary = Some(serde_json::from_slice(data).map_err(bad)?)
                }
                RunTopic::Best => {}
            }
            Ok(())
        })?;
        let config = config.ok_or_else(|| {
            anyhow!("an MCAP file but not a gepbot run file (no {CONFIG_TOPIC} message); give a file written by `gepbot evolve`")
        })?;
        Ok(RunFile {
            config,
            runs: runs.into_values().collect(),
            truncated: scan.truncated,
            damaged: scan.damaged,
        })
    }

    /// Run `k`.
    pub fn run(&self, k: usize) -> anyhow::Result<&RunData> {
        self.runs.iter().find(|r| r.run == k).ok_or_else(|| {
            let have: Vec<String> = self.runs.iter().map(|r| r.run.to_string()).collect();
            if have.is_empty() {
                anyhow!("--run {k}: the file holds no run with a generation")
            } else {
                anyhow!("--run {k}: the file holds runs {}", have.join(", "))
            }
        })
    }
}

/// Whether a file holds no complete message: a prefix of the MCAP magic, or the magic
/// followed by no complete message (what a run killed before its first record leaves).
pub fn holds_nothing(path: &Path) -> bool {
    let Ok(buf) = read_run_file(path) else {
        return false;
    };
    if buf.len() < mcap::MAGIC.len() {
        return mcap::MAGIC.starts_with(&buf);
    }
    let mut messages = 0usize;
    buf.starts_with(mcap::MAGIC)
        && each_message(&buf, |_| {
            messages += 1;
            Ok(())
        })
        .is_ok()
        && messages == 0
}

/// A message copied out of a run file, verbatim.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OwnedMessage {
    /// The channel's topic.
    pub topic: String,
    /// The channel's schema name.
    pub schema: String,
    /// Log time in nanoseconds.
    pub log_time: u64,
    /// The payload, byte for byte.
    pub data: Vec<u8>,
}

/// The generation and best messages of run `run` up to generation `through`, in file order
/// and byte for byte (what a resumed run copies, so that it equals an uninterrupted one).
pub fn generation_messages(
    path: &Path,
    run: usize,
    through: usize,
) -> anyhow::Result<Vec<OwnedMessage>> {
    /// The generation number of a generation or best message.
    #[derive(serde::Deserialize)]
    struct Generation {
        generation: usize,
    }
    let buf = read_run_file(path)?;
    let topics = [RunTopic::Evolution.of(run), RunTopic::Best.of(run)];
    let mut out = Vec::new();
    each_message(&buf, |m| {
        if topics.iter().any(|t| t == m.topic) {
            let g: Generation = serde_json::from_slice(m.data)
                .map_err(|e| anyhow!("message on {} is not valid gepbot JSON: {e}", m.topic))?;
            if g.generation <= through {
                out.push(OwnedMessage {
                    topic: m.topic.to_string(),
                    schema: m.schema.to_string(),
                    log_time: m.log_time,
                    data: m.data.to_vec(),
                });
            }
        }
        Ok(())
    })
    .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    Ok(out)
}
