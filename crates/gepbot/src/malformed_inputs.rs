//! Property tests (proptest, bounded cases in `cargo test`) of gepbot's parsers: random and
//! mutated configs, run files and chromosomes never panic and never hang; they parse or get
//! an error.

use std::path::Path;

use gep_core::Chromosome;
use proptest::prelude::*;

use crate::config::Config;
use crate::resolve::resolve;
use gep_runfile::{ConfigMessage, RunFile, RunWriter, Sink, Time};

const CONFIGS: [&str; 4] = [
    include_str!("../../../configs/smoke.toml"),
    include_str!("../../../configs/oa-ug.toml"),
    include_str!("../../../configs/forage-oa.toml"),
    include_str!("../../../configs/le-rg-cont-rg.toml"),
];

/// `text` with the bytes at `edits` replaced (a position taken modulo the length).
fn mutate(text: &[u8], edits: &[(usize, u8)]) -> Vec<u8> {
    let mut b = text.to_vec();
    for &(i, v) in edits {
        if !b.is_empty() {
            let n = b.len();
            b[i % n] = v;
        }
    }
    b
}

/// A small but complete run file: the smoke config, two runs of three generations.
fn run_file() -> &'static [u8] {
    static FILE: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    FILE.get_or_init(make_run_file)
}

fn make_run_file() -> Vec<u8> {
    let config = Config::parse(CONFIGS[0]).unwrap();
    let exp = resolve(&config, Path::new("../../configs")).unwrap();
    let path = std::env::temp_dir().join(format!("gepbot-malformed-{}.mcap", std::process::id()));
    let header = ConfigMessage {
        timestamp: Time::default(),
        config: config.to_toml(),
        name: "malformed".into(),
        version: "0".into(),
        seeds: vec![(0, 1), (1, 2)],
        started_unix: 0,
    };
    let mut w = RunWriter::create(&path, &header).unwrap();
    for (k, seed) in [(0, 1), (1, 2)] {
        let mut engine = gep_core::Engine::builder(
            exp.genome.clone(),
            exp.task.clone(),
            gep_core::EngineConfig {
                generations: 3,
                ..exp.engine.clone()
            },
            seed,
        )
        .build()
        .unwrap();
        while let Some(r) = engine.step() {
            w.generation(k, seed, &r).unwrap();
        }
    }
    w.finish(0, false).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn any_text_is_a_config_or_an_error(text in "\\PC{0,400}") {
        let _ = Config::parse(&text);
    }

    #[test]
    fn mutated_configs_resolve_or_fail_cleanly(
        which in 0..CONFIGS.len(),
        edits in prop::collection::vec((any::<usize>(), 0x20u8..0x7f), 1..8),
    ) {
        let text = String::from_utf8_lossy(&mutate(CONFIGS[which].as_bytes(), &edits)).into_owned();
        if let Ok(c) = Config::parse(&text) {
            let _ = resolve(&c, Path::new("../../configs"));
        }
    }

    #[test]
    fn any_chromosome_text_parses_or_fails_cleanly(text in "[A-Za-z0-9|:@ ?.+*-]{0,80}") {
        let c = Config::parse(CONFIGS[0]).unwrap();
        let exp = resolve(&c, Path::new("../../configs")).unwrap();
        if let Ok(ch) = Chromosome::parse(&text, &exp.genome, Vec::new()) {
            prop_assert!(ch.validate(&exp.genome).is_ok());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn cut_or_corrupted_run_files_read_or_fail_cleanly(
        cut in 0.0f64..1.0,
        edits in prop::collection::vec((any::<usize>(), any::<u8>()), 0..6),
    ) {
        let whole = run_file();
        let n = (whole.len() as f64 * cut) as usize;
        let bytes = mutate(&whole[..n.max(1)], &edits);
        if let Ok(f) = RunFile::from_bytes(&bytes) {
            // what reads back is never more than was written
            prop_assert!(f.runs.iter().all(|r| r.generations.len() <= 3));
        }
    }
}
