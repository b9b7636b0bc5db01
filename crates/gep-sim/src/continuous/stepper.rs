//! The one episode stepper, for a lone robot and for a team: a lone robot is a team of one.
//! Every member runs the same step (sense, decide, move, score, stop) and owns its watchers
//! (stagnation, cycle), its noise draw and its score; the bodies are a [`Crew`]: one body
//! of any kind ([`Solo`]), kinematic bodies that move in turn ([`KinematicCrew`]), or
//! rapier2d's dynamic bodies that move together in one physics world.

use gep_core::Phenotype;

use crate::network::Controller;

use super::control::Decision;
use super::cycle::{Cycle, CycleWatch};
#[cfg(feature = "dynamic")]
use super::dynamic::{DynamicBody, DynamicTeam};
use super::noise::{NoiseDraw, NoiseKey};
#[cfg(feature = "dynamic")]
use super::robot::Physics;
use super::robot::{Advance, Body, KinematicBody, RobotState, wrap};
use super::scoring::Scorer;
use super::stagnation::StagnationWatch;
use super::task::{
    ContinuousTask, EndReason, EpisodeOutcome, Sensing, StepRecord, TaskKind, Trials, WallParams,
};
use super::world::Pose;

/// One member (a lone robot: the only one) during an episode: its state, its score so far,
/// its watchers and its noise.
pub(super) struct Member<'t> {
    pub(super) state: RobotState,
    pub(super) outcome: EpisodeOutcome,
    scorer: Scorer<'t>,
    start_key: u64,
    left_start: bool,
    still: usize,
    pub(super) acting: bool,
    noise: Option<NoiseDraw<'t>>,
    /// No noise, no sampled sensor, uniform ranges, no top speed: nothing to change the
    /// rays or the wheels.
    plain: bool,
    pub(super) readings: Vec<f32>,
    stagnation: Option<(StagnationWatch, f64)>,
    cycles: Option<(CycleWatch, &'t WallParams)>,
}

/// What a member does in a step: the command, the gene that chose it, and the velocities
/// and turn its wheels carry out.
#[derive(Clone, Copy, Debug)]
pub(super) struct Act {
    out: [u16; 2],
    gene: usize,
    v: f32,
    omega: f32,
    turn: f32,
}

/// The bodies of an episode's members: how member `i` senses and moves.
pub(super) trait Crew {
    /// Whether the members move together in one physics step after all have decided (else
    /// each moves in turn, right after its decision).
    const TOGETHER: bool;
    /// Member `i`'s pose.
    fn pose(&self, i: usize) -> Pose;
    /// Casts member `i`'s rays of `cast` into `rays` (`at`: every member's position).
    fn sense(
        &mut self,
        t: &ContinuousTask,
        member: (usize, &[[f32; 2]]),
        cast: u8,
        rays: &mut [f32; 8],
    );
    /// Moves member `i` by `act` now (in turn) or commands it for the next physics step
    /// (together, returning `None`).
    fn drive(
        &mut self,
        t: &ContinuousTask,
        member: (usize, &[[f32; 2]]),
        act: &Act,
    ) -> Option<Advance>;
    /// Holds a member that no longer acts (together: still in the next physics step).
    fn hold(&mut self, _i: usize) {}
    /// Steps every member's commanded move at once (together only).
    fn step(&mut self) {}
    /// What member `i`'s last physics step did (together only).
    fn advance_of(&self, _i: usize) -> Advance {
        Advance::default()
    }
}

/// A lone robot on a body of any kind.
pub(super) struct Solo<'b, B: Body>(pub(super) &'b mut B);

impl<B: Body> Crew for Solo<'_, B> {
    const TOGETHER: bool = false;

    #[inline(always)]
    fn pose(&self, _: usize) -> Pose {
        self.0.pose()
    }

    #[inline(always)]
    fn sense(
        &mut self,
        t: &ContinuousTask,
        _: (usize, &[[f32; 2]]),
        cast: u8,
        rays: &mut [f32; 8],
    ) {
        self.0.sense_some(t.sensors.reach, cast, rays);
    }

    #[inline(always)]
    fn drive(&mut self, t: &ContinuousTask, _: (usize, &[[f32; 2]]), act: &Act) -> Option<Advance> {
        Some(self.0.advance(act.v, act.omega, act.turn, t.robot.dt))
    }
}

