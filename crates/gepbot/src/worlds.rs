//! The built-in worlds, described as data (what `gepbot worlds` lists and Python's
//! `gepbot.worlds()` returns).

use gep_sim::continuous::{self, CONTINUOUS_WORLDS};
use gep_sim::grid::{BUILTIN_ROOMS, Room};
use serde::Serialize;

/// One built-in world as `worlds` lists it (`--json` writes it as is; grid rooms have no
/// obstacles or food).
#[derive(Serialize)]
pub struct WorldInfo {
    /// Its name, as `--world` takes it.
    pub name: &'static str,
    /// `grid` or `continuous`.
    pub kind: &'static str,
    /// Its size in words (cells or metres).
    pub size: String,
    /// Obstacles (continuous worlds).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub obstacles: Option<usize>,
    /// Food items (continuous worlds).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub food: Option<usize>,
    /// Cells next to a wall (the wall-following predicate's count).
    pub wall_adjacent_cells: usize,
    /// Start poses.
    pub starts: usize,
}

/// Every built-in world, grid rooms first.
pub fn describe() -> anyhow::Result<Vec<WorldInfo>> {
    let mut out = Vec::new();
    for n in BUILTIN_ROOMS {
        let r = Room::builtin(n)?;
        out.push(WorldInfo {
            name: n,
            kind: "grid",
            size: format!("{}x{} cells", r.width() - 2, r.height() - 2),
            obstacles: None,
            food: None,
            wall_adjacent_cells: r.wall_adjacent_count(),
            starts: r.starts().len(),
        });
    }
    for n in CONTINUOUS_WORLDS {
        let w = continuous::builtin(n)?;
        out.push(WorldInfo {
            name: n,
            kind: "continuous",
            size: format!("{}x{} m", w.width, w.height),
            obstacles: Some(w.obstacles.len()),
            food: Some(w.food.len()),
            wall_adjacent_cells: w.wall_cells.len(),
            starts: w.starts.len(),
        });
    }
    Ok(out)
}
