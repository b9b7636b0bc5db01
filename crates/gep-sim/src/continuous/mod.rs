//! The continuous worlds: a disc robot with 8 IR sensors moved kinematically through static
//! scenes (parry2d queries), or dynamically on rapier2d; obstacle avoidance, wall following
//! and foraging.

mod behaviour;
mod catalogue;
mod control;
mod cycle;
#[cfg(feature = "dynamic")]
mod dynamic;
mod episode;
mod genome;
mod geometry;
mod neural;
mod noise;
mod robot;
mod scoring;
mod semantics;
mod sensors;
mod stagnation;
mod stepper;
mod svg;
mod task;
mod team;
mod team_config;
mod world;

pub use catalogue::{CONTINUOUS_WORLDS, builtin};
pub use control::{ControlMode, Turn};
#[cfg(feature = "dynamic")]
pub use dynamic::DynamicBody;
pub use episode::{Command, Episode, TeamEpisode};
pub use genome::{genome, linker_template};
pub use geometry::Geometry;
pub use neural::NO_TERMINAL;
pub use noise::{Aggregate, Noise, NoiseDraw, NoiseKey};
pub use robot::{
    Advance, Body, KinematicBody, PRESETS, Physics, Preset, RobotParams, RobotState, SENSOR_ANGLES,
    SENSOR_NAMES, SensorKind, SensorSpec, wrap,
};
pub use scoring::{Cap, Coordinates, MeasuredFrom, WallPoints};
pub use semantics::{DualPrimitives, TerminalSet, Terminals, constant_name};
pub use sensors::{SampledSensors, SampledTable, Sensors, TableSpec};
pub use stagnation::{Stagnation, StagnationRule};
pub use svg::render_svg;
pub use task::{
    AvoidanceParams, ContinuousTask, DispersionParams, EndReason, EpisodeOutcome, ForagingParams,
    StepRecord, TaskKind, Trials, WallParams, lattice_side, noise_key,
};
pub use team_config::{Team, TeamControl};
pub use world::{MAX_LATTICE_CELLS, lattice_cells};
pub use world::{Pose, Shape, WALL_THICKNESS, World};
