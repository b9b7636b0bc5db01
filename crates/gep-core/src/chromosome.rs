//! Chromosomes: equal-length genes, an optional linker symbol (mgGEP-LE) and each gene's
//! random constants.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::alphabet::Symbol;
use crate::error::GepError;
use crate::gene::Region;
use crate::genome::Genome;
use crate::initialization::{HeadDraw, Initialization};
use crate::linking::{LinkerTemplate, Linking, TemplateNode};
use crate::rng::Prng;

/// A chromosome: the genotype every operator works on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Chromosome {
    /// Gene symbols, gene after gene; each gene is head, tail, then its Dc domain (Dc symbols
    /// are indices into the gene's constants).
    pub symbols: Vec<Symbol>,
    /// The linking symbol (index into the linking set) of mgGEP-LE, else `None`.
    pub linker: Option<u16>,
    /// Each gene's random constants, gene after gene (empty without RNC).
    pub constants: Vec<f64>,
}

impl Chromosome {
    /// A random chromosome: heads uniformly from the head set, tails from the tail set.
    pub fn random(genome: &Genome, rng: &mut Prng) -> Self {
        Self::random_with(genome, Initialization::Uniform, rng)
    }

    /// A random chromosome whose heads are drawn as `init` says (tails and Dc domains as in
    /// [`Chromosome::random`]).
    ///
    /// ```
    /// use gep_core::*;
    /// use rand::SeedableRng;
    /// let a = Alphabet::builder().function("+", 2).terminal("x", TerminalKind::Input).build()?;
    /// let genome = Genome::new(a, 5, 3, Linking::Independent)?;
    /// let c = Chromosome::random_with(&genome, Initialization::RootFunction, &mut Prng::seed_from_u64(1));
    /// for g in 0..3 {
    ///     assert_eq!(c.gene(&genome, g)[0], Symbol(0), "every gene starts with +");
    /// }
    /// # Ok::<(), gep_core::GepError>(())
    /// ```
    pub fn random_with(genome: &Genome, init: Initialization, rng: &mut Prng) -> Self {
        let a = genome.alphabet();
        let layout = genome.gene();
        let head = HeadDraw::new(a, init);
        let mut symbols = Vec::with_capacity(genome.len());
        for g in 0..genome.genes() {
            let homeotic = genome.is_homeotic(g);
            for pos in 0..layout.len() {
                symbols.push(match layout.region(pos) {
                    Region::Head if homeotic => pick(genome.head_set_of(g), rng),
                    Region::Head => head.draw(pos, rng),
                    Region::Tail => pick(genome.tail_set_of(g), rng),
                    Region::Dc => Symbol(rng.random_range(0..genome.constants_per_gene()) as u16),
                });
            }
        }
        let linker = match genome.linking().linking_set_len() {
            0 => None,
            n => Some(rng.random_range(0..n) as u16),
        };
        let constants = match genome.rnc() {
            Some(c) => (0..genome.genes() * c.count).map(|_| c.draw(rng)).collect(),
            None => Vec::new(),
        };
        Chromosome {
            symbols,
            linker,
            constants,
        }
    }

    /// The symbols of gene `i` (head, tail and Dc domain).
    pub fn gene(&self, genome: &Genome, i: usize) -> &[Symbol] {
        let l = genome.gene().len();
        &self.symbols[i * l..(i + 1) * l]
    }

    /// The random constants of gene `i`.
    pub fn gene_constants(&self, genome: &Genome, i: usize) -> &[f64] {
        let c = genome.constants_per_gene();
        &self.constants[i * c..(i + 1) * c]
    }

    /// Checks that every symbol stands where the genome allows it.
    pub fn validate(&self, genome: &Genome) -> Result<(), GepError> {
        let layout = genome.gene();
        let err = |m: String| Err(GepError::Chromosome(m));
        if self.symbols.len() != genome.len() {
            return err(format!(
                "{} symbols, the genome needs {}",
                self.symbols.len(),
                genome.len()
            ));
        }
        if self.constants.len() != genome.genes() * genome.constants_per_gene() {
            return err(format!("{} random constants", self.constants.len()));
        }
        for (i, &s) in self.symbols.iter().enumerate() {
            let (g, pos) = (i / layout.len(), i % layout.len());
            let ok = match layout.region(pos) {
                Region::Head => genome.head_set_of(g).contains(&s),
                Region::Tail => genome.tail_set_of(g).contains(&s),
                Region::Dc => (s.0 as usize) < genome.constants_per_gene(),
            };
            if !ok {
                return err(format!(
                    "gene {} position {pos}: symbol {} may not stand in its {:?}",
                    g + 1,
                    s.0,
                    layout.region(pos)
                ));
            }
        }
        let n = genome.linking().linking_set_len();
        match (self.linker, n) {
            (None, 0) => Ok(()),
            (Some(l), n) if (l as usize) < n => Ok(()),
            (l, n) => err(format!("linker {l:?} for a linking set of {n}")),
        }
    }

