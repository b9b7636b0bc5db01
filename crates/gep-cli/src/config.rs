//! The experiment file: TOML with every key documented and unknown keys rejected, checked
//! without I/O beyond reading the file, then resolved into gep-core / gep-sim values.

use std::path::{Path, PathBuf};

use gep_core::EngineConfig;
use gep_sim::continuous::{ControlMode, RobotParams, TaskKind, TerminalSet};
use gep_sim::grid::GridParams;
use serde::{Deserialize, Serialize};

/// A whole experiment: worlds, robot, algorithm, evolution, runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// A name for the experiment (default: the file's stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Free text: what the experiment asks, what the study left open.
    #[serde(default)]
    pub description: Option<String>,
    /// Independent seeded runs. Default 1.
    #[serde(default = "one")]
    pub runs: usize,
    /// Base seed; run k uses a seed derived from (seed, k). Default 1.
    #[serde(default = "one_u64")]
    pub seed: u64,
    /// Training world and optional test worlds.
    pub world: WorldSection,
    /// The GEP algorithm, its genes and head length.
    pub algorithm: AlgorithmSection,
    /// Continuous worlds: extra terminals (battery E, constants).
    #[serde(default)]
    pub terminals: Option<TerminalSet>,
    /// Continuous worlds: how program results drive the robot. Default actions at 2.0 m/s.
    #[serde(default)]
    pub control: Option<ControlMode>,
    /// Continuous worlds: the robot (radius, wheel base, sensor range, control step).
    #[serde(default)]
    pub robot: Option<RobotParams>,
    /// Continuous worlds: kinematic (default) or dynamic (rapier2d) bodies.
    #[serde(default)]
    pub physics: Physics,
    /// Continuous worlds: the task and its fitness parameters. Default by world: wall rooms
    /// wall following, `forage` foraging, others obstacle avoidance.
    #[serde(default)]
    pub task: Option<TaskKind>,
    /// Grid worlds: the fitness parameters of eq. 4.1.
    #[serde(default)]
    pub grid: Option<GridParams>,
    /// Population, generations, rates, selection.
    #[serde(default)]
    pub evolution: EngineConfig,
    /// Tree GP (`algorithm.kind = "gp"`): depth limit, initial depths, crossover.
    #[serde(default)]
    pub gp: Option<GpSection>,
}

/// Tree GP's parameters beside the node limit (`algorithm.head`); Koza's defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpSection {
    /// The deepest a tree may be (a lone terminal has depth 0). Default 10.
    pub max_depth: usize,
    /// Depths of the initial trees (ramped half-and-half). Default [2, 6].
    pub init_depth: [usize; 2],
    /// Probability that a pair of selected parents is crossed. Default 0.9.
    pub crossover: f64,
    /// Probability that a crossover point is a function node. Default 0.9.
    pub function_points: f64,
}

impl Default for GpSection {
    fn default() -> Self {
        let d = gep_core::gp::GpConfig::default();
        GpSection {
            max_depth: d.max_depth,
            init_depth: d.init_depth,
            crossover: d.crossover,
            function_points: d.function_points,
        }
    }
}

fn one() -> usize {
    1
}

fn one_u64() -> u64 {
    1
}

/// Which body carries the robot in continuous worlds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Physics {
    /// Hand-stepped kinematic robot with parry2d queries (fast; the study's model).
    #[default]
    Kinematic,
    /// A rapier2d rigid body with contacts resolved by the physics pipeline.
    Dynamic,
}

/// The worlds of an experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSection {
    /// A built-in world (`gepbot worlds` lists them).
    #[serde(default)]
    pub name: Option<String>,
    /// Or a world file (TOML), relative to the config file.
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// Worlds the best controllers are also tested in (generalisation).
    #[serde(default)]
    pub test: Vec<String>,
}

/// The kind of GEP algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AlgorithmKind {
    /// ugGEP: one gene.
    Unigenic,
    /// mgGEP with a fixed linker.
    Multigenic,
    /// mgGEP-LE: evolved linker from a linking set.
    LinkerEvolution,
    /// mgGEP-RG: a regulator gene picks the structural gene.
    Regulated,
    /// One output per gene (differential drive).
    Independent,
    /// Koza-style tree GP (the study's baseline): `head` is the most nodes a tree may have.
    Gp,
}

/// The algorithm section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlgorithmSection {
    /// unigenic, multigenic, linker-evolution, regulated or independent.
    pub kind: AlgorithmKind,
    /// Head length h of every gene.
    pub head: usize,
    /// Number of genes. Default: 1 (unigenic), 2 (multigenic, LE, independent), 3 (regulated).
    #[serde(default)]
    pub genes: Option<usize>,
    /// multigenic: the linker's name (IF, OR, AND, IF-L, OA, ENERGY, CASCADED) or a template.
    #[serde(default)]
    pub linker: Option<String>,
    /// linker-evolution: the linking set.
    #[serde(default)]
    pub set: Vec<String>,
}

