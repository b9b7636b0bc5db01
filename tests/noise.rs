//! Noise, the reality gap and robots as data (issue 28), end to end: noisy runs are a pure
//! function of config and seed, replay to their recorded fitness, the caches change nothing,
//! bad noise values are refused naming the key, and the study's reality-gap section is written.

mod common;

use common::*;

/// A noisy obstacle-avoidance config of the smoke size.
const NOISY: &[&str] = &[
    "--set",
    "noise.sensor_relative=0.1",
    "--set",
    "noise.sensor_gaussian=0.02",
    "--set",
    "noise.wheel_relative=0.1",
    "--set",
    "noise.trials=3",
    "--runs",
    "2",
    "--generations",
    "6",
    "--population",
    "30",
];

#[test]
fn a_noisy_run_gives_the_same_bytes_on_1_and_2_threads_and_replays_to_its_fitness() {
    let dir = scratch("noise-threads");
    let run = |name: &str, threads: &str| {
        let out = dir.join(name);
        let mut extra = NOISY.to_vec();
        extra.extend(["--threads", threads]);
        evolve_fixed_clock("configs/gap-oa-mg.toml", &out, &extra)
    };
    let one = std::fs::read(run("t1.mcap", "1")).unwrap();
    let two = run("t2.mcap", "2");
    assert_eq!(
        one,
        std::fs::read(&two).unwrap(),
        "same bytes on 1 and 2 threads"
    );
    // the replay re-runs the recorded best under its generation's noise: the same fitness
    let o = gepbot(&["replay", two.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["trials"].as_array().map(Vec::len), Some(3), "{r}");
}

#[test]
fn noisy_fitness_with_the_caches_equals_fitness_without() {
    let dir = scratch("noise-cache");
    let run = |name: &str, cache: &str| {
        let out = dir.join(name);
        let mut extra = NOISY.to_vec();
        extra.extend(["--set", cache]);
        message_json(&evolve_fixed_clock(
            "configs/wall-cont-mg.toml",
            &out,
            &extra,
        ))
    };
    let cached = run("cached.mcap", "evolution.cache=true");
    let plain = run("plain.mcap", "evolution.cache=false");
    for topic in ["/run0/evolution", "/run1/evolution"] {
        let fitness = |m: &std::collections::BTreeMap<String, Vec<String>>| -> Vec<(f64, f64)> {
            m[topic]
                .iter()
                .map(|j| {
                    let v: serde_json::Value = serde_json::from_str(j).unwrap();
                    (v["best"].as_f64().unwrap(), v["mean"].as_f64().unwrap())
                })
                .collect()
        };
        assert_eq!(fitness(&cached), fitness(&plain), "{topic}");
    }
    let noisy_means = fitness_spread(&cached["/run0/evolution"]);
    assert!(noisy_means, "noise changes the fitness between generations");
}

/// Whether the best fitness is not always a whole number (a mean over noisy trials).
fn fitness_spread(records: &[String]) -> bool {
    records.iter().any(|j| {
        let v: serde_json::Value = serde_json::from_str(j).unwrap();
        v["best"].as_f64().unwrap().fract() != 0.0
    })
}

#[test]
fn check_refuses_bad_noise_values_naming_the_key() {
    for (set, key) in [
        ("noise.sensor_gaussian=-0.1", "noise.sensor_gaussian"),
        ("noise.wheel_relative=-1.0", "noise.wheel_relative"),
        ("noise.trials=0", "noise.trials"),
        ("noise.trials=4", "noise.trials"),
        ("noise.loud=1", "noise"),
    ] {
        let o = gepbot(&["check", "configs/gap-oa-mg.toml", "--set", set]);
        assert!(!o.status.success(), "{set}");
        let e = text(&o.stderr);
        assert_eq!(e.trim().lines().count(), 1, "one line: {e}");
        assert!(e.contains(key), "{set}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    let o = gepbot(&[
        "check",
        "configs/wall-grid-mg.toml",
        "--set",
        "noise.trials=1",
    ]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("noise"), "{}", text(&o.stderr));
}

#[test]
fn the_robot_presets_and_their_arenas_evolve_and_replay() {
    let dir = scratch("presets");
    for c in [
        "configs/epuck-oa.toml",
        "configs/khepera-wall.toml",
        "configs/khepera-sampled.toml",
    ] {
        let o = gepbot(&["check", c]);
        assert!(o.status.success(), "{c}: {}", text(&o.stderr));
        let out = evolve_config(
            &dir,
            "p.mcap",
            c,
            &["--runs", "1", "--generations", "3", "--force"],
        );
        let o = gepbot(&["replay", out.to_str().unwrap()]);
        assert!(o.status.success(), "{c}: {}", text(&o.stderr));
    }
    // a speed beyond the preset's top speed is refused
    let o = gepbot(&[
        "check",
        "configs/epuck-oa.toml",
        "--set",
        "control.speed=2.0",
    ]);
    assert!(
        text(&o.stderr).contains("control.speed"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn the_study_writes_the_reality_gap_section() {
    let report = quick_study("reality-gap-study", "reality-gap");
    assert!(
        report.contains("reality-gap: beyond the study"),
        "marked as beyond the study"
    );
    for pair in [
        "`gap-oa-mg` (evolved without noise)",
        "`wall-cont-ug-wall2` (evolved without noise)",
    ] {
        assert!(report.contains(pair), "{pair}");
    }
    assert!(report.contains("| evolved with noise | 2 |"), "{report}");
    assert!(report.contains("dynamic + noise"));
}

#[test]
fn replay_and_generalize_take_noise_and_physics_options() {
    let dir = scratch("noise-options");
    let run = evolve_config(
        &dir,
        "clean.mcap",
        "configs/gap-oa-mg.toml",
        &["--runs", "2", "--generations", "3", "--population", "20"],
    );
    let file = run.to_str().unwrap();
    let o = gepbot(&[
        "replay",
        file,
        "--json",
        "--noise",
        "sensor_relative=0.2,trials=4",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["trials"].as_array().map(Vec::len), Some(4), "{r}");
    assert_eq!(
        r["checked"], false,
        "another noise is not the recorded fitness"
    );
    let o = gepbot(&["replay", file, "--json", "--noise", "none"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for bad in ["loud=1", "sensor_relative=-1", "trials"] {
        let o = gepbot(&["replay", file, "--noise", bad]);
        assert!(!o.status.success(), "{bad}");
        let e = text(&o.stderr);
        assert!(
            e.contains("--noise") && e.trim().lines().count() == 1,
            "{bad}: {e}"
        );
    }
    let json = |extra: &[&str]| {
        let mut args = vec!["generalize", file, "--world", "test1", "--json"];
        args.extend_from_slice(extra);
        let o = gepbot(&args);
        assert!(o.status.success(), "{extra:?}: {}", text(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["final_population"]["test_mean"].as_f64().unwrap()
    };
    let clean = json(&[]);
    let noisy = json(&["--noise", "sensor_relative=0.3,wheel_relative=0.3,trials=2"]);
    let dynamic = json(&["--dynamic", "--noise", "sensor_relative=0.3,trials=2"]);
    assert!(
        clean != noisy && noisy != dynamic,
        "{clean} {noisy} {dynamic}"
    );
}
