//! Every numeric key has a range: the values that crashed gepbot (a panic, an allocation of
//! exabytes) or were accepted without a word are refused with one line naming the key, `check`
//! refuses what `evolve` refuses with the same line, and every numeric key of representative
//! configs × {0, 10^-9, -1, 10^30} gets either ok or one line naming it, never a crash.

mod common;

use std::process::Output;

use common::*;
use gepbot::config::Config;
use gepbot::experiment::is_grid_world;

/// The few generations, runs and steps an `evolve` of these tests runs (set as keys, so that
/// `check` is given the very same config).
const SMALL: [&str; 3] = [
    "evolution.generations=1",
    "runs=1",
    "evolution.population=8",
];

/// `gepbot <command> --config? C --set ...` with the small budget and `sets` after it.
fn run(command: &str, config: &str, sets: &[&str], out: &str) -> Output {
    let mut args = vec![command];
    if command == "evolve" {
        args.extend(["--config", config, "--quiet", "--force", "--out", out]);
    } else {
        args.push(config);
    }
    let c = Config::load(&root().join(config)).ok();
    let grid = c
        .and_then(|c| c.world.name)
        .is_some_and(|n| is_grid_world(&n));
    let steps = if grid {
        "grid.steps=20"
    } else {
        "task.steps=50"
    };
    for s in SMALL.iter().chain([&steps]).chain(sets) {
        args.extend(["--set", s]);
    }
    gepbot_within(&args, 120)
}

/// The outcome's one line of error (None when it succeeded); fails the test on a crash, a
/// signal or more than one line.
fn one_line(o: &Output, what: &str) -> Option<String> {
    let e = text(&o.stderr);
    match o.status.code() {
        Some(0) => None,
        Some(2) => {
            assert_eq!(e.trim_end().lines().count(), 1, "{what}: {e}");
            assert!(!e.contains("panicked"), "{what}: {e}");
            Some(e.trim_end().to_string())
        }
        code => panic!("{what}: exit {code:?} (a panic is 101, an abort 134, None a signal): {e}"),
    }
}

/// `set` refused by `check` and by `evolve` of `config` with one and the same line naming
/// `key` (and containing `says`).
fn refused(config: &str, sets: &[&str], key: &str, says: &str) {
    let dir = scratch(&format!("ranges-{}", key.replace('.', "-")));
    let out = dir.join("never.mcap");
    let what = format!("{config} {sets:?}");
    let check = one_line(&run("check", config, sets, ""), &what);
    let evolve = one_line(&run("evolve", config, sets, out.to_str().unwrap()), &what);
    let line = check.unwrap_or_else(|| panic!("{what}: check says ok"));
    assert!(line.contains(&format!("key `{key}")), "{what}: {line}");
    assert!(line.contains(says), "{what}: {line}");
    assert_eq!(
        evolve.as_deref(),
        Some(line.as_str()),
        "{what}: evolve and check differ"
    );
    assert!(!out.exists(), "{what}: no run file");
}

#[test]
fn a_cell_of_zero_is_refused_not_a_panic() {
    // exit 101 before: index out of bounds in continuous/scoring.rs
    refused(
        "configs/forage.toml",
        &["task.coordinates=\"cells\"", "task.cell=0"],
        "task.cell",
        "give a value in (0, 1000]",
    );
}

#[test]
fn tiny_sides_and_steps_are_refused_before_any_allocation() {
    // exit 134 before (an allocation of 0.45 to 1.5 EB); `check` said ok
    let cells = "task.coordinates=\"cells\"";
    refused(
        "configs/forage.toml",
        &[cells, "task.cell=1e-9"],
        "task.cell",
        "1e-9 m cells make 2.3e20 cells over the 15 × 15 m world",
    );
    refused(
        "configs/forage.toml",
        &[cells, "robot.dt=1e-9"],
        "robot.dt",
        "give a value in [0.0001, 1]",
    );
    refused(
        "configs/forage.toml",
        &[cells, "control.speed=1e-9"],
        "control.speed",
        "give a value in [0.001, 100]",
    );
    refused(
        "configs/wall-cont-mg.toml",
        &["task.resolution=1e-9"],
        "task.resolution",
        "more than the 2^26 (64 MiB) an episode may mark",
    );
    // the default cell, half a step at top speed, is blamed on the key that makes it small
    refused(
        "configs/forage.toml",
        &[cells, "robot.dt=0.0001"],
        "robot.dt",
        "makes the default task.cell",
    );
}

