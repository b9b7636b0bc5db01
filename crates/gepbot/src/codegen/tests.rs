//! Hostile text in a run file stays inside the comments of every language's export.

use std::path::Path;

use gep_core::{Chromosome, LinkerPrograms, Phenotype, Prng, SeedableRng};

use super::escape::needs_escape;
use super::*;
use crate::config::Config;
use crate::experiment::Experiment;
use crate::resolve::resolve;

/// Text that ends a comment in every language it knows of, then says INJECTED.
const HOSTILE: &str = "x */ /* \nINJECTED();\r\nINJECTED()\r INJECTED()\u{2028}INJECTED()\u{85}INJECTED() \u{202e}INJECTED\u{2066} -*- coding: utf-7 -*- +AAo-INJECTED() ??/\\";

/// A provenance whose every text is hostile.
fn hostile() -> Provenance {
    Provenance {
        source: format!("runs/{HOSTILE}.mcap run 0 generation 3"),
        seed: 7,
        fitness: 12.5,
        expression: HOSTILE.to_string(),
    }
}

/// The experiment of `configs/<name>.toml`.
fn experiment(name: &str) -> Experiment {
    let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    let text = std::fs::read_to_string(configs.join(format!("{name}.toml"))).unwrap();
    resolve(&Config::parse(&text).unwrap(), &configs).unwrap()
}

/// A random controller of `exp`.
fn controller(exp: &Experiment, seed: u64) -> Phenotype {
    let mut rng = Prng::seed_from_u64(seed);
    let c = Chromosome::random_with(&exp.genome, exp.engine.init, &mut rng);
    Phenotype::express(&exp.genome, &LinkerPrograms::new(&exp.genome), &c)
}

/// Fails unless every line of `code` holding attacker text is a comment, nothing in it could
/// end a comment early, and the code after the comments is what a harmless header gives.
fn assert_contained(code: &str, clean: &str, lang: Lang) {
    let marker = lang.emitter().comment_marker();
    for (i, line) in code.lines().enumerate() {
        let text = line.strip_prefix(marker);
        if line.contains("INJECTED") {
            assert!(text.is_some(), "{lang:?} line {i} is code: {line}");
        }
        if let Some(text) = text {
            if lang == Lang::C {
                // a line splice would join the next line to the comment
                let end = text.trim_end_matches(' ');
                assert!(!end.ends_with('\\') && !end.ends_with("??/"), "{line}");
                assert!(!text.contains("*/"), "{line}");
            }
            assert!(lang != Lang::Python || !text.contains("coding:"), "{line}");
        }
    }
    let odd: Vec<char> = code
        .chars()
        .filter(|&c| c != '\n' && needs_escape(c))
        .collect();
    assert!(odd.is_empty(), "{lang:?}: {odd:?} verbatim");
    let header_lines = 3;
    let body = |s: &str| s.lines().skip(header_lines).collect::<Vec<_>>().join("\n");
    assert_eq!(body(code), body(clean), "{lang:?}: the code changed");
}

#[test]
fn languages_parse_by_name_only() {
    for l in Lang::ALL {
        assert_eq!(l.name().parse::<Lang>(), Ok(l));
    }
    let e = "java".parse::<Lang>().unwrap_err().to_string();
    assert_eq!(
        e,
        "unknown language `java` (expected one of rust, c, python)"
    );
    assert!("Rust".parse::<Lang>().is_err());
}

#[test]
fn the_header_is_three_comment_lines_whatever_the_run_file_says() {
    for lang in Lang::ALL {
        let h = header(lang.emitter(), &hostile());
        assert_eq!(h.lines().count(), 3, "{lang:?}: {h}");
        assert!(h.ends_with('\n'));
        let clean = header(
            lang.emitter(),
            &Provenance {
                source: "runs/x.mcap".into(),
                expression: "F".into(),
                ..hostile()
            },
        );
        assert_contained(&h, &clean, lang);
    }
}

#[test]
fn the_header_escapes_what_would_end_its_comments() {
    let h = header(Lang::Rust.emitter(), &hostile());
    assert!(h.contains("x */ /* \\nINJECTED();\\r\\nINJECTED()\\r INJECTED()\\u{2028}"));
    let h = header(Lang::C.emitter(), &hostile());
    assert!(h.contains("x *\\/ /* \\nINJECTED();\\r\\n"), "{h}");
    assert!(h.ends_with("+AAo-INJECTED() ??/\\x5c\n"), "{h}");
    let h = header(Lang::Python.emitter(), &hostile());
    assert!(
        h.contains("\\u2028INJECTED()\\x85INJECTED() \\u202eINJECTED\\u2066 -*- coding\\x3a utf-7")
    );
}

#[test]
fn hostile_run_files_export_only_comments_of_their_text() {
    for (config, seed) in [
        ("wall-grid-mg", 1),
        ("le-rg-cont-rg", 2),
        ("multi-out-dd", 3),
        ("forage-oa", 4),
    ] {
        let exp = experiment(config);
        let p = controller(&exp, seed);
        for lang in Lang::ALL {
            for main in [false, true] {
                let code = export(&exp.task, &p, lang, &hostile(), main).unwrap();
                let clean = Provenance {
                    source: "runs/x.mcap".into(),
                    expression: "F".into(),
                    ..hostile()
                };
                let clean = export(&exp.task, &p, lang, &clean, main).unwrap();
                assert_contained(&code, &clean, lang);
            }
        }
    }
}
