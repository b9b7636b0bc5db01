//! The experiment file: TOML with every key documented and unknown keys rejected, checked
//! without I/O beyond reading the file, then resolved into gep-core / gep-sim values.

use std::path::{Path, PathBuf};

use gep_core::EngineConfig;
use gep_runfile::files;
use gep_sim::continuous::{
    ControlMode, Noise, RobotParams, TaskKind, Team, TeamControl, TerminalSet,
};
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
    /// Continuous worlds: noise on the sensors and wheels, and the noisy trials that score a
    /// controller (beyond the study). Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<Noise>,
    /// Continuous worlds: a team of robots (beyond the study). Default one robot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub team: Option<Team>,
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
    /// Networks (`algorithm.kind = "neural"`, beyond the study): hidden units and optimiser.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neural: Option<crate::neural::spec::NeuralSection>,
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

/// Fills the keys `given` does not set from the robot's preset (if it names one).
fn apply_preset(robot: &mut RobotParams, given: &toml::Table) {
    let Some(preset) = robot.preset else {
        return;
    };
    let base = preset.robot();
    // each key the config does not give takes the preset's value
    macro_rules! from_preset {
        ($($key:ident),*) => {
            $(if !given.contains_key(stringify!($key)) {
                robot.$key = base.$key;
            })*
        };
    }
    from_preset!(radius, wheel_base, range, dt, mass, top_speed, sensors);
}

fn one() -> usize {
    1
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

fn one_u64() -> u64 {
    1
}

/// Which body carries the robot in continuous worlds (gep-sim's, chosen in the task).
pub use gep_sim::continuous::Physics;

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
    /// Worlds the best controllers are also tested in (generalization).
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
    /// A network of one hidden layer evolved by OpenAI-ES or CMA-ES (`[neural]`; beyond the
    /// study): no head, no genes.
    Neural,
}

/// The algorithm section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlgorithmSection {
    /// unigenic, multigenic, linker-evolution, regulated or independent.
    pub kind: AlgorithmKind,
    /// Head length h of every gene (none for `neural`).
    #[serde(default, skip_serializing_if = "is_zero")]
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
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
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

