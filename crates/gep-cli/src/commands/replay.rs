//! `gepbot replay`: re-simulates a recorded controller and checks that it earns the fitness
//! the run file recorded.

use anyhow::bail;
use gep_sim::grid::render_ascii;

use crate::cli::ReplayArgs;
use gepbot::analysis::generalization::Conditions;
use gepbot::experiment::Task;
use gepbot::output::{terminal, terminal_path};
use gepbot::replay::{ReplayOf, ReplayRequest, Replayed};

/// The request of the flags.
fn request(a: &ReplayArgs) -> anyhow::Result<ReplayRequest> {
    let of = match (&a.chromosome, &a.config, &a.file) {
        (Some(karva), Some(config), _) => ReplayOf::Chromosome {
            karva: karva.clone(),
            config: config.clone(),
        },
        (_, _, Some(file)) => match a.team {
            Some(team) => ReplayOf::Team {
                file: file.clone(),
                team,
            },
            None => ReplayOf::Run {
                file: file.clone(),
                run: a.run,
                generation: a.generation,
            },
        },
        _ => bail!("give a run file, or --chromosome with --config"),
    };
    Ok(ReplayRequest {
        of,
        world: a.world.clone(),
        conditions: Conditions::from_flags(a.noise.as_deref(), a.dynamic)?,
        svg: a.svg.clone(),
        mcap: a.mcap.clone(),
        force: a.force,
    })
}

/// Runs the command.
pub fn run(a: ReplayArgs) -> anyhow::Result<()> {
    let request = request(&a)?;
    request.check_outputs()?;
    if !(a.speed.is_finite() && a.speed > 0.0) {
        bail!(
            "--speed {}: give a factor above 0 (1: real time, 2: twice as fast)",
            a.speed
        );
    }
    let Replayed {
        controller: c,
        task,
        replay: r,
        checked,
    } = request.run_with(|c| {
        for note in c.damage_notes() {
            eprintln!("{note}");
        }
        if c.truncated {
            eprintln!(
                "gepbot: {} ends early (the run was killed); replaying what it holds",
                terminal_path(&c.source)
            );
        }
    })?;
    let best = &c.best;
    // a network's experiment (kind = "neural") records weights, not a chromosome
    let network = c.network();
    let team = if network.is_some() {
        Vec::new()
    } else {
        c.team()
    };
    let world = task.world_name();
    if a.json {
        let mut j = serde_json::json!({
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
        if r.trials.len() > 1 {
            j["trials"] = serde_json::json!(r.trials);
        }
        if let Some(net) = &network {
            j["weights"] = serde_json::json!(net.weights());
        }
        if !c.partial.is_empty() {
            j["partial"] = serde_json::json!(c.partial);
        }
        if !c.members.is_empty() {
            let g = &c.exp.genome;
            let karva: Vec<String> = c.members.iter().map(|m| m.to_karva(g)).collect();
            let expressions: Vec<String> =
                team.iter().map(|p| p.expression(g.alphabet())).collect();
            j["team"] = serde_json::json!(a.team);
            j["role"] = serde_json::json!(c.role);
            j["members_karva"] = serde_json::json!(karva);
            j["members_expression"] = serde_json::json!(expressions);
        }
        println!("{}", gepbot::output::json(&j)?);
        return stream(&a, &task, &r);
    }
    let shown = terminal(&world);
    for p in &c.partial {
        println!("PARTIAL: {}", terminal(p));
    }
    match (c.recorded, a.team) {
        (Some(_), Some(k)) => println!(
            "the team co-evolved team-run {k} ended with, generation {} in {shown}",
            best.generation
        ),
        (Some(_), None) => println!("run {} generation {} in {shown}", a.run, best.generation),
        (None, _) => println!("the given chromosome in {shown}"),
    }
    if let Some(net) = &network {
        println!("controller: {}", terminal(&best.expression));
        println!(
            "weights: {} (`gepbot export --lang c|rust|python` writes them out)",
            net.weights().len()
        );
    } else if c.members.is_empty() {
        println!("controller: {}", terminal(&best.expression));
        println!("chromosome: {}", terminal(&best.karva));
    }
    for (i, (m, p)) in c.members.iter().zip(&team).enumerate() {
        let role = if c.role == Some(i) {
            " (this run's role)"
        } else {
            ""
        };
        let g = &c.exp.genome;
        println!(
            "member {}{role}: {}  [{}]",
            i + 1,
            terminal(&p.expression(g.alphabet())),
            terminal(&m.to_karva(g))
        );
    }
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
    stream(&a, &task, &r)
}

/// With `--live`: plays the replay's scene to Foxglove in a loop until Ctrl-C or SIGTERM.
fn stream(a: &ReplayArgs, task: &Task, r: &gepbot::simulate::Replay) -> anyhow::Result<()> {
    let Some(addr) = &a.live else {
        return Ok(());
    };
    let stop = gepbot::signals::Stop::install()?;
    let live = gepbot::live::Live::start(addr, "gepbot replay", false)?;
    let mut episode = gepbot::live::EpisodeSink::default();
    let prefix = gep_runfile::topics::REPLAY_PREFIX;
    gepbot::simulate::write_scene(&mut episode, prefix, task, r, usize::MAX, 0.0)?;
    live.show(prefix, episode.messages, a.speed);
    eprintln!("live: playing the replay at {}x until Ctrl-C", a.speed);
    while !stop.requested() {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    eprintln!("live: stopped");
    Ok(())
}
