//! The study's published values (`crates/gepbot/data/study-values.toml`, each citing its
//! table or section) beside gepbot's, with a verdict per value and per claim, by the rules
//! [`RULES`] states once at the top of a study's `REPORT.md`.

use std::fmt::Write as _;

use anyhow::{Context, bail};
use gep_core::analysis::mann_whitney_u;
use gep_core::stats::mean;
use serde::{Deserialize, Serialize};

use super::loaded::Loaded;
use super::plan::{Plan, StudyExperiment, scaled};
use crate::analysis::statistics::{evaluations_to_success, first_successes, mutation_shares};
use crate::analysis::{self, ExperimentRuns, curves, run_averages};

/// The data file of the study's values, built into the binary.
pub const VALUES: &str = include_str!("../../data/study-values.toml");

/// How the verdicts are reached, as REPORT.md states it once.
pub const RULES: &str = "\
Each of the study's values is set beside gepbot's by one rule for every row of its kind:

- **z** (Mann-Whitney U, two-tailed, on each run's average best fitness, A against B): the p \
of each falls in a band (below 0.02, 0.02-0.05, 0.05-0.10, 0.10 and above: not significant). \
*Holds*: the same band, with the same sign where significant; *same direction*: the same sign \
in another band (a z of 0 has none); *does not hold*: otherwise.
- **better** (the text says A beats B, without a number): *holds* when z > 0 with p < 0.05; \
*same direction* when z > 0 with p ≥ 0.05; *does not hold* otherwise.
- **rate** (a success rate of runs): *holds* when the study's value lies in the 95% Wilson \
interval of gepbot's rate over its runs.
- **at least** (a bound in words, read as the row says): *holds* when every run set listed reaches it.
- **range** (a span of generations in words): *holds* when every run set's median lies in it \
(a run that never succeeds counts as after every generation).
- **count** (evaluations to success, nodes, controllers): *holds* within a factor of 2 either \
way (the factor is shown); a run set with no successful run does not hold.
- **share** (a share of many individuals: linkers, mutants, controllers): *holds* within 10 \
percentage points.
- **greater** / **equal** (an order in words): *holds* when gepbot's values have the study's \
order (equal: success rates within 10 percentage points of each other).
- **exact**: *holds* when the values are the same.

A claim *holds* when every row holds, *does not hold* when no row holds or keeps the study's \
direction, and holds *partly* otherwise.";

/// Every claim of the study with its values.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Published {
    /// The claims, in the study's order.
    pub claim: Vec<Claim>,
}

/// One claim of the study and the values that show it.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claim {
    /// A short name, unique in the file.
    pub id: String,
    /// The study's chapter or section.
    pub chapter: String,
    /// The experiment of `gepbot study` whose section reports it.
    pub experiment: String,
    /// The claim in a few words.
    pub text: String,
    /// The values that show it.
    pub value: Vec<Value>,
}

/// One published value: where the study prints it, what gepbot measures for it, and the rule.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Value {
    /// The table, figure or section of the study.
    pub cite: String,
    /// What gepbot measures.
    pub measure: Measure,
    /// How the two are compared.
    pub rule: Rule,
    /// The study's value (a span for `range`; none for an order in words).
    pub study: Option<Study>,
    /// The study's two-tailed p of a z.
    pub p: Option<f64>,
    /// The study prints `p < p` (not the value).
    #[serde(default)]
    pub p_below: bool,
    /// The arm at the study's sizes (none: all the run set has).
    pub generations: Option<usize>,
    /// The run sets measured (two for z, greater and equal: A then B).
    pub sets: Vec<String>,
    /// How the study's words were read as a number.
    pub reading: Option<String>,
    /// The phenotype length (Table 3.4).
    pub length: Option<usize>,
    /// The test world (Table 3.4).
    pub world: Option<String>,
    /// The linking function (Table 5.10).
    pub linker: Option<String>,
    /// The effect of mutation (Table 5.11).
    pub effect: Option<Effect>,
}

/// A published number or span.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(untagged)]
pub enum Study {
    /// One number.
    One(f64),
    /// A span, both ends included.
    Span([f64; 2]),
}

