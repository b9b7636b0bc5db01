//! Symbolic regression with gep-core on numpy arrays (`gepbot.Regressor`): the cases are
//! evaluated column-wise in Rust, one pass per node over all rows, with no Python call per
//! individual.

use gep_core::{
    Alphabet, Args, BatchPrimitives, Chromosome, Engine, EngineConfig, EvalContext, FunctionId,
    GenerationRecord, Genome, LinkerPrograms, LinkerTemplate, Linking, MutationRate, Op, Phenotype,
    Primitives, Problem, Rates, RncConfig, Symbol, TerminalId, TerminalKind,
};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::fitting::Compiled;

/// A function of the regression's function set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fun {
    Add,
    Sub,
    Mul,
    Div,
    Min,
    Max,
    Sin,
    Cos,
    Exp,
    Log,
    Sqrt,
    Abs,
    Neg,
}

impl Fun {
    /// The function of a name of the named set.
    fn parse(name: &str) -> Option<Fun> {
        Some(match name {
            "+" => Fun::Add,
            "-" => Fun::Sub,
            "*" => Fun::Mul,
            "/" => Fun::Div,
            "min" => Fun::Min,
            "max" => Fun::Max,
            "sin" => Fun::Sin,
            "cos" => Fun::Cos,
            "exp" => Fun::Exp,
            "log" => Fun::Log,
            "sqrt" => Fun::Sqrt,
            "abs" => Fun::Abs,
            "neg" => Fun::Neg,
            _ => return None,
        })
    }

    /// Its value; division, log and sqrt are protected (x / 0 = 1, log |x| with log 0 = 0,
    /// sqrt |x|) and exp is capped at e^50, so that no program stops the others.
    #[inline]
    pub fn apply(self, x: f64, y: f64) -> f64 {
        match self {
            Fun::Add => x + y,
            Fun::Sub => x - y,
            Fun::Mul => x * y,
            Fun::Div if y.abs() < 1e-12 => 1.0,
            Fun::Div => x / y,
            Fun::Min => x.min(y),
            Fun::Max => x.max(y),
            Fun::Sin => x.sin(),
            Fun::Cos => x.cos(),
            Fun::Exp => x.min(50.0).exp(),
            Fun::Log if x == 0.0 => 0.0,
            Fun::Log => x.abs().ln(),
            Fun::Sqrt => x.abs().sqrt(),
            Fun::Abs => x.abs(),
            Fun::Neg => -x,
        }
    }
}

/// The semantics: functions by index, terminals as input columns.
struct Arith {
    funs: Vec<Fun>,
}

/// The cases: one column per input variable.
struct Columns {
    columns: Vec<Vec<f64>>,
}

impl Primitives for Arith {
    type Value = f64;
    type Env = Vec<f64>;

    fn terminal(&self, t: TerminalId, row: &Vec<f64>) -> f64 {
        row.get(t.0 as usize).copied().unwrap_or(0.0)
    }

    fn constant(&self, c: f64) -> f64 {
        c
    }

    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> f64 {
        let fun = self.funs[f.0 as usize];
        let y = if fun.arity() == 2 { a.get(1) } else { 0.0 };
        fun.apply(a.get(0), y)
    }

    fn symbol_of(&self, _v: &f64) -> Option<Symbol> {
        None
    }
}

impl Fun {
    /// Its number of arguments.
    pub fn arity(self) -> usize {
        match self {
            Fun::Add | Fun::Sub | Fun::Mul | Fun::Div | Fun::Min | Fun::Max => 2,
            _ => 1,
        }
    }
}

impl BatchPrimitives for Arith {
    type Cases = Columns;

    fn terminal_column(&self, t: TerminalId, cases: &Columns, out: &mut [f64]) {
        match cases.columns.get(t.0 as usize) {
            Some(c) => out.copy_from_slice(c),
            None => out.fill(0.0),
        }
    }

    fn function_column(&self, f: FunctionId, children: &[f64], out: &mut [f64]) {
        let fun = self.funs[f.0 as usize];
        let n = out.len();
        if fun.arity() == 2 {
            let (a, b) = children.split_at(n);
            for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
                *o = fun.apply(x, y);
            }
        } else {
            for (o, &x) in out.iter_mut().zip(&children[..n]) {
                *o = fun.apply(x, 0.0);
            }
        }
    }
}

