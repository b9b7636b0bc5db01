//! Resolving a config into what runs (an [`Experiment`]): every key checked against its range
//! first, the genome, the problem in its world, the test worlds and the engine parameters
//! built, then the experiment checked against this machine (`limits`).

use std::path::Path;
use std::sync::Arc;

use gep_core::Variation;
use gep_core::gp::{GpConfig, TreeGp};
use gep_sim::continuous::{
    self, ContinuousTask, ControlMode, Noise, RobotParams, SampledSensors, SampledTable, TaskKind,
    TeamControl, World,
};
use gep_sim::grid::{self, Room, WallFollowing};
use gep_sim::{Algorithm, SimError};

use crate::config::{AlgorithmKind, Config, ConfigError, bad};
use crate::limits;

use crate::experiment::*;

fn algorithm(c: &Config) -> Result<(Algorithm, usize), ConfigError> {
    let a = &c.algorithm;
    if a.kind == AlgorithmKind::Neural {
        for (key, given) in [
            ("algorithm.head", a.head != 0),
            ("algorithm.genes", a.genes.is_some()),
            ("algorithm.linker", a.linker.is_some()),
            ("algorithm.set", !a.set.is_empty()),
        ] {
            if given {
                return Err(bad(
                    key,
                    "a network has no genes: remove it (kind = \"neural\" reads [neural])",
                ));
            }
        }
        return Ok((Algorithm::Unigenic, 1));
    }
    let default_genes = match a.kind {
        AlgorithmKind::Unigenic | AlgorithmKind::Gp => 1,
        AlgorithmKind::Regulated => 3,
        _ => 2,
    };
    // head and genes are in their ranges (limits::RANGES)
    let genes = a.genes.unwrap_or(default_genes);
    let alg = match a.kind {
        AlgorithmKind::Unigenic | AlgorithmKind::Gp | AlgorithmKind::Neural => {
            if genes != 1 {
                return Err(bad(
                    "algorithm.genes",
                    format!("unigenic GEP has one gene, not {genes}; use kind = \"multigenic\""),
                ));
            }
            Algorithm::Unigenic
        }
        AlgorithmKind::Multigenic => Algorithm::Multigenic {
            linker: a.linker.clone().ok_or_else(|| {
                bad(
                    "algorithm.linker",
                    "multigenic GEP needs a linker, e.g. linker = \"IF\"",
                )
            })?,
        },
        AlgorithmKind::LinkerEvolution => {
            if a.set.is_empty() {
                return Err(bad(
                    "algorithm.set",
                    "linker evolution needs a linking set, e.g. set = [\"IF\", \"AND\", \"OR\"]",
                ));
            }
            Algorithm::LinkerEvolution { set: a.set.clone() }
        }
        AlgorithmKind::Regulated => {
            if genes < 3 {
                return Err(bad(
                    "algorithm.genes",
                    format!(
                        "mgGEP-RG needs at least 3 genes (a regulator and two structural genes), got {genes}"
                    ),
                ));
            }
            Algorithm::Regulated
        }
        AlgorithmKind::Independent => Algorithm::Independent,
    };
    Ok((alg, genes))
}

fn sim_error(key: &str, e: SimError) -> ConfigError {
    match e {
        SimError::Setting { key, reason } => bad(key, reason),
        e => bad(key, e.to_string()),
    }
}

