//! Continuous world throughput: control steps per second per core (rays + program
//! evaluation + fitness bookkeeping) and whole evaluations per second, in test2 (kinematic and
//! dynamic, rapier2d's full pipeline) and in the wall rooms (mgGEP-RG's genome of le-rg-cont).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gep_core::{Chromosome, LinkerPrograms, Phenotype, Prng};
use gep_sim::Algorithm;
use gep_sim::continuous::*;
use rand::SeedableRng;

const AVOIDER: &str = "IFLTE(L, FL, IFLTE(R, FR, IFLTE(FL, F, IFLTE(FR, F, F, \
     IFLTE(FL, FR, FR, FL)), IFLTE(FL, FR, FR, FL)), FL), FR)";

/// `task` in `world` for ugGEP programs of head 20 over `set`, the avoider among them, and
/// the genome.
fn avoider_in(
    world: &str,
    task: TaskKind,
    set: &TerminalSet,
) -> (ContinuousTask, Phenotype, gep_core::Genome) {
    let (terminals, genome) = genome(&Algorithm::Unigenic, 20, 1, set).unwrap();
    let linkers = LinkerPrograms::new(&genome);
    let task = ContinuousTask::new(
        builtin(world).unwrap(),
        RobotParams::default(),
        ControlMode::actions(2.0),
        task,
        terminals,
    )
    .unwrap();
    let avoider = Phenotype::express(
        &genome,
        &linkers,
        &Chromosome::from_expressions(&[AVOIDER], &genome, None).unwrap(),
    );
    (task, avoider, genome)
}

fn bench(c: &mut Criterion) {
    let oa = TaskKind::ObstacleAvoidance(AvoidanceParams::default());
    let (task, avoider, genome) = avoider_in("test2", oa, &TerminalSet::default());
    let linkers = LinkerPrograms::new(&genome);
    let mut g = c.benchmark_group("continuous_test2");
    g.throughput(Throughput::Elements(1000));
    g.bench_function("kinematic_avoider_steps", |b| {
        b.iter(|| black_box(task.fitness(&avoider)))
    });
    let mut rng = Prng::seed_from_u64(2);
    let population: Vec<Phenotype> = (0..100)
        .map(|_| Phenotype::express(&genome, &linkers, &Chromosome::random(&genome, &mut rng)))
        .collect();
    let steps: usize = population
        .iter()
        .map(|p| {
            task.run(p, |_, _| {})
                .iter()
                .map(|o| o.steps)
                .sum::<usize>()
        })
        .sum();
    g.throughput(Throughput::Elements(steps as u64));
    g.bench_function("kinematic_random_population_100_steps", |b| {
        b.iter(|| population.iter().map(|p| task.fitness(p)).sum::<f64>())
    });
    g.throughput(Throughput::Elements(100));
    g.bench_function("kinematic_random_population_100_evaluations", |b| {
        b.iter(|| population.iter().map(|p| task.fitness(p)).sum::<f64>())
    });
    let world = task.world().clone();
    g.throughput(Throughput::Elements(1000));
    g.sample_size(10);
    g.bench_function("dynamic_avoider_steps", |b| {
        b.iter(|| {
            let mut body = DynamicBody::new(&world, 0.3, 50.0, 0.05);
            black_box(task.episode(&avoider, &mut body, world.starts[0], |_| {}))
        })
    });
    g.finish();
}

/// Random mgGEP-RG controllers (3 genes of head 4, constants 0.1-0.6) of wall `room` that run
/// at least 5000 of their 10 × 1000 steps: like an evolved population, most of whose members
/// follow walls for whole episodes.
fn wall_survivors(room: &str, n: usize) -> (ContinuousTask, Vec<Phenotype>) {
    let set = TerminalSet {
        energy: false,
        constants: vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
    };
    let (terminals, genome) = genome(&Algorithm::Regulated, 4, 3, &set).unwrap();
    let linkers = LinkerPrograms::new(&genome);
    let task = ContinuousTask::new(
        builtin(room).unwrap(),
        RobotParams::default(),
        ControlMode::actions(2.0),
        TaskKind::WallFollowing(WallParams::default()),
        terminals,
    )
    .unwrap();
    let mut rng = Prng::seed_from_u64(5);
    let survivors = std::iter::repeat_with(|| {
        Phenotype::express(&genome, &linkers, &Chromosome::random(&genome, &mut rng))
    })
    .filter(|p| steps(&task, p) >= 5000)
    .take(n)
    .collect();
    (task, survivors)
}