impl Fun {
    /// Its partial derivatives by each argument at (x, y), the protections' flat parts 0.
    #[inline]
    pub fn partials(self, x: f64, y: f64) -> (f64, f64) {
        match self {
            Fun::Add => (1.0, 1.0),
            Fun::Sub => (1.0, -1.0),
            Fun::Mul => (y, x),
            Fun::Div if y.abs() < 1e-12 => (0.0, 0.0),
            Fun::Div => (1.0 / y, -x / (y * y)),
            Fun::Min if x <= y => (1.0, 0.0),
            Fun::Min => (0.0, 1.0),
            Fun::Max if x >= y => (1.0, 0.0),
            Fun::Max => (0.0, 1.0),
            Fun::Sin => (x.cos(), 0.0),
            Fun::Cos => (-x.sin(), 0.0),
            Fun::Exp if x > 50.0 => (0.0, 0.0),
            Fun::Exp => (x.exp(), 0.0),
            Fun::Log if x == 0.0 => (0.0, 0.0),
            Fun::Log => (1.0 / x, 0.0),
            Fun::Sqrt if x == 0.0 => (0.0, 0.0),
            Fun::Sqrt => (x.signum() / (2.0 * x.abs().sqrt()), 0.0),
            Fun::Abs => (x.signum(), 0.0),
            Fun::Neg => (-1.0, 0.0),
        }
    }

    /// Its sympy form applied to `args`: the protections left out (division by a nonzero
    /// value, log |x|, sqrt |x|, exp uncapped).
    fn sympy(self, args: &[String]) -> String {
        let a = &args[0];
        let b = args.get(1).unwrap_or(a);
        match self {
            Fun::Add => format!("({a} + {b})"),
            Fun::Sub => format!("({a} - {b})"),
            Fun::Mul => format!("({a}*{b})"),
            Fun::Div => format!("({a}/{b})"),
            Fun::Min => format!("Min({a}, {b})"),
            Fun::Max => format!("Max({a}, {b})"),
            Fun::Sin => format!("sin({a})"),
            Fun::Cos => format!("cos({a})"),
            Fun::Exp => format!("exp({a})"),
            Fun::Log => format!("log(Abs({a}))"),
            Fun::Sqrt => format!("sqrt(Abs({a}))"),
            Fun::Abs => format!("Abs({a})"),
            Fun::Neg => format!("(-{a})"),
        }
    }
}

/// How a fit is scored.
#[derive(Clone, Copy, Debug)]
enum Score {
    /// 1000 / (1 + RMSE) over the cases (1000 is a perfect fit).
    Rmse,
    /// Ferreira's: per case `m` when the error is within `precision`, else
    /// max(0, m − penalty · |error|) (geppy's and gep-core's sextic).
    Hits {
        m: f64,
        precision: f64,
        penalty: f64,
    },
}

impl Score {
    /// The best possible fitness over cases of total weight `n`.
    fn perfect(self, n: f64) -> f64 {
        match self {
            Score::Rmse => 1000.0,
            Score::Hits { m, .. } => m * n,
        }
    }

    /// The fitness of the outputs `out` for the targets `y` (each case weighted by
    /// `weights`, when given); a non-finite output scores 0.
    fn of(self, out: &[f64], y: &[f64], weights: Option<&[f64]>) -> f64 {
        match self {
            Score::Rmse => {
                let rmse = match weights {
                    None => {
                        let se: f64 = out.iter().zip(y).map(|(o, y)| (o - y).powi(2)).sum();
                        (se / y.len().max(1) as f64).sqrt()
                    }
                    Some(w) => {
                        let se: f64 = out
                            .iter()
                            .zip(y)
                            .zip(w)
                            .map(|((o, y), w)| w * (o - y).powi(2))
                            .sum();
                        (se / w.iter().sum::<f64>()).sqrt()
                    }
                };
                if rmse.is_finite() {
                    1000.0 / (1.0 + rmse)
                } else {
                    0.0
                }
            }
            Score::Hits {
                m,
                precision,
                penalty,
            } => {
                let hit = |o: f64, y: f64| {
                    let err = (o - y).abs();
                    if err <= precision {
                        m
                    } else {
                        (m - penalty * err).max(0.0)
                    }
                };
                match weights {
                    None => out.iter().zip(y).map(|(&o, &y)| hit(o, y)).sum(),
                    Some(w) => out
                        .iter()
                        .zip(y)
                        .zip(w)
                        .map(|((&o, &y), w)| w * hit(o, y))
                        .sum(),
                }
            }
        }
    }
}

/// The fitness of programs over the cases (a program with a non-finite output scores 0); with
/// `optimize` > 0, of each program with its constants fitted first by that many
/// Levenberg-Marquardt steps at most.
struct Fit {
    prims: Arith,
    x: Columns,
    y: Vec<f64>,
    weights: Option<Vec<f64>>,
    score: Score,
    optimize: usize,
    /// The stop request (Ctrl-C): once asked, programs score 0 unevaluated, so the
    /// generation in flight ends at once (and is dropped).
    stop: gepbot::signals::Stop,
}

