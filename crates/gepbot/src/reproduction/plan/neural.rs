//! Beyond the study: the neuroevolution baseline (docs/NEURAL.md). A network of 10 tanh
//! hidden units evolved by OpenAI-ES with evorobotpy2's defaults, at the evaluations
//! (population × generations) of the study's mgGEP and ugGEP arms it is set beside: obstacle
//! avoidance in test2, continuous wall following in wall2-5 (cross-room tests in the others),
//! foraging, and grid wall following in rooms 2-5 (500 generations, cross-room tests).

use super::rows::Names::{Are, Own, PerRoom};
use super::rows::{Alg, ExperimentRow, Pairs, ROOM_TESTS, ROOMS_2_5, Runs, WALL_TESTS, WALLS};

/// The network arm.
const NN: &[Alg] = &[Alg("neural", "network")];

/// The neuroevolution baseline, `--only neural`.
pub const EXPERIMENTS: &[ExperimentRow] = &[ExperimentRow {
    id: "neural",
    title: "beyond the study: an evolved network (10 tanh hidden units, OpenAI-ES with evorobotpy2's defaults) against mgGEP and ugGEP at their evaluations, in obstacle avoidance, continuous and grid wall following and foraging",
    runs: &[
        Runs::new("neural-oa", "neural-oa", NN),
        Runs::new("neural-wall-{room}", "neural-wall", NN)
            .rooms(WALLS)
            .sets(&[WALL_TESTS]),
        Runs::new("neural-forage", "neural-forage", NN),
        Runs::new("neural-grid-{room}", "neural-grid", NN)
            .rooms(ROOMS_2_5)
            .generations(500)
            .sets(&[ROOM_TESTS]),
    ],
    rows: &[
        Own,
        Are(&["oa-ug-h4", "gap-oa-mg", "forage-oa", "forage-ug"]),
        PerRoom(WALLS, &["wall-cont-ug-{room}", "wall-cont-mg-{room}"]),
        PerRoom(ROOMS_2_5, &["wall-grid-ug-{room}", "wall-grid-mg-{room}"]),
    ],
    pairs: &[
        Pairs::Are(&[
            ("neural-oa", "oa-ug-h4"),
            ("neural-oa", "gap-oa-mg"),
            ("neural-forage", "forage-oa"),
            ("neural-forage", "forage-ug"),
        ]),
        Pairs::PerRoom(
            WALLS,
            &[
                ("neural-wall-{room}", "wall-cont-ug-{room}"),
                ("neural-wall-{room}", "wall-cont-mg-{room}"),
            ],
        ),
        Pairs::PerRoom(
            ROOMS_2_5,
            &[
                ("neural-grid-{room}", "wall-grid-ug-{room}"),
                ("neural-grid-{room}", "wall-grid-mg-{room}"),
            ],
        ),
    ],
    by_room: true,
    ..ExperimentRow::NONE
}];
