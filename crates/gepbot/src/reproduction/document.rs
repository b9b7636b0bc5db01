//! `REPORT.md` of a study: its [`StudyResults`] written as Markdown. Nothing is computed
//! here; every number comes from `results.rs`. Only paths inside the study folder appear, so
//! a local and a Slurm study of one plan give the same bytes.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use gep_core::analysis::{MannWhitney, Quartiles};

use super::published::{Judged, RULES, Verdict};
use super::results::{
    ArmTables, Controllers, ExperimentResults, GAP_CONDITIONS, MeanSd, Num, RealityGap, ScoresRow,
    StudyResults, Teams,
};

fn num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "–".into()
    }
}

fn n(v: Num, digits: usize) -> String {
    num(v.0, digits)
}

/// A duration in seconds to three significant figures (a fast run's milliseconds stay
/// visible beside a slow run's minutes).
fn seconds(v: Num) -> String {
    let v = v.0;
    if v.is_finite() && v > 0.0 {
        let digits = (2 - v.log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    } else {
        num(v, 0)
    }
}

fn mean_sd(m: &MeanSd) -> String {
    format!("{} ± {}", n(m.mean, 1), n(m.sd, 1))
}

fn quartiles(q: Option<&Quartiles>) -> String {
    q.map_or("–".into(), |q| {
        format!("{} [{}–{}]", num(q.median, 1), num(q.q1, 1), num(q.q3, 1))
    })
}

/// A `###` section of `title` with its table, or nothing when there is no row.
fn section(out: &mut String, title: &str, header: &[&str], rows: &[Vec<String>]) {
    if !rows.is_empty() {
        let _ = writeln!(out, "### {title}\n");
        table(out, header, rows);
    }
}

/// Markdown table from a header and rows.
fn table(out: &mut String, header: &[&str], rows: &[Vec<String>]) {
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
    for r in rows {
        let _ = writeln!(out, "| {} |", r.join(" | "));
    }
    out.push('\n');
}

fn arm_title(t: &ArmTables) -> String {
    match (t.generations, t.budget) {
        (0, _) => String::new(),
        (arm, false) => format!(", first {arm} generations"),
        (arm, true) => format!(
            ", first {arm} generations of GEP (tree GP: all of its generations, the same number of evaluations)"
        ),
    }
}

fn runs_table(out: &mut String, t: &ArmTables) {
    let rows: Vec<Vec<String>> = t
        .runs
        .iter()
        .map(|r| {
            vec![
                format!("`{}`", r.run_set),
                r.algorithm.clone(),
                r.world.clone(),
                r.runs.to_string(),
                r.successful.to_string(),
                n(r.success_rate, 2),
                r.first_success.map_or("–".into(), |s| {
                    format!("{} [{}–{}]", s.median, s.min, s.max)
                }),
                n(r.mean_evaluations, 0),
                quartiles(r.final_best.as_ref()),
                n(r.final_population_mean, 1),
            ]
        })
        .collect();
    let _ = writeln!(out, "### Runs{}\n", arm_title(t));
    table(
        out,
        &[
            "run set",
            "algorithm",
            "world",
            "runs",
            "successful",
            "success rate",
            "first success: median [min–max]",
            "mean evaluations to success",
            "final best: median [Q1–Q3]",
            "final population mean",
        ],
        &rows,
    );
}

/// Rows: worlds; columns: algorithms; cells: successful/runs and mean evaluations to success.
fn room_table(out: &mut String, t: &ArmTables) {
    let Some(r) = &t.by_room else { return };
    let _ = writeln!(
        out,
        "### Per world{}: successful runs · mean evaluations to success\n",
        arm_title(t)
    );
    let mut header = vec!["world"];
    header.extend(r.algorithms.iter().map(String::as_str));
    let rows: Vec<Vec<String>> = r
        .worlds
        .iter()
        .map(|w| {
            std::iter::once(w.clone())
                .chain(r.algorithms.iter().map(|a| {
                    r.cells
                        .iter()
                        .find(|c| &c.world == w && &c.algorithm == a)
                        .map_or(String::new(), |c| {
                            format!("{}/{} · {}", c.successful, c.runs, n(c.mean_evaluations, 0))
                        })
                }))
                .collect()
        })
        .collect();
    table(out, &header, &rows);
}

fn pairs_table(out: &mut String, t: &ArmTables) {
    if t.pairs.is_empty() {
        return;
    }
    let rows: Vec<Vec<String>> = t
        .pairs
        .iter()
        .map(|p| {
            let mut row = vec![
                format!("`{}`", p.a),
                format!("`{}`", p.b),
                n(p.mean_a, 1),
                n(p.mean_b, 1),
            ];
            row.extend(match &p.test {
                Some(m) => vec![
                    num(m.z, 2),
                    format!("{:.2e}", m.p_two_sided),
                    format!("{:.2e}", m.p_greater),
                    p.better
                        .as_ref()
                        .map_or("neither (p ≥ 0.05)".into(), |b| format!("`{b}`")),
                ],
                None => vec!["–".into(), "–".into(), "–".into(), "all tied".into()],
            });
            row
        })
        .collect();
    let _ = writeln!(
        out,
        "### Mann-Whitney U{} (each run's average best fitness)\n",
        arm_title(t)
    );
    table(
        out,
        &[
            "A",
            "B",
            "mean of A",
            "mean of B",
            "z",
            "p two-tailed",
            "p one-tailed (A > B)",
            "better",
        ],
        &rows,
    );
}

/// One row of the generalization table; a group of no controller has no statistics.
fn scores_row(s: &ScoresRow) -> Vec<String> {
    let label = match &s.controllers {
        Controllers::WholeFinalPopulations => "whole final populations".to_string(),
        Controllers::UniqueSuccessful => "unique successful controllers".to_string(),
        Controllers::SuccessfulOfLength(len) => format!("successful, phenotype length {len}"),
    };
    if s.count == 0 {
        let mut row = vec![label, "0".into()];
        row.extend(std::iter::repeat_n("–".to_string(), 4));
        return row;
    }
    vec![
        label,
        s.count.to_string(),
        mean_sd(&s.train),
        mean_sd(&s.test),
        n(s.share_at_threshold, 3),
        s.correlation.map_or("–".into(), |r| num(r, 2)),
    ]
}

/// The generalization protocol: every controller of the final populations in a test world.
fn generalize_tables(out: &mut String, e: &ExperimentResults) {
    for g in &e.generalization {
        let _ = writeln!(
            out,
            "### Generalization of `{}` in {} (threshold {})\n",
            g.run_set,
            g.world,
            n(g.threshold, 0)
        );
        let rows: Vec<Vec<String>> = g.rows.iter().map(scores_row).collect();
        table(
            out,
            &[
                "controllers",
                "count",
                "train (mean ± SD)",
                "test (mean ± SD)",
                "share ≥ threshold",
                "train-test r",
            ],
            &rows,
        );
        let r2 = |r: Option<f64>| r.map_or("undefined".into(), |r| num(r, 3));
        let _ = writeln!(
            out,
            "4th-order fit: test on train fitness (final populations) R² = {}; test fitness on phenotype length (successful) R² = {}.\n",
            r2(g.test_on_train_r2),
            r2(g.test_on_length_r2)
        );
    }
}

/// A test's z, p and the side it favours, in the words of `sides` (first: z > 0).
fn test_cells(test: Option<&MannWhitney>, sides: [String; 2], digits_p: usize) -> Vec<String> {
    match test {
        Some(m) => vec![
            num(m.z, 2),
            num(m.p_two_sided, digits_p),
            if m.p_two_sided >= 0.05 {
                "neither (p ≥ 0.05)".to_string()
            } else if m.z > 0.0 {
                sides[0].clone()
            } else {
                sides[1].clone()
            },
        ],
        None => vec!["–".into(), "–".into(), "all tied".into()],
    }
}

fn reality_gap_tables(out: &mut String, gap: &RealityGap) {
    let noise = &gap.noise;
    let _ = writeln!(
        out,
        "### Reality gap: `{}` (evolved without noise) and `{}` (with noise)

Test noise: the noisy arm's, over {} trials (streams of no generation of evolution): Gaussian {} m + {} of each reading, uniform ±{} m, wheels Gaussian {} m/s + {} of their speed. Fitness is each run's best of its last generation; drop = training fitness − test fitness.
",
        gap.clean,
        gap.noisy,
        noise.test_trials,
        noise.sensor_gaussian,
        noise.sensor_relative,
        noise.sensor_uniform,
        noise.wheel_gaussian,
        noise.wheel_relative,
    );
    let rows: Vec<Vec<String>> = gap
        .rows
        .iter()
        .map(|r| {
            let mut row = vec![
                format!(
                    "evolved {}",
                    if r.evolved_with_noise {
                        "with noise"
                    } else {
                        "without noise"
                    }
                ),
                r.runs.to_string(),
                mean_sd(&r.training),
            ];
            for (test, drop) in &r.conditions {
                row.push(mean_sd(test));
                row.push(mean_sd(drop));
            }
            row
        })
        .collect();
    table(
        out,
        &[
            "controllers",
            "runs",
            "training",
            "without noise",
            "drop",
            "with noise",
            "drop",
            "dynamic + noise",
            "drop",
        ],
        &rows,
    );
    let rows: Vec<Vec<String>> = gap
        .tests
        .iter()
        .map(|t| {
            let mut row = vec![t.condition.clone()];
            row.extend(test_cells(
                t.test.as_ref(),
                ["evolved with noise".into(), "evolved without noise".into()],
                4,
            ));
            row
        })
        .collect();
    debug_assert_eq!(rows.len(), GAP_CONDITIONS.len());
    let _ = writeln!(
        out,
        "Mann-Whitney U on the test fitness, evolved with noise against without (z > 0: the noise-evolved controllers transfer better, as Jakobi, Husbands & Harvey 1995 and Miglino, Lund & Nolfi 1995 expect):
"
    );
    table(out, &["scored", "z", "p (two-sided)", "better"], &rows);
}

fn team_tables(out: &mut String, t: &Teams) {
    let _ = writeln!(
        out,
        "### Teams, per robot (beyond the study)

Each run's best team of its last generation: a homogeneous run's best controller run by every member, a co-evolved team-run's best team (the role that scored highest, with the partners it was scored with). Success: the team reached the predicate (every member a point at every step; with food shared, a team needs more sources than the world has to reach it). Cleared: the team ate every food source. Food per robot: sources eaten by the team (first trial) over its robots. \"Assembled\": the team of each role's last best, scored together after the run.
"
    );
    let rows: Vec<Vec<String>> = t
        .rows
        .iter()
        .map(|r| {
            vec![
                format!("`{}`", r.run_set),
                r.robots.to_string(),
                r.controllers.clone(),
                r.runs.to_string(),
                n(r.success_rate, 2),
                n(r.cleared, 2),
                mean_sd(&r.fitness_per_robot),
                mean_sd(&r.food_per_robot),
                quartiles(r.food_quartiles.as_ref()),
                r.assembled.as_ref().map_or("–".into(), mean_sd),
            ]
        })
        .collect();
    table(
        out,
        &[
            "run set",
            "robots",
            "controllers",
            "runs",
            "success rate",
            "cleared",
            "fitness per robot",
            "food per robot",
            "food per robot: median [Q1–Q3]",
            "assembled, per robot",
        ],
        &rows,
    );
    let rows: Vec<Vec<String>> = t
        .pairs
        .iter()
        .map(|p| {
            let mut row = vec![format!("`{}` against `{}`", p.a, p.b), p.measure.clone()];
            row.extend(test_cells(
                p.test.as_ref(),
                [format!("`{}`", p.a), format!("`{}`", p.b)],
                4,
            ));
            row
        })
        .collect();
    let _ = writeln!(
        out,
        "Mann-Whitney U per robot (z > 0: the first run set higher):\n"
    );
    table(
        out,
        &["pair", "measure", "z", "p (two-sided)", "higher"],
        &rows,
    );
}

/// The summary at the top of REPORT.md: each claim on one line, the tally, the config
/// checks apart, then the rules.
fn summary(out: &mut String, r: &StudyResults) {
    let judged = &r.claims;
    let _ = writeln!(out, "## The study's claims at a glance\n");
    let _ = writeln!(
        out,
        "| chapter | the study's claim | headline | rows holding | verdict | nearest measured reading that would make it hold | section |\n|---|---|---|---|---|---|---|"
    );
    let count = |w: &str| judged.iter().filter(|j| j.verdict.word() == w).count();
    for j in judged {
        let nearest = if j.verdict == Verdict::Holds {
            String::new()
        } else {
            j.nearest.clone()
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} / {} | **{}** | {nearest} | [{}](#{}) |",
            j.chapter,
            j.text,
            if j.headline { "holds" } else { "does not hold" },
            j.holding(),
            j.rows.len(),
            j.verdict.word(),
            j.experiment,
            j.experiment
        );
    }
    let counts: Vec<String> = [
        ("holds", "hold"),
        ("partly", "hold partly"),
        ("does not hold", "do not hold"),
    ]
    .iter()
    .map(|(k, w)| format!("{} {w}", count(k)))
    .collect();
    let _ = writeln!(
        out,
        "\nOf {} claims: {}. Each claim's values, beside gepbot's, are in its section (★ marks the headline); the study's values are transcribed with their tables in `crates/gepbot/data/study-values.toml`.\n",
        judged.len(),
        counts.join(", ")
    );
    if !r.config_checks.is_empty() {
        let _ = writeln!(
            out,
            "Config checks, outside the tally (gepbot's config against its own transcription of the study):\n"
        );
        for j in &r.config_checks {
            let _ = writeln!(
                out,
                "- {}: {} of {} rows hold ([{}](#{})).",
                j.text,
                j.holding(),
                j.rows.len(),
                j.experiment,
                j.experiment
            );
        }
        out.push('\n');
    }
    let _ = writeln!(out, "{RULES}\n");
}

/// The comparison table of one experiment's claims and config checks (nothing when it has
/// none).
fn claims_section(out: &mut String, r: &StudyResults, experiment: &str) {
    let mine: Vec<&Judged> = r
        .claims
        .iter()
        .chain(&r.config_checks)
        .filter(|j| j.experiment == experiment)
        .collect();
    if mine.is_empty() {
        return;
    }
    let _ = writeln!(out, "### The study's values beside gepbot's\n");
    let _ = writeln!(
        out,
        "| claim | cite | measured | gepbot | study | verdict |\n|---|---|---|---|---|---|"
    );
    for j in mine {
        for r in &j.rows {
            let verdict = if r.note.is_empty() {
                r.verdict.word().to_string()
            } else {
                format!("{} ({})", r.verdict.word(), r.note)
            };
            let star = if r.headline { " ★" } else { "" };
            let _ = writeln!(
                out,
                "| {} | {}{star} | {} | {} | {} | {verdict} |",
                j.id, r.cite, r.what, r.ours, r.study
            );
        }
        let what = if j.config_check {
            "the config check"
        } else {
            "the claim"
        };
        let _ = writeln!(
            out,
            "| {} | | **{what}: {}** | | | **{}** (headline {}, {} of {} rows) |",
            j.id,
            j.text,
            j.verdict.word(),
            if j.headline { "holds" } else { "does not hold" },
            j.holding(),
            j.rows.len()
        );
    }
    out.push('\n');
}

fn experiment(out: &mut String, r: &StudyResults, k: usize, e: &ExperimentResults, again: &str) {
    let _ = writeln!(out, "<a id=\"{}\"></a>\n", e.id);
    let _ = writeln!(out, "## {}. {}: {}\n", k + 1, e.id, e.title);
    let names: Vec<String> = e
        .run_sets
        .iter()
        .map(|r| format!("`runs/{r}.mcap`"))
        .collect();
    let _ = writeln!(out, "Run files: {}.\n", names.join(", "));
    let _ = writeln!(out, "Regenerate: `{again} --only {}`.\n", e.id);
    if !e.readings.is_empty() {
        let readings: Vec<String> = e
            .readings
            .iter()
            .map(|x| format!("`{} = {}`", x.key, x.values.join(" / ")))
            .collect();
        let _ = writeln!(out, "Readings in force: {}.\n", readings.join(", "));
    }
    for t in &e.arms {
        runs_table(out, t);
        room_table(out, t);
        pairs_table(out, t);
    }
    let rows: Vec<Vec<String>> = e
        .linkers
        .iter()
        .map(|x| {
            let cells: Vec<String> = x
                .shares
                .iter()
                .map(|(k, s)| format!("{k} {}", n(*s, 2)))
                .collect();
            vec![format!("`{}`", x.run_set), cells.join(", ")]
        })
        .collect();
    section(
        out,
        "Linkers among the successful individuals of the last generation",
        &["run set", "share of each linker"],
        &rows,
    );
    let rows: Vec<Vec<String>> = e
        .mutation
        .iter()
        .map(|m| {
            vec![
                format!("`{}`", m.run_set),
                m.mutants.to_string(),
                n(m.positive, 3),
                n(m.neutral, 3),
                n(m.negative, 3),
                n(m.mean_effect, 3),
            ]
        })
        .collect();
    section(
        out,
        "Mutation effect (share of mutants by effect on fitness)",
        &[
            "run set",
            "mutants",
            "positive",
            "neutral",
            "negative",
            "mean effect",
        ],
        &rows,
    );
    let rows: Vec<Vec<String>> = e
        .tests
        .iter()
        .map(|t| {
            vec![
                format!("`{}`", t.run_set),
                t.world.clone(),
                t.controllers.to_string(),
                mean_sd(&t.train),
                mean_sd(&t.test),
                t.correlation.map_or("–".into(), |r| num(r, 2)),
            ]
        })
        .collect();
    section(
        out,
        "Each run's best controller in the test worlds",
        &[
            "run set",
            "test world",
            "controllers",
            "train fitness (mean ± SD)",
            "test fitness (mean ± SD)",
            "train-test r",
        ],
        &rows,
    );
    generalize_tables(out, e);
    network_wins(out, e);
    sizes_table(out, e);
    for gap in &e.reality_gap {
        reality_gap_tables(out, gap);
    }
    if let Some(t) = &e.teams {
        team_tables(out, t);
    }
    claims_section(out, r, &e.id);
    if !e.sweep.is_empty() {
        let rows: Vec<Vec<String>> = e
            .sweep
            .iter()
            .map(|s| {
                vec![
                    s.head.to_string(),
                    format!("`{}`", s.run_set),
                    s.runs.to_string(),
                    n(s.success_rate, 2),
                    n(s.mean_evaluations, 0),
                ]
            })
            .collect();
        let _ = writeln!(out, "### Success against head size\n");
        table(
            out,
            &[
                "head",
                "run set",
                "runs",
                "success rate",
                "mean evaluations to success",
            ],
            &rows,
        );
    }
    let _ = writeln!(out, "### Figures\n");
    for rel in &e.figures {
        let _ = writeln!(out, "- [{rel}]({rel})");
    }
    out.push('\n');
    let _ = writeln!(
        out,
        "Tables as CSV: `{}` (generations.csv, runs.csv, tests.csv).\n",
        e.csv
    );
}

/// Where a network arm is set beside GEP: the comparisons each side wins, said plainly.
fn network_wins(out: &mut String, e: &ExperimentResults) {
    let networks: Vec<&str> = (e.sizes.iter())
        .filter(|s| s.unit == "weights")
        .map(|s| s.run_set.as_str())
        .collect();
    let Some(t) = e.arms.last().filter(|_| !networks.is_empty()) else {
        return;
    };
    let (mut won, mut lost, mut neither) = (Vec::new(), Vec::new(), Vec::new());
    for p in t.pairs.iter().filter(|p| networks.contains(&p.a.as_str())) {
        let pair = format!("`{}` against `{}`", p.a, p.b);
        match &p.better {
            Some(b) if *b == p.a => won.push(pair),
            Some(_) => lost.push(pair),
            None => neither.push(pair),
        }
    }
    let list = |v: &[String]| match v.len() {
        0 => "none".to_string(),
        _ => v.join(", "),
    };
    let total = won.len() + lost.len() + neither.len();
    let _ = writeln!(
        out,
        "### Where the networks win\n\nBy Mann-Whitney U on each run's average best fitness (two-tailed p < 0.05), of {total} comparisons the network arm is better in {}: {}. GEP is better in {}: {}. Neither is significantly better in {}: {}.\n",
        won.len(),
        list(&won),
        lost.len(),
        list(&lost),
        neither.len(),
        list(&neither)
    );
}

/// Controller size against compute time, where a network arm is set beside GEP.
fn sizes_table(out: &mut String, e: &ExperimentResults) {
    let rows: Vec<Vec<String>> = (e.sizes.iter())
        .map(|s| {
            let time = seconds(s.seconds_per_run);
            vec![
                format!("`{}`", s.run_set),
                s.algorithm.clone(),
                s.unit.clone(),
                quartiles(s.size.as_ref()),
                if s.resumed {
                    format!("{time} (resumed part)")
                } else {
                    time
                },
            ]
        })
        .collect();
    if rows.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "### Controller size and time per run\n\nA network's size is its weights, biases included; a GEP controller's is the nodes of each run's best (the sum of its ORF lengths) in its last generation. The time is seconds of one core per run, as this study measured it where it ran the set (– where it did not: a Slurm study, or run files from elsewhere).\n"
    );
    table(
        out,
        &[
            "run set",
            "algorithm",
            "size counts",
            "size: median [Q1–Q3]",
            "core seconds per run",
        ],
        &rows,
    );
}

