//! The study's generalization test: every controller of an experiment's final populations
//! scored in another world, against its training fitness.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use gep_core::analysis::{PolyFit, histogram, pearson, polyfit};
use gep_core::stats::{mean, std_dev};
use gep_core::{LinkerPrograms, Phenotype};
use gep_runfile::RunFile;
use rayon::prelude::*;
use serde::Serialize;

use gep_sim::continuous::{Noise, NoiseKey};

use crate::config::{Config, Physics};
use crate::experiment::{Experiment, RecordedTables, Task};
use crate::resolve::recorded_tables;
use crate::resolve::resolve_recorded;

/// Training against test fitness of a group of controllers.
#[derive(Clone, Debug, Serialize)]
pub struct Scores {
    /// Controllers.
    pub count: usize,
    /// Mean training fitness.
    pub train_mean: f64,
    /// Its standard deviation.
    pub train_sd: f64,
    /// Mean test fitness.
    pub test_mean: f64,
    /// Its standard deviation.
    pub test_sd: f64,
    /// Share whose test fitness reaches the threshold.
    pub share_at_threshold: f64,
    /// Pearson's r between training and test fitness (none when undefined).
    pub correlation: Option<f64>,
    /// Test fitness in bins of 50: (bin start, count).
    pub test_histogram_bins_of_50: Vec<(f64, usize)>,
}

impl Scores {
    fn of(train: &[f64], test: &[f64], threshold: f64) -> Self {
        let good = test.iter().filter(|&&t| t >= threshold).count();
        Scores {
            count: test.len(),
            train_mean: mean(train),
            train_sd: std_dev(train),
            test_mean: mean(test),
            test_sd: std_dev(test),
            share_at_threshold: if test.is_empty() {
                0.0
            } else {
                good as f64 / test.len() as f64
            },
            correlation: Some(pearson(train, test)).filter(|r| r.is_finite()),
            test_histogram_bins_of_50: histogram(test, 0.0, 50.0),
        }
    }
}

/// What `generalize` finds (`generalize --json` writes it as is).
#[derive(Clone, Debug, Serialize)]
pub struct Generalization {
    /// The first run file.
    pub file: String,
    /// The training world.
    pub train_world: String,
    /// The test world.
    pub test_world: String,
    /// Test fitness counted as good.
    pub threshold: f64,
    /// Every controller of the final populations.
    pub final_population: Scores,
    /// Test on training fitness, a 4th-order polynomial (final populations).
    pub test_vs_train_poly4: Option<PolyFit>,
    /// The unique controllers that reached the maximum in training.
    pub successful_unique: Scores,
    /// Their test fitness on phenotype length, a 4th-order polynomial.
    pub successful_test_vs_length_poly4: Option<PolyFit>,
    /// The unique successful controllers by phenotype length (keyed by its digits, in the
    /// order of text, as every report so far lists them).
    pub successful_unique_by_length: BTreeMap<String, Scores>,
    /// Every controller of the final populations that reached the maximum in training (each
    /// copy counted), by phenotype length: Table 3.4's controllers of the last population.
    pub successful_by_length: BTreeMap<usize, Scores>,
    /// Every controller of the final populations by phenotype length (each copy counted),
    /// whatever its training fitness: Table 3.4's rows as its text reads them (not in
    /// `generalize --json`).
    #[serde(skip)]
    pub final_by_length: BTreeMap<usize, Scores>,
    /// The runs whose final population was tested.
    pub runs: usize,
    /// What was tested, where it is not the final populations: [`BEST_NETWORKS`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub controllers: Option<String>,
    /// Why the runs are not all complete (damage, runs that end early or were cut, runs
    /// missing): their final populations are not tested.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub incomplete: Vec<String>,
    /// What else the files hold that is not read (bytes after a finished file's end).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// Every controller of the final populations of `files` (one experiment) tested in `world`:
/// the study's generalization statistics.
pub fn generalize(
    files: &[PathBuf],
    world: &str,
    threshold: Option<f64>,
) -> anyhow::Result<Generalization> {
    generalize_under(files, world, threshold, &Conditions::default())
}

/// What a test changes of the run's world beside the world itself (beyond the study).
#[derive(Clone, Debug, Default)]
pub struct Conditions {
    /// Other noise than the run's (its trials drawn from streams of no generation), with the
    /// `--noise` text it was given as (for messages).
    pub noise: Option<(String, Noise)>,
    /// rapier2d's dynamic bodies.
    pub dynamic: bool,
}

impl Conditions {
    /// The conditions of the flags `--noise SPEC` and `--dynamic`.
    pub fn from_flags(noise: Option<&str>, dynamic: bool) -> anyhow::Result<Conditions> {
        let noise = match noise {
            Some(spec) => {
                let n = crate::config::parse_noise(spec).map_err(|e| anyhow!(e))?;
                Some((spec.to_string(), n))
            }
            None => None,
        };
        Ok(Conditions { noise, dynamic })
    }

