//! The grid alphabet and its meaning: Boolean sensors, move actions, and If/And/Or/Not in
//! which an action returned by a first argument is passed straight through.

use gep_core::{
    Alphabet, Args, BatchPrimitives, FunctionId, Primitives, Symbol, TerminalId, TerminalKind,
};

/// Sensor names, in sensor-mask bit order: clockwise from the robot's front (from north
/// under the compass model).
pub const SENSORS: [&str; 8] = ["F", "FR", "R", "BR", "B", "BL", "L", "FL"];
/// Action names: move forward, back, right, left.
pub const ACTIONS: [&str; 4] = ["MF", "MB", "MR", "ML"];
/// Function names and arities.
pub const FUNCTIONS: [(&str, usize); 4] = [("If", 3), ("And", 2), ("Or", 2), ("Not", 1)];

/// A one-cell move.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Move {
    /// MF: one cell ahead (north under the compass model).
    Forward = 0,
    /// MB: one cell back (south).
    Back = 1,
    /// MR: one cell to the right (east).
    Right = 2,
    /// ML: one cell to the left (west).
    Left = 3,
}

impl Move {
    /// All moves, in action order.
    pub const ALL: [Move; 4] = [Move::Forward, Move::Back, Move::Right, Move::Left];

    /// Clockwise quarter turns from the robot's front to the direction of the move.
    #[inline]
    pub fn quarters(self) -> u8 {
        match self {
            Move::Forward => 0,
            Move::Right => 1,
            Move::Back => 2,
            Move::Left => 3,
        }
    }

    /// The action's name (MF, MB, MR, ML).
    pub fn name(self) -> &'static str {
        ACTIONS[self as usize]
    }
}

/// What a grid program or subtree returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridValue {
    /// A move command.
    Action(Move),
    /// A sensor terminal (index into [`SENSORS`]) and its reading.
    Sensor(u8, bool),
    /// A bare 0/1 computed by And, Or or Not.
    Bit(bool),
}

impl Default for GridValue {
    fn default() -> Self {
        GridValue::Bit(false)
    }
}

impl GridValue {
    /// Whether the value is a move command.
    #[inline]
    fn is_action(self) -> bool {
        matches!(self, GridValue::Action(_))
    }

    /// The value read as a bit (a move reads as 0; If, And, Or and Not pass moves through
    /// before reading a bit).
    #[inline]
    fn bit(self) -> bool {
        match self {
            GridValue::Action(_) => false,
            GridValue::Sensor(_, b) | GridValue::Bit(b) => b,
        }
    }

    /// The move, if the value is one.
    #[inline]
    pub fn action(self) -> Option<Move> {
        match self {
            GridValue::Action(m) => Some(m),
            _ => None,
        }
    }
}

/// The grid alphabet: If, And, Or, Not; sensors F..FL; actions MF, MB, MR, ML.
pub fn alphabet() -> Alphabet {
    let mut b = Alphabet::builder();
    for (name, arity) in FUNCTIONS {
        b = b.function(name, arity);
    }
    for s in SENSORS {
        b = b.terminal(s, TerminalKind::Input);
    }
    for a in ACTIONS {
        b = b.terminal(a, TerminalKind::Action);
    }
    b.build().expect("the grid alphabet is valid")
}

/// The semantics of [`alphabet`] over a sensor mask.
#[derive(Clone, Copy, Debug, Default)]
pub struct GridPrimitives;

const NF: u16 = FUNCTIONS.len() as u16;

/// What a sensor reading or bare bit of 1 names for the regulator's routes: no symbol of the
/// alphabet, so that only a route for it (the `truth` reading) can match it.
pub const TRUE: Symbol = Symbol(u16::MAX);

impl Primitives for GridPrimitives {
    type Value = GridValue;
    type Env = u8;

    #[inline]
    fn terminal(&self, t: TerminalId, mask: &u8) -> GridValue {
        let i = t.0 as usize;
        if i < 8 {
            GridValue::Sensor(i as u8, mask >> i & 1 == 1)
        } else {
            GridValue::Action(Move::ALL[i - 8])
        }
    }

    fn constant(&self, c: f64) -> GridValue {
        GridValue::Bit(c != 0.0)
    }

    #[inline]
    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> GridValue {
        apply(f, |i| a.get(i))
    }