/// A team on kinematic bodies: the members move in turn, member 0 first, each seeing the
/// others where they are now; a move into another body is refused and counts as a collision.
pub(super) struct KinematicCrew<'s>(pub(super) Vec<KinematicBody<'s>>);

impl Crew for KinematicCrew<'_> {
    const TOGETHER: bool = false;

    #[inline(always)]
    fn pose(&self, i: usize) -> Pose {
        self.0[i].pose()
    }

    /// The scene's rays, shortened where they meet another member's disc.
    #[inline(always)]
    fn sense(
        &mut self,
        t: &ContinuousTask,
        (i, at): (usize, &[[f32; 2]]),
        cast: u8,
        rays: &mut [f32; 8],
    ) {
        let body = &mut self.0[i];
        body.sense_some(t.sensors.reach, cast, rays);
        let r = t.robot.radius;
        let pose = body.pose();
        let reach = t.sensors.reach + 2.0 * r;
        for (j, c) in at.iter().enumerate() {
            let (dx, dy) = (c[0] - pose.x, c[1] - pose.y);
            let d2 = dx * dx + dy * dy;
            if j == i || d2 > reach * reach {
                continue;
            }
            // a ray leaves the rim along a line through the centre: it can meet the disc only
            // within asin(r / d) of the disc's direction (a margin keeps the test safe)
            let d = d2.sqrt();
            let window = (d > 2.02 * r).then(|| {
                let towards = dy.atan2(dx);
                (towards, (r / d).asin() + 1e-3)
            });
            for (k, ray) in rays.iter_mut().enumerate() {
                if cast & (1 << k) == 0 || d - 2.0 * r > *ray + 1e-4 {
                    continue;
                }
                if let Some((towards, half)) = window {
                    let off = wrap(pose.theta + t.sensors.angles[k] - towards);
                    if off.abs() > half {
                        continue;
                    }
                }
                let (s, co) = (pose.theta + t.sensors.angles[k]).sin_cos();
                let origin = [pose.x + r * co, pose.y + r * s];
                if let Some(d) = ray_disc(origin, [co, s], *c, r, *ray) {
                    *ray = d;
                }
            }
        }
    }

    /// Moves member `i` unless the move meets a wall or another member (then it stays where
    /// it was, turned).
    #[inline(always)]
    fn drive(
        &mut self,
        t: &ContinuousTask,
        (i, at): (usize, &[[f32; 2]]),
        act: &Act,
    ) -> Option<Advance> {
        let body = &mut self.0[i];
        let r = t.robot.radius;
        let before = body.pose();
        let mut adv = body.advance(act.v, act.omega, act.turn, t.robot.dt);
        let now = body.pose();
        let touches = |c: &[f32; 2]| (c[0] - now.x).powi(2) + (c[1] - now.y).powi(2) < 4.0 * r * r;
        let mut others = (at.iter().enumerate()).filter(|&(j, _)| j != i);
        if !adv.collided && adv.moved > 0.0 && others.any(|(_, c)| touches(c)) {
            body.reset(Pose {
                theta: now.theta,
                ..before
            });
            adv.collided = true;
            adv.moved = 0.0;
        }
        Some(adv)
    }
}

/// A team on rapier2d's dynamic bodies, all in one physics world: every member senses (rays
/// meet the other bodies' colliders) and decides in member order, then one physics step
/// moves them all together; contacts, with a wall or another robot, are collisions.
#[cfg(feature = "dynamic")]
impl Crew for DynamicTeam {
    const TOGETHER: bool = true;

    fn pose(&self, i: usize) -> Pose {
        DynamicTeam::pose(self, i)
    }

