//! Grid controllers: the genome of each algorithm, and a phenotype turned into a sensor-mask
//! → move table filled lazily (a program is a pure function of the 8-bit mask).

use gep_core::{Genome, LinkerTemplate, Phenotype, RegulatorRule};
use serde::{Deserialize, Serialize};

use super::semantics::{ACTIONS, GridPrimitives, Move, TRUE, alphabet};
use crate::algorithm::Algorithm;
use crate::error::SimError;

/// How mgGEP-RG's regulator picks the structural gene from the value it returns (the study
/// says the regulator's result selects gene 2 or gene 3, not how).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RegulatorReading {
    /// By the value's class: a move → gene 2; anything else (a sensor, a bare 0/1) → gene 3.
    #[default]
    Action,
    /// By the value read as a condition, as the IF linker reads F: 0 → gene 2, 1 → gene 3 (a
    /// move reads as 0, as If, And and Or read it).
    Truth,
}

impl RegulatorReading {
    pub(super) fn is_default(&self) -> bool {
        *self == RegulatorReading::default()
    }
}

/// The genome of an algorithm on the grid: `genes` genes of head `head`.
///
/// Named linkers: `IF` = If(F, g2, g1) (nothing ahead runs gene 1, an obstacle ahead gene 2,
/// as the study's chapter 4 states it), `IF-OBSTACLE-G1` = If(F, g1, g2) (the earlier
/// reading), `AND` = And(g1, g2),
/// `OR` = Or(g1, g2); any other text is parsed as a template. The regulator sends an action
/// to gene 2 and anything else (a sensor, a bare 0/1) to gene 3.
pub fn genome(algorithm: &Algorithm, head: usize, genes: usize) -> Result<Genome, SimError> {
    genome_with(algorithm, head, genes, RegulatorReading::Action)
}

/// As [`genome`], with the regulator's routing read as `reading` says.
pub fn genome_with(
    algorithm: &Algorithm,
    head: usize,
    genes: usize,
    reading: RegulatorReading,
) -> Result<Genome, SimError> {
    let a = alphabet();
    let template = |name: &str| -> Result<LinkerTemplate, SimError> {
        let text = match name {
            "IF" | "If" => "If(F, g2, g1)",
            "IF-OBSTACLE-G1" => "If(F, g1, g2)",
            "AND" | "And" => "And(g1, g2)",
            "OR" | "Or" => "Or(g1, g2)",
            other => other,
        };
        Ok(LinkerTemplate::parse(name, text, &a)?)
    };
    let regulator = || match reading {
        RegulatorReading::Action => {
            let actions = ACTIONS
                .iter()
                .map(|n| a.symbol(n).expect("action"))
                .collect();
            RegulatorRule {
                routes: vec![(actions, 1)],
                otherwise: 2,
            }
        }
        RegulatorReading::Truth => RegulatorRule {
            routes: vec![(vec![TRUE], 2)],
            otherwise: 1,
        },
    };
    let single = Err("independent outputs drive two wheels; the grid robot has one move a step");
    let linking = algorithm.linking(genes, template, regulator, single)?;
    Ok(Genome::new(a, head, genes, linking)?)
}

/// A phenotype as a grid controller: the move (and active gene) for each sensor mask,
/// computed on first use and remembered.
pub struct GridController<'p> {
    /// None: every mask's move is known (a network's table).
    phenotype: Option<&'p Phenotype>,
    table: [u8; 256],
}

const UNKNOWN: u8 = 0xFF;

impl<'p> GridController<'p> {
    /// A controller for `phenotype` (of a genome from [`genome`]).
    pub fn new(phenotype: &'p Phenotype) -> Self {
        GridController {
            phenotype: Some(phenotype),
            table: [UNKNOWN; 256],
        }
    }

    /// A controller whose move for mask m is `moves(m)` (a [`Move`] as its index, 4 for no
    /// action), every mask known in advance (gene 0).
    pub fn of_moves(moves: impl Fn(u8) -> u8) -> GridController<'static> {
        GridController {
            phenotype: None,
            table: std::array::from_fn(|m| moves(m as u8) & 7),
        }
    }

    /// Takes the move of `mask` as known (`code`: a [`Move`] as its index, 4 for no action),
    /// so that the program is not run for it; its gene reads as 0.
    pub(crate) fn know(&mut self, mask: u8, code: u8) {
        self.table[mask as usize] = code;
    }

    /// The move for a sensor mask (`None`: the program returned no action) and the gene
    /// that produced it.
    #[inline]
    pub fn decide(&mut self, mask: u8) -> (Option<Move>, usize) {
        let mut e = self.table[mask as usize];
        if e == UNKNOWN
            && let Some(p) = self.phenotype
        {
            let (v, gene) = p.eval_traced(&GridPrimitives, &mask);
            let m = v.action().map_or(4, |m| m as u8);
            e = m | ((gene.min(31) as u8) << 3);
            self.table[mask as usize] = e;
        }
        let m = e & 7;
        ((m < 4).then(|| Move::ALL[m as usize]), (e >> 3) as usize)
    }
}
