//! The reality gap (beyond the study): each run's best controller, evolved with or without
//! noise, scored again after its run without noise, with noise, and on rapier2d's dynamic
//! bodies with noise (the stand-in for a real robot).

use std::path::PathBuf;

use anyhow::{anyhow, bail};
use gep_core::{LinkerPrograms, Phenotype};
use gep_runfile::RunFile;
use gep_sim::continuous::{Noise, NoiseKey};
use rayon::prelude::*;
use serde::Serialize;

use crate::config::Physics;
use crate::experiment::Task;

/// One run's best controller: its training fitness and its fitness in each test condition.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Transfer {
    /// The run's seed.
    pub seed: u64,
    /// The best fitness of its last generation, as evolution scored it.
    pub train: f64,
    /// Kinematic, without noise.
    pub clean: f64,
    /// Kinematic, with the test noise (its `test_trials` trials, streams of no generation).
    pub noisy: f64,
    /// On rapier2d's dynamic bodies, with the test noise.
    pub dynamic: f64,
}

/// The test conditions of every run of the run files `paths` (a run set's shards), the test
/// noise being `noise` over its `test_trials` trials.
pub fn transfers(paths: &[PathBuf], noise: &Noise) -> anyhow::Result<Vec<Transfer>> {
    let mut out = Vec::new();
    for path in paths {
        let file = RunFile::read(path)?;
        let exp = crate::controller::recorded_experiment(path, &file)?;
        let Task::Continuous(task) = &exp.task else {
            bail!(
                "{}: the reality gap is for continuous worlds",
                path.display()
            );
        };
        let clean = Task::Continuous(
            task.under(Noise::default())?
                .with_physics(Physics::Kinematic)?,
        );
        let tested = noise.with_trials(noise.test_trials);
        let noisy = Task::Continuous(
            task.under(tested.clone())?
                .with_physics(Physics::Kinematic)?,
        );
        let dynamic = Task::Continuous(task.under(tested)?.with_physics(Physics::Dynamic)?);
        let linkers = LinkerPrograms::new(&exp.genome);
        let bests: Vec<_> = file
            .runs
            .iter()
            .filter_map(|r| Some((r.seed, r.best.last()?)))
            .collect();
        for (_, best) in &bests {
            best.chromosome.validate(&exp.genome).map_err(|e| {
                anyhow!(
                    "{}: a recorded chromosome does not fit the config: {e}",
                    path.display()
                )
            })?;
        }
        let scored: Vec<Transfer> = bests
            .par_iter()
            .map(|(seed, best)| {
                let p = Phenotype::express(&exp.genome, &linkers, &best.chromosome);
                let key = NoiseKey::test(*seed);
                Transfer {
                    seed: *seed,
                    train: best.fitness,
                    clean: clean.fitness_under(&p, key),
                    noisy: noisy.fitness_under(&p, key),
                    dynamic: dynamic.fitness_under(&p, key),
                }
            })
            .collect();
        out.extend(scored);
    }
    out.sort_by_key(|t| t.seed);
    Ok(out)
}
