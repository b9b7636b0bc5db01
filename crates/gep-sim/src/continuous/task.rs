//! The continuous tasks and their fitness: obstacle avoidance (eq. 3.3), wall following in
//! the wall rooms, and foraging with a battery; one episode = one start, deterministic.

use std::sync::Arc;

use gep_core::{EvalContext, Op, Phenotype, Problem};
use serde::{Deserialize, Serialize};

use super::behaviour::{Diagram, behaviour_key, diagram};
use super::control::ControlMode;
use super::control::Decision;
use super::geometry::Geometry;
use super::noise::{Aggregate, Noise, NoiseDraw, NoiseKey};
use super::robot::Physics;
use super::robot::{Body, KinematicBody, RobotParams, RobotState};
use super::scoring::{Cap, Coordinates, MeasuredFrom, Scorer, ScoringMask, WallPoints};
use super::semantics::{DualPrimitives, Terminals};
use super::sensors::{SampledSensors, Sensors};
use super::stagnation::Stagnation;
use super::team_config::Team;
use super::world::{MAX_LATTICE_CELLS, lattice_cells};
use super::world::{Pose, World};
use crate::error::SimError;

/// Obstacle avoidance (eq. 3.3): +1 per step that ends in a coordinate cell not visited
/// before, a collision penalised and ending the run, a penalty for never leaving the start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AvoidanceParams {
    /// Control steps. Default 1000 (50 s).
    pub steps: usize,
    /// Added at a collision. Default −25.
    pub collision: f64,
    /// Whether a collision ends the run. Default true.
    pub stop_on_collision: bool,
    /// Added when the robot never left its start cell. Default −50.
    pub never_left: f64,
    /// Cell side (m) of the `cells` coordinates. Default: half a step at the mode's top speed.
    pub cell: Option<f32>,
    /// What a new coordinate is: `cells` (default) or `exact` positions.
    pub coordinates: Coordinates,
    /// The stagnation rule: `"none"` (default) or `{ seconds, distance, penalty }`.
    pub stagnation: Stagnation,
}

impl Default for AvoidanceParams {
    fn default() -> Self {
        AvoidanceParams {
            steps: 1000,
            collision: -25.0,
            stop_on_collision: true,
            never_left: -50.0,
            cell: None,
            coordinates: Coordinates::default(),
            stagnation: Stagnation::None,
        }
    }
}

/// Continuous wall following (eq. 4.2): +1 per new coordinate near a wall, capped per start
/// (or, the earlier reading, per wall-adjacent 1 m cell entered); a collision or stagnation
/// is penalised and ends the start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallParams {
    /// Control steps per start. Default 1000 (50 s).
    pub steps: usize,
    /// Added at a collision (which ends the start). Default −5.
    pub collision: f64,
    /// Added when the robot has not moved for `stagnation_steps`. Default −10.
    pub stagnation: f64,
    /// Steps without odometry that count as stagnation. Default 100 (5 s).
    pub stagnation_steps: usize,
    /// `coordinates` near a wall (default) or the grid twin's wall-adjacent `cells`.
    pub points: WallPoints,
    /// Side of a coordinate (m). Default 0.1.
    pub resolution: f32,
    /// A coordinate scores within this distance of a wall (m). Default 1.0.
    pub distance: f32,
    /// The distance is from the robot's `centre` (default) or its `edge`.
    pub measured_from: MeasuredFrom,
    /// Points per start are capped at the room's wall-adjacent `cells` (default) or `none`.
    pub cap: Cap,
}

impl Default for WallParams {
    fn default() -> Self {
        WallParams {
            steps: 1000,
            collision: -5.0,
            stagnation: -10.0,
            stagnation_steps: 100,
            points: WallPoints::default(),
            resolution: 0.1,
            distance: 1.0,
            measured_from: MeasuredFrom::default(),
            cap: Cap::default(),
        }
    }
}

/// Foraging: eq. 3.3 while a battery drains and food recharges it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ForagingParams {
    /// Longest life in control steps. Default 3000.
    pub steps: usize,
    /// Added at a collision (which ends the run). Default −25.
    pub collision: f64,
    /// Added when the robot does not move in its first `idle_steps`. Default −50.
    pub idle_penalty: f64,
    /// Steps without moving that end the run. Default 100 (5 s).
    pub idle_steps: usize,
    /// Battery at the start. Default 1.0.
    pub battery: f32,
    /// Battery lost per step. Default 0.001.
    pub drain: f32,
    /// Battery gained per food source. Default 0.2.
    pub food_gain: f32,
    /// Cell side (m) of the `cells` coordinates. Default: half a step at the mode's top speed.
    pub cell: Option<f32>,
    /// What a new coordinate is: `cells` (default) or `exact` positions.
    pub coordinates: Coordinates,
}

