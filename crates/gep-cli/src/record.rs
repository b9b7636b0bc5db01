//! The run file: MCAP with JSON messages and JSON schemas. The single owner of the format:
//! what is written (channels, schemas, metadata, the config attachment) and how it is read
//! back, a truncated file included.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow, bail};
use gep_core::{Chromosome, GenerationRecord};
use serde::{Deserialize, Serialize};

/// The profile string of gepbot run files.
pub const PROFILE: &str = "gepbot";
/// Topic of the config message (the first message of every run file).
pub const CONFIG_TOPIC: &str = "/gepbot/config";

const SCENE_SCHEMA: &str = include_str!("../schemas/foxglove.SceneUpdate.json");
const TF_SCHEMA: &str = include_str!("../schemas/foxglove.FrameTransform.json");

/// A Foxglove timestamp.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: u32,
    /// Nanoseconds.
    pub nsec: u32,
}

impl Time {
    /// From seconds.
    pub fn from_secs(t: f64) -> Self {
        let sec = t.max(0.0).floor();
        Time {
            sec: sec as u32,
            nsec: ((t - sec) * 1e9).round().min(999_999_999.0) as u32,
        }
    }

    /// In nanoseconds.
    pub fn nanos(&self) -> u64 {
        self.sec as u64 * 1_000_000_000 + self.nsec as u64
    }
}

/// `/gepbot/config`: the resolved config and provenance.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ConfigMessage {
    /// Log time.
    pub timestamp: Time,
    /// The resolved config as TOML.
    pub config: String,
    /// The experiment's name.
    pub name: String,
    /// gepbot's version.
    pub version: String,
    /// The run seeds, by run index.
    pub seeds: Vec<(usize, u64)>,
    /// Wall-clock start (seconds since the Unix epoch).
    pub started_unix: u64,
}

/// `/run<k>/evolution`: one generation's statistics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationMessage {
    /// Log time (the generation number, in seconds).
    pub timestamp: Time,
    /// Run index.
    pub run: usize,
    /// The run's seed.
    pub seed: u64,
    /// Generation (0: the initial population).
    pub generation: usize,
    /// Best fitness.
    pub best: f64,
    /// Mean fitness.
    pub mean: f64,
    /// Median fitness.
    pub median: f64,
    /// Worst fitness.
    pub worst: f64,
    /// Evaluations as the study counts them (population × generations so far).
    pub evaluations: u64,
    /// Evaluations actually computed (cache misses).
    pub computed: u64,
    /// Mean phenotype size.
    pub mean_size: f64,
    /// Individuals with a one-node gene.
    pub terminal_roots: usize,
    /// Individuals reaching the success predicate.
    pub successes: usize,
    /// ORF lengths of the best individual's genes.
    pub best_orf_lengths: Vec<usize>,
    /// Individuals per linking symbol (mgGEP-LE).
    pub linker_usage: Vec<usize>,
    /// Successful individuals per linking symbol.
    pub linker_usage_successful: Vec<usize>,
    /// Mutation effect: positive, neutral, negative counts and the mean effect.
    pub mutation_effect: Option<EffectMessage>,
}

/// Mutation effect counts of one generation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EffectMessage {
    /// Mutants that got better.
    pub positive: usize,
    /// Mutants that stayed the same.
    pub neutral: usize,
    /// Mutants that got worse.
    pub negative: usize,
    /// Mean of (after − before).
    pub mean_effect: f64,
}

/// `/run<k>/best`: the best chromosome of a generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestMessage {
    /// Log time (the generation number, in seconds).
    pub timestamp: Time,
    /// Run index.
    pub run: usize,
    /// Generation.
    pub generation: usize,
    /// Its fitness.
    pub fitness: f64,
    /// Its genes in Karva notation.
    pub karva: String,
    /// Its expression.
    pub expression: String,
    /// The chromosome itself.
    pub chromosome: Chromosome,
}

/// `/run<k>/population`: the last generation, whole.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PopulationMessage {
    /// Log time.
    pub timestamp: Time,
    /// Run index.
    pub run: usize,
    /// Generation.
    pub generation: usize,
    /// Every chromosome (left empty when read for the tables only).
    pub chromosomes: Vec<Chromosome>,
    /// Their fitness.
    pub fitness: Vec<f64>,
    /// Their phenotype sizes (sum of ORF lengths).
    pub sizes: Vec<usize>,
}

