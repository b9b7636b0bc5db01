//! Running the study's run sets on this machine: finished files are skipped, partial ones
//! resumed, files of another config or version refused; progress for the whole study.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use anyhow::{Context, anyhow, bail};

use super::plan::{RunSet, StudyExperiment};
use crate::config::Config;
use crate::evolution;
use crate::experiment::Experiment;
use crate::signals::Outcome;
use crate::slots::Slots;
use gep_runfile::RunFile;
use gep_runfile::files::partial_path;

/// What exists of a run set's file.
#[derive(Debug)]
pub enum State {
    /// Complete: the finished file, or every shard of a Slurm run.
    Done(Vec<PathBuf>),
    /// A partial file of a stopped run, to resume.
    Partial(PathBuf),
    /// Nothing yet.
    Missing,
}

/// The finished file of a run set under `runs`.
fn target(runs: &Path, set: &RunSet) -> PathBuf {
    runs.join(format!("{}.mcap", set.name))
}

/// The file of shard `i` of `n` of a run set (a Slurm task's output).
pub fn shard_file(runs: &Path, set: &RunSet, i: usize, n: usize) -> PathBuf {
    runs.join(format!("{}.shard-{i}-of-{n}.mcap", set.name))
}

/// The shard files of a run set present under `runs`, with their count n, if any.
fn shards(runs: &Path, set: &RunSet) -> anyhow::Result<Option<(usize, Vec<PathBuf>)>> {
    let prefix = format!("{}.shard-", set.name);
    let mut found: Vec<(usize, usize, PathBuf)> = Vec::new();
    let Ok(entries) = std::fs::read_dir(runs) else {
        return Ok(None);
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name
            .strip_prefix(&prefix)
            .and_then(|r| r.strip_suffix(".mcap"))
        else {
            continue;
        };
        if let Some((i, n)) = rest.split_once("-of-")
            && let (Ok(i), Ok(n)) = (i.parse(), n.parse())
        {
            found.push((i, n, e.path()));
        }
    }
    let Some(&(_, n, _)) = found.first() else {
        return Ok(None);
    };
    found.sort();
    let complete = found.len() == n && found.iter().enumerate().all(|(k, f)| f.0 == k && f.1 == n);
    if !complete {
        bail!(
            "{}: shards of {} are incomplete ({} of {n}); finish the Slurm array (sbatch {}) or remove them",
            runs.display(),
            set.name,
            found.len(),
            crate::output::shell_path(&runs.parent().unwrap_or(runs).join("study.sbatch"))
        );
    }
    Ok(Some((n, found.into_iter().map(|f| f.2).collect())))
}

/// Claims a finished run set's names for a moment (each file, its partial name, and the set's
/// timing file), so that the lock files of a writer killed between its last rename and its
/// exit go (a name another process holds is left to it).
fn sweep_claims(finished: &[PathBuf], timing: PathBuf) {
    let partials = finished.iter().map(|f| partial_path(f));
    for name in finished.iter().cloned().chain(partials).chain([timing]) {
        drop(gep_runfile::files::OutputLock::acquire(&name));
    }
}

/// What exists of `set` under `runs`, each file checked against the config it must hold.
fn state(runs: &Path, set: &RunSet, config: &Config) -> anyhow::Result<State> {
    let t = target(runs, set);
    let timing = super::timing::path(runs, &set.name);
    if t.exists() {
        check_recorded(&t, config)?;
        sweep_claims(std::slice::from_ref(&t), timing);
        return Ok(State::Done(vec![t]));
    }
    if let Some((_, files)) = shards(runs, set)? {
        for f in &files {
            check_recorded(f, config)?;
        }
        sweep_claims(&files, timing);
        return Ok(State::Done(files));
    }
    let p = partial_path(&t);
    if p.exists() {
        if gep_runfile::holds_nothing(&p) {
            // killed while the file was being created: not one complete record to keep
            std::fs::remove_file(&p).with_context(|| {
                format!("{}: cannot remove the empty partial file", p.display())
            })?;
            return Ok(State::Missing);
        }
        check_recorded(&p, config)?;
        return Ok(State::Partial(p));
    }
    Ok(State::Missing)
}

/// A run set of the plan, the config its file must hold, the experiment that config resolves
/// to, and what exists of the file.
pub struct Found<'p> {
    /// The run set.
    pub set: &'p RunSet,
    /// The config `gepbot evolve` records for it.
    pub config: Config,
    /// What that config resolves to.
    pub exp: Experiment,
    /// What exists of its file (checked against `config`).
    pub state: State,
}

