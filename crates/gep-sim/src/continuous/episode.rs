//! A lone robot's episode a step at a time, for a caller's own loop (Gymnasium): the member
//! step of the one episode stepper ([`super::stepper`]), split where a decision is taken, so
//! that each call carries out one command and senses the next readings.

use super::control::set_wheels;
use super::noise::NoiseKey;
use super::robot::{Body, RobotState};
use super::stepper::Physics;
use super::stepper::{Member, Solo};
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
        match command {
            Command::Terminals(out) => {
                t.solo_act(
                    m,
                    &mut crew,
                    out,
                    0,
                    self.step,
                    &mut self.eaten,
                    &mut observe,
                );
            }
            Command::Wheels(left, right) => {
                m.outcome.gene_use[0] += 1;
                set_wheels(&t.robot, &mut m.state, left, right);
                let act = t.carry_out(m, [u16::MAX; 2], 0, 0.0);
                t.solo_move(m, &mut crew, act, self.step, &mut self.eaten, &mut observe);
            }
        }
        drop(observe);
        self.last = last;
        self.step += 1;
        self.sense();
        true
    }
}
