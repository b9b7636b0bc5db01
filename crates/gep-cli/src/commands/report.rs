//! `gepbot report`: the study's statistics over the runs of one or two experiments, as text,
//! JSON or Markdown, with plots.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use gep_core::analysis::{self, MannWhitney, Quartiles, mann_whitney_u};
use gep_core::stats::{mean, std_dev};
use serde::Serialize;
use serde_json::json;

use crate::cli::ReportArgs;
use crate::config::Config;
use crate::experiment::resolve;
use crate::plots;
use gep_runfile::{RunData, RunFile};

/// The runs of one experiment, merged from its files.
pub struct Experiment {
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
    /// Why the runs are not all complete: runs that end early, runs missing.
    pub incomplete: Vec<String>,
}

/// Reads and merges the files of one experiment (a duplicate seed or a different config is
/// an error), keeping only the first `generations` generations of each run when given (the
/// 200-generation arm of a 500-generation run); statistics of the final population and of
/// the run's end (phenotype lengths, test worlds, gene shares) are then left out.
pub fn load(files: &[PathBuf], generations: Option<usize>) -> anyhow::Result<Experiment> {
    load_parts(files, generations, true)
}

/// As [`load`]; unless `chromosomes`, without the chromosomes (best of every generation,
/// final populations), which no table needs.
pub fn load_parts(
    files: &[PathBuf],
    generations: Option<usize>,
    chromosomes: bool,
) -> anyhow::Result<Experiment> {
    let first = files.first().ok_or_else(|| anyhow!("no run file given"))?;
    let mut config_text = None;
    let mut runs: Vec<RunData> = Vec::new();
    let mut seeds: BTreeMap<u64, PathBuf> = BTreeMap::new();
    let mut incomplete = Vec::new();
    for f in files {
        let file = RunFile::read_parts(f, chromosomes)?;
        incomplete.extend(partial_runs(f, &file, generations));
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
    let exp = resolve(&config, Path::new("."))
        .map_err(|e| anyhow!("{}: recorded config: {e}", first.display()))?;
    if runs.is_empty() {
        bail!("{}: no finished generation in the file(s)", first.display());
    }
    runs.sort_by_key(|r| r.seed);
    Ok(Experiment {
        label: config.display_name(first),
        files: files.to_vec(),
        runs,
        success: exp.task.success(),
        linkers: config.algorithm.set.clone(),
        head: config.algorithm.head,
        task: exp.task.task_name(),
        genes: exp.genome.genes(),
        incomplete,
    })
}

/// What of a file's runs is incomplete: runs that end early (no summary, or stopped by a
/// signal) and runs of its seeds that are missing.
fn partial_runs(f: &Path, file: &RunFile, generations: Option<usize>) -> Vec<String> {
    let mut notes = Vec::new();
    for r in &file.runs {
        let reached = r.generations.last().map_or(0, |g| g.generation + 1);
        let cut = generations.is_some_and(|n| reached >= n);
        let stopped = r.summary.as_ref().is_none_or(|s| s.interrupted);
        if stopped && !cut {
            notes.push(format!(
                "{}: run {} ends early, after {reached} generation(s)",
                f.display(),
                r.run
            ));
        }
    }
    let missing: Vec<String> = file
        .config
        .seeds
        .iter()
        .filter(|(k, _)| {
            !file
                .runs
                .iter()
                .any(|r| r.run == *k && !r.generations.is_empty())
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

/// Per-generation curves of one experiment.
#[derive(Serialize)]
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

fn best_curves(e: &Experiment) -> Vec<Vec<f64>> {
    e.runs
        .iter()
        .map(|r| r.generations.iter().map(|g| g.best).collect())
        .collect()
}

/// The curves of an experiment.
pub fn curves(e: &Experiment) -> Curves {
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
pub fn run_averages(e: &Experiment) -> Vec<f64> {
    best_curves(e).iter().map(|c| mean(c)).collect()
}

/// The study's statistics of one experiment as JSON.
pub fn summary(e: &Experiment) -> serde_json::Value {
    let c = curves(e);
    let mut to_success = Vec::new();
    let mut successful = 0;
    for r in &e.runs {
        if let Some(g) = r.generations.iter().find(|g| g.best >= e.success) {
            successful += 1;
            to_success.push(g.evaluations as f64);
        }
    }
    let last_linker: Vec<usize> = e.runs.iter().filter_map(|r| r.generations.last()).fold(
        vec![0; e.linkers.len()],
        |mut acc, g| {
            for (a, n) in acc.iter_mut().zip(&g.linker_usage_successful) {
                *a += n;
            }
            acc
        },
    );
    let linker_total: usize = last_linker.iter().sum();
    let linkers: BTreeMap<String, f64> = e
        .linkers
        .iter()
        .zip(&last_linker)
        .map(|(n, &k)| {
            (
                n.clone(),
                if linker_total > 0 {
                    k as f64 / linker_total as f64
                } else {
                    0.0
                },
            )
        })
        .collect();
    let (mut pos, mut neu, mut neg, mut effect) = (0usize, 0usize, 0usize, 0.0);
    for g in e.runs.iter().flat_map(|r| &r.generations) {
        if let Some(m) = g.mutation_effect {
            pos += m.positive;
            neu += m.neutral;
            neg += m.negative;
            effect += m.mean_effect * (m.positive + m.neutral + m.negative) as f64;
        }
    }
    let mutants = (pos + neu + neg) as f64;
    let mutation = (mutants > 0.0).then(|| {
        json!({"positive": pos as f64 / mutants, "neutral": neu as f64 / mutants,
               "negative": neg as f64 / mutants, "mean_effect": effect / mutants, "mutants": pos + neu + neg})
    });
    let mut sizes: BTreeMap<usize, usize> = BTreeMap::new();
    for p in e.runs.iter().filter_map(|r| r.population.as_ref()) {
        for &s in &p.sizes {
            *sizes.entry(s).or_default() += 1;
        }
    }
    let mut tests: BTreeMap<String, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for s in e.runs.iter().filter_map(|r| r.summary.as_ref()) {
        for (w, f) in &s.tests {
            let t = tests.entry(w.clone()).or_default();
            t.0.push(s.best);
            t.1.push(*f);
        }
    }
    let generalisation: BTreeMap<String, serde_json::Value> = tests
        .into_iter()
        .map(|(w, (train, test))| {
            (
                w,
                json!({
                    "train_mean": mean(&train), "train_sd": std_dev(&train),
                    "test_mean": mean(&test), "test_sd": std_dev(&test),
                    "correlation": finite(analysis::pearson(&train, &test)),
                    "train": train, "test": test,
                }),
            )
        })
        .collect();
    let mut gene_steps: Vec<usize> = Vec::new();
    for s in e.runs.iter().filter_map(|r| r.summary.as_ref()) {
        gene_steps.resize(gene_steps.len().max(s.gene_use.len()), 0);
        for (a, n) in gene_steps.iter_mut().zip(&s.gene_use) {
            *a += n;
        }
    }
    let steps_total = gene_steps.iter().sum::<usize>();
    let gene_shares: Vec<f64> = gene_steps
        .iter()
        .map(|&n| n as f64 / steps_total.max(1) as f64)
        .collect();
    let last = |v: &[f64]| v.last().copied().unwrap_or(f64::NAN);
    let population = |g: &gep_runfile::GenerationMessage| g.terminal_roots as f64;
    let roots: Vec<f64> = e
        .runs
        .iter()
        .filter_map(|r| r.generations.last())
        .map(population)
        .collect();
    let size = e
        .runs
        .iter()
        .find_map(|r| r.population.as_ref())
        .map_or(0, |p| p.fitness.len());
    // whole controllers of one node per gene, in the final populations
    let finals: Vec<&gep_runfile::PopulationMessage> = e
        .runs
        .iter()
        .filter_map(|r| r.population.as_ref())
        .collect();
    let one_node = finals
        .iter()
        .flat_map(|p| &p.sizes)
        .filter(|&&s| s <= e.genes)
        .count();
    let one_node_share = finals.iter().map(|p| p.sizes.len()).sum::<usize>();
    json!({
        "name": e.label,
        "files": e.files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
        "runs": e.runs.len(),
        "seeds": e.runs.iter().map(|r| r.seed).collect::<Vec<_>>(),
        "success_predicate": e.success,
        "successful_runs": successful,
        "success_rate": last(&c.success_rate),
        "mean_evaluations_to_success": (!to_success.is_empty()).then(|| mean(&to_success)),
        "final_best": c.best.last(),
        "run_average_best": run_averages(e),
        "linker_usage_successful": linkers,
        "gene_shares_of_best": gene_shares,
        "mutation_effect": mutation,
        "orf_lengths": sizes,
        "terminal_root_share": (size > 0).then(|| mean(&roots) / size as f64),
        "one_node_controller_share": (one_node_share > 0).then(|| one_node as f64 / one_node_share as f64),
        "incomplete": e.incomplete,
        "generalisation": generalisation,
        "curves": c,
    })
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The comparison of two experiments.
pub fn compare(a: &Experiment, b: &Experiment) -> serde_json::Value {
    let mw: Option<MannWhitney> = mann_whitney_u(&run_averages(a), &run_averages(b));
    let (ba, bb) = (best_curves(a), best_curves(b));
    let len = ba.iter().chain(&bb).map(Vec::len).max().unwrap_or(0);
    let at = |c: &[Vec<f64>], g: usize| -> Vec<f64> {
        c.iter()
            .filter_map(|r| r.get(g).or(r.last()).copied())
            .collect()
    };
    let per_gen: Vec<Option<f64>> = (0..len)
        .map(|g| mann_whitney_u(&at(&ba, g), &at(&bb, g)).map(|m| m.p_two_sided))
        .collect();
    json!({
        "a": a.label, "b": b.label,
        "mann_whitney": mw,
        "p_per_generation": per_gen,
    })
}

/// Success against head size: one experiment per file.
fn sweep(args: &ReportArgs) -> anyhow::Result<()> {
    let mut exps: Vec<Experiment> = args
        .files
        .iter()
        .map(|f| load(std::slice::from_ref(f), args.generations))
        .collect::<Result<_, _>>()?;
    exps.sort_by_key(|e| e.head);
    let rows: Vec<serde_json::Value> = exps
        .iter()
        .map(|e| {
            let s = summary(e);
            json!({"head": e.head, "file": e.files[0].display().to_string(), "runs": s["runs"],
                   "success_rate": s["success_rate"], "final_best": s["final_best"],
                   "mean_evaluations_to_success": s["mean_evaluations_to_success"]})
        })
        .collect();
    let mut report = json!({"by_head": rows});
    if let Some(dir) = &args.plots {
        gep_runfile::files::check_folder(dir, args.force)?;
        let points: Vec<(f64, f64)> = exps
            .iter()
            .map(|e| {
                (
                    e.head as f64,
                    curves(e).success_rate.last().copied().unwrap_or(0.0),
                )
            })
            .collect();
        let path = plots::head_sweep(dir, &points)?;
        report["plots"] = json!([path.display().to_string()]);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "{:>5} {:>6} {:>13} {:>12} {:>22}",
        "head", "runs", "success rate", "final best", "evaluations to success"
    );
    for r in report["by_head"].as_array().into_iter().flatten() {
        println!(
            "{:>5} {:>6} {:>13} {:>12} {:>22}",
            num(&r["head"]),
            num(&r["runs"]),
            num(&r["success_rate"]),
            num(&r["final_best"]["mean"]),
            num(&r["mean_evaluations_to_success"])
        );
    }
    Ok(())
}

/// Runs the command.
pub fn run(args: ReportArgs) -> anyhow::Result<()> {
    if args.by_head {
        return sweep(&args);
    }
    let a = load(&args.files, args.generations)?;
    let b = if args.compare.is_empty() {
        None
    } else {
        Some(load(&args.compare, args.generations)?)
    };
    if let Some(b) = &b
        && a.task != b.task
    {
        bail!(
            "--compare {}: a {} run, but {} is {}; compare runs of one task",
            b.files[0].display(),
            b.task,
            a.files[0].display(),
            a.task
        );
    }
    for note in a
        .incomplete
        .iter()
        .chain(b.iter().flat_map(|b| &b.incomplete))
    {
        eprintln!("gepbot: partial: {note}");
    }
    let mut report = json!({"experiments": [summary(&a)]});
    if let Some(b) = &b {
        if let Some(v) = report["experiments"].as_array_mut() {
            v.push(summary(b));
        }
        report["comparison"] = compare(&a, b);
    }
    let mut pictures = Vec::new();
    if let Some(dir) = &args.plots {
        gep_runfile::files::check_folder(dir, args.force)?;
        let exps: Vec<&Experiment> = std::iter::once(&a).chain(b.as_ref()).collect();
        pictures = plots::write_all(dir, &exps, report.get("comparison"))?;
        report["plots"] = json!(
            pictures
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
        );
    }
    if let Some(dir) = &args.csv {
        let exps: Vec<&Experiment> = std::iter::once(&a).chain(b.as_ref()).collect();
        let written = crate::tables::write(dir, &exps, args.force)?;
        report["csv"] = json!(
            written
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
        );
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else if args.markdown {
        print!("{}", markdown(&report, &pictures));
    } else {
        print!("{}", text(&report));
    }
    Ok(())
}

fn num(v: &serde_json::Value) -> String {
    match v.as_f64() {
        Some(f) if f.fract() == 0.0 && f.abs() < 1e15 => format!("{f:.0}"),
        Some(f) => format!("{f:.4}"),
        None => "–".into(),
    }
}

fn rows(report: &serde_json::Value) -> Vec<(String, Vec<String>)> {
    let exps = report["experiments"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    let col = |f: &dyn Fn(&serde_json::Value) -> String| exps.iter().map(f).collect::<Vec<_>>();
    let mut rows = vec![
        ("runs".to_string(), col(&|e| num(&e["runs"]))),
        (
            "success predicate".into(),
            col(&|e| num(&e["success_predicate"])),
        ),
        ("success rate".into(), col(&|e| num(&e["success_rate"]))),
        (
            "individuals with a one-node gene, last generation".into(),
            col(&|e| num(&e["terminal_root_share"])),
        ),
        (
            "one-node controllers (every gene one node), last generation".into(),
            col(&|e| num(&e["one_node_controller_share"])),
        ),
        (
            "mean evaluations to success".into(),
            col(&|e| num(&e["mean_evaluations_to_success"])),
        ),
        (
            "final best: mean".into(),
            col(&|e| num(&e["final_best"]["mean"])),
        ),
        (
            "final best: median [Q1, Q3]".into(),
            col(&|e| {
                format!(
                    "{} [{}, {}]",
                    num(&e["final_best"]["median"]),
                    num(&e["final_best"]["q1"]),
                    num(&e["final_best"]["q3"])
                )
            }),
        ),
    ];
    if exps.iter().any(|e| {
        e["gene_shares_of_best"]
            .as_array()
            .is_some_and(|a| a.len() > 1)
    }) {
        rows.push((
            "gene shares of the best controllers' steps".into(),
            col(&|e| {
                e["gene_shares_of_best"]
                    .as_array()
                    .map_or(String::new(), |a| {
                        a.iter()
                            .enumerate()
                            .map(|(g, v)| format!("g{} {}", g + 1, num(v)))
                            .collect::<Vec<_>>()
                            .join(", ")
                    })
            }),
        ));
    }
    if exps.iter().any(|e| !e["mutation_effect"].is_null()) {
        rows.push((
            "mutation effect +/0/−".into(),
            col(&|e| {
                let m = &e["mutation_effect"];
                format!(
                    "{}/{}/{}",
                    num(&m["positive"]),
                    num(&m["neutral"]),
                    num(&m["negative"])
                )
            }),
        ));
        rows.push((
            "mean mutation effect".into(),
            col(&|e| num(&e["mutation_effect"]["mean_effect"])),
        ));
    }
    if exps.iter().any(|e| {
        e["linker_usage_successful"]
            .as_object()
            .is_some_and(|o| !o.is_empty())
    }) {
        rows.push((
            "linkers of successful individuals".into(),
            col(&|e| {
                e["linker_usage_successful"]
                    .as_object()
                    .map_or(String::new(), |o| {
                        o.iter()
                            .map(|(k, v)| format!("{k} {}", num(v)))
                            .collect::<Vec<_>>()
                            .join(", ")
                    })
            }),
        ));
    }
    if exps.iter().any(|e| {
        e["generalisation"]
            .as_object()
            .is_some_and(|o| !o.is_empty())
    }) {
        rows.push((
            "test worlds: train → test mean (r)".into(),
            col(&|e| {
                e["generalisation"].as_object().map_or(String::new(), |o| {
                    o.iter()
                        .map(|(w, g)| {
                            format!(
                                "{w}: {} → {} ({})",
                                num(&g["train_mean"]),
                                num(&g["test_mean"]),
                                num(&g["correlation"])
                            )
                        })
                        .collect::<Vec<_>>()
                        .join("; ")
                })
            }),
        ));
    }
    rows
}

fn names(report: &serde_json::Value) -> Vec<String> {
    report["experiments"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|e| e["name"].as_str().unwrap_or("").to_string())
        .collect()
}

/// The comparison's test result as one line (empty without a comparison).
fn mann_whitney_line(report: &serde_json::Value, names: &[String]) -> String {
    let Some(m) = report
        .get("comparison")
        .and_then(|c| c.get("mann_whitney"))
        .filter(|m| !m.is_null())
    else {
        return String::new();
    };
    format!(
        "Mann-Whitney U on each run's average best fitness: U = {}, z = {}, two-tailed p = {}, one-tailed p ({} > {}) = {}\n",
        num(&m["u"]),
        num(&m["z"]),
        num(&m["p_two_sided"]),
        names[0],
        names[1],
        num(&m["p_greater"])
    )
}

fn text(report: &serde_json::Value) -> String {
    let names = names(report);
    let mut out = format!("{:<44} {}\n", "", names.join(" | "));
    for (k, v) in rows(report) {
        out.push_str(&format!("{k:<44} {}\n", v.join(" | ")));
    }
    out.push_str(&mann_whitney_line(report, &names));
    out.push_str(&partial_lines(report, ""));
    out
}

/// One line per incomplete run, so partial statistics never pass for complete ones.
fn partial_lines(report: &serde_json::Value, bullet: &str) -> String {
    let notes: Vec<String> = report["experiments"]
        .as_array()
        .into_iter()
        .flatten()
        .flat_map(|e| e["incomplete"].as_array().cloned().unwrap_or_default())
        .filter_map(|n| n.as_str().map(|s| format!("{bullet}PARTIAL: {s}\n")))
        .collect();
    notes.concat()
}

fn markdown(report: &serde_json::Value, pictures: &[PathBuf]) -> String {
    let names = names(report);
    let mut out = format!(
        "# gepbot report: {}\n\n| | {} |\n|---|{}\n",
        names.join(" vs "),
        names.join(" | "),
        "---|".repeat(names.len())
    );
    for (k, v) in rows(report) {
        out.push_str(&format!("| {k} | {} |\n", v.join(" | ")));
    }
    out.push_str(&mann_whitney_line(report, &names).replace("Mann-Whitney", "\nMann-Whitney"));
    let partial = partial_lines(report, "- ");
    if !partial.is_empty() {
        out.push_str(&format!("\n{partial}"));
    }
    for p in pictures {
        let name = p
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        out.push_str(&format!("\n![{name}]({})\n", p.display()));
    }
    out
}
