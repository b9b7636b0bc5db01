//! The study's results as data: every experiment's tables and every claim's verdict,
//! computed from its run files into a [`StudyResults`] (what `gepbot study --json` prints and
//! Python's `gepbot.study()` returns); `document.rs` writes it as `REPORT.md` without
//! computing anything. The charts and CSV tables are written here, beside the numbers they
//! come from, and named in the results.

use std::collections::BTreeMap;
use std::path::Path;

use gep_core::analysis::{MannWhitney, Quartiles, mann_whitney_u};
use gep_core::stats::{mean, std_dev};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::loaded::Loaded;
use super::plan::{Pair, Plan, RunSet, StudyExperiment};
use super::published::Judged;
use crate::analysis::generalization::Scores;
use crate::analysis::statistics::{evaluations_to_success, first_successes};
use crate::analysis::{self, curves, run_averages};
use crate::config::Config;

/// Config keys whose reading of the study's text is a choice (docs/FIDELITY.md).
const READINGS: [&str; 10] = [
    "grid.heading",
    "grid.wall_points",
    "evolution.selection",
    "evolution.pairing",
    "task.points",
    "task.distance",
    "task.coordinates",
    "task.stagnation",
    "control.turn",
    "robot.wheel_base",
];

/// A number that may be undefined (the mean of no value): JSON `null` when it is not finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            s.serialize_some(&self.0)
        } else {
            s.serialize_none()
        }
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Ok(Num(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN)))
    }
}

/// The mean and standard deviation of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanSd {
    /// The mean.
    pub mean: Num,
    /// The standard deviation.
    pub sd: Num,
}

impl MeanSd {
    /// Of `v`.
    pub fn of(v: &[f64]) -> Self {
        MeanSd {
            mean: Num(mean(v)),
            sd: Num(std_dev(v)),
        }
    }
}

/// The whole study's results: its claims judged and every experiment's tables.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyResults {
    /// The scale of runs and generations (1: the study's sizes).
    pub scale: f64,
    /// The experiments `--only` named (empty: the study's own).
    pub only: Vec<String>,
    /// Whether the experiments beyond the study were asked for (`--beyond`).
    #[serde(default)]
    pub beyond: bool,
    /// The experiments beyond the study that were not run (`--beyond` runs them).
    #[serde(default)]
    pub beyond_not_run: Vec<String>,
    /// Every claim of the study's values the experiments report, judged.
    pub claims: Vec<Judged>,
    /// The claims of the study that are config checks (Table 4.1's predicates): gepbot's
    /// config against its transcription, outside the tally.
    #[serde(default)]
    pub config_checks: Vec<Judged>,
    /// The experiments, in the study's order.
    pub experiments: Vec<ExperimentResults>,
}

/// One experiment's tables.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExperimentResults {
    /// Its id (`--only` takes it).
    pub id: String,
    /// What it asks, in a line.
    pub title: String,
    /// Whether it goes beyond the study (its further work, run with `--beyond`).
    #[serde(default)]
    pub beyond: bool,
    /// The run sets it reports (files `runs/NAME.mcap`).
    pub run_sets: Vec<String>,
    /// The readings of the study's open choices in force in its run sets.
    pub readings: Vec<Reading>,
    /// Its tables at each generation arm.
    pub arms: Vec<ArmTables>,
    /// Linker shares among the successful individuals of the last generation.
    pub linkers: Vec<LinkerRow>,
    /// The effect of mutation.
    pub mutation: Vec<MutationRow>,
    /// Each run's best controller in the test worlds.
    pub tests: Vec<TestRow>,
    /// The generalization protocol of whole final populations.
    pub generalization: Vec<GeneralizationTable>,
    /// Reality-gap tests (beyond the study).
    pub reality_gap: Vec<RealityGap>,
    /// Teams (beyond the study).
    pub teams: Option<Teams>,
    /// Controller sizes and time per run, where a network arm is set beside GEP (beyond
    /// the study).
    #[serde(default)]
    pub sizes: Vec<SizeRow>,
    /// A head sweep: success against head size.
    pub sweep: Vec<SweepRow>,
    /// The charts written, relative to the study folder.
    pub figures: Vec<String>,
    /// The folder of its CSV tables, relative to the study folder.
    pub csv: String,
}

