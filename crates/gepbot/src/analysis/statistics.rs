//! The study's statistics of one experiment's runs (success, evaluations to success, final
//! best, linkers, mutation effect, gene shares, test worlds) and the comparison of two.

use std::collections::BTreeMap;

use gep_core::analysis::{self, MannWhitney, Quartiles, mann_whitney_u};
use gep_core::stats::{mean, std_dev};
use gep_runfile::GenerationMessage;
use serde::Serialize;

use super::runs::ExperimentRuns;

/// Per-generation curves of one experiment.
#[derive(Clone, Debug, Serialize)]
pub struct Curves {
    /// Share of runs that reached the success predicate by each generation.
    pub success_rate: Vec<f64>,
    /// Best fitness over runs: mean, Q1, median, Q3 per generation.
    pub best: Vec<Quartiles>,
    /// Predicate − mean best, per generation.
    pub standard_fitness: Vec<f64>,
    /// Population mean fitness over runs: mean and median per generation.
    pub population_mean: Vec<Quartiles>,
}

/// Shares of the mutants by their effect on fitness, over every generation of every run.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MutationShares {
    /// Share that got better.
    pub positive: f64,
    /// Share that stayed the same.
    pub neutral: f64,
    /// Share that got worse.
    pub negative: f64,
    /// Mean of (after − before).
    pub mean_effect: f64,
    /// Mutants scored.
    pub mutants: usize,
}

/// Each run's best controller in one test world: its training and test fitness.
#[derive(Clone, Debug, Serialize)]
pub struct TestWorld {
    /// Mean training fitness.
    pub train_mean: f64,
    /// Its standard deviation.
    pub train_sd: f64,
    /// Mean test fitness.
    pub test_mean: f64,
    /// Its standard deviation.
    pub test_sd: f64,
    /// Pearson's r between training and test fitness (none when undefined).
    pub correlation: Option<f64>,
    /// Training fitness, by run.
    pub train: Vec<f64>,
    /// Test fitness, by run.
    pub test: Vec<f64>,
}

/// The study's statistics of one experiment (`report --json` writes it as is).
#[derive(Clone, Debug, Serialize)]
pub struct Statistics {
    /// The experiment's name.
    pub name: String,
    /// The files read.
    pub files: Vec<String>,
    /// Runs.
    pub runs: usize,
    /// Their seeds, ascending.
    pub seeds: Vec<u64>,
    /// The success predicate.
    pub success_predicate: f64,
    /// Runs whose best reached the predicate.
    pub successful_runs: usize,
    /// Their share in the last generation.
    pub success_rate: f64,
    /// Mean evaluations up to the first success, over the successful runs.
    pub mean_evaluations_to_success: Option<f64>,
    /// The best fitness of the last generation over runs.
    pub final_best: Option<Quartiles>,
    /// Each run's average best fitness over its generations (the Mann-Whitney sample).
    pub run_average_best: Vec<f64>,
    /// Share of each linker among the successful individuals of the last generation.
    pub linker_usage_successful: BTreeMap<String, f64>,
    /// Share of the steps each gene of the best controllers drove.
    pub gene_shares_of_best: Vec<f64>,
    /// The mutation effect, when recorded.
    pub mutation_effect: Option<MutationShares>,
    /// Individuals of the final populations by phenotype length.
    pub orf_lengths: BTreeMap<usize, usize>,
    /// Share of the last population with a one-node gene.
    pub terminal_root_share: Option<f64>,
    /// Share of the final populations whose every gene is one node.
    pub one_node_controller_share: Option<f64>,
    /// What of the runs is incomplete.
    pub incomplete: Vec<String>,
    /// The best controllers in each test world.
    pub generalization: BTreeMap<String, TestWorld>,
    /// Per-generation curves.
    pub curves: Curves,
}

/// The comparison of two experiments (Mann-Whitney U on each run's average best).
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// The first experiment's name.
    pub a: String,
    /// The second's.
    pub b: String,
    /// The test over whole runs (none with too few runs).
    pub mann_whitney: Option<MannWhitney>,
    /// The two-tailed p of the best fitness at each generation.
    pub p_per_generation: Vec<Option<f64>>,
}

fn best_curves(e: &ExperimentRuns) -> Vec<Vec<f64>> {
    e.runs
        .iter()
        .map(|r| r.generations.iter().map(|g| g.best).collect())
        .collect()
}