/// A population message read without its chromosomes.
#[derive(Deserialize)]
struct PopulationSizes {
    timestamp: Time,
    run: usize,
    generation: usize,
    fitness: Vec<f64>,
    sizes: Vec<usize>,
}

/// `/run<k>/summary`: how a run ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SummaryMessage {
    /// Log time.
    pub timestamp: Time,
    /// Run index.
    pub run: usize,
    /// The run's seed.
    pub seed: u64,
    /// Best fitness reached.
    pub best: f64,
    /// Generations recorded.
    pub generations: usize,
    /// Evaluations (study's count).
    pub evaluations: u64,
    /// Evaluations computed.
    pub computed: u64,
    /// First generation whose best reached the success predicate.
    pub first_success: Option<usize>,
    /// Evaluations up to that generation (population × generations reached).
    pub evaluations_to_success: Option<u64>,
    /// Best controller's fitness in each test world.
    pub tests: Vec<(String, f64)>,
    /// Steps each gene of the best controller drove in its training world, over all starts
    /// (absent in files of earlier versions).
    #[serde(default)]
    pub gene_use: Vec<usize>,
    /// Whether Ctrl-C stopped the run early.
    pub interrupted: bool,
}

fn object_schema(title: &str, required: &[&str]) -> String {
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "required": required,
    })
    .to_string()
}

/// Where a run's messages go: the run file itself, or a buffer that is copied into it later
/// (a run computed beside another waits for the runs before it, so the file's order is the
/// order of the runs).
pub trait Sink {
    /// Writes one message of JSON bytes on `topic` with schema `schema` at `log_ns`.
    fn raw(&mut self, topic: &str, schema: &str, log_ns: u64, data: Vec<u8>) -> anyhow::Result<()>;

    /// Ends a chunk: what was written so far reaches the disk.
    fn flush(&mut self) -> anyhow::Result<()>;

    /// Counts one more generation written.
    fn generation_written(&mut self);

    /// Writes one JSON message on `topic` with schema `schema` at `log_ns`.
    fn message<T: Serialize>(
        &mut self,
        topic: &str,
        schema: &str,
        log_ns: u64,
        msg: &T,
    ) -> anyhow::Result<()> {
        self.raw(topic, schema, log_ns, serde_json::to_vec(msg)?)
    }

    /// Writes a generation's statistics and best chromosome, then flushes to disk.
    fn generation(&mut self, run: usize, seed: u64, r: &GenerationRecord) -> anyhow::Result<()> {
        let t = Time::from_secs(r.generation as f64);
        let g = GenerationMessage {
            timestamp: t,
            run,
            seed,
            generation: r.generation,
            best: r.best,
            mean: r.mean,
            median: r.median,
            worst: r.worst,
            evaluations: r.evaluations,
            computed: r.computed,
            mean_size: r.mean_size,
            terminal_roots: r.terminal_roots,
            successes: r.successes,
            best_orf_lengths: r.best_orf_lengths.clone(),
            linker_usage: r.linker_usage.clone(),
            linker_usage_successful: r.linker_usage_successful.clone(),
            mutation_effect: r.mutation_effect.map(|e| EffectMessage {
                positive: e.positive,
                neutral: e.neutral,
                negative: e.negative,
                mean_effect: e.mean_effect(),
            }),
        };
        self.message(
            &format!("/run{run}/evolution"),
            "gepbot.Generation",
            t.nanos(),
            &g,
        )?;
        let b = BestMessage {
            timestamp: t,
            run,
            generation: r.generation,
            fitness: r.best,
            karva: r.best_karva.clone(),
            expression: r.best_expression.clone(),
            chromosome: r.best_chromosome.clone(),
        };
        self.message(&format!("/run{run}/best"), "gepbot.Best", t.nanos(), &b)?;
        self.flush()?;
        self.generation_written();
        Ok(())
    }
}

impl Sink for RunWriter {
    fn raw(&mut self, topic: &str, schema: &str, log_ns: u64, data: Vec<u8>) -> anyhow::Result<()> {
        self.write_raw(topic, schema, log_ns, &data)
    }

    fn flush(&mut self) -> anyhow::Result<()> {
        self.write_flush()
    }

    fn generation_written(&mut self) {
        self.generations += 1;
    }
}

/// One thing a run did to its sink.
#[derive(Debug)]
pub enum SinkOp {
    /// A message: topic, schema, log time, JSON bytes.
    Message(String, String, u64, Vec<u8>),
    /// The end of a chunk.
    Flush,
    /// One more generation.
    Generation,
}