#[test]
fn negative_cell_battery_and_drain_are_refused() {
    // `check` said ok to each
    for (key, range) in [
        ("task.cell", "(0, 1000]"),
        ("task.battery", "(0, 1000000]"),
        ("task.drain", "[0, 1000000]"),
    ] {
        refused(
            "configs/forage.toml",
            &[&format!("{key}=-1")],
            key,
            "-1 is out of range for a ",
        );
        let o = run("check", "configs/forage.toml", &[&format!("{key}=-1")], "");
        let e = one_line(&o, key).unwrap();
        assert!(e.contains(&format!("give a value in {range}")), "{e}");
    }
}

#[test]
fn a_robot_has_exactly_eight_sensors() {
    // 9 or 1000 were cut to 8 without a word; 7 named no key
    let dir = scratch("ranges-sensors");
    let base = std::fs::read_to_string(root().join("configs/khepera-sampled.toml")).unwrap();
    let at = base.find("[[robot.sensors]]").unwrap();
    let one = "[[robot.sensors]]\nangle = 10.0\nkind = \"sampled\"\n\n";
    let next = at + base[at + 1..].find("[[robot.sensors]]").unwrap() + 1;
    for (n, text) in [
        (9, format!("{}{one}{}", &base[..at], &base[at..])),
        (
            1000,
            format!("{}{}{}", &base[..at], one.repeat(992), &base[at..]),
        ),
        (7, format!("{}{}", &base[..at], &base[next..])),
    ] {
        // the sample table read where it is
        let table = root().join("configs/samples/example-wall.sample");
        let text = text.replace(
            "\"samples/example-wall.sample\"",
            &format!("{:?}", table.to_str().unwrap()),
        );
        let path = dir.join(format!("sensors-{n}.toml"));
        std::fs::write(&path, text).unwrap();
        let config = path.to_str().unwrap().to_string();
        let out = dir.join("never.mcap");
        let check = one_line(&run("check", &config, &[], ""), &config);
        let evolve = one_line(&run("evolve", &config, &[], out.to_str().unwrap()), &config);
        let line = check.unwrap_or_else(|| panic!("{n} sensors: check says ok"));
        assert!(line.contains("key `robot.sensors`"), "{line}");
        assert!(
            line.contains(&format!("{n} sensors given; a robot has exactly 8")),
            "{line}"
        );
        assert_eq!(evolve.as_deref(), Some(line.as_str()));
    }
}

#[test]
fn partners_are_refused_on_a_homogeneous_team() {
    // "best", the default, was accepted on a homogeneous team (only "random" was refused)
    for partners in ["best", "random"] {
        refused(
            "configs/team-forage.toml",
            &[&format!("team.partners=\"{partners}\"")],
            "team.partners",
            "set team.control = \"coevolved\" or drop partners",
        );
    }
}

#[test]
fn check_refuses_what_evolve_refuses_with_the_same_line() {
    for (config, sets, key) in [
        (
            "configs/smoke.toml",
            &["algorithm.head=0"][..],
            "algorithm.head",
        ),
        ("configs/smoke.toml", &["seed=-1"][..], "seed"),
        (
            "configs/oa-ug.toml",
            &["robot.radius=11"][..],
            "robot.radius",
        ),
        (
            "configs/oa-ug.toml",
            &["noise.trials=0"][..],
            "noise.trials",
        ),
        (
            "configs/oa-ug.toml",
            &["task.stagnation.seconds=0"][..],
            "task.stagnation.seconds",
        ),
        (
            "configs/oa-gp.toml",
            &["gp.init_depth=[2, 60]"][..],
            "gp.init_depth[1]",
        ),
        (
            "configs/team-forage.toml",
            &["team.size=65"][..],
            "team.size",
        ),
        (
            "configs/smoke.toml",
            &["evolution.elitism=8"][..],
            "evolution.elitism",
        ),
    ] {
        refused(config, sets, key, "");
    }
}

/// The representative configs of the fuzz test (with the keys that make them so).
const FUZZED: [(&str, &[&str]); 8] = [
    ("configs/forage.toml", &[]),
    (
        "configs/forage.toml",
        &["physics=\"dynamic\"", "task.coordinates=\"cells\""],
    ),
    ("configs/wall-cont-mg.toml", &[]),
    ("configs/oa-ug.toml", &[]),
    ("configs/wall-grid-mg.toml", &[]),
    ("configs/team-forage.toml", &[]),
    ("configs/khepera-sampled.toml", &[]),
    ("configs/oa-gp.toml", &[]),
];

