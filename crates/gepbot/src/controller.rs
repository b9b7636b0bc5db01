//! A controller to replay or export: the best of a run of a run file (at a generation), or a
//! chromosome given on the command line, resolved in its experiment.

use std::path::{Path, PathBuf};

use anyhow::anyhow;
use gep_core::{Chromosome, LinkerPrograms, Phenotype};
use gep_runfile::{BestMessage, ConfigMessage, RunFile, Time};

use crate::config::Config;
use crate::experiment::Experiment;
use crate::resolve::recorded_tables;
use crate::resolve::{resolve_file, resolve_recorded};

/// A controller and the experiment it belongs to.
pub struct Controller {
    /// Where it comes from (a run file, or the config of a given chromosome).
    pub source: PathBuf,
    /// Its experiment, resolved from the recorded (or given) config.
    pub exp: Experiment,
    /// Its chromosome, expression and recorded fitness.
    pub best: BestMessage,
    /// The seed of its run (0 for a given chromosome).
    pub seed: u64,
    /// The recorded fitness, to check a replay against (none for a given chromosome).
    pub recorded: Option<f64>,
    /// The config message of its run file (or one made for a given chromosome).
    pub header: ConfigMessage,
    /// Whether its run file ended early (a killed run).
    pub truncated: bool,
    /// What of its run file was damaged and skipped.
    pub damaged: Vec<gep_runfile::Damage>,
    /// Why its run is incomplete (it ends early, or damage cut it), and what its run file
    /// holds that is not read, one line each (the run file's path first).
    pub partial: Vec<String>,
    /// Bytes after the end of its finished run file, ignored.
    pub trailing: u64,
    /// A co-evolved team's members, member i playing role i (empty otherwise: every member
    /// runs `best`).
    pub members: Vec<Chromosome>,
    /// Which role it plays in `members`, for a co-evolved role's run.
    pub role: Option<usize>,
}

/// The experiment the config recorded in `file` (read from `path`) resolves to.
pub fn recorded_experiment(path: &Path, file: &RunFile) -> anyhow::Result<Experiment> {
    let config = Config::parse(&file.config.config).map_err(|e| {
        anyhow!(
            "{}: the recorded config does not parse: {e}",
            path.display()
        )
    })?;
    resolve_recorded(&config, Path::new("."), &recorded_tables(file))
        .map_err(|e| anyhow!("{}: recorded config: {e}", path.display()))
}

impl Controller {
    /// The noise its recorded fitness was scored under: its run's, at its generation.
    pub fn noise_key(&self) -> gep_sim::continuous::NoiseKey {
        gep_sim::continuous::NoiseKey {
            seed: self.seed,
            generation: self.best.generation as u64,
        }
    }

    /// The best controller of run `run` at `generation` (default: the last) of a run file.
    pub fn recorded(path: &Path, run: usize, generation: Option<usize>) -> anyhow::Result<Self> {
        let file = RunFile::read(path)?;
        let exp = recorded_experiment(path, &file)?;
        let data = file.run(run)?;
        let best = match generation {
            Some(g) => data
                .best
                .iter()
                .find(|b| b.generation == g)
                .ok_or_else(|| {
                    anyhow!(
                        "--generation {g}: run {run} recorded generations 0..={}",
                        data.best.len().saturating_sub(1)
                    )
                })?,
            None => data.best.last().ok_or_else(|| {
                anyhow!("{}: run {run} has no generation recorded", path.display())
            })?,
        };
        let roles = exp.roles();
        let (members, role) = match roles {
            1 => (Vec::new(), None),
            _ => {
                let (k, r) = crate::coevolve::team_of(run, roles);
                let members = file
                    .teams
                    .iter()
                    .find(|t| t.team == k)
                    .and_then(|t| t.scored_team(best.generation, r, &best.chromosome))
                    .ok_or_else(|| {
                        anyhow!(
                            "{}: run {run} is role {r} of team-run {k}, whose partners of generation {} are not in the file",
                            path.display(),
                            best.generation
                        )
                    })?;
                (members, Some(r))
            }
        };
        if let Some(spec) = &exp.neural {
            spec.network_of(&best.chromosome)
                .map_err(|e| anyhow!("{}: {e}", path.display()))?;
        }
        let gep = exp.neural.is_none();
        for c in std::iter::once(&best.chromosome)
            .chain(&members)
            .filter(|_| gep)
        {
            c.validate(&exp.genome).map_err(|e| {
                anyhow!(
                    "{}: the recorded chromosome does not fit the config: {e}",
                    path.display()
                )
            })?;
        }
        if roles > 1 && members.len() != roles {
            anyhow::bail!(
                "{}: team-run of run {run} records {} partners for {roles} roles",
                path.display(),
                members.len()
            );
        }
        Ok(Controller {
            source: path.to_path_buf(),
            exp,
            recorded: Some(best.fitness),
            best: best.clone(),
            seed: data.seed,
            header: file.config.clone(),
            truncated: file.truncated,
            damaged: file.damaged.clone(),
            partial: data.incomplete_note(path).into_iter().collect(),
            trailing: file.trailing,
            members,
            role,
        })
    }