/// A config key with an open reading and the values it has in an experiment's run sets.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Reading {
    /// The key (`grid.heading`).
    pub key: String,
    /// Its values as TOML, each once.
    pub values: Vec<String>,
}

/// An experiment's tables at one generation arm.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ArmTables {
    /// The generations the run sets are cut to (0: all they have).
    pub generations: usize,
    /// Tree GP's run sets are reported whole at a GEP arm (the same evaluations).
    pub budget: bool,
    /// Each run set's runs.
    pub runs: Vec<RunsRow>,
    /// Success and evaluations per world and algorithm.
    pub by_room: Option<RoomTable>,
    /// Mann-Whitney U of the pairs the study compares.
    pub pairs: Vec<PairRow>,
}

/// The spread of a run set's first successes (generations).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// The median.
    pub median: usize,
    /// The smallest.
    pub min: usize,
    /// The largest.
    pub max: usize,
}

/// One run set's runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunsRow {
    /// The run set.
    pub run_set: String,
    /// Its algorithm.
    pub algorithm: String,
    /// Its training world.
    pub world: String,
    /// Runs.
    pub runs: usize,
    /// Runs that reached the success predicate.
    pub successful: usize,
    /// Their share.
    pub success_rate: Num,
    /// The generation of each successful run's first success.
    pub first_success: Option<Spread>,
    /// Mean evaluations to success of the successful runs.
    pub mean_evaluations: Num,
    /// The final best fitness over the runs.
    pub final_best: Option<Quartiles>,
    /// The mean fitness of the final populations.
    pub final_population_mean: Num,
}

/// Successful runs and mean evaluations per world (rows) and algorithm (columns).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RoomTable {
    /// The columns.
    pub algorithms: Vec<String>,
    /// The rows.
    pub worlds: Vec<String>,
    /// The cells there are.
    pub cells: Vec<RoomCell>,
}

/// One cell of a [`RoomTable`].
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RoomCell {
    /// Its row.
    pub world: String,
    /// Its column.
    pub algorithm: String,
    /// Successful runs.
    pub successful: usize,
    /// Runs.
    pub runs: usize,
    /// Mean evaluations to success.
    pub mean_evaluations: Num,
}

/// Mann-Whitney U of two run sets on each run's average best fitness.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PairRow {
    /// The run set the study expects to be better.
    pub a: String,
    /// The one it is compared with.
    pub b: String,
    /// The mean of A's run averages.
    pub mean_a: Num,
    /// The mean of B's.
    pub mean_b: Num,
    /// The test (none: every run tied).
    pub test: Option<MannWhitney>,
    /// The significantly better run set (p two-tailed < 0.05), if any.
    pub better: Option<String>,
}

/// Linker shares of one run set.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LinkerRow {
    /// The run set.
    pub run_set: String,
    /// Each linking function and its share.
    pub shares: Vec<(String, Num)>,
}

/// The effect of mutation in one run set.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MutationRow {
    /// The run set.
    pub run_set: String,
    /// Mutants counted.
    pub mutants: usize,
    /// Share fitter than the parent.
    pub positive: Num,
    /// Share as fit.
    pub neutral: Num,
    /// Share less fit.
    pub negative: Num,
    /// Mean change of fitness.
    pub mean_effect: Num,
}

/// A run set's best controllers in one test world.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TestRow {
    /// The run set.
    pub run_set: String,
    /// The test world.
    pub world: String,
    /// Controllers tested.
    pub controllers: usize,
    /// Their training fitness.
    pub train: MeanSd,
    /// Their test fitness.
    pub test: MeanSd,
    /// Pearson's r of the two.
    pub correlation: Option<f64>,
}

/// A run set's controller size and compute time, where networks are set beside GEP.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SizeRow {
    /// The run set.
    pub run_set: String,
    /// Its algorithm.
    pub algorithm: String,
    /// What its size counts: `weights` (a network's, biases included) or `nodes` (the sum of
    /// the ORF lengths of each run's best GEP controller in its last generation).
    pub unit: String,
    /// That size over the runs (a network's is the same in every run).
    pub size: Option<Quartiles>,
    /// Seconds of one core per run on the machine that ran the study (none when it was not
    /// timed: a Slurm run, or run files brought from elsewhere).
    pub seconds_per_run: Num,
    /// Whether the timing covers only a resumed part of the runs.
    pub resumed: bool,
}

