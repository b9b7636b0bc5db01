//! Evolution of an experiment's runs into one run file: every generation, each run's final
//! population, its best controller's replay and a summary, the runs side by side on the
//! threads, resumable, stopped cleanly by a signal. `evolve` and `study` both run through it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use anyhow::{Context, anyhow, bail};
use gep_core::{Engine, GenerationRecord, SharedBehaviours, rng::derive_seed};
use gep_sim::continuous::NoiseKey;

use crate::config::Config;
use crate::experiment::{Experiment, SAMPLE_TABLE_MEDIA_TYPE, Task};
use crate::output;
use crate::resolve::resolve_file;
pub use crate::run_end::Observer;
use crate::run_end::{RunEnd, write_summary};
use crate::signals::Outcome;
use crate::signals::Stop;
use crate::simulate::{replay, write_scene};
use crate::slots::SlotUser;
use gep_runfile::files::{self, RunOutput};
use gep_runfile::topics::{RunTopic, run_prefix};
use gep_runfile::{
    ConfigMessage, Forward, PopulationMessage, RunData, RunFile, RunWriter, Sink, SinkOp,
    SummaryMessage, Time,
};

/// The seed of run `k` of an experiment with base seed `seed`.
pub fn run_seed(seed: u64, k: usize) -> u64 {
    derive_seed(seed, &[k as u64])
}

/// Wall-clock seconds since the Unix epoch, or `SOURCE_DATE_EPOCH` when set (reproducible
/// files: the same config and seed give the same bytes).
fn now() -> u64 {
    if let Some(t) = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|v| v.trim().parse().ok())
    {
        return t;
    }
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// Shard `index` of `count`: the runs k with k mod count = index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, from 0.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = anyhow::Error;

    /// Parses `i/n`.
    fn from_str(text: &str) -> anyhow::Result<Self> {
        let parse = || -> Option<(usize, usize)> {
            let (i, n) = text.split_once('/')?;
            Some((i.trim().parse().ok()?, n.trim().parse().ok()?))
        };
        match parse() {
            Some((index, count)) if count > 0 && index < count => Ok(Shard { index, count }),
            _ => bail!("--shard {text}: write i/n with 0 <= i < n, e.g. --shard 0/4"),
        }
    }
}

/// What to evolve: a config and what the command line changes of it (`gepbot evolve`'s
/// flags, or a study's run set).
#[derive(Clone, Debug, Default)]
pub struct EvolveRequest {
    /// The experiment's TOML file (none: the config recorded in the `resume` file).
    pub config: Option<PathBuf>,
    /// Runs (overrides `runs`).
    pub runs: Option<usize>,
    /// Base seed (overrides `seed`).
    pub seed: Option<u64>,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Generations (overrides `evolution.generations`).
    pub generations: Option<usize>,
    /// Population size (overrides `evolution.population`).
    pub population: Option<usize>,
    /// Head length (overrides `algorithm.head`).
    pub head: Option<usize>,
    /// Training world (overrides `world.name`).
    pub world: Option<String>,
    /// Only the runs of this shard.
    pub shard: Option<Shard>,
    /// The run file to continue.
    pub resume: Option<PathBuf>,
    /// Config keys set (`KEY=VALUE`).
    pub sets: Vec<String>,
    /// The run file (default `runs/<config stem>.mcap`).
    pub out: Option<PathBuf>,
    /// Replace an existing output.
    pub force: bool,
    /// No progress bar or per-run lines.
    pub quiet: bool,
    /// Serve the run live to Foxglove on this address (`HOST:PORT`).
    pub live: Option<String>,
    /// On a stop, print the `gepbot evolve` line that continues the run (the command line's
    /// words; Python says it in its own).
    pub continue_hint: bool,
}

/// The config keys the flags set, with the flag as typed (for error messages).
fn flags(a: &EvolveRequest) -> Vec<(&'static str, String)> {
    let mut f = Vec::new();
    let mut add = |key, flag: &str, v: Option<String>| {
        if let Some(v) = v {
            f.push((key, format!("{flag} {v}")));
        }
    };
    add("runs", "--runs", a.runs.map(|v| v.to_string()));
    add(
        "evolution.generations",
        "--generations",
        a.generations.map(|v| v.to_string()),
    );
    add(
        "evolution.population",
        "--population",
        a.population.map(|v| v.to_string()),
    );
    add("algorithm.head", "--head", a.head.map(|v| v.to_string()));
    add("world.name", "--world", a.world.clone());
    f
}

