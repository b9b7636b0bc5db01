//! gepbot's worlds a step at a time, for `gepbot.envs` (Gymnasium and PettingZoo): a world
//! holds its task and the episode under way, stepped through gep-sim's step-at-a-time
//! episodes, which run the same member step as evolution's evaluations.

use std::path::Path;
use std::sync::Arc;

use gep_core::Phenotype;
use gep_sim::continuous::{
    Command, ContinuousTask, ControlMode, DynamicBody, EndReason, Episode, KinematicBody, NoiseKey,
    Physics, TaskKind,
};
use gep_sim::grid::{GridController, GridEpisode, Move, WallFollowing};
use gepbot::config::{Config, apply_sets};
use gepbot::experiment::Task;
use gepbot::resolve::{resolve, resolve_file};
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::Best;

/// A lone robot's episode on either body.
enum Solo<'a> {
    /// On the kinematic body.
    Kinematic(Box<Episode<'a, KinematicBody<'a>>>),
    /// On a rapier2d body.
    Dynamic(Box<Episode<'a, DynamicBody>>),
}

self_cell::self_cell!(
    /// A continuous task and a lone robot's episode in it.
    struct SoloCell {
        owner: Arc<ContinuousTask>,
        #[not_covariant]
        dependent: Solo,
    }
);

self_cell::self_cell!(
    /// A grid room's task and a start's walk in it.
    struct GridCell {
        owner: Arc<WallFollowing>,
        #[covariant]
        dependent: GridEpisode,
    }
);

/// `$e` on the episode of either body.
macro_rules! each {
    ($solo:expr, $e:ident => $body:expr) => {
        match $solo {
            Solo::Kinematic($e) => $body,
            Solo::Dynamic($e) => $body,
        }
    };
}

/// What a world is told to do in a step.
#[derive(Clone, Copy)]
pub(crate) enum Order {
    /// A continuous world's command.
    Command(Command),
    /// A grid room's move (`None`: no action).
    Move(Option<Move>),
}

/// The task of a world: continuous or a grid room.
#[derive(Clone)]
enum Kind {
    Continuous(Arc<ContinuousTask>),
    Grid(Arc<WallFollowing>),
}

/// The episode under way.
enum Running {
    Continuous(SoloCell),
    Grid(GridCell),
}

/// A config's task (its path, or its TOML text), with `sets` (`key=value`) applied and in
/// `world` if given.
pub(crate) fn config_task(
    path: Option<&Path>,
    text: Option<&str>,
    world: Option<&str>,
    sets: &[String],
) -> anyhow::Result<Task> {
    Ok(config_experiment(path, text, world, sets)?.task)
}