impl Default for ForagingParams {
    fn default() -> Self {
        ForagingParams {
            steps: 3000,
            collision: -25.0,
            idle_penalty: -50.0,
            idle_steps: 100,
            battery: 1.0,
            drain: 0.001,
            food_gain: 0.2,
            cell: None,
            coordinates: Coordinates::default(),
        }
    }
}

/// Dispersion (beyond the study, for teams): +1 per member and step while it is at least
/// `distance` from every teammate and `clearance` from every wall; a collision is penalised
/// and stops that member.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DispersionParams {
    /// Control steps. Default 1000 (50 s).
    pub steps: usize,
    /// Added at a member's collision (which stops it). Default −25.
    pub collision: f64,
    /// Least distance (m) between robot centres that counts as dispersed. Default 3.0.
    pub distance: f32,
    /// Least distance (m) from a robot's rim to a wall that counts as clear. Default 0.5.
    pub clearance: f32,
}

impl Default for DispersionParams {
    fn default() -> Self {
        DispersionParams {
            steps: 1000,
            collision: -25.0,
            distance: 3.0,
            clearance: 0.5,
        }
    }
}

/// Which task a continuous world is scored on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum TaskKind {
    /// Obstacle avoidance from the world's first start pose.
    ObstacleAvoidance(AvoidanceParams),
    /// Wall following from every start pose of a wall room.
    WallFollowing(WallParams),
    /// Foraging from the world's first start pose (with a team: food shared).
    Foraging(ForagingParams),
    /// Dispersion of a team (beyond the study).
    Dispersion(DispersionParams),
}

