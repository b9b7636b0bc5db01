//! Controllers as standalone code (Rust, C, Python) for a real robot: a continuous controller
//! becomes nested comparisons of its readings (IFLTE), its linker or regulator included; a
//! grid controller, a pure function of the 8-bit sensor mask, becomes its 256-entry table.
//!
//! The walk over the controller is written once, here; one `Emitter` per language (rust.rs,
//! c.rs, python.rs) says how its constructs are spelled. Text from a run file (its path, the
//! recorded expression) reaches the code only inside comments, escaped for the language; the
//! code itself is rebuilt from the chromosome and the alphabet.

mod c;
mod escape;
mod network;
mod python;
mod request;
mod rust;
#[cfg(test)]
mod tests;
mod vectors;

use std::fmt::Display;
use std::str::FromStr;

use anyhow::bail;
use gep_core::{Op, OutputForm, Phenotype, Primitives};
use gep_sim::continuous::{ContinuousTask, DualPrimitives, Terminals};
use gep_sim::grid::{ACTIONS, GridController, SENSORS, WallFollowing};

use crate::experiment::Task;

pub use network::{export_network, network_vectors};
pub use request::{ExportOf, ExportRequest, Exported};
pub use vectors::vectors;

/// A target language.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lang {
    /// Rust (a `pub fn controller`).
    Rust,
    /// C99 (a `controller` function).
    C,
    /// Python 3 (a `controller` function).
    Python,
}

impl Lang {
    /// Every language, in the order `--help` lists them.
    pub const ALL: [Lang; 3] = [Lang::Rust, Lang::C, Lang::Python];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Lang::Rust => "rust",
            Lang::C => "c",
            Lang::Python => "python",
        }
    }

    /// What its export holds, as `--help` says.
    pub fn summary(self) -> &'static str {
        match self {
            Lang::Rust => "Rust (a `pub fn controller`)",
            Lang::C => "C99 (a `controller` function)",
            Lang::Python => "Python 3 (a `controller` function)",
        }
    }

    /// The file extension of its code.
    pub fn extension(self) -> &'static str {
        match self {
            Lang::Rust => "rs",
            Lang::C => "c",
            Lang::Python => "py",
        }
    }

    /// The emitter that spells its code.
    fn emitter(self) -> &'static dyn Emitter {
        match self {
            Lang::Rust => &rust::RustEmitter,
            Lang::C => &c::CEmitter,
            Lang::Python => &python::PythonEmitter,
        }
    }
}

/// A language name that is none of [`Lang::ALL`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownLang(pub String);

impl Display for UnknownLang {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = Lang::ALL.iter().map(|l| l.name()).collect();
        write!(
            f,
            "unknown language `{}` (expected one of {})",
            self.0,
            names.join(", ")
        )
    }
}

impl std::error::Error for UnknownLang {}

impl FromStr for Lang {
    type Err = UnknownLang;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Lang::ALL
            .into_iter()
            .find(|l| l.name() == s)
            .ok_or_else(|| UnknownLang(s.to_string()))
    }
}

/// What the header comment says about the controller.
pub struct Provenance {
    /// The run file, run and generation.
    pub source: String,
    /// The run's seed.
    pub seed: u64,
    /// Its recorded fitness.
    pub fitness: f64,
    /// The expression, as gepbot prints it.
    pub expression: String,
}

/// How one language spells the constructs of an exported controller.
trait Emitter {
    /// The marker that starts a line comment.
    fn comment_marker(&self) -> &'static str;
    /// `c`, a character that may not stand verbatim in a comment, as an escape.
    fn escape_char(&self, c: char) -> String;
    /// `text` made fit for one comment line: nothing in it ends the comment.
    fn comment_text(&self, text: &str) -> String {
        escape::escape(text, |c| self.escape_char(c))
    }
    /// One comment line saying `text`.
    fn comment(&self, text: &str) -> String {
        format!("{} {}\n", self.comment_marker(), self.comment_text(text))
    }

    /// The grid controller's table, `entries` its indented lines of moves.
    fn grid_table(&self, entries: &str) -> String;
    /// The grid controller: the table's entry for a mask.
    fn grid_controller(&self) -> &'static str;
    /// The main of a grid controller.
    fn grid_main(&self) -> &'static str;

