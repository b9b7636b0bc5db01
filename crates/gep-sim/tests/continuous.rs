//! The continuous worlds: sensors against hand-computed distances, collisions, each control
//! mode, hand-written controllers (avoider, wall follower, forager), determinism, the
//! dynamic mode.

use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use gep_core::{Chromosome, Genome, LinkerPrograms, Phenotype};
use gep_sim::Algorithm;
use gep_sim::continuous::*;

fn empty(size: f32, obstacles: Vec<Shape>) -> World {
    World {
        name: "box".into(),
        width: size,
        height: size,
        obstacles,
        food: vec![],
        food_radius: 0.2,
        starts: vec![Pose {
            x: 1.0,
            y: 1.0,
            theta: 0.0,
        }],
        cell_size: None,
        wall_cells: vec![],
    }
}

fn readings(world: &World, pose: Pose, range: f32) -> [f32; 8] {
    let scene = Geometry::new(world, range + 1.0);
    let mut body = KinematicBody::new(&scene, 0.3);
    body.reset(pose);
    let mut r = [0.0; 8];
    body.sense(range, &mut r);
    r
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() < 1e-4
}

#[test]
fn sensors_read_the_distance_from_the_rim() {
    let w = empty(10.0, vec![]);
    // facing a wall: F = 10 − (9 + 0.3); FL at 45° meets x = 10 after (10 − 9 − 0.3·cos45°)/cos45°
    let r = readings(
        &w,
        Pose {
            x: 9.0,
            y: 5.0,
            theta: 0.0,
        },
        5.0,
    );
    assert!(close(r[0], 0.7), "{r:?}");
    assert!(
        close(r[1], (1.0 - 0.3 * FRAC_PI_4.cos()) / FRAC_PI_4.cos()),
        "{r:?}"
    );
    assert!(close(r[2], 4.7) && close(r[6], 4.7), "L and R: {r:?}");
    assert!(close(r[4], 5.0), "B is capped at the range: {r:?}");
    // capped at the range
    let r = readings(
        &w,
        Pose {
            x: 9.0,
            y: 5.0,
            theta: 0.0,
        },
        1.5,
    );
    assert!(close(r[2], 1.5) && close(r[0], 0.7));
    // in a corner, facing north: B and L read 0.7, BL the diagonal
    let r = readings(
        &w,
        Pose {
            x: 1.0,
            y: 1.0,
            theta: FRAC_PI_2,
        },
        1.5,
    );
    assert!(close(r[4], 0.7) && close(r[2], 0.7), "{r:?}");
    assert!(
        close(r[3], (1.0 - 0.3 * FRAC_PI_4.cos()) / FRAC_PI_4.cos()),
        "{r:?}"
    );
    // next to a disc
    let w = empty(
        10.0,
        vec![Shape::Disc {
            x: 3.0,
            y: 1.0,
            r: 0.5,
        }],
    );
    let r = readings(
        &w,
        Pose {
            x: 1.0,
            y: 1.0,
            theta: 0.0,
        },
        1.5,
    );
    assert!(close(r[0], 1.2), "{r:?}");
    // a rotated robot: the wall east is seen by R when facing north
    let w = empty(10.0, vec![]);
    let r = readings(
        &w,
        Pose {
            x: 9.0,
            y: 5.0,
            theta: FRAC_PI_2,
        },
        1.5,
    );
    assert!(close(r[6], 0.7), "{r:?}");
}

#[test]
fn a_move_into_an_obstacle_is_a_collision_and_is_blocked() {
    let w = empty(
        10.0,
        vec![Shape::Box {
            x: 5.0,
            y: 0.0,
            w: 1.0,
            h: 10.0,
        }],
    );
    let scene = Geometry::new(&w, 2.0);
    let mut body = KinematicBody::new(&scene, 0.3);
    body.reset(Pose {
        x: 4.62,
        y: 5.0,
        theta: 0.0,
    });
    let a = body.advance(2.0, 0.0, 0.0, 0.05);
    assert!(a.collided);
    assert_eq!(body.pose().x, 4.62);
    body.reset(Pose {
        x: 4.5,
        y: 5.0,
        theta: 0.0,
    });
    let a = body.advance(2.0, 0.0, 0.0, 0.05);
    assert!(!a.collided && close(body.pose().x, 4.6) && close(a.moved, 0.1));
    // turning on the spot never collides
    body.reset(Pose {
        x: 4.69,
        y: 5.0,
        theta: 0.0,
    });
    assert!(!body.advance(0.0, 0.0, PI, 0.05).collided);
}

