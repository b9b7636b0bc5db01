//! `REPORT.md` of a study (with `plots/` and `csv/`): for every experiment, the study's
//! tables computed from its run files. Only paths inside the study folder appear, so a
//! local and a Slurm study of one plan give the same bytes.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::bail;
use gep_core::analysis::{Quartiles, mann_whitney_u};
use gep_core::stats::mean;

use super::plan::{Pair, Plan, RunSet, StudyExperiment};
use super::run::{State, survey};
use crate::analysis::generalization::{Generalization, Scores, generalize};
use crate::analysis::statistics::{evaluations_to_success, first_successes};
use crate::analysis::{self, ExperimentRuns, curves, run_averages};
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

/// Loaded run sets, each at the generation arms asked for.
pub(super) struct Loaded {
    files: BTreeMap<String, Vec<PathBuf>>,
    /// The run sets loaded so far.
    pub(super) cache: BTreeMap<Key, ExperimentRuns>,
    sets: BTreeMap<String, RunSet>,
    /// Each run set's config.
    pub(super) configs: BTreeMap<String, Config>,
    /// Final populations tested in a world: (run set, world).
    tested: BTreeMap<(String, String), Generalization>,
}

/// A loaded run set: its name and the generations it is cut to.
type Key = (String, usize);

impl Loaded {
    /// Loads the run set `name` cut to `arm` generations (0: all it has) unless it is
    /// loaded already; its key into `cache`.
    fn load(&mut self, name: &str, arm: usize) -> anyhow::Result<Key> {
        let all = self.sets[name].generations;
        let arm = if arm == 0 || arm >= all { all } else { arm };
        let key = (name.to_string(), arm);
        if !self.cache.contains_key(&key) {
            // the tables need no chromosome: keep memory small
            let mut e = analysis::load_parts(&self.files[name], (arm < all).then_some(arm), false)?;
            e.label = name.to_string();
            self.cache.insert(key.clone(), e);
        }
        Ok(key)
    }

    /// Drops the run sets cut to fewer generations than they have: they serve one arm's
    /// tables, and holding them beside the whole sets doubles the memory.
    fn forget_cuts(&mut self) {
        let sets = &self.sets;
        self.cache
            .retain(|(name, arm), _| sets[name].generations == *arm);
    }

    /// The final populations of `name` tested in `world` (once per study report).
    pub(super) fn generalization(
        &mut self,
        name: &str,
        world: &str,
    ) -> anyhow::Result<&Generalization> {
        let key = (name.to_string(), world.to_string());
        if !self.tested.contains_key(&key) {
            let g = generalize(&self.files[name], world, None)?;
            self.tested.insert(key.clone(), g);
        }
        Ok(&self.tested[&key])
    }

    /// The run set `name` cut to `arm` generations (0: all it has).
    pub(super) fn get(&mut self, name: &str, arm: usize) -> anyhow::Result<&ExperimentRuns> {
        let key = self.load(name, arm)?;
        Ok(&self.cache[&key])
    }

    /// The run sets `names`, each cut to `arm` generations.
    fn all(&mut self, names: &[String], arm: usize) -> anyhow::Result<Vec<&ExperimentRuns>> {
        let keys = names
            .iter()
            .map(|n| self.load(n, arm))
            .collect::<anyhow::Result<Vec<Key>>>()?;
        Ok(keys.iter().map(|k| &self.cache[k]).collect())
    }
}

fn num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "–".into()
    }
}

fn median_range(mut v: Vec<usize>) -> String {
    if v.is_empty() {
        return "–".into();
    }
    v.sort_unstable();
    format!("{} [{}–{}]", v[v.len() / 2], v[0], v[v.len() - 1])
}

fn quartiles(q: Option<&Quartiles>) -> String {
    q.map_or("–".into(), |q| {
        format!("{} [{}–{}]", num(q.median, 1), num(q.q1, 1), num(q.q3, 1))
    })
}

/// Markdown table from a header and rows.
/// A `###` section of `title` with its table, or nothing when there is no row.
fn section(out: &mut String, title: &str, header: &[&str], rows: &[Vec<String>]) {
    if !rows.is_empty() {
        let _ = writeln!(out, "### {title}\n");
        table(out, header, rows);
    }
}

fn table(out: &mut String, header: &[&str], rows: &[Vec<String>]) {
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(header.len()));
    for r in rows {
        let _ = writeln!(out, "| {} |", r.join(" | "));
    }
    out.push('\n');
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

