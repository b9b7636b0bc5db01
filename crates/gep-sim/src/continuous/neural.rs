//! Networks in continuous worlds: what a network reads (the readings a GEP controller reads)
//! and how its outputs drive the robot, through the one episode stepper.

use gep_core::Phenotype;

use super::control::ControlMode;
use super::control::Decision;
use super::noise::NoiseKey;
use super::robot::Physics;
use super::task::{ContinuousTask, Sensing, StepRecord};
use crate::network::{Controller, Network};

/// The command a network's step gives under differential drive: no terminal.
pub const NO_TERMINAL: u16 = u16::MAX;

/// A member's controller during an episode, with a network's scratch.
pub(super) enum Brain<'a> {
    /// A program (its decision through [`ContinuousTask::decide`]).
    Program(&'a Phenotype),
    /// A network and its input, hidden and output values.
    Network {
        net: &'a Network,
        input: Vec<f64>,
        hidden: Vec<f64>,
        out: Vec<f64>,
    },
}

impl Brain<'_> {
    /// The decision on `readings` (the gene that made it: 0 for a network).
    #[inline(always)]
    pub(super) fn decide(
        &mut self,
        t: &ContinuousTask,
        readings: &[f32],
        d: &mut Decision,
    ) -> usize {
        match self {
            Brain::Program(p) => t.decide(p, readings, &mut d.out),
            Brain::Network {
                net,
                input,
                hidden,
                out,
            } => {
                t.network_input(readings, input);
                if matches!(t.mode, ControlMode::DifferentialDrive) {
                    net.forward(input, hidden, out);
                    let top = t.mode.top_speed(&t.robot) as f64;
                    d.wheels = Some([(out[0].tanh() * top) as f32, (out[1].tanh() * top) as f32]);
                    d.out = [NO_TERMINAL; 2];
                } else {
                    let k = net.choose(input, hidden, out) as u16;
                    d.out = [k, k];
                }
                0
            }
        }
    }
}

impl ContinuousTask {
    /// The inputs a network reads: the 8 sensors (each reading over its range, 0 to 1), then
    /// the battery E when the terminal set has it.
    pub fn network_inputs(&self) -> usize {
        8 + usize::from(self.terminals.energy.is_some())
    }

    /// The outputs a network computes: one per action terminal (F, FL, L, BL, B, BR, R, FR,
    /// the largest chosen), or the two wheel speeds under differential drive (tanh × the
    /// top speed, left first).
    pub fn network_outputs(&self) -> usize {
        match self.mode {
            ControlMode::DifferentialDrive => 2,
            _ => 8,
        }
    }

    /// The names of a network's inputs, in order.
    pub fn network_input_names(&self) -> Vec<String> {
        let mut names: Vec<String> = super::SENSOR_NAMES.iter().map(|s| s.to_string()).collect();
        if self.terminals.energy.is_some() {
            names.push("E".into());
        }
        names
    }

    /// What `controller` commands on `readings` (the readings of a step): the terminal(s) it
    /// returns, or a network's wheel speeds under differential drive; the decision an
    /// episode's step takes.
    pub fn controller_command(
        &self,
        controller: Controller<'_>,
        readings: &[f32],
    ) -> super::Command {
        let mut brain = self.brains(&[controller]).remove(0);
        let mut d = Decision {
            out: [0; 2],
            wheels: None,
        };
        brain.decide(self, readings, &mut d);
        match d.wheels {
            Some([l, r]) => super::Command::Wheels(l, r),
            None => super::Command::Terminals(d.out),
        }
    }

    /// What divides each sensor's reading into a network's input (its range).
    pub fn network_scales(&self) -> [f32; 8] {
        self.sensors.ranges
    }

    /// A network's input for `readings`.
    #[inline(always)]
    fn network_input(&self, readings: &[f32], input: &mut [f64]) {
        for i in 0..8 {
            input[i] = (readings[i] / self.sensors.ranges[i]) as f64;
        }
        if let Some(e) = self.terminals.energy {
            input[8] = readings[e] as f64;
        }
    }

