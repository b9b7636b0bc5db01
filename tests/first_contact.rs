//! What a researcher meets first: progress lines in logs, tidy CSV tables, the Foxglove
//! layout, and one time line per run file.

use std::process::Command;

use gep_runfile::Time;
use gep_runfile::scene::FrameTransform;
use gep_runfile::topics::{SceneTopic, run_prefix};

mod common;
use common::*;

#[test]
fn progress_lines_appear_when_stderr_is_not_a_terminal() {
    let dir = scratch("progress");
    let out = dir.join("p.mcap");
    let o = Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args([
            "evolve",
            "--config",
            "configs/smoke.toml",
            "--population",
            "100",
            // one thread: the runs one after the other, so the last line is run 1's
            "--threads",
            "1",
            "--out",
        ])
        .arg(&out)
        .env("GEPBOT_PROGRESS_SECS", "0")
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let e = text(&o.stderr);
    let lines: Vec<&str> = e.lines().filter(|l| l.contains("generations (")).collect();
    assert_eq!(lines.len(), 16, "one per generation at interval 0:\n{e}");
    assert!(lines[15].starts_with("gepbot: 16/16 generations (100%), run 1 generation 7"));
    assert!(lines.iter().all(|l| l.contains("evaluations/s, ETA ")));
    // the run lines come as each run ends, on stdout
    assert_eq!(text(&o.stdout).matches("run   ").count(), 2);
}

#[test]
fn csv_tables_are_tidy() {
    let dir = scratch("csv");
    let file = evolve_smoke(&dir, "s.mcap", &[]);
    let csv = dir.join("csv");
    let o = gepbot(&[
        "report",
        file.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let read = |name: &str| std::fs::read_to_string(csv.join(name)).unwrap();
    let g = read("generations.csv");
    let mut rows = g.lines();
    assert_eq!(
        rows.next().unwrap(),
        "experiment,run,seed,generation,best,mean,median,worst,evaluations,computed,successes,mean_size"
    );
    assert_eq!(rows.count(), 2 * 8, "one row per run × generation");
    let first: Vec<&str> = g.lines().nth(1).unwrap().split(',').collect();
    let run: usize = first[1].parse().unwrap();
    let best = read_run(&file).run(run).unwrap().generations[0].best;
    assert_eq!(first[4].parse::<f64>().unwrap(), best);
    let r = read("runs.csv");
    assert!(r.starts_with("experiment,run,seed,generations,final_best,success_generation,"));
    assert_eq!(r.lines().count(), 3);
    assert_eq!(read("tests.csv").lines().count(), 3, "room3 per run");
    // tables are not replaced silently
    let o = gepbot(&[
        "report",
        file.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn the_foxglove_layout_names_topics_that_run_files_have() {
    let layout: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("foxglove/gepbot-layout.json")).unwrap(),
    )
    .unwrap();
    let dir = scratch("layout");
    let file = evolve_config(
        &dir,
        "l.mcap",
        "configs/oa-ug.toml",
        &["--runs", "1", "--generations", "2"],
    );
    let m = message_json(&file);
    let panels = layout["configById"].as_object().unwrap();
    let mut topics: Vec<String> = Vec::new();
    for (id, cfg) in panels {
        match id.split('!').next().unwrap() {
            "3D" => {
                assert_eq!(cfg["followTf"], "world");
                topics.extend(cfg["topics"].as_object().unwrap().keys().cloned());
            }
            "Plot" => topics.extend(cfg["paths"].as_array().unwrap().iter().map(|p| {
                let v = p["value"].as_str().unwrap();
                v.split('.').next().unwrap().to_string()
            })),
            "RawMessages" => topics.push(cfg["topicPath"].as_str().unwrap().to_string()),
            other => panic!("unexpected panel {other}"),
        }
    }
    assert!(topics.len() >= 6);
    for t in &topics {
        assert!(m.contains_key(t), "{t} is not in a run file");
    }
    // the layout's tree places every panel
    let tree = layout["layout"].to_string();
    for id in panels.keys() {
        assert!(tree.contains(id.as_str()), "{id} is not placed");
    }
}

#[test]
fn the_replay_starts_after_the_last_generation() {
    let dir = scratch("timeline");
    let file = evolve_smoke(&dir, "t.mcap", &[]);
    let secs = |t: &Time| t.sec as f64 + t.nsec as f64 * 1e-9;
    let last_generation = read_run(&file)
        .run(0)
        .unwrap()
        .generations
        .iter()
        .map(|g| secs(&g.timestamp))
        .fold(0.0, f64::max);
    let first_frame = records::<FrameTransform>(&file, &SceneTopic::Transform.of(&run_prefix(0)))
        .iter()
        .map(|t| secs(&t.timestamp))
        .fold(f64::INFINITY, f64::min);
    assert_eq!(last_generation, 7.0);
    assert_eq!(first_frame, 8.0 + 10.0, "G + 10 s");
}

#[test]
fn a_pasted_chromosome_replays_like_the_recorded_one() {
    let dir = scratch("pasted");
    let file = evolve_smoke(&dir, "s.mcap", &[]);
    let o = gepbot(&["replay", file.to_str().unwrap(), "--json"]);
    let rec: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let karva = rec["karva"].as_str().unwrap();
    let o = gepbot(&[
        "replay",
        "--chromosome",
        karva,
        "--config",
        "configs/smoke.toml",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let given: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(given["fitness"], rec["fitness"]);
    assert_eq!(given["expression"], rec["expression"]);
    assert_eq!(given["checked"], false);
    // a chromosome that does not fit the config: one line naming the flag
    let o = gepbot(&[
        "replay",
        "--chromosome",
        "If F",
        "--config",
        "configs/smoke.toml",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = text(&o.stderr);
    assert!(
        e.contains("--chromosome") && e.trim_end().lines().count() == 1,
        "{e}"
    );
}