/// A config's experiment, as [`config_task`] reads it.
fn config_experiment(
    path: Option<&Path>,
    text: Option<&str>,
    world: Option<&str>,
    sets: &[String],
) -> anyhow::Result<gepbot::experiment::Experiment> {
    let mut config = match (path, text) {
        (Some(p), _) => Config::load_with(p, sets)?,
        (None, Some(t)) => {
            let t = apply_sets(t, sets).map_err(|e| anyhow::anyhow!("config: {e}"))?;
            Config::parse(&t).map_err(|e| anyhow::anyhow!("config: {e}"))?
        }
        (None, None) => anyhow::bail!("give a config's path or text"),
    };
    if let Some(w) = world {
        config.set_world(w).map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    let exp = match path {
        Some(p) => resolve_file(&config, p, &[])?,
        None => resolve(&config, Path::new(".")).map_err(|e| anyhow::anyhow!("config: {e}"))?,
    };
    Ok(exp)
}

/// A continuous task's observation columns: name, low, high (the readings, then the
/// task's extras).
pub(crate) fn columns(t: &ContinuousTask) -> Vec<(String, f32, f32)> {
    let terms = t.terminals();
    let reach = t.sensors().reach;
    let names = terms.alphabet.terminals();
    let mut cols: Vec<(String, f32, f32)> = (0..terms.count)
        .map(|i| {
            let name = names.get(i).map_or(format!("t{i}"), |n| n.name.clone());
            let (lo, hi) = if i < 8 || i == terms.near {
                (0.0, reach)
            } else if let Some(&(_, c)) = terms.constants.iter().find(|(k, _)| *k == i) {
                (c, c)
            } else {
                (f32::NEG_INFINITY, f32::INFINITY)
            };
            (name, lo, hi)
        })
        .collect();
    if let TaskKind::Foraging(p) = t.task() {
        // the battery drains to at most one step below empty (then the episode
        // ends) and holds at most the start's charge and every food source's gain
        let food = t.world().food.len() as f32;
        let battery = (-p.drain.abs(), p.battery + food * p.food_gain.max(0.0));
        if let Some(e) = terms.energy {
            cols[e] = ("E".into(), battery.0, battery.1);
        }
        cols.push(("battery".into(), battery.0, battery.1));
        cols.push(("food".into(), 0.0, food));
    }
    if t.mode() == ControlMode::DifferentialDrive {
        cols.push(("left".into(), 0.0, reach));
        cols.push(("right".into(), 0.0, reach));
    }
    cols
}

/// A member's observation: its `readings`, then the task's extras of its `state` and `food`
/// eaten.
pub(crate) fn observation(
    t: &ContinuousTask,
    readings: &[f32],
    state: &gep_sim::continuous::RobotState,
    food: usize,
) -> Vec<f32> {
    let mut obs = Vec::with_capacity(readings.len() + 4);
    observe(t, readings, state, food, &mut obs);
    obs
}

/// [`observation`], appended to `out`.
fn observe(
    t: &ContinuousTask,
    readings: &[f32],
    state: &gep_sim::continuous::RobotState,
    food: usize,
    out: &mut Vec<f32>,
) {
    out.extend_from_slice(readings);
    if let TaskKind::Foraging(_) = t.task() {
        out.push(state.battery);
        out.push(food as f32);
    }
    if t.mode() == ControlMode::DifferentialDrive {
        out.push(state.left);
        out.push(state.right);
    }
}

/// One gepbot world as an environment: its spaces, and an episode stepped a command at a
/// time (a lone robot in a continuous world, or a start's walk in a grid room).
#[pyclass(name = "World", module = "gepbot._native", unsendable)]
pub struct World {
    kind: Kind,
    running: Option<Running>,
    /// The fitness before the last step.
    fitness: f64,
    /// Where the readings end in an observation (task extras follow).
    readings: usize,
    /// Whether its wheel speeds may be negative: a network's (tanh × the top speed), where
    /// a GEP program's are readings.
    signed_wheels: bool,
}

impl World {
    /// A world for `task`; a task a lone robot's environment cannot represent is refused.
    fn of(task: Task, signed_wheels: bool) -> PyResult<Self> {
        let kind = match task {
            Task::Grid(t) => Kind::Grid(Arc::new(t)),
            Task::Continuous(t) => {
                if t.team().size > 1 {
                    return Err(PyValueError::new_err(format!(
                        "team.size = {}: a team's members step together; use gepbot.envs.parallel_env for teams, or team.size = 1",
                        t.team().size
                    )));
                }
                Kind::Continuous(Arc::new(t))
            }
        };
        let readings = match &kind {
            Kind::Continuous(t) => t.terminals().count,
            Kind::Grid(_) => 8,
        };
        Ok(World {
            kind,
            running: None,
            fitness: 0.0,
            readings,
            signed_wheels,
        })
    }

    /// Starts an episode from `start` under the noise of (`seed`, `generation`) in `trial`.
    pub(crate) fn open(
        &mut self,
        start: usize,
        seed: u64,
        generation: u64,
        trial: usize,
    ) -> PyResult<()> {
        // a start or trial that is not there leaves the episode under way as it was
        let bad = |e: gep_sim::SimError| PyValueError::new_err(e.to_string());
        self.running = Some(match &self.kind {
            Kind::Grid(t) => {
                Running::Grid(GridCell::try_new(t.clone(), |t| t.stepwise(start)).map_err(bad)?)
            }
            Kind::Continuous(t) => {
                let key = NoiseKey { seed, generation };
                let cell = SoloCell::try_new(t.clone(), |t| match t.physics() {
                    Physics::Dynamic => {
                        let r = t.robot();
                        let body = DynamicBody::new(t.world(), r.radius, r.mass, r.dt)
                            .with_sensors(t.sensors().angles);
                        (t.stepwise(body, start, key, trial)).map(|e| Solo::Dynamic(Box::new(e)))
                    }
                    Physics::Kinematic => (t.stepwise(t.kinematic_body(), start, key, trial))
                        .map(|e| Solo::Kinematic(Box::new(e))),
                });
                Running::Continuous(cell.map_err(bad)?)
            }
        });
        // what the start earns (a wall start's cell) is the first step's reward: the return
        // is the episode's whole fitness
        self.fitness = 0.0;
        Ok(())
    }

    /// Carries out `order`: the reward (the change of the fitness), terminated, truncated.
    pub(crate) fn advance(&mut self, order: Order) -> (f64, bool, bool) {
        match (&mut self.running, order) {
            (Some(Running::Grid(g)), Order::Move(m)) => {
                g.with_dependent_mut(|_, e| e.step(m));
            }
            (Some(Running::Continuous(c)), Order::Command(command)) => {
                c.with_dependent_mut(|_, solo| each!(solo, e => e.step(command)));
            }
            _ => {}
        }
        let fitness = self.running_fitness();
        let reward = fitness - self.fitness;
        self.fitness = fitness;
        let (done, why) = self.ending();
        let truncated = done && why == "steps";
        (reward, done && !truncated, truncated)
    }

    /// The order of a Python `action`, checked against the action space.
    pub(crate) fn order(&self, action: &Bound<'_, PyAny>) -> PyResult<Order> {
        match &self.kind {
            Kind::Grid(_) => Ok(Order::Move(World::grid_move(action)?)),
            Kind::Continuous(t) => Ok(Order::Command(World::command(
                t,
                self.signed_wheels,
                action,
            )?)),
        }
    }

    /// Whether the episode under way has ended (or none was started).
    pub(crate) fn ended(&self) -> bool {
        self.ending().0
    }

    /// Whether the world is a grid room.
    pub(crate) fn is_grid(&self) -> bool {
        matches!(self.kind, Kind::Grid(_))
    }

    /// A copy of the world with no episode under way.
    pub(crate) fn twin(&self) -> World {
        World {
            kind: self.kind.clone(),
            running: None,
            fitness: 0.0,
            readings: self.readings,
            signed_wheels: self.signed_wheels,
        }
    }

    /// The continuous task, if it is one.
    pub(crate) fn continuous(&self) -> Option<&ContinuousTask> {
        match &self.kind {
            Kind::Continuous(t) => Some(t),
            Kind::Grid(_) => None,
        }
    }

    /// The observation's columns: name, low, high.
    pub(crate) fn columns(&self) -> Vec<(String, f32, f32)> {
        match &self.kind {
            Kind::Grid(_) => (gep_sim::grid::SENSORS.iter())
                .map(|s| (s.to_string(), 0.0, 1.0))
                .collect(),
            Kind::Continuous(t) => columns(t),
        }
    }

    /// The observation of the episode under way.
    pub(crate) fn observation(&self) -> Vec<f32> {
        let mut obs = Vec::new();
        self.observe_into(&mut obs);
        obs
    }

    /// The observation of the episode under way, appended to `out`.
    pub(crate) fn observe_into(&self, out: &mut Vec<f32>) {
        match &self.running {
            None => out.extend(std::iter::repeat_n(0.0, self.columns().len())),
            Some(Running::Grid(g)) => {
                let mask = g.borrow_dependent().mask();
                out.extend((0..8).map(|i| f32::from((mask >> i) & 1)));
            }
            Some(Running::Continuous(c)) => c.with_dependent(|t, solo| {
                each!(solo, e => observe(t, e.readings(), e.state(), e.outcome().food, out))
            }),
        }
    }

    /// The fitness of the episode under way (once ended: its whole fitness).
    fn running_fitness(&self) -> f64 {
        match &self.running {
            None => 0.0,
            Some(Running::Grid(g)) => g.borrow_dependent().outcome().fitness,
            Some(Running::Continuous(c)) => {
                c.with_dependent(|_, solo| each!(solo, e => e.fitness()))
            }
        }
    }

    /// Whether the episode under way has ended, and why (`steps`: its steps ran out).
    fn ending(&self) -> (bool, &'static str) {
        match &self.running {
            None => (true, "not started"),
            Some(Running::Grid(g)) => {
                let g = g.borrow_dependent();
                let why = if g.outcome().idle { "idle" } else { "steps" };
                (g.done(), why)
            }
            Some(Running::Continuous(c)) => c.with_dependent(|_, solo| {
                each!(solo, e => {
                    let why = match e.outcome().end {
                        EndReason::Steps => "steps",
                        EndReason::Collision => "collision",
                        EndReason::Stagnation => "stagnation",
                        EndReason::Battery => "battery",
                    };
                    (e.done(), why)
                })
            }),
        }
    }

    /// The wheel speeds an action may give under differential drive: 0 to the sensors'
    /// reach, or from −reach when `signed` (a network's).
    fn wheel_range(t: &ContinuousTask, signed: bool) -> (f32, f32) {
        let reach = t.sensors().reach;
        (if signed { -reach } else { 0.0 }, reach)
    }

    /// The command of a continuous world's `action`, checked against its space (wheel
    /// speeds from −reach when `signed`: a network's).
    pub(crate) fn command(
        t: &ContinuousTask,
        signed: bool,
        action: &Bound<'_, PyAny>,
    ) -> PyResult<Command> {
        if t.mode() == ControlMode::DifferentialDrive {
            let v: Vec<f64> = match action.extract::<Vec<f64>>() {
                Ok(v) => v,
                Err(_) => {
                    return Err(PyValueError::new_err(format!(
                        "action {}: differential drive takes the two wheel speeds [left, right] (m/s)",
                        action.repr()?
                    )));
                }
            };
            let (low, reach) = World::wheel_range(t, signed);
            if v.len() != 2 || v.iter().any(|s| !(low as f64..=reach as f64).contains(s)) {
                return Err(PyValueError::new_err(format!(
                    "action {v:?} is outside the action space: two wheel speeds [left, right] in {low}..={reach} m/s"
                )));
            }
            return Ok(Command::Wheels(v[0] as f32, v[1] as f32));
        }
        let n = t.terminals().count;
        match action.extract::<i64>() {
            Ok(a) if (0..n as i64).contains(&a) => Ok(Command::Terminals([a as u16; 2])),
            _ => Err(PyValueError::new_err(format!(
                "action {} is outside Discrete({n}): give the index of a terminal of action_names",
                action.repr()?
            ))),
        }
    }

    /// The move of a grid room's `action` (4: no action).
    fn grid_move(action: &Bound<'_, PyAny>) -> PyResult<Option<Move>> {
        match action.extract::<i64>() {
            Ok(a @ 0..=3) => Ok(Some(Move::ALL[a as usize])),
            Ok(4) => Ok(None),
            _ => Err(PyValueError::new_err(format!(
                "action {} is outside Discrete(5): give 0..3 for MF, MB, MR, ML or 4 for no action",
                action.repr()?
            ))),
        }
    }
}

#[pymethods]
impl World {
    /// The world of a config (a path, or TOML text), with `sets` (`key=value`) applied and
    /// in `world` if given (or a dict given as JSON).
    #[staticmethod]
    #[pyo3(signature = (path=None, text=None, json=None, world=None, sets=Vec::new()))]
    fn from_config(
        path: Option<std::path::PathBuf>,
        text: Option<String>,
        json: Option<String>,
        world: Option<String>,
        sets: Vec<String>,
    ) -> PyResult<Self> {
        let text = match (text, json) {
            (Some(t), _) => Some(t),
            (None, Some(j)) => {
                let value: serde_json::Value = serde_json::from_str(&j)
                    .map_err(|e| PyValueError::new_err(format!("config: {e}")))?;
                let t: toml::Value = serde_json::from_value(value)
                    .map_err(|e| PyValueError::new_err(format!("config: {e}")))?;
                Some(
                    toml::to_string(&t)
                        .map_err(|e| PyValueError::new_err(format!("config: {e}")))?,
                )
            }
            (None, None) => None,
        };
        let exp = config_experiment(path.as_deref(), text.as_deref(), world.as_deref(), &sets)
            .map_err(crate::err)?;
        World::of(exp.task, exp.neural.is_some())
    }

    /// The world a recorded controller was evolved in, or `world`.
    #[staticmethod]
    #[pyo3(signature = (controller, world=None))]
    fn from_controller(controller: &Best, world: Option<&str>) -> PyResult<Self> {
        let network = controller.controller.exp.neural.is_some();
        World::of(controller.task(world)?, network)
    }

    /// What the environment needs to know: `kind` (continuous, grid), `task`, `world`,
    /// `control` (actions, sensor-velocity, differential-drive, grid), `columns` (the
    /// observation's names, lows and highs), `actions` (the names of a discrete action space;
    /// none under differential drive), `wheel_min` and `wheel_max`, `starts`, `steps`, `noise`, `size`
    /// (the scene's width and height).
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let cols = self.columns();
        d.set_item(
            "columns",
            cols.iter().map(|c| c.0.clone()).collect::<Vec<_>>(),
        )?;
        d.set_item("low", cols.iter().map(|c| c.1).collect::<Vec<_>>())?;
        d.set_item("high", cols.iter().map(|c| c.2).collect::<Vec<_>>())?;
        match &self.kind {
            Kind::Grid(t) => {
                d.set_item("kind", "grid")?;
                d.set_item("task", "grid wall following")?;
                d.set_item("world", t.room().name())?;
                d.set_item("control", "grid")?;
                d.set_item("actions", ["MF", "MB", "MR", "ML", "none"])?;
                d.set_item("starts", t.room().starts().len())?;
                d.set_item("steps", t.params().steps)?;
                d.set_item("noise", false)?;
                d.set_item("size", (t.room().width(), t.room().height()))?;
            }
            Kind::Continuous(t) => {
                d.set_item("kind", "continuous")?;
                d.set_item("task", Task::Continuous((**t).clone()).task_name())?;
                d.set_item("world", &t.world().name)?;
                let control = match t.mode() {
                    ControlMode::Actions { .. } => "actions",
                    ControlMode::SensorVelocity { .. } => "sensor-velocity",
                    ControlMode::DifferentialDrive => "differential-drive",
                };
                d.set_item("control", control)?;
                if t.mode() != ControlMode::DifferentialDrive {
                    let names: Vec<String> = (0..t.terminals().count)
                        .map(|i| cols[i].0.clone())
                        .collect();
                    d.set_item("actions", names)?;
                }
                let (low, high) = World::wheel_range(t, self.signed_wheels);
                d.set_item("wheel_min", low)?;
                d.set_item("wheel_max", high)?;
                d.set_item("starts", t.world().starts.len())?;
                d.set_item("steps", t.task().steps())?;
                d.set_item("noise", t.noise().is_on())?;
                d.set_item("size", (t.world().width, t.world().height))?;
            }
        }
        d.set_item("readings", self.readings)?;
        Ok(d)
    }

    /// Starts an episode from start `start`, under the noise of `seed` and `generation`
    /// (gepbot's noise key) in trial `trial`; its first observation.
    #[pyo3(signature = (start=0, seed=0, generation=0, trial=0))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        start: usize,
        seed: u64,
        generation: u64,
        trial: usize,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        self.open(start, seed, generation, trial)?;
        Ok(PyArray1::from_vec(py, self.observation()))
    }

    /// Carries out `action`: (observation, reward: the change of the task's fitness,
    /// terminated, truncated, fitness so far, why it ended).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        f64,
        &'static str,
    )> {
        let (done, why) = self.ending();
        if done {
            return Err(PyRuntimeError::new_err(format!(
                "step({}) after the episode ended ({why}): call reset() first",
                action.repr()?
            )));
        }
        let order = self.order(action)?;
        let (reward, terminated, truncated) = self.advance(order);
        let fitness = self.fitness;
        let why = self.ending().1;
        let done = terminated || truncated;
        Ok((
            PyArray1::from_vec(py, self.observation()),
            reward,
            terminated,
            truncated,
            fitness,
            if done { why } else { "" },
        ))
    }

    /// The robot's pose (x, y, heading in rad; a grid room's: column, row, heading).
    fn pose(&self) -> (f64, f64, f64) {
        match &self.running {
            None => (0.0, 0.0, 0.0),
            Some(Running::Grid(g)) => {
                let (g, t) = (g.borrow_dependent(), g.borrow_owner());
                let w = t.room().width();
                (
                    (g.cell() % w) as f64,
                    (g.cell() / w) as f64,
                    g.heading().radians(),
                )
            }
            Some(Running::Continuous(c)) => c.with_dependent(|_, solo| {
                let p = each!(solo, e => e.pose());
                (p.x as f64, p.y as f64, p.theta as f64)
            }),
        }
    }

    /// The scene as an RGB image (height × width × 3, uint8) `pixels` wide: the world's
    /// solids, food left, the robot and its rays (a grid room: walls, visited cells, robot).
    #[pyo3(signature = (pixels=400))]
    fn frame<'py>(&self, py: Python<'py>, pixels: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let image = match (&self.kind, &self.running) {
            (Kind::Continuous(t), running) => {
                let robot = match running {
                    Some(Running::Continuous(c)) => c.with_dependent(|_, solo| {
                        each!(solo, e => Some((e.pose(), e.readings()[..8].to_vec(), e.eaten().to_vec())))
                    }),
                    _ => None,
                };
                crate::render::continuous(t, robot, pixels)
            }
            (Kind::Grid(t), running) => {
                let walk = match running {
                    Some(Running::Grid(g)) => {
                        let g = g.borrow_dependent();
                        Some((g.cell(), g.heading(), g.visited().to_vec()))
                    }
                    _ => None,
                };
                crate::render::grid(t, walk, pixels)
            }
        };
        let (w, h, data) = image;
        let flat = PyArray1::from_vec(py, data);
        flat.reshape([h, w, 3])
    }
}

