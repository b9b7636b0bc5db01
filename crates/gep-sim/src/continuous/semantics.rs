//! The continuous alphabet: IFLTE over dual terminals (a sensor's reading inside the tree, a
//! motor command as the result), the battery E, constants, and linker-only symbols.

use gep_core::{Alphabet, Args, FunctionId, Primitives, Symbol, TerminalId, TerminalKind};
use serde::{Deserialize, Serialize};

use super::robot::SENSOR_NAMES;
use crate::error::SimError;

/// Which terminals a continuous controller has besides the 8 sensors.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TerminalSet {
    /// The battery level E (foraging).
    pub energy: bool,
    /// Constant terminals, e.g. 0.1, 0.2, 0.3.
    pub constants: Vec<f64>,
}

/// Where each kind of terminal sits in the alphabet (and in the readings array).
#[derive(Clone, Debug, PartialEq)]
pub struct Terminals {
    /// The alphabet: IFLTE, F..FR, E (if on), constants, then linker-only NEAR and 0.5.
    pub alphabet: Alphabet,
    /// Index of E, if present.
    pub energy: Option<usize>,
    /// Index of NEAR (the smallest of the 8 readings), a linker-only terminal.
    pub near: usize,
    /// Index and value of every constant terminal (the linker's 0.5 included).
    pub constants: Vec<(usize, f32)>,
    /// Number of terminals (the length of a readings array).
    pub count: usize,
}

/// Name of a constant terminal (its value as written in configs).
pub fn constant_name(c: f64) -> String {
    let s = format!("{c}");
    if s.contains('.') { s } else { format!("{s}.0") }
}

impl Terminals {
    /// The alphabet and layout for a terminal set.
    pub fn new(set: &TerminalSet) -> Result<Self, SimError> {
        let mut b = Alphabet::builder().function("IFLTE", 4);
        for s in SENSOR_NAMES {
            b = b.terminal(s, TerminalKind::Dual);
        }
        let mut next = SENSOR_NAMES.len();
        let energy = set.energy.then(|| {
            b = std::mem::take(&mut b).terminal("E", TerminalKind::Input);
            next += 1;
            next - 1
        });
        let mut constants = Vec::new();
        for &c in &set.constants {
            if !c.is_finite() || constants.iter().any(|&(_, v)| v == c as f32) {
                return Err(SimError::Controller(format!(
                    "constant {c} is not finite or is listed twice"
                )));
            }
            b = b.terminal(&constant_name(c), TerminalKind::Constant(c));
            constants.push((next, c as f32));
            next += 1;
        }
        b = b.linker_terminal("NEAR", TerminalKind::Input);
        let near = next;
        next += 1;
        if !constants.iter().any(|&(_, v)| v == 0.5) {
            b = b.linker_terminal("0.5", TerminalKind::Constant(0.5));
            constants.push((next, 0.5));
            next += 1;
        }
        Ok(Terminals {
            alphabet: b.build()?,
            energy,
            near,
            constants,
            count: next,
        })
    }

    /// A readings array with the constants filled in.
    pub fn readings(&self) -> Vec<f32> {
        let mut r = vec![0.0; self.count];
        for &(i, v) in &self.constants {
            r[i] = v;
        }
        r
    }
}

/// IFLTE(w, x, y, z): if value(w) ≤ value(x) then y else z, only the chosen branch evaluated;
/// a value is the terminal a subtree returns, read from the readings array.
#[derive(Clone, Copy, Debug, Default)]
pub struct DualPrimitives;

impl Primitives for DualPrimitives {
    type Value = u16;
    type Env = [f32];

    #[inline]
    fn terminal(&self, t: TerminalId, _r: &[f32]) -> u16 {
        t.0
    }

    fn constant(&self, _c: f64) -> u16 {
        0
    }

    /// A constant terminal returns itself: its value sits in the readings at its index.
    #[inline]
    fn fixed_constant(&self, t: TerminalId, _value: f64, _r: &[f32]) -> u16 {
        t.0
    }

    #[inline]
    fn function(&self, _f: FunctionId, a: &Args<'_, Self>) -> u16 {
        let r = a.env();
        if r[a.get(0) as usize] <= r[a.get(1) as usize] {
            a.get(2)
        } else {
            a.get(3)
        }
    }

    fn symbol_of(&self, v: &u16) -> Option<Symbol> {
        Some(Symbol(1 + v))
    }
}
