//! The robot's sensors as data: each of the 8 sensors' direction, range and kind (a ray that
//! reads the distance to what it meets, or a response sampled from a real robot's table), and
//! the bodies and layouts of two robots of the field, the e-puck and the Khepera.

use std::f32::consts::PI;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::geometry::Geometry;
use super::robot::{RobotParams, SENSOR_ANGLES, SensorKind};
use super::world::Pose;
use crate::error::SimError;

/// The 8 sensors resolved: directions (rad), ranges (m) and which are sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensors {
    /// Directions (rad, counter-clockwise from the heading).
    pub angles: [f32; 8],
    /// Ranges (m).
    pub ranges: [f32; 8],
    /// Bit i: sensor i reads the sampled table.
    pub sampled: u8,
    /// The longest range.
    pub reach: f32,
    /// Whether every sensor has the same range (no reading needs capping again).
    pub uniform: bool,
}

impl Sensors {
    /// The layout of `robot`: its `sensors`, or the study's (every 45°, all of `range`).
    pub fn of(robot: &RobotParams) -> Self {
        let (mut angles, mut ranges, mut sampled) = (SENSOR_ANGLES, [robot.range; 8], 0u8);
        if let Some(specs) = &robot.sensors {
            for (i, s) in specs.iter().enumerate() {
                angles[i] = s.angle.to_radians();
                ranges[i] = s.range.unwrap_or(robot.range);
                if s.kind == SensorKind::Sampled {
                    sampled |= 1 << i;
                }
            }
        }
        let reach = ranges.iter().copied().fold(0.0, f32::max);
        Sensors {
            angles,
            ranges,
            sampled,
            reach,
            uniform: ranges.iter().all(|&r| r == reach),
        }
    }

    /// Checks the layout's values; the error names the key.
    pub fn check(robot: &RobotParams) -> Result<(), SimError> {
        let Some(specs) = &robot.sensors else {
            return Ok(());
        };
        for (i, s) in specs.iter().enumerate() {
            if !s.angle.is_finite() {
                return Err(SimError::Setting {
                    key: "robot.sensors",
                    reason: format!("sensor {}: angle {} must be degrees", i + 1, s.angle),
                });
            }
            if let Some(r) = s.range
                && !(r.is_finite() && r > 0.0)
            {
                return Err(SimError::Setting {
                    key: "robot.sensors",
                    reason: format!(
                        "sensor {}: range {r} must be a positive distance in m",
                        i + 1
                    ),
                });
            }
        }
        Ok(())
    }
}

/// Infra-red responses sampled from a robot, in evorobotpy2's sample-file format: for each
/// of `distances` distances (from `first` by `step`, in the file's unit) and each of `angles`
/// directions of the object around the robot, the activation (0..1) of each of 8 sensors.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledTable {
    angles: usize,
    distances: usize,
    first: f32,
    step: f32,
    /// `values[(d * angles + a) * 8 + s]`.
    values: Vec<f32>,
}

