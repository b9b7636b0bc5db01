//! Beyond the study: experiments on the further work of its section 6.3, each marked so in
//! REPORT.md. The reality gap (6.3.1): controllers evolved without and with sensor and wheel
//! noise, scored again without noise, with noise, and on rapier2d's dynamic bodies with noise.
//! Teams (6.3.2): collective foraging by 1, 2 and 4 robots, homogeneous teams of one mgGEP
//! controller against heterogeneous teams by cooperative co-evolution.

use super::rows::Names::{self, Are};
use super::rows::{Alg, ExperimentRow, Pairs, Runs};

/// ugGEP with actions.
const UG: &[Alg] = &[Alg("ug", "ugGEP")];
/// mgGEP 2×4 with the IF linker.
const MG: &[Alg] = &[Alg("mg", "mgGEP")];

/// The noise of the noisy arms, in the ARGoS manner: Gaussian noise of 10% of each reading
/// plus 2 cm, 10% on each wheel's speed; each controller scored over 3 noisy trials during
/// evolution (and 10 in the tests after it, `noise.test_trials`).
pub const NOISE: &[&str] = &[
    "noise.sensor_relative=0.1",
    "noise.sensor_gaussian=0.02",
    "noise.wheel_relative=0.1",
    "noise.trials=3",
];

/// The experiments beyond the study.
pub const EXPERIMENTS: &[ExperimentRow] = &[REALITY_GAP, TEAMS];

/// Collective foraging (6.3.2): the team's best of its last generation, per robot.
const TEAMS: ExperimentRow = ExperimentRow {
    id: "teams",
    title: "beyond the study (its 6.3.2): collective foraging by 1, 2 and 4 robots, homogeneous mgGEP teams against co-evolved heterogeneous ones",
    runs: &[
        Runs::new("team-forage-1", "team-forage", MG).sets(&["team.size=1"]),
        Runs::new("team-forage-2", "team-forage", MG).sets(&["team.size=2"]),
        Runs::new("team-forage-4", "team-forage", MG),
        Runs::new("team-coevolved-2", "team-forage-coevolved", MG).sets(&["team.size=2"]),
        Runs::new("team-coevolved-4", "team-forage-coevolved", MG),
    ],
    rows: &[Names::Own],
    pairs: &[Pairs::Are(&[
        ("team-coevolved-2", "team-forage-2"),
        ("team-coevolved-4", "team-forage-4"),
    ])],
    teams: &[
        "team-forage-1",
        "team-forage-2",
        "team-forage-4",
        "team-coevolved-2",
        "team-coevolved-4",
    ],
    team_pairs: &[
        ("team-forage-1", "team-forage-2"),
        ("team-forage-1", "team-forage-4"),
        ("team-coevolved-2", "team-forage-2"),
        ("team-coevolved-4", "team-forage-4"),
    ],
    ..ExperimentRow::NONE
};

/// The reality gap (6.3.1).
const REALITY_GAP: ExperimentRow = ExperimentRow {
    id: "reality-gap",
    title: "beyond the study (its 6.3.1): evolved without and with noise, scored without noise, with noise and on dynamic bodies with noise",
    runs: &[
        Runs::new("gap-oa-mg", "gap-oa-mg", MG),
        Runs::new("gap-oa-mg-noisy", "gap-oa-mg", MG).sets(NOISE),
        Runs::new("gap-oa-ug-noisy", "oa-ug", UG).sets(NOISE),
        Runs::new("gap-wall-mg-noisy", "wall-cont-mg", MG).sets(NOISE),
        Runs::new("gap-wall-ug-noisy", "wall-cont-ug", UG).sets(NOISE),
    ],
    rows: &[Are(&[
        "gap-oa-mg",
        "gap-oa-mg-noisy",
        "oa-ug-h4",
        "gap-oa-ug-noisy",
        "wall-cont-mg-wall2",
        "gap-wall-mg-noisy",
        "wall-cont-ug-wall2",
        "gap-wall-ug-noisy",
    ])],
    pairs: &[Pairs::Are(&[
        ("gap-oa-mg", "gap-oa-mg-noisy"),
        ("oa-ug-h4", "gap-oa-ug-noisy"),
        ("wall-cont-mg-wall2", "gap-wall-mg-noisy"),
        ("wall-cont-ug-wall2", "gap-wall-ug-noisy"),
    ])],
    reality_gap: &[
        ("gap-oa-mg", "gap-oa-mg-noisy"),
        ("oa-ug-h4", "gap-oa-ug-noisy"),
        ("wall-cont-mg-wall2", "gap-wall-mg-noisy"),
        ("wall-cont-ug-wall2", "gap-wall-ug-noisy"),
    ],
    ..ExperimentRow::NONE
};