#[test]
fn each_control_mode_moves_the_robot_as_the_spec_says() {
    let robot = RobotParams::default();
    let r: Vec<f32> = vec![1.0, 0.5, 0.4, 0.3, 0.2, 0.7, 0.8, 0.9, 0.0, 0.0, 0.5];
    let mut s = RobotState::default();
    let actions = ControlMode::actions(2.0);
    assert_eq!(
        actions.apply(&robot, &SENSOR_ANGLES, &mut s, &[0, 0], &r),
        0.0
    );
    assert_eq!(s.v, 2.0);
    assert!(
        close(
            actions.apply(&robot, &SENSOR_ANGLES, &mut s, &[2, 2], &r),
            FRAC_PI_2
        ),
        "L turns +90°"
    );
    assert!(
        close(
            actions.apply(&robot, &SENSOR_ANGLES, &mut s, &[5, 5], &r),
            -3.0 * FRAC_PI_4
        ),
        "BR turns −135°"
    );
    assert!(close(
        actions.apply(&robot, &SENSOR_ANGLES, &mut s, &[7, 7], &r),
        -FRAC_PI_4
    ));
    assert_eq!(s.v, 2.0, "turns keep v");
    actions.apply(&robot, &SENSOR_ANGLES, &mut s, &[4, 4], &r);
    assert_eq!(s.v, -2.0);
    actions.apply(&robot, &SENSOR_ANGLES, &mut s, &[10, 10], &r);
    assert_eq!(s.v, -2.0, "a constant changes nothing");
    let mut s = RobotState::default();
    let sv = ControlMode::sensor_velocity();
    sv.apply(&robot, &SENSOR_ANGLES, &mut s, &[0, 0], &r);
    assert_eq!((s.v, s.omega), (1.0, 0.0));
    sv.apply(&robot, &SENSOR_ANGLES, &mut s, &[2, 2], &r);
    assert_eq!((s.v, s.omega), (1.0, 0.4));
    sv.apply(&robot, &SENSOR_ANGLES, &mut s, &[6, 6], &r);
    assert_eq!(s.omega, -0.8);
    sv.apply(&robot, &SENSOR_ANGLES, &mut s, &[4, 4], &r);
    assert_eq!(s.v, -0.2);
    let mut s = RobotState::default();
    let dd = ControlMode::DifferentialDrive;
    dd.apply(&robot, &SENSOR_ANGLES, &mut s, &[1, 7], &r);
    assert!(close(s.v, 0.7) && close(s.omega, (0.9 - 0.5) / 0.6));
    dd.apply(&robot, &SENSOR_ANGLES, &mut s, &[8, 0], &r);
    assert!(
        close(s.left, 0.5) && close(s.right, 1.0),
        "E keeps the left wheel"
    );
}

fn controller(
    algorithm: &Algorithm,
    head: usize,
    set: &TerminalSet,
    genes: &[&str],
) -> (Terminals, Genome, Phenotype) {
    let (t, g) = genome(algorithm, head, genes.len(), set).unwrap();
    let c = Chromosome::from_expressions(genes, &g, None).unwrap();
    let p = Phenotype::express(&g, &LinkerPrograms::new(&g), &c);
    (t, g, p)
}

