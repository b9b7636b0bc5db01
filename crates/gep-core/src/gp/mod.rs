//! Koza-style tree GP beside GEP, for baselines: ramped half-and-half initialisation, subtree
//! crossover with depth and size limits, run by the same [`Engine`](crate::Engine) (selection,
//! elitism, parallel cached evaluation, records, seeding, resume).
//!
//! GEP's types know nothing of trees: a tree travels through the engine as a one-gene
//! chromosome whose gene is the tree's Karva expression (its breadth-first reading), so a GP
//! tree and the GEP phenotype of the same expression are the same program, evaluated by the
//! same code. The gene's head is the node limit; [`carrier`] builds that genome.
//!
//! ```
//! use std::sync::Arc;
//! use gep_core::*;
//! use gep_core::gp::{self, GpConfig, TreeGp};
//! // grow the longest expression under the limits: reward the number of nodes
//! struct Size;
//! impl Problem for Size {
//!     fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 { p.size() as f64 }
//! }
//! let a = Alphabet::builder().function("+", 2).terminal("x", TerminalKind::Input).build()?;
//! let gp = GpConfig { max_nodes: 15, max_depth: 3, init_depth: [1, 2], ..GpConfig::default() };
//! let genome = gp::carrier(a, &gp)?;
//! let config = EngineConfig {
//!     population: 30,
//!     generations: 20,
//!     selection: Selection::Tournament(TournamentSize::Absolute(7)),
//!     elitism: 0,
//!     ..EngineConfig::default()
//! };
//! let mut engine = Engine::builder(genome, Size, config, 1)
//!     .variation(Arc::new(TreeGp::new(gp)))
//!     .build()?;
//! let last = engine.run(|_| {}).unwrap();
//! assert_eq!(last.best, 15.0, "a full binary tree of depth 3");
//! # Ok::<(), gep_core::GepError>(())
//! ```

mod tree;

pub use tree::Tree;

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::alphabet::Alphabet;
use crate::chromosome::Chromosome;
use crate::engine::Variation;
use crate::error::GepError;
use crate::genome::Genome;
use crate::linking::Linking;
use crate::rng::{Prng, Purpose, stream};

/// Tree GP's parameters (Koza's defaults where Lazarus & Hu are silent).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpConfig {
    /// The most nodes a tree may have. Default 100 (Lazarus & Hu).
    pub max_nodes: usize,
    /// The deepest a tree may be (a lone terminal has depth 0). Default 10.
    pub max_depth: usize,
    /// Depths of the initial trees, ramped from the first to the second. Default 2 to 6 (Koza).
    pub init_depth: [usize; 2],
    /// Probability that a pair of selected parents is crossed; otherwise both are reproduced.
    /// Default 0.9 (Koza).
    pub crossover: f64,
    /// Probability that a crossover point is a function node (else a terminal). Default 0.9.
    pub function_points: f64,
}

impl Default for GpConfig {
    fn default() -> Self {
        GpConfig {
            max_nodes: 100,
            max_depth: 10,
            init_depth: [2, 6],
            crossover: 0.9,
            function_points: 0.9,
        }
    }
}

impl GpConfig {
    /// Checks the parameters against each other.
    pub fn check(&self) -> Result<(), GepError> {
        let bad = |key, reason: String| Err(GepError::Parameter { key, reason });
        let [lo, hi] = self.init_depth;
        if lo > hi || hi > self.max_depth {
            return bad(
                "gp.init_depth",
                format!(
                    "[{lo}, {hi}] must rise and stay within max_depth {}",
                    self.max_depth
                ),
            );
        }
        if self.max_nodes == 0 {
            return bad("gp.max_nodes", "must be at least 1".into());
        }
        for (key, p) in [
            ("gp.crossover", self.crossover),
            ("gp.function_points", self.function_points),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return bad(key, format!("{p} must be a probability in [0, 1]"));
            }
        }
        Ok(())
    }
}

/// The one-gene genome whose head holds any tree within the limits.
pub fn carrier(alphabet: Alphabet, config: &GpConfig) -> Result<Genome, GepError> {
    config.check()?;
    Genome::new(alphabet, config.max_nodes, 1, Linking::Independent)
}

/// Tree GP as an engine's variation: ramped half-and-half, then subtree crossover only.
#[derive(Clone, Debug)]
pub struct TreeGp {
    config: GpConfig,
}

impl TreeGp {
    /// Tree GP with these parameters.
    pub fn new(config: GpConfig) -> Self {
        TreeGp { config }
    }