/// Applies the command-line overrides to the config.
fn apply_overrides(c: &mut Config, a: &EvolveRequest) -> anyhow::Result<()> {
    if let Some(r) = a.runs {
        c.runs = r;
    }
    if let Some(s) = a.seed {
        c.seed = s;
    }
    if let Some(g) = a.generations {
        c.evolution.generations = g;
    }
    if let Some(p) = a.population {
        c.evolution.population = p;
    }
    if let Some(h) = a.head {
        c.algorithm.head = h;
    }
    if let Some(w) = &a.world {
        c.set_world(w).map_err(|e| anyhow!(e))?;
    }
    Ok(())
}

/// The output the user asked for; else the target of the partial file resumed
/// (`x.partial.mcap` → `x.mcap`); else `runs/<config stem>.mcap`.
fn target(a: &EvolveRequest) -> anyhow::Result<PathBuf> {
    if let Some(out) = &a.out {
        return Ok(out.clone());
    }
    if let Some(t) = a.resume.as_deref().and_then(files::target_of_partial) {
        return Ok(t);
    }
    match (&a.config, &a.resume) {
        (Some(c), _) => {
            let stem = c
                .file_stem()
                .map_or("run".into(), |s| s.to_string_lossy().into_owned());
            Ok(PathBuf::from("runs").join(format!("{stem}.mcap")))
        }
        (None, Some(r)) => bail!(
            "--resume {}: not named as a partial file (NAME.partial.mcap), so its output is unknown; add --out FILE",
            r.display()
        ),
        (None, None) => bail!("give --config FILE, or --resume FILE to continue a run file"),
    }
}

/// The file the config is read from: `--config`, else the run file resumed (its recorded
/// config).
fn config_file(a: &EvolveRequest) -> anyhow::Result<&Path> {
    a.config
        .as_deref()
        .or(a.resume.as_deref())
        .context("give --config FILE, or --resume FILE to continue a run file")
}

/// The config of the request before its flags: `--config`'s file with `--set` applied, or
/// the config recorded in the run file resumed (with `--set` applied).
fn base_config(a: &EvolveRequest) -> anyhow::Result<Config> {
    let (Some(resume), None) = (&a.resume, &a.config) else {
        return Config::load_with(config_file(a)?, &a.sets);
    };
    let header = RunFile::read_config(resume)?;
    let text = if a.sets.is_empty() {
        header.config
    } else {
        crate::config::apply_sets(&header.config, &a.sets)
            .map_err(|e| anyhow!("{}: {e}", resume.display()))?
    };
    Config::parse(&text).map_err(|e| {
        anyhow!(
            "--resume {}: the recorded config does not parse: {e}",
            resume.display()
        )
    })
}

/// The experiment's name: the config's `name`, else its file's stem, else (resumed from the
/// file alone) the name the file records.
fn experiment_name(a: &EvolveRequest, config: &Config, recorded: Option<&ConfigMessage>) -> String {
    match (&a.config, recorded) {
        (Some(c), _) => config.display_name(c),
        (None, Some(h)) => config.name.clone().unwrap_or_else(|| h.name.clone()),
        (None, None) => config.display_name(config_file(a).unwrap_or(Path::new("run"))),
    }
}

/// The header of the file a request resumes from alone (no `--config`): the name and runs it
/// records.
fn recorded_header(a: &EvolveRequest) -> anyhow::Result<Option<ConfigMessage>> {
    match (&a.config, &a.resume) {
        (None, Some(r)) => Ok(Some(RunFile::read_config(r)?)),
        _ => Ok(None),
    }
}

/// The runs of this request: its shard's, or (resumed from the file alone) the runs the file
/// records, which a later `--runs` may extend.
fn planned_runs(
    a: &EvolveRequest,
    config: &Config,
    exp: &Experiment,
    recorded: Option<&ConfigMessage>,
) -> anyhow::Result<Vec<usize>> {
    let shard = match (a.shard, recorded, &a.resume) {
        (None, Some(h), Some(r)) => recorded_shard(r, h, config, exp)?,
        (s, _, _) => s.unwrap_or(Shard { index: 0, count: 1 }),
    };
    let Shard { index, count } = shard;
    let runs: Vec<usize> = (0..config.runs).filter(|k| k % count == index).collect();
    if runs.is_empty() {
        bail!(
            "--shard {index}/{count}: the experiment has {} run(s), so this shard has none; use at most {} shards",
            config.runs,
            config.runs
        );
    }
    Ok(runs)
}

