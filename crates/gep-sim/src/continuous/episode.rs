//! A lone robot's episode a step at a time, for a caller's own loop (Gymnasium): the member
//! step of the one episode stepper (`stepper.rs`), split where a decision is taken, so
//! that each call carries out one command and senses the next readings.

use super::control::Decision;
#[cfg(feature = "dynamic")]
use super::dynamic::DynamicTeam;
use super::noise::NoiseKey;
use super::robot::Physics;
use super::robot::{Body, RobotState};
use super::stepper::{Act, Crew, KinematicCrew, Member, Solo};
use super::task::{ContinuousTask, EpisodeOutcome, Sensing, StepRecord};
use super::world::Pose;
use crate::error::SimError;

/// What a robot is told to do in one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// The terminal(s) a program returns, as indices into the readings: the first (and,
    /// under differential drive, the right wheel's second), read by the task's control mode.
    Terminals([u16; 2]),
    /// The left and right wheel speeds (m/s), as differential drive sets them.
    Wheels(f32, f32),
}

/// A lone robot's episode, stepped one command at a time: the same member step as an
/// evaluation's, always observed (every ray cast, no cycle shortcut).
pub struct Episode<'t, B: Body> {
    task: &'t ContinuousTask,
    body: B,
    member: Member<'t>,
    eaten: Vec<bool>,
    step: usize,
    done: bool,
    last: Option<StepRecord>,
}

impl ContinuousTask {
    /// A lone robot's episode from the world's start `start` on `body`, drawing the noise of
    /// trial `trial` from that start under `key` (as an evaluation draws it), its first
    /// readings sensed.
    pub fn stepwise<B: Body>(
        &self,
        body: B,
        start: usize,
        key: NoiseKey,
        trial: usize,
    ) -> Result<Episode<'_, B>, SimError> {
        // a lone robot of the team loop (dispersion) on kinematic bodies steps as this one
        // does: no teammate to see or to meet
        if self.team.size > 1 || (self.is_team() && self.physics == Physics::Dynamic) {
            return Err(SimError::Setting {
                key: "team",
                reason: format!(
                    "a team of {} on {:?} bodies steps all its members together; a lone robot's episode needs team.size = 1 (dispersion: physics = \"kinematic\")",
                    self.team.size, self.physics
                ),
            });
        }
        let Some(&pose) = self.world.starts.get(start) else {
            return Err(SimError::Setting {
                key: "start",
                reason: format!(
                    "start {start} is not in world {}, whose starts are 0..{}",
                    self.world.name,
                    self.world.starts.len()
                ),
            });
        };
        if trial >= self.noise.trials.max(1) {
            return Err(SimError::Setting {
                key: "trial",
                reason: format!(
                    "trial {trial} is not drawn: noise.trials = {}",
                    self.noise.trials
                ),
            });
        }
        let noise = self.draw(key, start, trial);
        let member = self.member(pose, 1, noise, false);
        let mut e = Episode {
            task: self,
            body,
            member,
            eaten: vec![false; self.world.food.len()],
            step: 0,
            done: false,
            last: None,
        };
        e.body.reset(pose);
        e.sense();
        Ok(e)
    }
}

impl<B: Body> Episode<'_, B> {
    /// Senses the readings of the next step, or ends the episode.
    fn sense(&mut self) {
        let steps = self.task.task.steps();
        let mut crew = Solo(&mut self.body);
        self.done = !self.member.acting
            || self.step >= steps
            || !(self.task).solo_sense(&mut self.member, &mut crew, self.step, steps, Sensing::ALL);
    }

    /// The readings the next command is chosen on: one per terminal, in the alphabet's order.
    pub fn readings(&self) -> &[f32] {
        &self.member.readings
    }

    /// The robot's state: pose, velocities, wheel speeds, battery, odometry.
    pub fn state(&self) -> &RobotState {
        &self.member.state
    }

    /// The robot's pose.
    pub fn pose(&self) -> Pose {
        self.member.state.pose
    }

    /// What the episode earned so far (steps, collisions, food, why it ended).
    pub fn outcome(&self) -> &EpisodeOutcome {
        &self.member.outcome
    }

    /// The fitness so far; once ended, the episode's fitness (what an evaluation scores).
    pub fn fitness(&self) -> f64 {
        let closing = if self.done {
            self.task.closing(&self.member)
        } else {
            0.0
        };
        self.member.outcome.fitness + closing
    }

    /// Whether the episode has ended (no command is carried out after).
    pub fn done(&self) -> bool {
        self.done
    }

    /// Steps carried out.
    pub fn steps(&self) -> usize {
        self.step
    }

    /// Which food sources are eaten.
    pub fn eaten(&self) -> &[bool] {
        &self.eaten
    }

    /// The last step carried out, as an evaluation reports it.
    pub fn last(&self) -> Option<&StepRecord> {
        self.last.as_ref()
    }

    /// Carries out `command`, scores the step and senses the next readings; false (nothing
    /// done) once the episode has ended.
    pub fn step(&mut self, command: Command) -> bool {
        if self.done {
            return false;
        }
        let t = self.task;
        let mut crew = Solo(&mut self.body);
        let mut last = None;
        let mut observe = Some(|_: usize, r: &StepRecord| last = Some(*r));
        let m = &mut self.member;
        t.solo_act(
            m,
            &mut crew,
            decision(command),
            0,
            self.step,
            &mut self.eaten,
            &mut observe,
        );
        self.last = last;
        self.step += 1;
        self.sense();
        true
    }
}

