//! The reader of run files: the typed records of a finished, killed or damaged file (a run
//! with a missing generation cut there), kept whole, without chromosomes, or verbatim.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::anyhow;

use gep_core::Chromosome;

use crate::files::{MAX_RUN_FILE, read_bounded};
use crate::records::{
    BestMessage, ConfigMessage, GenerationMessage, PartnersMessage, PopulationMessage,
    PopulationSizes, SummaryMessage, TeamMessage,
};
use crate::scan::{Damage, Message, each_message};
use crate::topics::{CONFIG as CONFIG_TOPIC, RunTopic, TeamTopic};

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
    /// Its generation and best messages byte for byte, with their generation (only when read
    /// with [`RunFile::read_verbatim`]: what a resumed run copies).
    pub verbatim: Vec<(usize, OwnedMessage)>,
}

impl RunData {
    /// Cuts the run at its first missing generation (a damaged chunk): the generations after
    /// the gap, its last population and its summary no longer describe one run. Whether it
    /// was cut.
    fn cut_at_gap(&mut self) -> bool {
        let gap = |gens: &mut dyn Iterator<Item = usize>| gens.enumerate().find(|(i, g)| i != g);
        let a = gap(&mut self.generations.iter().map(|g| g.generation)).map(|(i, _)| i);
        let b = gap(&mut self.best.iter().map(|b| b.generation)).map(|(i, _)| i);
        let Some(at) = a.into_iter().chain(b).min() else {
            return false;
        };
        self.generations.retain(|g| g.generation < at);
        self.best.retain(|b| b.generation < at);
        self.verbatim.retain(|(g, _)| *g < at);
        self.population = None;
        self.summary = None;
        true
    }
}

/// One co-evolved team-run as read back (its roles are runs of their own).
#[derive(Clone, Debug, Default)]
pub struct TeamData {
    /// Team-run index.
    pub team: usize,
    /// The partners of every generation.
    pub partners: Vec<PartnersMessage>,
    /// The team it ended with, if it finished.
    pub summary: Option<TeamMessage>,
    /// Its partners messages byte for byte, with their generation (only when read with
    /// [`RunFile::read_verbatim`]).
    pub verbatim: Vec<(usize, OwnedMessage)>,
}

impl TeamData {
    /// The partners of generation `g`.
    pub fn partners_at(&self, g: usize) -> Option<&PartnersMessage> {
        self.partners.iter().find(|p| p.generation == g)
    }

    /// The team `member` was scored in as role `role` at generation `g`: that generation's
    /// partners with `member` in its role (`None` when the generation's partners are not in
    /// the file).
    pub fn scored_team(
        &self,
        g: usize,
        role: usize,
        member: &Chromosome,
    ) -> Option<Vec<Chromosome>> {
        let mut team = self.partners_at(g)?.chromosomes.clone();
        if let Some(m) = team.get_mut(role) {
            *m = member.clone();
        }
        Some(team)
    }

    /// Cuts the team-run at its first missing generation, as [`RunData`]'s runs are.
    fn cut_at_gap(&mut self) {
        let at = (self.partners.iter().enumerate())
            .find(|(i, p)| *i != p.generation)
            .map(|(i, _)| i);
        if let Some(at) = at {
            self.partners.retain(|p| p.generation < at);
            self.verbatim.retain(|(g, _)| *g < at);
            self.summary = None;
        }
    }
}

/// A run file as read back.
#[derive(Clone, Debug)]
pub struct RunFile {
    /// The config message.
    pub config: ConfigMessage,
    /// The runs, by index.
    pub runs: Vec<RunData>,
    /// The co-evolved team-runs, by index (none in other files).
    pub teams: Vec<TeamData>,
    /// Whether the file ended early (a killed process); what was there is kept.
    pub truncated: bool,
    /// The damaged chunks and unreadable bytes skipped (their records are missing).
    pub damaged: Vec<Damage>,
    /// The files attached beside the config ([`crate::RunWriter::attach_file`]: the sample
    /// tables the run read), in file order; none in most files. The `config.toml`
    /// attachment, which is the config message's text, is not among them.
    pub attachments: Vec<Attached>,
}

/// A file attached to a run file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Attached {
    /// Its name (a sample table's: the path the recorded config gives).
    pub name: String,
    /// Its media type.
    pub media_type: String,
    /// Its bytes.
    pub data: Vec<u8>,
}