impl Fit {
    /// The program's constants after fitting (`None` when it has none or `optimize` is 0).
    fn fitted_constants(&self, p: &Phenotype) -> Option<(Compiled, Vec<f64>)> {
        if self.optimize == 0 {
            return None;
        }
        let c = Compiled::new(p, &self.prims.funs);
        if c.params.is_empty() {
            return None;
        }
        let params = c.fit(
            &self.x.columns,
            &self.y,
            self.weights.as_deref(),
            self.optimize,
        );
        Some((c, params))
    }
}

impl Problem for Fit {
    fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
        thread_local! {
            static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        if self.stop.requested() {
            return 0.0;
        }
        let w = self.weights.as_deref();
        if let Some((c, params)) = self.fitted_constants(p) {
            let out = c.eval(&params, &self.x.columns, self.y.len());
            return self.score.of(&out, &self.y, w);
        }
        SCRATCH.with_borrow_mut(|s| {
            let out = p.eval_columns(&self.prims, &self.x, self.y.len(), s);
            self.score.of(out, &self.y, w)
        })
    }
}

/// A fitted program: its chromosome, fitness and (when fitted) its constants.
#[derive(Clone)]
struct Member {
    chromosome: Chromosome,
    fitness: f64,
    size: usize,
    /// The constants fitted to the data, in [`Compiled`]'s order.
    params: Option<Vec<f64>>,
}

/// What a fit leaves: the genome, the best program, the Pareto front and the columns' names.
struct Fitted {
    genome: Genome,
    prims: Arith,
    best: Member,
    front: Vec<Member>,
    generations: usize,
    names: Vec<String>,
}

impl Fitted {
    /// The program of `member`, evaluated over the rows of `x`.
    fn predict(&self, member: &Member, x: &ndarray_view::View<'_>) -> PyResult<Vec<f64>> {
        if x.ncols() != self.names.len() {
            return Err(PyValueError::new_err(format!(
                "X has {} columns, the fit saw {}: give the same columns as to fit",
                x.ncols(),
                self.names.len()
            )));
        }
        let columns: Vec<Vec<f64>> = (0..x.ncols()).map(|j| x.column(j).to_vec()).collect();
        let p = self.express(&member.chromosome);
        Ok(match &member.params {
            Some(params) => Compiled::new(&p, &self.prims.funs).eval(params, &columns, x.nrows()),
            None => {
                let mut scratch = Vec::new();
                p.eval_columns(&self.prims, &Columns { columns }, x.nrows(), &mut scratch)
                    .to_vec()
            }
        })
    }

    fn express(&self, c: &Chromosome) -> Phenotype {
        Phenotype::express(&self.genome, &LinkerPrograms::new(&self.genome), c)
    }

    /// The member's expression (its fitted constants written in, 4 decimals).
    fn expression(&self, m: &Member) -> String {
        self.render(m, false)
    }

    /// The member's output as sympy text (constants exact, variables by their names).
    fn sympy(&self, m: &Member) -> String {
        self.render(m, true)
    }

    fn render(&self, m: &Member, sympy: bool) -> String {
        let p = self.express(&m.chromosome);
        let params = m.params.clone().unwrap_or_else(|| {
            if sympy {
                Compiled::new(&p, &self.prims.funs).params
            } else {
                Vec::new()
            }
        });
        if !sympy && m.params.is_none() {
            return p.expression(self.genome.alphabet());
        }
        let mut next = 0;
        let root = match p.output_form() {
            gep_core::OutputForm::Root(r) => r,
            gep_core::OutputForm::Cells(c) => c[0] as usize,
            _ => p.gene_root(0),
        };
        self.node(&p, root, &params, &mut next, sympy)
    }

