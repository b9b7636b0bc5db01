//! `gepbot study`: the whole study in one command. A killed study continues where it stopped
//! and gives the same report as an uninterrupted one; the Slurm job array's tasks (run here
//! without Slurm) give the same report byte for byte; a file of another config is refused.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::time::Duration;

mod common;
use common::*;

/// A tiny study: two experiments at 2% of their runs and generations.
const TINY: [&str; 5] = ["--scale", "0.02", "--only", "wall-grid", "mutation-effect"];

fn study(dir: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["study", dir.to_str().unwrap()];
    args.extend_from_slice(&TINY);
    args.extend_from_slice(extra);
    gepbot(&args)
}

/// REPORT.md, every chart and every CSV table of a study folder.
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = vec![(
        "REPORT.md".to_string(),
        std::fs::read(dir.join("REPORT.md")).unwrap(),
    )];
    let mut stack = vec![dir.join("plots")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().display().to_string();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    for id in ["wall-grid", "mutation-effect"] {
        for t in ["generations.csv", "runs.csv", "tests.csv"] {
            let p = dir.join("csv").join(id).join(t);
            out.push((format!("csv/{id}/{t}"), std::fs::read(p).unwrap()));
        }
    }
    out
}

/// The outputs of the tiny study run without a stop (run once for the tests that need it).
fn uninterrupted() -> &'static [(String, Vec<u8>)] {
    static WHOLE: OnceLock<Vec<(String, Vec<u8>)>> = OnceLock::new();
    WHOLE.get_or_init(|| {
        let whole = scratch("study-uninterrupted");
        assert!(study(&whole, &["--quiet"]).status.success());
        outputs(&whole)
    })
}

/// The tiny study started in the background into `dir`, once it has finished three run
/// files (it must still be running then).
fn started_study(dir: &Path, extra: &[&str], stderr: Stdio) -> Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args(["study", dir.to_str().unwrap()])
        .args(extra)
        .args(TINY)
        .current_dir(root())
        .stderr(stderr)
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    while finished_files(dir) < 3 {
        assert!(child.try_wait().unwrap().is_none(), "stopped too late");
        std::thread::sleep(Duration::from_millis(2));
    }
    child
}

fn finished_files(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("runs")).map_or(0, |d| {
        d.flatten()
            .filter(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.ends_with(".mcap") && !n.contains(".partial")
            })
            .count()
    })
}

