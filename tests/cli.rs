//! End-to-end tests of the `gepbot` binary: evolve → the run file reads back → replay
//! reproduces the recorded fitness → thread count changes nothing; bad input gets a
//! one-line error and exit code 2; SIGINT and SIGTERM keep every finished generation.

use std::path::Path;
use std::process::Command;

use gep_runfile::scene::{FrameTransform, SceneUpdate};
use gep_runfile::topics::{self, RunTopic, SceneTopic, run_prefix};

mod common;
use common::*;

#[test]
fn evolve_writes_a_readable_run_file() {
    let dir = scratch("evolve");
    let file = evolve_smoke(&dir, "smoke.mcap", &[]);
    assert_eq!(message_json(&file)[topics::CONFIG].len(), 1);
    let f = read_run(&file);
    for run in 0..2 {
        let r = f.run(run).unwrap();
        let evo = &r.generations;
        assert_eq!(evo.len(), 8, "8 generations");
        let gens: Vec<usize> = evo.iter().map(|g| g.generation).collect();
        assert_eq!(gens, (0..8).collect::<Vec<_>>());
        assert_eq!(evo[7].evaluations, 40 * 8);
        assert!(evo[1].mutation_effect.is_some());
        assert_eq!(evo[0].linker_usage.len(), 3);
        assert_eq!(r.best.len(), 8);
        assert_eq!(r.population.as_ref().unwrap().chromosomes.len(), 40);
        let summary = r.summary.as_ref().unwrap();
        assert_eq!(summary.tests[0].0, "room3");
        let prefix = run_prefix(run);
        assert!(!records::<SceneUpdate>(&file, &SceneTopic::Robot.of(&prefix)).is_empty());
        assert!(!records::<FrameTransform>(&file, &SceneTopic::Transform.of(&prefix)).is_empty());
    }
    // the summary section, metadata and the config attachment are there for other tools:
    // read with the official mcap crate, which is what those tools use
    let buf = std::fs::read(&file).unwrap();
    let s = mcap::Summary::read(&buf).unwrap().unwrap();
    assert_eq!(s.metadata_indexes.len(), 2);
    assert_eq!(s.attachment_indexes.len(), 1);
    let a = mcap::read::attachment(&buf, &s.attachment_indexes[0]).unwrap();
    assert!(String::from_utf8_lossy(&a.data).contains("linker-evolution"));
}

/// Checks `value` against a JSON schema's `required` lists, recursively.
fn check_required(schema: &serde_json::Value, value: &serde_json::Value, path: &str) {
    if let Some(req) = schema.get("required").and_then(|r| r.as_array()) {
        for k in req {
            let k = k.as_str().unwrap();
            assert!(value.get(k).is_some(), "{path}: missing required field {k}");
        }
    }
    if let (Some(props), Some(obj)) = (
        schema.get("properties").and_then(|p| p.as_object()),
        value.as_object(),
    ) {
        for (k, v) in obj {
            if let Some(s) = props.get(k) {
                check_required(s, v, &format!("{path}.{k}"));
            }
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), value.as_array()) {
        for (i, v) in arr.iter().enumerate() {
            check_required(items, v, &format!("{path}[{i}]"));
        }
    }
}

#[test]
fn foxglove_messages_carry_every_required_field() {
    let dir = scratch("foxglove");
    let file = evolve_smoke(&dir, "smoke.mcap", &["--runs", "1"]);
    let buf = std::fs::read(&file).unwrap();
    // the official mcap crate's reader, and each message checked against the JSON schema
    // its channel records: what Foxglove and other MCAP tools see
    let mut checked = 0;
    for m in mcap::MessageStream::new(&buf).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(m.channel.message_encoding, "json");
        if schema.name.starts_with("foxglove.") {
            let s: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            check_required(&s, &v, &schema.name);
            checked += 1;
        }
    }
    assert!(checked > 10, "{checked}");
}

