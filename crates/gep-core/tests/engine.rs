//! The generational engine: determinism across thread counts, resuming from a generation
//! boundary, the fitness cache, the mutation-effect protocol and stopping at a target.

use gep_core::*;

struct Arith;

impl Primitives for Arith {
    type Value = f64;
    type Env = f64;
    fn terminal(&self, t: TerminalId, x: &f64) -> f64 {
        if t.0 == 0 { *x } else { 1.0 }
    }
    fn constant(&self, c: f64) -> f64 {
        c
    }
    fn symbol_of(&self, _value: &f64) -> Option<Symbol> {
        None
    }
    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> f64 {
        match f.0 {
            0 => a.get(0) + a.get(1),
            1 => a.get(0) - a.get(1),
            _ => a.get(0) * a.get(1),
        }
    }
}

/// Fit x³ − x + 1 on 8 points; optionally with noise from the evaluation's own stream.
struct Cubic {
    noisy: bool,
}

impl Problem for Cubic {
    fn evaluate(&self, p: &Phenotype, ctx: &mut EvalContext) -> f64 {
        let mut f: f64 = (0..8)
            .map(|i| {
                let x = -1.0 + i as f64 * 0.3;
                let err = (p.eval(&Arith, &x) - (x * x * x - x + 1.0)).abs();
                (10.0 - err).max(0.0)
            })
            .sum();
        if self.noisy {
            use rand::RngExt;
            f += ctx.rng.random::<f64>();
        }
        f
    }
    fn is_deterministic(&self) -> bool {
        !self.noisy
    }
}

fn genome(linking: u8) -> Genome {
    let a = Alphabet::builder()
        .function("+", 2)
        .function("-", 2)
        .function("*", 2)
        .terminal("x", TerminalKind::Input)
        .terminal("1", TerminalKind::Constant(1.0))
        .build()
        .unwrap();
    let linking = match linking {
        0 => Linking::Fixed(LinkerTemplate::fold("+", Symbol(0), 2)),
        _ => Linking::Evolved(vec![
            LinkerTemplate::parse("+", "+(g1, g2)", &a).unwrap(),
            LinkerTemplate::parse("*", "*(g1, g2)", &a).unwrap(),
            LinkerTemplate::parse("-", "-(g1, g2)", &a).unwrap(),
        ]),
    };
    Genome::new(a, 5, 2, linking).unwrap()
}

fn config() -> EngineConfig {
    EngineConfig {
        population: 60,
        generations: 25,
        success: Some(70.0),
        ..EngineConfig::default()
    }
}

fn run_in_pool(threads: usize, noisy: bool, linking: u8) -> Vec<GenerationRecord> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        Engine::builder(genome(linking), Cubic { noisy }, config(), 11)
            .build()
            .unwrap()
            .collect()
    })
}

#[test]
fn same_seed_gives_identical_records_on_1_and_4_threads() {
    for (noisy, linking) in [(false, 0), (true, 1)] {
        let one = run_in_pool(1, noisy, linking);
        let four = run_in_pool(4, noisy, linking);
        assert_eq!(one.len(), 25);
        assert_eq!(one, four, "noisy={noisy}");
        if !noisy {
            let best: Vec<f64> = one.iter().map(|r| r.best).collect();
            assert!(
                best.windows(2).all(|w| w[1] >= w[0]),
                "elitism keeps the best"
            );
        }
    }
    let other_seed: Vec<GenerationRecord> =
        Engine::builder(genome(0), Cubic { noisy: false }, config(), 12)
            .build()
            .unwrap()
            .collect();
    assert_ne!(other_seed, run_in_pool(2, false, 0), "the seed matters");
}