/// What gepbot measures for a value.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
pub enum Measure {
    /// Successful runs over runs.
    SuccessRate,
    /// Mean evaluations to success of the successful runs.
    Evaluations,
    /// Median generation of the first success (0: the initial population).
    FirstSuccess,
    /// Mann-Whitney U z of A against B on each run's average best fitness.
    Z,
    /// Mean of each run's average best fitness.
    RunAverage,
    /// Mean fitness of the final populations.
    PopulationMean,
    /// Share of a linking function among the successful individuals of the last generation.
    LinkerShare,
    /// A share (or the mean) of the effect of mutation on fitness.
    Mutation,
    /// Median phenotype size (summed ORF lengths) of each run's final best.
    Nodes,
    /// The success predicate of the run set's world.
    Threshold,
    /// Controllers of a final population that reached the maximum in training, of a phenotype
    /// length, averaged over the runs (each copy counted).
    ByLengthCount,
    /// Their share at the test world's threshold.
    ByLengthShare,
    /// Share of the best controllers' tests in the other rooms that reach that room's predicate.
    CrossRoom,
    /// Share of runs whose final best lies within 5% below the success predicate, not at it.
    BelowMaximum,
}

/// How gepbot's value is compared with the study's.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// Same sign and significance band.
    Z,
    /// A is significantly better than B.
    Better,
    /// The study's rate in gepbot's 95% Wilson interval.
    Rate,
    /// Every run set at the bound or above.
    AtLeast,
    /// Every run set in the span.
    Range,
    /// Within a factor of 2.
    Count,
    /// Within 10 percentage points.
    Share,
    /// A above B.
    Greater,
    /// Equal within 10 percentage points.
    Equal,
    /// The same value.
    Exact,
}

/// One effect of Table 5.11.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "kebab-case")]
pub enum Effect {
    /// Share of mutants fitter than their parent.
    Positive,
    /// Share of mutants as fit as their parent.
    Neutral,
    /// Share of mutants less fit than their parent.
    Negative,
    /// Mean change of fitness.
    Mean,
}

/// The verdict of a value or of a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// gepbot's value agrees with the study's by the rule.
    Holds,
    /// Only the sign (or direction) agrees.
    SameDirection,
    /// Some of a claim's values hold, others not.
    Partly,
    /// gepbot's value disagrees.
    DoesNotHold,
}

impl Verdict {
    /// The verdict in the report's words.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::SameDirection => "same direction",
            Verdict::Partly => "partly",
            Verdict::DoesNotHold => "does not hold",
        }
    }
}

/// A value measured and judged: gepbot's number, the study's, and the verdict.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Row {
    /// The table, figure or section.
    pub cite: String,
    /// What is compared, in words (with the run sets).
    pub what: String,
    /// gepbot's value.
    pub ours: String,
    /// The study's value.
    pub study: String,
    /// The verdict, with the factor of a count.
    pub verdict: Verdict,
    /// A note after the verdict (the factor of a count).
    pub note: String,
}

/// A claim judged over its rows.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Judged {
    /// The claim's id.
    pub id: String,
    /// Its chapter.
    pub chapter: String,
    /// The experiment whose section reports it.
    pub experiment: String,
    /// The claim in words.
    pub text: String,
    /// Its values.
    pub rows: Vec<Row>,
    /// The verdict over its rows.
    pub verdict: Verdict,
}

/// The study's values, parsed from [`VALUES`].
pub fn published() -> anyhow::Result<Published> {
    toml::from_str(VALUES).context("crates/gepbot/data/study-values.toml")
}

/// The verdict of a claim from its rows' verdicts.
pub fn overall(rows: &[Verdict]) -> Verdict {
    if rows.iter().all(|v| *v == Verdict::Holds) {
        Verdict::Holds
    } else if rows.iter().all(|v| *v == Verdict::DoesNotHold) {
        Verdict::DoesNotHold
    } else {
        Verdict::Partly
    }
}

/// The significance band of a two-tailed p (0: below 0.02 .. 3: not significant).
pub fn band(p: f64) -> u8 {
    match p {
        p if p < 0.02 => 0,
        p if p < 0.05 => 1,
        p if p < 0.10 => 2,
        _ => 3,
    }
}

/// The rule for z: the study's (z, p) against gepbot's.
pub fn judge_z(study: (f64, f64), ours: (f64, f64)) -> Verdict {
    let (bs, bo) = (band(study.1), band(ours.1));
    // a z of 0 has no direction (and `0.0.signum()` is 1): only "not significant" agrees
    // with it
    let sign = |z: f64| (z > 0.0) as i8 - (z < 0.0) as i8;
    let same_sign = sign(study.0) != 0 && sign(study.0) == sign(ours.0);
    if bs == bo && (bs == 3 || same_sign) {
        Verdict::Holds
    } else if same_sign {
        Verdict::SameDirection
    } else {
        Verdict::DoesNotHold
    }
}

