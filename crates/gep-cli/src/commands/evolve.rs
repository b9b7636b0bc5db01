//! `gepbot evolve`: the flags as a request to [`crate::evolution`].

use super::Outcome;
use crate::cli::EvolveArgs;
use crate::evolution::{EvolveRequest, evolve};

/// Runs the command.
pub fn run(a: EvolveArgs) -> anyhow::Result<Outcome> {
    let request = EvolveRequest {
        config: a.config,
        runs: a.runs,
        seed: a.seed,
        threads: a.threads,
        generations: a.generations,
        population: a.population,
        head: a.head,
        world: a.world,
        shard: a.shard.as_deref().map(str::parse).transpose()?,
        resume: a.resume,
        sets: a.sets,
        out: a.out,
        force: a.force,
        quiet: a.quiet,
    };
    evolve(request, None)
}
