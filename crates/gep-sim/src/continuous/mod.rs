//! The continuous worlds: a disc robot with 8 IR sensors moved kinematically through static
//! scenes (parry2d queries), or dynamically on rapier2d; obstacle avoidance, wall following
//! and foraging.

mod behaviour;
mod catalogue;
mod control;
mod controller;
mod cycle;
#[cfg(feature = "dynamic")]
mod dynamic;
mod robot;
mod scene;
mod scoring;
mod semantics;
mod stagnation;
mod svg;
mod task;
mod world;

pub use catalogue::{CONTINUOUS_WORLDS, builtin};
pub use control::{ControlMode, Turn};
pub use controller::{genome, linker_template};
#[cfg(feature = "dynamic")]
pub use dynamic::DynamicBody;
pub use robot::{
    Advance, Body, KinematicBody, RobotParams, RobotState, SENSOR_ANGLES, SENSOR_NAMES, wrap,
};
pub use scene::Scene;
pub use scoring::{Cap, Coordinates, MeasuredFrom, WallPoints};
pub use semantics::{DualPrimitives, TerminalSet, Terminals, constant_name};
pub use stagnation::{Stagnation, StagnationRule};
pub use svg::render_svg;
pub use task::{
    AvoidanceParams, ContinuousTask, EndReason, EpisodeOutcome, ForagingParams, StepRecord,
    TaskKind, WallParams,
};
pub use world::{Pose, Shape, WALL_THICKNESS, World};