fn arm_title(e: &StudyExperiment, arm: usize) -> String {
    match (arm, e.budget_arms) {
        (0, _) => String::new(),
        (_, false) => format!(", first {arm} generations"),
        (_, true) => format!(
            ", first {arm} generations of GEP (tree GP: all of its generations, the same number of evaluations)"
        ),
    }
}

/// The rows that reach this arm (a 200-generation run set has no 500-generation arm).
fn rows_at<'a>(l: &Loaded, e: &'a StudyExperiment, arm: usize) -> Vec<&'a String> {
    e.rows
        .iter()
        .filter(|r| arm == 0 || e.budget_arms || l.sets[*r].generations >= arm)
        .collect()
}

fn runs_table(
    out: &mut String,
    l: &mut Loaded,
    e: &StudyExperiment,
    arm: usize,
) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for name in rows_at(l, e, arm) {
        let world = world_of(&l.sets[name], &l.configs[name]);
        let alg = l.sets[name].algorithm.clone();
        let x = l.get(name, arm)?;
        let c = curves(x);
        let successes = first_successes(x);
        let evals = evaluations_to_success(x);
        rows.push(vec![
            format!("`{name}`"),
            alg,
            world,
            x.runs.len().to_string(),
            format!("{}", successes.len()),
            num(successes.len() as f64 / x.runs.len() as f64, 2),
            median_range(successes),
            if evals.is_empty() {
                "–".into()
            } else {
                num(mean(&evals), 0)
            },
            quartiles(c.best.last()),
            num(c.population_mean.last().map_or(f64::NAN, |q| q.mean), 1),
        ]);
    }
    let _ = writeln!(out, "### Runs{}\n", arm_title(e, arm));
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
    Ok(())
}

/// Rows: worlds; columns: algorithms; cells: successful/runs and mean evaluations to success.
fn room_table(
    out: &mut String,
    l: &mut Loaded,
    e: &StudyExperiment,
    arm: usize,
) -> anyhow::Result<()> {
    let mut algs: Vec<String> = Vec::new();
    let mut worlds: Vec<String> = Vec::new();
    let mut cells: BTreeMap<(String, String), String> = BTreeMap::new();
    for name in rows_at(l, e, arm) {
        let world = world_of(&l.sets[name], &l.configs[name]);
        let alg = l.sets[name].algorithm.clone();
        let x = l.get(name, arm)?;
        let evals = evaluations_to_success(x);
        let cell = format!(
            "{}/{} · {}",
            evals.len(),
            x.runs.len(),
            if evals.is_empty() {
                "–".into()
            } else {
                num(mean(&evals), 0)
            }
        );
        if !algs.contains(&alg) {
            algs.push(alg.clone());
        }
        if !worlds.contains(&world) {
            worlds.push(world.clone());
        }
        cells.insert((world, alg), cell);
    }
    let _ = writeln!(
        out,
        "### Per world{}: successful runs · mean evaluations to success\n",
        arm_title(e, arm)
    );
    let mut header = vec!["world"];
    header.extend(algs.iter().map(String::as_str));
    let rows: Vec<Vec<String>> = worlds
        .iter()
        .map(|w| {
            std::iter::once(w.clone())
                .chain(algs.iter().map(|a| {
                    cells
                        .get(&(w.clone(), a.clone()))
                        .cloned()
                        .unwrap_or("".into())
                }))
                .collect()
        })
        .collect();
    table(out, &header, &rows);
    Ok(())
}

