//! Karva decoding: a gene read breadth-first into its ORF, laid out as a compact program in
//! which every function's children are contiguous.

use crate::alphabet::is_rnc;
use crate::alphabet::{Alphabet, FunctionId, Symbol, SymbolKind, TerminalId};
use crate::gene::GeneLayout;
use crate::linking::{LinkerTemplate, TemplateNode};

/// One node of a decoded program.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Op {
    /// A function; its `arity` children start at node index `children`.
    Function {
        /// The function.
        id: FunctionId,
        /// Number of children.
        arity: u16,
        /// Index of the first child in the program.
        children: u32,
    },
    /// A terminal of the alphabet (an input, action or dual terminal).
    Terminal(TerminalId),
    /// A terminal of kind [`TerminalKind::Constant`](crate::TerminalKind::Constant) and its
    /// value; evaluated by [`Primitives::fixed_constant`](crate::Primitives::fixed_constant).
    FixedConstant(TerminalId, f64),
    /// A random numerical constant, taken from the gene's constants via its Dc domain.
    Constant(f64),
    /// The result of gene `i` (in linker programs only).
    Gene(u16),
}

/// Length of the ORF (open reading frame) of a gene's coding part.
#[inline]
pub fn orf_len(alphabet: &Alphabet, coding: &[Symbol]) -> usize {
    orf_len_by(coding, |s| alphabet.arity(s))
}

/// [`orf_len`] with each symbol's arity given by `arity`.
#[inline]
pub(crate) fn orf_len_by(coding: &[Symbol], arity: impl Fn(Symbol) -> usize) -> usize {
    let mut end = 1;
    let mut k = 0;
    while k < end {
        end += arity(coding[k]);
        k += 1;
    }
    end
}

/// Decodes one gene and appends its ORF to `ops`; returns the ORF length.
///
/// The j-th `?` of the ORF takes the constant indexed by the j-th Dc symbol (Ferreira).
pub fn decode_gene(
    alphabet: &Alphabet,
    layout: GeneLayout,
    gene: &[Symbol],
    constants: &[f64],
    ops: &mut Vec<Op>,
) -> usize {
    decode_with(&SymbolTable::new(alphabet), layout, gene, constants, ops)
}

/// Each symbol's arity (0 for terminals), looked up by symbol: one load instead of a branch
/// on the symbol's kind.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Arities(Vec<u16>);

impl Arities {
    /// The arities of `alphabet`'s symbols.
    pub(crate) fn of(alphabet: &Alphabet) -> Self {
        Arities(
            (0..alphabet.len() as u16)
                .map(|s| alphabet.arity(Symbol(s)) as u16)
                .collect(),
        )
    }

    /// The arity of symbol `s`.
    #[inline]
    pub(crate) fn get(&self, s: Symbol) -> usize {
        usize::from(self.0[s.0 as usize])
    }
}

/// What Karva decoding needs of each symbol of an alphabet, looked up by symbol.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct SymbolTable {
    /// Each symbol's arity.
    arities: Arities,
    /// Each symbol's function (unused for terminals).
    functions: Vec<FunctionId>,
    /// Each terminal's node: the same wherever it stands, but for a random constant
    /// (`Op::Constant`, its value read through the Dc domain); unused for functions.
    leaves: Vec<Op>,
}

impl SymbolTable {
    /// The table of `alphabet`'s symbols.
    pub(crate) fn new(alphabet: &Alphabet) -> Self {
        let symbols = (0..alphabet.len() as u16).map(Symbol);
        let kinds: Vec<SymbolKind> = symbols.clone().map(|s| alphabet.kind(s)).collect();
        let arities = Arities::of(alphabet);
        let functions = kinds
            .iter()
            .map(|k| match k {
                SymbolKind::Function(f) => *f,
                SymbolKind::Terminal(_) => FunctionId(0),
            })
            .collect();
        let leaves = symbols
            .zip(&kinds)
            .map(|(s, k)| match k {
                SymbolKind::Terminal(_) if is_rnc(alphabet, s) => Op::Constant(0.0),
                SymbolKind::Terminal(t) => terminal_op(alphabet, *t),
                SymbolKind::Function(_) => Op::Gene(0),
            })
            .collect();
        SymbolTable {
            arities,
            functions,
            leaves,
        }
    }