    /// `if r[a] <= r[b] then y else z` as an expression.
    fn iflte(&self, a: &str, b: &str, y: &str, z: &str) -> String;
    /// The function of gene `g`, returning `e`, over `n` readings.
    fn gene_fn(&self, g: usize, n: usize, e: &str) -> String;
    /// The regulator's table of `n` entries (`route`, comma-separated) and any helper that
    /// dispatches through it to genes 1..`genes`.
    fn route_table(&self, route: &str, n: usize, genes: usize) -> String;
    /// The output of a regulated controller of `genes` genes.
    fn routed(&self, genes: usize) -> String;
    /// The statement setting reading `i` to `v`.
    fn assign(&self, i: usize, v: &str) -> String;
    /// The smallest of the 8 readings.
    fn near(&self) -> &'static str;
    /// The constant `v` as a literal.
    fn constant(&self, v: f32) -> String;
    /// The controller function.
    fn controller(&self, c: &ControllerCode) -> String;
    /// The main of a continuous controller with `outputs` outputs.
    fn continuous_main(&self, outputs: usize) -> String;
}

/// What a continuous controller's function is made of, in any language.
struct ControllerCode {
    /// The number of readings (terminals).
    readings: usize,
    /// The statements that fill the readings.
    fill: String,
    /// The expression of each output.
    outputs: Vec<String>,
    /// Whether the battery is one of the readings.
    battery: bool,
}

/// The call of gene `g` on the readings `r`.
fn call(g: usize) -> String {
    format!("gene_{g}(r)")
}

/// `items` numbered from 0: `0 a, 1 b, ...`.
fn numbered(items: &[impl Display]) -> String {
    let named: Vec<String> = items
        .iter()
        .enumerate()
        .map(|(i, n)| format!("{i} {n}"))
        .collect();
    named.join(", ")
}

/// `lines` as comment lines.
fn comments(e: &dyn Emitter, lines: &[String]) -> String {
    lines.iter().map(|l| e.comment(l)).collect()
}

/// The controller as code in `lang`; with `main`, a main that reads one input per line from
/// standard input and prints the output(s).
pub fn export(
    task: &Task,
    p: &Phenotype,
    lang: Lang,
    why: &Provenance,
    main: bool,
) -> anyhow::Result<String> {
    let e = lang.emitter();
    let code = match task {
        Task::Grid(t) => grid(e, t, p, main),
        Task::Continuous(t) => continuous(e, t, p, main)?,
    };
    Ok(header(e, why) + &code)
}

/// The header comment: gepbot's version and where the controller comes from.
fn header(e: &dyn Emitter, why: &Provenance) -> String {
    comments(
        e,
        &[
            format!(
                "A controller exported by gepbot {}.",
                env!("CARGO_PKG_VERSION")
            ),
            format!(
                "From {}, seed {}, fitness {}.",
                why.source, why.seed, why.fitness
            ),
            format!("Expression: {}", why.expression),
        ],
    )
}

/// The move for each 8-bit sensor mask: 0..3 = MF, MB, MR, ML; -1 = no action.
pub fn grid_table(p: &Phenotype) -> Vec<i8> {
    let mut c = GridController::new(p);
    (0..=255u8)
        .map(|m| c.decide(m).0.map_or(-1, |mv| mv as i8))
        .collect()
}

/// A grid controller: what its input and output mean, its table and its function.
fn grid(e: &dyn Emitter, t: &WallFollowing, p: &Phenotype, main: bool) -> String {
    let params = t.params();
    let [f, b, r, l] = ACTIONS;
    let mut out = comments(
        e,
        &[
            format!(
                "Input: the sensor mask, bit i set when sensor i sees a wall ({}), read relative to",
                numbered(&SENSORS)
            ),
            format!(
                "the robot's heading ({:?} model). Output: 0 {f}, 1 {b}, 2 {r}, 3 {l}, -1 no action (the",
                params.heading
            ),
            format!(
                "robot then does {:?}, as its [grid] no_action says).",
                params.no_action
            ),
        ],
    );
    let entries: Vec<String> = grid_table(p).iter().map(i8::to_string).collect();
    let rows: Vec<String> = entries.chunks(16).map(|r| r.join(", ")).collect();
    out += &e.grid_table(&format!("    {},", rows.join(",\n    ")));
    out += e.grid_controller();
    if main {
        out += e.grid_main();
    }
    out
}