/// The flags after `--scale` that make the same plan again.
fn flags(r: &StudyResults) -> String {
    let mut f = String::new();
    if !r.only.is_empty() {
        let _ = write!(f, " --only {}", r.only.join(" "));
    }
    if r.beyond {
        f.push_str(" --beyond");
    }
    f
}

/// The study's results as the text of `REPORT.md`.
pub fn render(r: &StudyResults) -> String {
    let mut out = String::new();
    let scale = if r.scale == 1.0 {
        "the study's sizes (scale 1)".to_string()
    } else {
        format!(
            "scale {}: runs × {} (at least 2) and generations × {} of every experiment, for a quick look",
            r.scale, r.scale, r.scale
        )
    };
    let mut again = String::from("gepbot study --out STUDY");
    if r.scale != 1.0 {
        let _ = write!(again, " --scale {}", r.scale);
    }
    let _ = writeln!(out, "# The GEP-robotics study, reproduced by gepbot\n");
    let _ = writeln!(
        out,
        "At {scale}. Every number below is computed from the run files under `runs/` (a Slurm study holds each as shards `NAME.shard-I-of-N.mcap`, merged by seed). STUDY is this folder; `{again}{}` runs what is missing and rewrites this report, its `plots/` and `csv/`; `--report-only` only rewrites them. Readings of the study's open choices: docs/FIDELITY.md.\n",
        flags(r)
    );
    let own = r.experiments.iter().filter(|e| !e.beyond).count();
    let beyond: Vec<&str> = (r.experiments.iter())
        .filter(|e| e.beyond)
        .map(|e| e.id.as_str())
        .collect();
    let _ = write!(
        out,
        "Experiments run: {own} of the study's own{}",
        if beyond.is_empty() {
            String::new()
        } else {
            format!(", and beyond it {}", beyond.join(", "))
        }
    );
    if r.beyond_not_run.is_empty() {
        let _ = writeln!(out, ".\n");
    } else {
        let _ = writeln!(
            out,
            ". Not run, beyond the study: {} (`--beyond` runs them, `--only ID` one of them).\n",
            r.beyond_not_run.join(", ")
        );
    }
    summary(&mut out, r);
    for (k, e) in r.experiments.iter().enumerate() {
        experiment(&mut out, r, k, e, &again);
    }
    out
}

/// Writes `REPORT.md` of the results into `dir` (replacing the one there); its path.
pub fn write(dir: &Path, r: &StudyResults) -> anyhow::Result<PathBuf> {
    let path = dir.join("REPORT.md");
    gep_runfile::files::write_new(&path, render(r).as_bytes(), &[], true)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_keep_three_significant_figures() {
        let s = |v: f64| seconds(Num(v));
        assert_eq!(s(0.003_141_59), "0.00314");
        assert_eq!(s(0.07), "0.0700");
        assert_eq!(s(3.1), "3.10");
        assert_eq!(s(346.4), "346");
        assert_eq!(s(2075.6), "2076");
        assert_eq!(s(0.0), "0");
        assert_eq!(s(f64::NAN), "–");
    }
}