/// The shard whose runs the file `r` (its header) records (0/1 for a whole run set).
fn recorded_shard(
    r: &Path,
    header: &ConfigMessage,
    config: &Config,
    exp: &Experiment,
) -> anyhow::Result<Shard> {
    let roles = exp.roles().max(1);
    let mut recorded: Vec<usize> = header.seeds.iter().map(|(k, _)| k / roles).collect();
    recorded.dedup();
    let old_runs = recorded.iter().max().map_or(0, |m| m + 1);
    (1..=config.runs.max(old_runs))
        .flat_map(|count| (0..count).map(move |index| Shard { index, count }))
        .find(|s| {
            let of: Vec<usize> = (0..old_runs).filter(|k| k % s.count == s.index).collect();
            of == recorded
        })
        .with_context(|| {
            format!(
                "--resume {}: its runs are not a shard of the experiment; give --shard i/n",
                r.display()
            )
        })
}

/// The config a run with these flags records (overrides applied, world files absolute) and
/// the experiment it resolves to.
pub fn planned(a: &EvolveRequest) -> anyhow::Result<(Config, Experiment)> {
    let file = config_file(a)?;
    let mut config = base_config(a)?;
    apply_overrides(&mut config, a)?;
    let mut exp = resolve_file(&config, file, &flags(a))?;
    let base = file.parent().unwrap_or(Path::new("."));
    // the recorded config must resolve from anywhere: world files become absolute paths
    if let Some(f) = &config.world.file {
        config.world.file =
            Some(std::fs::canonicalize(base.join(f)).unwrap_or_else(|_| base.join(f)));
    }
    if let Some(t) = config.noise.as_mut().and_then(|n| n.table.as_mut()) {
        t.wall = absolute(base, &t.wall);
        t.cylinder = t.cylinder.as_deref().map(|f| absolute(base, f));
    }
    // ... and so do the names the tables are recorded under
    for t in &mut exp.sample_tables {
        t.given = absolute(base, &t.given);
    }
    Ok((config, exp))
}

/// `f` relative to `base` as an absolute path (as it is when it cannot be resolved).
fn absolute(base: &Path, f: &str) -> String {
    let p = std::fs::canonicalize(base.join(f)).unwrap_or_else(|_| base.join(f));
    p.to_string_lossy().into_owned()
}

/// Memory for the behaviours the runs of one `evolve` share (bytes): a behaviour one run has
/// computed is read by the others instead of computed again.
const SHARED_BEHAVIOURS: usize = 64 << 20;

/// Worker threads `--threads` may ask for per core of this machine. Results do not depend on
/// the number of threads; beyond the cores, more only cost: each runs a run side by side with
/// its population in memory, and they take turns on the cores (1000 threads made a 0.1 s run
/// take 6.9 s). Four per core leave room for cores the system under-reports (a CPU quota,
/// simultaneous multithreading).
pub const THREADS_PER_CORE: usize = 4;

/// This machine's cores, as the operating system grants them to this process (1 where it
/// cannot tell).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// The most threads `--threads` may ask for on this machine, and what that is in words.
pub fn max_threads() -> (usize, String) {
    (
        THREADS_PER_CORE * cores(),
        format!("{THREADS_PER_CORE} per core of this machine"),
    )
}

/// Refuses `--threads t` unless 1 ≤ t ≤ `max`; `per` says what `max` is (in the error).
pub fn check_threads(t: usize, max: usize, per: &str) -> anyhow::Result<()> {
    if t == 0 {
        bail!("--threads 0: give at least 1 thread");
    }
    if t > max {
        bail!(
            "--threads {t}: give at most {per} ({max}); results do not depend on the number of threads, and more threads than cores only slow the runs down"
        );
    }
    Ok(())
}

/// Sets the worker threads of the process (`--threads`, at most [`THREADS_PER_CORE`] per
/// core; default: all cores).
pub fn thread_pool(threads: Option<usize>) -> anyhow::Result<()> {
    if let Some(t) = threads {
        let (max, per) = max_threads();
        check_threads(t, max, &per)?;
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .context("cannot set up the thread pool")?;
    }
    Ok(())
}

/// Evolves the runs `a` asks for into its run file; with `slots`, each run computes only
/// while it holds one of them (shared with other run sets in this process).
pub fn evolve(a: EvolveRequest, slots: Option<&SlotUser<'_>>) -> anyhow::Result<Outcome> {
    match a.live.clone() {
        Some(addr) => {
            let live = crate::live::Live::start(&addr, "gepbot evolve", a.quiet)?;
            evolve_observed(a, slots, Some((&live, "")), None)
        }
        None => evolve_observed(a, slots, None, None),
    }
}

/// What a run shares and who watches it: the behaviours shared between runs, the live view
/// (with its topic prefix) and the observer of its generations.
type RunHooks<'a> = (
    Option<&'a Arc<SharedBehaviours>>,
    Option<(&'a crate::live::Live, &'a str)>,
    Option<Observer<'a>>,
);