/// Turns right when something is ahead-left (FL shorter than L), left when something is
/// ahead-right, and goes forward only while the front is the clearest of F, FL, FR, else it
/// turns away from the nearer side.
const AVOIDER: &str = "IFLTE(L, FL, IFLTE(R, FR, IFLTE(FL, F, IFLTE(FR, F, F, \
     IFLTE(FL, FR, FR, FL)), IFLTE(FL, FR, FR, FL)), FL), FR)";

fn avoidance(world: &str, speed: f32, terminals: Terminals) -> ContinuousTask {
    ContinuousTask::new(
        builtin(world).unwrap(),
        RobotParams::default(),
        ControlMode::actions(speed),
        TaskKind::ObstacleAvoidance(AvoidanceParams::default()),
        terminals,
    )
    .unwrap()
}

#[test]
fn the_avoider_runs_1000_steps_in_test2_and_beats_always_forward() {
    let set = TerminalSet::default();
    let (t, _, avoider) = controller(&Algorithm::Unigenic, 20, &set, &[AVOIDER]);
    let task = avoidance("test2", 2.0, t.clone());
    let out = task.run(&avoider, |_, _| {});
    assert_eq!(out[0].collisions, 0);
    assert_eq!(out[0].steps, 1000);
    let (_, _, forward) = controller(&Algorithm::Unigenic, 10, &set, &["F"]);
    let f = task.run(&forward, |_, _| {});
    assert_eq!(f[0].end, EndReason::Collision);
    assert!(
        out[0].fitness > 3.0 * f[0].fitness.max(1.0),
        "{} vs {}",
        out[0].fitness,
        f[0].fitness
    );
    assert!(out[0].fitness > 500.0);
    // a controller that never says F or B turns on the spot and never leaves its start
    let (_, _, spin) = controller(&Algorithm::Unigenic, 10, &set, &["L"]);
    assert_eq!(task.fitness(&spin), -50.0);
}

/// Wall on the left: a wall ahead turns right; a wall within 0.3 m on the left goes
/// forward; past a corner it goes on while the wall is still behind-left, then turns left.
const WALL_FOLLOWER: &str = "IFLTE(F, 0.3, R, IFLTE(L, 0.3, F, IFLTE(BL, L, F, L)))";

fn wall_task(room: &str) -> (ContinuousTask, Phenotype) {
    let set = TerminalSet {
        energy: false,
        constants: vec![0.1, 0.2, 0.3],
    };
    let (t, _, p) = controller(&Algorithm::Unigenic, 12, &set, &[WALL_FOLLOWER]);
    let task = ContinuousTask::new(
        builtin(room).unwrap(),
        RobotParams::default(),
        ControlMode::actions(2.0),
        TaskKind::WallFollowing(WallParams::default()),
        t,
    )
    .unwrap();
    (task, p)
}

#[test]
fn the_wall_follower_earns_points_in_wall2() {
    let (task, p) = wall_task("wall2");
    assert_eq!(task.max_fitness(), 640.0, "the grid's success predicate");
    let out = task.run(&p, |_, _| {});
    let total: f64 = out.iter().map(|o| o.fitness).sum();
    assert!(total > 0.5 * task.max_fitness(), "{total}");
    assert!(
        out.iter()
            .all(|o| o.collisions == 0 && o.end == EndReason::Steps)
    );
    // the rooms are the grid's twins: 16 × 16 m, the same wall-adjacent cells
    for (name, cells) in [("wall2", 64), ("wall3", 68), ("wall4", 72), ("wall5", 76)] {
        let w = builtin(name).unwrap();
        assert_eq!(
            (w.width, w.wall_cells.len(), w.starts.len()),
            (16.0, cells, 10)
        );
    }
}

#[test]
fn an_avoiding_forager_eats_and_lives_longer() {
    let set = TerminalSet {
        energy: true,
        constants: vec![],
    };
    let (t, _, p) = controller(&Algorithm::Unigenic, 20, &set, &[AVOIDER]);
    let task = ContinuousTask::new(
        builtin("forage").unwrap(),
        RobotParams::default(),
        ControlMode::actions(2.0),
        TaskKind::Foraging(ForagingParams::default()),
        t,
    )
    .unwrap();
    let mut ate = 0;
    let out = task.run(&p, |_, r| {
        ate += usize::from(r.ate.is_some());
    });
    assert!(out[0].food >= 1 && out[0].food == ate);
    assert!(out[0].steps > 1000, "food extends the battery's 1000 steps");
    assert_eq!(task.max_fitness(), 3000.0);
    assert!(builtin("forage").unwrap().food.len() >= 15);
}