/// The noise of a `--noise` flag: `none`, or `[noise]` keys as `key=value,...`.
pub fn parse_noise(spec: &str) -> Result<Noise, String> {
    let fail = |e: String| {
        format!("--noise {spec}: {e}; give none or keys such as sensor_relative=0.1,trials=5")
    };
    if spec.trim() == "none" {
        return Ok(Noise::default());
    }
    // each key=value as `--set noise.key=value` reads it
    let mut sets = Vec::new();
    for part in spec.split(',').filter(|p| !p.trim().is_empty()) {
        if !part.contains('=') {
            return Err(fail(format!("`{part}` is not key=value")));
        }
        sets.push(format!("noise.{}", part.trim()));
    }
    let text = apply_sets("", &sets).map_err(fail)?;
    let doc: toml::Table = toml::from_str(&text).map_err(|e| fail(e.message().to_string()))?;
    let table = doc
        .get("noise")
        .cloned()
        .unwrap_or(toml::Value::Table(toml::Table::new()));
    let noise: Noise = table
        .try_into()
        .map_err(|e: toml::de::Error| fail(e.message().to_string()))?;
    noise.check().map_err(|e| fail(e.to_string()))?;
    Ok(noise)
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
        let text = files::read_text(path, files::MAX_TEXT_FILE, "config")?;
        let text = if sets.is_empty() {
            text
        } else {
            apply_sets(&text, sets).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?
        };
        Self::parse(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
    }

    /// Parses config text. A TOML syntax error is one line with its line number; a value of
    /// the wrong type, an unknown key or a number that is not finite or beyond
    /// ±[`MAX_NUMBER`] names its key.
    pub fn parse(text: &str) -> Result<Config, String> {
        let doc: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        let doc = toml::Value::Table(doc);
        check_numbers(&doc, "")?;
        if let Some(toml::Value::Array(sensors)) = doc.get("robot").and_then(|r| r.get("sensors"))
            && sensors.len() != 8
        {
            return Err(format!(
                "key `robot.sensors`: {} sensors given; a robot has exactly 8 (F, FL, L, BL, B, BR, R, FR, counter-clockwise from the heading): give 8 [[robot.sensors]]",
                sensors.len()
            ));
        }
        let mut config: Config = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
        // a GEP algorithm has a head length (a network has none)
        if config.algorithm.kind != AlgorithmKind::Neural
            && doc.get("algorithm").and_then(|a| a.get("head")).is_none()
        {
            return Err("key `algorithm`: missing field `head`".into());
        }
        if let (Some(robot), Some(toml::Value::Table(given))) =
            (&mut config.robot, doc.get("robot"))
        {
            apply_preset(robot, given);
        }
        // a whole number given for a float key, or a float beyond f32 in an f32 key
        if let Ok(v) = toml::Value::try_from(&config) {
            check_numbers(&v, "")?;
        }
        // `best`, the default, is recorded as no key: only the text tells it was given
        let partners = doc
            .get("team")
            .and_then(|t| t.get("partners"))
            .and_then(toml::Value::as_str);
        if let (Some(p), Some(team)) = (partners, &config.team)
            && team.control != TeamControl::Coevolved
        {
            return Err(format!(
                "key `team.partners`: \"{p}\" chooses the partners of co-evolved roles, and this team is homogeneous (every member runs one controller): set team.control = \"coevolved\" or drop partners"
            ));
        }
        Ok(config)
    }

    /// The noise of its continuous world (none by default).
    pub fn noise(&self) -> Noise {
        self.noise.clone().unwrap_or_default()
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

/// The largest magnitude of a number in a config or a world file: 10^12. Fitness adds such
/// values over at most 10^13 control steps a run (`limits::MAX_RUN_STEPS`), so no sum can
/// overflow (10^25, far below f64's 1.8·10^308 and f32's 3.4·10^38), and below 2^53 ≈ 9·10^15
/// the +1 of each new cell still counts exactly beside a penalty; the study's values are at
/// most 100.
pub const MAX_NUMBER: f64 = 1e12;

/// The first float under `prefix` that is not finite or beyond ±[`MAX_NUMBER`], as an
/// error naming its key (`grid.collision`, `terminals.constants[0]`).
pub fn check_numbers(v: &toml::Value, prefix: &str) -> Result<(), String> {
    match v {
        toml::Value::Float(x) if !x.is_finite() || x.abs() > MAX_NUMBER => {
            let what = if x.is_finite() {
                "is larger in magnitude than 1e12 (sums over a run's steps must not overflow)"
            } else {
                "is not a finite number"
            };
            Err(format!(
                "key `{prefix}`: {} {what}; give a number between -1e12 and 1e12",
                number_words(*x)
            ))
        }
        toml::Value::Table(t) => t
            .iter()
            .try_for_each(|(k, v)| check_numbers(v, &dotted(prefix, k))),
        toml::Value::Array(a) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, v)| check_numbers(v, &format!("{prefix}[{i}]"))),
        _ => Ok(()),
    }
}

/// A float as a config would spell it (`nan`, `inf`, `-inf`, `1e300`).
fn number_words(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:e}")
    }
}

