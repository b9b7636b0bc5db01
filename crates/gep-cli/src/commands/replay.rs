//! `gepbot replay`: re-simulates a recorded controller and checks that it earns the fitness
//! the run file recorded.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use gep_sim::grid::render_ascii;

use crate::cli::ReplayArgs;
use gep_runfile::files;
use gep_sim::network::Controller::Network;
use gepbot::config::Physics;
use gepbot::controller::Controller;
use gepbot::experiment::Task;
use gepbot::output::{terminal, terminal_path};
use gepbot::simulate::{picture, replay_controllers, replay_members, write_replay_file};

/// Runs the command.
pub fn run(a: ReplayArgs) -> anyhow::Result<()> {
    let mut inputs: Vec<&Path> = a
        .file
        .iter()
        .chain(&a.config)
        .map(PathBuf::as_path)
        .collect();
    let outputs = files::given(&[("--svg", a.svg.as_deref()), ("--mcap", a.mcap.as_deref())]);
    files::check_distinct(&outputs)?;
    for (_, out) in &outputs {
        files::check_new(out, &inputs, a.force)?;
    }
    if !(a.speed.is_finite() && a.speed > 0.0) {
        bail!(
            "--speed {}: give a factor above 0 (1: real time, 2: twice as fast)",
            a.speed
        );
    }
    let c = match (&a.chromosome, &a.config, &a.file) {
        (Some(text), Some(config), _) => Controller::given(text, config)?,
        (_, _, Some(file)) => match a.team {
            Some(k) => Controller::recorded_team(file, k)?,
            None => Controller::recorded(file, a.run, a.generation)?,
        },
        _ => bail!("give a run file, or --chromosome with --config"),
    };
    // the sample tables are inputs too (read from the config's folder, or the paths a run
    // file recorded them under)
    inputs.extend(c.exp.sample_tables.iter().map(|t| t.path.as_path()));
    let world = world_file(&c, a.config.as_deref());
    inputs.extend(world.as_deref());
    for out in a.svg.iter().chain(&a.mcap) {
        files::check_new(out, &inputs, a.force)?;
    }
    for note in c.damage_notes() {
        eprintln!("{note}");
    }
    if c.truncated {
        eprintln!(
            "gepbot: {} ends early (the run was killed); replaying what it holds",
            terminal_path(&c.source)
        );
    }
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
            Task::Continuous(t) => task = Task::Continuous(t.with_physics(Physics::Dynamic)?),
            Task::Grid(_) => bail!("--dynamic: grid rooms have no physics; drop --dynamic"),
        }
    }
    if let Some(spec) = &a.noise {
        let noise = gepbot::config::parse_noise(spec).map_err(|e| anyhow!(e))?;
        task = task
            .under(noise)
            .map_err(|e| anyhow!("--noise {spec}: {e}"))?;
    }
    let recorded_dynamic =
        matches!(&exp.task, Task::Continuous(t) if t.physics() == Physics::Dynamic);
    let checked = c.recorded.is_some()
        && a.world.is_none()
        && a.noise.is_none()
        && (!a.dynamic || recorded_dynamic);
    // a network's experiment (kind = "neural") records weights, not a chromosome
    let network = c.network();
    let team = if network.is_some() {
        Vec::new()
    } else {
        c.team()
    };
    let members: Vec<&gep_core::Phenotype> = team.iter().collect();
    let r = match &network {
        Some(net) => replay_controllers(&task, &[Network(net)], c.noise_key()),
        None => replay_members(&task, &members, c.noise_key()),
    };
    if checked && r.fitness != best.fitness {
        bail!(
            "{}: replayed fitness {} differs from the recorded {} ({}, generation {}): the file and this gepbot disagree",
            c.source.display(),
            r.fitness,
            best.fitness,
            a.team
                .map_or(format!("run {}", a.run), |k| format!("team-run {k}")),
            best.generation
        );
    }
    if let Some(svg) = &a.svg {
        files::write_new(svg, picture(&task, &r).as_bytes(), &inputs, a.force)?;
    }
    if let Some(out) = &a.mcap {
        write_replay_file(out, &c.header, &task, &r, a.force)?;
    }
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

/// The world file the controller's experiment reads, if it reads one (an input too): the
/// recorded path (absolute), or the given config's, from the config's folder.
fn world_file(c: &Controller, config: Option<&Path>) -> Option<PathBuf> {
    let recorded = gepbot::config::Config::parse(&c.header.config).ok()?;
    let file = recorded.world.file?;
    let base = config.and_then(Path::parent).unwrap_or(Path::new("."));
    Some(base.join(file))
}
