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
use super::noise::NoiseKey;
use super::stepper::Decision;
use super::task::{ContinuousTask, Sensing, TaskKind};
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
        let mut decide = |i: usize, r: &[f32], c: &mut Decision| match &diagrams[i] {
            Some(d) => {
                d.decide(r, &mut c.out);
                0
            }
            None => self.decide(programs[i], r, &mut c.out),
        };
        self.fitness_with(programs, key, sensing, &mut decide)
    }
}