/// Which controllers a generalization row covers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Controllers {
    /// Every controller of the final populations.
    WholeFinalPopulations,
    /// The unique controllers at the training maximum.
    UniqueSuccessful,
    /// Those of one phenotype length.
    SuccessfulOfLength(String),
}

/// Training against test fitness of a group of controllers.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScoresRow {
    /// The group.
    pub controllers: Controllers,
    /// Controllers in it.
    pub count: usize,
    /// Training fitness.
    pub train: MeanSd,
    /// Test fitness.
    pub test: MeanSd,
    /// Share at the test world's threshold.
    pub share_at_threshold: Num,
    /// Pearson's r.
    pub correlation: Option<f64>,
}

impl ScoresRow {
    fn of(controllers: Controllers, s: &Scores) -> Self {
        ScoresRow {
            controllers,
            count: s.count,
            train: MeanSd {
                mean: Num(s.train_mean),
                sd: Num(s.train_sd),
            },
            test: MeanSd {
                mean: Num(s.test_mean),
                sd: Num(s.test_sd),
            },
            share_at_threshold: Num(s.share_at_threshold),
            correlation: s.correlation,
        }
    }
}

/// The final populations of a run set tested in a world.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GeneralizationTable {
    /// The run set.
    pub run_set: String,
    /// The test world.
    pub world: String,
    /// Its success threshold.
    pub threshold: Num,
    /// The groups of controllers.
    pub rows: Vec<ScoresRow>,
    /// R² of a 4th-order fit of test on training fitness (final populations).
    pub test_on_train_r2: Option<f64>,
    /// R² of a 4th-order fit of test fitness on phenotype length (successful).
    pub test_on_length_r2: Option<f64>,
}

/// A reality-gap pair (beyond the study).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RealityGap {
    /// Evolved without noise.
    pub clean: String,
    /// Evolved with noise.
    pub noisy: String,
    /// The test noise (the noisy arm's).
    pub noise: gep_sim::continuous::Noise,
    /// The controllers evolved without noise, then with it.
    pub rows: Vec<GapRow>,
    /// Per condition, the test fitness of the noise-evolved against the others.
    pub tests: Vec<GapTest>,
}

/// The test conditions of a reality gap, in order.
pub const GAP_CONDITIONS: [&str; 3] = ["without noise", "with noise", "dynamic with noise"];

/// One arm of a reality gap in every condition.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GapRow {
    /// Evolved with noise.
    pub evolved_with_noise: bool,
    /// Runs.
    pub runs: usize,
    /// Training fitness.
    pub training: MeanSd,
    /// Each condition of [`GAP_CONDITIONS`]: test fitness and the drop from training.
    pub conditions: Vec<(MeanSd, MeanSd)>,
}

/// Mann-Whitney U in one condition of a reality gap.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GapTest {
    /// The condition.
    pub condition: String,
    /// The noise-evolved against the others (none: all tied).
    pub test: Option<MannWhitney>,
}

/// Teams (beyond the study).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Teams {
    /// Each team run set.
    pub rows: Vec<TeamRow>,
    /// The comparisons per robot.
    pub pairs: Vec<TeamPair>,
}

/// One team run set's best teams of the last generation.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TeamRow {
    /// The run set.
    pub run_set: String,
    /// Robots per team.
    pub robots: usize,
    /// How the controllers are made.
    pub controllers: String,
    /// Runs.
    pub runs: usize,
    /// Share of teams at the predicate.
    pub success_rate: Num,
    /// Share that ate every source.
    pub cleared: Num,
    /// Fitness per robot.
    pub fitness_per_robot: MeanSd,
    /// Food per robot.
    pub food_per_robot: MeanSd,
    /// Its quartiles.
    pub food_quartiles: Option<Quartiles>,
    /// Each role's last best scored together, per robot.
    pub assembled: Option<MeanSd>,
}