#[test]
fn a_run_resumes_from_any_generation_boundary() {
    let mut engine = Engine::builder(genome(1), Cubic { noisy: false }, config(), 5)
        .build()
        .unwrap();
    let mut records = Vec::new();
    let mut saved = None;
    while let Some(r) = engine.step() {
        if r.generation == 9 {
            saved = Some(engine.population().to_vec());
        }
        records.push(r);
    }
    let mut fresh = Engine::builder(genome(1), Cubic { noisy: false }, config(), 5)
        .build()
        .unwrap();
    assert_eq!(
        fresh.breed(),
        fresh.population(),
        "nothing to breed before evaluation"
    );
    fresh.step();
    let bred = fresh.breed();
    fresh.step();
    assert_eq!(
        fresh.population(),
        &bred[..],
        "breed() shows what the next step evaluates"
    );
    let resumed: Vec<GenerationRecord> =
        Engine::builder(genome(1), Cubic { noisy: false }, config(), 5)
            .resume_from(9, saved.unwrap())
            .build()
            .unwrap()
            .collect();
    assert_eq!(resumed.len(), 16);
    for (a, b) in resumed.iter().zip(&records[9..]) {
        assert_eq!(a.best_chromosome, b.best_chromosome);
        assert_eq!((a.best, a.mean, a.median), (b.best, b.mean, b.median));
        assert_eq!(a.evaluations, b.evaluations);
    }
}

#[test]
fn the_cache_changes_what_is_computed_not_the_results() {
    let cached: Vec<GenerationRecord> =
        Engine::builder(genome(0), Cubic { noisy: false }, config(), 3)
            .build()
            .unwrap()
            .collect();
    let plain_config = EngineConfig {
        cache: false,
        ..config()
    };
    let plain: Vec<GenerationRecord> =
        Engine::builder(genome(0), Cubic { noisy: false }, plain_config, 3)
            .build()
            .unwrap()
            .collect();
    for (a, b) in cached.iter().zip(&plain) {
        assert_eq!(
            (a.best, a.mean, &a.best_chromosome),
            (b.best, b.mean, &b.best_chromosome)
        );
        assert_eq!(a.evaluations, b.evaluations);
    }
    let last = cached.last().unwrap();
    assert_eq!(
        last.evaluations,
        60 * 25,
        "the study's count: population × generations"
    );
    assert_eq!(plain.last().unwrap().computed, 60 * 25);
    assert!(
        last.computed < last.evaluations,
        "clones are not re-evaluated: {}",
        last.computed
    );
}

#[test]
fn mutation_effect_scores_every_mutant_once() {
    let cfg = EngineConfig {
        mutation_effect: true,
        ..config()
    };
    let records: Vec<GenerationRecord> = Engine::builder(genome(1), Cubic { noisy: false }, cfg, 8)
        .build()
        .unwrap()
        .collect();
    assert!(
        records[0].mutation_effect.is_none(),
        "generation 0 has no mutation"
    );
    let total: usize = records[1..]
        .iter()
        .map(|r| r.mutation_effect.unwrap().count())
        .sum();
    // 2 mutations per chromosome on 59 non-elite individuals: almost all are changed
    assert!(total > 24 * 59 * 8 / 10, "{total}");
    let e = records[5].mutation_effect.unwrap();
    assert!(e.negative > e.positive, "most mutations hurt: {e:?}");
    assert!(e.mean_effect() < 0.0);
    // the protocol's extra scorings are not evaluations
    assert_eq!(records.last().unwrap().evaluations, 60 * 25);
}

#[test]
fn linker_usage_is_recorded_and_target_stops_the_run() {
    let cfg = EngineConfig {
        target: Some(20.0),
        ..config()
    };
    let records: Vec<GenerationRecord> = Engine::builder(genome(1), Cubic { noisy: false }, cfg, 1)
        .build()
        .unwrap()
        .collect();
    assert!(records.len() < 25, "stopped at the target");
    assert!(records.last().unwrap().best >= 20.0);
    let usage = &records[0].linker_usage;
    assert_eq!(usage.len(), 3);
    assert_eq!(usage.iter().sum::<usize>(), 60);
    for r in &records {
        assert!(r.linker_usage_successful.iter().sum::<usize>() == r.successes);
    }
}

#[test]
fn bad_parameters_are_refused_with_their_key() {
    let bad = |cfg: EngineConfig| {
        Engine::builder(genome(0), Cubic { noisy: false }, cfg, 0)
            .build()
            .err()
            .unwrap()
            .to_string()
    };
    assert!(
        bad(EngineConfig {
            population: 1,
            ..config()
        })
        .contains("population")
    );
    assert!(
        bad(EngineConfig {
            elitism: 60,
            ..config()
        })
        .contains("elitism")
    );
    let rates = Rates {
        is: 1.5,
        ..Rates::default()
    };
    assert!(bad(EngineConfig { rates, ..config() }).contains("rates.is"));
}
