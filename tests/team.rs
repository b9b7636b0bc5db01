//! Teams of robots (issue 31), end to end: a team config evolves, replays to its recorded
//! fitness, gives the same bytes on 1 and 2 threads, its replay scene holds one entity per
//! member, and bad team input gets one line naming the key; a co-evolved team records each
//! role as a run, replays each role in the team it was scored in and the team it ended with,
//! reports its team-runs and resumes as the uninterrupted run.

mod common;

use common::*;

const SMALL: &[&str] = &["--runs", "2", "--generations", "4", "--population", "20"];

#[test]
fn a_team_evolves_replays_to_its_fitness_and_gives_the_same_bytes_on_any_thread_count() {
    let dir = scratch("team-threads");
    for config in ["configs/team-forage.toml", "configs/team-dispersion.toml"] {
        let run = |name: &str, threads: &str| {
            let mut extra = SMALL.to_vec();
            extra.extend(["--threads", threads, "--force"]);
            evolve_fixed_clock(config, &dir.join(name), &extra)
        };
        let one = std::fs::read(run("t1.mcap", "1")).unwrap();
        let two = run("t2.mcap", "2");
        assert_eq!(one, std::fs::read(&two).unwrap(), "{config}: same bytes");
        let o = gepbot(&["replay", two.to_str().unwrap(), "--json"]);
        assert!(o.status.success(), "{config}: {}", text(&o.stderr));
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(r["checked"], true, "{r}");
        assert_eq!(
            r["per_start"].as_array().map(Vec::len),
            Some(4),
            "one per member: {r}"
        );
        // the scene: one robot entity and one path per member
        let scene = dir.join("scene.mcap");
        let o = gepbot(&[
            "replay",
            two.to_str().unwrap(),
            "--mcap",
            scene.to_str().unwrap(),
            "--force",
        ]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let messages = message_json(&scene);
        let robots = entity_ids(&messages, "/replay/robot");
        assert_eq!(robots.len(), 4, "{config}: {robots:?}");
        assert_eq!(entity_ids(&messages, "/replay/path").len(), 4, "{config}");
    }
}

#[test]
fn teams_on_dynamic_bodies_evolve_and_replay_to_their_fitness_on_any_thread_count() {
    let dir = scratch("team-dynamic");
    for config in ["configs/team-forage.toml", COEVOLVED] {
        let run = |name: &str, threads: &str| {
            let extra = [
                "--runs",
                "2",
                "--generations",
                "3",
                "--population",
                "10",
                "--set",
                "physics=\"dynamic\"",
                "--threads",
                threads,
                "--force",
            ];
            evolve_fixed_clock(config, &dir.join(name), &extra)
        };
        let one = std::fs::read(run("d1.mcap", "1")).unwrap();
        let two = run("d2.mcap", "2");
        assert_eq!(one, std::fs::read(&two).unwrap(), "{config}: same bytes");
        let o = gepbot(&["replay", two.to_str().unwrap(), "--run", "1", "--json"]);
        assert!(o.status.success(), "{config}: {}", text(&o.stderr));
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(r["checked"], true, "{r}");
        assert_eq!(r["per_start"].as_array().map(Vec::len), Some(4), "{r}");
    }
    // a kinematic team replayed on dynamic bodies scores another fitness, not checked
    let kinematic = evolve_fixed_clock(
        "configs/team-forage.toml",
        &dir.join("k.mcap"),
        &[
            "--runs",
            "1",
            "--generations",
            "3",
            "--population",
            "10",
            "--force",
        ],
    );
    let o = gepbot(&["replay", kinematic.to_str().unwrap(), "--dynamic", "--json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["checked"], false, "{r}");
}

#[test]
fn bad_team_input_gets_one_line_naming_the_key() {
    let dir = scratch("team-bad");
    let world = dir.join("two-starts.toml");
    std::fs::write(
        &world,
        "name = \"two\"\nwidth = 10.0\nheight = 10.0\n\n[[starts]]\nx = 2.0\ny = 2.0\ntheta = 0.0\n\n[[starts]]\nx = 2.3\ny = 2.0\ntheta = 0.0\n",
    )
    .unwrap();
    for (config, sets, key) in [
        ("configs/team-forage.toml", vec!["team.size=5"], "team"),
        ("configs/team-forage.toml", vec!["team.size=0"], "team"),
        ("configs/wall-cont-mg.toml", vec!["team.size=2"], "team"),
        (
            "configs/team-forage.toml",
            vec!["team.roles=3"],
            "team.roles",
        ),
        ("configs/smoke.toml", vec!["team.size=2"], "team"),
    ] {
        let mut args = vec!["check", config];
        for s in &sets {
            args.extend(["--set", s]);
        }
        let o = gepbot(&args);
        assert!(!o.status.success(), "{config} {sets:?}");
        let e = text(&o.stderr);
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(e.contains(key), "{config} {sets:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    // starts that overlap each other, in a user world file
    let config = std::fs::read_to_string(root().join("configs/team-dispersion.toml"))
        .unwrap()
        .replace("name = \"open12\"", "file = \"two-starts.toml\"")
        .replace("size = 4", "size = 2");
    let path = dir.join("overlap.toml");
    std::fs::write(&path, config).unwrap();
    let o = gepbot(&["check", path.to_str().unwrap()]);
    let e = text(&o.stderr);
    assert!(
        !o.status.success() && e.contains("team") && e.contains("overlap"),
        "{e}"
    );
    assert_eq!(e.trim().lines().count(), 1, "{e}");
}

const COEVOLVED: &str = "configs/team-forage-coevolved.toml";

/// The ids of the entities on `topic` of a scene file's messages.
fn entity_ids(
    messages: &std::collections::BTreeMap<String, Vec<String>>,
    topic: &str,
) -> std::collections::BTreeSet<String> {
    messages[topic]
        .iter()
        .flat_map(|j| {
            let v: serde_json::Value = serde_json::from_str(j).unwrap();
            v["entities"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| e["id"].as_str().unwrap().to_string())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn a_coevolved_team_records_every_role_and_replays_each_in_its_team() {
    let dir = scratch("team-coevolved");
    let small = ["--runs", "2", "--generations", "4", "--population", "16"];
    let run = |name: &str, threads: &str| {
        let mut extra = small.to_vec();
        extra.extend(["--threads", threads, "--force"]);
        evolve_fixed_clock(COEVOLVED, &dir.join(name), &extra)
    };
    let one = std::fs::read(run("c1.mcap", "1")).unwrap();
    let file = run("c2.mcap", "2");
    assert_eq!(
        one,
        std::fs::read(&file).unwrap(),
        "same bytes on 1 and 2 threads"
    );
    let f = read_run(&file);
    // 2 team-runs of 4 roles: runs 0..8, each with its own seed, and 2 teams
    let runs: Vec<usize> = f.runs.iter().map(|r| r.run).collect();
    assert_eq!(runs, (0..8).collect::<Vec<_>>());
    assert_eq!(f.config.seeds.len(), 8);
    assert_eq!(f.teams.len(), 2);
    for t in &f.teams {
        assert_eq!(t.partners.len(), 4, "one partners message per generation");
        let s = t.summary.as_ref().expect("the team it ended with");
        assert_eq!(s.chromosomes.len(), 4);
        assert_eq!(s.members.len(), 4, "one fitness per member");
        assert_eq!(s.roles, (4 * t.team..4 * t.team + 4).collect::<Vec<_>>());
    }
    // the roles differ: a heterogeneous team
    let s = f.teams[0].summary.as_ref().unwrap();
    assert!(s.karva.iter().any(|k| *k != s.karva[0]), "{:?}", s.karva);
    // each role's best replays, in the team it was scored in, to its recorded fitness
    for run in ["0", "3", "6"] {
        let o = gepbot(&["replay", file.to_str().unwrap(), "--run", run, "--json"]);
        assert!(o.status.success(), "run {run}: {}", text(&o.stderr));
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(r["checked"], true, "{r}");
        assert_eq!(r["members_karva"].as_array().map(Vec::len), Some(4), "{r}");
        let role: usize = run.parse::<usize>().unwrap() % 4;
        assert_eq!(r["role"], role, "{r}");
    }
    // the team a team-run ended with replays to its recorded fitness, every member shown
    let scene = dir.join("team-scene.mcap");
    let o = gepbot(&[
        "replay",
        file.to_str().unwrap(),
        "--team",
        "1",
        "--json",
        "--mcap",
        scene.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["checked"], true, "{r}");
    assert_eq!(r["fitness"], f.teams[1].summary.as_ref().unwrap().fitness);
    assert_eq!(entity_ids(&message_json(&scene), "/replay/robot").len(), 4);
    // the run file holds each team-run's scene, one entity per member
    assert_eq!(entity_ids(&message_json(&file), "/team0/robot").len(), 4);
    // export writes each role's controller of a team, and says which role a run plays
    let out = dir.join("team-code");
    let _ = std::fs::remove_dir_all(&out);
    let o = gepbot(&[
        "export",
        file.to_str().unwrap(),
        "--team",
        "0",
        "--lang",
        "python",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    for i in 1..=4 {
        let code = std::fs::read_to_string(out.join(format!("role{i}.py"))).unwrap();
        assert!(code.contains(&format!("role {i} of 4")), "{code}");
        assert!(code.contains("def controller"), "{code}");
    }
    let o = gepbot(&[
        "export",
        file.to_str().unwrap(),
        "--run",
        "6",
        "--lang",
        "c",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("run 6 (role 3 of co-evolved team-run 1)"),
        "{}",
        text(&o.stdout)
    );
    // generalize tests populations one by one, which a co-evolved file's are not
    let o = gepbot(&["generalize", file.to_str().unwrap(), "--world", "open12"]);
    assert!(!o.status.success());
    let e = text(&o.stderr);
    assert!(e.contains("co-evolved") && e.contains("--team"), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    // report counts team-runs, not roles
    let o = gepbot(&["report", file.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["experiments"][0]["runs"], 2, "{j}");
    // --team of a file without co-evolved teams says so
    let homogeneous = evolve_fixed_clock(
        "configs/team-forage.toml",
        &dir.join("h.mcap"),
        &[
            "--runs",
            "1",
            "--generations",
            "2",
            "--population",
            "10",
            "--force",
        ],
    );
    let o = gepbot(&["replay", homogeneous.to_str().unwrap(), "--team", "0"]);
    assert!(!o.status.success());
    assert!(text(&o.stderr).contains("--run"), "{}", text(&o.stderr));
}

#[test]
fn a_coevolved_run_resumes_as_the_uninterrupted_run() {
    let dir = scratch("team-coevolved-resume");
    for partners in ["best", "random"] {
        let set = format!("team.partners=\"{partners}\"");
        let base = [
            "--runs",
            "2",
            "--population",
            "12",
            "--set",
            &set,
            "--force",
        ];
        let args = |g: &'static str| [&base[..], &["--generations", g]].concat();
        let whole = evolve_fixed_clock(COEVOLVED, &dir.join("whole.mcap"), &args("6"));
        let short = evolve_fixed_clock(COEVOLVED, &dir.join("short.mcap"), &args("3"));
        let resumed = [&args("6")[..], &["--resume", short.to_str().unwrap()]].concat();
        let done = evolve_fixed_clock(COEVOLVED, &dir.join("done.mcap"), &resumed);
        let of = |f: &std::path::Path| -> Vec<(String, Vec<String>)> {
            message_json(f)
                .into_iter()
                .filter(|(t, _)| {
                    t.ends_with("/evolution")
                        || t.ends_with("/best")
                        || t.ends_with("/partners")
                        || t.ends_with("/summary")
                        || t.ends_with("/population")
                })
                .collect()
        };
        assert_eq!(of(&done), of(&whole), "{partners}: resumed = uninterrupted");
    }
}

#[test]
fn bad_coevolution_input_gets_one_line_naming_the_key() {
    for (sets, key) in [
        (vec!["team.size=1"], "team"),
        (vec!["team.roles=3"], "team.roles"),
        (vec!["team.partners=\"worst\""], "partners"),
        (
            vec!["algorithm.kind=\"gp\"", "algorithm.genes=1"],
            "team.control",
        ),
        (vec!["team.control=\"solo\""], "control"),
    ] {
        let mut args = vec!["check", COEVOLVED];
        for s in &sets {
            args.extend(["--set", s]);
        }
        let o = gepbot(&args);
        assert!(!o.status.success(), "{sets:?}");
        let e = text(&o.stderr);
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(e.contains(key), "{sets:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    // partners only for co-evolved teams; roles must match a homogeneous team's one
    for (sets, key) in [
        (vec!["team.partners=\"random\""], "team"),
        (vec!["team.roles=4"], "team.roles"),
    ] {
        let mut args = vec!["check", "configs/team-forage.toml"];
        for s in &sets {
            args.extend(["--set", s]);
        }
        let o = gepbot(&args);
        let e = text(&o.stderr);
        assert!(!o.status.success() && e.contains(key), "{sets:?}: {e}");
    }
}

#[test]
fn the_study_writes_the_team_section() {
    let report = quick_study("team-study", "teams");
    assert!(
        report.contains("teams: beyond the study"),
        "marked as beyond the study"
    );
    assert!(report.contains("### Teams, per robot (beyond the study)"));
    for row in [
        "| `team-forage-1` | 1 | homogeneous | 2 |",
        "| `team-forage-4` | 4 | homogeneous | 2 |",
        "| `team-coevolved-4` | 4 | co-evolved, best partners | 2 |",
    ] {
        assert!(report.contains(row), "{row}\n{report}");
    }
    assert!(
        report.contains("| `team-coevolved-4` against `team-forage-4` | food per robot |"),
        "{report}"
    );
}
