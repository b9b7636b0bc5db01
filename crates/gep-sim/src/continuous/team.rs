//! Teams of robots in one continuous world (beyond the study, its section 6.3.2): members at
//! the world's first starts, in order, that sense each other (their rays meet the other
//! bodies) and collide with each other. On the kinematic body a move into another body is
//! refused and counts as a collision, and the members act in turn at every control step,
//! member 0 first; on rapier2d's dynamic bodies every member senses and decides in member
//! order, then one physics step moves them all and a contact is a collision. The team's fitness
//! is the sum of its members' (food shared in foraging), and dispersion scores members that
//! keep apart from each other and the walls.

use gep_core::Phenotype;
use gep_core::coevolution::PartnerChoice;
use serde::{Deserialize, Serialize};

use super::behaviour::{Diagram, diagram};
#[cfg(feature = "dynamic")]
use super::dynamic::DynamicTeam;
use super::noise::{NoiseDraw, NoiseKey};
use super::robot::{Advance, Body, KinematicBody, RobotState, wrap};
use super::task::{
    ContinuousTask, EndReason, EpisodeOutcome, Sensing, StepRecord, TaskKind, Trials,
};
use super::world::Pose;
use crate::error::SimError;

/// A team (`[team]`): how many robots share the world and where their controllers come
/// from. One robot by default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Team {
    /// Robots in the world, at its first `size` start poses. Default 1.
    pub size: usize,
    /// Every member runs the evolved controller (`homogeneous`, the default), or member i
    /// plays role i, each role evolved in a population of its own (`coevolved`).
    #[serde(skip_serializing_if = "is_default")]
    pub control: TeamControl,
    /// The partners a co-evolved member is scored with: the best of each other role's
    /// previous generation (`best`, the default) or a random member of it (`random`).
    #[serde(skip_serializing_if = "is_default", with = "partners")]
    pub partners: PartnerChoice,
    /// The roles, when given: one per member when co-evolved, one when homogeneous (a check
    /// of what the config means; `control` decides).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roles: Option<usize>,
}

/// How a team's members get their controllers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TeamControl {
    /// One controller for every member.
    #[default]
    Homogeneous,
    /// A heterogeneous team by cooperative co-evolution (Potter & De Jong 1994): one role
    /// per member, one population per role.
    Coevolved,
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

