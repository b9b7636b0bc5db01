//! CMA-ES, (μ/μ_w, λ) with cumulative step-size adaptation and rank-one and rank-μ updates of
//! the covariance, as Hansen's tutorial ("The CMA Evolution Strategy: A Tutorial", 2016,
//! appendix A) and pycma state it, with their default learning rates: μ = ⌊λ/2⌋ positive log
//! weights, c_σ, d_σ, c_c, c_1, c_μ from μ_eff and n, the eigendecomposition renewed when
//! λ/(c_1 + c_μ)/n/10 evaluations have passed since the last. Our own, not the `cmaes` crate:
//! its draws come from its own generator, and here sample k of generation g is drawn from the
//! run's `stream(seed, g, k, Mutation)`, so a run is a pure function of its seed.

use gep_core::rng::{Purpose, stream};
use rand_distr::{Distribution, StandardNormal};

/// The state of a CMA-ES search (maximising).
#[derive(Clone, Debug, PartialEq)]
pub struct CmaEs {
    n: usize,
    lambda: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    c_sigma: f64,
    d_sigma: f64,
    c_c: f64,
    c1: f64,
    c_mu: f64,
    chi_n: f64,
    /// The mean.
    pub mean: Vec<f64>,
    /// The step size σ.
    pub sigma: f64,
    p_c: Vec<f64>,
    p_sigma: Vec<f64>,
    /// The covariance, row after row.
    c: Vec<f64>,
    /// Its eigenvectors (column j: the j-th), row after row.
    b: Vec<f64>,
    /// The square roots of its eigenvalues.
    d: Vec<f64>,
    /// Evaluations so far, and at the last eigendecomposition.
    counteval: u64,
    eigeneval: u64,
    /// Generations told so far.
    generations: u64,
    /// The samples y_k = B D z_k of the generation asked for last.
    ys: Vec<Vec<f64>>,
}

impl CmaEs {
    /// A search from `mean` with step size `sigma`, `lambda` samples a generation.
    pub fn new(mean: Vec<f64>, sigma: f64, lambda: usize) -> Self {
        let n = mean.len();
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu =
            (1.0 - c1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let mut identity = vec![0.0; n * n];
        for i in 0..n {
            identity[i * n + i] = 1.0;
        }
        CmaEs {
            n,
            lambda,
            weights,
            mu_eff,
            c_sigma,
            d_sigma,
            c_c,
            c1,
            c_mu,
            chi_n,
            mean,
            sigma,
            p_c: vec![0.0; n],
            p_sigma: vec![0.0; n],
            c: identity.clone(),
            b: identity,
            d: vec![1.0; n],
            counteval: 0,
            eigeneval: 0,
            generations: 0,
            ys: Vec::new(),
        }
    }

    /// The λ candidates of generation `generation` of the run seeded `seed`: m + σ B D z_k.
    pub fn ask(&mut self, seed: u64, generation: u64) -> Vec<Vec<f64>> {
        let n = self.n;
        self.ys = (0..self.lambda)
            .map(|k| {
                let mut rng = stream(seed, generation, k as u64, Purpose::Mutation);
                let dz: Vec<f64> = (0..n)
                    .map(|j| self.d[j] * Distribution::<f64>::sample(&StandardNormal, &mut rng))
                    .collect();
                (0..n)
                    .map(|i| (0..n).map(|j| self.b[i * n + j] * dz[j]).sum())
                    .collect()
            })
            .collect();
        self.ys
            .iter()
            .map(|y| {
                self.mean
                    .iter()
                    .zip(y)
                    .map(|(m, y)| m + self.sigma * y)
                    .collect()
            })
            .collect()
    }

    /// Updates the distribution by the fitness (higher is better) of the candidates
    /// [`CmaEs::ask`] returned, in its order.
    pub fn tell(&mut self, fitness: &[f64]) {
        let n = self.n;
        let mut order: Vec<usize> = (0..fitness.len()).collect();
        // best first; ties in sample order
        order.sort_by(|&a, &b| fitness[b].total_cmp(&fitness[a]));
        let mu = self.weights.len();
        let mut y_w = vec![0.0; n];
        for (w, &k) in self.weights.iter().zip(&order[..mu]) {
            for (a, y) in y_w.iter_mut().zip(&self.ys[k]) {
                *a += w * y;
            }
        }
        for (m, y) in self.mean.iter_mut().zip(&y_w) {
            *m += self.sigma * y;
        }
        // C^(-1/2) y_w = B D^-1 B^T y_w
        let bt_y: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| self.b[i * n + j] * y_w[i]).sum::<f64>() / self.d[j])
            .collect();
        let c_inv_y: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| self.b[i * n + j] * bt_y[j]).sum())
            .collect();
        let cs = self.c_sigma;
        let k_sigma = (cs * (2.0 - cs) * self.mu_eff).sqrt();
        for (p, v) in self.p_sigma.iter_mut().zip(&c_inv_y) {
            *p = (1.0 - cs) * *p + k_sigma * v;
        }
        self.counteval += self.lambda as u64;
        self.generations += 1;
        let ps_norm = self.p_sigma.iter().map(|p| p * p).sum::<f64>().sqrt();
        let h_sigma = ps_norm / (1.0 - (1.0 - cs).powi(2 * self.generations as i32)).sqrt()
            < (1.4 + 2.0 / (n as f64 + 1.0)) * self.chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        let cc = self.c_c;
        let k_c = (cc * (2.0 - cc) * self.mu_eff).sqrt();
        for (p, y) in self.p_c.iter_mut().zip(&y_w) {
            *p = (1.0 - cc) * *p + h * k_c * y;
        }
        let (c1, cmu) = (self.c1, self.c_mu);
        let keep = 1.0 - c1 - cmu + (1.0 - h) * c1 * cc * (2.0 - cc);
        for i in 0..n {
            for j in 0..=i {
                let mut rank_mu = 0.0;
                for (w, &k) in self.weights.iter().zip(&order[..mu]) {
                    rank_mu += w * self.ys[k][i] * self.ys[k][j];
                }
                let v = keep * self.c[i * n + j] + c1 * self.p_c[i] * self.p_c[j] + cmu * rank_mu;
                self.c[i * n + j] = v;
                self.c[j * n + i] = v;
            }
        }
        self.sigma *= ((cs / self.d_sigma) * (ps_norm / self.chi_n - 1.0)).exp();
        let gap = self.lambda as f64 / (c1 + cmu) / n as f64 / 10.0;
        if (self.counteval - self.eigeneval) as f64 > gap {
            self.eigeneval = self.counteval;
            let (values, vectors) = jacobi_eigen(&self.c, n);
            self.d = values.iter().map(|v| v.max(1e-300).sqrt()).collect();
            self.b = vectors;
        }
    }

    /// The state to resume from.
    pub fn state(&self) -> Vec<Vec<f64>> {
        vec![
            self.mean.clone(),
            vec![
                self.sigma,
                self.counteval as f64,
                self.eigeneval as f64,
                self.generations as f64,
            ],
            self.p_c.clone(),
            self.p_sigma.clone(),
            self.c.clone(),
            self.b.clone(),
            self.d.clone(),
        ]
    }

    /// Restores [`CmaEs::state`] (None: it is not one of this many weights).
    pub fn restore(&mut self, state: &[Vec<f64>]) -> Option<()> {
        let n = self.n;
        let [m, s, pc, ps, c, b, d] = state else {
            return None;
        };
        let sizes = [
            m.len(),
            pc.len(),
            ps.len(),
            d.len(),
            c.len(),
            b.len(),
            s.len(),
        ];
        if sizes != [n, n, n, n, n * n, n * n, 4] {
            return None;
        }
        self.mean = m.clone();
        self.sigma = s[0];
        (self.counteval, self.eigeneval, self.generations) =
            (s[1] as u64, s[2] as u64, s[3] as u64);
        (self.p_c, self.p_sigma) = (pc.clone(), ps.clone());
        (self.c, self.b, self.d) = (c.clone(), b.clone(), d.clone());
        Some(())
    }
}