/// As [`evolve`], every message also handed to `live` under its topic prefix (the study's run
/// set) with the current best controller's episode played there, and `observe` called with
/// each generation of each run as it ends.
pub fn evolve_observed(
    a: EvolveRequest,
    slots: Option<&SlotUser<'_>>,
    live: Option<(&crate::live::Live, &str)>,
    observe: Option<Observer<'_>>,
) -> anyhow::Result<Outcome> {
    let (config, exp) = planned(&a)?;
    thread_pool(a.threads)?;
    let recorded = recorded_header(&a)?;
    let runs = planned_runs(&a, &config, &exp, recorded.as_ref())?;
    let name = experiment_name(&a, &config, recorded.as_ref());
    let mut inputs: Vec<&Path> = a.config.iter().map(PathBuf::as_path).collect();
    inputs.extend(config.world.file.as_deref());
    inputs.extend(exp.sample_tables.iter().map(|t| t.path.as_path()));
    let out = Arc::new(RunOutput::plan(
        &target(&a)?,
        &inputs,
        a.resume.as_deref(),
        a.force,
    )?);
    let header = ConfigMessage {
        timestamp: Time::default(),
        config: config.to_toml(),
        name: name.clone(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        seeds: recorded_seeds(&exp, &runs, config.seed),
        started_unix: now(),
    };
    // a partial file killed before its first record holds nothing to continue: the runs
    // start from their seeds, as a fresh start would
    let resume = a.resume.as_deref().filter(|f| {
        let empty = gep_runfile::holds_nothing(f);
        if empty && !a.quiet {
            eprintln!(
                "gepbot: {}: holds no complete record; every run starts from its seed",
                output::terminal_path(f)
            );
        }
        !empty
    });
    let prior = resume
        .map(|f| resumable(f, &config, &header.seeds, &a))
        .transpose()?;
    if let (Some(f), Some(p)) = (resume, &prior) {
        check_recorded_runs(f, p, &runs, &a, exp.roles())?;
    }
    let stop = Stop::install()?;
    // a resumed file is seen under the partial name once it holds every record of the one it
    // continues: until then a kill leaves that one as it was
    let publish_after = match resume {
        Some(f) => recorded_messages(f)?,
        None => BTreeMap::new(),
    };
    let mut writer = RunWriter::create_run(out.clone(), &header, publish_after)?;
    // the sample tables beside the config: the run file alone replays the runs
    for t in &exp.sample_tables {
        writer.attach_file(&t.given, SAMPLE_TABLE_MEDIA_TYPE, t.text.as_bytes())?;
    }
    let pb = output::Progress::new((runs.len() * exp.engine.generations) as u64, a.quiet);
    let started = Instant::now();
    let mut lines = Vec::new();
    let plan = RunBatch {
        exp: &exp,
        runs: &runs,
        seed: config.seed,
        prior: prior.as_ref(),
        pb: &pb,
        stop: &stop,
        quiet: a.quiet,
        slots,
        shared: matches!(exp.task, Task::Continuous(..))
            .then(|| Arc::new(SharedBehaviours::new(SHARED_BEHAVIOURS))),
        live,
        observe,
    };
    let workers = rayon::current_num_threads().min(runs.len());
    let done = if workers > 1 {
        plan.side_by_side(workers, &mut writer, &mut lines)
    } else {
        plan.one_by_one(&mut writer, &mut lines)
    };
    done.map_err(|e| kept(e, writer.generations(), lines.len(), &a, &out))?;
    pb.finish();
    let generations = writer.generations();
    writer
        .finish(now(), stop.requested())
        .map_err(|e| kept(e, generations, lines.len(), &a, &out))?;
    if stop.requested() {
        if a.continue_hint {
            let (file, line) = continue_line(&a, &out);
            eprintln!(
                "gepbot: {}: stopped; {} holds every finished generation; continue with: {line}",
                stop.name(),
                output::terminal_path(&file),
            );
        }
        return Ok(Outcome::Interrupted(stop.exit_code()));
    }
    out.complete()?;
    if !a.quiet {
        println!(
            "{}: {} run(s) in {:.1} s → {}",
            output::terminal(&name),
            lines.len(),
            started.elapsed().as_secs_f64(),
            output::terminal_path(&out.target)
        );
    }
    Ok(Outcome::Done)
}

/// The runs a file of these runs records, with their seeds: each run's, or each role's of
/// each co-evolved team-run.
fn recorded_seeds(exp: &Experiment, runs: &[usize], seed: u64) -> Vec<(usize, u64)> {
    let roles = exp.roles();
    runs.iter()
        .flat_map(|&k| match roles {
            1 => vec![(k, run_seed(seed, k))],
            _ => crate::coevolve::role_seeds(k, run_seed(seed, k), roles),
        })
        .collect()
}

/// The runs of one `evolve` and what they share.
struct RunBatch<'a> {
    exp: &'a Experiment,
    runs: &'a [usize],
    seed: u64,
    /// The run file resumed, read with its messages verbatim.
    prior: Option<&'a RunFile>,
    pb: &'a output::Progress,
    stop: &'a Stop,
    quiet: bool,
    slots: Option<&'a SlotUser<'a>>,
    /// The behaviours the runs have computed, shared between them (continuous worlds, whose
    /// evaluations are long enough to gain from it).
    shared: Option<Arc<SharedBehaviours>>,
    /// The live view and the prefix of its topics (`--live`).
    live: Option<(&'a crate::live::Live, &'a str)>,
    /// Sees each generation as it ends.
    observe: Option<Observer<'a>>,
}

