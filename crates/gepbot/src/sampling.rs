//! Chance alone: random chromosomes drawn as a config's initial population is drawn, scored,
//! and how often they reach the success predicate (what `gepbot sample` reports).

use anyhow::bail;
use gep_core::rng::{Purpose, stream};
use gep_core::{Chromosome, LinkerPrograms, Phenotype};
use rayon::prelude::*;
use serde::Serialize;

use crate::experiment::Experiment;

/// What a sample of random chromosomes showed.
#[derive(Debug, Serialize)]
pub struct Sample {
    /// The config file.
    pub config: String,
    /// The world they were scored in.
    pub world: String,
    /// How their heads were drawn.
    pub init: String,
    /// Chromosomes scored.
    pub count: usize,
    /// The success predicate.
    pub success: f64,
    /// Chromosomes reaching the success predicate.
    pub solved: usize,
    /// Their share.
    pub share: f64,
    /// The chance that a random initial population of the config's size holds one.
    pub population_chance: f64,
    /// Chromosomes with fitness above 0.
    pub positive: usize,
    /// Mean fitness.
    pub mean: f64,
    /// Best fitness.
    pub best: f64,
    /// Grid worlds: which gene drives the program's move, over every sensor mask (for the
    /// linker's or the regulator's routing); none in continuous worlds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gene_use: Option<GeneUse>,
}

/// Which gene a random program's move comes from, over the 256 sensor masks of the grid.
#[derive(Debug, Serialize)]
pub struct GeneUse {
    /// Share of (chromosome, mask) cases each gene drives (gene 1 first).
    pub shares: Vec<f64>,
    /// Share of chromosomes one gene drives on every mask (their routing never changes).
    pub single_gene: f64,
}

/// The gene use of grid programs `phenotypes`; none when the task is not a grid room.
fn gene_use(exp: &Experiment, phenotypes: &[Phenotype]) -> Option<GeneUse> {
    if !matches!(exp.task, crate::experiment::Task::Grid(_)) || exp.genome.genes() < 2 {
        return None;
    }
    let genes = exp.genome.genes();
    let counts: Vec<(Vec<usize>, bool)> = phenotypes
        .par_iter()
        .map(|p| {
            let mut c = gep_sim::grid::GridController::new(p);
            let mut n = vec![0usize; genes];
            for mask in 0..=255u8 {
                n[c.decide(mask).1.min(genes - 1)] += 1;
            }
            let single = n.iter().filter(|&&k| k > 0).count() == 1;
            (n, single)
        })
        .collect();
    let cases = (phenotypes.len() * 256) as f64;
    let shares = (0..genes)
        .map(|g| counts.iter().map(|(n, _)| n[g]).sum::<usize>() as f64 / cases)
        .collect();
    let single = counts.iter().filter(|(_, s)| *s).count();
    Some(GeneUse {
        shares,
        single_gene: single as f64 / phenotypes.len() as f64,
    })
}

/// Scores `count` random chromosomes of `exp` drawn from `seed` (`config` names its file).
pub fn sample(exp: &Experiment, config: &str, count: usize, seed: u64) -> anyhow::Result<Sample> {
    if count == 0 {
        bail!("--count 0: give at least 1 chromosome");
    }
    if exp.neural.is_some() {
        bail!(
            "{config}: algorithm.kind = \"neural\" evolves networks, and sample draws GEP chromosomes; give a GEP config"
        );
    }
    let linkers = LinkerPrograms::new(&exp.genome);
    let init = exp.engine.init;
    // tree GP draws its ramped half-and-half population, GEP its random chromosomes
    let chromosomes: Vec<Chromosome> = match &exp.variation {
        Some(v) => v.initial(&exp.genome, count, seed),
        None => (0..count)
            .into_par_iter()
            .map(|i| {
                let mut rng = stream(seed, 0, i as u64, Purpose::Init);
                Chromosome::random_with(&exp.genome, init, &mut rng)
            })
            .collect(),
    };
    let phenotypes: Vec<Phenotype> = chromosomes
        .par_iter()
        .map(|c| Phenotype::express(&exp.genome, &linkers, c))
        .collect();
    let fitness: Vec<f64> = phenotypes.par_iter().map(|p| exp.task.fitness(p)).collect();
    let success = exp.task.success();
    let solved = fitness.iter().filter(|&&f| f >= success).count();
    let share = solved as f64 / count as f64;
    Ok(Sample {
        config: config.to_string(),
        world: exp.task.world_name(),
        init: serde_json::to_value(init)?
            .as_str()
            .unwrap_or("")
            .to_string(),
        count,
        success,
        solved,
        share,
        population_chance: 1.0 - (1.0 - share).powi(exp.engine.population as i32),
        positive: fitness.iter().filter(|&&f| f > 0.0).count(),
        mean: fitness.iter().sum::<f64>() / count as f64,
        best: fitness.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        gene_use: gene_use(exp, &phenotypes),
    })
}
