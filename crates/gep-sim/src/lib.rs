//! # gep-sim: robot worlds for gepbot
//!
//! The worlds in which gepbot's controllers are evaluated: the discrete grid rooms of the
//! wall-following experiments and the continuous worlds of obstacle avoidance, wall following
//! and foraging. Each world turns a gep-core chromosome into a controller and scores it.
#![deny(missing_docs)]
