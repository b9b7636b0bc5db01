//! The grid world: semantics of If/And/Or/Not, the LE linkers and RG routing on hand-made
//! chromosomes, and a hand-written wall follower that solves every room.

use gep_core::{Chromosome, Genome, LinkerPrograms, Phenotype, Primitives};
use gep_sim::Algorithm;
use gep_sim::grid::{self, GridPrimitives, GridValue, Move, Room, WallFollowing, render_ascii};

/// Boundary following with a fixed heading (Nilsson's rule, wall on the left hand):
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

#[test]
fn a_program_without_action_makes_no_move() {
    let g = grid::genome(&Algorithm::Unigenic, 4, 1).unwrap();
    let c = Chromosome::from_expressions(&["Or(F, R)"], &g, None).unwrap();
    let task = WallFollowing::new(Room::builtin("room1").unwrap());
    let out = task.run_all(&express(&g, &c));
    for o in &out {
        assert!(o.idle, "no move in the first 10 steps stops the start");
        assert_eq!(o.steps, 10);
        assert_eq!(
            o.fitness,
            1.0 - 100.0,
            "the start cell, then the idle penalty"
        );
    }
}

#[test]
fn collisions_and_off_wall_steps_cost() {
    let g = grid::genome(&Algorithm::Unigenic, 2, 1).unwrap();
    let c = Chromosome::from_expressions(&["MF"], &g, None).unwrap();
    let room = Room::builtin("room1").unwrap();
    let task = WallFollowing::new(room.clone());
    let ph = express(&g, &c);
    let mut ctl = grid::GridController::new(&ph);
    let mut visited = Vec::new();
    // start (1, 13) on the west wall: 12 moves north along the wall, then 88 collisions
    let start = 13 * 18 + 1;
    assert!(room.starts().contains(&start));
    let o = task.run_start(&mut ctl, start, &mut visited, |_| {});
    assert_eq!(o.cells, 13);
    assert_eq!(o.collisions, 88);
    assert_eq!(o.fitness, 13.0 - 5.0 * 88.0);
    // from (3, 1) on the north wall: every step collides, no move → idle
    let o = task.run_start(&mut ctl, room.starts()[0], &mut visited, |_| {});
    assert!(o.idle && o.collisions == 10);
    // MB from (9, 1): south through the room's middle (14 cells away from the walls) to
    // (9, 16), then 85 collisions
    let c = Chromosome::from_expressions(&["MB"], &g, None).unwrap();
    let ph = express(&g, &c);
    let mut ctl = grid::GridController::new(&ph);
    let o = task.run_start(&mut ctl, 18 + 9, &mut visited, |_| {});
    assert_eq!((o.cells, o.collisions), (2, 85));
    assert_eq!(o.fitness, 2.0 - 10.0 * 14.0 - 5.0 * 85.0);
}

#[test]
fn the_wall_follower_solves_every_room() {
    let g = grid::genome(&Algorithm::Unigenic, HEAD, 1).unwrap();
    let c = Chromosome::from_expressions(&[WALL_FOLLOWER], &g, None).unwrap();
    let ph = express(&g, &c);
    for name in grid::BUILTIN_ROOMS {
        let room = Room::builtin(name).unwrap();
        let task = WallFollowing::new(room.clone());
        let outcomes = task.run_all(&ph);
        for (o, s) in outcomes.iter().zip(room.starts()) {
            assert_eq!(o.collisions, 0, "{name} start {s}");
            assert_eq!(o.cells, room.wall_adjacent_count(), "{name} start {s}");
        }
        assert_eq!(task.fitness(&ph), task.success_fitness(), "{name}");
    }
}

#[test]
fn the_wall_follower_as_mggep_with_the_if_linker() {
    // gene 1 runs when F = 1 (wall ahead), gene 2 otherwise
    let g = grid::genome(
        &Algorithm::Multigenic {
            linker: "IF".into(),
        },
        HEAD,
        2,
    )
    .unwrap();
    // with F = 1, x1 holds; with F = 0, x1 is FR
    let gene1 = "If(Or(R, BR), If(Or(B, BL), If(Or(L, FL), MF, ML), MB), MR)";
    let gene2 = "If(Or(R, BR), If(Or(B, BL), If(Or(L, FL), MF, ML), MB), \
                 If(FR, MR, If(Or(B, BL), If(Or(L, FL), MF, ML), MF)))";
    let c = Chromosome::from_expressions(&[gene1, gene2], &g, None).unwrap();
    let ph = express(&g, &c);
    for name in grid::BUILTIN_ROOMS {
        let task = WallFollowing::new(Room::builtin(name).unwrap());
        assert_eq!(task.fitness(&ph), task.success_fitness(), "{name}");
    }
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
    // IF: F = 1 → gene 1 (Or returns a bare 1: no move), else gene 2
    assert_eq!(value("IF", F), (GridValue::Bit(true), 0));
    assert_eq!(value("IF", 0).0, GridValue::Action(Move::Right));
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

#[test]
fn ascii_rendering_shows_walls_path_and_robot() {
    let g = grid::genome(&Algorithm::Unigenic, HEAD, 1).unwrap();
    let c = Chromosome::from_expressions(&[WALL_FOLLOWER], &g, None).unwrap();
    let ph = express(&g, &c);
    let room = Room::builtin("room2").unwrap();
    let task = WallFollowing::new(room.clone());
    let mut path = Vec::new();
    let mut ctl = grid::GridController::new(&ph);
    let start = room.starts()[0];
    task.run_start(&mut ctl, start, &mut Vec::new(), |s| path.push(s));
    let text = render_ascii(&room, start, &path);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 18);
    assert_eq!(lines[0], "##################");
    assert_eq!(
        text.matches('o').count() + 2,
        64,
        "every wall-adjacent cell visited"
    );
    assert!(text.contains('S') && text.contains('R') && !text.contains('x'));
    let _ = GridPrimitives.constant(0.0);
}

#[test]
fn evolution_learns_to_follow_walls_in_room1() {
    use gep_core::{Engine, EngineConfig, MutationRate, Rates, Selection, TournamentSize};
    let genome = grid::genome(
        &Algorithm::Multigenic {
            linker: "IF".into(),
        },
        8,
        2,
    )
    .unwrap();
    let task = WallFollowing::new(Room::builtin("room1").unwrap());
    let config = EngineConfig {
        population: 300,
        generations: 80,
        selection: Selection::Tournament(TournamentSize::Absolute(3)),
        rates: Rates {
            mutation: MutationRate::Rate(0.041),
            ..Rates::default()
        },
        ..EngineConfig::default()
    };
    let mut engine = Engine::new(genome, task.clone(), config, 7).unwrap();
    let records: Vec<_> = engine.by_ref().collect();
    let (first, last) = (&records[0], records.last().unwrap());
    // from programs that lose points everywhere to ones that follow most of the walls
    assert!(first.best < 0.0);
    assert!(last.best >= 150.0, "best {}", last.best);
}