    /// The genes as Karva strings (Ferreira's notation), joined by ` | `; the linking symbol
    /// follows ` @ ` in mgGEP-LE.
    ///
    /// Names are written without separators when all are one character (`+*ab2abc2`),
    /// else separated by spaces; Dc domains follow `:` as digits.
    pub fn to_karva(&self, genome: &Genome) -> String {
        let a = genome.alphabet();
        let layout = genome.gene();
        let sep = if a.single_char_names() { "" } else { " " };
        let mut genes = Vec::with_capacity(genome.genes());
        for g in 0..genome.genes() {
            let s = self.gene(genome, g);
            let coding: Vec<&str> = s[..layout.coding_len()]
                .iter()
                .map(|&x| a.name(x))
                .collect();
            let mut text = coding.join(sep);
            if layout.dc > 0 {
                let dc: Vec<String> = s[layout.coding_len()..]
                    .iter()
                    .map(|d| d.0.to_string())
                    .collect();
                text.push_str(" : ");
                text.push_str(&dc.join(" "));
            }
            genes.push(text);
        }
        let mut out = genes.join(" | ");
        if let (Some(l), Linking::Evolved(set)) = (self.linker, genome.linking()) {
            out.push_str(" @ ");
            out.push_str(&set[l as usize].name);
        }
        out
    }

    /// Parses the notation of [`Chromosome::to_karva`] (constants, if any, are given apart).
    ///
    /// ```
    /// use gep_core::{Alphabet, Chromosome, Genome, Linking, TerminalKind};
    /// let a = Alphabet::builder().function("+", 2).function("*", 2)
    ///     .terminal("a", TerminalKind::Input).terminal("b", TerminalKind::Input)
    ///     .terminal("c", TerminalKind::Input).terminal("2", TerminalKind::Constant(2.0))
    ///     .build()?;
    /// let genome = Genome::new(a, 4, 1, Linking::Independent)?;
    /// let c = Chromosome::parse("+*ab2abc2", &genome, Vec::new())?;
    /// assert_eq!(c.to_karva(&genome), "+*ab2abc2");
    /// # Ok::<(), gep_core::GepError>(())
    /// ```
    pub fn parse(text: &str, genome: &Genome, constants: Vec<f64>) -> Result<Self, GepError> {
        let a = genome.alphabet();
        let layout = genome.gene();
        let (genes_text, linker_text) = match text.split_once('@') {
            Some((g, l)) => (g, Some(l.trim())),
            None => (text, None),
        };
        let mut symbols = Vec::with_capacity(genome.len());
        let parts: Vec<&str> = genes_text.split('|').collect();
        if parts.len() != genome.genes() {
            return Err(GepError::Chromosome(format!(
                "{} gene(s) in {text:?} (genes are separated by |), the genome has {}",
                parts.len(),
                genome.genes()
            )));
        }
        for part in parts {
            let (coding, dc) = match part.split_once(':') {
                Some((c, d)) => (c, Some(d)),
                None => (part, None),
            };
            let tokens: Vec<String> = if coding.trim().contains(' ') || !a.single_char_names() {
                coding.split_whitespace().map(str::to_string).collect()
            } else {
                coding.trim().chars().map(|c| c.to_string()).collect()
            };
            if tokens.len() != layout.coding_len() {
                return Err(GepError::Chromosome(format!(
                    "gene {part:?} has {} symbols, head + tail is {}",
                    tokens.len(),
                    layout.coding_len()
                )));
            }
            for t in &tokens {
                let s = a
                    .symbol(t)
                    .ok_or_else(|| GepError::Chromosome(format!("unknown symbol {t:?}")))?;
                symbols.push(s);
            }
            let dc: Vec<&str> = dc
                .map(|d| d.split_whitespace().collect())
                .unwrap_or_default();
            if dc.len() != layout.dc {
                return Err(GepError::Chromosome(format!(
                    "gene {part:?} has a Dc domain of {}, the genome needs {}",
                    dc.len(),
                    layout.dc
                )));
            }
            for d in dc {
                let v: u16 = d
                    .parse()
                    .map_err(|_| GepError::Chromosome(format!("Dc symbol {d:?} is no index")))?;
                symbols.push(Symbol(v));
            }
        }
        let linker = linker_symbol(genome, linker_text)
            .map_err(|e| GepError::Chromosome(format!("{text:?}: {e}")))?;
        let c = Chromosome {
            symbols,
            linker,
            constants,
        };
        c.validate(genome)?;
        Ok(c)
    }
}

