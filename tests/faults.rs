//! The fault suite: every writer of gepbot under every fault a shared cluster file system
//! sees: a symbolic or a hard link planted at its output, at the partial name and at the lock
//! name, and at the entries of its output folders; a second writer on its target (partial
//! names included); a full file system; kill -9 at seeded random moments. After each, the
//! invariants: no byte of an input or of any file outside the output changes; no result is
//! lost while the exit code says 0; every error names its file; no hidden temporary or lock
//! file is left behind a failure; a killed run resumes. The counts and outcomes are the table
//! `fault-suite` of docs/RELIABILITY.md (checked here; `GEPBOT_BLESS=1` rewrites it).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::*;

/// A writer: its name in the table, its command line for an output `OUT`, and whether
/// `OUT` is a folder of entries.
struct Writer {
    name: &'static str,
    args: fn(&Path, &Path) -> Vec<String>,
    folder: bool,
    /// Whether it takes `--force` (a study replaces its own scripts).
    force: bool,
}

impl Writer {
    /// `--force`, where the writer takes it.
    fn force(&self) -> &'static [&'static str] {
        if self.force { &["--force"] } else { &[] }
    }
}

fn words(fx: &Path, line: &str, out: &Path) -> Vec<String> {
    line.replace("FX", &fx.display().to_string())
        .split_whitespace()
        .map(|w| w.replace("OUT", &out.display().to_string()))
        .collect()
}

const WRITERS: [Writer; 11] = [
    Writer {
        name: "evolve (run file, partial file)",
        args: |fx, o| {
            words(
                fx,
                "evolve --config FX/in/smoke.toml --runs 2 --generations 4 -q --out OUT",
                o,
            )
        },
        folder: false,
        force: true,
    },
    Writer {
        name: "repair",
        args: |fx, o| words(fx, "repair FX/in/run.partial.mcap --out OUT", o),
        folder: false,
        force: true,
    },
    Writer {
        name: "replay --svg",
        args: |fx, o| words(fx, "replay FX/in/run.mcap --svg OUT", o),
        folder: false,
        force: true,
    },
    Writer {
        name: "replay --mcap",
        args: |fx, o| words(fx, "replay FX/in/run.mcap --mcap OUT", o),
        folder: false,
        force: true,
    },
    Writer {
        name: "export --out",
        args: |fx, o| words(fx, "export FX/in/run.mcap --lang c --out OUT", o),
        folder: false,
        force: true,
    },
    Writer {
        name: "export --vectors",
        args: |fx, o| words(fx, "export FX/in/run.mcap --lang c --vectors OUT", o),
        folder: false,
        force: true,
    },
    Writer {
        name: "show --svg",
        args: |_, o| words(Path::new(""), "show test1 --svg OUT", o),
        folder: false,
        force: true,
    },
    Writer {
        name: "report --plots (charts)",
        args: |fx, o| words(fx, "report FX/in/run.mcap --plots OUT", o),
        folder: true,
        force: true,
    },
    Writer {
        name: "report --csv (tables)",
        args: |fx, o| words(fx, "report FX/in/run.mcap --csv OUT", o),
        folder: true,
        force: true,
    },
    Writer {
        name: "study (REPORT.md, runs/, plots/, csv/)",
        args: |_, o| {
            words(
                Path::new(""),
                "study OUT --scale 0.02 --only wall-grid -q",
                o,
            )
        },
        folder: true,
        force: false,
    },
    Writer {
        name: "study --slurm (sbatch scripts)",
        args: |_, o| {
            words(
                Path::new(""),
                "study OUT --slurm --scale 0.02 --only wall-grid",
                o,
            )
        },
        folder: true,
        force: false,
    },
];