    /// The subtree at op `k`, the constants taken from `params` in order.
    fn node(
        &self,
        p: &Phenotype,
        k: usize,
        params: &[f64],
        next: &mut usize,
        sympy: bool,
    ) -> String {
        let alphabet = self.genome.alphabet();
        match p.ops()[k] {
            Op::Function {
                id,
                arity,
                children,
            } => {
                let args: Vec<String> = (0..arity as usize)
                    .map(|i| self.node(p, children as usize + i, params, next, sympy))
                    .collect();
                let f = self.prims.funs[id.0 as usize];
                if sympy {
                    return f.sympy(&args);
                }
                let name = &alphabet.functions()[id.0 as usize].name;
                if arity == 2 && !name.chars().any(char::is_alphanumeric) {
                    format!("({} {name} {})", args[0], args[1])
                } else {
                    format!("{name}({})", args.join(", "))
                }
            }
            Op::Terminal(t) => alphabet.terminals()[t.0 as usize].name.clone(),
            Op::FixedConstant(_, v) => format!("{v}"),
            Op::Constant(v) => {
                let c = params.get(*next).copied().unwrap_or(v);
                *next += 1;
                if sympy {
                    if c < 0.0 {
                        format!("({c:?})")
                    } else {
                        format!("{c:?}")
                    }
                } else {
                    let text = format!("{c:.4}");
                    match text.trim_end_matches('0').trim_end_matches('.') {
                        // a value that rounds to 0 at 4 decimals
                        "-0" | "" => "0".to_string(),
                        t => t.to_string(),
                    }
                }
            }
            Op::Gene(g) => self.node(p, p.gene_root(g as usize), params, next, sympy),
            // a kind of node regression programs do not have
            _ => "0".to_string(),
        }
    }
}

/// The 2-D float view numpy hands over.
mod ndarray_view {
    /// A read-only n × d view.
    pub type View<'a> = numpy::ndarray::ArrayView2<'a, f64>;
}

/// The settings of a regression: the function set, the chromosome and the run.
#[derive(Clone, Debug)]
struct Settings {
    functions: Vec<String>,
    head: usize,
    genes: usize,
    linker: String,
    constants: usize,
    homeotic: usize,
    population: usize,
    generations: usize,
    mutation: f64,
    seed: u64,
    score: Score,
    stop: bool,
    optimize: usize,
}

/// Gene Expression Programming for symbolic regression (Ferreira's multigenic chromosomes,
/// a linking function, optional random constants and homeotic genes), deterministic from
/// `seed`: the native fit under `gepbot.Regressor`.
#[pyclass(name = "NativeRegressor", module = "gepbot._native")]
pub struct Regressor {
    settings: Settings,
    fitted: Option<Fitted>,
}

/// The engine's settings of a regression.
fn engine_config(s: &Settings, target: Option<f64>) -> EngineConfig {
    EngineConfig {
        population: s.population,
        generations: s.generations,
        target,
        rates: Rates {
            mutation: MutationRate::Rate(s.mutation),
            one_point: 0.3,
            two_point: 0.3,
            ..Rates::default()
        },
        ..EngineConfig::default()
    }
}

/// Runs `f` on `threads` worker threads (none: the caller's pool); any number gives the same
/// result.
fn on_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    let Some(t) = threads else { return Ok(f()) };
    if t == 0 {
        return Err(PyValueError::new_err(
            "n_jobs=0: give at least 1 (or -1 for every core)",
        ));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(t)
        .build()
        .map_err(|e| {
            PyRuntimeError::new_err(format!("n_jobs={t}: cannot set up the threads ({e})"))
        })?;
    Ok(pool.install(f))
}

/// The non-dominated programs of a population: by size, each strictly fitter than every
/// smaller one (the smallest of equal fitness kept), smallest first.
fn pareto_front(members: Vec<Member>) -> Vec<Member> {
    let mut members = members;
    members.sort_by(|a, b| a.size.cmp(&b.size).then(b.fitness.total_cmp(&a.fitness)));
    let mut front: Vec<Member> = Vec::new();
    for m in members {
        if front.last().is_none_or(|f| m.fitness > f.fitness) {
            front.push(m);
        }
    }
    front
}