fn dotted(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// A TOML error as one line: the key whose value is at fault where the error points at one
/// (`key `runs`: invalid value: integer `-5`, expected a whole number, 0 or more`), a
/// missing section or key of the file's top level by its name, else the line (a syntax
/// error).
pub fn toml_error(text: &str, e: &toml::de::Error) -> String {
    let msg = plain_types(&e.message().replace('\n', " "));
    let Some(span) = e.span() else {
        return msg;
    };
    // serde points a missing field of the top level at the file's start, where the first
    // key stands: the field is what is missing, not that key
    if span.is_empty()
        && span.start == 0
        && let Some(field) = missing_field(e.message())
    {
        return if TOP_SECTIONS.contains(&field) {
            format!(
                "section `[{field}]` is missing; add it (configs/reference.toml shows every section)"
            )
        } else {
            format!("key `{field}` is missing at the top of the file; add it")
        };
    }
    if let Some(key) = key_at(text, &span) {
        let key = inner_key(text, &key, e.message()).unwrap_or(key);
        return format!("key `{key}`: {msg}");
    }
    let before = text.get(..span.start).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    format!("line {line}: {msg}")
}

/// The sections a config must have (the fields of [`Config`] without a default).
const TOP_SECTIONS: [&str; 2] = ["world", "algorithm"];

/// The field of serde's "missing field `NAME`".
fn missing_field(msg: &str) -> Option<&str> {
    msg.strip_prefix("missing field `")?.split('`').next()
}

/// serde's words for a type of ours in an error, the key whose value it is, and what that
/// key accepts, in the user's words.
const OUR_TYPES: [(&str, &str, &str); 2] = [
    (
        "data did not match any variant of untagged enum StagnationText",
        "stagnation",
        "not \"none\" nor a rule; give \"none\" or a table of three numbers, { seconds = 5.0, distance = 0.01, penalty = -50.0 }",
    ),
    (
        "expected struct TableSpec",
        "table",
        "expected a table such as { wall = \"samples/example-wall.sample\", unit = 0.001 } (its keys: wall, cylinder, unit, clockwise)",
    ),
];

/// serde's names of Rust types in an error, in the user's words.
fn plain_types(msg: &str) -> String {
    let mut out = msg.to_string();
    for (rust, _, words) in OUR_TYPES {
        out = out.replace(rust, words);
    }
    for (rust, words) in [
        ("usize", "a whole number, 0 or more"),
        ("u64", "a whole number, 0 or more"),
        ("u32", "a whole number, 0 or more"),
        ("u16", "a whole number, 0 or more"),
        ("u8", "a whole number, 0 or more"),
        ("i64", "a whole number"),
        ("i32", "a whole number"),
        ("f64", "a number"),
        ("f32", "a number"),
        ("variant identifier", "a name in quotes"),
        ("a sequence", "an array"),
    ] {
        out = out.replace(&format!("expected {rust}"), &format!("expected {words}"));
    }
    // an enum of names, some of which hold a value (`selection = { tournament = 7 }`)
    let one_of = "expected a name in quotes or a table of one key";
    out = out
        .replace(
            "invalid value: map, expected map with a single key",
            &format!("invalid value: a table, {one_of}"),
        )
        .replace("expected string or map", one_of)
        .replace("wanted string or table", one_of)
        .replace("invalid type: map,", "invalid type: a table,")
        .replace("invalid type: sequence,", "invalid type: an array,");
    if let Some(n) = out
        .strip_prefix("wanted exactly 1 element, found ")
        .and_then(|r| r.strip_suffix(" elements"))
    {
        out = format!("a table of {n} keys, {one_of}");
    }
    // the rest of our types: a struct is a table; a tagged enum a table with its `kind`
    for (rust, words) in [
        (
            "expected internally tagged enum ",
            "expected a table with a `kind` key",
        ),
        ("expected struct ", "expected a table"),
        (
            "data did not match any variant of untagged enum ",
            "not a value this key accepts",
        ),
    ] {
        while let Some(at) = out.find(rust) {
            let name_end = out[at + rust.len()..]
                .find(|c: char| !c.is_ascii_alphanumeric())
                .map_or(out.len(), |n| at + rust.len() + n);
            out.replace_range(at..name_end, words);
        }
    }
    out
}

/// The dotted key of the smallest key or value of `text` whose span holds `span` (None if
/// the text does not parse, or no key does).
fn key_at(text: &str, span: &std::ops::Range<usize>) -> Option<String> {
    use toml::de::{DeTable, DeValue};
    type Span = std::ops::Range<usize>;
    fn consider(s: Span, path: &str, span: &Span, best: &mut Option<(usize, String)>) {
        let holds = s.start <= span.start && span.end <= s.end;
        if holds && !path.is_empty() && best.as_ref().is_none_or(|b| s.len() <= b.0) {
            *best = Some((s.len(), path.to_string()));
        }
    }
    fn visit(
        v: &toml::Spanned<DeValue<'_>>,
        path: &str,
        span: &Span,
        best: &mut Option<(usize, String)>,
    ) {
        consider(v.span(), path, span, best);
        match v.get_ref() {
            DeValue::Table(t) => {
                for (k, child) in t.iter() {
                    let p = dotted(path, k.get_ref());
                    consider(k.span(), &p, span, best);
                    visit(child, &p, span, best);
                }
            }
            DeValue::Array(a) => {
                for (i, child) in a.iter().enumerate() {
                    visit(child, &format!("{path}[{i}]"), span, best);
                }
            }
            _ => {}
        }
    }
    let doc = DeTable::parse(text).ok()?;
    let (doc_span, table) = (doc.span(), doc.into_inner());
    let root = toml::Spanned::new(doc_span, DeValue::Table(table));
    let mut best = None;
    visit(&root, "", span, &mut best);
    best.map(|b| b.1)
}

/// For an error that points at a whole table (a tagged section such as `[task]`, whose
/// fields serde reads in one piece), the one value under `key` that the error quotes
/// (`invalid type: string "x", expected ...`), with its key; for an error of one of
/// [`OUR_TYPES`], or one whose text starts with the name of a key under `key`
/// (`stagnation "x": write ...`), that key.
fn inner_key(text: &str, key: &str, msg: &str) -> Option<String> {
    let named = OUR_TYPES
        .iter()
        .find(|(rust, ..)| msg.contains(rust))
        .map(|(_, field, _)| *field)
        .or_else(|| msg.split(' ').next());
    if let Some(field) = named {
        let doc: toml::Table = toml::from_str(text).ok()?;
        let mut v = &toml::Value::Table(doc);
        for part in key.split('.') {
            v = v.get(part)?;
        }
        if v.as_table().is_some_and(|t| t.contains_key(field)) {
            return Some(dotted(key, field));
        }
    }
    // `unknown variant `x`, expected ...` quotes the string "x"
    let variant = msg
        .strip_prefix("unknown variant `")
        .and_then(|m| m.split_once("`, expected"))
        .map(|(name, _)| format!("string {name:?}"));
    let quoted = match &variant {
        Some(v) => v.as_str(),
        None => ["invalid type: ", "invalid value: "]
            .iter()
            .find_map(|p| msg.strip_prefix(p))?
            .split(", expected")
            .next()?,
    };
    let doc: toml::Table = toml::from_str(text).ok()?;
    let mut v = &toml::Value::Table(doc);
    for part in key.split('.') {
        v = v.get(part)?;
    }
    fn leaves(v: &toml::Value, path: &str, quoted: &str, found: &mut Vec<String>) {
        let shown = match v {
            toml::Value::Table(t) => {
                for (k, child) in t {
                    leaves(child, &dotted(path, k), quoted, found);
                }
                return;
            }
            toml::Value::Array(a) => {
                for (i, child) in a.iter().enumerate() {
                    leaves(child, &format!("{path}[{i}]"), quoted, found);
                }
                return;
            }
            toml::Value::String(s) => format!("string {s:?}"),
            toml::Value::Integer(i) => format!("integer `{i}`"),
            toml::Value::Float(f) => format!("floating point `{f:?}`"),
            toml::Value::Boolean(b) => format!("boolean `{b}`"),
            toml::Value::Datetime(_) => return,
        };
        // serde writes a float as Rust's Display does (`0.000000001`), the config as given
        let same_float = match (v, quoted.strip_prefix("floating point `")) {
            (toml::Value::Float(f), Some(q)) => q.trim_end_matches('`').parse::<f64>() == Ok(*f),
            _ => false,
        };
        if shown == quoted || same_float {
            found.push(path.to_string());
        }
    }
    if !matches!(v, toml::Value::Table(_) | toml::Value::Array(_)) {
        return None;
    }
    let mut found = Vec::new();
    leaves(v, key, quoted, &mut found);
    (found.len() == 1).then(|| found.remove(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRID: &str = "[world]\nname = \"room2\"\n[algorithm]\nkind = \"unigenic\"\nhead = 8\n";
    const OA: &str = "[world]\nname = \"test2\"\n[algorithm]\nkind = \"unigenic\"\nhead = 8\n\
                      [task]\nkind = \"obstacle-avoidance\"\n";

    fn error(text: &str, sets: &[&str]) -> String {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let text = apply_sets(text, &sets).unwrap();
        Config::parse(&text).unwrap_err()
    }

    #[test]
    fn every_float_key_is_finite_and_bounded() {
        for (base, key) in [
            (GRID, "grid.collision"),
            (GRID, "grid.off_wall"),
            (GRID, "grid.idle_penalty"),
            (OA, "task.collision"),
            (OA, "task.never_left"),
            (OA, "task.cell"),
            (GRID, "evolution.target"),
            (GRID, "evolution.rates.is"),
            (OA, "robot.radius"),
        ] {
            for v in ["nan", "inf", "-inf", "-1e308", "1e13"] {
                let e = error(base, &[&format!("{key}={v}")]);
                assert!(
                    e.starts_with(&format!("key `{key}`: {v} "))
                        && e.contains("between -1e12 and 1e12"),
                    "{key}={v}: {e}"
                );
            }
            assert!(Config::parse(&apply_sets(base, &[format!("{key}=-1e12")]).unwrap()).is_ok());
        }
        // a whole number for a float key
        let e = error(GRID, &["grid.collision=-10000000000000"]);
        assert!(e.starts_with("key `grid.collision`: -1e13 "), "{e}");
        let e = error(OA, &["terminals.constants=[0.5, nan]"]);
        assert!(e.starts_with("key `terminals.constants[1]`: nan "), "{e}");
    }

    #[test]
    fn type_errors_name_their_key() {
        let e = Config::parse(&format!("runs = -5\n{GRID}")).unwrap_err();
        assert_eq!(
            e,
            "key `runs`: invalid value: integer `-5`, expected a whole number, 0 or more"
        );
        let e = Config::parse(&format!("{GRID}[evolution]\npopulation = 1.5\n")).unwrap_err();
        assert!(
            e.starts_with("key `evolution.population`: invalid type: floating point `1.5`"),
            "{e}"
        );
        let e = Config::parse(&format!("{GRID}[grid]\nsteps = \"x\"\n")).unwrap_err();
        assert!(e.starts_with("key `grid.steps`: "), "{e}");
        // a tagged section, which serde reads in one piece
        let e = Config::parse(&format!("{OA}steps = \"many\"\n")).unwrap_err();
        assert!(
            e.starts_with("key `task.steps`: invalid type: string \"many\""),
            "{e}"
        );
        let e = Config::parse(&format!("{OA}stop_on_collision = 3\n")).unwrap_err();
        assert!(e.starts_with("key `task.stop_on_collision`: "), "{e}");
        // inline tables and arrays
        let e = Config::parse(&format!("{OA}[robot]\nradius = \"big\"\n")).unwrap_err();
        assert!(e.starts_with("key `robot.radius`: "), "{e}");
        let e = Config::parse(&format!(
            "{GRID}[evolution]\nrates = {{ mutation = {{ per_chromosome = \"two\" }} }}\n"
        ))
        .unwrap_err();
        assert!(e.starts_with("key `evolution.rates.mutation"), "{e}");
        let e = Config::parse(&GRID.replace("name = \"room2\"", "name = \"room2\"\ntest = [1]"))
            .unwrap_err();
        assert!(e.starts_with("key `world.test[0]`: "), "{e}");
        // an unknown key and a missing one
        let e = Config::parse(&format!("colour = \"red\"\n{GRID}")).unwrap_err();
        assert!(e.starts_with("key `colour`: unknown field"), "{e}");
        let e = Config::parse(&GRID.replace("head = 8\n", "")).unwrap_err();
        assert!(
            e.starts_with("key `algorithm`: missing field `head`"),
            "{e}"
        );
        // a syntax error names its line
        let e = Config::parse("[world\nname = 1").unwrap_err();
        assert!(e.starts_with("line 1: "), "{e}");
    }

    #[test]
    fn a_preset_fills_the_keys_the_config_does_not_give() {
        let c = Config::parse(&format!(
            "{OA}[robot]\npreset = \"e-puck\"\nradius = 0.05\n"
        ))
        .unwrap();
        let r = c.robot.unwrap();
        let e = gep_sim::continuous::Preset::EPuck.robot();
        assert_eq!(r.radius, 0.05, "given beside the preset: kept");
        assert_eq!(
            (r.wheel_base, r.range, r.top_speed),
            (e.wheel_base, e.range, e.top_speed)
        );
        assert_eq!(r.sensors, e.sensors);
        // the recorded config reads back as the same robot
        let again = Config::parse(&c.to_toml()).unwrap();
        assert_eq!(again.robot, Some(r));
    }

    /// `robot.sensors` is exactly 8 sensors, in a config and for gep-sim's robot alike: serde's
    /// array would read the first 8 of 9 and drop the rest.
    #[test]
    fn a_robot_has_exactly_eight_sensors() {
        for n in [7, 8, 9, 1000] {
            let robot = toml::from_str::<RobotParams>(&"[[sensors]]\nangle = 0.0\n".repeat(n));
            let config = Config::parse(&format!(
                "{OA}{}",
                "[[robot.sensors]]\nangle = 0.0\n".repeat(n)
            ));
            if n == 8 {
                assert!(robot.is_ok() && config.is_ok());
                continue;
            }
            let says = format!("{n} sensors given; a robot has exactly 8");
            let e = robot.unwrap_err().to_string();
            assert!(e.contains(&says), "{e}");
            let e = config.unwrap_err();
            assert!(
                e.starts_with(&format!("key `robot.sensors`: {says}")),
                "{e}"
            );
        }
    }

    #[test]
    fn shipped_configs_pass_the_number_checks() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                Config::load(&path).unwrap_or_else(|e| panic!("{e:#}"));
            }
        }
    }
}
