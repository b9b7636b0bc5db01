//! OpenAI-ES (Salimans et al. 2017) as evorobotpy2's `bin/openaies.py` runs it: each
//! generation draws `samples` Gaussian perturbations ε_b and evaluates the centre ± σ ε_b
//! (antithetic pairs, the + sample first); fitness becomes centred ranks in [−0.5, 0.5]
//! (ties ranked in sample order, as its `ascendent_sort`); the gradient is
//! Σ_b (u_{b+} − u_{b−}) ε_b / (2·samples), with weight decay optionally adding 0.005 × the
//! centre to its negation; Adam (β1 0.9, β2 0.999, ε 1e-8, bias-corrected step) moves the
//! centre. The draws come from the run's streams: sample b of generation g from
//! `stream(seed, g, b, Mutation)`.

use gep_core::rng::{Purpose, stream};
use rand_distr::{Distribution, StandardNormal};

/// Adam's β1.
const BETA1: f64 = 0.9;
/// Adam's β2.
const BETA2: f64 = 0.999;
/// Adam's ε.
const EPSILON: f64 = 1e-8;
/// evorobotpy2's weight decay coefficient (`wdecay = 1`).
pub const WEIGHT_DECAY: f64 = 0.005;

/// The state of an OpenAI-ES search.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenAiEs {
    /// The centre of the search distribution.
    pub center: Vec<f64>,
    /// Adam's first moment.
    pub m: Vec<f64>,
    /// Adam's second moment.
    pub v: Vec<f64>,
    /// Updates made so far (evorobotpy2's `cgen`).
    pub updates: u64,
    /// The samples' deviation (`noiseStdDev`).
    pub sigma: f64,
    /// Adam's step size (`stepsize`).
    pub step_size: f64,
    /// Whether weight decay is on (`wdecay = 1`).
    pub weight_decay: bool,
    /// Mirrored pairs a generation (`sampleSize`).
    pub samples: usize,
    /// The perturbations of the generation asked for last.
    eps: Vec<Vec<f64>>,
}

impl OpenAiEs {
    /// A search from `center`, `2 × samples` evaluations a generation.
    pub fn new(
        center: Vec<f64>,
        sigma: f64,
        step_size: f64,
        weight_decay: bool,
        samples: usize,
    ) -> Self {
        let n = center.len();
        OpenAiEs {
            center,
            m: vec![0.0; n],
            v: vec![0.0; n],
            updates: 0,
            sigma,
            step_size,
            weight_decay,
            samples,
            eps: Vec::new(),
        }
    }

    /// The candidates of generation `generation` of the run seeded `seed`: centre + σ ε_b,
    /// centre − σ ε_b for each b.
    pub fn ask(&mut self, seed: u64, generation: u64) -> Vec<Vec<f64>> {
        let n = self.center.len();
        self.eps = (0..self.samples)
            .map(|b| {
                let mut rng = stream(seed, generation, b as u64, Purpose::Mutation);
                (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
            })
            .collect();
        let mut out = Vec::with_capacity(2 * self.samples);
        for e in &self.eps {
            for sign in [1.0, -1.0] {
                out.push(
                    self.center
                        .iter()
                        .zip(e)
                        .map(|(c, x)| c + sign * x * self.sigma)
                        .collect(),
                );
            }
        }
        out
    }

    /// Moves the centre by the fitness (higher is better) of the candidates [`ask`]
    /// returned, in its order.
    ///
    /// [`ask`]: OpenAiEs::ask
    pub fn tell(&mut self, fitness: &[f64]) {
        let popsize = 2 * self.samples;
        let utilities = centred_ranks(fitness);
        let n = self.center.len();
        let mut g = vec![0.0; n];
        for (b, e) in self.eps.iter().enumerate() {
            let w = utilities[2 * b] - utilities[2 * b + 1];
            for (gi, x) in g.iter_mut().zip(e) {
                *gi += w * x;
            }
        }
        self.updates += 1;
        let t = self.updates as i32;
        let a = self.step_size * (1.0 - BETA2.powi(t)).sqrt() / (1.0 - BETA1.powi(t));
        for (i, gi) in g.iter().enumerate() {
            let gi = gi / popsize as f64;
            let global = if self.weight_decay {
                -gi + WEIGHT_DECAY * self.center[i]
            } else {
                -gi
            };
            self.m[i] = BETA1 * self.m[i] + (1.0 - BETA1) * global;
            self.v[i] = BETA2 * self.v[i] + (1.0 - BETA2) * (global * global);
            self.center[i] += -a * self.m[i] / (self.v[i].sqrt() + EPSILON);
        }
    }

    /// The state to resume from: centre, m, v, and the update count.
    pub fn state(&self) -> Vec<Vec<f64>> {
        vec![
            self.center.clone(),
            self.m.clone(),
            self.v.clone(),
            vec![self.updates as f64],
        ]
    }

    /// Restores [`OpenAiEs::state`] (None: it is not one of this many weights).
    pub fn restore(&mut self, state: &[Vec<f64>]) -> Option<()> {
        let n = self.center.len();
        let [c, m, v, u] = state else { return None };
        if c.len() != n || m.len() != n || v.len() != n || u.len() != 1 {
            return None;
        }
        (self.center, self.m, self.v) = (c.clone(), m.clone(), v.clone());
        self.updates = u[0] as u64;
        Some(())
    }
}

/// evorobotpy2's utilities: the rank of each fitness (ascending, ties in index order) over
/// n − 1, less 0.5.
pub fn centred_ranks(fitness: &[f64]) -> Vec<f64> {
    let n = fitness.len();
    let mut index: Vec<usize> = (0..n).collect();
    index.sort_by(|&a, &b| fitness[a].total_cmp(&fitness[b]));
    let mut u = vec![0.0; n];
    for (rank, &i) in index.iter().enumerate() {
        u[i] = rank as f64 / (n.max(2) - 1) as f64 - 0.5;
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_are_centred_and_ties_go_in_sample_order() {
        assert_eq!(
            centred_ranks(&[3.0, 1.0, 3.0, 2.0]),
            vec![2.0 / 3.0 - 0.5, -0.5, 0.5, 1.0 / 3.0 - 0.5]
        );
    }

    /// One update written out by hand: evorobotpy2's formulas.
    #[test]
    fn one_update_is_evorobotpy2s() {
        let mut es = OpenAiEs::new(vec![1.0, -1.0], 0.1, 0.01, true, 1);
        let c = es.ask(7, 0);
        assert_eq!(c.len(), 2);
        let eps = es.eps[0].clone();
        assert!((c[0][0] - (1.0 + 0.1 * eps[0])).abs() < 1e-15);
        assert!((c[1][1] - (-1.0 - 0.1 * eps[1])).abs() < 1e-15);
        // the + sample better: u = [0.5, -0.5], weight 1, g = eps / 2
        es.tell(&[2.0, 1.0]);
        for i in 0..2 {
            let center = [1.0, -1.0][i];
            let global = -eps[i] / 2.0 + 0.005 * center;
            let m = 0.1 * global;
            let v = 0.001 * global * global;
            let a = 0.01 * (1.0f64 - 0.999).sqrt() / (1.0 - 0.9);
            let want = center - a * m / (v.sqrt() + 1e-8);
            assert!((es.center[i] - want).abs() < 1e-15, "{i}");
        }
        // a restored state continues as the original
        let mut again = OpenAiEs::new(vec![0.0, 0.0], 0.1, 0.01, true, 1);
        again.restore(&es.state()).unwrap();
        assert_eq!(again.ask(7, 1), es.ask(7, 1));
    }
}