fn pairs_table(
    out: &mut String,
    l: &mut Loaded,
    e: &StudyExperiment,
    arm: usize,
) -> anyhow::Result<()> {
    let reach = rows_at(l, e, arm);
    let pairs: Vec<&Pair> = e
        .pairs
        .iter()
        .filter(|p| reach.contains(&&p.a) && reach.contains(&&p.b))
        .collect();
    if pairs.is_empty() {
        return Ok(());
    }
    let mut rows = Vec::new();
    for p in pairs {
        let a = run_averages(l.get(&p.a, arm)?);
        let b = run_averages(l.get(&p.b, arm)?);
        let (ma, mb) = (mean(&a), mean(&b));
        let cells = match mann_whitney_u(&a, &b) {
            Some(m) => vec![
                num(m.z, 2),
                format!("{:.2e}", m.p_two_sided),
                format!("{:.2e}", m.p_greater),
                if m.p_two_sided < 0.05 {
                    if m.z > 0.0 {
                        format!("`{}`", p.a)
                    } else {
                        format!("`{}`", p.b)
                    }
                } else {
                    "neither (p ≥ 0.05)".into()
                },
            ],
            None => vec!["–".into(), "–".into(), "–".into(), "all tied".into()],
        };
        let mut row = vec![
            format!("`{}`", p.a),
            format!("`{}`", p.b),
            num(ma, 1),
            num(mb, 1),
        ];
        row.extend(cells);
        rows.push(row);
    }
    let _ = writeln!(
        out,
        "### Mann-Whitney U{} (each run's average best fitness)\n",
        arm_title(e, arm)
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
    Ok(())
}

/// Shares of the linkers among successful individuals, by run set (LE).
fn linker_table(out: &mut String, l: &mut Loaded, e: &StudyExperiment) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for name in &e.rows {
        let x = l.get(name, 0)?;
        if x.linkers.is_empty() {
            continue;
        }
        let shares = analysis::statistics(x).linker_usage_successful;
        let cells = x
            .linkers
            .iter()
            .map(|k| format!("{k} {}", num(shares.get(k).copied().unwrap_or(0.0), 2)))
            .collect::<Vec<_>>()
            .join(", ");
        rows.push(vec![format!("`{name}`"), cells]);
    }
    section(
        out,
        "Linkers among the successful individuals of the last generation",
        &["run set", "share of each linker"],
        &rows,
    );
    Ok(())
}

fn mutation_table(out: &mut String, l: &mut Loaded, e: &StudyExperiment) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for name in &e.rows {
        let Some(m) = analysis::statistics::mutation_shares(l.get(name, 0)?) else {
            continue;
        };
        rows.push(vec![
            format!("`{name}`"),
            m.mutants.to_string(),
            num(m.positive, 3),
            num(m.neutral, 3),
            num(m.negative, 3),
            num(m.mean_effect, 3),
        ]);
    }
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
    Ok(())
}

/// The best controller of each run scored in the config's test worlds (cross-room tests).
fn tests_table(out: &mut String, l: &mut Loaded, e: &StudyExperiment) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    for name in &e.rows {
        let s = analysis::statistics(l.get(name, 0)?);
        for (world, g) in &s.generalization {
            rows.push(vec![
                format!("`{name}`"),
                world.clone(),
                g.test.len().to_string(),
                format!("{} ± {}", num(g.train_mean, 1), num(g.train_sd, 1)),
                format!("{} ± {}", num(g.test_mean, 1), num(g.test_sd, 1)),
                g.correlation.map_or("–".into(), |r| num(r, 2)),
            ]);
        }
    }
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
    Ok(())
}

/// The generalization protocol: every controller of the final populations in a test world.
fn generalize_tables(out: &mut String, l: &mut Loaded, e: &StudyExperiment) -> anyhow::Result<()> {
    for (name, world) in &e.generalize {
        let g = l.generalization(name, world)?;
        let _ = writeln!(
            out,
            "### Generalization of `{name}` in {world} (threshold {})\n",
            num(g.threshold, 0)
        );
        let mut rows = vec![
            scores_row("whole final populations", &g.final_population),
            scores_row("unique successful controllers", &g.successful_unique),
        ];
        for (len, s) in &g.successful_unique_by_length {
            let label = format!("successful, phenotype length {len}");
            rows.push(scores_row(&label, s));
        }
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
        let r2 = |f: &Option<gep_core::analysis::PolyFit>| {
            f.as_ref()
                .map(|f| f.r_squared)
                .filter(|r| r.is_finite())
                .map_or("undefined".into(), |r| num(r, 3))
        };
        let _ = writeln!(
            out,
            "4th-order fit: test on train fitness (final populations) R² = {}; test fitness on phenotype length (successful) R² = {}.\n",
            r2(&g.test_vs_train_poly4),
            r2(&g.successful_test_vs_length_poly4)
        );
    }
    Ok(())
}

