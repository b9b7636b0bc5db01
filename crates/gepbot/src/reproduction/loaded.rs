//! The run files of a study's experiments, loaded on demand for its results: each run set
//! cut to the generation arms its tables ask for, and its final populations tested in a world
//! once per report.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::bail;

use super::plan::{Plan, RunSet, StudyExperiment};
use super::run::{State, survey};
use crate::analysis::generalization::{Generalization, generalize};
use crate::analysis::{self, ExperimentRuns};
use crate::config::Config;

/// A loaded run set: its name and the generations it is cut to.
type Key = (String, usize);

/// Loaded run sets, each at the generation arms asked for.
pub(super) struct Loaded {
    /// Each run set's files (one, or a Slurm run's shards).
    pub(super) files: BTreeMap<String, Vec<PathBuf>>,
    /// The run sets loaded so far.
    pub(super) cache: BTreeMap<Key, ExperimentRuns>,
    /// Each run set of the plan the experiments need.
    pub(super) sets: BTreeMap<String, RunSet>,
    /// Each run set's config.
    pub(super) configs: BTreeMap<String, Config>,
    /// The weights of each network arm's controller (none for GEP run sets).
    pub(super) weights: BTreeMap<String, usize>,
    /// Final populations tested in a world: (run set, world).
    tested: BTreeMap<(String, String), Generalization>,
}

impl Loaded {
    /// Loads the run set `name` cut to `arm` generations (0: all it has) unless it is
    /// loaded already; its key into `cache`.
    fn load(&mut self, name: &str, arm: usize) -> anyhow::Result<Key> {
        let all = self.sets[name].generations;
        let arm = if arm == 0 || arm >= all { all } else { arm };
        let key = (name.to_string(), arm);
        if !self.cache.contains_key(&key) {
            // the tables need no chromosome: keep memory small
            let mut e = analysis::load_parts(&self.files[name], (arm < all).then_some(arm), false)?;
            e.label = name.to_string();
            self.cache.insert(key.clone(), e);
        }
        Ok(key)
    }

    /// Drops the run sets cut to fewer generations than they have: they serve one arm's
    /// tables, and holding them beside the whole sets doubles the memory.
    pub(super) fn forget_cuts(&mut self) {
        let sets = &self.sets;
        self.cache
            .retain(|(name, arm), _| sets[name].generations == *arm);
    }

    /// The final populations of `name` tested in `world` (once per study report).
    pub(super) fn generalization(
        &mut self,
        name: &str,
        world: &str,
    ) -> anyhow::Result<&Generalization> {
        let key = (name.to_string(), world.to_string());
        if !self.tested.contains_key(&key) {
            let g = generalize(&self.files[name], world, None)?;
            self.tested.insert(key.clone(), g);
        }
        Ok(&self.tested[&key])
    }

    /// The run set `name` cut to `arm` generations (0: all it has).
    pub(super) fn get(&mut self, name: &str, arm: usize) -> anyhow::Result<&ExperimentRuns> {
        let key = self.load(name, arm)?;
        Ok(&self.cache[&key])
    }

    /// The run sets `names`, each cut to `arm` generations.
    pub(super) fn all(
        &mut self,
        names: &[String],
        arm: usize,
    ) -> anyhow::Result<Vec<&ExperimentRuns>> {
        let keys = names
            .iter()
            .map(|n| self.load(n, arm))
            .collect::<anyhow::Result<Vec<Key>>>()?;
        Ok(keys.iter().map(|k| &self.cache[k]).collect())
    }

    /// The files of every run set the experiments report, or an error naming what is missing.
    pub(super) fn open(
        plan: &Plan,
        exps: &[StudyExperiment],
        runs: &Path,
        configs: &Path,
    ) -> anyhow::Result<Loaded> {
        let mut l = Loaded {
            files: BTreeMap::new(),
            cache: BTreeMap::new(),
            sets: BTreeMap::new(),
            configs: BTreeMap::new(),
            weights: BTreeMap::new(),
            tested: BTreeMap::new(),
        };
        let mut missing = Vec::new();
        for f in survey(&super::plan::needed(plan, exps), runs, configs)? {
            let name = f.set.name.clone();
            match f.state {
                State::Done(files) => {
                    l.files.insert(name.clone(), files);
                }
                _ => missing.push(name.clone()),
            }
            if let Some(n) = &f.exp.neural {
                l.weights.insert(name.clone(), n.weights());
            }
            l.sets.insert(name.clone(), f.set.clone());
            l.configs.insert(name, f.config);
        }
        if !missing.is_empty() {
            bail!(
                "{}: {} run set(s) not finished ({}{}); run the study (gepbot study --out {}) first",
                runs.display(),
                missing.len(),
                missing
                    .iter()
                    .take(3)
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", "),
                if missing.len() > 3 { ", ..." } else { "" },
                crate::output::shell_path(runs.parent().unwrap_or(runs))
            );
        }
        Ok(l)
    }
}
