//! The robot: a disc with 8 infra-red range sensors on its rim, its pose and velocities,
//! and the kinematic body that moves it through a scene.

use std::f32::consts::PI;

use serde::{Deserialize, Serialize};

use super::geometry::Geometry;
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
    /// Top wheel speed (m/s): each wheel's speed is capped here. Default none (the study's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub top_speed: Option<f32>,
    /// The 8 sensors (`[[robot.sensors]]` angle, range, kind), counter-clockwise from the
    /// heading. Default the study's: every 45° from the heading, all of `range`.
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "eight_sensors"
    )]
    pub sensors: Option<[SensorSpec; 8]>,
    /// The real robot whose body and sensors the other keys start from (`e-puck`,
    /// `khepera`); keys given beside it override its values.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preset: Option<Preset>,
}

/// `robot.sensors` as given: exactly 8 sensors, or an error saying so (serde's array reads
/// the first 8 of a longer list and drops the rest without a word).
fn eight_sensors<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<Option<[SensorSpec; 8]>, D::Error> {
    let given = Vec::<SensorSpec>::deserialize(d)?;
    let n = given.len();
    given.try_into().map(Some).map_err(|_: Vec<SensorSpec>| {
        serde::de::Error::custom(format!(
            "{n} sensors given; a robot has exactly 8 (F, FL, L, BL, B, BR, R, FR, counter-clockwise from the heading): give 8 [[robot.sensors]]"
        ))
    })
}

impl Default for RobotParams {
    fn default() -> Self {
        RobotParams {
            radius: 0.3,
            wheel_base: 0.6,
            range: 1.5,
            dt: 0.05,
            mass: 50.0,
            top_speed: None,
            sensors: None,
            preset: None,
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
    fn sense(&mut self, range: f32, out: &mut [f32; 8]);
    /// The readings of the sensors whose bit is set in `used` (bit i: [`SENSOR_NAMES`]`[i]`);
    /// the others are left as they are.
    fn sense_some(&mut self, range: f32, used: u8, out: &mut [f32; 8]) {
        let mut all = [0.0; 8];
        self.sense(range, &mut all);
        for (i, (o, a)) in out.iter_mut().zip(all).enumerate() {
            if used & (1 << i) != 0 {
                *o = a;
            }
        }
    }
    /// Turns by `turn` (rad) at once, then moves for `dt` with velocities `v`, `omega`.
    fn advance(&mut self, v: f32, omega: f32, turn: f32, dt: f32) -> Advance;
}

/// The kinematic body: the pose is integrated exactly as commanded and a move that would
/// overlap an obstacle is refused (the robot stays where it was).
pub struct KinematicBody<'s> {
    scene: &'s Geometry,
    radius: f32,
    pose: Pose,
    rays: RayDirections,
    heading: (f32, (f32, f32)),
}

/// The sensors' directions (sin, cos) for the last heading they were asked at, kept while
/// the heading stays the same bits (a robot driving straight), so they are computed once.
#[derive(Clone, Copy, Debug)]
struct RayDirections {
    theta: f32,
    known: u8,
    sin_cos: [(f32, f32); 8],
    angles: [f32; 8],
}

impl RayDirections {
    fn new(angles: [f32; 8]) -> Self {
        RayDirections {
            theta: f32::NAN,
            known: 0,
            sin_cos: [(0.0, 1.0); 8],
            angles,
        }
    }

    /// The directions at heading `theta`, computed for at least the sensors in `used`.
    #[inline]
    fn at(&mut self, theta: f32, used: u8) -> &[(f32, f32); 8] {
        if theta.to_bits() != self.theta.to_bits() {
            self.theta = theta;
            self.known = 0;
        }
        let missing = used & !self.known;
        if missing != 0 {
            for (i, (sc, a)) in self.sin_cos.iter_mut().zip(self.angles).enumerate() {
                if missing & (1 << i) != 0 {
                    *sc = (theta + a).sin_cos();
                }
            }
            self.known |= missing;
        }
        &self.sin_cos
    }
}

impl<'s> KinematicBody<'s> {
    /// A body of `radius` in `scene`, its sensors at the study's angles.
    pub fn new(scene: &'s Geometry, radius: f32) -> Self {
        Self::with_sensors(scene, radius, SENSOR_ANGLES)
    }