/// `team.partners` as `"best"` or `"random"`.
mod partners {
    use gep_core::coevolution::PartnerChoice;
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    pub fn serialize<S: Serializer>(p: &PartnerChoice, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(match p {
            PartnerChoice::Best => "best",
            PartnerChoice::Random => "random",
        })
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<PartnerChoice, D::Error> {
        match String::deserialize(d)?.as_str() {
            "best" => Ok(PartnerChoice::Best),
            "random" => Ok(PartnerChoice::Random),
            other => Err(D::Error::custom(format!(
                "unknown partners `{other}`: give \"best\" or \"random\""
            ))),
        }
    }
}

impl Default for Team {
    fn default() -> Self {
        Team {
            size: 1,
            control: TeamControl::Homogeneous,
            partners: PartnerChoice::Best,
            roles: None,
        }
    }
}

impl Team {
    /// The roles its controllers are evolved in: one per member when co-evolved, else one.
    pub fn roles(&self) -> usize {
        match self.control {
            TeamControl::Homogeneous => 1,
            TeamControl::Coevolved => self.size,
        }
    }
}

/// One member during a team episode.
struct Member<'t> {
    state: RobotState,
    outcome: EpisodeOutcome,
    scorer: super::scoring::Scorer<'t>,
    start_key: u64,
    left_start: bool,
    still: usize,
    acting: bool,
    noise: Option<NoiseDraw<'t>>,
    readings: Vec<f32>,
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
    /// The same task for `team` (checked against the world and the task).
    pub fn with_team(mut self, team: Team) -> Result<Self, SimError> {
        let bad = |reason: String| {
            Err(SimError::Setting {
                key: "team",
                reason,
            })
        };
        if team.size == 0 || team.size > 64 {
            return bad(format!("size {} must be 1 to 64 robots", team.size));
        }
        if team.size > self.world.starts.len() {
            return bad(format!(
                "size {} is more robots than world {} has starts ({}); add [[starts]] or give at most {}",
                team.size,
                self.world.name,
                self.world.starts.len(),
                self.world.starts.len()
            ));
        }
        if team.control == TeamControl::Coevolved && team.size < 2 {
            return bad(format!(
                "control = \"coevolved\" evolves one role per member, and size {} gives one role: give size = 2 or more, or control = \"homogeneous\"",
                team.size
            ));
        }
        if let Some(roles) = team.roles
            && roles != team.roles()
        {
            return Err(SimError::Setting {
                key: "team.roles",
                reason: match team.control {
                    TeamControl::Homogeneous => format!(
                        "{roles} roles, and a homogeneous team has one (every member runs the same controller): set control = \"coevolved\" with size = {roles}, or drop roles"
                    ),
                    TeamControl::Coevolved => format!(
                        "{roles} roles, and a co-evolved team of {} has one per member: give roles = {} or drop it",
                        team.size, team.size
                    ),
                },
            });
        }
        if team.control == TeamControl::Homogeneous && team.partners != PartnerChoice::Best {
            return Err(SimError::Setting {
                key: "team.partners",
                reason: "chooses the partners of co-evolved roles, and this team is homogeneous (every member runs one controller): set control = \"coevolved\" or drop partners".into(),
            });
        }
        if team.size > 1 && matches!(self.task, TaskKind::WallFollowing(_)) {
            return bad("wall following scores one robot from each start in turn; a team needs obstacle-avoidance, foraging or dispersion".into());
        }
        let r = self.robot.radius;
        let starts = &self.world.starts[..team.size];
        for (i, a) in starts.iter().enumerate() {
            for (j, b) in starts.iter().enumerate().skip(i + 1) {
                let d = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt();
                if d < 2.0 * r {
                    return bad(format!(
                        "the starts of members {} and {} are {d:.2} m apart, less than two radii ({} m): the robots overlap; move a start",
                        i + 1,
                        j + 1,
                        2.0 * r
                    ));
                }
            }
        }
        if let Some((key, side)) =
            super::task::lattice_side(&self.task, &self.world, &self.robot, self.mode)
        {
            super::task::check_lattice(key, side, &self.world, team.size)?;
        }
        self.team = team;
        Ok(self)
    }

    /// The team (one robot unless the config gives one).
    pub fn team(&self) -> &Team {
        &self.team
    }

    /// Whether episodes run the team loop: several robots, or dispersion.
    pub fn is_team(&self) -> bool {
        self.team.size > 1 || matches!(self.task, TaskKind::Dispersion(_))
    }

    /// Every trial of the team whose member i runs `programs[i]`, under the noise of `key`
    /// (member i draws the stream of start i), reporting each step with its trial's and
    /// member's index; `outcomes[trial][member]`.
    pub fn team_trials(
        &self,
        programs: &[&Phenotype],
        key: NoiseKey,
        observe: impl FnMut(usize, usize, &StepRecord),
    ) -> Trials {
        self.member_trials(programs, key, false, observe)
    }

    /// As [`ContinuousTask::team_trials`], on rapier2d's dynamic bodies, all in one physics
    /// world.
    #[cfg(feature = "dynamic")]
    pub fn dynamic_team_trials(
        &self,
        programs: &[&Phenotype],
        key: NoiseKey,
        observe: impl FnMut(usize, usize, &StepRecord),
    ) -> Trials {
        self.member_trials(programs, key, true, observe)
    }

