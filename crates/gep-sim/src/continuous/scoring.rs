//! How an episode earns its points for moving to new ground: coordinate cells of a fixed
//! side, exact floating-point positions, or (wall following) coordinates near a wall with a
//! cap per start, or the room's wall-adjacent 1 m cells.

use std::collections::HashSet;

use foldhash::fast::FixedState;

use serde::{Deserialize, Serialize};

use super::geometry::Geometry;
use super::world::{Pose, World};

/// What counts as a coordinate not visited before (`[task] coordinates`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Coordinates {
    /// Square cells of side `cell` (default: half a step at the mode's top speed).
    #[default]
    Cells,
    /// Any floating-point position not occupied before (Simbad's coordinates).
    Exact,
}

/// How continuous wall following earns points (`[task] points`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallPoints {
    /// +1 per new coordinate (of side `resolution`) within `distance` of a wall, capped.
    #[default]
    Coordinates,
    /// +1 the first time the centre enters each wall-adjacent 1 m cell of the grid twin (a
    /// full lap per start for the predicate; the earlier reading).
    Cells,
}

/// Where the distance to the wall is measured from (`[task] measured_from`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeasuredFrom {
    /// The robot's centre.
    #[default]
    Centre,
    /// The robot's rim (the centre within `distance` + radius).
    Edge,
}

/// The most a start can earn from wall coordinates (`[task] cap`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cap {
    /// The room's count of wall-adjacent cells (the grid's maximum per start).
    #[default]
    Cells,
    /// No cap.
    None,
}

/// A bit set over a square lattice covering a world.
#[derive(Clone, Debug)]
pub(crate) struct Lattice {
    side: f32,
    nx: usize,
    bits: Vec<u64>,
}

impl Lattice {
    /// The lattice of cells of `side` over `world`.
    pub(crate) fn new(world: &World, side: f32) -> Self {
        let nx = (world.width / side).ceil() as usize + 1;
        let ny = (world.height / side).ceil() as usize + 1;
        Lattice {
            side,
            nx,
            bits: vec![0; (nx * ny).div_ceil(64)],
        }
    }

    /// Number of cells the bit set holds.
    pub(crate) fn len(&self) -> usize {
        self.bits.len() * 64
    }

    /// The index of cell (i, j).
    pub(crate) fn at(&self, i: usize, j: usize) -> usize {
        j * self.nx + i
    }

    /// The centre of cell k.
    fn centre(&self, k: usize) -> (f32, f32) {
        let (i, j) = (k % self.nx, k / self.nx);
        ((i as f32 + 0.5) * self.side, (j as f32 + 0.5) * self.side)
    }

    #[inline]
    pub(crate) fn index(&self, p: Pose) -> usize {
        // truncation is the floor for x ≥ 0 and saturates below 0 (and NaN) to 0, as
        // `floor().max(0.0)` would
        let i = (p.x / self.side) as usize;
        let j = (p.y / self.side) as usize;
        (j * self.nx + i.min(self.nx - 1)).min(self.len() - 1)
    }

    /// Marks cell k; true when it was new.
    #[inline]
    fn visit(&mut self, k: usize) -> bool {
        let (w, b) = (k / 64, 1u64 << (k % 64));
        let new = self.bits[w] & b == 0;
        self.bits[w] |= b;
        new
    }

    fn clear(&mut self) {
        self.bits.iter_mut().for_each(|w| *w = 0);
    }
}

/// Which cells of a lattice score (wall following), computed once per task.
#[derive(Clone, Debug)]
pub(crate) struct ScoringMask {
    lattice: Lattice,
    scores: Vec<bool>,
    cap: Option<usize>,
}

impl ScoringMask {
    /// The grid twin's wall-adjacent 1 m cells (the `cells` reading).
    pub(crate) fn wall_cells(world: &World, side: f32) -> Self {
        let lattice = Lattice::new(world, side);
        let mut scores = vec![false; lattice.len()];
        for &[i, j] in &world.wall_cells {
            scores[lattice.at(i as usize, j as usize)] = true;
        }
        ScoringMask {
            lattice,
            scores,
            cap: None,
        }
    }

