//! The grid world: semantics of If/And/Or/Not, the heading model, the LE linkers and RG
//! routing on hand-made chromosomes, and hand-written wall followers that solve every room.

use gep_core::{Chromosome, Genome, LinkerPrograms, Phenotype, Primitives};
use gep_sim::Algorithm;
use gep_sim::grid::{
    self, BackMove, GridParams, GridPrimitives, GridValue, Heading, HeadingModel, IdleStops, Move,
    NoAction, Room, Start, WallFollowing, render_ascii,
};

/// Boundary following with a fixed compass heading (Nilsson's rule, wall on the left hand):
/// with x1 = F∨FR, x2 = R∨BR, x3 = B∨BL, x4 = L∨FL: x1∧¬x2 → east, x2∧¬x3 → south,
/// x3∧¬x4 → west, else north; written as a decision tree.
const WALL_FOLLOWER: &str = "If(Or(R, BR), If(Or(B, BL), If(Or(L, FL), MF, ML), MB), \
     If(Or(F, FR), MR, If(Or(B, BL), If(Or(L, FL), MF, ML), MF)))";
/// The head that the wall follower's breadth-first ORF needs.
const HEAD: usize = 27;

fn express(genome: &Genome, c: &Chromosome) -> Phenotype {
    Phenotype::express(genome, &LinkerPrograms::new(genome), c)
}

fn eval(genome: &Genome, expr: &str, mask: u8) -> GridValue {
    let c = Chromosome::from_expressions(&[expr], genome, None).unwrap();
    express(genome, &c).eval(&GridPrimitives, &mask)
}

const F: u8 = 1;
const R: u8 = 1 << 2;

#[test]
fn functions_follow_the_studys_semantics() {
    let g = grid::genome(&Algorithm::Unigenic, 6, 1).unwrap();
    assert_eq!(
        eval(&g, "If(F, MF, ML)", F),
        GridValue::Action(Move::Forward)
    );
    assert_eq!(eval(&g, "If(F, MF, ML)", 0), GridValue::Action(Move::Left));
    // an action in a first argument is returned by the function
    assert_eq!(
        eval(&g, "If(MR, MF, ML)", 0),
        GridValue::Action(Move::Right)
    );
    assert_eq!(eval(&g, "And(MB, F)", 0), GridValue::Action(Move::Back));
    assert_eq!(eval(&g, "Not(ML)", 0), GridValue::Action(Move::Left));
    // And(x, y) = 0 if x = 0 else y; Or(x, y) = 1 if x = 1 else y
    assert_eq!(eval(&g, "And(F, MR)", 0), GridValue::Bit(false));
    assert_eq!(eval(&g, "And(F, MR)", F), GridValue::Action(Move::Right));
    assert_eq!(eval(&g, "Or(F, MR)", F), GridValue::Bit(true));
    assert_eq!(eval(&g, "Or(F, R)", R), GridValue::Sensor(2, true));
    assert_eq!(eval(&g, "Not(R)", R), GridValue::Bit(false));
}

/// The study's wall follower for a robot with a heading (wall on its left): turn right at
/// an obstacle ahead, follow a wall on the left, turn left round a corner the back-left
/// sensor still sees, else go ahead.
const HEADING_FOLLOWER: &str = "If(F, MR, If(L, MF, If(BL, ML, MF)))";

fn compass() -> GridParams {
    GridParams {
        heading: HeadingModel::Compass,
        ..GridParams::default()
    }
}

fn start_at(room: &Room, cell: usize) -> Start {
    *room.starts().iter().find(|s| s.cell == cell).unwrap()
}

#[test]
fn the_studys_wall_follower_solves_every_room_exactly() {
    let g = grid::genome(&Algorithm::Unigenic, 8, 1).unwrap();
    let ph = express(
        &g,
        &Chromosome::from_expressions(&[HEADING_FOLLOWER], &g, None).unwrap(),
    );
    let fitness: Vec<f64> = grid::BUILTIN_ROOMS
        .iter()
        .map(|n| WallFollowing::new(Room::builtin(n).unwrap()).fitness(&ph))
        .collect();
    assert_eq!(fitness, vec![600.0, 640.0, 680.0, 720.0, 760.0]);
    // under the compass model the same program is no wall follower at all
    let task = WallFollowing::with_params(Room::builtin("room1").unwrap(), compass());
    assert!(task.fitness(&ph) < 300.0, "{}", task.fitness(&ph));
}