    /// Every trial of the team, on dynamic bodies if `dynamic`.
    fn member_trials(
        &self,
        programs: &[&Phenotype],
        key: NoiseKey,
        dynamic: bool,
        mut observe: impl FnMut(usize, usize, &StepRecord),
    ) -> Trials {
        let mut decide = |i: usize, r: &[f32], out: &mut [u16; 2]| self.decide(programs[i], r, out);
        let genes = programs.iter().map(|p| p.genes()).max().unwrap_or(1);
        let team = (programs.len(), genes);
        let outcomes: Vec<Vec<EpisodeOutcome>> = (0..self.noise.trials)
            .map(|t| {
                let observe = |i: usize, r: &StepRecord| observe(t, i, r);
                #[cfg(feature = "dynamic")]
                if dynamic {
                    return self.dynamic_team_episode(team, key, t, &mut decide, observe);
                }
                #[cfg(not(feature = "dynamic"))]
                let _ = dynamic;
                self.team_episode(team, key, t, Sensing::ALL, &mut decide, observe)
            })
            .collect();
        let fitness = self.aggregate(outcomes.iter().map(|o| o.iter().map(|e| e.fitness).sum()));
        Trials { outcomes, fitness }
    }

    /// The fitness of the team whose member i runs `programs[i]`, under the noise of `key`
    /// (each member deciding by its program's decision diagram where it has one).
    pub fn team_fitness_under(&self, programs: &[&Phenotype], key: NoiseKey) -> f64 {
        let outputs = self.mode.outputs();
        let diagrams: Vec<Option<Diagram>> = programs
            .iter()
            .map(|p| diagram(&self.terminals, p, outputs))
            .collect();
        let sensing = programs
            .iter()
            .zip(&diagrams)
            .map(|(p, d)| match d {
                Some(d) => self.diagram_sensing(d),
                None => self.sensing(p),
            })
            .fold(Sensing::NONE, Sensing::union);
        let mut decide = |i: usize, r: &[f32], out: &mut [u16; 2]| match &diagrams[i] {
            Some(d) => {
                d.decide(r, out);
                0
            }
            None => self.decide(programs[i], r, out),
        };
        let genes = programs.iter().map(|p| p.genes()).max().unwrap_or(1);
        self.team_fitness_with((programs.len(), genes), key, sensing, &mut decide)
    }

    /// The fitness of a team of `n` members with at most `genes` genes, member i deciding by
    /// `decide(i, readings, out)`, casting the rays of `sensing`.
    pub(super) fn team_fitness_with(
        &self,
        team: (usize, usize),
        key: NoiseKey,
        sensing: Sensing,
        decide: &mut impl FnMut(usize, &[f32], &mut [u16; 2]) -> usize,
    ) -> f64 {
        let trials = (0..self.noise.trials).map(|t| {
            let o = self.team_episode(team, key, t, sensing, &mut *decide, |_, _| {});
            o.iter().map(|e| e.fitness).sum()
        });
        self.aggregate(trials)
    }

    /// One trial of a team of `n` members whose programs have at most `genes` genes, member
    /// i acting on `decide(i, readings, out)` (which returns the gene it used) and casting
    /// the rays of `sensing`: each member's episode. On the kinematic body the members move
    /// in turn, each seeing the others where they are now.
    pub(super) fn team_episode(
        &self,
        (n, genes): (usize, usize),
        key: NoiseKey,
        trial: usize,
        sensing: Sensing,
        decide: &mut impl FnMut(usize, &[f32], &mut [u16; 2]) -> usize,
        mut observe: impl FnMut(usize, &StepRecord),
    ) -> Vec<EpisodeOutcome> {
        let starts = &self.world.starts[..n];
        let mut members = self.members(starts, genes, key, trial);
        let mut bodies: Vec<KinematicBody<'_>> = (starts.iter())
            .map(|&start| {
                let mut body = self.kinematic_body();
                body.reset(start);
                body
            })
            .collect();
        let mut eaten = vec![false; self.world.food.len()];
        let mut at: Vec<[f32; 2]> = starts.iter().map(|s| [s.x, s.y]).collect();
        for step in 0..self.task.steps() {
            if !members.iter().any(|m| m.acting) {
                break;
            }
            for (i, (m, body)) in members.iter_mut().zip(&mut bodies).enumerate() {
                if m.acting {
                    let decide = |r: &[f32], out: &mut [u16; 2]| decide(i, r, out);
                    let rays = self.member_rays(body, (i, &at), sensing);
                    let act = self.member_decide(m, rays, sensing, decide);
                    let adv = self.member_move(body, (i, &at), &act);
                    m.state.pose = body.pose();
                    at[i] = [m.state.pose.x, m.state.pose.y];
                    let record = self.member_score(m, (i, &at), act, adv, step, &mut eaten);
                    observe(i, &record);
                }
            }
        }
        self.team_outcomes(members)
    }

