//! Typed alphabets: functions with arity, terminals of a kind, and where each may stand.

use serde::{Deserialize, Serialize};

use crate::error::GepError;

/// One symbol of a gene: a function or a terminal of the alphabet, by index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Symbol(pub u16);

/// Index of a function in its alphabet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct FunctionId(pub u16);

/// Index of a terminal in its alphabet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct TerminalId(pub u16);

/// What a terminal stands for.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum TerminalKind {
    /// A sensor or variable, read as a value.
    Input,
    /// A motor command: meaningful only as the program's result.
    Action,
    /// A constant with a fixed value.
    Constant(f64),
    /// A sensor when read inside the tree, a motor command when it is the result.
    Dual,
    /// Ferreira's `?`: a random numerical constant taken from the gene's Dc domain.
    RandomConstant,
    /// A homeotic gene's reference to conventional gene `g` (0-based): Ferreira's ADF.
    /// Declare it with [`AlphabetBuilder::linker_terminal`]; it stands only in homeotic genes.
    Gene(u16),
}

/// A function of the alphabet: its name and arity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Function {
    /// Name as written in Karva strings and expressions.
    pub name: String,
    /// Number of arguments (at least 1).
    pub arity: usize,
}

/// A terminal of the alphabet: its name and kind.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Terminal {
    /// Name as written in Karva strings and expressions.
    pub name: String,
    /// What the terminal stands for.
    pub kind: TerminalKind,
}

/// A decoded symbol: function or terminal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SymbolKind {
    /// A function, by index.
    Function(FunctionId),
    /// A terminal, by index.
    Terminal(TerminalId),
}

/// The typed symbol set of a GEP system: functions, terminals and the symbols allowed in
/// gene heads and tails (linker templates may use every symbol).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Alphabet {
    functions: Vec<Function>,
    terminals: Vec<Terminal>,
    head: Vec<Symbol>,
    tail: Vec<Symbol>,
    max_arity: usize,
}

impl Alphabet {
    /// Starts an alphabet.
    ///
    /// ```
    /// use gep_core::{Alphabet, TerminalKind};
    /// // the robots' alphabet: IFLTE over dual sensor terminals, plus a linker-only constant
    /// let a = Alphabet::builder()
    ///     .function("IFLTE", 4)
    ///     .terminal("F", TerminalKind::Dual)
    ///     .terminal("L", TerminalKind::Dual)
    ///     .linker_terminal("0.5", TerminalKind::Constant(0.5))
    ///     .build()?;
    /// assert_eq!(a.max_arity(), 4);
    /// assert_eq!(a.tail_set().len(), 2, "the linker-only 0.5 never stands in genes");
    /// # Ok::<(), gep_core::GepError>(())
    /// ```
    pub fn builder() -> AlphabetBuilder {
        AlphabetBuilder::default()
    }

    /// The functions, indexed by [`FunctionId`].
    pub fn functions(&self) -> &[Function] {
        &self.functions
    }

    /// The terminals, indexed by [`TerminalId`].
    pub fn terminals(&self) -> &[Terminal] {
        &self.terminals
    }

    /// Symbols allowed in a gene's head.
    pub fn head_set(&self) -> &[Symbol] {
        &self.head
    }

    /// Symbols allowed in a gene's tail (terminals only).
    pub fn tail_set(&self) -> &[Symbol] {
        &self.tail
    }

    /// The largest arity among the functions allowed in heads (n of t = h(n−1)+1).
    pub fn max_arity(&self) -> usize {
        self.max_arity
    }

    /// Whether a symbol may stand in a gene's head.
    pub fn in_head(&self, s: Symbol) -> bool {
        self.head.contains(&s)
    }

    /// Whether a symbol may stand in a gene's tail.
    pub fn in_tail(&self, s: Symbol) -> bool {
        self.tail.contains(&s)
    }

    /// The symbol of a function.
    pub fn function_symbol(&self, f: FunctionId) -> Symbol {
        Symbol(f.0)
    }

    /// The symbol of a terminal.
    pub fn terminal_symbol(&self, t: TerminalId) -> Symbol {
        Symbol(self.functions.len() as u16 + t.0)
    }

    /// Function or terminal behind a symbol.
    #[inline]
    pub fn kind(&self, s: Symbol) -> SymbolKind {
        let nf = self.functions.len() as u16;
        if s.0 < nf {
            SymbolKind::Function(FunctionId(s.0))
        } else {
            SymbolKind::Terminal(TerminalId(s.0 - nf))
        }
    }

