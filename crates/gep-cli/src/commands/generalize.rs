//! `gepbot generalize`: every controller of the final populations tested in another world,
//! with the study's generalisation statistics.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use anyhow::anyhow;
use gep_core::analysis::{histogram, pearson, polyfit};
use gep_core::stats::{mean, std_dev};
use gep_core::{LinkerPrograms, Phenotype};
use rayon::prelude::*;
use serde_json::json;

use crate::cli::GeneralizeArgs;
use crate::config::Config;
use crate::experiment::resolve;
use gep_runfile::RunFile;

fn stats(train: &[f64], test: &[f64], threshold: f64) -> serde_json::Value {
    let good = test.iter().filter(|&&t| t >= threshold).count();
    json!({
        "count": test.len(),
        "train_mean": mean(train), "train_sd": std_dev(train),
        "test_mean": mean(test), "test_sd": std_dev(test),
        "share_at_threshold": if test.is_empty() { 0.0 } else { good as f64 / test.len() as f64 },
        "correlation": Some(pearson(train, test)).filter(|r| r.is_finite()),
        "test_histogram_bins_of_50": histogram(test, 0.0, 50.0),
    })
}

/// Every controller of the final populations of `files` (one experiment) tested in `world`:
/// the study's generalisation statistics as JSON.
pub fn analyse(
    files: &[PathBuf],
    world: &str,
    threshold: Option<f64>,
) -> anyhow::Result<serde_json::Value> {
    let first = files.first().ok_or_else(|| anyhow!("no run file given"))?;
    let mut runs = Vec::new();
    let mut recorded = String::new();
    for f in files {
        let file = RunFile::read(f)?;
        recorded = file.config.config;
        runs.extend(file.runs);
    }
    runs.sort_by_key(|r| r.run);
    let config = Config::parse(&recorded)
        .map_err(|e| anyhow!("{}: recorded config: {e}", first.display()))?;
    let exp = resolve(&config, Path::new("."))
        .map_err(|e| anyhow!("{}: recorded config: {e}", first.display()))?;
    let test = exp
        .task
        .in_world(world)
        .map_err(|e| anyhow!("--world {world}: {e}"))?;
    let threshold = threshold.unwrap_or(0.95 * test.success());
    let linkers = LinkerPrograms::new(&exp.genome);
    let mut train = Vec::new();
    let mut tested = Vec::new();
    let mut sizes = Vec::new();
    let mut expressions = Vec::new();
    for run in &runs {
        let Some(pop) = &run.population else { continue };
        let results: Vec<(f64, usize, String)> = pop
            .chromosomes
            .par_iter()
            .map(|c| {
                let p = Phenotype::express(&exp.genome, &linkers, c);
                (
                    test.fitness(&p),
                    p.size(),
                    p.expression(exp.genome.alphabet()),
                )
            })
            .collect();
        for ((t, size, expr), &f) in results.into_iter().zip(&pop.fitness) {
            train.push(f);
            tested.push(t);
            sizes.push(size);
            expressions.push(expr);
        }
    }
    if train.is_empty() {
        return Err(anyhow!(
            "{}: no final population in the file (were the runs interrupted?)",
            first.display()
        ));
    }
    // unique controllers that reached the maximum in training, grouped by phenotype length
    let mut seen = BTreeSet::new();
    let mut groups: BTreeMap<usize, (Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for i in 0..train.len() {
        if train[i] >= exp.task.success() && seen.insert(expressions[i].clone()) {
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
    Ok(json!({
        "file": first.display().to_string(),
        "train_world": exp.task.world_name(),
        "test_world": test.world_name(),
        "threshold": threshold,
        "final_population": stats(&train, &tested, threshold),
        "test_vs_train_poly4": fit,
        "successful_unique": stats(&all_train, &all_test, threshold),
        "successful_test_vs_length_poly4": length_fit,
        "successful_unique_by_length": groups.iter().map(|(len, (tr, te))| (len.to_string(), stats(tr, te, threshold))).collect::<BTreeMap<_, _>>(),
    }))
}

/// Runs the command.
pub fn run(a: GeneralizeArgs) -> anyhow::Result<()> {
    let report = analyse(std::slice::from_ref(&a.file), &a.world, a.threshold)?;
    let threshold = report["threshold"].as_f64().unwrap_or(0.0);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    let p = &report["final_population"];
    println!(
        "{} → {}: {} controllers of the final populations; test mean {:.2} (train {:.2}); share ≥ {threshold}: {:.3}; r = {}",
        report["train_world"].as_str().unwrap_or(""),
        report["test_world"].as_str().unwrap_or(""),
        p["count"],
        p["test_mean"].as_f64().unwrap_or(f64::NAN),
        p["train_mean"].as_f64().unwrap_or(f64::NAN),
        p["share_at_threshold"].as_f64().unwrap_or(0.0),
        p["correlation"]
            .as_f64()
            .map_or("undefined".to_string(), |r| format!("{r:.3}"))
    );
    if let Some(f) = report["test_vs_train_poly4"].as_object() {
        println!(
            "4th-order fit of test on train fitness: R² = {}",
            f["r_squared"]
                .as_f64()
                .map_or("undefined".to_string(), |r| format!("{r:.3}"))
        );
    }
    for (len, s) in report["successful_unique_by_length"]
        .as_object()
        .into_iter()
        .flatten()
    {
        println!(
            "  successful, phenotype length {len}: {} unique; test mean {:.2} ± {:.2}; share ≥ threshold {:.3}",
            s["count"],
            s["test_mean"].as_f64().unwrap_or(f64::NAN),
            s["test_sd"].as_f64().unwrap_or(f64::NAN),
            s["share_at_threshold"].as_f64().unwrap_or(0.0)
        );
    }
    Ok(())
}
