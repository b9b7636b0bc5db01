//! `gepbot evolve`: runs an experiment's seeds, recording every generation, each run's final
//! population, its best controller's replay and a summary in one MCAP file.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use anyhow::{Context, anyhow, bail};
use gep_core::{Engine, GenerationRecord, rng::derive_seed};

use super::Outcome;
use crate::cli::EvolveArgs;
use crate::config::Config;
use crate::experiment::{Experiment, resolve};
use crate::output;
use crate::record::{
    ConfigMessage, PopulationMessage, RunData, RunFile, RunWriter, SummaryMessage, Time,
};
use crate::simulate::{replay, write_scene};

/// The seed of run `k` of an experiment with base seed `seed`.
pub fn run_seed(seed: u64, k: usize) -> u64 {
    derive_seed(seed, &[k as u64])
}

fn now() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs())
}

/// Parses `i/n`.
fn shard(text: &str) -> anyhow::Result<(usize, usize)> {
    let parse = || -> Option<(usize, usize)> {
        let (i, n) = text.split_once('/')?;
        Some((i.trim().parse().ok()?, n.trim().parse().ok()?))
    };
    match parse() {
        Some((i, n)) if n > 0 && i < n => Ok((i, n)),
        _ => bail!("--shard {text}: write i/n with 0 <= i < n, e.g. --shard 0/4"),
    }
}

/// Applies the command-line overrides to the config.
fn apply_overrides(c: &mut Config, a: &EvolveArgs) {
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
        c.set_world(w);
    }
}