    /// `task` under these conditions.
    pub fn apply(&self, mut task: Task) -> anyhow::Result<Task> {
        if self.dynamic {
            match task {
                Task::Continuous(t) => task = Task::Continuous(t.with_physics(Physics::Dynamic)?),
                Task::Grid(_) => bail!("--dynamic: grid rooms have no physics; drop --dynamic"),
            }
        }
        if let Some((spec, n)) = &self.noise {
            task = task
                .under(n.clone())
                .map_err(|e| anyhow!("--noise {spec}: {e}"))?;
        }
        Ok(task)
    }
}

/// What `gepbot generalize` asks: the run files, the test world, the threshold and the
/// conditions of the test.
#[derive(Clone, Debug, Default)]
pub struct GeneralizeRequest {
    /// The run files of one experiment.
    pub files: Vec<PathBuf>,
    /// The world every controller is tested in.
    pub world: String,
    /// The share's threshold (default: the task's success predicate).
    pub threshold: Option<f64>,
    /// What the test changes beside the world.
    pub conditions: Conditions,
}

impl GeneralizeRequest {
    /// Tests every controller of the final populations in the request's world.
    pub fn run(&self) -> anyhow::Result<Generalization> {
        generalize_under(&self.files, &self.world, self.threshold, &self.conditions)
    }
}

/// [`generalize`] under `conditions`.
pub fn generalize_under(
    files: &[PathBuf],
    world: &str,
    threshold: Option<f64>,
    conditions: &Conditions,
) -> anyhow::Result<Generalization> {
    let first = files.first().ok_or_else(|| anyhow!("no run file given"))?;
    let mut runs = Vec::new();
    let mut recorded = String::new();
    let (mut incomplete, mut notes) = (Vec::new(), Vec::new());
    let mut tables = RecordedTables::new();
    for f in files {
        let file = RunFile::read(f)?;
        incomplete.extend(crate::analysis::runs::partial_runs(f, &file, None));
        notes.extend(crate::analysis::runs::file_notes(f, &file));
        tables.extend(recorded_tables(&file));
        recorded = file.config.config;
        runs.extend(file.runs);
    }
    runs.sort_by_key(|r| r.run);
    let config = Config::parse(&recorded)
        .map_err(|e| anyhow!("{}: recorded config: {e}", first.display()))?;
    let exp = resolve_recorded(&config, Path::new("."), &tables)
        .map_err(|e| anyhow!("{}: recorded config: {e}", first.display()))?;
    if exp.roles() > 1 {
        anyhow::bail!(
            "{}: a co-evolved team's populations are scored in teams, not one by one; test its teams with `gepbot replay --team K --world W`",
            first.display()
        );
    }
    let test = exp
        .task
        .in_world(world)
        .map_err(|e| anyhow!("--world {world}: {e}"))?;
    let test = conditions.apply(test)?;
    let threshold = threshold.unwrap_or(0.95 * test.success());
    let Tested {
        train,
        tested,
        sizes,
        expressions,
    } = match &exp.neural {
        Some(spec) => best_networks(&runs, spec, &test)?,
        None => final_populations(&runs, &exp, &test),
    };
    if train.is_empty() {
        return Err(anyhow!(
            "{}: no final population in the file (were the runs interrupted?)",
            first.display()
        ));
    }
    // unique controllers that reached the maximum in training, grouped by phenotype length
    let mut seen = BTreeSet::new();
    let mut groups: BTreeMap<usize, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    let mut copies: BTreeMap<usize, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    let mut whole: BTreeMap<usize, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for i in 0..train.len() {
        let w = whole.entry(sizes[i]).or_default();
        w.0.push(train[i]);
        w.1.push(tested[i]);
        if train[i] < exp.task.success() {
            continue;
        }
        let c = copies.entry(sizes[i]).or_default();
        c.0.push(train[i]);
        c.1.push(tested[i]);
        if seen.insert(expressions[i].clone()) {
            let g = groups.entry(sizes[i]).or_default();
            g.0.push(train[i]);
            g.1.push(tested[i]);
        }
    }
    let (all_train, all_test): (Vec<f64>, Vec<f64>) = groups
        .values()
        .flat_map(|(a, b)| a.iter().copied().zip(b.iter().copied()))
        .unzip();
    let lengths: Vec<f64> = groups
        .iter()
        .flat_map(|(len, (a, _))| std::iter::repeat_n(*len as f64, a.len()))
        .collect();
    let length_fit = polyfit(&lengths, &all_test, 4);
    let fit = polyfit(&train, &tested, 4);
    Ok(Generalization {
        file: first.display().to_string(),
        train_world: exp.task.world_name(),
        test_world: test.world_name(),
        threshold,
        final_population: Scores::of(&train, &tested, threshold),
        test_vs_train_poly4: fit,
        successful_unique: Scores::of(&all_train, &all_test, threshold),
        successful_test_vs_length_poly4: length_fit,
        successful_unique_by_length: groups
            .iter()
            .map(|(len, (tr, te))| (len.to_string(), Scores::of(tr, te, threshold)))
            .collect(),
        successful_by_length: copies
            .iter()
            .map(|(len, (tr, te))| (*len, Scores::of(tr, te, threshold)))
            .collect(),
        final_by_length: whole
            .iter()
            .map(|(len, (tr, te))| (*len, Scores::of(tr, te, threshold)))
            .collect(),
        runs: runs.iter().filter(|r| r.population.is_some()).count(),
        controllers: exp.neural.as_ref().map(|_| BEST_NETWORKS.to_string()),
        incomplete,
        notes,
    })
}

/// What a network run's generalization test scores, in place of a final population.
pub const BEST_NETWORKS: &str = "each run's best network (a network run's final population is its optimiser's state, not networks)";

/// Controllers scored in a test world: their training and test fitness, their sizes and
/// what tells two apart.
#[derive(Default)]
struct Tested {
    train: Vec<f64>,
    tested: Vec<f64>,
    sizes: Vec<usize>,
    expressions: Vec<String>,
}

/// Every controller of the final populations of `runs` scored in `test`.
fn final_populations(runs: &[gep_runfile::RunData], exp: &Experiment, test: &Task) -> Tested {
    let linkers = LinkerPrograms::new(&exp.genome);
    let mut t = Tested::default();
    for run in runs {
        let Some(pop) = &run.population else { continue };
        let results: Vec<(f64, usize, String)> = pop
            .chromosomes
            .par_iter()
            .map(|c| {
                let p = Phenotype::express(&exp.genome, &linkers, c);
                (
                    test.fitness_under(&p, NoiseKey::test(run.seed)),
                    p.size(),
                    p.expression(exp.genome.alphabet()),
                )
            })
            .collect();
        for ((score, size, expr), &f) in results.into_iter().zip(&pop.fitness) {
            t.train.push(f);
            t.tested.push(score);
            t.sizes.push(size);
            t.expressions.push(expr);
        }
    }
    t
}

/// The best network of each finished run of `runs` scored in `test` (its size: its weights).
fn best_networks(
    runs: &[gep_runfile::RunData],
    spec: &crate::neural::NeuralSpec,
    test: &Task,
) -> anyhow::Result<Tested> {
    let finished: Vec<_> = (runs.iter())
        .filter(|r| r.population.is_some())
        .filter_map(|r| r.best.last().map(|b| (r, b)))
        .collect();
    let scored: Vec<(f64, f64, String)> = finished
        .par_iter()
        .map(|(run, best)| {
            let net = spec
                .network_of(&best.chromosome)
                .map_err(|e| anyhow!("run {}: the recorded best is no network: {e}", run.run))?;
            let bits: Vec<String> = net
                .weights()
                .iter()
                .map(|w| w.to_bits().to_string())
                .collect();
            let score = crate::neural::fitness(test, &net, NoiseKey::test(run.seed));
            Ok((best.fitness, score, bits.join(" ")))
        })
        .collect::<anyhow::Result<_>>()?;
    Ok(Tested {
        train: scored.iter().map(|s| s.0).collect(),
        tested: scored.iter().map(|s| s.1).collect(),
        sizes: vec![spec.weights(); scored.len()],
        expressions: scored.into_iter().map(|s| s.2).collect(),
    })
}