    /// Arity of a symbol (0 for terminals).
    #[inline]
    pub fn arity(&self, s: Symbol) -> usize {
        match self.kind(s) {
            SymbolKind::Function(f) => self.functions[f.0 as usize].arity,
            SymbolKind::Terminal(_) => 0,
        }
    }

    /// Name of a symbol.
    pub fn name(&self, s: Symbol) -> &str {
        match self.kind(s) {
            SymbolKind::Function(f) => &self.functions[f.0 as usize].name,
            SymbolKind::Terminal(t) => &self.terminals[t.0 as usize].name,
        }
    }

    /// Number of symbols (functions and terminals).
    pub fn len(&self) -> usize {
        self.functions.len() + self.terminals.len()
    }

    /// Whether the alphabet has no symbol.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The symbol with this name, if any.
    pub fn symbol(&self, name: &str) -> Option<Symbol> {
        (0..self.len() as u16)
            .map(Symbol)
            .find(|&s| self.name(s) == name)
    }

    /// The function with this name, if any.
    pub fn function(&self, name: &str) -> Option<FunctionId> {
        self.functions
            .iter()
            .position(|f| f.name == name)
            .map(|i| FunctionId(i as u16))
    }

    /// The terminal with this name, if any.
    pub fn terminal(&self, name: &str) -> Option<TerminalId> {
        self.terminals
            .iter()
            .position(|t| t.name == name)
            .map(|i| TerminalId(i as u16))
    }

    /// The random-constant terminal `?`, if the alphabet has one.
    pub fn random_constant(&self) -> Option<TerminalId> {
        self.terminals
            .iter()
            .position(|t| t.kind == TerminalKind::RandomConstant)
            .map(|i| TerminalId(i as u16))
    }

    /// Whether every symbol name is one character long (Karva strings then need no separator).
    pub fn single_char_names(&self) -> bool {
        (0..self.len() as u16).all(|s| self.name(Symbol(s)).chars().count() == 1)
    }
}

/// Builds an [`Alphabet`]; by default every function and terminal may stand in heads and
/// every terminal in tails.
#[derive(Clone, Debug, Default)]
#[must_use]
pub struct AlphabetBuilder {
    functions: Vec<(Function, bool)>,
    terminals: Vec<(Terminal, bool)>,
}

impl AlphabetBuilder {
    /// Adds a function that may stand in genes.
    pub fn function(mut self, name: &str, arity: usize) -> Self {
        self.functions.push((func(name, arity), true));
        self
    }

    /// Adds a function usable only by linker templates, never in genes.
    pub fn linker_function(mut self, name: &str, arity: usize) -> Self {
        self.functions.push((func(name, arity), false));
        self
    }

    /// Adds a terminal that may stand in genes.
    pub fn terminal(mut self, name: &str, kind: TerminalKind) -> Self {
        self.terminals.push((term(name, kind), true));
        self
    }

    /// Adds a terminal usable only by linker templates, never in genes.
    pub fn linker_terminal(mut self, name: &str, kind: TerminalKind) -> Self {
        self.terminals.push((term(name, kind), false));
        self
    }