    /// Each member's controller with its scratch (a lone robot: one).
    pub(super) fn brains<'a>(&self, controllers: &[Controller<'a>]) -> Vec<Brain<'a>> {
        controllers
            .iter()
            .map(|c| match *c {
                Controller::Program(p) => Brain::Program(p),
                Controller::Network(net) => Brain::Network {
                    net,
                    input: vec![0.0; net.inputs()],
                    hidden: vec![0.0; net.hidden()],
                    out: vec![0.0; net.outputs()],
                },
            })
            .collect()
    }

    /// The fitness of `net` driving the robot (a team: every member) under the noise of
    /// `key`, as [`ContinuousTask::fitness_under`] scores a program.
    pub fn network_fitness_under(&self, net: &Network, key: NoiseKey) -> f64 {
        let members = if self.is_team() { self.team.size } else { 1 };
        let controllers = vec![Controller::Network(net); members];
        if self.physics == Physics::Dynamic {
            return self
                .controller_trials(&controllers, key, |_, _, _| {})
                .fitness;
        }
        let mut brains = self.brains(&controllers);
        let mut decide = |i: usize, r: &[f32], d: &mut Decision| brains[i].decide(self, r, d);
        // a network reads every sensor, and never NEAR
        let sensing = Sensing {
            used: u8::MAX,
            near: false,
        };
        let trials: Vec<f64> = (0..self.noise.trials)
            .map(|t| {
                let o = self.trial(
                    (members, 1),
                    key,
                    t,
                    sensing,
                    &mut decide,
                    None::<fn(usize, &StepRecord)>,
                );
                o.iter().map(|e| e.fitness).sum()
            })
            .collect();
        self.aggregate(trials.into_iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Algorithm;
    use crate::continuous::{RobotParams, TaskKind, TerminalSet, builtin, genome};

    fn task(mode: ControlMode) -> ContinuousTask {
        let (terminals, _) = genome(&Algorithm::Unigenic, 1, 1, &TerminalSet::default()).unwrap();
        ContinuousTask::new(
            builtin("test2").unwrap(),
            RobotParams::default(),
            mode,
            TaskKind::ObstacleAvoidance(Default::default()),
            terminals,
        )
        .unwrap()
    }

    /// A network whose only nonzero weight is output `k`'s bias always chooses `k`: its
    /// episode is the program that always returns terminal `k`.
    #[test]
    fn a_constant_network_drives_as_the_constant_program() {
        let t = task(ControlMode::actions(2.0));
        let (ni, nh, no) = (t.network_inputs(), 3, t.network_outputs());
        assert_eq!((ni, no), (8, 8));
        let mut w = vec![0.0; crate::network::weight_count(ni, nh, no)];
        // output 0 (F): bias 1
        w[nh * (ni + 1)] = 1.0;
        let net = Network::new(ni, nh, no, w).unwrap();
        let fit = t.network_fitness_under(&net, NoiseKey::default());
        let observed = t.controller_trials(
            &[Controller::Network(&net)],
            NoiseKey::default(),
            |_, _, r| {
                assert_eq!(r.action, [0, 0]);
            },
        );
        assert_eq!(fit, observed.fitness, "observed and unobserved agree");
        assert!(fit != 0.0);
    }

    #[test]
    fn a_network_drives_two_wheels_under_differential_drive() {
        let t = task(ControlMode::DifferentialDrive);
        let (ni, nh, no) = (t.network_inputs(), 2, t.network_outputs());
        assert_eq!(no, 2);
        let mut w = vec![0.0; crate::network::weight_count(ni, nh, no)];
        let base = nh * (ni + 1);
        // both wheels forward at tanh(0.5) of the top speed: straight ahead
        w[base] = 0.5;
        w[base + nh + 1] = 0.5;
        let net = Network::new(ni, nh, no, w).unwrap();
        let mut moved = 0.0f32;
        let mut last = None;
        t.controller_trials(
            &[Controller::Network(&net)],
            NoiseKey::default(),
            |_, _, r| {
                assert_eq!(r.action, [NO_TERMINAL; 2]);
                if let Some(p) = last {
                    let p: super::super::Pose = p;
                    moved += (r.pose.x - p.x).hypot(r.pose.y - p.y);
                    assert!(
                        (r.pose.theta - p.theta).abs() < 1e-6 || r.collided,
                        "no turn"
                    );
                }
                last = Some(r.pose);
            },
        );
        assert!(moved > 0.0);
        let top = ControlMode::DifferentialDrive.top_speed(&t.robot);
        let speed = (0.5f64.tanh() * top as f64) as f32;
        assert_eq!(
            t.controller_command(Controller::Network(&net), &[0.5; 8]),
            super::super::Command::Wheels(speed, speed)
        );
    }

    /// The command a network gives on readings is the one its episode's steps take.
    #[test]
    fn a_networks_command_is_its_steps_decision() {
        let t = task(ControlMode::actions(2.0));
        let (ni, nh, no) = (t.network_inputs(), 3, t.network_outputs());
        // hidden unit 0 is tanh(4 F - 2), for F the front reading over its range; output 0
        // (forward) is it and output 2 (left) its negative: forward while the way ahead is
        // clear (F > 0.5), left where a wall is near
        let mut w = vec![0.0; crate::network::weight_count(ni, nh, no)];
        w[0] = -2.0;
        w[1] = 4.0;
        let out = |k: usize| nh * (ni + 1) + k * (nh + 1);
        w[out(2) + 1] = -1.0;
        w[out(0) + 1] = 1.0;
        let net = Network::new(ni, nh, no, w).unwrap();
        let mut seen = [false; 2];
        t.controller_trials(
            &[Controller::Network(&net)],
            NoiseKey::default(),
            |_, _, r| {
                let want = t.controller_command(Controller::Network(&net), &r.readings);
                assert_eq!(super::super::Command::Terminals(r.action), want);
                seen[usize::from(r.action[0] == 0)] = true;
            },
        );
        assert_eq!(seen, [true, true], "both terminals chosen in the episode");
    }
}
