//! `gepbot replay`: re-simulates a recorded controller and checks that it earns the fitness
//! the run file recorded.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use gep_sim::grid::render_ascii;

use crate::cli::ReplayArgs;
use crate::config::{Config, Physics};
use crate::experiment::{Task, resolve, resolve_file};
use crate::simulate::{replay, write_scene};
use gep_core::{Chromosome, LinkerPrograms, Phenotype};
use gep_runfile::files;
use gep_runfile::{BestMessage, ConfigMessage, RunFile, RunWriter, Time};

/// The controller to replay: from a run file, or given on the command line.
struct Controller {
    /// Where it comes from (a file, or the config of a given chromosome).
    source: PathBuf,
    exp: crate::experiment::Experiment,
    best: BestMessage,
    /// The recorded fitness, checked against the replay (none for a given chromosome).
    recorded: Option<f64>,
    header: ConfigMessage,
}

/// The best controller of `--run` (at `--generation`) of a run file.
fn recorded(a: &ReplayArgs, path: &Path) -> anyhow::Result<Controller> {
    let file = RunFile::read(path)?;
    let config = Config::parse(&file.config.config).map_err(|e| {
        anyhow!(
            "{}: the recorded config does not parse: {e}",
            path.display()
        )
    })?;
    let exp = resolve(&config, Path::new("."))
        .map_err(|e| anyhow!("{}: recorded config: {e}", path.display()))?;
    if file.truncated {
        eprintln!(
            "gepbot: {} ends early (the run was killed); replaying what it holds",
            path.display()
        );
    }
    let run = file.run(a.run)?;
    let best = match a.generation {
        Some(g) => run.best.iter().find(|b| b.generation == g).ok_or_else(|| {
            anyhow!(
                "--generation {g}: run {} recorded generations 0..={}",
                a.run,
                run.best.len().saturating_sub(1)
            )
        })?,
        None => run.best.last().ok_or_else(|| {
            anyhow!(
                "{}: run {} has no generation recorded",
                path.display(),
                a.run
            )
        })?,
    };
    best.chromosome.validate(&exp.genome).map_err(|e| {
        anyhow!(
            "{}: the recorded chromosome does not fit the config: {e}",
            path.display()
        )
    })?;
    Ok(Controller {
        source: path.to_path_buf(),
        exp,
        recorded: Some(best.fitness),
        best: best.clone(),
        header: file.config.clone(),
    })
}

/// A chromosome typed or pasted with `--chromosome`, in the experiment of `--config`.
fn given(text: &str, config_path: &Path) -> anyhow::Result<Controller> {
    let config = Config::load(config_path)?;
    let exp = resolve_file(&config, config_path, &[])?;
    let chromosome = Chromosome::parse(text, &exp.genome, Vec::new())
        .map_err(|e| anyhow!("--chromosome: {e}"))?;
    let phenotype = Phenotype::express(&exp.genome, &LinkerPrograms::new(&exp.genome), &chromosome);
    let best = BestMessage {
        timestamp: Time::default(),
        run: 0,
        generation: 0,
        fitness: f64::NAN,
        karva: chromosome.to_karva(&exp.genome),
        expression: phenotype.expression(exp.genome.alphabet()),
        chromosome,
    };
    let header = ConfigMessage {
        timestamp: Time::default(),
        config: config.to_toml(),
        name: config.display_name(config_path),
        version: env!("CARGO_PKG_VERSION").to_string(),
        seeds: Vec::new(),
        started_unix: 0,
    };
    Ok(Controller {
        source: config_path.to_path_buf(),
        exp,
        best,
        recorded: None,
        header,
    })
}

