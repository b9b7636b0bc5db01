//! The words of the chapters' tables: run sets written once for a list of rooms, head
//! lengths or algorithms, the names and pairs of a report's tables written once for a list of
//! rooms, and how they become the plan's [`RunSet`]s and [`StudyExperiment`]s.

use std::path::Path;

use super::{Pair, RunSet, StudyExperiment, scaled, scaled_runs};
use crate::config::Config;

/// Lazarus & Hu's grid rooms 1-5 (`configs/wall-grid-*.toml`).
pub const ROOMS_1_5: &[&str] = &["room1", "room2", "room3", "room4", "room5"];
/// Grid rooms 2-5, the ones not solved in the first generation.
pub const ROOMS_2_5: &[&str] = &["room2", "room3", "room4", "room5"];
/// The continuous wall-following rooms (`configs/wall-cont-*.toml`, `configs/le-rg-cont-*.toml`).
pub const WALLS: &[&str] = &["wall2", "wall3", "wall4", "wall5"];

/// Test worlds of the cross-room tests: every room but the training one (which `--world`
/// takes out).
pub const ROOM_TESTS: &str = r#"world.test=["room2", "room3", "room4", "room5"]"#;
/// See [`ROOM_TESTS`].
pub const WALL_TESTS: &str = r#"world.test=["wall2", "wall3", "wall4", "wall5"]"#;

/// An algorithm: how run-set names and configs spell it (`{alg}`), and its column label.
#[derive(Debug, Clone, Copy)]
pub struct Alg(pub &'static str, pub &'static str);

/// Run sets of one config: one per room, head length and algorithm of its lists, rooms
/// outermost and algorithms innermost (an empty list of rooms or heads: the config's own).
#[derive(Debug, Clone, Copy)]
pub struct Runs {
    /// The run sets' names: `{room}`, `{h}` and `{alg}` take each value of their lists.
    pub name: &'static str,
    /// The config's stem under `configs/`, with the same placeholders as `name`.
    pub config: &'static str,
    /// The algorithms (`{alg}` and the column label).
    pub algs: &'static [Alg],
    /// The training worlds (`--world`, `{room}`).
    pub rooms: &'static [&'static str],
    /// The head lengths (`--head`, `{h}`).
    pub heads: &'static [usize],
    /// Generations at scale 1 (`--generations`); none: the config's.
    pub generations: Option<usize>,
    /// Config keys set (`--set`).
    pub sets: &'static [&'static str],
}

impl Runs {
    /// Run sets `name` of config `config` for each of `algs`, as the config has them.
    pub const fn new(name: &'static str, config: &'static str, algs: &'static [Alg]) -> Self {
        Runs {
            name,
            config,
            algs,
            rooms: &[],
            heads: &[],
            generations: None,
            sets: &[],
        }
    }

    /// The same trained in each of `rooms`.
    pub const fn rooms(self, rooms: &'static [&'static str]) -> Self {
        Runs { rooms, ..self }
    }

    /// The same with each of the head lengths `heads`.
    pub const fn heads(self, heads: &'static [usize]) -> Self {
        Runs { heads, ..self }
    }

    /// The same for `generations` generations at scale 1.
    pub const fn generations(self, generations: usize) -> Self {
        Runs {
            generations: Some(generations),
            ..self
        }
    }

    /// The same with the config keys `sets` set.
    pub const fn sets(self, sets: &'static [&'static str]) -> Self {
        Runs { sets, ..self }
    }

    /// The run sets at `scale`, their runs and generations read from the configs in `configs`.
    fn expand(&self, configs: &Path, scale: f64) -> anyhow::Result<Vec<RunSet>> {
        let mut out = Vec::new();
        for room in once_if_none(self.rooms) {
            for head in once_if_none(self.heads) {
                for alg in self.algs {
                    out.push(self.run_set(configs, scale, room, head, alg)?);
                }
            }
        }
        Ok(out)
    }

    /// The run set of one room, head length and algorithm.
    fn run_set(
        &self,
        configs: &Path,
        scale: f64,
        room: Option<&str>,
        head: Option<usize>,
        alg: &Alg,
    ) -> anyhow::Result<RunSet> {
        let fill = |pattern| fill(pattern, alg, room, head);
        let config = fill(self.config);
        let sets: Vec<String> = self.sets.iter().map(|s| s.to_string()).collect();
        let c = Config::load_with(&configs.join(format!("{config}.toml")), &sets)?;
        let generations = self.generations.unwrap_or(c.evolution.generations);
        Ok(RunSet {
            name: fill(self.name),
            config,
            algorithm: alg.1.to_string(),
            world: room.map(str::to_string),
            head,
            sets,
            runs: scaled_runs(c.runs, scale),
            generations: scaled(generations, scale),
        })
    }
}

