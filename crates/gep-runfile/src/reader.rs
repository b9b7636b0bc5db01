//! The reader of run files: the typed records of a finished, killed or damaged file (a run
//! with a missing generation, or whose end does not close its last generation, cut there),
//! kept whole, without chromosomes, or verbatim. A file whose config message was damaged
//! gets its config from the metadata and attachment the writer puts before it.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::anyhow;

use gep_core::Chromosome;

use crate::files::{MAX_RUN_FILE, read_bounded};
use crate::records::{
    BestMessage, ConfigMessage, GenerationMessage, PartnersMessage, PopulationMessage,
    PopulationSizes, SummaryMessage, TeamMessage, Time,
};
use crate::repair_record::RepairRecord;
use crate::scan::{Cut, Damage, Item, Message, each_item, each_message};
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
    /// Where damage cut it (in this file, or in the file this one was repaired from): it
    /// holds generations `0..cut.generation` and no end (last population, summary, replay).
    pub cut: Option<Cut>,
}

impl RunData {
    /// Why this run of the file `f` is incomplete, if it is: it ends early (killed, stopped
    /// by a signal, or cut at damage, then saying where), or it was cut before its first
    /// generation.
    pub fn incomplete_note(&self, f: &Path) -> Option<String> {
        let reached = self.generations.last().map_or(0, |g| g.generation + 1);
        let cut = self
            .cut
            .as_ref()
            .map_or(String::new(), |c| format!(" ({c})"));
        if self.generations.is_empty() {
            return self
                .cut
                .is_some()
                .then(|| format!("{}: run {} has no generation{cut}", f.display(), self.run));
        }
        let stopped = self.summary.as_ref().is_none_or(|s| s.interrupted);
        stopped.then(|| {
            format!(
                "{}: run {} ends early, after {reached} generation(s){cut}",
                f.display(),
                self.run
            )
        })
    }
}

/// Where the messages of one run stand in the file, to tell which damage cut it.
#[derive(Default)]
struct Offsets {
    /// Each generation and best message's generation and offset.
    generations: Vec<(usize, u64)>,
    /// The offsets of its last population and summary.
    end: Vec<u64>,
    /// The offset of its first message.
    first: Option<u64>,
}

impl Offsets {
    /// Notes a message at `offset`: of `generation`, or of the run's end.
    fn note(&mut self, generation: Option<usize>, offset: u64) {
        self.first.get_or_insert(offset);
        match generation {
            Some(g) => self.generations.push((g, offset)),
            None => self.end.push(offset),
        }
    }

    /// The damaged part that cut the run at generation `at`: the first after what is kept,
    /// preferably before the first message dropped; before the run's first message when
    /// nothing is kept.
    fn damage(&self, at: usize, damaged: &[Damage]) -> Option<u64> {
        let kept = (self.generations.iter())
            .filter(|(g, _)| *g < at)
            .map(|(_, o)| *o)
            .max();
        let Some(kept) = kept else {
            let first = self.first?;
            return damaged
                .iter()
                .rev()
                .find(|d| d.offset < first)
                .map(|d| d.offset);
        };
        let dropped = (self.generations.iter())
            .filter(|(g, _)| *g >= at)
            .map(|(_, o)| *o)
            .chain(self.end.iter().copied())
            .filter(|&o| o > kept)
            .min();
        let after = |d: &&Damage| d.offset > kept;
        (damaged.iter().filter(after))
            .find(|d| dropped.is_none_or(|o| d.offset < o))
            .or_else(|| damaged.iter().find(after))
            .map(|d| d.offset)
    }
}