/// The rule for "A beats B" in words: gepbot's (z, p).
pub fn judge_better(ours: (f64, f64)) -> Verdict {
    match ours {
        (z, p) if z > 0.0 && p < 0.05 => Verdict::Holds,
        (z, _) if z > 0.0 => Verdict::SameDirection,
        _ => Verdict::DoesNotHold,
    }
}

/// The 95% Wilson interval of `k` successes in `n` trials.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (n, z) = (n as f64, 1.96_f64);
    let p = k as f64 / n;
    let d = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / d;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The rule for counts: within a factor of 2; the factor ours / study's.
pub fn judge_count(study: f64, ours: f64) -> (Verdict, f64) {
    let factor = ours / study;
    let holds =
        factor.is_finite() && (0.5..=2.0).contains(&factor) || (study == 0.0 && ours == 0.0);
    (
        if holds {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        },
        factor,
    )
}

fn holds(b: bool) -> Verdict {
    if b {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    }
}

fn num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "–".into()
    }
}

fn p_text(p: f64) -> String {
    if p < 0.0001 {
        format!("{p:.1e}")
    } else {
        format!("{p:.4}")
    }
}

/// One run set's number for a per-set measure, with the runs it is over.
fn per_set(
    l: &mut Loaded,
    v: &Value,
    name: &str,
    arm: usize,
) -> anyhow::Result<(f64, usize, usize)> {
    let x: &ExperimentRuns = l.get(name, arm)?;
    let n = x.runs.len();
    let succ = first_successes(x);
    Ok(match v.measure {
        Measure::SuccessRate => (succ.len() as f64 / n.max(1) as f64, succ.len(), n),
        Measure::Evaluations => {
            let e = evaluations_to_success(x);
            (if e.is_empty() { f64::NAN } else { mean(&e) }, e.len(), n)
        }
        Measure::FirstSuccess => {
            let mut g: Vec<f64> = succ.iter().map(|&g| g as f64).collect();
            g.resize(n, f64::INFINITY);
            g.sort_by(f64::total_cmp);
            (g.get(n / 2).copied().unwrap_or(f64::NAN), succ.len(), n)
        }
        Measure::RunAverage => (mean(&run_averages(x)), n, n),
        Measure::PopulationMean => (
            curves(x)
                .population_mean
                .last()
                .map_or(f64::NAN, |q| q.mean),
            n,
            n,
        ),
        Measure::LinkerShare => {
            let key = v.linker.as_deref().unwrap_or_default();
            let s = analysis::statistics(x).linker_usage_successful;
            (s.get(key).copied().unwrap_or(0.0), n, n)
        }
        Measure::Mutation => {
            let m = mutation_shares(x)
                .ok_or_else(|| anyhow::anyhow!("{name}: no mutation effect recorded"))?;
            let v = match v.effect {
                Some(Effect::Positive) => m.positive,
                Some(Effect::Neutral) => m.neutral,
                Some(Effect::Negative) => m.negative,
                _ => m.mean_effect,
            };
            (v, m.mutants, m.mutants)
        }
        Measure::Nodes => {
            let mut sizes: Vec<f64> = x
                .runs
                .iter()
                .filter_map(|r| r.generations.last())
                .map(|g| g.best_orf_lengths.iter().sum::<usize>() as f64)
                .collect();
            sizes.sort_by(f64::total_cmp);
            (
                sizes.get(sizes.len() / 2).copied().unwrap_or(f64::NAN),
                n,
                n,
            )
        }
        Measure::Threshold => (x.success, n, n),
        Measure::BelowMaximum => {
            let top = x.success;
            let below = x
                .runs
                .iter()
                .filter_map(|r| r.generations.last())
                .filter(|g| g.best < top && g.best >= 0.95 * top)
                .count();
            (below as f64 / n.max(1) as f64, below, n)
        }
        Measure::CrossRoom => {
            let config = l.configs[name].clone();
            let exp = crate::experiment::resolve(&config, std::path::Path::new("."))
                .map_err(|e| anyhow::anyhow!("{name}: config: {e}"))?;
            let (mut solved, mut tests) = (0, 0);
            let x = l.get(name, arm)?;
            for s in x.runs.iter().filter_map(|r| r.summary.as_ref()) {
                for (world, f) in &s.tests {
                    let target = exp
                        .task
                        .in_world(world)
                        .map_err(|e| anyhow::anyhow!("{name}: test world {world}: {e}"))?
                        .success();
                    tests += 1;
                    solved += usize::from(*f >= target);
                }
            }
            (solved as f64 / tests.max(1) as f64, solved, tests)
        }
        Measure::ByLengthCount | Measure::ByLengthShare => {
            let world = v.world.as_deref().unwrap_or_default();
            let g = l.generalization(name, world)?;
            let len = v.length.unwrap_or_default();
            let s = g.successful_by_length.get(&len);
            let count = s.map_or(0, |s| s.count);
            if v.measure == Measure::ByLengthCount {
                (count as f64 / g.runs.max(1) as f64, count, g.runs)
            } else {
                (s.map_or(f64::NAN, |s| s.share_at_threshold), count, count)
            }
        }
        Measure::Z => bail!("{name}: z is measured on a pair of run sets"),
    })
}

