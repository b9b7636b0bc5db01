//! The neuroevolution baseline (`algorithm.kind = "neural"`, docs/NEURAL.md) end to end: a
//! run is the same bytes on any thread count and resumes as the uninterrupted run, for
//! OpenAI-ES and CMA-ES; replay earns the recorded fitness; the exported network returns
//! what gepbot computes, in C, Rust and Python; bad input is one line naming its key.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;
use common::*;

/// A neural config in `world` under `control` (TOML lines, may be empty), written to `dir`.
fn config(dir: &Path, name: &str, world: &str, extra: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    let text = format!(
        "runs = 2\nseed = 3\n[world]\nname = \"{world}\"\n[algorithm]\nkind = \"neural\"\n[neural]\nhidden = 4\n{extra}\n[evolution]\npopulation = 10\ngenerations = 4\n"
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// A differential-drive obstacle-avoidance config (the `[neural]` keys `extra`).
fn dd(dir: &Path, name: &str, extra: &str) -> PathBuf {
    config(
        dir,
        name,
        "test2",
        &format!("{extra}\n[control]\nkind = \"differential-drive\"\n[robot]\nrange = 2.0"),
    )
}

/// The messages of a run file but its config, by topic.
fn runs_only(f: &Path) -> std::collections::BTreeMap<String, Vec<String>> {
    let mut m = message_json(f);
    m.remove(gep_runfile::topics::CONFIG);
    m
}

#[test]
fn neural_runs_are_the_same_bytes_on_any_thread_count_and_resume_identically() {
    let dir = scratch("neural-threads");
    // a grid room's generations score each move table once: the same bytes all the same
    for (name, cfg, set) in [
        (
            "openai",
            "configs/neural-oa.toml",
            "neural.optimiser=\"openai-es\"",
        ),
        (
            "cma",
            "configs/neural-oa.toml",
            "neural.optimiser=\"cma-es\"",
        ),
        (
            "grid",
            "configs/neural-grid.toml",
            "neural.optimiser=\"openai-es\"",
        ),
    ] {
        let run = |file: &str, extra: &[&str]| {
            let base = ["--runs", "2", "--population", "12", "--set", set];
            evolve_fixed_clock(cfg, &dir.join(file), &[&base[..], extra].concat())
        };
        let six = ["--generations", "6"];
        let one = run(
            &format!("{name}1.mcap"),
            &[&six[..], &["--threads", "1"]].concat(),
        );
        let two = run(
            &format!("{name}2.mcap"),
            &[&six[..], &["--threads", "2"]].concat(),
        );
        assert_eq!(
            std::fs::read(&one).unwrap(),
            std::fs::read(&two).unwrap(),
            "{name}: 1 and 2 threads"
        );
        // 3 generations, then resumed to 6: the records of the uninterrupted run
        let short = run(&format!("{name}s.mcap"), &["--generations", "3"]);
        let long = run(
            &format!("{name}l.mcap"),
            &[&six[..], &["--resume", short.to_str().unwrap()]].concat(),
        );
        assert!(!runs_only(&one).is_empty());
        assert_eq!(runs_only(&long), runs_only(&one), "{name}: resumed");
        // a run of 2 shards is the two runs of the whole
        let s0 = run(
            &format!("{name}0.mcap"),
            &[&six[..], &["--shard", "0/2"]].concat(),
        );
        let s1 = run(
            &format!("{name}x.mcap"),
            &[&six[..], &["--shard", "1/2"]].concat(),
        );
        let whole = runs_only(&one);
        for (k, s) in [(0, &s0), (1, &s1)] {
            let prefix = format!("/run{k}/");
            for (topic, msgs) in runs_only(s) {
                if topic.starts_with(&prefix) {
                    assert_eq!(Some(&msgs), whole.get(&topic), "{name}: shard {k} {topic}");
                }
            }
        }
    }
}

#[test]
fn a_network_replays_its_recorded_fitness_in_every_kind_of_world() {
    let dir = scratch("neural-replay");
    let worlds = [
        config(&dir, "oa", "test2", ""),
        dd(&dir, "dd", "optimiser = \"cma-es\""),
        config(&dir, "grid", "room3", ""),
        config(
            &dir,
            "forage",
            "forage",
            "[terminals]\nenergy = true\nconstants = []",
        ),
    ];
    for cfg in &worlds {
        let out = dir.join(cfg.file_stem().unwrap()).with_extension("mcap");
        let o = evolve_raw(cfg.to_str().unwrap(), &out, &[]);
        assert!(o.status.success(), "{}: {}", cfg.display(), text(&o.stderr));
        for run in ["0", "1"] {
            let o = gepbot(&["replay", out.to_str().unwrap(), "--run", run, "--json"]);
            assert!(o.status.success(), "{}", text(&o.stderr));
            let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            assert_eq!(j["checked"], true);
            assert_eq!(j["fitness"], j["recorded_fitness"], "{}", cfg.display());
            assert!(j["weights"].as_array().is_some_and(|w| !w.is_empty()));
        }
        let o = gepbot(&["report", out.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(j.to_string().contains("success"), "{j}");
    }
}

/// `generalize` of a network run tests each run's best network in the other world, as
/// `replay --world` scores it.
#[test]
fn generalize_tests_each_runs_best_network_in_the_other_world() {
    let dir = scratch("neural-generalize");
    for (cfg, world) in [
        (config(&dir, "grid", "room3", ""), "room4"),
        (config(&dir, "oa", "test2", ""), "test1"),
    ] {
        let out = dir.join(cfg.file_stem().unwrap()).with_extension("mcap");
        let o = evolve_raw(cfg.to_str().unwrap(), &out, &[]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let file = out.to_str().unwrap();
        let o = gepbot(&["generalize", file, "--world", world, "--json"]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let g: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(g["final_population"]["count"], 2, "{g}");
        assert!(g["controllers"].as_str().unwrap().contains("best network"));
        let (mut train, mut test) = (0.0, 0.0);
        for run in ["0", "1"] {
            let r = |extra: &[&str]| {
                let mut args = vec!["replay", file, "--run", run, "--json"];
                args.extend_from_slice(extra);
                let o = gepbot(&args);
                assert!(o.status.success(), "{}", text(&o.stderr));
                let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
                j["fitness"].as_f64().unwrap()
            };
            train += r(&[]) / 2.0;
            test += r(&["--world", world]) / 2.0;
        }
        assert_eq!(g["final_population"]["train_mean"].as_f64(), Some(train));
        assert_eq!(g["final_population"]["test_mean"].as_f64(), Some(test));
        let o = gepbot(&["generalize", file, "--world", world]);
        let said = text(&o.stdout);
        assert!(said.contains("2 best networks, one a run"), "{said}");
    }
}

/// Runs `program` with `input` on stdin; its stdout.
fn run_with(program: &mut Command, input: &str) -> String {
    let mut child = program
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    stdin.write_all(input.as_bytes()).unwrap();
    drop(stdin);
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success());
    text(&o.stdout)
}

#[test]
fn an_exported_network_returns_what_gepbot_computes() {
    let dir = scratch("neural-export");
    let cases = [
        config(&dir, "oa", "test2", ""),
        dd(&dir, "dd", ""),
        config(&dir, "grid", "room3", ""),
        config(
            &dir,
            "forage",
            "forage",
            "[terminals]\nenergy = true\nconstants = []",
        ),
    ];
    for cfg in &cases {
        let name = cfg.file_stem().unwrap().to_str().unwrap().to_string();
        let file = dir.join(format!("{name}.mcap"));
        let o = evolve_raw(cfg.to_str().unwrap(), &file, &[]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let vectors = dir.join(format!("{name}.vec"));
        let mut expected = String::new();
        let mut input = String::new();
        for lang in ["c", "rust", "python"] {
            let code = dir.join(format!("{name}-export.{lang}"));
            let mut args = vec![
                "export",
                file.to_str().unwrap(),
                "--lang",
                lang,
                "--main",
                "--out",
                code.to_str().unwrap(),
            ];
            let v = vectors.to_str().unwrap().to_string();
            if lang == "c" {
                args.extend(["--vectors", &v]);
            }
            let o = gepbot(&args);
            assert!(o.status.success(), "{}", text(&o.stderr));
            if lang == "c" {
                let vec_text = std::fs::read_to_string(&vectors).unwrap();
                let (i, out): (Vec<&str>, Vec<&str>) =
                    vec_text.lines().map(|l| l.split_once(';').unwrap()).unzip();
                expected = out.join("\n") + "\n";
                input = i.join("\n") + "\n";
            }
            let exe = dir.join(format!("{name}-{lang}"));
            let got = match lang {
                "c" => {
                    let src = dir.join(format!("{name}.c"));
                    std::fs::copy(&code, &src).unwrap();
                    let cc = Command::new("cc")
                        .args(["-std=c99", "-Wall", "-Werror", "-O1", "-o"])
                        .arg(&exe)
                        .arg(&src)
                        .arg("-lm")
                        .output()
                        .unwrap();
                    assert!(cc.status.success(), "{name}: {}", text(&cc.stderr));
                    run_with(&mut Command::new(&exe), &input)
                }
                "rust" => {
                    let rc = Command::new("rustc")
                        .args(["--edition", "2021", "-O", "-o"])
                        .arg(&exe)
                        .arg(&code)
                        .output()
                        .unwrap();
                    assert!(rc.status.success(), "{name}: {}", text(&rc.stderr));
                    run_with(&mut Command::new(&exe), &input)
                }
                _ => run_with(Command::new("python3").arg(&code), &input),
            };
            assert_eq!(got, expected, "{name} in {lang} differs from gepbot");
        }
        // the outputs vary: the vectors test the weights, not a constant
        let distinct: std::collections::BTreeSet<&str> = expected.lines().collect();
        assert!(distinct.len() > 1 || name == "grid", "{name}: {distinct:?}");
    }
}

#[test]
fn bad_neural_input_is_one_line_naming_its_key() {
    let dir = scratch("neural-bad");
    let out = dir.join("x.mcap");
    let cfg = "configs/neural-oa.toml";
    let cases: [(&[&str], &str); 10] = [
        (&["--set", "neural.hidden=0"], "key `neural.hidden`"),
        (&["--set", "neural.hidden=1000000"], "key `neural.hidden`"),
        (&["--set", "neural.step_size=nan"], "key `neural.step_size`"),
        (&["--set", "neural.sigma=inf"], "key `neural.sigma`"),
        (&["--set", "neural.sigma=0"], "key `neural.sigma`"),
        (
            &["--population", "51"],
            "--population 51: OpenAI-ES evaluates mirrored pairs",
        ),
        (&["--set", "algorithm.head=4"], "key `algorithm.head`"),
        (
            &[
                "--set",
                "neural.hidden=900",
                "--set",
                "neural.optimiser=\"cma-es\"",
            ],
            "key `neural.hidden`",
        ),
        (
            &["--set", "neural.optimiser=\"sgd\""],
            "key `neural.optimiser`",
        ),
        (&["--set", "neural.width=3"], "key `neural.width`"),
    ];
    for (flags, want) in cases {
        let o = evolve_raw(cfg, &out, flags);
        let err = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {err}");
        assert!(err.contains(want), "{flags:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{flags:?}: {err}");
    }
    // [neural] in a GEP experiment
    let o = evolve_raw("configs/oa-ug.toml", &out, &["--set", "neural.hidden=4"]);
    let err = text(&o.stderr);
    assert!(err.contains("key `neural`: [neural] is for"), "{err}");
    // the command that takes GEP chromosomes refuses a neural config in one line
    let o = gepbot(&["sample", "--config", cfg, "--count", "5"]);
    let err = text(&o.stderr);
    assert!(!o.status.success() && err.contains("neural"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    // a run file's networks under another topology: refused naming the key that differs
    let file = evolve_fixed_clock(
        cfg,
        &dir.join("r.mcap"),
        &["--runs", "1", "--generations", "2"],
    );
    let o = gepbot(&[
        "evolve",
        "--resume",
        file.to_str().unwrap(),
        "--set",
        "neural.hidden=5",
        "--generations",
        "3",
        "--out",
        dir.join("r2.mcap").to_str().unwrap(),
    ]);
    let err = text(&o.stderr);
    assert!(
        !o.status.success() && err.contains("`neural.hidden` differs"),
        "{err}"
    );
}

/// Evaluations until one candidate of `f` is below `target` (minimising; `budget + 1` if
/// none is within the budget), by `step`: a generation's candidates from `ask(g)`, `tell`
/// their fitness (higher is better).
fn to_target(
    f: fn(&[f64]) -> f64,
    target: f64,
    budget: usize,
    mut ask: impl FnMut(u64) -> Vec<Vec<f64>>,
    mut tell: impl FnMut(&[f64]),
) -> usize {
    let mut evals = 0;
    for g in 0.. {
        let xs = ask(g);
        let mut fit = Vec::with_capacity(xs.len());
        for x in &xs {
            let v = f(x);
            evals += 1;
            if v < target {
                return evals;
            }
            if evals > budget {
                return budget + 1;
            }
            fit.push(-v);
        }
        tell(&fit);
    }
    unreachable!()
}

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * std::f64::consts::PI * v).cos())
            .sum::<f64>()
}

fn function(name: &str) -> fn(&[f64]) -> f64 {
    match name {
        "sphere" => sphere,
        "rosenbrock" => rosenbrock,
        _ => rastrigin,
    }
}

/// The cases of tests/neural/crosscheck.py (kept equal to its CMA_CASES and ES_CASES).
const CMA_CASES: [(&str, usize, f64, f64, usize, f64, usize); 4] = [
    ("sphere", 10, 1.0, 0.5, 10, 1e-8, 20000),
    ("sphere", 50, 1.0, 0.5, 16, 1e-8, 60000),
    ("rosenbrock", 10, 0.0, 0.5, 10, 1e-8, 40000),
    ("rastrigin", 10, 2.0, 2.0, 200, 1e-8, 100000),
];
/// OpenAI-ES's case: function, dimension, x0, σ, step size, samples, target, budget.
type EsCase = (&'static str, usize, f64, f64, f64, usize, f64, usize);
const ES_CASES: [EsCase; 4] = [
    ("sphere", 10, 1.0, 0.02, 0.01, 20, 1e-2, 40000),
    ("sphere", 50, 1.0, 0.02, 0.01, 20, 5e-2, 80000),
    ("rosenbrock", 10, 0.0, 0.02, 0.01, 20, 1.0, 200000),
    ("rastrigin", 10, 0.3, 0.02, 0.01, 20, 0.5, 40000),
];

/// The (upper) median of the seeds' evaluations to the target, as crosscheck.py takes it.
fn median3(mut v: Vec<usize>) -> usize {
    v.sort_unstable();
    v[v.len() / 2]
}

/// Our CMA-ES against pycma and our OpenAI-ES against evorobotpy2's update in numpy, same
/// settings, on the sphere (10 and 50 dimensions), Rosenbrock and Rastrigin (10): the median
/// evaluations to the target over 3 seeds (CMA-ES on Rastrigin: 8) agree within a factor of
/// 2 each way (the draws
/// differ, so the counts do). Runs the references with python3 when it has numpy and cma,
/// else in a virtualenv of its own under `target/` (pip installs them once).
#[test]
fn the_optimisers_match_their_references_on_functions_with_known_optima() {
    use gepbot::neural::cma_es::CmaEs;
    use gepbot::neural::openai_es::OpenAiEs;
    const FACTOR: f64 = 2.0;
    let python = python_with_cma();
    let o = Command::new(&python)
        .arg(root().join("tests/neural/crosscheck.py"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let reference: std::collections::BTreeMap<String, usize> = text(&o.stdout)
        .lines()
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (format!("{} {} {}", w[0], w[1], w[2]), w[3].parse().unwrap())
        })
        .collect();
    let mut ours = Vec::new();
    for (name, n, x0, sigma, lambda, target, budget) in CMA_CASES {
        // Rastrigin is multimodal: some runs stall in a local minimum, so more seeds
        let seeds = if name == "rastrigin" { 8 } else { 3 };
        let evals = (1..=seeds)
            .map(|seed| {
                let es = std::cell::RefCell::new(CmaEs::new(vec![x0; n], sigma, lambda));
                to_target(
                    function(name),
                    target,
                    budget,
                    |g| es.borrow_mut().ask(seed, g),
                    |f| es.borrow_mut().tell(f),
                )
            })
            .collect();
        ours.push((format!("cma {name} {n}"), median3(evals), budget));
    }
    for (name, n, x0, sigma, step, batch, target, budget) in ES_CASES {
        let evals = (1..=3u64)
            .map(|seed| {
                let es =
                    std::cell::RefCell::new(OpenAiEs::new(vec![x0; n], sigma, step, false, batch));
                to_target(
                    function(name),
                    target,
                    budget,
                    |g| es.borrow_mut().ask(seed, g),
                    |f| es.borrow_mut().tell(f),
                )
            })
            .collect();
        ours.push((format!("es {name} {n}"), median3(evals), budget));
    }
    let mut report = String::new();
    for (case, got, budget) in &ours {
        let want = reference[case];
        report += &format!("{case}: ours {got}, reference {want}\n");
        let ratio = *got as f64 / want as f64;
        assert!(
            *got <= *budget && want <= *budget && (1.0 / FACTOR..=FACTOR).contains(&ratio),
            "{case}: {got} evaluations to the target against the reference's {want}\n{report}"
        );
    }
    println!("{report}");
}

/// `gepbot study --only neural` at a tiny scale: the network arms run beside the GEP arms
/// they are compared with, and the report sets them side by side.
#[test]
fn the_study_sets_the_network_arms_beside_the_gep_arms() {
    let report = quick_study("neural-study", "neural");
    for row in [
        "neural-oa",
        "neural-forage",
        "neural-wall-wall2",
        "neural-grid-room2",
        "oa-ug-h4",
        "wall-grid-mg-room5",
    ] {
        assert!(
            report.contains(row),
            "{row} missing from the report:\n{report}"
        );
    }
    assert!(report.contains("network"), "{report}");
    // where the networks win, said in one paragraph over every comparison of a network arm
    let wins = report
        .split("### Where the networks win\n\n")
        .nth(1)
        .and_then(|s| s.split("\n\n").next())
        .unwrap_or_else(|| panic!("no verdict on the networks:\n{report}"));
    assert!(wins.contains("of 20 comparisons"), "{wins}");
    // sizes (a network's weights, GEP's nodes) and the time per run this study measured
    let row = |set: &str| {
        let line = report
            .lines()
            .filter(|l| l.starts_with(&format!("| `{set}` | ")))
            .find(|l| l.contains(" | weights | ") || l.contains(" | nodes | "))
            .unwrap_or_else(|| panic!("no size row of {set}:\n{report}"));
        line.split(" | ").map(str::to_string).collect::<Vec<_>>()
    };
    let net = row("neural-oa");
    // 8 readings, 10 hidden units, 8 actions: (8 + 1) × 10 + (10 + 1) × 8 weights
    assert_eq!(net[2], "weights");
    assert!(net[3].starts_with("178.0 "), "{net:?}");
    let gep = row("oa-ug-h4");
    assert_eq!(gep[2], "nodes");
    for r in [&net, &gep] {
        let seconds: f64 = r[4].trim_end_matches(" |").parse().unwrap();
        assert!(seconds > 0.0, "{r:?}");
    }
}

/// A Python interpreter with numpy and cma: python3 if it has them, else the one of a
/// virtualenv under `target/py-crosscheck`, made (and numpy and cma installed) on first use.
fn python_with_cma() -> PathBuf {
    let has = |python: &Path| {
        Command::new(python)
            .args(["-c", "import numpy, cma"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if has(Path::new("python3")) {
        return PathBuf::from("python3");
    }
    let venv = root().join("target/py-crosscheck");
    let python = venv.join("bin/python");
    if !has(&python) {
        let made = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .is_ok_and(|s| s.success());
        assert!(made, "python3 -m venv {}: failed", venv.display());
        let installed = Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
            ])
            .args(["numpy", "cma"])
            .status()
            .is_ok_and(|s| s.success());
        assert!(
            installed && has(&python),
            "the cross-check needs numpy and cma: pip install numpy cma (in {}) failed",
            venv.display()
        );
    }
    python
}