impl RunData {
    /// Cuts the run where what it holds stops describing one run: at its first missing
    /// generation (a damaged chunk), or after its last generation when its last population
    /// and summary do not both close that generation (a chunk of its last generation or of
    /// its end was damaged). The generation it was cut at.
    fn cut_where_broken(&mut self) -> Option<usize> {
        let gap = |gens: &mut dyn Iterator<Item = usize>| gens.enumerate().find(|(i, g)| i != g);
        let a = gap(&mut self.generations.iter().map(|g| g.generation)).map(|(i, _)| i);
        let b = gap(&mut self.best.iter().map(|b| b.generation)).map(|(i, _)| i);
        let reached = self.generations.len();
        let at = a.into_iter().chain(b).min().or_else(|| {
            let closed = match (&self.population, &self.summary) {
                (None, None) => return None,
                (Some(p), Some(s)) => s.generations == reached && p.generation + 1 == reached,
                _ => false,
            };
            (!closed).then_some(reached)
        })?;
        self.generations.retain(|g| g.generation < at);
        self.best.retain(|b| b.generation < at);
        self.verbatim.retain(|(g, _)| *g < at);
        self.population = None;
        self.summary = None;
        Some(at)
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

    /// Cuts the team-run at its first missing generation, as [`RunData`]'s runs are; the
    /// team it ended with is dropped unless it closes the last generation kept and every
    /// role's run is whole.
    fn cut_where_broken(&mut self, runs: &BTreeMap<usize, RunData>) {
        let at = (self.partners.iter().enumerate())
            .find(|(i, p)| *i != p.generation)
            .map(|(i, _)| i);
        if let Some(at) = at {
            self.partners.retain(|p| p.generation < at);
            self.verbatim.retain(|(g, _)| *g < at);
            self.summary = None;
        }
        let whole = |t: &TeamMessage| {
            t.generation + 1 == self.partners.len()
                && (t.roles.iter()).all(|r| runs.get(r).is_some_and(|r| r.summary.is_some()))
        };
        if self.summary.as_ref().is_some_and(|t| !whole(t)) {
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
    /// Bytes after the end of the finished file, ignored.
    pub trailing: u64,
    /// What the repair that wrote this file dropped and cut, if it was written by
    /// `gepbot repair`.
    pub repaired: Option<RepairRecord>,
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
        let mut header = Header::default();
        let read = each_item(&buf, |item| {
            let m = match item {
                Item::Message(m) if m.topic == CONFIG_TOPIC => m,
                Item::Message(_) => return Ok(()),
                other => {
                    header.note(other);
                    return Ok(());
                }
            };
            config =
                Some(serde_json::from_slice(m.data).map_err(|e| {
                    anyhow!("message on {CONFIG_TOPIC} is not valid gepbot JSON: {e}")
                })?);
            Err(anyhow::Error::new(Found))
        });
        match read {
            Err(e) if !e.is::<Found>() => Err(anyhow!("{}: {e}", path.display())),
            _ => (config.or_else(|| header.config()))
                .ok_or_else(|| anyhow!("{}: {}", path.display(), not_a_run_file())),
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
        let mut header = Header::default();
        let mut runs: BTreeMap<usize, RunData> = BTreeMap::new();
        let mut offsets: BTreeMap<usize, Offsets> = BTreeMap::new();
        let mut teams: BTreeMap<usize, TeamData> = BTreeMap::new();
        let scan = each_item(buf, |item| {
            let m = match item {
                Item::Message(m) => m,
                other => {
                    header.note(other);
                    return Ok(());
                }
            };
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
            let at = offsets.entry(run).or_default();
            match kind {
                RunTopic::Evolution => {
                    let g: GenerationMessage = serde_json::from_slice(data).map_err(bad)?;
                    entry.seed = g.seed;
                    at.note(Some(g.generation), m.offset);
                    if verbatim {
                        entry.verbatim.push((g.generation, OwnedMessage::of(m)));
                    }
                    entry.generations.push(g);
                }
                RunTopic::Best if chromosomes => {
                    let b: BestMessage = serde_json::from_slice(data).map_err(bad)?;
                    at.note(Some(b.generation), m.offset);
                    if verbatim {
                        entry.verbatim.push((b.generation, OwnedMessage::of(m)));
                    }
                    entry.best.push(b);
                }
                RunTopic::Population if chromosomes => {
                    at.note(None, m.offset);
                    entry.population = Some(serde_json::from_slice(data).map_err(bad)?)
                }
                RunTopic::Population => {
                    at.note(None, m.offset);
                    let p: PopulationSizes = serde_json::from_slice(data).map_err(bad)?;
                    entry.population = Some(p.into());
                }
                RunTopic::Summary => {
                    at.note(None, m.offset);
                    entry.summary = Some(serde_json::from_slice(data).map_err(bad)?)
                }
                RunTopic::Best => {}
            }
            Ok(())
        })?;
        let repaired = header.end.as_ref().and_then(RepairRecord::from_metadata);
        let config =
            (config.or_else(|| header.config())).ok_or_else(|| anyhow!(not_a_run_file()))?;
        for (k, r) in runs.iter_mut() {
            let Some(at) = r.cut_where_broken() else {
                continue;
            };
            let offsets = offsets.get(k);
            r.cut = Some(Cut {
                generation: at,
                damage: offsets.and_then(|o| o.damage(at, &scan.damaged)),
                repaired: false,
            });
        }
        // a run without an end, with damage after the last of it: its end was in that damage
        for (k, r) in runs.iter_mut() {
            let unended = r.cut.is_none() && r.population.is_none() && r.summary.is_none();
            let at = r.generations.len();
            let damage = offsets.get(k).and_then(|o| o.damage(at, &scan.damaged));
            if unended && at > 0 && damage.is_some() {
                r.cut = Some(Cut {
                    generation: at,
                    damage,
                    repaired: false,
                });
            }
        }
        for (k, cut) in repaired.iter().flat_map(|r| &r.cut) {
            let r = runs.entry(*k).or_insert_with(|| RunData {
                run: *k,
                ..RunData::default()
            });
            r.cut.get_or_insert_with(|| Cut {
                repaired: true,
                ..cut.clone()
            });
        }
        for t in teams.values_mut() {
            t.cut_where_broken(&runs);
        }
        Ok(RunFile {
            config,
            runs: runs.into_values().collect(),
            teams: teams.into_values().collect(),
            truncated: scan.truncated,
            damaged: scan.damaged,
            trailing: scan.trailing,
            repaired,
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

/// Why bytes that are MCAP are not read as a run file.
fn not_a_run_file() -> String {
    format!(
        "an MCAP file but not a gepbot run file (no {CONFIG_TOPIC} message, nor the config in its metadata and attachment); give a file written by `gepbot evolve`"
    )
}

/// The records the writer puts before the config message (`RunWriter::create`): the
/// metadata `gepbot` (config, name, version, seeds, start) and the attachment `config.toml`;
/// and the end metadata `gepbot_end`.
#[derive(Default)]
struct Header {
    /// The keys of the metadata `gepbot`.
    start: Option<BTreeMap<String, String>>,
    /// The text of the attachment `config.toml` (its CRC checked).
    config: Option<String>,
    /// The keys of the metadata `gepbot_end`.
    end: Option<BTreeMap<String, String>>,
}

impl Header {
    /// Keeps `item` if it is one of the header's records.
    fn note(&mut self, item: &Item) {
        match item {
            Item::Metadata { name, metadata } if *name == "gepbot" => {
                self.start.get_or_insert_with(|| (*metadata).clone());
            }
            Item::Metadata { name, metadata } if *name == "gepbot_end" => {
                self.end = Some((*metadata).clone());
            }
            Item::Attachment { name, data } if *name == "config.toml" => {
                if let Ok(text) = std::str::from_utf8(data) {
                    self.config.get_or_insert_with(|| text.to_string());
                }
            }
            _ => {}
        }
    }

    /// The config message the header records (the attachment's config, else the
    /// metadata's), if every key of it is there.
    fn config(&self) -> Option<ConfigMessage> {
        let meta = self.start.as_ref()?;
        let config = self
            .config
            .clone()
            .or_else(|| meta.get("config").cloned())?;
        let seeds = meta.get("seeds")?;
        let seeds = (seeds.split(',').filter(|s| !s.is_empty()))
            .map(|pair| {
                let (r, s) = pair.split_once(':')?;
                Some((r.parse().ok()?, s.parse().ok()?))
            })
            .collect::<Option<Vec<(usize, u64)>>>()?;
        Some(ConfigMessage {
            timestamp: Time::default(),
            config,
            name: meta.get("name")?.clone(),
            version: meta.get("version")?.clone(),
            seeds,
            started_unix: meta.get("started_unix")?.parse().ok()?,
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
        // written in place (as a run's partial file is), so that its length shows as it grows
        let _ = std::fs::remove_file(path);
        let file = std::fs::File::create(path).unwrap();
        let mut w = RunWriter::create_in(file, path, &header()).unwrap();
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
