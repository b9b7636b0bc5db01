//! The GEP algorithms of the study, independent of the world they control.

use gep_core::{LinkerTemplate, Linking, RegulatorRule};
use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// How a controller's chromosome is organised.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Algorithm {
    /// ugGEP: one gene.
    Unigenic,
    /// mgGEP: several genes joined by a fixed linker, named by the world (`IF`, `OR`, ...)
    /// or written as a template such as `If(F, g1, g2)`.
    Multigenic {
        /// The linker's name or template.
        linker: String,
    },
    /// mgGEP-LE: the linker is a symbol of the chromosome, drawn from this linking set.
    LinkerEvolution {
        /// Names or templates of the linking set.
        set: Vec<String>,
    },
    /// mgGEP-RG: gene 1 is a regulator that picks one structural gene.
    Regulated,
    /// One output per gene (the two wheels of differential drive).
    Independent,
}

impl Algorithm {
    /// The study's short name of the algorithm.
    pub fn label(&self) -> String {
        match self {
            Algorithm::Unigenic => "ugGEP".into(),
            Algorithm::Multigenic { linker } => format!("mgGEP({linker})"),
            Algorithm::LinkerEvolution { set } => format!("mgGEP-LE{{{}}}", set.join(",")),
            Algorithm::Regulated => "mgGEP-RG".into(),
            Algorithm::Independent => "mgGEP-multi-output".into(),
        }
    }
}

impl Algorithm {
    /// The linking of this algorithm for `genes` genes: the world resolves linker names
    /// (`template`) and gives its regulator rule; `independent` says whether the world's robot
    /// takes one output per gene.
    pub fn linking(
        &self,
        genes: usize,
        template: impl Fn(&str) -> Result<LinkerTemplate, SimError>,
        regulator: impl FnOnce() -> RegulatorRule,
        independent: Result<(), &str>,
    ) -> Result<Linking, SimError> {
        Ok(match self {
            Algorithm::Unigenic if genes != 1 => {
                return Err(SimError::Controller(format!(
                    "ugGEP has one gene, not {genes}"
                )));
            }
            Algorithm::Unigenic => Linking::Independent,
            Algorithm::Multigenic { linker } => Linking::Fixed(template(linker)?),
            Algorithm::LinkerEvolution { set } => {
                Linking::Evolved(set.iter().map(|n| template(n)).collect::<Result<_, _>>()?)
            }
            Algorithm::Regulated => Linking::Regulated(regulator()),
            Algorithm::Independent => {
                independent.map_err(|why| SimError::Controller(why.to_string()))?;
                Linking::Independent
            }
        })
    }
}