impl Chromosome {
    /// Writes expressions (prefix notation, e.g. `If(F, MF, ML)`) as Karva genes: each ORF
    /// in breadth-first order, the rest of the head and the tail padded with the first
    /// terminal allowed there; Dc domains and constants are zero. `linker` names the linking
    /// symbol of mgGEP-LE.
    ///
    /// ```
    /// use gep_core::{Alphabet, Chromosome, Genome, Linking, TerminalKind};
    /// let a = Alphabet::builder().function("+", 2).function("*", 2)
    ///     .terminal("a", TerminalKind::Input).terminal("b", TerminalKind::Input).build()?;
    /// let genome = Genome::new(a, 4, 1, Linking::Independent)?;
    /// let c = Chromosome::from_expressions(&["+(*(b, b), a)"], &genome, None)?;
    /// assert_eq!(c.to_karva(&genome), "+*abbaaaa");
    /// # Ok::<(), gep_core::GepError>(())
    /// ```
    pub fn from_expressions(
        expressions: &[&str],
        genome: &Genome,
        linker: Option<&str>,
    ) -> Result<Self, GepError> {
        let a = genome.alphabet();
        let layout = genome.gene();
        if expressions.len() != genome.genes() {
            return Err(GepError::Chromosome(format!(
                "{} expressions for {} genes",
                expressions.len(),
                genome.genes()
            )));
        }
        let err = |e: &str, m: String| GepError::Chromosome(format!("expression {e:?}: {m}"));
        let mut symbols = Vec::with_capacity(genome.len());
        for (g, e) in expressions.iter().enumerate() {
            let tail_pad = genome.tail_set_of(g)[0];
            let head_pad = genome
                .head_set_of(g)
                .iter()
                .copied()
                .find(|&s| a.arity(s) == 0)
                .unwrap_or(tail_pad);
            let t = LinkerTemplate::parse("", e, a)?;
            let prefix: Vec<Symbol> = t
                .nodes
                .iter()
                .map(|n| match n {
                    TemplateNode::Symbol(s) => Ok(*s),
                    TemplateNode::Gene(_) => {
                        Err(err(e, "gene references belong in linkers".into()))
                    }
                })
                .collect::<Result<_, _>>()?;
            let arities: Vec<usize> = prefix.iter().map(|&s| a.arity(s)).collect();
            let (order, _) = crate::karva::breadth_first(&arities);
            let orf: Vec<Symbol> = order.iter().map(|&i| prefix[i]).collect();
            if let Some(last) = orf.iter().rposition(|&s| a.arity(s) > 0)
                && last >= layout.head
            {
                return Err(err(e, format!("needs a head of at least {}", last + 1)));
            }
            if orf.len() > layout.coding_len() {
                return Err(err(e, format!("{} nodes exceed head + tail", orf.len())));
            }
            symbols.extend_from_slice(&orf);
            for pos in orf.len()..layout.coding_len() {
                symbols.push(if pos < layout.head {
                    head_pad
                } else {
                    tail_pad
                });
            }
            symbols.extend(std::iter::repeat_n(Symbol(0), layout.dc));
        }
        let linker = linker_symbol(genome, linker).map_err(GepError::Chromosome)?;
        let c = Chromosome {
            symbols,
            linker,
            constants: vec![0.0; genome.genes() * genome.constants_per_gene()],
        };
        c.validate(genome)?;
        Ok(c)
    }
}

/// The linking-set index of the linker named `name`; LE genomes need one, others none.
fn linker_symbol(genome: &Genome, name: Option<&str>) -> Result<Option<u16>, String> {
    match (name, genome.linking()) {
        (Some(name), Linking::Evolved(set)) => set
            .iter()
            .position(|t| t.name == name)
            .map(|i| Some(i as u16))
            .ok_or_else(|| format!("unknown linker {name:?}")),
        (None, Linking::Evolved(_)) => Err("mgGEP-LE needs a linking symbol (after '@')".into()),
        (Some(_), _) => {
            Err("a linking symbol is given but the genome does not evolve linkers".into())
        }
        (None, _) => Ok(None),
    }
}

#[inline]
fn pick(set: &[Symbol], rng: &mut Prng) -> Symbol {
    set[rng.random_range(0..set.len())]
}