/// Runs the command.
pub fn run(a: EvolveArgs) -> anyhow::Result<Outcome> {
    let mut config = Config::load_with(&a.config, &a.sets)?;
    apply_overrides(&mut config, &a);
    let base = a.config.parent().unwrap_or(Path::new("."));
    let exp = resolve(&config, base).map_err(|e| anyhow!("{}: {e}", a.config.display()))?;
    // the recorded config must resolve from anywhere: world files become absolute paths
    if let Some(f) = &config.world.file {
        config.world.file =
            Some(std::fs::canonicalize(base.join(f)).unwrap_or_else(|_| base.join(f)));
    }
    if let Some(t) = a.threads {
        if t == 0 {
            bail!("--threads 0: give at least 1 thread");
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .context("cannot set up the thread pool")?;
    }
    let (shard_i, shard_n) = a.shard.as_deref().map(shard).transpose()?.unwrap_or((0, 1));
    let runs: Vec<usize> = (0..config.runs)
        .filter(|k| k % shard_n == shard_i)
        .collect();
    let name = config.display_name(&a.config);
    let out = a.out.clone().unwrap_or_else(|| {
        let stem = a
            .config
            .file_stem()
            .map_or("run".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from("runs").join(format!("{stem}.mcap"))
    });
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        // a second handler cannot be installed in one process; evolve runs once per process
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let header = ConfigMessage {
        timestamp: Time::default(),
        config: config.to_toml(),
        name: name.clone(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        seeds: runs
            .iter()
            .map(|&k| (k, run_seed(config.seed, k)))
            .collect(),
        started_unix: now(),
    };
    let prior = a
        .resume
        .as_ref()
        .map(|f| resumable(f, &config, &header.seeds))
        .transpose()?;
    let mut writer = RunWriter::create(&out, &header)?;
    let pb = output::progress((runs.len() * exp.engine.generations) as u64, a.quiet);
    let started = Instant::now();
    let mut stopped = false;
    let mut lines = Vec::new();
    for &k in &runs {
        let summary = evolve_one(
            &exp,
            &mut writer,
            k,
            run_seed(config.seed, k),
            &pb,
            &interrupted,
            prior
                .as_ref()
                .and_then(|p| p.runs.iter().find(|r| r.run == k)),
        )?;
        stopped = summary.interrupted;
        lines.push(output::run_line(&summary, exp.task.success()));
        if stopped {
            break;
        }
    }
    pb.finish_and_clear();
    writer.finish(now(), stopped)?;
    if !a.quiet {
        for l in &lines {
            println!("{l}");
        }
        println!(
            "{name}: {} run(s) in {:.1} s → {}",
            lines.len(),
            started.elapsed().as_secs_f64(),
            out.display()
        );
    }
    if stopped {
        eprintln!(
            "gepbot: interrupted; {} holds every finished generation",
            out.display()
        );
        return Ok(Outcome::Interrupted);
    }
    Ok(Outcome::Done)
}

/// The run file to resume from, checked against the config: the same experiment (only
/// `evolution.generations` may grow) and the same seeds.
fn resumable(path: &Path, config: &Config, seeds: &[(usize, u64)]) -> anyhow::Result<RunFile> {
    let file = RunFile::read(path)?;
    let mut old = Config::parse(&file.config.config).map_err(|e| {
        anyhow!(
            "--resume {}: the recorded config does not parse: {e}",
            path.display()
        )
    })?;
    old.evolution.generations = config.evolution.generations;
    old.runs = config.runs;
    if old.to_toml() != config.to_toml() {
        bail!(
            "--resume {}: the file holds another experiment (only runs and evolution.generations may differ)",
            path.display()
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

fn evolve_one(
    exp: &Experiment,
    writer: &mut RunWriter,
    k: usize,
    seed: u64,
    pb: &indicatif::ProgressBar,
    interrupted: &AtomicBool,
    prior: Option<&RunData>,
) -> anyhow::Result<SummaryMessage> {
    let success = exp.task.success();
    let mut last: Option<GenerationRecord> = None;
    let mut first_success = None;
    let mut engine = match prior.and_then(|r| r.population.as_ref().map(|p| (r, p))) {
        Some((run, pop)) => {
            // copy the recorded generations, then go on from the recorded population
            for (g, b) in run
                .generations
                .iter()
                .zip(&run.best)
                .take_while(|(g, _)| g.generation <= pop.generation)
            {
                writer.message(
                    &format!("/run{k}/evolution"),
                    "gepbot.Generation",
                    g.timestamp.nanos(),
                    g,
                )?;
                writer.message(
                    &format!("/run{k}/best"),
                    "gepbot.Best",
                    b.timestamp.nanos(),
                    b,
                )?;
                if first_success.is_none() && g.best >= success {
                    first_success = Some((g.generation, g.evaluations));
                }
                pb.inc(1);
            }
            writer.flush()?;
            let mut e = Engine::resume(
                exp.genome.clone(),
                exp.task.clone(),
                exp.engine.clone(),
                seed,
                pop.generation,
                pop.chromosomes.clone(),
            )?;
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
        None => Engine::new(
            exp.genome.clone(),
            exp.task.clone(),
            exp.engine.clone(),
            seed,
        )?,
    };
    let tick = Instant::now();
    while let Some(r) = engine.step() {
        writer.generation(k, seed, &r)?;
        if first_success.is_none() && r.best >= success {
            first_success = Some((r.generation, r.evaluations));
        }
        pb.inc(1);
        let rate = r.evaluations as f64 / tick.elapsed().as_secs_f64().max(1e-9);
        pb.set_message(format!(
            "run {k} best {:.1}  {:.0} evaluations/s",
            r.best, rate
        ));
        last = Some(r);
        if interrupted.load(Ordering::SeqCst) {
            break;
        }
    }
    let last = last.ok_or_else(|| anyhow!("run {k} produced no generation"))?;
    let t = Time::from_secs(last.generation as f64);
    let sizes = engine
        .population()
        .iter()
        .map(|c| engine.express(c).size())
        .collect();
    writer.message(
        &format!("/run{k}/population"),
        "gepbot.Population",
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
    let r = replay(&exp.task, &best);
    write_scene(writer, &format!("/run{k}"), &exp.task, &r, 1000)?;
    let tests = exp
        .tests
        .iter()
        .map(|t| (t.world_name(), t.fitness(&best)))
        .collect();
    let summary = SummaryMessage {
        timestamp: t,
        run: k,
        seed,
        best: last.best,
        generations: last.generation + 1,
        evaluations: last.evaluations,
        computed: last.computed,
        first_success: first_success.map(|f| f.0),
        evaluations_to_success: first_success.map(|f| f.1),
        tests,
        gene_use: r.gene_use.clone(),
        interrupted: interrupted.load(Ordering::SeqCst),
    };
    writer.message(
        &format!("/run{k}/summary"),
        "gepbot.Summary",
        t.nanos(),
        &summary,
    )?;
    writer.flush()?;
    Ok(summary)
}