/// The sample files of `noise.table`, read relative to `base`, or their copies in
/// `recorded` (a run file's: what the run read, wherever the files are now); the tables read.
fn load_tables(
    noise: &Noise,
    base: &Path,
    recorded: &RecordedTables,
) -> Result<(Option<SampledSensors>, Vec<SampleTableText>), ConfigError> {
    let Some(spec) = &noise.table else {
        return Ok((None, Vec::new()));
    };
    if !(spec.unit.is_finite() && spec.unit > 0.0) {
        return Err(bad(
            "noise.table.unit",
            format!(
                "{} must be metres per unit of the file, e.g. 0.001 for mm",
                spec.unit
            ),
        ));
    }
    let mut texts: Vec<SampleTableText> = Vec::new();
    let mut read = |key: &str, f: &str| {
        let path = base.join(f);
        let text = match recorded.get(f) {
            Some(text) => text.clone(),
            None => gep_runfile::files::read_text(
                &path,
                gep_runfile::files::MAX_TEXT_FILE,
                "sample file",
            )
            .map_err(|e| bad(key, format!("{e:#}")))?,
        };
        let table =
            SampledTable::parse(&text).map_err(|e| bad(key, format!("{}: {e}", path.display())))?;
        if !texts.iter().any(|t| t.given == f) {
            texts.push(SampleTableText {
                given: f.to_string(),
                path,
                text,
            });
        }
        Ok(table)
    };
    let wall = read("noise.table.wall", &spec.wall)?;
    let cylinder = match &spec.cylinder {
        Some(f) => Some(read("noise.table.cylinder", f)?),
        None => None,
    };
    Ok((Some(SampledSensors::new(wall, cylinder, spec)), texts))
}

fn load_world(c: &Config, base: &Path) -> Result<WorldChoice, ConfigError> {
    match (&c.world.name, &c.world.file) {
        (Some(_), Some(_)) => Err(bad("world", "give either name or file, not both")),
        (None, None) => Err(bad("world.name", "no world: set name = \"forage\" (see `gepbot worlds`) or file = \"my-world.toml\"")),
        (Some(n), None) if is_grid_world(n) => Ok(WorldChoice::Grid(Room::builtin(n).map_err(|e| sim_error("world.name", e))?)),
        (Some(n), None) => continuous::builtin(n).map(WorldChoice::Continuous).map_err(|_| {
            bad("world.name", format!("unknown world {n:?}: built-in worlds are {} (or give file = \"my-world.toml\")", all_worlds()))
        }),
        (None, Some(f)) => {
            let path = base.join(f);
            let text = gep_runfile::files::read_text(&path, gep_runfile::files::MAX_TEXT_FILE, "world file")
                .map_err(|e| bad("world.file", format!("{e:#}")))?;
            let toml_error = |e: toml::de::Error| {
                bad("world.file", format!("{}: {}", path.display(), crate::config::toml_error(&text, &e)))
            };
            let value = toml::Value::Table(toml::from_str(&text).map_err(toml_error)?);
            crate::config::check_numbers(&value, "")
                .map_err(|e| bad("world.file", format!("{}: {e}", path.display())))?;
            if value.get("grid").is_some() {
                let room: Room = toml::from_str(&text).map_err(toml_error)?;
                Ok(WorldChoice::Grid(room))
            } else {
                let world: World = toml::from_str(&text).map_err(toml_error)?;
                Ok(WorldChoice::Continuous(world))
            }
        }
    }
}

enum WorldChoice {
    Grid(Room),
    Continuous(World),
}

/// Resolves the config read from `path`; an error in a key that a command-line flag set
/// names the flag (`flags`: key, the flag as typed), any other names the file.
pub fn resolve_file(
    c: &Config,
    path: &Path,
    flags: &[(&str, String)],
) -> anyhow::Result<Experiment> {
    let base = path.parent().unwrap_or(Path::new("."));
    resolve(c, base).map_err(|e| match flags.iter().find(|(k, _)| *k == e.key) {
        Some((_, flag)) => anyhow::anyhow!("{flag}: {}", e.reason),
        None => anyhow::anyhow!("{}: {e}", path.display()),
    })
}

/// Resolves a config (its relative paths taken from `base`) into an experiment.
pub fn resolve(c: &Config, base: &Path) -> Result<Experiment, ConfigError> {
    resolve_recorded(c, base, &RecordedTables::new())
}

