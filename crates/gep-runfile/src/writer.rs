//! The writer of run files: each finished generation reaches the disk as a chunk of its
//! own, so a killed process leaves every finished generation readable.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::Context;
use gep_core::GenerationRecord;

use crate::records::{BestMessage, ConfigMessage, GenerationMessage, Record};
use crate::topics::{self, RunTopic, schema_text};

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

    /// Writes `record` on `topic` at `log_ns`, its channel declaring the record's schema.
    fn record<R: Record>(&mut self, topic: &str, log_ns: u64, record: &R) -> anyhow::Result<()> {
        self.raw(topic, R::SCHEMA, log_ns, record.encode()?)
    }

    /// Writes a generation's statistics and best chromosome, then flushes to disk.
    fn generation(&mut self, run: usize, seed: u64, r: &GenerationRecord) -> anyhow::Result<()> {
        let g = GenerationMessage::of(run, seed, r);
        let t = g.timestamp.nanos();
        self.record(&RunTopic::Evolution.of(run), t, &g)?;
        self.record(&RunTopic::Best.of(run), t, &BestMessage::of(run, r))?;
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
    ///
    /// A file whose header could not be written whole (a full disk, a file-size limit) holds
    /// nothing to keep or resume, and is removed so that it does not block the next run.
    pub fn create(path: &Path, config: &ConfigMessage) -> anyhow::Result<Self> {
        crate::files::create_parent(path)?;
        let file = File::create(path)
            .with_context(|| format!("{}: cannot create the run file", path.display()))?;
        Self::start(file, path, config).map_err(|e| {
            let removed = crate::holds_nothing(path) && std::fs::remove_file(path).is_ok();
            let kept = if removed {
                "removed: it held nothing"
            } else {
                "what reached it is kept"
            };
            e.context(format!(
                "{}: cannot write the run file's header ({kept}); free space or write elsewhere, then run again",
                path.display()
            ))
        })
    }

    /// Writes the config message, metadata and attachment into a new `file` at `path`.
    fn start(file: File, path: &Path, config: &ConfigMessage) -> anyhow::Result<Self> {
        let out = mcap::WriteOptions::new()
            .profile(topics::PROFILE)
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
        w.record(topics::CONFIG, 0, config)?;
        w.flush()?;
        Ok(w)
    }

    /// Attaches the file `name` (its bytes, of type `media_type`) beside the config: a file
    /// the run read, such as a sample table, so that the run file is enough to replay it.
    /// Written as an MCAP attachment of its own between chunks, at log time 0 (a file's bytes
    /// do not depend on when it was written); read back in [`crate::RunFile::attachments`].
    pub fn attach_file(
        &mut self,
        name: &str,
        media_type: &str,
        bytes: &[u8],
    ) -> anyhow::Result<()> {
        self.out
            .attach(&mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: name.into(),
                media_type: media_type.into(),
                data: Cow::Borrowed(bytes),
            })
            .and_then(|()| self.out.flush())
            .with_context(|| {
                format!(
                    "{}: cannot write the attachment {name}",
                    self.path.display()
                )
            })
    }

    fn schema(&mut self, name: &str) -> anyhow::Result<u16> {
        if let Some(&id) = self.schemas.get(name) {
            return Ok(id);
        }
        let data = schema_text(name);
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
                let added = self
                    .schema(schema)
                    .and_then(|s| Ok(self.out.add_channel(s, topic, "json", &BTreeMap::new())?));
                let c = added.with_context(|| format!("{}: cannot write", self.path.display()))?;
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
