//! Tree GP through `gepbot`: a GP run file replays to its recorded fitness, reports and
//! exports like a GEP one, is the same on any thread count, resumes identically, and its
//! config errors name the key.

mod common;
use common::*;

const SMALL: [&str; 4] = ["--runs", "2", "--population", "60"];

fn gp_run(dir: &std::path::Path, name: &str, config: &str, extra: &[&str]) -> std::path::PathBuf {
    evolve_config(dir, name, config, &[&SMALL[..], extra].concat())
}

#[test]
fn a_gp_run_replays_reports_and_exports_like_a_gep_run() {
    let dir = scratch("gp-run");
    let f = gp_run(
        &dir,
        "gp.mcap",
        "configs/wall-grid-gp.toml",
        &["--world", "room2", "--generations", "6"],
    );
    let path = f.to_str().unwrap();
    for run in ["0", "1"] {
        let o = gepbot(&["replay", path, "--run", run]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        let out = text(&o.stdout);
        assert!(out.contains("identical"), "{out}");
        assert!(
            out.contains("controller: "),
            "the tree as an expression: {out}"
        );
    }
    let run = read_run(&f);
    let best = &run.run(0).unwrap().best;
    assert_eq!(best.len(), 6);
    let expr = &best[5].expression;
    assert!(expr.contains('('), "{expr}");
    let o = gepbot(&["report", path]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = gepbot(&["export", path, "--lang", "python"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    // the continuous baseline too
    let f = gp_run(
        &dir,
        "oa.mcap",
        "configs/oa-gp.toml",
        &["--generations", "2"],
    );
    let o = gepbot(&["replay", f.to_str().unwrap()]);
    assert!(text(&o.stdout).contains("identical"), "{}", text(&o.stdout));
}

#[test]
fn a_gp_run_is_the_same_bytes_on_any_thread_count_and_resumes_identically() {
    let dir = scratch("gp-threads");
    let run = |name: &str, extra: &[&str]| {
        let args = [&SMALL[..], extra].concat();
        evolve_fixed_clock("configs/wall-grid-gp.toml", &dir.join(name), &args)
    };
    let six = ["--world", "room3", "--generations", "6"];
    let one = run("t1.mcap", &[&six[..], &["--threads", "1"]].concat());
    let two = run("t2.mcap", &[&six[..], &["--threads", "2"]].concat());
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&two).unwrap());
    // 3 generations, then resumed to 6: the records of an uninterrupted run
    let short = run("s.mcap", &["--world", "room3", "--generations", "3"]);
    let long = run(
        "l.mcap",
        &[&six[..], &["--resume", short.to_str().unwrap()]].concat(),
    );
    // message by message, byte for byte: resume copies the generations it continues verbatim
    let runs_only = |f: &std::path::Path| {
        let mut m = message_json(f);
        m.remove(gep_runfile::topics::CONFIG);
        m
    };
    assert!(!runs_only(&one).is_empty());
    assert_eq!(runs_only(&long), runs_only(&one));
}

#[test]
fn gp_config_errors_name_the_key() {
    let dir = scratch("gp-bad");
    let cases = [
        ("gp.init_depth=[2, 12]", "gp.init_depth"),
        ("gp.crossover=1.5", "gp.crossover"),
        ("algorithm.kind=\"unigenic\"", "[gp] is for algorithm kind"),
    ];
    for (set, want) in cases {
        let o = evolve_raw(
            "configs/wall-grid-gp.toml",
            &dir.join("x.mcap"),
            &["--set", set],
        );
        assert_eq!(o.status.code(), Some(2), "{set}");
        let err = text(&o.stderr);
        assert!(err.contains(want), "{set}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