impl SinkOp {
    /// Does this to `sink`.
    pub fn apply(self, sink: &mut impl Sink) -> anyhow::Result<()> {
        match self {
            SinkOp::Message(topic, schema, t, data) => sink.raw(&topic, &schema, t, data),
            SinkOp::Flush => sink.flush(),
            SinkOp::Generation => {
                sink.generation_written();
                Ok(())
            }
        }
    }
}

/// A sink that hands every operation to `send` (a channel to the thread that owns the file).
pub struct Forward<F: FnMut(SinkOp) -> anyhow::Result<()>>(pub F);

impl<F: FnMut(SinkOp) -> anyhow::Result<()>> Sink for Forward<F> {
    fn raw(&mut self, topic: &str, schema: &str, log_ns: u64, data: Vec<u8>) -> anyhow::Result<()> {
        (self.0)(SinkOp::Message(topic.into(), schema.into(), log_ns, data))
    }

    fn flush(&mut self) -> anyhow::Result<()> {
        (self.0)(SinkOp::Flush)
    }

    fn generation_written(&mut self) {
        // a closed channel is reported by the next message or flush
        let _ = (self.0)(SinkOp::Generation);
    }
}

/// Writes a run file incrementally: each finished generation is flushed to disk as its own
/// chunk, so an interrupted process leaves every finished generation readable.
pub struct RunWriter {
    out: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    schemas: HashMap<String, u16>,
    channels: HashMap<String, u16>,
    sequence: u32,
    generations: usize,
}