    fn sense(
        &mut self,
        t: &ContinuousTask,
        (i, _): (usize, &[[f32; 2]]),
        _: u8,
        rays: &mut [f32; 8],
    ) {
        DynamicTeam::sense(self, i, t.sensors.reach, rays);
    }

    fn drive(
        &mut self,
        _: &ContinuousTask,
        (i, _): (usize, &[[f32; 2]]),
        act: &Act,
    ) -> Option<Advance> {
        self.command(i, act.v, act.omega, act.turn);
        None
    }

    fn hold(&mut self, i: usize) {
        self.command(i, 0.0, 0.0, 0.0);
    }

    fn step(&mut self) {
        DynamicTeam::step(self);
    }

    fn advance_of(&self, i: usize) -> Advance {
        DynamicTeam::advance_of(self, i)
    }
}

/// Distance along the ray from `o` in unit direction `d` to the disc at `c` of radius `r`,
/// if it meets it before `max` (0 from inside).
#[inline]
fn ray_disc(o: [f32; 2], d: [f32; 2], c: [f32; 2], r: f32, max: f32) -> Option<f32> {
    let (ox, oy) = (o[0] - c[0], o[1] - c[1]);
    let b = ox * d[0] + oy * d[1];
    let cc = ox * ox + oy * oy - r * r;
    if cc <= 0.0 {
        return Some(0.0);
    }
    let disc = b * b - cc;
    if b > 0.0 || disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t < max).then_some(t.max(0.0))
}

impl ContinuousTask {
    /// Every trial of every start (a team: of the team, every member running `phenotype`) on
    /// the task's physics, under the noise of `key`, reporting each step with its trial's
    /// and start's (a team's: member's) index.
    pub fn trials(
        &self,
        phenotype: &Phenotype,
        key: NoiseKey,
        observe: impl FnMut(usize, usize, &StepRecord),
    ) -> Trials {
        let programs = vec![phenotype; if self.is_team() { self.team.size } else { 1 }];
        self.team_trials(&programs, key, observe)
    }

    /// Every trial of the team whose member i runs `programs[i]` (a lone robot: `programs[0]`
    /// from every start), on the task's physics, under the noise of `key` (member i draws the
    /// stream of start i), reporting each step with its trial's and member's (a lone robot's:
    /// start's) index; `outcomes[trial][member]`.
    pub fn team_trials(
        &self,
        programs: &[&Phenotype],
        key: NoiseKey,
        observe: impl FnMut(usize, usize, &StepRecord),
    ) -> Trials {
        let controllers: Vec<Controller<'_>> =
            programs.iter().map(|p| Controller::Program(p)).collect();
        self.controller_trials(&controllers, key, observe)
    }

