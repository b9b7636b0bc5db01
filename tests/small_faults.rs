//! The smaller faults of issue 37, each reproduced through the binary: a `%` in a `--slurm`
//! folder, a flood of live connections, bidi controls in `--json`, a missing config section,
//! internal type names in config errors, and a sample table that moved after the run.

use std::io::BufRead;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

mod common;
use common::*;

/// A gepbot running in the background, killed when dropped (a failed test leaves no process).
struct Running(Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A `%` in the study folder reaches `#SBATCH --output` as `%%`, so Slurm's `%j`/`%A`
/// patterns do not rewrite the folder the logs go to; the shell lines keep it as it is.
#[test]
fn a_percent_in_a_slurm_folder_is_escaped_in_the_sbatch_lines() {
    let dir = scratch("slurm-percent").join("100%j of %A");
    let o = gepbot(&[
        "study",
        dir.to_str().unwrap(),
        "--scale",
        "0.02",
        "--only",
        "wall-grid",
        "--slurm",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let dir = std::fs::canonicalize(&dir).unwrap();
    let shown = dir.to_str().unwrap();
    let pattern = shown.replace('%', "%%");
    let array = std::fs::read_to_string(dir.join("study.sbatch")).unwrap();
    assert!(
        array.contains(&format!(
            "\n#SBATCH --output=\"{pattern}\"/slurm/task-%A_%a.log\n"
        )),
        "{array}"
    );
    assert!(array.contains(&format!("\nD='{shown}'\n")), "{array}");
    let report = std::fs::read_to_string(dir.join("report.sbatch")).unwrap();
    assert!(
        report.contains(&format!(
            "\n#SBATCH --output=\"{pattern}\"/slurm/report-%j.log\n"
        )),
        "{report}"
    );
}

/// The connections and disconnections a line of `--live` reports: one for "a Foxglove client
/// connected" / "disconnected", K for "… and K more ...".
fn reported(line: &str) -> (usize, usize) {
    if line.contains("a Foxglove client connected") {
        return (1, 0);
    }
    if line.contains("a Foxglove client disconnected") {
        return (0, 1);
    }
    let w: Vec<&str> = line.split([' ', ',']).filter(|w| !w.is_empty()).collect();
    // "K more Foxglove connections", "K disconnections", "K more disconnections"
    let number = |i: usize| w[..i].iter().rev().find_map(|x| x.parse::<usize>().ok());
    let (mut c, mut d) = (0, 0);
    for (i, x) in w.iter().enumerate() {
        if x.starts_with("connection") {
            c = number(i).unwrap_or(0);
        } else if x.starts_with("disconnection") {
            d = number(i).unwrap_or(0);
        }
    }
    (c, d)
}

/// Three hundred WebSocket connections opened and closed against `replay --live` give at most
/// one line about connections per 10 s (the first at once, then "… and K more connections in
/// the last 10 s"), not one line each, and the lines still count every one.
#[test]
fn a_flood_of_live_connections_is_rate_limited() {
    let dir = scratch("live-flood");
    let file = evolve_smoke(&dir, "smoke", &[]);
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let mut child = Running(
        Command::new(env!("CARGO_BIN_EXE_gepbot"))
            .args(["replay", file.to_str().unwrap(), "--live", &addr])
            .current_dir(root())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let (tx, lines) = mpsc::channel();
    let stderr = child.0.stderr.take().unwrap();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            if tx.send((Instant::now(), line)).is_err() {
                break;
            }
        }
    });
    let url = format!("ws://127.0.0.1:{port}/");
    let connect = || {
        use tungstenite::client::IntoClientRequest;
        let mut req = url.as_str().into_client_request().unwrap();
        req.headers_mut().insert(
            "sec-websocket-protocol",
            tungstenite::http::HeaderValue::from_static("foxglove.sdk.v1"),
        );
        tungstenite::connect(req)
    };
    let deadline = Instant::now() + Duration::from_secs(60);
    while connect().is_err() {
        assert!(Instant::now() < deadline, "no server on {addr}");
        assert!(child.0.try_wait().unwrap().is_none(), "gepbot ended early");
        std::thread::sleep(Duration::from_millis(50));
    }
    let flood = Instant::now();
    for _ in 1..300 {
        let (ws, _) = connect().unwrap();
        drop(ws);
    }
    // every connection is counted within two spells of the flood's end
    let (mut seen, mut shown) = ((0, 0), Vec::new());
    let deadline = Instant::now() + Duration::from_secs(60);
    while seen != (300, 300) {
        let left = deadline.saturating_duration_since(Instant::now());
        let Ok((at, line)) = lines.recv_timeout(left) else {
            panic!("only {seen:?} of (300, 300) reported: {shown:#?}");
        };
        let (c, d) = reported(&line);
        if c + d > 0 {
            seen = (seen.0 + c, seen.1 + d);
            shown.push((at.saturating_duration_since(flood), line));
        }
    }
    let spells = flood.elapsed().as_secs() / 10 + 2;
    assert!(
        shown.len() as u64 <= spells,
        "{} lines about connections in {:?}: {shown:#?}",
        shown.len(),
        flood.elapsed()
    );
    assert!(
        shown.iter().skip(1).all(|(_, l)| l.contains(" more ")),
        "{shown:#?}"
    );
}

/// Every `--json` output escapes the direction marks and control characters serde_json leaves
/// raw (`\u202e`), so that a crafted config name or file name cannot reorder what a terminal
/// shows; the JSON still holds the text itself.
#[test]
fn json_outputs_escape_direction_marks() {
    let dir = scratch("json-bidi");
    let smoke = std::fs::read_to_string(root().join("configs/smoke.toml")).unwrap();
    let named = smoke.replacen(
        "name = \"smoke\"",
        "name = \"smoke\\u202Eevil\\u2066\\u0085\"",
        1,
    );
    assert_ne!(named, smoke);
    let config = dir.join("c\u{202e}x.toml");
    std::fs::write(&config, named).unwrap();
    let file = dir.join("r\u{202e}x.mcap");
    let o = evolve_raw(config.to_str().unwrap(), &file, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let f = file.to_str().unwrap();
    let c = config.to_str().unwrap();
    for args in [
        vec!["replay", f, "--json"],
        vec!["report", f, "--json"],
        vec!["generalize", f, "--world", "room5", "--json"],
        vec!["sample", "--config", c, "--count", "50", "--json"],
    ] {
        let o = gepbot(&args);
        assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
        let out = text(&o.stdout);
        let raw: Vec<char> = out
            .chars()
            .filter(|&c| c != '\n' && gep_runfile::shell::needs_escape(c))
            .collect();
        assert!(raw.is_empty(), "{args:?}: raw {raw:?} in {out}");
        assert!(out.contains("\\u202e"), "{args:?}: {out}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(
            v.to_string().contains('\u{202e}'),
            "{args:?}: the text is kept"
        );
    }
}

/// `check CONFIG` of `config` written to `dir/name`: its one line of error (exit 2).
fn config_error(dir: &std::path::Path, name: &str, config: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, config).unwrap();
    let o = gepbot(&["check", path.to_str().unwrap()]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{name}: {}{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    let e = text(&o.stderr);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains(name), "the error names the file: {e}");
    e
}

/// A config without one of the sections every config has is told which section is missing,
/// not blamed on the file's first key.
#[test]
fn a_missing_section_is_named() {
    let dir = scratch("missing-section");
    let e = config_error(
        &dir,
        "no-world.toml",
        "name = \"x\"\nruns = 2\n[algorithm]\nkind = \"unigenic\"\nhead = 8\n",
    );
    assert!(e.contains("section `[world]` is missing"), "{e}");
    assert!(!e.contains("key `name`"), "{e}");
    let e = config_error(
        &dir,
        "no-algorithm.toml",
        "[world]\nname = \"room2\"\n[evolution]\npopulation = 10\n",
    );
    assert!(e.contains("section `[algorithm]` is missing"), "{e}");
    assert!(!e.contains("key `world`"), "{e}");
}

/// A bad `task.stagnation` and a bad `noise.table` are told what the key accepts, naming the
/// key, without the Rust types behind them ("untagged enum StagnationText", "struct
/// TableSpec").
#[test]
fn config_errors_say_what_a_key_accepts() {
    let dir = scratch("type-words");
    let base = "[world]\nname = \"test2\"\n[algorithm]\nkind = \"unigenic\"\nhead = 8\n";
    for (i, bad) in [
        "5",
        "{ seconds = 5 }",
        "{ seconds = \"x\", distance = 0.01, penalty = -50.0 }",
    ]
    .iter()
    .enumerate()
    {
        let e = config_error(
            &dir,
            &format!("stagnation-{i}.toml"),
            &format!("{base}[task]\nkind = \"obstacle-avoidance\"\nstagnation = {bad}\n"),
        );
        assert!(e.contains("key `task.stagnation`: "), "{bad}: {e}");
        assert!(
            e.contains("give \"none\" or a table of three numbers, { seconds = 5.0, distance = 0.01, penalty = -50.0 }"),
            "{bad}: {e}"
        );
        assert!(
            !e.contains("StagnationText") && !e.contains("enum"),
            "{bad}: {e}"
        );
    }
    for (i, bad) in ["5", "\"samples/example-wall.sample\""].iter().enumerate() {
        let e = config_error(
            &dir,
            &format!("table-{i}.toml"),
            &format!("{base}[noise]\ntable = {bad}\n"),
        );
        assert!(e.contains("key `noise.table`: "), "{bad}: {e}");
        assert!(
            e.contains(
                "expected a table such as { wall = \"samples/example-wall.sample\", unit = 0.001 }"
            ),
            "{bad}: {e}"
        );
        assert!(
            !e.contains("TableSpec") && !e.contains("struct"),
            "{bad}: {e}"
        );
    }
    // the other types behind the sections are tables, or tables with a `kind`
    let e = config_error(&dir, "robot.toml", &format!("robot = 5\n{base}"));
    assert!(
        e.contains("key `robot`: invalid type: integer `5`, expected a table"),
        "{e}"
    );
    assert!(!e.contains("RobotParams"), "{e}");
    let e = config_error(&dir, "task.toml", &format!("task = \"x\"\n{base}"));
    assert!(e.contains("expected a table with a `kind` key"), "{e}");
    assert!(!e.contains("TaskKind"), "{e}");
    let e = config_error(&dir, "kind.toml", &format!("{base}[task]\nkind = 5\n"));
    assert!(
        e.contains("key `task.kind`: invalid type: integer `5`, expected a name in quotes"),
        "{e}"
    );
}

/// khepera-sampled.toml and its sample table copied into `dir` (so that the table can move);
/// the config's path and the table's.
fn sampled_config(dir: &std::path::Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let samples = dir.join("samples");
    std::fs::create_dir_all(&samples).unwrap();
    let config = dir.join("khepera-sampled.toml");
    std::fs::copy(root().join("configs/khepera-sampled.toml"), &config).unwrap();
    let table = samples.join("example-wall.sample");
    std::fs::copy(root().join("configs/samples/example-wall.sample"), &table).unwrap();
    (config, std::fs::canonicalize(table).unwrap())
}

/// The sample table is recorded in the run file (an attachment named after it) and replay,
/// report, generalize and export read that copy: they work once the table has moved, and
/// give what the run saw when the file at its path has changed since.
#[test]
fn the_sample_table_travels_with_the_run_file() {
    let dir = scratch("table-recorded");
    let (config, table) = sampled_config(&dir.join("cfg"));
    let bytes = std::fs::read(&table).unwrap();
    let file = dir.join("k.mcap");
    let o = evolve_raw(
        config.to_str().unwrap(),
        &file,
        &["--runs", "2", "--generations", "3"],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let run = read_run(&file);
    let name = table.to_str().unwrap();
    let recorded = run
        .attachment(name)
        .unwrap_or_else(|| panic!("{:?}", run.attachments));
    assert_eq!(recorded.data, bytes);
    assert_eq!(run.attachments.len(), 1);
    assert!(run.config.config.contains(name), "the config names it so");
    let f = file.to_str().unwrap();
    let commands: [&[&str]; 4] = [
        &["replay", f, "--json"],
        &["report", f, "--json"],
        &["generalize", f, "--world", "arena1m", "--json"],
        &["export", f, "--lang", "c"],
    ];
    let outputs = |when: &str| -> Vec<String> {
        commands
            .iter()
            .map(|args| {
                let o = gepbot(args);
                assert!(o.status.success(), "{when}: {args:?}: {}", text(&o.stderr));
                text(&o.stdout)
            })
            .collect()
    };
    let before = outputs("the table in place");
    // the table changed at its path: the recorded one is what the runs read
    std::fs::write(&table, b"not a sample table\n").unwrap();
    assert_eq!(outputs("the table changed"), before);
    // the table moved away
    std::fs::remove_dir_all(dir.join("cfg")).unwrap();
    assert_eq!(outputs("the table gone"), before);
    let replay: serde_json::Value = serde_json::from_str(&before[0]).unwrap();
    assert_eq!(replay["checked"], true, "{replay}");
}

/// A config without a sample table writes no attachment beside the config (its run file stays
/// what it was).
#[test]
fn a_config_without_a_table_attaches_nothing() {
    let dir = scratch("table-none");
    let file = evolve_smoke(&dir, "smoke.mcap", &[]);
    assert!(read_run(&file).attachments.is_empty());
}

/// The sample table is an input of evolve and replay: neither overwrites it, `--force` or not.
#[test]
fn the_sample_table_is_never_an_output() {
    let dir = scratch("table-input");
    let (config, table) = sampled_config(&dir);
    let bytes = std::fs::read(&table).unwrap();
    let c = config.to_str().unwrap();
    let t = table.to_str().unwrap();
    let o = evolve_raw(c, &table, &["--runs", "1", "--generations", "1", "--force"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("this output is also an input"),
        "{}",
        text(&o.stderr)
    );
    let file = dir.join("k.mcap");
    let o = evolve_raw(c, &file, &["--runs", "1", "--generations", "1"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let through = dir.join("samples/../samples/example-wall.sample");
    let f = file.to_str().unwrap();
    for args in [
        vec!["replay", f, "--svg", t, "--force"],
        vec!["replay", f, "--mcap", through.to_str().unwrap(), "--force"],
    ] {
        let o = gepbot(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
        let e = text(&o.stderr);
        assert!(e.contains("this output is also an input"), "{args:?}: {e}");
    }
    assert_eq!(
        std::fs::read(&table).unwrap(),
        bytes,
        "the table is untouched"
    );
}