#[test]
fn replay_reproduces_the_recorded_fitness() {
    let dir = scratch("replay");
    let file = evolve_smoke(&dir, "smoke.mcap", &[]);
    let f = file.to_str().unwrap();
    for run in ["0", "1"] {
        let o = gepbot(&["replay", f, "--run", run, "--json"]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(j["fitness"], j["recorded_fitness"]);
        assert_eq!(j["world"], "room2");
        assert_eq!(j["checked"], true);
        assert!(j["steps"].as_u64().unwrap() > 0);
    }
    let svg = dir.join("path.svg");
    let o = gepbot(&[
        "replay",
        f,
        "--generation",
        "3",
        "--world",
        "room5",
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("in room5"));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let scene = dir.join("scene.mcap");
    let o = gepbot(&["replay", f, "--mcap", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("first start:"),
        "grid replays draw the room"
    );
    assert!(!records::<SceneUpdate>(&scene, &SceneTopic::Robot.of("/replay")).is_empty());
}

#[test]
fn thread_count_changes_no_result() {
    let dir = scratch("threads");
    let t1 = evolve_smoke(&dir, "t1.mcap", &["--threads", "1"]);
    let one = message_json(&t1);
    let two = message_json(&evolve_smoke(&dir, "t2.mcap", &["--threads", "2"]));
    for topic in [
        RunTopic::Evolution.of(0),
        RunTopic::Evolution.of(1),
        RunTopic::Best.of(0),
        RunTopic::Population.of(1),
        RunTopic::Summary.of(1),
    ] {
        assert_eq!(one[&topic], two[&topic], "{topic}");
    }
    let other = read_run(&evolve_smoke(&dir, "s2.mcap", &["--seed", "8"]));
    assert_ne!(
        read_run(&t1).run(0).unwrap().best,
        other.run(0).unwrap().best
    );
}

#[test]
fn with_a_fixed_clock_the_run_file_is_the_same_bytes_on_any_thread_count() {
    let dir = scratch("bytes");
    let run = |name: &str, threads: &str| {
        let out = dir.join(name);
        let f = evolve_fixed_clock("configs/smoke.toml", &out, &["--threads", threads]);
        std::fs::read(f).unwrap()
    };
    let one = run("t1.mcap", "1");
    // a second later: the recorded clock must come from SOURCE_DATE_EPOCH, not the wall
    std::thread::sleep(std::time::Duration::from_millis(1100));
    assert_eq!(one, run("t2.mcap", "2"));
}

#[test]
fn shards_split_the_runs() {
    let dir = scratch("shards");
    let a = evolve_smoke(&dir, "a.mcap", &["--runs", "3", "--shard", "0/2"]);
    let b = evolve_smoke(&dir, "b.mcap", &["--runs", "3", "--shard", "1/2"]);
    let all = message_json(&evolve_smoke(&dir, "all.mcap", &["--runs", "3"]));
    // the runs with a generation recorded
    let evolved = |f: &Path| -> Vec<usize> {
        read_run(f)
            .runs
            .iter()
            .filter(|r| !r.generations.is_empty())
            .map(|r| r.run)
            .collect()
    };
    assert_eq!(evolved(&a), [0, 2]);
    assert_eq!(evolved(&b), [1]);
    let evolution = RunTopic::Evolution;
    assert_eq!(message_json(&a)[&evolution.of(2)], all[&evolution.of(2)]);
    assert_eq!(message_json(&b)[&evolution.of(1)], all[&evolution.of(1)]);
}

/// Runs gepbot on a config text and returns its one-line error.
fn config_error(dir: &Path, name: &str, config: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, config).unwrap();
    let o = gepbot(&[
        "evolve",
        "--config",
        path.to_str().unwrap(),
        "--quiet",
        "--out",
        dir.join("x.mcap").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{name}: {}", text(&o.stderr));
    let err = text(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.contains(name), "names the file: {err}");
    assert!(!err.contains("panicked"));
    err
}

const GOOD: &str = "[world]\nname = \"room2\"\n[algorithm]\nkind = \"unigenic\"\nhead = 8\n";

#[test]
fn bad_configs_get_a_one_line_error_naming_the_key() {
    let dir = scratch("bad-config");
    let e = config_error(&dir, "malformed.toml", "[world\nname = 1");
    assert!(e.contains("line 1"), "{e}");
    let e = config_error(&dir, "unknown.toml", &format!("{GOOD}colour = \"red\"\n"));
    assert!(e.contains("colour"), "{e}");
    let e = config_error(&dir, "head.toml", &GOOD.replace("head = 8", "head = 0"));
    assert!(e.contains("algorithm.head"), "{e}");
    let e = config_error(
        &dir,
        "rate.toml",
        &format!("{GOOD}[evolution.rates]\nis = 1.5\n"),
    );
    assert!(e.contains("evolution.rates.is"), "{e}");
    let e = config_error(&dir, "world.toml", &GOOD.replace("room2", "atlantis"));
    assert!(e.contains("atlantis") && e.contains("room1"), "{e}");
    let e = config_error(
        &dir,
        "rg.toml",
        &GOOD.replace("kind = \"unigenic\"", "kind = \"regulated\"\ngenes = 2"),
    );
    assert!(
        e.contains("algorithm.genes") && e.contains("3 genes"),
        "{e}"
    );
    let e = config_error(
        &dir,
        "terminal.toml",
        &format!("{GOOD}[terminals]\nenergy = true\n"),
    );
    assert!(e.contains("`terminals`"), "{e}");
    let e = config_error(
        &dir,
        "linker.toml",
        &GOOD.replace(
            "kind = \"unigenic\"",
            "kind = \"multigenic\"\nlinker = \"If(XX, g1, g2)\"",
        ),
    );
    assert!(e.contains("XX"), "{e}");
    let e = config_error(
        &dir,
        "pop.toml",
        &format!("{GOOD}[evolution]\npopulation = 1\n"),
    );
    assert!(e.contains("evolution.population"), "{e}");
    let e = config_error(
        &dir,
        "forage.toml",
        "[world]\nname = \"forage\"\n[algorithm]\nkind = \"unigenic\"\nhead = 8\n",
    );
    assert!(e.contains("terminals.energy"), "{e}");
    let wall = "[world]\nname = \"wall2\"\n[algorithm]\nkind = \"unigenic\"\nhead = 4\n\
                [task]\nkind = \"wall-following\"\nresolution = 0.0\n";
    let e = config_error(&dir, "resolution.toml", wall);
    assert!(e.contains("task.resolution"), "{e}");
    let e = config_error(
        &dir,
        "stagnation.toml",
        "[world]\nname = \"test2\"\n[algorithm]\nkind = \"unigenic\"\nhead = 4\n\
         [task]\nkind = \"obstacle-avoidance\"\nstagnation = \"sometimes\"\n",
    );
    assert!(e.contains("stagnation") && e.contains("none"), "{e}");
    let e = config_error(
        &dir,
        "init.toml",
        &format!("{GOOD}[evolution]\ninit = \"random\"\n"),
    );
    assert!(e.contains("root-function-half"), "{e}");
    let o = gepbot(&["evolve", "--config", "no/such/file.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("no/such/file.toml"));
}

#[test]
fn bad_run_files_get_a_one_line_error() {
    let dir = scratch("bad-mcap");
    let missing = dir.join("missing.mcap");
    let foreign = dir.join("foreign.mcap");
    std::fs::write(&foreign, b"just some text, not MCAP at all").unwrap();
    // an MCAP file that is not gepbot's, written by the official mcap crate
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(dir.join("other.mcap")).unwrap(),
    ))
    .unwrap();
    w.finish().unwrap();
    drop(w);
    for (f, want) in [
        (&missing, "cannot read"),
        (&foreign, "not an MCAP file"),
        (&dir.join("other.mcap"), "not a gepbot run file"),
    ] {
        let o = gepbot(&["replay", f.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", f.display());
        let e = text(&o.stderr);
        assert!(
            e.contains(want) && e.contains(f.file_name().unwrap().to_str().unwrap()),
            "{e}"
        );
        assert_eq!(e.trim_end().lines().count(), 1);
    }
    // a truncated file (a killed run) still replays what it holds
    let file = evolve_smoke(&dir, "smoke.mcap", &[]);
    let bytes = std::fs::read(&file).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let o = gepbot(&["replay", cut.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("ends early"));
    let o = gepbot(&["replay", file.to_str().unwrap(), "--run", "9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--run 9"));
}

#[test]
fn sigint_and_sigterm_finish_the_generation_and_close_the_file() {
    let dir = scratch("interrupt");
    for (signal, code) in [("-INT", 130), ("-TERM", 143)] {
        let out = dir.join(format!("long{signal}.mcap"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_gepbot"))
            .args([
                "evolve",
                "--config",
                "configs/smoke.toml",
                "--quiet",
                "--generations",
                "1000000",
                "--population",
                "400",
                "--set",
                "runs=4",
                "--threads",
                "2",
                "--out",
            ])
            .arg(&out)
            .current_dir(root())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let killed = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "{signal}");
        assert!(
            !out.exists(),
            "the target appears only when the run is complete"
        );
        // read_run: the file is closed, not cut short
        let f = read_run(&dir.join(format!("long{signal}.partial.mcap")));
        // with 2 threads runs 0 and 1 are computed side by side: both are closed
        for run in 0..2 {
            let r = f.run(run).unwrap();
            let n = r.generations.len();
            assert!(n >= 1, "run {run}");
            assert_eq!(r.best.len(), n, "every finished generation is complete");
            assert!(r.summary.as_ref().unwrap().interrupted, "run {run}");
        }
        assert!(
            f.runs.iter().all(|r| r.run < 2 || r.generations.is_empty()),
            "no run starts after the signal"
        );
    }
}

#[test]
fn worlds_are_listed_and_drawn() {
    let o = gepbot(&["worlds", "--json"]);
    assert!(o.status.success());
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<&str> = j
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["name"].as_str().unwrap())
        .collect();
    for n in [
        "room1", "room5", "train1", "test1", "train2", "test2", "wall2", "wall5", "forage",
    ] {
        assert!(names.contains(&n), "{n}");
    }
    let room3 = j
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["name"] == "room3")
        .unwrap();
    assert_eq!(room3["wall_adjacent_cells"], 68);
    let dir = scratch("show");
    let svg = dir.join("test1.svg");
    let o = gepbot(&["show", "test1", "--svg", svg.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<rect"));
    let o = gepbot(&["show", "narnia"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn every_shipped_config_checks() {
    let mut configs: Vec<String> = std::fs::read_dir(root().join("configs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| format!("configs/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    configs.sort();
    assert!(
        configs.len() >= 30,
        "one config per experiment: {configs:?}"
    );
    let mut args = vec!["check"];
    args.extend(configs.iter().map(String::as_str));
    let o = gepbot(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        text(&o.stdout)
            .lines()
            .filter(|l| l.starts_with("ok "))
            .count(),
        configs.len()
    );
    for id in [
        "oa-ug",
        "adapt-similar",
        "adapt-complex",
        "sensor-vel-sensor",
        "multi-out-dd",
        "wall-grid-ug",
        "wall-grid-mg",
        "wall-cont-ug",
        "forage-ug",
        "forage-oa",
        "forage-energy",
        "forage-cascaded",
        "le-grid",
        "rg-grid",
        "mutation-effect-rg",
        "le-rg-cont-mgl",
        "forage",
        "smoke",
    ] {
        assert!(configs.contains(&format!("configs/{id}.toml")), "{id}");
    }
}

#[test]
fn report_merges_compares_and_plots() {
    let dir = scratch("report");
    let a0 = evolve_smoke(&dir, "a0.mcap", &["--runs", "4", "--shard", "0/2"]);
    let a1 = evolve_smoke(&dir, "a1.mcap", &["--runs", "4", "--shard", "1/2"]);
    let b = dir.join("b.mcap");
    let o = gepbot(&[
        "evolve",
        "--config",
        "configs/smoke.toml",
        "--quiet",
        "--runs",
        "3",
        "--head",
        "4",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let plots = dir.join("plots");
    let o = gepbot(&[
        "report",
        a0.to_str().unwrap(),
        a1.to_str().unwrap(),
        "--compare",
        b.to_str().unwrap(),
        "--plots",
        plots.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let a = &j["experiments"][0];
    assert_eq!(a["runs"], 4, "the shards merge");
    for key in [
        "success_rate",
        "success_predicate",
        "mean_evaluations_to_success",
        "run_average_best",
        "linker_usage_successful",
        "mutation_effect",
        "orf_lengths",
        "generalization",
        "curves",
    ] {
        assert!(a.get(key).is_some(), "{key}");
    }
    assert_eq!(a["curves"]["best"].as_array().unwrap().len(), 8);
    assert_eq!(a["curves"]["success_rate"].as_array().unwrap().len(), 8);
    assert_eq!(a["linker_usage_successful"].as_object().unwrap().len(), 3);
    let shares = &a["mutation_effect"];
    let total = shares["positive"].as_f64().unwrap()
        + shares["neutral"].as_f64().unwrap()
        + shares["negative"].as_f64().unwrap();
    assert!((total - 1.0).abs() < 1e-9);
    assert!(
        a["generalization"]["room3"]["test"]
            .as_array()
            .unwrap()
            .len()
            == 4
    );
    assert_eq!(j["experiments"][1]["runs"], 3);
    let mw = &j["comparison"]["mann_whitney"];
    for key in ["u", "z", "p_two_sided", "p_greater", "p_less"] {
        assert!(mw[key].is_number(), "{key}: {mw}");
    }
    assert_eq!(
        j["comparison"]["p_per_generation"]
            .as_array()
            .unwrap()
            .len(),
        8
    );
    for name in [
        "success.svg",
        "best.svg",
        "population-mean.svg",
        "pvalue.svg",
        "mutation-effect.svg",
    ] {
        let svg = std::fs::read_to_string(plots.join(name)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{name}"
        );
        assert!(
            svg.contains("generation") || name == "mutation-effect.svg",
            "{name} has axis labels"
        );
    }
    // Markdown embeds the charts; a duplicate seed is an error
    let again = [
        "report",
        a0.to_str().unwrap(),
        "--markdown",
        "--plots",
        plots.to_str().unwrap(),
    ];
    let o = gepbot(&again);
    assert_eq!(o.status.code(), Some(2), "charts are not replaced silently");
    assert!(text(&o.stderr).contains("--force"), "{}", text(&o.stderr));
    let o = gepbot(&[&again[..], &["--force"]].concat());
    assert!(text(&o.stdout).contains("![best]("));
    let o = gepbot(&["report", a0.to_str().unwrap(), a0.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("seed"), "{}", text(&o.stderr));
    let o = gepbot(&["report", a0.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a different experiment must go to --compare"
    );
    // a head sweep: each file its own experiment, ordered by head
    let o = gepbot(&[
        "report",
        "--by-head",
        a0.to_str().unwrap(),
        b.to_str().unwrap(),
        "--json",
        "--plots",
        plots.to_str().unwrap(),
        "--force",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let heads: Vec<u64> = s["by_head"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["head"].as_u64().unwrap())
        .collect();
    assert_eq!(heads, vec![4, 6]);
    assert!(plots.join("success-by-head.svg").exists());
    // generalization of a whole final population
    let o = gepbot(&[
        "generalize",
        a0.to_str().unwrap(),
        "--world",
        "room4",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let g: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(g["final_population"]["count"], 80);
    assert_eq!(g["test_world"], "room4");
}

#[test]
fn worlds_and_rooms_can_come_from_files() {
    let dir = scratch("world-files");
    std::fs::write(
        dir.join("arena.toml"),
        "name = \"arena\"\nwidth = 8.0\nheight = 6.0\n[[obstacles]]\nkind = \"box\"\nx = 3.0\ny = 2.0\nw = 1.0\nh = 1.0\n\
         [[obstacles]]\nkind = \"disc\"\nx = 6.0\ny = 4.0\nr = 0.5\n[[starts]]\nx = 1.0\ny = 1.0\ntheta = 0.0\n",
    )
    .unwrap();
    std::fs::write(dir.join("room.toml"), TINY_ROOM).unwrap();
    let cont = "[world]\nfile = \"arena.toml\"\n[algorithm]\nkind = \"unigenic\"\nhead = 4\n[evolution]\npopulation = 10\ngenerations = 3\n";
    let grid = cont.replace("arena.toml", "room.toml");
    std::fs::write(dir.join("cont.toml"), cont).unwrap();
    std::fs::write(dir.join("grid.toml"), grid).unwrap();
    for (cfg, world, success) in [
        ("cont.toml", "arena", 1000.0),
        ("grid.toml", "tiny", 2.0 * 12.0),
    ] {
        let out = dir.join(format!("{cfg}.mcap"));
        let o = gepbot(&[
            "evolve",
            "--config",
            dir.join(cfg).to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{cfg}: {}", text(&o.stderr));
        assert_eq!(read_run(&out).run(0).unwrap().generations.len(), 3);
        // replay finds the world file from another folder
        let o = gepbot(&["replay", out.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{cfg}: {}", text(&o.stderr));
        let o = gepbot(&["check", dir.join(cfg).to_str().unwrap()]);
        let line = text(&o.stdout);
        assert!(
            line.contains(&format!("in {world}"))
                && line.contains(&format!("success at {success}")),
            "{line}"
        );
    }
    std::fs::write(
        dir.join("bad-world.toml"),
        "name = \"arena\"\nwidth = 8.0\nheight = 6.0\nstarts = []\n",
    )
    .unwrap();
    let e = config_error(
        &dir,
        "bad.toml",
        "[world]\nfile = \"bad-world.toml\"\n[algorithm]\nkind = \"unigenic\"\nhead = 4\n",
    );
    assert!(e.contains("start pose"), "{e}");
    std::fs::write(
        dir.join("blocked-world.toml"),
        "name = \"blocked\"\nwidth = 8.0\nheight = 6.0\n[[obstacles]]\nkind = \"disc\"\nx = 1.0\ny = 1.0\nr = 0.5\n[[starts]]\nx = 1.2\ny = 1.0\ntheta = 0.0\n",
    )
    .unwrap();
    let e = config_error(
        &dir,
        "blocked.toml",
        "[world]\nfile = \"blocked-world.toml\"\n[algorithm]\nkind = \"unigenic\"\nhead = 4\n",
    );
    assert!(e.contains("start pose 1") && e.contains("obstacle"), "{e}");
}

#[test]
fn dynamic_physics_evolves_and_replays_identically() {
    let dir = scratch("dynamic");
    let cfg = std::fs::read_to_string(root().join("configs/reference.toml"))
        .unwrap()
        .replace("physics = \"kinematic\"", "physics = \"dynamic\"")
        .replace("population = 50", "population = 8")
        .replace("generations = 100", "generations = 2")
        .replace("steps = 1000 ", "steps = 200 ");
    std::fs::write(dir.join("dyn.toml"), cfg).unwrap();
    let out = dir.join("dyn.mcap");
    let o = gepbot(&[
        "evolve",
        "--config",
        dir.join("dyn.toml").to_str().unwrap(),
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = gepbot(&["replay", out.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["checked"], true);
    assert_eq!(
        j["fitness"], j["recorded_fitness"],
        "rapier2d is deterministic on one machine"
    );
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one() {
    let dir = scratch("resume");
    let short = evolve_smoke(&dir, "short.mcap", &["--generations", "4"]);
    let resumed = dir.join("resumed.mcap");
    let o = gepbot(&[
        "evolve",
        "--config",
        "configs/smoke.toml",
        "--quiet",
        "--generations",
        "8",
        "--resume",
        short.to_str().unwrap(),
        "--out",
        resumed.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // message by message, byte for byte: the generations a resumed run continues are copied
    // verbatim (only the config message's clock differs)
    let whole_path = evolve_smoke(&dir, "whole.mcap", &[]);
    let runs_only = |p: &Path| {
        let mut m = message_json(p);
        m.remove(topics::CONFIG);
        m
    };
    assert_eq!(runs_only(&resumed), runs_only(&whole_path));
    let whole = read_run(&whole_path);
    let resumed = read_run(&resumed);
    let (w0, r0) = (whole.run(0).unwrap(), resumed.run(0).unwrap());
    assert!(!w0.generations.is_empty() && !w0.best.is_empty());
    assert_eq!(r0.generations, w0.generations, "run 0 evolution");
    let (w1, r1) = (whole.run(1).unwrap(), resumed.run(1).unwrap());
    assert!(w1.population.is_some() && w1.summary.is_some());
    assert_eq!(r1.summary, w1.summary, "run 1 summary");
    // another experiment cannot be resumed
    let o = gepbot(&[
        "evolve",
        "--config",
        "configs/smoke.toml",
        "--quiet",
        "--head",
        "5",
        "--resume",
        short.to_str().unwrap(),
        "--out",
        dir.join("x.mcap").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("`algorithm.head` differs: the file records"),
        "{}",
        text(&o.stderr)
    );
}

fn sample(extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "sample",
        "--config",
        "configs/wall-grid-mg.toml",
        "--count",
        "4000",
        "--json",
    ];
    args.extend_from_slice(extra);
    let o = gepbot(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// `sample` says which gene drives random programs: the IF linker splits the 256 sensor masks
/// on F, half to each gene, in every chromosome; a regulator never drives the move itself, and
/// the `truth` reading routes more random regulators than the `action` one.
#[test]
fn sample_shows_which_gene_drives_random_programs() {
    let mg = sample(&[]);
    assert_eq!(mg["gene_use"]["shares"], serde_json::json!([0.5, 0.5]));
    assert_eq!(mg["gene_use"]["single_gene"], 0.0);
    let rg = |reading: &str| {
        let mut args = vec![
            "sample",
            "--config",
            "configs/rg-grid.toml",
            "--count",
            "4000",
        ];
        args.extend(["--json", "--set", reading]);
        let o = gepbot(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["gene_use"].clone()
    };
    let (action, truth) = (rg("grid.regulator=action"), rg("grid.regulator=truth"));
    for g in [&action, &truth] {
        assert_eq!(g["shares"][0], 0.0, "the regulator drives no move: {g}");
        let sum: f64 = (0..3).map(|k| g["shares"][k].as_f64().unwrap()).sum();
        assert!((sum - 1.0).abs() < 1e-9, "{g}");
    }
    let single = |g: &serde_json::Value| g["single_gene"].as_f64().unwrap();
    assert!(single(&truth) < single(&action), "{truth} {action}");
    // continuous worlds have no finite set of sensor masks
    let o = gepbot(&[
        "sample",
        "--config",
        "configs/wall-cont-mg.toml",
        "--count",
        "20",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.get("gene_use").is_none(), "{v}");
}

#[test]
fn sample_measures_how_often_chance_solves_room1_under_each_reading() {
    // the study's robot with a heading, as configured: about 9% of random mgGEP chromosomes
    // follow room 1's walls; Lazarus & Hu's compass robot: none
    let heading = sample(&[]);
    assert_eq!(heading["success"], 600.0);
    let share = heading["share"].as_f64().unwrap();
    assert!(share > 0.04 && share < 0.2, "{share}");
    let compass = sample(&[
        "--set",
        "grid.heading=compass",
        "--set",
        "evolution.init=uniform",
    ]);
    assert_eq!(compass["solved"], 0);
    assert_eq!(compass["init"], "uniform");
    // a bad setting names the key
    let o = gepbot(&[
        "sample",
        "-c",
        "configs/wall-grid-mg.toml",
        "--set",
        "grid.heading",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("key=value"), "{}", text(&o.stderr));
    let o = gepbot(&[
        "sample",
        "-c",
        "configs/wall-grid-mg.toml",
        "--set",
        "grid.heading=sideways",
    ]);
    assert!(
        text(&o.stderr).contains("wall-grid-mg.toml") && text(&o.stderr).contains("sideways"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn set_overrides_are_recorded_and_report_can_stop_at_a_generation() {
    let dir = scratch("set");
    let file = evolve_smoke(&dir, "set.mcap", &["--set", "evolution.population=12"]);
    let f = read_run(&file);
    assert_eq!(f.run(0).unwrap().generations[0].evaluations, 12);
    assert!(f.config.config.contains("population = 12"));
    let o = gepbot(&[
        "report",
        file.to_str().unwrap(),
        "--generations",
        "3",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let e = &r["experiments"][0];
    assert_eq!(e["curves"]["success_rate"].as_array().unwrap().len(), 3);
    assert!(e["orf_lengths"].as_object().unwrap().is_empty());
}

#[test]
fn a_room_start_facing_a_wall_is_refused() {
    let dir = scratch("facing");
    std::fs::write(
        dir.join("room.toml"),
        "name = \"tiny\"\ngrid = \"\"\"\n#######\n#^....#\n#.....#\n#######\n\"\"\"\n",
    )
    .unwrap();
    let e = config_error(
        &dir,
        "grid.toml",
        "[world]\nfile = \"room.toml\"\n[algorithm]\nkind = \"unigenic\"\nhead = 4\n",
    );
    assert!(
        e.contains("row 2 column 2") && e.contains("faces a wall"),
        "{e}"
    );
}

/// The text a hostile config and run file carry: a line break, an ANSI colour, a reversal of
/// the text's direction and a NUL, each of which would reach the terminal raw.
const HOSTILE: &str = "\n\u{1b}[31m\u{202e}\u{0}";

/// [`HOSTILE`] as the terminal shows it.
const SHOWN: &str = r"\n\x1b[31m\u{202e}\x00";

/// Fails unless `out` (a command's stdout or stderr) holds no control character but line
/// ends, and no direction mark.
fn no_raw_control(what: &str, out: &[u8]) {
    let t = text(out);
    let raw: Vec<char> = t
        .chars()
        .filter(|&c| c != '\n' && gep_runfile::shell::needs_escape(c))
        .collect();
    assert!(raw.is_empty(), "{what}: raw {raw:?} in {t:?}");
}

/// A config's name, a world file's name and a run file's best expression holding control
/// characters: every command prints them escaped; the run file keeps them as they are.
#[test]
fn control_characters_from_files_never_reach_the_terminal_raw() {
    let dir = scratch("hostile-text");
    let toml = r"\n\u001B[31m\u202E\u0000";
    std::fs::write(
        dir.join("room.toml"),
        format!("name = \"room{toml}\"\ngrid = \"\"\"\n#######\n#S....#\n#.....#\n#....S#\n#######\n\"\"\"\n"),
    )
    .unwrap();
    let config = dir.join("grid.toml");
    std::fs::write(
        &config,
        format!("name = \"exp{toml}\"\nruns = 2\n[world]\nfile = \"room.toml\"\n[algorithm]\nkind = \"unigenic\"\nhead = 4\n[evolution]\npopulation = 10\ngenerations = 3\n"),
    )
    .unwrap();
    let c = config.to_str().unwrap();
    let mut seen: Vec<(String, std::process::Output)> = Vec::new();
    let o = gepbot(&["check", c]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains(&format!("exp{SHOWN} in room{SHOWN}")),
        "{}",
        text(&o.stdout)
    );
    seen.push(("check".into(), o));
    let run = dir.join("run.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args(["evolve", "--config", c, "--out", run.to_str().unwrap()])
        .env("GEPBOT_PROGRESS_SECS", "0")
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains(&format!("exp{SHOWN}: 2 run(s)")));
    seen.push(("evolve".into(), o));
    // the file keeps the text as it is
    let f = read_run(&run);
    assert_eq!(f.config.name, format!("exp{HOSTILE}"));
    // the best expressions rewritten with the hostile text
    let evil = dir.join("evil.mcap");
    {
        let mut w = gep_runfile::RunWriter::create(&evil, &f.config).unwrap();
        let buf = std::fs::read(&run).unwrap();
        gep_runfile::each_message(&buf, |m| {
            if m.topic == topics::CONFIG {
                return Ok(());
            }
            let mut data = m.data.to_vec();
            if RunTopic::parse(m.topic).is_some_and(|(_, k)| k == RunTopic::Best) {
                let mut b: gep_runfile::BestMessage = serde_json::from_slice(&data)?;
                b.expression.push_str(HOSTILE);
                data = serde_json::to_vec(&b)?;
            }
            use gep_runfile::Sink;
            w.raw(m.topic, m.schema, m.log_time, data)
        })
        .unwrap();
        gep_runfile::Sink::flush(&mut w).unwrap();
        w.finish(0, false).unwrap();
    }
    let e = evil.to_str().unwrap();
    let fixed = dir.join("fixed.mcap");
    for args in [
        vec!["report", e],
        vec!["report", e, "--markdown"],
        vec!["report", e, "--compare", run.to_str().unwrap()],
        vec!["replay", e],
        vec!["generalize", e, "--world", "room2"],
        vec!["export", e, "--lang", "c"],
        vec!["export", e, "--lang", "python"],
        vec!["export", e, "--lang", "rust"],
        vec!["repair", e, "--out", fixed.to_str().unwrap()],
        vec!["sample", "--config", c, "--count", "5"],
    ] {
        let o = gepbot(&args);
        assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
        let out = text(&o.stdout);
        match args[0] {
            "report" => assert!(out.contains(&format!("exp{SHOWN}")), "{out}"),
            "replay" => {
                assert!(out.contains(&format!(" in room{SHOWN}\n")), "{out}");
                assert!(out.contains(&format!("{SHOWN}\nchromosome: ")), "{out}");
            }
            "generalize" => assert!(out.starts_with(&format!("room{SHOWN} → room2")), "{out}"),
            _ => {}
        }
        seen.push((args.join(" "), o));
    }
    // errors name a hostile file escaped too
    let o = gepbot(&["replay", e, "--run", "9"]);
    assert_eq!(o.status.code(), Some(2));
    seen.push(("replay --run 9".into(), o));
    for (what, o) in &seen {
        no_raw_control(&format!("{what} (stdout)"), &o.stdout);
        no_raw_control(&format!("{what} (stderr)"), &o.stderr);
    }
}