/// A team comparison on one measure.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TeamPair {
    /// The first run set.
    pub a: String,
    /// The second.
    pub b: String,
    /// `food per robot` or `fitness per robot`.
    pub measure: String,
    /// The test (none: all tied).
    pub test: Option<MannWhitney>,
}

/// One head length of a head sweep.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepRow {
    /// The head length.
    pub head: usize,
    /// The run set.
    pub run_set: String,
    /// Runs.
    pub runs: usize,
    /// The final success rate.
    pub success_rate: Num,
    /// Mean evaluations to success.
    pub mean_evaluations: Num,
}

fn world_of(set: &RunSet, config: &Config) -> String {
    set.world
        .clone()
        .or_else(|| config.world.name.clone())
        .unwrap_or_else(|| "its world file".into())
}

/// The arms to report (0 = everything a run set has).
fn arms(e: &StudyExperiment) -> Vec<usize> {
    if e.arms.is_empty() {
        vec![0]
    } else {
        e.arms.clone()
    }
}

/// The rows that reach this arm (a 200-generation run set has no 500-generation arm).
fn rows_at<'a>(l: &Loaded, e: &'a StudyExperiment, arm: usize) -> Vec<&'a String> {
    e.rows
        .iter()
        .filter(|r| arm == 0 || e.budget_arms || l.sets[*r].generations >= arm)
        .collect()
}

fn mean_or_nan(v: &[f64]) -> Num {
    Num(if v.is_empty() { f64::NAN } else { mean(v) })
}

fn spread(mut v: Vec<usize>) -> Option<Spread> {
    if v.is_empty() {
        return None;
    }
    v.sort_unstable();
    Some(Spread {
        median: v[v.len() / 2],
        min: v[0],
        max: v[v.len() - 1],
    })
}

fn runs_rows(l: &mut Loaded, e: &StudyExperiment, arm: usize) -> anyhow::Result<Vec<RunsRow>> {
    let mut rows = Vec::new();
    for name in rows_at(l, e, arm) {
        let world = world_of(&l.sets[name], &l.configs[name]);
        let algorithm = l.sets[name].algorithm.clone();
        let x = l.get(name, arm)?;
        let c = curves(x);
        let successes = first_successes(x);
        let evals = evaluations_to_success(x);
        rows.push(RunsRow {
            run_set: name.clone(),
            algorithm,
            world,
            runs: x.runs.len(),
            successful: successes.len(),
            success_rate: Num(successes.len() as f64 / x.runs.len() as f64),
            first_success: spread(successes),
            mean_evaluations: mean_or_nan(&evals),
            final_best: c.best.last().copied(),
            final_population_mean: Num(c.population_mean.last().map_or(f64::NAN, |q| q.mean)),
        });
    }
    Ok(rows)
}

fn room_table(l: &mut Loaded, e: &StudyExperiment, arm: usize) -> anyhow::Result<RoomTable> {
    let mut t = RoomTable {
        algorithms: Vec::new(),
        worlds: Vec::new(),
        cells: Vec::new(),
    };
    for name in rows_at(l, e, arm) {
        let world = world_of(&l.sets[name], &l.configs[name]);
        let algorithm = l.sets[name].algorithm.clone();
        let x = l.get(name, arm)?;
        let evals = evaluations_to_success(x);
        if !t.algorithms.contains(&algorithm) {
            t.algorithms.push(algorithm.clone());
        }
        if !t.worlds.contains(&world) {
            t.worlds.push(world.clone());
        }
        let cell = RoomCell {
            world,
            algorithm,
            successful: evals.len(),
            runs: x.runs.len(),
            mean_evaluations: mean_or_nan(&evals),
        };
        // a later run set of the same world and algorithm replaces the earlier cell
        t.cells
            .retain(|c| !(c.world == cell.world && c.algorithm == cell.algorithm));
        t.cells.push(cell);
    }
    Ok(t)
}

