//! A regression program compiled for its constants: the nodes of a [`Phenotype`] in an order
//! where children come first, each random constant a parameter, evaluated column-wise with
//! or without the Jacobian, and Levenberg-Marquardt on the parameters (as Operon fits its
//! coefficients), so that a program's constants can be fitted to the data.

use gep_core::{Op, OutputForm, Phenotype};

use crate::regression::Fun;

/// A node of a compiled program; children are earlier nodes.
#[derive(Clone, Copy, Debug)]
enum Node {
    /// Input column `j` (0 for a missing column, as the engine's terminals do).
    Input(usize),
    /// Parameter `p`.
    Param(usize),
    /// A fixed value.
    Value(f64),
    /// A function of one or two earlier nodes.
    Apply(Fun, usize, usize),
}

/// A phenotype's output as a list of nodes, children first, with its random constants as
/// parameters (in the order they are met).
#[derive(Clone, Debug)]
pub struct Compiled {
    nodes: Vec<Node>,
    /// The constants' values in the phenotype.
    pub params: Vec<f64>,
}

impl Compiled {
    /// Compiles the output of `p` (its root, or its first gene or cell) with `funs` the
    /// function of each index; terminals are input columns by their index.
    pub fn new(p: &Phenotype, funs: &[Fun]) -> Compiled {
        let root = match p.output_form() {
            OutputForm::Root(r) => r,
            OutputForm::Cells(c) => c[0] as usize,
            _ => p.gene_root(0),
        };
        let mut c = Compiled {
            nodes: Vec::new(),
            params: Vec::new(),
        };
        c.add(p, funs, root);
        c
    }

    /// Adds the subtree at op `k`; returns its node.
    fn add(&mut self, p: &Phenotype, funs: &[Fun], k: usize) -> usize {
        let node = match p.ops()[k] {
            Op::Function {
                id,
                arity,
                children,
            } => {
                let f = funs[id.0 as usize];
                let a = self.add(p, funs, children as usize);
                let b = if arity > 1 {
                    self.add(p, funs, children as usize + 1)
                } else {
                    a
                };
                Node::Apply(f, a, b)
            }
            Op::Terminal(t) => Node::Input(t.0 as usize),
            Op::FixedConstant(_, v) => Node::Value(v),
            Op::Constant(v) => {
                self.params.push(v);
                Node::Param(self.params.len() - 1)
            }
            Op::Gene(g) => return self.add(p, funs, p.gene_root(g as usize)),
            // a kind of node regression programs do not have
            _ => Node::Value(0.0),
        };
        self.nodes.push(node);
        self.nodes.len() - 1
    }

    /// Every node's values over `n` rows (node after node, `n` values each).
    fn values(&self, params: &[f64], columns: &[Vec<f64>], n: usize) -> Vec<f64> {
        let mut v = vec![0.0; self.nodes.len() * n];
        for (k, node) in self.nodes.iter().enumerate() {
            let (done, row) = v.split_at_mut(k * n);
            let row = &mut row[..n];
            match *node {
                Node::Input(j) => match columns.get(j) {
                    Some(c) => row.copy_from_slice(&c[..n]),
                    None => row.fill(0.0),
                },
                Node::Param(i) => row.fill(params[i]),
                Node::Value(x) => row.fill(x),
                Node::Apply(f, a, b) => {
                    let (x, y) = (&done[a * n..(a + 1) * n], &done[b * n..(b + 1) * n]);
                    for r in 0..n {
                        row[r] = f.apply(x[r], y[r]);
                    }
                }
            }
        }
        v
    }

    /// The output over `n` rows of `columns` with parameters `params`.
    pub fn eval(&self, params: &[f64], columns: &[Vec<f64>], n: usize) -> Vec<f64> {
        if self.nodes.is_empty() {
            return vec![0.0; n];
        }
        let v = self.values(params, columns, n);
        v[v.len() - n..].to_vec()
    }

