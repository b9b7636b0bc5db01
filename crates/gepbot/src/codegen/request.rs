//! What `gepbot export` does before it prints: a recorded controller (or a co-evolved team's,
//! one file per role) written as standalone code, with optional test vectors.

use std::path::{Path, PathBuf};

use gep_core::{LinkerPrograms, Phenotype};
use gep_runfile::files;

use super::{Lang, Provenance, export, export_network, network_vectors, vectors};
use crate::controller::Controller;

/// Which controllers an export writes.
#[derive(Clone, Debug)]
pub enum ExportOf {
    /// Run `run`'s best of `generation` (default: the last recorded), to `out` (none:
    /// returned to print) with test vectors to `vectors`.
    Run {
        /// The run (in a co-evolved file, role r of team-run k is run k·R + r).
        run: usize,
        /// The generation (none: the last recorded).
        generation: Option<usize>,
        /// The code's file (none: the code is returned).
        out: Option<PathBuf>,
        /// The test vectors' file.
        vectors: Option<PathBuf>,
    },
    /// Every role's controller of the team co-evolved team-run `team` ended with, as
    /// `dir/role<i>.<ext>`.
    Team {
        /// The team-run.
        team: usize,
        /// The folder of the roles' files.
        dir: PathBuf,
    },
}

/// What `gepbot export` asks, resolved from its flags.
#[derive(Clone, Debug)]
pub struct ExportRequest {
    /// The run file.
    pub file: PathBuf,
    /// Which controllers, and where they go.
    pub of: ExportOf,
    /// The language of the code.
    pub lang: Lang,
    /// Add a main that reads one input per line on standard input and prints the output(s).
    pub main: bool,
    /// Replace existing output files.
    pub force: bool,
}

/// What an export wrote.
pub enum Exported {
    /// One controller's code: written to its file, or here to print (none written).
    Code(Option<String>),
    /// A team's controllers: this many files in the folder.
    Team(usize),
}

impl ExportRequest {
    /// Writes the code, showing the loaded controller to `loaded` first (for its damage
    /// notes).
    pub fn run_with(&self, loaded: impl FnOnce(&Controller)) -> anyhow::Result<Exported> {
        match &self.of {
            ExportOf::Team { team, dir } => self.team(*team, dir, loaded),
            ExportOf::Run {
                run,
                generation,
                out,
                vectors: v,
            } => self.one((*run, *generation), (out.as_deref(), v.as_deref()), loaded),
        }
    }

    /// Run `run`'s best of `generation`, to `out` and `v`.
    fn one(
        &self,
        (run, generation): (usize, Option<usize>),
        (out, v): (Option<&Path>, Option<&Path>),
        loaded: impl FnOnce(&Controller),
    ) -> anyhow::Result<Exported> {
        let inputs = [self.file.as_path()];
        let outputs = files::given(&[("--out", out), ("--vectors", v)]);
        files::check_distinct(&outputs)?;
        for (_, out) in &outputs {
            files::check_new(out, &inputs, self.force)?;
        }
        let c = Controller::recorded(&self.file, run, generation)?;
        loaded(&c);
        let role = match c.role {
            Some(r) => format!(
                " (role {} of co-evolved team-run {})",
                r + 1,
                crate::coevolve::team_of(run, c.exp.roles()).0
            ),
            None => String::new(),
        };
        let why = Provenance {
            source: format!(
                "{} run {run}{role} generation {}",
                self.file.display(),
                c.best.generation
            ),
            seed: c.seed,
            fitness: c.best.fitness,
            expression: c.best.expression.clone(),
        };
        // a network (kind = "neural"): its weights as constants and its forward pass
        let (code, text) = match c.network() {
            Some(net) => (
                export_network(&c.exp.task, &net, self.lang, &why, self.main),
                v.map(|_| network_vectors(&c.exp.task, &net, 1000)),
            ),
            None => {
                let p = c.phenotype();
                (
                    export(&c.exp.task, &p, self.lang, &why, self.main)?,
                    v.map(|_| vectors(&c.exp.task, &p, 1000)),
                )
            }
        };
        let shown = match out {
            Some(out) => {
                files::write_new(out, code.as_bytes(), &inputs, self.force)?;
                None
            }
            None => Some(code),
        };
        if let (Some(v), Some(text)) = (v, text) {
            files::write_new(v, text.as_bytes(), &inputs, self.force)?;
        }
        Ok(Exported::Code(shown))
    }

    /// Every role's controller of the team co-evolved team-run `k` ended with, as
    /// `dir/role<i>.<ext>`.
    fn team(
        &self,
        k: usize,
        dir: &Path,
        loaded: impl FnOnce(&Controller),
    ) -> anyhow::Result<Exported> {
        let inputs = [self.file.as_path()];
        let c = Controller::recorded_team(&self.file, k)?;
        loaded(&c);
        let paths: Vec<_> = (1..=c.members.len())
            .map(|i| dir.join(format!("role{i}.{}", self.lang.extension())))
            .collect();
        for p in &paths {
            files::check_new(p, &inputs, self.force)?;
        }
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("{}: cannot create the folder: {e}", dir.display()))?;
        let genome = &c.exp.genome;
        let linkers = LinkerPrograms::new(genome);
        for (i, (m, path)) in c.members.iter().zip(&paths).enumerate() {
            let p = Phenotype::express(genome, &linkers, m);
            let why = Provenance {
                source: format!(
                    "{} team-run {k}, role {} of {} (generation {}; the team scored {} together)",
                    self.file.display(),
                    i + 1,
                    c.members.len(),
                    c.best.generation,
                    c.best.fitness
                ),
                seed: c.seed,
                fitness: c.best.fitness,
                expression: p.expression(genome.alphabet()),
            };
            let code = export(&c.exp.task, &p, self.lang, &why, self.main)?;
            files::write_new(path, code.as_bytes(), &inputs, self.force)?;
        }
        Ok(Exported::Team(paths.len()))
    }
}
