//! What one machine can do: every size key has a sane range, and the memory and work of an
//! experiment are estimated before any work starts, so that an impossible config gets a
//! one-line error instead of an allocation failure or a run that never ends.

use gep_core::MutationRate;

use gep_sim::continuous::{
    ControlMode, MAX_LATTICE_CELLS, RobotParams, TaskKind, World, lattice_cells, lattice_side,
};

use crate::config::{Config, ConfigError, MAX_NUMBER, bad};
use crate::experiment::{Experiment, Task};

/// Control steps one process can be asked for in one run (about 12 days at 10^7 steps/s).
pub const MAX_RUN_STEPS: f64 = 1e13;

/// The range of a numeric key: the values a config may give it, what the value is and what
/// the study uses. [`RANGES`] holds one for every numeric key of every section.
#[derive(Clone, Copy, Debug)]
pub struct Range {
    /// The dotted key; `[]` stands for any index of a list (`robot.sensors[].angle`).
    pub key: &'static str,
    /// The least value.
    pub lo: f64,
    /// Whether `lo` itself is refused: the range is (lo, hi] (a length that must be positive).
    pub open: bool,
    /// The largest value.
    pub hi: f64,
    /// What the value is, with its unit.
    pub what: &'static str,
    /// What the study (or the default) uses.
    pub study: &'static str,
}

/// The largest whole number a config can hold (TOML's integers are 64-bit signed).
const INT_MAX: f64 = i64::MAX as f64;

const fn closed(
    key: &'static str,
    lo: f64,
    hi: f64,
    what: &'static str,
    study: &'static str,
) -> Range {
    Range {
        key,
        lo,
        open: false,
        hi,
        what,
        study,
    }
}

const fn positive(key: &'static str, hi: f64, what: &'static str, study: &'static str) -> Range {
    Range {
        key,
        lo: 0.0,
        open: true,
        hi,
        what,
        study,
    }
}

/// A penalty or reward: any number a sum over a run cannot overflow with.
const fn amount(key: &'static str, study: &'static str) -> Range {
    closed(key, -MAX_NUMBER, MAX_NUMBER, "a fitness term", study)
}

const fn probability(key: &'static str, study: &'static str) -> Range {
    closed(key, 0.0, 1.0, "a probability", study)
}

/// Steps of one start, at most (about 6 days of a 0.05 s control step).
const MAX_STEPS: f64 = 1e7;