    /// A body of `radius` in `scene` whose sensors look at `angles` (rad from the heading).
    pub fn with_sensors(scene: &'s Geometry, radius: f32, angles: [f32; 8]) -> Self {
        KinematicBody {
            scene,
            radius,
            pose: Pose::default(),
            rays: RayDirections::new(angles),
            heading: (f32::NAN, (0.0, 1.0)),
        }
    }

    /// (sin, cos) of the heading `theta`, computed again only when it changed.
    #[inline]
    fn heading(&mut self, theta: f32) -> (f32, f32) {
        if theta.to_bits() != self.heading.0.to_bits() {
            self.heading = (theta, theta.sin_cos());
        }
        self.heading.1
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
    fn sense(&mut self, range: f32, out: &mut [f32; 8]) {
        self.sense_some(range, u8::MAX, out);
    }

    #[inline(always)]
    fn sense_some(&mut self, range: f32, used: u8, out: &mut [f32; 8]) {
        let Pose { x, y, theta } = self.pose;
        let near = self.scene.near(x, y);
        let rays = self.rays.at(theta, used);
        for (i, (o, &(s, c))) in out.iter_mut().zip(rays).enumerate() {
            if used & (1 << i) != 0 {
                let origin = [x + self.radius * c, y + self.radius * s];
                *o = self.scene.cast(near, origin, [c, s], range);
            }
        }
    }

    #[inline(always)]
    fn advance(&mut self, v: f32, omega: f32, turn: f32, dt: f32) -> Advance {
        let theta = wrap(self.pose.theta + turn + omega * dt);
        self.pose.theta = theta;
        if v == 0.0 {
            return Advance::default();
        }
        let (s, c) = self.heading(theta);
        let (nx, ny) = (self.pose.x + v * dt * c, self.pose.y + v * dt * s);
        let near = self.scene.near(nx, ny);
        if self.scene.overlaps(near, nx, ny, self.radius) {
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
    if a > -PI && a <= PI {
        // already wrapped: the remainder below would return it unchanged (fmod is exact)
        return a;
    }
    let mut a = a % (2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    } else if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

/// How a sensor reads (`robot.sensors[i].kind`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorKind {
    /// The distance along its ray to the first solid, capped at its range (the study's).
    #[default]
    Ray,
    /// The response of a sampled table (`noise.table`), as evorobotpy2 reads its sample
    /// files, as a distance: range × (1 − activation).
    Sampled,
}

/// One sensor: where it looks, how far, and how it reads.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Direction (degrees, counter-clockwise from the heading); it sits on the rim there.
    pub angle: f32,
    /// Range (m); default `robot.range`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<f32>,
    /// `ray` (default) or `sampled`.
    #[serde(default)]
    pub kind: SensorKind,
}

/// A robot of the field: its body and its 8 infra-red sensors (`robot.preset`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preset {
    /// The e-puck (EPFL / GCtronic): 74 mm across, 8 IR proximity sensors of about 4 cm.
    EPuck,
    /// The Khepera I (K-Team), the robot of Nolfi and Floreano's experiments: 55 mm across,
    /// 6 IR sensors in front and 2 behind, of about 5 cm.
    Khepera,
}

/// The names of the presets, as a config gives them.
pub const PRESETS: [&str; 2] = ["e-puck", "khepera"];

impl Preset {
    /// The preset of this name.
    pub fn named(name: &str) -> Option<Preset> {
        match name {
            "e-puck" => Some(Preset::EPuck),
            "khepera" => Some(Preset::Khepera),
            _ => None,
        }
    }