fn pair_rows(l: &mut Loaded, e: &StudyExperiment, arm: usize) -> anyhow::Result<Vec<PairRow>> {
    let reach = rows_at(l, e, arm);
    let pairs: Vec<&Pair> = e
        .pairs
        .iter()
        .filter(|p| reach.contains(&&p.a) && reach.contains(&&p.b))
        .collect();
    let mut rows = Vec::new();
    for p in pairs {
        let a = run_averages(l.get(&p.a, arm)?);
        let b = run_averages(l.get(&p.b, arm)?);
        let test = mann_whitney_u(&a, &b);
        let better = test
            .filter(|m| m.p_two_sided < 0.05)
            .map(|m| if m.z > 0.0 { p.a.clone() } else { p.b.clone() });
        rows.push(PairRow {
            a: p.a.clone(),
            b: p.b.clone(),
            mean_a: Num(mean(&a)),
            mean_b: Num(mean(&b)),
            test,
            better,
        });
    }
    Ok(rows)
}

fn linker_rows(l: &mut Loaded, e: &StudyExperiment) -> anyhow::Result<Vec<LinkerRow>> {
    let mut rows = Vec::new();
    for name in &e.rows {
        let x = l.get(name, 0)?;
        if x.linkers.is_empty() {
            continue;
        }
        let shares = analysis::statistics(x).linker_usage_successful;
        let shares = x
            .linkers
            .iter()
            .map(|k| (k.clone(), Num(shares.get(k).copied().unwrap_or(0.0))))
            .collect();
        rows.push(LinkerRow {
            run_set: name.clone(),
            shares,
        });
    }
    Ok(rows)
}

fn mutation_rows(l: &mut Loaded, e: &StudyExperiment) -> anyhow::Result<Vec<MutationRow>> {
    let mut rows = Vec::new();
    for name in &e.rows {
        let Some(m) = analysis::statistics::mutation_shares(l.get(name, 0)?) else {
            continue;
        };
        rows.push(MutationRow {
            run_set: name.clone(),
            mutants: m.mutants,
            positive: Num(m.positive),
            neutral: Num(m.neutral),
            negative: Num(m.negative),
            mean_effect: Num(m.mean_effect),
        });
    }
    Ok(rows)
}

/// The sizes and times of `e`'s run sets when one of them is a network arm.
fn size_rows(l: &mut Loaded, e: &StudyExperiment, runs: &Path) -> anyhow::Result<Vec<SizeRow>> {
    if !e.rows.iter().any(|n| l.weights.contains_key(n)) {
        return Ok(Vec::new());
    }
    let mut rows = Vec::new();
    for name in &e.rows {
        let weights = l.weights.get(name).copied();
        let x = l.get(name, 0)?;
        let sizes: Vec<f64> = match weights {
            Some(w) => vec![w as f64; x.runs.len()],
            None => (x.runs.iter())
                .filter_map(|r| r.generations.last())
                .map(|g| g.best_orf_lengths.iter().sum::<usize>() as f64)
                .collect(),
        };
        let timing = super::timing::read(runs, name);
        rows.push(SizeRow {
            run_set: name.clone(),
            algorithm: l.sets[name].algorithm.clone(),
            unit: if weights.is_some() {
                "weights"
            } else {
                "nodes"
            }
            .into(),
            size: (!sizes.is_empty()).then(|| Quartiles::of(&sizes)),
            seconds_per_run: Num(timing.as_ref().map_or(f64::NAN, |t| t.per_run())),
            resumed: timing.is_some_and(|t| t.resumed),
        });
    }
    Ok(rows)
}

fn test_rows(l: &mut Loaded, e: &StudyExperiment) -> anyhow::Result<Vec<TestRow>> {
    let mut rows = Vec::new();
    for name in &e.rows {
        let s = analysis::statistics(l.get(name, 0)?);
        for (world, g) in &s.generalization {
            rows.push(TestRow {
                run_set: name.clone(),
                world: world.clone(),
                controllers: g.test.len(),
                train: MeanSd {
                    mean: Num(g.train_mean),
                    sd: Num(g.train_sd),
                },
                test: MeanSd {
                    mean: Num(g.test_mean),
                    sd: Num(g.test_sd),
                },
                correlation: g.correlation,
            });
        }
    }
    Ok(rows)
}