#[pymethods]
impl Regressor {
    #[new]
    #[pyo3(signature = (*, functions="+ - * /", head=7, genes=3, linker="+", constants=0, homeotic=0, population=100, generations=100, mutation=0.044, seed=1, score="rmse", m=100.0, precision=1e-4, penalty=1000.0, stop=true, optimize=0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        functions: &str,
        head: usize,
        genes: usize,
        linker: &str,
        constants: usize,
        homeotic: usize,
        population: usize,
        generations: usize,
        mutation: f64,
        seed: u64,
        score: &str,
        m: f64,
        precision: f64,
        penalty: f64,
        stop: bool,
        optimize: usize,
    ) -> PyResult<Self> {
        let score = match score {
            "rmse" => Score::Rmse,
            "hits" => Score::Hits {
                m,
                precision,
                penalty,
            },
            other => {
                return Err(PyValueError::new_err(format!(
                    "score={other:?}: give \"rmse\" (1000 / (1 + RMSE)) or \"hits\" (Ferreira's m per case within precision)"
                )));
            }
        };
        let functions: Vec<String> = functions.split_whitespace().map(str::to_string).collect();
        if let Some(bad) = functions.iter().find(|f| Fun::parse(f).is_none()) {
            return Err(PyValueError::new_err(format!(
                "functions: {bad:?} is not in the named set; give some of + - * / min max sin cos exp log sqrt abs neg"
            )));
        }
        if functions.is_empty() {
            return Err(PyValueError::new_err(
                "functions: give at least one, e.g. \"+ - * /\"",
            ));
        }
        if !(0.0..=1.0).contains(&mutation) {
            return Err(PyValueError::new_err(format!(
                "mutation={mutation}: give a rate in [0, 1]"
            )));
        }
        Ok(Regressor {
            settings: Settings {
                functions,
                head,
                genes,
                linker: linker.to_string(),
                constants,
                homeotic,
                population,
                generations,
                mutation,
                seed,
                score,
                stop,
                optimize,
            },
            fitted: None,
        })
    }

    /// Evolves a program that maps the rows of `X` (n × d) to `y` (n), each row weighted by
    /// `sample_weight` when given, the columns named `names` (default x, or x0, x1, ...), on
    /// `threads` threads (default: the process's pool); `callback(generation, best, mean)`
    /// sees each generation. Ctrl-C ends the generation in flight: the best program of the
    /// last finished one is kept and KeyboardInterrupt raised.
    #[pyo3(signature = (x, y, sample_weight=None, names=None, threads=None, callback=None))]
    fn fit<'py>(
        mut slf: PyRefMut<'py, Self>,
        x: PyReadonlyArray2<'py, f64>,
        y: PyReadonlyArray1<'py, f64>,
        sample_weight: Option<PyReadonlyArray1<'py, f64>>,
        names: Option<Vec<String>>,
        threads: Option<usize>,
        callback: Option<Py<PyAny>>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let py = slf.py();
        let x = x.as_array();
        let y: Vec<f64> = y.as_array().to_vec();
        if x.nrows() != y.len() || y.is_empty() {
            return Err(PyValueError::new_err(format!(
                "X has {} rows and y {} values: give one target per row (at least one)",
                x.nrows(),
                y.len()
            )));
        }
        let weights = sample_weight.map(|w| w.as_array().to_vec());
        if let Some(w) = &weights {
            if w.len() != y.len() {
                return Err(PyValueError::new_err(format!(
                    "sample_weight has {} values and y {}: give one weight per row",
                    w.len(),
                    y.len()
                )));
            }
            if w.iter().any(|v| !v.is_finite() || *v < 0.0) || w.iter().sum::<f64>() <= 0.0 {
                return Err(PyValueError::new_err(
                    "sample_weight: give finite weights of at least 0, not all 0",
                ));
            }
        }
        let names = match names {
            Some(n) if n.len() != x.ncols() => {
                return Err(PyValueError::new_err(format!(
                    "names: {} given for {} columns",
                    n.len(),
                    x.ncols()
                )));
            }
            Some(n) => n,
            None => default_names(x.ncols()),
        };
        let columns: Vec<Vec<f64>> = (0..x.ncols()).map(|j| x.column(j).to_vec()).collect();
        let s = slf.settings.clone();
        let (genome, funs) = genome(&s, &names)?;
        let total = weights.as_ref().map_or(y.len() as f64, |w| w.iter().sum());
        let stop =
            gepbot::signals::Stop::install().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let problem = Fit {
            prims: Arith { funs: funs.clone() },
            x: Columns { columns },
            y,
            weights,
            score: s.score,
            optimize: s.optimize,
            stop: stop.clone(),
        };
        let config = engine_config(&s, s.stop.then(|| s.score.perfect(total)));
        let mut engine = Engine::builder(genome.clone(), problem, config, s.seed)
            .build()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let failed: std::sync::Mutex<Option<PyErr>> = std::sync::Mutex::new(None);
        let (last, interrupted) = py
            .detach(|| {
                on_threads(threads, || {
                    crate::stoppable(|| {
                        let mut last = None;
                        while let Some(r) = engine.step() {
                            if stop.requested() {
                                return Ok((last, true));
                            }
                            if let Some(cb) = &callback {
                                let called = Python::attach(|py| {
                                    cb.call1(py, (r.generation, r.best, r.mean)).map(|_| ())
                                });
                                if let Err(e) = called {
                                    if let Ok(mut f) = failed.lock() {
                                        f.get_or_insert(e);
                                    }
                                    return Ok((Some(r), false));
                                }
                            }
                            last = Some(r);
                        }
                        Ok((last, false))
                    })
                })
            })?
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        if let Some(e) = failed.lock().ok().and_then(|mut f| f.take()) {
            return Err(e);
        }
        let Some(last) = last else {
            if interrupted {
                return Err(crate::stopped(
                    py,
                    "fit: stopped in the first generation; nothing fitted".to_string(),
                ));
            }
            return Err(PyRuntimeError::new_err("the engine ran no generation"));
        };
        let problem = engine.problem();
        let member = |c: &Chromosome, fitness: f64| {
            let p = engine.express(c);
            let params = problem.fitted_constants(&p).map(|(_, params)| params);
            Member {
                chromosome: c.clone(),
                fitness,
                size: p.size(),
                params,
            }
        };
        let best = member(&last.best_chromosome, last.best);
        let front = if interrupted {
            vec![best.clone()]
        } else {
            let all: Vec<Member> = engine
                .population()
                .iter()
                .zip(engine.fitness())
                .map(|(c, &f)| member(c, f))
                .collect();
            pareto_front(all)
        };
        slf.fitted = Some(Fitted {
            genome,
            prims: Arith { funs },
            best,
            front,
            generations: last.generation + 1,
            names,
        });
        if interrupted {
            return Err(crate::stopped(
                py,
                format!(
                    "fit: stopped after generation {}; the best program so far is kept",
                    last.generation
                ),
            ));
        }
        Ok(slf)
    }

    /// The fitted program's predictions for the rows of `X`; with `front`, those of the
    /// Pareto front's program of that index.
    #[pyo3(signature = (x, front=None))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
        front: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let f = self.fitted()?;
        let member = match front {
            None => &f.best,
            Some(i) => f.front.get(i).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "front={i}: the Pareto front has {} programs",
                    f.front.len()
                ))
            })?,
        };
        Ok(f.predict(member, &x.as_array())?.into_pyarray(py))
    }

    /// The fitted program as an expression.
    #[getter]
    fn expression(&self) -> PyResult<String> {
        let f = self.fitted()?;
        Ok(f.expression(&f.best))
    }

    /// The fitted program as sympy text (exact constants, protections left out).
    #[getter]
    fn sympy_text(&self) -> PyResult<String> {
        let f = self.fitted()?;
        Ok(f.sympy(&f.best))
    }

    /// Its fitness on the training cases (by `score`).
    #[getter]
    fn fitness(&self) -> PyResult<f64> {
        Ok(self.fitted()?.best.fitness)
    }

    /// Its size (nodes of its ORFs).
    #[getter]
    fn size(&self) -> PyResult<usize> {
        Ok(self.fitted()?.best.size)
    }

    /// Generations run (fewer than asked when a perfect fit was found or Ctrl-C stopped it).
    #[getter]
    fn generations_run(&self) -> PyResult<usize> {
        Ok(self.fitted()?.generations)
    }

    /// The final population's Pareto front of fitness against size, smallest first: dicts of
    /// size, fitness, expression and sympy (text).
    fn front<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let f = self.fitted()?;
        f.front
            .iter()
            .map(|m| {
                let d = PyDict::new(py);
                d.set_item("size", m.size)?;
                d.set_item("fitness", m.fitness)?;
                d.set_item("expression", f.expression(m))?;
                d.set_item("sympy", f.sympy(m))?;
                Ok(d)
            })
            .collect()
    }

    /// Whether `fit` has left a program.
    #[getter]
    fn is_fitted(&self) -> bool {
        self.fitted.is_some()
    }

    /// The fitted state as plain values (for pickling): names, generations, and each
    /// program of the best and the front as (symbols, linker, constants, fitness, size,
    /// fitted constants).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let f = self.fitted()?;
        let member = |m: &Member| {
            (
                m.chromosome
                    .symbols
                    .iter()
                    .map(|s| s.0)
                    .collect::<Vec<u16>>(),
                m.chromosome.linker,
                m.chromosome.constants.clone(),
                m.fitness,
                m.size,
                m.params.clone(),
            )
        };
        let d = PyDict::new(py);
        d.set_item("names", f.names.clone())?;
        d.set_item("generations", f.generations)?;
        d.set_item("best", member(&f.best))?;
        d.set_item("front", f.front.iter().map(member).collect::<Vec<_>>())?;
        Ok(d)
    }

    /// Restores a state from [`Regressor::state`] (the same settings); returns itself.
    fn restore<'py>(
        mut slf: PyRefMut<'py, Self>,
        state: &Bound<'py, PyDict>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        type Saved = (
            Vec<u16>,
            Option<u16>,
            Vec<f64>,
            f64,
            usize,
            Option<Vec<f64>>,
        );
        let get = |k: &str| {
            state
                .get_item(k)?
                .ok_or_else(|| PyValueError::new_err(format!("state: no {k:?}")))
        };
        let names: Vec<String> = get("names")?.extract()?;
        let generations: usize = get("generations")?.extract()?;
        let (genome, funs) = genome(&slf.settings, &names)?;
        let member = |s: Saved| -> PyResult<Member> {
            let chromosome = Chromosome {
                symbols: s.0.into_iter().map(Symbol).collect(),
                linker: s.1,
                constants: s.2,
            };
            if chromosome.symbols.len() != genome.len() {
                return Err(PyValueError::new_err(
                    "state: the program does not fit these settings (another head or genes)",
                ));
            }
            Ok(Member {
                chromosome,
                fitness: s.3,
                size: s.4,
                params: s.5,
            })
        };
        let best = member(get("best")?.extract()?)?;
        let front = get("front")?
            .extract::<Vec<Saved>>()?
            .into_iter()
            .map(member)
            .collect::<PyResult<_>>()?;
        slf.fitted = Some(Fitted {
            genome,
            prims: Arith { funs },
            best,
            front,
            generations,
            names,
        });
        Ok(slf)
    }
}

