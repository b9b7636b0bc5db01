//! `gepbot report`: the study's statistics over the runs of one or two experiments, as text,
//! JSON or Markdown, with plots.

use std::path::PathBuf;

use anyhow::bail;
use serde::Serialize;

use crate::cli::ReportArgs;
use gepbot::analysis::{self, Comparison, ExperimentRuns, HeadRow, Statistics};
use gepbot::output::sorted_json;
use gepbot::output::{terminal, terminal_path};
use gepbot::plots;

/// What `report --json` writes.
#[derive(Serialize)]
struct Report {
    experiments: Vec<Statistics>,
    #[serde(skip_serializing_if = "Option::is_none")]
    comparison: Option<Comparison>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plots: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    csv: Option<Vec<String>>,
}

/// What `report --by-head --json` writes.
#[derive(Serialize)]
struct Sweep {
    by_head: Vec<HeadRow>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plots: Option<Vec<String>>,
}

fn displayed(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().map(|p| p.display().to_string()).collect()
}

/// Success against head size: one experiment per file.
/// The run files a report reads (its charts and tables never replace one).
fn inputs(args: &ReportArgs) -> Vec<&std::path::Path> {
    args.files
        .iter()
        .chain(args.compare.iter())
        .map(|p| p.as_path())
        .collect()
}

fn sweep(args: &ReportArgs) -> anyhow::Result<()> {
    let mut exps: Vec<ExperimentRuns> = args
        .files
        .iter()
        .map(|f| analysis::load(std::slice::from_ref(f), args.generations))
        .collect::<Result<_, _>>()?;
    for note in exps
        .iter()
        .flat_map(|e| e.notes.iter().chain(&e.incomplete))
    {
        eprintln!("gepbot: {}", terminal(note));
    }
    exps.sort_by_key(|e| e.head);
    let mut report = Sweep {
        by_head: exps.iter().map(HeadRow::of).collect(),
        plots: None,
    };
    if let Some(dir) = &args.plots {
        gep_runfile::files::check_folder(dir, &inputs(args), args.force)?;
        let points: Vec<(f64, f64)> = report
            .by_head
            .iter()
            .map(|r| (r.head as f64, finite_or_zero(r.success_rate)))
            .collect();
        let path = plots::head_sweep(dir, &points)?;
        report.plots = Some(displayed(&[path]));
    }
    if args.json {
        println!("{}", sorted_json(&report)?);
        return Ok(());
    }
    println!(
        "{:>5} {:>6} {:>13} {:>12} {:>22}",
        "head", "runs", "success rate", "final best", "evaluations to success"
    );
    for r in &report.by_head {
        println!(
            "{:>5} {:>6} {:>13} {:>12} {:>22}",
            r.head,
            r.runs,
            num(r.success_rate),
            num(r.final_best.map_or(f64::NAN, |q| q.mean)),
            opt(r.mean_evaluations_to_success)
        );
    }
    Ok(())
}

/// The last success rate of a curve that may be empty (no generation: 0).
fn finite_or_zero(v: f64) -> f64 {
    if v.is_nan() { 0.0 } else { v }
}