/// What a run computed beside others sends to the thread that writes the file.
enum Event {
    /// Something written to the run's sink.
    Op(SinkOp),
    /// The run ended.
    Done(anyhow::Result<SummaryMessage>),
}

impl RunBatch<'_> {
    /// Runs the `i`-th run of the plan into `sink`.
    fn evolve(&self, i: usize, sink: &mut impl Sink) -> anyhow::Result<SummaryMessage> {
        let k = self.runs[i];
        let prior_run = self.prior.and_then(|p| p.runs.iter().find(|r| r.run == k));
        let seed = run_seed(self.seed, k);
        if let Some(team) = &self.exp.coevolved() {
            return self.evolve_team(team, (k, seed), sink);
        }
        let progress = (self.pb, self.stop);
        if let Some(spec) = &self.exp.neural {
            let run = (k, seed);
            let (exp, observe) = (self.exp, self.observe);
            return match self.live {
                None => crate::neural::run::evolve_one(
                    exp,
                    spec,
                    sink,
                    run,
                    progress,
                    prior_run,
                    (None, observe),
                ),
                Some((live, prefix)) => {
                    let mut tee = crate::live::LiveTee {
                        inner: sink,
                        live,
                        prefix,
                    };
                    crate::neural::run::evolve_one(
                        exp,
                        spec,
                        &mut tee,
                        run,
                        progress,
                        prior_run,
                        (Some((live, prefix)), observe),
                    )
                }
            };
        }
        let Some((live, prefix)) = self.live else {
            return evolve_one(
                self.exp,
                sink,
                (k, seed),
                progress,
                prior_run,
                (self.shared.as_ref(), None, self.observe),
            );
        };
        let mut tee = crate::live::LiveTee {
            inner: sink,
            live,
            prefix,
        };
        evolve_one(
            self.exp,
            &mut tee,
            (k, seed),
            progress,
            prior_run,
            (self.shared.as_ref(), Some((live, prefix)), self.observe),
        )
    }

    /// Evolves co-evolved team-run `k` into `sink` (and the live view's topics).
    fn evolve_team(
        &self,
        team: &crate::experiment::TeamTask,
        (k, seed): (usize, u64),
        sink: &mut impl Sink,
    ) -> anyhow::Result<SummaryMessage> {
        match self.live {
            None => crate::coevolve::TeamRun {
                exp: self.exp,
                team,
                sink,
                pb: self.pb,
                stop: self.stop,
            }
            .evolve((k, seed), self.prior),
            Some((live, prefix)) => crate::coevolve::TeamRun {
                exp: self.exp,
                team,
                sink: &mut crate::live::LiveTee {
                    inner: sink,
                    live,
                    prefix,
                },
                pb: self.pb,
                stop: self.stop,
            }
            .evolve((k, seed), self.prior),
        }
    }

    /// Notes a finished run's line; whether the run was interrupted.
    fn finished(&self, summary: &SummaryMessage, lines: &mut Vec<String>) -> bool {
        let line = match self.exp.roles() {
            1 => output::run_line(summary, self.exp.task.success()),
            _ => output::team_line(summary, self.exp.task.success()),
        };
        if !self.quiet {
            self.pb.bar_println(&line);
        }
        lines.push(line);
        summary.interrupted
    }

    /// The runs one after the other, each evaluating its populations on every thread.
    fn one_by_one(&self, writer: &mut RunWriter, lines: &mut Vec<String>) -> anyhow::Result<()> {
        for i in 0..self.runs.len() {
            let held = self.slots.map(SlotUser::hold);
            let summary = self.evolve(i, writer)?;
            drop(held);
            if self.finished(&summary, lines) {
                break;
            }
        }
        Ok(())
    }

    /// `workers` runs at a time, each on one thread; the file receives the oldest run's
    /// messages as they come and the others' once the runs before them are written, so it
    /// holds the same bytes as [`RunBatch::one_by_one`] would write.
    fn side_by_side(
        &self,
        workers: usize,
        writer: &mut RunWriter,
        lines: &mut Vec<String>,
    ) -> anyhow::Result<()> {
        let next = AtomicUsize::new(0);
        let abort = AtomicBool::new(false);
        let (tx, rx) = mpsc::channel::<(usize, Event)>();
        std::thread::scope(|s| {
            for _ in 0..workers {
                let tx = tx.clone();
                let (next, abort) = (&next, &abort);
                s.spawn(move || self.worker(next, abort, tx));
            }
            drop(tx);
            let written = self.write_in_order(rx, writer, lines);
            if written.is_err() {
                abort.store(true, Ordering::Relaxed);
            }
            written
        })
    }

    /// Takes the next run not yet started until none is left (or a stop or failure).
    fn worker(&self, next: &AtomicUsize, abort: &AtomicBool, tx: mpsc::Sender<(usize, Event)>) {
        let one = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
            Ok(pool) => pool,
            Err(e) => {
                let _ = tx.send((usize::MAX, Event::Done(Err(e.into()))));
                return;
            }
        };
        one.install(|| {
            while !abort.load(Ordering::Relaxed) && !self.stop.requested() {
                let held = self.slots.map(SlotUser::hold);
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= self.runs.len() || self.stop.requested() {
                    break;
                }
                let mut sink = Forward(|op| {
                    tx.send((i, Event::Op(op)))
                        .map_err(|_| anyhow!("the run file's writer stopped"))
                });
                let result = self.evolve(i, &mut sink);
                drop(held);
                let failed = result.is_err();
                if tx.send((i, Event::Done(result))).is_err() || failed {
                    break;
                }
            }
        });
    }

    /// Writes the runs' events in run order; ends when every worker has ended.
    fn write_in_order(
        &self,
        rx: mpsc::Receiver<(usize, Event)>,
        writer: &mut RunWriter,
        lines: &mut Vec<String>,
    ) -> anyhow::Result<()> {
        let mut waiting: BTreeMap<usize, Vec<Event>> = BTreeMap::new();
        let mut at = 0;
        for (i, event) in rx {
            if i == usize::MAX {
                // a worker that could not start
                if let Event::Done(Err(e)) = event {
                    return Err(e);
                }
                continue;
            }
            if i != at {
                waiting.entry(i).or_default().push(event);
                continue;
            }
            let mut done = self.write(event, writer, lines)?;
            while done {
                at += 1;
                done = false;
                for event in waiting.remove(&at).unwrap_or_default() {
                    done = self.write(event, writer, lines)?;
                }
            }
        }
        Ok(())
    }

    /// Writes one event; whether it ended its run.
    fn write(
        &self,
        event: Event,
        writer: &mut RunWriter,
        lines: &mut Vec<String>,
    ) -> anyhow::Result<bool> {
        match event {
            Event::Op(op) => op.apply(writer).map(|_| false),
            Event::Done(summary) => {
                self.finished(&summary?, lines);
                Ok(true)
            }
        }
    }
}