/// `pattern` with `{alg}` put in, and `{room}` and `{h}` when given.
fn fill(pattern: &str, alg: &Alg, room: Option<&str>, head: Option<usize>) -> String {
    let mut s = put(pattern, "alg", alg.0);
    if let Some(room) = room {
        s = put(&s, "room", room);
    }
    if let Some(head) = head {
        s = put(&s, "h", &head.to_string());
    }
    s
}

/// Run-set names in a report's table (its rows, a head sweep).
#[derive(Debug, Clone, Copy)]
pub enum Names {
    /// The experiment's own run sets, in running order.
    Own,
    /// These run sets.
    Are(&'static [&'static str]),
    /// Each pattern per room of the list (`{room}`), rooms outermost.
    PerRoom(&'static [&'static str], &'static [&'static str]),
    /// The pattern per head length of the list (`{h}`).
    PerHead(&'static str, &'static [usize]),
}

impl Names {
    /// The names, `own` being the experiment's own run sets.
    fn expand(&self, own: &[String]) -> Vec<String> {
        match *self {
            Names::Own => own.to_vec(),
            Names::Are(names) => names.iter().map(|n| n.to_string()).collect(),
            Names::PerRoom(rooms, patterns) => per("room", rooms, patterns),
            Names::PerHead(pattern, heads) => {
                let heads: Vec<String> = heads.iter().map(usize::to_string).collect();
                per("h", &heads, &[pattern])
            }
        }
    }
}

/// Pairs of run sets the study compares (the run set it expects to be better first).
#[derive(Debug, Clone, Copy)]
pub enum Pairs {
    /// These pairs.
    Are(&'static [(&'static str, &'static str)]),
    /// Each pair of patterns per room of the list (`{room}`), rooms outermost.
    PerRoom(
        &'static [&'static str],
        &'static [(&'static str, &'static str)],
    ),
}

impl Pairs {
    /// The pairs.
    fn expand(&self) -> Vec<Pair> {
        match *self {
            Pairs::Are(pairs) => pairs.iter().map(|&(a, b)| pair(a, b)).collect(),
            Pairs::PerRoom(rooms, pairs) => per("room", rooms, pairs),
        }
    }
}

/// One experiment of the study: the run sets it runs first and the tables of its report.
#[derive(Debug, Clone, Copy)]
pub struct ExperimentRow {
    /// Its id (`wall-grid`, `le-rg-cont`, ...), as `--only` takes it.
    pub id: &'static str,
    /// What it asks, in a line.
    pub title: &'static str,
    /// The run sets it runs, in running order (its own).
    pub runs: &'static [Runs],
    /// The run sets it reports, in table order (some an earlier experiment's).
    pub rows: &'static [Names],
    /// The comparisons of the study.
    pub pairs: &'static [Pairs],
    /// Generation arms reported at scale 1, ascending; none: all generations.
    pub arms: &'static [usize],
    /// Rows shorter than an arm are reported whole (see [`StudyExperiment::budget_arms`]).
    pub budget_arms: bool,
    /// A per-room table (rows: worlds, columns: algorithms).
    pub by_room: bool,
    /// Run sets that form a head sweep, by head length.
    pub sweep: &'static [Names],
    /// Generalization tests of whole final populations: (run set, test world).
    pub generalize: &'static [(&'static str, &'static str)],
    /// Reality-gap tests: (run set evolved without noise, the same evolved with noise).
    pub reality_gap: &'static [(&'static str, &'static str)],
    /// Team run sets, scored per robot (beyond the study).
    pub teams: &'static [&'static str],
    /// Team comparisons per robot: (run set, run set).
    pub team_pairs: &'static [(&'static str, &'static str)],
}