/// The action `controller` takes on `observation` (a world's observation of the task it was
/// evolved for): an index into the action names, or the two wheel speeds under differential
/// drive.
pub(crate) fn act<'py>(
    py: Python<'py>,
    controller: &Best,
    obs: &[f64],
) -> PyResult<Bound<'py, PyAny>> {
    let network = controller.controller.network();
    // a network's chromosome holds its weights and expresses no program
    let program: Phenotype;
    let brain = match &network {
        Some(net) => gep_sim::network::Controller::Network(net),
        None => {
            program = controller.controller.phenotype();
            gep_sim::network::Controller::Program(&program)
        }
    };
    match &controller.controller.exp.task {
        Task::Grid(_) => {
            if obs.len() != 8 || obs.iter().any(|&b| b != 0.0 && b != 1.0) {
                return Err(PyValueError::new_err(format!(
                    "observation {obs:?}: a grid room's observation is its 8 sensors, each 0 or 1"
                )));
            }
            let mask = (obs.iter().enumerate()).fold(0u8, |m, (i, &b)| m | ((b as u8) << i));
            let (m, _) = match brain {
                gep_sim::network::Controller::Network(net) => {
                    gep_sim::grid::network_controller(net).decide(mask)
                }
                gep_sim::network::Controller::Program(p) => GridController::new(p).decide(mask),
            };
            Ok(m.map_or(4, |m| m as usize).into_pyobject(py)?.into_any())
        }
        Task::Continuous(t) => {
            let n = t.terminals().count;
            let dd = t.mode() == ControlMode::DifferentialDrive;
            let extras = usize::from(matches!(t.task(), TaskKind::Foraging(_))) * 2;
            let want = n + extras + if dd { 2 } else { 0 };
            if obs.len() != want {
                return Err(PyValueError::new_err(format!(
                    "observation of length {}: this controller's world observes {want} values (its readings, then the task's extras)",
                    obs.len()
                )));
            }
            let readings: Vec<f32> = obs[..n].iter().map(|&x| x as f32).collect();
            let out = match t.controller_command(brain, &readings) {
                Command::Wheels(l, r) => {
                    return Ok(PyArray1::from_vec(py, vec![l as f64, r as f64]).into_any());
                }
                Command::Terminals(out) => out,
            };
            if dd {
                let wheel = |k: usize, kept: f64| {
                    if (out[k] as usize) < 8 {
                        readings[out[k] as usize] as f64
                    } else {
                        kept
                    }
                };
                let at = n + extras;
                let speeds = vec![wheel(0, obs[at]), wheel(1, obs[at + 1])];
                return Ok(PyArray1::from_vec(py, speeds).into_any());
            }
            Ok((out[0] as usize).into_pyobject(py)?.into_any())
        }
    }
}