    /// [`ContinuousTask::team_trials`] for controllers of any kind: member i (a lone robot:
    /// every start) runs `controllers[i]`.
    pub fn controller_trials(
        &self,
        controllers: &[Controller<'_>],
        key: NoiseKey,
        mut observe: impl FnMut(usize, usize, &StepRecord),
    ) -> Trials {
        let mut brains = self.brains(controllers);
        let mut decide = |i: usize, r: &[f32], d: &mut Decision| brains[i].decide(self, r, d);
        let genes = controllers.iter().map(|c| c.genes()).max().unwrap_or(1);
        let outcomes: Vec<Vec<EpisodeOutcome>> = (0..self.noise.trials)
            .map(|t| {
                let observe = |i: usize, r: &StepRecord| observe(t, i, r);
                let members = (controllers.len(), genes);
                self.trial(members, key, t, Sensing::ALL, &mut decide, Some(observe))
            })
            .collect();
        let fitness = self.aggregate(outcomes.iter().map(|o| o.iter().map(|e| e.fitness).sum()));
        Trials { outcomes, fitness }
    }

    /// One trial: a team's episode, or a lone robot's episode from each start, on the task's
    /// physics, member (start) i deciding by `decide(i)` (`decide(0)`); `(members, genes)`:
    /// the team's size (1: a lone robot) and the most genes a member's controller has.
    pub(super) fn trial(
        &self,
        (members, genes): (usize, usize),
        key: NoiseKey,
        trial: usize,
        sensing: Sensing,
        decide: &mut impl FnMut(usize, &[f32], &mut Decision) -> usize,
        observe: Option<impl FnMut(usize, &StepRecord)>,
    ) -> Vec<EpisodeOutcome> {
        let unobserved = observe.is_none();
        if self.is_team() {
            let starts = &self.world.starts[..members];
            let mut members: Vec<Member<'_>> = (starts.iter().enumerate())
                .map(|(i, &s)| self.member(s, genes, self.draw(key, i, trial), unobserved))
                .collect();
            match self.physics {
                #[cfg(feature = "dynamic")]
                Physics::Dynamic => {
                    let r = &self.robot;
                    let mut crew = DynamicTeam::new(&self.world, starts, (r.radius, r.mass, r.dt))
                        .with_sensors(self.sensors.angles);
                    self.steps(&mut crew, &mut members, sensing, decide, observe);
                }
                _ => {
                    let mut crew = KinematicCrew(
                        (starts.iter())
                            .map(|&s| {
                                let mut body = self.kinematic_body();
                                body.reset(s);
                                body
                            })
                            .collect(),
                    );
                    self.steps(&mut crew, &mut members, sensing, decide, observe);
                }
            }
            return members.into_iter().map(|m| self.finish(m)).collect();
        }
        let decide = |_: usize, r: &[f32], d: &mut Decision| decide(0, r, d);
        match self.physics {
            #[cfg(feature = "dynamic")]
            Physics::Dynamic => {
                let r = &self.robot;
                let body = || {
                    DynamicBody::new(&self.world, r.radius, r.mass, r.dt)
                        .with_sensors(self.sensors.angles)
                };
                // a new rapier world for every start
                self.lone((body, false), genes, key, trial, sensing, decide, observe)
            }
            _ => {
                let body = || self.kinematic_body();
                self.lone((body, true), genes, key, trial, sensing, decide, observe)
            }
        }
    }

    /// A lone robot's episode from each start, as a team of one, on a body made by `make`
    /// (one for every start, or one for all when `reused`).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn lone<B: Body>(
        &self,
        (make, reused): (impl Fn() -> B, bool),
        genes: usize,
        key: NoiseKey,
        trial: usize,
        sensing: Sensing,
        mut decide: impl FnMut(usize, &[f32], &mut Decision) -> usize,
        mut observe: Option<impl FnMut(usize, &StepRecord)>,
    ) -> Vec<EpisodeOutcome> {
        let mut kept: Option<B> = None;
        (self.starts().iter().enumerate())
            .map(|(i, &s)| {
                let body = match &mut kept {
                    Some(b) if reused => b,
                    _ => kept.insert(make()),
                };
                let noise = self.draw(key, i, trial);
                let observe = observe
                    .as_mut()
                    .map(|o| move |_: usize, r: &StepRecord| o(i, r));
                self.solo_episode(body, s, genes, sensing, noise, &mut decide, observe)
            })
            .collect()
    }

