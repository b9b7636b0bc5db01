//! GP trees in prefix order, their Koza-style construction (full and grow), and their exact
//! encoding as a GEP gene: the tree read breadth-first is its Karva expression.

use rand::RngExt;

use crate::alphabet::{Alphabet, Symbol};
use crate::chromosome::Chromosome;
use crate::genome::Genome;
use crate::karva::{Arities, orf_len_by};
use crate::rng::Prng;

/// A program tree: symbols in prefix (depth-first, left to right) order.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Tree {
    /// The nodes in prefix order.
    pub nodes: Vec<Symbol>,
}

/// The function symbols of genes' heads and the terminals of their tails (linker-only
/// symbols are not GP primitives).
fn primitives(a: &Alphabet) -> (Vec<Symbol>, Vec<Symbol>) {
    let functions = a
        .head_set()
        .iter()
        .copied()
        .filter(|&s| a.arity(s) > 0)
        .collect();
    (functions, a.tail_set().to_vec())
}

impl Tree {
    /// Number of nodes.
    pub fn size(&self) -> usize {
        self.nodes.len()
    }

    /// One past the last node of the subtree rooted at node `i`.
    pub fn subtree_end(&self, a: &Alphabet, i: usize) -> usize {
        let ar = Arities::of(a);
        let mut open = 1usize;
        let mut j = i;
        while open > 0 {
            open = open - 1 + ar.get(self.nodes[j]);
            j += 1;
        }
        j
    }

    /// The depth of every node (the root at 0).
    pub fn depths(&self, a: &Alphabet) -> Vec<usize> {
        let mut out = Vec::with_capacity(self.nodes.len());
        self.walk_depths(&Arities::of(a), |d| out.push(d));
        out
    }

    /// Calls `visit` with the depth of each node in prefix order.
    #[inline]
    fn walk_depths(&self, ar: &Arities, mut visit: impl FnMut(usize)) {
        // remaining children of each open ancestor
        let mut stack: Vec<usize> = Vec::new();
        for &s in &self.nodes {
            visit(stack.len());
            if let Some(top) = stack.last_mut() {
                *top -= 1;
            }
            let n = ar.get(s);
            if n > 0 {
                stack.push(n);
            }
            while stack.last() == Some(&0) {
                stack.pop();
            }
        }
    }

    /// The depth of the deepest node (a lone terminal has depth 0, as in Koza and DEAP).
    pub fn depth(&self, a: &Alphabet) -> usize {
        let mut deepest = 0;
        self.walk_depths(&Arities::of(a), |d| deepest = deepest.max(d));
        deepest
    }

    /// A tree whose every branch reaches `depth` (Koza's full method).
    pub fn full(a: &Alphabet, depth: usize, rng: &mut Prng) -> Tree {
        Self::build(a, depth, depth, false, rng)
    }

    /// A tree of at most `depth` whose nodes from `min` on are drawn from all primitives
    /// (Koza's grow method; `min` as DEAP's `genGrow`).
    pub fn grow(a: &Alphabet, min: usize, depth: usize, rng: &mut Prng) -> Tree {
        Self::build(a, min, depth, true, rng)
    }

    fn build(a: &Alphabet, min: usize, depth: usize, grow: bool, rng: &mut Prng) -> Tree {
        let (functions, terminals) = primitives(a);
        let ratio = terminals.len() as f64 / (terminals.len() + functions.len()) as f64;
        let mut nodes = Vec::new();
        let mut stack = vec![0usize];
        while let Some(d) = stack.pop() {
            let leaf =
                functions.is_empty() || d >= depth || (grow && d >= min && rng.random_bool(ratio));
            let set = if leaf { &terminals } else { &functions };
            let s = set[rng.random_range(0..set.len())];
            nodes.push(s);
            for _ in 0..a.arity(s) {
                stack.push(d + 1);
            }
        }
        Tree { nodes }
    }

    /// The tree read breadth-first: its Karva expression (the ORF of a GEP gene).
    pub fn karva(&self, a: &Alphabet) -> Vec<Symbol> {
        let ar = Arities::of(a);
        let n = self.nodes.len();
        // end[i]: one past the last node of the subtree at i (prefix order), from the back
        let mut end = vec![0usize; n];
        let mut ends: Vec<usize> = Vec::with_capacity(n);
        for i in (0..n).rev() {
            let k = ar.get(self.nodes[i]);
            end[i] = if k == 0 {
                i + 1
            } else {
                let last = ends[ends.len() - k];
                ends.truncate(ends.len() - k);
                last
            };
            ends.push(end[i]);
        }
        // breadth first: the children of i start at i + 1, each after the previous one's end
        let mut order = Vec::with_capacity(n);
        order.push(0usize);
        let mut k = 0;
        while k < order.len() {
            let i = order[k];
            let mut c = i + 1;
            for _ in 0..ar.get(self.nodes[i]) {
                order.push(c);
                c = end[c];
            }
            k += 1;
        }
        order.into_iter().map(|j| self.nodes[j]).collect()
    }

    /// The tree of a Karva expression (the ORF of `gene`; what follows it is ignored).
    pub fn from_karva(a: &Alphabet, gene: &[Symbol]) -> Tree {
        let ar = Arities::of(a);
        let len = orf_len_by(gene, |s| ar.get(s));
        // first child of each node in the breadth-first listing
        let mut first = Vec::with_capacity(len);
        let mut next = 1;
        for &s in &gene[..len] {
            first.push(next);
            next += ar.get(s);
        }
        let mut nodes = Vec::with_capacity(len);
        let mut stack = vec![0usize];
        while let Some(j) = stack.pop() {
            let s = gene[j];
            nodes.push(s);
            for c in (0..ar.get(s)).rev() {
                stack.push(first[j] + c);
            }
        }
        Tree { nodes }
    }

    /// The tree as a one-gene chromosome of `genome` (head at least the tree's size): its
    /// Karva expression, padded with the first terminal.
    pub fn to_chromosome(&self, genome: &Genome) -> Chromosome {
        let a = genome.alphabet();
        let mut symbols = self.karva(a);
        symbols.resize(genome.gene().len(), a.tail_set()[0]);
        Chromosome {
            symbols,
            linker: None,
            constants: Vec::new(),
        }
    }

    /// The tree a one-gene chromosome encodes.
    pub fn from_chromosome(genome: &Genome, c: &Chromosome) -> Tree {
        Tree::from_karva(genome.alphabet(), c.gene(genome, 0))
    }

    /// Replaces the subtree at node `i` by `sub`.
    pub fn replace(&self, a: &Alphabet, i: usize, sub: &[Symbol]) -> Tree {
        let end = self.subtree_end(a, i);
        let mut nodes = Vec::with_capacity(self.nodes.len() - (end - i) + sub.len());
        nodes.extend_from_slice(&self.nodes[..i]);
        nodes.extend_from_slice(sub);
        nodes.extend_from_slice(&self.nodes[end..]);
        Tree { nodes }
    }

    /// The tree as an expression, e.g. `If(F, MF, ML)`.
    pub fn expression(&self, a: &Alphabet) -> String {
        fn go(t: &Tree, a: &Alphabet, i: &mut usize, out: &mut String) {
            let s = t.nodes[*i];
            *i += 1;
            out.push_str(a.name(s));
            let n = a.arity(s);
            if n > 0 {
                out.push('(');
                for k in 0..n {
                    if k > 0 {
                        out.push_str(", ");
                    }
                    go(t, a, i, out);
                }
                out.push(')');
            }
        }
        let mut out = String::new();
        go(self, a, &mut 0, &mut out);
        out
    }
}
