//! The genome: what every chromosome of a population shares (alphabet, gene layout, number of
//! genes, linking, random constants).

use std::sync::Arc;

use crate::alphabet::{Alphabet, Symbol, SymbolKind, TerminalKind, is_rnc};
use crate::constants::RncConfig;
use crate::error::GepError;
use crate::gene::GeneLayout;
use crate::karva::SymbolTable;
use crate::linking::Linking;

/// The shape shared by every chromosome of a population.
#[derive(Clone, Debug, PartialEq)]
pub struct Genome {
    alphabet: Arc<Alphabet>,
    gene: GeneLayout,
    genes: usize,
    linking: Linking,
    rnc: Option<RncConfig>,
    head_ok: Vec<bool>,
    homeotic: Option<HomeoticSets>,
    symbols: SymbolTable,
}

/// The symbol sets of homeotic genes.
#[derive(Clone, Debug, PartialEq)]
struct HomeoticSets {
    /// Index of the first homeotic gene.
    first: usize,
    head: Vec<Symbol>,
    tail: Vec<Symbol>,
    head_ok: Vec<bool>,
}

/// The sets of homeotic genes: `functions` and the gene references in heads, references in
/// tails; every reference must name a conventional gene.
fn homeotic_sets(
    a: &Alphabet,
    genes: usize,
    cells: usize,
    functions: &[Symbol],
) -> Result<HomeoticSets, GepError> {
    let first = genes - cells;
    let mut tail = Vec::new();
    for (i, t) in a.terminals().iter().enumerate() {
        if let TerminalKind::Gene(g) = t.kind {
            if g as usize >= first {
                return Err(GepError::Genome(format!(
                    "terminal {} refers to gene {}, but genes 1..={first} are the conventional ones",
                    t.name,
                    g + 1
                )));
            }
            tail.push(Symbol((a.functions().len() + i) as u16));
        }
    }
    if tail.is_empty() {
        return Err(GepError::Genome(
            "homeotic genes need TerminalKind::Gene terminals (linker_terminal(\"A1\", TerminalKind::Gene(0)))".into(),
        ));
    }
    for &f in functions {
        match a.kind(f) {
            SymbolKind::Function(_) if a.arity(f) <= a.max_arity() => {}
            _ => {
                return Err(GepError::Genome(format!(
                    "homeotic symbol {} must be a function of arity at most {}",
                    a.name(f),
                    a.max_arity()
                )));
            }
        }
    }
    let head: Vec<Symbol> = functions
        .iter()
        .copied()
        .chain(tail.iter().copied())
        .collect();
    let head_ok = (0..a.len() as u16)
        .map(|s| head.contains(&Symbol(s)))
        .collect();
    Ok(HomeoticSets {
        first,
        head,
        tail,
        head_ok,
    })
}

impl Genome {
    /// A genome of `genes` genes of head length `head`, combined by `linking`.
    pub fn new(
        alphabet: impl Into<Arc<Alphabet>>,
        head: usize,
        genes: usize,
        linking: Linking,
    ) -> Result<Self, GepError> {
        Self::with_constants(alphabet, head, genes, linking, None)
    }

    /// As [`Genome::new`], with random numerical constants (the alphabet needs a `?` terminal).
    pub fn with_constants(
        alphabet: impl Into<Arc<Alphabet>>,
        head: usize,
        genes: usize,
        linking: Linking,
        rnc: Option<RncConfig>,
    ) -> Result<Self, GepError> {
        let alphabet = alphabet.into();
        if genes == 0 {
            return Err(GepError::Genome(
                "a chromosome needs at least one gene".into(),
            ));
        }
        let has_q = alphabet.head_set().iter().any(|&s| is_rnc(&alphabet, s));
        match (&rnc, has_q) {
            (Some(c), true) => c.check()?,
            (Some(_), false) => {
                return Err(GepError::Genome(
                    "random constants are on but the alphabet has no '?' terminal in genes".into(),
                ));
            }
            (None, true) => {
                return Err(GepError::Genome(
                    "the alphabet has a '?' terminal but random constants are off".into(),
                ));
            }
            (None, false) => {}
        }
        linking.check(genes)?;
        let homeotic = match &linking {
            Linking::Homeotic { cells, functions } => {
                Some(homeotic_sets(&alphabet, genes, *cells, functions)?)
            }
            _ => None,
        };
        let gene = GeneLayout::new(head, alphabet.max_arity(), rnc.is_some())?;
        let head_ok = (0..alphabet.len() as u16)
            .map(|s| alphabet.in_head(Symbol(s)))
            .collect();
        Ok(Genome {
            symbols: SymbolTable::new(&alphabet),
            alphabet,
            gene,
            genes,
            linking,
            rnc,
            head_ok,
            homeotic,
        })
    }

    /// What decoding needs of each symbol of the alphabet.
    pub(crate) fn symbols(&self) -> &SymbolTable {
        &self.symbols
    }

    /// The alphabet.
    pub fn alphabet(&self) -> &Alphabet {
        &self.alphabet
    }

    /// The alphabet, shared.
    pub fn alphabet_arc(&self) -> &Arc<Alphabet> {
        &self.alphabet
    }

    /// The layout of every gene.
    pub fn gene(&self) -> GeneLayout {
        self.gene
    }

    /// Number of genes.
    pub fn genes(&self) -> usize {
        self.genes
    }

    /// How the genes combine.
    pub fn linking(&self) -> &Linking {
        &self.linking
    }

    /// Random numerical constants, when on.
    pub fn rnc(&self) -> Option<&RncConfig> {
        self.rnc.as_ref()
    }

    /// Constants per gene (0 without RNC).
    pub fn constants_per_gene(&self) -> usize {
        self.rnc.map_or(0, |c| c.count)
    }

    /// Gene symbols in a chromosome (genes × gene length, the linker not included): the
    /// length that "k mutations per chromosome" divides by.
    pub fn len(&self) -> usize {
        self.genes * self.gene.len()
    }

    /// Whether the chromosome would have no gene symbol (never for a built genome).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether a symbol may stand in gene `gene`'s head (fast look-up).
    #[inline]
    pub(crate) fn head_allows_in(&self, gene: usize, s: Symbol) -> bool {
        let ok = match &self.homeotic {
            Some(h) if gene >= h.first => &h.head_ok,
            _ => &self.head_ok,
        };
        ok.get(s.0 as usize).copied().unwrap_or(false)
    }

    /// The conventional genes (all but the homeotic ones): ADFs under homeotic linking.
    pub fn conventional_genes(&self) -> usize {
        self.homeotic.as_ref().map_or(self.genes, |h| h.first)
    }

    /// Whether gene `gene` is a homeotic gene.
    pub fn is_homeotic(&self, gene: usize) -> bool {
        gene >= self.conventional_genes()
    }

    /// The symbols gene `gene`'s head may hold.
    pub fn head_set_of(&self, gene: usize) -> &[Symbol] {
        match &self.homeotic {
            Some(h) if gene >= h.first => &h.head,
            _ => self.alphabet.head_set(),
        }
    }

    /// The symbols gene `gene`'s tail may hold.
    pub fn tail_set_of(&self, gene: usize) -> &[Symbol] {
        match &self.homeotic {
            Some(h) if gene >= h.first => &h.tail,
            _ => self.alphabet.tail_set(),
        }
    }
}