/// The fixture: inputs under `in/` (a config, a finished run file and a killed one), a
/// victim file beside them, and `out/` for the outputs.
fn fixture(name: &str) -> PathBuf {
    let fx = scratch(name);
    let inputs = fx.join("in");
    std::fs::create_dir_all(&inputs).unwrap();
    std::fs::create_dir_all(fx.join("out")).unwrap();
    std::fs::copy(root().join("configs/smoke.toml"), inputs.join("smoke.toml")).unwrap();
    let run = inputs.join("run.mcap");
    let o = evolve_raw(
        "configs/smoke.toml",
        &run,
        &["--runs", "2", "--generations", "4"],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    // a killed file: the finished one without its last 200 bytes
    let bytes = std::fs::read(&run).unwrap();
    std::fs::write(inputs.join("run.partial.mcap"), &bytes[..bytes.len() - 200]).unwrap();
    std::fs::write(fx.join("victim.txt"), b"a user's result\n").unwrap();
    fx
}

fn run(args: &[String], extra: &[&str], limit_kib: Option<u64>) -> Output {
    let mut line = format!("exec {}", shell(env!("CARGO_BIN_EXE_gepbot")));
    for a in args.iter().map(String::as_str).chain(extra.iter().copied()) {
        line.push(' ');
        line.push_str(&shell(a));
    }
    if let Some(k) = limit_kib {
        line = format!("ulimit -f {k}; {line}");
    }
    Command::new("bash")
        .args(["-c", &line])
        .current_dir(root())
        .env("SOURCE_DATE_EPOCH", "1700000000")
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn shell(w: &str) -> String {
    format!("'{}'", w.replace('\'', "'\\''"))
}

/// The files that differ between two snapshots (for a message that does not dump bytes).
fn changed(a: &BTreeMap<PathBuf, u64>, b: &BTreeMap<PathBuf, u64>) -> Vec<PathBuf> {
    a.keys()
        .chain(b.keys())
        .filter(|k| a.get(*k) != b.get(*k))
        .cloned()
        .collect()
}

/// Every file under `dir` but those of `skip` (and hidden names beside them), with a hash of
/// its bytes (a link: of where it points).
fn snapshot(dir: &Path, skip: &[PathBuf]) -> BTreeMap<PathBuf, u64> {
    let hash = |b: &[u8]| {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        b.hash(&mut h);
        h.finish()
    };
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            let owned = skip.iter().any(|s| {
                p.starts_with(s)
                    || (p.parent() == s.parent()
                        && p.file_name().is_some_and(|n| {
                            let n = n.to_string_lossy();
                            let s = s.file_name().unwrap().to_string_lossy();
                            n.trim_start_matches('.')
                                .starts_with(s.trim_end_matches(".mcap"))
                        }))
            });
            if owned {
                continue;
            }
            let meta = std::fs::symlink_metadata(&p).unwrap();
            if meta.is_dir() {
                stack.push(p);
            } else if meta.is_file() {
                out.insert(p.clone(), hash(&std::fs::read(&p).unwrap()));
            } else {
                let target = std::fs::read_link(&p).unwrap();
                out.insert(p.clone(), hash(target.to_string_lossy().as_bytes()));
            }
        }
    }
    out
}

/// Hidden temporary or lock files left in `dir` and the folders under it.
fn leftovers(dir: &Path) -> Vec<String> {
    let mut left = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(e.path());
            } else if n.starts_with('.') && (n.ends_with(".tmp") || n.ends_with(".lock")) {
                left.push(e.path().display().to_string());
            }
        }
    }
    left
}

/// The error lines of a failed command.
fn error_lines(o: &Output) -> Vec<String> {
    text(&o.stderr)
        .lines()
        .filter(|l| l.starts_with("gepbot: error"))
        .map(String::from)
        .collect()
}

/// Checks a failure: exit 2 (never a signal, never a panic), one error line naming one of
/// `names`.
fn failed_naming(o: &Output, names: &[&str], what: &str) {
    assert_eq!(o.status.code(), Some(2), "{what}: {}", text(&o.stderr));
    let errors = error_lines(o);
    assert_eq!(errors.len(), 1, "{what}: {}", text(&o.stderr));
    assert!(
        names.iter().any(|n| errors[0].contains(n)),
        "{what}: {} names none of {names:?}",
        errors[0]
    );
}

/// What a clean run of writer `w` writes (file name → bytes), made in `fx/clean`.
fn clean_output(fx: &Path, w: &Writer) -> BTreeMap<String, Vec<u8>> {
    // at the path the scenarios write, so that a path written into the output is the same
    let out = fx.join("out").join(if w.folder { "d" } else { "o.mcap" });
    let _ = std::fs::remove_dir_all(fx.join("out"));
    std::fs::create_dir_all(fx.join("out")).unwrap();
    let o = run(&(w.args)(fx, &out), &[], None);
    assert!(o.status.success(), "{}: {}", w.name, text(&o.stderr));
    output_of(&out, w.folder)
}

