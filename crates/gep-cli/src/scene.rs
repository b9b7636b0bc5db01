//! Foxglove scene messages (foxglove.SceneUpdate, foxglove.FrameTransform) for the arena,
//! the robot, its sensor rays and its path. Every required field is written.

use serde_json::{Value, json};

use crate::record::Time;

/// A colour.
fn rgba(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A pose at (x, y, z) turned by `theta` about z.
fn pose(x: f64, y: f64, z: f64, theta: f64) -> Value {
    json!({
        "position": {"x": x, "y": y, "z": z},
        "orientation": {"x": 0.0, "y": 0.0, "z": (theta / 2.0).sin(), "w": (theta / 2.0).cos()}
    })
}

/// An entity with every list empty; callers fill what they draw.
fn entity(t: Time, id: &str) -> serde_json::Map<String, Value> {
    let mut e = serde_json::Map::new();
    e.insert("timestamp".into(), json!(t));
    e.insert("frame_id".into(), json!("world"));
    e.insert("id".into(), json!(id));
    e.insert("lifetime".into(), json!({"sec": 0, "nsec": 0}));
    e.insert("frame_locked".into(), json!(false));
    e.insert("metadata".into(), json!([]));
    for k in [
        "arrows",
        "cubes",
        "spheres",
        "cylinders",
        "lines",
        "triangles",
        "texts",
        "models",
    ] {
        e.insert(k.into(), json!([]));
    }
    e
}

fn update(entities: Vec<Value>) -> Value {
    json!({"deletions": [], "entities": entities})
}

/// An axis-aligned box (x, y, w, h) as a cube 0.5 m tall.
pub fn cube(x: f64, y: f64, w: f64, h: f64, color: (f64, f64, f64)) -> Value {
    json!({
        "pose": pose(x + w / 2.0, y + h / 2.0, 0.25, 0.0),
        "size": {"x": w, "y": h, "z": 0.5},
        "color": rgba(color.0, color.1, color.2, 1.0)
    })
}

/// A vertical cylinder of radius `r` and height `height` centred at (x, y).
pub fn cylinder(x: f64, y: f64, r: f64, height: f64, color: (f64, f64, f64, f64)) -> Value {
    json!({
        "pose": pose(x, y, height / 2.0, 0.0),
        "size": {"x": 2.0 * r, "y": 2.0 * r, "z": height},
        "bottom_scale": 1.0,
        "top_scale": 1.0,
        "color": rgba(color.0, color.1, color.2, color.3)
    })
}

/// The static arena: walls and obstacles as cubes, food as green cylinders.
pub fn arena(
    boxes: &[(f64, f64, f64, f64)],
    discs: &[(f64, f64, f64)],
    food: &[(f64, f64, f64)],
) -> Value {
    let mut e = entity(Time::default(), "arena");
    let grey = (0.45, 0.45, 0.45);
    e.insert(
        "cubes".into(),
        boxes
            .iter()
            .map(|&(x, y, w, h)| cube(x, y, w, h, grey))
            .collect(),
    );
    let mut cyl: Vec<Value> = discs
        .iter()
        .map(|&(x, y, r)| cylinder(x, y, r, 0.5, (0.45, 0.45, 0.45, 1.0)))
        .collect();
    cyl.extend(
        food.iter()
            .map(|&(x, y, r)| cylinder(x, y, r, 0.1, (0.26, 0.63, 0.28, 1.0))),
    );
    e.insert("cylinders".into(), Value::Array(cyl));
    update(vec![Value::Object(e)])
}

/// The robot at a step: body, heading arrow and (optionally) its IR rays as a line list.
pub fn robot(
    t: Time,
    id: &str,
    x: f64,
    y: f64,
    theta: f64,
    radius: f64,
    rays: &[(f64, f64, f64)],
) -> Value {
    let mut e = entity(t, id);
    e.insert(
        "cylinders".into(),
        json!([cylinder(x, y, radius, 0.5, (0.12, 0.53, 0.9, 1.0))]),
    );
    e.insert(
        "arrows".into(),
        json!([{
            "pose": pose(x, y, 0.55, theta),
            "shaft_length": radius,
            "shaft_diameter": 0.05,
            "head_length": 0.15,
            "head_diameter": 0.12,
            "color": rgba(0.9, 0.22, 0.21, 1.0)
        }]),
    );
    if !rays.is_empty() {
        let mut points = Vec::with_capacity(rays.len() * 2);
        for &(angle, rim, reading) in rays {
            let a = theta + angle;
            points.push(json!({"x": x + rim * a.cos(), "y": y + rim * a.sin(), "z": 0.3}));
            let d = rim + reading;
            points.push(json!({"x": x + d * a.cos(), "y": y + d * a.sin(), "z": 0.3}));
        }
        e.insert(
            "lines".into(),
            json!([{
                "type": 2,
                "pose": pose(0.0, 0.0, 0.0, 0.0),
                "thickness": 0.02,
                "scale_invariant": false,
                "points": points,
                "color": rgba(1.0, 0.6, 0.0, 0.8),
                "colors": [],
                "indices": []
            }]),
        );
    }
    update(vec![Value::Object(e)])
}

/// The whole path as a line strip.
pub fn path(t: Time, id: &str, points: &[(f64, f64)]) -> Value {
    let mut e = entity(t, id);
    let pts: Vec<Value> = points
        .iter()
        .map(|&(x, y)| json!({"x": x, "y": y, "z": 0.02}))
        .collect();
    e.insert(
        "lines".into(),
        json!([{
            "type": 0,
            "pose": pose(0.0, 0.0, 0.0, 0.0),
            "thickness": 0.04,
            "scale_invariant": false,
            "points": pts,
            "color": rgba(0.9, 0.22, 0.21, 1.0),
            "colors": [],
            "indices": []
        }]),
    );
    update(vec![Value::Object(e)])
}

/// The robot's frame in the world.
pub fn transform(t: Time, child: &str, x: f64, y: f64, theta: f64) -> Value {
    json!({
        "timestamp": t,
        "parent_frame_id": "world",
        "child_frame_id": child,
        "translation": {"x": x, "y": y, "z": 0.0},
        "rotation": {"x": 0.0, "y": 0.0, "z": (theta / 2.0).sin(), "w": (theta / 2.0).cos()}
    })
}