impl TaskKind {
    /// What is scored, in the study's words (runs are comparable only on the same task).
    pub fn name(&self) -> &'static str {
        match self {
            TaskKind::ObstacleAvoidance(_) => "obstacle avoidance",
            TaskKind::WallFollowing(_) => "continuous wall following",
            TaskKind::Foraging(_) => "foraging",
            TaskKind::Dispersion(_) => "dispersion",
        }
    }

    /// What a kinematic control step of this task costs, relative to the others (measured
    /// over a full `gepbot study`, 2 cores, 2026-12-18): obstacle avoidance and foraging
    /// evaluate their whole episodes, tree GP's programs (`tree_gp`) are not cached.
    pub fn step_cost(&self, tree_gp: bool) -> f64 {
        match self {
            TaskKind::ObstacleAvoidance(_) if tree_gp => 60.0,
            TaskKind::ObstacleAvoidance(_) => 5.0,
            TaskKind::WallFollowing(_) => 1.3,
            TaskKind::Foraging(_) => 23.0,
            TaskKind::Dispersion(_) => 23.0,
        }
    }

    /// Whether an episode remembers every position it visits (exact coordinates), so that its
    /// memory grows with its steps.
    pub fn remembers_positions(&self) -> bool {
        match self {
            TaskKind::ObstacleAvoidance(p) => p.coordinates == Coordinates::Exact,
            TaskKind::Foraging(p) => p.coordinates == Coordinates::Exact,
            TaskKind::Dispersion(_) => true,
            TaskKind::WallFollowing(_) => false,
        }
    }

    /// Control steps of one start (the longest life in foraging).
    pub fn steps(&self) -> usize {
        match self {
            TaskKind::ObstacleAvoidance(p) => p.steps,
            TaskKind::WallFollowing(p) => p.steps,
            TaskKind::Foraging(p) => p.steps,
            TaskKind::Dispersion(p) => p.steps,
        }
    }

    /// The penalty of a collision.
    pub fn collision(&self) -> f64 {
        match self {
            TaskKind::ObstacleAvoidance(p) => p.collision,
            TaskKind::WallFollowing(p) => p.collision,
            TaskKind::Foraging(p) => p.collision,
            TaskKind::Dispersion(p) => p.collision,
        }
    }

    /// Checks the parameters that have a range (steps, wall coordinates, the stagnation rule).
    pub fn check(&self) -> Result<(), SimError> {
        let bad = |key, reason: String| Err(SimError::Parameter { key, reason });
        if self.steps() == 0 {
            return bad(
                "steps",
                "must be at least 1 (the study's 1000, 3000 in foraging)".into(),
            );
        }
        let cell = match self {
            TaskKind::ObstacleAvoidance(p) => p.cell,
            TaskKind::Foraging(p) => p.cell,
            _ => None,
        };
        if let Some(c) = cell
            && !(c.is_finite() && c > 0.0)
        {
            return bad(
                "cell",
                format!("{c} must be a positive side in m (the study's default: half a step)"),
            );
        }
        match self {
            TaskKind::WallFollowing(p) => {
                if !(p.resolution.is_finite() && p.resolution > 0.0) {
                    return bad(
                        "resolution",
                        format!(
                            "{} must be a positive side in m (the study's 0.1)",
                            p.resolution
                        ),
                    );
                }
                if !(p.distance.is_finite() && p.distance >= 0.0) {
                    return bad(
                        "distance",
                        format!(
                            "{} must be a distance in m, 0 or more (the study's 1.0)",
                            p.distance
                        ),
                    );
                }
            }
            TaskKind::ObstacleAvoidance(p) => {
                if let Some(r) = p.stagnation.rule()
                    && !(r.seconds.is_finite()
                        && r.seconds > 0.0
                        && r.distance.is_finite()
                        && r.distance >= 0.0)
                {
                    return bad(
                        "stagnation",
                        "seconds must be positive and distance 0 or more, e.g. { seconds = 5.0, distance = 0.01, penalty = -50.0 }".into(),
                    );
                }
            }
            TaskKind::Foraging(_) => {}
            TaskKind::Dispersion(p) => {
                for (key, v) in [("distance", p.distance), ("clearance", p.clearance)] {
                    if !(v.is_finite() && v >= 0.0) {
                        return bad(key, format!("{v} must be a distance in m, 0 or more"));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Why an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndReason {
    /// All steps were run.
    Steps,
    /// The robot collided.
    Collision,
    /// The robot did not move for too long.
    Stagnation,
    /// The battery ran out.
    Battery,
}

/// One control step of a recorded episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Step number from 0.
    pub step: usize,
    /// Pose after the step.
    pub pose: Pose,
    /// The 8 readings the program saw.
    pub readings: [f32; 8],
    /// The terminal(s) the program returned (second: right wheel).
    pub action: [u16; 2],
    /// The gene that produced the result.
    pub gene: usize,
    /// Fitness so far.
    pub fitness: f64,
    /// Battery after the step.
    pub battery: f32,
    /// Whether the step collided.
    pub collided: bool,
    /// Index of the food source eaten this step.
    pub ate: Option<usize>,
}

/// Which readings an episode computes.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sensing {
    /// Bit i: sensor i is cast.
    pub(super) used: u8,
    /// Whether NEAR (the smallest reading) is computed.
    pub(super) near: bool,
}

impl Sensing {
    /// No reading.
    pub(super) const NONE: Sensing = Sensing {
        used: 0,
        near: false,
    };

    /// The readings of either.
    pub(super) fn union(self, other: Sensing) -> Sensing {
        Sensing {
            used: self.used | other.used,
            near: self.near || other.near,
        }
    }

    /// Every reading.
    pub(super) const ALL: Sensing = Sensing {
        used: u8::MAX,
        near: true,
    };
}

/// What one episode (one start) earned.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeOutcome {
    /// Fitness of the episode.
    pub fitness: f64,
    /// Steps run.
    pub steps: usize,
    /// Collisions.
    pub collisions: usize,
    /// Food sources eaten.
    pub food: usize,
    /// Why it ended.
    pub end: EndReason,
    /// Steps each gene produced the result.
    pub gene_use: Vec<usize>,
    /// Distance travelled (m).
    pub odometry: f32,
}

/// A continuous world, a robot, a control mode and a task: a gep-core problem.
#[derive(Clone, Debug)]
pub struct ContinuousTask {
    pub(super) world: Arc<World>,
    pub(super) scene: Arc<Geometry>,
    pub(super) robot: RobotParams,
    pub(super) mode: ControlMode,
    pub(super) task: TaskKind,
    pub(super) terminals: Arc<Terminals>,
    wall_mask: Option<Arc<ScoringMask>>,
    pub(super) sensors: Sensors,
    pub(super) noise: Arc<Noise>,
    sampled: Option<Arc<SampledSensors>>,
    pub(super) team: Team,
    pub(super) physics: Physics,
}

/// What every trial of an evaluation earned: `outcomes[trial][start]`, and the fitness they
/// make together.
#[derive(Clone, Debug, PartialEq)]
pub struct Trials {
    /// Each trial's episodes, one per start.
    pub outcomes: Vec<Vec<EpisodeOutcome>>,
    /// The fitness: each trial's sum over starts, aggregated over the trials.
    pub fitness: f64,
}

impl ContinuousTask {
    /// The task `task` in `world` for a robot driven in `mode` by programs over `terminals`.
    pub fn new(
        world: World,
        robot: RobotParams,
        mode: ControlMode,
        task: TaskKind,
        terminals: Terminals,
    ) -> Result<Self, SimError> {
        world.check(robot.radius)?;
        task.check()?;
        Sensors::check(&robot)?;
        let sensors = Sensors::of(&robot);
        if let TaskKind::WallFollowing(_) = task
            && (world.cell_size.is_none() || world.wall_cells.is_empty())
        {
            return Err(SimError::World {
                name: world.name.clone(),
                reason: "wall following needs a room with cell_size and wall_cells (wall2..wall5)"
                    .into(),
            });
        }
        if let TaskKind::Foraging(_) = task
            && terminals.energy.is_none()
        {
            return Err(SimError::Controller(
                "foraging needs the energy terminal E".into(),
            ));
        }
        let top = mode.top_speed(&robot);
        let reach = sensors.reach + robot.radius + top * robot.dt + 0.1;
        let scene = Geometry::new(&world, reach);
        for (i, p) in world.starts.iter().enumerate() {
            let outside =
                !(0.0..=world.width).contains(&p.x) || !(0.0..=world.height).contains(&p.y);
            if outside || scene.overlaps(scene.near(p.x, p.y), p.x, p.y, robot.radius) {
                return Err(SimError::World {
                    name: world.name.clone(),
                    reason: format!(
                        "start pose {} at ({}, {}) puts the robot (radius {} m) in a wall or obstacle; move it",
                        i + 1,
                        p.x,
                        p.y,
                        robot.radius
                    ),
                });
            }
        }
        if let Some((key, side)) = lattice_side(&task, &world, &robot, mode) {
            check_lattice(key, side, &world, 1)?;
        }
        let wall_mask = match &task {
            TaskKind::WallFollowing(p) => Some(Arc::new(wall_mask(&world, &scene, &robot, p))),
            _ => None,
        };
        Ok(ContinuousTask {
            world: Arc::new(world),
            scene: Arc::new(scene),
            robot,
            mode,
            task,
            terminals: Arc::new(terminals),
            wall_mask,
            sensors,
            noise: Arc::new(Noise::default()),
            sampled: None,
            team: Team::default(),
            physics: Physics::Kinematic,
        })
    }

    /// The same task scored under `noise` (checked), its sampled sensors read from `sampled`.
    pub fn with_noise(
        mut self,
        noise: Noise,
        sampled: Option<SampledSensors>,
    ) -> Result<Self, SimError> {
        noise.check()?;
        if self.sensors.sampled != 0 && sampled.is_none() {
            return Err(SimError::Setting {
                key: "noise.table",
                reason: "sensors of kind `sampled` read a sample table: give noise.table = { wall = \"file.sample\" }".into(),
            });
        }
        self.noise = Arc::new(noise);
        self.sampled = sampled.map(Arc::new);
        Ok(self)
    }

    /// The noise its evaluations draw.
    pub fn noise(&self) -> &Noise {
        &self.noise
    }

    /// The sensors' layout.
    pub fn sensors(&self) -> &Sensors {
        &self.sensors
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The static scene.
    pub fn scene(&self) -> &Geometry {
        &self.scene
    }

    /// The robot's parameters.
    pub fn robot(&self) -> &RobotParams {
        &self.robot
    }

    /// The control mode.
    pub fn mode(&self) -> ControlMode {
        self.mode
    }

    /// The task.
    pub fn task(&self) -> &TaskKind {
        &self.task
    }

    /// The terminal layout.
    pub fn terminals(&self) -> &Terminals {
        &self.terminals
    }

    /// The same task in another world (for generalization tests).
    pub fn in_world(&self, world: World) -> Result<Self, SimError> {
        let mut t = ContinuousTask::new(
            world,
            self.robot,
            self.mode,
            self.task.clone(),
            (*self.terminals).clone(),
        )?;
        t.noise = self.noise.clone();
        t.sampled = self.sampled.clone();
        t.physics = self.physics;
        t.with_team(self.team.clone())
    }

    /// The same task in the same world under other noise (the sampled sensors kept).
    pub fn under(&self, noise: Noise) -> Result<Self, SimError> {
        noise.check()?;
        let mut t = self.clone();
        t.noise = Arc::new(noise);
        Ok(t)
    }

    /// The start poses an evaluation runs from.
    pub fn starts(&self) -> &[Pose] {
        match self.task {
            TaskKind::WallFollowing(_) => &self.world.starts,
            _ => &self.world.starts[..1],
        }
    }

    /// The highest fitness possible: the success predicate (a team's: its members' sum).
    pub fn max_fitness(&self) -> f64 {
        let members = self.team.size as f64;
        match &self.task {
            TaskKind::ObstacleAvoidance(p) => members * p.steps as f64,
            TaskKind::WallFollowing(_) => {
                (self.world.starts.len() * self.world.wall_cells.len()) as f64
            }
            TaskKind::Foraging(p) => members * p.steps as f64,
            TaskKind::Dispersion(p) => members * p.steps as f64,
        }
    }

    pub(super) fn cell_side(&self, explicit: Option<f32>) -> f32 {
        explicit.unwrap_or(0.5 * self.mode.top_speed(&self.robot) * self.robot.dt)
    }

    /// Runs every start (a team: the team) on the task's physics, reporting each step with
    /// its start's (member's) index (the first trial's, under the noise of
    /// `NoiseKey::default()`).
    pub fn run(
        &self,
        phenotype: &Phenotype,
        mut observe: impl FnMut(usize, &StepRecord),
    ) -> Vec<EpisodeOutcome> {
        let mut trials = self.trials(phenotype, NoiseKey::default(), |t, i, r| {
            if t == 0 {
                observe(i, r)
            }
        });
        trials.outcomes.swap_remove(0)
    }

    /// The kinematic body of this task's robot.
    pub fn kinematic_body(&self) -> KinematicBody<'_> {
        KinematicBody::with_sensors(&self.scene, self.robot.radius, self.sensors.angles)
    }

    /// The same task on `physics` (the one place the body is chosen).
    pub fn with_physics(mut self, physics: Physics) -> Result<Self, SimError> {
        #[cfg(not(feature = "dynamic"))]
        if physics == Physics::Dynamic {
            return Err(SimError::Setting {
                key: "physics",
                reason: "\"dynamic\" needs gep-sim's feature `dynamic` (rapier2d): build with it or give physics = \"kinematic\"".into(),
            });
        }
        self.physics = physics;
        Ok(self)
    }

    /// The body that carries the robots.
    pub fn physics(&self) -> Physics {
        self.physics
    }

    /// The noise of trial `trial` from start `start`, when there is noise.
    pub(super) fn draw(&self, key: NoiseKey, start: usize, trial: usize) -> Option<NoiseDraw<'_>> {
        self.noise
            .is_on()
            .then(|| NoiseDraw::new(&self.noise, key, start, trial))
    }

    /// The trials' fitness combined (one trial: its own).
    pub(super) fn aggregate(&self, trials: impl Iterator<Item = f64>) -> f64 {
        if self.noise.trials == 1 {
            return trials.sum();
        }
        match self.noise.aggregate {
            Aggregate::Mean => trials.sum::<f64>() / self.noise.trials as f64,
            Aggregate::Min => trials.fold(f64::INFINITY, f64::min),
        }
    }

    /// The fitness: the sum over starts (over noisy trials, aggregated, drawn with the noise
    /// of `NoiseKey::default()`).
    pub fn fitness(&self, phenotype: &Phenotype) -> f64 {
        self.fitness_under(phenotype, NoiseKey::default())
    }

    /// The fitness under the noise of `key`.
    pub fn fitness_under(&self, phenotype: &Phenotype, key: NoiseKey) -> f64 {
        let diagram = diagram(&self.terminals, phenotype, self.mode.outputs());
        self.fitness_by(phenotype, diagram, key)
    }

    /// The fitness, deciding by `diagram` (the program's own) where there is one.
    fn fitness_by(&self, phenotype: &Phenotype, diagram: Option<Diagram>, key: NoiseKey) -> f64 {
        let sensing = match &diagram {
            Some(d) => self.diagram_sensing(d),
            None => self.sensing(phenotype),
        };
        let decide = |readings: &[f32], c: &mut Decision| match &diagram {
            Some(d) => {
                d.decide(readings, &mut c.out);
                0
            }
            None => self.decide(phenotype, readings, &mut c.out),
        };
        let programs = vec![phenotype; if self.is_team() { self.team.size } else { 1 }];
        self.fitness_with(&programs, key, sensing, &mut |_, r, c| decide(r, c))
    }

    /// The fitness of the team (a lone robot: of every start) whose member i runs
    /// `programs[i]` (a homogeneous team: all the same), member i deciding by
    /// `decide(i, readings, out)`, casting the rays of `sensing`; on dynamic bodies every
    /// step of every ray, as an observed episode.
    pub(super) fn fitness_with(
        &self,
        programs: &[&Phenotype],
        key: NoiseKey,
        sensing: Sensing,
        decide: &mut impl FnMut(usize, &[f32], &mut Decision) -> usize,
    ) -> f64 {
        if self.physics == Physics::Dynamic {
            return self.team_trials(programs, key, |_, _, _| {}).fitness;
        }
        let genes = programs.iter().map(|p| p.genes()).max().unwrap_or(1);
        let trials = (0..self.noise.trials).map(|t| {
            let o = self.trial(
                (programs.len(), genes),
                key,
                t,
                sensing,
                &mut *decide,
                None::<fn(usize, &StepRecord)>,
            );
            o.iter().map(|e| e.fitness).sum()
        });
        self.aggregate(trials)
    }

    /// The sensors a program can read (the terminals in its expressed code; all of them when
    /// it reads NEAR), so that an unobserved episode casts only those rays.
    pub(super) fn sensing(&self, phenotype: &Phenotype) -> Sensing {
        let terminals = phenotype.ops().iter().filter_map(|op| match *op {
            Op::Terminal(t) | Op::FixedConstant(t, _) => Some(t.0),
            _ => None,
        });
        self.sensing_of(terminals)
    }

    /// The sensors a decision diagram reads: those it compares, and those it returns when the
    /// control mode reads the returned terminal's value.
    pub(super) fn diagram_sensing(&self, diagram: &Diagram) -> Sensing {
        let (compared, returned) = diagram.terminals();
        let reads_returned = !matches!(self.mode, ControlMode::Actions { .. });
        let returned = returned.into_iter().filter(|_| reads_returned);
        self.sensing_of(compared.into_iter().chain(returned))
    }

    /// The rays to cast for readings of `terminals` (all of them when NEAR is among them).
    fn sensing_of(&self, terminals: impl Iterator<Item = u16>) -> Sensing {
        let mut used = 0u8;
        let mut near = false;
        for t in terminals {
            let i = t as usize;
            if i < 8 {
                used |= 1 << i;
            } else if i == self.terminals.near {
                near = true;
            }
        }
        if near {
            used = u8::MAX;
        }
        Sensing { used, near }
    }

    /// One episode from `start` on any body (kinematic or dynamic), observed.
    pub fn episode<B: Body>(
        &self,
        phenotype: &Phenotype,
        body: &mut B,
        start: Pose,
        mut observe: impl FnMut(&StepRecord),
    ) -> EpisodeOutcome {
        let decide = |_: usize, r: &[f32], d: &mut Decision| self.decide(phenotype, r, &mut d.out);
        let observe = Some(|_: usize, r: &StepRecord| observe(r));
        self.solo_episode(
            body,
            start,
            phenotype.genes(),
            Sensing::ALL,
            None,
            decide,
            observe,
        )
    }

    /// Whether an episode drawing `noise` is the study's robot in a noiseless world: no
    /// reading or wheel to change.
    #[inline(always)]
    pub(super) fn plain(&self, noise: &Option<NoiseDraw<'_>>) -> bool {
        noise.is_none()
            && self.sampled.is_none()
            && self.sensors.uniform
            && self.robot.top_speed.is_none()
    }

    /// Turns the rays' distances (cast to the longest range) into the readings of sensors
    /// `used`: each capped at its own range, the sampled ones from the table, then the noise.
    #[inline]
    pub(super) fn read_sensors(
        &self,
        pose: Pose,
        rays: &mut [f32; 8],
        used: u8,
        noise: &mut Option<NoiseDraw<'_>>,
    ) {
        let s = &self.sensors;
        if !s.uniform {
            for (r, &range) in rays.iter_mut().zip(&s.ranges) {
                *r = r.min(range);
            }
        }
        if let Some(table) = &self.sampled {
            table.read(&self.scene, pose, self.robot.radius, s, rays);
        }
        if let Some(d) = noise {
            d.readings(rays, &s.ranges, used);
        }
    }

    /// The velocities and turn the wheels carry out: the commanded ones with the wheels'
    /// noise, each wheel within the robot's top speed.
    #[inline]
    pub(super) fn wheels(
        &self,
        state: &RobotState,
        turn: f32,
        noise: &mut Option<NoiseDraw<'_>>,
    ) -> (f32, f32, f32) {
        let wb = self.robot.wheel_base;
        let (v, omega, turn) = match noise {
            Some(d) => d.wheels(state.v, state.omega, turn, wb),
            None => (state.v, state.omega, turn),
        };
        match self.robot.top_speed {
            None => (v, omega, turn),
            Some(top) => {
                let half = 0.5 * omega * wb;
                let (l, r) = ((v - half).clamp(-top, top), (v + half).clamp(-top, top));
                (0.5 * (l + r), (r - l) / wb, turn)
            }
        }
    }

    /// The points of a new episode for moving to new ground.
    pub(super) fn scorer(&self) -> Scorer<'_> {
        let (coordinates, cell) = match &self.task {
            TaskKind::WallFollowing(_) => {
                let mask = self.wall_mask.as_deref().expect("wall tasks have a mask");
                return Scorer::masked(mask);
            }
            TaskKind::ObstacleAvoidance(p) => (p.coordinates, p.cell),
            TaskKind::Foraging(p) => (p.coordinates, p.cell),
            TaskKind::Dispersion(_) => (Coordinates::Exact, None),
        };
        match coordinates {
            Coordinates::Cells => Scorer::cells(&self.world, self.cell_side(cell)),
            Coordinates::Exact => Scorer::exact(self.task.steps()),
        }
    }

    /// Runs the program on the readings: the returned terminal(s) in `out`, and the gene
    /// that produced the result.
    #[inline]
    pub fn decide(&self, phenotype: &Phenotype, readings: &[f32], out: &mut [u16; 2]) -> usize {
        if self.mode.outputs() == 2 && phenotype.outputs() == 2 {
            phenotype.eval_outputs(&DualPrimitives, readings, out);
            0
        } else {
            let (v, g) = phenotype.eval_traced(&DualPrimitives, readings);
            *out = [v, v];
            g
        }
    }

    /// The food sources the body touches at `pose` that were not eaten yet (now eaten).
    pub(super) fn eat<'a>(
        &'a self,
        pose: Pose,
        eaten: &'a mut [bool],
    ) -> impl Iterator<Item = usize> + 'a {
        let reach = self.robot.radius + self.world.food_radius;
        self.world
            .food
            .iter()
            .enumerate()
            .filter_map(move |(k, f)| {
                let (dx, dy) = (f[0] - pose.x, f[1] - pose.y);
                let touch = !eaten[k] && dx * dx + dy * dy <= reach * reach;
                eaten[k] |= touch;
                touch.then_some(k)
            })
    }

    pub(super) fn stops_on_collision(&self) -> bool {
        match &self.task {
            TaskKind::ObstacleAvoidance(p) => p.stop_on_collision,
            _ => true,
        }
    }

    /// The task's stop rules after `step` with `still` steps without moving.
    pub(super) fn stop_rule(
        &self,
        o: &mut EpisodeOutcome,
        step: usize,
        still: usize,
        battery: f32,
    ) -> Option<EndReason> {
        match &self.task {
            TaskKind::ObstacleAvoidance(_) | TaskKind::Dispersion(_) => None,
            TaskKind::WallFollowing(p) => (still >= p.stagnation_steps).then(|| {
                o.fitness += p.stagnation;
                EndReason::Stagnation
            }),
            TaskKind::Foraging(p) => {
                if still >= p.idle_steps {
                    if step + 1 == still {
                        o.fitness += p.idle_penalty;
                    }
                    Some(EndReason::Stagnation)
                } else if battery <= 0.0 {
                    Some(EndReason::Battery)
                } else {
                    None
                }
            }
        }
    }
}

