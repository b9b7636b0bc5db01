//! A network's config and record: the `[neural]` section, the topology and optimiser it
//! resolves to ([`NeuralSpec`]), and the chromosome that records a network's weights (or an
//! optimiser's state) exactly.

use gep_core::{Chromosome, Symbol};
use gep_sim::network::{self, Network};
use serde::{Deserialize, Serialize};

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
}
