//! The expressed chromosome: every gene's ORF decoded once into one compact program, plus
//! the linker program or the regulator rule, ready to be evaluated many times.

use std::cell::Cell;
use std::sync::Arc;

use crate::alphabet::{Alphabet, Symbol};
use crate::chromosome::Chromosome;
use crate::eval::{BatchPrimitives, Evaluator, Primitives, eval_range_columns};
use crate::genome::Genome;
use crate::karva::{Op, decode_with, template_ops};
use crate::linking::{Linking, RegulatorRule};

/// How a phenotype's output is formed.
#[derive(Clone, Debug, PartialEq)]
enum Output {
    /// One root: the single gene, or the linker program.
    Root(u32),
    /// Gene i is output i.
    Independent,
    /// Gene 0 picks the structural gene.
    Regulated(Arc<RegulatorRule>),
    /// The roots of several homeotic genes (cells), each an output.
    Cells(Vec<u32>),
}

/// How a phenotype's output(s) are formed (for code generators and inspection).
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub enum OutputForm<'a> {
    /// The value of node `k` of [`Phenotype::ops`]: the single gene's root, or the root of
    /// the linker program (which reads genes through [`Op::Gene`]).
    Root(usize),
    /// Gene i's value is output i.
    Independent,
    /// Gene 0 (the regulator) picks the structural gene through the rule.
    Regulated(&'a RegulatorRule),
    /// Output i is the value of node `roots[i]`: the homeotic genes (cells).
    Cells(&'a [u32]),
}

/// A chromosome decoded for evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Phenotype {
    ops: Vec<Op>,
    roots: Vec<u32>,
    /// The code key: the linker, then each gene's ORF length, symbols (four to a word) and
    /// random constants.
    code: Vec<u64>,
    linker_start: usize,
    linker: Option<u16>,
    output: Output,
}

/// Program fragments of a genome's linker templates, decoded once.
#[derive(Clone, Debug, Default)]
pub struct LinkerPrograms {
    programs: Vec<Vec<Op>>,
    rule: Option<Arc<RegulatorRule>>,
}

impl LinkerPrograms {
    /// Decodes the linker templates (or takes the regulator rule) of a genome.
    pub fn new(genome: &Genome) -> Self {
        let a = genome.alphabet();
        match genome.linking() {
            Linking::Fixed(t) => LinkerPrograms {
                programs: vec![template_ops(a, t)],
                rule: None,
            },
            Linking::Evolved(set) => LinkerPrograms {
                programs: set.iter().map(|t| template_ops(a, t)).collect(),
                rule: None,
            },
            Linking::Regulated(r) => LinkerPrograms {
                programs: Vec::new(),
                rule: Some(Arc::new(r.clone())),
            },
            _ => LinkerPrograms::default(),
        }
    }
}

impl Phenotype {
    /// Expresses a chromosome (decodes every gene's ORF and attaches the linking).
    ///
    /// `linkers` must come from the same genome ([`LinkerPrograms::new`]).
    pub fn express(genome: &Genome, linkers: &LinkerPrograms, c: &Chromosome) -> Self {
        let mut p = Phenotype {
            ops: Vec::new(),
            roots: Vec::new(),
            code: Vec::new(),
            linker_start: 0,
            linker: None,
            output: Output::Independent,
        };
        p.reexpress(genome, linkers, c);
        p
    }

    /// Expresses another chromosome of a genome in place of this phenotype, reusing its
    /// memory; the same as [`Phenotype::express`].
    pub fn reexpress(&mut self, genome: &Genome, linkers: &LinkerPrograms, c: &Chromosome) {
        let layout = genome.gene();
        let (ops, roots, code) = (&mut self.ops, &mut self.roots, &mut self.code);
        ops.clear();
        roots.clear();
        code.clear();
        code.push(c.linker.map_or(u64::MAX, u64::from));
        for g in 0..genome.genes() {
            let root = ops.len();
            roots.push(root as u32);
            let consts = if genome.rnc().is_some() {
                c.gene_constants(genome, g)
            } else {
                &[]
            };
            let gene = c.gene(genome, g);
            let len = decode_with(genome.symbols(), layout, gene, consts, ops);
            code.push(len as u64);
            let pack =
                |four: &[Symbol]| four.iter().rev().fold(0, |w, s| (w << 16) | u64::from(s.0));
            code.extend(gene[..len].chunks(4).map(pack));
            if !consts.is_empty() {
                code.extend(ops[root..].iter().filter_map(|op| match op {
                    Op::Constant(v) => Some(v.to_bits()),
                    _ => None,
                }));
            }
        }
        let linker_start = ops.len();
        let output = match genome.linking() {
            Linking::Homeotic { cells: 1, .. } => Output::Root(*roots.last().unwrap_or(&0)),
            Linking::Homeotic { cells, .. } => Output::Cells(roots[roots.len() - cells..].to_vec()),
            Linking::Independent if genome.genes() == 1 => Output::Root(0),
            Linking::Independent => Output::Independent,
            Linking::Regulated(_) => Output::Regulated(
                linkers
                    .rule
                    .clone()
                    .expect("linker programs built from this genome"),
            ),
            Linking::Fixed(_) | Linking::Evolved(_) => {
                let which = c.linker.unwrap_or(0) as usize;
                for op in &linkers.programs[which] {
                    ops.push(match *op {
                        Op::Function {
                            id,
                            arity,
                            children,
                        } => Op::Function {
                            id,
                            arity,
                            children: children + linker_start as u32,
                        },
                        other => other,
                    });
                }
                Output::Root(linker_start as u32)
            }
        };
        self.linker_start = linker_start;
        self.linker = c.linker;
        self.output = output;
    }