/// Runs the command.
pub fn run(args: ReportArgs) -> anyhow::Result<()> {
    if args.by_head {
        return sweep(&args);
    }
    let a = analysis::load(&args.files, args.generations)?;
    let b = if args.compare.is_empty() {
        None
    } else {
        Some(analysis::load(&args.compare, args.generations)?)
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
    let exps: Vec<&ExperimentRuns> = std::iter::once(&a).chain(b.as_ref()).collect();
    for note in exps.iter().flat_map(|e| &e.notes) {
        eprintln!("gepbot: {}", terminal(note));
    }
    for note in exps.iter().flat_map(|e| &e.incomplete) {
        eprintln!("gepbot: partial: {}", terminal(note));
    }
    let mut report = Report {
        experiments: exps.iter().map(|e| analysis::statistics(e)).collect(),
        comparison: b.as_ref().map(|b| analysis::compare(&a, b)),
        plots: None,
        csv: None,
    };
    let mut pictures = Vec::new();
    if let Some(dir) = &args.plots {
        gep_runfile::files::check_folder(dir, &inputs(&args), args.force)?;
        pictures = plots::write_all(dir, &exps, report.comparison.as_ref())?;
        report.plots = Some(displayed(&pictures));
    }
    if let Some(dir) = &args.csv {
        gep_runfile::files::check_folder(dir, &inputs(&args), true)?;
        let written = gepbot::tidy_csv::write(dir, &exps, args.force)?;
        report.csv = Some(displayed(&written));
    }
    if args.json {
        println!("{}", sorted_json(&report)?);
    } else if args.markdown {
        print!("{}", markdown(&report, &pictures));
    } else {
        print!("{}", text(&report));
    }
    Ok(())
}

/// A number as the report prints it: whole numbers without decimals, others with 4, "–" when
/// undefined.
fn num(f: f64) -> String {
    match f {
        f if !f.is_finite() => "–".into(),
        f if f.fract() == 0.0 && f.abs() < 1e15 => format!("{f:.0}"),
        f => format!("{f:.4}"),
    }
}

/// [`num`] of a value that may be absent.
fn opt(v: Option<f64>) -> String {
    v.map_or("–".into(), num)
}

/// A row of the table: its label and one cell per experiment.
type Row = (String, Vec<String>);

fn row(label: &str, exps: &[Statistics], cell: impl Fn(&Statistics) -> String) -> Row {
    (label.to_string(), exps.iter().map(cell).collect())
}

fn quartile(s: &Statistics, f: impl Fn(&gep_core::analysis::Quartiles) -> f64) -> String {
    num(s.final_best.as_ref().map_or(f64::NAN, f))
}

fn rows(report: &Report) -> Vec<Row> {
    let exps = &report.experiments;
    let mut rows = vec![
        row("runs", exps, |e| e.runs.to_string()),
        row("success predicate", exps, |e| num(e.success_predicate)),
        row("success rate", exps, |e| num(e.success_rate)),
        row(
            "individuals with a one-node gene, last generation",
            exps,
            |e| opt(e.terminal_root_share),
        ),
        row(
            "one-node controllers (every gene one node), last generation",
            exps,
            |e| opt(e.one_node_controller_share),
        ),
        row("mean evaluations to success", exps, |e| {
            opt(e.mean_evaluations_to_success)
        }),
        row("final best: mean", exps, |e| quartile(e, |q| q.mean)),
        row("final best: median [Q1, Q3]", exps, |e| {
            format!(
                "{} [{}, {}]",
                quartile(e, |q| q.median),
                quartile(e, |q| q.q1),
                quartile(e, |q| q.q3)
            )
        }),
    ];
    if exps.iter().any(|e| e.gene_shares_of_best.len() > 1) {
        rows.push(row(
            "gene shares of the best controllers' steps",
            exps,
            |e| {
                let cells: Vec<String> = e
                    .gene_shares_of_best
                    .iter()
                    .enumerate()
                    .map(|(g, &v)| format!("g{} {}", g + 1, num(v)))
                    .collect();
                cells.join(", ")
            },
        ));
    }
    if exps.iter().any(|e| e.mutation_effect.is_some()) {
        let share = |e: &Statistics, f: fn(&analysis::statistics::MutationShares) -> f64| {
            num(e.mutation_effect.as_ref().map_or(f64::NAN, f))
        };
        rows.push(row("mutation effect +/0/−", exps, |e| {
            format!(
                "{}/{}/{}",
                share(e, |m| m.positive),
                share(e, |m| m.neutral),
                share(e, |m| m.negative)
            )
        }));
        rows.push(row("mean mutation effect", exps, |e| {
            share(e, |m| m.mean_effect)
        }));
    }
    if exps.iter().any(|e| !e.linker_usage_successful.is_empty()) {
        rows.push(row("linkers of successful individuals", exps, |e| {
            let cells: Vec<String> = e
                .linker_usage_successful
                .iter()
                .map(|(k, &v)| format!("{k} {}", num(v)))
                .collect();
            cells.join(", ")
        }));
    }
    if exps.iter().any(|e| !e.generalization.is_empty()) {
        rows.push(row("test worlds: train → test mean (r)", exps, |e| {
            let cells: Vec<String> = e
                .generalization
                .iter()
                .map(|(w, g)| {
                    format!(
                        "{w}: {} → {} ({})",
                        num(g.train_mean),
                        num(g.test_mean),
                        opt(g.correlation)
                    )
                })
                .collect();
            cells.join("; ")
        }));
    }
    rows
}

/// The experiments' names as the terminal shows them.
fn names(report: &Report) -> Vec<String> {
    report
        .experiments
        .iter()
        .map(|e| terminal(&e.name).into_owned())
        .collect()
}

/// The rows with every label and cell as the terminal shows them (names of worlds and
/// linkers come from the configs).
fn shown_rows(report: &Report) -> Vec<Row> {
    rows(report)
        .into_iter()
        .map(|(k, v)| {
            let cells = v.iter().map(|c| terminal(c).into_owned()).collect();
            (terminal(&k).into_owned(), cells)
        })
        .collect()
}

/// The comparison's test result as one line (empty without a comparison).
fn mann_whitney_line(report: &Report, names: &[String]) -> String {
    let Some(m) = report.comparison.as_ref().and_then(|c| c.mann_whitney) else {
        return String::new();
    };
    format!(
        "Mann-Whitney U on each run's average best fitness: U = {}, z = {}, two-tailed p = {}, one-tailed p ({} > {}) = {}\n",
        num(m.u),
        num(m.z),
        num(m.p_two_sided),
        names[0],
        names[1],
        num(m.p_greater)
    )
}

fn text(report: &Report) -> String {
    let names = names(report);
    let mut out = format!("{:<44} {}\n", "", names.join(" | "));
    for (k, v) in shown_rows(report) {
        out.push_str(&format!("{k:<44} {}\n", v.join(" | ")));
    }
    out.push_str(&mann_whitney_line(report, &names));
    out.push_str(&partial_lines(report, ""));
    out
}

/// One line per incomplete run, so partial statistics never pass for complete ones.
fn partial_lines(report: &Report, bullet: &str) -> String {
    report
        .experiments
        .iter()
        .flat_map(|e| &e.incomplete)
        .map(|s| format!("{bullet}PARTIAL: {}\n", terminal(s)))
        .collect()
}

fn markdown(report: &Report, pictures: &[PathBuf]) -> String {
    let names = names(report);
    let mut out = format!(
        "# gepbot report: {}\n\n| | {} |\n|---|{}\n",
        names.join(" vs "),
        names.join(" | "),
        "---|".repeat(names.len())
    );
    for (k, v) in shown_rows(report) {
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
        out.push_str(&format!("\n![{}]({})\n", terminal(&name), terminal_path(p)));
    }
    out
}
