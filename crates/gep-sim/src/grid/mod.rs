//! The grid world of the wall-following experiments (after Lazarus & Hu): rooms 1-5,
//! Boolean neighbour sensors read relative to the robot's heading, one-cell moves, and the
//! fitness of eq. 4.1.

mod controller;
mod episode;
mod heading;
mod neural;
mod render;
mod room;
mod semantics;
mod task;

pub use controller::{GridController, RegulatorReading, genome, genome_with};
pub use episode::GridEpisode;
pub use heading::{BackMove, Heading, HeadingModel};
pub use neural::{
    NETWORK_INPUTS, NETWORK_OUTPUTS, network_controller, network_input, network_moves,
};
pub use render::{render_ascii, render_room_svg};
pub use room::{BUILTIN_ROOMS, Room, Start};
pub use semantics::{ACTIONS, FUNCTIONS, GridPrimitives, GridValue, Move, SENSORS, alphabet};
pub use task::{GridParams, GridStep, IdleStops, NoAction, StartOutcome, WallFollowing};
