//! `gepbot worlds` and `gepbot show`: the built-in worlds, listed and drawn.

use gep_sim::continuous::{self, CONTINUOUS_WORLDS};
use gep_sim::grid::{self, BUILTIN_ROOMS, Room};
use serde::Serialize;

use crate::cli::{ShowArgs, WorldsArgs};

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

/// Lists the worlds.
pub fn list(a: WorldsArgs) -> anyhow::Result<()> {
    let worlds = describe()?;
    if a.json {
        println!("{}", crate::output::sorted_json(&worlds)?);
        return Ok(());
    }
    println!(
        "{:<8} {:<11} {:<12} {:>9} {:>5} {:>13} {:>6}",
        "name", "kind", "size", "obstacles", "food", "wall cells", "starts"
    );
    let n = |v: Option<usize>| v.map_or("-".into(), |v| v.to_string());
    for w in worlds {
        println!(
            "{:<8} {:<11} {:<12} {:>9} {:>5} {:>13} {:>6}",
            w.name,
            w.kind,
            w.size,
            n(w.obstacles),
            n(w.food),
            w.wall_adjacent_cells,
            w.starts
        );
    }
    Ok(())
}

/// Draws one world.
pub fn show(a: ShowArgs) -> anyhow::Result<()> {
    let svg = if BUILTIN_ROOMS.contains(&a.world.as_str()) {
        let r = Room::builtin(&a.world)?;
        print!("{}", r.to_text());
        grid::render_room_svg(&r, &[])
    } else {
        let w = continuous::builtin(&a.world).map_err(|_| {
            anyhow::anyhow!(
                "unknown world {:?}: built-in worlds are {}",
                a.world,
                crate::experiment::all_worlds()
            )
        })?;
        println!(
            "{}: {} x {} m, {}, {}, {}",
            w.name,
            w.width,
            w.height,
            crate::output::count(w.obstacles.len(), "obstacle"),
            crate::output::count(w.food.len(), "food source"),
            crate::output::count(w.starts.len(), "start pose")
        );
        continuous::render_svg(&w, &[], 0.3)
    };
    if let Some(path) = &a.svg {
        gep_runfile::files::write_new(path, svg.as_bytes(), &[], a.force)?;
    }
    Ok(())
}
