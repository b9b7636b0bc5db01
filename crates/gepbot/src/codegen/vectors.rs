//! Test vectors: random inputs and gepbot's own outputs for them, to check exported code.

use std::fmt::Write;

use gep_core::{Phenotype, Prng, RngExt, SeedableRng};
use gep_sim::continuous::{ContinuousTask, DualPrimitives};

use super::grid_table;
use crate::experiment::Task;

/// Random inputs (seeded) and gepbot's own outputs for them, as CSV lines: for a grid
/// controller every mask and its move; for a continuous one `count` draws of the readings in
/// [0, range] (and the battery in [0, 1]) and the returned terminal(s).
pub fn vectors(task: &Task, p: &Phenotype, count: usize) -> String {
    let mut out = String::new();
    match task {
        Task::Grid(_) => {
            for (m, a) in grid_table(p).iter().enumerate() {
                let _ = writeln!(out, "{m};{a}");
            }
        }
        Task::Continuous(t) => {
            let mut rng = Prng::seed_from_u64(1);
            for _ in 0..count {
                let (sensors, battery) = draw(&mut rng, t.robot().range);
                let inputs: Vec<String> = sensors
                    .iter()
                    .chain([&battery])
                    .map(|v| v.to_string())
                    .collect();
                let outs: Vec<String> = outputs(t, p, &sensors, battery)
                    .iter()
                    .map(u16::to_string)
                    .collect();
                let _ = writeln!(out, "{};{}", inputs.join(","), outs.join(","));
            }
        }
    }
    out
}

/// Random readings of the 8 sensors in [0, range] and a battery in [0, 1].
fn draw(rng: &mut Prng, range: f32) -> (Vec<f32>, f32) {
    let sensors: Vec<f32> = (0..8)
        .map(|_| {
            // a quarter of the readings at the range: nothing in sight
            if rng.random_bool(0.25) {
                range
            } else {
                rng.random_range(0.0..range)
            }
        })
        .collect();
    (sensors, rng.random_range(0.0..1.0))
}

/// The terminal(s) the controller returns for these readings, as gepbot evaluates it.
fn outputs(t: &ContinuousTask, p: &Phenotype, sensors: &[f32], battery: f32) -> Vec<u16> {
    let terms = t.terminals();
    let mut r = terms.readings();
    r[..8].copy_from_slice(sensors);
    r[terms.near] = sensors.iter().copied().fold(f32::INFINITY, f32::min);
    if let Some(e) = terms.energy {
        r[e] = battery;
    }
    if t.mode().outputs() == 2 && p.outputs() == 2 {
        let mut o = [0u16; 2];
        p.eval_outputs(&DualPrimitives, &r, &mut o);
        o.to_vec()
    } else {
        vec![p.eval(&DualPrimitives, &r)]
    }
}
