//! gep-core throughput: Karva decoding, evaluation (nodes per second) of regression trees
//! (column-wise and scalar) and of lazy IFLTE trees, and a whole generation's overhead.

use std::cell::Cell;
use std::hint::black_box;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use gep_core::*;
use rand::SeedableRng;

/// f64 arithmetic over x, column-wise or one case at a time.
struct Arith;

impl Primitives for Arith {
    type Value = f64;
    type Env = f64;
    fn terminal(&self, _t: TerminalId, x: &f64) -> f64 {
        *x
    }
    fn constant(&self, c: f64) -> f64 {
        c
    }
    #[inline]
    fn symbol_of(&self, _value: &f64) -> Option<Symbol> {
        None
    }
    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> f64 {
        match f.0 {
            0 => a.get(0) + a.get(1),
            1 => a.get(0) - a.get(1),
            2 => a.get(0) * a.get(1),
            _ => {
                let d = a.get(1);
                if d == 0.0 { 1.0 } else { a.get(0) / d }
            }
        }
    }
}

impl BatchPrimitives for Arith {
    type Cases = [f64];
    fn terminal_column(&self, _t: TerminalId, xs: &[f64], out: &mut [f64]) {
        out.copy_from_slice(xs);
    }
    #[inline]
    fn function_column(&self, f: FunctionId, ch: &[f64], out: &mut [f64]) {
        let n = out.len();
        let (a, b) = ch.split_at(n);
        match f.0 {
            0 => out
                .iter_mut()
                .zip(a.iter().zip(b))
                .for_each(|(o, (x, y))| *o = x + y),
            1 => out
                .iter_mut()
                .zip(a.iter().zip(b))
                .for_each(|(o, (x, y))| *o = x - y),
            2 => out
                .iter_mut()
                .zip(a.iter().zip(b))
                .for_each(|(o, (x, y))| *o = x * y),
            _ => out
                .iter_mut()
                .zip(a.iter().zip(b))
                .for_each(|(o, (x, y))| *o = if *y == 0.0 { 1.0 } else { x / y }),
        }
    }
}

/// The robots' dual semantics: a value is the terminal a subtree returns; IFLTE compares the
/// readings of its first two arguments and evaluates only the branch it takes.
struct Dual<'c> {
    visited: Option<&'c Cell<u64>>,
}

impl Primitives for Dual<'_> {
    type Value = u16;
    type Env = [f32; 8];
    #[inline]
    fn terminal(&self, t: TerminalId, _r: &[f32; 8]) -> u16 {
        if let Some(v) = self.visited {
            v.set(v.get() + 1);
        }
        t.0
    }
    fn constant(&self, _c: f64) -> u16 {
        0
    }
    #[inline]
    fn symbol_of(&self, _value: &u16) -> Option<Symbol> {
        None
    }
    fn function(&self, _f: FunctionId, a: &Args<'_, Self>) -> u16 {
        if let Some(v) = self.visited {
            v.set(v.get() + 1);
        }
        let r = a.env();
        if r[a.get(0) as usize] <= r[a.get(1) as usize] {
            a.get(2)
        } else {
            a.get(3)
        }
    }
}

fn arith_genome() -> Genome {
    let a = Alphabet::builder()
        .function("+", 2)
        .function("-", 2)
        .function("*", 2)
        .function("/", 2)
        .terminal("x", TerminalKind::Input)
        .build()
        .unwrap();
    Genome::new(
        a,
        8,
        3,
        Linking::Fixed(LinkerTemplate::fold("+", Symbol(0), 3)),
    )
    .unwrap()
}

fn iflte_genome() -> Genome {
    let mut b = Alphabet::builder().function("IFLTE", 4);
    for n in ["F", "FL", "L", "BL", "B", "BR", "R", "FR"] {
        b = b.terminal(n, TerminalKind::Dual);
    }
    Genome::new(b.build().unwrap(), 8, 1, Linking::Independent).unwrap()
}

fn population(genome: &Genome, n: usize) -> Vec<Phenotype> {
    let linkers = LinkerPrograms::new(genome);
    let mut rng = Prng::seed_from_u64(9);
    (0..n)
        .map(|_| Phenotype::express(genome, &linkers, &Chromosome::random(genome, &mut rng)))
        .collect()
}