/// Every numeric key of a config and its range: the one table `resolve` (hence `evolve`,
/// `check`, `study`, `replay`, ...) checks a config against, before any work, and the one
/// docs/RELIABILITY.md lists. A few limits depend on other keys and are checked beside it: the
/// lattice of visited cells ([`check_lattice`]), elitism and tournament against the
/// population, mutations and transposons against the chromosome, initial depths against
/// `gp.max_depth`, and the memory and work of the whole experiment ([`check`]).
pub const RANGES: &[Range] = &[
    closed(
        "runs",
        1.0,
        100_000.0,
        "independent runs (more are beyond what one machine can run)",
        "20 to 50",
    ),
    closed(
        "seed",
        0.0,
        INT_MAX,
        "a base seed (a whole number the recorded config can hold)",
        "1",
    ),
    closed("algorithm.head", 1.0, 1000.0, "a head length", "4 to 16"),
    closed("algorithm.genes", 1.0, 100.0, "a gene count", "1 to 4"),
    closed(
        "neural.hidden",
        1.0,
        gep_sim::network::MAX_HIDDEN as f64,
        "hidden units of a network (beyond the study)",
        "50 (evorobotpy2's default); 10 in the neural arms",
    ),
    positive(
        "neural.sigma",
        1000.0,
        "the spread of a network's samples (OpenAI-ES's noiseStdDev, CMA-ES's σ0)",
        "0.02 (OpenAI-ES), 0.5 (CMA-ES)",
    ),
    positive(
        "neural.step_size",
        100.0,
        "OpenAI-ES's Adam step size",
        "0.01 (evorobotpy2's default)",
    ),
    closed(
        "terminals.constants[]",
        -MAX_NUMBER,
        MAX_NUMBER,
        "a constant terminal",
        "0.1 to 0.6",
    ),
    closed(
        "control.speed",
        0.001,
        100.0,
        "a speed V in m/s",
        "2.0 or 0.8",
    ),
    closed("robot.radius", 0.001, 10.0, "a body radius in m", "0.3"),
    closed("robot.wheel_base", 0.001, 20.0, "a wheel base in m", "0.6"),
    closed("robot.range", 0.001, 100.0, "a sensor range in m", "1.5"),
    closed("robot.dt", 0.0001, 1.0, "a control step in s", "0.05"),
    closed("robot.mass", 0.001, 10_000.0, "a mass in kg", "50"),
    closed(
        "robot.top_speed",
        0.001,
        100.0,
        "a wheel's top speed in m/s",
        "none; the e-puck 0.128",
    ),
    closed(
        "robot.sensors[].angle",
        -360.0,
        360.0,
        "a sensor direction in degrees",
        "every 45° from the heading",
    ),
    closed(
        "robot.sensors[].range",
        0.001,
        100.0,
        "a sensor range in m",
        "robot.range",
    ),
    closed("team.size", 1.0, 64.0, "robots in a team", "1; teams of 4"),
    closed(
        "team.roles",
        1.0,
        64.0,
        "roles of a team",
        "1; 4 co-evolved",
    ),
    closed(
        "noise.trials",
        1.0,
        1000.0,
        "noisy trials of a controller",
        "1; 5 with noise",
    ),
    closed(
        "noise.test_trials",
        1.0,
        1000.0,
        "trials of the tests after a run",
        "10",
    ),
    closed(
        "noise.sensor_gaussian",
        0.0,
        100.0,
        "a standard deviation in m",
        "0; 0.05 with noise",
    ),
    closed(
        "noise.sensor_relative",
        0.0,
        10.0,
        "a standard deviation as a fraction of the reading",
        "0; 0.1 with noise",
    ),
    closed("noise.sensor_uniform", 0.0, 100.0, "a half-width in m", "0"),
    closed(
        "noise.wheel_gaussian",
        0.0,
        100.0,
        "a standard deviation in m/s",
        "0",
    ),
    closed(
        "noise.wheel_relative",
        0.0,
        10.0,
        "a standard deviation as a fraction of the speed",
        "0; 0.1 with noise",
    ),
    closed(
        "noise.table.unit",
        1e-6,
        1000.0,
        "metres per unit of a sample file",
        "0.001 (mm)",
    ),
    closed(
        "task.steps",
        1.0,
        MAX_STEPS,
        "control steps of a start (more are beyond what one machine can run)",
        "1000; 3000 in foraging",
    ),
    amount("task.collision", "-25; -5 in wall following"),
    amount("task.never_left", "-50"),
    amount("task.idle_penalty", "-50"),
    amount("task.stagnation", "-10 in wall following"),
    amount("task.stagnation.penalty", "-50"),
    positive(
        "task.cell",
        1000.0,
        "a cell side in m",
        "half a step at top speed, 0.05",
    ),
    positive("task.resolution", 1000.0, "a coordinate side in m", "0.1"),
    closed(
        "task.distance",
        0.0,
        1000.0,
        "a distance in m",
        "1.0; 3.0 in dispersion",
    ),
    closed("task.clearance", 0.0, 1000.0, "a distance in m", "0.5"),
    closed(
        "task.stagnation_steps",
        1.0,
        MAX_STEPS,
        "control steps without odometry",
        "100",
    ),
    closed(
        "task.idle_steps",
        1.0,
        MAX_STEPS,
        "control steps without moving",
        "100",
    ),
    positive("task.stagnation.seconds", 1000.0, "a window in s", "5"),
    closed(
        "task.stagnation.distance",
        0.0,
        1000.0,
        "an odometry in m",
        "0.01",
    ),
    positive("task.battery", 1e6, "a battery level at the start", "1.0"),
    closed("task.drain", 0.0, 1e6, "a battery drain per step", "0.001"),
    closed(
        "task.food_gain",
        0.0,
        1e6,
        "a battery gain per food source",
        "0.2",
    ),
    closed(
        "grid.steps",
        1.0,
        MAX_STEPS,
        "steps from each start (more are beyond what one machine can run)",
        "100",
    ),
    amount("grid.collision", "-5"),
    amount("grid.off_wall", "-10"),
    amount("grid.idle_penalty", "-100"),
    closed(
        "grid.idle_steps",
        1.0,
        MAX_STEPS,
        "steps without a move",
        "10",
    ),
    closed(
        "evolution.population",
        2.0,
        1_000_000.0,
        "a population (more is beyond what one machine can run)",
        "100 to 1000",
    ),
    closed(
        "evolution.generations",
        1.0,
        10_000_000.0,
        "generations (more are beyond what one machine can run)",
        "100 to 500",
    ),
    closed(
        "evolution.elitism",
        0.0,
        999_999.0,
        "individuals kept unchanged (fewer than the population)",
        "1",
    ),
    amount("evolution.target", "none: every generation runs"),
    amount("evolution.success", "the task's maximum"),
    probability("evolution.rates.mutation.rate", "2 per chromosome"),
    closed(
        "evolution.rates.mutation.per_chromosome",
        0.0,
        1_000_000.0,
        "mutations per chromosome (at most its length)",
        "2",
    ),
    probability("evolution.rates.dc_mutation", "mutation's rate"),
    probability("evolution.rates.inversion", "0"),
    probability("evolution.rates.dc_inversion", "0.1"),
    probability("evolution.rates.is", "0.1"),
    probability("evolution.rates.ris", "0.1"),
    probability("evolution.rates.gene_transposition", "0.1"),
    probability("evolution.rates.one_point", "0.7"),
    probability("evolution.rates.two_point", "0.2"),
    probability("evolution.rates.gene_recombination", "0.1"),
    probability("evolution.rates.constant_mutation", "0.01"),
    probability("evolution.rates.dc_transposition", "0.1"),
    closed(
        "evolution.rates.transposon_lengths[]",
        1.0,
        1_000_000.0,
        "a transposon length (at most the chromosome's)",
        "1, 2, 3",
    ),
    closed(
        "evolution.selection.scaled_roulette.factor",
        1.0,
        1000.0,
        "expected copies of the best",
        "roulette; 1.2 to 2 when scaled",
    ),
    closed(
        "evolution.selection.tournament.absolute",
        1.0,
        1_000_000.0,
        "a tournament size (at most the population)",
        "roulette; 3 in a tournament",
    ),
    positive(
        "evolution.selection.tournament.fraction",
        1.0,
        "a share of the population",
        "roulette; 0.05 in a tournament",
    ),
    closed(
        "gp.max_depth",
        1.0,
        1000.0,
        "a tree depth (a tree has at most algorithm.head nodes)",
        "10",
    ),
    closed(
        "gp.init_depth[]",
        0.0,
        10.0,
        "an initial tree depth (a full tree of depth 10 has up to 4^10 nodes)",
        "2 to 6",
    ),
    probability("gp.crossover", "0.9"),
    probability("gp.function_points", "0.9"),
];

