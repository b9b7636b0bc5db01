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

use gep_core::{Chromosome, Symbol};
use gep_sim::continuous::NoiseKey;
use gep_sim::network::{self, Network};
use serde::{Deserialize, Serialize};

use crate::config::{ConfigError, bad};
use crate::experiment::Task;

/// Which optimiser evolves the weights.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OptimiserKind {
    /// OpenAI-ES (Salimans et al. 2017) as evorobotpy2's `openaies.py` runs it.
    #[default]
    OpenaiEs,
    /// CMA-ES (Hansen's (μ/μ_w, λ) with rank-one and rank-μ updates, pycma's defaults).
    CmaEs,
}

/// The `[neural]` section: the network and its optimiser. The evaluations of a generation
/// are `evolution.population` (OpenAI-ES: that many antithetic samples, half of them
/// mirrored; CMA-ES: λ), for `evolution.generations` generations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NeuralSection {
    /// Hidden tanh units. Default 50 (evorobotpy2's `nhiddens`).
    #[serde(default = "default_hidden")]
    pub hidden: usize,
    /// `openai-es` (default) or `cma-es`.
    #[serde(default)]
    pub optimiser: OptimiserKind,
    /// The spread of the samples: OpenAI-ES's `noiseStdDev` (default 0.02), CMA-ES's σ0
    /// (default 0.5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// OpenAI-ES: Adam's step size. Default 0.01 (evorobotpy2's `stepsize`).
    #[serde(default = "default_step_size")]
    pub step_size: f64,
    /// OpenAI-ES: weight decay (evorobotpy2's `wdecay = 1`: 0.005 × the centre added to the
    /// negated gradient). Default false (evorobotpy2's default 0).
    #[serde(default)]
    pub weight_decay: bool,
}

impl Default for NeuralSection {
    fn default() -> Self {
        NeuralSection {
            hidden: default_hidden(),
            optimiser: OptimiserKind::default(),
            sigma: None,
            step_size: default_step_size(),
            weight_decay: false,
        }
    }
}

fn default_hidden() -> usize {
    50
}

fn default_step_size() -> f64 {
    0.01
}

/// OpenAI-ES's default `noiseStdDev` (evorobotpy2).
pub const OPENAI_ES_SIGMA: f64 = 0.02;

/// CMA-ES's default σ0.
pub const CMA_ES_SIGMA: f64 = 0.5;

/// A resolved `[neural]` section: the topology the world fits and the optimiser's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct NeuralSpec {
    /// Inputs: the world's readings.
    pub inputs: usize,
    /// Hidden units.
    pub hidden: usize,
    /// Outputs: the world's commands.
    pub outputs: usize,
    /// The optimiser.
    pub optimiser: OptimiserKind,
    /// The spread of the samples (σ).
    pub sigma: f64,
    /// OpenAI-ES: Adam's step size.
    pub step_size: f64,
    /// OpenAI-ES: weight decay.
    pub weight_decay: bool,
    /// Evaluations per generation.
    pub population: usize,
}

impl NeuralSpec {
    /// Weights of the network.
    pub fn weights(&self) -> usize {
        network::weight_count(self.inputs, self.hidden, self.outputs)
    }

    /// The topology as `inputs-hidden-outputs`.
    pub fn topology(&self) -> String {
        format!("{}-{}-{}", self.inputs, self.hidden, self.outputs)
    }

    /// The network of these weights.
    pub fn network(&self, weights: Vec<f64>) -> anyhow::Result<Network> {
        Network::new(self.inputs, self.hidden, self.outputs, weights)
            .map_err(|e| anyhow::anyhow!("{e}"))
    }

    /// The network a recorded chromosome holds.
    pub fn network_of(&self, c: &Chromosome) -> anyhow::Result<Network> {
        let weights = decode(c).ok_or_else(|| {
            anyhow::anyhow!(
                "the recorded controller is no network's weights (its genes hold {} symbols); was it recorded by a GEP run?",
                c.symbols.len()
            )
        })?;
        self.network(weights)
    }
}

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

/// The chromosome that records `values` (weights or an optimiser's state).
pub fn encode(values: &[f64]) -> Chromosome {
    let symbols = values
        .iter()
        .flat_map(|v| {
            let b = v.to_bits();
            (0..4).map(move |i| Symbol((b >> (16 * i)) as u16))
        })
        .collect();
    Chromosome {
        symbols,
        linker: None,
        constants: values.to_vec(),
    }
}

/// The values a chromosome of [`encode`] records, exactly (None: it is not one).
pub fn decode(c: &Chromosome) -> Option<Vec<f64>> {
    if c.linker.is_some() || c.symbols.len() != 4 * c.constants.len() {
        return None;
    }
    let values: Vec<f64> = c
        .symbols
        .chunks(4)
        .map(|w| {
            f64::from_bits(
                w.iter()
                    .enumerate()
                    .fold(0u64, |b, (i, s)| b | (u64::from(s.0) << (16 * i))),
            )
        })
        .collect();
    // the readable copy says the same (to JSON's precision)
    let agree = values
        .iter()
        .zip(&c.constants)
        .all(|(a, b)| a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs()));
    agree.then_some(values)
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
    fn weights_are_recorded_bit_for_bit() {
        let values = [0.1, -1.0 / 3.0, 1e-300, f64::MIN_POSITIVE, 12345.678];
        let c = encode(&values);
        let json = serde_json::to_string(&c).unwrap();
        let back: Chromosome = serde_json::from_str(&json).unwrap();
        assert_eq!(decode(&back).unwrap(), values);
        // a GEP chromosome is none
        let gep = Chromosome {
            symbols: vec![Symbol(1), Symbol(2)],
            linker: None,
            constants: vec![],
        };
        assert!(decode(&gep).is_none());
    }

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