#[test]
fn turning_right_at_walls_solves_room1_only() {
    let g = grid::genome(&Algorithm::Unigenic, 2, 1).unwrap();
    let ph = express(
        &g,
        &Chromosome::from_expressions(&["If(F, MR, MF)"], &g, None).unwrap(),
    );
    let solved: Vec<bool> = grid::BUILTIN_ROOMS
        .iter()
        .map(|n| {
            let t = WallFollowing::new(Room::builtin(n).unwrap());
            t.fitness(&ph) == t.success_fitness()
        })
        .collect();
    assert_eq!(solved, vec![true, false, false, false, false]);
}

#[test]
fn sensors_are_read_relative_to_the_heading() {
    let room = Room::builtin("room1").unwrap();
    // (1,1), the north-west corner: compass walls N, NE, W, SW, NW
    let corner = 18 + 1;
    assert_eq!(room.sensor_mask(corner), 0b1110_0011);
    let read = |h: Heading| HeadingModel::Relative.mask(room.sensor_mask(corner), h);
    // facing east: N is L, NE is FL, W is B, SW is BR, NW is BL
    assert_eq!(read(Heading::East), 0b1111_1000);
    // facing south: N is B, NE is BL, W is R, SW is FR, NW is BR
    assert_eq!(read(Heading::South), 0b0011_1110);
    // facing west: N is R, NE is BR, W is F, SW is FL, NW is FR
    assert_eq!(read(Heading::West), 0b1000_1111);
    assert_eq!(read(Heading::North), room.sensor_mask(corner));
    assert_eq!(
        HeadingModel::Compass.mask(0b1110_0011, Heading::West),
        0b1110_0011
    );
}

#[test]
fn a_program_without_action_makes_no_move() {
    let g = grid::genome(&Algorithm::Unigenic, 4, 1).unwrap();
    let c = Chromosome::from_expressions(&["Or(F, R)"], &g, None).unwrap();
    let ph = express(&g, &c);
    let task = WallFollowing::new(Room::builtin("room1").unwrap());
    for o in &task.run_all(&ph) {
        assert!(o.idle, "no move in the first 10 steps stops the start");
        assert_eq!(o.steps, 10);
        assert_eq!(
            o.fitness,
            1.0 - 100.0,
            "the start cell, then the idle penalty"
        );
    }
    // idle_stops = "evaluation": the first idle start ends the whole evaluation
    let params = GridParams {
        idle_stops: IdleStops::Evaluation,
        ..GridParams::default()
    };
    let task = WallFollowing::with_params(Room::builtin("room1").unwrap(), params);
    let out = task.run_all(&ph);
    assert!(out[0].idle && out[1..].iter().all(|o| o.skipped && o.steps == 0));
    assert_eq!(task.fitness(&ph), 1.0 - 100.0);
    // no_action = "forward": the same program walks ahead like MF
    let forward = |no_action| {
        let params = GridParams {
            no_action,
            ..GridParams::default()
        };
        WallFollowing::with_params(Room::builtin("room1").unwrap(), params)
    };
    let mf = express(
        &g,
        &Chromosome::from_expressions(&["MF"], &g, None).unwrap(),
    );
    assert_eq!(
        forward(NoAction::Forward).fitness(&ph),
        forward(NoAction::Stay).fitness(&mf)
    );
}