/// The file that holds the run's results after it stopped, and the one command that
/// continues it: the partial file once this run's file is seen under it, else the file it
/// resumed (which it had not caught up with yet).
fn continue_line(a: &EvolveRequest, out: &RunOutput) -> (PathBuf, String) {
    let file = match (&a.resume, out.published()) {
        (Some(r), false) => r.clone(),
        _ => out.partial.clone(),
    };
    let derived = files::target_of_partial(&file)
        .is_some_and(|t| files::resolved_name(&t) == files::resolved_name(&out.target));
    let mut line = format!("gepbot evolve --resume {}", output::shell_path(&file));
    if !derived {
        line.push_str(&format!(" --out {}", output::shell_path(&out.target)));
    }
    if a.force {
        // the target it replaces is still there
        line.push_str(" --force");
    }
    (file, line)
}

/// Adds to a failure what the partial file keeps and how to continue it.
fn kept(
    e: anyhow::Error,
    generations: usize,
    runs: usize,
    a: &EvolveRequest,
    out: &RunOutput,
) -> anyhow::Error {
    let (file, line) = continue_line(a, out);
    let (runs, generations) = if out.published() {
        (runs, generations)
    } else {
        // what this run wrote was not seen yet: the file it resumed is as it was
        let f = RunFile::read(&file).ok();
        let finished = f
            .as_ref()
            .map_or(0, |f| f.runs.iter().filter(|r| r.summary.is_some()).count());
        let gens = f
            .as_ref()
            .map_or(0, |f| f.runs.iter().map(|r| r.generations.len()).sum());
        (finished, gens)
    };
    let p = output::shell_path(&file);
    e.context(format!(
        "{} keeps {runs} finished run(s) and {generations} generation(s); `gepbot repair {p}` makes it a finished file, `{line}` continues it",
        output::terminal_path(&file),
    ))
}

