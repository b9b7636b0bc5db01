//! `gepbot worlds` and `gepbot show`: the built-in worlds, listed and drawn.

use gep_sim::continuous;
use gep_sim::grid::{self, BUILTIN_ROOMS, Room};

use gepbot::worlds::describe;

use crate::cli::{ShowArgs, WorldsArgs};

/// Lists the worlds.
pub fn list(a: WorldsArgs) -> anyhow::Result<()> {
    let worlds = describe()?;
    if a.json {
        println!("{}", gepbot::output::sorted_json(&worlds)?);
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
                gepbot::experiment::all_worlds()
            )
        })?;
        println!(
            "{}: {} x {} m, {}, {}, {}",
            w.name,
            w.width,
            w.height,
            gepbot::output::count(w.obstacles.len(), "obstacle"),
            gepbot::output::count(w.food.len(), "food source"),
            gepbot::output::count(w.starts.len(), "start pose")
        );
        continuous::render_svg(&w, &[], 0.3)
    };
    if let Some(path) = &a.svg {
        gep_runfile::files::write_new(path, svg.as_bytes(), &[], a.force)?;
    }
    Ok(())
}
