//! The writer of run files: each finished generation reaches the disk as a chunk of its
//! own, so a killed process leaves every finished generation readable.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use std::sync::Arc;

use anyhow::Context;
use gep_core::GenerationRecord;

use crate::files;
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
    /// Where the file goes once written: a new file renamed into place by `finish`, or a run
    /// output published under its partial name once it holds this many messages.
    place: Placing,
}

/// What becomes of a run file's bytes as they are written.
enum Placing {
    /// Renamed into place by `finish` ([`RunWriter::create`]).
    New(Box<files::NewFile>),
    /// Published under the run output's partial name once it holds as many messages under
    /// each topic root (see [`topic_root`]) as the file it resumes: the messages still due
    /// per root, `None` once published.
    Run(Arc<files::RunOutput>, Option<BTreeMap<String, usize>>),
    /// Written to a file the caller places.
    Caller,
}

impl RunWriter {
    /// Starts the new file `path` (refused if something is there; never written through a
    /// link): written as a hidden file beside it and renamed into place by
    /// [`RunWriter::finish`]. Writes the config message, metadata and attachment.
    pub fn create(path: &Path, config: &ConfigMessage) -> anyhow::Result<Self> {
        Self::create_new(files::NewFile::create(path, false)?, config)
    }

    /// Starts a run file in `new` (see [`files::NewFile`]), renamed into place by
    /// [`RunWriter::finish`].
    pub fn create_new(mut new: files::NewFile, config: &ConfigMessage) -> anyhow::Result<Self> {
        let target = new.target().to_path_buf();
        let file = new
            .file()
            .try_clone()
            .map_err(|e| new.failed("cannot open", e))?;
        let mut w = Self::start(file, &target, config)
            .map_err(|e| e.context(header_failed(&target, "removed: it held nothing")))?;
        w.place = Placing::New(Box::new(new));
        Ok(w)
    }

    /// Starts the run file of `out` ([`files::RunOutput`]): written as its hidden file,
    /// renamed to its partial name once it holds as many messages under each topic root (a
    /// run's, a team-run's) as `publish_after` counts, i.e. every result of the file it
    /// resumes (at once for a fresh run: an empty count).
    pub fn create_run(
        out: Arc<files::RunOutput>,
        config: &ConfigMessage,
        publish_after: BTreeMap<String, usize>,
    ) -> anyhow::Result<Self> {
        let file = out.begin()?;
        let mut w = Self::start(file, &out.partial, config)
            .map_err(|e| {
                let kept = if out.continues() {
                    "this run's file is removed: it held nothing; the partial file it resumes is as it was"
                } else {
                    "removed: it held nothing"
                };
                e.context(header_failed(&out.partial, kept))
            })?;
        w.place = Placing::Run(out, Some(publish_after));
        w.publish_when_due()?;
        Ok(w)
    }

    /// Starts a run file in `file`, which the caller places; `name` names it in errors.
    pub fn create_in(file: File, name: &Path, config: &ConfigMessage) -> anyhow::Result<Self> {
        Self::start(file, name, config)
            .map_err(|e| e.context(header_failed(name, "what reached it is kept")))
    }

    /// Publishes a run output under its partial name once no message is due any more.
    fn publish_when_due(&mut self) -> anyhow::Result<()> {
        if let Placing::Run(out, due) = &mut self.place
            && due.as_ref().is_some_and(|d| d.values().all(|&n| n == 0))
        {
            out.publish()?;
            *due = None;
        }
        Ok(())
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
            place: Placing::Caller,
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
        // counted only until the file is published (no allocation: the roots are known)
        if let Placing::Run(_, Some(due)) = &mut self.place
            && let Some(n) = due.get_mut(topic_root(topic))
        {
            *n = n.saturating_sub(1);
        }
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
            .map_err(|e| files::io_error(&self.path, "cannot write", e))?;
        self.publish_when_due()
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

    /// Writes `meta` as the end metadata and the summary section, closing the file; a file of
    /// [`RunWriter::create`] is then renamed into place, a run output's published (its caller
    /// completes it).
    pub fn finish_with(mut self, meta: BTreeMap<String, String>) -> anyhow::Result<()> {
        let path = self.path.clone();
        let place = std::mem::replace(&mut self.place, Placing::Caller);
        let mut out = self.out;
        let close = || -> anyhow::Result<()> {
            out.write_metadata(&mcap::records::Metadata {
                name: "gepbot_end".into(),
                metadata: meta,
            })?;
            out.finish()?;
            out.into_inner().into_inner().map_err(|e| e.into_error())?;
            Ok(())
        };
        close().map_err(|e| files::io_error(&path, "cannot finish the file", e))?;
        match place {
            Placing::New(new) => new.commit(),
            Placing::Run(..) | Placing::Caller => Ok(()),
        }
    }
}

/// The first segment of a topic (`/run3/evolution` → `/run3`): a run's, a team-run's, or
/// the config's messages.
pub fn topic_root(topic: &str) -> &str {
    let end = topic[1.min(topic.len())..]
        .find('/')
        .map_or(topic.len(), |i| i + 1);
    &topic[..end]
}

/// The context of a header that could not be written.
fn header_failed(path: &Path, kept: &str) -> String {
    format!(
        "{}: cannot write the run file's header ({kept}); free space or write elsewhere, then run again",
        path.display()
    )
}