#[test]
fn a_study_writes_its_report_and_a_rerun_skips_every_finished_file() {
    let dir = scratch("study-whole");
    let o = study(&dir, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(err.contains("run sets, "), "progress lines: {err}");
    assert!(err.contains("experiment mutation-effect done (2/2 experiments)"));
    // the wall time of each experiment, for the performance budget
    let out = text(&o.stdout);
    assert!(out.contains("| wall-grid | 10 | 20 |"), "{out}");
    assert!(out.contains("| mutation-effect | 4 | 8 |"), "{out}");
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    for want in [
        "At scale 0.02",
        "## 1. wall-grid",
        "## 2. mutation-effect",
        "`runs/wall-grid-mg-room3.mcap`",
        "### Per world, first 4 generations",
        "### Mann-Whitney U, first 10 generations",
        "| `wall-grid-mg-room2` | `wall-grid-ug-room2` |",
        "grid.heading = \"relative\"",
        "### Mutation effect",
        "plots/wall-grid/wall-grid-mg-room1--wall-grid-ug-room1/best.svg",
        "gepbot study --out STUDY --scale 0.02 --only wall-grid",
    ] {
        assert!(report.contains(want), "REPORT.md lacks {want}");
    }
    assert!(
        !report.contains(dir.to_str().unwrap()),
        "only paths inside the folder"
    );
    let files = dir.join("plots/mutation-effect/all/mutation-effect.svg");
    assert!(files.exists());
    // again: nothing runs, the same report
    let before = outputs(&dir);
    let o = study(&dir, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("0 of 14 run set(s) to run"),
        "{}",
        text(&o.stderr)
    );
    assert_eq!(outputs(&dir), before);
}

#[test]
fn a_killed_study_continues_where_it_stopped_and_reports_the_same() {
    let dir = scratch("study-killed");
    let mut child = started_study(&dir, &[], Stdio::null());
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!dir.join("REPORT.md").exists());
    let kept = finished_files(&dir);
    // the report of a stopped study names what is missing
    let o = study(&dir, &["--report-only"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("not finished"),
        "{}",
        text(&o.stderr)
    );
    let o = study(&dir, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains(&format!("{} of 14 run set(s) to run", 14 - kept)),
        "{err}"
    );
    assert_eq!(outputs(&dir), uninterrupted());
}

/// A rerun of a study whose charts were hard-linked to its run files (as `cp -al` snapshots
/// leave them) replaces the charts' names, never the run files' bytes.
#[test]
fn a_rerun_never_writes_through_a_hard_link_in_plots() {
    let dir = scratch("study-hard-links");
    assert!(study(&dir, &["--quiet"]).status.success());
    let runs: Vec<PathBuf> = std::fs::read_dir(dir.join("runs"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    let mut charts = Vec::new();
    let mut stack = vec![dir.join("plots")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            } else {
                charts.push(e.path());
            }
        }
    }
    let before: Vec<Vec<u8>> = runs.iter().map(|r| std::fs::read(r).unwrap()).collect();
    for (chart, run) in charts.iter().zip(runs.iter().cycle()) {
        std::fs::remove_file(chart).unwrap();
        std::fs::hard_link(run, chart).unwrap();
    }
    assert!(study(&dir, &["--quiet"]).status.success());
    for (r, b) in runs.iter().zip(&before) {
        assert_eq!(&std::fs::read(r).unwrap(), b, "{} changed", r.display());
    }
    assert_eq!(outputs(&dir), uninterrupted());
}

/// Ten kill -9 in a row at seeded moments, each of the study started again on what the one
/// before left (partial files of run sets, hidden files of resumed ones, locks): every start
/// goes on, and the last, left to finish, writes the uninterrupted study's files.
#[test]
fn a_study_killed_ten_times_in_a_row_finishes_the_same() {
    let dir = scratch("study-ten-kills");
    let mut x: u64 = 2026;
    for kill in 0..10 {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let ms = 150 + (x >> 33) % 1200;
        let mut child = Command::new(env!("CARGO_BIN_EXE_gepbot"))
            .args(["study", dir.to_str().unwrap(), "--threads", "2", "--quiet"])
            .args(TINY)
            .current_dir(root())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(ms));
        let _ = child.kill();
        let o = child.wait_with_output().unwrap();
        // a start that ended before its kill ended well: with the report, or refused nothing
        assert!(
            o.status.code().is_none() || o.status.success(),
            "start {kill} (killed after {ms} ms): {}",
            text(&o.stderr)
        );
    }
    let o = study(&dir, &["--quiet"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(outputs(&dir), uninterrupted());
}

/// SIGINT stops the run sets running side by side: each keeps its partial file, the study
/// exits 130, and the same command finishes it with the uninterrupted study's files.
#[test]
fn an_interrupted_study_keeps_its_partial_files_and_finishes_the_same() {
    let dir = scratch("study-sigint");
    let child = started_study(&dir, &["--threads", "2"], Stdio::piped());
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("continues where it stopped"),
        "{}",
        text(&o.stderr)
    );
    assert!(!dir.join("REPORT.md").exists());
    let o = study(&dir, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(outputs(&dir), uninterrupted());
}

#[test]
fn a_file_of_another_config_is_refused() {
    let dir = scratch("study-foreign");
    let runs = dir.join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    // a wall-grid room 2 run at another size, where the study expects its own
    let o = gepbot(&[
        "evolve",
        "--config",
        "configs/wall-grid-mg.toml",
        "--world",
        "room2",
        "--runs",
        "2",
        "--generations",
        "3",
        "--quiet",
        "--out",
        runs.join("wall-grid-mg-room2.mcap").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = study(&dir, &[]);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    assert!(
        err.contains("wall-grid-mg-room2.mcap: made with another config")
            && err.contains("evolution.generations differs"),
        "{err}"
    );
    assert_eq!(finished_files(&dir), 1, "nothing ran");
    let o = gepbot(&["study", dir.to_str().unwrap(), "--only", "nosuch"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--only nosuch: no such experiment"));
}

#[test]
fn the_slurm_array_gives_the_local_report_byte_for_byte() {
    let local = scratch("study-local");
    assert!(study(&local, &["--quiet"]).status.success());
    let dir = scratch("study-slurm");
    let o = study(&dir, &["--slurm", "--shards", "2"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("28 task(s) for 14 run set(s)"));
    let script = std::fs::read_to_string(dir.join("study.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0-27"));
    assert!(script.contains("sbatch --dependency=afterok:\"$SLURM_ARRAY_JOB_ID\""));
    let tasks: Vec<&str> = script
        .lines()
        .filter(|l| l.contains(") evolve \"$D\"/runs/"))
        .collect();
    assert_eq!(tasks.len(), 28);
    assert!(
        tasks[0].starts_with(
            "0) evolve \"$D\"/runs/wall-grid-ug-room1.shard-0-of-2.mcap 0/2 --config "
        )
    );
    assert!(tasks[0].contains("--world room1") && tasks[0].contains("--generations 4"));
    let report = std::fs::read_to_string(dir.join("report.sbatch")).unwrap();
    assert!(report.contains("study --report-only"));
    assert!(report.contains("--scale 0.02 --only wall-grid mutation-effect"));
    // each task as Slurm would run it, with a stand-in sbatch that records the submission
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let log = dir.join("submitted");
    std::fs::write(
        bin.join("sbatch"),
        format!("#!/bin/sh\necho \"$@\" >> {}\n", log.display()),
    )
    .unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let chmod = Command::new("chmod")
        .args(["+x", bin.join("sbatch").to_str().unwrap()])
        .status()
        .unwrap();
    assert!(chmod.success());
    for k in 0..28 {
        let o = Command::new("bash")
            .arg(dir.join("study.sbatch"))
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_ARRAY_JOB_ID", "77")
            .env("PATH", &path)
            .current_dir("/")
            .output()
            .unwrap();
        assert!(o.status.success(), "task {k}: {}", text(&o.stderr));
    }
    let submitted = std::fs::read_to_string(&log).unwrap();
    assert_eq!(submitted.lines().count(), 1, "task 0 submits the report");
    assert!(submitted.contains("--dependency=afterok:77"));
    let o = Command::new("bash")
        .arg(dir.join("report.sbatch"))
        .current_dir("/")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(outputs(&dir), outputs(&local));
    // a second array after success has nothing to do
    let o = study(&dir, &["--slurm"]);
    assert!(o.status.success());
    assert!(text(&o.stdout).contains("every run set is finished"));
}

/// A study folder whose path would break out of the scripts' lines (a line break, an escape)
/// is refused in one line that names it, before any folder is made; a folder with a space
/// and a quote gets scripts that run and a `submit with: sbatch ...` hint that bash reads as
/// the script's path.
#[test]
fn slurm_paths_are_quoted_and_control_characters_refused() {
    let dir = scratch("study-slurm-paths");
    for (bad, shown) in [
        ("a\nb", r"a\nb"),
        ("c\u{1b}[31md", r"c\x1b[31md"),
        ("e\u{202e}f", r"e\u{202e}f"),
    ] {
        let evil = dir.join(bad);
        let o = study(&evil, &["--slurm"]);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        let e = text(&o.stderr);
        assert_eq!(e.trim_end().lines().count(), 1, "{e}");
        assert!(
            e.contains("control character") && e.contains(&format!("study-slurm-paths/{shown}")),
            "{e}"
        );
        assert!(
            !e.trim_end()
                .chars()
                .any(|c| c.is_control() || c == '\u{202e}'),
            "raw control text on stderr: {e:?}"
        );
        assert!(!evil.exists(), "{bad:?}: nothing is made");
    }
    let spaced = dir.join("my study's");
    let o = study(&spaced, &["--slurm"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let hint = out
        .trim_end()
        .split_once("submit with: sbatch ")
        .map(|(_, w)| w.to_string())
        .unwrap_or_else(|| panic!("{out}"));
    let script = spaced.join("study.sbatch");
    let o = Command::new("bash")
        .arg("-c")
        .arg(format!("[[ $(realpath {hint}) == $(realpath \"$0\") ]]"))
        .arg(&script)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "the hint {hint} is not the script's path"
    );
    let text_of = std::fs::read_to_string(&script).unwrap();
    assert!(text_of.contains(&format!("# Submit with: sbatch {hint}\n")));
    // task 1 of the array, as Slurm runs it: its file lands in the folder
    let o = Command::new("bash")
        .arg(&script)
        .env("SLURM_ARRAY_TASK_ID", "1")
        .current_dir("/")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
    let runs: Vec<_> = std::fs::read_dir(spaced.join("runs"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".mcap"))
        .collect();
    assert_eq!(runs.len(), 1, "{runs:?}");
    let o = Command::new("bash")
        .arg("-n")
        .arg(spaced.join("report.sbatch"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o.stderr));
}

/// The whole study at 2%: REPORT.md opens with every claim of the study's data file and its
/// verdict, and each chapter's section sets the study's values beside gepbot's.
#[test]
fn a_whole_study_sets_the_published_values_beside_its_own() {
    let dir = scratch("study-published");
    let o = gepbot(&["study", dir.to_str().unwrap(), "--scale", "0.02", "--quiet"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    let data =
        std::fs::read_to_string(root().join("crates/gepbot/data/study-values.toml")).unwrap();
    let checks = data.lines().filter(|l| *l == "config_check = true").count();
    let claims = data.lines().filter(|l| *l == "[[claim]]").count() - checks;
    assert!(
        claims >= 23 && checks == 1,
        "{claims} claims, {checks} config checks"
    );
    // the summary: one line per claim, each with a verdict and a link to its section
    let top = &report[..report.find("<a id=").unwrap()];
    assert!(top.contains("## The study's claims at a glance"));
    let lines: Vec<&str> = top
        .lines()
        .filter(|l| l.starts_with("| ") && l.contains("](#"))
        .collect();
    assert_eq!(lines.len(), claims, "{top}");
    let (mut hold, mut partly, mut not) = (0, 0, 0);
    for l in &lines {
        match () {
            _ if l.contains("**holds**") => hold += 1,
            _ if l.contains("**partly**") => partly += 1,
            _ if l.contains("**does not hold**") => not += 1,
            _ => panic!("no verdict: {l}"),
        }
        let id = l
            .rsplit("](#")
            .next()
            .unwrap()
            .trim_end_matches(" |")
            .trim_end_matches(')');
        assert!(
            report.contains(&format!("<a id=\"{id}\"></a>")),
            "no section {id}"
        );
    }
    assert!(
        top.contains(&format!(
            "Of {claims} claims: {hold} hold, {partly} hold partly, {not} do not hold."
        )),
        "{top}"
    );
    assert!(
        top.contains("95% Wilson interval") && top.contains("within 0.8-1.25"),
        "the rules are stated once at the top"
    );
    // the headline and the nearest reading: a claim that does not hold names one
    assert!(top.contains(
        "| chapter | the study's claim | headline | rows holding | verdict | nearest measured reading that would make it hold | section |"
    ));
    for l in lines.iter().filter(|l| !l.contains("**holds**")) {
        let cells: Vec<&str> = l.split(" | ").collect();
        assert!(!cells[5].trim().is_empty(), "no nearest reading: {l}");
    }
    // Table 4.1 is a config check, listed apart
    assert!(top.contains("Config checks, outside the tally"));
    // by default the study's own experiments only; REPORT.md says which ran and which not
    assert!(
        top.contains("Experiments run: 13 of the study's own. Not run, beyond the study: reality-gap, teams, neural (`--beyond` runs them"),
        "{top}"
    );
    assert!(!report.contains("<a id=\"teams\">") && !dir.join("runs/team-forage-1.mcap").exists());
    // a "study" column in the sections of chapters 3, 4 and 5
    for id in [
        "oa-ug",
        "wall-grid",
        "le-grid",
        "mutation-effect",
        "le-rg-cont",
    ] {
        let start = report.find(&format!("<a id=\"{id}\"></a>")).unwrap();
        let end = report[start + 1..]
            .find("<a id=")
            .map_or(report.len(), |e| start + 1 + e);
        let section = &report[start..end];
        assert!(
            section.contains("| claim | cite | measured | gepbot | study | verdict |"),
            "{id}: no study column"
        );
    }
    // Table 4.1's predicates are gepbot's own (cells times starts): they hold at any scale
    for (room, cells) in [("room1", 600), ("room3", 680), ("room5", 760)] {
        let row = format!(
            "| Table 4.1 ★ | success predicate: `wall-grid-mg-{room}` | {cells} | {cells} | holds |"
        );
        assert!(report.contains(&row), "{row}");
    }
}

/// `--json` prints the study's results, the data REPORT.md is written from: `--report-only
/// --json` over a finished folder prints the same JSON again and leaves the report's bytes,
/// and the JSON reads back as the library's `StudyResults`.
#[test]
fn json_prints_the_results_the_report_is_written_from() {
    let dir = scratch("study-json");
    let o = study(&dir, &["--json", "--quiet"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let printed = text(&o.stdout);
    let results: gepbot::reproduction::StudyResults =
        serde_json::from_str(&printed).expect("the results as JSON");
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    let ids: Vec<&str> = results.experiments.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, ["wall-grid", "mutation-effect"]);
    assert!(!results.claims.is_empty());
    for c in &results.claims {
        let verdict = format!("**{}**", c.verdict.word());
        let line = report
            .lines()
            .find(|l| l.contains(&format!("| {} |", c.text)));
        assert!(
            line.is_some_and(|l| l.contains(&verdict)),
            "REPORT.md lacks {} with {verdict}",
            c.text
        );
    }
    // a number of a table, in the report as the JSON has it
    let m = &results.experiments[1].mutation[0];
    let row = format!("| `{}` | {} | {:.3} |", m.run_set, m.mutants, m.positive.0);
    assert!(report.contains(&row), "REPORT.md lacks {row}");
    let before = std::fs::read(dir.join("REPORT.md")).unwrap();
    let o = study(&dir, &["--json", "--report-only"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(text(&o.stdout), printed, "stdout holds the JSON only");
    assert!(
        text(&o.stderr).contains("report: "),
        "the other lines on stderr"
    );
    assert_eq!(std::fs::read(dir.join("REPORT.md")).unwrap(), before);
}
