//! Control modes: how the terminal a program returns changes the robot's velocities.

use serde::{Deserialize, Serialize};

use super::robot::{RobotParams, RobotState, wrap};

/// What a turn terminal does to the translational velocity (`[control] turn`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Turn {
    /// The robot turns and moves on at its current v (the robot keeps v and ω between
    /// steps, as the study's simulator did).
    #[default]
    KeepsSpeed,
    /// A turn stops the translation: v = 0 until F or B sets it again (a turn on the spot).
    OnTheSpot,
}

/// How program results drive the robot.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ControlMode {
    /// F: v = +speed; B: v = −speed; another sensor terminal turns the heading by that
    /// sensor's angle at once and the robot moves on at its current v.
    Actions {
        /// V (m/s): 2.0 or 0.8 in the study.
        speed: f32,
        /// What a turn does to v. Default `keeps-speed`.
        #[serde(default)]
        turn: Turn,
    },
    /// F/B: v = the front/back reading (m/s); FL, L, BL: ω = +reading (rad/s);
    /// FR, R, BR: ω = −reading.
    SensorVelocity {
        /// What a turn does to v. Default `keeps-speed`.
        #[serde(default)]
        turn: Turn,
    },
    /// Two genes: each returned terminal's reading is one wheel's speed (gene 1 left).
    DifferentialDrive,
}

impl ControlMode {
    /// The action mode at `speed` m/s, turns keeping the speed.
    pub fn actions(speed: f32) -> Self {
        ControlMode::Actions {
            speed,
            turn: Turn::KeepsSpeed,
        }
    }

    /// The sensor-velocity mode, turns keeping the speed.
    pub fn sensor_velocity() -> Self {
        ControlMode::SensorVelocity {
            turn: Turn::KeepsSpeed,
        }
    }

    /// The fastest the robot can go (m/s): V, or the sensor range for reading-driven modes.
    pub fn top_speed(&self, robot: &RobotParams) -> f32 {
        match *self {
            ControlMode::Actions { speed, .. } => speed,
            _ => robot.range,
        }
    }

    /// Number of program outputs the mode reads.
    pub fn outputs(&self) -> usize {
        match self {
            ControlMode::DifferentialDrive => 2,
            _ => 1,
        }
    }

    /// Applies the returned terminals `out` (with their `readings`) to the robot's velocities;
    /// returns an instant turn (rad) by the returned sensor's angle among `angles`. A result
    /// that is no sensor terminal changes nothing.
    #[inline]
    pub fn apply(
        &self,
        robot: &RobotParams,
        angles: &[f32; 8],
        state: &mut RobotState,
        out: &[u16],
        readings: &[f32],
    ) -> f32 {
        match *self {
            ControlMode::Actions { speed, turn } => match out[0] {
                0 => {
                    state.v = speed;
                    0.0
                }
                4 => {
                    state.v = -speed;
                    0.0
                }
                i @ 1..=7 => {
                    if turn == Turn::OnTheSpot {
                        state.v = 0.0;
                    }
                    wrap(angles[i as usize])
                }
                _ => 0.0,
            },
            ControlMode::SensorVelocity { turn } => {
                let on_the_spot = turn == Turn::OnTheSpot;
                match out[0] {
                    0 => state.v = readings[0],
                    4 => state.v = -readings[4],
                    i @ (1..=3 | 5..=7) => {
                        let sign = if i < 4 { 1.0 } else { -1.0 };
                        state.omega = sign * readings[i as usize];
                        if on_the_spot {
                            state.v = 0.0;
                        }
                    }
                    _ => {}
                }
                0.0
            }
            ControlMode::DifferentialDrive => {
                let left = if out[0] < 8 {
                    readings[out[0] as usize]
                } else {
                    state.left
                };
                let right = if out[1] < 8 {
                    readings[out[1] as usize]
                } else {
                    state.right
                };
                set_wheels(robot, state, left, right);
                0.0
            }
        }
    }

    /// Sets the wheels' speeds `[left, right]` (m/s) and the velocities they give; no turn.
    #[inline]
    pub fn drive_wheels(
        &self,
        robot: &RobotParams,
        state: &mut RobotState,
        wheels: [f32; 2],
    ) -> f32 {
        set_wheels(robot, state, wheels[0], wheels[1]);
        0.0
    }
}

/// Sets the wheel speeds (m/s) `left` and `right`, and the velocities they make.
#[inline(always)]
pub(super) fn set_wheels(robot: &RobotParams, state: &mut RobotState, left: f32, right: f32) {
    state.left = left;
    state.right = right;
    state.v = 0.5 * (state.left + state.right);
    state.omega = (state.right - state.left) / robot.wheel_base;
}

/// What a controller decides in a step: the returned terminal(s) (one per output), or (a
/// network under differential drive) the two wheel speeds, which the control mode then
/// does not read from the terminals.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Decision {
    pub(crate) out: [u16; 2],
    pub(crate) wheels: Option<[f32; 2]>,
}