#[test]
fn collisions_and_off_wall_steps_cost() {
    let g = grid::genome(&Algorithm::Unigenic, 2, 1).unwrap();
    let program = |e: &str| express(&g, &Chromosome::from_expressions(&[e], &g, None).unwrap());
    let room = Room::builtin("room1").unwrap();
    let task = WallFollowing::new(room.clone());
    let mut visited = Vec::new();
    let mf = program("MF");
    let mut ctl = grid::GridController::new(&mf);
    // start (1, 13) on the west wall facing north: 12 moves along the wall, then 88 collisions
    let o = task.run_start(&mut ctl, start_at(&room, 13 * 18 + 1), &mut visited, |_| {});
    assert_eq!((o.cells, o.collisions), (13, 88));
    assert_eq!(o.fitness, 13.0 - 5.0 * 88.0);
    // from (3, 1) on the north wall facing east: 13 moves east, then 87 collisions
    let o = task.run_start(&mut ctl, room.starts()[0], &mut visited, |_| {});
    assert_eq!((o.cells, o.collisions), (14, 87));
    // the compass model: MF is north, every step from (3, 1) collides, no move → idle
    let north = WallFollowing::with_params(room.clone(), compass());
    let o = north.run_start(&mut ctl, room.starts()[0], &mut visited, |_| {});
    assert!(o.idle && o.collisions == 10);
    // MB from (9, 1) facing north with back = "keep": reversing south through the room's
    // middle (14 cells away from the walls) to (9, 16), then 85 collisions
    let mb = program("MB");
    let mut ctl = grid::GridController::new(&mb);
    let from = Start {
        cell: 18 + 9,
        heading: Heading::North,
    };
    let keep = WallFollowing::with_params(
        room.clone(),
        GridParams {
            back: BackMove::Keep,
            ..GridParams::default()
        },
    );
    let o = keep.run_start(&mut ctl, from, &mut visited, |_| {});
    assert_eq!((o.cells, o.collisions), (2, 85));
    assert_eq!(o.fitness, 2.0 - 10.0 * 14.0 - 5.0 * 85.0);
    // with back = "turn" (default) MB turns the robot round: it shuttles between (9, 1)
    // and (9, 2), 50 steps of them off the wall
    let o = task.run_start(&mut ctl, from, &mut visited, |_| {});
    assert_eq!((o.cells, o.collisions), (1, 0));
    assert_eq!(o.fitness, 1.0 - 10.0 * 50.0);
}

#[test]
fn a_blocked_move_does_not_turn_the_robot() {
    let g = grid::genome(&Algorithm::Unigenic, 2, 1).unwrap();
    let ml = express(
        &g,
        &Chromosome::from_expressions(&["ML"], &g, None).unwrap(),
    );
    let room = Room::builtin("room1").unwrap();
    let task = WallFollowing::new(room);
    let mut ctl = grid::GridController::new(&ml);
    let corner = Start {
        cell: 18 + 16,
        heading: Heading::East,
    };
    let mut headings = Vec::new();
    let o = task.run_start(&mut ctl, corner, &mut Vec::new(), |s| {
        headings.push(s.heading)
    });
    assert!(o.idle && o.collisions == 10);
    assert!(headings.iter().all(|&h| h == Heading::East));
    // a free side move turns it: MR from (3, 1) facing east goes south and faces south
    let mr = express(
        &g,
        &Chromosome::from_expressions(&["MR"], &g, None).unwrap(),
    );
    let mut ctl = grid::GridController::new(&mr);
    let room = task.room();
    let mut path = Vec::new();
    task.run_start(&mut ctl, room.starts()[0], &mut Vec::new(), |s| {
        path.push(s)
    });
    let cells: Vec<usize> = path.iter().take(4).map(|s| s.cell).collect();
    assert_eq!(
        cells,
        vec![2 * 18 + 3, 2 * 18 + 2, 18 + 2, 18 + 3],
        "a 2×2 loop"
    );
    assert_eq!(path[0].heading, Heading::South);
}

#[test]
fn the_compass_wall_follower_solves_every_room_under_the_compass_model() {
    let g = grid::genome(&Algorithm::Unigenic, HEAD, 1).unwrap();
    let c = Chromosome::from_expressions(&[WALL_FOLLOWER], &g, None).unwrap();
    let ph = express(&g, &c);
    for name in grid::BUILTIN_ROOMS {
        let room = Room::builtin(name).unwrap();
        let task = WallFollowing::with_params(room.clone(), compass());
        let outcomes = task.run_all(&ph);
        for (o, s) in outcomes.iter().zip(room.starts()) {
            assert_eq!(o.collisions, 0, "{name} start {s:?}");
            assert_eq!(o.cells, room.wall_adjacent_count(), "{name} start {s:?}");
        }
        assert_eq!(task.fitness(&ph), task.success_fitness(), "{name}");
    }
}