    #[inline]
    fn arity(&self, s: Symbol) -> usize {
        self.arities.get(s)
    }

    /// The node of symbol `s` whose children (for a function) start at `children`.
    #[inline]
    fn node(&self, s: usize, children: u32) -> Op {
        let arity = self.arities.0[s];
        let function = Op::Function {
            id: self.functions[s],
            arity,
            children,
        };
        // chosen by arity alone, without a branch on the symbol's kind
        if arity > 0 { function } else { self.leaves[s] }
    }
}

/// [`decode_gene`] with the alphabet's symbol table built once.
pub(crate) fn decode_with(
    table: &SymbolTable,
    layout: GeneLayout,
    gene: &[Symbol],
    constants: &[f64],
    ops: &mut Vec<Op>,
) -> usize {
    let coding = &gene[..layout.coding_len()];
    let end = orf_len_by(coding, |s| table.arity(s));
    let mut next_child = (ops.len() + 1) as u32;
    let mut dc = layout.coding_len();
    ops.extend(coding[..end].iter().map(|s| {
        let node = table.node(s.0 as usize, next_child);
        next_child += u32::from(table.arities.0[s.0 as usize]);
        match node {
            // the j-th random constant of the ORF takes the constant of the j-th Dc symbol
            Op::Constant(_) => {
                let c = constants
                    .get(gene.get(dc).map_or(0, |d| d.0 as usize))
                    .copied()
                    .unwrap_or(0.0);
                dc += 1;
                Op::Constant(c)
            }
            other => other,
        }
    }));
    end
}

/// The node of terminal `t`: its value itself for a constant, a call for a gene reference
/// (homeotic genes), else the terminal.
fn terminal_op(alphabet: &Alphabet, t: TerminalId) -> Op {
    match alphabet.terminals()[t.0 as usize].kind {
        crate::TerminalKind::Constant(v) => Op::FixedConstant(t, v),
        crate::TerminalKind::Gene(g) => Op::Gene(g),
        _ => Op::Terminal(t),
    }
}

/// The breadth-first (Karva) order of a tree given in prefix order by its nodes' arities,
/// and each node's children (prefix indices).
pub(crate) fn breadth_first(arities: &[usize]) -> (Vec<usize>, Vec<Vec<usize>>) {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); arities.len()];
    let mut stack: Vec<(usize, usize)> = Vec::new(); // (node, children still to read)
    for (i, &a) in arities.iter().enumerate() {
        if let Some((parent, left)) = stack.last_mut() {
            children[*parent].push(i);
            *left -= 1;
        }
        while matches!(stack.last(), Some((_, 0))) {
            stack.pop();
        }
        if a > 0 {
            stack.push((i, a));
        }
    }
    let mut order = vec![0usize];
    let mut k = 0;
    while k < order.len() {
        order.extend(children[order[k]].iter().copied());
        k += 1;
    }
    (order, children)
}