/// The key and side (m) of the lattice an episode of `task` marks its visited coordinates on
/// (a wall room's scoring mask too), for `robot` driven in `mode`; `None` for exact
/// coordinates, which need none. The key is the one that sets the side: `task.cell` (given
/// or, by default, half a step at the mode's top speed), `task.resolution`, or the room's
/// `cell_size`.
pub fn lattice_side(
    task: &TaskKind,
    world: &World,
    robot: &RobotParams,
    mode: ControlMode,
) -> Option<(&'static str, f32)> {
    let (coordinates, cell) = match task {
        TaskKind::WallFollowing(p) => {
            return Some(match p.points {
                WallPoints::Coordinates => ("task.resolution", p.resolution),
                WallPoints::Cells => ("world.cell_size", world.cell_size.unwrap_or(1.0)),
            });
        }
        TaskKind::ObstacleAvoidance(p) => (p.coordinates, p.cell),
        TaskKind::Foraging(p) => (p.coordinates, p.cell),
        TaskKind::Dispersion(_) => return None,
    };
    (coordinates == Coordinates::Cells).then(|| {
        (
            "task.cell",
            cell.unwrap_or(0.5 * mode.top_speed(robot) * robot.dt),
        )
    })
}

/// Refuses a lattice of `side` over `world` whose cells, one lattice per member of a team of
/// `members`, exceed [`MAX_LATTICE_CELLS`] (a side of 0 or 10^-9 m asked for exabytes).
pub(super) fn check_lattice(
    key: &'static str,
    side: f32,
    world: &World,
    members: usize,
) -> Result<(), SimError> {
    let cells = lattice_cells(world.width, world.height, side) * members as f64;
    if cells > MAX_LATTICE_CELLS {
        return Err(SimError::Setting {
            key,
            reason: format!(
                "cells of {side} m over the {} × {} m world make {cells:.1e} cells to mark{}, more than 2^26 (64 MiB); give a larger side",
                world.width,
                world.height,
                if members > 1 { " for the team" } else { "" }
            ),
        });
    }
    Ok(())
}

