//! Symbolic regression with gep-core on numpy arrays (`gepbot.Regressor`): the cases are
//! evaluated column-wise in Rust, one pass per node over all rows, with no Python call per
//! individual.

use gep_core::{
    Alphabet, Args, BatchPrimitives, Chromosome, Engine, EngineConfig, EvalContext, FunctionId,
    Genome, LinkerPrograms, LinkerTemplate, Linking, MutationRate, Phenotype, Primitives, Problem,
    Rates, RncConfig, Symbol, TerminalId, TerminalKind,
};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// A function of the regression's function set.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Fun {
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
    fn apply(self, x: f64, y: f64) -> f64 {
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
    fn arity(self) -> usize {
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
    /// The best possible fitness over `n` cases.
    fn perfect(self, n: usize) -> f64 {
        match self {
            Score::Rmse => 1000.0,
            Score::Hits { m, .. } => m * n as f64,
        }
    }
}

/// The fitness of programs over the cases (a program with a non-finite output scores 0).
struct Fit {
    prims: Arith,
    x: Columns,
    y: Vec<f64>,
    score: Score,
}

impl Fit {
    fn rmse(&self, p: &Phenotype, scratch: &mut Vec<f64>) -> f64 {
        let out = p.eval_columns(&self.prims, &self.x, self.y.len(), scratch);
        let se: f64 = out.iter().zip(&self.y).map(|(o, y)| (o - y).powi(2)).sum();
        (se / self.y.len().max(1) as f64).sqrt()
    }
}

impl Problem for Fit {
    fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
        thread_local! {
            static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
        }
        match self.score {
            Score::Rmse => {
                let rmse = SCRATCH.with_borrow_mut(|s| self.rmse(p, s));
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
            } => SCRATCH.with_borrow_mut(|s| {
                let out = p.eval_columns(&self.prims, &self.x, self.y.len(), s);
                out.iter()
                    .zip(&self.y)
                    .map(|(o, y)| {
                        let err = (o - y).abs();
                        if err <= precision {
                            m
                        } else {
                            (m - penalty * err).max(0.0)
                        }
                    })
                    .sum()
            }),
        }
    }
}

/// What a fit leaves: the genome, the best chromosome and its fitness.
struct Fitted {
    genome: Genome,
    prims: Arith,
    best: Chromosome,
    fitness: f64,
    generations: usize,
}

/// Gene Expression Programming for symbolic regression (Ferreira's multigenic chromosomes,
/// a linking function, optional random constants and homeotic genes), deterministic from
/// `seed`.
#[pyclass(name = "Regressor", module = "gepbot")]
pub struct Regressor {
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
    fitted: Option<Fitted>,
}

#[pymethods]
impl Regressor {
    #[new]
    #[pyo3(signature = (*, functions="+ - * /", head=7, genes=3, linker="+", constants=0, homeotic=0, population=100, generations=100, mutation=0.044, seed=1, score="rmse", m=100.0, precision=1e-4, penalty=1000.0, stop=true))]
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
                    "score {other:?}: give \"rmse\" (1000 / (1 + RMSE)) or \"hits\" (Ferreira's m per case within precision)"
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
                "mutation {mutation}: give a rate in [0, 1]"
            )));
        }
        Ok(Regressor {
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
            fitted: None,
        })
    }

    /// Evolves a program that maps the rows of `X` (n × d) to `y` (n); returns itself.
    fn fit<'py>(
        mut slf: PyRefMut<'py, Self>,
        x: PyReadonlyArray2<'py, f64>,
        y: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let x = x.as_array();
        let y: Vec<f64> = y.as_array().to_vec();
        if x.nrows() != y.len() || y.is_empty() {
            return Err(PyValueError::new_err(format!(
                "X has {} rows and y {} values: give one target per row (at least one)",
                x.nrows(),
                y.len()
            )));
        }
        let columns: Vec<Vec<f64>> = (0..x.ncols()).map(|j| x.column(j).to_vec()).collect();
        let (genome, funs) = slf.genome(columns.len())?;
        let n = y.len();
        let problem = Fit {
            prims: Arith { funs: funs.clone() },
            x: Columns { columns },
            y,
            score: slf.score,
        };
        let config = EngineConfig {
            population: slf.population,
            generations: slf.generations,
            target: slf.stop.then(|| slf.score.perfect(n)),
            rates: Rates {
                mutation: MutationRate::Rate(slf.mutation),
                one_point: 0.3,
                two_point: 0.3,
                ..Rates::default()
            },
            ..EngineConfig::default()
        };
        let seed = slf.seed;
        let mut engine = Engine::builder(genome.clone(), problem, config, seed)
            .build()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let last = slf
            .py()
            .detach(|| engine.run(|_| {}))
            .ok_or_else(|| PyRuntimeError::new_err("the engine ran no generation"))?;
        slf.fitted = Some(Fitted {
            genome,
            prims: Arith { funs },
            best: last.best_chromosome.clone(),
            fitness: last.best,
            generations: last.generation + 1,
        });
        Ok(slf)
    }

    /// The fitted program's predictions for the rows of `X`.
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let f = self.fitted()?;
        let x = x.as_array();
        let columns: Vec<Vec<f64>> = (0..x.ncols()).map(|j| x.column(j).to_vec()).collect();
        let p = Phenotype::express(&f.genome, &LinkerPrograms::new(&f.genome), &f.best);
        let mut scratch = Vec::new();
        let out = p
            .eval_columns(&f.prims, &Columns { columns }, x.nrows(), &mut scratch)
            .to_vec();
        Ok(out.into_pyarray(py))
    }

    /// The fitted program as an expression.
    #[getter]
    fn expression(&self) -> PyResult<String> {
        let f = self.fitted()?;
        let p = Phenotype::express(&f.genome, &LinkerPrograms::new(&f.genome), &f.best);
        Ok(p.expression(f.genome.alphabet()))
    }

    /// Its fitness on the training cases (by `score`).
    #[getter]
    fn fitness(&self) -> PyResult<f64> {
        Ok(self.fitted()?.fitness)
    }

    /// Generations run (fewer than asked when a perfect fit was found).
    #[getter]
    fn generations_run(&self) -> PyResult<usize> {
        Ok(self.fitted()?.generations)
    }

    fn __repr__(&self) -> String {
        match &self.fitted {
            None => format!(
                "gepbot.Regressor({} genes of head {}, unfitted)",
                self.genes, self.head
            ),
            Some(f) => format!("gepbot.Regressor(fitness {:.3})", f.fitness),
        }
    }
}

