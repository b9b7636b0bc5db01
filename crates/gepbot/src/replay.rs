//! What `gepbot replay` does before it prints: a recorded (or given) controller loaded,
//! re-simulated in its world or another, under other conditions if asked, checked against the
//! fitness its run file recorded, and its picture and scene written.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use gep_runfile::files;
use gep_sim::network::Controller::Network;

use crate::analysis::generalization::Conditions;
use crate::config::Physics;
use crate::controller::Controller;
use crate::experiment::Task;
use crate::simulate::{Replay, picture, replay_controllers, replay_members, write_replay_file};

/// Which controller a replay runs: a run's best of a run file, a co-evolved team, or a
/// chromosome given with its config.
#[derive(Clone, Debug)]
pub enum ReplayOf {
    /// Run `run`'s best of `generation` (default: the last recorded) in a run file.
    Run {
        /// The run file.
        file: PathBuf,
        /// The run.
        run: usize,
        /// The generation (none: the last recorded).
        generation: Option<usize>,
    },
    /// The team co-evolved team-run `team` of a run file ended with.
    Team {
        /// The run file.
        file: PathBuf,
        /// The team-run.
        team: usize,
    },
    /// A chromosome in Karva notation, read with a config's alphabet.
    Chromosome {
        /// The chromosome.
        karva: String,
        /// The config it belongs to.
        config: PathBuf,
    },
}

/// What `gepbot replay` asks, resolved from its flags.
#[derive(Clone, Debug)]
pub struct ReplayRequest {
    /// The controller.
    pub of: ReplayOf,
    /// Another world than the run's (generalization); the fitness check is then skipped.
    pub world: Option<String>,
    /// Other conditions than the run's (`--noise`, `--dynamic`).
    pub conditions: Conditions,
    /// Where to write the picture of the episode (SVG).
    pub svg: Option<PathBuf>,
    /// Where to write the episode's scene (MCAP).
    pub mcap: Option<PathBuf>,
    /// Replace existing output files.
    pub force: bool,
}

/// A replay done: the controller, the task it ran in, what it did, and whether its fitness
/// was compared with the recorded one (and equal).
pub struct Replayed {
    /// The controller replayed.
    pub controller: Controller,
    /// The task it ran in (its world and conditions).
    pub task: Task,
    /// What the episode did.
    pub replay: Replay,
    /// Whether the fitness was compared with the recorded one (then it is equal).
    pub checked: bool,
}

impl ReplayRequest {
    /// The run file replayed, if any.
    pub fn file(&self) -> Option<&Path> {
        match &self.of {
            ReplayOf::Run { file, .. } | ReplayOf::Team { file, .. } => Some(file),
            ReplayOf::Chromosome { .. } => None,
        }
    }

    /// The config given, if any.
    fn config(&self) -> Option<&Path> {
        match &self.of {
            ReplayOf::Chromosome { config, .. } => Some(config),
            _ => None,
        }
    }

    /// The outputs asked for, by flag.
    fn outputs(&self) -> Vec<(&str, &Path)> {
        files::given(&[
            ("--svg", self.svg.as_deref()),
            ("--mcap", self.mcap.as_deref()),
        ])
    }

    /// Refuses outputs that are one file, or would replace an input (or an existing file
    /// without `force`), before any work.
    pub fn check_outputs(&self) -> anyhow::Result<()> {
        let inputs: Vec<&Path> = self.file().into_iter().chain(self.config()).collect();
        let outputs = self.outputs();
        files::check_distinct(&outputs)?;
        for (_, out) in &outputs {
            files::check_new(out, &inputs, self.force)?;
        }
        Ok(())
    }

    /// Loads the controller, replays it, checks its fitness and writes the outputs.
    pub fn run(&self) -> anyhow::Result<Replayed> {
        self.run_with(|_| {})
    }

    /// [`ReplayRequest::run`], showing the loaded controller to `loaded` first (for its
    /// damage notes, before the replay's own errors).
    pub fn run_with(&self, loaded: impl FnOnce(&Controller)) -> anyhow::Result<Replayed> {
        self.check_outputs()?;
        let c = match &self.of {
            ReplayOf::Chromosome { karva, config } => Controller::given(karva, config)?,
            ReplayOf::Team { file, team } => Controller::recorded_team(file, *team)?,
            ReplayOf::Run {
                file,
                run,
                generation,
            } => Controller::recorded(file, *run, *generation)?,
        };
        // the sample tables and the world file are inputs too (read from the config's
        // folder, or the paths a run file recorded them under)
        let world = world_file(&c, self.config());
        let mut inputs: Vec<&Path> = self.file().into_iter().chain(self.config()).collect();
        inputs.extend(c.exp.sample_tables.iter().map(|t| t.path.as_path()));
        inputs.extend(world.as_deref());
        for (_, out) in self.outputs() {
            files::check_new(out, &inputs, self.force)?;
        }
        loaded(&c);
        let task = match &self.world {
            Some(w) => c
                .exp
                .task
                .in_world(w)
                .map_err(|e| anyhow!("--world {w}: {e}"))?,
            None => c.exp.task.clone(),
        };
        let task = self.conditions.apply(task)?;
        let recorded_dynamic =
            matches!(&c.exp.task, Task::Continuous(t) if t.physics() == Physics::Dynamic);
        let checked = c.recorded.is_some()
            && self.world.is_none()
            && self.conditions.noise.is_none()
            && (!self.conditions.dynamic || recorded_dynamic);
        // a network's experiment (kind = "neural") records weights, not a chromosome
        let r = match c.network() {
            Some(net) => replay_controllers(&task, &[Network(&net)], c.noise_key()),
            None => {
                let team = c.team();
                let members: Vec<&gep_core::Phenotype> = team.iter().collect();
                replay_members(&task, &members, c.noise_key())
            }
        };
        if checked && r.fitness != c.best.fitness {
            bail!(
                "{}: replayed fitness {} differs from the recorded {} ({}, generation {}): the file and this gepbot disagree",
                c.source.display(),
                r.fitness,
                c.best.fitness,
                match &self.of {
                    ReplayOf::Team { team, .. } => format!("team-run {team}"),
                    ReplayOf::Run { run, .. } => format!("run {run}"),
                    ReplayOf::Chromosome { .. } => "the given chromosome".to_string(),
                },
                c.best.generation
            );
        }
        if let Some(svg) = &self.svg {
            files::write_new(svg, picture(&task, &r).as_bytes(), &inputs, self.force)?;
        }
        if let Some(out) = &self.mcap {
            write_replay_file(out, &c.header, &task, &r, self.force)?;
        }
        Ok(Replayed {
            controller: c,
            task,
            replay: r,
            checked,
        })
    }
}

/// The world file the controller's experiment reads, if it reads one (an input too): the
/// recorded path (absolute), or the given config's, from the config's folder.
fn world_file(c: &Controller, config: Option<&Path>) -> Option<PathBuf> {
    let recorded = crate::config::Config::parse(&c.header.config).ok()?;
    let file = recorded.world.file?;
    let base = config.and_then(Path::parent).unwrap_or(Path::new("."));
    Some(base.join(file))
}
