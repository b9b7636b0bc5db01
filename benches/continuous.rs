//! Continuous world throughput in test2: control steps per second per core (8 rays +
//! program evaluation + fitness bookkeeping) and whole evaluations per second, kinematic and
//! dynamic (rapier2d's full pipeline).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gep_core::{Chromosome, LinkerPrograms, Phenotype, Prng};
use gep_sim::Algorithm;
use gep_sim::continuous::*;
use rand::SeedableRng;

const AVOIDER: &str = "IFLTE(L, FL, IFLTE(R, FR, IFLTE(FL, F, IFLTE(FR, F, F, \
     IFLTE(FL, FR, FR, FL)), IFLTE(FL, FR, FR, FL)), FL), FR)";

fn bench(c: &mut Criterion) {
    let (terminals, genome) = genome(&Algorithm::Unigenic, 20, 1, &TerminalSet::default()).unwrap();
    let linkers = LinkerPrograms::new(&genome);
    let task = ContinuousTask::new(
        builtin("test2").unwrap(),
        RobotParams::default(),
        ControlMode::actions(2.0),
        TaskKind::ObstacleAvoidance(AvoidanceParams::default()),
        terminals,
    )
    .unwrap();
    let avoider = Phenotype::express(
        &genome,
        &linkers,
        &Chromosome::from_expressions(&[AVOIDER], &genome, None).unwrap(),
    );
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

criterion_group!(benches, bench);
criterion_main!(benches);