impl ExperimentRow {
    /// An experiment without run sets or tables, which the chapters' entries fill in.
    pub const NONE: ExperimentRow = ExperimentRow {
        id: "",
        title: "",
        runs: &[],
        rows: &[],
        pairs: &[],
        arms: &[],
        budget_arms: false,
        by_room: false,
        sweep: &[],
        generalize: &[],
        reality_gap: &[],
        teams: &[],
        team_pairs: &[],
    };

    /// Its own run sets at `scale`, their sizes read from the configs in `configs`.
    pub fn run_sets(&self, configs: &Path, scale: f64) -> anyhow::Result<Vec<RunSet>> {
        let mut sets = Vec::new();
        for runs in self.runs {
            sets.extend(runs.expand(configs, scale)?);
        }
        Ok(sets)
    }

    /// Its tables at `scale`, `owns` being the names of its own run sets.
    pub fn at(&self, scale: f64, owns: Vec<String>) -> StudyExperiment {
        let names = |list: &[Names]| list.iter().flat_map(|n| n.expand(&owns)).collect();
        let generalize = self.generalize.iter();
        StudyExperiment {
            id: self.id,
            title: self.title,
            rows: names(self.rows),
            pairs: self.pairs.iter().flat_map(Pairs::expand).collect(),
            arms: self.arms.iter().map(|&a| scaled(a, scale)).collect(),
            budget_arms: self.budget_arms,
            by_room: self.by_room,
            sweep: names(self.sweep),
            generalize: generalize
                .map(|(s, w)| (s.to_string(), w.to_string()))
                .collect(),
            reality_gap: self.reality_gap.iter().map(|&(a, b)| pair(a, b)).collect(),
            teams: self.teams.iter().map(|t| t.to_string()).collect(),
            team_pairs: self.team_pairs.iter().map(|&(a, b)| pair(a, b)).collect(),
            owns,
            beyond: false,
        }
    }
}

/// `[None]` for an empty list, else each value: a list a run set is written once for.
fn once_if_none<T: Copy>(values: &[T]) -> Vec<Option<T>> {
    if values.is_empty() {
        vec![None]
    } else {
        values.iter().copied().map(Some).collect()
    }
}

/// Each pattern per value, values outermost, with `{key}` replaced by the value.
fn per<V: AsRef<str>, P: Fill>(key: &str, values: &[V], patterns: &[P]) -> Vec<P::Filled> {
    let each = |v: &V| {
        patterns
            .iter()
            .map(|p| p.fill(key, v.as_ref()))
            .collect::<Vec<_>>()
    };
    values.iter().flat_map(each).collect()
}

/// `pattern` with `{key}` replaced by `value`.
fn put(pattern: &str, key: &str, value: &str) -> String {
    pattern.replace(&format!("{{{key}}}"), value)
}

/// A name pattern, or a pair of them, that a value fills in.
trait Fill {
    /// The name, or the pair.
    type Filled;
    /// The names with `{key}` replaced by `value`.
    fn fill(&self, key: &str, value: &str) -> Self::Filled;
}

impl Fill for &str {
    type Filled = String;
    fn fill(&self, key: &str, value: &str) -> String {
        put(self, key, value)
    }
}

impl Fill for (&str, &str) {
    type Filled = Pair;
    fn fill(&self, key: &str, value: &str) -> Pair {
        pair(&put(self.0, key, value), &put(self.1, key, value))
    }
}

/// The pair of run sets `a` and `b`.
fn pair(a: &str, b: &str) -> Pair {
    Pair {
        a: a.to_string(),
        b: b.to_string(),
    }
}