/// The decision `command` gives: returned terminals, or the wheel speeds set directly.
#[inline(always)]
fn decision(command: Command) -> Decision {
    match command {
        Command::Terminals(out) => Decision { out, wheels: None },
        Command::Wheels(left, right) => Decision {
            out: [u16::MAX; 2],
            wheels: Some([left, right]),
        },
    }
}

/// What member `m` carries out for `command`.
#[inline(always)]
fn order(t: &ContinuousTask, m: &mut Member<'_>, command: Command) -> Act {
    t.command(m, decision(command), 0)
}

/// A team's members during a step, apart from their bodies.
struct Team<'a, 't> {
    members: &'a mut [Member<'t>],
    at: &'a mut [[f32; 2]],
    acts: &'a mut [Option<Act>],
    eaten: &'a mut [bool],
    step: usize,
}

impl Team<'_, '_> {
    /// One step of the team on `crew`: the team loop's member moves, then its physics step.
    #[inline(always)]
    fn advance<C: Crew>(self, t: &ContinuousTask, crew: &mut C, commands: &[Command]) {
        let none = &mut None::<fn(usize, &StepRecord)>;
        for (i, m) in self.members.iter_mut().enumerate() {
            self.acts[i] = None;
            if !m.acting {
                crew.hold(i);
                continue;
            }
            let act = order(t, m, commands[i]);
            let at = (i, &mut self.at[..]);
            t.team_move(crew, m, at, act, self.acts, self.step, self.eaten, none);
        }
        t.team_together(
            crew,
            self.members,
            self.at,
            self.acts,
            self.step,
            self.eaten,
            none,
        );
    }
}

/// The bodies of a team's episode.
enum Bodies<'t> {
    /// Kinematic bodies, moving in turn.
    Kinematic(KinematicCrew<'t>),
    /// rapier2d's bodies, moving together.
    #[cfg(feature = "dynamic")]
    Dynamic(Box<DynamicTeam>),
}

/// A team's episode, stepped one command per member at a time: each member carries out its
/// command in member order (kinematic bodies move in turn, dynamic ones together in one
/// physics step) and is scored as in an evaluation; then every member senses its next
/// readings. On dynamic bodies that is an evaluation's step exactly; on kinematic bodies an
/// evaluation senses each member in turn, after the members before it moved, while here all
/// members sense after all moved (a step of simultaneous decisions).
pub struct TeamEpisode<'t> {
    task: &'t ContinuousTask,
    bodies: Bodies<'t>,
    members: Vec<Member<'t>>,
    at: Vec<[f32; 2]>,
    acts: Vec<Option<Act>>,
    eaten: Vec<bool>,
    step: usize,
    done: bool,
}

impl ContinuousTask {
    /// A team's episode from the world's first `team.size` starts, member i drawing the noise
    /// of start i in trial `trial` under `key` (as an evaluation draws it), every member's
    /// first readings sensed.
    pub fn team_stepwise(&self, key: NoiseKey, trial: usize) -> Result<TeamEpisode<'_>, SimError> {
        if !self.is_team() {
            return Err(SimError::Setting {
                key: "team",
                reason: "a lone robot: give team.size > 1 (or a dispersion task)".into(),
            });
        }
        if trial >= self.noise.trials.max(1) {
            return Err(SimError::Setting {
                key: "trial",
                reason: format!(
                    "trial {trial} is not drawn: noise.trials = {}",
                    self.noise.trials
                ),
            });
        }
        let starts = &self.world.starts[..self.team.size];
        let members: Vec<Member<'_>> = (starts.iter().enumerate())
            .map(|(i, &s)| self.member(s, 1, self.draw(key, i, trial), false))
            .collect();
        let bodies = match self.physics {
            #[cfg(feature = "dynamic")]
            Physics::Dynamic => {
                let r = &self.robot;
                Bodies::Dynamic(Box::new(
                    DynamicTeam::new(&self.world, starts, (r.radius, r.mass, r.dt))
                        .with_sensors(self.sensors.angles),
                ))
            }
            _ => Bodies::Kinematic(KinematicCrew(
                (starts.iter())
                    .map(|&s| {
                        let mut body = self.kinematic_body();
                        body.reset(s);
                        body
                    })
                    .collect(),
            )),
        };
        let mut e = TeamEpisode {
            task: self,
            bodies,
            at: starts.iter().map(|s| [s.x, s.y]).collect(),
            acts: vec![None; starts.len()],
            members,
            eaten: vec![false; self.world.food.len()],
            step: 0,
            done: false,
        };
        e.sense();
        Ok(e)
    }
}