impl SampledTable {
    /// Parses a sample file: a header line `8 nangles ndistances first step`, then for each
    /// distance a line `TURN t` and `nangles` lines of 8 activations, then `END`. Lines
    /// starting with `#` or `//` are comments. The error says which line is wrong.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#') && !l.starts_with("//"));
        let (n, header) = lines
            .next()
            .ok_or("the file is empty; it needs a header line `8 nangles ndistances first step`")?;
        let h: Vec<f64> = header
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|_| {
                format!("line {n}: the header must be 5 numbers `8 nangles ndistances first step`")
            })?;
        let [sensors, angles, distances, first, step] = h[..] else {
            return Err(format!(
                "line {n}: the header must be 5 numbers `8 nangles ndistances first step`, not {}",
                h.len()
            ));
        };
        if sensors != 8.0 {
            return Err(format!(
                "line {n}: the table has {sensors} sensors; gepbot's robots have 8"
            ));
        }
        let whole = |v: f64| (1.0..=100_000.0).contains(&v) && v.fract() == 0.0;
        let positive = step.is_finite() && step > 0.0 && first.is_finite() && first >= 0.0;
        if !whole(angles) || !whole(distances) || !positive {
            return Err(format!(
                "line {n}: nangles and ndistances must be whole numbers from 1, first 0 or more and step positive"
            ));
        }
        let (angles, distances) = (angles as usize, distances as usize);
        let mut values = Vec::with_capacity(angles * distances * 8);
        for d in 0..distances {
            match lines.next() {
                Some((_, l)) if l.split_whitespace().next() == Some("TURN") => {}
                Some((n, _)) => {
                    return Err(format!(
                        "line {n}: expected `TURN {d}` (distance {} of {distances})",
                        d + 1
                    ));
                }
                None => {
                    return Err(format!(
                        "the file ends at distance {d} of {distances}: it is truncated"
                    ));
                }
            }
            for a in 0..angles {
                let Some((n, l)) = lines.next() else {
                    return Err(format!(
                        "the file ends at distance {d}, angle {a}: it is truncated"
                    ));
                };
                let row: Vec<f32> = l
                    .split_whitespace()
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("line {n}: 8 numbers expected"))?;
                if row.len() != 8 || row.iter().any(|v| !(0.0..=1.0).contains(v)) {
                    return Err(format!("line {n}: 8 activations from 0 to 1 expected"));
                }
                values.extend(row);
            }
        }
        match lines.next() {
            Some((_, "END")) | None => {}
            Some((n, _)) => {
                return Err(format!(
                    "line {n}: expected END after {distances} distances"
                ));
            }
        }
        Ok(SampledTable {
            angles,
            distances,
            first: first as f32,
            step: step as f32,
            values,
        })
    }

    /// The 8 activations of an object whose nearest point is `gap` (file units) beyond the
    /// robot's rim, in direction index `angle`; `None` beyond the table's last distance.
    fn row(&self, gap: f32, angle: usize) -> Option<&[f32]> {
        let d = ((gap - self.first) / self.step).round().max(0.0);
        if d.is_nan() || d >= self.distances as f32 {
            return None;
        }
        let at = (d as usize * self.angles + angle) * 8;
        Some(&self.values[at..at + 8])
    }
}

/// How a table is read in a world (`noise.table`): its files, their unit and direction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    /// The sample file of walls and boxes, relative to the config.
    pub wall: String,
    /// The sample file of discs (cylinders); default the wall file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cylinder: Option<String>,
    /// Metres per unit of the file's distances. Default 0.001 (evorobotpy2's mm).
    #[serde(default = "millimetre")]
    pub unit: f32,
    /// Whether the file's angle index runs clockwise. Default false.
    #[serde(default)]
    pub clockwise: bool,
}

fn millimetre() -> f32 {
    0.001
}

/// A loaded table and how to read it.
#[derive(Clone, Debug)]
pub struct SampledSensors {
    wall: Arc<SampledTable>,
    cylinder: Arc<SampledTable>,
    unit: f32,
    clockwise: bool,
}

impl SampledSensors {
    /// The tables of walls and of discs, read with `spec`'s unit and direction.
    pub fn new(wall: SampledTable, cylinder: Option<SampledTable>, spec: &TableSpec) -> Self {
        let wall = Arc::new(wall);
        SampledSensors {
            cylinder: cylinder.map_or_else(|| wall.clone(), Arc::new),
            wall,
            unit: spec.unit,
            clockwise: spec.clockwise,
        }
    }

    /// The farthest an object can be from the rim and still be read (m).
    pub fn reach(&self) -> f32 {
        let far = |t: &SampledTable| (t.first + t.step * t.distances as f32) * self.unit;
        far(&self.wall).max(far(&self.cylinder))
    }

