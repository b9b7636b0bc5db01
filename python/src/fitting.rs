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

    /// The output over `n` rows of `columns` with parameters `params`.
    pub fn eval(&self, params: &[f64], columns: &[Vec<f64>], n: usize) -> Vec<f64> {
        let mut values: Vec<Vec<f64>> = Vec::with_capacity(self.nodes.len());
        for node in &self.nodes {
            let v = match *node {
                Node::Input(j) => columns.get(j).cloned().unwrap_or_else(|| vec![0.0; n]),
                Node::Param(i) => vec![params[i]; n],
                Node::Value(x) => vec![x; n],
                Node::Apply(f, a, b) => (0..n)
                    .map(|r| f.apply(values[a][r], values[b][r]))
                    .collect(),
            };
            values.push(v);
        }
        values.pop().unwrap_or_else(|| vec![0.0; n])
    }

    /// The output and its derivative by each parameter (forward mode; `jac[i]` is the column
    /// of parameter i).
    fn eval_jacobian(
        &self,
        params: &[f64],
        columns: &[Vec<f64>],
        n: usize,
    ) -> (Vec<f64>, Vec<Vec<f64>>) {
        let m = params.len();
        let mut values: Vec<Vec<f64>> = Vec::with_capacity(self.nodes.len());
        // per node: None when it does not depend on any parameter, else m columns
        let mut grads: Vec<Option<Vec<Vec<f64>>>> = Vec::with_capacity(self.nodes.len());
        for node in &self.nodes {
            let (v, g) = match *node {
                Node::Input(j) => (
                    columns.get(j).cloned().unwrap_or_else(|| vec![0.0; n]),
                    None,
                ),
                Node::Value(x) => (vec![x; n], None),
                Node::Param(i) => {
                    let mut g = vec![vec![0.0; n]; m];
                    g[i].fill(1.0);
                    (vec![params[i]; n], Some(g))
                }
                Node::Apply(f, a, b) => {
                    let (x, y) = (&values[a], &values[b]);
                    let v: Vec<f64> = (0..n).map(|r| f.apply(x[r], y[r])).collect();
                    let g = if grads[a].is_none() && grads[b].is_none() {
                        None
                    } else {
                        let mut g = vec![vec![0.0; n]; m];
                        for r in 0..n {
                            let (dx, dy) = f.partials(x[r], y[r]);
                            for (i, gi) in g.iter_mut().enumerate() {
                                let ga = grads[a].as_ref().map_or(0.0, |ga| ga[i][r]);
                                let gb = if f.arity() == 2 {
                                    grads[b].as_ref().map_or(0.0, |gb| gb[i][r])
                                } else {
                                    0.0
                                };
                                gi[r] = dx * ga + dy * gb;
                            }
                        }
                        Some(g)
                    };
                    (v, g)
                }
            };
            values.push(v);
            grads.push(g);
        }
        let v = values.pop().unwrap_or_else(|| vec![0.0; n]);
        let g = grads
            .pop()
            .flatten()
            .unwrap_or_else(|| vec![vec![0.0; n]; m]);
        (v, g)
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
                let (o, j) = self.eval_jacobian(&trial, columns, n);
                let e = sse(&o);
                if e.is_finite() && e < err {
                    params = trial;
                    out = o;
                    jac = j;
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