    /// Checks names and arities and builds the alphabet.
    pub fn build(self) -> Result<Alphabet, GepError> {
        let nf = self.functions.len();
        let mut names: Vec<&str> = Vec::new();
        for name in self
            .functions
            .iter()
            .map(|f| f.0.name.as_str())
            .chain(self.terminals.iter().map(|t| t.0.name.as_str()))
        {
            if name.is_empty() || name.contains(char::is_whitespace) || name.contains('|') {
                return Err(GepError::Alphabet(format!(
                    "symbol name {name:?} must be non-empty without spaces or '|'"
                )));
            }
            if names.contains(&name) {
                return Err(GepError::Alphabet(format!(
                    "symbol {name:?} is defined twice"
                )));
            }
            names.push(name);
        }
        if let Some((f, _)) = self.functions.iter().find(|f| f.0.arity == 0) {
            return Err(GepError::Alphabet(format!(
                "function {:?} has arity 0: make it a terminal",
                f.name
            )));
        }
        if nf + self.terminals.len() > u16::MAX as usize {
            return Err(GepError::Alphabet("more than 65535 symbols".into()));
        }
        let rnc = self
            .terminals
            .iter()
            .filter(|t| t.0.kind == TerminalKind::RandomConstant)
            .count();
        if rnc > 1 {
            return Err(GepError::Alphabet(
                "at most one random-constant terminal '?' is allowed".into(),
            ));
        }
        let head: Vec<Symbol> = self
            .functions
            .iter()
            .enumerate()
            .filter(|(_, f)| f.1)
            .map(|(i, _)| Symbol(i as u16))
            .chain(
                self.terminals
                    .iter()
                    .enumerate()
                    .filter(|(_, t)| t.1)
                    .map(|(i, _)| Symbol((nf + i) as u16)),
            )
            .collect();
        let tail: Vec<Symbol> = head
            .iter()
            .copied()
            .filter(|s| s.0 as usize >= nf)
            .collect();
        if tail.is_empty() {
            return Err(GepError::Alphabet(
                "no terminal may stand in genes: a tail needs at least one".into(),
            ));
        }
        let max_arity = self
            .functions
            .iter()
            .filter(|f| f.1)
            .map(|f| f.0.arity)
            .max()
            .unwrap_or(1);
        Ok(Alphabet {
            functions: self.functions.into_iter().map(|f| f.0).collect(),
            terminals: self.terminals.into_iter().map(|t| t.0).collect(),
            head,
            tail,
            max_arity,
        })
    }
}

fn func(name: &str, arity: usize) -> Function {
    Function {
        name: name.to_string(),
        arity,
    }
}

fn term(name: &str, kind: TerminalKind) -> Terminal {
    Terminal {
        name: name.to_string(),
        kind,
    }
}

/// Whether `s` is the random-constant terminal `?`.
pub(crate) fn is_rnc(alphabet: &Alphabet, s: Symbol) -> bool {
    match alphabet.kind(s) {
        SymbolKind::Terminal(t) => {
            alphabet.terminals()[t.0 as usize].kind == TerminalKind::RandomConstant
        }
        SymbolKind::Function(_) => false,
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The example alphabet of Ferreira's Karva examples: F = {+, *}, T = {a, b, c, 2}.
    pub(crate) fn abc() -> Alphabet {
        Alphabet::builder()
            .function("+", 2)
            .function("*", 2)
            .terminal("a", TerminalKind::Input)
            .terminal("b", TerminalKind::Input)
            .terminal("c", TerminalKind::Input)
            .terminal("2", TerminalKind::Constant(2.0))
            .build()
            .unwrap()
    }

    #[test]
    fn symbols_are_functions_then_terminals() {
        let a = abc();
        assert_eq!(a.kind(Symbol(1)), SymbolKind::Function(FunctionId(1)));
        assert_eq!(a.kind(Symbol(2)), SymbolKind::Terminal(TerminalId(0)));
        assert_eq!(a.symbol("2"), Some(Symbol(5)));
        assert_eq!(a.arity(Symbol(0)), 2);
        assert_eq!(a.arity(Symbol(4)), 0);
        assert_eq!(a.head_set().len(), 6);
        assert_eq!(a.tail_set().len(), 4);
        assert_eq!(a.max_arity(), 2);
        assert!(a.single_char_names());
    }

    #[test]
    fn linker_only_symbols_stay_out_of_genes() {
        let a = Alphabet::builder()
            .function("IFLTE", 4)
            .linker_function("NEAR", 1)
            .terminal("F", TerminalKind::Dual)
            .linker_terminal("0.5", TerminalKind::Constant(0.5))
            .build()
            .unwrap();
        assert_eq!(a.head_set(), &[Symbol(0), Symbol(2)]);
        assert_eq!(a.tail_set(), &[Symbol(2)]);
        assert!(!a.in_head(a.symbol("NEAR").unwrap()));
        assert!(!a.in_tail(a.symbol("0.5").unwrap()));
    }

    #[test]
    fn bad_alphabets_are_rejected() {
        let dup = Alphabet::builder()
            .terminal("a", TerminalKind::Input)
            .terminal("a", TerminalKind::Input)
            .build();
        assert!(dup.unwrap_err().to_string().contains("twice"));
        let no_terminal = Alphabet::builder().function("+", 2).build();
        assert!(no_terminal.is_err());
        let nullary = Alphabet::builder()
            .function("f", 0)
            .terminal("a", TerminalKind::Input)
            .build();
        assert!(nullary.is_err());
        let spaced = Alphabet::builder()
            .terminal("a b", TerminalKind::Input)
            .build();
        assert!(spaced.is_err());
    }
}
