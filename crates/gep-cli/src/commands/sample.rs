//! `gepbot sample`: scores random chromosomes drawn as the config's initial population is
//! drawn, and says how often chance alone reaches the success predicate.

use anyhow::{anyhow, bail};
use gep_core::rng::{Purpose, stream};
use gep_core::{Chromosome, LinkerPrograms, Phenotype};
use rayon::prelude::*;
use serde::Serialize;

use crate::cli::SampleArgs;
use crate::config::Config;
use crate::experiment::resolve_file;

/// What the sample showed.
#[derive(Debug, Serialize)]
struct Sample {
    config: String,
    world: String,
    init: String,
    count: usize,
    success: f64,
    /// Chromosomes reaching the success predicate.
    solved: usize,
    /// Their share.
    share: f64,
    /// The chance that a random initial population of the config's size holds one.
    population_chance: f64,
    /// Chromosomes with fitness above 0.
    positive: usize,
    mean: f64,
    best: f64,
}

/// Runs the command.
pub fn run(a: SampleArgs) -> anyhow::Result<()> {
    if a.count == 0 {
        bail!("--count 0: give at least 1 chromosome");
    }
    let mut c = Config::load_with(&a.config, &a.sets)?;
    if let Some(h) = a.head {
        c.algorithm.head = h;
    }
    if let Some(w) = &a.world {
        c.set_world(w).map_err(|e| anyhow!(e))?;
    }
    let mut flags = Vec::new();
    flags.extend(a.head.map(|h| ("algorithm.head", format!("--head {h}"))));
    flags.extend(
        a.world
            .as_ref()
            .map(|w| ("world.name", format!("--world {w}"))),
    );
    let exp = resolve_file(&c, &a.config, &flags)?;
    let seed = a.seed.unwrap_or(c.seed);
    let linkers = LinkerPrograms::new(&exp.genome);
    let init = exp.engine.init;
    // tree GP draws its ramped half-and-half population, GEP its random chromosomes
    let chromosomes: Vec<Chromosome> = match &exp.variation {
        Some(v) => v.initial(&exp.genome, a.count, seed),
        None => (0..a.count)
            .into_par_iter()
            .map(|i| {
                let mut rng = stream(seed, 0, i as u64, Purpose::Init);
                Chromosome::random_with(&exp.genome, init, &mut rng)
            })
            .collect(),
    };
    let fitness: Vec<f64> = chromosomes
        .par_iter()
        .map(|c| {
            exp.task
                .fitness(&Phenotype::express(&exp.genome, &linkers, c))
        })
        .collect();
    let success = exp.task.success();
    let solved = fitness.iter().filter(|&&f| f >= success).count();
    let share = solved as f64 / a.count as f64;
    let s = Sample {
        config: a.config.display().to_string(),
        world: exp.task.world_name(),
        init: serde_json::to_value(init)?
            .as_str()
            .unwrap_or("")
            .to_string(),
        count: a.count,
        success,
        solved,
        share,
        population_chance: 1.0 - (1.0 - share).powi(exp.engine.population as i32),
        positive: fitness.iter().filter(|&&f| f > 0.0).count(),
        mean: fitness.iter().sum::<f64>() / a.count as f64,
        best: fitness.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        println!(
            "{}: {} random chromosomes (init {}) in {}: {} reach the predicate {} ({:.4}%); a population of {} holds one with probability {:.3}; {} score above 0; mean {:.1}, best {}",
            s.config,
            s.count,
            s.init,
            s.world,
            s.solved,
            s.success,
            100.0 * s.share,
            exp.engine.population,
            s.population_chance,
            s.positive,
            s.mean,
            s.best
        );
    }
    Ok(())
}
