//! A fixed-topology network controller (the neuroevolution baseline, beyond the study): one
//! hidden layer of tanh units between a world's readings and its commands, its weights one
//! flat vector. The worlds drive it through the same episode code as a GEP phenotype
//! ([`Controller`]).
//!
//! Layout of the weights: for each hidden unit j in turn, its bias then its weight from each
//! input; then for each output k in turn, its bias then its weight from each hidden unit. The
//! arithmetic is f64 throughout, so an export in C, Rust or Python computes the same values.

use gep_core::Phenotype;

use crate::error::SimError;

/// The most hidden units a network may have.
pub const MAX_HIDDEN: usize = 4096;

/// A network: inputs → `hidden` tanh units → outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Network {
    inputs: usize,
    hidden: usize,
    outputs: usize,
    weights: Vec<f64>,
}

/// The weights of a network of this topology.
pub fn weight_count(inputs: usize, hidden: usize, outputs: usize) -> usize {
    hidden * (inputs + 1) + outputs * (hidden + 1)
}

impl Network {
    /// A network of the topology with these weights (as many as [`weight_count`] says).
    pub fn new(
        inputs: usize,
        hidden: usize,
        outputs: usize,
        weights: Vec<f64>,
    ) -> Result<Self, SimError> {
        let want = weight_count(inputs, hidden, outputs);
        if weights.len() != want {
            return Err(SimError::Setting {
                key: "neural",
                reason: format!(
                    "{} weights given; a network of {inputs} inputs, {hidden} hidden units and {outputs} outputs has {want}",
                    weights.len()
                ),
            });
        }
        if hidden == 0 || hidden > MAX_HIDDEN || inputs == 0 || outputs == 0 {
            return Err(SimError::Setting {
                key: "neural.hidden",
                reason: format!(
                    "{inputs}-{hidden}-{outputs}: give 1 to {MAX_HIDDEN} hidden units between at least one input and one output"
                ),
            });
        }
        Ok(Network {
            inputs,
            hidden,
            outputs,
            weights,
        })
    }

    /// Inputs it reads.
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// Hidden units.
    pub fn hidden(&self) -> usize {
        self.hidden
    }

    /// Outputs it computes.
    pub fn outputs(&self) -> usize {
        self.outputs
    }

    /// Its weights, in the layout of the module's documentation.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// The outputs' activations before their tanh, for `input`; `hidden` is scratch of at
    /// least [`Network::hidden`] values.
    #[inline]
    pub fn forward(&self, input: &[f64], hidden: &mut [f64], out: &mut [f64]) {
        let (ni, nh) = (self.inputs, self.hidden);
        let w = &self.weights;
        for (j, h) in hidden[..nh].iter_mut().enumerate() {
            let row = &w[j * (ni + 1)..(j + 1) * (ni + 1)];
            let mut s = row[0];
            for (x, wx) in input[..ni].iter().zip(&row[1..]) {
                s += wx * x;
            }
            *h = s.tanh();
        }
        let base = nh * (ni + 1);
        for (k, o) in out[..self.outputs].iter_mut().enumerate() {
            let row = &w[base + k * (nh + 1)..base + (k + 1) * (nh + 1)];
            let mut s = row[0];
            for (h, wh) in hidden[..nh].iter().zip(&row[1..]) {
                s += wh * h;
            }
            *o = s;
        }
    }

    /// The output with the largest activation (the first of equals).
    #[inline]
    pub fn choose(&self, input: &[f64], hidden: &mut [f64], out: &mut [f64]) -> usize {
        self.forward(input, hidden, out);
        argmax(&out[..self.outputs])
    }
}

/// The index of the largest value (the first of equals).
#[inline]
pub fn argmax(values: &[f64]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate().skip(1) {
        if v > values[best] {
            best = i;
        }
    }
    best
}

/// What drives a robot: a GEP phenotype, or a network.
#[derive(Clone, Copy, Debug)]
pub enum Controller<'a> {
    /// A GEP (or tree GP) program.
    Program(&'a Phenotype),
    /// A fixed-topology network.
    Network(&'a Network),
}

impl Controller<'_> {
    /// The genes whose use an episode counts (a network: one).
    pub fn genes(&self) -> usize {
        match self {
            Controller::Program(p) => p.genes(),
            Controller::Network(_) => 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_network_computes_its_layers_in_the_documented_layout() {
        // 2 inputs, 1 hidden unit, 2 outputs: h = tanh(0.5 + 1·x0 − 1·x1); o_k = b_k + w_k·h
        let net = Network::new(2, 1, 2, vec![0.5, 1.0, -1.0, 0.1, 2.0, -0.2, -3.0]).unwrap();
        let (mut h, mut o) = ([0.0], [0.0; 2]);
        net.forward(&[0.25, 1.0], &mut h, &mut o);
        let hh = (0.5f64 + 0.25 - 1.0).tanh();
        assert_eq!(h[0], hh);
        assert_eq!(o, [0.1 + 2.0 * hh, -0.2 - 3.0 * hh]);
        assert_eq!(net.choose(&[0.25, 1.0], &mut h, &mut o), 1, "h < 0");
        assert_eq!(argmax(&[1.0, 3.0, 3.0]), 1);
    }

    #[test]
    fn a_network_of_the_wrong_size_is_refused() {
        assert_eq!(weight_count(8, 10, 8), 10 * 9 + 8 * 11);
        let e = Network::new(2, 1, 2, vec![0.0; 6]).unwrap_err().to_string();
        assert!(e.contains("6 weights given") && e.contains("has 7"), "{e}");
        assert!(Network::new(2, 0, 2, vec![0.0; 6]).is_err());
    }
}
