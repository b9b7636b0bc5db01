//! Teams (beyond the study): the best team of each run's last generation, per robot. A
//! homogeneous run's best controller run by every member; a co-evolved team-run's best
//! team, the role that scored the best team with the partners it was scored with (the team
//! each role's last best forms, assembled after the run, is kept beside it).

use std::path::PathBuf;

use anyhow::{anyhow, bail};
use gep_core::{Chromosome, LinkerPrograms, Phenotype};
use gep_runfile::RunFile;
use gep_sim::continuous::NoiseKey;
use rayon::prelude::*;
use serde::Serialize;

use crate::coevolve::team_of;
use crate::experiment::Task;
use crate::simulate::replay_members;

/// One run's (or co-evolved team-run's) best team of its last generation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TeamScore {
    /// The run's seed (a team-run's: its first role's).
    pub seed: u64,
    /// Robots in the team.
    pub robots: usize,
    /// The team's fitness, as evolution scored it.
    pub fitness: f64,
    /// Food the team ate (first trial).
    pub food: usize,
    /// Whether it reached the success predicate.
    pub success: bool,
    /// Whether it ate every food source of the world (first trial).
    pub cleared: bool,
    /// A co-evolved team-run's team of each role's last best, scored together after the run.
    pub assembled: Option<f64>,
}

impl TeamScore {
    /// Fitness per robot.
    pub fn fitness_per_robot(&self) -> f64 {
        self.fitness / self.robots as f64
    }

    /// Food per robot.
    pub fn food_per_robot(&self) -> f64 {
        self.food as f64 / self.robots as f64
    }
}

/// A team to score again: the seed it is known by, the seed its noise was drawn from, its
/// members' chromosomes, fitness, generation, and the assembled team's fitness.
type Candidate = (u64, u64, Vec<Chromosome>, f64, usize, Option<f64>);

/// The best team of every run of the run files `paths` (a run set's shards), by seed.
pub fn team_scores(paths: &[PathBuf]) -> anyhow::Result<Vec<TeamScore>> {
    let mut out = Vec::new();
    for path in paths {
        let file = RunFile::read(path)?;
        let exp = crate::controller::recorded_experiment(path, &file)?;
        let Task::Continuous(task) = &exp.task else {
            bail!("{}: teams are for continuous worlds", path.display());
        };
        let robots = task.team().size;
        let sources = task.world().food.len();
        let candidates = match exp.roles() {
            1 => homogeneous(&file),
            roles => coevolved(&file, roles),
        };
        for (_, _, members, ..) in &candidates {
            if members.len() != robots && members.len() != 1 {
                bail!(
                    "{}: a recorded team has {} members for a team of {robots}",
                    path.display(),
                    members.len()
                );
            }
            for c in members {
                c.validate(&exp.genome).map_err(|e| {
                    anyhow!(
                        "{}: a recorded chromosome does not fit the config: {e}",
                        path.display()
                    )
                })?;
            }
        }
        let linkers = LinkerPrograms::new(&exp.genome);
        let success = exp.task.success();
        let scored: Vec<anyhow::Result<TeamScore>> = candidates
            .par_iter()
            .map(|(seed, noise_seed, members, fitness, generation, assembled)| {
                let team: Vec<Phenotype> = (members.iter())
                    .map(|c| Phenotype::express(&exp.genome, &linkers, c))
                    .collect();
                let refs: Vec<&Phenotype> = team.iter().collect();
                let key = NoiseKey {
                    seed: *noise_seed,
                    generation: *generation as u64,
                };
                let r = replay_members(&exp.task, &refs, key);
                if r.fitness != *fitness {
                    bail!(
                        "{}: the team of seed {seed} replays to {} and the file records {fitness}: the file and this gepbot disagree",
                        path.display(),
                        r.fitness
                    );
                }
                Ok(TeamScore {
                    seed: *seed,
                    robots,
                    fitness: *fitness,
                    food: r.food,
                    success: *fitness >= success,
                    cleared: sources > 0 && r.food == sources,
                    assembled: *assembled,
                })
            })
            .collect();
        for s in scored {
            out.push(s?);
        }
    }
    out.sort_by_key(|t| t.seed);
    Ok(out)
}

/// Each run's last best.
fn homogeneous(file: &RunFile) -> Vec<Candidate> {
    (file.runs.iter())
        .filter_map(|r| {
            let b = r.best.last()?;
            Some((
                r.seed,
                r.seed,
                vec![b.chromosome.clone()],
                b.fitness,
                b.generation,
                None,
            ))
        })
        .collect()
}

/// Each team-run's best team of its last generation: the role whose best scored highest
/// (the first of equals), with its partners.
fn coevolved(file: &RunFile, roles: usize) -> Vec<Candidate> {
    let mut out = Vec::new();
    for t in &file.teams {
        let runs: Vec<_> = (file.runs.iter())
            .filter(|r| team_of(r.run, roles).0 == t.team)
            .collect();
        let Some(generation) = runs
            .iter()
            .filter_map(|r| r.best.last())
            .map(|b| b.generation)
            .min()
        else {
            continue;
        };
        let bests: Vec<_> = (runs.iter())
            .filter_map(|r| {
                r.best
                    .iter()
                    .find(|b| b.generation == generation)
                    .map(|b| (r, b))
            })
            .collect();
        let Some((run, best)) =
            (bests.iter().copied()).reduce(|a, b| if b.1.fitness > a.1.fitness { b } else { a })
        else {
            continue;
        };
        let role = team_of(run.run, roles).1;
        // a damaged record (partners missing or of another size): the team-run is left out
        // rather than replayed wrong
        let Some(members) = t
            .scored_team(generation, role, &best.chromosome)
            .filter(|m| m.len() == roles)
        else {
            continue;
        };
        let assembled = t.summary.as_ref().map(|s| s.fitness);
        let known_by = runs[0].seed;
        out.push((
            known_by,
            run.seed,
            members,
            best.fitness,
            generation,
            assembled,
        ));
    }
    out
}
