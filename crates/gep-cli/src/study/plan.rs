//! The study's plan: every experiment of SPEC §4 as run sets (one run file each, a config
//! with its world, head, generations and readings) and the tables its report makes of them.

use std::path::{Path, PathBuf};

use anyhow::bail;

use crate::cli::EvolveArgs;
use crate::config::Config;

/// One run file of the study: a config run with its flags.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSet {
    /// The file's stem under `runs/` (unique in the study).
    pub name: String,
    /// The config's stem under the configs folder.
    pub config: String,
    /// Column label in per-room tables: the algorithm (ugGEP, mgGEP, LE, RG, ...).
    pub algorithm: String,
    /// The training world (`--world`), when not the config's own.
    pub world: Option<String>,
    /// The head length (`--head`), when not the config's own.
    pub head: Option<usize>,
    /// Config keys set (`--set`).
    pub sets: Vec<String>,
    /// Runs at this scale.
    pub runs: usize,
    /// Generations at this scale.
    pub generations: usize,
}

impl RunSet {
    /// The `gepbot evolve` flags that make this run set's file (`--out` aside).
    pub fn evolve_args(&self, configs: &Path, out: PathBuf) -> EvolveArgs {
        EvolveArgs {
            config: configs.join(format!("{}.toml", self.config)),
            runs: Some(self.runs),
            seed: None,
            threads: None,
            generations: Some(self.generations),
            population: None,
            head: self.head,
            world: self.world.clone(),
            shard: None,
            resume: None,
            sets: self.sets.clone(),
            out: Some(out),
            force: false,
            quiet: true,
        }
    }

    /// The same flags as command-line words (for Slurm scripts and the report).
    pub fn evolve_words(&self, configs: &Path) -> Vec<String> {
        let mut w = vec![
            "--config".to_string(),
            configs
                .join(format!("{}.toml", self.config))
                .display()
                .to_string(),
            "--runs".into(),
            self.runs.to_string(),
            "--generations".into(),
            self.generations.to_string(),
        ];
        if let Some(h) = self.head {
            w.extend(["--head".into(), h.to_string()]);
        }
        if let Some(world) = &self.world {
            w.extend(["--world".into(), world.clone()]);
        }
        for s in &self.sets {
            w.extend(["--set".into(), s.clone()]);
        }
        w
    }
}

/// Two run sets the study compares (Mann-Whitney U on each run's average best fitness).
#[derive(Debug, Clone, PartialEq)]
pub struct Pair {
    /// The run set the study expects to be better.
    pub a: String,
    /// The one it is compared with.
    pub b: String,
}

/// One experiment of SPEC §4 and the tables of its report.
#[derive(Debug, Clone)]
pub struct StudyExperiment {
    /// The SPEC's id (`wall-grid`, `le-rg-cont`, ...).
    pub id: &'static str,
    /// What it asks, in a line.
    pub title: &'static str,
    /// The run sets it reports, in table order (some shared with other experiments).
    pub rows: Vec<String>,
    /// The run sets it runs first (the others belong to an earlier experiment).
    pub owns: Vec<String>,
    /// The comparisons of the study.
    pub pairs: Vec<Pair>,
    /// Generation arms reported (e.g. 200 and 500 at scale 1), ascending; empty: all.
    pub arms: Vec<usize>,
    /// Rows shorter than an arm are reported whole instead of left out (tree GP's 100
    /// generations of 1000 are the evaluations of GEP's 200 of 500).
    pub budget_arms: bool,
    /// A per-room table (rows: worlds, columns: algorithms) of success and evaluations.
    pub by_room: bool,
    /// Run sets that form a head sweep (reported against head size).
    pub sweep: Vec<String>,
    /// Generalisation tests of whole final populations: (run set, test world).
    pub generalise: Vec<(String, String)>,
}

/// The whole study at one scale.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The scale of runs and generations (1 = the study's sizes).
    pub scale: f64,
    /// Every run set, each once, in running order.
    pub sets: Vec<RunSet>,
    /// The experiments, in the study's order.
    pub experiments: Vec<StudyExperiment>,
}

#[cfg(test)]
impl Plan {
    /// The run set of this name.
    pub fn set(&self, name: &str) -> Option<&RunSet> {
        self.sets.iter().find(|s| s.name == name)
    }
}