fn decode(c: &mut Criterion) {
    let genome = arith_genome();
    let linkers = LinkerPrograms::new(&genome);
    let mut rng = Prng::seed_from_u64(1);
    let chromosomes: Vec<Chromosome> = (0..500)
        .map(|_| Chromosome::random(&genome, &mut rng))
        .collect();
    let mut g = c.benchmark_group("decode");
    g.throughput(Throughput::Elements(500));
    g.bench_function("express_500_chromosomes_3x8", |b| {
        b.iter(|| {
            for ch in &chromosomes {
                black_box(Phenotype::express(&genome, &linkers, ch));
            }
        })
    });
    g.finish();
}

fn eval_regression(c: &mut Criterion) {
    let genome = arith_genome();
    let phenotypes = population(&genome, 200);
    let xs: Vec<f64> = (0..20).map(|i| -1.0 + i as f64 * 0.1).collect();
    let nodes: u64 = phenotypes
        .iter()
        .map(|p| p.ops().len() as u64 * xs.len() as u64)
        .sum();
    let mut g = c.benchmark_group("eval_regression");
    g.throughput(Throughput::Elements(nodes));
    let mut scratch = Vec::new();
    g.bench_function("columns_200_programs_x20_cases", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for p in &phenotypes {
                s += p.eval_columns(&Arith, &xs, xs.len(), &mut scratch)[0];
            }
            black_box(s)
        })
    });
    g.bench_function("scalar_200_programs_x20_cases", |b| {
        b.iter(|| {
            let mut s = 0.0;
            for p in &phenotypes {
                for x in &xs {
                    s += p.eval(&Arith, x);
                }
            }
            black_box(s)
        })
    });
    g.finish();
}

fn eval_iflte(c: &mut Criterion) {
    let genome = iflte_genome();
    let phenotypes = population(&genome, 200);
    let readings: Vec<[f32; 8]> = (0..50)
        .map(|k| std::array::from_fn(|i| ((k * 7 + i * 3) % 11) as f32 * 0.15))
        .collect();
    let counter = Cell::new(0);
    let counting = Dual {
        visited: Some(&counter),
    };
    for p in &phenotypes {
        for r in &readings {
            p.eval(&counting, r);
        }
    }
    let mut g = c.benchmark_group("eval_iflte");
    g.throughput(Throughput::Elements(counter.get()));
    let plain = Dual { visited: None };
    g.bench_function("lazy_200_programs_x50_readings", |b| {
        b.iter(|| {
            let mut s = 0u32;
            for p in &phenotypes {
                for r in &readings {
                    s += p.eval(&plain, r) as u32;
                }
            }
            black_box(s)
        })
    });
    g.finish();
}

/// A problem that costs almost nothing, so a step measures the engine itself.
struct Size;

impl Problem for Size {
    fn evaluate(&self, p: &Phenotype, _ctx: &mut EvalContext) -> f64 {
        p.size() as f64
    }
}

/// An engine of `genome` whose population of 500 has been evaluated once: every sample of a
/// step starts from this same state (stepping one engine on would let its programs grow, so
/// that the work measured depended on how many iterations criterion chose).
fn evaluated_engine(genome: &Genome) -> Engine<Size> {
    let config = EngineConfig {
        population: 500,
        generations: usize::MAX,
        ..EngineConfig::default()
    };
    let mut engine = Engine::builder(genome.clone(), Size, config, 3)
        .build()
        .unwrap();
    engine.step();
    engine
}

fn generation(c: &mut Criterion) {
    let mut g = c.benchmark_group("generation");
    for (name, genome) in [("iflte_h8", iflte_genome()), ("arith_3x8", arith_genome())] {
        let engine = evaluated_engine(&genome);
        g.bench_function(format!("breed_population_500_{name}"), |b| {
            b.iter(|| black_box(engine.breed()))
        });
        g.bench_function(format!("step_population_500_{name}"), |b| {
            b.iter_batched(
                || evaluated_engine(&genome),
                |mut engine| black_box(engine.step()),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, decode, eval_regression, eval_iflte, generation);
criterion_main!(benches);
