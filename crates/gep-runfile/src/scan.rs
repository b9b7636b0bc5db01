//! Every complete message of an MCAP file, record by record: each chunk's CRC checked, a
//! damaged chunk (or unreadable bytes) skipped and reported with its offset, the intact chunks
//! after it kept, and a file that ends early (a killed run) told apart from one damaged
//! inside. A finished file's end is found by its footer, so bytes appended after it are
//! counted and ignored, never read as records. No allocation exceeds the file's size or a
//! bounded chunk.

use std::collections::{BTreeMap, HashMap};

use anyhow::bail;
use mcap::records::{ChunkHeader, Record};
use serde::{Deserialize, Serialize};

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
    /// Where the record holding it (its chunk) starts, in bytes from the start of the file.
    pub offset: u64,
}

/// One thing a file holds that a reader may want: a message, a metadata record or an
/// attachment (the last two stand outside the chunks).
pub enum Item<'a> {
    /// A message.
    Message(Message<'a>),
    /// A metadata record: its name and its keys.
    Metadata {
        /// The record's name.
        name: &'a str,
        /// Its keys and values.
        metadata: &'a BTreeMap<String, String>,
    },
    /// An attachment (its CRC checked): its name and bytes.
    Attachment {
        /// The attachment's name.
        name: &'a str,
        /// Its bytes.
        data: &'a [u8],
    },
}

/// Bytes of a file that did not check out and were skipped.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Damage {
    /// Where they start (bytes from the start of the file).
    pub offset: u64,
    /// How many bytes were skipped.
    pub bytes: u64,
    /// What was wrong.
    pub what: String,
}

impl std::fmt::Display for Damage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} bytes at byte {} skipped ({})",
            self.bytes, self.offset, self.what
        )
    }
}

/// What a reading of a file found besides its messages.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Scan {
    /// Whether the file ended early (a killed process): its last record is incomplete or its
    /// end is missing.
    pub truncated: bool,
    /// The damaged chunks and unreadable bytes skipped, in file order.
    pub damaged: Vec<Damage>,
    /// Messages skipped because their channel was declared in a damaged chunk.
    pub orphans: usize,
    /// Bytes after the end of a finished file (after its footer and closing magic), ignored.
    pub trailing: u64,
}

thread_local! {
    /// One zstd context per thread for every chunk (a run file has one chunk per generation,
    /// and making a context is dearer than decompressing a small chunk).
    static DECOMPRESSOR: std::cell::RefCell<Option<zstd::bulk::Decompressor<'static>>> =
        const { std::cell::RefCell::new(None) };
}

/// The largest chunk that is decompressed (a run file's chunks hold one generation).
const MAX_CHUNK: u64 = 256 << 20;

/// The opcode of a chunk record.
const CHUNK: u8 = 0x06;

/// The records of a chunk, decompressed with a bounded size (a corrupt size is an error, not
/// an allocation) and checked against the chunk's CRC.
fn chunk_records(header: &ChunkHeader, data: &[u8]) -> anyhow::Result<Vec<u8>> {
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
    // 0: the writer computed no CRC (MCAP's convention)
    let crc = crc32fast::hash(&out);
    if header.uncompressed_crc != 0 && crc != header.uncompressed_crc {
        bail!(
            "chunk CRC {crc:08x}, recorded {:08x}",
            header.uncompressed_crc
        );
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
    /// Handles one record of the record at `offset`; a message, a metadata record or an
    /// attachment goes to `f`. `Ok(false)`: a message on a channel never declared.
    fn record(
        &mut self,
        r: Record,
        offset: usize,
        f: &mut impl FnMut(&Item) -> anyhow::Result<()>,
    ) -> anyhow::Result<bool> {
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
                f(&Item::Message(Message {
                    topic,
                    schema,
                    log_time: header.log_time,
                    data: &data,
                    offset: offset as u64,
                }))?;
            }
            Record::Metadata(m) => f(&Item::Metadata {
                name: &m.name,
                metadata: &m.metadata,
            })?,
            Record::Attachment { header, data, .. } => f(&Item::Attachment {
                name: &header.name,
                data: &data,
            })?,
            _ => {}
        }
        Ok(true)
    }
}