/// The eigenvalues and eigenvectors (column j of the row-major result: the j-th) of the
/// symmetric n × n matrix `a` (row-major), by cyclic Jacobi rotations.
pub fn jacobi_eigen(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a = a.to_vec();
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum();
        let scale: f64 = (0..n).map(|i| a[i * n + i] * a[i * n + i]).sum();
        if off <= 1e-30 * scale.max(1e-300) {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum().max(0.0).mul_add(2.0, -1.0)
                    / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k * n + p], a[k * n + q]);
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p * n + k], a[q * n + k]);
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let (vkp, vkq) = (v[k * n + p], v[k * n + q]);
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..n).map(|i| a[i * n + i]).collect(), v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_diagonalises_a_symmetric_matrix() {
        let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 1.0];
        let (d, v) = jacobi_eigen(&a, 3);
        // A v_j = d_j v_j
        for j in 0..3 {
            for i in 0..3 {
                let av: f64 = (0..3).map(|k| a[i * 3 + k] * v[k * 3 + j]).sum();
                assert!((av - d[j] * v[i * 3 + j]).abs() < 1e-10, "{i} {j}");
            }
        }
        let trace: f64 = d.iter().sum();
        assert!((trace - 8.0).abs() < 1e-12);
    }

    /// The sphere in 10 dimensions from 1: CMA-ES reaches 1e-8 within pycma's usual budget
    /// (about 1500 evaluations at λ = 10).
    #[test]
    fn cma_es_solves_the_sphere() {
        let mut es = CmaEs::new(vec![1.0; 10], 0.5, 10);
        let mut evals = 0;
        for g in 0..1000 {
            let xs = es.ask(3, g);
            let f: Vec<f64> = xs
                .iter()
                .map(|x| -x.iter().map(|v| v * v).sum::<f64>())
                .collect();
            evals += xs.len();
            if f.iter().any(|&v| -v < 1e-8) {
                break;
            }
            es.tell(&f);
        }
        assert!(evals < 3000, "{evals} evaluations");
        let mut again = CmaEs::new(vec![0.0; 10], 0.1, 10);
        again.restore(&es.state()).unwrap();
        assert_eq!(again.ask(3, 5000), es.ask(3, 5000));
    }
}
