//! `gepbot._native`: gepbot's engine, worlds and run files for Python (PyO3, abi3). The
//! Python package `gepbot` (beside this crate) re-exports it with its docstrings and stubs.

mod configs;
mod env;
mod fitting;
mod messages;
mod regression;
mod render;
mod team;
mod vector;

use std::path::{Path, PathBuf};

use gep_runfile::RunFile;
use gepbot::controller::Controller;
use gepbot::evolution::EvolveRequest;
use gepbot::signals::Outcome;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// A gepbot error as a Python `ValueError` with the CLI's one-line message in Python terms.
fn err(e: anyhow::Error) -> PyErr {
    PyValueError::new_err(messages::python_terms(&format!("{e:#}").replace('\n', " ")))
}

/// Serialisable data as Python objects (through JSON: numbers, strings, lists, dicts).
fn to_py<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| err(e.into()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A config given as a dict in the TOML's shape, written as TOML where the run file's header
/// records it (a temporary file named after `name`).
fn dict_config(py: Python<'_>, config: &Bound<'_, PyDict>) -> PyResult<PathBuf> {
    let json: String = py
        .import("json")?
        .call_method1("dumps", (config,))?
        .extract()?;
    let value: serde_json::Value = serde_json::from_str(&json).map_err(|e| err(e.into()))?;
    let toml_value: toml::Value =
        serde_json::from_value(value).map_err(|e| PyValueError::new_err(format!("config: {e}")))?;
    let text =
        toml::to_string(&toml_value).map_err(|e| PyValueError::new_err(format!("config: {e}")))?;
    let name = toml_value
        .get("name")
        .and_then(|n| n.as_str())
        .unwrap_or("config")
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '_')
        .collect::<String>();
    // a folder of its own per call (created, never reused): two calls never share a file
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("gepbot-py-{}-{call}", std::process::id()));
    std::fs::create_dir(&dir).map_err(|e| {
        PyValueError::new_err(format!(
            "{}: cannot create the config's folder ({e})",
            dir.display()
        ))
    })?;
    let path = dir.join(format!(
        "{}.toml",
        if name.is_empty() { "config" } else { &name }
    ));
    gep_runfile::files::write_new(&path, text.as_bytes(), &[], false).map_err(err)?;
    Ok(path)
}

/// A Python value as the TOML text of `--set KEY=VALUE`.
fn toml_literal(py: Python<'_>, v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = v.extract::<String>() {
        return Ok(toml::Value::String(s).to_string());
    }
    let json: String = py.import("json")?.call_method1("dumps", (v,))?.extract()?;
    let value: serde_json::Value = serde_json::from_str(&json).map_err(|e| err(e.into()))?;
    let t: toml::Value = serde_json::from_value(value)
        .map_err(|e| PyValueError::new_err(format!("override: {e}")))?;
    Ok(t.to_string())
}

/// Runs `f` with the stop request cleared before and after: a Ctrl-C stops this run only, and
/// one at the prompt later is the interpreter's own again.
fn stoppable<T>(f: impl FnOnce() -> anyhow::Result<T>) -> anyhow::Result<T> {
    let stop = gepbot::signals::Stop::install()?;
    stop.clear();
    stop.arm(true);
    let result = f();
    stop.arm(false);
    stop.clear();
    result
}

/// Runs `f` on `threads` worker threads (default: the process's pool, all cores), checked as
/// the CLI checks `--threads`.
fn in_pool<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> anyhow::Result<T> + Send,
) -> anyhow::Result<T> {
    let Some(t) = threads else { return f() };
    let (max, per) = gepbot::evolution::max_threads();
    gepbot::evolution::check_threads(t, max, &per)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(t)
        .build()
        .map_err(|e| anyhow::anyhow!("threads={t}: cannot set up the thread pool ({e})"))?;
    pool.install(f)
}