    /// The parameters.
    pub fn config(&self) -> &GpConfig {
        &self.config
    }

    /// Individual `i` of a ramped half-and-half population: even indices full, odd ones grow,
    /// the depth ramped over the configured range. A tree beyond the node limit is drawn
    /// again; after 10 misses at one depth, one level shallower.
    pub fn ramped(&self, a: &Alphabet, i: usize, rng: &mut Prng) -> Tree {
        let [lo, hi] = self.config.init_depth;
        let mut depth = lo + (i / 2) % (hi - lo + 1);
        let mut misses = 0usize;
        loop {
            let t = if i.is_multiple_of(2) {
                Tree::full(a, depth, rng)
            } else {
                Tree::grow(a, lo.min(depth), depth, rng)
            };
            if t.size() <= self.config.max_nodes {
                return t;
            }
            misses += 1;
            if misses.is_multiple_of(10) && depth > 0 {
                depth -= 1;
            }
        }
    }

    /// A crossover point of `t`: a function node with probability `function_points` (when it
    /// has one), else a terminal.
    fn point(&self, a: &Alphabet, t: &Tree, rng: &mut Prng) -> usize {
        let want_function = rng.random_bool(self.config.function_points);
        let nodes: Vec<usize> = (0..t.size())
            .filter(|&i| (a.arity(t.nodes[i]) > 0) == want_function)
            .collect();
        if nodes.is_empty() {
            rng.random_range(0..t.size())
        } else {
            nodes[rng.random_range(0..nodes.len())]
        }
    }

    /// Subtree crossover: each child takes the other's subtree at its crossover point; a child
    /// beyond the depth or size limit is replaced by its parent (reproduction).
    pub fn crossover(&self, a: &Alphabet, x: &Tree, y: &Tree, rng: &mut Prng) -> (Tree, Tree) {
        let (i, j) = (self.point(a, x, rng), self.point(a, y, rng));
        let (sx, sy) = (
            &x.nodes[i..x.subtree_end(a, i)],
            &y.nodes[j..y.subtree_end(a, j)],
        );
        let within = |t: Tree, parent: &Tree| {
            if t.size() <= self.config.max_nodes && t.depth(a) <= self.config.max_depth {
                t
            } else {
                parent.clone()
            }
        };
        (
            within(x.replace(a, i, sy), x),
            within(y.replace(a, j, sx), y),
        )
    }
}

impl Variation for TreeGp {
    fn initial(&self, genome: &Genome, population: usize, seed: u64) -> Vec<Chromosome> {
        (0..population)
            .map(|i| {
                let mut rng = stream(seed, 0, i as u64, Purpose::Init);
                self.ramped(genome.alphabet(), i, &mut rng)
                    .to_chromosome(genome)
            })
            .collect()
    }

    fn vary(&self, genome: &Genome, next: &mut [Chromosome], elitism: usize, seed: u64, g: u64) {
        let a = genome.alphabet();
        let n = next.len();
        let mut k = elitism;
        while k + 1 < n {
            let mut rng = stream(seed, g, k as u64, Purpose::OnePoint);
            if rng.random_bool(self.config.crossover) {
                let x = Tree::from_chromosome(genome, &next[k]);
                let y = Tree::from_chromosome(genome, &next[k + 1]);
                let (cx, cy) = self.crossover(a, &x, &y, &mut rng);
                next[k] = cx.to_chromosome(genome);
                next[k + 1] = cy.to_chromosome(genome);
            }
            k += 2;
        }
    }

