//! The readings of the study's open choices in the continuous worlds, each against
//! hand-computed values: the capped wall-following points, the coordinate readings, the
//! stagnation rule and the turn semantics.

use gep_core::{Chromosome, LinkerPrograms, Phenotype};
use gep_sim::Algorithm;
use gep_sim::continuous::*;

fn program(head: usize, set: &TerminalSet, genes: &[&str]) -> (Terminals, Phenotype) {
    let alg = if genes.len() == 2 {
        Algorithm::Independent
    } else {
        Algorithm::Unigenic
    };
    let (t, g) = genome(&alg, head, genes.len(), set).unwrap();
    let c = Chromosome::from_expressions(genes, &g, None).unwrap();
    (t, Phenotype::express(&g, &LinkerPrograms::new(&g), &c))
}

fn boxed(width: f32, height: f32, start: Pose) -> World {
    World {
        name: "box".into(),
        width,
        height,
        obstacles: vec![],
        food: vec![],
        food_radius: 0.2,
        starts: vec![start],
        cell_size: None,
        wall_cells: vec![],
    }
}

fn pose(x: f32, y: f32, theta: f32) -> Pose {
    Pose { x, y, theta }
}

const WALL_FOLLOWER: &str = "IFLTE(F, 0.3, R, IFLTE(L, 0.3, F, IFLTE(BL, L, F, L)))";

fn wall_task(room: &str, params: WallParams) -> (ContinuousTask, Phenotype) {
    let set = TerminalSet {
        energy: false,
        constants: vec![0.1, 0.2, 0.3],
    };
    let (t, p) = program(12, &set, &[WALL_FOLLOWER]);
    let task = ContinuousTask::new(
        builtin(room).unwrap(),
        RobotParams::default(),
        ControlMode::actions(2.0),
        TaskKind::WallFollowing(params),
        t,
    )
    .unwrap();
    (task, p)
}

#[test]
fn the_capped_reading_gives_a_wall_follower_the_rooms_cell_count_per_start() {
    for (room, cells) in [
        ("wall2", 64.0),
        ("wall3", 68.0),
        ("wall4", 72.0),
        ("wall5", 76.0),
    ] {
        let (task, follower) = wall_task(room, WallParams::default());
        let out = task.run(&follower, |_, _| {});
        assert!(out.iter().all(|o| o.fitness == cells), "{room}: {out:?}");
        assert_eq!(task.fitness(&follower), task.max_fitness());
    }
    // uncapped, the same follower earns far more than the grid's maximum
    let uncapped = WallParams {
        cap: Cap::None,
        ..WallParams::default()
    };
    let (task, follower) = wall_task("wall2", uncapped);
    assert!(task.fitness(&follower) > 3.0 * task.max_fitness());
    // the earlier reading (wall-adjacent 1 m cells): a lap per start, not reached here
    let cells = WallParams {
        points: WallPoints::Cells,
        ..WallParams::default()
    };
    let (task, follower) = wall_task("wall2", cells);
    let f = task.fitness(&follower);
    assert!(
        f > 0.5 * task.max_fitness() && f < task.max_fitness(),
        "{f}"
    );
}

/// A 10 × 4 m room scored like a wall room, with 5 listed wall cells (the cap).
fn straight_line(params: WallParams) -> EpisodeOutcome {
    let mut world = boxed(10.0, 4.0, pose(1.05, 2.0, 0.0));
    world.cell_size = Some(1.0);
    world.wall_cells = (0..5).map(|i| [i, 0]).collect();
    let (t, p) = program(2, &TerminalSet::default(), &["F"]);
    let task = ContinuousTask::new(
        world,
        RobotParams::default(),
        ControlMode::actions(2.0),
        TaskKind::WallFollowing(params),
        t,
    )
    .unwrap();
    task.run(&p, |_, _| {}).remove(0)
}

#[test]
fn a_straight_line_earns_the_hand_computed_wall_points() {
    // x = 1.05 + 0.1 k along y = 2 (2 m from the long walls); coordinates of 0.1 m whose
    // centre is within 1 m of the east wall: x = 9.05 … 9.65, 7 of them; then the rim hits
    // the wall at x > 9.7: −5
    let uncapped = WallParams {
        cap: Cap::None,
        ..WallParams::default()
    };
    let o = straight_line(uncapped.clone());
    assert_eq!((o.end, o.fitness), (EndReason::Collision, 7.0 - 5.0));
    // from the rim: centres within 1.3 m, x = 1.05 … 1.25 by the west wall (the start
    // included) and 8.75 … 9.65, 3 + 10 of them
    let edge = WallParams {
        measured_from: MeasuredFrom::Edge,
        ..uncapped
    };
    assert_eq!(straight_line(edge).fitness, 13.0 - 5.0);
    // capped at the room's 5 wall cells
    assert_eq!(straight_line(WallParams::default()).fitness, 5.0 - 5.0);
}

fn avoidance(params: AvoidanceParams, genes: &[&str], mode: ControlMode) -> EpisodeOutcome {
    let robot = RobotParams {
        range: 2.0,
        ..RobotParams::default()
    };
    let (t, p) = program(4, &TerminalSet::default(), genes);
    let task = ContinuousTask::new(
        boxed(20.0, 20.0, pose(1.0, 10.0, 0.0)),
        robot,
        mode,
        TaskKind::ObstacleAvoidance(params),
        t,
    )
    .unwrap();
    task.run(&p, |_, _| {}).remove(0)
}