/// The range of `key` (indices written `[]`).
pub fn range(key: &str) -> Option<&'static Range> {
    RANGES.iter().find(|r| r.key == key)
}

impl Range {
    /// Whether `x` is in the range.
    pub fn holds(&self, x: f64) -> bool {
        // an f32 key's value (0.05 is 0.05000000074505806) against the bounds as f32 reads them
        let narrow = x as f32;
        let (x, lo, hi) = if f64::from(narrow) == x {
            let f = |b: f64| f64::from(b as f32);
            (x, f(self.lo), f(self.hi))
        } else {
            (x, self.lo, self.hi)
        };
        let above = if self.open { x > lo } else { x >= lo };
        above && x <= hi
    }

    /// The range as written in a message: `[1, 100000]`, `(0, 1000]`.
    pub fn interval(&self) -> String {
        let (open, lo, hi) = (if self.open { "(" } else { "[" }, self.lo, self.hi);
        format!("{open}{}, {}]", number(lo), number(hi))
    }

    /// The error for `shown`, a value of `key` (the key as given, indices included) out of
    /// the range.
    pub fn refuse(&self, key: &str, shown: &str) -> ConfigError {
        bad(
            key,
            format!(
                "{shown} is out of range for {}; give a value in {} (the study uses {})",
                self.what,
                self.interval(),
                self.study
            ),
        )
    }
}

/// A bound as a message writes it: whole numbers in full (2^63 - 1 for the largest), others
/// as Rust writes them, very small or very large ones with an exponent.
fn number(x: f64) -> String {
    if x >= INT_MAX {
        "2^63 - 1".into()
    } else {
        shown(x)
    }
}