    fn description(&self) -> String {
        "tree GP".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alphabet::TerminalKind;
    use crate::phenotype::{LinkerPrograms, Phenotype};
    use rand::SeedableRng;

    fn grid_like() -> Alphabet {
        Alphabet::builder()
            .function("If", 3)
            .function("And", 2)
            .function("Not", 1)
            .terminal("F", TerminalKind::Input)
            .terminal("L", TerminalKind::Input)
            .terminal("MF", TerminalKind::Action)
            .build()
            .unwrap()
    }

    fn t(a: &Alphabet, names: &[&str]) -> Tree {
        Tree {
            nodes: names.iter().map(|n| a.symbol(n).unwrap()).collect(),
        }
    }

    #[test]
    fn depth_size_and_subtrees_of_a_hand_made_tree() {
        let a = grid_like();
        // If(F, And(L, MF), Not(F))
        let x = t(&a, &["If", "F", "And", "L", "MF", "Not", "F"]);
        assert_eq!(x.size(), 7);
        assert_eq!(x.depths(&a), [0, 1, 1, 2, 2, 1, 2]);
        assert_eq!(x.depth(&a), 2);
        assert_eq!(x.subtree_end(&a, 2), 5);
        assert_eq!(x.expression(&a), "If(F, And(L, MF), Not(F))");
        let names: Vec<&str> = x.karva(&a).iter().map(|&s| a.name(s)).collect();
        assert_eq!(names, ["If", "F", "And", "Not", "L", "MF", "F"]);
        assert_eq!(Tree::from_karva(&a, &x.karva(&a)), x);
    }

    #[test]
    fn a_tree_and_its_gep_phenotype_are_the_same_program() {
        let a = grid_like();
        let gp = GpConfig::default();
        let genome = carrier(a.clone(), &gp).unwrap();
        let linkers = LinkerPrograms::new(&genome);
        let tool = TreeGp::new(gp);
        for i in 0..200 {
            let mut rng = Prng::seed_from_u64(i);
            let x = tool.ramped(&a, i as usize, &mut rng);
            let c = x.to_chromosome(&genome);
            c.validate(&genome).unwrap();
            let p = Phenotype::express(&genome, &linkers, &c);
            assert_eq!(p.size(), x.size());
            assert_eq!(p.expression(&a), x.expression(&a));
            assert_eq!(Tree::from_chromosome(&genome, &c), x);
        }
    }

    #[test]
    fn ramped_half_and_half_spans_the_depths_half_full_half_grow() {
        let a = grid_like();
        let tool = TreeGp::new(GpConfig::default());
        let mut full = 0;
        let mut full_at_depth = 0;
        let mut depths = [0usize; 7];
        for i in 0..1000 {
            let mut rng = Prng::seed_from_u64(i as u64);
            let x = tool.ramped(&a, i, &mut rng);
            let d = x.depth(&a);
            let want = 2 + (i / 2) % 5;
            assert!(x.size() <= 100);
            if i % 2 == 0 {
                // beyond 100 nodes a full tree is drawn again, shallower after 10 misses
                assert!(d <= want, "a full tree reaches at most its depth");
                for (dd, &s) in x.depths(&a).iter().zip(&x.nodes) {
                    assert_eq!(a.arity(s) == 0, *dd == d, "full: leaves only at the bottom");
                }
                full += 1;
                full_at_depth += usize::from(d == want);
            } else {
                assert!(d <= want, "grow: depth {d} within ..={want}");
            }
            depths[d] += 1;
        }
        assert_eq!(full, 500);
        assert!(full_at_depth > 300, "most full trees fit: {full_at_depth}");
        assert!(depths[2..=6].iter().all(|&n| n > 0), "{depths:?}");
    }

    #[test]
    fn crossover_never_breaks_the_limits_and_keeps_parents_when_it_would() {
        let a = grid_like();
        let gp = GpConfig {
            max_nodes: 30,
            max_depth: 6,
            ..GpConfig::default()
        };
        let tool = TreeGp::new(gp);
        let mut rng = Prng::seed_from_u64(3);
        let mut pop: Vec<Tree> = (0..40)
            .map(|i| tool.ramped(&a, i, &mut rng))
            .filter(|t| t.size() <= 30)
            .collect();
        let mut kept = 0;
        for _ in 0..2000 {
            let i = rng.random_range(0..pop.len());
            let j = rng.random_range(0..pop.len());
            let (x, y) = tool.crossover(&a, &pop[i], &pop[j], &mut rng);
            for (child, parent) in [(&x, &pop[i]), (&y, &pop[j])] {
                assert!(child.size() <= 30 && child.depth(&a) <= 6);
                kept += usize::from(child == parent);
            }
            pop[i] = x;
            pop[j] = y;
        }
        assert!(kept > 0, "some crossovers would break a limit");
    }

    #[test]
    fn crossover_swaps_the_chosen_subtrees() {
        let a = grid_like();
        let tool = TreeGp::new(GpConfig {
            function_points: 1.0,
            ..GpConfig::default()
        });
        // each parent has one function node, its root: the children are the swapped trees
        let x = t(&a, &["Not", "F"]);
        let y = t(&a, &["And", "L", "MF"]);
        let (cx, cy) = tool.crossover(&a, &x, &y, &mut Prng::seed_from_u64(0));
        assert_eq!((cx, cy), (y, x));
    }
}