#[test]
fn the_foraging_coordinations_route_by_obstacle_and_battery() {
    let set = TerminalSet {
        energy: true,
        constants: vec![],
    };
    let genes = ["FL", "FR", "F"];
    let route = |linker: &str, near: f32, battery: f32| {
        let (t, _, p) = controller(
            &Algorithm::Multigenic {
                linker: linker.into(),
            },
            2,
            &set,
            &genes,
        );
        let mut r = t.readings();
        r[..8].fill(1.5);
        r[t.near] = near;
        r[t.energy.unwrap()] = battery;
        p.eval_traced(&DualPrimitives, &r).1 + 1
    };
    // OA priority: near → g1; else low battery → g2; else g3
    assert_eq!(
        (
            route("OA", 0.3, 0.9),
            route("OA", 1.0, 0.3),
            route("OA", 1.0, 0.9)
        ),
        (1, 2, 3)
    );
    // Energy priority: low battery → g1; else near → g2; else g3
    assert_eq!(
        (
            route("ENERGY", 0.3, 0.3),
            route("ENERGY", 0.3, 0.9),
            route("ENERGY", 1.0, 0.9)
        ),
        (1, 2, 3)
    );
    // Cascaded: low battery → (near → g1, else g2); else g3
    assert_eq!(
        (
            route("CASCADED", 0.3, 0.3),
            route("CASCADED", 1.0, 0.3),
            route("CASCADED", 0.3, 0.9)
        ),
        (1, 2, 3)
    );
    let no_e = TerminalSet::default();
    let e = genome(
        &Algorithm::Multigenic {
            linker: "OA".into(),
        },
        2,
        3,
        &no_e,
    )
    .unwrap_err();
    assert!(e.to_string().contains("energy"), "{e}");
}

#[test]
fn continuous_linkers_and_regulator_route_as_the_spec_says() {
    let set = TerminalSet {
        energy: false,
        constants: vec![0.1, 0.2, 0.3],
    };
    let eval = |alg: Algorithm, genes: &[&str], f: f32, l: f32| {
        let (t, _, p) = controller(&alg, 2, &set, genes);
        let mut r = t.readings();
        r[..8].fill(1.0);
        r[0] = f;
        r[2] = l;
        p.eval_traced(&DualPrimitives, &r)
    };
    let mg = |l: &str| Algorithm::Multigenic { linker: l.into() };
    // IF on the front reading, IF-L on the left one
    assert_eq!(eval(mg("IF"), &["FL", "FR"], 0.4, 1.0), (1, 0));
    assert_eq!(eval(mg("IF"), &["FL", "FR"], 0.6, 1.0), (7, 1));
    assert_eq!(eval(mg("IF-L"), &["FL", "FR"], 0.4, 1.0), (7, 1));
    assert_eq!(eval(mg("IF-L"), &["FL", "FR"], 1.0, 0.4), (1, 0));
    // OR: value(g1) ≤ 0.5 → g1; AND: value(g1) > 0.5 → g1
    assert_eq!(eval(mg("OR"), &["F", "FR"], 0.4, 1.0).1, 0);
    assert_eq!(eval(mg("OR"), &["F", "FR"], 0.6, 1.0).1, 1);
    assert_eq!(eval(mg("AND"), &["F", "FR"], 0.6, 1.0).1, 0);
    assert_eq!(eval(mg("AND"), &["F", "FR"], 0.4, 1.0).1, 1);
    // RG: F, FL, FR, L or 0.1/0.2/0.3 → gene 2; anything else → gene 3
    assert_eq!(
        eval(Algorithm::Regulated, &["FL", "B", "BR"], 1.0, 1.0),
        (4, 1)
    );
    assert_eq!(
        eval(Algorithm::Regulated, &["0.2", "B", "BR"], 1.0, 1.0),
        (4, 1)
    );
    assert_eq!(
        eval(Algorithm::Regulated, &["R", "B", "BR"], 1.0, 1.0),
        (5, 2)
    );
    assert_eq!(
        eval(
            Algorithm::Regulated,
            &["IFLTE(F, L, BL, FL)", "B", "BR"],
            0.3,
            0.6
        ),
        (5, 2)
    );
}