/// How a per-set number is shown.
fn show(m: Measure, (v, k, n): (f64, usize, usize)) -> String {
    match m {
        Measure::SuccessRate | Measure::BelowMaximum | Measure::CrossRoom => {
            format!("{} ({k}/{n})", num(v, 2))
        }
        Measure::Evaluations | Measure::Threshold | Measure::Nodes => num(v, 0),
        Measure::FirstSuccess if v.is_infinite() => "never".into(),
        Measure::FirstSuccess => num(v, 0),
        Measure::ByLengthCount => num(v, 1),
        Measure::Mutation | Measure::LinkerShare | Measure::ByLengthShare => num(v, 3),
        _ => num(v, 1),
    }
}

fn show_study(v: &Value) -> String {
    match (v.rule, v.study) {
        (Rule::Z, Some(Study::One(z))) => format!(
            "z {z:.2}, p {}{}",
            if v.p_below { "< " } else { "" },
            v.p.map_or("–".into(), p_text)
        ),
        (Rule::Better, _) => "A better".into(),
        (Rule::Greater, _) => "A above B".into(),
        (Rule::Equal, _) => "equal".into(),
        (Rule::AtLeast, Some(Study::One(x))) => format!("at least {x}"),
        (_, Some(Study::Span([a, b]))) if a == b => format!("{a}"),
        (_, Some(Study::Span([a, b]))) => format!("{a}-{b}"),
        (_, Some(Study::One(x))) => format!("{x}"),
        (_, None) => "–".into(),
    }
}

fn one(v: &Value) -> f64 {
    match v.study {
        Some(Study::One(x)) => x,
        _ => f64::NAN,
    }
}

/// Measures `v` at `arm` and judges it.
fn judge_value(l: &mut Loaded, v: &Value, arm: usize) -> anyhow::Result<Row> {
    let mut note = String::new();
    let (ours, verdict) = if v.measure == Measure::Z {
        let a = run_averages(l.get(&v.sets[0], arm)?);
        let b = run_averages(l.get(&v.sets[1], arm)?);
        match mann_whitney_u(&a, &b) {
            Some(m) => {
                let verdict = match v.rule {
                    Rule::Z => judge_z((one(v), v.p.unwrap_or(1.0)), (m.z, m.p_two_sided)),
                    _ => judge_better((m.z, m.p_two_sided)),
                };
                (
                    format!("z {:.2}, p {}", m.z, p_text(m.p_two_sided)),
                    verdict,
                )
            }
            // every run tied: z 0, not significant
            None => {
                let verdict = match v.rule {
                    Rule::Z => judge_z((one(v), v.p.unwrap_or(1.0)), (0.0, 1.0)),
                    _ => Verdict::DoesNotHold,
                };
                ("all tied".into(), verdict)
            }
        }
    } else {
        let mut values = Vec::new();
        for s in &v.sets {
            values.push(per_set(l, v, s, arm)?);
        }
        let xs: Vec<f64> = values.iter().map(|t| t.0).collect();
        let verdict = match v.rule {
            Rule::AtLeast => holds(xs.iter().all(|&x| x >= one(v))),
            Rule::Range => {
                let [lo, hi] = match v.study {
                    Some(Study::Span(s)) => s,
                    _ => [f64::NAN; 2],
                };
                holds(xs.iter().all(|&x| x >= lo && x <= hi))
            }
            Rule::Rate => {
                let (k, n) = (values[0].1, values[0].2);
                let (lo, hi) = wilson(k, n);
                let _ = write!(note, "95% interval {lo:.2}-{hi:.2}");
                holds((lo..=hi).contains(&one(v)))
            }
            Rule::Count => {
                let (verdict, factor) = judge_count(one(v), xs[0]);
                if factor.is_finite() {
                    let _ = write!(note, "× {}", num(factor, 2));
                }
                verdict
            }
            Rule::Share => holds((xs[0] - one(v)).abs() <= 0.10),
            Rule::Exact => holds(xs[0] == one(v)),
            Rule::Greater => holds(xs[0] > xs[1]),
            Rule::Equal => {
                let (lo, hi) = xs
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                        (a.min(x), b.max(x))
                    });
                holds(hi - lo <= 0.10 + 1e-12)
            }
            Rule::Z | Rule::Better => bail!("{}: z rules take measure = \"z\"", v.cite),
        };
        let shown: Vec<String> = values.into_iter().map(|t| show(v.measure, t)).collect();
        (shown.join(" / "), verdict)
    };
    Ok(Row {
        cite: v.cite.clone(),
        what: what(v, arm),
        ours,
        study: show_study(v),
        verdict,
        note,
    })
}