/// The reality gap (beyond the study): each run's best controller of a pair of run sets,
/// evolved without (`a`) and with (`b`) noise, scored again in three conditions under the
/// noise of `b`; the drop from training and Mann-Whitney on each condition, `b` against `a`.
fn reality_gap_tables(out: &mut String, l: &Loaded, e: &StudyExperiment) -> anyhow::Result<()> {
    use crate::analysis::transfer::{Transfer, transfers};
    for p in &e.reality_gap {
        let noise = l.configs[&p.b].noise();
        let clean = transfers(&l.files[&p.a], &noise)?;
        let noisy = transfers(&l.files[&p.b], &noise)?;
        let _ = writeln!(
            out,
            "### Reality gap: `{}` (evolved without noise) and `{}` (with noise)

Test noise: the noisy arm's, over {} trials (streams of no generation of evolution): Gaussian {} m + {} of each reading, uniform ±{} m, wheels Gaussian {} m/s + {} of their speed. Fitness is each run's best of its last generation; drop = training fitness − test fitness.
",
            p.a,
            p.b,
            noise.test_trials,
            noise.sensor_gaussian,
            noise.sensor_relative,
            noise.sensor_uniform,
            noise.wheel_gaussian,
            noise.wheel_relative,
        );
        let stat = |v: Vec<f64>| {
            let (m, sd) = (gep_core::stats::mean(&v), gep_core::stats::std_dev(&v));
            format!("{} ± {}", num(m, 1), num(sd, 1))
        };
        type Of = fn(&Transfer) -> f64;
        let conditions: [(&str, Of); 3] = [
            ("without noise", |t| t.clean),
            ("with noise", |t| t.noisy),
            ("dynamic with noise", |t| t.dynamic),
        ];
        let mut rows = Vec::new();
        for (label, runs) in [("without noise", &clean), ("with noise", &noisy)] {
            let mut row = vec![
                format!("evolved {label}"),
                runs.len().to_string(),
                stat(runs.iter().map(|t| t.train).collect()),
            ];
            for (_, of) in conditions {
                row.push(stat(runs.iter().map(of).collect()));
                row.push(stat(runs.iter().map(|t| t.train - of(t)).collect()));
            }
            rows.push(row);
        }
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
        let mut rows = Vec::new();
        for (label, of) in conditions {
            let a: Vec<f64> = noisy.iter().map(of).collect();
            let b: Vec<f64> = clean.iter().map(of).collect();
            rows.push(match gep_core::analysis::mann_whitney_u(&a, &b) {
                Some(m) => vec![
                    label.to_string(),
                    num(m.z, 2),
                    num(m.p_two_sided, 4),
                    if m.p_two_sided < 0.05 {
                        if m.z > 0.0 {
                            "evolved with noise"
                        } else {
                            "evolved without noise"
                        }
                    } else {
                        "neither (p ≥ 0.05)"
                    }
                    .to_string(),
                ],
                None => vec![label.to_string(), "–".into(), "–".into(), "all tied".into()],
            });
        }
        let _ = writeln!(
            out,
            "Mann-Whitney U on the test fitness, evolved with noise against without (z > 0: the noise-evolved controllers transfer better, as Jakobi, Husbands & Harvey 1995 and Miglino, Lund & Nolfi 1995 expect):
"
        );
        table(out, &["scored", "z", "p (two-sided)", "better"], &rows);
    }
    Ok(())
}

/// The share of `scores` for which `of` holds.
fn share(
    scores: &[crate::analysis::teams::TeamScore],
    of: fn(&crate::analysis::teams::TeamScore) -> bool,
) -> String {
    let n = scores.iter().filter(|t| of(t)).count();
    num(n as f64 / scores.len().max(1) as f64, 2)
}

