//! Meanings of an alphabet's symbols looked up by name, so that a user's semantics never
//! depend on the order in which the alphabet declared its symbols.

use std::ops::Index;

use crate::alphabet::{Alphabet, FunctionId, TerminalId};
use crate::error::GepError;

/// The user's meaning of every function of an alphabet, by [`FunctionId`].
///
/// ```
/// use gep_core::{Alphabet, FunctionTable, TerminalKind};
/// #[derive(Clone, Copy, Debug, PartialEq)]
/// enum Op { Add, Mul }
/// let a = Alphabet::builder()
///     .function("*", 2).function("+", 2)
///     .terminal("x", TerminalKind::Input)
///     .build()?;
/// let ops = FunctionTable::new(&a, [("+", Op::Add), ("*", Op::Mul)])?;
/// assert_eq!(ops[a.function("+").unwrap()], Op::Add, "by name, whatever the order");
/// // in Primitives::function: match ops[f] { Op::Add => .., Op::Mul => .. }
/// # Ok::<(), gep_core::GepError>(())
/// ```
#[derive(Clone, Debug)]
pub struct FunctionTable<T> {
    by_id: Vec<T>,
}

/// The user's meaning of every terminal of an alphabet, by [`TerminalId`].
#[derive(Clone, Debug)]
pub struct TerminalTable<T> {
    by_id: Vec<T>,
}

/// Places each named meaning at its symbol's index; every name must be one of `names` and
/// every one of `names` must get exactly one meaning.
fn by_name<'a, T>(
    what: &str,
    names: &[&str],
    meanings: impl IntoIterator<Item = (&'a str, T)>,
) -> Result<Vec<T>, GepError> {
    let mut slots: Vec<Option<T>> = names.iter().map(|_| None).collect();
    for (name, m) in meanings {
        let i = names.iter().position(|n| *n == name).ok_or_else(|| {
            GepError::Alphabet(format!(
                "{what} {name:?} is not in the alphabet ({})",
                names.join(", ")
            ))
        })?;
        if slots[i].replace(m).is_some() {
            return Err(GepError::Alphabet(format!(
                "{what} {name:?} is given twice"
            )));
        }
    }
    slots
        .into_iter()
        .zip(names)
        .map(|(s, n)| s.ok_or_else(|| GepError::Alphabet(format!("{what} {n:?} has no meaning"))))
        .collect()
}

impl<T> FunctionTable<T> {
    /// One meaning per function name of `alphabet`; a missing, unknown or repeated name is
    /// an error.
    pub fn new<'a>(
        alphabet: &Alphabet,
        meanings: impl IntoIterator<Item = (&'a str, T)>,
    ) -> Result<Self, GepError> {
        let names: Vec<&str> = alphabet
            .functions()
            .iter()
            .map(|f| f.name.as_str())
            .collect();
        Ok(FunctionTable {
            by_id: by_name("function", &names, meanings)?,
        })
    }
}

impl<T> TerminalTable<T> {
    /// One meaning per terminal name of `alphabet`; a missing, unknown or repeated name is
    /// an error.
    pub fn new<'a>(
        alphabet: &Alphabet,
        meanings: impl IntoIterator<Item = (&'a str, T)>,
    ) -> Result<Self, GepError> {
        let names: Vec<&str> = alphabet
            .terminals()
            .iter()
            .map(|t| t.name.as_str())
            .collect();
        Ok(TerminalTable {
            by_id: by_name("terminal", &names, meanings)?,
        })
    }
}

impl<T> Index<FunctionId> for FunctionTable<T> {
    type Output = T;
    #[inline]
    fn index(&self, f: FunctionId) -> &T {
        &self.by_id[f.0 as usize]
    }
}

impl<T> Index<TerminalId> for TerminalTable<T> {
    type Output = T;
    #[inline]
    fn index(&self, t: TerminalId) -> &T {
        &self.by_id[t.0 as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alphabet::TerminalKind;

    #[test]
    fn every_function_needs_exactly_one_known_meaning() {
        let a = Alphabet::builder()
            .function("+", 2)
            .function("-", 2)
            .terminal("x", TerminalKind::Input)
            .build()
            .unwrap();
        assert!(
            FunctionTable::new(&a, [("+", 1)]).is_err(),
            "- has no meaning"
        );
        assert!(FunctionTable::new(&a, [("+", 1), ("-", 2), ("*", 3)]).is_err());
        assert!(FunctionTable::new(&a, [("+", 1), ("+", 2), ("-", 3)]).is_err());
        let t = TerminalTable::new(&a, [("x", 'x')]).unwrap();
        assert_eq!(t[TerminalId(0)], 'x');
    }
}