    /// A move names its terminal; any other value names `TRUE` when it reads as 1 and
    /// nothing when it reads as 0 (the regulator's routes read either, as its reading says).
    fn symbol_of(&self, v: &GridValue) -> Option<Symbol> {
        match *v {
            GridValue::Action(m) => Some(Symbol(NF + 8 + m as u16)),
            GridValue::Sensor(_, b) | GridValue::Bit(b) => b.then_some(TRUE),
        }
    }
}

/// The same semantics over many sensor masks at once (every node over all masks): the moves
/// of a program for every mask a room can show in one pass.
impl BatchPrimitives for GridPrimitives {
    type Cases = [u8];

    fn terminal_column(&self, t: TerminalId, masks: &[u8], out: &mut [GridValue]) {
        for (o, m) in out.iter_mut().zip(masks) {
            *o = self.terminal(t, m);
        }
    }

    fn function_column(&self, f: FunctionId, children: &[GridValue], out: &mut [GridValue]) {
        // every argument column is computed already, so each value is chosen from them
        // without a branch on the data (what `apply` returns, read eagerly)
        let n = out.len();
        let (first, rest) = children.split_at(n);
        let second = rest.get(..n).unwrap_or(&[]);
        match f.0 {
            0 => {
                let third = &rest[n..2 * n];
                for (((o, &a), &b), &c) in out.iter_mut().zip(first).zip(second).zip(third) {
                    let chosen = if a.bit() { b } else { c };
                    *o = if a.is_action() { a } else { chosen };
                }
            }
            1 => {
                for ((o, &a), &b) in out.iter_mut().zip(first).zip(second) {
                    let chosen = if a.bit() { b } else { GridValue::Bit(false) };
                    *o = if a.is_action() { a } else { chosen };
                }
            }
            2 => {
                for ((o, &a), &b) in out.iter_mut().zip(first).zip(second) {
                    let chosen = if a.bit() { GridValue::Bit(true) } else { b };
                    *o = if a.is_action() { a } else { chosen };
                }
            }
            _ => {
                for (o, &a) in out.iter_mut().zip(first) {
                    *o = if a.is_action() {
                        a
                    } else {
                        GridValue::Bit(!a.bit())
                    };
                }
            }
        }
    }
}

/// Function `f` on its arguments, argument `i` being `arg(i)` (asked for only when it
/// decides): an action returned by the first argument passes straight through; If picks its
/// second or third argument, And and Or short-circuit, Not negates.
#[inline]
fn apply(f: FunctionId, arg: impl Fn(usize) -> GridValue) -> GridValue {
    let x = match arg(0) {
        GridValue::Action(m) => return GridValue::Action(m),
        GridValue::Sensor(_, b) | GridValue::Bit(b) => b,
    };
    match f.0 {
        0 => arg(if x { 1 } else { 2 }),
        1 if x => arg(1),
        1 => GridValue::Bit(false),
        2 if x => GridValue::Bit(true),
        2 => arg(1),
        _ => GridValue::Bit(!x),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gep_core::Prng;
    use rand::{RngExt, SeedableRng};

    /// Every kind of value: the moves, each sensor read as 0 and 1, and both bits.
    fn values() -> Vec<GridValue> {
        let moves = Move::ALL.into_iter().map(GridValue::Action);
        let sensors =
            (0..8u8).flat_map(|i| [GridValue::Sensor(i, false), GridValue::Sensor(i, true)]);
        let bits = [GridValue::Bit(false), GridValue::Bit(true)];
        moves.chain(sensors).chain(bits).collect()
    }

    #[test]
    fn a_column_holds_what_the_function_gives_each_case() {
        let values = values();
        let mut rng = Prng::seed_from_u64(3);
        for (f, (_, arity)) in FUNCTIONS.iter().enumerate() {
            let f = FunctionId(f as u16);
            for n in [1, 7, 64] {
                let children: Vec<GridValue> = (0..arity * n)
                    .map(|_| values[rng.random_range(0..values.len())])
                    .collect();
                let mut out = vec![GridValue::default(); n];
                GridPrimitives.function_column(f, &children, &mut out);
                for (j, o) in out.iter().enumerate() {
                    assert_eq!(*o, apply(f, |i| children[i * n + j]), "{f:?} case {j}");
                }
            }
        }
    }
}