/// A value as a message writes it: an f32 key's value as the config gave it (0.05, not
/// 0.05000000074505806), very small or very large ones with an exponent.
fn shown(x: f64) -> String {
    let short = |a: f64| a != 0.0 && (a.abs() < 0.999_999e-4 || a.abs() >= 1e9);
    let narrow = x as f32;
    if f64::from(narrow) == x && narrow.is_finite() {
        if short(x) {
            format!("{narrow:e}")
        } else {
            format!("{narrow}")
        }
    } else if short(x) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Checks every numeric key of `c` against [`RANGES`]; the error names the first key out of
/// range, its value and the range.
pub fn check_ranges(c: &Config) -> Result<(), ConfigError> {
    // the keys a command-line flag sets can hold more than TOML can: checked exactly first
    for (key, v) in [
        ("runs", c.runs as u64),
        ("seed", c.seed),
        ("evolution.population", c.evolution.population as u64),
        ("evolution.generations", c.evolution.generations as u64),
        ("algorithm.head", c.algorithm.head as u64),
    ] {
        // a network has no head
        let headless = c.algorithm.kind == crate::config::AlgorithmKind::Neural;
        if key == "algorithm.head" && headless {
            continue;
        }
        if let Some(r) = range(key)
            && (v > i64::MAX as u64 || !r.holds(v as f64))
        {
            return Err(r.refuse(key, &v.to_string()));
        }
    }
    let value = toml::Value::try_from(c)
        .map_err(|e| bad("config", format!("cannot be recorded as TOML: {e}")))?;
    walk(&value, "", "")
}

/// The numbers under `value` (at `key`, written `pattern` with its indices as `[]`) checked
/// against their ranges.
fn walk(value: &toml::Value, key: &str, pattern: &str) -> Result<(), ConfigError> {
    let join = |a: &str, b: &str| {
        if a.is_empty() {
            b.to_string()
        } else {
            format!("{a}.{b}")
        }
    };
    let (x, text) = match value {
        toml::Value::Integer(i) => (*i as f64, i.to_string()),
        toml::Value::Float(f) => (*f, shown(*f)),
        toml::Value::Table(t) => {
            return t
                .iter()
                .try_for_each(|(k, v)| walk(v, &join(key, k), &join(pattern, k)));
        }
        toml::Value::Array(a) => {
            return a
                .iter()
                .enumerate()
                .try_for_each(|(i, v)| walk(v, &format!("{key}[{i}]"), &format!("{pattern}[]")));
        }
        _ => return Ok(()),
    };
    match range(pattern) {
        Some(r) if !r.holds(x) => Err(r.refuse(key, &text)),
        _ => Ok(()),
    }
}

/// The ranges as a Markdown table (docs/RELIABILITY.md lists it).
pub fn ranges_table() -> String {
    let mut t = String::from("| key | range | what | the study uses |\n|---|---|---|---|\n");
    for r in RANGES {
        t += &format!(
            "| `{}` | {} | {} | {} |\n",
            r.key,
            r.interval(),
            r.what,
            r.study
        );
    }
    t
}

/// Refuses a task whose lattice of visited cells (one per member of a team of `members`) or
/// scoring mask would hold more than [`MAX_LATTICE_CELLS`], before it is allocated: `task.cell`
/// = 0 indexed out of bounds and 10^-9 m asked for exabytes. The error names the key that
/// sets the side: `task.cell` or `task.resolution` when given, else (the default cell, half a
/// step at top speed) the speed or control step further below the study's, with the least
/// value that fits.
pub fn check_lattice(
    world: &World,
    robot: &RobotParams,
    mode: ControlMode,
    task: &TaskKind,
    members: usize,
) -> Result<(), ConfigError> {
    let Some((key, side)) = lattice_side(task, world, robot, mode) else {
        return Ok(());
    };
    let fits =
        |s: f32| lattice_cells(world.width, world.height, s) * members as f64 <= MAX_LATTICE_CELLS;
    if fits(side) {
        return Ok(());
    }
    // the least side that fits, by bisection (the cells fall as the side grows)
    let (mut lo, mut hi) = (0.0f32, world.width.max(world.height).max(1.0));
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if fits(mid) { hi = mid } else { lo = mid }
    }
    let least = round_up(f64::from(hi));
    let each = lattice_cells(world.width, world.height, side);
    let cells = each * members as f64;
    let team = if members > 1 {
        format!(" ({each:.1e} for each of {members} robots)")
    } else {
        String::new()
    };
    let lay = format!(
        "{cells:.1e} cells over the {} × {} m world{team}, more than the 2^26 (64 MiB) an episode may mark",
        world.width, world.height
    );
    let given = match task {
        TaskKind::ObstacleAvoidance(p) => p.cell,
        TaskKind::Foraging(p) => p.cell,
        _ => Some(side),
    };
    let in_range = |key: &str, least: f64, shown_value: String, why: &str, or: &str| {
        let r = range(key)?;
        (least <= r.hi).then(|| {
            bad(
                key,
                format!(
                    "{shown_value} {why} {lay}; give a value in [{}, {}] (the study uses {}){or}",
                    shown(least),
                    number(r.hi),
                    r.study
                ),
            )
        })
    };
    if given.is_some() || key != "task.cell" {
        let e = in_range(key, least, shown(f64::from(side)), "m cells make", "");
        return Err(e.unwrap_or_else(|| bad(key, format!("{side} m cells make {lay}"))));
    }
    // the default cell: half a step at top speed
    let (speed_key, speed, study_speed) = match mode {
        ControlMode::Actions { speed, .. } => ("control.speed", speed, 2.0),
        _ => ("robot.range", robot.range, 1.5),
    };
    let default = format!(
        "makes the default task.cell (half a step at top speed: 0.5 × {speed} m/s × {} s = {side:.1e} m) lay",
        robot.dt
    );
    let or = ", or set task.cell";
    let by_speed = in_range(
        speed_key,
        round_up(f64::from(hi) / (0.5 * f64::from(robot.dt))),
        shown(f64::from(speed)),
        &default,
        or,
    );
    let by_dt = in_range(
        "robot.dt",
        round_up(f64::from(hi) / (0.5 * f64::from(speed))),
        shown(f64::from(robot.dt)),
        &default,
        or,
    );
    let speed_first = f64::from(speed) / study_speed < f64::from(robot.dt) / 0.05;
    let (first, second) = if speed_first {
        (by_speed, by_dt)
    } else {
        (by_dt, by_speed)
    };
    Err(first.or(second).unwrap_or_else(|| {
        bad(
            "task.cell",
            format!(
                "the default (half a step at top speed: {side:.1e} m) makes {lay}; give a value in [{}, 1000]",
                shown(least)
            ),
        )
    }))
}

