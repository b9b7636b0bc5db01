//! The behaviour of a continuous controller as a reduced ordered decision diagram over the
//! comparisons its IFLTE nodes make ("reading a ≤ reading b"), with the returned terminal at
//! the leaves. Equal diagrams mean the same terminal for every readings, hence the same
//! episode and the same fitness: the fitness cache keys on the diagram, so programs that
//! differ only in code that never decides anything (a gene the regulator never picks, a
//! comparison of two constants, an IFLTE whose branches agree) are evaluated once.
//!
//! Comparisons are treated as independent of each other (that F ≤ 0.2 implies F ≤ 0.3 is not
//! used), so some equivalent programs keep different keys; never the other way round.

use std::cell::RefCell;
use std::collections::HashMap;

use foldhash::fast::FixedState;

use gep_core::{Op, OutputForm, Phenotype, Primitives};

use super::semantics::{DualPrimitives, Terminals};

/// A diagram with more nodes than this falls back to the program's code as its key.
const MAX_NODES: usize = 1024;

/// Marks a behaviour key (the first word).
const BEHAVIOUR: u64 = u64::MAX - 2;
/// Precedes an output's root in a behaviour key.
const ROOT: u64 = u64::MAX - 3;
/// A leaf: no variable.
const LEAF: u32 = u32::MAX;

/// A node: a leaf (`var == LEAF`, `lo` = the terminal), or a test of comparison `var` with the
/// diagram `hi` where it holds and `lo` where it does not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Node {
    var: u32,
    lo: u32,
    hi: u32,
}

/// What comparing two terminals is: known from the constants, or a variable.
enum Comparison {
    Known(bool),
    Var(u32),
}

/// Builds the diagrams of one program (hash-consed nodes and memoised operations).
struct Builder<'t> {
    terminals: &'t Terminals,
    t: Tables,
    too_large: bool,
}

/// A builder's tables, kept per thread from one program to the next (cleared, not freed).
#[derive(Default)]
struct Tables {
    nodes: Vec<Node>,
    unique: HashMap<Node, u32, FixedState>,
    iflte: HashMap<[u32; 4], u32, FixedState>,
    select: HashMap<[u32; 3], u32, FixedState>,
    route: HashMap<Vec<u32>, u32, FixedState>,
}

impl Tables {
    fn clear(&mut self) {
        self.nodes.clear();
        self.unique.clear();
        self.iflte.clear();
        self.select.clear();
        self.route.clear();
    }
}

thread_local! {
    static TABLES: RefCell<Tables> = RefCell::default();
}