/// Every experiment id, in the study's order.
pub const IDS: [&str; 13] = [
    "oa-ug",
    "adapt-similar",
    "adapt-complex",
    "sensor-vel",
    "multi-out",
    "wall-grid",
    "gp",
    "wall-cont",
    "forage",
    "le-grid",
    "rg-grid",
    "mutation-effect",
    "le-rg-cont",
];

/// Builds the run sets of one experiment from its configs (their runs and generations).
struct Builder<'a> {
    configs: &'a Path,
    scale: f64,
    sets: Vec<RunSet>,
}

/// What a run set changes of its config.
#[derive(Default)]
struct Flags<'a> {
    world: Option<&'a str>,
    head: Option<usize>,
    generations: Option<usize>,
    sets: &'a [&'a str],
}

impl Builder<'_> {
    fn add(&mut self, name: &str, config: &str, algorithm: &str, f: Flags) -> anyhow::Result<()> {
        let path = self.configs.join(format!("{config}.toml"));
        let sets: Vec<String> = f.sets.iter().map(|s| s.to_string()).collect();
        let c = Config::load_with(&path, &sets)?;
        let generations = f.generations.unwrap_or(c.evolution.generations);
        self.sets.push(RunSet {
            name: name.to_string(),
            config: config.to_string(),
            algorithm: algorithm.to_string(),
            world: f.world.map(str::to_string),
            head: f.head,
            sets,
            runs: scaled_runs(c.runs, self.scale),
            generations: scaled(generations, self.scale),
        });
        Ok(())
    }

    fn take(&mut self) -> Vec<String> {
        std::mem::take(&mut self.sets)
            .into_iter()
            .map(|s| s.name)
            .collect()
    }
}

/// Generations (or a generation arm) at a scale: at least 1.
pub fn scaled(n: usize, scale: f64) -> usize {
    ((n as f64 * scale).round() as usize).max(1)
}

/// Runs at a scale: at least 2 (a Mann-Whitney test needs them), at most the study's.
pub fn scaled_runs(n: usize, scale: f64) -> usize {
    ((n as f64 * scale).round() as usize).clamp(2.min(n), n)
}

fn pairs(list: &[(&str, &str)]) -> Vec<Pair> {
    list.iter()
        .map(|(a, b)| Pair {
            a: a.to_string(),
            b: b.to_string(),
        })
        .collect()
}

const ROOMS: [&str; 4] = ["room2", "room3", "room4", "room5"];
const WALLS: [&str; 4] = ["wall2", "wall3", "wall4", "wall5"];

