//! Static geometry of a world, built once and shared read-only: parry2d shapes for ray casts
//! and overlap tests, and a coarse grid that lists the shapes within reach of each cell.

use parry2d::bounding_volume::Aabb;
use parry2d::math::Vector;
use parry2d::query::{PointQuery, Ray, RayCast};
use parry2d::shape::{Ball, Segment};

use super::world::{Shape, World};

/// One solid in world coordinates.
#[derive(Clone, Debug)]
enum Solid {
    Box(Aabb),
    Disc(Vector, Ball),
    Segment(Segment),
}

impl Solid {
    fn new(s: &Shape) -> Self {
        match *s {
            Shape::Box { x, y, w, h } => {
                Solid::Box(Aabb::new(Vector::new(x, y), Vector::new(x + w, y + h)))
            }
            Shape::Disc { x, y, r } => Solid::Disc(Vector::new(x, y), Ball::new(r)),
            Shape::Segment { x1, y1, x2, y2 } => {
                Solid::Segment(Segment::new(Vector::new(x1, y1), Vector::new(x2, y2)))
            }
        }
    }

    #[inline]
    fn cast(&self, ray: &Ray, max: f32) -> Option<f32> {
        match self {
            Solid::Box(b) => b.cast_local_ray(ray, max, true),
            Solid::Disc(c, ball) => {
                let local = Ray::new(ray.origin - *c, ray.dir);
                ball.cast_local_ray(&local, max, true)
            }
            Solid::Segment(s) => s.cast_local_ray(ray, max, true),
        }
    }

    #[inline]
    fn distance(&self, p: Vector) -> f32 {
        match self {
            Solid::Box(b) => b.distance_to_local_point(p, true),
            Solid::Disc(c, ball) => ball.distance_to_local_point(p - *c, true),
            Solid::Segment(s) => s.distance_to_local_point(p, true),
        }
    }
}

/// The static scene of a world: every solid, and for each 1 m cell the solids within
/// `reach` of it (so a query touches only the few that can matter).
#[derive(Clone, Debug)]
pub struct Scene {
    solids: Vec<Solid>,
    bounds: [f32; 4],
    cell: f32,
    nx: usize,
    ny: usize,
    starts: Vec<u32>,
    lists: Vec<u16>,
    all: Vec<u16>,
}

impl Scene {
    /// Builds the scene of `world`; `reach` is the farthest a query looks from the robot's
    /// centre (sensor range + radius + a step).
    pub fn new(world: &World, reach: f32) -> Self {
        let shapes = world.solids();
        let solids: Vec<Solid> = shapes.iter().map(Solid::new).collect();
        let cell = 1.0;
        let bounds = [-1.0, -1.0, world.width + 1.0, world.height + 1.0];
        let nx = ((bounds[2] - bounds[0]) / cell).ceil() as usize;
        let ny = ((bounds[3] - bounds[1]) / cell).ceil() as usize;
        let mut starts = Vec::with_capacity(nx * ny + 1);
        let mut lists = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                starts.push(lists.len() as u32);
                let (x0, y0) = (bounds[0] + i as f32 * cell, bounds[1] + j as f32 * cell);
                let (x1, y1) = (x0 + cell, y0 + cell);
                for (k, s) in shapes.iter().enumerate() {
                    let b = s.bounds();
                    let dx = (b[0] - x1).max(x0 - b[2]).max(0.0);
                    let dy = (b[1] - y1).max(y0 - b[3]).max(0.0);
                    if (dx * dx + dy * dy).sqrt() <= reach {
                        lists.push(k as u16);
                    }
                }
            }
        }
        starts.push(lists.len() as u32);
        Scene {
            all: (0..solids.len() as u16).collect(),
            solids,
            bounds,
            cell,
            nx,
            ny,
            starts,
            lists,
        }
    }

    /// The solids that can matter for a robot centred at (x, y).
    #[inline]
    pub fn near(&self, x: f32, y: f32) -> &[u16] {
        let i = ((x - self.bounds[0]) / self.cell).floor();
        let j = ((y - self.bounds[1]) / self.cell).floor();
        if i < 0.0 || j < 0.0 || i as usize >= self.nx || j as usize >= self.ny {
            return &self.all;
        }
        let c = j as usize * self.nx + i as usize;
        &self.lists[self.starts[c] as usize..self.starts[c + 1] as usize]
    }

    /// Distance along the ray from `origin` in direction `dir` (unit) to the nearest solid
    /// among `near`, capped at `max` (0 when `origin` is inside a solid).
    #[inline]
    pub fn cast(&self, near: &[u16], origin: [f32; 2], dir: [f32; 2], max: f32) -> f32 {
        let ray = Ray::new(
            Vector::new(origin[0], origin[1]),
            Vector::new(dir[0], dir[1]),
        );
        let mut best = max;
        for &k in near {
            if let Some(t) = self.solids[k as usize].cast(&ray, best) {
                best = best.min(t);
            }
        }
        best
    }

    /// Whether a disc of radius `r` at (x, y) overlaps any solid among `near`.
    #[inline]
    pub fn overlaps(&self, near: &[u16], x: f32, y: f32, r: f32) -> bool {
        let p = Vector::new(x, y);
        near.iter()
            .any(|&k| self.solids[k as usize].distance(p) < r)
    }

    /// Distance from (x, y) to the nearest solid (0 inside one).
    pub fn distance(&self, x: f32, y: f32) -> f32 {
        let p = Vector::new(x, y);
        self.solids
            .iter()
            .map(|s| s.distance(p))
            .fold(f32::INFINITY, f32::min)
    }

    /// Number of solids, boundary walls included.
    pub fn len(&self) -> usize {
        self.solids.len()
    }

    /// Whether the scene has no solid (never: the walls are always there).
    pub fn is_empty(&self) -> bool {
        self.solids.is_empty()
    }
}