#[test]
fn the_compass_wall_follower_as_mggep_with_the_if_linker() {
    let genome = |linker: &str| {
        let alg = Algorithm::Multigenic {
            linker: linker.into(),
        };
        grid::genome(&alg, HEAD, 2).unwrap()
    };
    // with F = 1, x1 holds (gene `ahead`); with F = 0, x1 is FR (gene `clear`)
    let ahead = "If(Or(R, BR), If(Or(B, BL), If(Or(L, FL), MF, ML), MB), MR)";
    let clear = "If(Or(R, BR), If(Or(B, BL), If(Or(L, FL), MF, ML), MB), \
                 If(FR, MR, If(Or(B, BL), If(Or(L, FL), MF, ML), MF)))";
    // IF runs gene 1 when F = 0 (nothing ahead), gene 2 when F = 1
    let g = genome("IF");
    let ph = express(
        &g,
        &Chromosome::from_expressions(&[clear, ahead], &g, None).unwrap(),
    );
    for name in grid::BUILTIN_ROOMS {
        let task = WallFollowing::with_params(Room::builtin(name).unwrap(), compass());
        assert_eq!(task.fitness(&ph), task.success_fitness(), "{name}");
    }
    let swapped = express(
        &g,
        &Chromosome::from_expressions(&[ahead, clear], &g, None).unwrap(),
    );
    let task = WallFollowing::with_params(Room::builtin("room5").unwrap(), compass());
    assert!(task.fitness(&swapped) < task.success_fitness());
    // the earlier reading of the linker runs gene 1 when F = 1
    let old = genome("IF-OBSTACLE-G1");
    let c = Chromosome::from_expressions(&[ahead, clear], &old, None).unwrap();
    assert_eq!(task.fitness(&express(&old, &c)), task.success_fitness());
}

#[test]
fn linker_evolution_applies_the_chosen_linker() {
    let set = vec!["IF".to_string(), "AND".to_string(), "OR".to_string()];
    let g = grid::genome(&Algorithm::LinkerEvolution { set }, 4, 2).unwrap();
    let genes = ["Or(F, R)", "MR"];
    let value = |linker: &str, mask: u8| {
        let c = Chromosome::from_expressions(&genes, &g, Some(linker)).unwrap();
        express(&g, &c).eval_traced(&GridPrimitives, &mask)
    };
    // IF: F = 0 → gene 1 (Or returns a bare 0: no move), F = 1 → gene 2
    assert_eq!(value("IF", 0), (GridValue::Sensor(2, false), 0));
    assert_eq!(value("IF", F), (GridValue::Action(Move::Right), 1));
    // AND: gene 1 = 0 → 0; gene 1 = 1 → gene 2
    assert_eq!(value("AND", 0).0, GridValue::Bit(false));
    assert_eq!(value("AND", R), (GridValue::Action(Move::Right), 1));
    // OR: gene 1 = 1 → 1; gene 1 = 0 → gene 2
    assert_eq!(value("OR", R).0, GridValue::Bit(true));
    assert_eq!(value("OR", 0).0, GridValue::Action(Move::Right));
}

#[test]
fn the_regulator_sends_actions_to_gene_2_and_the_rest_to_gene_3() {
    let g = grid::genome(&Algorithm::Regulated, 4, 3).unwrap();
    let c = Chromosome::from_expressions(&["If(F, MB, L)", "MR", "ML"], &g, None).unwrap();
    let ph = express(&g, &c);
    assert_eq!(
        ph.eval_traced(&GridPrimitives, &F),
        (GridValue::Action(Move::Right), 1)
    );
    assert_eq!(
        ph.eval_traced(&GridPrimitives, &0),
        (GridValue::Action(Move::Left), 2)
    );
    // a bare 0/1 goes to gene 3 as well
    let c = Chromosome::from_expressions(&["Not(F)", "MR", "ML"], &g, None).unwrap();
    let ph = express(&g, &c);
    assert_eq!(ph.eval_traced(&GridPrimitives, &0).1, 2);
    assert!(grid::genome(&Algorithm::Regulated, 4, 2).is_err());
    assert!(grid::genome(&Algorithm::Independent, 4, 2).is_err());
}

