//! No run is ever lost: outputs are never overwritten without `--force`, a killed run's
//! partial file is readable, repairable and resumable, a full disk says what was kept, and
//! every bad input gets a one-line error before any work. The tables of
//! `docs/RELIABILITY.md` are checked against what these tests observe.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use gep_runfile::RunFile;
use gep_runfile::topics::RunTopic;

mod common;
use common::*;

/// A smoke run long enough to be killed at several moments (a few seconds in the test build).
const LONG: [&str; 4] = ["--generations", "300", "--population", "400"];

fn evolve(out: &Path, extra: &[&str]) -> std::process::Output {
    evolve_raw("configs/smoke.toml", out, extra)
}

fn partial(target: &Path) -> PathBuf {
    let stem = target.file_stem().unwrap().to_string_lossy();
    target.with_file_name(format!("{stem}.partial.mcap"))
}

/// Bytes of the LONG run's partial file at which the early kills land (about a sixth of it).
const EARLY: u64 = 100_000;

/// Starts a long run into `out` and kills it with `signal` once its partial file holds `bytes`
/// (a moment fixed by the run's progress, not by the machine's speed); the run's exit code.
fn kill_at(out: &Path, signal: &str, bytes: u64, extra: &[&str]) -> Option<i32> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args([
            "evolve",
            "--config",
            "configs/smoke.toml",
            "--quiet",
            "--out",
        ])
        .arg(out)
        .args(LONG)
        .args(extra)
        .current_dir(root())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let part = partial(out);
    while std::fs::metadata(&part).map_or(0, |m| m.len()) < bytes {
        if let Some(done) = child.try_wait().unwrap() {
            return done.code();
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let _ = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status();
    child.wait().unwrap().code()
}

/// The messages of every run topic (evolution, best, population, summary), byte for byte:
/// what a repaired file copies of an uninterrupted run.
fn results(file: &Path) -> Vec<(String, Vec<String>)> {
    message_json(file)
        .into_iter()
        .filter(|(t, _)| RunTopic::parse(t).is_some())
        .collect()
}

#[test]
fn an_existing_file_is_never_overwritten_without_force() {
    let dir = scratch("overwrite");
    let out = dir.join("a.mcap");
    assert!(evolve(&out, &[]).status.success());
    let before = std::fs::read(&out).unwrap();
    let o = evolve(&out, &["--seed", "2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--force"), "{}", text(&o.stderr));
    assert_eq!(std::fs::read(&out).unwrap(), before);
    // the config itself is never an output
    let config = root().join("configs/smoke.toml");
    let o = evolve(&config, &["--force"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("also an input"));
    assert!(
        std::fs::read_to_string(&config)
            .unwrap()
            .contains("[evolution]")
    );
    // with --force the old file survives until the new one is complete
    assert_eq!(kill_at(&out, "-KILL", EARLY, &["--force"]), None);
    assert_eq!(std::fs::read(&out).unwrap(), before);
    assert!(partial(&out).exists());
    let o = evolve(&out, &["--force", "--seed", "2"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_ne!(std::fs::read(&out).unwrap(), before);
    // pictures and charts are guarded the same way
    let svg = dir.join("room.svg");
    std::fs::write(&svg, "mine").unwrap();
    let o = gepbot(&["show", "room2", "--svg", svg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&svg).unwrap(), "mine");
    let o = gepbot(&[
        "replay",
        out.to_str().unwrap(),
        "--mcap",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("also an input"));
}

/// An output named through a folder that does not exist yet (`nx/../x`), a symbolic link or
/// a folder: every writer refuses it without `--force` (a folder even with it), and the file
/// already there keeps its bytes.
#[test]
fn no_file_is_replaced_through_a_path_trick() {
    let dir = scratch("path-tricks");
    let config = dir.join("cfg.toml");
    std::fs::copy(root().join("configs/smoke.toml"), &config).unwrap();
    let run = dir.join("old.mcap");
    assert!(
        evolve(&run, &["--runs", "1", "--generations", "2"])
            .status
            .success()
    );
    let kept: Vec<(PathBuf, Vec<u8>)> = [&config, &run]
        .iter()
        .map(|p| (p.to_path_buf(), std::fs::read(p).unwrap()))
        .collect();
    let (r, c) = (run.to_str().unwrap(), config.to_str().unwrap());
    // folders that do not exist: the filesystem resolves `nx/..` once `nx/` is created
    let through_old = dir.join("nx/../old.mcap");
    let through_cfg = dir.join("nx2/../cfg.toml");
    let (o1, o2) = (through_old.to_str().unwrap(), through_cfg.to_str().unwrap());
    let cases: Vec<Vec<&str>> = vec![
        vec!["evolve", "--config", c, "-q", "--out", o2],
        vec![
            "evolve",
            "--config",
            "configs/smoke.toml",
            "-q",
            "--out",
            o1,
        ],
        vec!["repair", r, "--out", o2],
        vec!["export", r, "--lang", "c", "--out", o2],
        vec!["export", r, "--lang", "c", "--vectors", o2],
        vec!["replay", r, "--svg", o2],
        vec!["replay", r, "--mcap", o2],
        vec!["show", "room2", "--svg", o2],
    ];
    for args in cases {
        let o = gepbot(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o.stderr));
        let e = text(&o.stderr);
        assert!(
            e.contains("exists") || e.contains("also an input"),
            "{args:?}: {e}"
        );
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
    }
    for (p, bytes) in &kept {
        assert_eq!(&std::fs::read(p).unwrap(), bytes, "{} changed", p.display());
    }
    // a writer never touches the partial file of a run of the same name
    let partial = dir.join("y.partial.mcap");
    std::fs::write(&partial, b"a killed run's generations").unwrap();
    let y = dir.join("y.mcap");
    let o = gepbot(&["replay", r, "--mcap", y.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    std::fs::remove_file(&y).unwrap();
    let o = gepbot(&["repair", r, "--out", y.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        std::fs::read(&partial).unwrap(),
        b"a killed run's generations"
    );
    // a folder is never replaced, even with --force, and that is said before any work
    let o = gepbot(&[
        "evolve",
        "--config",
        c,
        "-q",
        "--force",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("not a regular file"),
        "{}",
        text(&o.stderr)
    );
    #[cfg(unix)]
    {
        let link = dir.join("link.mcap");
        std::os::unix::fs::symlink(&run, &link).unwrap();
        let o = gepbot(&["repair", r, "--out", link.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
        assert_eq!(std::fs::read(&run).unwrap(), kept[1].1);
    }
}

/// Two processes writing one output: the second is refused while the first holds it (even
/// with `--force`), and the first's file is whole.
#[test]
fn a_second_writer_of_one_output_is_refused() {
    let dir = scratch("two-writers");
    let out = dir.join("out.mcap");
    let o = out.to_str().unwrap();
    let args = |seed: &'static str| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_gepbot"));
        c.args(["evolve", "--config", "configs/forage.toml", "--runs", "2"])
            .args([
                "--generations",
                "30",
                "--seed",
                seed,
                "--quiet",
                "--force",
                "--out",
                o,
            ])
            .current_dir(root());
        c
    };
    let mut first = args("11").stderr(Stdio::piped()).spawn().unwrap();
    let lock = dir.join(".out.mcap.lock");
    let t0 = std::time::Instant::now();
    while !lock.exists() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(lock.exists(), "the first writer claims its output");
    let second = args("22").output().unwrap();
    assert_eq!(second.status.code(), Some(2));
    let e = text(&second.stderr);
    assert!(e.contains("another gepbot process is writing"), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(first.wait().unwrap().success());
    let file = read_run(&out);
    assert!(!file.truncated);
    assert_eq!(file.runs.len(), 2);
    assert!(
        file.runs
            .iter()
            .all(|r| r.generations.len() == 30 && r.summary.is_some())
    );
    assert!(!lock.exists(), "the claim ends with the run");
}

/// A bit flipped in a finished file: report, replay and repair name the damaged chunk and its
/// offset, repair keeps every chunk that checks out and that the reader uses (those after
/// it too, but not the end of a run the damage cut) and says what it dropped and cut, and its
/// file reads clean.
#[test]
fn damage_is_reported_never_laundered() {
    let dir = scratch("damage");
    let file = evolve_fixed_clock("configs/smoke.toml", &dir.join("smoke.mcap"), &[]);
    let mut buf = std::fs::read(&file).unwrap();
    assert!(buf.len() > 30030);
    buf[30030] ^= 1 << 5;
    let bad = dir.join("bad.mcap");
    std::fs::write(&bad, &buf).unwrap();
    let b = bad.to_str().unwrap();
    let o = gepbot(&["report", b]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("damaged:") && text(&o.stderr).contains("at byte"),
        "{}",
        text(&o.stderr)
    );
    assert!(text(&o.stdout).contains("PARTIAL:") && text(&o.stdout).contains("damaged"));
    let o = gepbot(&["replay", b]);
    assert!(text(&o.stderr).contains("damaged:"), "{}", text(&o.stderr));
    let out = dir.join("fixed.mcap");
    let o = gepbot(&["repair", b, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("dropped:"), "{}", text(&o.stdout));
    assert!(
        !text(&o.stdout).contains("ended early"),
        "damage is not a killed run"
    );
    let fixed = RunFile::read(&out).unwrap();
    assert!(fixed.damaged.is_empty() && !fixed.truncated);
    // what repair kept is what was written, only less of it: the damaged chunk
    let (kept, whole) = (message_json(&out), message_json(&file));
    let count = |m: &std::collections::BTreeMap<String, Vec<String>>| -> usize {
        m.values().map(Vec::len).sum()
    };
    assert!(count(&kept) < count(&whole));
    for (topic, messages) in &kept {
        let all = &whole[topic];
        assert!(
            messages.iter().all(|m| all.contains(m)),
            "{topic}: a record changed"
        );
    }
    // the damaged chunk held the last run's final population: that run is cut after its
    // generations (all kept), its summary (intact, after the damage) no longer claimed
    let last = whole
        .keys()
        .filter(|t| t.ends_with("/summary"))
        .max()
        .unwrap();
    assert!(
        !kept.contains_key(last),
        "a cut run's summary is not claimed"
    );
    let generations = last.replace("/summary", "/evolution");
    assert_eq!(kept.get(&generations), whole.get(&generations));
    assert!(text(&o.stdout).contains("1 of 2 run(s) finished; run 1 cut at generation 8"));
}

#[test]
fn a_killed_run_is_readable_repairable_and_resumes_identically() {
    let dir = scratch("killed");
    let whole = dir.join("whole.mcap");
    assert!(evolve(&whole, &LONG).status.success());
    let want = results(&whole);
    let size = std::fs::metadata(&whole).unwrap().len();
    for percent in [15, 45, 75] {
        let out = dir.join(format!("cut{percent}.mcap"));
        // two threads compute runs 0 and 1 side by side and write run 1 once run 0 is
        // written, so from the end of run 0's generations on the file grows in one burst:
        // the first cut lands in run 0 with run 1 in memory, the later ones on one thread
        let threads: &[&str] = if percent > 15 {
            &["--threads", "1"]
        } else {
            &[]
        };
        let code = kill_at(&out, "-KILL", size * percent / 100, threads);
        assert_eq!(code, None, "killed at {percent}% of the file");
        let part = partial(&out);
        // report says which runs end early
        let o = gepbot(&["report", part.to_str().unwrap()]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(text(&o.stdout).contains("PARTIAL"), "{}", text(&o.stdout));
        // repair makes a finished, indexed file that the mcap crate's summary reader opens
        // (the official reader, as other MCAP tools would open it)
        let fixed = dir.join(format!("cut{percent}.repaired.mcap"));
        let o = gepbot(&["repair", part.to_str().unwrap()]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let bytes = std::fs::read(&fixed).unwrap();
        let summary = mcap::Summary::read(&bytes)
            .unwrap()
            .expect("a summary section");
        let stats = summary.stats.expect("statistics");
        assert!(!summary.chunk_indexes.is_empty());
        let kept: usize = message_json(&fixed).values().map(Vec::len).sum();
        assert_eq!(stats.message_count as usize, kept);
        // what was kept is exactly the start of the uninterrupted run
        for (topic, got) in results(&fixed) {
            let all = &want.iter().find(|(t, _)| *t == topic).unwrap().1;
            assert_eq!(
                got[..],
                all[..got.len()],
                "{topic} after {percent}% of the file"
            );
        }
        // resume, from the partial and from the repaired file, equals the uninterrupted run
        for from in [&part, &fixed] {
            let done = dir.join(format!("done{percent}-{}.mcap", from == &fixed));
            let o = evolve(
                &done,
                &[&LONG[..], &["--resume", from.to_str().unwrap()]].concat(),
            );
            assert!(o.status.success(), "{}", text(&o.stderr));
            // message by message, byte for byte: resume copies what it continues verbatim
            assert_eq!(
                results(&done),
                want,
                "resumed after {percent}% from {}",
                from.display()
            );
        }
    }
}

#[test]
fn resuming_a_partial_file_into_its_target_replaces_it() {
    let dir = scratch("resume-partial");
    let out = dir.join("r.mcap");
    assert_eq!(kill_at(&out, "-TERM", EARLY, &[]), Some(143));
    let part = partial(&out);
    let o = evolve(&out, &LONG);
    assert_eq!(
        o.status.code(),
        Some(2),
        "a partial file is not discarded silently"
    );
    assert!(text(&o.stderr).contains("--resume"), "{}", text(&o.stderr));
    let o = evolve(
        &out,
        &[&LONG[..], &["--resume", part.to_str().unwrap()]].concat(),
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(out.exists() && !part.exists());
    assert_eq!(read_run(&out).run(1).unwrap().generations.len(), 300);
}

/// `evolve` of the smoke config (LONG, with `extra`) under a file-size limit of `kib` KiB,
/// which fails the writes beyond it as a full disk does.
fn evolve_limited(kib: u64, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -f {kib}; exec {} evolve --config configs/smoke.toml --quiet --out {} {} {}",
            env!("CARGO_BIN_EXE_gepbot"),
            out.display(),
            LONG.join(" "),
            extra.join(" ")
        ))
        .current_dir(root())
        .output()
        .unwrap()
}

#[test]
fn a_full_disk_names_the_file_and_what_was_kept() {
    let dir = scratch("full");
    let out = dir.join("f.mcap");
    let o = evolve_limited(200, &out, &[]);
    assert_eq!(o.status.code(), Some(2));
    let e = text(&o.stderr);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(
        e.contains("f.partial.mcap keeps") && e.contains("gepbot repair"),
        "{e}"
    );
    let o = gepbot(&["repair", partial(&out).to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
}

/// A disk full before the header is written (no byte, or part of it): the error names the
/// file, and no partial file that holds nothing is left to block the next run; one left by a
/// kill at that moment does not block it either, and resuming it is a fresh start.
#[test]
fn a_full_disk_before_the_first_record_leaves_nothing_in_the_way() {
    let dir = scratch("full-header");
    let short = ["--runs", "1", "--generations", "3"];
    for kib in [0, 1] {
        let out = dir.join(format!("h{kib}.mcap"));
        let o = evolve_limited(kib, &out, &[]);
        assert_eq!(o.status.code(), Some(2), "ulimit -f {kib}");
        let e = text(&o.stderr);
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        assert!(
            e.contains(&format!(
                "h{kib}.partial.mcap: cannot write the run file's header"
            )),
            "{e}"
        );
        assert!(
            !partial(&out).exists(),
            "ulimit -f {kib}: a file that holds nothing"
        );
        let o = evolve(&out, &short);
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    // what a kill during the header leaves: the magic, or nothing
    let fresh = dir.join("fresh.mcap");
    assert!(evolve(&fresh, &short).status.success());
    let want = results(&fresh);
    for (k, left) in [&b""[..], &b"\x89MCAP0\r\n"[..], &b"\x89MC"[..]]
        .iter()
        .enumerate()
    {
        let out = dir.join(format!("k{k}.mcap"));
        std::fs::write(partial(&out), left).unwrap();
        let o = evolve(&out, &short);
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert_eq!(results(&out), want);
        assert!(!partial(&out).exists());
        let again = dir.join(format!("r{k}.mcap"));
        std::fs::write(partial(&again), left).unwrap();
        let p = partial(&again);
        let o = evolve(
            &again,
            &[&short[..], &["--resume", p.to_str().unwrap()]].concat(),
        );
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert_eq!(results(&again), want);
        assert!(!p.exists(), "the empty partial file is superseded");
    }
}

/// A bad input: what is typed and what the error must name.
struct Bad {
    case: &'static str,
    args: Vec<String>,
    names: &'static str,
}

fn bad(case: &'static str, args: &str, names: &'static str) -> Bad {
    Bad {
        case,
        args: args.split_whitespace().map(String::from).collect(),
        names,
    }
}

/// The files the bad inputs name in `dir`: a pipe as a config and as a run file, a config of
/// more than 1 MiB, and a config whose world file is a device.
fn bad_files(dir: &Path) {
    for fifo in ["fifo.toml", "fifo.mcap"] {
        let ok = Command::new("mkfifo").arg(dir.join(fifo)).status().unwrap();
        assert!(ok.success(), "mkfifo");
    }
    let big = std::fs::File::create(dir.join("big.toml")).unwrap();
    big.set_len(2 << 20).unwrap();
    std::fs::write(
        dir.join("device-world.toml"),
        "[world]\nfile = \"/dev/urandom\"\n[algorithm]\nkind = \"unigenic\"\nhead = 4\n",
    )
    .unwrap();
}

fn bad_inputs(out: &str, dir: &str) -> Vec<Bad> {
    let ev = format!("evolve --config configs/smoke.toml --quiet --out {out}");
    let oa = format!("evolve --config configs/oa-ug.toml --quiet --out {out}");
    vec![
        bad("head of 10^9", &format!("{ev} --head 1000000000"), "--head"),
        bad(
            "10^12 runs",
            &format!("{ev} --runs 1000000000000"),
            "--runs",
        ),
        bad(
            "10^10 steps a start",
            &format!("{oa} --set task.steps=10000000000"),
            "task.steps",
        ),
        bad("0 steps", &format!("{oa} --set task.steps=0"), "task.steps"),
        bad(
            "0 grid steps",
            &format!("{ev} --set grid.steps=0"),
            "grid.steps",
        ),
        bad(
            "a population beyond memory",
            &format!("{ev} --population 1000000 --set algorithm.head=1000"),
            "--population",
        ),
        bad(
            "runs too long to finish",
            &format!("{oa} --generations 100000 --population 200000"),
            "task.steps",
        ),
        bad(
            "tournament larger than the population",
            &format!("{ev} --set evolution.selection={{tournament={{absolute=1000}}}}"),
            "evolution.selection.tournament",
        ),
        bad(
            "10^9 mutations a chromosome",
            &format!("{ev} --set evolution.rates.mutation={{per_chromosome=1e9}}"),
            "evolution.rates.mutation",
        ),
        bad(
            "a shard with no run",
            &format!("{ev} --shard 5/10"),
            "--shard",
        ),
        bad(
            "0 generations",
            &format!("{ev} --generations 0"),
            "--generations",
        ),
        bad(
            "a test world as a grid room",
            &format!("{ev} --world test1"),
            "--world",
        ),
        bad(
            "a NaN constant",
            &format!(
                "evolve --config configs/adapt-complex.toml --quiet --out {out} --set terminals.constants=[nan]"
            ),
            "terminals.constants",
        ),
        bad("an unknown world to show", "show nosuch", "room1"),
        bad(
            "an output equal to the config",
            "evolve --config configs/smoke.toml --out configs/smoke.toml",
            "also an input",
        ),
        bad(
            "a device as the config",
            &format!("evolve --config /dev/zero --quiet --out {out}"),
            "/dev/zero: the config is a device",
        ),
        bad(
            "a pipe as the config",
            &format!("check {dir}/fifo.toml"),
            "fifo.toml: the config is a pipe",
        ),
        bad(
            "a config of more than 1 MiB",
            &format!("check {dir}/big.toml"),
            "big.toml: the config has 2 MiB",
        ),
        bad(
            "a device as the world file",
            &format!("evolve --config {dir}/device-world.toml --quiet --out {out}"),
            "/dev/urandom: the world file is a device",
        ),
        bad(
            "a device as the run file to report",
            "report /dev/zero",
            "/dev/zero: the run file is a device",
        ),
        bad(
            "a device as the run file to repair",
            &format!("repair /dev/urandom --out {out}"),
            "/dev/urandom: the run file is a device",
        ),
        bad(
            "a pipe as the run file to replay",
            &format!("replay {dir}/fifo.mcap"),
            "fifo.mcap: the run file is a pipe",
        ),
        bad(
            "a device as the run file to resume",
            &format!("{ev} --resume /dev/zero"),
            "/dev/zero: the run file is a device",
        ),
        bad(
            "a folder as the config",
            &format!("evolve --config configs --quiet --out {out}"),
            "configs: the config is a folder",
        ),
        bad(
            "a NaN collision penalty",
            &format!("{ev} --set grid.collision=nan"),
            "grid.collision",
        ),
        bad(
            "an infinite collision penalty",
            &format!("{ev} --set grid.collision=inf"),
            "grid.collision",
        ),
        bad(
            "a collision penalty whose sums overflow",
            &format!("{ev} --set grid.collision=-1e308"),
            "grid.collision",
        ),
        bad(
            "a NaN off-wall penalty",
            &format!("{ev} --set grid.off_wall=nan"),
            "grid.off_wall",
        ),
        bad(
            "an infinite idle penalty",
            &format!("{ev} --set grid.idle_penalty=-inf"),
            "grid.idle_penalty",
        ),
        bad(
            "a NaN task collision penalty",
            &format!("{oa} --set task.collision=nan"),
            "task.collision",
        ),
        bad(
            "an infinite never-left penalty",
            &format!("{oa} --set task.never_left=inf"),
            "task.never_left",
        ),
        bad(
            "a negative run count",
            &format!("{ev} --set runs=-5"),
            "key `runs`: invalid value: integer `-5`",
        ),
        bad(
            "a fractional population",
            &format!("{ev} --set evolution.population=1.5"),
            "key `evolution.population`",
        ),
        bad(
            "a string for a task's steps",
            &format!("{oa} --set task.steps=many"),
            "key `task.steps`",
        ),
        bad(
            "10^5 threads",
            &format!("{ev} --threads 100000"),
            "--threads 100000: give at most",
        ),
        bad(
            "10^5 threads for the study",
            &format!("study {dir}/study --threads 100000"),
            "--threads 100000: give at most",
        ),
        bad(
            "10^4 CPUs a Slurm task",
            &format!("study {dir}/study --slurm --threads 10000"),
            "--threads 10000: give at most",
        ),
    ]
}

#[test]
fn every_bad_input_gets_one_line_before_any_work() {
    let dir = scratch("bad-inputs");
    bad_files(&dir);
    let out = dir.join("never.mcap");
    let mut rows = Vec::new();
    let d = dir.to_str().unwrap();
    for b in bad_inputs(out.to_str().unwrap(), d) {
        let args: Vec<&str> = b.args.iter().map(String::as_str).collect();
        // a pipe or a device could block or feed the process for ever
        let o = gepbot_within(&args, 20);
        let e = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {e}", b.case);
        assert_eq!(e.trim_end().lines().count(), 1, "{}: {e}", b.case);
        assert!(e.contains(b.names), "{}: {e}", b.case);
        assert!(
            !out.exists() && !partial(&out).exists() && !dir.join("study").exists(),
            "{}: no work started",
            b.case
        );
        let here = |t: &str| t.replace(out.to_str().unwrap(), "OUT").replace(d, "DIR");
        rows.push(format!(
            "| {} | `gepbot {}` | {} |",
            b.case,
            here(&b.args.join(" ")),
            machine_free(&here(e.trim())).replace('|', "\\|")
        ));
    }
    check_doc_table("bad-inputs", None, &rows, "reliability");
}

/// The message without this machine's memory size (M) and threads (T), so that the table
/// holds on any machine.
fn machine_free(e: &str) -> String {
    [("memory (", "M"), ("this machine (", "T")]
        .iter()
        .fold(e.to_string(), |e, (at, name)| match e.split_once(at) {
            Some((a, b)) => format!("{a}{at}{name}){}", b.split_once(')').map_or("", |x| x.1)),
            None => e,
        })
}

#[test]
fn resume_report_and_replay_say_what_differs() {
    let dir = scratch("say-what");
    let short = dir.join("short.mcap");
    assert!(evolve(&short, &["--generations", "6"]).status.success());
    let o = evolve(
        &dir.join("x.mcap"),
        &["--head", "5", "--resume", short.to_str().unwrap()],
    );
    assert!(
        text(&o.stderr).contains("`algorithm.head` differs"),
        "{}",
        text(&o.stderr)
    );
    let o = evolve(
        &dir.join("y.mcap"),
        &["--generations", "3", "--resume", short.to_str().unwrap()],
    );
    assert!(
        text(&o.stderr).contains("--generations 6 or more"),
        "{}",
        text(&o.stderr)
    );
    let o = gepbot(&["replay", short.to_str().unwrap(), "--world", "test2"]);
    assert!(
        text(&o.stderr).contains("a grid world"),
        "{}",
        text(&o.stderr)
    );
    // runs of different tasks are not compared
    let oa = evolve_config(
        &dir,
        "oa.mcap",
        "configs/oa-ug.toml",
        &["--runs", "2", "--generations", "2"],
    );
    let o = gepbot(&[
        "report",
        short.to_str().unwrap(),
        "--compare",
        oa.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("compare runs of one task"),
        "{}",
        text(&o.stderr)
    );
}

/// The fault table: each row is asserted by the tests above.
const FAULTS: [&str; 15] = [
    "| SIGINT (Ctrl-C) | during a generation | every finished generation; the generation in flight of each run being computed (one run per thread) is finished, then those runs' population, replay and summary; no run starts after it | `SIGINT: stopped; X.partial.mcap holds every finished generation; continue with: gepbot evolve --resume X.partial.mcap` (the recorded experiment, every override included: no other flag), exit 130 | yes |",
    "| SIGTERM (`scancel`, a Slurm time limit) | during a generation | as SIGINT | as SIGINT, exit 143 | yes |",
    "| a second SIGINT or SIGTERM | while closing | every flushed generation (no footer) | exit 130 / 143 at once; `gepbot repair` finishes the file | yes |",
    "| kill -9, power loss | any moment | every flushed generation (one chunk per generation, each written whole) of the runs before the one in flight and of that run; runs computed beside it on other threads are lost (they wait in memory for the runs before them) and are run again by the resume |  `report` prints `PARTIAL: ... run k ends early, after n generation(s)`; `gepbot repair` writes a finished, indexed file | yes, from the partial or the repaired file |",
    "| full disk, file-size limit | a write | every generation flushed before | one line: `X.partial.mcap keeps r finished run(s) and n generation(s); gepbot repair ... makes it a finished file, gepbot evolve --resume X.partial.mcap continues it: ... cannot write: ...`, exit 2; no hidden file left (SIGXFSZ is ignored, so a file-size limit is an error, not a kill) | yes |",
    "| full disk, file-size limit, before the header is written whole | start | nothing to keep: the run was still a hidden file, which is removed (a partial file a kill left with no record in it is replaced without `--force`, and resuming it starts every run from its seed) | one line: `X.partial.mcap: cannot write the run file's header (removed: it held nothing); free space or write elsewhere, then run again: ...`, exit 2 | yes, as a fresh start |",
    "| the same `--out` again | start | the existing file, untouched | `the file exists; choose another output, or add --force to replace it`, exit 2 | – |",
    "| `--force` over a file, then killed | any moment | the old file, until the new one is complete (written as `X.partial.mcap`, renamed at the end) | the partial file stays beside it | yes |",
    "| an output named through a folder that does not exist yet (`nx/../X`), or a symbolic or hard link at the output, by any writer | start | the file the path lands on, untouched; with `--force` the link is replaced by the output, what it points to untouched (`tests/faults.rs`) | `the file exists; choose another output, or add --force to replace it` (or `this output is also an input`), exit 2 | – |",
    "| an output that is a folder, a device or a pipe | start, before any work | what is there, untouched (even with `--force`) | `not a regular file (a folder, a device or a pipe is there); give the path of a file to write`, exit 2 | – |",
    "| a second process writing the same output or its partial name, with or without `--force` (or a second `study` in one folder) | start | the first process's run, whole | `another gepbot process is writing it (it holds .X.mcap.lock); wait for it to end, or write elsewhere`, exit 2 | – |",
    "| a damaged run file (a flipped bit, zeroed bytes, a bad CRC) | read | every chunk whose CRC checks out, before and after the damage; a run the damage breaks (a generation missing, or an end that does not close its last generation) is cut there, by every reader and in the repaired file (its later generations and its end left out); a damaged first chunk leaves the config in the file's metadata and attachment | `report`: `PARTIAL: X: damaged: N bytes at byte B skipped (what); its records are left out` and `PARTIAL: X: run k ends early, after n generation(s) (cut at generation n by a damaged chunk at byte B)`; `generalize`, `replay` and `export` print the same lines; `repair` keeps what the reader uses and prints `r of R run(s) finished; run k cut at generation n by a damaged chunk at byte B` and `dropped: N bytes at byte B skipped (what)`, and the repaired file records both (`report` of it: `... (cut at generation n by a damaged chunk at byte B of the file it was repaired from)`) | from the repaired file |",
    "| bytes after the end of a finished file (a bad copy, an append) | read | the whole file; the bytes after its footer are counted, never read | `report`, `replay`, `export`, `generalize` and `repair`: `X: N bytes after the end of the finished file (ignored)`; not taken for a killed run | – |",
    "| a path with a control character (a line break, an escape) or a direction mark in `study --slurm` (the study folder, `--configs`, the binary) | start, before any folder is made | nothing is written | `PATH: a control character (a line break, an escape) in the path, which a Slurm script cannot hold; rename it or choose another folder`, the path escaped (`\\n`), exit 2; every path in the scripts and every printed command to copy (`submit with: sbatch ...`, `--resume ...`, `gepbot repair ...`) shell-quoted | – |",
    "| control characters or direction marks in a run file's or a config's text (a name, a world, an expression) | print | the text, as it is, in the files (JSON output escapes it as JSON) | `report` (text, Markdown), `replay`, `check`, `generalize`, `export`, `repair`, `sample`, `evolve`'s lines and every error print it escaped: `\\n`, `\\x1b`, `\\u{202e}` | – |",
];

#[test]
fn the_fault_table_is_current() {
    check_doc_table("faults", None, &FAULTS.map(String::from), "reliability");
}

/// The command printed after a stop, run as printed (no other flag), finishes the recorded
/// experiment: its runs, generations and population as overridden, not the config's.
#[test]
fn the_printed_continue_command_finishes_the_recorded_experiment() {
    let dir = scratch("continue-line");
    let out = dir.join("q.mcap");
    let whole = dir.join("whole.mcap");
    assert!(evolve(&whole, &LONG).status.success());
    let mut child = Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args([
            "evolve",
            "--config",
            "configs/smoke.toml",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .args(LONG)
        .current_dir(root())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    while std::fs::metadata(partial(&out)).map_or(0, |m| m.len()) < EARLY {
        std::thread::sleep(Duration::from_millis(1));
    }
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let stderr = {
        use std::io::Read;
        let mut s = String::new();
        child.stderr.take().unwrap().read_to_string(&mut s).unwrap();
        s
    };
    assert_eq!(child.wait().unwrap().code(), Some(130), "{stderr}");
    let line = stderr
        .lines()
        .find_map(|l| l.split_once("continue with: ").map(|(_, c)| c.to_string()))
        .unwrap_or_else(|| panic!("no continue line in {stderr}"));
    let words: Vec<String> = line
        .split_whitespace()
        .map(|w| w.trim_matches('\'').to_string())
        .collect();
    assert_eq!(words[..3], ["gepbot", "evolve", "--resume"], "{line}");
    assert_eq!(words.len(), 4, "nothing but the file: {line}");
    let o = gepbot(&words[1..].iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{line}: {}", text(&o.stderr));
    assert_eq!(results(&out), results(&whole), "{line}");
    // a flag that contradicts the record is refused naming its key
    let killed = dir.join("k.mcap");
    assert_eq!(kill_at(&killed, "-KILL", EARLY, &[]), None);
    let p = partial(&killed);
    let o = gepbot(&[
        "evolve",
        "--resume",
        p.to_str().unwrap(),
        "--set",
        "evolution.rates.inversion=0.2",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("`evolution.rates.inversion` differs"),
        "{}",
        text(&o.stderr)
    );
    let o = gepbot(&[
        "evolve",
        "--config",
        "configs/smoke.toml",
        "--resume",
        p.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "the config's own generations");
    assert!(
        text(&o.stderr).contains("`evolution.generations` differs: the file records 300"),
        "{}",
        text(&o.stderr)
    );
}

/// A run killed, then its resume killed (twice, at moments after it started): the one partial
/// file still resumes, into the uninterrupted run's results.
#[test]
fn kills_in_a_row_leave_one_partial_file_that_resumes() {
    let dir = scratch("kills-in-a-row");
    let out = dir.join("q.mcap");
    let whole = dir.join("whole.mcap");
    assert!(evolve(&whole, &LONG).status.success());
    assert_eq!(kill_at(&out, "-KILL", EARLY, &[]), None);
    let p = partial(&out);
    for ms in [300, 900] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_gepbot"))
            .args(["evolve", "--quiet", "--resume"])
            .arg(&p)
            .current_dir(root())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(ms));
        let _ = child.kill();
        let _ = child.wait();
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("partial") && !n.starts_with('.'))
            .collect();
        assert!(names.len() <= 1, "one partial file per target: {names:?}");
    }
    if p.exists() {
        let o = gepbot(&["evolve", "--quiet", "--resume", p.to_str().unwrap()]);
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    assert_eq!(results(&out), results(&whole));
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(left.is_empty(), "hidden files left: {left:?}");
}

/// Two outputs of one command on one file are refused before any work, under any spelling.
#[test]
fn two_outputs_of_one_command_on_one_file_are_refused() {
    let dir = scratch("two-outputs");
    let run = evolve_smoke(&dir, "r", &[]);
    let a = dir.join("a.c");
    let o = gepbot(&[
        "export",
        run.to_str().unwrap(),
        "--lang",
        "c",
        "--out",
        a.to_str().unwrap(),
        "--vectors",
        a.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("given as two outputs (--out and --vectors)"),
        "{}",
        text(&o.stderr)
    );
    assert!(!a.exists());
    let x = dir.join("x");
    let nx = dir.join("nx/../x");
    let o = gepbot(&[
        "replay",
        run.to_str().unwrap(),
        "--svg",
        x.to_str().unwrap(),
        "--mcap",
        nx.to_str().unwrap(),
        "--force",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("given as two outputs (--svg and --mcap)"),
        "{}",
        text(&o.stderr)
    );
    assert!(!x.exists() && !dir.join("nx").exists());
}

/// With `--force`, the file resumed survives a link to it planted at the partial name: the
/// link is replaced, the file it points to keeps every byte.
#[test]
fn the_file_resumed_survives_a_link_at_the_partial_name() {
    let dir = scratch("resume-link");
    let killed = dir.join("k.mcap");
    assert_eq!(kill_at(&killed, "-KILL", EARLY, &[]), None);
    let input = dir.join("input.mcap");
    std::fs::rename(partial(&killed), &input).unwrap();
    let before = std::fs::read(&input).unwrap();
    let out = dir.join("x.mcap");
    for hard in [false, true] {
        let _ = std::fs::remove_file(&out);
        let p = partial(&out);
        let _ = std::fs::remove_file(&p);
        if hard {
            std::fs::hard_link(&input, &p).unwrap();
        } else {
            std::os::unix::fs::symlink(&input, &p).unwrap();
        }
        let o = evolve(
            &out,
            &[&LONG[..], &["--resume", input.to_str().unwrap(), "--force"]].concat(),
        );
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert_eq!(std::fs::read(&input).unwrap(), before, "hard link: {hard}");
        assert_eq!(read_run(&out).run(1).unwrap().generations.len(), 300);
    }
}

/// What a review found after the one way to write landed, each a test: replay's world file is
/// an input; a report folder holding an input through a link is refused; a resume may not
/// drop recorded runs; a pipe at a lock name is refused at once; a folder is not a file name.
#[test]
fn inputs_reached_any_way_are_never_outputs_and_a_resume_drops_no_run() {
    let dir = scratch("review-37");
    std::fs::write(dir.join("room.toml"), TINY_ROOM).unwrap();
    let grid = "[world]\nfile = \"room.toml\"\n[algorithm]\nkind = \"unigenic\"\nhead = 4\n[evolution]\npopulation = 10\ngenerations = 3\n";
    std::fs::write(dir.join("grid.toml"), grid).unwrap();
    let run = evolve_config(&dir, "g.mcap", dir.join("grid.toml").to_str().unwrap(), &[]);
    let room = dir.join("room.toml");
    let before = std::fs::read(&room).unwrap();
    for flag in ["--svg", "--mcap"] {
        let o = gepbot(&[
            "replay",
            run.to_str().unwrap(),
            flag,
            room.to_str().unwrap(),
            "--force",
        ]);
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains("also an input"),
            "{}",
            text(&o.stderr)
        );
        assert_eq!(std::fs::read(&room).unwrap(), before);
    }
    // an input whose link points into the folder of charts or tables
    for (flag, name) in [("--plots", "best.svg"), ("--csv", "runs.csv")] {
        let out = dir.join(flag.trim_start_matches('-'));
        std::fs::create_dir_all(&out).unwrap();
        std::fs::copy(&run, out.join(name)).unwrap();
        let link = dir.join(format!("link-{name}.mcap"));
        std::os::unix::fs::symlink(out.join(name), &link).unwrap();
        let o = gepbot(&[
            "report",
            link.to_str().unwrap(),
            flag,
            out.to_str().unwrap(),
            "--force",
        ]);
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains("holds an input"),
            "{}",
            text(&o.stderr)
        );
        assert_eq!(
            std::fs::read(out.join(name)).unwrap(),
            std::fs::read(&run).unwrap()
        );
    }
    // a resume that would leave out a recorded run
    let killed = dir.join("k.mcap");
    assert_eq!(
        kill_at(&killed, "-KILL", EARLY, &["--runs", "3", "--threads", "1"]),
        None
    );
    let p = partial(&killed);
    for (extra, says) in [
        (&["--runs", "1"][..], "--runs 1 leaves out"),
        (&["--shard", "1/2"][..], "--shard 1/2 leaves out"),
    ] {
        let args = [
            &["evolve", "--quiet", "--resume", p.to_str().unwrap()][..],
            extra,
        ]
        .concat();
        let o = gepbot(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {}", text(&o.stderr));
        assert!(text(&o.stderr).contains(says), "{}", text(&o.stderr));
        assert!(p.exists() && !killed.exists());
    }
    // a pipe at the lock name: refused at once, not waited on
    let fifo = dir.join(".f.mcap.lock");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let o = gepbot_within(
        &[
            "evolve",
            "--config",
            "configs/smoke.toml",
            "--quiet",
            "--out",
            dir.join("f.mcap").to_str().unwrap(),
        ],
        30,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("not a gepbot lock file"),
        "{}",
        text(&o.stderr)
    );
    // a path that names a folder
    let o = gepbot(&[
        "evolve",
        "--config",
        "configs/smoke.toml",
        "--quiet",
        "--out",
        &format!("{}/sub/", dir.display()),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("names a folder"),
        "{}",
        text(&o.stderr)
    );
}