impl RunWriter {
    /// Creates the file and writes the config message, metadata and attachment.
    pub fn create(path: &Path, config: &ConfigMessage) -> anyhow::Result<Self> {
        crate::files::create_parent(path)?;
        let file = File::create(path)
            .with_context(|| format!("{}: cannot create the run file", path.display()))?;
        let out = mcap::WriteOptions::new()
            .profile(PROFILE)
            .compression(Some(mcap::Compression::Zstd))
            .compression_threads(0)
            // each chunk is built in memory and written whole: a killed run's file never
            // ends in a chunk whose length is still the placeholder the writer seeks back to
            .disable_seeking(true)
            .create(BufWriter::new(file))?;
        let mut w = RunWriter {
            out,
            path: path.to_path_buf(),
            schemas: HashMap::new(),
            channels: HashMap::new(),
            sequence: 0,
            generations: 0,
        };
        let mut meta = BTreeMap::new();
        meta.insert("version".to_string(), config.version.clone());
        meta.insert("name".to_string(), config.name.clone());
        meta.insert("started_unix".to_string(), config.started_unix.to_string());
        let seeds: Vec<String> = config
            .seeds
            .iter()
            .map(|(r, s)| format!("{r}:{s}"))
            .collect();
        meta.insert("seeds".to_string(), seeds.join(","));
        meta.insert("config".to_string(), config.config.clone());
        w.out.write_metadata(&mcap::records::Metadata {
            name: "gepbot".into(),
            metadata: meta,
        })?;
        w.out.attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: "config.toml".into(),
            media_type: "application/toml".into(),
            data: Cow::Borrowed(config.config.as_bytes()),
        })?;
        w.message(CONFIG_TOPIC, "gepbot.Config", 0, config)?;
        w.flush()?;
        Ok(w)
    }

    fn schema(&mut self, name: &str) -> anyhow::Result<u16> {
        if let Some(&id) = self.schemas.get(name) {
            return Ok(id);
        }
        let data = match name {
            "foxglove.SceneUpdate" => SCENE_SCHEMA.to_string(),
            "foxglove.FrameTransform" => TF_SCHEMA.to_string(),
            "gepbot.Config" => object_schema(name, &["config", "version", "seeds"]),
            "gepbot.Generation" => object_schema(
                name,
                &["run", "generation", "best", "mean", "median", "evaluations"],
            ),
            "gepbot.Best" => object_schema(
                name,
                &["run", "generation", "fitness", "karva", "chromosome"],
            ),
            "gepbot.Population" => {
                object_schema(name, &["run", "generation", "chromosomes", "fitness"])
            }
            "gepbot.Summary" => object_schema(name, &["run", "seed", "best", "generations"]),
            other => object_schema(other, &[]),
        };
        let id = self.out.add_schema(name, "jsonschema", data.as_bytes())?;
        self.schemas.insert(name.to_string(), id);
        Ok(id)
    }

    /// Writes one message of JSON bytes on `topic` with schema `schema` at `log_ns`.
    fn write_raw(
        &mut self,
        topic: &str,
        schema: &str,
        log_ns: u64,
        data: &[u8],
    ) -> anyhow::Result<()> {
        let channel = match self.channels.get(topic) {
            Some(&c) => c,
            None => {
                let s = self.schema(schema)?;
                let c = self.out.add_channel(s, topic, "json", &BTreeMap::new())?;
                self.channels.insert(topic.to_string(), c);
                c
            }
        };
        self.sequence += 1;
        self.out
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: channel,
                    sequence: self.sequence,
                    log_time: log_ns,
                    publish_time: log_ns,
                },
                data,
            )
            .with_context(|| format!("{}: cannot write", self.path.display()))
    }

    /// Flushes what has been written as a finished chunk.
    fn write_flush(&mut self) -> anyhow::Result<()> {
        self.out
            .flush()
            .with_context(|| format!("{}: cannot write", self.path.display()))
    }

    /// Generations written and flushed to disk so far.
    pub fn generations(&self) -> usize {
        self.generations
    }

    /// Writes the end metadata and the summary section, closing the file.
    pub fn finish(self, ended_unix: u64, interrupted: bool) -> anyhow::Result<()> {
        let mut meta = BTreeMap::new();
        meta.insert("ended_unix".to_string(), ended_unix.to_string());
        meta.insert("interrupted".to_string(), interrupted.to_string());
        self.finish_with(meta)
    }

    /// Writes `meta` as the end metadata and the summary section, closing the file.
    pub fn finish_with(mut self, meta: BTreeMap<String, String>) -> anyhow::Result<()> {
        let path = self.path.clone();
        let close = || -> anyhow::Result<()> {
            self.out.write_metadata(&mcap::records::Metadata {
                name: "gepbot_end".into(),
                metadata: meta,
            })?;
            self.out.finish()?;
            Ok(())
        };
        close().with_context(|| format!("{}: cannot finish the file", path.display()))
    }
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
        let buf = std::fs::read(path)
            .with_context(|| format!("{}: cannot read the run file", path.display()))?;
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
        let buf = std::fs::read(path)
            .with_context(|| format!("{}: cannot read the run file", path.display()))?;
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
        let truncated = each_message(buf, |m| {
            let topic = m.topic;
            let data = m.data;
            let bad =
                |e: serde_json::Error| anyhow!("message on {topic} is not valid gepbot JSON: {e}");
            if topic == CONFIG_TOPIC {
                config = Some(serde_json::from_slice(data).map_err(bad)?);
                return Ok(());
            }
            let Some((run, kind)) = run_topic(topic) else {
                return Ok(());
            };
            let entry = runs.entry(run).or_insert_with(|| RunData {
                run,
                ..RunData::default()
            });
            match kind {
                "evolution" => {
                    let g: GenerationMessage = serde_json::from_slice(data).map_err(bad)?;
                    entry.seed = g.seed;
                    entry.generations.push(g);
                }
                "best" if chromosomes => {
                    entry.best.push(serde_json::from_slice(data).map_err(bad)?)
                }
                "population" if chromosomes => {
                    entry.population = Some(serde_json::from_slice(data).map_err(bad)?)
                }
                "population" => {
                    let p: PopulationSizes = serde_json::from_slice(data).map_err(bad)?;
                    entry.population = Some(PopulationMessage {
                        timestamp: p.timestamp,
                        run: p.run,
                        generation: p.generation,
                        chromosomes: Vec::new(),
                        fitness: p.fitness,
                        sizes: p.sizes,
                    });
                }
                "summary" => entry.summary = Some(serde_json::from_slice(data).map_err(bad)?),
                _ => {}
            }
            Ok(())
        })?;
        let config = config.ok_or_else(|| {
            anyhow!("an MCAP file but not a gepbot run file (no {CONFIG_TOPIC} message); give a file written by `gepbot evolve`")
        })?;
        Ok(RunFile {
            config,
            runs: runs.into_values().collect(),
            truncated,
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

/// One message as read back: its topic, schema name, log time and JSON bytes.
pub struct Message<'a> {
    /// The channel's topic.
    pub topic: &'a str,
    /// The channel's schema name ("" if none).
    pub schema: &'a str,
    /// Log time in nanoseconds.
    pub log_time: u64,
    /// The payload.
    pub data: &'a [u8],
}

thread_local! {
    /// One zstd context per thread for every chunk (a run file has one chunk per generation,
    /// and making a context is dearer than decompressing a small chunk).
    static DECOMPRESSOR: std::cell::RefCell<Option<zstd::bulk::Decompressor<'static>>> =
        const { std::cell::RefCell::new(None) };
}

/// The largest chunk that is decompressed (a run file's chunks hold one generation).
const MAX_CHUNK: u64 = 256 << 20;

/// The records of a chunk, decompressed with a bounded size (a corrupt size is an error, not
/// an allocation).
fn chunk_records(header: &mcap::records::ChunkHeader, data: &[u8]) -> anyhow::Result<Vec<u8>> {
    let size = header.uncompressed_size;
    if size > MAX_CHUNK || size > 4096 * (data.len() as u64 + 64) {
        bail!("a chunk claims {size} bytes");
    }
    let out = match header.compression.as_str() {
        "" => data.to_vec(),
        "zstd" => DECOMPRESSOR.with_borrow_mut(|d| -> anyhow::Result<Vec<u8>> {
            let d = match d {
                Some(d) => d,
                None => d.insert(zstd::bulk::Decompressor::new()?),
            };
            Ok(d.decompress(data, size as usize)?)
        })?,
        other => bail!("chunks compressed with {other:?} are not gepbot's"),
    };
    if out.len() as u64 != size {
        bail!("a chunk holds {} bytes, not {size}", out.len());
    }
    Ok(out)
}

/// Schemas and channels seen so far, for naming messages.
#[derive(Default)]
struct Channels {
    schemas: HashMap<u16, String>,
    channels: HashMap<u16, (String, u16)>,
}

impl Channels {
    /// Handles one record; a message goes to `f`. `Ok(false)`: the record is corrupt.
    fn record(
        &mut self,
        r: mcap::records::Record,
        f: &mut impl FnMut(&Message) -> anyhow::Result<()>,
    ) -> anyhow::Result<bool> {
        use mcap::records::Record;
        match r {
            Record::Schema { header, .. } => {
                self.schemas.insert(header.id, header.name);
            }
            Record::Channel(c) => {
                self.channels.insert(c.id, (c.topic, c.schema_id));
            }
            Record::Message { header, data } => {
                let Some((topic, schema_id)) = self.channels.get(&header.channel_id) else {
                    return Ok(false);
                };
                let schema = self.schemas.get(schema_id).map_or("", String::as_str);
                f(&Message {
                    topic,
                    schema,
                    log_time: header.log_time,
                    data: &data,
                })?;
            }
            _ => {}
        }
        Ok(true)
    }
}

/// Calls `f` on every complete message of an MCAP file in file order, a truncated or
/// corrupt file included (reading stops at the first bad record, allocating no more than the
/// file's size or a bounded chunk); returns whether the file ended early.
pub fn each_message(
    buf: &[u8],
    mut f: impl FnMut(&Message) -> anyhow::Result<()>,
) -> anyhow::Result<bool> {
    use mcap::records::Record;
    if buf.len() < 8 || &buf[..8] != mcap::MAGIC {
        bail!(
            "not an MCAP file (no MCAP magic at the start); give a run file written by `gepbot evolve`"
        );
    }
    let options = enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic);
    let mut channels = Channels::default();
    for r in mcap::read::LinearReader::new_with_options(buf, options)? {
        let ok = match r {
            Ok(Record::Chunk { header, data }) => match chunk_records(&header, &data) {
                Ok(records) => {
                    let mut ok = true;
                    for r in mcap::read::LinearReader::sans_magic(&records) {
                        ok = match r {
                            Ok(r) => channels.record(r, &mut f)?,
                            Err(_) => false,
                        };
                        if !ok {
                            break;
                        }
                    }
                    ok
                }
                Err(_) => false,
            },
            Ok(Record::DataEnd(_)) => return Ok(!buf.ends_with(mcap::MAGIC)),
            Ok(r) => channels.record(r, &mut f)?,
            Err(_) => false,
        };
        if !ok {
            return Ok(true);
        }
    }
    Ok(!buf.ends_with(mcap::MAGIC))
}

/// Splits `/run<k>/<kind>`.
fn run_topic(topic: &str) -> Option<(usize, &str)> {
    let rest = topic.strip_prefix("/run")?;
    let (k, kind) = rest.split_once('/')?;
    Some((k.parse().ok()?, kind))
}
