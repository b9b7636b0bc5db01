//! `gepbot worlds` and `gepbot show`: the built-in worlds, listed and drawn.

use gep_sim::continuous::{self, CONTINUOUS_WORLDS};
use gep_sim::grid::{self, BUILTIN_ROOMS, Room};
use serde_json::json;

use crate::cli::{ShowArgs, WorldsArgs};

fn describe() -> anyhow::Result<Vec<serde_json::Value>> {
    let mut out = Vec::new();
    for n in BUILTIN_ROOMS {
        let r = Room::builtin(n)?;
        out.push(json!({
            "name": n, "kind": "grid",
            "size": format!("{}x{} cells", r.width() - 2, r.height() - 2),
            "wall_adjacent_cells": r.wall_adjacent_count(),
            "starts": r.starts().len(),
        }));
    }
    for n in CONTINUOUS_WORLDS {
        let w = continuous::builtin(n)?;
        out.push(json!({
            "name": n, "kind": "continuous",
            "size": format!("{}x{} m", w.width, w.height),
            "obstacles": w.obstacles.len(),
            "food": w.food.len(),
            "wall_adjacent_cells": w.wall_cells.len(),
            "starts": w.starts.len(),
        }));
    }
    Ok(out)
}

/// Lists the worlds.
pub fn list(a: WorldsArgs) -> anyhow::Result<()> {
    let worlds = describe()?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&worlds)?);
        return Ok(());
    }
    println!(
        "{:<8} {:<11} {:<12} {:>9} {:>5} {:>13} {:>6}",
        "name", "kind", "size", "obstacles", "food", "wall cells", "starts"
    );
    for w in worlds {
        let n = |k: &str| {
            w.get(k)
                .and_then(|v| v.as_u64())
                .map_or("-".into(), |v| v.to_string())
        };
        println!(
            "{:<8} {:<11} {:<12} {:>9} {:>5} {:>13} {:>6}",
            w["name"].as_str().unwrap_or(""),
            w["kind"].as_str().unwrap_or(""),
            w["size"].as_str().unwrap_or(""),
            n("obstacles"),
            n("food"),
            n("wall_adjacent_cells"),
            n("starts")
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