/// The files a writer wrote at `out` (a file, or a folder's entries), by name.
fn output_of(out: &Path, folder: bool) -> BTreeMap<String, Vec<u8>> {
    let mut got = BTreeMap::new();
    if folder {
        if let Ok(d) = std::fs::read_dir(out) {
            for e in d.flatten() {
                let n = e.file_name().to_string_lossy().into_owned();
                if !n.starts_with('.') && e.file_type().unwrap().is_file() {
                    got.insert(n, std::fs::read(e.path()).unwrap());
                }
            }
        }
    } else if let Ok(b) = std::fs::read(out) {
        got.insert("o".into(), b);
    }
    got
}

/// Whether two run files hold the same results (their messages but the header's clock).
fn same_run(a: &[u8], b: &[u8]) -> bool {
    let msgs = |bytes: &[u8]| {
        let mut v = Vec::new();
        gep_runfile::each_message(bytes, |m| {
            if m.topic != gep_runfile::topics::CONFIG {
                v.push((m.topic.to_string(), m.data.to_vec()));
            }
            Ok(())
        })
        .unwrap();
        v
    };
    msgs(a) == msgs(b)
}

/// Whether `got` is what a clean run writes (run files compared by their results).
fn complete(
    got: &BTreeMap<String, Vec<u8>>,
    clean: &BTreeMap<String, Vec<u8>>,
    w: &Writer,
) -> bool {
    if got.len() != clean.len() {
        return false;
    }
    got.iter().zip(clean).all(|((n, a), (m, b))| {
        n == m
            && if w.name.contains("evolve")
                || w.name.contains("repair")
                || w.name.contains("--mcap")
            {
                same_run(a, b)
            } else {
                a == b
            }
    })
}

/// One row of the table: a scenario and, per writer, what was run and seen.
type Row = (String, Vec<String>);

/// A link planted where the writer writes, with `--force`: the link is replaced by the
/// output, what it points to is untouched (a dangling link's target is not created).
/// `kind`: "symbolic", "hard" or "dangling"; `at`: "output" (the file, or every entry of the
/// folder), "partial" or "lock".
fn planted(
    fx: &Path,
    w: &Writer,
    clean: &BTreeMap<String, Vec<u8>>,
    kind: &str,
    at: &str,
) -> Option<String> {
    let out = fx.join("out").join(if w.folder { "d" } else { "o.mcap" });
    let _ = std::fs::remove_dir_all(fx.join("out"));
    std::fs::create_dir_all(fx.join("out")).unwrap();
    let victim = fx.join("victim.txt");
    let nowhere = fx.join("gone").join("nowhere.txt");
    let plant = |at: &Path| match kind {
        "hard" => std::fs::hard_link(&victim, at).unwrap(),
        "dangling" => std::os::unix::fs::symlink(&nowhere, at).unwrap(),
        _ => std::os::unix::fs::symlink(&victim, at).unwrap(),
    };
    let names: Vec<PathBuf> = match at {
        "output" if w.folder => {
            std::fs::create_dir_all(&out).unwrap();
            clean.keys().map(|n| out.join(n)).collect()
        }
        "output" => vec![out.clone()],
        "partial" if w.name.starts_with("evolve") => vec![fx.join("out/o.partial.mcap")],
        "lock" if !w.folder => vec![fx.join("out/.o.mcap.lock")],
        "lock" => {
            std::fs::create_dir_all(&out).unwrap();
            vec![out.join(format!(".{}.lock", clean.keys().next().unwrap()))]
        }
        _ => return None,
    };
    for n in &names {
        plant(n);
    }
    let before = snapshot(fx, std::slice::from_ref(&out));
    let victim_before = std::fs::read(&victim).unwrap();
    let o = run(&(w.args)(fx, &out), w.force(), None);
    let what = format!("{} with a {kind} link at the {at}", w.name);
    assert!(
        !fx.join("gone").exists(),
        "{what}: a file was created through the link"
    );
    assert_eq!(
        std::fs::read(&victim).unwrap(),
        victim_before,
        "{what}: the victim changed"
    );
    let now = snapshot(fx, std::slice::from_ref(&out));
    assert!(
        now == before,
        "{what}: a file outside the output changed: {:?}",
        changed(&before, &now)
    );
    let outcome = if at == "lock" {
        let lock = names[0].file_name().unwrap().to_string_lossy().into_owned();
        failed_naming(&o, &[&lock], &what);
        "exit 2, names the lock"
    } else {
        assert!(o.status.success(), "{what}: {}", text(&o.stderr));
        assert!(
            complete(&output_of(&out, w.folder), clean, w),
            "{what}: output incomplete"
        );
        for n in &names {
            // the partial name is renamed to the output once the run is complete
            let m = std::fs::symlink_metadata(n);
            let gone = at == "partial" && m.is_err();
            assert!(
                gone || m.is_ok_and(|m| m.is_file()),
                "{what}: {} is not the output",
                n.display()
            );
        }
        "exit 0, link replaced"
    };
    assert!(
        leftovers(&fx.join("out")).is_empty() || at == "lock",
        "{what}: {:?}",
        leftovers(&fx.join("out"))
    );
    Some(format!("{}: {outcome}", names.len()))
}