impl Regressor {
    fn fitted(&self) -> PyResult<&Fitted> {
        self.fitted
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("not fitted yet: call fit(X, y) first"))
    }
}

/// The default names of `inputs` columns: x for one, else x0, x1, ...
fn default_names(inputs: usize) -> Vec<String> {
    if inputs == 1 {
        vec!["x".to_string()]
    } else {
        (0..inputs).map(|j| format!("x{j}")).collect()
    }
}

/// The genome of the settings for inputs named `names`, and the function of each index.
fn genome(s: &Settings, names: &[String]) -> PyResult<(Genome, Vec<Fun>)> {
    let bad = |e: gep_core::GepError| PyValueError::new_err(e.to_string());
    let mut b = Alphabet::builder();
    let mut funs = Vec::new();
    for name in &s.functions {
        let f = Fun::parse(name).expect("checked in new");
        b = b.function(name, f.arity());
        funs.push(f);
    }
    for name in names {
        b = b.terminal(name, TerminalKind::Input);
    }
    if s.constants > 0 {
        b = b.terminal("?", TerminalKind::RandomConstant);
    }
    if s.homeotic > 0 {
        for g in 0..s.genes {
            b = b.linker_terminal(&format!("A{}", g + 1), TerminalKind::Gene(g as u16));
        }
    }
    let alphabet = b.build().map_err(bad)?;
    let linking = if s.homeotic > 0 {
        let functions = s
            .functions
            .iter()
            .filter_map(|n| alphabet.symbol(n))
            .collect();
        Linking::Homeotic {
            cells: s.homeotic,
            functions,
        }
    } else if s.genes == 1 {
        Linking::Independent
    } else {
        let f = alphabet.symbol(&s.linker).ok_or_else(|| {
            PyValueError::new_err(format!(
                "linker={:?}: give one of the functions ({})",
                s.linker,
                s.functions.join(" ")
            ))
        })?;
        Linking::Fixed(LinkerTemplate::fold(&s.linker, f, s.genes))
    };
    let genes = s.genes + s.homeotic;
    let rnc = (s.constants > 0).then(|| RncConfig {
        count: s.constants,
        min: -10.0,
        max: 10.0,
        integer: false,
    });
    let genome = Genome::with_constants(alphabet, s.head, genes, linking, rnc).map_err(bad)?;
    Ok((genome, funs))
}