/// The cells that score in a wall room under the reading of `p` (checked by
/// [`TaskKind::check`]).
fn wall_mask(world: &World, scene: &Geometry, robot: &RobotParams, p: &WallParams) -> ScoringMask {
    let side = world.cell_size.unwrap_or(1.0);
    if p.points == WallPoints::Cells {
        return ScoringMask::wall_cells(world, side);
    }
    let within = match p.measured_from {
        MeasuredFrom::Centre => p.distance,
        MeasuredFrom::Edge => p.distance + robot.radius,
    };
    let cap = match p.cap {
        Cap::Cells => Some(world.wall_cells.len()),
        Cap::None => None,
    };
    ScoringMask::near_walls(world, scene, p.resolution, within, cap)
}

impl Problem for ContinuousTask {
    fn evaluate(&self, phenotype: &Phenotype, ctx: &mut EvalContext) -> f64 {
        self.fitness_under(phenotype, noise_key(ctx))
    }

    fn varies_by_generation(&self) -> bool {
        self.noise.is_on()
    }

    fn behaviour_key(&self, phenotype: &Phenotype) -> Option<Vec<u64>> {
        behaviour_key(&self.terminals, phenotype, self.mode.outputs())
    }

    fn evaluate_behaviour(&self, p: &Phenotype, behaviour: &[u64], ctx: &mut EvalContext) -> f64 {
        let diagram = Diagram::from_key(behaviour, self.terminals.count)
            .or_else(|| diagram(&self.terminals, p, self.mode.outputs()));
        self.fitness_by(p, diagram, noise_key(ctx))
    }
}