/// Runs a config (a path, or a dict in the TOML's shape) as `gepbot evolve` does, with the
/// interpreter's lock released; returns the run file it wrote, opened.
#[pyfunction]
#[pyo3(signature = (config=None, *, runs=None, seed=None, threads=None, generations=None, out=None, overrides=None, force=false, callback=None, resume=None))]
#[allow(clippy::too_many_arguments)]
fn evolve_config(
    py: Python<'_>,
    config: Option<&Bound<'_, PyAny>>,
    runs: Option<usize>,
    seed: Option<u64>,
    threads: Option<usize>,
    generations: Option<usize>,
    out: Option<PathBuf>,
    overrides: Option<&Bound<'_, PyDict>>,
    force: bool,
    callback: Option<Py<PyAny>>,
    resume: Option<PathBuf>,
) -> PyResult<RunFileHandle> {
    // a dict, or a shipped config's name, is run from a temporary file: named as given
    let (path, temporary) = match config.map(|c| (c.cast::<PyDict>(), c)) {
        None => (None, None),
        Some((Ok(d), _)) => (
            Some(dict_config(py, d)?),
            Some("config (the dict given)".to_string()),
        ),
        Some((Err(_), c)) => {
            let given = c.extract::<PathBuf>()?;
            match configs::materialize(&given)? {
                Some(p) => (
                    Some(p),
                    Some(format!(
                        "the shipped config {:?}",
                        given.display().to_string()
                    )),
                ),
                None => (Some(given), None),
            }
        }
    };
    let result = run_config(
        py,
        path.clone(),
        resume,
        runs,
        seed,
        threads,
        generations,
        out,
        overrides,
        force,
        callback,
    );
    let (Some(path), Some(shown)) = (path, temporary) else {
        return result;
    };
    configs::remove(&path);
    result.map_err(|e| {
        if e.is_instance_of::<PyValueError>(py) {
            let text = e.value(py).to_string();
            PyValueError::new_err(messages::named(&text, &path, &shown))
        } else {
            e
        }
    })
}

/// [`evolve_config`] on a config file.
#[allow(clippy::too_many_arguments)]
fn run_config(
    py: Python<'_>,
    path: Option<PathBuf>,
    resume: Option<PathBuf>,
    runs: Option<usize>,
    seed: Option<u64>,
    threads: Option<usize>,
    generations: Option<usize>,
    out: Option<PathBuf>,
    overrides: Option<&Bound<'_, PyDict>>,
    force: bool,
    callback: Option<Py<PyAny>>,
) -> PyResult<RunFileHandle> {
    let mut sets = Vec::new();
    for (k, v) in overrides.into_iter().flat_map(|d| d.iter()) {
        let key: String = k.extract()?;
        sets.push(format!("{key}={}", toml_literal(py, &v)?));
    }
    let stem = path
        .as_deref()
        .and_then(Path::file_stem)
        .map_or("run".into(), |s| s.to_string_lossy().into_owned());
    // resumed alone, the output is the partial file's target (the library says so otherwise)
    let given = out.is_some();
    let out = out
        .or_else(|| {
            resume
                .as_deref()
                .filter(|_| path.is_none())
                .and_then(gep_runfile::files::target_of_partial)
        })
        .unwrap_or_else(|| Path::new("runs").join(format!("{stem}.mcap")));
    let derived = resume.is_some() && path.is_none() && !given;
    let request = EvolveRequest {
        config: path,
        resume,
        runs,
        seed,
        // a process-wide pool can be set once; each call here runs in a pool of its own
        threads: None,
        generations,
        sets,
        out: (!derived).then(|| out.clone()),
        force,
        quiet: true,
        ..EvolveRequest::default()
    };
    // the callback's first exception ends nothing here: it is raised once the run file is done
    let failed: std::sync::Mutex<Option<PyErr>> = std::sync::Mutex::new(None);
    let observe = |run: usize, r: &gep_core::GenerationRecord| {
        let Some(cb) = &callback else { return };
        Python::attach(|py| {
            let stats = PyDict::new(py);
            let called = (|| -> PyResult<()> {
                stats.set_item("run", run)?;
                stats.set_item("generation", r.generation)?;
                stats.set_item("best", r.best)?;
                stats.set_item("mean", r.mean)?;
                stats.set_item("median", r.median)?;
                stats.set_item("worst", r.worst)?;
                stats.set_item("evaluations", r.evaluations)?;
                stats.set_item("successes", r.successes)?;
                stats.set_item("expression", &r.best_expression)?;
                cb.call1(py, (stats,))?;
                Ok(())
            })();
            if let Err(e) = called
                && let Ok(mut f) = failed.lock()
            {
                f.get_or_insert(e);
            }
        });
    };
    let observer: Option<gepbot::evolution::Observer<'_>> = callback
        .as_ref()
        .map(|_| &observe as gepbot::evolution::Observer<'_>);
    let outcome = py
        .detach(|| {
            stoppable(|| {
                in_pool(threads, || {
                    gepbot::evolution::evolve_observed(request, None, None, observer)
                })
            })
        })
        .map_err(err)?;
    if let Some(e) = failed.lock().ok().and_then(|mut f| f.take()) {
        return Err(e);
    }
    match outcome {
        Outcome::Done => open(out),
        Outcome::Interrupted(_) => {
            let partial = gep_runfile::files::partial_path(&out);
            let kept = if partial.exists() { partial } else { out };
            Err(stopped(
                py,
                format!(
                    "{}: stopped; it keeps every finished generation; continue with gepbot.evolve(resume={:?}{})",
                    kept.display(),
                    kept.display().to_string(),
                    if force { ", force=True" } else { "" }
                ),
            ))
        }
    }
}

/// The error of a run a signal stopped: a KeyboardInterrupt saying `what` (what is kept and
/// how to continue), or the interpreter's own error when its handler raised another.
fn stopped(py: Python<'_>, what: String) -> PyErr {
    match py.check_signals() {
        Err(e) if !e.is_instance_of::<PyKeyboardInterrupt>(py) => e,
        _ => PyKeyboardInterrupt::new_err(what),
    }
}

/// Opens any run file (a killed one too).
#[pyfunction]
fn open(path: PathBuf) -> PyResult<RunFileHandle> {
    let file = RunFile::read(&path).map_err(err)?;
    Ok(RunFileHandle { path, file })
}

/// The study's statistics of one experiment's run files (`paths`), and with `compare` (another
/// experiment's files) the Mann-Whitney comparison, as `gepbot report --json` gives them.
#[pyfunction]
#[pyo3(signature = (paths, compare=None, generations=None))]
fn report<'py>(
    py: Python<'py>,
    paths: Vec<PathBuf>,
    compare: Option<Vec<PathBuf>>,
    generations: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    use gepbot::analysis;
    let (stats, comparison) = py
        .detach(|| -> anyhow::Result<_> {
            let a = analysis::load(&paths, generations)?;
            let mut stats = vec![analysis::statistics(&a)];
            let mut comparison = None;
            if let Some(b) = &compare {
                let b = analysis::load(b, generations)?;
                stats.push(analysis::statistics(&b));
                comparison = Some(analysis::compare(&a, &b));
            }
            Ok((stats, comparison))
        })
        .map_err(err)?;
    let out = serde_json::json!({ "experiments": stats, "comparison": comparison });
    to_py(py, &out)
}

