//! N worlds of one task stepped in one call, for `gepbot.envs.GepbotVectorEnv` (Gymnasium's
//! `VectorEnv`, next-step autoreset): each world is a [`World`], stepped in a loop in Rust
//! with the interpreter's lock held only to read the actions and write the arrays.

use gep_sim::continuous::{Command, ControlMode};
use gep_sim::grid::Move;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::env::{Order, World};

/// N copies of one world, each with its own episode.
#[pyclass(name = "Worlds", module = "gepbot._native", unsendable)]
pub struct Worlds {
    worlds: Vec<World>,
    width: usize,
}

/// What one call of [`Worlds::step`] returns: observations (N × width), rewards,
/// terminated, truncated, and which worlds were reset (next-step autoreset) instead of
/// stepped.
type Batch<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
);

impl Worlds {
    /// Every world's observation as one N × width array.
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let mut flat = Vec::with_capacity(self.worlds.len() * self.width);
        for w in &self.worlds {
            w.observe_into(&mut flat);
        }
        PyArray1::from_vec(py, flat).reshape([self.worlds.len(), self.width])
    }

    /// The order of world i's action: row i of `discrete` or of `wheels`, checked.
    fn order_of(
        &self,
        i: usize,
        discrete: Option<&[i64]>,
        wheels: Option<&[f64]>,
    ) -> PyResult<Order> {
        let w = &self.worlds[i];
        if w.is_grid() {
            let a = discrete.map_or(-1, |d| d[i]);
            return match a {
                0..=3 => Ok(Order::Move(Some(Move::ALL[a as usize]))),
                4 => Ok(Order::Move(None)),
                _ => Err(PyValueError::new_err(format!(
                    "actions[{i}] = {a} is outside Discrete(5): give 0..3 for MF, MB, MR, ML or 4 for no action"
                ))),
            };
        }
        let t = w.continuous().expect("a continuous world");
        if t.mode() == ControlMode::DifferentialDrive {
            let reach = t.sensors().reach as f64;
            let (l, r) = wheels.map_or((f64::NAN, f64::NAN), |v| (v[2 * i], v[2 * i + 1]));
            if !((0.0..=reach).contains(&l) && (0.0..=reach).contains(&r)) {
                return Err(PyValueError::new_err(format!(
                    "actions[{i}] = [{l}, {r}] is outside the action space: two wheel speeds in 0..={reach} m/s"
                )));
            }
            return Ok(Order::Command(Command::Wheels(l as f32, r as f32)));
        }
        let n = t.terminals().count as i64;
        let a = discrete.map_or(-1, |d| d[i]);
        if !(0..n).contains(&a) {
            return Err(PyValueError::new_err(format!(
                "actions[{i}] = {a} is outside Discrete({n}): give the index of a terminal of action_names"
            )));
        }
        Ok(Order::Command(Command::Terminals([a as u16; 2])))
    }
}

#[pymethods]
impl Worlds {
    /// `n` copies of `world` (its task shared), none started.
    #[new]
    fn new(world: &World, n: usize) -> PyResult<Self> {
        if n == 0 {
            return Err(PyValueError::new_err(
                "num_envs = 0: give at least one world",
            ));
        }
        Ok(Worlds {
            worlds: (0..n).map(|_| world.twin()).collect(),
            width: world.columns().len(),
        })
    }

    /// Starts every world's episode from `start`, world i under the noise of `seeds[i]`,
    /// `generation` and `trial`; the observations.
    #[pyo3(signature = (seeds, start=0, generation=0, trial=0))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: PyReadonlyArray1<'py, u64>,
        start: usize,
        generation: u64,
        trial: usize,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let seeds = seeds.as_slice()?;
        if seeds.len() != self.worlds.len() {
            return Err(PyValueError::new_err(format!(
                "{} seeds for {} worlds: give one per world",
                seeds.len(),
                self.worlds.len()
            )));
        }
        for (w, &s) in self.worlds.iter_mut().zip(seeds) {
            w.open(start, s, generation, trial)?;
        }
        self.observations(py)
    }

    /// Steps every world by its action (`discrete`: N indices; `wheels`: N × 2 speeds under
    /// differential drive); a world whose episode ended at the last call is reset instead
    /// (from start 0, under the noise of `seeds[i]`), its action ignored, as Gymnasium's
    /// next-step autoreset does.
    #[pyo3(signature = (seeds, discrete=None, wheels=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        seeds: PyReadonlyArray1<'py, u64>,
        discrete: Option<PyReadonlyArray1<'py, i64>>,
        wheels: Option<numpy::PyReadonlyArray2<'py, f64>>,
    ) -> PyResult<Batch<'py>> {
        let n = self.worlds.len();
        let seeds = seeds.as_slice()?;
        let discrete = match &discrete {
            Some(d) => Some(d.as_slice()?),
            None => None,
        };
        let wheels_shape = wheels.as_ref().map(|w| w.shape().to_vec());
        let wheels = match &wheels {
            Some(w) => Some(w.as_slice()?),
            None => None,
        };
        if seeds.len() != n
            || discrete.is_some_and(|d| d.len() != n)
            || wheels_shape.is_some_and(|s| s != [n, 2])
        {
            return Err(PyValueError::new_err(format!(
                "actions for {n} worlds: give {n} actions (and {n} seeds)"
            )));
        }
        // every action checked before any world moves: a bad one changes nothing
        let ended: Vec<bool> = self.worlds.iter().map(World::ended).collect();
        let mut orders = Vec::with_capacity(n);
        for (i, &e) in ended.iter().enumerate() {
            orders.push(if e {
                None
            } else {
                Some(self.order_of(i, discrete, wheels)?)
            });
        }
        let mut rewards = vec![0.0; n];
        let mut terminated = vec![false; n];
        let mut truncated = vec![false; n];
        for (i, (w, order)) in self.worlds.iter_mut().zip(orders).enumerate() {
            match order {
                None => w.open(0, seeds[i], 0, 0)?,
                Some(o) => (rewards[i], terminated[i], truncated[i]) = w.advance(o),
            }
        }
        Ok((
            self.observations(py)?,
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, terminated),
            PyArray1::from_vec(py, truncated),
            PyArray1::from_vec(py, ended),
        ))
    }
}