    /// Writes the readings of the sampled sensors (bits of `sensors.sampled`) at `pose`: every
    /// solid within reach adds its row's activations (capped at 1), read as range × (1 − a).
    pub fn read(
        &self,
        scene: &Geometry,
        pose: Pose,
        radius: f32,
        sensors: &Sensors,
        out: &mut [f32],
    ) {
        let mut act = [0.0f32; 8];
        let within = radius + self.reach();
        scene.nearest_points(pose.x, pose.y, within, |distance, direction, disc| {
            let table = if disc { &self.cylinder } else { &self.wall };
            let mut rel = (direction - pose.theta).rem_euclid(2.0 * PI);
            if self.clockwise {
                rel = (2.0 * PI - rel).rem_euclid(2.0 * PI);
            }
            let angle = ((rel / (2.0 * PI)) * table.angles as f32).round() as usize % table.angles;
            if let Some(row) = table.row((distance - radius) / self.unit, angle) {
                for (a, v) in act.iter_mut().zip(row) {
                    *a += v;
                }
            }
        });
        for (i, (o, a)) in out.iter_mut().zip(act).enumerate() {
            if sensors.sampled & (1 << i) != 0 {
                *o = sensors.ranges[i] * (1.0 - a.min(1.0));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuous::Preset;

    fn table(
        angles: usize,
        distances: usize,
        value: impl Fn(usize, usize, usize) -> f32,
    ) -> String {
        let mut s = format!("8 {angles} {distances} 5 2\n");
        for d in 0..distances {
            s += &format!("TURN {d}\r\n");
            for a in 0..angles {
                let row: Vec<String> = (0..8).map(|k| format!("{:.3}", value(d, a, k))).collect();
                s += &row.join(" ");
                s += "\r\n";
            }
        }
        s + "END\r\n"
    }

    #[test]
    fn a_sample_file_parses_and_reads_by_distance_and_angle() {
        let text = table(
            4,
            3,
            |d, a, k| if k == a { 0.9 - 0.3 * d as f32 } else { 0.0 },
        );
        let t = SampledTable::parse(&text).unwrap();
        // gap 5 mm is distance 0, 7 mm distance 1, beyond 5 + 2·3 - 1 none
        assert_eq!(t.row(5.0, 2).unwrap()[2], 0.9);
        assert!((t.row(7.2, 1).unwrap()[1] - 0.6).abs() < 1e-6);
        assert_eq!(
            t.row(0.0, 0).unwrap()[0],
            0.9,
            "nearer than the first distance: the first"
        );
        assert!(t.row(12.0, 0).is_none());
    }

    #[test]
    fn a_bad_sample_file_says_which_line() {
        let good = table(2, 2, |_, _, _| 0.5);
        let e = SampledTable::parse(&good.replace("8 2 2 5 2", "6 2 2 5 2")).unwrap_err();
        assert!(e.contains("6 sensors"), "{e}");
        let cut: String = good.lines().take(4).collect::<Vec<_>>().join("\n");
        let e = SampledTable::parse(&cut).unwrap_err();
        assert!(e.contains("truncated"), "{e}");
        let e = SampledTable::parse(&good.replacen("0.500", "1.500", 1)).unwrap_err();
        assert!(e.starts_with("line 3:"), "{e}");
        assert!(SampledTable::parse("").is_err());
    }

    #[test]
    fn a_sampled_sensor_reads_the_row_of_the_wall_it_faces() {
        // 8 directions; an object in direction a excites sensor a fully at every distance
        let text = table(8, 20, |_, a, k| if k == a { 1.0 } else { 0.0 });
        let spec = TableSpec {
            wall: String::new(),
            cylinder: None,
            unit: 0.001,
            clockwise: false,
        };
        let sampled = SampledSensors::new(SampledTable::parse(&text).unwrap(), None, &spec);
        let robot = Preset::Khepera.robot();
        let sensors = Sensors {
            sampled: u8::MAX,
            ..Sensors::of(&robot)
        };
        let world = crate::continuous::builtin("arena1m").unwrap();
        let scene = Geometry::new(&world, 1.0);
        // 12.5 mm from the west wall, facing it (west, π): the wall is straight ahead
        let pose = Pose {
            x: 0.04,
            y: 0.5,
            theta: PI,
        };
        let mut out = [f32::NAN; 8];
        sampled.read(&scene, pose, robot.radius, &sensors, &mut out);
        assert_eq!(out[0], 0.0, "the front sensor sees the wall: {out:?}");
        assert!(out[1..].iter().all(|&r| r == robot.range), "{out:?}");
        // turned left by 90°, the wall is on the right: direction index 6 (270°)
        let left = Pose {
            theta: -PI / 2.0,
            ..pose
        };
        sampled.read(&scene, left, robot.radius, &sensors, &mut out);
        assert_eq!(out[6], 0.0, "{out:?}");
        // beyond the table's last distance (5 + 2·20 mm) nothing is seen
        let far = Pose { x: 0.2, ..pose };
        sampled.read(&scene, far, robot.radius, &sensors, &mut out);
        assert!(out.iter().all(|&r| r == robot.range), "{out:?}");
    }

    #[test]
    fn presets_are_ordered_counter_clockwise_from_the_heading() {
        for p in [Preset::EPuck, Preset::Khepera] {
            let r = p.robot();
            let s = Sensors::of(&r);
            let ccw: Vec<f32> = s.angles.iter().map(|a| a.rem_euclid(2.0 * PI)).collect();
            assert!(ccw[..7].windows(2).all(|w| w[0] <= w[1]), "{p:?} {ccw:?}");
            assert!(s.uniform && s.reach == r.range);
            assert!(Sensors::check(&r).is_ok());
        }
    }
}
