//! Ferreira's genetic operators, one file per family, and the rates that drive them.

mod inversion;
mod mutation;
mod recombination;
mod transposition;

pub use inversion::{dc_inversion, dc_inversion_at, inversion, inversion_at};
pub use mutation::{mutate, mutate_constants, mutate_with};
pub use recombination::{
    gene_recombination, gene_recombination_at, one_point, one_point_at, two_point, two_point_at,
};
pub use transposition::{
    dc_transposition, gene_transposition, gene_transposition_at, is_transposition,
    is_transposition_at, ris_transposition, ris_transposition_at,
};

use serde::{Deserialize, Serialize};

use crate::error::GepError;

/// Point-mutation rate: per position, or an expected number of mutations per chromosome.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MutationRate {
    /// Each position changes with this probability.
    Rate(f64),
    /// k mutations per chromosome: p = k / (genes × (h + t)), over heads and tails (the Dc
    /// domains have their own rate, [`Rates::dc_mutation`]).
    PerChromosome(f64),
}

impl MutationRate {
    /// The per-position probability for a chromosome of `len` head and tail symbols.
    pub fn per_position(&self, len: usize) -> f64 {
        match *self {
            MutationRate::Rate(p) => p,
            MutationRate::PerChromosome(k) => (k / len.max(1) as f64).min(1.0),
        }
    }
}

/// Every operator rate of a GEP run (each applied to an individual with its own rate).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Rates {
    /// Point mutation of heads, tails and the linker. Default: 2 per chromosome.
    pub mutation: MutationRate,
    /// Point mutation of the Dc domains (GEP-RNC), per position. Default: none, i.e. the
    /// per-position rate of `mutation`.
    pub dc_mutation: Option<f64>,
    /// Inversion rate (a head segment reversed). Default 0.1 (Ferreira, GeneXproTools); the
    /// study does not use it.
    pub inversion: f64,
    /// Dc-specific inversion rate (GEP-RNC). Default 0.1.
    pub dc_inversion: f64,
    /// IS transposition rate. Default 0.1.
    pub is: f64,
    /// RIS transposition rate. Default 0.1.
    pub ris: f64,
    /// Transposon lengths for IS, RIS and Dc transposition. Default {1, 2, 3}.
    pub transposon_lengths: Vec<usize>,
    /// Gene transposition rate. Default 0.1 (no effect on one gene).
    pub gene_transposition: f64,
    /// One-point recombination rate. Default 0.7.
    pub one_point: f64,
    /// Two-point recombination rate. Default 0.2.
    pub two_point: f64,
    /// Gene recombination rate. Default 0.1 (no effect on one gene).
    pub gene_recombination: f64,
    /// Per-constant mutation rate of random numerical constants. Default 0.01.
    pub constant_mutation: f64,
    /// Dc-specific transposition rate. Default 0.1.
    pub dc_transposition: f64,
}

impl Default for Rates {
    fn default() -> Self {
        Rates {
            mutation: MutationRate::PerChromosome(2.0),
            dc_mutation: None,
            inversion: 0.1,
            dc_inversion: 0.1,
            is: 0.1,
            ris: 0.1,
            transposon_lengths: vec![1, 2, 3],
            gene_transposition: 0.1,
            one_point: 0.7,
            two_point: 0.2,
            gene_recombination: 0.1,
            constant_mutation: 0.01,
            dc_transposition: 0.1,
        }
    }
}

impl Rates {
    /// Checks that every rate is a probability and the transposon lengths are usable.
    pub fn check(&self) -> Result<(), GepError> {
        let probs: [(&'static str, f64); 12] = [
            (
                "rates.mutation",
                match self.mutation {
                    MutationRate::Rate(p) => p,
                    MutationRate::PerChromosome(_) => 0.0,
                },
            ),
            ("rates.dc_mutation", self.dc_mutation.unwrap_or(0.0)),
            ("rates.inversion", self.inversion),
            ("rates.dc_inversion", self.dc_inversion),
            ("rates.is", self.is),
            ("rates.ris", self.ris),
            ("rates.gene_transposition", self.gene_transposition),
            ("rates.one_point", self.one_point),
            ("rates.two_point", self.two_point),
            ("rates.gene_recombination", self.gene_recombination),
            ("rates.constant_mutation", self.constant_mutation),
            ("rates.dc_transposition", self.dc_transposition),
        ];
        for (key, p) in probs {
            if !(0.0..=1.0).contains(&p) {
                return Err(GepError::Parameter {
                    key,
                    reason: format!("{p} is not a probability in [0, 1]"),
                });
            }
        }
        if let MutationRate::PerChromosome(k) = self.mutation
            && !(k >= 0.0 && k.is_finite())
        {
            return Err(GepError::Parameter {
                key: "rates.mutation",
                reason: format!("{k} mutations per chromosome must be finite and >= 0"),
            });
        }
        if self.transposon_lengths.is_empty() || self.transposon_lengths.contains(&0) {
            return Err(GepError::Parameter {
                key: "rates.transposon_lengths",
                reason: "needs at least one length, all >= 1".into(),
            });
        }
        Ok(())
    }
}
