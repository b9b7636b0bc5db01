//! The study's plan: every experiment of the study as run sets (one run file each, a config
//! of `configs/` with its world, head, generations and readings) and the tables its report
//! makes of them. The experiments are data, one table per chapter of the study
//! (`plan/chapter3.rs`, `plan/chapter4.rs`, `plan/chapter5.rs`, in the words of
//! `plan/table.rs`); `docs/FIDELITY.md` weighs their claims.

use std::path::{Path, PathBuf};

use anyhow::bail;

use crate::evolution::EvolveRequest;

mod beyond;
mod chapter3;
mod chapter4;
mod chapter5;
mod neural;
mod rows;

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
    /// The evolution that makes this run set's file into `out`.
    pub fn evolve_request(&self, configs: &Path, out: PathBuf) -> EvolveRequest {
        EvolveRequest {
            config: Some(configs.join(format!("{}.toml", self.config))),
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
            live: None,
            continue_hint: true,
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

/// One experiment of the study (a chapter's table in `plan/`) and the tables of its report.
#[derive(Debug, Clone)]
pub struct StudyExperiment {
    /// Its id (`wall-grid`, `le-rg-cont`, ...), as `--only` takes it.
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
    /// Generalization tests of whole final populations: (run set, test world).
    pub generalize: Vec<(String, String)>,
    /// Reality-gap tests (beyond the study): `a` evolved without noise, `b` with it.
    pub reality_gap: Vec<Pair>,
    /// Team run sets, scored per robot (beyond the study).
    pub teams: Vec<String>,
    /// Team comparisons per robot (beyond the study).
    pub team_pairs: Vec<Pair>,
    /// Beyond the study (its further work): run with `--beyond` or by name with `--only`.
    pub beyond: bool,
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

/// The id of every experiment of the study itself, in its order (the experiments beyond it
/// follow, from `BEYOND`).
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

/// Generations (or a generation arm) at a scale: at least 1.
pub fn scaled(n: usize, scale: f64) -> usize {
    ((n as f64 * scale).round() as usize).max(1)
}

/// Runs at a scale: at least 2 (a Mann-Whitney test needs them), at most the study's.
pub fn scaled_runs(n: usize, scale: f64) -> usize {
    ((n as f64 * scale).round() as usize).clamp(2.min(n), n)
}

/// The chapters' experiments, in the study's order.
const CHAPTERS: [&[rows::ExperimentRow]; 3] = [
    chapter3::EXPERIMENTS,
    chapter4::EXPERIMENTS,
    chapter5::EXPERIMENTS,
];

/// The sets of experiments beyond the study, after its own; `gepbot study` runs them with
/// `--beyond` or by name with `--only`. A new set is one line here (and its `mod`).
const BEYOND: &[&[rows::ExperimentRow]] = &[beyond::EXPERIMENTS, neural::EXPERIMENTS];

/// The plan of the whole study at `scale`, its configs read from `configs`.
pub fn plan(configs: &Path, scale: f64) -> anyhow::Result<Plan> {
    if !(scale > 0.0 && scale <= 1.0) {
        bail!("--scale {scale}: give a share of the study's sizes in (0, 1], e.g. 0.1");
    }
    let mut sets = Vec::new();
    let mut experiments = Vec::new();
    let study = CHAPTERS.concat().into_iter().map(|e| (e, false));
    for (e, beyond) in study.chain(BEYOND.concat().into_iter().map(|e| (e, true))) {
        let own = e.run_sets(configs, scale)?;
        let mut x = e.at(scale, own.iter().map(|s| s.name.clone()).collect());
        x.beyond = beyond;
        experiments.push(x);
        sets.extend(own);
    }
    Ok(Plan {
        scale,
        sets,
        experiments,
    })
}

/// The experiments `only` names (when empty: the study's own), and with `beyond` every
/// experiment beyond the study, with every run set they report; an unknown id is an error
/// listing the known ones.
pub fn select(plan: &Plan, only: &[String], beyond: bool) -> anyhow::Result<Vec<StudyExperiment>> {
    let known = |id: &String| plan.experiments.iter().any(|e| e.id == id);
    if let Some(bad) = only.iter().find(|id| !known(id)) {
        let ids: Vec<&str> = plan.experiments.iter().map(|e| e.id).collect();
        bail!(
            "--only {bad}: no such experiment; give one of {}",
            ids.join(", ")
        );
    }
    Ok(plan
        .experiments
        .iter()
        .filter(|e| {
            let named = if only.is_empty() {
                !e.beyond
            } else {
                only.iter().any(|id| id == e.id)
            };
            named || (beyond && e.beyond)
        })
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
    use super::rows::{ROOM_TESTS, WALL_TESTS};
    use super::*;

    /// [`fnv1a`] of the plan's text at scale 0.05 (see [`the_plan_is_the_golden_files`]).
    const SCALE_0_05: u64 = 0x1414_94e0_b042_39df;
    /// [`fnv1a`] of the plan's text at scale 0.02.
    const SCALE_0_02: u64 = 0xab79_4b5c_42be_bee2;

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
        let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/reproduction/plan.golden");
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
    fn every_experiment_of_the_study_is_planned_once_with_its_variants() {
        let p = study();
        let ids: Vec<&str> = (p.experiments.iter())
            .filter(|e| !e.beyond)
            .map(|e| e.id)
            .collect();
        assert_eq!(ids, IDS);
        let beyond: Vec<&str> = (p.experiments.iter())
            .skip(IDS.len())
            .map(|e| e.id)
            .collect();
        assert!(
            beyond.starts_with(&["reality-gap", "teams"]),
            "the experiments beyond the study after its own: {beyond:?}"
        );
        let mut names: Vec<&str> = p.sets.iter().map(|s| s.name.as_str()).collect();
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n, "each run set once");
        for s in &p.sets {
            let filled = !s.name.contains('{') && !s.config.contains('{');
            assert!(filled, "{}: a placeholder left in {s:?}", s.name);
        }
        // rows, pairs, sweeps and generalization tests name planned run sets
        for e in &p.experiments {
            let refs = e
                .rows
                .iter()
                .chain(e.sweep.iter())
                .chain(e.generalize.iter().map(|g| &g.0))
                .chain(e.pairs.iter().flat_map(|q| [&q.a, &q.b]))
                .chain(e.reality_gap.iter().flat_map(|q| [&q.a, &q.b]))
                .chain(e.teams.iter())
                .chain(e.team_pairs.iter().flat_map(|q| [&q.a, &q.b]));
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
        let exps = select(&p, &["multi-out".to_string()], false).unwrap();
        let names: Vec<&str> = needed(&p, &exps).iter().map(|s| s.name.as_str()).collect();
        assert!(
            names.contains(&"sensor-vel-actions"),
            "shared with sensor-vel"
        );
        assert!(!names.contains(&"oa-ug-h2"));
        // by default the study's own; --beyond adds the rest, --only names any
        let own = select(&p, &[], false).unwrap();
        assert_eq!(own.len(), IDS.len());
        assert!(own.iter().all(|e| !e.beyond));
        let all = select(&p, &[], true).unwrap();
        assert_eq!(all.len(), p.experiments.len());
        let teams = select(&p, &["teams".to_string()], false).unwrap();
        assert_eq!(teams.len(), 1);
        assert!(teams[0].beyond);
        let err = select(&p, &["nosuch".to_string()], false)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("--only nosuch") && err.contains("wall-grid"),
            "{err}"
        );
    }
}