/// The expression of node `k`: the index of the terminal it returns.
fn node(e: &dyn Emitter, ops: &[Op], k: usize) -> anyhow::Result<String> {
    Ok(match ops[k] {
        Op::Function {
            arity: 4, children, ..
        } => {
            let first = children as usize;
            let a: Vec<String> = (first..first + 4)
                .map(|i| node(e, ops, i))
                .collect::<Result<_, _>>()?;
            e.iflte(&a[0], &a[1], &a[2], &a[3])
        }
        Op::Terminal(t) | Op::FixedConstant(t, _) => t.0.to_string(),
        Op::Gene(g) => call(g as usize),
        _ => bail!("this controller uses a node that export does not know; report it"),
    })
}

/// A continuous controller: what its readings and output mean, a function per gene, its
/// linker or regulator, and the controller over them.
fn continuous(
    e: &dyn Emitter,
    t: &ContinuousTask,
    p: &Phenotype,
    main: bool,
) -> anyhow::Result<String> {
    let terms = t.terminals();
    let mut out = readings_comment(e, t) + "\n";
    let n = terms.count;
    let (genes, ops) = (p.genes(), p.ops());
    for g in 0..genes {
        out += &e.gene_fn(g, n, &node(e, ops, p.gene_root(g))?);
    }
    let outputs = match p.output_form() {
        OutputForm::Root(k) => vec![node(e, ops, k)?],
        OutputForm::Independent => (0..genes).map(call).collect(),
        OutputForm::Regulated(rule) => {
            // the regulator returns terminal v; DualPrimitives names it Symbol(1 + v)
            let route: Vec<String> = (0..n)
                .map(|v| {
                    rule.route(DualPrimitives.symbol_of(&(v as u16)))
                        .to_string()
                })
                .collect();
            out += &e.route_table(&route.join(", "), n, genes);
            vec![e.routed(genes)]
        }
        _ => bail!("this controller's output form is not exportable"),
    };
    let count = outputs.len();
    out += &e.controller(&ControllerCode {
        readings: n,
        fill: fill(e, terms),
        outputs,
        battery: terms.energy.is_some(),
    });
    if main {
        out += &e.continuous_main(count);
    }
    Ok(out)
}

/// The comment on a continuous controller's readings, output and control mode.
fn readings_comment(e: &dyn Emitter, t: &ContinuousTask) -> String {
    let terms = t.terminals();
    let names: Vec<&str> = terms
        .alphabet
        .terminals()
        .iter()
        .map(|t| t.name.as_str())
        .collect();
    let battery = if terms.energy.is_some() {
        " and the battery E"
    } else {
        ""
    };
    comments(
        e,
        &[
            format!(
                "Input: the 8 IR readings (m) {}{battery}. Output: the index of the",
                names[..8].join(", ")
            ),
            format!(
                "terminal returned ({}); control mode {:?}.",
                numbered(&names),
                t.mode()
            ),
        ],
    )
}

/// The statements that fill the readings: the 8 sensors, the battery, NEAR, the constants.
fn fill(e: &dyn Emitter, terms: &Terminals) -> String {
    let mut s: String = (0..8)
        .map(|i| e.assign(i, &format!("sensors[{i}]")))
        .collect();
    if let Some(i) = terms.energy {
        s += &e.assign(i, "battery");
    }
    s += &e.assign(terms.near, e.near());
    for &(i, v) in &terms.constants {
        s += &e.assign(i, &e.constant(v));
    }
    s
}

/// One output as itself, several as a list `[a, b]` (Rust's array, Python's list).
fn one_or_list(outputs: &[String]) -> String {
    match outputs {
        [one] => one.clone(),
        many => format!("[{}]", many.join(", ")),
    }
}