/// What stands at an offset of the file.
enum Framed<'a> {
    /// A whole record, and where the next one starts.
    Record(Record<'a>, usize),
    /// A record that runs past the end of the file.
    Incomplete,
    /// Bytes that are not a record.
    Bad,
}

/// The record at `pos` (an opcode, a little-endian length, the body).
fn framed(buf: &[u8], pos: usize) -> Framed<'_> {
    let Some(head) = buf.get(pos..pos + 9) else {
        return Framed::Incomplete;
    };
    let len = u64::from_le_bytes(head[1..9].try_into().unwrap_or([0; 8]));
    let end = usize::try_from(len)
        .ok()
        .and_then(|l| (pos + 9).checked_add(l));
    match end {
        // gepbot writes no record of an opcode MCAP does not define: one is damage
        Some(end) if end <= buf.len() => match mcap::parse_record(head[0], &buf[pos + 9..end]) {
            Ok(Record::Unknown { .. }) | Err(_) => Framed::Bad,
            Ok(r) => Framed::Record(r, end),
        },
        _ => Framed::Incomplete,
    }
}

/// The next offset after `pos` where a chunk starts that checks out (its CRC computed and
/// matching), if any.
fn next_good_chunk(buf: &[u8], pos: usize) -> Option<usize> {
    (pos + 1..buf.len())
        .filter(|&p| buf[p] == CHUNK)
        .find(|&p| {
            matches!(framed(buf, p), Framed::Record(Record::Chunk { header, data }, _)
            if header.uncompressed_crc != 0 && chunk_records(&header, &data).is_ok())
        })
}

/// Calls `f` on every message of the records of the chunk at `offset`; how many had no
/// declared channel.
fn chunk_messages(
    records: &[u8],
    offset: usize,
    channels: &mut Channels,
    f: &mut impl FnMut(&Item) -> anyhow::Result<()>,
) -> anyhow::Result<(usize, bool)> {
    let mut orphans = 0;
    for r in mcap::read::LinearReader::sans_magic(records) {
        let Ok(r) = r else {
            return Ok((orphans, false));
        };
        if !channels.record(r, offset, f)? {
            orphans += 1;
        }
    }
    Ok((orphans, true))
}

/// Calls `f` on every complete message of an MCAP file in file order, a killed or damaged
/// file included; what it skipped and whether the file ended early are in the [`Scan`].
pub fn each_message(
    buf: &[u8],
    mut f: impl FnMut(&Message) -> anyhow::Result<()>,
) -> anyhow::Result<Scan> {
    each_item(buf, |item| match item {
        Item::Message(m) => f(m),
        _ => Ok(()),
    })
}

/// Calls `f` on every complete message, metadata record and attachment of an MCAP file in
/// file order, as [`each_message`] does for messages.
pub fn each_item(
    buf: &[u8],
    mut f: impl FnMut(&Item) -> anyhow::Result<()>,
) -> anyhow::Result<Scan> {
    if buf.len() < 8 || &buf[..8] != mcap::MAGIC {
        bail!(
            "not an MCAP file (no MCAP magic at the start); give a run file written by `gepbot evolve`"
        );
    }
    let mut scan = Scan::default();
    let mut channels = Channels::default();
    let mut pos = 8;
    while pos < buf.len() {
        let (record, end) = match framed(buf, pos) {
            Framed::Record(r, end) => (r, end),
            bad => match next_good_chunk(buf, pos) {
                Some(next) => {
                    let what = match bad {
                        Framed::Incomplete => "a record longer than the file",
                        _ => "not an MCAP record",
                    };
                    scan.damaged.push(damage(pos, next, what));
                    pos = next;
                    continue;
                }
                None => {
                    scan.truncated = true;
                    return Ok(scan);
                }
            },
        };
        match record {
            Record::Chunk { header, data } => match chunk_records(&header, &data) {
                Ok(records) => {
                    let (orphans, whole) = chunk_messages(&records, pos, &mut channels, &mut f)?;
                    scan.orphans += orphans;
                    if !whole {
                        scan.damaged
                            .push(damage(pos, end, "a record inside a chunk"));
                    }
                }
                Err(e) => scan.damaged.push(damage(pos, end, &e.to_string())),
            },
            Record::DataEnd(data_end) => {
                // every byte before it: a damaged record outside the chunks shows here
                let crc = crc32fast::hash(&buf[..pos]);
                if data_end.data_section_crc != 0
                    && crc != data_end.data_section_crc
                    && scan.damaged.is_empty()
                {
                    let what = "the data section's CRC does not match, though every chunk's does";
                    scan.damaged.push(damage(0, pos, what));
                }
                // the footer found after the summary section, or else at the file's end
                let (footer, finished) = match footer_after(buf, end) {
                    Some(footer) => (Some(footer), true),
                    None => (
                        buf.len().checked_sub(8 + FOOTER),
                        buf.ends_with(mcap::MAGIC),
                    ),
                };
                if finished && let Some(footer) = footer {
                    scan.trailing = (buf.len() - (footer + FOOTER + 8)) as u64;
                }
                scan.damaged
                    .extend(footer.and_then(|f| summary_damage(buf, f)));
                scan.truncated = !finished;
                return Ok(scan);
            }
            r => {
                if !channels.record(r, pos, &mut f)? {
                    scan.orphans += 1;
                }
            }
        }
        pos = end;
    }
    scan.truncated = !buf.ends_with(mcap::MAGIC);
    Ok(scan)
}