/// Steps run by a controller over every start of its task.
fn steps(task: &ContinuousTask, p: &Phenotype) -> usize {
    task.run(p, |_, _| {}).iter().map(|o| o.steps).sum()
}

fn bench_walls(c: &mut Criterion) {
    let mut g = c.benchmark_group("continuous_walls");
    g.sample_size(20);
    for room in ["wall2", "wall5"] {
        let (task, survivors) = wall_survivors(room, 20);
        let total: usize = survivors.iter().map(|p| steps(&task, p)).sum();
        g.throughput(Throughput::Elements(total as u64));
        g.bench_function(format!("{room}_rg_survivors_fitness_steps"), |b| {
            b.iter(|| survivors.iter().map(|p| task.fitness(p)).sum::<f64>())
        });
        g.bench_function(format!("{room}_rg_survivors_observed_8_rays_steps"), |b| {
            b.iter(|| {
                let mut n = 0usize;
                for p in &survivors {
                    task.run(p, |_, r| n += r.readings.len());
                }
                black_box(n)
            })
        });
    }
    g.finish();
}

/// The avoider in test2 under sensor and wheel noise (beyond the study): the cost of one noisy
/// trial, against `continuous_test2/kinematic_avoider_steps` without noise.
fn bench_noise(c: &mut Criterion) {
    let oa = TaskKind::ObstacleAvoidance(AvoidanceParams::default());
    let (task, avoider, _) = avoider_in("test2", oa, &TerminalSet::default());
    let mut g = c.benchmark_group("continuous_noise");
    for (name, noise) in [
        (
            "sensor_and_wheel_noise",
            Noise {
                sensor_relative: 0.1,
                sensor_gaussian: 0.02,
                wheel_relative: 0.1,
                ..Noise::default()
            },
        ),
        (
            "sensor_uniform_noise",
            Noise {
                sensor_uniform: 0.05,
                ..Noise::default()
            },
        ),
    ] {
        for trials in [1, 3] {
            let noisy = task.under(noise.with_trials(trials)).unwrap();
            g.throughput(Throughput::Elements(trials as u64));
            g.bench_function(format!("{name}_{trials}_trials_per_trial"), |b| {
                b.iter(|| black_box(noisy.fitness_under(&avoider, NoiseKey::test(1))))
            });
        }
    }
    g.finish();
}

/// A team's episode against one robot's (beyond the study): the avoider in the forage world
/// alone and as a homogeneous team of 2 and 4 (members sense and meet each other), throughput
/// in member-steps.
fn bench_team(c: &mut Criterion) {
    let set = TerminalSet {
        energy: true,
        constants: vec![],
    };
    let forage = TaskKind::Foraging(ForagingParams::default());
    let (task, avoider, _) = avoider_in("forage", forage, &set);
    let mut g = c.benchmark_group("continuous_team");
    for size in [1, 2, 4] {
        let team = (task.clone())
            .with_team(Team {
                size,
                ..Team::default()
            })
            .unwrap();
        let steps: usize = team
            .trials(&avoider, NoiseKey::default(), |_, _, _| {})
            .outcomes[0]
            .iter()
            .map(|o| o.steps)
            .sum();
        g.throughput(Throughput::Elements(steps as u64));
        g.bench_function(format!("forage_avoider_team_of_{size}_member_steps"), |b| {
            b.iter(|| black_box(team.fitness(&avoider)))
        });
    }
    // on rapier2d's dynamic bodies: one robot (its clear steps off the pipeline) and a team
    // of 4 in one physics world (every step through the pipeline)
    let one = task.clone().with_physics(Physics::Dynamic).unwrap();
    g.bench_function("forage_avoider_dynamic_alone_episode", |b| {
        b.iter(|| {
            black_box(
                one.trials(&avoider, NoiseKey::default(), |_, _, _| {})
                    .fitness,
            )
        })
    });
    let four = (task.clone())
        .with_team(Team {
            size: 4,
            ..Team::default()
        })
        .unwrap()
        .with_physics(Physics::Dynamic)
        .unwrap();
    g.bench_function("forage_avoider_dynamic_team_of_4_episode", |b| {
        let members = vec![&avoider; 4];
        b.iter(|| {
            let t = four.team_trials(&members, NoiseKey::default(), |_, _, _| {});
            black_box(t.fitness)
        })
    });
    g.finish();
}

criterion_group!(benches, bench, bench_walls, bench_noise, bench_team);
criterion_main!(benches);