impl RunFile {
    /// The attachment named `name`, if the file holds it.
    pub fn attachment(&self, name: &str) -> Option<&Attached> {
        self.attachments.iter().find(|a| a.name == name)
    }
}

/// The attachments of run-file bytes but `config.toml`, read from the records outside the
/// chunks (which are skipped, not decompressed). The reading stops at the first bytes that
/// are not a whole record (damage, or the end of a killed file); an attachment whose CRC
/// does not check out is left out.
fn attachments(buf: &[u8]) -> Vec<Attached> {
    const ATTACHMENT: u8 = 0x09;
    const DATA_END: u8 = 0x0f;
    let mut out = Vec::new();
    let mut pos = mcap::MAGIC.len();
    while let Some(head) = buf.get(pos..pos + 9) {
        let len = u64::from_le_bytes(head[1..9].try_into().unwrap_or([0xff; 8]));
        let Some(end) = usize::try_from(len)
            .ok()
            .and_then(|l| (pos + 9).checked_add(l))
            .filter(|&e| e <= buf.len())
        else {
            break;
        };
        match head[0] {
            DATA_END => break,
            ATTACHMENT => {
                if let Ok(mcap::records::Record::Attachment { header, data, .. }) =
                    mcap::parse_record(ATTACHMENT, &buf[pos + 9..end])
                    && header.name != "config.toml"
                {
                    out.push(Attached {
                        name: header.name,
                        media_type: header.media_type,
                        data: data.into_owned(),
                    });
                }
            }
            _ => {}
        }
        pos = end;
    }
    out
}

impl RunFile {
    /// Reads a gepbot run file; a killed file yields every complete chunk, a damaged one every
    /// chunk that checks out (the damage listed in [`RunFile::damaged`]).
    pub fn read(path: &Path) -> anyhow::Result<RunFile> {
        Self::read_parts(path, true)
    }

    /// Reads a gepbot run file; unless `chromosomes`, without the best chromosome of every
    /// generation and the final population's chromosomes (the tables need neither, and they
    /// are most of a long run's records).
    pub fn read_parts(path: &Path, chromosomes: bool) -> anyhow::Result<RunFile> {
        let buf = read_run_file(path)?;
        Self::parse(&buf, Parts::of(chromosomes)).map_err(|e| anyhow!("{}: {e}", path.display()))
    }

    /// Reads a gepbot run file whole, each run's generation and best messages kept byte for
    /// byte too (in [`RunData::verbatim`]), for a resumed run to copy.
    pub fn read_verbatim(path: &Path) -> anyhow::Result<RunFile> {
        let buf = read_run_file(path)?;
        let parts = Parts {
            chromosomes: true,
            verbatim: true,
        };
        Self::parse(&buf, parts).map_err(|e| anyhow!("{}: {e}", path.display()))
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
        Self::parse(buf, Parts::of(true))
    }