/// The length of a footer record: opcode, length, summary start, summary offset start,
/// summary CRC.
const FOOTER: usize = 1 + 8 + 8 + 8 + 4;

/// The opcode of the footer record.
const FOOTER_OP: u8 = 0x02;

/// Where the footer starts when the records from `pos` (the summary section, after the data
/// end record) lead to one followed by the closing magic: only their opcodes and lengths are
/// read, so bytes after the file's end are never parsed (nor allocated for).
fn footer_after(buf: &[u8], mut pos: usize) -> Option<usize> {
    loop {
        let head = buf.get(pos..pos + 9)?;
        let len = usize::try_from(u64::from_le_bytes(head[1..9].try_into().ok()?)).ok()?;
        let end = (pos + 9).checked_add(len).filter(|&e| e <= buf.len())?;
        if head[0] == FOOTER_OP {
            return (end == pos + FOOTER && buf.get(end..end + 8) == Some(mcap::MAGIC))
                .then_some(pos);
        }
        pos = end;
    }
}

/// The summary section (the file's index, after the data) when its CRC does not match, the
/// footer at `footer`.
fn summary_damage(buf: &[u8], footer: usize) -> Option<Damage> {
    let f = buf.get(footer..footer + FOOTER)?;
    let start = u64::from_le_bytes(f[9..17].try_into().ok()?);
    let crc = u32::from_le_bytes(f[25..29].try_into().ok()?);
    if f[0] != FOOTER_OP || crc == 0 {
        return None;
    }
    let from = usize::try_from(start)
        .ok()
        .filter(|&s| s > 0 && s <= footer)
        .unwrap_or(footer);
    let got = crc32fast::hash(&buf[from..footer + 25]);
    let to = footer + FOOTER + 8;
    (got != crc).then(|| damage(from, to, "the summary section's CRC does not match"))
}

fn damage(from: usize, to: usize, what: &str) -> Damage {
    Damage {
        offset: from as u64,
        bytes: (to - from) as u64,
        what: what.to_string(),
    }
}

/// Where a run was cut by damage: the generations before it are kept, the rest of the run
/// (its later generations, last population, summary and replay) is not.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cut {
    /// The first generation not kept: the run holds generations `0..generation`.
    pub generation: usize,
    /// Where the damaged chunk that cut it starts (bytes from the start of the file), when
    /// one lies after what is kept.
    pub damage: Option<u64>,
    /// Whether the cut was made when this file was repaired (the offset is then one of the
    /// file it was repaired from).
    #[serde(skip)]
    pub repaired: bool,
}

impl std::fmt::Display for Cut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let g = self.generation;
        match (self.damage, self.repaired) {
            (Some(o), false) => write!(f, "cut at generation {g} by a damaged chunk at byte {o}"),
            (Some(o), true) => write!(
                f,
                "cut at generation {g} by a damaged chunk at byte {o} of the file it was repaired from"
            ),
            (None, false) => write!(
                f,
                "cut at generation {g} (what follows does not fit the run)"
            ),
            (None, true) => write!(
                f,
                "cut at generation {g} in the file it was repaired from (what followed did not fit the run)"
            ),
        }
    }
}
