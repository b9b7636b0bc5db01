//! gepbot's run file: the records of evolution runs in one MCAP file, JSON messages with
//! JSON schemas that Foxglove opens.
//!
//! - [`records`]: every record as a typed struct (config, generation, best, population,
//!   summary; a co-evolved team's partners and team), written and read back through the same types; [`scene`]: the Foxglove scene
//!   of a replayed episode.
//! - [`topics`]: every topic and schema name, in one place.
//! - [`RunWriter`]: writes a file incrementally, one chunk per generation, so a killed
//!   process leaves every finished generation readable; [`files::RunOutput`] writes it beside
//!   its name and renames it into place when complete.
//! - [`RunFile`]: reads a file back, a killed or damaged one included (every chunk's CRC is
//!   checked; a damaged chunk is skipped and reported, the intact ones after it kept, a run
//!   it breaks cut there ([`Cut`]); bytes after a finished file's end counted and ignored);
//!   [`repair`] makes such a file a finished one holding what the reader uses, and records
//!   what it dropped and cut ([`RepairRecord`]).
//! - [`shell`]: paths quoted for bash in the commands printed for the user to copy and in
//!   scripts, and the characters that may not reach a terminal raw.
//!
//! The best fitness of every generation of every run of a file:
//!
//! ```
//! # fn main() -> anyhow::Result<()> {
//! # let path = std::env::temp_dir().join(format!("gep-runfile-doc-{}.mcap", std::process::id()));
//! # use gep_runfile::{ConfigMessage, GenerationMessage, RunWriter, Sink, topics::RunTopic};
//! # let config = ConfigMessage { name: "doc".into(), seeds: vec![(0, 1)], ..Default::default() };
//! # let mut w = RunWriter::create(&path, &config)?;
//! # for generation in 0..3 {
//! #     let g = GenerationMessage { generation, best: generation as f64, ..Default::default() };
//! #     w.record(&RunTopic::Evolution.of(0), 0, &g)?;
//! #     w.flush()?;
//! # }
//! # w.finish(0, false)?;
//! let file = gep_runfile::RunFile::read(&path)?;
//! for run in &file.runs {
//!     for g in &run.generations {
//!         println!("run {} generation {}: best {}", run.run, g.generation, g.best);
//!     }
//! }
//! # assert_eq!(file.runs[0].generations.len(), 3);
//! # std::fs::remove_file(&path)?;
//! # Ok(())
//! # }
//! ```

pub mod files;
mod reader;
pub mod records;
pub mod repair;
mod repair_record;
mod scan;
pub mod scene;
pub mod shell;
pub mod topics;
mod writer;

pub use reader::{
    Attached, OwnedMessage, RunData, RunFile, TeamData, holds_nothing, read_run_file,
};
pub use records::{
    BestMessage, ConfigMessage, EffectMessage, GenerationMessage, PartnersMessage,
    PopulationMessage, Record, SummaryMessage, TeamMessage, Time,
};
pub use repair_record::RepairRecord;
pub use scan::{Cut, Damage, Item, Message, Scan, each_item, each_message};
pub use writer::{Forward, RunWriter, Sink, SinkOp, topic_root};

#[cfg(test)]
mod tests;