    /// One episode of a lone robot from `start` on `body` (a team of one), drawing `noise`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn solo_episode<'t, B: Body>(
        &'t self,
        body: &mut B,
        start: Pose,
        genes: usize,
        sensing: Sensing,
        noise: Option<NoiseDraw<'t>>,
        mut decide: impl FnMut(usize, &[f32], &mut Decision) -> usize,
        mut observe: Option<impl FnMut(usize, &StepRecord)>,
    ) -> EpisodeOutcome {
        body.reset(start);
        let mut m = self.member(start, genes, noise, observe.is_none());
        let mut crew = Solo(body);
        let mut eaten = vec![false; self.world.food.len()];
        // the member step of [`ContinuousTask::steps`] for a team of one, with no teammate
        // to track, as [`super::episode::Episode`] steps it one call at a time
        let steps = self.task.steps();
        for step in 0..steps {
            if !self.solo_sense(&mut m, &mut crew, step, steps, sensing) {
                break;
            }
            let mut d = Decision::default();
            let gene = decide(0, &m.readings, &mut d);
            self.solo_act(&mut m, &mut crew, d, gene, step, &mut eaten, &mut observe);
            if !m.acting {
                break;
            }
        }
        self.finish(m)
    }

    /// A lone robot's readings before `step` of `steps`, unless its cycle watch ends the
    /// episode first (then false).
    #[inline(always)]
    pub(super) fn solo_sense<B: Body>(
        &self,
        m: &mut Member<'_>,
        crew: &mut Solo<'_, B>,
        step: usize,
        steps: usize,
        sensing: Sensing,
    ) -> bool {
        if self.cycle_ends(m, step, steps) {
            return false;
        }
        self.sense(m, crew, (0, &[]), sensing);
        true
    }

    /// A lone robot's `step`: it carries out the decision `d` (taken by `gene`), moves
    /// and is scored.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn solo_act<B: Body>(
        &self,
        m: &mut Member<'_>,
        crew: &mut Solo<'_, B>,
        d: Decision,
        gene: usize,
        step: usize,
        eaten: &mut [bool],
        observe: &mut Option<impl FnMut(usize, &StepRecord)>,
    ) {
        let act = self.command(m, d, gene);
        self.solo_move(m, crew, act, step, eaten, observe);
    }

    /// A lone robot's move by `act` at `step`, scored.
    #[inline(always)]
    pub(super) fn solo_move<B: Body>(
        &self,
        m: &mut Member<'_>,
        crew: &mut Solo<'_, B>,
        act: Act,
        step: usize,
        eaten: &mut [bool],
        observe: &mut Option<impl FnMut(usize, &StepRecord)>,
    ) {
        let adv = crew.0.advance(act.v, act.omega, act.turn, self.robot.dt);
        m.state.pose = crew.0.pose();
        self.score(m, (0, &[]), act, adv, step, eaten, observe);
    }

    /// A member at `start` before its first step, drawing `noise`; it watches for cycles
    /// when `unobserved` (a noisy episode never repeats its state).
    pub(super) fn member<'t>(
        &'t self,
        start: Pose,
        genes: usize,
        noise: Option<NoiseDraw<'t>>,
        unobserved: bool,
    ) -> Member<'t> {
        let mut scorer = self.scorer();
        let start_key = scorer.key(start);
        let start_points = scorer.visit(start_key);
        let (battery, stagnation, cycles, fitness) = match &self.task {
            TaskKind::Foraging(p) => (p.battery, None, None, 0.0),
            TaskKind::ObstacleAvoidance(p) => (
                1.0,
                (p.stagnation.rule()).map(|r| (StagnationWatch::new(&r, self.robot.dt), r.penalty)),
                None,
                0.0,
            ),
            TaskKind::WallFollowing(p) => (
                1.0,
                None,
                (unobserved && noise.is_none()).then(|| (CycleWatch::default(), p)),
                start_points,
            ),
            TaskKind::Dispersion(_) => (1.0, None, None, 0.0),
        };
        Member {
            state: RobotState {
                pose: start,
                battery,
                ..RobotState::default()
            },
            outcome: EpisodeOutcome {
                fitness,
                steps: 0,
                collisions: 0,
                food: 0,
                end: EndReason::Steps,
                gene_use: vec![0; genes],
                odometry: 0.0,
            },
            scorer,
            start_key,
            left_start: false,
            still: 0,
            acting: true,
            plain: self.plain(&noise),
            noise,
            readings: self.terminals.readings(),
            stagnation,
            cycles,
        }
    }

    /// A member's episode, the never-left-the-start penalty of obstacle avoidance added.
    pub(super) fn finish(&self, mut m: Member<'_>) -> EpisodeOutcome {
        m.outcome.fitness += self.closing(&m);
        m.outcome
    }

    /// What member `m` earns when its episode ends: obstacle avoidance's never-left-the-start
    /// penalty, if it never left.
    pub(super) fn closing(&self, m: &Member<'_>) -> f64 {
        match &self.task {
            TaskKind::ObstacleAvoidance(p) if !m.left_start => p.never_left,
            _ => 0.0,
        }
    }

    /// The episode's steps: each acting member senses, decides, moves (in turn, or all
    /// together after every decision) and is scored, until none acts or the steps run out.
    /// Member i decides by `decide(i, readings, out)` (which returns the gene it used),
    /// casting the rays of `sensing`.
    #[inline(always)]
    fn steps<C: Crew>(
        &self,
        crew: &mut C,
        members: &mut [Member<'_>],
        sensing: Sensing,
        mut decide: impl FnMut(usize, &[f32], &mut Decision) -> usize,
        mut observe: Option<impl FnMut(usize, &StepRecord)>,
    ) {
        let steps = self.task.steps();
        let mut eaten = vec![false; self.world.food.len()];
        let mut at: Vec<[f32; 2]> = members
            .iter()
            .map(|m| [m.state.pose.x, m.state.pose.y])
            .collect();
        let mut acts: Vec<Option<Act>> = vec![None; if C::TOGETHER { members.len() } else { 0 }];
        for step in 0..steps {
            if !members.iter().any(|m| m.acting) {
                break;
            }
            for (i, m) in members.iter_mut().enumerate() {
                if C::TOGETHER {
                    acts[i] = None;
                }
                if !m.acting || self.cycle_ends(m, step, steps) {
                    crew.hold(i);
                    continue;
                }
                let act = self.sense_decide(m, crew, (i, &at), sensing, |r, d| decide(i, r, d));
                self.team_move(
                    crew,
                    m,
                    (i, &mut at),
                    act,
                    &mut acts,
                    step,
                    &mut eaten,
                    &mut observe,
                );
            }
            self.team_together(
                crew,
                members,
                &mut at,
                &mut acts,
                step,
                &mut eaten,
                &mut observe,
            );
        }
    }

    /// Member `i`'s move by `act` (`at`: every member's position): in turn, moved and scored
    /// now, or (together) commanded for the physics step, kept in `acts`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn team_move<C: Crew>(
        &self,
        crew: &mut C,
        m: &mut Member<'_>,
        (i, at): (usize, &mut [[f32; 2]]),
        act: Act,
        acts: &mut [Option<Act>],
        step: usize,
        eaten: &mut [bool],
        observe: &mut Option<impl FnMut(usize, &StepRecord)>,
    ) {
        let Some(adv) = crew.drive(self, (i, &*at), &act) else {
            acts[i] = Some(act);
            return;
        };
        m.state.pose = crew.pose(i);
        at[i] = [m.state.pose.x, m.state.pose.y];
        self.score(m, (i, &*at), act, adv, step, eaten, observe);
    }

    /// Once every member has decided (together crews only): one physics step moves the
    /// members commanded in `acts`, each then scored.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn team_together<C: Crew>(
        &self,
        crew: &mut C,
        members: &mut [Member<'_>],
        at: &mut [[f32; 2]],
        acts: &mut [Option<Act>],
        step: usize,
        eaten: &mut [bool],
        observe: &mut Option<impl FnMut(usize, &StepRecord)>,
    ) {
        if !C::TOGETHER {
            return;
        }
        crew.step();
        for (i, m) in members.iter_mut().enumerate() {
            m.state.pose = crew.pose(i);
            at[i] = [m.state.pose.x, m.state.pose.y];
        }
        for (i, m) in members.iter_mut().enumerate() {
            let Some(act) = acts[i].take() else {
                continue;
            };
            let adv = crew.advance_of(i);
            self.score(m, (i, &*at), act, adv, step, eaten, observe);
        }
    }

    /// Whether member `m`'s cycle watch ends its episode before `step` of `steps`: the rest
    /// would repeat what the cycle earned (with the stagnation penalty if it stands still).
    #[inline(always)]
    fn cycle_ends(&self, m: &mut Member<'_>, step: usize, steps: usize) -> bool {
        let Some((watch, p)) = &mut m.cycles else {
            return false;
        };
        let p: &WallParams = p;
        let Some(cycle) = watch.check(&m.state) else {
            return false;
        };
        match cycle {
            // the rest revisits what the cycle visited: no point, no collision, and never
            // long enough still to stagnate
            Cycle::Moving { longest_still } if longest_still < p.stagnation_steps => {}
            Cycle::Moving { .. } => {
                m.cycles = None;
                return false;
            }
            Cycle::Still => {
                // the stagnation rule ends it, if the episode lasts long enough
                if step + (p.stagnation_steps - m.still) <= steps {
                    m.outcome.fitness += p.stagnation;
                    m.outcome.end = EndReason::Stagnation;
                }
            }
        }
        m.acting = false;
        true
    }

    /// Member `i`'s readings and its decision: the command, the gene that chose it and the
    /// velocities its wheels carry out.
    #[inline(always)]
    fn sense_decide<C: Crew>(
        &self,
        m: &mut Member<'_>,
        crew: &mut C,
        (i, at): (usize, &[[f32; 2]]),
        sensing: Sensing,
        mut decide: impl FnMut(&[f32], &mut Decision) -> usize,
    ) -> Act {
        self.sense(m, crew, (i, at), sensing);
        let mut d = Decision::default();
        let gene = decide(&m.readings, &mut d);
        self.command(m, d, gene)
    }

    /// Member `i`'s readings: its rays straight into them (a copy from another array stalled
    /// on store forwarding), NEAR and the battery.
    #[inline(always)]
    pub(super) fn sense<C: Crew>(
        &self,
        m: &mut Member<'_>,
        crew: &mut C,
        (i, at): (usize, &[[f32; 2]]),
        sensing: Sensing,
    ) {
        let t = &*self.terminals;
        let plain = m.plain;
        let rays: &mut [f32; 8] = (&mut m.readings[..8]).try_into().expect("8 sensors");
        if plain {
            crew.sense(self, (i, at), sensing.used, rays);
        } else {
            // a sampled sensor reads the table, not its ray
            let cast = sensing.used & !self.sensors.sampled;
            crew.sense(self, (i, at), cast, rays);
            self.read_sensors(m.state.pose, rays, sensing.used, &mut m.noise);
        }
        if sensing.near {
            m.readings[t.near] = m.readings[..8]
                .iter()
                .copied()
                .fold(f32::INFINITY, f32::min);
        }
        if let Some(e) = t.energy {
            m.readings[e] = m.state.battery;
        }
    }

    /// Member `m`'s decision `d` (taken by `gene`) carried out: the velocities and turn its
    /// wheels carry out (a network under differential drive sets the wheel speeds itself).
    #[inline(always)]
    pub(super) fn command(&self, m: &mut Member<'_>, d: Decision, gene: usize) -> Act {
        let last = m.outcome.gene_use.len() - 1;
        m.outcome.gene_use[gene.min(last)] += 1;
        let turn = match d.wheels {
            None => self.mode.apply(
                &self.robot,
                &self.sensors.angles,
                &mut m.state,
                &d.out,
                &m.readings,
            ),
            Some(w) => self.mode.drive_wheels(&self.robot, &mut m.state, w),
        };
        self.carry_out(m, d.out, gene, turn)
    }

    /// The velocities member `m`'s wheels carry out for the command `out` that set its
    /// velocities (and `turn`): the noise's and the top speed's.
    #[inline(always)]
    pub(super) fn carry_out(
        &self,
        m: &mut Member<'_>,
        out: [u16; 2],
        gene: usize,
        turn: f32,
    ) -> Act {
        let (v, omega, turn) = if m.plain {
            (m.state.v, m.state.omega, turn)
        } else {
            self.wheels(&m.state, turn, &mut m.noise)
        };
        Act {
            out,
            gene,
            v,
            omega,
            turn,
        }
    }

    /// Scores member `i`'s step after its move (`at`: every member's position, its own
    /// updated): odometry, collisions, new ground, food and dispersion; reports the step to
    /// `observe`, then applies the stop rules (collision, the task's, the stagnation watch).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn score(
        &self,
        m: &mut Member<'_>,
        (i, at): (usize, &[[f32; 2]]),
        act: Act,
        adv: Advance,
        step: usize,
        eaten: &mut [bool],
        observe: &mut Option<impl FnMut(usize, &StepRecord)>,
    ) {
        m.state.odometry += adv.moved;
        let o = &mut m.outcome;
        o.odometry = m.state.odometry;
        o.steps += 1;
        let mut ate = None;
        if adv.collided {
            o.collisions += 1;
            o.fitness += self.task.collision();
        } else if adv.moved > 0.0 && !matches!(self.task, TaskKind::Dispersion(_)) {
            let key = m.scorer.key(m.state.pose);
            o.fitness += m.scorer.visit(key);
            m.left_start |= key != m.start_key;
        }
        m.still = if adv.moved > 0.0 { 0 } else { m.still + 1 };
        if let Some((watch, _)) = &mut m.cycles {
            watch.stepped(adv.moved > 0.0);
        }
        if let TaskKind::Foraging(p) = &self.task {
            for k in self.eat(m.state.pose, eaten) {
                ate = Some(k);
                o.food += 1;
                m.state.battery += p.food_gain;
            }
            m.state.battery -= p.drain;
        }
        if let TaskKind::Dispersion(p) = &self.task
            && !adv.collided
        {
            let here = m.state.pose;
            let mut others = (at.iter().enumerate()).filter(|&(j, _)| j != i);
            let apart = others.all(|(_, c)| {
                (c[0] - here.x).powi(2) + (c[1] - here.y).powi(2) >= p.distance * p.distance
            });
            let clear = self.scene.distance(here.x, here.y) - self.robot.radius >= p.clearance;
            if apart && clear {
                o.fitness += 1.0;
            }
        }
        if let Some(observe) = observe {
            observe(
                i,
                &StepRecord {
                    step,
                    pose: m.state.pose,
                    readings: m.readings[..8].try_into().expect("8 sensors"),
                    action: act.out,
                    gene: act.gene,
                    fitness: o.fitness,
                    battery: m.state.battery,
                    collided: adv.collided,
                    ate,
                },
            );
        }
        if adv.collided && self.stops_on_collision() {
            o.end = EndReason::Collision;
            m.acting = false;
        } else if let Some(end) = self.stop_rule(o, step, m.still, m.state.battery) {
            o.end = end;
            m.acting = false;
        } else if let Some((watch, penalty)) = &mut m.stagnation
            && watch.stagnant(m.state.odometry)
        {
            o.fitness += *penalty;
            o.end = EndReason::Stagnation;
            m.acting = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_meets_a_disc_at_its_near_side() {
        let d = ray_disc([0.0, 0.0], [1.0, 0.0], [2.0, 0.0], 0.5, 10.0).unwrap();
        assert!((d - 1.5).abs() < 1e-6);
        assert!(
            ray_disc([0.0, 0.0], [-1.0, 0.0], [2.0, 0.0], 0.5, 10.0).is_none(),
            "behind"
        );
        assert!(
            ray_disc([0.0, 0.0], [0.0, 1.0], [2.0, 0.0], 0.5, 10.0).is_none(),
            "beside"
        );
        assert!(
            ray_disc([0.0, 0.0], [1.0, 0.0], [2.0, 0.0], 0.5, 1.0).is_none(),
            "beyond max"
        );
        assert_eq!(
            ray_disc([2.1, 0.0], [1.0, 0.0], [2.0, 0.0], 0.5, 10.0),
            Some(0.0)
        );
    }
}