/// The noise an evaluation in the engine draws: its run's and generation's.
pub fn noise_key(ctx: &EvalContext) -> NoiseKey {
    NoiseKey {
        seed: ctx.seed,
        generation: ctx.generation as u64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Algorithm;
    use crate::continuous::{TerminalSet, builtin, genome};
    use gep_core::{Chromosome, LinkerPrograms, Prng};
    use rand::SeedableRng;

    /// Every start of random wall-following controllers, unobserved (where an episode ends
    /// at a cycle) and observed (every step): the same fitness, bit for bit, and some
    /// unobserved episodes end early. Returns (episodes, episodes that ended early).
    fn cycles_in(room: &str, mode: ControlMode, seed: u64) -> (usize, usize) {
        let set = TerminalSet {
            energy: false,
            constants: vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
        };
        let (terminals, genome) = genome(&Algorithm::Regulated, 4, 3, &set).unwrap();
        let linkers = LinkerPrograms::new(&genome);
        let task = ContinuousTask::new(
            builtin(room).unwrap(),
            RobotParams::default(),
            mode,
            TaskKind::WallFollowing(WallParams::default()),
            terminals,
        )
        .unwrap();
        let mut rng = Prng::seed_from_u64(seed);
        let (mut episodes, mut early) = (0, 0);
        for _ in 0..60 {
            let p = Phenotype::express(&genome, &linkers, &Chromosome::random(&genome, &mut rng));
            let sensing = task.sensing(&p);
            for &start in task.starts() {
                let mut body = task.kinematic_body();
                let decide = |_: usize, r: &[f32], d: &mut Decision| task.decide(&p, r, &mut d.out);
                let genes = p.genes();
                let cut = task.solo_episode(
                    &mut body,
                    start,
                    genes,
                    sensing,
                    None,
                    decide,
                    None::<fn(usize, &StepRecord)>,
                );
                let whole = task.solo_episode(
                    &mut body,
                    start,
                    genes,
                    sensing,
                    None,
                    decide,
                    Some(|_: usize, _: &StepRecord| {}),
                );
                assert_eq!(cut.fitness.to_bits(), whole.fitness.to_bits(), "{room}");
                assert_eq!(cut.end, whole.end, "{room}");
                episodes += 1;
                early += usize::from(cut.steps < whole.steps);
            }
        }
        (episodes, early)
    }

    #[test]
    fn an_episode_ended_at_a_cycle_has_the_whole_episodes_fitness() {
        for (k, room) in ["wall2", "wall3", "wall5"].into_iter().enumerate() {
            for mode in [ControlMode::actions(2.0), ControlMode::sensor_velocity()] {
                let (episodes, early) = cycles_in(room, mode, k as u64);
                assert!(
                    early * 10 >= episodes,
                    "{room} {mode:?}: {early} of {episodes}"
                );
            }
        }
    }

    /// A cell side of 0, below 0 or of 10^-9 m, a floor beyond 1000 m and a wall cell outside
    /// the floor are refused, before any lattice is allocated (0 indexed out of bounds and
    /// 10^-9 m asked for exabytes).
    #[test]
    fn sides_and_floors_that_no_lattice_can_hold_are_refused() {
        let set = TerminalSet {
            energy: true,
            constants: vec![],
        };
        let (terminals, _) = genome(&Algorithm::Unigenic, 4, 1, &set).unwrap();
        let new = |world: World, task: TaskKind| {
            ContinuousTask::new(
                world,
                RobotParams::default(),
                ControlMode::actions(2.0),
                task,
                terminals.clone(),
            )
            .err()
            .map(|e| e.to_string())
        };
        let forage = builtin("forage").unwrap();
        for cell in [Some(0.0), Some(-1.0), Some(1e-9), Some(f32::NAN)] {
            let task = TaskKind::Foraging(ForagingParams {
                cell,
                coordinates: Coordinates::Cells,
                ..Default::default()
            });
            let e = new(forage.clone(), task).unwrap();
            assert!(e.starts_with("task.cell: "), "{e}");
        }
        let fine = TaskKind::Foraging(ForagingParams {
            cell: Some(0.01),
            coordinates: Coordinates::Cells,
            ..Default::default()
        });
        assert_eq!(new(forage.clone(), fine.clone()), None);
        let wide = World {
            width: 2000.0,
            ..forage.clone()
        };
        assert!(
            new(wide, fine)
                .unwrap()
                .contains("larger than 1000 m a side")
        );
        let wall = builtin("wall2").unwrap();
        let task = TaskKind::WallFollowing(WallParams {
            resolution: 1e-9,
            ..Default::default()
        });
        let e = new(wall.clone(), task).unwrap();
        assert!(e.starts_with("task.resolution: "), "{e}");
        let mut outside = wall;
        outside.wall_cells.push([500, 0]);
        let task = TaskKind::WallFollowing(WallParams::default());
        assert!(
            new(outside, task)
                .unwrap()
                .contains("wall cell [500, 0] lies outside")
        );
    }
}