#[test]
fn under_every_coordinate_reading_spinning_scores_nothing_and_straight_one_a_step() {
    for coordinates in [Coordinates::Cells, Coordinates::Exact] {
        let params = AvoidanceParams {
            steps: 50,
            coordinates,
            ..AvoidanceParams::default()
        };
        // v stays 0: the robot turns on the spot and never leaves its start
        let spin = avoidance(params.clone(), &["L"], ControlMode::actions(2.0));
        assert_eq!(
            spin.fitness, -50.0,
            "{coordinates:?}: only the never-left penalty"
        );
        // 0.1 m a step: two cells of 0.05 m, or a new exact position, every step
        let straight = avoidance(params, &["F"], ControlMode::actions(2.0));
        assert_eq!(straight.fitness, 50.0, "{coordinates:?}");
    }
}

#[test]
fn the_stagnation_rule_ends_a_creeping_robot_with_its_penalty() {
    // both wheels at the front reading: the robot slows exponentially towards the east wall
    let creeping = ["F", "F"];
    let free = avoidance(
        AvoidanceParams::default(),
        &creeping,
        ControlMode::DifferentialDrive,
    );
    assert_eq!(
        (free.end, free.steps, free.collisions),
        (EndReason::Steps, 1000, 0)
    );
    let rule = AvoidanceParams {
        stagnation: Stagnation::Rule(StagnationRule::study()),
        ..AvoidanceParams::default()
    };
    let stopped = avoidance(rule, &creeping, ControlMode::DifferentialDrive);
    assert_eq!(stopped.end, EndReason::Stagnation);
    assert!(
        stopped.steps < 1000 && stopped.steps > 100,
        "{}",
        stopped.steps
    );
    // the points are those of the same steps without the rule, then −50
    let same = avoidance(
        AvoidanceParams {
            steps: stopped.steps,
            ..AvoidanceParams::default()
        },
        &creeping,
        ControlMode::DifferentialDrive,
    );
    assert_eq!(stopped.fitness, same.fitness - 50.0);
    // a robot that keeps moving is never stopped
    let moving = avoidance(
        rule_with(),
        &["IFLTE(F, L, L, F)"],
        ControlMode::actions(2.0),
    );
    assert_ne!(moving.end, EndReason::Stagnation);
}

fn rule_with() -> AvoidanceParams {
    AvoidanceParams {
        stagnation: Stagnation::Rule(StagnationRule::study()),
        ..AvoidanceParams::default()
    }
}

/// The poses of the first `n` steps of `genes` in a 10 × 10 m box from (1.05, 5) facing east.
fn path(mode: ControlMode, genes: &str, n: usize) -> Vec<Pose> {
    let robot = RobotParams {
        range: 1.5,
        ..RobotParams::default()
    };
    let (t, p) = program(4, &TerminalSet::default(), &[genes]);
    let params = AvoidanceParams {
        steps: n,
        ..AvoidanceParams::default()
    };
    let task = ContinuousTask::new(
        boxed(10.0, 10.0, pose(1.05, 5.0, 0.0)),
        robot,
        mode,
        TaskKind::ObstacleAvoidance(params),
        t,
    )
    .unwrap();
    let mut poses = Vec::new();
    task.run(&p, |_, s| poses.push(s.pose));
    poses
}

fn near(a: Pose, x: f32, y: f32) -> bool {
    (a.x - x).abs() < 1e-4 && (a.y - y).abs() < 1e-4
}

#[test]
fn each_turn_semantics_follows_the_hand_computed_path() {
    use std::f32::consts::FRAC_PI_2;
    // F while L (north, capped at 1.5) <= F; once F < 1.5 (at x = 8.25, step 72), turn left
    let program = "IFLTE(L, F, F, L)";
    let keeps = path(ControlMode::actions(2.0), program, 74);
    assert!(near(keeps[71], 8.25, 5.0), "{:?}", keeps[71]);
    // keeps-speed: the turn step already moves 0.1 m north
    assert!(near(keeps[72], 8.25, 5.1) && (keeps[72].theta - FRAC_PI_2).abs() < 1e-5);
    assert!(near(keeps[73], 8.25, 5.2));
    let spot = ControlMode::Actions {
        speed: 2.0,
        turn: Turn::OnTheSpot,
    };
    let on_spot = path(spot, program, 74);
    // on-the-spot: the turn step stays at (8.25, 5), F sets v again the step after
    assert!(near(on_spot[72], 8.25, 5.0) && (on_spot[72].theta - FRAC_PI_2).abs() < 1e-5);
    assert!(near(on_spot[73], 8.25, 5.1));
    // sensor velocity: F at v = front reading 1.5 (0.075 m a step) while F > B (1.05 − 0.3
    // = 0.75 at first); once B reaches its cap the first turn comes (L: ω = 1.5 rad/s)
    let program = "IFLTE(F, B, L, F)";
    let sv = |turn| path(ControlMode::SensorVelocity { turn }, program, 40);
    let (keeps, spot) = (sv(Turn::KeepsSpeed), sv(Turn::OnTheSpot));
    let first_turn = keeps
        .windows(2)
        .position(|w| (w[1].theta - w[0].theta).abs() > 1e-6)
        .unwrap()
        + 1;
    let (before, turned) = (keeps[first_turn - 1], keeps[first_turn]);
    assert!(
        (turned.theta - before.theta - 0.075).abs() < 1e-5,
        "ω · dt = 1.5 · 0.05"
    );
    let moved = ((turned.x - before.x).powi(2) + (turned.y - before.y).powi(2)).sqrt();
    assert!(
        (moved - 0.075).abs() < 1e-4,
        "keeps-speed moves on: {moved}"
    );
    let (b, t) = (spot[first_turn - 1], spot[first_turn]);
    assert!(
        near(t, b.x, b.y),
        "on-the-spot rotates in place: {b:?} → {t:?}"
    );
    assert!((t.theta - b.theta - 0.075).abs() < 1e-5);
}
