//! Evaluating expressed programs: the user's semantics behind the [`Primitives`] trait,
//! lazy argument access, and column-wise batch evaluation.

use std::cell::Cell;

use crate::alphabet::{FunctionId, Symbol, TerminalId};
use crate::karva::Op;

/// The meaning of an alphabet's symbols for one value type: what users implement.
///
/// Functions receive their arguments lazily through [`Args`], so a conditional evaluates
/// only the branch it takes. Evaluation is statically dispatched: `function` is usually a
/// `match` on a [`FunctionTable`](crate::FunctionTable) entry (looked up by name, so the
/// alphabet's order does not matter) or on the function's index.
///
/// Every method but [`fixed_constant`](Primitives::fixed_constant) is required, `symbol_of`
/// included, so that the regulator of mgGEP-RG cannot be left routing by default:
///
/// ```compile_fail
/// use gep_core::*;
/// struct Arith;
/// impl Primitives for Arith {
///     type Value = f64;
///     type Env = f64;
///     fn terminal(&self, _t: TerminalId, x: &f64) -> f64 { *x }
///     fn constant(&self, c: f64) -> f64 { c }
///     fn function(&self, _f: FunctionId, a: &Args<'_, Self>) -> f64 { a.get(0) + a.get(1) }
///     // no symbol_of: does not compile
/// }
/// ```
pub trait Primitives: Sized {
    /// The value a program computes (f64, bool, a bit mask, a returned terminal, ...).
    type Value: Copy;
    /// What terminals are read from (one fitness case, a robot's sensor readings, ...).
    type Env: ?Sized;

    /// The value of a terminal.
    fn terminal(&self, t: TerminalId, env: &Self::Env) -> Self::Value;

    /// The value of a constant: a random numerical constant, or (by default) a terminal of
    /// kind [`TerminalKind::Constant`](crate::TerminalKind::Constant).
    fn constant(&self, c: f64) -> Self::Value;

    /// The value of terminal `t` of kind `Constant(value)`: by default `constant(value)`,
    /// so `terminal` is never called for constants. Semantics whose values name terminals
    /// (a dual "returned terminal" type) override it.
    #[inline]
    fn fixed_constant(&self, _t: TerminalId, value: f64, _env: &Self::Env) -> Self::Value {
        self.constant(value)
    }

    /// Applies function `f`; `args.get(i)` evaluates argument `i` when asked.
    fn function(&self, f: FunctionId, args: &Args<'_, Self>) -> Self::Value;

    /// The symbol a value stands for, if any: the regulator gene of mgGEP-RG routes by it
    /// (a value that names no symbol goes to the rule's `otherwise` gene). Required, so that
    /// semantics used with a regulator cannot forget it; return `None` where values are plain
    /// numbers.
    fn symbol_of(&self, value: &Self::Value) -> Option<Symbol>;
}

/// Column-wise semantics: every node is computed over all fitness cases at once.
pub trait BatchPrimitives: Primitives {
    /// The fitness cases (e.g. one column per variable).
    type Cases: ?Sized;

    /// Fills `out` with terminal `t` over all cases.
    fn terminal_column(&self, t: TerminalId, cases: &Self::Cases, out: &mut [Self::Value]);

    /// Applies `f` to its argument columns (`children` holds arity × `out.len()` values,
    /// argument after argument) into `out`.
    fn function_column(&self, f: FunctionId, children: &[Self::Value], out: &mut [Self::Value]);
}

/// Lazy access to a function's arguments during evaluation.
pub struct Args<'a, P: Primitives> {
    ev: &'a Evaluator<'a, P>,
    first: u32,
    arity: u16,
}

impl<'a, P: Primitives> Args<'a, P> {
    /// Evaluates argument `i` (0-based).
    #[inline]
    pub fn get(&self, i: usize) -> P::Value {
        debug_assert!(i < self.arity as usize);
        self.ev.node(self.first as usize + i)
    }

    /// Number of arguments.
    #[inline]
    pub fn len(&self) -> usize {
        self.arity as usize
    }

    /// Whether the function takes no argument (never, for a valid alphabet).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.arity == 0
    }

    /// The environment terminals are read from.
    #[inline]
    pub fn env(&self) -> &P::Env {
        self.ev.env
    }

    /// The semantics in use.
    #[inline]
    pub fn primitives(&self) -> &P {
        self.ev.prims
    }
}

/// Walks a program, node by node, for one environment.
pub(crate) struct Evaluator<'a, P: Primitives> {
    pub(crate) ops: &'a [Op],
    pub(crate) roots: &'a [u32],
    pub(crate) prims: &'a P,
    pub(crate) env: &'a P::Env,
    pub(crate) active: Cell<u16>,
}

impl<'a, P: Primitives> Evaluator<'a, P> {
    #[inline]
    pub(crate) fn node(&self, k: usize) -> P::Value {
        match self.ops[k] {
            Op::Function {
                id,
                arity,
                children,
            } => self.prims.function(
                id,
                &Args {
                    ev: self,
                    first: children,
                    arity,
                },
            ),
            Op::Terminal(t) => self.prims.terminal(t, self.env),
            Op::FixedConstant(t, v) => self.prims.fixed_constant(t, v, self.env),
            Op::Constant(c) => self.prims.constant(c),
            Op::Gene(g) => {
                let v = self.node(self.roots[g as usize] as usize);
                self.active.set(g);
                v
            }
        }
    }
}

/// Evaluates `ops[range]` column-wise into `scratch` (rows of `n` values, one per node);
/// `roots` gives each gene's root row for [`Op::Gene`] nodes.
pub(crate) fn eval_range_columns<B: BatchPrimitives>(
    ops: &[Op],
    range: std::ops::Range<usize>,
    roots: &[u32],
    prims: &B,
    cases: &B::Cases,
    n: usize,
    scratch: &mut [B::Value],
) {
    for k in range.rev() {
        match ops[k] {
            Op::Function {
                id,
                arity,
                children,
            } => {
                let c = children as usize;
                let (lo, hi) = scratch.split_at_mut(c * n);
                prims.function_column(id, &hi[..arity as usize * n], &mut lo[k * n..(k + 1) * n]);
            }
            Op::Terminal(t) => prims.terminal_column(t, cases, &mut scratch[k * n..(k + 1) * n]),
            Op::Constant(c) | Op::FixedConstant(_, c) => {
                scratch[k * n..(k + 1) * n].fill(prims.constant(c));
            }
            Op::Gene(g) => {
                let r = roots[g as usize] as usize;
                scratch.copy_within(r * n..(r + 1) * n, k * n);
            }
        }
    }
}