    /// The robot: body sizes, top speed, sensor range and the 8 sensors in counter-clockwise
    /// order from the heading (slot i takes the terminal of the study's i-th direction: F,
    /// FL, L, BL, B, BR, R, FR), the control step the study's 0.05 s.
    ///
    /// - e-puck: diameter 74 mm, 150 g, sensors ps0..ps7 at 1.27, 0.77, 0, 5.21, 4.21, π,
    ///   2.37, 1.87 rad with forward at π/2, range 4 cm (Webots guide, "e-puck", Cyberbotics);
    ///   wheels 53 mm apart, top speed 1000 steps/s = 0.128 m/s (e-puck.org "Mechanics";
    ///   GCtronic: 1000 steps are 12.8 cm).
    /// - Khepera I: diameter 55 mm (K-Team; Mondada, Franzi & Ienne 1993), sensors pointing
    ///   90, 45, 0, 0, −45, −90, 180, 180° (Player's khepera driver poses), readings 0 beyond
    ///   5 cm (Webots khepera1 proto), wheels 53 mm apart and 144 mm/s top speed (the Khepera
    ///   of evorobotpy2's `initRobot`), mass 70 g. The two front and two back sensors point
    ///   the same way 12 and 20 mm apart; here each sits on the rim at its direction.
    pub fn robot(self) -> RobotParams {
        let specs = |deg: [f32; 8], range: f32| {
            deg.map(|angle| SensorSpec {
                angle,
                range: Some(range),
                kind: SensorKind::Ray,
            })
        };
        match self {
            // counter-clockwise from the heading: ps7, ps6, ps5, ps4, ps3, ps2, ps1, ps0
            Preset::EPuck => RobotParams {
                radius: 0.037,
                wheel_base: 0.053,
                range: 0.04,
                mass: 0.15,
                top_speed: Some(0.128),
                sensors: Some(specs(
                    [17.19, 45.84, 90.0, 151.26, -151.48, -90.0, -45.84, -17.19],
                    0.04,
                )),
                preset: Some(self),
                ..RobotParams::default()
            },
            // counter-clockwise from the heading: ds2, ds1, ds0, ds7, ds6, ds5, ds4, ds3
            Preset::Khepera => RobotParams {
                radius: 0.0275,
                wheel_base: 0.053,
                range: 0.05,
                mass: 0.07,
                top_speed: Some(0.144),
                sensors: Some(specs(
                    [0.0, 45.0, 90.0, 180.0, 180.0, -90.0, -45.0, 0.0],
                    0.05,
                )),
                preset: Some(self),
                ..RobotParams::default()
            },
        }
    }
}

/// Which body carries the robots in continuous worlds (`physics`), chosen once, in the task.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Physics {
    /// Hand-stepped kinematic robot with parry2d queries (fast; the study's model).
    #[default]
    Kinematic,
    /// A rapier2d rigid body with contacts resolved by the physics pipeline.
    Dynamic,
}

impl Physics {
    /// What a control step costs against a kinematic one (rapier's are about 10 times,
    /// BENCHMARKS.md).
    pub fn step_cost(self) -> f64 {
        match self {
            Physics::Kinematic => 1.0,
            Physics::Dynamic => 10.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The remainder form of [`wrap`], without its shortcut.
    fn wrap_by_remainder(a: f32) -> f32 {
        let mut a = a % (2.0 * PI);
        if a > PI {
            a -= 2.0 * PI;
        } else if a <= -PI {
            a += 2.0 * PI;
        }
        a
    }

    #[test]
    fn wrap_gives_the_remainder_form_bit_for_bit() {
        let mut rng = gep_core::Prng::seed_from_u64(5);
        let edges = [
            0.0,
            -0.0,
            PI,
            -PI,
            2.0 * PI,
            -2.0 * PI,
            f32::NAN,
            f32::INFINITY,
        ];
        let edges = edges.into_iter().flat_map(|e| {
            let b = e.to_bits();
            [
                e,
                f32::from_bits(b.wrapping_add(1)),
                f32::from_bits(b.wrapping_sub(1)),
            ]
        });
        let random = (0..100_000).map(|_| rng.random_range(-8.0f32..8.0));
        for a in edges.chain(random) {
            assert_eq!(wrap(a).to_bits(), wrap_by_remainder(a).to_bits(), "{a}");
        }
    }
}