/// Runs `f` on a builder for `terminals` made of this thread's tables.
fn with_builder<R>(terminals: &Terminals, f: impl FnOnce(&mut Builder<'_>) -> R) -> R {
    TABLES.with(|cell| {
        let mut t = cell.take();
        t.clear();
        let mut b = Builder {
            terminals,
            t,
            too_large: false,
        };
        let r = f(&mut b);
        cell.replace(b.t);
        r
    })
}

impl<'t> Builder<'t> {
    fn mk(&mut self, var: u32, lo: u32, hi: u32) -> u32 {
        if var != LEAF && lo == hi {
            return lo;
        }
        let node = Node { var, lo, hi };
        if let Some(&id) = self.t.unique.get(&node) {
            return id;
        }
        let id = self.t.nodes.len() as u32;
        self.t.nodes.push(node);
        self.t.unique.insert(node, id);
        self.too_large |= self.t.nodes.len() > MAX_NODES;
        id
    }

    fn leaf(&mut self, terminal: u16) -> u32 {
        self.mk(LEAF, terminal as u32, 0)
    }

    fn top(&self, n: u32) -> u32 {
        self.t.nodes[n as usize].var
    }

    /// The diagram `n` where comparison `var` (at or above its top) is `holds`.
    fn cofactor(&self, n: u32, var: u32, holds: bool) -> u32 {
        let node = self.t.nodes[n as usize];
        match (node.var == var, holds) {
            (true, true) => node.hi,
            (true, false) => node.lo,
            _ => n,
        }
    }

    fn compare(&self, a: u16, b: u16) -> Comparison {
        if a == b {
            return Comparison::Known(true);
        }
        let value = |t: u16| {
            self.terminals
                .constants
                .iter()
                .find(|&&(i, _)| i == t as usize)
                .map(|&(_, v)| v)
        };
        match (value(a), value(b)) {
            (Some(x), Some(y)) => Comparison::Known(x <= y),
            _ => Comparison::Var(a as u32 * self.terminals.count as u32 + b as u32),
        }
    }

    /// IFLTE(w, x, y, z): y where the terminal of w reads at most the terminal of x, else z.
    fn iflte(&mut self, w: u32, x: u32, y: u32, z: u32) -> u32 {
        if self.too_large {
            return w;
        }
        if let Some(&r) = self.t.iflte.get(&[w, x, y, z]) {
            return r;
        }
        let (tw, tx) = (self.top(w), self.top(x));
        let r = if tw == LEAF && tx == LEAF {
            let (a, b) = (self.t.nodes[w as usize].lo, self.t.nodes[x as usize].lo);
            match self.compare(a as u16, b as u16) {
                Comparison::Known(true) => y,
                Comparison::Known(false) => z,
                Comparison::Var(v) => self.select(v, y, z),
            }
        } else {
            let v = tw.min(tx).min(self.top(y)).min(self.top(z));
            let [w0, x0, y0, z0] = [w, x, y, z].map(|n| self.cofactor(n, v, false));
            let [w1, x1, y1, z1] = [w, x, y, z].map(|n| self.cofactor(n, v, true));
            let lo = self.iflte(w0, x0, y0, z0);
            let hi = self.iflte(w1, x1, y1, z1);
            self.mk(v, lo, hi)
        };
        self.t.iflte.insert([w, x, y, z], r);
        r
    }

    /// `y` where comparison `v` holds, `z` where it does not.
    fn select(&mut self, v: u32, y: u32, z: u32) -> u32 {
        if self.too_large {
            return y;
        }
        if let Some(&r) = self.t.select.get(&[v, y, z]) {
            return r;
        }
        let t = v.min(self.top(y)).min(self.top(z));
        let r = if t == v {
            let (lo, hi) = (self.cofactor(z, v, false), self.cofactor(y, v, true));
            self.mk(v, lo, hi)
        } else {
            let (y0, z0) = (self.cofactor(y, t, false), self.cofactor(z, t, false));
            let (y1, z1) = (self.cofactor(y, t, true), self.cofactor(z, t, true));
            let lo = self.select(v, y0, z0);
            let hi = self.select(v, y1, z1);
            self.mk(t, lo, hi)
        };
        self.t.select.insert([v, y, z], r);
        r
    }

    /// The regulated output: where the regulator `reg` returns a terminal, the diagram of the
    /// gene the rule routes it to (`genes[g]`, gene 0 being the regulator itself).
    fn regulate(&mut self, reg: u32, genes: &[u32], rule: &gep_core::RegulatorRule) -> u32 {
        if self.too_large {
            return reg;
        }
        let mut memo_key = Vec::with_capacity(genes.len() + 1);
        memo_key.push(reg);
        memo_key.extend_from_slice(genes);
        if let Some(&r) = self.t.route.get(&memo_key) {
            return r;
        }
        let top = genes.iter().fold(self.top(reg), |t, &g| t.min(self.top(g)));
        let r = if top == LEAF {
            let t = self.t.nodes[reg as usize].lo as u16;
            genes[rule.route(DualPrimitives.symbol_of(&t))]
        } else {
            let lo: Vec<u32> = genes
                .iter()
                .map(|&g| self.cofactor(g, top, false))
                .collect();
            let hi: Vec<u32> = genes.iter().map(|&g| self.cofactor(g, top, true)).collect();
            let (r0, r1) = (
                self.cofactor(reg, top, false),
                self.cofactor(reg, top, true),
            );
            let lo = self.regulate(r0, &lo, rule);
            let hi = self.regulate(r1, &hi, rule);
            self.mk(top, lo, hi)
        };
        self.t.route.insert(memo_key, r);
        r
    }

    /// The diagram of node `k` of the program (its subtree).
    fn program(&mut self, p: &Phenotype, k: usize) -> u32 {
        match p.ops()[k] {
            Op::Terminal(t) | Op::FixedConstant(t, _) => self.leaf(t.0),
            Op::Constant(c) => self.leaf(DualPrimitives.constant(c)),
            Op::Gene(g) => self.program(p, p.gene_root(g as usize)),
            Op::Function {
                arity, children, ..
            } => {
                let c = children as usize;
                if arity != 4 || self.too_large {
                    self.too_large = true;
                    return self.leaf(0);
                }
                let args = [c, c + 1, c + 2, c + 3].map(|i| self.program(p, i));
                if self.too_large {
                    return args[0];
                }
                self.iflte(args[0], args[1], args[2], args[3])
            }
            _ => {
                self.too_large = true;
                self.leaf(0)
            }
        }
    }

    /// The diagram of each output the controller acts on (`outputs` = the mode's).
    fn outputs(&mut self, p: &Phenotype, outputs: usize) -> Vec<u32> {
        let both = outputs == 2 && p.outputs() == 2;
        match p.output_form() {
            OutputForm::Root(k) => vec![self.program(p, k)],
            OutputForm::Independent if both => {
                (0..2).map(|g| self.program(p, p.gene_root(g))).collect()
            }
            OutputForm::Independent => vec![self.program(p, p.gene_root(0))],
            OutputForm::Cells(roots) if both => roots[..2]
                .iter()
                .map(|&r| self.program(p, r as usize))
                .collect(),
            OutputForm::Cells(roots) => vec![self.program(p, roots[0] as usize)],
            OutputForm::Regulated(rule) => {
                let genes: Vec<u32> = (0..p.genes())
                    .map(|g| self.program(p, p.gene_root(g)))
                    .collect();
                vec![self.regulate(genes[0], &genes, rule)]
            }
            _ => {
                self.too_large = true;
                Vec::new()
            }
        }
    }

    /// The canonical words of the diagrams under `roots`: nodes numbered in the order a
    /// depth-first walk first finishes them.
    fn words(&self, roots: &[u32]) -> Vec<u64> {
        let mut number: HashMap<u32, u64, FixedState> = HashMap::default();
        let mut words = vec![BEHAVIOUR];
        for &r in roots {
            let root = self.emit(r, &mut number, &mut words);
            words.push(ROOT);
            words.push(root);
        }
        words
    }

    fn emit(
        &self,
        n: u32,
        number: &mut HashMap<u32, u64, FixedState>,
        words: &mut Vec<u64>,
    ) -> u64 {
        if let Some(&k) = number.get(&n) {
            return k;
        }
        let node = self.t.nodes[n as usize];
        let word = if node.var == LEAF {
            (1 << 63) | node.lo as u64
        } else {
            let lo = self.emit(node.lo, number, words);
            let hi = self.emit(node.hi, number, words);
            (node.var as u64) << 40 | lo << 20 | hi
        };
        let k = number.len() as u64;
        number.insert(n, k);
        words.push(word);
        k
    }
}

/// A controller's decision diagram as the episode walks it: each step costs one comparison
/// per level instead of a walk over the program's code.
#[derive(Clone, Debug)]
pub(crate) struct Diagram {
    tests: Vec<Test>,
    roots: Vec<u32>,
}

/// A node of a [`Diagram`]: readings `a` ≤ `b` leads to `hi`, else `lo`; a leaf (`a` =
/// [`RETURN`]) returns terminal `lo`.
#[derive(Clone, Copy, Debug)]
struct Test {
    a: u16,
    b: u16,
    lo: u32,
    hi: u32,
}

/// Marks a leaf of a [`Diagram`].
const RETURN: u16 = u16::MAX;

impl Test {
    /// A leaf returning terminal `t`.
    fn leaf(t: u32) -> Self {
        Test {
            a: RETURN,
            b: RETURN,
            lo: t,
            hi: t,
        }
    }

    /// The test of comparison `var` (reading `var / count` ≤ reading `var % count`).
    fn compare(var: usize, count: usize, lo: u32, hi: u32) -> Self {
        Test {
            a: (var / count) as u16,
            b: (var % count) as u16,
            lo,
            hi,
        }
    }
}

impl Diagram {
    /// The terminal(s) the controller returns for `readings`: both outputs of a two-output
    /// controller, else the one result twice (as the task's program path gives them).
    #[inline]
    pub(crate) fn decide(&self, readings: &[f32], out: &mut [u16; 2]) {
        out[0] = self.walk(self.roots[0], readings);
        out[1] = match self.roots.get(1) {
            Some(&r) => self.walk(r, readings),
            None => out[0],
        };
    }

    #[inline]
    fn walk(&self, mut n: u32, readings: &[f32]) -> u16 {
        loop {
            let t = self.tests[n as usize];
            if t.a == RETURN {
                return t.lo as u16;
            }
            n = if readings[t.a as usize] <= readings[t.b as usize] {
                t.hi
            } else {
                t.lo
            };
        }
    }

    /// The diagram a behaviour key describes (`count` terminals); none for a key of another
    /// kind.
    pub(crate) fn from_key(key: &[u64], count: usize) -> Option<Diagram> {
        let (&first, words) = key.split_first()?;
        if first != BEHAVIOUR {
            return None;
        }
        let mut tests = Vec::with_capacity(words.len());
        let mut roots = Vec::new();
        let mut words = words.iter();
        while let Some(&w) = words.next() {
            if w == ROOT {
                roots.push(*words.next()? as u32);
            } else if w >> 63 == 1 {
                tests.push(Test::leaf((w & 0xFFFF) as u32));
            } else {
                let (lo, hi) = (((w >> 20) & 0xFFFFF) as u32, (w & 0xFFFFF) as u32);
                tests.push(Test::compare((w >> 40) as usize, count, lo, hi));
            }
        }
        (!roots.is_empty()).then_some(Diagram { tests, roots })
    }

    /// The terminals whose readings some comparison reads (`compared`) and those some leaf
    /// returns (`returned`), over the nodes reachable from the roots.
    pub(crate) fn terminals(&self) -> (Vec<u16>, Vec<u16>) {
        let (mut compared, mut returned) = (Vec::new(), Vec::new());
        let mut seen = vec![false; self.tests.len()];
        let mut stack = self.roots.clone();
        while let Some(n) = stack.pop() {
            if std::mem::replace(&mut seen[n as usize], true) {
                continue;
            }
            let t = self.tests[n as usize];
            if t.a == RETURN {
                returned.push(t.lo as u16);
            } else {
                compared.extend([t.a, t.b]);
                stack.extend([t.lo, t.hi]);
            }
        }
        (compared, returned)
    }
}

/// The decision diagram of `p` driving a robot that takes `outputs` results a step; none when
/// it would be too large (the episode then runs the program).
pub(crate) fn diagram(terminals: &Terminals, p: &Phenotype, outputs: usize) -> Option<Diagram> {
    with_builder(terminals, |b| {
        let roots = b.outputs(p, outputs);
        if b.too_large || roots.is_empty() {
            return None;
        }
        let count = terminals.count;
        let tests = b.t.nodes.iter().map(|n| match n.var {
            LEAF => Test::leaf(n.lo),
            v => Test::compare(v as usize, count, n.lo, n.hi),
        });
        Some(Diagram {
            tests: tests.collect(),
            roots,
        })
    })
}

/// The behaviour key of `p` driving a robot that takes `outputs` results a step: its
/// decision diagram; none when the diagram would be too large (the cache then goes by code).
pub(crate) fn behaviour_key(
    terminals: &Terminals,
    p: &Phenotype,
    outputs: usize,
) -> Option<Vec<u64>> {
    with_builder(terminals, |b| {
        let roots = b.outputs(p, outputs);
        (!b.too_large).then(|| b.words(&roots))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Algorithm;
    use crate::continuous::{TerminalSet, genome};
    use gep_core::{Chromosome, LinkerPrograms, Prng};
    use rand::{RngExt, SeedableRng};

    /// What the robot acts on: the program's output(s), as the task's `decide` takes them.
    fn decide(p: &Phenotype, readings: &[f32], outputs: usize) -> Vec<u16> {
        if outputs == 2 && p.outputs() == 2 {
            let mut out = [0u16; 2];
            p.eval_outputs(&DualPrimitives, readings, &mut out);
            out.to_vec()
        } else {
            vec![p.eval(&DualPrimitives, readings)]
        }
    }

    fn algorithms() -> Vec<(Algorithm, usize, usize, usize)> {
        let le = Algorithm::LinkerEvolution {
            set: vec!["IF".into(), "AND".into(), "OR".into()],
        };
        let mg = Algorithm::Multigenic {
            linker: "IF".into(),
        };
        let mgl = Algorithm::Multigenic {
            linker: "IF-L".into(),
        };
        let le_ifand = Algorithm::LinkerEvolution {
            set: vec!["IF".into(), "AND".into()],
        };
        // (algorithm, head, genes, outputs the robot takes)
        vec![
            (Algorithm::Unigenic, 8, 1, 1),
            (Algorithm::Unigenic, 20, 1, 1),
            (mg, 4, 2, 1),
            (le, 4, 2, 1),
            (mgl, 4, 2, 1),
            (le_ifand, 4, 2, 1),
            (Algorithm::Regulated, 4, 3, 1),
            (Algorithm::Independent, 6, 2, 2),
        ]
    }

    #[test]
    fn the_diagram_returns_what_the_program_returns() {
        let set = TerminalSet {
            energy: true,
            constants: vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
        };
        let mut rng = Prng::seed_from_u64(11);
        for (algorithm, head, genes, outputs) in algorithms() {
            let (terminals, genome) = genome(&algorithm, head, genes, &set).unwrap();
            let linkers = LinkerPrograms::new(&genome);
            let mut readings = terminals.readings();
            for _ in 0..300 {
                let c = Chromosome::random(&genome, &mut rng);
                let p = Phenotype::express(&genome, &linkers, &c);
                let key = behaviour_key(&terminals, &p, outputs)
                    .unwrap_or_else(|| panic!("{algorithm:?}: small programs get a diagram"));
                let diagram = super::diagram(&terminals, &p, outputs).unwrap();
                let from_key = Diagram::from_key(&key, terminals.count).unwrap();
                for _ in 0..200 {
                    // few distinct values, so that ties (a ≤ b both ways) occur
                    for r in readings[..8].iter_mut() {
                        *r = rng.random_range(0..6) as f32 * 0.1 + 0.1;
                    }
                    readings[terminals.near] = readings[..8].iter().copied().fold(9.0, f32::min);
                    readings[terminals.energy.unwrap()] = rng.random_range(0..8) as f32 * 0.1;
                    let want = decide(&p, &readings, outputs);
                    for d in [&diagram, &from_key] {
                        let mut out = [0u16; 2];
                        d.decide(&readings, &mut out);
                        assert_eq!(out[..want.len()], want[..], "{algorithm:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn code_that_decides_nothing_does_not_change_the_key() {
        let set = TerminalSet {
            energy: false,
            constants: vec![0.1, 0.2, 0.3],
        };
        let (terminals, genome) = genome(&Algorithm::Unigenic, 8, 1, &set).unwrap();
        let linkers = LinkerPrograms::new(&genome);
        let key = |e: &str| {
            let c = Chromosome::from_expressions(&[e], &genome, None).unwrap();
            behaviour_key(&terminals, &Phenotype::express(&genome, &linkers, &c), 1).unwrap()
        };
        // a comparison of two constants, equal branches, a reading against itself
        assert_eq!(key("IFLTE(0.1, 0.2, F, L)"), key("F"));
        assert_eq!(key("IFLTE(FL, L, R, R)"), key("R"));
        assert_eq!(key("IFLTE(L, L, F, B)"), key("F"));
        assert_eq!(
            key("IFLTE(F, 0.3, IFLTE(F, 0.3, L, B), R)"),
            key("IFLTE(F, 0.3, L, R)")
        );
        assert_ne!(key("IFLTE(F, 0.3, L, R)"), key("IFLTE(F, 0.2, L, R)"));
        assert_ne!(key("IFLTE(F, 0.3, L, R)"), key("IFLTE(F, 0.3, R, L)"));
    }
}
