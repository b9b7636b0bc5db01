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

/// The ratio band of "almost equal": the ratio of the two values within it, both ends included.
pub const EQUAL_BAND: (f64, f64) = (0.8, 1.25);

/// How the verdicts are reached, as REPORT.md states it once.
pub const RULES: &str = "\
Each of the study's values is set beside gepbot's by one rule for every row of its kind:

- **z** (a Mann-Whitney z of the study's, two-tailed, on each run's average best fitness, A \
against B; the study prints every z without sign, so A is the side it found ahead): where the \
study's p is below 0.10, *holds* when ours has A ahead (z > 0) and is significant at the \
study's level or stronger (p below the first of 0.001, 0.01, 0.05, 0.10 that is above the \
study's p); where the study's p is 0.10 or more, *holds* when ours is not significant either \
(p ≥ 0.10). *Does not hold* otherwise: no credit for a direction against a null, and a z of 0 \
has no direction.
- **better** (the text: A beats B, A is clearly better or best): *holds* when A is ahead \
significantly, one-tailed at 5% (Mann-Whitney on each run's average best fitness, or a \
two-proportion test of success rates: p < 0.05).
- **equal** (the text: almost equal, about equal, roughly equal, indistinguishable): *holds* \
when, for every pair of the run sets, the difference is not significant (two-tailed p ≥ 0.05: \
a two-proportion test of success rates, Mann-Whitney of evaluations to success) and the ratio \
of the two values lies within 0.8-1.25.
- **rate** (a success rate of runs): *holds* when the study's value lies in the 95% Wilson \
interval of gepbot's rate over its runs.
- **at least** (a bound in words, read as the row says; \"all\" is a bound of 1: every \
controller or run): *holds* when every run set listed reaches it.
- **range** (a span of generations in words): *holds* when every run set's median lies in it \
(a run that never succeeds counts as after every generation).
- **count** (evaluations to success, nodes, controllers): *holds* within a factor of 2 either \
way (the factor is shown); a run set with no successful run does not hold.
- **share** (a share of many individuals: linkers, mutants, controllers): where the study's \
share is 20% or more, *holds* within 10 percentage points; below 20%, within a factor of 2 \
(a share of 0 only by 0).
- **greater** (an order the text states in words, without \"clearly\"): *holds* when gepbot's \
values have the study's order; **highest**: when the first run set's value is not below any \
other's. Every order the text states is a row of its own.
- **exact**: *holds* when the values are the same.

A claim names its **headline** (★: the conclusion the study draws, one row or a few; it holds \
when each of them does). A claim *holds* when its headline holds and at least 75% of its rows \
do; *partly* when its headline holds or at least half of its rows do; otherwise it *does not \
hold*. Each of the study's published tables is a claim of its own, so no headline is carried \
by its neighbours. Config checks (gepbot's config against its own transcription of the \
study: Table 4.1's predicates) are listed apart, outside the tally.";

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
    /// A check of gepbot's config against its transcription of the study (outside the tally).
    #[serde(default)]
    pub config_check: bool,
    /// The nearest measured reading that would make it hold (docs/FIDELITY.md), or "none
    /// measured".
    #[serde(default)]
    pub nearest: String,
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
    /// Part of the claim's headline: the conclusion the study draws.
    #[serde(default)]
    pub headline: bool,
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
    /// Controllers of a final population of a phenotype length, averaged over the runs (each
    /// copy counted, whatever its training fitness: Table 3.4's text).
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
    /// Significant as the study's, or not significant as the study's.
    Z,
    /// A is significantly better than B, one-tailed at 5%.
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
    /// No significant difference between any two, every ratio within [`EQUAL_BAND`].
    Equal,
    /// The first not below any other.
    Highest,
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
    /// A claim whose headline holds or whose rows hold by half, not both by the full rule.
    Partly,
    /// gepbot's value disagrees.
    DoesNotHold,
}

impl Verdict {
    /// The verdict in the report's words.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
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
    /// Part of the claim's headline.
    #[serde(default)]
    pub headline: bool,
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
    /// Whether its headline holds.
    #[serde(default)]
    pub headline: bool,
    /// The verdict over its rows.
    pub verdict: Verdict,
    /// A config check (outside the tally).
    #[serde(default)]
    pub config_check: bool,
    /// The nearest measured reading that would make it hold.
    #[serde(default)]
    pub nearest: String,
}

impl Judged {
    /// Its rows that hold.
    pub fn holding(&self) -> usize {
        self.rows
            .iter()
            .filter(|r| r.verdict == Verdict::Holds)
            .count()
    }
}

/// The study's values, parsed from [`VALUES`].
pub fn published() -> anyhow::Result<Published> {
    toml::from_str(VALUES).context("crates/gepbot/data/study-values.toml")
}

/// The verdict of a claim from its rows' verdicts, each with whether it is of the headline:
/// whether the headline holds, and the verdict.
pub fn overall(rows: &[(Verdict, bool)]) -> (bool, Verdict) {
    let headline =
        rows.iter().any(|r| r.1) && rows.iter().filter(|r| r.1).all(|r| r.0 == Verdict::Holds);
    let holding = rows.iter().filter(|r| r.0 == Verdict::Holds).count() as f64;
    let share = holding / rows.len().max(1) as f64;
    let verdict = if headline && share >= 0.75 {
        Verdict::Holds
    } else if headline || share >= 0.5 {
        Verdict::Partly
    } else {
        Verdict::DoesNotHold
    };
    (headline, verdict)
}

/// The significance level of a study's two-tailed p: the first of 0.001, 0.01, 0.05 and 0.10
/// above it (none: not significant at 10%).
pub fn level(p: f64) -> Option<f64> {
    [0.001, 0.01, 0.05, 0.10].into_iter().find(|&l| p < l)
}

/// The rule for z: the study's (z, two-tailed p) against gepbot's.
pub fn judge_z(study: (f64, f64), ours: (f64, f64)) -> Verdict {
    // a z of 0 has no direction (and `0.0.signum()` is 1)
    let sign = |z: f64| (z > 0.0) as i8 - (z < 0.0) as i8;
    holds(match level(study.1) {
        Some(l) => sign(study.0) != 0 && sign(ours.0) == sign(study.0) && ours.1 < l,
        None => ours.1 >= 0.10,
    })
}

/// The rule for "A beats B": gepbot's one-tailed p that A is ahead.
pub fn judge_better(p_a_ahead: f64) -> Verdict {
    holds(p_a_ahead < 0.05)
}

/// The two-proportion z test of `k1` of `n1` against `k2` of `n2` (pooled, normal
/// approximation): z (positive: the first rate higher), its two-tailed p and the one-tailed p
/// that the first is higher. Two rates of 0 or of 1 do not differ: z 0, p 1.
pub fn two_proportions(k1: usize, n1: usize, k2: usize, n2: usize) -> (f64, f64, f64) {
    let (n1f, n2f) = (n1.max(1) as f64, n2.max(1) as f64);
    let (p1, p2) = (k1 as f64 / n1f, k2 as f64 / n2f);
    let pooled = (k1 + k2) as f64 / (n1f + n2f);
    let se = (pooled * (1.0 - pooled) * (1.0 / n1f + 1.0 / n2f)).sqrt();
    if se.is_nan() || se <= 0.0 {
        return (0.0, 1.0, 0.5);
    }
    let z = (p1 - p2) / se;
    let upper = |z: f64| 0.5 * libm::erfc(z / std::f64::consts::SQRT_2);
    (z, (2.0 * upper(z.abs())).min(1.0), upper(z))
}

/// The rule for "almost equal" of two values: the test of their difference not significant
/// (`p` two-tailed ≥ 0.05) and their ratio within [`EQUAL_BAND`] (two zeros: a ratio of 1).
pub fn judge_equal(a: f64, b: f64, p: f64) -> Verdict {
    let ratio = if a == 0.0 && b == 0.0 { 1.0 } else { a / b };
    holds(p >= 0.05 && ratio >= EQUAL_BAND.0 && ratio <= EQUAL_BAND.1)
}

/// The rule for shares: within 10 points from a study's share of 20% up, within a factor of 2
/// below it (a share of 0 only by 0).
pub fn judge_share(study: f64, ours: f64) -> Verdict {
    holds(if study >= 0.20 {
        (ours - study).abs() <= 0.10 + 1e-12
    } else {
        ours >= study / 2.0 && ours <= study * 2.0
    })
}

/// The rule for "at least" (and "all", a bound of 1): every value reaches the bound.
pub fn judge_at_least(bound: f64, values: &[f64]) -> Verdict {
    holds(!values.is_empty() && values.iter().all(|&x| x >= bound))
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
            let exp = crate::resolve::resolve(&config, std::path::Path::new("."))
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
            let s = g.final_by_length.get(&len);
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
        (Rule::Highest, _) => "the first highest".into(),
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
        // every run tied: z 0, not significant, neither ahead
        let (z, p, p_greater) =
            mann_whitney_u(&a, &b).map_or((0.0, 1.0, 0.5), |m| (m.z, m.p_two_sided, m.p_greater));
        let verdict = match v.rule {
            Rule::Z => judge_z((one(v), v.p.unwrap_or(1.0)), (z, p)),
            _ => {
                let _ = write!(note, "one-tailed p {}", p_text(p_greater));
                judge_better(p_greater)
            }
        };
        let shown = if mann_whitney_u(&a, &b).is_some() {
            format!("z {z:.2}, p {}", p_text(p))
        } else {
            "all tied".into()
        };
        (shown, verdict)
    } else {
        let mut values = Vec::new();
        for s in &v.sets {
            values.push(per_set(l, v, s, arm)?);
        }
        let xs: Vec<f64> = values.iter().map(|t| t.0).collect();
        let verdict = match v.rule {
            Rule::AtLeast => judge_at_least(one(v), &xs),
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
            Rule::Share => judge_share(one(v), xs[0]),
            Rule::Exact => holds(xs[0] == one(v)),
            Rule::Greater => holds(xs[0] > xs[1]),
            Rule::Highest => holds(xs[1..].iter().all(|&x| xs[0] >= x)),
            Rule::Better if v.measure == Measure::SuccessRate => {
                let ((a, na), (b, nb)) = ((values[0].1, values[0].2), (values[1].1, values[1].2));
                let (_, _, p_greater) = two_proportions(a, na, b, nb);
                let _ = write!(note, "one-tailed p {}", p_text(p_greater));
                judge_better(p_greater)
            }
            Rule::Equal => {
                // every pair: the test of its difference and the ratio of its values
                let mut all = Verdict::Holds;
                let (mut worst_p, mut ratios) = (1.0_f64, (f64::INFINITY, f64::NEG_INFINITY));
                for i in 0..values.len() {
                    for j in i + 1..values.len() {
                        let p = match v.measure {
                            Measure::SuccessRate => {
                                let (a, b) = (values[i], values[j]);
                                two_proportions(a.1, a.2, b.1, b.2).1
                            }
                            Measure::Evaluations => {
                                let a = evaluations_to_success(l.get(&v.sets[i], arm)?);
                                let b = evaluations_to_success(l.get(&v.sets[j], arm)?);
                                if a.is_empty() || b.is_empty() {
                                    0.0
                                } else {
                                    mann_whitney_u(&a, &b).map_or(1.0, |m| m.p_two_sided)
                                }
                            }
                            _ => bail!("{}: equal takes success-rate or evaluations", v.cite),
                        };
                        let r = if xs[i] == 0.0 && xs[j] == 0.0 {
                            1.0
                        } else {
                            xs[i] / xs[j]
                        };
                        worst_p = worst_p.min(p);
                        ratios = (ratios.0.min(r), ratios.1.max(r));
                        if judge_equal(xs[i], xs[j], p) != Verdict::Holds {
                            all = Verdict::DoesNotHold;
                        }
                    }
                }
                let _ = write!(
                    note,
                    "ratio {}-{}, p ≥ {}",
                    num(ratios.0, 2),
                    num(ratios.1, 2),
                    p_text(worst_p)
                );
                all
            }
            Rule::Z | Rule::Better => {
                bail!(
                    "{}: z and better take measure = \"z\" (better: or success-rate)",
                    v.cite
                )
            }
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
        headline: v.headline,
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
            "length {} controllers per final population (all of them)",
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
            let verdicts: Vec<(Verdict, bool)> =
                rows.iter().map(|r| (r.verdict, r.headline)).collect();
            let (headline, verdict) = overall(&verdicts);
            out.push(Judged {
                id: c.id.clone(),
                chapter: c.chapter.clone(),
                experiment: c.experiment.clone(),
                text: c.text.clone(),
                rows,
                headline,
                verdict,
                config_check: c.config_check,
                nearest: c.nearest.clone(),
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
                let fits = match v.rule {
                    Rule::Z => v.measure == Measure::Z,
                    Rule::Better => matches!(v.measure, Measure::Z | Measure::SuccessRate),
                    Rule::Equal => {
                        matches!(v.measure, Measure::SuccessRate | Measure::Evaluations)
                            && v.sets.len() >= 2
                    }
                    Rule::Highest => v.sets.len() >= 2 && v.measure != Measure::Z,
                    _ => v.measure != Measure::Z,
                };
                assert!(fits, "claim {}: {}: its rule and measure", c.id, v.cite);
                let has = match v.rule {
                    Rule::Greater | Rule::Equal | Rule::Better | Rule::Highest => true,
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
        for c in &data.claim {
            assert!(
                c.value.iter().any(|v| v.headline),
                "claim {} names no headline",
                c.id
            );
            assert!(
                !c.nearest.is_empty(),
                "claim {} has no nearest reading",
                c.id
            );
        }
        // one claim per published table: no claim holds rows of two of Tables 5.4-5.9
        for c in &data.claim {
            let tables: std::collections::BTreeSet<&str> = c
                .value
                .iter()
                .filter_map(|v| v.cite.strip_prefix("Table 5."))
                .map(|t| t.split(',').next().unwrap_or(t))
                .collect();
            assert!(tables.len() <= 1, "claim {}: tables 5.{tables:?}", c.id);
        }
        assert!(data.claim.iter().any(|c| c.config_check));
        assert!(data.claim.len() >= 24);
    }

    #[test]
    fn z_holds_only_at_the_studys_significance_or_its_null() {
        use Verdict::*;
        // the study's level: the first of 0.001, 0.01, 0.05, 0.10 above its p
        assert_eq!(level(0.0001), Some(0.001));
        assert_eq!(level(0.001), Some(0.01));
        assert_eq!(level(0.0375), Some(0.05));
        assert_eq!(
            level(0.05),
            Some(0.10),
            "p exactly at a band: the next level"
        );
        assert_eq!(level(0.10), None, "p exactly 0.10: not significant");
        // significant in the study (Table 5.4, room 4: p 0.0375): ours below 0.05, A ahead
        assert_eq!(judge_z((2.08, 0.0375), (2.5, 0.0499)), Holds);
        assert_eq!(judge_z((2.08, 0.0375), (2.5, 0.05)), DoesNotHold);
        assert_eq!(
            judge_z((2.08, 0.0375), (7.2, 1e-12)),
            Holds,
            "stronger holds"
        );
        assert_eq!(judge_z((2.08, 0.0375), (-7.2, 1e-12)), DoesNotHold);
        // a study's p of exactly 0.05 is significant at 10% only
        assert_eq!(judge_z((1.96, 0.05), (1.8, 0.07)), Holds);
        assert_eq!(judge_z((1.96, 0.05), (1.6, 0.10)), DoesNotHold);
        // not significant in the study: ours must not be either (no credit for a direction)
        assert_eq!(judge_z((0.23, 0.8181), (6.43, 1e-10)), DoesNotHold);
        assert_eq!(judge_z((0.23, 0.8181), (-0.5, 0.6)), Holds);
        assert_eq!(
            judge_z((1.44, 0.1499), (1.6, 0.10)),
            Holds,
            "p exactly 0.10"
        );
        assert_eq!(judge_z((1.44, 0.1499), (1.7, 0.0999)), DoesNotHold);
        // a z of 0: the study's (Table 5.9, room 4) is a null; ours has no direction
        assert_eq!(judge_z((0.0, 1.0), (0.3, 0.7)), Holds);
        assert_eq!(judge_z((0.0, 1.0), (-4.40, 1.1e-5)), DoesNotHold);
        assert_eq!(judge_z((3.16, 0.0008), (0.0, 1.0)), DoesNotHold);
        assert_eq!(
            judge_z((3.16, 0.0008), (0.0, 0.0)),
            DoesNotHold,
            "z 0, whatever p"
        );
    }

    #[test]
    fn better_is_one_tailed_at_five_percent_and_equal_tests_the_difference() {
        use Verdict::*;
        assert_eq!(judge_better(0.0499), Holds);
        assert_eq!(judge_better(0.05), DoesNotHold, "p exactly 0.05");
        // two proportions: 48 of 50 against 29 of 50 (z 4.51, the textbook pooled test)
        let (z, p, p_greater) = two_proportions(48, 50, 29, 50);
        assert!((z - 4.515).abs() < 0.001, "{z}");
        assert!(p < 1e-5 && p_greater < 1e-5 && (p - 2.0 * p_greater).abs() < 1e-12);
        // RG 41 against ugGEP 40 of 50 is not "clearly" anything
        assert_eq!(judge_better(two_proportions(41, 50, 40, 50).2), DoesNotHold);
        assert_eq!(two_proportions(0, 50, 0, 50), (0.0, 1.0, 0.5));
        assert_eq!(two_proportions(50, 50, 50, 50), (0.0, 1.0, 0.5));
        // equal: not significant (p exactly 0.05 is not) and the ratio in 0.8-1.25, ends included
        assert_eq!(judge_equal(4.0, 5.0, 0.05), Holds);
        assert_eq!(judge_equal(5.0, 4.0, 0.5), Holds);
        assert_eq!(judge_equal(4.0, 5.0, 0.0499), DoesNotHold);
        assert_eq!(judge_equal(3.9, 5.0, 0.9), DoesNotHold, "ratio 0.78");
        assert_eq!(judge_equal(5.1, 4.0, 0.9), DoesNotHold, "ratio 1.275");
        assert_eq!(judge_equal(0.0, 0.0, 1.0), Holds);
        assert_eq!(judge_equal(0.0, 1.0, 1.0), DoesNotHold);
        // ugGEP 3.8 times mgGEP's evaluations is not "almost equal", whatever the test
        assert_eq!(judge_equal(31833.0, 8375.0, 0.2), DoesNotHold);
    }

    #[test]
    fn shares_quantifiers_counts_and_intervals() {
        use Verdict::*;
        // from 20% up: within 10 points
        assert_eq!(judge_share(0.25, 0.35), Holds);
        assert_eq!(judge_share(0.25, 0.36), DoesNotHold);
        assert_eq!(judge_share(0.20, 0.30), Holds, "exactly 20%: points");
        // below 20%: within a factor of 2, a share of 0 only by 0
        assert_eq!(judge_share(0.125, 0.25), Holds);
        assert_eq!(judge_share(0.125, 0.0625), Holds);
        assert_eq!(judge_share(0.125, 0.26), DoesNotHold);
        assert_eq!(
            judge_share(0.0215, 0.12),
            DoesNotHold,
            "0-12% no longer passes"
        );
        assert_eq!(judge_share(0.0, 0.0), Holds);
        assert_eq!(judge_share(0.0, 0.001), DoesNotHold);
        // "all": one failure is enough
        assert_eq!(judge_at_least(1.0, &[1.0, 1.0, 1.0]), Holds);
        assert_eq!(judge_at_least(1.0, &[1.0, 0.95, 1.0]), DoesNotHold);
        assert_eq!(judge_at_least(0.5, &[]), DoesNotHold);
        assert_eq!(judge_count(27611.0, 4500.0).0, DoesNotHold);
        assert_eq!(judge_count(500.0, 500.0).0, Holds);
        assert_eq!(judge_count(500.0, 999.0).0, Holds);
        assert_eq!(judge_count(500.0, f64::NAN).0, DoesNotHold);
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
    fn a_claim_holds_by_its_headline_and_three_quarters_of_its_rows() {
        use Verdict::*;
        let rows = |head: Verdict, holding: usize, failing: usize| {
            let mut r = vec![(head, true)];
            r.extend(std::iter::repeat_n((Holds, false), holding));
            r.extend(std::iter::repeat_n((DoesNotHold, false), failing));
            r
        };
        // the headline failing with every other row holding: partly, never holds
        assert_eq!(overall(&rows(DoesNotHold, 9, 0)), (false, Partly));
        // the headline holding: holds from 75% of the rows, partly below
        assert_eq!(overall(&rows(Holds, 2, 1)), (true, Holds), "3 of 4");
        assert_eq!(overall(&rows(Holds, 1, 2)), (true, Partly), "2 of 4");
        assert_eq!(overall(&rows(Holds, 0, 9)), (true, Partly));
        // the headline failing: partly from half of the rows, otherwise does not hold
        assert_eq!(overall(&rows(DoesNotHold, 2, 1)), (false, Partly), "2 of 4");
        assert_eq!(
            overall(&rows(DoesNotHold, 1, 2)),
            (false, DoesNotHold),
            "1 of 4"
        );
        // a headline of several rows holds when each does
        assert_eq!(
            overall(&[
                (Holds, true),
                (DoesNotHold, true),
                (Holds, false),
                (Holds, false)
            ]),
            (false, Partly)
        );
        // no headline named: it cannot hold
        assert_eq!(overall(&[(Holds, false), (Holds, false)]), (false, Partly));
    }
}
