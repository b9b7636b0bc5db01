//! How the genes of a chromosome combine: independent outputs, a fixed linker, an evolved
//! linker (mgGEP-LE) or a regulator gene (mgGEP-RG).

use serde::{Deserialize, Serialize};

use crate::alphabet::{Alphabet, Symbol, SymbolKind};
use crate::error::GepError;

/// One node of a linker template, in prefix order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TemplateNode {
    /// A symbol of the alphabet (function or terminal).
    Symbol(Symbol),
    /// The result of gene `i` (0-based).
    Gene(u16),
}

/// A linking function written over the alphabet and the genes, e.g. `If(F, g1, g2)` or
/// `+(g1, +(g2, g3))`; `g1` is the first gene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinkerTemplate {
    /// Name shown in records (the linking symbol of mgGEP-LE).
    pub name: String,
    /// The template's nodes in prefix order.
    pub nodes: Vec<TemplateNode>,
}

impl LinkerTemplate {
    /// Parses `text` (prefix calls such as `IFLTE(F, 0.5, g1, g2)`) against `alphabet`.
    ///
    /// ```
    /// use gep_core::{Alphabet, TerminalKind, LinkerTemplate};
    /// let a = Alphabet::builder().function("If", 3).terminal("F", TerminalKind::Input).build()?;
    /// let t = LinkerTemplate::parse("If", "If(F, g1, g2)", &a)?;
    /// assert_eq!(t.genes_used(), 2);
    /// # Ok::<(), gep_core::GepError>(())
    /// ```
    pub fn parse(name: &str, text: &str, alphabet: &Alphabet) -> Result<Self, GepError> {
        let tokens = tokenize(text);
        let mut nodes = Vec::new();
        let mut pos = 0;
        parse_node(&tokens, &mut pos, alphabet, &mut nodes).map_err(|reason| {
            GepError::Template {
                template: text.to_string(),
                reason,
            }
        })?;
        if pos != tokens.len() {
            return Err(GepError::Template {
                template: text.to_string(),
                reason: format!("unexpected {:?} after the expression", tokens[pos]),
            });
        }
        Ok(LinkerTemplate {
            name: name.to_string(),
            nodes,
        })
    }

    /// Folds a binary function over `genes` genes: `f(g1, f(g2, … gN))`.
    pub fn fold(name: &str, f: Symbol, genes: usize) -> Self {
        let mut nodes = Vec::new();
        for i in 0..genes.saturating_sub(1) {
            nodes.push(TemplateNode::Symbol(f));
            nodes.push(TemplateNode::Gene(i as u16));
        }
        nodes.push(TemplateNode::Gene(genes.saturating_sub(1) as u16));
        LinkerTemplate {
            name: name.to_string(),
            nodes,
        }
    }

    /// Number of genes the template reads (highest gene index + 1).
    pub fn genes_used(&self) -> usize {
        self.nodes
            .iter()
            .filter_map(|n| match n {
                TemplateNode::Gene(i) => Some(*i as usize + 1),
                TemplateNode::Symbol(_) => None,
            })
            .max()
            .unwrap_or(0)
    }
}

