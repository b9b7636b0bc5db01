//! What one machine can do: every size key has a sane range, and the memory and work of an
//! experiment are estimated before any work starts, so that an impossible config gets a
//! one-line error instead of an allocation failure or a run that never ends.

use gep_core::MutationRate;

use crate::config::{Config, ConfigError, bad};
use crate::experiment::{Experiment, Task};

/// Control steps one process can be asked for in one run (about 12 days at 10^7 steps/s).
pub const MAX_RUN_STEPS: f64 = 1e13;

/// The sane range of each size key: (key, value, largest, what the study uses).
fn ranges(c: &Config, exp: &Experiment) -> [(&'static str, usize, usize, &'static str); 4] {
    [
        ("runs", c.runs, 100_000, "20 to 50"),
        (
            "evolution.population",
            exp.engine.population,
            1_000_000,
            "100 to 1000",
        ),
        (
            "evolution.generations",
            exp.engine.generations,
            10_000_000,
            "100 to 500",
        ),
        (
            steps_key(&exp.task),
            steps(&exp.task),
            10_000_000,
            "100 to 3000",
        ),
    ]
}

/// The largest head length and gene count (checked before a genome is built).
pub const MAX_HEAD: usize = 1000;
/// See [`MAX_HEAD`].
pub const MAX_GENES: usize = 100;

fn steps_key(t: &Task) -> &'static str {
    match t {
        Task::Grid(_) => "grid.steps",
        Task::Continuous(..) => "task.steps",
    }
}

fn steps(t: &Task) -> usize {
    match t {
        Task::Grid(w) => w.params().steps,
        Task::Continuous(c, _) => c.task().steps(),
    }
}

fn starts(t: &Task) -> usize {
    match t {
        Task::Grid(w) => w.room().starts().len(),
        // a team's members and a noisy evaluation's trials each run the steps again
        Task::Continuous(c, _) => c.starts().len() * c.team().size * c.noise().trials,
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
    use gep_sim::continuous::TaskKind;
    let gp = exp.variation.is_some();
    let per_step = match &exp.task {
        Task::Grid(_) if gp => 7.4,
        Task::Grid(_) => 1.2,
        Task::Continuous(c, physics) => {
            let kinematic = match c.task() {
                TaskKind::ObstacleAvoidance(_) if gp => 60.0,
                TaskKind::ObstacleAvoidance(_) => 5.0,
                TaskKind::WallFollowing(_) => 1.3,
                TaskKind::Foraging(_) => 23.0,
                TaskKind::Dispersion(_) => 23.0,
            };
            match physics {
                crate::config::Physics::Kinematic => kinematic,
                crate::config::Physics::Dynamic => 10.0 * kinematic,
            }
        }
    };
    work_per_run(exp) * per_step
}

/// Checks an experiment against the ranges and this machine's memory and time.
pub fn check(c: &Config, exp: &Experiment) -> Result<(), ConfigError> {
    if steps(&exp.task) == 0 {
        return Err(bad(
            steps_key(&exp.task),
            "must be at least 1 (the study's 100 in the grid, 1000 in continuous worlds)",
        ));
    }
    for (key, v, max, study) in ranges(c, exp) {
        if v > max {
            return Err(bad(
                key,
                format!(
                    "{v} is beyond what one machine can run; give at most {max} (the study uses {study})"
                ),
            ));
        }
    }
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