impl Regressor {
    fn fitted(&self) -> PyResult<&Fitted> {
        self.fitted
            .as_ref()
            .ok_or_else(|| PyRuntimeError::new_err("not fitted yet: call fit(X, y) first"))
    }

    /// The genome for `inputs` variables (x0.., or x for one) and the function of each index.
    fn genome(&self, inputs: usize) -> PyResult<(Genome, Vec<Fun>)> {
        let bad = |e: gep_core::GepError| PyValueError::new_err(e.to_string());
        let mut b = Alphabet::builder();
        let mut funs = Vec::new();
        for name in &self.functions {
            let f = Fun::parse(name).expect("checked in new");
            b = b.function(name, f.arity());
            funs.push(f);
        }
        for j in 0..inputs {
            let name = if inputs == 1 {
                "x".to_string()
            } else {
                format!("x{j}")
            };
            b = b.terminal(&name, TerminalKind::Input);
        }
        if self.constants > 0 {
            b = b.terminal("?", TerminalKind::RandomConstant);
        }
        if self.homeotic > 0 {
            for g in 0..self.genes {
                b = b.linker_terminal(&format!("A{}", g + 1), TerminalKind::Gene(g as u16));
            }
        }
        let alphabet = b.build().map_err(bad)?;
        let linking = if self.homeotic > 0 {
            let functions = self
                .functions
                .iter()
                .filter_map(|n| alphabet.symbol(n))
                .collect();
            Linking::Homeotic {
                cells: self.homeotic,
                functions,
            }
        } else if self.genes == 1 {
            Linking::Independent
        } else {
            let f = alphabet.symbol(&self.linker).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "linker {:?}: give one of the functions ({})",
                    self.linker,
                    self.functions.join(" ")
                ))
            })?;
            Linking::Fixed(LinkerTemplate::fold(&self.linker, f, self.genes))
        };
        let genes = self.genes + self.homeotic;
        let rnc = (self.constants > 0).then(|| RncConfig {
            count: self.constants,
            min: -10.0,
            max: 10.0,
            integer: false,
        });
        let genome =
            Genome::with_constants(alphabet, self.head, genes, linking, rnc).map_err(bad)?;
        Ok((genome, funs))
    }
}

/// A program evolved by [`FitnessEngine`], handed to the Python fitness function: callable on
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
}

impl Problem for PythonFitness {
    fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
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
/// fitness is an error over arrays.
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
    )?;
    let (genome, funs) = settings.genome(inputs.max(1))?;
    let genome = std::sync::Arc::new(genome);
    let prims = std::sync::Arc::new(Arith { funs });
    let problem = PythonFitness {
        fitness,
        genome: genome.clone(),
        prims: prims.clone(),
        error: std::sync::Mutex::new(None),
    };
    let config = EngineConfig {
        population,
        generations,
        target,
        rates: Rates {
            mutation: MutationRate::Rate(mutation),
            one_point: 0.3,
            two_point: 0.3,
            ..Rates::default()
        },
        ..EngineConfig::default()
    };
    let mut engine = Engine::builder((*genome).clone(), problem, config, seed)
        .build()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let last = py.detach(|| engine.run(|_| {}));
    if let Some(e) = engine
        .problem()
        .error
        .lock()
        .ok()
        .and_then(|mut e| e.take())
    {
        return Err(e);
    }
    let last = last.ok_or_else(|| PyRuntimeError::new_err("the engine ran no generation"))?;
    let phenotype = engine.express(&last.best_chromosome);
    Ok(Program {
        phenotype,
        genome,
        prims,
    })
}