/// [`resolve`], the sample tables in `recorded` read from there instead of their files (a
/// run file's config, with the tables the run read).
pub fn resolve_recorded(
    c: &Config,
    base: &Path,
    recorded: &RecordedTables,
) -> Result<Experiment, ConfigError> {
    limits::check_ranges(c)?;
    let mut sample_tables = Vec::new();
    let (alg, genes) = algorithm(c)?;
    let neural = c.algorithm.kind == AlgorithmKind::Neural;
    // a network's placeholder genome: one gene of head 1, never evolved
    let head = if neural { 1 } else { c.algorithm.head };
    let (genome, task) = match load_world(c, base)? {
        WorldChoice::Grid(room) => {
            for (key, set) in [
                ("terminals", c.terminals.is_some()),
                ("control", c.control.is_some()),
                ("robot", c.robot.is_some()),
                ("task", c.task.is_some()),
                ("noise", c.noise.is_some()),
                ("team", c.team.is_some()),
            ] {
                if set {
                    return Err(bad(
                        key,
                        format!(
                            "grid room {} has fixed sensors F..FL, moves MF..ML and the fitness of eq. 4.1: remove [{key}] (use [grid])",
                            room.name()
                        ),
                    ));
                }
            }
            let reading = c.grid.as_ref().map(|g| g.regulator).unwrap_or_default();
            let genome = grid::genome_with(&alg, head, genes, reading)
                .map_err(|e| sim_error("algorithm", e))?;
            (
                genome,
                Task::Grid(WallFollowing::with_params(
                    room,
                    c.grid.clone().unwrap_or_default(),
                )),
            )
        }
        WorldChoice::Continuous(world) => {
            if c.grid.is_some() {
                return Err(bad(
                    "grid",
                    format!(
                        "{} is a continuous world: remove [grid] (use [task])",
                        world.name
                    ),
                ));
            }
            let set = c.terminals.clone().unwrap_or_default();
            let mode = c.control.unwrap_or(ControlMode::actions(2.0));
            let robot = c.robot.unwrap_or_default();
            check_robot(&robot, mode)?;
            if !neural
                && matches!(alg, Algorithm::Independent)
                    != matches!(mode, ControlMode::DifferentialDrive)
            {
                return Err(bad(
                    "control.kind",
                    "differential-drive goes with algorithm kind = \"independent\" (one gene per wheel), and only with it",
                ));
            }
            if !neural && matches!(mode, ControlMode::DifferentialDrive) && genes != 2 {
                return Err(bad(
                    "algorithm.genes",
                    "differential drive needs 2 genes, one per wheel",
                ));
            }
            let task_kind = c.task.clone().unwrap_or_else(|| default_task(&world));
            task_kind.check().map_err(|e| match e {
                SimError::Parameter { key, reason } => bad(&format!("task.{key}"), reason),
                other => sim_error("task", other),
            })?;
            if matches!(task_kind, TaskKind::Foraging(_)) && !set.energy {
                return Err(bad(
                    "terminals.energy",
                    "foraging reads the battery: set energy = true",
                ));
            }
            check_constants(&set.constants)?;
            let team = c.team.clone().unwrap_or_default();
            limits::check_lattice(&world, &robot, mode, &task_kind, team.size)?;
            let (terminals, genome) = continuous::genome(&alg, head, genes, &set)
                .map_err(|e| sim_error("algorithm", e))?;
            let task = ContinuousTask::new(world, robot, mode, task_kind, terminals)
                .map_err(|e| sim_error("world", e))?;
            let noise = c.noise();
            let (sampled, tables) = load_tables(&noise, base, recorded)?;
            sample_tables = tables;
            let task = task
                .with_noise(noise, sampled)
                .map_err(|e| sim_error("noise", e))?;
            let task = task.with_team(team).map_err(|e| sim_error("team", e))?;
            let task = task
                .with_physics(c.physics)
                .map_err(|e| sim_error("physics", e))?;
            (genome, Task::Continuous(task))
        }
    };
    let tests = c
        .world
        .test
        .iter()
        .map(|n| task.in_world(n).map_err(|e| sim_error("world.test", e)))
        .collect::<Result<Vec<_>, _>>()?;
    let mut engine = c.evolution.clone();
    if engine.success.is_none() {
        engine.success = Some(task.success());
    }
    engine.check().map_err(|e| match e {
        gep_core::GepError::Parameter { key, reason } => bad(&format!("evolution.{key}"), reason),
        other => bad("evolution", other.to_string()),
    })?;
    let variation = gp_variation(c)?;
    let coevolved = c
        .team
        .as_ref()
        .is_some_and(|t| t.control == TeamControl::Coevolved);
    if coevolved && neural {
        return Err(bad(
            "team.control",
            "co-evolution evolves one GEP population per role, and kind = \"neural\" evolves one network: give control = \"homogeneous\"",
        ));
    }
    let neural = match (neural, &c.neural) {
        (true, section) => {
            let (inputs, outputs) = crate::neural::io_of(&task);
            Some(crate::neural::resolve(
                section.as_ref(),
                inputs,
                outputs,
                engine.population,
            )?)
        }
        (false, Some(_)) => {
            return Err(bad(
                "neural",
                "[neural] is for algorithm kind = \"neural\" (a network); remove it",
            ));
        }
        (false, None) => None,
    };
    if coevolved && variation.is_some() {
        return Err(bad(
            "team.control",
            "co-evolution evolves one GEP population per role, and kind = \"gp\" is tree GP: choose a GEP algorithm or control = \"homogeneous\"",
        ));
    }
    let exp = Experiment {
        variation,
        genome,
        task,
        tests,
        engine,
        sample_tables,
        neural,
    };
    limits::check(c, &exp)?;
    Ok(exp)
}

