//! Cooperative co-evolution (Potter & De Jong 1994): one population per role of a team, each
//! an [`Engine`] of its own. An individual is scored in a team whose other roles are played by
//! partners from the other populations' previous generation: each one's best (Potter & De
//! Jong's choice) or a random member. Partners change every generation, so a role's problem
//! [varies by generation](Problem::varies_by_generation) and the cache serves equal programs
//! within a generation only. Every draw comes from the run's seed: a co-evolution is a pure
//! function of its configs and seed on any number of threads.

use std::sync::{Arc, RwLock};

use crate::chromosome::Chromosome;
use crate::engine::{Engine, EngineConfig};
use crate::error::GepError;
use crate::fitness::{EvalContext, Problem};
use crate::genome::Genome;
use crate::phenotype::{LinkerPrograms, Phenotype};
use crate::rng::{Purpose, derive_seed, stream};
use crate::stats::GenerationRecord;
use rand::RngExt;

/// A problem scored by teams: `team[r]` plays role r.
pub trait TeamProblem: Sync + Send {
    /// The team's fitness (higher is better).
    fn evaluate_team(&self, team: &[&Phenotype], ctx: &mut EvalContext) -> f64;

    /// A key of a member's behaviour: members with equal keys must give every team the same
    /// fitness (as [`Problem::behaviour_key`]); the default, `None`, caches by code alone.
    fn behaviour_key(&self, _member: &Phenotype) -> Option<Vec<u64>> {
        None
    }
}

/// Which partners an individual is scored with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PartnerChoice {
    /// The best of each other role's previous generation.
    #[default]
    Best,
    /// A random individual of each other role's previous generation.
    Random,
}

/// One role's problem: its individual in the team of the current partners.
pub struct RoleProblem<T: TeamProblem> {
    problem: Arc<T>,
    role: usize,
    partners: Arc<RwLock<Vec<Phenotype>>>,
}

impl<T: TeamProblem> Problem for RoleProblem<T> {
    fn evaluate(&self, p: &Phenotype, ctx: &mut EvalContext) -> f64 {
        let partners = self.partners.read().unwrap_or_else(|e| e.into_inner());
        let team: Vec<&Phenotype> = (0..partners.len())
            .map(|r| if r == self.role { p } else { &partners[r] })
            .collect();
        self.problem.evaluate_team(&team, ctx)
    }

    fn varies_by_generation(&self) -> bool {
        true
    }

    fn behaviour_key(&self, p: &Phenotype) -> Option<Vec<u64>> {
        self.problem.behaviour_key(p)
    }
}

/// Where a co-evolution goes on from (a resumed run): each role's population at
/// `generation` and the partners that generation was scored with.
#[derive(Clone, Debug)]
pub struct Resume {
    /// The generation the populations are of.
    pub generation: usize,
    /// Each role's population at it.
    pub populations: Vec<Vec<Chromosome>>,
    /// The partner of each role it was scored with.
    pub partners: Vec<Chromosome>,
}

/// The engines of a cooperative co-evolution, stepped together one generation at a time.
///
/// ```
/// use gep_core::*;
/// use gep_core::coevolution::{Coevolution, PartnerChoice, TeamProblem};
/// /// Two roles whose programs' sizes should add up to 8.
/// struct Sum;
/// impl TeamProblem for Sum {
///     fn evaluate_team(&self, team: &[&Phenotype], _: &mut EvalContext) -> f64 {
///         let total: usize = team.iter().map(|p| p.size()).sum();
///         -(total as f64 - 8.0).abs()
///     }
/// }
/// let a = Alphabet::builder()
///     .function("+", 2)
///     .terminal("x", TerminalKind::Input)
///     .build()?;
/// let genome = Genome::new(a, 3, 1, Linking::Independent)?;
/// let config = EngineConfig { population: 20, generations: 10, ..EngineConfig::default() };
/// let mut co = Coevolution::new(vec![genome.clone(), genome], Sum, config, 7, PartnerChoice::Best)?;
/// let mut last = Vec::new();
/// while let Some(records) = co.step() {
///     last = records;
/// }
/// assert_eq!(last.len(), 2, "one record per role");
/// assert_eq!(last[0].generation, 9);
/// assert_eq!(last[0].best, 0.0, "sizes 1 + 7 or 3 + 5 or ... reach 8");
/// # Ok::<(), gep_core::GepError>(())
/// ```
pub struct Coevolution<T: TeamProblem> {
    engines: Vec<Engine<RoleProblem<T>>>,
    genomes: Vec<(Genome, LinkerPrograms)>,
    partners: Arc<RwLock<Vec<Phenotype>>>,
    choice: PartnerChoice,
    seed: u64,
    generation: usize,
    last: Option<Vec<GenerationRecord>>,
    /// The partners of the next step, when they are given (a resumed run's).
    given: Option<Vec<Chromosome>>,
    /// The partners of the last step, one per role.
    chosen: Vec<Chromosome>,
}