fn generalization_tables(
    l: &mut Loaded,
    e: &StudyExperiment,
) -> anyhow::Result<Vec<GeneralizationTable>> {
    let mut out = Vec::new();
    for (name, world) in &e.generalize {
        let g = l.generalization(name, world)?;
        let mut rows = vec![
            ScoresRow::of(Controllers::WholeFinalPopulations, &g.final_population),
            ScoresRow::of(Controllers::UniqueSuccessful, &g.successful_unique),
        ];
        for (len, s) in &g.successful_unique_by_length {
            rows.push(ScoresRow::of(
                Controllers::SuccessfulOfLength(len.clone()),
                s,
            ));
        }
        let r2 = |f: &Option<gep_core::analysis::PolyFit>| {
            f.as_ref().map(|f| f.r_squared).filter(|r| r.is_finite())
        };
        out.push(GeneralizationTable {
            run_set: name.clone(),
            world: world.clone(),
            threshold: Num(g.threshold),
            rows,
            test_on_train_r2: r2(&g.test_vs_train_poly4),
            test_on_length_r2: r2(&g.successful_test_vs_length_poly4),
        });
    }
    Ok(out)
}

/// The reality gap (beyond the study): each run's best controller of a pair of run sets,
/// evolved without (`a`) and with (`b`) noise, scored again in three conditions under the
/// noise of `b`; the drop from training and Mann-Whitney on each condition, `b` against `a`.
fn reality_gaps(l: &Loaded, e: &StudyExperiment) -> anyhow::Result<Vec<RealityGap>> {
    use crate::analysis::transfer::{Transfer, transfers};
    let mut out = Vec::new();
    for p in &e.reality_gap {
        let noise = l.configs[&p.b].noise();
        let clean = transfers(&l.files[&p.a], &noise)?;
        let noisy = transfers(&l.files[&p.b], &noise)?;
        type Of = fn(&Transfer) -> f64;
        let conditions: [Of; 3] = [|t| t.clean, |t| t.noisy, |t| t.dynamic];
        let mut rows = Vec::new();
        for (evolved_with_noise, runs) in [(false, &clean), (true, &noisy)] {
            rows.push(GapRow {
                evolved_with_noise,
                runs: runs.len(),
                training: MeanSd::of(&runs.iter().map(|t| t.train).collect::<Vec<_>>()),
                conditions: conditions
                    .iter()
                    .map(|of| {
                        (
                            MeanSd::of(&runs.iter().map(of).collect::<Vec<_>>()),
                            MeanSd::of(&runs.iter().map(|t| t.train - of(t)).collect::<Vec<_>>()),
                        )
                    })
                    .collect(),
            });
        }
        let tests = GAP_CONDITIONS
            .iter()
            .zip(conditions)
            .map(|(label, of)| {
                let a: Vec<f64> = noisy.iter().map(of).collect();
                let b: Vec<f64> = clean.iter().map(of).collect();
                GapTest {
                    condition: label.to_string(),
                    test: mann_whitney_u(&a, &b),
                }
            })
            .collect();
        out.push(RealityGap {
            clean: p.a.clone(),
            noisy: p.b.clone(),
            noise,
            rows,
            tests,
        });
    }
    Ok(out)
}

