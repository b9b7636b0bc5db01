//! What a repaired run file records of its repair: the end metadata `gepbot_end` it is
//! written with and read back from.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::scan::{Cut, Damage};

/// What a repaired file records of its repair (the end metadata `gepbot_end`), read back as
/// [`crate::RunFile::repaired`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RepairRecord {
    /// Whether the input ended early (a killed run).
    pub ended_early: bool,
    /// The damaged chunks and unreadable bytes of the input left out (offsets in the input).
    pub dropped: Vec<Damage>,
    /// The runs cut at damage, by run index (offsets in the input).
    pub cut: Vec<(usize, Cut)>,
    /// Bytes after the end of the finished input, ignored.
    pub trailing: u64,
}

impl RepairRecord {
    /// The end metadata of a repaired file: `repaired`, `ended_early`, `dropped` (for people),
    /// `damage` and `cut` (JSON), `trailing` (when there were such bytes).
    pub fn to_metadata(&self) -> anyhow::Result<BTreeMap<String, String>> {
        let mut meta = BTreeMap::new();
        meta.insert("repaired".to_string(), "true".to_string());
        meta.insert("ended_early".to_string(), self.ended_early.to_string());
        if !self.dropped.is_empty() {
            let dropped: Vec<String> = self.dropped.iter().map(ToString::to_string).collect();
            meta.insert("dropped".to_string(), dropped.join("; "));
            meta.insert("damage".to_string(), serde_json::to_string(&self.dropped)?);
        }
        if !self.cut.is_empty() {
            meta.insert("cut".to_string(), serde_json::to_string(&self.cut)?);
        }
        if self.trailing > 0 {
            meta.insert("trailing".to_string(), self.trailing.to_string());
        }
        Ok(meta)
    }

    /// The record of the end metadata `meta`, if it is a repaired file's (a key that does not
    /// parse reads as empty: the runs it cut still have no end).
    pub fn from_metadata(meta: &BTreeMap<String, String>) -> Option<Self> {
        if meta.get("repaired").map(String::as_str) != Some("true") {
            return None;
        }
        fn json<T: for<'a> Deserialize<'a> + Default>(v: Option<&String>) -> T {
            v.and_then(|v| serde_json::from_str(v).ok())
                .unwrap_or_default()
        }
        Some(RepairRecord {
            ended_early: meta.get("ended_early").map(String::as_str) == Some("true"),
            dropped: json(meta.get("damage")),
            cut: json(meta.get("cut")),
            trailing: meta
                .get("trailing")
                .and_then(|t| t.parse().ok())
                .unwrap_or(0),
        })
    }
}
