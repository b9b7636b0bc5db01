//! The records of a run file, one typed message per topic, used by the writer and the
//! reader alike.

use gep_core::{Chromosome, GenerationRecord};
use serde::{Deserialize, Serialize};

use crate::topics::schema;

/// A message of a run file: its schema and how it is encoded.
pub trait Record: Serialize {
    /// The schema name its channel declares.
    const SCHEMA: &'static str;

    /// The message's JSON bytes.
    fn encode(&self) -> serde_json::Result<Vec<u8>> {
        serde_json::to_vec(self)
    }
}

/// A Foxglove timestamp.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: u32,
    /// Nanoseconds.
    pub nsec: u32,
}

impl Time {
    /// From seconds.
    pub fn from_secs(t: f64) -> Self {
        let sec = t.max(0.0).floor();
        Time {
            sec: sec as u32,
            nsec: ((t - sec) * 1e9).round().min(999_999_999.0) as u32,
        }
    }

    /// In nanoseconds.
    pub fn nanos(&self) -> u64 {
        self.sec as u64 * 1_000_000_000 + self.nsec as u64
    }
}

/// `/gepbot/config`: the resolved config and provenance.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ConfigMessage {
    /// Log time.
    pub timestamp: Time,
    /// The resolved config as TOML.
    pub config: String,
    /// The experiment's name.
    pub name: String,
    /// gepbot's version.
    pub version: String,
    /// The run seeds, by run index.
    pub seeds: Vec<(usize, u64)>,
    /// Wall-clock start (seconds since the Unix epoch).
    pub started_unix: u64,
}

/// `/run<k>/evolution`: one generation's statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GenerationMessage {
    /// Log time (the generation number, in seconds).
    pub timestamp: Time,
    /// Run index.
    pub run: usize,
    /// The run's seed.
    pub seed: u64,
    /// Generation (0: the initial population).
    pub generation: usize,
    /// Best fitness.
    pub best: f64,
    /// Mean fitness.
    pub mean: f64,
    /// Median fitness.
    pub median: f64,
    /// Worst fitness.
    pub worst: f64,
    /// Evaluations as the study counts them (population × generations so far).
    pub evaluations: u64,
    /// Evaluations actually computed (cache misses).
    pub computed: u64,
    /// Mean phenotype size.
    pub mean_size: f64,
    /// Individuals with a one-node gene.
    pub terminal_roots: usize,
    /// Individuals reaching the success predicate.
    pub successes: usize,
    /// ORF lengths of the best individual's genes.
    pub best_orf_lengths: Vec<usize>,
    /// Individuals per linking symbol (mgGEP-LE).
    pub linker_usage: Vec<usize>,
    /// Successful individuals per linking symbol.
    pub linker_usage_successful: Vec<usize>,
    /// Mutation effect: positive, neutral, negative counts and the mean effect.
    pub mutation_effect: Option<EffectMessage>,
}

/// Mutation effect counts of one generation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EffectMessage {
    /// Mutants that got better.
    pub positive: usize,
    /// Mutants that stayed the same.
    pub neutral: usize,
    /// Mutants that got worse.
    pub negative: usize,
    /// Mean of (after − before).
    pub mean_effect: f64,
}

/// `/run<k>/best`: the best chromosome of a generation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestMessage {
    /// Log time (the generation number, in seconds).
    pub timestamp: Time,
    /// Run index.
    pub run: usize,
    /// Generation.
    pub generation: usize,
    /// Its fitness.
    pub fitness: f64,
    /// Its genes in Karva notation.
    pub karva: String,
    /// Its expression.
    pub expression: String,
    /// The chromosome itself.
    pub chromosome: Chromosome,
}

/// `/run<k>/population`: the last generation, whole.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PopulationMessage {
    /// Log time.
    pub timestamp: Time,
    /// Run index.
    pub run: usize,
    /// Generation.
    pub generation: usize,
    /// Every chromosome (left empty when read for the tables only).
    pub chromosomes: Vec<Chromosome>,
    /// Their fitness.
    pub fitness: Vec<f64>,
    /// Their phenotype sizes (sum of ORF lengths).
    pub sizes: Vec<usize>,
}

/// A population message read without its chromosomes.
#[derive(Deserialize)]
pub(crate) struct PopulationSizes {
    timestamp: Time,
    run: usize,
    generation: usize,
    fitness: Vec<f64>,
    sizes: Vec<usize>,
}

impl From<PopulationSizes> for PopulationMessage {
    fn from(p: PopulationSizes) -> Self {
        PopulationMessage {
            timestamp: p.timestamp,
            run: p.run,
            generation: p.generation,
            chromosomes: Vec::new(),
            fitness: p.fitness,
            sizes: p.sizes,
        }
    }
}

