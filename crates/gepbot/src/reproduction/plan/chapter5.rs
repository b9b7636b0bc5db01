//! Chapter 5: linker evolution (LE) and the regulator gene (RG) in the grid rooms, the effect
//! of mutation, and LE and RG in continuous wall following. The claims are weighed in
//! `docs/FIDELITY.md` ("Grid (chapter 4)" for the grid, "Continuous worlds" for 5.4; tables
//! under "Mutation effect" and "Continuous LE / RG"); each config is `configs/CONFIG.toml`.

use super::rows::Names::{Own, PerRoom};
use super::rows::{Alg, ExperimentRow, Pairs, ROOM_TESTS, ROOMS_2_5, Runs, WALLS};

/// mgGEP with linker evolution.
const LE: &[Alg] = &[Alg("le", "LE")];
/// mgGEP with a regulator gene.
const RG: &[Alg] = &[Alg("rg", "RG")];
/// The four algorithms of the mutation effect.
const UG_MG_LE_RG: &[Alg] = &[
    Alg("ug", "ugGEP"),
    Alg("mg", "mgGEP"),
    Alg("le", "LE"),
    Alg("rg", "RG"),
];
/// The continuous LE / RG comparison's algorithms but LE {If, And}.
const MG_LE_RG_MGL: &[Alg] = &[
    Alg("mg", "mgGEP"),
    Alg("le", "LE"),
    Alg("rg", "RG"),
    Alg("mgl", "mgGEP(L)"),
];
/// LE with the linking set {If, And}.
const LE_IFAND: &[Alg] = &[Alg("le-ifand", "LE {If, And}")];

/// Chapter 5's experiments, in the study's order.
pub const EXPERIMENTS: &[ExperimentRow] = &[
    ExperimentRow {
        id: "le-grid",
        title: "grid wall following with linker evolution (mgGEP-LE 2×8, linking set {If, And, Or})",
        runs: &[Runs::new("le-grid-{room}", "le-grid", LE)
            .rooms(ROOMS_2_5)
            .generations(500)],
        rows: &[
            Own,
            PerRoom(ROOMS_2_5, &["wall-grid-ug-{room}"]),
            PerRoom(ROOMS_2_5, &["wall-grid-mg-{room}"]),
        ],
        pairs: &[Pairs::PerRoom(
            ROOMS_2_5,
            &[
                ("le-grid-{room}", "wall-grid-ug-{room}"),
                ("le-grid-{room}", "wall-grid-mg-{room}"),
            ],
        )],
        arms: &[200, 500],
        by_room: true,
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "rg-grid",
        title: "grid wall following with a regulator gene (mgGEP-RG 3×8); cross-room tests",
        runs: &[Runs::new("rg-grid-{room}", "rg-grid", RG)
            .rooms(ROOMS_2_5)
            .generations(500)
            .sets(&[ROOM_TESTS])],
        rows: &[
            Own,
            PerRoom(ROOMS_2_5, &["wall-grid-ug-{room}"]),
            PerRoom(ROOMS_2_5, &["wall-grid-mg-{room}"]),
            PerRoom(ROOMS_2_5, &["le-grid-{room}"]),
        ],
        pairs: &[Pairs::PerRoom(
            ROOMS_2_5,
            &[
                ("rg-grid-{room}", "wall-grid-ug-{room}"),
                ("rg-grid-{room}", "wall-grid-mg-{room}"),
                ("rg-grid-{room}", "le-grid-{room}"),
            ],
        )],
        arms: &[200, 500],
        by_room: true,
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "mutation-effect",
        title: "the effect of mutation on fitness in grid room 2 (ugGEP, mgGEP, LE, RG)",
        runs: &[Runs::new(
            "mutation-effect-{alg}",
            "mutation-effect-{alg}",
            UG_MG_LE_RG,
        )],
        rows: &[Own],
        ..ExperimentRow::NONE
    },
    ExperimentRow {
        id: "le-rg-cont",
        title: "continuous wall following with LE and RG: mgGEP, LE, LE {If, And}, RG and mgGEP(L)",
        runs: &[
            Runs::new("le-rg-cont-{alg}-{room}", "le-rg-cont-{alg}", MG_LE_RG_MGL).rooms(WALLS),
            Runs::new("le-rg-cont-le-ifand-wall2", "le-rg-cont-le-ifand", LE_IFAND)
                .rooms(&["wall2"]),
        ],
        rows: &[Own],
        pairs: &[
            Pairs::PerRoom(
                WALLS,
                &[
                    ("le-rg-cont-mg-{room}", "le-rg-cont-le-{room}"),
                    ("le-rg-cont-mg-{room}", "le-rg-cont-rg-{room}"),
                    ("le-rg-cont-rg-{room}", "le-rg-cont-mgl-{room}"),
                    ("le-rg-cont-rg-{room}", "le-rg-cont-le-{room}"),
                ],
            ),
            Pairs::Are(&[("le-rg-cont-le-ifand-wall2", "le-rg-cont-le-wall2")]),
        ],
        arms: &[200, 500],
        by_room: true,
        ..ExperimentRow::NONE
    },
];