/// Teams (beyond the study): each team run set's best team of its last generation, per
/// robot, and Mann-Whitney per robot between the experiment's team pairs.
fn team_tables(out: &mut String, l: &Loaded, e: &StudyExperiment) -> anyhow::Result<()> {
    use crate::analysis::teams::{TeamScore, team_scores};
    if e.teams.is_empty() {
        return Ok(());
    }
    let mut scores: BTreeMap<&String, Vec<TeamScore>> = BTreeMap::new();
    for name in &e.teams {
        scores.insert(name, team_scores(&l.files[name])?);
    }
    let _ = writeln!(
        out,
        "### Teams, per robot (beyond the study)

Each run's best team of its last generation: a homogeneous run's best controller run by every member, a co-evolved team-run's best team (the role that scored highest, with the partners it was scored with). Success: the team reached the predicate (every member a point at every step; with food shared, a team needs more sources than the world has to reach it). Cleared: the team ate every food source. Food per robot: sources eaten by the team (first trial) over its robots. \"Assembled\": the team of each role's last best, scored together after the run.
"
    );
    let stat = |v: Vec<f64>| {
        let (m, sd) = (mean(&v), gep_core::stats::std_dev(&v));
        format!("{} ± {}", num(m, 1), num(sd, 1))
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
        rows.push(vec![
            format!("`{name}`"),
            team.size.to_string(),
            controllers,
            s.len().to_string(),
            share(s, |t| t.success),
            share(s, |t| t.cleared),
            stat(s.iter().map(TeamScore::fitness_per_robot).collect()),
            stat(food.clone()),
            quartiles((!food.is_empty()).then(|| Quartiles::of(&food)).as_ref()),
            if assembled.is_empty() {
                "–".into()
            } else {
                stat(assembled)
            },
        ]);
    }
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
    let mut rows = Vec::new();
    for p in &e.team_pairs {
        type Of = fn(&TeamScore) -> f64;
        let measures: [(&str, Of); 2] = [
            ("food per robot", TeamScore::food_per_robot),
            ("fitness per robot", TeamScore::fitness_per_robot),
        ];
        for (measure, of) in measures {
            let a: Vec<f64> = scores[&p.a].iter().map(of).collect();
            let b: Vec<f64> = scores[&p.b].iter().map(of).collect();
            let mut row = vec![format!("`{}` against `{}`", p.a, p.b), measure.to_string()];
            row.extend(match mann_whitney_u(&a, &b) {
                Some(m) => vec![
                    num(m.z, 2),
                    num(m.p_two_sided, 4),
                    if m.p_two_sided >= 0.05 {
                        "neither (p ≥ 0.05)".to_string()
                    } else if m.z > 0.0 {
                        format!("`{}`", p.a)
                    } else {
                        format!("`{}`", p.b)
                    },
                ],
                None => vec!["–".into(), "–".into(), "all tied".into()],
            });
            rows.push(row);
        }
    }
    let _ = writeln!(
        out,
        "Mann-Whitney U per robot (z > 0: the first run set higher):\n"
    );
    table(
        out,
        &["pair", "measure", "z", "p (two-sided)", "higher"],
        &rows,
    );
    Ok(())
}

/// One row of the generalization table; a group of no controller has no statistics.
fn scores_row(label: &str, s: &Scores) -> Vec<String> {
    if s.count == 0 {
        let mut row = vec![label.to_string(), "0".into()];
        row.extend(std::iter::repeat_n("–".to_string(), 4));
        return row;
    }
    vec![
        label.to_string(),
        s.count.to_string(),
        format!("{} ± {}", num(s.train_mean, 1), num(s.train_sd, 1)),
        format!("{} ± {}", num(s.test_mean, 1), num(s.test_sd, 1)),
        num(s.share_at_threshold, 3),
        s.correlation.map_or("–".into(), |r| num(r, 2)),
    ]
}