/// Teams (beyond the study): each team run set's best team of its last generation, per
/// robot, and Mann-Whitney per robot between the experiment's team pairs.
fn teams(l: &Loaded, e: &StudyExperiment) -> anyhow::Result<Option<Teams>> {
    use crate::analysis::teams::{TeamScore, team_scores};
    if e.teams.is_empty() {
        return Ok(None);
    }
    let mut scores: BTreeMap<&String, Vec<TeamScore>> = BTreeMap::new();
    for name in &e.teams {
        scores.insert(name, team_scores(&l.files[name])?);
    }
    let share = |s: &[TeamScore], of: fn(&TeamScore) -> bool| {
        Num(s.iter().filter(|t| of(t)).count() as f64 / s.len().max(1) as f64)
    };
    let mut rows = Vec::new();
    for name in &e.teams {
        let s = &scores[name];
        let team = l.configs[name].team.clone().unwrap_or_default();
        let controllers = match team.control {
            gep_sim::continuous::TeamControl::Homogeneous => "homogeneous".to_string(),
            gep_sim::continuous::TeamControl::Coevolved => format!(
                "co-evolved, {} partners",
                match team.partners {
                    gep_core::coevolution::PartnerChoice::Best => "best",
                    gep_core::coevolution::PartnerChoice::Random => "random",
                }
            ),
        };
        let food: Vec<f64> = s.iter().map(TeamScore::food_per_robot).collect();
        let assembled: Vec<f64> = (s.iter())
            .filter_map(|t| t.assembled.map(|a| a / t.robots as f64))
            .collect();
        rows.push(TeamRow {
            run_set: name.clone(),
            robots: team.size,
            controllers,
            runs: s.len(),
            success_rate: share(s, |t| t.success),
            cleared: share(s, |t| t.cleared),
            fitness_per_robot: MeanSd::of(
                &s.iter()
                    .map(TeamScore::fitness_per_robot)
                    .collect::<Vec<_>>(),
            ),
            food_per_robot: MeanSd::of(&food),
            food_quartiles: (!food.is_empty()).then(|| Quartiles::of(&food)),
            assembled: (!assembled.is_empty()).then(|| MeanSd::of(&assembled)),
        });
    }
    let mut pairs = Vec::new();
    for p in &e.team_pairs {
        type Of = fn(&TeamScore) -> f64;
        let measures: [(&str, Of); 2] = [
            ("food per robot", TeamScore::food_per_robot),
            ("fitness per robot", TeamScore::fitness_per_robot),
        ];
        for (measure, of) in measures {
            let a: Vec<f64> = scores[&p.a].iter().map(of).collect();
            let b: Vec<f64> = scores[&p.b].iter().map(of).collect();
            pairs.push(TeamPair {
                a: p.a.clone(),
                b: p.b.clone(),
                measure: measure.to_string(),
                test: mann_whitney_u(&a, &b),
            });
        }
    }
    Ok(Some(Teams { rows, pairs }))
}

/// The head sweep's rows, and its chart written under `plots`.
fn sweep(
    l: &mut Loaded,
    e: &StudyExperiment,
    plots: &Path,
) -> anyhow::Result<(Vec<SweepRow>, Option<std::path::PathBuf>)> {
    if e.sweep.is_empty() {
        return Ok((Vec::new(), None));
    }
    let mut rows = Vec::new();
    let mut points = Vec::new();
    for name in &e.sweep {
        let x = l.get(name, 0)?;
        let rate = curves(x).success_rate.last().copied().unwrap_or(0.0);
        let evals = evaluations_to_success(x);
        points.push((x.head as f64, rate));
        rows.push(SweepRow {
            head: x.head,
            run_set: name.clone(),
            runs: x.runs.len(),
            success_rate: Num(rate),
            mean_evaluations: mean_or_nan(&evals),
        });
    }
    Ok((rows, Some(crate::plots::head_sweep(plots, &points)?)))
}

/// The largest arm both run sets reach (0: all they have).
fn common_arm(l: &Loaded, e: &StudyExperiment, names: &[&String]) -> usize {
    arms(e)
        .into_iter()
        .rev()
        .find(|&arm| {
            arm == 0 || e.budget_arms || names.iter().all(|n| l.sets[*n].generations >= arm)
        })
        .unwrap_or(0)
}

/// Charts: each pair at the largest arm both reach, or all rows together when the
/// experiment has no pair.
fn figures(
    l: &mut Loaded,
    e: &StudyExperiment,
    dir: &Path,
) -> anyhow::Result<Vec<std::path::PathBuf>> {
    let mut groups: Vec<(String, Vec<String>, bool)> = e
        .pairs
        .iter()
        .map(|p| {
            (
                format!("{}--{}", p.a, p.b),
                vec![p.a.clone(), p.b.clone()],
                true,
            )
        })
        .collect();
    if groups.is_empty() && e.sweep.is_empty() {
        groups.push(("all".into(), e.rows.clone(), false));
    }
    let mut out = Vec::new();
    for (folder, names, pair) in groups {
        let arm = common_arm(l, e, &names.iter().collect::<Vec<_>>());
        let exps = l.all(&names, arm)?;
        let cmp = pair.then(|| analysis::compare(exps[0], exps[1]));
        out.extend(crate::plots::write_all(
            &dir.join(folder),
            &exps,
            cmp.as_ref(),
        )?);
    }
    Ok(out)
}