/// `x` rounded up to two significant digits (a least value that still fits once written
/// and read back as an f32).
fn round_up(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    let x = x * (1.0 + 1e-6);
    let exponent = x.log10().floor() as i32 - 1;
    let digits = (x / 10f64.powi(exponent)).ceil();
    format!("{digits}e{exponent}").parse().unwrap_or(x)
}

/// Bytes a set of exact positions takes per position (a hash set of u64 at its load factor).
const EXACT_BYTES: f64 = 20.0;

fn cores() -> f64 {
    crate::evolution::cores() as f64
}

fn steps_key(t: &Task) -> &'static str {
    match t {
        Task::Grid(_) => "grid.steps",
        Task::Continuous(..) => "task.steps",
    }
}

fn steps(t: &Task) -> usize {
    match t {
        Task::Grid(w) => w.params().steps,
        Task::Continuous(c) => c.task().steps(),
    }
}

fn starts(t: &Task) -> usize {
    match t {
        Task::Grid(w) => w.room().starts().len(),
        // a team's members and a noisy evaluation's trials each run the steps again
        Task::Continuous(c) => c.starts().len() * c.team().size * c.noise().trials,
    }
}

/// This machine's memory in bytes (8 GiB where it cannot be read).
fn memory() -> f64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| {
            let line = m.lines().find(|l| l.starts_with("MemTotal:"))?;
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map_or(8.0 * (1u64 << 30) as f64, |kb| kb * 1024.0)
}

fn gib(bytes: f64) -> String {
    format!("{:.1} GiB", bytes / (1u64 << 30) as f64)
}

