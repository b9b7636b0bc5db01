//! One neural run into a run file: each generation's record (the best network as its
//! weights), then the optimiser's state as the final population, the best network's replay
//! and the run's summary, as a GEP run writes them; a run resumes from that state.

use anyhow::anyhow;
use gep_core::rng::{Purpose, stream};
use gep_core::{GenerationRecord, Problem};
use gep_runfile::topics::{RunTopic, run_prefix};
use gep_runfile::{PopulationMessage, RunData, Sink, SummaryMessage, Time};
use gep_sim::continuous::NoiseKey;
use gep_sim::network::{Controller, Network};
use rayon::prelude::*;

use super::cma_es::CmaEs;
use super::openai_es::OpenAiEs;
use super::{NeuralSpec, OptimiserKind, decode, encode, fitness};
use crate::experiment::Experiment;
use crate::output;
use crate::run_end::{Observer, RunEnd, write_summary};
use crate::signals::Stop;
use crate::simulate::REPLAY_GAP;
use crate::simulate::{replay_controllers, write_scene};

/// The search of a run: one of the optimisers.
pub enum Search {
    /// OpenAI-ES.
    OpenaiEs(OpenAiEs),
    /// CMA-ES.
    CmaEs(CmaEs),
}

impl Search {
    /// The search of `spec` for the run seeded `seed`: its centre (mean) the Xavier
    /// initialisation drawn from `stream(seed, 0, 0, Init)`.
    pub fn new(spec: &NeuralSpec, seed: u64) -> Self {
        let start = super::xavier(spec, &mut stream(seed, 0, 0, Purpose::Init));
        match spec.optimiser {
            OptimiserKind::OpenaiEs => Search::OpenaiEs(OpenAiEs::new(
                start,
                spec.sigma,
                spec.step_size,
                spec.weight_decay,
                spec.population / 2,
            )),
            OptimiserKind::CmaEs => Search::CmaEs(CmaEs::new(start, spec.sigma, spec.population)),
        }
    }

    /// The candidates of `generation`.
    pub fn ask(&mut self, seed: u64, generation: u64) -> Vec<Vec<f64>> {
        match self {
            Search::OpenaiEs(s) => s.ask(seed, generation),
            Search::CmaEs(s) => s.ask(seed, generation),
        }
    }

    /// The update by the candidates' fitness.
    pub fn tell(&mut self, fitness: &[f64]) {
        match self {
            Search::OpenaiEs(s) => s.tell(fitness),
            Search::CmaEs(s) => s.tell(fitness),
        }
    }

    /// The state to resume from.
    pub fn state(&self) -> Vec<Vec<f64>> {
        match self {
            Search::OpenaiEs(s) => s.state(),
            Search::CmaEs(s) => s.state(),
        }
    }

    /// Restores [`Search::state`].
    pub fn restore(&mut self, state: &[Vec<f64>]) -> Option<()> {
        match self {
            Search::OpenaiEs(s) => s.restore(state),
            Search::CmaEs(s) => s.restore(state),
        }
    }
}

/// The fitness of each candidate of generation `generation` of the run seeded `seed`, in
/// order (on the threads of the current pool: the values do not depend on how many), and
/// how many episodes that took: in a grid room a network is its moves on the masks the room
/// shows (no noise), so candidates of the same moves are scored once, as GEP's programs of
/// one moves key are.
pub fn evaluate(
    exp: &Experiment,
    spec: &NeuralSpec,
    candidates: &[Vec<f64>],
    (seed, generation): (u64, u64),
) -> anyhow::Result<(Vec<f64>, u64)> {
    let key = NoiseKey { seed, generation };
    let nets = (candidates.par_iter())
        .map(|w| spec.network(w.clone()))
        .collect::<anyhow::Result<Vec<Network>>>()?;
    let crate::experiment::Task::Grid(room) = &exp.task else {
        let f: Vec<f64> = nets
            .par_iter()
            .map(|n| fitness(&exp.task, n, key))
            .collect();
        return Ok((f, candidates.len() as u64));
    };
    let keys: Vec<Vec<u8>> = nets.par_iter().map(|n| room.network_key(n)).collect();
    // each behaviour (the moves on the masks the room shows) once, in candidate order
    let mut first: std::collections::HashMap<&[u8], usize> = Default::default();
    let mut unique: Vec<&[u8]> = Vec::new();
    let slot: Vec<usize> = (keys.iter())
        .map(|k| {
            *first.entry(k).or_insert_with(|| {
                unique.push(k);
                unique.len() - 1
            })
        })
        .collect();
    let scores: Vec<f64> = unique
        .par_iter()
        .map(|k| room.network_key_fitness(k))
        .collect();
    Ok((
        slot.iter().map(|&u| scores[u]).collect(),
        unique.len() as u64,
    ))
}

