//! A team's world a step at a time, for `gepbot.envs.parallel_env` (PettingZoo): every
//! member one agent, stepped through gep-sim's team episode, which runs the team loop's
//! member moves.

use std::sync::Arc;

use gep_sim::continuous::{Command, ContinuousTask, EndReason, NoiseKey, TeamEpisode};
use gepbot::experiment::Task;
use numpy::PyArray1;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::env::{World, columns, config_task, observation};

self_cell::self_cell!(
    /// A team task and its episode.
    struct TeamCell {
        owner: Arc<ContinuousTask>,
        #[not_covariant]
        dependent: TeamEpisode,
    }
);

/// A team's world: one agent per member.
#[pyclass(name = "TeamWorld", module = "gepbot._native", unsendable)]
pub struct TeamWorld {
    task: Arc<ContinuousTask>,
    running: Option<TeamCell>,
    /// Each member's fitness before the last step.
    fitness: Vec<f64>,
}

/// Why member i's episode ended (`""`: it goes on).
fn why(e: &TeamEpisode<'_>, i: usize) -> &'static str {
    if e.acting(i) {
        return "";
    }
    match e.outcome(i).end {
        EndReason::Steps => "steps",
        EndReason::Collision => "collision",
        EndReason::Stagnation => "stagnation",
        EndReason::Battery => "battery",
    }
}

#[pymethods]
impl TeamWorld {
    /// The team world of a config (a path, or TOML text) with `sets` applied, in `world`.
    #[staticmethod]
    #[pyo3(signature = (path=None, text=None, world=None, sets=Vec::new()))]
    fn from_config(
        path: Option<std::path::PathBuf>,
        text: Option<String>,
        world: Option<String>,
        sets: Vec<String>,
    ) -> PyResult<Self> {
        let task = config_task(path.as_deref(), text.as_deref(), world.as_deref(), &sets)
            .map_err(crate::err)?;
        let Task::Continuous(t) = task else {
            return Err(PyValueError::new_err(
                "a grid room has one robot: use gepbot.make_env for grid rooms",
            ));
        };
        if !t.is_team() {
            return Err(PyValueError::new_err(format!(
                "team.size = {}: a lone robot is a Gymnasium environment (gepbot.make_env); give team.size > 1",
                t.team().size
            )));
        }
        let size = t.team().size;
        Ok(TeamWorld {
            task: Arc::new(t),
            running: None,
            fitness: vec![0.0; size],
        })
    }

    /// The world's spec, as `World.spec` gives it, with `members`.
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = &self.task;
        let d = PyDict::new(py);
        let cols = columns(t);
        d.set_item(
            "columns",
            cols.iter().map(|c| c.0.clone()).collect::<Vec<_>>(),
        )?;
        d.set_item("low", cols.iter().map(|c| c.1).collect::<Vec<_>>())?;
        d.set_item("high", cols.iter().map(|c| c.2).collect::<Vec<_>>())?;
        d.set_item("task", Task::Continuous((**t).clone()).task_name())?;
        d.set_item("world", &t.world().name)?;
        let dd = t.mode() == gep_sim::continuous::ControlMode::DifferentialDrive;
        d.set_item(
            "control",
            if dd { "differential-drive" } else { "discrete" },
        )?;
        if !dd {
            let n = t.terminals().count;
            d.set_item(
                "actions",
                cols[..n].iter().map(|c| c.0.clone()).collect::<Vec<_>>(),
            )?;
        }
        d.set_item("wheel_max", t.sensors().reach)?;
        d.set_item("members", t.team().size)?;
        d.set_item("steps", t.task().steps())?;
        d.set_item("physics", format!("{:?}", t.physics()).to_lowercase())?;
        Ok(d)
    }

    /// Starts the team's episode under the noise of `seed` and `generation` in `trial`;
    /// every member's first observation.
    #[pyo3(signature = (seed=0, generation=0, trial=0))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
        generation: u64,
        trial: usize,
    ) -> PyResult<Bound<'py, PyList>> {
        let key = NoiseKey { seed, generation };
        self.task
            .team_stepwise(key, trial)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        self.running = Some(TeamCell::new(self.task.clone(), |t| {
            t.team_stepwise(key, trial).expect("checked")
        }));
        self.fitness.iter_mut().for_each(|f| *f = 0.0);
        self.observations(py)
    }

    /// Carries out `actions[i]` for member i (ignored for a member that no longer acts):
    /// each member's observation, reward, terminated, truncated, fitness, as lists.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: Vec<Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyList>, Vec<f64>, Vec<bool>, Vec<bool>, Vec<f64>)> {
        let n = self.task.team().size;
        if actions.len() != n {
            return Err(PyValueError::new_err(format!(
                "{} actions for a team of {n}: give one per member",
                actions.len()
            )));
        }
        let Some(cell) = &mut self.running else {
            return Err(PyRuntimeError::new_err(
                "step() before reset(): call reset() first",
            ));
        };
        if cell.with_dependent(|_, e| e.done()) {
            return Err(PyRuntimeError::new_err(
                "step() after the team's episode ended: call reset() first",
            ));
        }
        let mut commands = Vec::with_capacity(n);
        for (i, a) in actions.iter().enumerate() {
            let acting = cell.with_dependent(|_, e| e.acting(i));
            commands.push(if acting {
                World::command(&self.task, false, a)?
            } else {
                Command::Terminals([u16::MAX; 2])
            });
        }
        cell.with_dependent_mut(|_, e| e.step(&commands));
        let (fitness, ended): (Vec<f64>, Vec<&'static str>) =
            cell.with_dependent(|_, e| (0..n).map(|i| (e.fitness(i), why(e, i))).unzip());
        let rewards: Vec<f64> = (fitness.iter().zip(&self.fitness))
            .map(|(a, b)| a - b)
            .collect();
        self.fitness.clone_from(&fitness);
        let truncated: Vec<bool> = ended.iter().map(|w| *w == "steps").collect();
        let terminated: Vec<bool> = ended
            .iter()
            .map(|w| !w.is_empty() && *w != "steps")
            .collect();
        Ok((
            self.observations(py)?,
            rewards,
            terminated,
            truncated,
            fitness,
        ))
    }
}

impl TeamWorld {
    /// Every member's observation.
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let t = &self.task;
        let obs: Vec<Vec<f32>> = match &self.running {
            None => Vec::new(),
            Some(c) => c.with_dependent(|_, e| {
                (0..e.size())
                    .map(|i| observation(t, e.readings(i), e.state(i), e.outcome(i).food))
                    .collect()
            }),
        };
        PyList::new(py, obs.into_iter().map(|o| PyArray1::from_vec(py, o)))
    }
}