/// Lays a linker template out as a program fragment whose child indices are relative to the
/// fragment's start.
pub fn template_ops(alphabet: &Alphabet, template: &LinkerTemplate) -> Vec<Op> {
    let nodes = &template.nodes;
    let arity = |n: &TemplateNode| match n {
        TemplateNode::Symbol(s) => alphabet.arity(*s),
        TemplateNode::Gene(_) => 0,
    };
    let arities: Vec<usize> = nodes.iter().map(arity).collect();
    let (order, children) = breadth_first(&arities);
    let mut ops = Vec::with_capacity(order.len());
    let mut next_child = 1;
    for &i in &order {
        ops.push(match nodes[i] {
            TemplateNode::Gene(g) => Op::Gene(g),
            TemplateNode::Symbol(s) => match alphabet.kind(s) {
                SymbolKind::Function(f) => {
                    let a = children[i].len();
                    let op = Op::Function {
                        id: f,
                        arity: a as u16,
                        children: next_child as u32,
                    };
                    next_child += a;
                    op
                }
                SymbolKind::Terminal(t) => terminal_op(alphabet, t),
            },
        });
    }
    ops
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alphabet::TerminalKind;
    use crate::alphabet::tests::abc;

    #[test]
    fn ferreiras_example_decodes_breadth_first() {
        // gene +*ab2abc2 → ORF +*ab2 → (b·2)+a
        let a = abc();
        let gene: Vec<Symbol> = "+*ab2abc2"
            .chars()
            .map(|c| a.symbol(&c.to_string()).unwrap())
            .collect();
        let layout = GeneLayout::new(4, 2, false).unwrap();
        let mut ops = Vec::new();
        let n = decode_gene(&a, layout, &gene, &[], &mut ops);
        assert_eq!(n, 5);
        let t = |name: &str| Op::Terminal(a.terminal(name).unwrap());
        assert_eq!(
            ops,
            vec![
                Op::Function {
                    id: FunctionId(0),
                    arity: 2,
                    children: 1
                },
                Op::Function {
                    id: FunctionId(1),
                    arity: 2,
                    children: 3
                },
                t("a"),
                t("b"),
                Op::FixedConstant(a.terminal("2").unwrap(), 2.0),
            ]
        );
    }

    #[test]
    fn random_constants_take_the_dc_domains_constants_in_orf_order() {
        let a = Alphabet::builder()
            .function("+", 2)
            .terminal("x", TerminalKind::Input)
            .terminal("?", TerminalKind::RandomConstant)
            .terminal("2", TerminalKind::Constant(2.0))
            .build()
            .unwrap();
        // head +?+, tail x?2x, Dc 2 0 1 1: ORF +?+x?, the first ? reads Dc[0] = 2, the second
        // Dc[1] = 0
        let sym = |name: &str| a.symbol(name).unwrap();
        let mut gene: Vec<Symbol> = ["+", "?", "+", "x", "?", "2", "x"].map(sym).to_vec();
        gene.extend([2, 0, 1, 1].map(Symbol));
        let layout = GeneLayout::new(3, 2, true).unwrap();
        let mut ops = vec![Op::Gene(7)];
        let n = decode_gene(&a, layout, &gene, &[0.5, 1.5, 2.5], &mut ops);
        assert_eq!(n, 5);
        let function = |children| Op::Function {
            id: FunctionId(0),
            arity: 2,
            children,
        };
        let x = Op::Terminal(a.terminal("x").unwrap());
        let expected = [Op::Gene(7), function(2), Op::Constant(2.5), function(4), x];
        assert_eq!(
            ops[..5],
            expected,
            "children counted from where the ORF starts"
        );
        assert_eq!(ops[5], Op::Constant(0.5));
    }

    #[test]
    fn terminal_root_is_a_one_node_program() {
        let a = abc();
        let gene: Vec<Symbol> = "a+*bcabc2"
            .chars()
            .map(|c| a.symbol(&c.to_string()).unwrap())
            .collect();
        assert_eq!(orf_len(&a, &gene), 1);
    }

    #[test]
    fn templates_get_contiguous_children() {
        let a = Alphabet::builder()
            .function("If", 3)
            .function("Or", 2)
            .terminal("F", TerminalKind::Input)
            .build()
            .unwrap();
        let t = LinkerTemplate::parse("x", "Or(If(F, g1, g2), g3)", &a).unwrap();
        let ops = template_ops(&a, &t);
        assert_eq!(
            ops,
            vec![
                Op::Function {
                    id: FunctionId(1),
                    arity: 2,
                    children: 1
                },
                Op::Function {
                    id: FunctionId(0),
                    arity: 3,
                    children: 3
                },
                Op::Gene(2),
                Op::Terminal(TerminalId(0)),
                Op::Gene(0),
                Op::Gene(1),
            ]
        );
    }
}