/// The plan of the whole study at `scale`, its configs read from `configs`.
pub fn plan(configs: &Path, scale: f64) -> anyhow::Result<Plan> {
    if !(scale > 0.0 && scale <= 1.0) {
        bail!("--scale {scale}: give a share of the study's sizes in (0, 1], e.g. 0.1");
    }
    let mut b = Builder {
        configs,
        scale,
        sets: Vec::new(),
    };
    let mut all = Vec::new();
    let mut exps = Vec::new();
    let mut push = |all: &mut Vec<RunSet>, b: &mut Builder, e: StudyExperiment| {
        all.extend(b.sets.iter().cloned());
        let owns = b.take();
        exps.push(StudyExperiment { owns, ..e });
    };
    let blank = |id, title| StudyExperiment {
        id,
        title,
        rows: Vec::new(),
        owns: Vec::new(),
        pairs: Vec::new(),
        arms: Vec::new(),
        budget_arms: false,
        by_room: false,
        sweep: Vec::new(),
        generalise: Vec::new(),
    };
    let arms = vec![scaled(200, scale), scaled(500, scale)];

    // chapter 3: obstacle avoidance, head sweep
    for h in 2..=10 {
        let f = Flags {
            head: Some(h),
            ..Flags::default()
        };
        b.add(&format!("oa-ug-h{h}"), "oa-ug", "ugGEP", f)?;
    }
    let names: Vec<String> = b.sets.iter().map(|s| s.name.clone()).collect();
    let e = StudyExperiment {
        rows: names.clone(),
        sweep: names,
        ..blank(
            "oa-ug",
            "obstacle avoidance in test2, ugGEP 1×4: success against head size",
        )
    };
    push(&mut all, &mut b, e);
    for (id, world, title) in [
        (
            "adapt-similar",
            "test2",
            "trained in train2, tested in the similar test2 (final populations by phenotype length)",
        ),
        (
            "adapt-complex",
            "test1",
            "trained in train1, tested in the more complex test1 (final populations by phenotype length)",
        ),
    ] {
        b.add(id, id, "ugGEP", Flags::default())?;
        let e = StudyExperiment {
            rows: vec![id.to_string()],
            generalise: vec![(id.to_string(), world.to_string())],
            ..blank(id, title)
        };
        push(&mut all, &mut b, e);
    }
    for (name, alg) in [
        ("sensor-vel-sensor", "ugGEP-sensor"),
        ("sensor-vel-actions", "ugGEP"),
        ("sensor-vel-sensor-adapt", "ugGEP-sensor"),
        ("sensor-vel-actions-adapt", "ugGEP"),
    ] {
        b.add(name, name, alg, Flags::default())?;
    }
    let e = StudyExperiment {
        rows: b.sets.iter().map(|s| s.name.clone()).collect(),
        pairs: pairs(&[
            ("sensor-vel-sensor", "sensor-vel-actions"),
            ("sensor-vel-sensor-adapt", "sensor-vel-actions-adapt"),
        ]),
        generalise: vec![
            ("sensor-vel-sensor-adapt".into(), "test2".into()),
            ("sensor-vel-actions-adapt".into(), "test2".into()),
        ],
        ..blank(
            "sensor-vel",
            "sensor-velocity control against actions in test2 and train2 → test2",
        )
    };
    push(&mut all, &mut b, e);
    multi_out(&mut b)?;
    let mut rows: Vec<String> = b.sets.iter().map(|s| s.name.clone()).collect();
    rows.splice(
        1..1,
        ["sensor-vel-actions".into(), "sensor-vel-sensor".into()],
    );
    let mut sweep: Vec<String> = (2..=10)
        .filter(|&h| h != 4)
        .map(|h| format!("multi-out-dd-h{h}"))
        .collect();
    sweep.insert(2, "multi-out-dd".into());
    let e = StudyExperiment {
        rows,
        pairs: pairs(&[
            ("multi-out-dd", "sensor-vel-actions"),
            ("multi-out-dd", "sensor-vel-sensor"),
            ("multi-out-dd-adapt", "multi-out-ug-adapt"),
            ("multi-out-dd-adapt", "multi-out-sensor-adapt"),
            ("multi-out-dd-slow", "multi-out-ug-slow"),
            ("multi-out-dd-slow", "multi-out-sensor-slow"),
        ]),
        sweep,
        generalise: [
            "multi-out-dd-adapt",
            "multi-out-ug-adapt",
            "multi-out-sensor-adapt",
        ]
        .iter()
        .map(|s| (s.to_string(), "test1".to_string()))
        .collect(),
        ..blank(
            "multi-out",
            "mgGEP 2×4 differential drive against ugGEP 1×8 and ugGEP-sensor 1×8",
        )
    };
    push(&mut all, &mut b, e);

    // chapter 4: grid and continuous wall following, foraging
    for room in ["room1", "room2", "room3", "room4", "room5"] {
        for (alg, label) in [("ug", "ugGEP"), ("mg", "mgGEP")] {
            let f = Flags {
                world: Some(room),
                generations: (room != "room1").then_some(500),
                ..Flags::default()
            };
            b.add(
                &format!("wall-grid-{alg}-{room}"),
                &format!("wall-grid-{alg}"),
                label,
                f,
            )?;
        }
    }
    let rooms5 = ["room1", "room2", "room3", "room4", "room5"];
    let e = StudyExperiment {
        rows: b.sets.iter().map(|s| s.name.clone()).collect(),
        pairs: rooms5
            .iter()
            .map(|r| Pair {
                a: format!("wall-grid-mg-{r}"),
                b: format!("wall-grid-ug-{r}"),
            })
            .collect(),
        arms: arms.clone(),
        by_room: true,
        ..blank(
            "wall-grid",
            "grid wall following (Lazarus & Hu's rooms), ugGEP 1×16 against mgGEP 2×8",
        )
    };
    push(&mut all, &mut b, e);
    // the GP baseline of Table 4.3, run instead of quoted
    for room in rooms5 {
        let f = Flags {
            world: Some(room),
            ..Flags::default()
        };
        b.add(&format!("wall-grid-gp-{room}"), "wall-grid-gp", "GP", f)?;
    }
    b.add("oa-gp", "oa-gp", "GP", Flags::default())?;
    let mut rows: Vec<String> = b.sets.iter().map(|s| s.name.clone()).collect();
    let mut gp_pairs = Vec::new();
    for r in rooms5 {
        for alg in ["ug", "mg"] {
            rows.push(format!("wall-grid-{alg}-{r}"));
            gp_pairs.push(Pair {
                a: format!("wall-grid-gp-{r}"),
                b: format!("wall-grid-{alg}-{r}"),
            });
        }
    }
    rows.push("oa-ug-h4".into());
    gp_pairs.push(Pair {
        a: "oa-gp".into(),
        b: "oa-ug-h4".into(),
    });
    let e = StudyExperiment {
        rows,
        pairs: gp_pairs,
        arms: vec![scaled(200, scale)],
        budget_arms: true,
        by_room: true,
        ..blank(
            "gp",
            "the GP baseline (Table 4.3): tree GP against ugGEP and mgGEP per room, at equal evaluations; GP obstacle avoidance",
        )
    };
    push(&mut all, &mut b, e);
    for room in WALLS {
        for (alg, label) in [("ug", "ugGEP"), ("mg", "mgGEP")] {
            // cross-room tests in every other room (the config lists wall3-5 for wall2)
            let f = Flags {
                world: Some(room),
                sets: &[WALL_TESTS],
                ..Flags::default()
            };
            b.add(
                &format!("wall-cont-{alg}-{room}"),
                &format!("wall-cont-{alg}"),
                label,
                f,
            )?;
        }
    }
    let e = StudyExperiment {
        rows: b.sets.iter().map(|s| s.name.clone()).collect(),
        pairs: WALLS
            .iter()
            .map(|r| Pair {
                a: format!("wall-cont-mg-{r}"),
                b: format!("wall-cont-ug-{r}"),
            })
            .collect(),
        by_room: true,
        ..blank(
            "wall-cont",
            "continuous wall following in wall2-5, ugGEP 1×8 against mgGEP 2×4; cross-room tests",
        )
    };
    push(&mut all, &mut b, e);
    let coordinations = ["oa", "cascaded", "energy", "ug"];
    for c in coordinations {
        let label = if c == "ug" { "ugGEP" } else { "mgGEP" };
        b.add(
            &format!("forage-{c}"),
            &format!("forage-{c}"),
            label,
            Flags::default(),
        )?;
    }
    let mut fp = Vec::new();
    for (i, a) in coordinations.iter().enumerate() {
        for c in &coordinations[i + 1..] {
            fp.push(Pair {
                a: format!("forage-{a}"),
                b: format!("forage-{c}"),
            });
        }
    }
    let e = StudyExperiment {
        rows: b.sets.iter().map(|s| s.name.clone()).collect(),
        pairs: fp,
        ..blank(
            "forage",
            "foraging: ugGEP 1×12 against mgGEP 3×4 with OA priority, Cascaded and Energy coordination",
        )
    };
    push(&mut all, &mut b, e);

    // chapter 5: linker evolution and the regulator gene
    lerg_grid(&mut b, "le-grid", "LE")?;
    let mut rows = b.sets.iter().map(|s| s.name.clone()).collect::<Vec<_>>();
    rows.extend(room_names(&["wall-grid-ug", "wall-grid-mg"]));
    let mut lp = Vec::new();
    for r in ROOMS {
        for other in ["wall-grid-ug", "wall-grid-mg"] {
            lp.push(Pair {
                a: format!("le-grid-{r}"),
                b: format!("{other}-{r}"),
            });
        }
    }
    let e = StudyExperiment {
        rows,
        pairs: lp,
        arms: arms.clone(),
        by_room: true,
        ..blank(
            "le-grid",
            "grid wall following with linker evolution (mgGEP-LE 2×8, linking set {If, And, Or})",
        )
    };
    push(&mut all, &mut b, e);
    lerg_grid(&mut b, "rg-grid", "RG")?;
    let mut rows = b.sets.iter().map(|s| s.name.clone()).collect::<Vec<_>>();
    rows.extend(room_names(&["wall-grid-ug", "wall-grid-mg", "le-grid"]));
    let mut rp = Vec::new();
    for r in ROOMS {
        for other in ["wall-grid-ug", "wall-grid-mg", "le-grid"] {
            rp.push(Pair {
                a: format!("rg-grid-{r}"),
                b: format!("{other}-{r}"),
            });
        }
    }
    let e = StudyExperiment {
        rows,
        pairs: rp,
        arms: arms.clone(),
        by_room: true,
        ..blank(
            "rg-grid",
            "grid wall following with a regulator gene (mgGEP-RG 3×8); cross-room tests",
        )
    };
    push(&mut all, &mut b, e);
    for (alg, label) in [("ug", "ugGEP"), ("mg", "mgGEP"), ("le", "LE"), ("rg", "RG")] {
        let name = format!("mutation-effect-{alg}");
        b.add(&name, &name, label, Flags::default())?;
    }
    let e = StudyExperiment {
        rows: b.sets.iter().map(|s| s.name.clone()).collect(),
        ..blank(
            "mutation-effect",
            "the effect of mutation on fitness in grid room 2 (ugGEP, mgGEP, LE, RG)",
        )
    };
    push(&mut all, &mut b, e);
    let algs = [
        ("mg", "mgGEP"),
        ("le", "LE"),
        ("rg", "RG"),
        ("mgl", "mgGEP(L)"),
    ];
    for room in WALLS {
        for (alg, label) in algs {
            let f = Flags {
                world: Some(room),
                ..Flags::default()
            };
            let config = format!("le-rg-cont-{alg}");
            b.add(&format!("{config}-{room}"), &config, label, f)?;
        }
    }
    let f = Flags {
        world: Some("wall2"),
        ..Flags::default()
    };
    b.add(
        "le-rg-cont-le-ifand-wall2",
        "le-rg-cont-le-ifand",
        "LE {If, And}",
        f,
    )?;
    let mut cp = Vec::new();
    for r in WALLS {
        for (a, o) in [("mg", "le"), ("mg", "rg"), ("rg", "mgl"), ("rg", "le")] {
            cp.push(Pair {
                a: format!("le-rg-cont-{a}-{r}"),
                b: format!("le-rg-cont-{o}-{r}"),
            });
        }
    }
    cp.push(Pair {
        a: "le-rg-cont-le-ifand-wall2".into(),
        b: "le-rg-cont-le-wall2".into(),
    });
    let e = StudyExperiment {
        rows: b.sets.iter().map(|s| s.name.clone()).collect(),
        pairs: cp,
        arms,
        by_room: true,
        ..blank(
            "le-rg-cont",
            "continuous wall following with LE and RG: mgGEP, LE, LE {If, And}, RG and mgGEP(L)",
        )
    };
    push(&mut all, &mut b, e);
    Ok(Plan {
        scale,
        sets: all,
        experiments: exps,
    })
}

