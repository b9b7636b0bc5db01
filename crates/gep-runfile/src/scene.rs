//! Foxglove scene messages (foxglove.SceneUpdate, foxglove.FrameTransform) for the arena,
//! the robot, its sensor rays and its path, as typed records. Every required field is written.

use serde::{Deserialize, Serialize};

use crate::records::{Record, Time};
use crate::topics::schema;

/// An RGBA colour, each channel in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Color {
    /// Red.
    pub r: f64,
    /// Green.
    pub g: f64,
    /// Blue.
    pub b: f64,
    /// Alpha.
    pub a: f64,
}

/// A point or vector in 3D.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// A rotation as a unit quaternion.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Quaternion {
    /// A turn by `theta` about z.
    pub fn about_z(theta: f64) -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: (theta / 2.0).sin(),
            w: (theta / 2.0).cos(),
        }
    }
}

/// A position and orientation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Where.
    pub position: Vector3,
    /// Which way.
    pub orientation: Quaternion,
}

impl Pose {
    /// At (x, y, z), turned by `theta` about z.
    pub fn at(x: f64, y: f64, z: f64, theta: f64) -> Self {
        Pose {
            position: Vector3 { x, y, z },
            orientation: Quaternion::about_z(theta),
        }
    }
}

/// A box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CubePrimitive {
    /// Its centre.
    pub pose: Pose,
    /// Its size along each axis.
    pub size: Vector3,
    /// Its colour.
    pub color: Color,
}

/// A cylinder or cone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CylinderPrimitive {
    /// Its centre.
    pub pose: Pose,
    /// Its bounding box.
    pub size: Vector3,
    /// The bottom face's share of the size.
    pub bottom_scale: f64,
    /// The top face's share of the size.
    pub top_scale: f64,
    /// Its colour.
    pub color: Color,
}

/// An arrow.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArrowPrimitive {
    /// Its tail, pointing along x.
    pub pose: Pose,
    /// The shaft's length.
    pub shaft_length: f64,
    /// The shaft's diameter.
    pub shaft_diameter: f64,
    /// The head's length.
    pub head_length: f64,
    /// The head's diameter.
    pub head_diameter: f64,
    /// Its colour.
    pub color: Color,
}

/// A line strip (`type` 0), loop (1) or list of segments (2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinePrimitive {
    /// Strip, loop or list.
    #[serde(rename = "type")]
    pub kind: u8,
    /// The frame of the points.
    pub pose: Pose,
    /// Line width.
    pub thickness: f64,
    /// Whether the width is in pixels.
    pub scale_invariant: bool,
    /// The points.
    pub points: Vec<Vector3>,
    /// The colour of every point.
    pub color: Color,
    /// Per-point colours (empty: `color`).
    pub colors: Vec<Color>,
    /// Indices into `points` (empty: in order).
    pub indices: Vec<u32>,
}

/// Any primitive a gepbot scene does not draw (kept empty).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unused {}

/// One entity of a scene: what it draws, in the world frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneEntity {
    /// When.
    pub timestamp: Time,
    /// Its frame (`world`).
    pub frame_id: String,
    /// Its id (an update replaces the entity of the same id).
    pub id: String,
    /// How long it stays (0: until replaced).
    pub lifetime: Time,
    /// Whether it moves with its frame.
    pub frame_locked: bool,
    /// Key-value pairs.
    pub metadata: Vec<Unused>,
    /// Arrows.
    pub arrows: Vec<ArrowPrimitive>,
    /// Boxes.
    pub cubes: Vec<CubePrimitive>,
    /// Spheres (none).
    pub spheres: Vec<Unused>,
    /// Cylinders.
    pub cylinders: Vec<CylinderPrimitive>,
    /// Lines.
    pub lines: Vec<LinePrimitive>,
    /// Triangles (none).
    pub triangles: Vec<Unused>,
    /// Texts (none).
    pub texts: Vec<Unused>,
    /// Models (none).
    pub models: Vec<Unused>,
}

impl SceneEntity {
    /// An entity `id` at `t` in the world frame, drawing nothing yet.
    pub fn new(t: Time, id: &str) -> Self {
        SceneEntity {
            timestamp: t,
            frame_id: "world".into(),
            id: id.into(),
            lifetime: Time::default(),
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

/// `foxglove.SceneUpdate`: entities added or replaced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneUpdate {
    /// Entities removed (none).
    pub deletions: Vec<Unused>,
    /// Entities added or replaced.
    pub entities: Vec<SceneEntity>,
}

/// `foxglove.FrameTransform`: where a frame is in its parent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameTransform {
    /// When.
    pub timestamp: Time,
    /// The parent frame (`world`).
    pub parent_frame_id: String,
    /// The frame placed.
    pub child_frame_id: String,
    /// Its origin in the parent.
    pub translation: Vector3,
    /// Its rotation in the parent.
    pub rotation: Quaternion,
}

/// Foxglove messages are written with their keys in sorted order (the bytes of every run
/// file so far).
fn sorted_json<T: Serialize>(msg: &T) -> serde_json::Result<Vec<u8>> {
    serde_json::to_vec(&serde_json::to_value(msg)?)
}

impl Record for SceneUpdate {
    const SCHEMA: &'static str = schema::SCENE_UPDATE;