fn tokenize(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for c in text.chars() {
        if c == '(' || c == ')' || c == ',' || c.is_whitespace() {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            if !c.is_whitespace() {
                out.push(c.to_string());
            }
        } else {
            cur.push(c);
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn parse_node(
    tokens: &[String],
    pos: &mut usize,
    alphabet: &Alphabet,
    nodes: &mut Vec<TemplateNode>,
) -> Result<(), String> {
    let tok = tokens
        .get(*pos)
        .ok_or_else(|| "the expression ends too early".to_string())?;
    *pos += 1;
    if let Some(i) = gene_ref(tok) {
        nodes.push(TemplateNode::Gene(i));
        return Ok(());
    }
    let sym = alphabet
        .symbol(tok)
        .ok_or_else(|| format!("{tok:?} is neither a symbol of the alphabet nor a gene g1..gN"))?;
    nodes.push(TemplateNode::Symbol(sym));
    if let SymbolKind::Function(_) = alphabet.kind(sym) {
        let arity = alphabet.arity(sym);
        expect(tokens, pos, "(", tok)?;
        let count = || format!("{tok} takes {arity} arguments");
        for k in 0..arity {
            if k > 0 {
                expect(tokens, pos, ",", tok).map_err(|_| count())?;
            }
            parse_node(tokens, pos, alphabet, nodes)?;
        }
        expect(tokens, pos, ")", tok).map_err(|_| count())?;
    }
    Ok(())
}

fn gene_ref(tok: &str) -> Option<u16> {
    let n: u16 = tok.strip_prefix('g')?.parse().ok()?;
    n.checked_sub(1)
}

fn expect(tokens: &[String], pos: &mut usize, what: &str, after: &str) -> Result<(), String> {
    match tokens.get(*pos) {
        Some(t) if t == what => {
            *pos += 1;
            Ok(())
        }
        other => Err(format!(
            "expected {what:?} in {after}(...), found {other:?}"
        )),
    }
}

/// The regulator's routing rule (mgGEP-RG): the symbol that gene 0 returns picks the
/// structural gene that is executed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegulatorRule {
    /// Symbol sets and the gene (0-based, ≥ 1) each one selects; the first match wins.
    pub routes: Vec<(Vec<Symbol>, usize)>,
    /// The gene selected when the returned value matches no set (or is no symbol).
    pub otherwise: usize,
}

impl RegulatorRule {
    /// The structural gene for the symbol the regulator returned.
    #[inline]
    pub fn route(&self, returned: Option<Symbol>) -> usize {
        if let Some(s) = returned {
            for (set, gene) in &self.routes {
                if set.contains(&s) {
                    return *gene;
                }
            }
        }
        self.otherwise
    }
}

/// How the genes of a chromosome make the program's output(s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Linking {
    /// Gene i drives output i (a unigenic chromosome is the one-gene case).
    Independent,
    /// A fixed linking function over the genes' results.
    Fixed(LinkerTemplate),
    /// mgGEP-LE: each chromosome carries one linking symbol from this linking set.
    Evolved(Vec<LinkerTemplate>),
    /// mgGEP-RG: gene 0 is the regulator and picks one structural gene.
    Regulated(RegulatorRule),
    /// Ferreira's homeotic genes: the last `cells` genes are homeotic, their heads drawn
    /// from `functions` and the alphabet's [`TerminalKind::Gene`](crate::TerminalKind::Gene)
    /// references, their tails from the references; each homeotic gene (a cell) is an output
    /// that calls the conventional genes as automatically defined functions.
    Homeotic {
        /// Homeotic genes (cells), at the end of the chromosome.
        cells: usize,
        /// The functions homeotic heads may hold.
        functions: Vec<Symbol>,
    },
}

impl Linking {
    /// Size of the linking set (0 when the chromosome carries no linker symbol).
    pub fn linking_set_len(&self) -> usize {
        match self {
            Linking::Evolved(set) => set.len(),
            _ => 0,
        }
    }

    /// Checks the linking against the number of genes.
    pub fn check(&self, genes: usize) -> Result<(), GepError> {
        let bad = |m: String| Err(GepError::Genome(m));
        match self {
            Linking::Independent => Ok(()),
            Linking::Fixed(t) => check_template(t, genes),
            Linking::Evolved(set) => {
                if set.is_empty() {
                    return bad("mgGEP-LE needs a non-empty linking set".into());
                }
                if set.len() > u16::MAX as usize {
                    return bad("linking set too large".into());
                }
                set.iter().try_for_each(|t| check_template(t, genes))
            }
            Linking::Homeotic { cells, functions } => {
                if *cells == 0 || *cells >= genes {
                    return bad(format!(
                        "homeotic genes: {cells} cell(s) in {genes} genes; give 1 to {} cells, leaving conventional genes",
                        genes.saturating_sub(1)
                    ));
                }
                if functions.is_empty() {
                    return bad("homeotic genes need at least one linking function".into());
                }
                Ok(())
            }
            Linking::Regulated(rule) => {
                if genes < 3 {
                    return bad(format!(
                        "mgGEP-RG needs at least 3 genes (a regulator and two structural genes), got {genes}"
                    ));
                }
                let targets = rule.routes.iter().map(|r| r.1).chain([rule.otherwise]);
                for g in targets {
                    if g == 0 || g >= genes {
                        return bad(format!(
                            "regulator routes to gene {} but structural genes are 2..={genes}",
                            g + 1
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

fn check_template(t: &LinkerTemplate, genes: usize) -> Result<(), GepError> {
    if t.genes_used() > genes {
        return Err(GepError::Genome(format!(
            "linker {} reads gene {} but the chromosome has {genes} genes",
            t.name,
            t.genes_used()
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alphabet::TerminalKind;

    fn alphabet() -> Alphabet {
        Alphabet::builder()
            .function("If", 3)
            .function("Or", 2)
            .terminal("F", TerminalKind::Input)
            .terminal("MF", TerminalKind::Action)
            .build()
            .unwrap()
    }

    #[test]
    fn parses_templates_in_prefix_order() {
        let a = alphabet();
        let t = LinkerTemplate::parse("If", "If(F, g1, g2)", &a).unwrap();
        assert_eq!(
            t.nodes,
            vec![
                TemplateNode::Symbol(Symbol(0)),
                TemplateNode::Symbol(Symbol(2)),
                TemplateNode::Gene(0),
                TemplateNode::Gene(1)
            ]
        );
        let nested = LinkerTemplate::parse("x", "Or(g1, If(F, g2, g3))", &a).unwrap();
        assert_eq!(nested.genes_used(), 3);
    }

    #[test]
    fn bad_templates_say_why() {
        let a = alphabet();
        let e = LinkerTemplate::parse("x", "If(F, g1)", &a).unwrap_err();
        assert!(e.to_string().contains("3 arguments"), "{e}");
        let e = LinkerTemplate::parse("x", "Xor(g1, g2)", &a).unwrap_err();
        assert!(e.to_string().contains("\"Xor\""), "{e}");
        assert!(LinkerTemplate::parse("x", "g1 g2", &a).is_err());
        assert!(LinkerTemplate::parse("x", "g0", &a).is_err());
    }

    #[test]
    fn fold_builds_a_right_chain() {
        let t = LinkerTemplate::fold("+", Symbol(1), 3);
        assert_eq!(t.nodes.len(), 5);
        assert_eq!(t.genes_used(), 3);
    }

    #[test]
    fn regulator_routes_by_symbol_set() {
        let rule = RegulatorRule {
            routes: vec![(vec![Symbol(3)], 1)],
            otherwise: 2,
        };
        assert_eq!(rule.route(Some(Symbol(3))), 1);
        assert_eq!(rule.route(Some(Symbol(2))), 2);
        assert_eq!(rule.route(None), 2);
        assert!(Linking::Regulated(rule.clone()).check(2).is_err());
        assert!(Linking::Regulated(rule).check(3).is_ok());
    }
}