/// `prefix-room2` .. `prefix-room5` for each prefix.
fn room_names(prefixes: &[&str]) -> Vec<String> {
    prefixes
        .iter()
        .flat_map(|p| ROOMS.iter().map(move |r| format!("{p}-{r}")))
        .collect()
}

/// Test worlds of the cross-room tests: every room but the training one (which `--world`
/// takes out).
const ROOM_TESTS: &str = r#"world.test=["room2", "room3", "room4", "room5"]"#;
/// See [`ROOM_TESTS`].
const WALL_TESTS: &str = r#"world.test=["wall2", "wall3", "wall4", "wall5"]"#;

/// LE or RG in grid rooms 2-5 at 500 generations (RG with its cross-room tests).
fn lerg_grid(b: &mut Builder, config: &str, label: &str) -> anyhow::Result<()> {
    let tests: &[&str] = if label == "RG" { &[ROOM_TESTS] } else { &[] };
    for room in ROOMS {
        let f = Flags {
            world: Some(room),
            generations: Some(500),
            sets: tests,
            ..Flags::default()
        };
        b.add(&format!("{config}-{room}"), config, label, f)?;
    }
    Ok(())
}

/// Multi-out's own run sets: differential drive (and its head sweep), the train1 → test1
/// arms, and the slow variant.
fn multi_out(b: &mut Builder) -> anyhow::Result<()> {
    b.add(
        "multi-out-dd",
        "multi-out-dd",
        "mgGEP 2×4 dd",
        Flags::default(),
    )?;
    for (name, alg) in [
        ("multi-out-dd-adapt", "mgGEP 2×4 dd"),
        ("multi-out-ug-adapt", "ugGEP"),
        ("multi-out-sensor-adapt", "ugGEP-sensor"),
    ] {
        b.add(name, name, alg, Flags::default())?;
    }
    // the slow variant: ugGEP at 0.8 m/s, the other two with range 1.5 m
    let slow = [
        (
            "multi-out-dd-slow",
            "multi-out-dd",
            "mgGEP 2×4 dd",
            "robot.range=1.5",
        ),
        (
            "multi-out-ug-slow",
            "sensor-vel-actions",
            "ugGEP",
            "control.speed=0.8",
        ),
        (
            "multi-out-sensor-slow",
            "sensor-vel-sensor",
            "ugGEP-sensor",
            "robot.range=1.5",
        ),
    ];
    for (name, config, alg, set) in slow {
        let f = Flags {
            sets: &[set],
            ..Flags::default()
        };
        b.add(name, config, alg, f)?;
    }
    for h in (2..=10).filter(|&h| h != 4) {
        let f = Flags {
            head: Some(h),
            ..Flags::default()
        };
        b.add(
            &format!("multi-out-dd-h{h}"),
            "multi-out-dd",
            "mgGEP 2×4 dd",
            f,
        )?;
    }
    Ok(())
}