/// The curves of an experiment.
pub fn curves(e: &ExperimentRuns) -> Curves {
    let best = best_curves(e);
    let q = analysis::quartile_curves(&best);
    let means: Vec<Vec<f64>> = e
        .runs
        .iter()
        .map(|r| r.generations.iter().map(|g| g.mean).collect())
        .collect();
    Curves {
        success_rate: analysis::success_curve(&best, e.success),
        standard_fitness: q.iter().map(|x| e.success - x.mean).collect(),
        best: q,
        population_mean: analysis::quartile_curves(&means),
    }
}

/// Each run's average best fitness over its generations (the Mann-Whitney sample).
pub fn run_averages(e: &ExperimentRuns) -> Vec<f64> {
    best_curves(e).iter().map(|c| mean(c)).collect()
}

/// Each successful run's first generation whose best reached the success predicate.
fn first_success_records(e: &ExperimentRuns) -> impl Iterator<Item = &GenerationMessage> {
    e.runs
        .iter()
        .filter_map(|r| r.generations.iter().find(|g| g.best >= e.success))
}

/// Evaluations up to each successful run's first success.
pub fn evaluations_to_success(e: &ExperimentRuns) -> Vec<f64> {
    first_success_records(e)
        .map(|g| g.evaluations as f64)
        .collect()
}

/// The generation of each successful run's first success.
pub fn first_successes(e: &ExperimentRuns) -> Vec<usize> {
    first_success_records(e).map(|g| g.generation).collect()
}

/// Share of each linker among the successful individuals of every run's last generation.
fn linker_shares(e: &ExperimentRuns) -> BTreeMap<String, f64> {
    let mut counts = vec![0usize; e.linkers.len()];
    for g in e.runs.iter().filter_map(|r| r.generations.last()) {
        for (a, n) in counts.iter_mut().zip(&g.linker_usage_successful) {
            *a += n;
        }
    }
    let total: usize = counts.iter().sum();
    let share = |k: usize| {
        if total > 0 {
            k as f64 / total as f64
        } else {
            0.0
        }
    };
    e.linkers
        .iter()
        .zip(&counts)
        .map(|(n, &k)| (n.clone(), share(k)))
        .collect()
}

/// The mutation effect over every generation of every run (none when not recorded).
pub fn mutation_shares(e: &ExperimentRuns) -> Option<MutationShares> {
    let (mut pos, mut neu, mut neg, mut effect) = (0usize, 0usize, 0usize, 0.0);
    for m in e
        .runs
        .iter()
        .flat_map(|r| &r.generations)
        .filter_map(|g| g.mutation_effect)
    {
        pos += m.positive;
        neu += m.neutral;
        neg += m.negative;
        effect += m.mean_effect * (m.positive + m.neutral + m.negative) as f64;
    }
    let mutants = pos + neu + neg;
    let n = mutants as f64;
    (mutants > 0).then(|| MutationShares {
        positive: pos as f64 / n,
        neutral: neu as f64 / n,
        negative: neg as f64 / n,
        mean_effect: effect / n,
        mutants,
    })
}

/// The best controllers' fitness in each test world, against their training fitness.
fn test_worlds(e: &ExperimentRuns) -> BTreeMap<String, TestWorld> {
    let mut tests: BTreeMap<String, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for s in e.runs.iter().filter_map(|r| r.summary.as_ref()) {
        for (w, f) in &s.tests {
            let t = tests.entry(w.clone()).or_default();
            t.0.push(s.best);
            t.1.push(*f);
        }
    }
    tests
        .into_iter()
        .map(|(w, (train, test))| {
            let t = TestWorld {
                train_mean: mean(&train),
                train_sd: std_dev(&train),
                test_mean: mean(&test),
                test_sd: std_dev(&test),
                correlation: finite(analysis::pearson(&train, &test)),
                train,
                test,
            };
            (w, t)
        })
        .collect()
}

/// Share of the best controllers' steps each gene drove, over every run.
fn gene_shares(e: &ExperimentRuns) -> Vec<f64> {
    let mut steps: Vec<usize> = Vec::new();
    for s in e.runs.iter().filter_map(|r| r.summary.as_ref()) {
        steps.resize(steps.len().max(s.gene_use.len()), 0);
        for (a, n) in steps.iter_mut().zip(&s.gene_use) {
            *a += n;
        }
    }
    let total = steps.iter().sum::<usize>().max(1) as f64;
    steps.iter().map(|&n| n as f64 / total).collect()
}