/// A program evolved by [`evolve_program`], handed to the Python fitness function: callable on
/// an array of inputs (n × d), with its expression.
#[pyclass(name = "Program", module = "gepbot", frozen)]
pub struct Program {
    phenotype: Phenotype,
    genome: std::sync::Arc<Genome>,
    prims: std::sync::Arc<Arith>,
}

#[pymethods]
impl Program {
    /// Its outputs for the rows of `X` (n × d).
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
    ) -> Bound<'py, PyArray1<f64>> {
        let x = x.as_array();
        let columns: Vec<Vec<f64>> = (0..x.ncols()).map(|j| x.column(j).to_vec()).collect();
        let mut scratch = Vec::new();
        self.phenotype
            .eval_columns(&*self.prims, &Columns { columns }, x.nrows(), &mut scratch)
            .to_vec()
            .into_pyarray(py)
    }

    /// Its expression.
    #[getter]
    fn expression(&self) -> String {
        self.phenotype.expression(self.genome.alphabet())
    }

    /// Its size (nodes of its ORFs).
    #[getter]
    fn size(&self) -> usize {
        self.phenotype.size()
    }
}

/// A problem scored by a Python function of a [`Program`] (higher is better).
struct PythonFitness {
    fitness: Py<PyAny>,
    genome: std::sync::Arc<Genome>,
    prims: std::sync::Arc<Arith>,
    error: std::sync::Mutex<Option<PyErr>>,
    /// The stop request (Ctrl-C): once asked, or once the function failed, programs score 0
    /// without a call, so the generation in flight ends at once.
    stop: gepbot::signals::Stop,
}

