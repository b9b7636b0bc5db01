//! Continuous worlds as data: a rectangular floor inside walls, obstacles (boxes, discs,
//! segments), food sources, start poses, and for wall-following rooms the cells that count.

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// A static obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// An axis-aligned box with its lower-left corner at (x, y).
    Box {
        /// Left edge (m).
        x: f32,
        /// Bottom edge (m).
        y: f32,
        /// Width (m).
        w: f32,
        /// Height (m).
        h: f32,
    },
    /// A disc.
    Disc {
        /// Centre x (m).
        x: f32,
        /// Centre y (m).
        y: f32,
        /// Radius (m).
        r: f32,
    },
    /// A thin wall from (x1, y1) to (x2, y2).
    Segment {
        /// First end, x.
        x1: f32,
        /// First end, y.
        y1: f32,
        /// Second end, x.
        x2: f32,
        /// Second end, y.
        y2: f32,
    },
}

impl Shape {
    /// The shape's bounding box (min x, min y, max x, max y).
    pub fn bounds(&self) -> [f32; 4] {
        match *self {
            Shape::Box { x, y, w, h } => [x, y, x + w, y + h],
            Shape::Disc { x, y, r } => [x - r, y - r, x + r, y + r],
            Shape::Segment { x1, y1, x2, y2 } => [x1.min(x2), y1.min(y2), x1.max(x2), y1.max(y2)],
        }
    }
}

/// A start pose: position (m) and heading (radians, counter-clockwise from +x).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x (m).
    pub x: f32,
    /// y (m).
    pub y: f32,
    /// Heading (rad).
    pub theta: f32,
}

/// A continuous world: what a TOML world file holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct World {
    /// The world's name.
    pub name: String,
    /// Floor width (m); walls enclose [0, width] × [0, height].
    pub width: f32,
    /// Floor height (m).
    pub height: f32,
    /// Obstacles inside the walls.
    #[serde(default)]
    pub obstacles: Vec<Shape>,
    /// Food source centres (foraging).
    #[serde(default)]
    pub food: Vec<[f32; 2]>,
    /// Food source radius (m). Default 0.2.
    #[serde(default = "default_food_radius")]
    pub food_radius: f32,
    /// Start poses; obstacle avoidance and foraging use the first.
    pub starts: Vec<Pose>,
    /// Wall-following rooms: side (m) of the cells that score.
    #[serde(default)]
    pub cell_size: Option<f32>,
    /// Wall-following rooms: the scoring cells (column, row from the bottom left).
    #[serde(default)]
    pub wall_cells: Vec<[u16; 2]>,
}

fn default_food_radius() -> f32 {
    0.2
}

/// The longest side (m) a world's floor may have: its scene is indexed in 1 m cells, and
/// 1000 m a side are 10^6 of them (the study's worlds are 10 to 20 m).
pub const MAX_SIDE: f32 = 1000.0;

/// Thickness (m) of the boundary walls, laid outside the floor.
pub const WALL_THICKNESS: f32 = 0.5;

impl World {
    /// Checks sizes, shapes and start poses (robot radius `radius`).
    pub fn check(&self, radius: f32) -> Result<(), SimError> {
        let err = |reason: String| {
            Err(SimError::World {
                name: self.name.clone(),
                reason,
            })
        };
        if !(self.width > 2.0 * radius && self.height > 2.0 * radius) {
            return err(format!(
                "floor {} × {} m is too small for a robot of radius {radius} m",
                self.width, self.height
            ));
        }
        if self.width > MAX_SIDE || self.height > MAX_SIDE {
            return err(format!(
                "floor {} × {} m is larger than {MAX_SIDE} m a side (the scene is indexed in 1 m cells); give width and height in (2 × radius, {MAX_SIDE}] (the study's worlds are 10 to 20 m)",
                self.width, self.height
            ));
        }
        if let Some(side) = self.cell_size {
            let cells = lattice_cells(self.width, self.height, side);
            if !(side > 0.0 && cells <= MAX_LATTICE_CELLS) {
                return err(format!(
                    "cell_size {side} must be a positive side in m that lays at most 2^26 cells over the floor (the study's 1.0)"
                ));
            }
            let (nx, ny) = ((self.width / side).ceil(), (self.height / side).ceil());
            if let Some(c) = self
                .wall_cells
                .iter()
                .find(|c| f32::from(c[0]) >= nx || f32::from(c[1]) >= ny)
            {
                return err(format!(
                    "wall cell [{}, {}] lies outside the floor of {nx} × {ny} cells of {side} m; give column and row from 0 within it",
                    c[0], c[1]
                ));
            }
        }
        for (i, s) in self.obstacles.iter().enumerate() {
            let ok = match *s {
                Shape::Box { w, h, .. } => w > 0.0 && h > 0.0,
                Shape::Disc { r, .. } => r > 0.0,
                Shape::Segment { x1, y1, x2, y2 } => (x1, y1) != (x2, y2),
            };
            let b = s.bounds();
            if !ok || b.iter().any(|v| !v.is_finite()) {
                return err(format!(
                    "obstacle {} has no area or a non-finite size",
                    i + 1
                ));
            }
        }
        if self.starts.is_empty() {
            return err("no start pose: add at least one [[starts]] with x, y, theta".into());
        }
        if self.food_radius.is_nan() || self.food_radius <= 0.0 {
            return err("food_radius must be positive".into());
        }
        Ok(())
    }

    /// Every obstacle, the four boundary walls included.
    pub fn solids(&self) -> Vec<Shape> {
        let (w, h, t) = (self.width, self.height, WALL_THICKNESS);
        let mut all = vec![
            Shape::Box {
                x: -t,
                y: -t,
                w: w + 2.0 * t,
                h: t,
            },
            Shape::Box {
                x: -t,
                y: h,
                w: w + 2.0 * t,
                h: t,
            },
            Shape::Box {
                x: -t,
                y: 0.0,
                w: t,
                h,
            },
            Shape::Box {
                x: w,
                y: 0.0,
                w: t,
                h,
            },
        ];
        all.extend_from_slice(&self.obstacles);
        all
    }
}

/// The most cells a lattice of visited coordinates may have in one episode (a team's members
/// each hold one), and a wall room's scoring mask (one byte a cell): 2^26, so the lattices of
/// an episode take at most 8 MiB and a mask 64 MiB.
pub const MAX_LATTICE_CELLS: f64 = (1u64 << 26) as f64;

/// The cells of a lattice of `side` (m) over a floor of `width` × `height` m, as
/// the lattice of an episode lays them out (infinite for a side that is not a positive number).
pub fn lattice_cells(width: f32, height: f32, side: f32) -> f64 {
    if !(side > 0.0 && side.is_finite()) {
        return f64::INFINITY;
    }
    let n = |len: f32| f64::from((len / side).ceil()) + 1.0;
    n(width) * n(height)
}
