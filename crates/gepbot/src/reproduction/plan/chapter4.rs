//! Chapter 4: grid wall following in Lazarus & Hu's rooms and its tree-GP baseline (Table
//! 4.3), continuous wall following, and foraging. The claims are weighed in
//! `docs/FIDELITY.md` ("Grid (chapter 4)", "Tree GP baseline", "Continuous worlds"); each
//! config is `configs/CONFIG.toml`.

use super::rows::Names::{Are, Own, PerRoom};
use super::rows::{Alg, ExperimentRow, Pairs, ROOMS_1_5, ROOMS_2_5, Runs, WALL_TESTS, WALLS};

/// ugGEP and mgGEP.
const UG_MG: &[Alg] = &[Alg("ug", "ugGEP"), Alg("mg", "mgGEP")];
/// Tree GP.
const GP: &[Alg] = &[Alg("gp", "GP")];
/// Foraging's coordinations: mgGEP with OA priority, Cascaded and Energy, and ugGEP.
const COORDINATIONS: &[Alg] = &[
    Alg("oa", "mgGEP"),
    Alg("cascaded", "mgGEP"),
    Alg("energy", "mgGEP"),
    Alg("ug", "ugGEP"),
];

/// Chapter 4's experiments, in the study's order.
pub const EXPERIMENTS: &[ExperimentRow] = &[
    ExperimentRow {
        id: "wall-grid",
        title: "grid wall following (Lazarus & Hu's rooms), ugGEP 1×16 against mgGEP 2×8",
        runs: &[
            // room 1 at the configs' generations, rooms 2-5 at 500
            Runs::new("wall-grid-{alg}-{room}", "wall-grid-{alg}", UG_MG).rooms(&["room1"]),
            Runs::new("wall-grid-{alg}-{room}", "wall-grid-{alg}", UG_MG)
                .rooms(ROOMS_2_5)
                .generations(500),
        ],
        rows: &[Own],
        pairs: &[Pairs::PerRoom(
            ROOMS_1_5,
            &[("wall-grid-mg-{room}", "wall-grid-ug-{room}")],
        )],
        arms: &[200, 500],
        by_room: true,
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "gp",
        title: "the GP baseline (Table 4.3): tree GP against ugGEP and mgGEP per room, at equal evaluations; GP obstacle avoidance",
        // Table 4.3's GP column, run instead of quoted
        runs: &[
            Runs::new("wall-grid-gp-{room}", "wall-grid-gp", GP).rooms(ROOMS_1_5),
            Runs::new("oa-gp", "oa-gp", GP),
        ],
        rows: &[
            Own,
            PerRoom(ROOMS_1_5, &["wall-grid-ug-{room}", "wall-grid-mg-{room}"]),
            Are(&["oa-ug-h4"]),
        ],
        pairs: &[
            Pairs::PerRoom(
                ROOMS_1_5,
                &[
                    ("wall-grid-gp-{room}", "wall-grid-ug-{room}"),
                    ("wall-grid-gp-{room}", "wall-grid-mg-{room}"),
                ],
            ),
            Pairs::Are(&[("oa-gp", "oa-ug-h4")]),
        ],
        arms: &[200],
        budget_arms: true,
        by_room: true,
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "wall-cont",
        title: "continuous wall following in wall2-5, ugGEP 1×8 against mgGEP 2×4; cross-room tests",
        // cross-room tests in every other room (the config lists wall3-5 for wall2)
        runs: &[
            Runs::new("wall-cont-{alg}-{room}", "wall-cont-{alg}", UG_MG)
                .rooms(WALLS)
                .sets(&[WALL_TESTS]),
        ],
        rows: &[Own],
        pairs: &[Pairs::PerRoom(
            WALLS,
            &[("wall-cont-mg-{room}", "wall-cont-ug-{room}")],
        )],
        by_room: true,
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "forage",
        title: "foraging: ugGEP 1×12 against mgGEP 3×4 with OA priority, Cascaded and Energy coordination",
        runs: &[Runs::new("forage-{alg}", "forage-{alg}", COORDINATIONS)],
        rows: &[Own],
        // the four coordinations pairwise
        pairs: &[Pairs::Are(&[
            ("forage-oa", "forage-cascaded"),
            ("forage-oa", "forage-energy"),
            ("forage-oa", "forage-ug"),
            ("forage-cascaded", "forage-energy"),
            ("forage-cascaded", "forage-ug"),
            ("forage-energy", "forage-ug"),
        ])],
        ..ExperimentRow::NONE
    },
];