/// The experiments `only` names (all when empty), with every run set they report; an unknown
/// id is an error listing the known ones.
pub fn select(plan: &Plan, only: &[String]) -> anyhow::Result<Vec<StudyExperiment>> {
    if let Some(bad) = only.iter().find(|id| !IDS.contains(&id.as_str())) {
        bail!(
            "--only {bad}: no such experiment; give one of {}",
            IDS.join(", ")
        );
    }
    Ok(plan
        .experiments
        .iter()
        .filter(|e| only.is_empty() || only.iter().any(|id| id == e.id))
        .cloned()
        .collect())
}

/// The run sets the experiments need (their rows), each once, in the plan's order.
pub fn needed<'p>(plan: &'p Plan, exps: &[StudyExperiment]) -> Vec<&'p RunSet> {
    plan.sets
        .iter()
        .filter(|s| exps.iter().any(|e| e.rows.contains(&s.name)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`fnv1a`] of the plan's text at scale 0.05 (see [`the_plan_is_the_golden_files`]).
    const SCALE_0_05: u64 = 0x5462_52d4_13f0_6039;
    /// [`fnv1a`] of the plan's text at scale 0.02.
    const SCALE_0_02: u64 = 0x2d54_d177_f330_6dc4;

    fn study() -> Plan {
        let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        plan(&configs, 1.0).unwrap()
    }

    /// The plan at `scale` as `{:#?}` text.
    fn plan_text(scale: f64) -> String {
        let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        format!("{:#?}\n", plan(&configs, scale).unwrap())
    }

    /// FNV-1a, 64 bits: a hash that is the same on every machine and Rust version.
    fn fnv1a(text: &str) -> u64 {
        text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
    }

    /// The plan is the one of commit a207473 (before the plan became tables), field for
    /// field: at full size the golden file's text (`GEPBOT_BLESS=1` rewrites it after a
    /// deliberate change of the study), at the quick-look scales that text's hash. A plan
    /// that differs is written to `plan-SCALE.got` in the temp folder, for a diff.
    #[test]
    fn the_plan_is_the_golden_files() {
        let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/study/plan.golden");
        if std::env::var_os("GEPBOT_BLESS").is_some() {
            std::fs::write(&golden, plan_text(1.0)).unwrap();
        }
        let want = std::fs::read_to_string(&golden).unwrap();
        for (scale, hash) in [(1.0, fnv1a(&want)), (0.05, SCALE_0_05), (0.02, SCALE_0_02)] {
            let text = plan_text(scale);
            if fnv1a(&text) != hash {
                let got = std::env::temp_dir().join(format!("plan-{scale}.got"));
                std::fs::write(&got, &text).unwrap();
                panic!("the plan at scale {scale} changed: see {}", got.display());
            }
        }
    }

    #[test]
    fn every_spec_experiment_is_planned_once_with_its_variants() {
        let p = study();
        let ids: Vec<&str> = p.experiments.iter().map(|e| e.id).collect();
        assert_eq!(ids, IDS);
        let mut names: Vec<&str> = p.sets.iter().map(|s| s.name.as_str()).collect();
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n, "each run set once");
        // rows, pairs, sweeps and generalisation tests name planned run sets
        for e in &p.experiments {
            let refs = e
                .rows
                .iter()
                .chain(e.sweep.iter())
                .chain(e.generalise.iter().map(|g| &g.0))
                .chain(e.pairs.iter().flat_map(|q| [&q.a, &q.b]));
            for r in refs {
                assert!(p.set(r).is_some(), "{}: {r} is not planned", e.id);
                assert!(e.rows.contains(r), "{}: {r} is not a row", e.id);
            }
        }
        // every run set is owned by exactly one experiment
        for s in &p.sets {
            let owners = p.experiments.iter().filter(|e| e.owns.contains(&s.name));
            assert_eq!(owners.count(), 1, "{}", s.name);
        }
    }

    #[test]
    fn sizes_rooms_and_heads_are_the_studys() {
        let p = study();
        let set = |n: &str| p.set(n).unwrap().clone();
        let g = set("wall-grid-mg-room3");
        assert_eq!((g.runs, g.generations), (50, 500));
        assert_eq!(g.world.as_deref(), Some("room3"));
        assert_eq!(set("wall-grid-ug-room1").generations, 200);
        assert_eq!(set("rg-grid-room5").generations, 500);
        let c = set("wall-cont-ug-wall4");
        assert_eq!((c.runs, c.generations), (20, 200));
        assert_eq!(set("le-rg-cont-rg-wall5").generations, 500);
        assert_eq!(set("mutation-effect-le").runs, 10);
        let heads: Vec<Option<usize>> =
            (2..=10).map(|h| set(&format!("oa-ug-h{h}")).head).collect();
        assert_eq!(heads, (2..=10).map(Some).collect::<Vec<_>>());
        assert_eq!(set("multi-out-ug-slow").sets, ["control.speed=0.8"]);
        assert_eq!(
            set("rg-grid-room3").sets,
            [ROOM_TESTS],
            "tests in every other room"
        );
        assert_eq!(set("wall-cont-mg-wall5").sets, [WALL_TESTS]);
        let e = |id: &str| p.experiments.iter().find(|e| e.id == id).unwrap().clone();
        assert_eq!(e("wall-grid").arms, [200, 500]);
        assert_eq!(
            e("forage").pairs.len(),
            6,
            "the four coordinations pairwise"
        );
        assert_eq!(
            e("le-grid").pairs.len(),
            8,
            "LE against ugGEP and mgGEP, rooms 2-5"
        );
        assert_eq!(e("rg-grid").pairs.len(), 12);
        assert!(e("multi-out").pairs.contains(&Pair {
            a: "multi-out-dd".into(),
            b: "sensor-vel-sensor".into()
        }));
        assert_eq!(e("oa-ug").sweep.len(), 9);
        let gp = e("gp");
        assert_eq!(
            gp.pairs.len(),
            11,
            "GP against ugGEP and mgGEP in rooms 1-5, and in test2"
        );
        assert!(gp.budget_arms);
        let g = set("wall-grid-gp-room4");
        assert_eq!(
            (g.runs, g.generations, g.algorithm.as_str()),
            (50, 100, "GP")
        );
        assert_eq!(e("multi-out").sweep.len(), 9);
    }

    #[test]
    fn a_scale_shrinks_runs_and_generations_but_keeps_two_runs() {
        let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let p = plan(&configs, 0.1).unwrap();
        let g = p.set("wall-grid-ug-room2").unwrap();
        assert_eq!((g.runs, g.generations), (5, 50));
        let m = p.set("mutation-effect-rg").unwrap();
        assert_eq!((m.runs, m.generations), (2, 20));
        let e = p.experiments.iter().find(|e| e.id == "le-grid").unwrap();
        assert_eq!(e.arms, [20, 50]);
        assert_eq!(scaled_runs(20, 0.01), 2);
        assert_eq!(scaled(100, 0.001), 1);
        assert!(plan(&configs, 0.0).is_err());
        assert!(plan(&configs, 1.5).is_err());
    }

    #[test]
    fn only_selects_experiments_and_the_run_sets_they_report() {
        let p = study();
        let exps = select(&p, &["multi-out".to_string()]).unwrap();
        let names: Vec<&str> = needed(&p, &exps).iter().map(|s| s.name.as_str()).collect();
        assert!(
            names.contains(&"sensor-vel-actions"),
            "shared with sensor-vel"
        );
        assert!(!names.contains(&"oa-ug-h2"));
        let err = select(&p, &["nosuch".to_string()]).unwrap_err().to_string();
        assert!(
            err.contains("--only nosuch") && err.contains("wall-grid"),
            "{err}"
        );
    }
}
