//! Continuous controllers: the genome of each algorithm with the continuous linkers, the
//! foraging coordinations and the regulator rule.

use gep_core::{Genome, LinkerTemplate, RegulatorRule};

use super::semantics::{TerminalSet, Terminals, constant_name};
use crate::algorithm::Algorithm;
use crate::error::SimError;

/// The template of a named continuous linker (any other text is parsed as a template).
///
/// `IF`: front ≤ 0.5 m → gene 1, else gene 2; `IF-L` (mgGEP(L)): left ≤ 0.5 m → gene 1;
/// `OR`: value(gene 1) ≤ 0.5 → gene 1, else gene 2; `AND`: value(gene 1) > 0.5 → gene 1,
/// else gene 2; the foraging coordinations (near = the smallest reading ≤ 0.5 m):
/// `OA`: near → g1, else battery ≤ 0.5 → g2, else g3; `ENERGY`: battery ≤ 0.5 → g1, else
/// near → g2, else g3; `CASCADED`: battery ≤ 0.5 → (near → g1, else g2), else g3.
pub fn linker_template(name: &str) -> &str {
    match name {
        "IF" | "If" => "IFLTE(F, 0.5, g1, g2)",
        "IF-L" => "IFLTE(L, 0.5, g1, g2)",
        "OR" | "Or" => "IFLTE(g1, 0.5, g1, g2)",
        "AND" | "And" => "IFLTE(g1, 0.5, g2, g1)",
        "OA" => "IFLTE(NEAR, 0.5, g1, IFLTE(E, 0.5, g2, g3))",
        "ENERGY" => "IFLTE(E, 0.5, g1, IFLTE(NEAR, 0.5, g2, g3))",
        "CASCADED" => "IFLTE(E, 0.5, IFLTE(NEAR, 0.5, g1, g2), g3)",
        other => other,
    }
}

/// The terminals and genome of an algorithm in the continuous worlds.
///
/// The regulator (mgGEP-RG) sends F, FL, FR, L and the constants 0.1, 0.2, 0.3 to gene 2,
/// anything else to gene 3.
pub fn genome(
    algorithm: &Algorithm,
    head: usize,
    genes: usize,
    set: &TerminalSet,
) -> Result<(Terminals, Genome), SimError> {
    let terminals = Terminals::new(set)?;
    let a = &terminals.alphabet;
    let template = |name: &str| -> Result<LinkerTemplate, SimError> {
        let text = linker_template(name);
        LinkerTemplate::parse(name, text, a).map_err(|e| {
            if terminals.energy.is_none() && text.contains("E,") {
                SimError::Controller(format!(
                    "linker {name} reads the battery E: turn the energy terminal on"
                ))
            } else {
                e.into()
            }
        })
    };
    let regulator = || {
        let mut names: Vec<String> = ["F", "FL", "FR", "L"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        names.extend([0.1, 0.2, 0.3].iter().map(|&c| constant_name(c)));
        let symbols = names
            .iter()
            .filter_map(|n| a.symbol(n))
            .filter(|&s| a.in_head(s))
            .collect();
        RegulatorRule {
            routes: vec![(symbols, 1)],
            otherwise: 2,
        }
    };
    let linking = algorithm.linking(genes, template, regulator, Ok(()))?;
    let genome = Genome::new(terminals.alphabet.clone(), head, genes, linking)?;
    Ok((terminals, genome))
}