    /// Coordinates of side `resolution` whose centre lies within `within` of a solid,
    /// at most `cap` of them per start.
    pub(crate) fn near_walls(
        world: &World,
        scene: &Geometry,
        resolution: f32,
        within: f32,
        cap: Option<usize>,
    ) -> Self {
        let lattice = Lattice::new(world, resolution);
        let scores = (0..lattice.len())
            .map(|k| {
                let (x, y) = lattice.centre(k);
                x < world.width && y < world.height && scene.distance(x, y) <= within
            })
            .collect();
        ScoringMask {
            lattice,
            scores,
            cap,
        }
    }
}

/// The points of one episode for moving to new ground.
pub(crate) enum Scorer<'m> {
    /// Every new cell of a lattice earns a point.
    Cells(Lattice),
    /// Every new exact position earns a point.
    Exact(HashSet<u64, FixedState>),
    /// New scoring cells of a mask earn a point, up to its cap.
    Masked {
        mask: &'m ScoringMask,
        visited: Lattice,
        earned: usize,
    },
}

impl<'m> Scorer<'m> {
    /// A scorer over new cells of `side`.
    pub(crate) fn cells(world: &World, side: f32) -> Self {
        Scorer::Cells(Lattice::new(world, side))
    }

    /// A scorer over new exact positions, room made for those of `steps` steps.
    pub(crate) fn exact(steps: usize) -> Self {
        Scorer::Exact(HashSet::with_capacity_and_hasher(
            steps + 1,
            FixedState::default(),
        ))
    }

    /// A scorer over a wall mask.
    pub(crate) fn masked(mask: &'m ScoringMask) -> Self {
        let mut visited = mask.lattice.clone();
        visited.clear();
        Scorer::Masked {
            mask,
            visited,
            earned: 0,
        }
    }

    /// The key of the coordinate of `p`: what [`Scorer::visit`] marks, and what tells
    /// whether the robot left its start.
    #[inline]
    pub(crate) fn key(&self, p: Pose) -> u64 {
        match self {
            Scorer::Cells(l) => l.index(p) as u64,
            Scorer::Exact(_) => (p.x.to_bits() as u64) << 32 | p.y.to_bits() as u64,
            Scorer::Masked { visited, .. } => visited.index(p) as u64,
        }
    }

    /// Marks the coordinate of key `k` (from [`Scorer::key`]) visited; returns the points it
    /// earns (0 or 1).
    #[inline]
    pub(crate) fn visit(&mut self, k: u64) -> f64 {
        match self {
            Scorer::Cells(l) => f64::from(u8::from(l.visit(k as usize))),
            Scorer::Exact(seen) => f64::from(u8::from(seen.insert(k))),
            Scorer::Masked {
                mask,
                visited,
                earned,
            } => {
                let k = k as usize;
                let new = visited.visit(k) && mask.scores[k];
                if new && mask.cap.is_none_or(|c| *earned < c) {
                    *earned += 1;
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};

    #[test]
    fn truncation_gives_the_lattice_index_of_the_floor() {
        let mut rng = gep_core::Prng::seed_from_u64(3);
        let edges = [
            0.0,
            -0.0,
            -0.05,
            0.1,
            1e-30,
            -1e-30,
            f32::NAN,
            f32::INFINITY,
            1e20,
        ];
        let random = (0..100_000).map(|_| rng.random_range(-5.0f32..60.0));
        for x in edges.into_iter().chain(random) {
            for side in [0.1f32, 0.25, 1.0] {
                let floor = (x / side).floor().max(0.0) as usize;
                assert_eq!((x / side) as usize, floor, "{x} / {side}");
            }
        }
    }
}