/// Control steps of one run: generations × population × starts × steps (× roles, each of
/// a co-evolved team's roles evaluating a population).
pub fn work_per_run(exp: &Experiment) -> f64 {
    exp.engine.generations as f64
        * exp.engine.population as f64
        * exp.roles() as f64
        * starts(&exp.task) as f64
        * steps(&exp.task) as f64
}

/// What a run costs, in nanoseconds of one core on the machine it was measured on: its
/// control steps ([`work_per_run`]) at what a step of its kind cost over a full `gepbot study`
/// (2 cores, 2026-12-18; `reproduction/study-timings.txt`). Grid steps are cheap and often
/// cached, tree GP's are not, continuous obstacle avoidance and foraging evaluate their whole
/// episodes; rapier's dynamic steps are about 10 times a kinematic one (BENCHMARKS.md).
pub fn cost_per_run(exp: &Experiment) -> f64 {
    let gp = exp.variation.is_some();
    let per_step = match &exp.task {
        Task::Grid(_) if gp => 7.4,
        Task::Grid(_) => 1.2,
        Task::Continuous(c) => c.task().step_cost(gp) * c.physics().step_cost(),
    };
    work_per_run(exp) * per_step
}

/// Checks an experiment against this machine's memory and time, and the limits that depend
/// on the chromosome ([`RANGES`] are checked before it is built).
pub fn check(c: &Config, exp: &Experiment) -> Result<(), ConfigError> {
    let len = exp.genome.len();
    let rates = &exp.engine.rates;
    if let MutationRate::PerChromosome(k) = rates.mutation
        && k > len as f64
    {
        return Err(bad(
            "evolution.rates.mutation",
            format!(
                "{k} mutations per chromosome, but a chromosome has {len} positions; give at most {len} (the study: 2)"
            ),
        ));
    }
    if let Some(&t) = rates.transposon_lengths.iter().find(|&&t| t > len) {
        return Err(bad(
            "evolution.rates.transposon_lengths",
            format!("{t} is longer than the chromosome ({len} positions); Ferreira uses 1, 2, 3"),
        ));
    }
    // chromosomes of parents and offspring, their phenotypes, and the records read back
    let pop = exp.engine.population as f64;
    let gens = exp.engine.generations as f64;
    let working = pop * len as f64 * 64.0;
    let records = c.runs as f64 * gens * (800.0 + 16.0 * len as f64);
    let limit = memory() / 2.0;
    if working.max(records) > limit {
        let (what, key) = if working > records {
            ("population × chromosome length", "evolution.population")
        } else {
            ("runs × generations of records", "runs")
        };
        return Err(bad(
            key,
            format!(
                "{what} needs about {}, more than half of this machine's memory ({}); lower it (or algorithm.head)",
                gib(working.max(records)),
                gib(2.0 * limit)
            ),
        ));
    }
    // the run file is read back whole: it must stay within what the readers accept
    let max_file = gep_runfile::files::MAX_RUN_FILE as f64;
    if records > max_file {
        return Err(bad(
            "runs",
            format!(
                "runs × generations of records make a run file of about {}, more than the {} a run file may have; lower it or evolution.generations",
                gib(records),
                gib(max_file)
            ),
        ));
    }
    // exact coordinates: every position of an episode is remembered, by each member, on each
    // core at once
    if let Task::Continuous(t) = &exp.task {
        let exact = t.task().remembers_positions();
        let bytes = EXACT_BYTES * (steps(&exp.task) + 1) as f64 * t.team().size as f64 * cores();
        if exact && bytes > limit {
            return Err(bad(
                "task.steps",
                format!(
                    "exact coordinates remember every position of an episode: {} steps × {} robot(s) × {} core(s) need about {}, more than half of this machine's memory ({}); lower it or team.size, or give coordinates = \"cells\"",
                    steps(&exp.task),
                    t.team().size,
                    cores(),
                    gib(bytes),
                    gib(2.0 * limit)
                ),
            ));
        }
    }
    let per_run = work_per_run(exp);
    if per_run > MAX_RUN_STEPS {
        return Err(bad(
            steps_key(&exp.task),
            format!(
                "one run would simulate {per_run:.1e} control steps (generations × population × starts × steps), more than {MAX_RUN_STEPS:.0e} (weeks on one machine); lower it or evolution.generations / evolution.population"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;
    use std::path::{Path, PathBuf};

    use super::*;
    use crate::config::apply_sets;
    use crate::resolve::resolve;

    fn configs() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs")
    }

    /// Each shipped config's text, and variants that give the optional and alternative keys
    /// no shipped config gives.
    fn texts() -> Vec<String> {
        let mut texts: Vec<String> = std::fs::read_dir(configs())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .map(|p| std::fs::read_to_string(p).unwrap())
            .collect();
        let read = |name: &str| std::fs::read_to_string(configs().join(name)).unwrap();
        for (base, sets) in [
            (
                "oa-ug.toml",
                &[
                    "task.cell=0.05",
                    "robot.top_speed=3.0",
                    "evolution.target=10.0",
                    "evolution.success=10.0",
                    "evolution.rates.dc_mutation=0.1",
                    "evolution.selection={scaled_roulette={factor=2.0}}",
                    "team.roles=1",
                ][..],
            ),
            (
                "oa-ug.toml",
                &["evolution.selection={tournament={fraction=0.05}}"][..],
            ),
            (
                "team-dispersion.toml",
                &["evolution.rates.mutation={per_chromosome=2.0}"][..],
            ),
        ] {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            texts.push(apply_sets(&read(base), &sets).unwrap());
        }
        texts
    }

    /// The numeric keys under `v`, indices written `[]`.
    fn numeric_keys(v: &toml::Value, key: &str, out: &mut BTreeSet<String>) {
        let join = |k: &str| {
            if key.is_empty() {
                k.to_string()
            } else {
                format!("{key}.{k}")
            }
        };
        match v {
            toml::Value::Integer(_) | toml::Value::Float(_) => {
                out.insert(key.to_string());
            }
            toml::Value::Table(t) => t.iter().for_each(|(k, v)| numeric_keys(v, &join(k), out)),
            toml::Value::Array(a) => a
                .iter()
                .for_each(|v| numeric_keys(v, &format!("{key}[]"), out)),
            _ => {}
        }
    }

    /// Every numeric key a config records has a range, and every range is of a key some
    /// config gives (no range is of a misspelt key).
    #[test]
    fn every_numeric_key_has_a_range() {
        let mut seen = BTreeSet::new();
        for text in texts() {
            let c = Config::parse(&text).unwrap();
            numeric_keys(&toml::Value::try_from(&c).unwrap(), "", &mut seen);
        }
        let missing: Vec<&String> = seen.iter().filter(|k| range(k).is_none()).collect();
        assert!(
            missing.is_empty(),
            "numeric keys without a range: {missing:?}"
        );
        let unseen: Vec<&str> = RANGES
            .iter()
            .map(|r| r.key)
            .filter(|k| !seen.contains(*k))
            .collect();
        assert!(
            unseen.is_empty(),
            "ranges of keys no config gives: {unseen:?}"
        );
        let keys: BTreeSet<&str> = RANGES.iter().map(|r| r.key).collect();
        assert_eq!(keys.len(), RANGES.len(), "one range per key");
    }

    /// Every shipped config, its variants and every default are within the ranges.
    #[test]
    fn shipped_configs_and_defaults_are_in_range() {
        for text in texts() {
            let c = Config::parse(&text).unwrap();
            check_ranges(&c).unwrap_or_else(|e| panic!("{e}\n{text}"));
        }
        for path in std::fs::read_dir(configs()).unwrap() {
            let path = path.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let c = Config::load(&path).unwrap();
                resolve(&c, &configs()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            }
        }
        let defaults = toml::Value::try_from(RobotParams::default()).unwrap();
        walk(&defaults, "robot", "robot").unwrap();
        for p in [
            gep_sim::continuous::Preset::EPuck,
            gep_sim::continuous::Preset::Khepera,
        ] {
            let robot = toml::Value::try_from(p.robot()).unwrap();
            walk(&robot, "robot", "robot").unwrap();
        }
    }

    #[test]
    fn a_value_out_of_range_names_its_key_value_and_range() {
        let oa = std::fs::read_to_string(configs().join("oa-ug.toml")).unwrap();
        let error = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            let c = Config::parse(&apply_sets(&oa, &sets).unwrap()).unwrap();
            check_ranges(&c).unwrap_err().to_string()
        };
        assert_eq!(
            error(&["robot.dt=1e-9"]),
            "key `robot.dt`: 1e-9 is out of range for a control step in s; give a value in [0.0001, 1] (the study uses 0.05)"
        );
        assert_eq!(
            error(&["task.cell=0"]),
            "key `task.cell`: 0 is out of range for a cell side in m; give a value in (0, 1000] (the study uses half a step at top speed, 0.05)"
        );
        assert!(
            error(&["evolution.rates.transposon_lengths=[1, 0]"])
                .starts_with("key `evolution.rates.transposon_lengths[1]`: 0 is out of range")
        );
        // the bounds are met as the f32 key holds them
        for ok in [
            "robot.dt=0.0001",
            "robot.dt=1",
            "control.speed=0.001",
            "robot.radius=10",
        ] {
            let c = Config::parse(&apply_sets(&oa, &[ok.to_string()]).unwrap()).unwrap();
            assert!(check_ranges(&c).is_ok(), "{ok}");
        }
        // a flag's value beyond what TOML holds
        let mut c = Config::parse(&oa).unwrap();
        c.seed = u64::MAX;
        let e = check_ranges(&c).unwrap_err().to_string();
        assert!(
            e.starts_with("key `seed`: 18446744073709551615 is out of range"),
            "{e}"
        );
        assert!(e.contains("[0, 2^63 - 1]"), "{e}");
    }

    /// The lattice a cell side lays over the world is refused by the key that sets it, with
    /// the least value that fits, before it is allocated.
    #[test]
    fn a_lattice_beyond_memory_names_the_key_that_sets_its_side() {
        let forage = std::fs::read_to_string(configs().join("forage.toml")).unwrap();
        let error = |sets: &[&str]| {
            let mut all = vec!["task.coordinates=\"cells\"".to_string()];
            all.extend(sets.iter().map(|s| s.to_string()));
            let c = Config::parse(&apply_sets(&forage, &all).unwrap()).unwrap();
            match resolve(&c, &configs()) {
                Ok(_) => String::new(),
                Err(e) => e.to_string(),
            }
        };
        let e = error(&["task.cell=1e-9"]);
        assert!(
            e.starts_with("key `task.cell`: 1e-9 m cells make 2.3e20 cells"),
            "{e}"
        );
        assert!(e.contains("give a value in [0.0019, 1000]"), "{e}");
        assert_eq!(error(&["task.cell=0.0019"]), "", "the least value fits");
        let e = error(&["robot.dt=0.0001"]);
        assert!(
            e.starts_with("key `robot.dt`: 0.0001 makes the default task.cell"),
            "{e}"
        );
        assert!(e.contains("give a value in [0.0019, 1]"), "{e}");
        assert_eq!(error(&["robot.dt=0.0019"]), "");
        let e = error(&["control.speed=0.001"]);
        assert!(e.starts_with("key `control.speed`: 0.001 makes"), "{e}");
        assert!(e.ends_with(", or set task.cell"), "{e}");
        // a team marks one lattice per member
        let team = std::fs::read_to_string(configs().join("team-forage.toml")).unwrap();
        let sets = [
            "task.coordinates=\"cells\"".to_string(),
            "task.cell=0.003".into(),
        ];
        let c = Config::parse(&apply_sets(&team, &sets).unwrap()).unwrap();
        let e = resolve(&c, &configs()).err().unwrap().to_string();
        assert!(e.contains("for each of 4 robots"), "{e}");
    }

    /// docs/RELIABILITY.md lists the ranges of this table.
    #[test]
    fn the_ranges_table_in_the_docs_is_current() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/RELIABILITY.md");
        let doc = std::fs::read_to_string(&path).unwrap();
        let (open, close) = ("<!-- ranges -->\n", "<!-- /ranges -->");
        let a = doc.find(open).expect("the ranges table's start marker") + open.len();
        let b = doc.find(close).expect("the ranges table's end marker");
        if std::env::var("GEPBOT_BLESS").is_ok() {
            let text = format!("{}{}{}", &doc[..a], ranges_table(), &doc[b..]);
            std::fs::write(&path, text).unwrap();
            return;
        }
        assert_eq!(
            doc[a..b],
            ranges_table(),
            "docs/RELIABILITY.md's ranges are stale: run `GEPBOT_BLESS=1 cargo test -p gep-cli --lib limits`"
        );
    }
}