impl PythonFitness {
    fn failed(&self) -> bool {
        self.error.lock().map_or(true, |e| e.is_some())
    }
}

impl Problem for PythonFitness {
    fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
        if self.stop.requested() || self.failed() {
            return 0.0;
        }
        Python::attach(|py| {
            let program = Program {
                phenotype: p.clone(),
                genome: self.genome.clone(),
                prims: self.prims.clone(),
            };
            let scored = self
                .fitness
                .call1(py, (program,))
                .and_then(|v| v.extract::<f64>(py));
            match scored {
                Ok(f) if f.is_finite() => f,
                Ok(_) => 0.0,
                Err(e) => {
                    if let Ok(mut slot) = self.error.lock() {
                        slot.get_or_insert(e);
                    }
                    0.0
                }
            }
        })
    }
}

/// Evolves programs over the inputs of `Regressor`'s settings scored by a Python function
/// `fitness(program) -> float` (higher is better; `target` stops the run early); returns the
/// best program. Each evaluation is one Python call (about 9 µs per evaluation with a trivial
/// function, 32 µs when it runs the program on 21 rows, README): use `Regressor` where the
/// fitness is an error over arrays. Ctrl-C ends the generation in flight and raises
/// KeyboardInterrupt, its `program` the best of the last finished generation (or None).
#[pyfunction]
#[pyo3(signature = (fitness, *, inputs=1, functions="+ - * /", head=7, genes=3, linker="+", constants=0, population=100, generations=100, mutation=0.044, target=None, seed=1))]
#[allow(clippy::too_many_arguments)]
pub fn evolve_program(
    py: Python<'_>,
    fitness: Py<PyAny>,
    inputs: usize,
    functions: &str,
    head: usize,
    genes: usize,
    linker: &str,
    constants: usize,
    population: usize,
    generations: usize,
    mutation: f64,
    target: Option<f64>,
    seed: u64,
) -> PyResult<Program> {
    let settings = Regressor::new(
        functions,
        head,
        genes,
        linker,
        constants,
        0,
        population,
        generations,
        mutation,
        seed,
        "rmse",
        100.0,
        1e-4,
        1000.0,
        true,
        0,
    )?
    .settings;
    let (genome, funs) = genome(&settings, &default_names(inputs.max(1)))?;
    let genome = std::sync::Arc::new(genome);
    let prims = std::sync::Arc::new(Arith { funs });
    let stop =
        gepbot::signals::Stop::install().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let problem = PythonFitness {
        fitness,
        genome: genome.clone(),
        prims: prims.clone(),
        error: std::sync::Mutex::new(None),
        stop: stop.clone(),
    };
    let config = EngineConfig {
        target,
        ..engine_config(&settings, None)
    };
    let mut engine = Engine::builder((*genome).clone(), problem, config, seed)
        .build()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let (last, interrupted) = py
        .detach(|| {
            crate::stoppable(|| {
                let mut last = None;
                while let Some(r) = engine.step() {
                    if stop.requested() {
                        return Ok((last, true));
                    }
                    if engine.problem().failed() {
                        return Ok((last, false));
                    }
                    last = Some(r);
                }
                Ok((last, false))
            })
        })
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let best = |last: &Option<GenerationRecord>| {
        last.as_ref().map(|r| Program {
            phenotype: engine.express(&r.best_chromosome),
            genome: genome.clone(),
            prims: prims.clone(),
        })
    };
    let error = engine
        .problem()
        .error
        .lock()
        .ok()
        .and_then(|mut e| e.take());
    // a KeyboardInterrupt raised in the function itself is a stop too
    let interrupt = match error {
        Some(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => Some(e),
        Some(e) => return Err(e),
        None if interrupted => Some(crate::stopped(
            py,
            "evolve_program: stopped; the exception's program is the best so far".to_string(),
        )),
        None => None,
    };
    if let Some(e) = interrupt {
        let program = best(&last);
        e.value(py).setattr("program", program)?;
        return Err(e);
    }
    best(&last).ok_or_else(|| PyRuntimeError::new_err("the engine ran no generation"))
}
