//! Chapter 3: obstacle avoidance and its head sweep, adaptation to a similar and a more
//! complex world, sensor-velocity control, and mgGEP's differential drive. The claims are
//! weighed in `docs/FIDELITY.md` ("Continuous worlds", tables under "Chapter 3"); each config
//! is `configs/CONFIG.toml`.

use super::rows::Names::{Are, Own, PerHead};
use super::rows::{Alg, ExperimentRow, Pairs, Runs};

/// ugGEP with actions.
const UG: &[Alg] = &[Alg("ug", "ugGEP")];
/// ugGEP with sensor-velocity control.
const SENSOR: &[Alg] = &[Alg("sensor", "ugGEP-sensor")];
/// mgGEP 2×4 with independent outputs: differential drive.
const DD: &[Alg] = &[Alg("dd", "mgGEP 2×4 dd")];

/// oa-ug's head sweep.
const OA_HEADS: &[usize] = &[2, 3, 4, 5, 6, 7, 8, 9, 10];
/// multi-out's head sweep but for head 4, the config's own (multi-out-dd).
const DD_HEADS: &[usize] = &[2, 3, 5, 6, 7, 8, 9, 10];

/// Chapter 3's experiments, in the study's order.
pub const EXPERIMENTS: &[ExperimentRow] = &[
    ExperimentRow {
        id: "oa-ug",
        title: "obstacle avoidance in test2, ugGEP 1×4: success against head size",
        runs: &[Runs::new("oa-ug-h{h}", "oa-ug", UG).heads(OA_HEADS)],
        rows: &[Own],
        sweep: &[Own],
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "adapt-similar",
        title: "trained in train2, tested in the similar test2 (final populations by phenotype length)",
        runs: &[Runs::new("adapt-similar", "adapt-similar", UG)],
        rows: &[Own],
        generalize: &[("adapt-similar", "test2")],
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "adapt-complex",
        title: "trained in train1, tested in the more complex test1 (final populations by phenotype length)",
        runs: &[Runs::new("adapt-complex", "adapt-complex", UG)],
        rows: &[Own],
        generalize: &[("adapt-complex", "test1")],
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "sensor-vel",
        title: "sensor-velocity control against actions in test2 and train2 → test2",
        runs: &[
            Runs::new("sensor-vel-sensor", "sensor-vel-sensor", SENSOR),
            Runs::new("sensor-vel-actions", "sensor-vel-actions", UG),
            Runs::new("sensor-vel-sensor-adapt", "sensor-vel-sensor-adapt", SENSOR),
            Runs::new("sensor-vel-actions-adapt", "sensor-vel-actions-adapt", UG),
        ],
        rows: &[Own],
        pairs: &[Pairs::Are(&[
            ("sensor-vel-sensor", "sensor-vel-actions"),
            ("sensor-vel-sensor-adapt", "sensor-vel-actions-adapt"),
        ])],
        generalize: &[
            ("sensor-vel-sensor-adapt", "test2"),
            ("sensor-vel-actions-adapt", "test2"),
        ],
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "multi-out",
        title: "mgGEP 2×4 differential drive against ugGEP 1×8 and ugGEP-sensor 1×8",
        runs: &[
            Runs::new("multi-out-dd", "multi-out-dd", DD),
            // train1 → test1
            Runs::new("multi-out-dd-adapt", "multi-out-dd-adapt", DD),
            Runs::new("multi-out-ug-adapt", "multi-out-ug-adapt", UG),
            Runs::new("multi-out-sensor-adapt", "multi-out-sensor-adapt", SENSOR),
            // the slow variant: ugGEP at 0.8 m/s, the other two with range 1.5 m
            Runs::new("multi-out-dd-slow", "multi-out-dd", DD).sets(&["robot.range=1.5"]),
            Runs::new("multi-out-ug-slow", "sensor-vel-actions", UG).sets(&["control.speed=0.8"]),
            Runs::new("multi-out-sensor-slow", "sensor-vel-sensor", SENSOR)
                .sets(&["robot.range=1.5"]),
            Runs::new("multi-out-dd-h{h}", "multi-out-dd", DD).heads(DD_HEADS),
        ],
        rows: &[
            Are(&["multi-out-dd", "sensor-vel-actions", "sensor-vel-sensor"]),
            Are(&[
                "multi-out-dd-adapt",
                "multi-out-ug-adapt",
                "multi-out-sensor-adapt",
            ]),
            Are(&[
                "multi-out-dd-slow",
                "multi-out-ug-slow",
                "multi-out-sensor-slow",
            ]),
            PerHead("multi-out-dd-h{h}", DD_HEADS),
        ],
        pairs: &[Pairs::Are(&[
            ("multi-out-dd", "sensor-vel-actions"),
            ("multi-out-dd", "sensor-vel-sensor"),
            ("multi-out-dd-adapt", "multi-out-ug-adapt"),
            ("multi-out-dd-adapt", "multi-out-sensor-adapt"),
            ("multi-out-dd-slow", "multi-out-ug-slow"),
            ("multi-out-dd-slow", "multi-out-sensor-slow"),
        ])],
        sweep: &[
            PerHead("multi-out-dd-h{h}", &[2, 3]),
            Are(&["multi-out-dd"]),
            PerHead("multi-out-dd-h{h}", &[5, 6, 7, 8, 9, 10]),
        ],
        generalize: &[
            ("multi-out-dd-adapt", "test1"),
            ("multi-out-ug-adapt", "test1"),
            ("multi-out-sensor-adapt", "test1"),
        ],
        ..ExperimentRow::NONE
    },
];