/// A file-size limit below the output's size: exit 2 naming the output, nothing left
/// behind, nothing under the output's name; above it (small outputs), a complete output.
fn limited(fx: &Path, w: &Writer, clean: &BTreeMap<String, Vec<u8>>) -> String {
    let out = fx.join("out").join(if w.folder { "d" } else { "o.mcap" });
    let _ = std::fs::remove_dir_all(fx.join("out"));
    std::fs::create_dir_all(fx.join("out")).unwrap();
    let before = snapshot(fx, std::slice::from_ref(&out));
    let o = run(&(w.args)(fx, &out), &[], Some(0));
    let what = format!("{} under ulimit -f 0", w.name);
    let now = snapshot(fx, std::slice::from_ref(&out));
    assert!(
        now == before,
        "{what}: a file outside the output changed: {:?}",
        changed(&before, &now)
    );
    let left: Vec<String> = leftovers(&fx.join("out"))
        .into_iter()
        .chain(leftovers(&out))
        .collect();
    assert!(left.is_empty(), "{what}: left {left:?}");
    let got = output_of(&out, w.folder);
    if o.status.success() {
        assert!(
            complete(&got, clean, w),
            "{what}: exit 0 with an incomplete output"
        );
        return "exit 0, complete (under the limit)".into();
    }
    let named = out.display().to_string();
    let partial = fx.join("out/o.partial.mcap").display().to_string();
    failed_naming(&o, &[&named, &partial], &what);
    for (n, b) in &got {
        assert_eq!(
            Some(b),
            clean.get(n),
            "{what}: {n} left truncated under its name"
        );
    }
    "exit 2, names the file, nothing left".into()
}

/// A long evolution holding `out/o.mcap`, started in the background.
fn long_evolution(fx: &Path) -> std::process::Child {
    let child = Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args(["evolve", "--config"])
        .arg(fx.join("in/smoke.toml"))
        .args([
            "--runs",
            "2",
            "--generations",
            "300",
            "--population",
            "300",
            "-q",
            "--out",
        ])
        .arg(fx.join("out/o.mcap"))
        .current_dir(root())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !fx.join("out/o.partial.mcap").exists() {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the evolution did not start"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child
}

/// A second writer, with `--force`, on a running evolution's target and on its partial name:
/// refused naming the other process; the evolution ends with its own results.
fn second_writer(fx: &Path, w: &Writer) -> Option<String> {
    if w.folder {
        return None;
    }
    let _ = std::fs::remove_dir_all(fx.join("out"));
    std::fs::create_dir_all(fx.join("out")).unwrap();
    let mut first = long_evolution(fx);
    for name in ["o.mcap", "o.partial.mcap"] {
        let o = run(
            &(w.args)(fx, &fx.join("out").join(name)),
            &["--force"],
            None,
        );
        let what = format!("{} on {name} while an evolution writes it", w.name);
        failed_naming(&o, &["another gepbot process"], &what);
    }
    let _ = Command::new("kill")
        .args(["-INT", &first.id().to_string()])
        .status();
    let code = first.wait().unwrap().code();
    assert_eq!(code, Some(130), "the first writer was not stopped cleanly");
    let kept = read_run(&fx.join("out/o.partial.mcap"));
    assert_eq!(
        kept.config.seeds.len(),
        2,
        "the first writer's file was replaced"
    );
    Some("2: exit 2, names the other process; the first keeps its file".into())
}

/// A tiny seeded generator of kill moments.
fn moments(seed: u64, n: usize, max_ms: u64) -> Vec<u64> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 33) % max_ms
        })
        .collect()
}