    /// Number of genes.
    pub fn genes(&self) -> usize {
        self.roots.len()
    }

    /// The linking symbol (mgGEP-LE), if any.
    pub fn linker(&self) -> Option<u16> {
        self.linker
    }

    /// ORF length of gene `i`.
    pub fn orf_len(&self, i: usize) -> usize {
        let end = self
            .roots
            .get(i + 1)
            .map_or(self.linker_start, |&r| r as usize);
        end - self.roots[i] as usize
    }

    /// ORF lengths of all genes.
    pub fn orf_lens(&self) -> Vec<usize> {
        (0..self.genes()).map(|i| self.orf_len(i)).collect()
    }

    /// Sum of the ORF lengths (the phenotype's size in nodes).
    pub fn size(&self) -> usize {
        self.linker_start
    }

    /// Whether gene `i` is a one-node program (a terminal root).
    pub fn terminal_root(&self, i: usize) -> bool {
        self.orf_len(i) == 1
    }

    /// How the output(s) are formed.
    pub fn output_form(&self) -> OutputForm<'_> {
        match &self.output {
            Output::Root(r) => OutputForm::Root(*r as usize),
            Output::Independent => OutputForm::Independent,
            Output::Regulated(rule) => OutputForm::Regulated(rule),
            Output::Cells(c) => OutputForm::Cells(c),
        }
    }

    /// The node of [`Phenotype::ops`] where gene `i`'s ORF starts (its root).
    pub fn gene_root(&self, i: usize) -> usize {
        self.roots[i] as usize
    }

    /// Number of outputs: genes for independent outputs, else 1.
    pub fn outputs(&self) -> usize {
        match &self.output {
            Output::Independent => self.genes(),
            Output::Cells(c) => c.len(),
            _ => 1,
        }
    }

    /// The decoded program (genes' ORFs, then the linker program).
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// A key equal for phenotypes of a genome that compute the same thing (ORFs, their
    /// constants and the linker), used by the fitness cache.
    pub fn key(&self) -> Vec<u64> {
        self.code.clone()
    }

    /// [`Phenotype::key`], borrowed.
    pub fn code_key(&self) -> &[u64] {
        &self.code
    }

    fn evaluator<'a, P: Primitives>(&'a self, prims: &'a P, env: &'a P::Env) -> Evaluator<'a, P> {
        Evaluator {
            ops: &self.ops,
            roots: &self.roots,
            prims,
            env,
            active: Cell::new(0),
        }
    }

    /// Evaluates the program's (first) output.
    #[inline]
    pub fn eval<P: Primitives>(&self, prims: &P, env: &P::Env) -> P::Value {
        self.eval_traced(prims, env).0
    }

    /// Evaluates the program and tells which gene produced the result: the regulated
    /// structural gene, or the last gene a linker read.
    pub fn eval_traced<P: Primitives>(&self, prims: &P, env: &P::Env) -> (P::Value, usize) {
        let ev = self.evaluator(prims, env);
        match &self.output {
            Output::Root(r) => {
                let v = ev.node(*r as usize);
                (v, ev.active.get() as usize)
            }
            Output::Independent => (ev.node(0), 0),
            Output::Cells(c) => {
                let v = ev.node(c[0] as usize);
                (v, ev.active.get() as usize)
            }
            Output::Regulated(rule) => {
                let reg = ev.node(0);
                let g = rule.route(prims.symbol_of(&reg));
                (ev.node(self.roots[g] as usize), g)
            }
        }
    }

    /// Evaluates gene `i` alone.
    pub fn eval_gene<P: Primitives>(&self, i: usize, prims: &P, env: &P::Env) -> P::Value {
        self.evaluator(prims, env).node(self.roots[i] as usize)
    }

    /// Evaluates every output into `out` (`out.len()` = [`Phenotype::outputs`]).
    pub fn eval_outputs<P: Primitives>(&self, prims: &P, env: &P::Env, out: &mut [P::Value]) {
        let roots = match &self.output {
            Output::Independent => &self.roots,
            Output::Cells(c) => c,
            _ => {
                out[0] = self.eval(prims, env);
                return;
            }
        };
        let ev = self.evaluator(prims, env);
        for (o, &r) in out.iter_mut().zip(roots) {
            *o = ev.node(r as usize);
        }
    }

    /// Evaluates the program over `n` fitness cases at once (column-wise, every node over all
    /// cases); returns the output column (the first gene's for independent outputs).
    /// `scratch` is reused between calls to avoid allocation.
    pub fn eval_columns<'s, B>(
        &self,
        prims: &B,
        cases: &B::Cases,
        n: usize,
        scratch: &'s mut Vec<B::Value>,
    ) -> &'s [B::Value]
    where
        B: BatchPrimitives,
        B::Value: Default,
    {
        let rows = self.ops.len() + 1;
        if scratch.len() < rows * n {
            scratch.resize(rows * n, B::Value::default());
        }
        let g = self.genes();
        for i in 0..g {
            let start = self.roots[i] as usize;
            let end = self
                .roots
                .get(i + 1)
                .map_or(self.linker_start, |&r| r as usize);
            eval_range_columns(&self.ops, start..end, &self.roots, prims, cases, n, scratch);
        }
        let row = match &self.output {
            Output::Root(r) if *r as usize >= self.linker_start => {
                let range = self.linker_start..self.ops.len();
                eval_range_columns(&self.ops, range, &self.roots, prims, cases, n, scratch);
                *r as usize
            }
            Output::Root(r) => *r as usize,
            Output::Independent => 0,
            Output::Cells(c) => c[0] as usize,
            Output::Regulated(rule) => {
                let out = self.ops.len();
                for j in 0..n {
                    let gene = rule.route(prims.symbol_of(&scratch[j]));
                    scratch[out * n + j] = scratch[self.roots[gene] as usize * n + j];
                }
                out
            }
        };
        &scratch[row * n..(row + 1) * n]
    }

    /// The phenotype as a readable expression: infix for binary operators such as `+`,
    /// prefix calls otherwise.
    pub fn expression(&self, alphabet: &Alphabet) -> String {
        self.describe(|k| self.render(alphabet, k, true))
    }

    /// The phenotype in prefix notation only, e.g. `+(*(b, 2), a)` (linker and genes
    /// written out like [`Phenotype::expression`]).
    pub fn prefix(&self, alphabet: &Alphabet) -> String {
        self.describe(|k| self.render(alphabet, k, false))
    }

    /// The output's text, with `render` writing the subtree at a node.
    fn describe(&self, render: impl Fn(usize) -> String) -> String {
        let gene = |i: usize| format!("g{} = {}", i + 1, render(self.roots[i] as usize));
        match &self.output {
            Output::Root(r) => render(*r as usize),
            Output::Independent => (0..self.genes()).map(gene).collect::<Vec<_>>().join("; "),
            Output::Cells(c) => c
                .iter()
                .enumerate()
                .map(|(i, &r)| format!("cell {} = {}", i + 1, render(r as usize)))
                .collect::<Vec<_>>()
                .join("; "),
            Output::Regulated(_) => {
                let regulator = format!("regulator = {}", render(self.roots[0] as usize));
                std::iter::once(regulator)
                    .chain((1..self.genes()).map(gene))
                    .collect::<Vec<_>>()
                    .join("; ")
            }
        }
    }

    /// The subtree at node `k`; binary operators infix when `infix`, else all prefix.
    fn render(&self, a: &Alphabet, k: usize, infix: bool) -> String {
        match self.ops[k] {
            Op::Function {
                id,
                arity,
                children,
            } => {
                let name = &a.functions()[id.0 as usize].name;
                let args: Vec<String> = (0..arity as usize)
                    .map(|i| self.render(a, children as usize + i, infix))
                    .collect();
                let operator = !name.chars().any(char::is_alphanumeric);
                if infix && arity == 2 && operator {
                    format!("({} {name} {})", args[0], args[1])
                } else {
                    format!("{name}({})", args.join(", "))
                }
            }
            Op::Terminal(t) | Op::FixedConstant(t, _) => a.terminals()[t.0 as usize].name.clone(),
            Op::Constant(c) => format!("{c:.4}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string(),
            Op::Gene(g) => self.render(a, self.roots[g as usize] as usize, infix),
        }
    }
}