/// The description of a network in a generation record (its `best_expression`).
pub fn describe(spec: &NeuralSpec) -> String {
    format!(
        "network {} ({} weights, tanh hidden layer)",
        spec.topology(),
        spec.weights()
    )
}

/// Plays the episode of the best network `w` of run `k`'s generation `g` in the live view.
fn show_network(
    l: &crate::live::Live,
    (prefix, k): (&str, usize),
    (exp, spec): (&Experiment, &NeuralSpec),
    w: &[f64],
    (seed, g): (u64, usize),
) -> anyhow::Result<()> {
    let net = spec.network(w.to_vec())?;
    let key = NoiseKey {
        seed,
        generation: g as u64,
    };
    let at = format!("{prefix}{}", run_prefix(k));
    l.show_best(&at, &exp.task, Controller::Network(&net), key)
}

/// Evolves neural run `k` with its seed into `writer`, continuing `prior` if given.
pub fn evolve_one(
    exp: &Experiment,
    spec: &NeuralSpec,
    writer: &mut impl Sink,
    (k, seed): (usize, u64),
    (pb, stop): (&output::Progress, &Stop),
    prior: Option<&RunData>,
    (live, observe): (Option<(&crate::live::Live, &str)>, Option<Observer<'_>>),
) -> anyhow::Result<SummaryMessage> {
    let success = exp.task.success();
    let carries_best = !exp.task.varies_by_generation();
    let mut search = Search::new(spec, seed);
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut first_success = None;
    let mut next = 0;
    let mut last: Option<GenerationRecord> = None;
    let mut last_fitness: Vec<f64> = Vec::new();
    if let Some((run, pop)) = prior.and_then(|r| r.population.as_ref().map(|p| (r, p))) {
        // copy the recorded generations byte for byte, then go on from the recorded state
        for (_, m) in run.verbatim.iter().filter(|(g, _)| *g <= pop.generation) {
            writer.raw(&m.topic, &m.schema, m.log_time, m.data.clone())?;
        }
        for g in run
            .generations
            .iter()
            .take_while(|g| g.generation <= pop.generation)
        {
            if first_success.is_none() && g.best >= success {
                first_success = Some((g.generation, g.evaluations));
            }
            pb.skip(1);
        }
        writer.flush()?;
        let state: Option<Vec<Vec<f64>>> = pop.chromosomes.iter().map(decode).collect();
        state
            .and_then(|s| search.restore(&s))
            .ok_or_else(|| anyhow!("run {k}: the recorded population is no state of this config's {} optimiser of {} weights", match spec.optimiser { OptimiserKind::OpenaiEs => "OpenAI-ES", OptimiserKind::CmaEs => "CMA-ES" }, spec.weights()))?;
        let recorded = run.best.iter().rfind(|b| b.generation <= pop.generation);
        let record = run
            .generations
            .iter()
            .rfind(|g| g.generation <= pop.generation);
        if let (Some(b), Some(g)) = (recorded, record) {
            let weights = decode(&b.chromosome)
                .ok_or_else(|| anyhow!("run {k}: the recorded best is no network"))?;
            best = Some((g.best, weights.clone()));
            last = Some(record_of(
                spec,
                g.generation,
                (g.best, &weights),
                &pop.fitness,
                (g.evaluations, g.computed),
                g.successes,
            ));
        }
        last_fitness = pop.fitness.clone();
        next = pop.generation + 1;
    }
    // the live view plays the best network's episode again whenever the best improves
    let mut shown = f64::NEG_INFINITY;
    let tick = std::time::Instant::now();
    let mut evaluations = next as u64 * spec.population as u64;
    let mut computed = last.as_ref().map_or(0, |l| l.computed);
    for g in next..exp.engine.generations {
        if stop.requested()
            || last
                .as_ref()
                .is_some_and(|l| exp.engine.target.is_some_and(|t| l.best >= t))
        {
            break;
        }
        let candidates = search.ask(seed, g as u64);
        let (f, scored) = evaluate(exp, spec, &candidates, (seed, g as u64))?;
        evaluations += candidates.len() as u64;
        computed += scored;
        let (i, &top) = f
            .iter()
            .enumerate()
            .fold((0, &f[0]), |b, (i, v)| if *v > *b.1 { (i, v) } else { b });
        match &best {
            Some((b, _)) if carries_best && *b >= top => {}
            _ => best = Some((top, candidates[i].clone())),
        }
        let (b, w) = best.as_ref().expect("a best after a generation");
        let successes = f.iter().filter(|&&v| v >= success).count();
        let r = record_of(spec, g, (*b, w), &f, (evaluations, computed), successes);
        writer.generation(k, seed, &r)?;
        if let Some(o) = observe {
            o(k, &r);
        }
        if let Some((l, prefix)) = live
            && crate::live::improves(l, &mut shown, *b)
        {
            show_network(l, (prefix, k), (exp, spec), w, (seed, g))?;
        }
        if first_success.is_none() && r.best >= success {
            first_success = Some((r.generation, r.evaluations));
        }
        let rate = evaluations as f64 / tick.elapsed().as_secs_f64().max(1e-9);
        pb.generation(k, r.generation, r.best, rate);
        search.tell(&f);
        last_fitness = f;
        last = Some(r);
    }
    let last = last.ok_or_else(|| anyhow!("run {k} produced no generation"))?;
    let t = Time::from_secs(last.generation as f64);
    let state = search.state();
    writer.record(
        &RunTopic::Population.of(k),
        t.nanos(),
        &PopulationMessage {
            timestamp: t,
            run: k,
            generation: last.generation,
            chromosomes: state.iter().map(|s| encode(s)).collect(),
            sizes: vec![spec.weights(); last_fitness.len()],
            fitness: last_fitness,
        },
    )?;
    let net = spec.network(decode(&last.best_chromosome).expect("encoded above"))?;
    let key = NoiseKey {
        seed,
        generation: last.generation as u64,
    };
    let r = replay_controllers(&exp.task, &[Controller::Network(&net)], key);
    let start = exp.engine.generations as f64 + REPLAY_GAP;
    write_scene(writer, &run_prefix(k), &exp.task, &r, 1000, start)?;
    let tests = exp
        .tests
        .iter()
        .map(|t| (t.world_name(), fitness(t, &net, NoiseKey::default())))
        .collect();
    let end = RunEnd {
        first_success,
        tests,
        gene_use: r.gene_use.clone(),
        interrupted: stop.requested(),
    };
    write_summary(writer, (k, seed), &last, end)
}

/// The record of generation `g`: the best network (its fitness and weights) and the
/// statistics of the generation's samples `f`.
fn record_of(
    spec: &NeuralSpec,
    g: usize,
    (best, weights): (f64, &[f64]),
    f: &[f64],
    (evaluations, computed): (u64, u64),
    successes: usize,
) -> GenerationRecord {
    use gep_core::stats::{mean, median};
    let worst = f.iter().copied().fold(f64::INFINITY, f64::min);
    let best_index = f
        .iter()
        .enumerate()
        .fold(0, |b, (i, v)| if *v > f[b] { i } else { b });
    GenerationRecord {
        generation: g,
        best,
        mean: mean(f),
        median: median(f),
        worst: if f.is_empty() { best } else { worst },
        best_index,
        best_chromosome: encode(weights),
        best_karva: String::new(),
        best_expression: describe(spec),
        best_orf_lengths: Vec::new(),
        mean_size: spec.weights() as f64,
        terminal_roots: 0,
        evaluations,
        computed,
        successes,
        linker_usage: Vec::new(),
        linker_usage_successful: Vec::new(),
        mutation_effect: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;

    fn experiment(name: &str) -> Experiment {
        let configs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let text = std::fs::read_to_string(configs.join(format!("{name}.toml"))).unwrap();
        crate::resolve::resolve(&Config::parse(&text).unwrap(), &configs).unwrap()
    }

    /// Grid candidates of the same moves on the room's masks are scored once, each with the
    /// fitness it has alone.
    #[test]
    fn a_grid_generation_scores_each_move_table_once() {
        let exp = experiment("neural-grid");
        let spec = exp.neural.clone().unwrap();
        let mut search = Search::new(&spec, 7);
        let mut candidates = search.ask(7, 0);
        // the first sample twice more
        candidates.push(candidates[0].clone());
        candidates.push(candidates[0].clone());
        let (f, computed) = evaluate(&exp, &spec, &candidates, (7, 0)).unwrap();
        for (w, &v) in candidates.iter().zip(&f) {
            assert_eq!(
                v,
                fitness(
                    &exp.task,
                    &spec.network(w.clone()).unwrap(),
                    NoiseKey::default()
                )
            );
        }
        let crate::experiment::Task::Grid(room) = &exp.task else {
            panic!("a grid config")
        };
        let behaviours: std::collections::BTreeSet<Vec<u8>> = (candidates.iter())
            .map(|w| room.network_key(&spec.network(w.clone()).unwrap()))
            .collect();
        assert_eq!(computed, behaviours.len() as u64);
        assert!(computed <= candidates.len() as u64 - 2);
        // in a continuous world every candidate is an episode of its own
        let oa = experiment("neural-oa");
        let spec = oa.neural.clone().unwrap();
        let candidates = Search::new(&spec, 7).ask(7, 0);
        let (_, computed) = evaluate(&oa, &spec, &candidates, (7, 0)).unwrap();
        assert_eq!(computed, candidates.len() as u64);
    }
}