#[test]
fn an_evaluation_is_bit_for_bit_reproducible() {
    let set = TerminalSet::default();
    let (t, _, p) = controller(&Algorithm::Unigenic, 20, &set, &[AVOIDER]);
    let task = avoidance("test2", 2.0, t);
    let mut a = Vec::new();
    let mut b = Vec::new();
    let fa = task.run(&p, |_, r| a.push(*r));
    let fb = task.clone().run(&p, |_, r| b.push(*r));
    assert_eq!(fa, fb);
    assert_eq!(a, b);
    assert_eq!(a.len(), 1000);
    let bits = |v: &[StepRecord]| {
        v.iter()
            .map(|r| (r.pose.x.to_bits(), r.pose.y.to_bits()))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn differential_drive_uses_one_gene_per_wheel() {
    let set = TerminalSet::default();
    let (t, _, p) = controller(&Algorithm::Independent, 4, &set, &["F", "FL"]);
    let task = ContinuousTask::new(
        builtin("train2").unwrap(),
        RobotParams {
            range: 2.0,
            ..RobotParams::default()
        },
        ControlMode::DifferentialDrive,
        TaskKind::ObstacleAvoidance(AvoidanceParams::default()),
        t,
    )
    .unwrap();
    let mut poses = Vec::new();
    task.run(&p, |_, r| poses.push(r.pose));
    // both wheels read 2.0 in the open: straight ahead from (1.5, 6) facing east
    assert!(
        close(poses[0].x, 1.6) && close(poses[0].y, 6.0),
        "{:?}",
        poses[0]
    );
}

#[cfg(feature = "dynamic")]
#[test]
fn the_dynamic_mode_runs_the_same_controller_under_physics() {
    let set = TerminalSet::default();
    let (t, _, p) = controller(&Algorithm::Unigenic, 20, &set, &[AVOIDER]);
    let task = avoidance("test2", 2.0, t);
    let world = builtin("test2").unwrap();
    let mut body = DynamicBody::new(&world, 0.3, 50.0, 0.05);
    let mut poses = Vec::new();
    let out = task.episode(&p, &mut body, world.starts[0], |r| poses.push(r.pose));
    // the first step straight ahead matches the kinematic model
    assert!((poses[1].x - 2.2).abs() < 0.01, "{:?}", poses[1]);
    // turns are integrated over the step under physics, so the path differs a little
    assert!(out.fitness > 500.0, "{}", out.fitness);
    // sensors through rapier's query pipeline agree with parry's
    let mut r = [0.0; 8];
    body.reset(Pose {
        x: 9.0,
        y: 2.0,
        theta: 0.0,
    });
    body.sense(1.5, &mut r);
    let k = readings(
        &world,
        Pose {
            x: 9.0,
            y: 2.0,
            theta: 0.0,
        },
        1.5,
    );
    for (a, b) in r.iter().zip(&k) {
        assert!((a - b).abs() < 1e-3, "{r:?} vs {k:?}");
    }
}

#[test]
fn the_svg_shows_the_world_and_the_path() {
    let set = TerminalSet::default();
    let (t, _, p) = controller(&Algorithm::Unigenic, 20, &set, &[AVOIDER]);
    let task = avoidance("test2", 2.0, t);
    let mut path = Vec::new();
    task.run(&p, |_, r| path.push(r.pose));
    let svg = render_svg(task.world(), &path, 0.3);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("fill=\"#777\"").count(), 13, "13 obstacles");
    assert!(svg.contains("<polyline"));
    let starts = task.world().starts.len();
    assert_eq!(
        svg.matches("class=\"start\"").count(),
        starts,
        "every start pose marked"
    );
}

/// Obstacle avoidance with the study's stagnation rule in the forage world.
fn stagnating_avoidance(t: Terminals) -> ContinuousTask {
    ContinuousTask::new(
        builtin("forage").unwrap(),
        RobotParams::default(),
        ControlMode::actions(2.0),
        TaskKind::ObstacleAvoidance(AvoidanceParams {
            stagnation: Stagnation::Rule(StagnationRule::study()),
            ..AvoidanceParams::default()
        }),
        t,
    )
    .unwrap()
}

/// Each member of an obstacle-avoidance team owns its stagnation watch, as a lone robot does
/// (the team loop ignored `task.stagnation`): a controller that turns on the spot ends
/// stagnant, each member with the lone robot's steps and fitness.
#[test]
fn an_obstacle_avoidance_team_member_ends_stagnant_like_a_lone_robot() {
    let set = TerminalSet::default();
    let (t, _, spin) = controller(&Algorithm::Unigenic, 10, &set, &["L"]);
    let lone = stagnating_avoidance(t);
    let alone = lone.run(&spin, |_, _| {});
    assert_eq!(alone[0].end, EndReason::Stagnation);
    assert!(alone[0].steps < 1000, "{}", alone[0].steps);
    assert_eq!(alone[0].fitness, -100.0, "stagnation and never left");
    let team = lone
        .clone()
        .with_team(Team {
            size: 2,
            ..Team::default()
        })
        .unwrap();
    let members = team.run(&spin, |_, _| {});
    assert_eq!(members.len(), 2);
    for m in &members {
        assert_eq!(m.end, EndReason::Stagnation);
        assert_eq!((m.steps, m.fitness), (alone[0].steps, alone[0].fitness));
    }
    assert_eq!(team.fitness(&spin), 2.0 * alone[0].fitness);
}

/// The physics is chosen once, in the task: a lone robot's trials on dynamic bodies are
/// its episode on rapier2d's body, and a team's run in one physics world, not kinematically
/// (`trials()` ran teams on the kinematic body whatever body it was given).
#[cfg(feature = "dynamic")]
#[test]
fn the_tasks_physics_picks_the_body_of_a_lone_robot_and_of_a_team() {
    let set = TerminalSet::default();
    let (t, _, p) = controller(&Algorithm::Unigenic, 20, &set, &[AVOIDER]);
    let kinematic = avoidance("forage", 2.0, t);
    let dynamic = kinematic.clone().with_physics(Physics::Dynamic).unwrap();
    assert_eq!(dynamic.physics(), Physics::Dynamic);
    let world = builtin("forage").unwrap();
    let r = kinematic.robot();
    let mut body =
        DynamicBody::new(&world, r.radius, r.mass, r.dt).with_sensors(kinematic.sensors().angles);
    let episode = kinematic.episode(&p, &mut body, world.starts[0], |_| {});
    assert_eq!(dynamic.run(&p, |_, _| {}), vec![episode.clone()]);
    assert_eq!(dynamic.fitness(&p), episode.fitness);
    assert_ne!(
        kinematic.run(&p, |_, _| {})[0],
        episode,
        "the bodies differ"
    );
    let pair = Team {
        size: 2,
        ..Team::default()
    };
    let kinematic = kinematic.with_team(pair.clone()).unwrap();
    let dynamic = dynamic.with_team(pair).unwrap();
    let (k, d) = (kinematic.run(&p, |_, _| {}), dynamic.run(&p, |_, _| {}));
    assert_eq!((k.len(), d.len()), (2, 2));
    assert_ne!(k, d, "a dynamic team moves on rapier2d");
    assert_eq!(
        dynamic.fitness(&p),
        d.iter().map(|o| o.fitness).sum::<f64>()
    );
}