/// The row's subject in words: the measure and its run sets.
fn what(v: &Value, arm: usize) -> String {
    let measure = match v.measure {
        Measure::SuccessRate => "success rate".to_string(),
        Measure::Evaluations => "mean evaluations to success".into(),
        Measure::FirstSuccess => "median first success (generation)".into(),
        Measure::Z => "Mann-Whitney z, A vs B".into(),
        Measure::RunAverage => "mean of the runs' average best".into(),
        Measure::PopulationMean => "final population mean".into(),
        Measure::LinkerShare => format!("share of {}", v.linker.as_deref().unwrap_or("?")),
        Measure::Mutation => match v.effect {
            Some(Effect::Positive) => "positive mutants".into(),
            Some(Effect::Neutral) => "neutral mutants".into(),
            Some(Effect::Negative) => "negative mutants".into(),
            _ => "mean effect of mutation".into(),
        },
        Measure::Nodes => "nodes of the final best (median)".into(),
        Measure::Threshold => "success predicate".into(),
        Measure::ByLengthCount => format!(
            "length {} controllers per final population",
            v.length.unwrap_or_default()
        ),
        Measure::ByLengthShare => format!(
            "length {}: share ≥ threshold in {}",
            v.length.unwrap_or_default(),
            v.world.as_deref().unwrap_or("?")
        ),
        Measure::CrossRoom => "cross-room tests solved".into(),
        Measure::BelowMaximum => "runs ending just below the maximum".into(),
    };
    let sets: Vec<String> = v.sets.iter().map(|s| format!("`{s}`")).collect();
    let arm = if arm == 0 {
        String::new()
    } else {
        format!(", first {arm} generations")
    };
    let reading = v
        .reading
        .as_ref()
        .map_or(String::new(), |r| format!(" (read as: {r})"));
    format!("{measure}{arm}: {}{reading}", sets.join(" / "))
}