/// The `truth` reading of the regulator reads its value as the IF linker reads F: a
/// regulator `F` is then the designer's IF linker (0 → gene 2, 1 → gene 3), which under the
/// `action` reading always runs gene 3.
#[test]
fn the_truth_regulator_reads_its_value_as_a_condition() {
    use gep_sim::grid::RegulatorReading;
    let truth = grid::genome_with(&Algorithm::Regulated, 4, 3, RegulatorReading::Truth).unwrap();
    let action = grid::genome(&Algorithm::Regulated, 4, 3).unwrap();
    let gene = |g: &gep_core::Genome, regulator: &str, mask: u8| {
        let c = Chromosome::from_expressions(&[regulator, "MR", "ML"], g, None).unwrap();
        express(g, &c).eval_traced(&GridPrimitives, &mask).1
    };
    assert_eq!(gene(&truth, "F", 0), 1);
    assert_eq!(gene(&truth, "F", F), 2);
    assert_eq!(gene(&action, "F", 0), 2);
    assert_eq!(gene(&action, "F", F), 2);
    // a bare bit reads as itself
    assert_eq!(gene(&truth, "Not(F)", 0), 2);
    assert_eq!(gene(&truth, "Not(F)", F), 1);
    // a move reads as 0, as If, And and Or read it: gene 2 under both readings
    assert_eq!(gene(&truth, "MB", 0), 1);
    assert_eq!(gene(&action, "MB", 0), 1);
    // the routed gene's move is the program's
    let c = Chromosome::from_expressions(&["F", "MR", "ML"], &truth, None).unwrap();
    let ph = express(&truth, &c);
    assert_eq!(
        ph.eval_traced(&GridPrimitives, &F).0,
        GridValue::Action(Move::Left)
    );
}

#[test]
fn ascii_rendering_shows_walls_path_and_robot() {
    let g = grid::genome(&Algorithm::Unigenic, 8, 1).unwrap();
    let c = Chromosome::from_expressions(&[HEADING_FOLLOWER], &g, None).unwrap();
    let ph = express(&g, &c);
    let room = Room::builtin("room2").unwrap();
    let task = WallFollowing::new(room.clone());
    let mut path = Vec::new();
    let mut ctl = grid::GridController::new(&ph);
    let start = room.starts()[0];
    task.run_start(&mut ctl, start, &mut Vec::new(), |s| path.push(s));
    let text = render_ascii(&room, start.cell, &path);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 18);
    assert_eq!(lines[0], "##################");
    assert_eq!(
        text.matches('o').count() + 2,
        64,
        "every wall-adjacent cell visited"
    );
    let end = path.last().unwrap().heading.arrow();
    assert!(text.contains('S') && text.contains(end) && !text.contains('x'));
    let _ = GridPrimitives.constant(0.0);
}

#[test]
fn evolution_learns_to_follow_walls_in_room1() {
    use gep_core::{Engine, EngineConfig, MutationRate, Rates};
    let genome = grid::genome(
        &Algorithm::Multigenic {
            linker: "IF".into(),
        },
        8,
        2,
    )
    .unwrap();
    let task = WallFollowing::new(Room::builtin("room1").unwrap());
    // the study's roulette with the best replicated, a smaller population than its 500
    let config = EngineConfig {
        population: 200,
        generations: 20,
        rates: Rates {
            mutation: MutationRate::Rate(0.041),
            ..Rates::default()
        },
        ..EngineConfig::default()
    };
    let mut engine = Engine::builder(genome, task.clone(), config, 7)
        .build()
        .unwrap();
    let records: Vec<_> = engine.by_ref().collect();
    let (first, last) = (&records[0], records.last().unwrap());
    // from a population whose mean loses points to the predicate
    assert!(first.mean < 0.0, "mean {}", first.mean);
    assert_eq!(last.best, task.success_fitness(), "best {}", last.best);
}

#[test]
fn the_room_svg_marks_each_start_with_its_heading() {
    let room = gep_sim::grid::Room::builtin("room2").unwrap();
    let path: Vec<usize> = room.starts().iter().map(|s| s.cell).collect();
    let svg = gep_sim::grid::render_room_svg(&room, &path);
    assert_eq!(svg.matches("class=\"start\"").count(), room.starts().len());
    let first = room.starts()[0].heading.arrow();
    let arrow = match first {
        '<' => "&lt;".to_string(),
        '>' => "&gt;".to_string(),
        c => c.to_string(),
    };
    assert!(svg.contains(&format!(">{arrow}</text>")));
    assert!(svg.contains("<circle"), "the path's first cell is ringed");
}