/// Tree GP's variation for `kind = "gp"` (its node limit is `algorithm.head`).
fn gp_variation(c: &Config) -> Result<Option<Arc<dyn Variation>>, ConfigError> {
    if c.algorithm.kind != AlgorithmKind::Gp {
        return match c.gp {
            Some(_) => Err(bad(
                "gp",
                "[gp] is for algorithm kind = \"gp\" (tree GP); remove it",
            )),
            None => Ok(None),
        };
    }
    let g = c.gp.clone().unwrap_or_default();
    let config = GpConfig {
        max_nodes: c.algorithm.head,
        max_depth: g.max_depth,
        init_depth: g.init_depth,
        crossover: g.crossover,
        function_points: g.function_points,
    };
    config.check().map_err(|e| match e {
        gep_core::GepError::Parameter {
            key: "gp.max_nodes",
            reason,
        } => bad("algorithm.head", reason),
        gep_core::GepError::Parameter { key, reason } => bad(key, reason),
        other => bad("gp", other.to_string()),
    })?;
    Ok(Some(Arc::new(TreeGp::new(config))))
}

fn check_constants(constants: &[f64]) -> Result<(), ConfigError> {
    for (i, &v) in constants.iter().enumerate() {
        if !v.is_finite() {
            return Err(bad(
                "terminals.constants",
                format!("{v} is not a finite number; give numbers such as [0.5, 1.0]"),
            ));
        }
        if constants[..i].contains(&v) {
            return Err(bad(
                "terminals.constants",
                format!("{v} is listed twice; give each constant once"),
            ));
        }
    }
    Ok(())
}

fn default_task(world: &World) -> TaskKind {
    if world.cell_size.is_some() {
        TaskKind::WallFollowing(Default::default())
    } else if !world.food.is_empty() {
        TaskKind::Foraging(Default::default())
    } else {
        TaskKind::ObstacleAvoidance(Default::default())
    }
}

/// The robot against the control mode (each value is in its range, `limits::RANGES`).
fn check_robot(r: &RobotParams, mode: ControlMode) -> Result<(), ConfigError> {
    if let (ControlMode::Actions { speed, .. }, Some(top)) = (mode, r.top_speed)
        && speed > top
    {
        return Err(bad(
            "control.speed",
            format!("{speed} m/s is beyond the robot's top speed of {top} m/s; give at most {top}"),
        ));
    }
    Ok(())
}

/// The sample tables `file` records beside its config, by the path the config gives: what
/// its runs read, used wherever the files are now (or whether they still exist).
pub fn recorded_tables(file: &gep_runfile::RunFile) -> RecordedTables {
    (file.attachments.iter())
        .filter(|a| a.media_type == crate::experiment::SAMPLE_TABLE_MEDIA_TYPE)
        .filter_map(|a| Some((a.name.clone(), String::from_utf8(a.data.clone()).ok()?)))
        .collect()
}
