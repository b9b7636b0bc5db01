//! `gepbot replay`: re-simulates a recorded controller and checks that it earns the fitness
//! the run file recorded.

use std::path::Path;

use anyhow::{anyhow, bail};
use gep_sim::grid::render_ascii;

use crate::cli::ReplayArgs;
use crate::config::{Config, Physics};
use crate::experiment::{Task, resolve};
use crate::files;
use crate::record::{ConfigMessage, RunFile, RunWriter, Time};
use crate::simulate::{replay, write_scene};

/// Runs the command.
pub fn run(a: ReplayArgs) -> anyhow::Result<()> {
    for out in a.svg.iter().chain(&a.mcap) {
        files::check_new(out, &[&a.file], a.force)?;
    }
    let file = RunFile::read(&a.file)?;
    let config = Config::parse(&file.config.config).map_err(|e| {
        anyhow!(
            "{}: the recorded config does not parse: {e}",
            a.file.display()
        )
    })?;
    let exp = resolve(&config, Path::new("."))
        .map_err(|e| anyhow!("{}: recorded config: {e}", a.file.display()))?;
    if file.truncated {
        eprintln!(
            "gepbot: {} ends early (the run was killed); replaying what it holds",
            a.file.display()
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
                a.file.display(),
                a.run
            )
        })?,
    };
    best.chromosome.validate(&exp.genome).map_err(|e| {
        anyhow!(
            "{}: the recorded chromosome does not fit the config: {e}",
            a.file.display()
        )
    })?;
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
    let checked = a.world.is_none() && (!a.dynamic || recorded_dynamic);
    let phenotype = gep_core::Phenotype::express(
        &exp.genome,
        &gep_core::LinkerPrograms::new(&exp.genome),
        &best.chromosome,
    );
    let r = replay(&task, &phenotype);
    if checked && r.fitness != best.fitness {
        bail!(
            "{}: replayed fitness {} differs from the recorded {} (run {}, generation {}): the file and this gepbot disagree",
            a.file.display(),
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
        files::write_new(svg, picture.as_bytes(), &[&a.file], a.force)?;
    }
    if let Some(out) = &a.mcap {
        let header = ConfigMessage {
            timestamp: Time::default(),
            seeds: file.config.seeds.clone(),
            ..file.config.clone()
        };
        let temp = files::partial_path(out);
        let mut w = RunWriter::create(&temp, &header)?;
        write_scene(&mut w, "/replay", &task, &r, usize::MAX, 0.0)?;
        w.finish(0, false)?;
        std::fs::rename(&temp, out).map_err(|e| {
            anyhow!(
                "{}: cannot rename {} into place: {e}",
                out.display(),
                temp.display()
            )
        })?;
    }
    let world = task.world_name();
    if a.json {
        let j = serde_json::json!({
            "file": a.file.display().to_string(),
            "run": a.run,
            "generation": best.generation,
            "world": world,
            "fitness": r.fitness,
            "recorded_fitness": best.fitness,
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
    println!("run {} generation {} in {world}", a.run, best.generation);
    println!("controller: {}", best.expression);
    println!("chromosome: {}", best.karva);
    println!(
        "fitness {} (recorded {}{}), success predicate {}",
        r.fitness,
        best.fitness,
        if checked {
            ", identical"
        } else {
            ", not compared"
        },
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