impl<T: TeamProblem> Coevolution<T> {
    /// One population per genome of `genomes` (role r evolves `genomes[r]`), each of
    /// `config`, seeded from (`seed`, r), its individuals scored with partners of `choice`.
    pub fn new(
        genomes: Vec<Genome>,
        problem: T,
        config: EngineConfig,
        seed: u64,
        choice: PartnerChoice,
    ) -> Result<Self, GepError> {
        Self::build(genomes, problem, config, seed, choice, None)
    }

    /// As [`Coevolution::new`], going on from `from`: the first step scores the recorded
    /// populations again with their recorded partners, and the steps after it are those the
    /// run would have made had it not stopped.
    pub fn resumed(
        genomes: Vec<Genome>,
        problem: T,
        config: EngineConfig,
        seed: u64,
        choice: PartnerChoice,
        from: Resume,
    ) -> Result<Self, GepError> {
        if from.populations.len() != genomes.len() || from.partners.len() != genomes.len() {
            return Err(GepError::Parameter {
                key: "roles",
                reason: format!(
                    "{} roles, and the run to resume holds {} populations and {} partners",
                    genomes.len(),
                    from.populations.len(),
                    from.partners.len()
                ),
            });
        }
        for (c, g) in from.partners.iter().zip(&genomes) {
            c.validate(g)?;
        }
        Self::build(genomes, problem, config, seed, choice, Some(from))
    }

    fn build(
        genomes: Vec<Genome>,
        problem: T,
        config: EngineConfig,
        seed: u64,
        choice: PartnerChoice,
        from: Option<Resume>,
    ) -> Result<Self, GepError> {
        if genomes.is_empty() {
            return Err(GepError::Parameter {
                key: "roles",
                reason: "a team needs at least one role".into(),
            });
        }
        let problem = Arc::new(problem);
        let partners = Arc::new(RwLock::new(Vec::new()));
        let mut engines = Vec::new();
        for (role, g) in genomes.iter().enumerate() {
            let role_problem = RoleProblem {
                problem: problem.clone(),
                role,
                partners: partners.clone(),
            };
            let mut b = Engine::builder(
                g.clone(),
                role_problem,
                config.clone(),
                role_seed(seed, role),
            );
            if let Some(f) = &from {
                b = b.resume_from(f.generation, f.populations[role].clone());
            }
            engines.push(b.build()?);
        }
        let genomes: Vec<(Genome, LinkerPrograms)> = genomes
            .into_iter()
            .map(|g| {
                let l = LinkerPrograms::new(&g);
                (g, l)
            })
            .collect();
        let given = from.as_ref().map(|f| f.partners.clone());
        Ok(Coevolution {
            engines,
            genomes,
            partners,
            choice,
            seed,
            generation: from.map_or(0, |f| f.generation),
            last: None,
            given,
            chosen: Vec::new(),
        })
    }

    /// The engine of role `r`.
    pub fn engine(&self, r: usize) -> &Engine<RoleProblem<T>> {
        &self.engines[r]
    }

    /// The engine of role `r`, to change (e.g. its count of computed evaluations).
    pub fn engine_mut(&mut self, r: usize) -> &mut Engine<RoleProblem<T>> {
        &mut self.engines[r]
    }

    /// The shared problem every role is scored by.
    pub fn problem(&self) -> &T {
        &self.engines[0].problem().problem
    }

    /// The roles.
    pub fn roles(&self) -> usize {
        self.engines.len()
    }

    /// The partners the last generation was scored with, one per role.
    pub fn partners(&self) -> &[Chromosome] {
        &self.chosen
    }

    /// Chooses this generation's partners (from each role's previous generation, or its
    /// first individual before any), then evaluates every role's next generation; one record
    /// per role, `None` once the runs are over.
    pub fn step(&mut self) -> Option<Vec<GenerationRecord>> {
        if self.engines.iter().any(Engine::is_finished) {
            return None;
        }
        self.chosen = match self.given.take() {
            Some(given) => given,
            None => (0..self.roles()).map(|r| self.partner(r)).collect(),
        };
        let expressed = (self.genomes.iter().zip(&self.chosen))
            .map(|((g, l), c)| Phenotype::express(g, l, c))
            .collect();
        *self.partners.write().unwrap_or_else(|e| e.into_inner()) = expressed;
        let records: Option<Vec<GenerationRecord>> =
            self.engines.iter_mut().map(Engine::step).collect();
        self.generation += 1;
        self.last.clone_from(&records);
        records
    }