/// The whole study (or the experiments `only`) into `out` at `scale`, as `gepbot study`
/// runs it (configs from `configs`; with `report_only`, only the report of the run files
/// there; with `beyond`, the experiments beyond the study too); its results, as `gepbot study
/// --json` prints them.
#[pyfunction]
#[pyo3(signature = (out, *, scale=1.0, only=None, configs=None, threads=None, report_only=false, beyond=false))]
// a Python function's keyword arguments, one Rust argument each
#[allow(clippy::too_many_arguments)]
fn study<'py>(
    py: Python<'py>,
    out: PathBuf,
    scale: f64,
    only: Option<Vec<String>>,
    configs: Option<PathBuf>,
    threads: Option<usize>,
    report_only: bool,
    beyond: bool,
) -> PyResult<Bound<'py, PyAny>> {
    use gepbot::reproduction::Studied;
    let request = gepbot::reproduction::StudyRequest {
        folder: out.clone(),
        only: only.unwrap_or_default(),
        beyond,
        scale,
        threads: None,
        configs: configs.unwrap_or_else(|| PathBuf::from("configs")),
        slurm: false,
        shards: 1,
        report_only,
        quiet: true,
        live: None,
        json: true,
    };
    match py
        .detach(|| stoppable(|| in_pool(threads, || gepbot::reproduction::study(&request))))
        .map_err(err)?
    {
        Studied::Reported(results) => to_py(py, &results),
        Studied::Scripted => Err(err(anyhow::anyhow!(
            "{}: no report was written",
            out.display()
        ))),
        Studied::Interrupted(_) => Err(stopped(
            py,
            format!(
                "{}: stopped; the same call continues where it stopped",
                out.display()
            ),
        )),
    }
}

/// The built-in worlds, as `gepbot worlds --json` lists them.
#[pyfunction]
fn worlds(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let w = gepbot::worlds::describe().map_err(err)?;
    to_py(py, &w)
}

/// An opened run file.
#[pyclass(name = "RunFile", module = "gepbot")]
struct RunFileHandle {
    path: PathBuf,
    file: RunFile,
}