    /// The team co-evolved team-run `team` of a run file ended with, checked against its
    /// recorded fitness.
    pub fn recorded_team(path: &Path, team: usize) -> anyhow::Result<Self> {
        let file = RunFile::read(path)?;
        let exp = recorded_experiment(path, &file)?;
        if exp.roles() == 1 {
            anyhow::bail!(
                "--team {team}: {} holds no co-evolved team (its config has no team.control = \"coevolved\"); use --run",
                path.display()
            );
        }
        let have: Vec<String> = (file.teams.iter())
            .filter(|t| t.summary.is_some())
            .map(|t| t.team.to_string())
            .collect();
        let t = (file.teams.iter())
            .find(|t| t.team == team)
            .and_then(|t| t.summary.as_ref())
            .ok_or_else(|| {
                anyhow!(
                    "--team {team}: the file holds finished team-runs {}",
                    if have.is_empty() {
                        "none".into()
                    } else {
                        have.join(", ")
                    }
                )
            })?;
        if t.chromosomes.len() != exp.roles() || t.roles.len() != exp.roles() {
            anyhow::bail!(
                "{}: team-run {team} records {} members and {} roles for the config's {} roles",
                path.display(),
                t.chromosomes.len(),
                t.roles.len(),
                exp.roles()
            );
        }
        for c in &t.chromosomes {
            c.validate(&exp.genome).map_err(|e| {
                anyhow!(
                    "{}: the recorded chromosome does not fit the config: {e}",
                    path.display()
                )
            })?;
        }
        let genome = &exp.genome;
        let first = &t.chromosomes[0];
        let p = Phenotype::express(genome, &LinkerPrograms::new(genome), first);
        let best = BestMessage {
            timestamp: t.timestamp,
            run: t.roles[0],
            generation: t.generation,
            fitness: t.fitness,
            karva: first.to_karva(genome),
            expression: p.expression(genome.alphabet()),
            chromosome: first.clone(),
        };
        Ok(Controller {
            source: path.to_path_buf(),
            recorded: Some(t.fitness),
            best,
            seed: t.seed,
            header: file.config.clone(),
            truncated: file.truncated,
            damaged: file.damaged.clone(),
            partial: Vec::new(),
            trailing: file.trailing,
            members: t.chromosomes.clone(),
            role: None,
            exp,
        })
    }

    /// A chromosome in Karva notation (`--chromosome`), in the experiment of a config file.
    pub fn given(text: &str, config_path: &Path) -> anyhow::Result<Self> {
        let config = Config::load(config_path)?;
        let exp = resolve_file(&config, config_path, &[])?;
        if exp.neural.is_some() {
            anyhow::bail!(
                "--chromosome: {} evolves networks (algorithm.kind = \"neural\"), whose weights a run file records; give the run file instead",
                config_path.display()
            );
        }
        let chromosome = Chromosome::parse(text, &exp.genome, Vec::new())
            .map_err(|e| anyhow!("--chromosome: {e}"))?;
        let phenotype =
            Phenotype::express(&exp.genome, &LinkerPrograms::new(&exp.genome), &chromosome);
        let best = BestMessage {
            timestamp: Time::default(),
            run: 0,
            generation: 0,
            fitness: f64::NAN,
            karva: chromosome.to_karva(&exp.genome),
            expression: phenotype.expression(exp.genome.alphabet()),
            chromosome,
        };
        let header = ConfigMessage {
            timestamp: Time::default(),
            config: config.to_toml(),
            name: config.display_name(config_path),
            version: env!("CARGO_PKG_VERSION").to_string(),
            seeds: Vec::new(),
            started_unix: 0,
        };
        Ok(Controller {
            source: config_path.to_path_buf(),
            exp,
            best,
            seed: 0,
            recorded: None,
            header,
            truncated: false,
            damaged: Vec::new(),
            partial: Vec::new(),
            trailing: 0,
            members: Vec::new(),
            role: None,
        })
    }

    /// One line per damaged part of its run file, then one for bytes after its end, then
    /// why its run is incomplete, for the terminal.
    pub fn damage_notes(&self) -> Vec<String> {
        let path = crate::output::terminal_path(&self.source);
        let damaged = (self.damaged.iter()).map(|d| format!("gepbot: {path}: damaged: {d}"));
        let trailing = (self.trailing > 0).then(|| {
            format!(
                "gepbot: {path}: {} bytes after the end of the finished file (ignored)",
                self.trailing
            )
        });
        let partial = (self.partial.iter())
            .map(|p| format!("gepbot: partial: {}", crate::output::terminal(p)));
        damaged.chain(trailing).chain(partial).collect()
    }

    /// Its network, when its experiment evolves networks (`kind = "neural"`).
    pub fn network(&self) -> Option<gep_sim::network::Network> {
        let spec = self.exp.neural.as_ref()?;
        spec.network_of(&self.best.chromosome).ok()
    }

    /// The expressed chromosome.
    pub fn phenotype(&self) -> Phenotype {
        let genome = &self.exp.genome;
        Phenotype::express(genome, &LinkerPrograms::new(genome), &self.best.chromosome)
    }

    /// The team's members expressed, member i first at i (one, `best`, unless co-evolved).
    pub fn team(&self) -> Vec<Phenotype> {
        if self.members.is_empty() {
            return vec![self.phenotype()];
        }
        let genome = &self.exp.genome;
        let linkers = LinkerPrograms::new(genome);
        (self.members.iter())
            .map(|c| Phenotype::express(genome, &linkers, c))
            .collect()
    }
}