/// Shares of one-node genes and one-node controllers in the last populations.
fn one_node_shares(e: &ExperimentRuns) -> (Option<f64>, Option<f64>) {
    let roots: Vec<f64> = e
        .runs
        .iter()
        .filter_map(|r| r.generations.last())
        .map(|g| g.terminal_roots as f64)
        .collect();
    let finals: Vec<_> = e
        .runs
        .iter()
        .filter_map(|r| r.population.as_ref())
        .collect();
    let size = finals.first().map_or(0, |p| p.fitness.len());
    let sizes = || finals.iter().flat_map(|p| &p.sizes);
    let one_node = sizes().filter(|&&s| s <= e.genes).count();
    let all = sizes().count();
    (
        (size > 0).then(|| mean(&roots) / size as f64),
        (all > 0).then(|| one_node as f64 / all as f64),
    )
}

/// The study's statistics of one experiment.
pub fn statistics(e: &ExperimentRuns) -> Statistics {
    let c = curves(e);
    let to_success = evaluations_to_success(e);
    let mut orf_lengths: BTreeMap<usize, usize> = BTreeMap::new();
    for s in e
        .runs
        .iter()
        .filter_map(|r| r.population.as_ref())
        .flat_map(|p| &p.sizes)
    {
        *orf_lengths.entry(*s).or_default() += 1;
    }
    let (terminal_root_share, one_node_controller_share) = one_node_shares(e);
    Statistics {
        name: e.label.clone(),
        files: e.files.iter().map(|f| f.display().to_string()).collect(),
        runs: e.runs.len(),
        seeds: e.runs.iter().map(|r| r.seed).collect(),
        success_predicate: e.success,
        successful_runs: to_success.len(),
        success_rate: c.success_rate.last().copied().unwrap_or(f64::NAN),
        mean_evaluations_to_success: (!to_success.is_empty()).then(|| mean(&to_success)),
        final_best: c.best.last().cloned(),
        run_average_best: run_averages(e),
        linker_usage_successful: linker_shares(e),
        gene_shares_of_best: gene_shares(e),
        mutation_effect: mutation_shares(e),
        orf_lengths,
        terminal_root_share,
        one_node_controller_share,
        incomplete: e.incomplete.clone(),
        generalization: test_worlds(e),
        curves: c,
    }
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The comparison of two experiments.
pub fn compare(a: &ExperimentRuns, b: &ExperimentRuns) -> Comparison {
    let mann_whitney = mann_whitney_u(&run_averages(a), &run_averages(b));
    let (ba, bb) = (best_curves(a), best_curves(b));
    let len = ba.iter().chain(&bb).map(Vec::len).max().unwrap_or(0);
    let at = |c: &[Vec<f64>], g: usize| -> Vec<f64> {
        c.iter()
            .filter_map(|r| r.get(g).or(r.last()).copied())
            .collect()
    };
    let p_per_generation = (0..len)
        .map(|g| mann_whitney_u(&at(&ba, g), &at(&bb, g)).map(|m| m.p_two_sided))
        .collect();
    Comparison {
        a: a.label.clone(),
        b: b.label.clone(),
        mann_whitney,
        p_per_generation,
    }
}

/// One row of a head sweep: an experiment's success at its head length.
#[derive(Clone, Debug, Serialize)]
pub struct HeadRow {
    /// The head length.
    pub head: usize,
    /// The run file.
    pub file: String,
    /// Runs.
    pub runs: usize,
    /// Share of successful runs in the last generation.
    pub success_rate: f64,
    /// The final best over runs.
    pub final_best: Option<Quartiles>,
    /// Mean evaluations to the first success.
    pub mean_evaluations_to_success: Option<f64>,
}

impl HeadRow {
    /// The row of one experiment.
    pub fn of(e: &ExperimentRuns) -> Self {
        let s = statistics(e);
        HeadRow {
            head: e.head,
            file: e.files[0].display().to_string(),
            runs: s.runs,
            success_rate: s.success_rate,
            final_best: s.final_best,
            mean_evaluations_to_success: s.mean_evaluations_to_success,
        }
    }
}