#[pymethods]
impl RunFileHandle {
    /// The file's path.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The recorded config, as a dict.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value: toml::Value = toml::from_str(&self.file.config.config).map_err(|e| {
            PyValueError::new_err(format!("{}: recorded config: {e}", self.path.display()))
        })?;
        to_py(py, &value)
    }

    /// Whether the file ends early (a killed run).
    #[getter]
    fn truncated(&self) -> bool {
        self.file.truncated
    }

    /// Whether every run the file records ended (a file of a stopped or killed run is not
    /// complete, even when closed cleanly).
    #[getter]
    fn complete(&self) -> bool {
        let f = &self.file;
        !f.truncated
            && f.config.seeds.iter().all(|(k, _)| {
                f.runs.iter().any(|r| {
                    r.run == *k
                        && r.cut.is_none()
                        && r.summary.as_ref().is_some_and(|s| !s.interrupted)
                })
            })
            && f.teams.iter().all(|t| t.summary.is_some())
    }

    /// The runs in the file, by index.
    fn runs(&self) -> Vec<usize> {
        self.file.runs.iter().map(|r| r.run).collect()
    }

    /// One row per run and generation with the columns of `report --csv`'s generations.csv:
    /// a pandas DataFrame, or a list of dicts when pandas is missing (or `as_dicts=True`).
    #[pyo3(signature = (*, as_dicts=false))]
    fn generations<'py>(&self, py: Python<'py>, as_dicts: bool) -> PyResult<Bound<'py, PyAny>> {
        let rows = PyList::empty(py);
        let label = self.file.config.name.clone();
        for r in &self.file.runs {
            for g in &r.generations {
                let d = PyDict::new(py);
                d.set_item("experiment", &label)?;
                d.set_item("run", r.run)?;
                d.set_item("seed", r.seed)?;
                d.set_item("generation", g.generation)?;
                d.set_item("best", g.best)?;
                d.set_item("mean", g.mean)?;
                d.set_item("median", g.median)?;
                d.set_item("worst", g.worst)?;
                d.set_item("evaluations", g.evaluations)?;
                d.set_item("computed", g.computed)?;
                d.set_item("successes", g.successes)?;
                d.set_item("mean_size", g.mean_size)?;
                rows.append(d)?;
            }
        }
        if as_dicts {
            return Ok(rows.into_any());
        }
        match py.import("pandas") {
            Ok(pd) => {
                let columns = PyList::new(py, gepbot::tidy_csv::GENERATION_COLUMNS)?;
                let kwargs = PyDict::new(py);
                kwargs.set_item("columns", columns)?;
                pd.call_method("DataFrame", (rows,), Some(&kwargs))
            }
            Err(_) => Ok(rows.into_any()),
        }
    }

    /// The best controller of `run` at `generation` (default: the last recorded).
    #[pyo3(signature = (run=0, generation=None))]
    fn best(&self, py: Python<'_>, run: usize, generation: Option<usize>) -> PyResult<Best> {
        let path = self.path.clone();
        let c = py
            .detach(|| Controller::recorded(&path, run, generation))
            .map_err(err)?;
        Ok(Best { controller: c })
    }

    fn __repr__(&self) -> String {
        format!(
            "gepbot.RunFile({:?}: {} run(s) of {})",
            self.path.display().to_string(),
            self.file.runs.len(),
            self.file.config.name
        )
    }
}

/// A run's best controller.
#[pyclass(name = "Controller", module = "gepbot")]
struct Best {
    controller: Controller,
}

impl Best {
    /// The training task, or the same task in `world`.
    fn task(&self, world: Option<&str>) -> PyResult<gepbot::experiment::Task> {
        let task = &self.controller.exp.task;
        match world {
            None => Ok(task.clone()),
            Some(w) => task
                .in_world(w)
                .map_err(|e| PyValueError::new_err(format!("world {w}: {e}"))),
        }
    }
}

#[pymethods]
impl Best {
    /// Its expression.
    #[getter]
    fn expression(&self) -> String {
        self.controller.best.expression.clone()
    }

    /// Its genes in Karva notation.
    #[getter]
    fn karva(&self) -> String {
        self.controller.best.karva.clone()
    }

    /// Its recorded fitness.
    #[getter]
    fn fitness(&self) -> f64 {
        self.controller.best.fitness
    }

    /// The generation it is the best of.
    #[getter]
    fn generation(&self) -> usize {
        self.controller.best.generation
    }

