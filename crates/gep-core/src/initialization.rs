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