/// kill -9 at seeded moments, then the same command again (`evolve --resume` for a partial
/// file): the output is complete and equal to a clean run's, nothing outside it changed.
fn killed(fx: &Path, w: &Writer, clean: &BTreeMap<String, Vec<u8>>, seed: u64) -> String {
    let kills = 3;
    for (i, ms) in moments(seed, kills, 400).into_iter().enumerate() {
        let out = fx.join("out").join(if w.folder { "d" } else { "o.mcap" });
        let _ = std::fs::remove_dir_all(fx.join("out"));
        std::fs::create_dir_all(fx.join("out")).unwrap();
        let before = snapshot(fx, std::slice::from_ref(&out));
        let mut child = Command::new(env!("CARGO_BIN_EXE_gepbot"))
            .args((w.args)(fx, &out))
            .current_dir(root())
            .env("SOURCE_DATE_EPOCH", "1700000000")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(ms));
        let _ = child.kill();
        let _ = child.wait();
        let what = format!("{} killed after {ms} ms (kill {i})", w.name);
        let now = snapshot(fx, std::slice::from_ref(&out));
        assert!(
            now == before,
            "{what}: a file outside the output changed: {:?}",
            changed(&before, &now)
        );
        let got = output_of(&out, w.folder);
        if !got.is_empty() && !w.folder {
            assert!(
                complete(&got, clean, w),
                "{what}: an incomplete file under the output's name"
            );
        }
        for (n, b) in got.iter().filter(|_| w.folder) {
            assert_eq!(
                Some(b),
                clean.get(n),
                "{what}: {n} left truncated under its name"
            );
        }
        let partial = fx.join("out/o.partial.mcap");
        let again = if w.name.starts_with("evolve") && partial.exists() {
            let p = partial.display().to_string();
            run(
                &["evolve".into(), "--resume".into(), p, "-q".into()],
                &[],
                None,
            )
        } else {
            run(&(w.args)(fx, &out), w.force(), None)
        };
        assert!(
            again.status.success(),
            "{what}, then again: {}",
            text(&again.stderr)
        );
        assert!(
            complete(&output_of(&out, w.folder), clean, w),
            "{what}: not complete after the rerun"
        );
        assert!(
            leftovers(&fx.join("out")).is_empty(),
            "{what}: {:?}",
            leftovers(&fx.join("out"))
        );
    }
    format!("{kills}: complete after the rerun or resume")
}

#[test]
fn every_writer_keeps_the_invariants_under_every_fault() {
    let fx = fixture("faults");
    let mut rows: Vec<Row> = Vec::new();
    let mut cell = |scenario: &str, w: usize, c: Option<String>| {
        let i = match rows.iter().position(|(s, _)| s == scenario) {
            Some(i) => i,
            None => {
                rows.push((scenario.to_string(), vec!["–".into(); WRITERS.len()]));
                rows.len() - 1
            }
        };
        if let Some(c) = c {
            rows[i].1[w] = c;
        }
    };
    for (i, w) in WRITERS.iter().enumerate() {
        let clean = clean_output(&fx, w);
        for kind in ["symbolic", "hard", "dangling"] {
            for (at, scenario) in [
                ("output", "at the output (each entry of a folder), --force"),
                ("partial", "at the partial name, --force"),
                ("lock", "at the lock name"),
            ] {
                let row = format!("{kind} link {scenario}");
                cell(&row, i, planted(&fx, w, &clean, kind, at));
            }
        }
        cell(
            "a second writer on a running evolution's target and partial name, --force",
            i,
            second_writer(&fx, w),
        );
        cell(
            "full file system (ulimit -f 0: no byte may be written)",
            i,
            Some(limited(&fx, w, &clean)),
        );
        cell(
            "kill -9 at seeded moments (0-400 ms)",
            i,
            Some(killed(&fx, w, &clean, 17 + i as u64)),
        );
    }
    let header = format!(
        "| scenario | {} |\n|---|{}",
        WRITERS.map(|w| format!("`{}`", w.name)).join(" | "),
        "---|".repeat(WRITERS.len())
    );
    let lines: Vec<String> = rows
        .iter()
        .map(|(s, cells)| format!("| {s} | {} |", cells.join(" | ")))
        .collect();
    check_doc_table("fault-suite", Some(&header), &lines, "faults");
}