/// Refuses a resume whose runs leave out a run the file records (fewer `--runs`, another
/// `--shard`): its results would be dropped.
fn check_recorded_runs(
    path: &Path,
    prior: &RunFile,
    runs: &[usize],
    a: &EvolveRequest,
    roles: usize,
) -> anyhow::Result<()> {
    let roles = roles.max(1);
    let Some(k) = (prior.config.seeds.iter())
        .map(|(r, _)| r / roles)
        .find(|k| !runs.contains(k))
    else {
        return Ok(());
    };
    let why = match (a.shard, a.runs) {
        (Some(s), _) => format!("--shard {}/{}", s.index, s.count),
        (None, Some(n)) => format!("--runs {n}"),
        (None, None) => "the config's runs".to_string(),
    };
    bail!(
        "--resume {}: the file records run {k}, which {why} leaves out; leave out --runs and --shard to continue the recorded runs (`gepbot evolve --resume {}`)",
        path.display(),
        output::shell_path(path)
    )
}

/// The value of the dotted `key` of `config` as TOML text (`nothing` where it is not set).
fn key_text(config: &Config, key: &str) -> String {
    let mut v = toml::Value::try_from(config).ok();
    for part in key.split('.') {
        v = v.and_then(|v| v.get(part).cloned());
    }
    v.map_or("nothing".into(), |v| {
        output::terminal(&v.to_string()).into_owned()
    })
}

/// The complete messages of the run file `path` under each topic root (each run's).
fn recorded_messages(path: &Path) -> anyhow::Result<BTreeMap<String, usize>> {
    let buf = gep_runfile::read_run_file(path)?;
    let mut n = BTreeMap::new();
    gep_runfile::each_message(&buf, |m| {
        *n.entry(gep_runfile::topic_root(m.topic).to_string())
            .or_default() += 1;
        Ok(())
    })
    .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    Ok(n)
}

/// The run file to resume from, checked against the config: the same experiment, and the
/// same seeds. Only `runs` and `evolution.generations` may grow, and only when their flag
/// asks for it (`--runs`, `--generations`); any other difference is refused naming its key.
fn resumable(
    path: &Path,
    config: &Config,
    seeds: &[(usize, u64)],
    a: &EvolveRequest,
) -> anyhow::Result<RunFile> {
    let file = RunFile::read_verbatim(path)?;
    let mut old = Config::parse(&file.config.config).map_err(|e| {
        anyhow!(
            "--resume {}: the recorded config does not parse: {e}",
            path.display()
        )
    })?;
    // what their flags ask for (a run holding more generations is refused below)
    if a.generations.is_some() {
        old.evolution.generations = config.evolution.generations;
    }
    if a.runs.is_some() {
        old.runs = config.runs;
    }
    if let Some(key) = old.first_difference(config) {
        let (was, now) = (key_text(&old, &key), key_text(config, &key));
        let source = match &a.config {
            Some(c) => format!("{} gives {now}", output::terminal_path(c)),
            None => format!("the flags give {now}"),
        };
        bail!(
            "--resume {}: `{key}` differs: the file records {was}, {source}; leave out --config and the flags to continue the recorded experiment (`gepbot evolve --resume {}`){}",
            path.display(),
            output::shell_path(path),
            match key.as_str() {
                "runs" => ", or give --runs to add runs",
                "evolution.generations" => ", or give --generations to go on longer",
                _ => "",
            }
        );
    }
    let want = config.evolution.generations;
    if let Some(r) = file.runs.iter().find(|r| r.generations.len() > want) {
        bail!(
            "--resume {}: run {} already holds {} generations, more than the {want} asked for; give --generations {} or more",
            path.display(),
            r.run,
            r.generations.len(),
            r.generations.len()
        );
    }
    for r in &file.runs {
        if let Some(&(_, s)) = seeds.iter().find(|(k, _)| *k == r.run)
            && s != r.seed
        {
            bail!(
                "--resume {}: run {} has seed {}, this config gives {s}",
                path.display(),
                r.run,
                r.seed
            );
        }
    }
    Ok(file)
}

