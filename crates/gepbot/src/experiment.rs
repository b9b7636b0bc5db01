//! What runs, as data: the experiment (genome, the problem in its world, test worlds, engine
//! parameters) and its task; `resolve` makes one from a config. All GEP and world logic stays
//! in gep-core and gep-sim.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use gep_core::coevolution::{PartnerChoice, TeamProblem};
use gep_core::{EngineConfig, Genome, Phenotype, Problem, Variation};
use gep_sim::SimError;
use gep_sim::continuous::{self, ContinuousTask, Noise, NoiseKey, TeamControl, noise_key};
use gep_sim::grid::{self, Room, WallFollowing};

/// The problem of an experiment: a grid room or a continuous world.
#[derive(Clone)]
pub enum Task {
    /// Wall following in a grid room.
    Grid(WallFollowing),
    /// A continuous world task.
    Continuous(ContinuousTask),
}

impl Problem for Task {
    fn evaluate(&self, p: &Phenotype, ctx: &mut gep_core::EvalContext) -> f64 {
        match self {
            Task::Grid(t) => t.evaluate(p, ctx),
            Task::Continuous(t) => t.evaluate(p, ctx),
        }
    }

    fn varies_by_generation(&self) -> bool {
        match self {
            Task::Grid(_) => false,
            Task::Continuous(t) => t.varies_by_generation(),
        }
    }

    fn behaviour_key(&self, p: &Phenotype) -> Option<Vec<u64>> {
        match self {
            Task::Grid(t) => t.behaviour_key(p),
            Task::Continuous(t) => t.behaviour_key(p),
        }
    }

    fn evaluate_behaviour(
        &self,
        p: &Phenotype,
        behaviour: &[u64],
        ctx: &mut gep_core::EvalContext,
    ) -> f64 {
        match self {
            Task::Grid(t) => t.evaluate_behaviour(p, behaviour, ctx),
            Task::Continuous(t) => t.evaluate_behaviour(p, behaviour, ctx),
        }
    }
}

impl Task {
    /// The success predicate: the task's maximum fitness.
    pub fn success(&self) -> f64 {
        match self {
            Task::Grid(t) => t.success_fitness(),
            Task::Continuous(t) => t.max_fitness(),
        }
    }

    /// What is scored, in the study's words (runs are comparable only on the same task).
    pub fn task_name(&self) -> &'static str {
        match self {
            Task::Grid(_) => "grid wall following",
            Task::Continuous(t) => t.task().name(),
        }
    }

    /// The world's name.
    pub fn world_name(&self) -> String {
        match self {
            Task::Grid(t) => t.room().name().to_string(),
            Task::Continuous(t) => t.world().name.clone(),
        }
    }

    /// Fitness of a phenotype (under the noise of `NoiseKey::default()`, if noisy).
    pub fn fitness(&self, p: &Phenotype) -> f64 {
        self.fitness_under(p, NoiseKey::default())
    }

    /// Fitness of a phenotype under the noise of `key`.
    pub fn fitness_under(&self, p: &Phenotype, key: NoiseKey) -> f64 {
        match self {
            Task::Grid(t) => t.fitness(p),
            Task::Continuous(t) => t.fitness_under(p, key),
        }
    }

    /// Fitness of a team whose member i runs `members[i]` under the noise of `key` (one
    /// member: every member runs it, as [`Task::fitness_under`]).
    pub fn members_fitness(&self, members: &[&Phenotype], key: NoiseKey) -> f64 {
        match (self, members) {
            (Task::Continuous(t), [_, _, ..]) => t.team_fitness_under(members, key),
            _ => self.fitness_under(members[0], key),
        }
    }

    /// The same task under other noise (grid rooms have none).
    pub fn under(&self, noise: Noise) -> Result<Task, SimError> {
        match self {
            Task::Grid(_) if noise.is_on() => Err(SimError::Setting {
                key: "noise",
                reason: "grid rooms have no noise; drop it".into(),
            }),
            Task::Grid(_) => Ok(self.clone()),
            Task::Continuous(t) => Ok(Task::Continuous(t.under(noise)?)),
        }
    }

    /// The noise its evaluations draw (none in grid rooms).
    pub fn noise(&self) -> Noise {
        match self {
            Task::Grid(_) => Noise::default(),
            Task::Continuous(t) => t.noise().clone(),
        }
    }

    /// The same task in another world (`--world`, test worlds).
    pub fn in_world(&self, name: &str) -> Result<Task, SimError> {
        if kind_differs(self, name) {
            let (this, other) = if is_grid_world(name) {
                ("continuous", continuous::CONTINUOUS_WORLDS.join(", "))
            } else {
                ("grid", grid::BUILTIN_ROOMS.join(", "))
            };
            return Err(SimError::World {
                name: name.to_string(),
                reason: format!(
                    "this run is in {}, a {this} world, and {name} is not; give one of {other}",
                    self.world_name()
                ),
            });
        }
        match self {
            Task::Grid(t) => Ok(Task::Grid(WallFollowing::with_params(
                Room::builtin(name).map_err(|_| SimError::UnknownWorld {
                    name: name.to_string(),
                    known: grid::BUILTIN_ROOMS.join(", "),
                })?,
                t.params().clone(),
            ))),
            Task::Continuous(t) => {
                let world = continuous::builtin(name).map_err(|_| SimError::UnknownWorld {
                    name: name.to_string(),
                    known: all_worlds(),
                })?;
                Ok(Task::Continuous(t.in_world(world)?))
            }
        }
    }
}