impl TeamEpisode<'_> {
    /// Every acting member's next readings, or the episode's end.
    fn sense(&mut self) {
        let t = self.task;
        self.done = self.step >= t.task.steps() || !self.members.iter().any(|m| m.acting);
        if self.done {
            return;
        }
        for (i, m) in self.members.iter_mut().enumerate() {
            if !m.acting {
                continue;
            }
            match &mut self.bodies {
                Bodies::Kinematic(c) => t.sense(m, c, (i, &self.at), Sensing::ALL),
                #[cfg(feature = "dynamic")]
                Bodies::Dynamic(c) => t.sense(m, &mut **c, (i, &self.at), Sensing::ALL),
            }
        }
    }

    /// Carries out member i's `commands[i]` (a member that no longer acts ignores its own),
    /// scores the step and senses the next readings; false (nothing done) once the episode
    /// has ended or when a command is missing.
    pub fn step(&mut self, commands: &[Command]) -> bool {
        if self.done || commands.len() != self.members.len() {
            return false;
        }
        let TeamEpisode {
            task: t,
            bodies,
            members,
            at,
            acts,
            eaten,
            step,
            ..
        } = self;
        let team = Team {
            members,
            at,
            acts,
            eaten,
            step: *step,
        };
        match bodies {
            Bodies::Kinematic(c) => team.advance(t, c, commands),
            #[cfg(feature = "dynamic")]
            Bodies::Dynamic(c) => team.advance(t, &mut **c, commands),
        }
        self.step += 1;
        self.sense();
        true
    }

    /// Members.
    pub fn size(&self) -> usize {
        self.members.len()
    }

    /// Member i's readings (one per terminal).
    pub fn readings(&self, i: usize) -> &[f32] {
        &self.members[i].readings
    }

    /// Member i's state.
    pub fn state(&self, i: usize) -> &RobotState {
        &self.members[i].state
    }

    /// What member i earned so far.
    pub fn outcome(&self, i: usize) -> &EpisodeOutcome {
        &self.members[i].outcome
    }

    /// Member i's fitness so far; once it stopped acting, its episode's fitness.
    pub fn fitness(&self, i: usize) -> f64 {
        let m = &self.members[i];
        let closing = if m.acting && !self.done {
            0.0
        } else {
            self.task.closing(m)
        };
        m.outcome.fitness + closing
    }

    /// Whether member i still acts.
    pub fn acting(&self, i: usize) -> bool {
        self.members[i].acting && !self.done
    }

    /// Whether the episode has ended.
    pub fn done(&self) -> bool {
        self.done
    }

    /// Steps carried out.
    pub fn steps(&self) -> usize {
        self.step
    }

    /// Which food sources are eaten.
    pub fn eaten(&self) -> &[bool] {
        &self.eaten
    }
}

#[cfg(test)]
mod tests {
    use gep_core::{Chromosome, LinkerPrograms, Phenotype, Prng};
    use rand::SeedableRng;

    use super::*;
    use crate::Algorithm;
    use crate::continuous::{
        ControlMode, ForagingParams, Noise, RobotParams, TaskKind, TerminalSet, builtin, genome,
    };

    /// Random programs stepped a command at a time earn, from every start, the fitness an
    /// evaluation gives them, bit for bit: noisy obstacle avoidance and foraging.
    #[test]
    fn a_program_stepped_a_command_at_a_time_earns_its_evaluations_fitness() {
        let set = TerminalSet {
            energy: true,
            constants: vec![0.5],
        };
        let (terminals, g) = genome(&Algorithm::Unigenic, 5, 1, &set).unwrap();
        let linkers = LinkerPrograms::new(&g);
        let noisy = Noise {
            sensor_relative: 0.1,
            wheel_relative: 0.1,
            ..Noise::default()
        };
        let tasks = [
            (
                "test2",
                TaskKind::ObstacleAvoidance(Default::default()),
                noisy,
            ),
            (
                "forage",
                TaskKind::Foraging(ForagingParams {
                    steps: 400,
                    ..Default::default()
                }),
                Noise::default(),
            ),
        ];
        let mut rng = Prng::seed_from_u64(3);
        for (world, kind, noise) in tasks {
            let task = ContinuousTask::new(
                builtin(world).unwrap(),
                RobotParams::default(),
                ControlMode::actions(2.0),
                kind,
                terminals.clone(),
            )
            .unwrap()
            .under(noise)
            .unwrap();
            let key = NoiseKey {
                seed: 9,
                generation: 2,
            };
            for _ in 0..30 {
                let c = Chromosome::random(&g, &mut rng);
                let p = Phenotype::express(&g, &linkers, &c);
                let mut e = task.stepwise(task.kinematic_body(), 0, key, 0).unwrap();
                while !e.done() {
                    let mut out = [0u16; 2];
                    task.decide(&p, e.readings(), &mut out);
                    assert!(e.step(Command::Terminals(out)));
                }
                assert!(!e.step(Command::Terminals([0; 2])), "no step after the end");
                let fitness = task.fitness_under(&p, key);
                assert_eq!(e.fitness().to_bits(), fitness.to_bits(), "{world}");
            }
        }
    }
}
