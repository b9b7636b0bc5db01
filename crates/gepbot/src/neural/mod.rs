//! The neuroevolution baseline (`algorithm.kind = "neural"`, beyond the study): a network of
//! one hidden tanh layer between the readings a GEP controller reads and the world's
//! commands (gep-sim's [`Network`]), its weights evolved by OpenAI-ES as evorobotpy2 runs it
//! or by CMA-ES. Every draw comes from the run's seed streams, so a run is a pure function of
//! config and seed on any number of threads; runs write the run file GEP runs write.
//!
//! A network is recorded as a chromosome without a gene: `constants` are its weights (to
//! read), `symbols` the same weights' exact bits, four 16-bit words each (what is read
//! back: JSON's decimal text need not give back every last bit).

pub mod cma_es;
pub mod openai_es;
pub mod run;
pub mod spec;

use gep_sim::continuous::NoiseKey;
use gep_sim::network::Network;

pub use spec::{
    CMA_ES_SIGMA, NeuralSection, NeuralSpec, OPENAI_ES_SIGMA, OptimiserKind, decode, encode,
};

use crate::config::{ConfigError, bad};
use crate::experiment::Task;

/// The most weights a network may have (a network of 2^20 weights evaluates for minutes per
/// step of a population, and CMA-ES's covariance of it would take 8 TiB).
pub const MAX_WEIGHTS: usize = 100_000;

/// The most weights CMA-ES adapts a full covariance of (n² f64s: 2 GiB at 16 384).
pub const MAX_CMA_WEIGHTS: usize = 5_000;

/// Resolves `[neural]` for a world whose networks read `inputs` and command `outputs`.
pub fn resolve(
    section: Option<&NeuralSection>,
    inputs: usize,
    outputs: usize,
    population: usize,
) -> Result<NeuralSpec, ConfigError> {
    let s = section.cloned().unwrap_or_default();
    let sigma = s.sigma.unwrap_or(match s.optimiser {
        OptimiserKind::OpenaiEs => OPENAI_ES_SIGMA,
        OptimiserKind::CmaEs => CMA_ES_SIGMA,
    });
    let spec = NeuralSpec {
        inputs,
        hidden: s.hidden,
        outputs,
        optimiser: s.optimiser,
        sigma,
        step_size: s.step_size,
        weight_decay: s.weight_decay,
        population,
    };
    let n = spec.weights();
    if n > MAX_WEIGHTS {
        return Err(bad(
            "neural.hidden",
            format!(
                "{} hidden units make a {} network of {n} weights, more than {MAX_WEIGHTS}; give fewer hidden units (evorobotpy2 uses 5 to 50)",
                s.hidden,
                spec.topology()
            ),
        ));
    }
    if s.optimiser == OptimiserKind::CmaEs && n > MAX_CMA_WEIGHTS {
        return Err(bad(
            "neural.hidden",
            format!(
                "CMA-ES adapts a covariance of every pair of weights: the {} network's {n} weights are more than {MAX_CMA_WEIGHTS}; give fewer hidden units or optimiser = \"openai-es\"",
                spec.topology()
            ),
        ));
    }
    match s.optimiser {
        OptimiserKind::OpenaiEs if population < 2 || population % 2 == 1 => Err(bad(
            "evolution.population",
            format!(
                "OpenAI-ES evaluates mirrored pairs of samples, and {population} is not an even number of at least 2: give one (evorobotpy2: 40, twice its sampleSize of 20)"
            ),
        )),
        OptimiserKind::CmaEs if population < 2 => Err(bad(
            "evolution.population",
            format!("CMA-ES needs λ of at least 2 samples a generation, not {population}"),
        )),
        _ => Ok(spec),
    }
}

/// The fitness of `net` in `task` under the noise of `key` (grid rooms have none).
pub fn fitness(task: &Task, net: &Network, key: NoiseKey) -> f64 {
    match task {
        Task::Grid(t) => t.network_fitness(net),
        Task::Continuous(t) => t.network_fitness_under(net, key),
    }
}

/// The inputs and outputs a network of `task` has.
pub fn io_of(task: &Task) -> (usize, usize) {
    match task {
        Task::Grid(_) => (
            gep_sim::grid::NETWORK_INPUTS,
            gep_sim::grid::NETWORK_OUTPUTS,
        ),
        Task::Continuous(t) => (t.network_inputs(), t.network_outputs()),
    }
}

/// The names of a network's inputs and outputs in `task`, in order.
pub fn io_names(task: &Task) -> (Vec<String>, Vec<String>) {
    match task {
        Task::Grid(_) => (
            gep_sim::grid::SENSORS
                .iter()
                .map(|s| s.to_string())
                .collect(),
            gep_sim::grid::ACTIONS
                .iter()
                .map(|s| s.to_string())
                .collect(),
        ),
        Task::Continuous(t) => {
            let outputs = match t.network_outputs() {
                2 => vec!["left".to_string(), "right".to_string()],
                _ => gep_sim::continuous::SENSOR_NAMES
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
            };
            (t.network_input_names(), outputs)
        }
    }
}

/// evorobotpy2's Xavier initialisation of a network's weights: biases 0, each weight of a
/// layer normal with deviation √(2 / (fan-in + fan-out)), drawn from `rng`.
pub fn xavier(spec: &NeuralSpec, rng: &mut gep_core::Prng) -> Vec<f64> {
    use rand_distr::{Distribution, StandardNormal};
    let (ni, nh, no) = (spec.inputs, spec.hidden, spec.outputs);
    // biases stay 0; the weights are drawn in the layout's order
    let mut w = vec![0.0; spec.weights()];
    let first = (2.0 / (ni + nh) as f64).sqrt();
    for j in 0..nh {
        for x in &mut w[j * (ni + 1) + 1..(j + 1) * (ni + 1)] {
            let z: f64 = StandardNormal.sample(rng);
            *x = first * z;
        }
    }
    let base = nh * (ni + 1);
    let second = (2.0 / (nh + no) as f64).sqrt();
    for k in 0..no {
        for x in &mut w[base + k * (nh + 1) + 1..base + (k + 1) * (nh + 1)] {
            let z: f64 = StandardNormal.sample(rng);
            *x = second * z;
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_topologies_and_populations_name_their_key() {
        let big = NeuralSection {
            hidden: 1_000_000,
            ..Default::default()
        };
        let e = resolve(Some(&big), 8, 8, 40).unwrap_err();
        assert_eq!(e.key, "neural.hidden");
        let cma = NeuralSection {
            hidden: 1000,
            optimiser: OptimiserKind::CmaEs,
            ..Default::default()
        };
        assert_eq!(
            resolve(Some(&cma), 8, 8, 40).unwrap_err().key,
            "neural.hidden"
        );
        let e = resolve(None, 8, 8, 41).unwrap_err();
        assert_eq!(e.key, "evolution.population");
        let s = resolve(None, 8, 8, 40).unwrap();
        assert_eq!((s.hidden, s.sigma, s.step_size), (50, 0.02, 0.01));
        assert_eq!(s.weights(), 50 * 9 + 8 * 51);
    }
}
