//! How the initial population's gene heads are drawn: uniformly from the head set (Ferreira's
//! "random generation"), or with a function at the root and/or half functions, half
//! terminals, as many GEP tools do. Mutation always keeps its uniform draws.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::alphabet::{Alphabet, Symbol, SymbolKind};
use crate::rng::Prng;

/// How the heads of the initial population are drawn (`[evolution] init`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Initialization {
    /// Every head position uniformly from the head set (functions and terminals alike).
    #[default]
    Uniform,
    /// A function at the root of each gene, the rest of the head uniform.
    RootFunction,
    /// Every head position a function or a head terminal with probability ½ each.
    HalfFunctions,
    /// A function at the root, the rest of the head half functions, half terminals.
    RootFunctionHalf,
}

/// The head set split into its functions and its terminals.
#[derive(Clone, Debug)]
pub(crate) struct HeadDraw<'a> {
    all: &'a [Symbol],
    functions: Vec<Symbol>,
    terminals: Vec<Symbol>,
    init: Initialization,
}

impl<'a> HeadDraw<'a> {
    /// The draws of `init` over `alphabet`'s head set.
    pub(crate) fn new(alphabet: &'a Alphabet, init: Initialization) -> Self {
        let all = alphabet.head_set();
        let (functions, terminals) = all
            .iter()
            .partition(|&&s| matches!(alphabet.kind(s), SymbolKind::Function(_)));
        HeadDraw {
            all,
            functions,
            terminals,
            init,
        }
    }

    /// The symbol at head position `pos`.
    pub(crate) fn draw(&self, pos: usize, rng: &mut Prng) -> Symbol {
        use Initialization::*;
        let root = pos == 0 && matches!(self.init, RootFunction | RootFunctionHalf);
        let half = matches!(self.init, HalfFunctions | RootFunctionHalf);
        let set: &[Symbol] = if self.functions.is_empty() || self.terminals.is_empty() {
            self.all
        } else if root {
            &self.functions
        } else if half {
            if rng.random_bool(0.5) {
                &self.functions
            } else {
                &self.terminals
            }
        } else {
            self.all
        };
        set[rng.random_range(0..set.len())]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Chromosome, Genome, Linking, TerminalKind};
    use rand::SeedableRng;

    fn genome() -> Genome {
        // 4 functions and 12 terminals: a uniform head is 25% functions
        let mut b = Alphabet::builder();
        for f in ["a", "b", "c", "d"] {
            b = b.function(f, 2);
        }
        for t in 0..12 {
            b = b.terminal(&format!("t{t}"), TerminalKind::Input);
        }
        Genome::new(b.build().unwrap(), 10, 2, Linking::Independent).unwrap()
    }

    /// The share of functions at the root and at the other head positions.
    fn shares(init: Initialization) -> (f64, f64) {
        let g = genome();
        let mut rng = Prng::seed_from_u64(9);
        let (mut root, mut rest, n) = (0usize, 0usize, 4000);
        for _ in 0..n {
            let c = Chromosome::random_with(&g, init, &mut rng);
            for gene in 0..2 {
                let head = &c.gene(&g, gene)[..10];
                let fun = |s: &Symbol| g.alphabet().arity(*s) > 0;
                root += usize::from(fun(&head[0]));
                rest += head[1..].iter().filter(|s| fun(s)).count();
            }
        }
        (
            root as f64 / (2 * n) as f64,
            rest as f64 / (2 * n * 9) as f64,
        )
    }

    #[test]
    fn each_initialisation_draws_its_share_of_functions() {
        let close = |a: f64, b: f64| (a - b).abs() < 0.015;
        let (root, rest) = shares(Initialization::Uniform);
        assert!(close(root, 0.25) && close(rest, 0.25), "{root} {rest}");
        let (root, rest) = shares(Initialization::RootFunction);
        assert!(root == 1.0 && close(rest, 0.25), "{root} {rest}");
        let (root, rest) = shares(Initialization::HalfFunctions);
        assert!(close(root, 0.5) && close(rest, 0.5), "{root} {rest}");
        let (root, rest) = shares(Initialization::RootFunctionHalf);
        assert!(root == 1.0 && close(rest, 0.5), "{root} {rest}");
    }

    #[test]
    fn uniform_draws_are_those_of_chromosome_random() {
        let g = genome();
        let a = Chromosome::random(&g, &mut Prng::seed_from_u64(3));
        let b = Chromosome::random_with(&g, Initialization::Uniform, &mut Prng::seed_from_u64(3));
        assert_eq!(a, b);
    }
}