    /// Parses run-file bytes, keeping the parts asked for; a run with a missing generation
    /// (a damaged chunk) is cut there.
    fn parse(buf: &[u8], parts: Parts) -> anyhow::Result<RunFile> {
        let Parts {
            chromosomes,
            verbatim,
        } = parts;
        let mut config: Option<ConfigMessage> = None;
        let mut runs: BTreeMap<usize, RunData> = BTreeMap::new();
        let mut teams: BTreeMap<usize, TeamData> = BTreeMap::new();
        let scan = each_message(buf, |m| {
            let topic = m.topic;
            let data = m.data;
            let bad =
                |e: serde_json::Error| anyhow!("message on {topic} is not valid gepbot JSON: {e}");
            if topic == CONFIG_TOPIC {
                config = Some(serde_json::from_slice(data).map_err(bad)?);
                return Ok(());
            }
            if let Some((team, kind)) = TeamTopic::parse(topic) {
                let entry = teams.entry(team).or_insert_with(|| TeamData {
                    team,
                    ..TeamData::default()
                });
                match kind {
                    TeamTopic::Partners => {
                        let p: PartnersMessage = serde_json::from_slice(data).map_err(bad)?;
                        if verbatim {
                            entry.verbatim.push((p.generation, OwnedMessage::of(m)));
                        }
                        entry.partners.push(p);
                    }
                    TeamTopic::Summary => {
                        entry.summary = Some(serde_json::from_slice(data).map_err(bad)?)
                    }
                }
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
                    if verbatim {
                        entry.verbatim.push((g.generation, OwnedMessage::of(m)));
                    }
                    entry.generations.push(g);
                }
                RunTopic::Best if chromosomes => {
                    let b: BestMessage = serde_json::from_slice(data).map_err(bad)?;
                    if verbatim {
                        entry.verbatim.push((b.generation, OwnedMessage::of(m)));
                    }
                    entry.best.push(b);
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
        for r in runs.values_mut() {
            r.cut_at_gap();
        }
        for t in teams.values_mut() {
            t.cut_at_gap();
        }
        Ok(RunFile {
            config,
            runs: runs.into_values().collect(),
            teams: teams.into_values().collect(),
            truncated: scan.truncated,
            damaged: scan.damaged,
            attachments: attachments(buf),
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

/// What of a run file to keep in memory.
#[derive(Clone, Copy)]
struct Parts {
    /// The chromosomes (every generation's best, the last population).
    chromosomes: bool,
    /// The generation and best messages byte for byte.
    verbatim: bool,
}

impl Parts {
    fn of(chromosomes: bool) -> Self {
        Parts {
            chromosomes,
            verbatim: false,
        }
    }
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

impl OwnedMessage {
    /// A copy of `m`.
    pub fn of(m: &Message) -> Self {
        OwnedMessage {
            topic: m.topic.to_string(),
            schema: m.schema.to_string(),
            log_time: m.log_time,
            data: m.data.to_vec(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::records::Time;
    use crate::{RunWriter, Sink};

    fn header() -> ConfigMessage {
        ConfigMessage {
            timestamp: Time::default(),
            config: "runs = 1\n".into(),
            name: "attached".into(),
            version: "0".into(),
            seeds: vec![(0, 11)],
            started_unix: 1_700_000_000,
        }
    }

    /// A run file with `table` attached after the header and two chunks of messages; the
    /// length of the file after the attachment.
    fn write(path: &Path, table: &[u8], finish: bool) -> u64 {
        let mut w = RunWriter::create(path, &header()).unwrap();
        w.attach_file("/t/wall.sample", "text/x-sample", table)
            .unwrap();
        let after = std::fs::metadata(path).unwrap().len();
        for g in 0..2 {
            w.raw("/run0/other", "x", g, b"{}".to_vec()).unwrap();
            w.flush().unwrap();
        }
        if finish {
            w.finish(0, false).unwrap();
        } else {
            // a kill: the writer never closes the file
            std::mem::forget(w);
        }
        after
    }

    #[test]
    fn an_attached_file_reads_back_from_a_finished_killed_or_repaired_file() {
        let dir = std::env::temp_dir().join(format!("gep-runfile-attach-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let table = b"1 2 3\n4 5 6\n".as_slice();
        let want = vec![Attached {
            name: "/t/wall.sample".into(),
            media_type: "text/x-sample".into(),
            data: table.to_vec(),
        }];
        let whole = dir.join("whole.mcap");
        write(&whole, table, true);
        let f = RunFile::read(&whole).unwrap();
        assert_eq!(f.attachments, want);
        assert_eq!(f.attachment("/t/wall.sample").unwrap().data, table);
        assert!(f.attachment("config.toml").is_none());
        // the official reader sees it in the summary too
        let buf = std::fs::read(&whole).unwrap();
        let summary = mcap::Summary::read(&buf).unwrap().unwrap();
        let names: Vec<&str> = (summary.attachment_indexes.iter())
            .map(|a| a.name.as_str())
            .collect();
        assert_eq!(names, ["config.toml", "/t/wall.sample"]);
        // a killed file (no summary, its end cut) keeps it
        let killed = dir.join("killed.mcap");
        let after = write(&killed, table, false);
        let f = RunFile::read(&killed).unwrap();
        assert!(f.truncated);
        assert_eq!(f.attachments, want);
        let cut = std::fs::read(&killed).unwrap()[..after as usize + 5].to_vec();
        assert_eq!(RunFile::from_bytes(&cut).unwrap().attachments, want);
        // a repair carries it over
        let repaired = dir.join("repaired.mcap");
        crate::repair::repair(&killed, &repaired, false).unwrap();
        assert_eq!(RunFile::read(&repaired).unwrap().attachments, want);
        // a flipped bit in its bytes fails its CRC: it is left out
        let mut bad = buf.clone();
        let at = (bad.windows(table.len())).position(|w| w == table).unwrap();
        bad[at] ^= 1;
        assert!(RunFile::from_bytes(&bad).unwrap().attachments.is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