/// A config value as TOML, its numbers as written in the config (stored as f32).
fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => format!("{}", *f as f32),
        toml::Value::Table(t) => {
            let items: Vec<String> = t
                .iter()
                .map(|(k, v)| format!("{k} = {}", show(v)))
                .collect();
            format!("{{ {} }}", items.join(", "))
        }
        other => other.to_string(),
    }
}

/// The readings of the open choices in force in an experiment's run sets.
fn readings(l: &Loaded, e: &StudyExperiment) -> Vec<Reading> {
    let mut found: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    for name in &e.rows {
        let Ok(v) = toml::Value::try_from(&l.configs[name]) else {
            continue;
        };
        for key in READINGS {
            let mut cur = Some(&v);
            for part in key.split('.') {
                cur = cur.and_then(|c| c.get(part));
            }
            if let Some(x) = cur {
                let text = show(x);
                let list = found.entry(key).or_default();
                if !list.contains(&text) {
                    list.push(text);
                }
            }
        }
    }
    found
        .into_iter()
        .map(|(key, values)| Reading {
            key: key.to_string(),
            values,
        })
        .collect()
}

/// The relative path of `p` inside the study folder `dir`.
fn inside(dir: &Path, p: &Path) -> String {
    p.strip_prefix(dir).unwrap_or(p).display().to_string()
}

/// Computes the results of the experiments `exps` from the run files under `dir/runs`,
/// writing their charts into `dir/plots` and their CSV tables into `dir/csv`.
pub fn compute(
    plan: &Plan,
    exps: &[StudyExperiment],
    dir: &Path,
    configs: &Path,
    (only, beyond): (&[String], bool),
) -> anyhow::Result<StudyResults> {
    let runs = dir.join("runs");
    let mut l = Loaded::open(plan, exps, &runs, configs)?;
    let (config_checks, claims): (Vec<Judged>, Vec<Judged>) =
        super::published::judge(&mut l, plan, exps)?
            .into_iter()
            .partition(|j| j.config_check);
    let mut experiments = Vec::new();
    for e in exps {
        let mut arm_tables = Vec::new();
        for arm in arms(e) {
            let runs = runs_rows(&mut l, e, arm)?;
            let by_room = if e.by_room {
                Some(room_table(&mut l, e, arm)?)
            } else {
                None
            };
            let pairs = pair_rows(&mut l, e, arm)?;
            arm_tables.push(ArmTables {
                generations: arm,
                budget: e.budget_arms,
                runs,
                by_room,
                pairs,
            });
            l.forget_cuts();
        }
        let linkers = linker_rows(&mut l, e)?;
        let mutation = mutation_rows(&mut l, e)?;
        let tests = test_rows(&mut l, e)?;
        let sizes = size_rows(&mut l, e, &runs)?;
        let generalization = generalization_tables(&mut l, e)?;
        let reality_gap = reality_gaps(&l, e)?;
        let teams = teams(&l, e)?;
        let plots = dir.join("plots").join(e.id);
        let (sweep, sweep_plot) = sweep(&mut l, e, &plots)?;
        let mut pictures: Vec<std::path::PathBuf> = sweep_plot.into_iter().collect();
        pictures.extend(figures(&mut l, e, &plots)?);
        let loaded = l.all(&e.rows, 0)?;
        let csv = dir.join("csv").join(e.id);
        std::fs::create_dir_all(&csv)?;
        crate::tidy_csv::write(&csv, &loaded, true)?;
        experiments.push(ExperimentResults {
            id: e.id.to_string(),
            title: e.title.to_string(),
            beyond: e.beyond,
            run_sets: e.rows.clone(),
            readings: readings(&l, e),
            arms: arm_tables,
            linkers,
            mutation,
            tests,
            generalization,
            reality_gap,
            teams,
            sizes,
            sweep,
            figures: pictures.iter().map(|p| inside(dir, p)).collect(),
            csv: format!("csv/{}/", e.id),
        });
        // one experiment's run sets in memory at a time
        l.cache.clear();
    }
    Ok(StudyResults {
        scale: plan.scale,
        only: only.to_vec(),
        beyond,
        beyond_not_run: (plan.experiments.iter())
            .filter(|p| p.beyond && !exps.iter().any(|e| e.id == p.id))
            .map(|p| p.id.to_string())
            .collect(),
        claims,
        config_checks,
        experiments,
    })
}
