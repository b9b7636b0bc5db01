//! Every complete message of an MCAP file, record by record: each chunk's CRC checked, a
//! damaged chunk (or unreadable bytes) skipped and reported with its offset, the intact chunks
//! after it kept, and a file that ends early (a killed run) told apart from one damaged
//! inside. No allocation exceeds the file's size or a bounded chunk.

use std::collections::HashMap;

use anyhow::bail;
use mcap::records::{ChunkHeader, Record};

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

/// Bytes of a file that did not check out and were skipped.
#[derive(Clone, Debug, PartialEq, Eq)]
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
    /// Handles one record; a message goes to `f`. `Ok(false)`: a message on a channel never
    /// declared.
    fn record(
        &mut self,
        r: Record,
        f: &mut impl FnMut(&Message) -> anyhow::Result<()>,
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

/// Calls `f` on every message of one chunk's records; how many had no declared channel.
fn chunk_messages(
    records: &[u8],
    channels: &mut Channels,
    f: &mut impl FnMut(&Message) -> anyhow::Result<()>,
) -> anyhow::Result<(usize, bool)> {
    let mut orphans = 0;
    for r in mcap::read::LinearReader::sans_magic(records) {
        let Ok(r) = r else {
            return Ok((orphans, false));
        };
        if !channels.record(r, f)? {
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
                    let (orphans, whole) = chunk_messages(&records, &mut channels, &mut f)?;
                    scan.orphans += orphans;
                    if !whole {
                        scan.damaged
                            .push(damage(pos, end, "a record inside a chunk"));
                    }
                }
                Err(e) => scan.damaged.push(damage(pos, end, &e.to_string())),
            },
            Record::DataEnd(end) => {
                // every byte before it: a damaged record outside the chunks shows here
                let crc = crc32fast::hash(&buf[..pos]);
                if end.data_section_crc != 0
                    && crc != end.data_section_crc
                    && scan.damaged.is_empty()
                {
                    let what = "the data section's CRC does not match, though every chunk's does";
                    scan.damaged.push(damage(0, pos, what));
                }
                scan.damaged.extend(summary_damage(buf));
                break;
            }
            r => {
                if !channels.record(r, &mut f)? {
                    scan.orphans += 1;
                }
            }
        }
        pos = end;
    }
    scan.truncated = !buf.ends_with(mcap::MAGIC);
    Ok(scan)
}

/// The summary section (the file's index, after the data) when its CRC does not match.
fn summary_damage(buf: &[u8]) -> Option<Damage> {
    // the footer: opcode, length, summary start, summary offset start, summary CRC, magic
    let footer = buf.len().checked_sub(8 + 29)?;
    let f = buf.get(footer..buf.len() - 8)?;
    let start = u64::from_le_bytes(f[9..17].try_into().ok()?);
    let crc = u32::from_le_bytes(f[25..29].try_into().ok()?);
    if f[0] != 0x02 || crc == 0 {
        return None;
    }
    let from = usize::try_from(start)
        .ok()
        .filter(|&s| s > 0 && s <= footer)
        .unwrap_or(footer);
    let got = crc32fast::hash(&buf[from..footer + 25]);
    (got != crc).then(|| damage(from, buf.len(), "the summary section's CRC does not match"))
}

fn damage(from: usize, to: usize, what: &str) -> Damage {
    Damage {
        offset: from as u64,
        bytes: (to - from) as u64,
        what: what.to_string(),
    }
}