/// A config error that names its key and says what to do.
#[derive(Debug)]
pub struct ConfigError {
    /// The key (dotted path) at fault.
    pub key: String,
    /// What is wrong and the fix.
    pub reason: String,
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "key `{}`: {}", self.key, self.reason)
    }
}

/// The config text with each `key=value` of `sets` applied (dotted keys make tables).
pub fn apply_sets(text: &str, sets: &[String]) -> Result<String, String> {
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| e.message().replace('\n', " "))?;
    for set in sets {
        let (key, value) = set.split_once('=').ok_or_else(|| {
            format!("--set {set}: write key=value, e.g. --set grid.heading=compass")
        })?;
        let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(value.trim().to_string()));
        let parts: Vec<&str> = key.trim().split('.').collect();
        let mut table = &mut doc;
        for part in &parts[..parts.len() - 1] {
            let entry = table
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            table = entry
                .as_table_mut()
                .ok_or_else(|| format!("--set {set}: `{part}` is a value, not a section"))?;
        }
        table.insert(parts[parts.len() - 1].to_string(), value);
    }
    toml::to_string(&doc).map_err(|e| e.to_string())
}

/// Builds a [`ConfigError`].
pub fn bad(key: &str, reason: impl Into<String>) -> ConfigError {
    ConfigError {
        key: key.to_string(),
        reason: reason.into(),
    }
}

impl Config {
    /// Reads and parses a config file; errors are one line naming the file and position.
    pub fn load(path: &Path) -> anyhow::Result<Config> {
        Self::load_with(path, &[])
    }

    /// Reads a config file and applies `key=value` settings (`--set grid.heading=compass`)
    /// before parsing; a value is read as TOML (number, boolean, array, inline table) or
    /// else as a string.
    pub fn load_with(path: &Path, sets: &[String]) -> anyhow::Result<Config> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("{}: cannot read the config: {e}", path.display()))?;
        let text = if sets.is_empty() {
            text
        } else {
            apply_sets(&text, sets).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?
        };
        Self::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
    }

    /// Parses config text; a TOML error becomes one line with its line number.
    pub fn parse(text: &str) -> Result<Config, String> {
        toml::from_str(text).map_err(|e: toml::de::Error| {
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            let msg = e.message().replace('\n', " ");
            match line {
                Some(l) => format!("line {l}: {msg}"),
                None => msg,
            }
        })
    }

    /// Trains in the built-in world `name` instead (`--world`); it is no longer a test world.
    pub fn set_world(&mut self, name: &str) -> Result<(), String> {
        let grid = |n: &str| gep_sim::grid::BUILTIN_ROOMS.contains(&n);
        if let Some(old) = &self.world.name
            && grid(old) != grid(name)
            && (grid(name) || gep_sim::continuous::CONTINUOUS_WORLDS.contains(&name))
        {
            let (kind, other) = if grid(name) {
                ("a grid room", "a continuous world")
            } else {
                ("a continuous world", "a grid room")
            };
            return Err(format!(
                "--world {name}: {kind}, but this experiment runs in {old}, {other}; give {other}"
            ));
        }
        self.world.name = Some(name.to_string());
        self.world.file = None;
        self.world.test.retain(|t| t != name);
        Ok(())
    }

    /// The config as TOML (what is recorded in run files).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// The first key (dotted) whose value differs between two configs.
    pub fn first_difference(&self, other: &Config) -> Option<String> {
        let a = toml::Value::try_from(self).ok()?;
        let b = toml::Value::try_from(other).ok()?;
        differing_key(&a, &b, "")
    }

    /// The experiment's name: `name`, else the file stem.
    pub fn display_name(&self, path: &Path) -> String {
        self.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map_or("experiment".into(), |s| s.to_string_lossy().into_owned())
        })
    }
}

/// The first dotted key under `prefix` whose value differs.
fn differing_key(a: &toml::Value, b: &toml::Value, prefix: &str) -> Option<String> {
    let (Some(ta), Some(tb)) = (a.as_table(), b.as_table()) else {
        return (a != b).then(|| prefix.to_string());
    };
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    ta.keys()
        .chain(tb.keys())
        .find_map(|k| match (ta.get(k), tb.get(k)) {
            (Some(x), Some(y)) => differing_key(x, y, &key(k)),
            (None, None) => None,
            _ => Some(key(k)),
        })
}