    /// One trial of the team on rapier2d's dynamic bodies, all in one physics world: every
    /// member senses (rays meet the other bodies' colliders) and decides in member order,
    /// then one physics step moves them all together; contacts, with a wall or another
    /// robot, are collisions.
    #[cfg(feature = "dynamic")]
    pub(super) fn dynamic_team_episode(
        &self,
        (n, genes): (usize, usize),
        key: NoiseKey,
        trial: usize,
        decide: &mut impl FnMut(usize, &[f32], &mut [u16; 2]) -> usize,
        mut observe: impl FnMut(usize, &StepRecord),
    ) -> Vec<EpisodeOutcome> {
        let starts = &self.world.starts[..n];
        let mut members = self.members(starts, genes, key, trial);
        let r = &self.robot;
        let mut world = DynamicTeam::new(&self.world, starts, (r.radius, r.mass, r.dt))
            .with_sensors(self.sensors.angles);
        let mut eaten = vec![false; self.world.food.len()];
        let mut at: Vec<[f32; 2]> = starts.iter().map(|s| [s.x, s.y]).collect();
        let mut acts: Vec<Option<Act>> = vec![None; n];
        for step in 0..self.task.steps() {
            if !members.iter().any(|m| m.acting) {
                break;
            }
            for (i, m) in members.iter_mut().enumerate() {
                acts[i] = None;
                if !m.acting {
                    world.command(i, 0.0, 0.0, 0.0);
                    continue;
                }
                let decide = |r: &[f32], out: &mut [u16; 2]| decide(i, r, out);
                let mut rays = [0.0f32; 8];
                world.sense(i, self.sensors.reach, &mut rays);
                let act = self.member_decide(m, rays, Sensing::ALL, decide);
                world.command(i, act.v, act.omega, act.turn);
                acts[i] = Some(act);
            }
            world.step();
            for (i, m) in members.iter_mut().enumerate() {
                m.state.pose = world.pose(i);
                at[i] = [m.state.pose.x, m.state.pose.y];
            }
            for (i, m) in members.iter_mut().enumerate() {
                let Some(act) = acts[i].take() else {
                    continue;
                };
                let adv = world.advance_of(i);
                let record = self.member_score(m, (i, &at), act, adv, step, &mut eaten);
                observe(i, &record);
            }
        }
        self.team_outcomes(members)
    }

    /// The members of a team at `starts`, before their first step.
    fn members(
        &self,
        starts: &[Pose],
        genes: usize,
        key: NoiseKey,
        trial: usize,
    ) -> Vec<Member<'_>> {
        let battery = match &self.task {
            TaskKind::Foraging(p) => p.battery,
            _ => 1.0,
        };
        (starts.iter().enumerate())
            .map(|(i, &start)| {
                let mut scorer = self.scorer();
                let start_key = scorer.key(start);
                scorer.visit(start_key);
                Member {
                    state: RobotState {
                        pose: start,
                        battery,
                        ..RobotState::default()
                    },
                    outcome: EpisodeOutcome {
                        fitness: 0.0,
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
                    noise: self.draw(key, i, trial),
                    readings: self.terminals.readings(),
                }
            })
            .collect()
    }

    /// Each member's episode, the never-left-the-start penalty of obstacle avoidance added.
    fn team_outcomes(&self, members: Vec<Member<'_>>) -> Vec<EpisodeOutcome> {
        members
            .into_iter()
            .map(|mut m| {
                if let TaskKind::ObstacleAvoidance(p) = &self.task
                    && !m.left_start
                {
                    m.outcome.fitness += p.never_left;
                }
                m.outcome
            })
            .collect()
    }

