//! # gep-sim: robot worlds for gepbot
//!
//! The worlds in which gepbot's controllers are evaluated: the discrete grid rooms of the
//! wall-following experiments ([`grid`]) and the continuous worlds of obstacle avoidance,
//! wall following and foraging. Each world turns a gep-core chromosome into a controller
//! and scores it through gep-core's [`Problem`](gep_core::Problem) trait.
//!
//! ```
//! use gep_sim::grid::{self, Room, WallFollowing};
//! use gep_sim::Algorithm;
//!
//! let room = Room::builtin("room2")?;
//! assert_eq!(room.wall_adjacent_count(), 64);
//! let genome = grid::genome(&Algorithm::Unigenic, 16, 1)?;
//! let task = WallFollowing::new(room);
//! assert_eq!(task.success_fitness(), 640.0);
//! # let _ = genome;
//! # Ok::<(), gep_sim::SimError>(())
//! ```
#![deny(missing_docs)]

pub mod algorithm;
pub mod continuous;
pub mod error;
pub mod grid;
pub mod network;

pub use algorithm::Algorithm;
pub use error::SimError;