/// Evolves run `k` with its seed into the writer, continuing `prior` if given.
fn evolve_one(
    exp: &Experiment,
    writer: &mut impl Sink,
    (k, seed): (usize, u64),
    (pb, stop): (&output::Progress, &Stop),
    prior: Option<&RunData>,
    (shared, live, observe): RunHooks<'_>,
) -> anyhow::Result<SummaryMessage> {
    let mut builder = Engine::builder(
        exp.genome.clone(),
        exp.task.clone(),
        exp.engine.clone(),
        seed,
    );
    if let Some(v) = &exp.variation {
        builder = builder.variation(v.clone());
    }
    if let Some(s) = shared {
        builder = builder.shared_behaviours(s.clone());
    }
    let success = exp.task.success();
    let mut last: Option<GenerationRecord> = None;
    let mut first_success = None;
    let mut engine = match prior.and_then(|r| r.population.as_ref().map(|p| (r, p))) {
        Some((run, pop)) => {
            // copy the recorded generations byte for byte, then go on from the recorded
            // population
            for (_, m) in run.verbatim.iter().filter(|(g, _)| *g <= pop.generation) {
                writer.raw(&m.topic, &m.schema, m.log_time, m.data.clone())?;
            }
            for g in run
                .generations
                .iter()
                .take_while(|g| g.generation <= pop.generation)
            {
                if first_success.is_none() && g.best >= success {
                    first_success = Some((g.generation, g.evaluations));
                }
                pb.skip(1);
            }
            writer.flush()?;
            let mut e = builder
                .resume_from(pop.generation, pop.chromosomes.clone())
                .build()?;
            last = e.step();
            // the re-evaluation of the recorded generation is not counted twice
            let recorded = run
                .generations
                .iter()
                .find(|g| g.generation == pop.generation);
            if let (Some(g), Some(l)) = (recorded, last.as_mut()) {
                e.set_computed(g.computed);
                l.computed = g.computed;
            }
            e
        }
        None => builder.build()?,
    };
    let tick = Instant::now();
    let mut shown = f64::NEG_INFINITY;
    while let Some(r) = engine.step() {
        writer.generation(k, seed, &r)?;
        if let Some(f) = observe {
            f(k, &r);
        }
        // the live view plays the best controller's episode again whenever the best improves
        // (and to a client that has just connected)
        if let Some((l, prefix)) = live
            && crate::live::improves(l, &mut shown, r.best)
        {
            let best = engine.express(&r.best_chromosome);
            let key = NoiseKey {
                seed,
                generation: r.generation as u64,
            };
            let best = gep_sim::network::Controller::Program(&best);
            l.show_best(&format!("{prefix}{}", run_prefix(k)), &exp.task, best, key)?;
        }
        if first_success.is_none() && r.best >= success {
            first_success = Some((r.generation, r.evaluations));
        }
        let rate = r.evaluations as f64 / tick.elapsed().as_secs_f64().max(1e-9);
        pb.generation(k, r.generation, r.best, rate);
        last = Some(r);
        if stop.requested() {
            break;
        }
    }
    if let Some((l, prefix)) = live {
        // the run's last scene is in the file's records; its loop ends with the run
        l.forget(&format!("{prefix}{}", run_prefix(k)));
    }
    let last = last.ok_or_else(|| anyhow!("run {k} produced no generation"))?;
    let t = Time::from_secs(last.generation as f64);
    let sizes = engine
        .population()
        .iter()
        .map(|c| engine.express(c).size())
        .collect();
    writer.record(
        &RunTopic::Population.of(k),
        t.nanos(),
        &PopulationMessage {
            timestamp: t,
            run: k,
            generation: last.generation,
            chromosomes: engine.population().to_vec(),
            fitness: engine.fitness().to_vec(),
            sizes,
        },
    )?;
    let best = engine.express(&last.best_chromosome);
    let key = NoiseKey {
        seed,
        generation: last.generation as u64,
    };
    let r = replay(&exp.task, &best, key);
    // the replay has its own time base: it starts REPLAY_GAP s after the last generation
    let start = exp.engine.generations as f64 + crate::simulate::REPLAY_GAP;
    write_scene(writer, &run_prefix(k), &exp.task, &r, 1000, start)?;
    let tests = exp
        .tests
        .iter()
        .map(|t| (t.world_name(), t.fitness(&best)))
        .collect();
    let end = RunEnd {
        first_success,
        tests,
        gene_use: r.gene_use.clone(),
        interrupted: stop.requested(),
    };
    write_summary(writer, (k, seed), &last, end)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_bounded_by_the_cores() {
        let (max, per) = max_threads();
        assert_eq!(max, THREADS_PER_CORE * cores());
        assert!(check_threads(1, max, &per).is_ok());
        assert!(check_threads(max, max, &per).is_ok());
        let e = check_threads(max + 1, max, &per).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!(
                "--threads {}: give at most 4 per core of this machine ({max})",
                max + 1
            )),
            "{e}"
        );
        let e = check_threads(0, max, &per).unwrap_err().to_string();
        assert_eq!(e, "--threads 0: give at least 1 thread");
    }
}