/// What exists of every run set under `runs`, each file checked before any work starts.
pub fn survey<'p>(
    sets: &[&'p RunSet],
    runs: &Path,
    configs: &Path,
) -> anyhow::Result<Vec<Found<'p>>> {
    sets.iter()
        .map(|&set| {
            let (config, exp) =
                evolution::planned(&set.evolve_request(configs, target(runs, set)))?;
            let state = state(runs, set, &config)?;
            Ok(Found {
                set,
                config,
                exp,
                state,
            })
        })
        .collect()
}

/// Refuses a file made with another config or another version of gepbot (reading only its
/// header).
fn check_recorded(path: &Path, config: &Config) -> anyhow::Result<()> {
    let header = RunFile::read_config(path)?;
    let version = env!("CARGO_PKG_VERSION");
    if header.version != version {
        bail!(
            "{}: made by gepbot {}, this is {version}; move it away (or use another --out) to rerun it",
            path.display(),
            header.version
        );
    }
    if header.config != config.to_toml() {
        let key = Config::parse(&header.config)
            .ok()
            .and_then(|old| old.first_difference(config))
            .unwrap_or_else(|| "the config".into());
        bail!(
            "{}: made with another config than the study's ({key} differs); move it away (or use another --out) to rerun it",
            path.display()
        );
    }
    Ok(())
}

/// The share of the study's wall time spent on one experiment's own run sets (its runs'
/// compute time over the cores, since run sets run side by side).
pub struct Timing {
    /// The experiment's id.
    pub id: &'static str,
    /// Run sets run (not skipped) and their runs.
    pub sets: usize,
    /// Runs run.
    pub runs: usize,
    /// Seconds.
    pub seconds: f64,
}

/// A run set still to run, with its planned work.
struct Pending<'a> {
    set: &'a RunSet,
    resume: Option<PathBuf>,
    /// The runs its partial file holds finished (what this study does not time).
    finished_before: usize,
    /// Its planned cost: control steps (runs × generations × population × starts × steps),
    /// each weighted by what a step of its kind costs ([`crate::limits::cost_per_run`]).
    work: f64,
}

/// How a run set's `evolve` ended.
enum SetDone {
    /// Finished: its wall time, and its share of the study's wall time (the time its runs
    /// held a compute slot, over the number of slots).
    Finished { seconds: f64, share: f64 },
    /// A signal stopped it; the exit code.
    Interrupted(u8),
}