/// Whether `name` is a built-in world of the other kind than the task's.
fn kind_differs(t: &Task, name: &str) -> bool {
    match t {
        Task::Grid(_) => continuous::CONTINUOUS_WORLDS.contains(&name),
        Task::Continuous(..) => is_grid_world(name),
    }
}

/// Everything a run needs.
pub struct Experiment {
    /// Tree GP's initialisation and crossover instead of GEP's operators (`kind = "gp"`).
    pub variation: Option<Arc<dyn Variation>>,
    /// The genome every chromosome shares.
    pub genome: Genome,
    /// The training task.
    pub task: Task,
    /// The test tasks (generalization).
    pub tests: Vec<Task>,
    /// Engine parameters (success set to the task's predicate unless given).
    pub engine: EngineConfig,
    /// The sample tables the sensors read (`noise.table`), each once: what a run file
    /// records beside its config.
    pub sample_tables: Vec<SampleTableText>,
    /// A network and its optimiser instead of GEP (`kind = "neural"`); `genome` is then a
    /// one-gene placeholder no run evolves.
    pub neural: Option<crate::neural::spec::NeuralSpec>,
}

/// A sample table as an experiment read it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SampleTableText {
    /// The path the config gives (`noise.table.wall`, `noise.table.cylinder`): the name of
    /// its attachment in a run file.
    pub given: String,
    /// The file it names (the config's folder joined with `given`).
    pub path: PathBuf,
    /// Its text: the file's, or the run file's recorded copy.
    pub text: String,
}

/// The media type of a sample table attached to a run file.
pub const SAMPLE_TABLE_MEDIA_TYPE: &str = "text/x-gepbot-sample-table";

/// Sample tables recorded in a run file, by the path the recorded config gives.
pub type RecordedTables = BTreeMap<String, String>;

impl Experiment {
    /// The team problem of a co-evolved team (none for other experiments).
    pub fn coevolved(&self) -> Option<TeamTask> {
        match &self.task {
            Task::Continuous(t) if t.team().control == TeamControl::Coevolved => {
                Some(TeamTask { task: t.clone() })
            }
            _ => None,
        }
    }

    /// The roles evolved: one population each (one unless co-evolved).
    pub fn roles(&self) -> usize {
        self.coevolved().map_or(1, |t| t.roles())
    }
}

/// A co-evolved team's problem: the task scored for a team of one controller per role
/// (member i plays role i), on the task's physics.
#[derive(Clone)]
pub struct TeamTask {
    /// The task each member runs, with the team's size and partners.
    pub task: ContinuousTask,
}

impl TeamTask {
    /// The roles: one per member.
    pub fn roles(&self) -> usize {
        self.task.team().size
    }

    /// How partners are chosen.
    pub fn partners(&self) -> PartnerChoice {
        self.task.team().partners
    }
}

impl TeamTask {
    /// The fitness of the team whose member i runs `team[i]`, under the noise of `key`.
    pub fn fitness(&self, team: &[&Phenotype], key: NoiseKey) -> f64 {
        self.task.team_fitness_under(team, key)
    }
}

impl TeamProblem for TeamTask {
    fn evaluate_team(&self, team: &[&Phenotype], ctx: &mut gep_core::EvalContext) -> f64 {
        self.fitness(team, noise_key(ctx))
    }

    fn behaviour_key(&self, member: &Phenotype) -> Option<Vec<u64>> {
        Problem::behaviour_key(&self.task, member)
    }
}

/// Every built-in world's name, comma-separated.
pub fn all_worlds() -> String {
    let mut names: Vec<&str> = grid::BUILTIN_ROOMS.to_vec();
    names.extend(continuous::CONTINUOUS_WORLDS);
    names.join(", ")
}

/// Whether a name is a grid room.
pub fn is_grid_world(name: &str) -> bool {
    grid::BUILTIN_ROOMS.contains(&name)
}