    /// The output and its derivative by each parameter (reverse mode, row by row; `jac[i]`
    /// is the column of parameter i).
    fn eval_jacobian(
        &self,
        params: &[f64],
        columns: &[Vec<f64>],
        n: usize,
    ) -> (Vec<f64>, Vec<Vec<f64>>) {
        let m = params.len();
        let mut jac = vec![vec![0.0; n]; m];
        if self.nodes.is_empty() {
            return (vec![0.0; n], jac);
        }
        let v = self.values(params, columns, n);
        let last = self.nodes.len() - 1;
        let mut adjoint = vec![0.0; self.nodes.len()];
        for r in 0..n {
            adjoint.fill(0.0);
            adjoint[last] = 1.0;
            for k in (0..=last).rev() {
                let g = adjoint[k];
                if g == 0.0 {
                    continue;
                }
                match self.nodes[k] {
                    Node::Apply(f, a, b) => {
                        let (dx, dy) = f.partials(v[a * n + r], v[b * n + r]);
                        adjoint[a] += g * dx;
                        if f.arity() == 2 {
                            adjoint[b] += g * dy;
                        }
                    }
                    Node::Param(i) => jac[i][r] += g,
                    _ => {}
                }
            }
        }
        (v[last * n..].to_vec(), jac)
    }

    /// Levenberg-Marquardt on the parameters for `iterations` steps at most, minimising the
    /// (weighted) squared error to `y`; returns the parameters of the lowest error met (the
    /// starting ones when no step lowered it).
    #[allow(clippy::needless_range_loop)] // the normal equations read best by index
    pub fn fit(
        &self,
        columns: &[Vec<f64>],
        y: &[f64],
        weights: Option<&[f64]>,
        iterations: usize,
    ) -> Vec<f64> {
        let n = y.len();
        let m = self.params.len();
        let mut params = self.params.clone();
        if m == 0 || iterations == 0 {
            return params;
        }
        let w = |r: usize| weights.map_or(1.0, |w| w[r]);
        let sse = |out: &[f64]| -> f64 {
            out.iter()
                .zip(y)
                .enumerate()
                .map(|(r, (o, t))| w(r) * (o - t).powi(2))
                .sum()
        };
        let (mut out, mut jac) = self.eval_jacobian(&params, columns, n);
        let mut err = sse(&out);
        if !err.is_finite() {
            return params;
        }
        let mut lambda = 1e-3;
        for _ in 0..iterations {
            // normal equations (JᵀWJ + λ diag(JᵀWJ)) δ = JᵀW r
            let mut a = vec![vec![0.0; m]; m];
            let mut g = vec![0.0; m];
            for r in 0..n {
                let res = y[r] - out[r];
                for i in 0..m {
                    let ji = jac[i][r] * w(r);
                    g[i] += ji * res;
                    for k in i..m {
                        a[i][k] += ji * jac[k][r];
                    }
                }
            }
            for i in 0..m {
                for k in 0..i {
                    a[i][k] = a[k][i];
                }
            }
            let mut improved = false;
            for _ in 0..8 {
                let mut damped = a.clone();
                for (i, row) in damped.iter_mut().enumerate() {
                    row[i] += lambda * a[i][i].max(1e-12);
                }
                let Some(delta) = solve(damped, g.clone()) else {
                    lambda *= 10.0;
                    continue;
                };
                let trial: Vec<f64> = params.iter().zip(&delta).map(|(p, d)| p + d).collect();
                // the error first; the Jacobian only of a step taken
                let e = sse(&self.eval(&trial, columns, n));
                if e.is_finite() && e < err {
                    (out, jac) = self.eval_jacobian(&trial, columns, n);
                    params = trial;
                    let gain = (err - e) / err.max(f64::MIN_POSITIVE);
                    err = e;
                    lambda = (lambda / 10.0).max(1e-12);
                    improved = gain > 1e-10;
                    break;
                }
                lambda *= 10.0;
            }
            if !improved {
                break;
            }
        }
        params
    }
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting; `None` when singular.
#[allow(clippy::needless_range_loop)] // elimination reads best by index
fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() < 1e-300 || !a[p][c].is_finite() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|k| a[c][k] * x[k]).sum();
        x[c] = (b[c] - s) / a[c][c];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
