//! Tidy CSV tables of a report (`report --csv DIR`) that pandas and R read directly: one row
//! per run × generation, one row per run, one row per run × test world.

use std::path::{Path, PathBuf};

use crate::analysis::ExperimentRuns;
use gep_runfile::files;

/// Rows of one CSV file.
type Rows = Vec<Vec<String>>;

/// A table: its file name, its header and how its rows are made.
type Table = (
    &'static str,
    &'static [&'static str],
    fn(&ExperimentRuns) -> Rows,
);

fn generations(e: &ExperimentRuns) -> Rows {
    let mut rows = Vec::new();
    for r in &e.runs {
        for g in &r.generations {
            rows.push(vec![
                e.label.clone(),
                r.run.to_string(),
                r.seed.to_string(),
                g.generation.to_string(),
                g.best.to_string(),
                g.mean.to_string(),
                g.median.to_string(),
                g.worst.to_string(),
                g.evaluations.to_string(),
                g.computed.to_string(),
                g.successes.to_string(),
                g.mean_size.to_string(),
            ]);
        }
    }
    rows
}

fn runs(e: &ExperimentRuns) -> Rows {
    e.runs
        .iter()
        .map(|r| {
            let last = r.generations.last();
            let first = r.generations.iter().find(|g| g.best >= e.success);
            let orfs = last.map_or(String::new(), |g| {
                let v: Vec<String> = g.best_orf_lengths.iter().map(usize::to_string).collect();
                v.join(" ")
            });
            vec![
                e.label.clone(),
                r.run.to_string(),
                r.seed.to_string(),
                r.generations.len().to_string(),
                last.map_or(String::new(), |g| g.best.to_string()),
                first.map_or(String::new(), |g| g.generation.to_string()),
                first.map_or(String::new(), |g| g.evaluations.to_string()),
                orfs,
                r.summary
                    .as_ref()
                    .is_some_and(|s| !s.interrupted)
                    .to_string(),
            ]
        })
        .collect()
}

fn tests(e: &ExperimentRuns) -> Rows {
    let mut rows = Vec::new();
    for r in &e.runs {
        for (world, fitness) in r.summary.iter().flat_map(|s| &s.tests) {
            rows.push(vec![
                e.label.clone(),
                r.run.to_string(),
                r.seed.to_string(),
                world.clone(),
                fitness.to_string(),
            ]);
        }
    }
    rows
}

/// The CSV text of a header and rows.
fn csv_text(header: &[&str], rows: &Rows) -> anyhow::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in rows {
        w.write_record(r)?;
    }
    Ok(w.into_inner()?)
}

/// The columns of `generations.csv` (one row per run and generation).
pub const GENERATION_COLUMNS: [&str; 12] = [
    "experiment",
    "run",
    "seed",
    "generation",
    "best",
    "mean",
    "median",
    "worst",
    "evaluations",
    "computed",
    "successes",
    "mean_size",
];

/// Writes `generations.csv`, `runs.csv` and `tests.csv` of the experiments into `dir`.
pub fn write(dir: &Path, exps: &[&ExperimentRuns], force: bool) -> anyhow::Result<Vec<PathBuf>> {
    let tables: [Table; 3] = [
        ("generations.csv", &GENERATION_COLUMNS, generations),
        (
            "runs.csv",
            &[
                "experiment",
                "run",
                "seed",
                "generations",
                "final_best",
                "success_generation",
                "evaluations_to_success",
                "best_orf_lengths",
                "complete",
            ],
            runs,
        ),
        (
            "tests.csv",
            &["experiment", "run", "seed", "world", "fitness"],
            tests,
        ),
    ];
    let mut written = Vec::new();
    for (name, header, rows) in tables {
        let all: Rows = exps.iter().flat_map(|e| rows(e)).collect();
        let path = dir.join(name);
        files::write_new(&path, &csv_text(header, &all)?, &[], force)?;
        written.push(path);
    }
    Ok(written)
}