/// `/run<k>/summary`: how a run ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SummaryMessage {
    /// Log time.
    pub timestamp: Time,
    /// Run index.
    pub run: usize,
    /// The run's seed.
    pub seed: u64,
    /// Best fitness reached.
    pub best: f64,
    /// Generations recorded.
    pub generations: usize,
    /// Evaluations (study's count).
    pub evaluations: u64,
    /// Evaluations computed.
    pub computed: u64,
    /// First generation whose best reached the success predicate.
    pub first_success: Option<usize>,
    /// Evaluations up to that generation (population × generations reached).
    pub evaluations_to_success: Option<u64>,
    /// Best controller's fitness in each test world.
    pub tests: Vec<(String, f64)>,
    /// Steps each gene of the best controller drove in its training world, over all starts
    /// (absent in files of earlier versions).
    #[serde(default)]
    pub gene_use: Vec<usize>,
    /// Whether Ctrl-C stopped the run early.
    pub interrupted: bool,
}

/// `/team<k>/partners`: the partners the roles of co-evolved team-run k were scored with in
/// one generation (the individual of role r in the team of the others' partners).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartnersMessage {
    /// Log time (the generation number, in seconds).
    pub timestamp: Time,
    /// Team-run index.
    pub team: usize,
    /// Generation.
    pub generation: usize,
    /// The run index each role is recorded under.
    pub roles: Vec<usize>,
    /// Each role's partner.
    pub chromosomes: Vec<Chromosome>,
}

/// `/team<k>/summary`: the team co-evolved team-run k ended with (each role's last best),
/// scored together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TeamMessage {
    /// Log time.
    pub timestamp: Time,
    /// Team-run index.
    pub team: usize,
    /// The team-run's seed (its roles' seeds derive from it).
    pub seed: u64,
    /// The run index each role is recorded under.
    pub roles: Vec<usize>,
    /// The last generation.
    pub generation: usize,
    /// Each role's controller.
    pub chromosomes: Vec<Chromosome>,
    /// Each role's controller in Karva notation.
    pub karva: Vec<String>,
    /// The team's fitness (under the team-run's noise at the last generation).
    pub fitness: f64,
    /// Each member's fitness (first trial).
    pub members: Vec<f64>,
    /// Food the team collected (first trial).
    pub food: usize,
    /// Whether Ctrl-C stopped the run early.
    pub interrupted: bool,
}

impl GenerationMessage {
    /// The statistics of generation record `r` of run `run` with seed `seed`.
    pub fn of(run: usize, seed: u64, r: &GenerationRecord) -> Self {
        GenerationMessage {
            timestamp: Time::from_secs(r.generation as f64),
            run,
            seed,
            generation: r.generation,
            best: r.best,
            mean: r.mean,
            median: r.median,
            worst: r.worst,
            evaluations: r.evaluations,
            computed: r.computed,
            mean_size: r.mean_size,
            terminal_roots: r.terminal_roots,
            successes: r.successes,
            best_orf_lengths: r.best_orf_lengths.clone(),
            linker_usage: r.linker_usage.clone(),
            linker_usage_successful: r.linker_usage_successful.clone(),
            mutation_effect: r.mutation_effect.map(|e| EffectMessage {
                positive: e.positive,
                neutral: e.neutral,
                negative: e.negative,
                mean_effect: e.mean_effect(),
            }),
        }
    }
}

impl BestMessage {
    /// The best chromosome of generation record `r` of run `run`.
    pub fn of(run: usize, r: &GenerationRecord) -> Self {
        BestMessage {
            timestamp: Time::from_secs(r.generation as f64),
            run,
            generation: r.generation,
            fitness: r.best,
            karva: r.best_karva.clone(),
            expression: r.best_expression.clone(),
            chromosome: r.best_chromosome.clone(),
        }
    }
}

impl Record for ConfigMessage {
    const SCHEMA: &'static str = schema::CONFIG;
}

impl Record for GenerationMessage {
    const SCHEMA: &'static str = schema::GENERATION;
}

impl Record for BestMessage {
    const SCHEMA: &'static str = schema::BEST;
}

impl Record for PopulationMessage {
    const SCHEMA: &'static str = schema::POPULATION;
}

impl Record for SummaryMessage {
    const SCHEMA: &'static str = schema::SUMMARY;
}

impl Record for PartnersMessage {
    const SCHEMA: &'static str = schema::PARTNERS;
}

impl Record for TeamMessage {
    const SCHEMA: &'static str = schema::TEAM;
}