    /// The rays of member `i` on the kinematic body: the scene's, shortened where they meet
    /// another member's disc (`at` holds every member's position).
    #[inline(always)]
    fn member_rays(
        &self,
        body: &mut KinematicBody<'_>,
        (i, at): (usize, &[[f32; 2]]),
        sensing: Sensing,
    ) -> [f32; 8] {
        let r = self.robot.radius;
        let mut rays = [0.0f32; 8];
        let cast = sensing.used & !self.sensors.sampled;
        body.sense_some(self.sensors.reach, cast, &mut rays);
        let pose = body.pose();
        let reach = self.sensors.reach + 2.0 * r;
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
                if sensing.used & (1 << k) == 0 || d - 2.0 * r > *ray + 1e-4 {
                    continue;
                }
                if let Some((towards, half)) = window {
                    let off = wrap(pose.theta + self.sensors.angles[k] - towards);
                    if off.abs() > half {
                        continue;
                    }
                }
                let (s, co) = (pose.theta + self.sensors.angles[k]).sin_cos();
                let origin = [pose.x + r * co, pose.y + r * s];
                if let Some(d) = ray_disc(origin, [co, s], *c, r, *ray) {
                    *ray = d;
                }
            }
        }
        rays
    }

    /// A member's readings from its `rays` and its decision: the command, the gene that
    /// chose it and the velocities its wheels carry out.
    #[inline(always)]
    fn member_decide(
        &self,
        m: &mut Member<'_>,
        mut rays: [f32; 8],
        sensing: Sensing,
        mut decide: impl FnMut(&[f32], &mut [u16; 2]) -> usize,
    ) -> Act {
        let t = &*self.terminals;
        let plain = self.plain(&m.noise);
        if !plain {
            self.read_sensors(m.state.pose, &mut rays, sensing.used, &mut m.noise);
        }
        m.readings[..8].copy_from_slice(&rays);
        if sensing.near {
            m.readings[t.near] = rays.iter().copied().fold(f32::INFINITY, f32::min);
        }
        if let Some(e) = t.energy {
            m.readings[e] = m.state.battery;
        }
        let mut out = [0u16; 2];
        let gene = decide(&m.readings, &mut out);
        let last = m.outcome.gene_use.len() - 1;
        m.outcome.gene_use[gene.min(last)] += 1;
        let turn = self.mode.apply(
            &self.robot,
            &self.sensors.angles,
            &mut m.state,
            &out,
            &m.readings,
        );
        let (v, omega, turn) = if plain {
            (m.state.v, m.state.omega, turn)
        } else {
            self.wheels(&m.state, turn, &mut m.noise)
        };
        Act {
            rays,
            out,
            gene,
            v,
            omega,
            turn,
        }
    }

    /// Moves member `i`'s kinematic body by `act`, unless the move meets a wall or another
    /// member (then it stays where it was, turned).
    #[inline(always)]
    fn member_move(
        &self,
        body: &mut KinematicBody<'_>,
        (i, at): (usize, &[[f32; 2]]),
        act: &Act,
    ) -> Advance {
        let r = self.robot.radius;
        let before = body.pose();
        let mut adv = body.advance(act.v, act.omega, act.turn, self.robot.dt);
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
        adv
    }

    /// Scores member `i`'s step after its move (`at`: every member's position, its own
    /// updated): odometry, collisions, new ground, food, dispersion and the stop rules.
    #[inline(always)]
    fn member_score(
        &self,
        m: &mut Member<'_>,
        (i, at): (usize, &[[f32; 2]]),
        act: Act,
        adv: Advance,
        step: usize,
        eaten: &mut [bool],
    ) -> StepRecord {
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
        let record = StepRecord {
            step,
            pose: m.state.pose,
            readings: act.rays,
            action: act.out,
            gene: act.gene,
            fitness: o.fitness,
            battery: m.state.battery,
            collided: adv.collided,
            ate,
        };
        if adv.collided && self.stops_on_collision() {
            o.end = EndReason::Collision;
            m.acting = false;
        } else if let Some(end) = self.stop_rule(o, step, m.still, m.state.battery) {
            o.end = end;
            m.acting = false;
        }
        record
    }
}

/// What a member does in a step: its readings, command, the gene that chose it, and the
/// velocities and turn its wheels carry out.
#[derive(Clone, Copy, Debug)]
struct Act {
    rays: [f32; 8],
    out: [u16; 2],
    gene: usize,
    v: f32,
    omega: f32,
    turn: f32,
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
