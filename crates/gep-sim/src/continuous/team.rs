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

use super::behaviour::{Diagram, diagram};
use super::control::Decision;
use super::noise::NoiseKey;
use super::task::{ContinuousTask, Sensing, TaskKind};
use super::team_config::{Team, TeamControl};
use crate::error::SimError;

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