    /// A network's weights (`kind = "neural"`: each hidden unit's bias and input weights,
    /// then each output's bias and hidden weights), or None for a GEP controller.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        let net = self.controller.network()?;
        Some(net.weights().to_vec().into_pyarray(py))
    }

    /// Its fitness in the training world, or in `world`.
    #[pyo3(signature = (world=None))]
    fn evaluate(&self, py: Python<'_>, world: Option<&str>) -> PyResult<f64> {
        let task = self.task(world)?;
        let key = self.controller.noise_key();
        if let Some(net) = self.controller.network() {
            return Ok(py.detach(|| gepbot::neural::fitness(&task, &net, key)));
        }
        let team = self.controller.team();
        let members: Vec<&gep_core::Phenotype> = team.iter().collect();
        Ok(py.detach(|| task.members_fitness(&members, key)))
    }

    /// Its episode from the first start (in the training world, or `world`) as numpy arrays:
    /// `time` (s), `position` (n × 2, m), `heading` (rad), `readings` (n × 8, continuous
    /// worlds; NaN at the start pose, before the first reading), `gene` (the gene whose result drove each step), `action` (n × 2: the command of each step as an index into `action_names`, the terminals of the alphabet; the second column is the right wheel of differential drive; -1: none), and `fitness`.
    #[pyo3(signature = (world=None))]
    fn replay<'py>(&self, py: Python<'py>, world: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let task = self.task(world)?;
        let key = self.controller.noise_key();
        let r = match self.controller.network() {
            Some(net) => py.detach(|| {
                let net = gep_sim::network::Controller::Network(&net);
                gepbot::simulate::replay_controllers(&task, &[net], key)
            }),
            None => {
                let team = self.controller.team();
                let members: Vec<&gep_core::Phenotype> = team.iter().collect();
                py.detach(|| gepbot::simulate::replay_members(&task, &members, key))
            }
        };
        let n = r.frames.len();
        let time: Vec<f64> = r.frames.iter().map(|f| f.t).collect();
        let position: Vec<Vec<f64>> = r.frames.iter().map(|f| vec![f.x, f.y]).collect();
        let heading: Vec<f64> = r.frames.iter().map(|f| f.theta).collect();
        let width = r.frames.iter().map(|f| f.readings.len()).max().unwrap_or(0);
        let readings: Vec<Vec<f64>> = r
            .frames
            .iter()
            .map(|f| {
                let mut v: Vec<f64> = f.readings.iter().map(|&x| x as f64).collect();
                v.resize(width, f64::NAN);
                v
            })
            .collect();
        let gene: Vec<u64> = r.frames.iter().map(|f| f.gene as u64).collect();
        let d = PyDict::new(py);
        d.set_item("time", time.into_pyarray(py))?;
        d.set_item(
            "position",
            PyArray2::from_vec2(py, &position).map_err(|e| PyValueError::new_err(e.to_string()))?,
        )?;
        d.set_item("heading", heading.into_pyarray(py))?;
        let readings = if width == 0 {
            PyArray2::<f64>::zeros(py, [n, 0], false)
        } else {
            PyArray2::from_vec2(py, &readings).map_err(|e| PyValueError::new_err(e.to_string()))?
        };
        d.set_item("readings", readings)?;
        d.set_item("gene", PyArray1::from_vec(py, gene))?;
        let names: Vec<String> = self
            .controller
            .exp
            .genome
            .alphabet()
            .terminals()
            .iter()
            .map(|t| t.name.clone())
            .collect();
        // a network's wheel speeds under differential drive command no terminal: -1
        let terminal = |a: i32| {
            if (0..names.len() as i32).contains(&a) {
                a as i64
            } else {
                -1
            }
        };
        let action: Vec<Vec<i64>> = r
            .frames
            .iter()
            .map(|f| f.action.iter().map(|&a| terminal(a)).collect())
            .collect();
        d.set_item(
            "action",
            PyArray2::from_vec2(py, &action).map_err(|e| PyValueError::new_err(e.to_string()))?,
        )?;
        d.set_item("action_names", names)?;
        d.set_item("fitness", r.fitness)?;
        Ok(d)
    }

    /// The action it takes on `observation` (a `gepbot.envs` observation of its task).
    fn act<'py>(&self, py: Python<'py>, observation: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
        env::act(py, self, &observation)
    }

    fn __repr__(&self) -> String {
        format!(
            "gepbot.Controller(generation {}, fitness {}: {})",
            self.controller.best.generation,
            self.controller.best.fitness,
            self.controller.best.expression
        )
    }
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(evolve_config, m)?)?;
    m.add_function(wrap_pyfunction!(open, m)?)?;
    m.add_function(wrap_pyfunction!(worlds, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_class::<RunFileHandle>()?;
    m.add_class::<Best>()?;
    m.add_class::<env::World>()?;
    m.add_class::<team::TeamWorld>()?;
    m.add_class::<vector::Worlds>()?;
    m.add_class::<regression::Regressor>()?;
    m.add_class::<regression::Program>()?;
    m.add_function(wrap_pyfunction!(regression::evolve_program, m)?)?;
    m.add_function(wrap_pyfunction!(configs::configs, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
