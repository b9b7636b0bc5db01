//! Errors of gep-core.

use thiserror::Error;

/// What can go wrong when building or decoding GEP structures.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum GepError {
    /// The alphabet is inconsistent.
    #[error("alphabet: {0}")]
    Alphabet(String),
    /// The genome (gene layout, gene count, linking, constants) is inconsistent.
    #[error("genome: {0}")]
    Genome(String),
    /// A linker template could not be parsed.
    #[error("linker template {template:?}: {reason}")]
    Template {
        /// The template text.
        template: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A chromosome does not fit its genome.
    #[error("chromosome: {0}")]
    Chromosome(String),
    /// An engine parameter is out of range.
    #[error("parameter {key}: {reason}")]
    Parameter {
        /// The parameter's name.
        key: &'static str,
        /// What is wrong and what is allowed.
        reason: String,
    },
}