/// Runs the `pending` sets, `threads` of them side by side sharing `threads` compute slots
/// (so the next sets' runs fill the cores the last runs of a set leave idle); `done` hears
/// of each set as it ends, in the order they end. No set starts after a stop or a failure.
fn run_side_by_side(
    pending: &[Pending<'_>],
    (threads, live): (usize, Option<&crate::live::Live>),
    configs: &Path,
    runs: &Path,
    mut done: impl FnMut(usize, SetDone) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let stop = crate::signals::Stop::install()?;
    let slots = Slots::new(threads);
    let next = AtomicUsize::new(0);
    let abort = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<(usize, anyhow::Result<SetDone>)>();
    std::thread::scope(|s| {
        for _ in 0..threads.min(pending.len()) {
            let tx = tx.clone();
            let (slots, next, abort, stop) = (&slots, &next, &abort, &stop);
            s.spawn(move || {
                while !abort.load(Ordering::Relaxed) && !stop.requested() {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(p) = pending.get(k) else { break };
                    let mut request = p.set.evolve_request(configs, target(runs, p.set));
                    request.resume = p.resume.clone();
                    let user = slots.user();
                    let t0 = Instant::now();
                    let prefix = format!("/{}", p.set.name);
                    let live = live.map(|l| (l, prefix.as_str()));
                    let outcome = evolution::evolve_observed(request, Some(&user), live, None).map(
                        |o| match o {
                            Outcome::Done => SetDone::Finished {
                                seconds: t0.elapsed().as_secs_f64(),
                                share: user.seconds() / threads as f64,
                            },
                            Outcome::Interrupted(code) => SetDone::Interrupted(code),
                        },
                    );
                    let failed = outcome.is_err();
                    if tx.send((k, outcome)).is_err() || failed {
                        abort.store(true, Ordering::Relaxed);
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut first_error = None;
        for (k, outcome) in rx {
            let heard = outcome.and_then(|o| done(k, o));
            if let Err(e) = heard {
                abort.store(true, Ordering::Relaxed);
                first_error.get_or_insert(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    })
}

/// The study's time left: the planned cost of the run sets not finished at the seconds per
/// unit of cost the finished sets took, over the `threads` sets that run side by side.
pub fn time_left(left_cost: f64, done_cost: f64, done_seconds: f64, threads: usize) -> f64 {
    left_cost.max(0.0) * done_seconds / done_cost.max(f64::MIN_POSITIVE) / threads.max(1) as f64
}

/// `12 min 5 s`, `3.2 s`.
pub fn duration(s: f64) -> String {
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!("{} min {} s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!(
            "{} h {} min",
            (s / 3600.0) as u64,
            ((s % 3600.0) / 60.0) as u64
        )
    }
}

/// The runs a partial file holds finished (0 when it cannot be read: its resume says why).
fn finished_runs(partial: &Path) -> usize {
    RunFile::read(partial).map_or(0, |f| {
        (f.runs.iter())
            .filter(|r| r.summary.as_ref().is_some_and(|s| !s.interrupted))
            .count()
    })
}

/// Runs every run set the experiments need that is not finished under `runs`, side by side on
/// the process's threads; the timings per experiment and the wall time of the whole, or the
/// exit code when a signal stopped it.
pub fn run_all(
    sets: &[&RunSet],
    exps: &[StudyExperiment],
    runs: &Path,
    configs: &Path,
    quiet: bool,
    live: Option<&crate::live::Live>,
) -> anyhow::Result<Result<(Vec<Timing>, f64), u8>> {
    let mut pending = Vec::new();
    for f in survey(sets, runs, configs)? {
        let resume = match f.state {
            State::Done(_) => continue,
            State::Partial(p) => Some(p),
            State::Missing => None,
        };
        let work = f.set.runs as f64 * crate::limits::cost_per_run(&f.exp);
        let finished_before = resume.as_deref().map_or(0, finished_runs);
        pending.push(Pending {
            set: f.set,
            resume,
            finished_before,
            work,
        });
    }
    let total: f64 = pending.iter().map(|p| p.work).sum();
    let all_runs: usize = pending.iter().map(|p| p.set.runs).sum();
    if !quiet {
        eprintln!(
            "study: {} of {} run set(s) to run ({} runs); {} finished",
            pending.len(),
            sets.len(),
            all_runs,
            sets.len() - pending.len()
        );
    }
    let started = Instant::now();
    let mut timings: Vec<Timing> = exps
        .iter()
        .map(|e| Timing {
            id: e.id,
            sets: 0,
            runs: 0,
            seconds: 0.0,
        })
        .collect();
    let (mut done_work, mut done_seconds, mut done_runs) = (0.0, 0.0, 0);
    let threads = rayon::current_num_threads();
    let mut finished_sets = vec![false; pending.len()];
    let mut stopped = None;
    let each = run_side_by_side(&pending, (threads, live), configs, runs, |k, done| {
        let p = &pending[k];
        let (secs, share) = match done {
            SetDone::Interrupted(code) => {
                stopped.get_or_insert(code);
                return Ok(());
            }
            SetDone::Finished { seconds, share } => (seconds, share),
        };
        finished_sets[k] = true;
        super::timing::record(
            runs,
            &p.set.name,
            &super::timing::SetTiming {
                runs: p.set.runs - p.finished_before,
                core_seconds: share * threads as f64,
                threads,
                resumed: p.resume.is_some(),
            },
        );
        done_work += p.work;
        done_seconds += secs;
        done_runs += p.set.runs;
        let owner = exps
            .iter()
            .position(|e| e.owns.contains(&p.set.name))
            .or_else(|| exps.iter().position(|e| e.rows.contains(&p.set.name)))
            .ok_or_else(|| anyhow!("{}: no experiment reports it", p.set.name))?;
        let t = &mut timings[owner];
        t.sets += 1;
        t.runs += p.set.runs;
        t.seconds += share;
        if quiet {
            return Ok(());
        }
        let elapsed = started.elapsed().as_secs_f64();
        let left = time_left(total - done_work, done_work, done_seconds, threads);
        eprintln!(
            "study: [{}/{} run sets, {done_runs}/{all_runs} runs] {}: {} runs in {}; {} elapsed, about {} left",
            finished_sets.iter().filter(|&&f| f).count(),
            pending.len(),
            p.set.name,
            p.set.runs,
            duration(secs),
            duration(elapsed),
            duration(left)
        );
        let finished = |e: &StudyExperiment| {
            e.owns.iter().all(|n| {
                pending
                    .iter()
                    .zip(&finished_sets)
                    .all(|(q, &f)| f || q.set.name != *n)
            })
        };
        if exps[owner].owns.contains(&p.set.name) && finished(&exps[owner]) {
            let done = exps.iter().filter(|e| finished(e)).count();
            eprintln!(
                "study: experiment {} done ({}/{} experiments): {} run sets in {}",
                exps[owner].id,
                done,
                exps.len(),
                t.sets,
                duration(t.seconds)
            );
        }
        Ok(())
    });
    each?;
    if let Some(code) = stopped {
        eprintln!("study: stopped; the same command continues where it stopped");
        return Ok(Err(code));
    }
    Ok(Ok((timings, started.elapsed().as_secs_f64())))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What writers killed after a set finished leave (the run file's locks, and a timing
    /// record's lock and hidden file) goes when the set is surveyed; the files stay.
    #[test]
    fn a_finished_sets_sweep_removes_what_killed_writers_left() {
        let dir = std::env::temp_dir().join(format!("gepbot-sweep-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let finished = dir.join("x.mcap");
        let timing = super::super::timing::path(&dir, "x");
        std::fs::write(&finished, "run").unwrap();
        std::fs::write(&timing, "runs = 1").unwrap();
        let left = [
            ".x.mcap.lock",
            ".x.partial.mcap.lock",
            ".x.timing.toml.lock",
            ".x.timing.toml.Ab12Cd.tmp",
        ]
        .map(|n| dir.join(n));
        for f in &left {
            std::fs::write(f, "").unwrap();
        }
        sweep_claims(std::slice::from_ref(&finished), timing.clone());
        for f in &left {
            assert!(!f.exists(), "{} left", f.display());
        }
        assert!(finished.exists() && timing.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Each run set's wall time and the study's elapsed time when it finished, in the order
    /// they finished, from a full `gepbot study` on 2 threads (18 min 10 s in all).
    const TIMINGS: &str = include_str!("study-timings.txt");
    const WALL: f64 = 1090.0;

    /// Replays the full study's completions through the estimate: from the first finished
    /// set on, the time left it prints is within a factor of 2 of the time that was left
    /// (the estimate from planned steps alone said 2 h 6 min at the first set, 7 times over).
    #[test]
    fn the_time_left_is_within_twice_the_truth_from_the_first_run_set() {
        let configs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let plan = super::super::plan::plan(&configs, 1.0).unwrap();
        // the study's own run sets: those of the experiments beyond it came after the timings
        let beyond: Vec<&String> = plan
            .experiments
            .iter()
            .filter(|e| e.beyond)
            .flat_map(|e| &e.owns)
            .collect();
        let sets: Vec<&RunSet> = plan
            .sets
            .iter()
            .filter(|s| !beyond.contains(&&s.name))
            .collect();
        let found = survey(&sets, std::path::Path::new("/nonexistent"), &configs).unwrap();
        let cost = |name: &str| {
            let f = found.iter().find(|f| f.set.name == name).unwrap();
            f.set.runs as f64 * crate::limits::cost_per_run(&f.exp)
        };
        let steps = |name: &str| {
            let f = found.iter().find(|f| f.set.name == name).unwrap();
            f.set.runs as f64 * crate::limits::work_per_run(&f.exp)
        };
        let total: f64 = found.iter().map(|f| cost(&f.set.name)).sum();
        let total_steps: f64 = found.iter().map(|f| steps(&f.set.name)).sum();
        let (mut done, mut seconds, mut done_steps) = (0.0, 0.0, 0.0);
        let (mut seen, mut checked) = (0, 0);
        let mut worst_before: f64 = 1.0;
        for line in TIMINGS.lines().filter(|l| !l.starts_with('#')) {
            let w: Vec<&str> = line.split_whitespace().collect();
            let (name, secs, elapsed) = (
                w[0],
                w[1].parse::<f64>().unwrap(),
                w[2].parse::<f64>().unwrap(),
            );
            done += cost(name);
            done_steps += steps(name);
            seconds += secs;
            seen += 1;
            let truth = WALL - elapsed;
            if truth < 60.0 {
                continue;
            }
            let left = time_left(total - done, done, seconds, 2);
            assert!(
                (0.5..=2.0).contains(&(left / truth)),
                "after {name} at {elapsed} s: {left:.0} s left estimated, {truth:.0} s true"
            );
            // the estimate from planned steps and elapsed time only
            let before = elapsed * (total_steps - done_steps) / done_steps;
            worst_before = worst_before.max(before / truth).max(truth / before);
            checked += 1;
        }
        assert_eq!(
            seen,
            found.len(),
            "every run set of the study is in the timings"
        );
        assert!(checked > 80, "{checked} estimates checked");
        assert!(
            worst_before > 5.0,
            "the earlier estimate was off by {worst_before:.1}x"
        );
    }
}
