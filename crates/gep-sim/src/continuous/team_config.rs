//! A team's section (`[team]`): how many robots share a world and where their controllers
//! come from (the episodes of teams: team.rs).

use gep_core::coevolution::PartnerChoice;
use serde::{Deserialize, Serialize};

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
