//! Every topic and schema name of a run file, and the text of each schema: the one place
//! that spells them.

/// The profile string of gepbot run files.
pub const PROFILE: &str = "gepbot";
/// Topic of the config message (the first message of every run file).
pub const CONFIG: &str = "/gepbot/config";

/// Schema names, as the channels of a run file declare them.
pub mod schema {
    /// The config message.
    pub const CONFIG: &str = "gepbot.Config";
    /// One generation's statistics.
    pub const GENERATION: &str = "gepbot.Generation";
    /// The best chromosome of a generation.
    pub const BEST: &str = "gepbot.Best";
    /// The last population of a run.
    pub const POPULATION: &str = "gepbot.Population";
    /// How a run ended.
    pub const SUMMARY: &str = "gepbot.Summary";
    /// The partners of a co-evolved team's roles in one generation.
    pub const PARTNERS: &str = "gepbot.Partners";
    /// The team a co-evolved team-run ended with.
    pub const TEAM: &str = "gepbot.Team";
    /// Foxglove's scene of entities (arena, robot, path).
    pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
    /// Foxglove's transform of one frame into its parent.
    pub const FRAME_TRANSFORM: &str = "foxglove.FrameTransform";
}

const SCENE_SCHEMA: &str = include_str!("../schemas/foxglove.SceneUpdate.json");
const TF_SCHEMA: &str = include_str!("../schemas/foxglove.FrameTransform.json");

/// The JSON schema recorded for the schema `name`.
pub fn schema_text(name: &str) -> String {
    match name {
        schema::SCENE_UPDATE => SCENE_SCHEMA.to_string(),
        schema::FRAME_TRANSFORM => TF_SCHEMA.to_string(),
        schema::CONFIG => object_schema(name, &["config", "version", "seeds"]),
        schema::GENERATION => object_schema(
            name,
            &["run", "generation", "best", "mean", "median", "evaluations"],
        ),
        schema::BEST => object_schema(
            name,
            &["run", "generation", "fitness", "karva", "chromosome"],
        ),
        schema::POPULATION => object_schema(name, &["run", "generation", "chromosomes", "fitness"]),
        schema::SUMMARY => object_schema(name, &["run", "seed", "best", "generations"]),
        schema::PARTNERS => object_schema(name, &["team", "generation", "roles", "chromosomes"]),
        schema::TEAM => object_schema(name, &["team", "seed", "roles", "chromosomes", "fitness"]),
        other => object_schema(other, &[]),
    }
}

fn object_schema(title: &str, required: &[&str]) -> String {
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "required": required,
    })
    .to_string()
}

/// The topics of one run: `/run<k>/<kind>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunTopic {
    /// Each generation's statistics.
    Evolution,
    /// Each generation's best chromosome.
    Best,
    /// The last population.
    Population,
    /// How the run ended.
    Summary,
}

impl RunTopic {
    const ALL: [RunTopic; 4] = [
        RunTopic::Evolution,
        RunTopic::Best,
        RunTopic::Population,
        RunTopic::Summary,
    ];

    /// The last part of the topic's name.
    pub fn kind(self) -> &'static str {
        match self {
            RunTopic::Evolution => "evolution",
            RunTopic::Best => "best",
            RunTopic::Population => "population",
            RunTopic::Summary => "summary",
        }
    }

    /// The topic of run `run`.
    pub fn of(self, run: usize) -> String {
        format!("/run{run}/{}", self.kind())
    }

    /// The run and kind of a `/run<k>/<kind>` topic (`None` for any other topic).
    pub fn parse(topic: &str) -> Option<(usize, RunTopic)> {
        let rest = topic.strip_prefix("/run")?;
        let (k, kind) = rest.split_once('/')?;
        let t = Self::ALL.into_iter().find(|t| t.kind() == kind)?;
        Some((k.parse().ok()?, t))
    }
}

/// The topics of one co-evolved team-run: `/team<k>/<kind>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TeamTopic {
    /// Each generation's partners.
    Partners,
    /// The team it ended with.
    Summary,
}

impl TeamTopic {
    const ALL: [TeamTopic; 2] = [TeamTopic::Partners, TeamTopic::Summary];

    /// The last part of the topic's name.
    pub fn kind(self) -> &'static str {
        match self {
            TeamTopic::Partners => "partners",
            TeamTopic::Summary => "summary",
        }
    }

    /// The topic of team-run `team`.
    pub fn of(self, team: usize) -> String {
        format!("/team{team}/{}", self.kind())
    }

    /// The team-run and kind of a `/team<k>/<kind>` topic (`None` for any other topic).
    pub fn parse(topic: &str) -> Option<(usize, TeamTopic)> {
        let rest = topic.strip_prefix("/team")?;
        let (k, kind) = rest.split_once('/')?;
        let t = Self::ALL.into_iter().find(|t| t.kind() == kind)?;
        Some((k.parse().ok()?, t))
    }
}

/// The replay prefix of co-evolved team-run `team` in a run file.
pub fn team_prefix(team: usize) -> String {
    format!("/team{team}")
}

/// The topics of a replayed episode under a prefix (`/run<k>` in a run file).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneTopic {
    /// The static arena.
    Arena,
    /// The robot at each frame.
    Robot,
    /// The robot's frame in the world.
    Transform,
    /// The robot's whole path.
    Path,
}

impl SceneTopic {
    /// The topic under `prefix`.
    pub fn of(self, prefix: &str) -> String {
        let kind = match self {
            SceneTopic::Arena => "arena",
            SceneTopic::Robot => "robot",
            SceneTopic::Transform => "tf",
            SceneTopic::Path => "path",
        };
        format!("{prefix}/{kind}")
    }
}

/// The prefix of the scene topics of a file written by `replay --mcap`.
pub const REPLAY_PREFIX: &str = "/replay";

/// The replay prefix of run `run` in a run file.
pub fn run_prefix(run: usize) -> String {
    format!("/run{run}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_topics_parse_back() {
        for t in RunTopic::ALL {
            assert_eq!(RunTopic::parse(&t.of(12)), Some((12, t)));
        }
        assert_eq!(RunTopic::parse("/run3/arena"), None);
        assert_eq!(RunTopic::parse("/runx/best"), None);
        assert_eq!(RunTopic::parse(CONFIG), None);
        for t in TeamTopic::ALL {
            assert_eq!(TeamTopic::parse(&t.of(7)), Some((7, t)));
        }
        assert_eq!(TeamTopic::parse("/team2/robot"), None);
        assert_eq!(TeamTopic::parse("/run2/summary"), None);
    }
}
