//! The runs of one experiment as read back from its run files: merged by seed, checked to
//! be one experiment, cut to a generation arm, with what of them is incomplete.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use gep_runfile::{
    BestMessage, GenerationMessage, PopulationMessage, RunData, RunFile, SummaryMessage,
};

use crate::config::Config;
use crate::experiment::RecordedTables;
use crate::resolve::recorded_tables;
use crate::resolve::resolve_recorded;

/// The runs of one experiment, merged from its files.
pub struct ExperimentRuns {
    /// Label (the config's name).
    pub label: String,
    /// The files read.
    pub files: Vec<PathBuf>,
    /// The runs, by seed.
    pub runs: Vec<RunData>,
    /// The success predicate.
    pub success: f64,
    /// Names of the linking set (mgGEP-LE), in symbol order.
    pub linkers: Vec<String>,
    /// Head length of the genes.
    pub head: usize,
    /// What is scored (see `Task::task_name`).
    pub task: &'static str,
    /// Genes per chromosome.
    pub genes: usize,
    /// Why the runs are not all complete: damage, runs that end early (killed, or cut at
    /// damage), runs missing.
    pub incomplete: Vec<String>,
    /// What else the files hold that is not read (bytes after a finished file's end).
    pub notes: Vec<String>,
}

/// Reads and merges the files of one experiment (a duplicate seed or a different config is
/// an error), keeping only the first `generations` generations of each run when given (the
/// 200-generation arm of a 500-generation run); statistics of the final population and of
/// the run's end (phenotype lengths, test worlds, gene shares) are then left out.
pub fn load(files: &[PathBuf], generations: Option<usize>) -> anyhow::Result<ExperimentRuns> {
    load_parts(files, generations, true)
}

/// As [`load`]; unless `chromosomes`, without the chromosomes (best of every generation,
/// final populations), which no table needs.
pub fn load_parts(
    files: &[PathBuf],
    generations: Option<usize>,
    chromosomes: bool,
) -> anyhow::Result<ExperimentRuns> {
    let first = files.first().ok_or_else(|| anyhow!("no run file given"))?;
    let mut config_text = None;
    let mut runs: Vec<RunData> = Vec::new();
    let mut seeds: BTreeMap<u64, PathBuf> = BTreeMap::new();
    let mut incomplete = Vec::new();
    let mut notes = Vec::new();
    let mut tables = RecordedTables::new();
    for f in files {
        let file = RunFile::read_parts(f, chromosomes)?;
        incomplete.extend(partial_runs(f, &file, generations));
        notes.extend(file_notes(f, &file));
        for (name, text) in recorded_tables(&file) {
            if tables.get(&name).is_some_and(|t| *t != text) {
                bail!(
                    "{}: a different experiment than {} (the sample table {} it recorded differs); pass it with --compare",
                    f.display(),
                    first.display(),
                    crate::output::terminal(&name)
                );
            }
            tables.insert(name, text);
        }
        match &config_text {
            None => config_text = Some(file.config.config.clone()),
            Some(c) if *c != file.config.config => bail!(
                "{}: a different experiment than {} (the configs differ); pass it with --compare",
                f.display(),
                first.display()
            ),
            _ => {}
        }
        for mut r in file.runs {
            if let Some(n) = generations
                && r.generations.len() > n
            {
                r.generations.truncate(n);
                r.population = None;
                r.summary = None;
            }
            if r.generations.is_empty() {
                continue;
            }
            if let Some(other) = seeds.insert(r.seed, f.clone()) {
                bail!(
                    "{}: run seed {} is also in {}; each seed may appear once",
                    f.display(),
                    r.seed,
                    other.display()
                );
            }
            runs.push(r);
        }
    }
    let text = config_text.unwrap_or_default();
    let config =
        Config::parse(&text).map_err(|e| anyhow!("{}: recorded config: {e}", first.display()))?;
    let exp = resolve_recorded(&config, Path::new("."), &tables)
        .map_err(|e| anyhow!("{}: recorded config: {e}", first.display()))?;
    if runs.is_empty() {
        bail!("{}: no finished generation in the file(s)", first.display());
    }
    let roles = exp.roles();
    if roles > 1 {
        runs = team_runs(runs, roles);
    }
    runs.sort_by_key(|r| r.seed);
    Ok(ExperimentRuns {
        label: config.display_name(first),
        files: files.to_vec(),
        runs,
        success: exp.task.success(),
        linkers: config.algorithm.set.clone(),
        head: config.algorithm.head,
        task: exp.task.task_name(),
        genes: exp.genome.genes(),
        incomplete,
        notes,
    })
}

/// The team-runs of a co-evolved experiment's role runs (role r of team-run k is run
/// k·R + r), each as one run: a generation's best is the best team any role scored in it
/// (every individual is scored in a whole team), its counts the roles' sums, its means
/// their means; the team-run is known by its first role's seed.
fn team_runs(runs: Vec<RunData>, roles: usize) -> Vec<RunData> {
    let mut teams: BTreeMap<usize, Vec<RunData>> = BTreeMap::new();
    for r in runs {
        let (k, _) = crate::coevolve::team_of(r.run, roles);
        teams.entry(k).or_default().push(r);
    }
    teams
        .into_iter()
        .map(|(k, mut members)| {
            members.sort_by_key(|r| r.run);
            team_run(k, &members)
        })
        .collect()
}

/// The first generation any role's best reached the success predicate, with its evaluations.
fn first(summaries: &[SummaryMessage]) -> Option<(usize, u64)> {
    (summaries.iter())
        .filter_map(|s| s.first_success.zip(s.evaluations_to_success))
        .min()
}