    /// Role `r`'s partner for the next generation.
    fn partner(&self, r: usize) -> Chromosome {
        let e = &self.engines[r];
        match (&self.last, self.choice) {
            (None, _) => e.population()[0].clone(),
            (Some(records), PartnerChoice::Best) => records[r].best_chromosome.clone(),
            (Some(_), PartnerChoice::Random) => {
                let pop = e.population();
                let mut rng = stream(
                    self.seed,
                    self.generation as u64,
                    r as u64,
                    Purpose::Partners,
                );
                pop[rng.random_range(0..pop.len())].clone()
            }
        }
    }
}

/// The seed of role `r`'s engine in a co-evolution seeded with `seed`.
pub fn role_seed(seed: u64, r: usize) -> u64 {
    derive_seed(seed, &[0xC0E0, r as u64])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alphabet::{Alphabet, TerminalKind};
    use crate::linking::Linking;

    /// Role 0 should be small and role 1 large: the team's score needs both.
    struct Apart;
    impl TeamProblem for Apart {
        fn evaluate_team(&self, team: &[&Phenotype], _: &mut EvalContext) -> f64 {
            team[1].size() as f64 - team[0].size() as f64
        }
    }

    fn genome() -> Genome {
        let a = Alphabet::builder()
            .function("+", 2)
            .terminal("x", TerminalKind::Input)
            .build()
            .unwrap();
        Genome::new(a, 4, 1, Linking::Independent).unwrap()
    }

    fn run(choice: PartnerChoice, seed: u64) -> Vec<Vec<(f64, String)>> {
        let config = EngineConfig {
            population: 20,
            generations: 15,
            ..EngineConfig::default()
        };
        let mut co =
            Coevolution::new(vec![genome(), genome()], Apart, config, seed, choice).unwrap();
        let mut out = Vec::new();
        while let Some(r) = co.step() {
            out.push(r.into_iter().map(|r| (r.best, r.best_karva)).collect());
        }
        out
    }

    #[test]
    fn the_roles_specialise_and_a_run_is_a_function_of_its_seed() {
        let a = run(PartnerChoice::Best, 3);
        assert_eq!(a, run(PartnerChoice::Best, 3));
        assert_ne!(a, run(PartnerChoice::Best, 4));
        // 9 nodes at most (head 4): role 1 grows to 9, role 0 shrinks to 1
        let last = a.last().unwrap();
        assert_eq!(last[0].0, 8.0, "{last:?}");
        assert_eq!(last[1].0, 8.0, "{last:?}");
        let random = run(PartnerChoice::Random, 3);
        assert_eq!(random, run(PartnerChoice::Random, 3));
        assert_ne!(random, a, "random partners are other draws");
    }

    #[test]
    fn a_resumed_coevolution_goes_on_as_the_whole_run() {
        let config = EngineConfig {
            population: 20,
            generations: 12,
            ..EngineConfig::default()
        };
        for choice in [PartnerChoice::Best, PartnerChoice::Random] {
            let make = || {
                Coevolution::new(vec![genome(), genome()], Apart, config.clone(), 5, choice)
                    .unwrap()
            };
            let karva = |r: Vec<GenerationRecord>| -> Vec<String> {
                r.into_iter().map(|r| r.best_karva).collect()
            };
            let mut whole = make();
            let all: Vec<Vec<String>> = std::iter::from_fn(|| whole.step().map(karva)).collect();
            let mut first = make();
            for _ in 0..=5 {
                first.step();
            }
            let from = Resume {
                generation: 5,
                populations: (0..2)
                    .map(|r| first.engine(r).population().to_vec())
                    .collect(),
                partners: first.partners().to_vec(),
            };
            let mut resumed = Coevolution::resumed(
                vec![genome(), genome()],
                Apart,
                config.clone(),
                5,
                choice,
                from,
            )
            .unwrap();
            let rest: Vec<Vec<String>> = std::iter::from_fn(|| resumed.step().map(karva)).collect();
            assert_eq!(rest, all[5..], "{choice:?}");
        }
        // partners that do not fit the genomes (a damaged file) are refused, not expressed
        let mut first = Coevolution::new(
            vec![genome(), genome()],
            Apart,
            config.clone(),
            5,
            PartnerChoice::Best,
        )
        .unwrap();
        first.step();
        let a = Alphabet::builder()
            .function("+", 2)
            .terminal("x", TerminalKind::Input)
            .build()
            .unwrap();
        let other = Genome::new(a, 2, 1, Linking::Independent).unwrap();
        let short = Chromosome::random(
            &other,
            &mut <crate::rng::Prng as rand::SeedableRng>::seed_from_u64(1),
        );
        let from = Resume {
            generation: 0,
            populations: (0..2)
                .map(|r| first.engine(r).population().to_vec())
                .collect(),
            partners: vec![short.clone(), short],
        };
        let refused = Coevolution::resumed(
            vec![genome(), genome()],
            Apart,
            config,
            5,
            PartnerChoice::Best,
            from,
        );
        assert!(refused.is_err());
    }
}