/// Runs the command.
pub fn run(a: ReplayArgs) -> anyhow::Result<()> {
    let inputs: Vec<&Path> = a
        .file
        .iter()
        .chain(&a.config)
        .map(PathBuf::as_path)
        .collect();
    for out in a.svg.iter().chain(&a.mcap) {
        files::check_new(out, &inputs, a.force)?;
    }
    let c = match (&a.chromosome, &a.config, &a.file) {
        (Some(text), Some(config), _) => given(text, config)?,
        (_, _, Some(file)) => recorded(&a, file)?,
        _ => bail!("give a run file, or --chromosome with --config"),
    };
    let (exp, best) = (&c.exp, &c.best);
    let mut task = match &a.world {
        Some(w) => exp
            .task
            .in_world(w)
            .map_err(|e| anyhow!("--world {w}: {e}"))?,
        None => exp.task.clone(),
    };
    if a.dynamic {
        match task {
            Task::Continuous(t, _) => task = Task::Continuous(t, Physics::Dynamic),
            Task::Grid(_) => bail!("--dynamic: grid rooms have no physics; drop --dynamic"),
        }
    }
    let recorded_dynamic = matches!(&exp.task, Task::Continuous(_, Physics::Dynamic));
    let checked = c.recorded.is_some() && a.world.is_none() && (!a.dynamic || recorded_dynamic);
    let phenotype = gep_core::Phenotype::express(
        &exp.genome,
        &gep_core::LinkerPrograms::new(&exp.genome),
        &best.chromosome,
    );
    let r = replay(&task, &phenotype);
    if checked && r.fitness != best.fitness {
        bail!(
            "{}: replayed fitness {} differs from the recorded {} (run {}, generation {}): the file and this gepbot disagree",
            c.source.display(),
            r.fitness,
            best.fitness,
            a.run,
            best.generation
        );
    }
    if let Some(svg) = &a.svg {
        let picture = match &task {
            Task::Grid(t) => {
                let cells: Vec<usize> = r
                    .grid_path
                    .iter()
                    .flat_map(|(s, p)| std::iter::once(*s).chain(p.iter().map(|st| st.cell)))
                    .collect();
                gep_sim::grid::render_room_svg(t.room(), &cells)
            }
            Task::Continuous(t, _) => {
                let path: Vec<_> = r
                    .frames
                    .iter()
                    .map(|f| gep_sim::continuous::Pose {
                        x: f.x as f32,
                        y: f.y as f32,
                        theta: f.theta as f32,
                    })
                    .collect();
                gep_sim::continuous::render_svg(t.world(), &path, t.robot().radius)
            }
        };
        files::write_new(svg, picture.as_bytes(), &inputs, a.force)?;
    }
    if let Some(out) = &a.mcap {
        let header = c.header.clone();
        let temp = files::partial_path(out);
        let mut w = RunWriter::create(&temp, &header)?;
        write_scene(&mut w, "/replay", &task, &r, usize::MAX, 0.0)?;
        w.finish(0, false)?;
        files::rename_into_place(&temp, out)?;
    }
    let world = task.world_name();
    if a.json {
        let j = serde_json::json!({
            "file": c.source.display().to_string(),
            "run": a.run,
            "generation": best.generation,
            "world": world,
            "fitness": r.fitness,
            "recorded_fitness": c.recorded,
            "checked": checked,
            "steps": r.steps,
            "collisions": r.collisions,
            "food": r.food,
            "gene_use": r.gene_use,
            "per_start": r.per_start,
            "expression": best.expression,
            "karva": best.karva,
            "success": task.success(),
        });
        println!("{}", serde_json::to_string_pretty(&j)?);
        return Ok(());
    }
    match c.recorded {
        Some(_) => println!("run {} generation {} in {world}", a.run, best.generation),
        None => println!("the given chromosome in {world}"),
    }
    println!("controller: {}", best.expression);
    println!("chromosome: {}", best.karva);
    let recorded = match (c.recorded, checked) {
        (Some(f), true) => format!(" (recorded {f}, identical)"),
        (Some(f), false) => format!(" (recorded {f}, not compared)"),
        (None, _) => String::new(),
    };
    println!(
        "fitness {}{recorded}, success predicate {}",
        r.fitness,
        task.success()
    );
    println!(
        "steps {}, collisions {}, food {}",
        r.steps, r.collisions, r.food
    );
    let total = r.gene_use.iter().sum::<usize>().max(1) as f64;
    let used: Vec<String> = r
        .gene_use
        .iter()
        .enumerate()
        .map(|(g, &n)| {
            format!(
                "gene {}: {n} steps ({:.1}%)",
                g + 1,
                100.0 * n as f64 / total
            )
        })
        .collect();
    println!("genes used: {}", used.join(", "));
    if let (Task::Grid(t), Some((start, path))) = (&task, &r.grid_path) {
        println!("first start:\n{}", render_ascii(t.room(), *start, path));
    }
    Ok(())
}