/// The values every numeric key is tried with.
const VALUES: [&str; 4] = ["0", "1e-9", "-1", "1e30"];

/// One `--set` per numeric key of `v` (the config as recorded, every default included) with
/// its value replaced by `value`: a key in a list of tables (`robot.sensors`) sets the whole
/// list with that field replaced in every element; a list of numbers, every number. Each with
/// the key its error must name.
fn sets_of(v: &toml::Value, key: &str, value: &toml::Value, out: &mut Vec<(String, String)>) {
    let join = |k: &str| {
        if key.is_empty() {
            k.to_string()
        } else {
            format!("{key}.{k}")
        }
    };
    match v {
        toml::Value::Integer(_) | toml::Value::Float(_) => {
            out.push((key.to_string(), format!("{key}={value}")));
        }
        toml::Value::Table(t) => t.iter().for_each(|(k, v)| sets_of(v, &join(k), value, out)),
        toml::Value::Array(a) => match a.first() {
            Some(toml::Value::Table(first)) => {
                for (field, x) in first {
                    if x.is_integer() || x.is_float() {
                        let list: Vec<toml::Value> = a
                            .iter()
                            .map(|e| {
                                let mut e = e.clone();
                                if let Some(t) = e.as_table_mut() {
                                    t.insert(field.clone(), value.clone());
                                }
                                e
                            })
                            .collect();
                        out.push((
                            key.to_string(),
                            format!("{key}={}", toml::Value::Array(list)),
                        ));
                    }
                }
            }
            Some(x) if x.is_integer() || x.is_float() => {
                let list = toml::Value::Array(vec![value.clone(); a.len()]);
                out.push((key.to_string(), format!("{key}={list}")));
            }
            _ => {}
        },
        _ => {}
    }
}

/// Every numeric key of the representative configs × {0, 10^-9, -1, 10^30} through `check`:
/// ok, or exit 2 with one line naming the key; never a panic, an abort or a signal. A sample
/// of them through `evolve` with a small budget: the same verdict, the same line.
#[test]
fn every_numeric_key_at_odd_values_is_ok_or_one_line_naming_it() {
    let mut cases = Vec::new();
    for (config, base) in FUZZED {
        let base: Vec<String> = base.iter().map(|s| s.to_string()).collect();
        let recorded = Config::load_with(&root().join(config), &base).unwrap();
        let v = toml::Value::try_from(&recorded).unwrap();
        for value in VALUES {
            let x: toml::Value =
                toml::from_str::<toml::Table>(&format!("v = {value}")).unwrap()["v"].clone();
            let mut sets = Vec::new();
            sets_of(&v, "", &x, &mut sets);
            for (key, set) in sets {
                cases.push((config, base.clone(), key, set));
            }
        }
    }
    assert!(cases.len() > 800, "{} cases", cases.len());
    // two at a time: check takes milliseconds
    let verdicts: Vec<Option<String>> = std::thread::scope(|s| {
        let halves: Vec<_> = cases
            .chunks(cases.len().div_ceil(2))
            .map(|part| {
                s.spawn(move || {
                    part.iter()
                        .map(|(config, base, key, set)| {
                            let mut sets: Vec<&str> = base.iter().map(String::as_str).collect();
                            sets.push(set);
                            let what = format!("check {config} --set {set}");
                            let line = one_line(&run("check", config, &sets, ""), &what);
                            if let Some(l) = &line {
                                assert!(l.contains(key.as_str()), "{what}: {l}");
                            }
                            line
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        halves.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    let accepted = verdicts.iter().filter(|v| v.is_none()).count();
    assert!(
        accepted > 0 && accepted < cases.len(),
        "{accepted} accepted"
    );
    // a sample through evolve, accepted and refused alike: every 47th case
    let dir = scratch("ranges-fuzz");
    let out = dir.join("x.mcap");
    for ((config, base, _, set), verdict) in cases.iter().zip(&verdicts).step_by(47) {
        let mut sets: Vec<&str> = base.iter().map(String::as_str).collect();
        sets.push(set);
        let what = format!("evolve {config} --set {set}");
        let o = run("evolve", config, &sets, out.to_str().unwrap());
        assert_eq!(
            &one_line(&o, &what),
            verdict,
            "{what}: evolve and check differ"
        );
    }
}