fn sweep_table(
    out: &mut String,
    l: &mut Loaded,
    e: &StudyExperiment,
    plots: &Path,
) -> anyhow::Result<Option<PathBuf>> {
    if e.sweep.is_empty() {
        return Ok(None);
    }
    let mut rows = Vec::new();
    let mut points = Vec::new();
    for name in &e.sweep {
        let x = l.get(name, 0)?;
        let rate = curves(x).success_rate.last().copied().unwrap_or(0.0);
        let evals = evaluations_to_success(x);
        points.push((x.head as f64, rate));
        rows.push(vec![
            x.head.to_string(),
            format!("`{name}`"),
            x.runs.len().to_string(),
            num(rate, 2),
            if evals.is_empty() {
                "–".into()
            } else {
                num(mean(&evals), 0)
            },
        ]);
    }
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
    Ok(Some(crate::plots::head_sweep(plots, &points)?))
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
fn figures(l: &mut Loaded, e: &StudyExperiment, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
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

/// The files of every run set the experiments report, or an error naming what is missing.
fn files(
    plan: &Plan,
    exps: &[StudyExperiment],
    runs: &Path,
    configs: &Path,
) -> anyhow::Result<Loaded> {
    let mut l = Loaded {
        files: BTreeMap::new(),
        cache: BTreeMap::new(),
        sets: BTreeMap::new(),
        configs: BTreeMap::new(),
        tested: BTreeMap::new(),
    };
    let mut missing = Vec::new();
    for f in survey(&super::plan::needed(plan, exps), runs, configs)? {
        let name = f.set.name.clone();
        match f.state {
            State::Done(files) => {
                l.files.insert(name.clone(), files);
            }
            _ => missing.push(name.clone()),
        }
        l.sets.insert(name.clone(), f.set.clone());
        l.configs.insert(name, f.config);
    }
    if !missing.is_empty() {
        bail!(
            "{}: {} run set(s) not finished ({}{}); run the study (gepbot study --out {}) first",
            runs.display(),
            missing.len(),
            missing
                .iter()
                .take(3)
                .cloned()
                .collect::<Vec<_>>()
                .join(", "),
            if missing.len() > 3 { ", ..." } else { "" },
            crate::output::shell_path(runs.parent().unwrap_or(runs))
        );
    }
    Ok(l)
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
fn readings(l: &Loaded, e: &StudyExperiment) -> String {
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
        .iter()
        .map(|(k, v)| format!("`{k} = {}`", v.join(" / ")))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Writes `REPORT.md`, `plots/` and `csv/` into `dir` for the experiments; returns the report's path.
pub fn write(
    plan: &Plan,
    exps: &[StudyExperiment],
    dir: &Path,
    configs: &Path,
    only: &[String],
) -> anyhow::Result<PathBuf> {
    let runs = dir.join("runs");
    let mut l = files(plan, exps, &runs, configs)?;
    let mut out = String::new();
    let scale = if plan.scale == 1.0 {
        "the study's sizes (scale 1)".to_string()
    } else {
        format!(
            "scale {}: runs × {} (at least 2) and generations × {} of every experiment, for a quick look",
            plan.scale, plan.scale, plan.scale
        )
    };
    let mut again = String::from("gepbot study --out STUDY");
    if plan.scale != 1.0 {
        let _ = write!(again, " --scale {}", plan.scale);
    }
    let _ = writeln!(out, "# The GEP-robotics study, reproduced by gepbot\n");
    let _ = writeln!(
        out,
        "At {scale}. Every number below is computed from the run files under `runs/` (a Slurm study holds each as shards `NAME.shard-I-of-N.mcap`, merged by seed). STUDY is this folder; `{again}{}` runs what is missing and rewrites this report, its `plots/` and `csv/`; `--report-only` only rewrites them. Readings of the study's open choices: docs/FIDELITY.md.\n",
        if only.is_empty() {
            String::new()
        } else {
            format!(" --only {}", only.join(" "))
        }
    );
    let judged = super::published::judge(&mut l, plan, exps)?;
    super::published::summary(&mut out, &judged);
    for (k, e) in exps.iter().enumerate() {
        let _ = writeln!(out, "<a id=\"{}\"></a>\n", e.id);
        let _ = writeln!(out, "## {}. {}: {}\n", k + 1, e.id, e.title);
        let names: Vec<String> = e.rows.iter().map(|r| format!("`runs/{r}.mcap`")).collect();
        let _ = writeln!(out, "Run files: {}.\n", names.join(", "));
        let _ = writeln!(out, "Regenerate: `{again} --only {}`.\n", e.id);
        let r = readings(&l, e);
        if !r.is_empty() {
            let _ = writeln!(out, "Readings in force: {r}.\n");
        }
        for arm in arms(e) {
            runs_table(&mut out, &mut l, e, arm)?;
            if e.by_room {
                room_table(&mut out, &mut l, e, arm)?;
            }
            pairs_table(&mut out, &mut l, e, arm)?;
            l.forget_cuts();
        }
        linker_table(&mut out, &mut l, e)?;
        mutation_table(&mut out, &mut l, e)?;
        tests_table(&mut out, &mut l, e)?;
        generalize_tables(&mut out, &mut l, e)?;
        reality_gap_tables(&mut out, &l, e)?;
        team_tables(&mut out, &l, e)?;
        super::published::section(&mut out, &judged, e.id);
        let plots = dir.join("plots").join(e.id);
        let mut pictures = Vec::new();
        pictures.extend(sweep_table(&mut out, &mut l, e, &plots)?);
        pictures.extend(figures(&mut l, e, &plots)?);
        let _ = writeln!(out, "### Figures\n");
        for p in pictures {
            let rel = p.strip_prefix(dir).unwrap_or(&p).display().to_string();
            let _ = writeln!(out, "- [{rel}]({rel})");
        }
        out.push('\n');
        let loaded = l.all(&e.rows, 0)?;
        let csv = dir.join("csv").join(e.id);
        std::fs::create_dir_all(&csv)?;
        crate::tidy_csv::write(&csv, &loaded, true)?;
        let _ = writeln!(
            out,
            "Tables as CSV: `csv/{}/` (generations.csv, runs.csv, tests.csv).\n",
            e.id
        );
        // one experiment's run sets in memory at a time
        l.cache.clear();
    }
    let path = dir.join("REPORT.md");
    gep_runfile::files::write_new(&path, out.as_bytes(), &[], true)?;
    Ok(path)
}
