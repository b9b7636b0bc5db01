//! Grid world throughput: steps per second per core and evaluations per second (one
//! evaluation = 10 starts × up to 100 steps), for the hand-written wall follower and for a
//! random population (many of whose members stop early for not moving).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gep_core::{Chromosome, LinkerPrograms, Phenotype, Prng};
use gep_sim::Algorithm;
use gep_sim::grid::{self, Room, WallFollowing};
use rand::SeedableRng;

const WALL_FOLLOWER: &str = "If(Or(R, BR), If(Or(B, BL), If(Or(L, FL), MF, ML), MB), \
     If(Or(F, FR), MR, If(Or(B, BL), If(Or(L, FL), MF, ML), MF)))";

fn bench(c: &mut Criterion) {
    let task = WallFollowing::new(Room::builtin("room5").unwrap());
    let genome = grid::genome(&Algorithm::Unigenic, 27, 1).unwrap();
    let linkers = LinkerPrograms::new(&genome);
    let follower = Phenotype::express(
        &genome,
        &linkers,
        &Chromosome::from_expressions(&[WALL_FOLLOWER], &genome, None).unwrap(),
    );
    let mut g = c.benchmark_group("grid");
    g.throughput(Throughput::Elements(1000));
    g.bench_function("wall_follower_evaluation_room5_steps", |b| {
        b.iter(|| black_box(task.fitness(&follower)))
    });
    let genome = grid::genome(&Algorithm::Unigenic, 16, 1).unwrap();
    let linkers = LinkerPrograms::new(&genome);
    let mut rng = Prng::seed_from_u64(4);
    let population: Vec<Phenotype> = (0..500)
        .map(|_| Phenotype::express(&genome, &linkers, &Chromosome::random(&genome, &mut rng)))
        .collect();
    let steps: usize = population
        .iter()
        .map(|p| task.run_all(p).iter().map(|o| o.steps).sum::<usize>())
        .sum();
    g.throughput(Throughput::Elements(steps as u64));
    g.bench_function("random_population_500_room5_steps", |b| {
        b.iter(|| population.iter().map(|p| task.fitness(p)).sum::<f64>())
    });
    g.throughput(Throughput::Elements(500));
    g.bench_function("random_population_500_room5_evaluations", |b| {
        b.iter(|| population.iter().map(|p| task.fitness(p)).sum::<f64>())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