/// Judges every claim the experiments `exps` report; each experiment's run sets are loaded
/// once and dropped after its claims.
pub(super) fn judge(
    l: &mut Loaded,
    plan: &Plan,
    exps: &[StudyExperiment],
) -> anyhow::Result<Vec<Judged>> {
    let data = published()?;
    let mut out = Vec::new();
    for e in exps {
        for c in data.claim.iter().filter(|c| c.experiment == e.id) {
            let mut rows = Vec::new();
            for v in &c.value {
                let arm = v.generations.map_or(0, |g| scaled(g, plan.scale));
                rows.push(judge_value(l, v, arm).with_context(|| format!("claim {}", c.id))?);
            }
            let verdicts: Vec<Verdict> = rows.iter().map(|r| r.verdict).collect();
            out.push(Judged {
                id: c.id.clone(),
                chapter: c.chapter.clone(),
                experiment: c.experiment.clone(),
                text: c.text.clone(),
                rows,
                verdict: overall(&verdicts),
            });
        }
        l.cache.clear();
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_value_names_run_sets_its_experiment_reports() {
        let plan = super::super::plan::plan(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs"),
            1.0,
        )
        .unwrap();
        let data = published().unwrap();
        let mut ids = std::collections::BTreeSet::new();
        for c in &data.claim {
            assert!(ids.insert(&c.id), "claim {} twice", c.id);
            let e = plan
                .experiments
                .iter()
                .find(|e| e.id == c.experiment)
                .unwrap_or_else(|| panic!("claim {}: no experiment {}", c.id, c.experiment));
            for v in &c.value {
                for s in &v.sets {
                    assert!(e.rows.contains(s), "claim {}: {s} not in {}", c.id, e.id);
                }
                let pair = matches!(v.rule, Rule::Z | Rule::Better | Rule::Greater);
                assert!(
                    !pair || v.sets.len() == 2,
                    "claim {}: {} needs 2 sets",
                    c.id,
                    v.cite
                );
                assert_eq!(
                    v.measure == Measure::Z,
                    matches!(v.rule, Rule::Z | Rule::Better),
                    "claim {}: {}",
                    c.id,
                    v.cite
                );
                let has = match v.rule {
                    Rule::Greater | Rule::Equal | Rule::Better => true,
                    Rule::Range => matches!(v.study, Some(Study::Span(_))),
                    _ => matches!(v.study, Some(Study::One(_))),
                };
                assert!(
                    has,
                    "claim {}: {} has no study value of its rule",
                    c.id, v.cite
                );
            }
        }
        assert!(data.claim.len() >= 20);
    }

    #[test]
    fn z_bands_and_signs() {
        // the same band and sign
        assert_eq!(judge_z((4.71, 0.0001), (7.3, 1e-12)), Verdict::Holds);
        // both not significant, whatever the sign
        assert_eq!(judge_z((0.16, 0.87), (-0.5, 0.6)), Verdict::Holds);
        // same sign, another band
        assert_eq!(
            judge_z((1.77, 0.0767), (7.3, 1e-12)),
            Verdict::SameDirection
        );
        // opposite sign, significant
        assert_eq!(judge_z((0.23, 0.82), (-6.0, 1e-9)), Verdict::DoesNotHold);
        assert_eq!(judge_z((3.16, 0.0008), (-4.98, 1e-6)), Verdict::DoesNotHold);
        // the study's z of 0 (Table 5.9, room 4) has no direction to keep
        assert_eq!(judge_z((0.0, 1.0), (-4.40, 1.1e-5)), Verdict::DoesNotHold);
        assert_eq!(judge_z((0.0, 1.0), (0.3, 0.7)), Verdict::Holds);
        // our z of 0 has no direction either
        assert_eq!(judge_z((3.16, 0.0008), (0.0, 1.0)), Verdict::DoesNotHold);
        assert_eq!(band(0.0199), 0);
        assert_eq!(band(0.02), 1);
        assert_eq!(band(0.0999), 2);
        assert_eq!(band(0.1), 3);
    }

    #[test]
    fn better_counts_and_intervals() {
        assert_eq!(judge_better((2.5, 0.01)), Verdict::Holds);
        assert_eq!(judge_better((1.0, 0.3)), Verdict::SameDirection);
        assert_eq!(judge_better((-2.5, 0.01)), Verdict::DoesNotHold);
        assert_eq!(judge_count(27611.0, 4500.0).0, Verdict::DoesNotHold);
        assert_eq!(judge_count(500.0, 500.0).0, Verdict::Holds);
        assert_eq!(judge_count(500.0, 999.0).0, Verdict::Holds);
        assert_eq!(judge_count(500.0, f64::NAN).0, Verdict::DoesNotHold);
        // 8 of 20: 0.22-0.61 (the textbook Wilson interval)
        let (lo, hi) = wilson(8, 20);
        assert!(
            (lo - 0.219).abs() < 0.001 && (hi - 0.613).abs() < 0.001,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson(20, 20);
        assert!(lo > 0.83 && hi == 1.0);
    }

    #[test]
    fn a_claim_holds_partly_or_not() {
        use Verdict::*;
        assert_eq!(overall(&[Holds, Holds]), Holds);
        assert_eq!(overall(&[Holds, DoesNotHold]), Partly);
        assert_eq!(overall(&[SameDirection, DoesNotHold]), Partly);
        assert_eq!(overall(&[DoesNotHold, DoesNotHold]), DoesNotHold);
    }
}