    fn encode(&self) -> serde_json::Result<Vec<u8>> {
        sorted_json(self)
    }
}

impl Record for FrameTransform {
    const SCHEMA: &'static str = schema::FRAME_TRANSFORM;

    fn encode(&self) -> serde_json::Result<Vec<u8>> {
        sorted_json(self)
    }
}

fn rgba(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

fn update(entity: SceneEntity) -> SceneUpdate {
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![entity],
    }
}

/// An axis-aligned box (x, y, w, h) as a cube 0.5 m tall.
pub fn cube(x: f64, y: f64, w: f64, h: f64, color: (f64, f64, f64)) -> CubePrimitive {
    CubePrimitive {
        pose: Pose::at(x + w / 2.0, y + h / 2.0, 0.25, 0.0),
        size: Vector3 { x: w, y: h, z: 0.5 },
        color: rgba(color.0, color.1, color.2, 1.0),
    }
}

/// A vertical cylinder of radius `r` and height `height` centred at (x, y).
pub fn cylinder(
    x: f64,
    y: f64,
    r: f64,
    height: f64,
    color: (f64, f64, f64, f64),
) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Pose::at(x, y, height / 2.0, 0.0),
        size: Vector3 {
            x: 2.0 * r,
            y: 2.0 * r,
            z: height,
        },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: rgba(color.0, color.1, color.2, color.3),
    }
}

/// The static arena: walls and obstacles as cubes, food as green cylinders.
pub fn arena(
    boxes: &[(f64, f64, f64, f64)],
    discs: &[(f64, f64, f64)],
    food: &[(f64, f64, f64)],
) -> SceneUpdate {
    let mut e = SceneEntity::new(Time::default(), "arena");
    let grey = (0.45, 0.45, 0.45);
    e.cubes = boxes
        .iter()
        .map(|&(x, y, w, h)| cube(x, y, w, h, grey))
        .collect();
    e.cylinders = discs
        .iter()
        .map(|&(x, y, r)| cylinder(x, y, r, 0.5, (0.45, 0.45, 0.45, 1.0)))
        .collect();
    e.cylinders.extend(
        food.iter()
            .map(|&(x, y, r)| cylinder(x, y, r, 0.1, (0.26, 0.63, 0.28, 1.0))),
    );
    update(e)
}

/// A line primitive of `kind` through `points` in the world frame.
fn line(kind: u8, thickness: f64, points: Vec<Vector3>, color: Color) -> LinePrimitive {
    LinePrimitive {
        kind,
        pose: Pose::at(0.0, 0.0, 0.0, 0.0),
        thickness,
        scale_invariant: false,
        points,
        color,
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// The robot at a step: body, heading arrow and (optionally) its IR rays as a line list;
/// each ray is (angle, rim distance, reading).
pub fn robot(
    t: Time,
    id: &str,
    (x, y, theta): (f64, f64, f64),
    radius: f64,
    rays: &[(f64, f64, f64)],
) -> SceneUpdate {
    let mut e = SceneEntity::new(t, id);
    e.cylinders = vec![cylinder(x, y, radius, 0.5, (0.12, 0.53, 0.9, 1.0))];
    e.arrows = vec![ArrowPrimitive {
        pose: Pose::at(x, y, 0.55, theta),
        shaft_length: radius,
        shaft_diameter: 0.05,
        head_length: 0.15,
        head_diameter: 0.12,
        color: rgba(0.9, 0.22, 0.21, 1.0),
    }];
    if !rays.is_empty() {
        let mut points = Vec::with_capacity(rays.len() * 2);
        for &(angle, rim, reading) in rays {
            let a = theta + angle;
            let at = |d: f64| Vector3 {
                x: x + d * a.cos(),
                y: y + d * a.sin(),
                z: 0.3,
            };
            points.push(at(rim));
            points.push(at(rim + reading));
        }
        e.lines = vec![line(2, 0.02, points, rgba(1.0, 0.6, 0.0, 0.8))];
    }
    update(e)
}

/// The whole path as a line strip.
pub fn path(t: Time, id: &str, points: &[(f64, f64)]) -> SceneUpdate {
    let mut e = SceneEntity::new(t, id);
    let pts = points
        .iter()
        .map(|&(x, y)| Vector3 { x, y, z: 0.02 })
        .collect();
    e.lines = vec![line(0, 0.04, pts, rgba(0.9, 0.22, 0.21, 1.0))];
    update(e)
}

/// The robot's frame in the world.
pub fn transform(t: Time, child: &str, x: f64, y: f64, theta: f64) -> FrameTransform {
    FrameTransform {
        timestamp: t,
        parent_frame_id: "world".into(),
        child_frame_id: child.into(),
        translation: Vector3 { x, y, z: 0.0 },
        rotation: Quaternion::about_z(theta),
    }
}
