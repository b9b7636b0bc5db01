//! `gepbot check`: parses and resolves config files without running them, through the very
//! function `evolve` validates its config with ([`planned`]), so that a config `evolve`
//! refuses, `check` refuses with the same line.

use crate::cli::CheckArgs;
use gepbot::evolution::{EvolveRequest, planned};
use gepbot::output::{terminal, terminal_path};

/// Runs the command: one line per valid file; the first invalid one is the error.
pub fn run(a: CheckArgs) -> anyhow::Result<()> {
    for path in &a.configs {
        let (c, exp) = planned(&EvolveRequest {
            config: Some(path.clone()),
            sets: a.sets.clone(),
            ..EvolveRequest::default()
        })?;
        println!(
            "ok {}: {} in {}, {} × head {}, population {} × {}, {}, success at {}",
            terminal_path(path),
            terminal(&c.display_name(path)),
            terminal(&exp.task.world_name()),
            gepbot::output::count(exp.genome.genes(), "gene"),
            exp.genome.gene().head,
            exp.engine.population,
            gepbot::output::count(exp.engine.generations, "generation"),
            gepbot::output::count(c.runs, "run"),
            exp.task.success()
        );
    }
    Ok(())
}