/// One team-run from its roles' runs.
fn team_run(k: usize, roles: &[RunData]) -> RunData {
    let n = roles.iter().map(|r| r.generations.len()).min().unwrap_or(0);
    let mean = |v: &mut dyn Iterator<Item = f64>| {
        let (s, c) = v.fold((0.0, 0usize), |(s, c), x| (s + x, c + 1));
        s / c.max(1) as f64
    };
    let sum = |a: &[usize], b: &[usize]| -> Vec<usize> {
        let mut v = a.to_vec();
        v.resize(a.len().max(b.len()), 0);
        for (x, y) in v.iter_mut().zip(b) {
            *x += y;
        }
        v
    };
    let mut generations = Vec::new();
    let mut best = Vec::new();
    for g in 0..n {
        let gens: Vec<&GenerationMessage> = roles.iter().map(|r| &r.generations[g]).collect();
        let top = (0..gens.len())
            .max_by(|&a, &b| gens[a].best.total_cmp(&gens[b].best).then(b.cmp(&a)))
            .unwrap_or(0);
        let fold = |f: fn(&GenerationMessage) -> &Vec<usize>| {
            gens.iter().fold(Vec::new(), |acc, m| sum(&acc, f(m)))
        };
        generations.push(GenerationMessage {
            run: k,
            seed: roles[0].seed,
            best: gens[top].best,
            mean: mean(&mut gens.iter().map(|m| m.mean)),
            median: mean(&mut gens.iter().map(|m| m.median)),
            worst: gens.iter().map(|m| m.worst).fold(f64::INFINITY, f64::min),
            evaluations: gens.iter().map(|m| m.evaluations).sum(),
            computed: gens.iter().map(|m| m.computed).sum(),
            mean_size: mean(&mut gens.iter().map(|m| m.mean_size)),
            terminal_roots: gens.iter().map(|m| m.terminal_roots).sum(),
            successes: gens.iter().map(|m| m.successes).sum(),
            best_orf_lengths: gens[top].best_orf_lengths.clone(),
            linker_usage: fold(|m| &m.linker_usage),
            linker_usage_successful: fold(|m| &m.linker_usage_successful),
            mutation_effect: None,
            ..gens[0].clone()
        });
        if let Some(b) = roles[top].best.get(g) {
            best.push(BestMessage {
                run: k,
                ..b.clone()
            });
        }
    }
    let population = roles
        .iter()
        .map(|r| r.population.clone())
        .collect::<Option<Vec<PopulationMessage>>>()
        .map(|pops| PopulationMessage {
            run: k,
            chromosomes: pops.iter().flat_map(|p| p.chromosomes.clone()).collect(),
            fitness: pops.iter().flat_map(|p| p.fitness.clone()).collect(),
            sizes: pops.iter().flat_map(|p| p.sizes.clone()).collect(),
            ..pops[0].clone()
        });
    let summary = roles
        .iter()
        .map(|r| r.summary.clone())
        .collect::<Option<Vec<SummaryMessage>>>()
        .map(|s| SummaryMessage {
            run: k,
            seed: roles[0].seed,
            best: s.iter().map(|s| s.best).fold(f64::MIN, f64::max),
            evaluations: s.iter().map(|s| s.evaluations).sum(),
            computed: s.iter().map(|s| s.computed).sum(),
            first_success: first(&s).map(|f| f.0),
            // every role evaluated its population up to then
            evaluations_to_success: first(&s).map(|f| f.1 * s.len() as u64),
            gene_use: s.iter().fold(Vec::new(), |acc, s| sum(&acc, &s.gene_use)),
            interrupted: s.iter().any(|s| s.interrupted),
            ..s[0].clone()
        });
    RunData {
        run: k,
        seed: roles[0].seed,
        generations,
        best,
        population,
        summary,
        verbatim: Vec::new(),
        cut: (roles.iter().filter_map(|r| r.cut.clone())).min_by_key(|c| c.generation),
    }
}

/// What of a file's runs is incomplete: damaged chunks (with their offsets), runs that end
/// early (no summary, or stopped by a signal; cut at damage, with where) and runs of its seeds
/// that are missing (or cut before their first generation).
pub fn partial_runs(f: &Path, file: &RunFile, generations: Option<usize>) -> Vec<String> {
    let mut notes: Vec<String> = file
        .damaged
        .iter()
        .map(|d| format!("{}: damaged: {d}; its records are left out", f.display()))
        .collect();
    for r in &file.runs {
        let reached = r.generations.last().map_or(0, |g| g.generation + 1);
        if generations.is_some_and(|n| reached >= n) {
            continue;
        }
        notes.extend(r.incomplete_note(f));
    }
    let missing: Vec<String> = file
        .config
        .seeds
        .iter()
        .filter(|(k, _)| {
            !file
                .runs
                .iter()
                .any(|r| r.run == *k && (!r.generations.is_empty() || r.cut.is_some()))
        })
        .map(|(k, _)| k.to_string())
        .collect();
    if !missing.is_empty() {
        notes.push(format!(
            "{}: run(s) {} have no generation",
            f.display(),
            missing.join(", ")
        ));
    }
    notes
}

/// What a file holds that no reading uses, one line each: bytes after the end of a finished
/// file.
pub fn file_notes(f: &Path, file: &RunFile) -> Vec<String> {
    (file.trailing > 0)
        .then(|| {
            format!(
                "{}: {} bytes after the end of the finished file (ignored)",
                f.display(),
                file.trailing
            )
        })
        .into_iter()
        .collect()
}
