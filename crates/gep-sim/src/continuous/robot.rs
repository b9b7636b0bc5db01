//! The robot: a disc with 8 infra-red range sensors on its rim, its pose and velocities,
//! and the kinematic body that moves it through a scene.

use std::f32::consts::PI;

use serde::{Deserialize, Serialize};

use super::scene::Scene;
use super::world::Pose;

/// Sensor names, counter-clockwise from the heading.
pub const SENSOR_NAMES: [&str; 8] = ["F", "FL", "L", "BL", "B", "BR", "R", "FR"];

/// Sensor angles (rad, counter-clockwise from the heading), in [`SENSOR_NAMES`] order.
pub const SENSOR_ANGLES: [f32; 8] = [
    0.0,
    PI / 4.0,
    PI / 2.0,
    3.0 * PI / 4.0,
    PI,
    5.0 * PI / 4.0,
    3.0 * PI / 2.0,
    7.0 * PI / 4.0,
];

/// The robot's fixed properties; defaults are the study's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotParams {
    /// Body radius (m). Default 0.3.
    pub radius: f32,
    /// Distance between the wheels (m). Default 0.6.
    pub wheel_base: f32,
    /// Sensor range (m): readings are capped here. Default 1.5.
    pub range: f32,
    /// Control step (s). Default 0.05.
    pub dt: f32,
    /// Mass (kg), used only in the dynamic mode. Default 50.
    pub mass: f32,
}

impl Default for RobotParams {
    fn default() -> Self {
        RobotParams {
            radius: 0.3,
            wheel_base: 0.6,
            range: 1.5,
            dt: 0.05,
            mass: 50.0,
        }
    }
}

/// The robot's changing state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    /// Pose.
    pub pose: Pose,
    /// Translational velocity (m/s), kept between steps.
    pub v: f32,
    /// Rotational velocity (rad/s), kept between steps.
    pub omega: f32,
    /// Left wheel speed (m/s, differential drive).
    pub left: f32,
    /// Right wheel speed (m/s, differential drive).
    pub right: f32,
    /// Battery level (foraging).
    pub battery: f32,
    /// Distance travelled (m).
    pub odometry: f32,
}

impl Default for Pose {
    fn default() -> Self {
        Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        }
    }
}

/// What moving for one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Advance {
    /// The body would have overlapped an obstacle (it was blocked).
    pub collided: bool,
    /// Distance moved (m).
    pub moved: f32,
}

/// Something that carries the robot through a world: senses and moves.
pub trait Body {
    /// Puts the robot at `pose`, at rest.
    fn reset(&mut self, pose: Pose);
    /// The current pose.
    fn pose(&self) -> Pose;
    /// The 8 range readings, capped at `range`.
    fn sense(&self, range: f32, out: &mut [f32; 8]);
    /// Turns by `turn` (rad) at once, then moves for `dt` with velocities `v`, `omega`.
    fn advance(&mut self, v: f32, omega: f32, turn: f32, dt: f32) -> Advance;
}

/// The kinematic body: the pose is integrated exactly as commanded and a move that would
/// overlap an obstacle is refused (the robot stays where it was).
pub struct KinematicBody<'s> {
    scene: &'s Scene,
    radius: f32,
    pose: Pose,
}

impl<'s> KinematicBody<'s> {
    /// A body of `radius` in `scene`.
    pub fn new(scene: &'s Scene, radius: f32) -> Self {
        KinematicBody {
            scene,
            radius,
            pose: Pose::default(),
        }
    }
}

impl Body for KinematicBody<'_> {
    fn reset(&mut self, pose: Pose) {
        self.pose = pose;
    }

    fn pose(&self) -> Pose {
        self.pose
    }

    #[inline]
    fn sense(&self, range: f32, out: &mut [f32; 8]) {
        let Pose { x, y, theta } = self.pose;
        let near = self.scene.near(x, y);
        for (o, a) in out.iter_mut().zip(SENSOR_ANGLES) {
            let (s, c) = (theta + a).sin_cos();
            let origin = [x + self.radius * c, y + self.radius * s];
            *o = self.scene.cast(near, origin, [c, s], range);
        }
    }

    #[inline]
    fn advance(&mut self, v: f32, omega: f32, turn: f32, dt: f32) -> Advance {
        let theta = wrap(self.pose.theta + turn + omega * dt);
        self.pose.theta = theta;
        if v == 0.0 {
            return Advance::default();
        }
        let (s, c) = theta.sin_cos();
        let (nx, ny) = (self.pose.x + v * dt * c, self.pose.y + v * dt * s);
        if self
            .scene
            .overlaps(self.scene.near(nx, ny), nx, ny, self.radius)
        {
            return Advance {
                collided: true,
                moved: 0.0,
            };
        }
        self.pose.x = nx;
        self.pose.y = ny;
        Advance {
            collided: false,
            moved: (v * dt).abs(),
        }
    }
}

/// An angle wrapped into (−π, π].
#[inline]
pub fn wrap(a: f32) -> f32 {
    let mut a = a % (2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    } else if a <= -PI {
        a += 2.0 * PI;
    }
    a
}
