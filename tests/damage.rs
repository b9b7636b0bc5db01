//! Damage is never hidden: a run a damaged chunk breaks is cut there, by every reader and in
//! the repaired file, and said PARTIAL by `report`, `generalize` and `replay`; a damaged
//! first chunk still yields the config from the file's metadata and attachment; bytes after
//! the end of a finished file are reported as such, never taken for a killed run.

use std::path::{Path, PathBuf};

use gep_runfile::{RunFile, each_message};

mod common;
use common::*;

/// Where the chunk holding the first message on `topic` (of generation `generation`, if
/// given) starts in `buf`.
fn chunk_of(buf: &[u8], topic: &str, generation: Option<u64>) -> usize {
    let mut at = None;
    each_message(buf, |m| {
        let g = serde_json::from_slice::<serde_json::Value>(m.data)?["generation"].as_u64();
        if at.is_none() && m.topic == topic && generation.is_none_or(|want| g == Some(want)) {
            at = Some(m.offset as usize);
        }
        Ok(())
    })
    .unwrap();
    at.unwrap_or_else(|| panic!("no chunk holds {topic} {generation:?}"))
}

/// `file` with one bit flipped inside the chunk at `chunk` (in its compressed records),
/// written to `dir/name`.
fn flip_in_chunk(file: &Path, chunk: usize, dir: &Path, name: &str) -> PathBuf {
    let mut buf = std::fs::read(file).unwrap();
    let len = u64::from_le_bytes(buf[chunk + 1..chunk + 9].try_into().unwrap()) as usize;
    buf[chunk + 9 + len * 3 / 4] ^= 1 << 4;
    let out = dir.join(name);
    std::fs::write(&out, &buf).unwrap();
    out
}

/// The smoke config evolved with a fixed clock into `dir/smoke.mcap`.
fn smoke(dir: &Path) -> PathBuf {
    evolve_fixed_clock("configs/smoke.toml", &dir.join("smoke.mcap"), &[])
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs gepbot, which must succeed; its stdout and stderr.
fn ok(args: &[&str]) -> (String, String) {
    let o = gepbot(args);
    assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
    (text(&o.stdout), text(&o.stderr))
}

/// Run 0's last generation lost to a damaged chunk: its population and summary survive but
/// no longer close the run. Every reader cuts the run there, repair says so and writes only
/// the generations before the cut, and report, generalize and replay say PARTIAL for it, of
/// the damaged file and of the repaired one.
#[test]
fn a_run_cut_by_a_dropped_chunk_is_partial_everywhere_repaired_included() {
    let dir = scratch("damage-cut");
    let file = smoke(&dir);
    let whole = read_run(&file);
    let last = whole.run(0).unwrap().generations.len() - 1;
    let buf = std::fs::read(&file).unwrap();
    let at = chunk_of(&buf, "/run0/evolution", Some(last as u64));
    let bad = flip_in_chunk(&file, at, &dir, "bad.mcap");
    let cut = format!("cut at generation {last} by a damaged chunk at byte {at}");
    let partial = format!("run 0 ends early, after {last} generation(s) ({cut}");

    let fixed = dir.join("fixed.mcap");
    let (out, _) = ok(&["repair", path(&bad), "--out", path(&fixed)]);
    assert!(
        out.contains(&format!("1 of 2 run(s) finished; run 0 {cut}")),
        "{out}"
    );
    // the repaired file holds what the reader uses: run 0 without its end, run 1 whole
    let f = read_run(&fixed);
    let r0 = f.run(0).unwrap();
    assert_eq!(r0.generations.len(), last);
    assert!(r0.summary.is_none() && r0.population.is_none());
    assert_eq!(r0.cut.as_ref().map(|c| c.generation), Some(last));
    let record = f
        .repaired
        .as_ref()
        .expect("the repaired file records its repair");
    assert_eq!(record.dropped.len(), 1);
    assert_eq!(record.dropped[0].offset, at as u64);
    assert_eq!(f.run(1).unwrap().summary, whole.run(1).unwrap().summary);
    let topics = message_json(&fixed);
    for gone in ["/run0/summary", "/run0/population", "/run0/robot"] {
        assert!(!topics.contains_key(gone), "{gone} is in the repaired file");
    }
    assert!(topics.contains_key("/run1/summary"));

    for (which, f) in [("damaged", &bad), ("repaired", &fixed)] {
        let (out, err) = ok(&["report", path(f)]);
        assert!(
            out.contains("PARTIAL:") && out.contains(&partial),
            "{which}: {out}"
        );
        assert!(err.contains(&partial), "{which}: {err}");
        let (out, err) = ok(&["generalize", path(f), "--world", "room3"]);
        assert!(
            out.contains(&format!("PARTIAL: {}: {partial}", f.display())),
            "{which}: {out}"
        );
        assert!(err.contains(&partial), "{which}: {err}");
        let (out, err) = ok(&["replay", path(f)]);
        assert!(
            out.contains("PARTIAL:") && out.contains(&partial),
            "{which}: {out}"
        );
        assert!(err.contains(&partial), "{which}: {err}");
        assert!(
            !err.contains("killed"),
            "{which}: damage is not a kill: {err}"
        );
        let (_, err) = ok(&["export", path(f), "--lang", "c"]);
        assert!(err.contains(&partial), "{which}: {err}");
        // the run not cut is replayed without a word of it
        let (out, _) = ok(&["replay", path(f), "--run", "1"]);
        assert!(!out.contains("PARTIAL"), "{which}: {out}");
    }
    let (out, _) = ok(&["report", path(&fixed), "--json"]);
    assert!(out.contains(&partial), "{out}");
}

/// Run 0's population lost to a damaged chunk (its summary is in the next one): the run is
/// cut after its last generation, repair claims one finished run, and generalize, which
/// tests the final populations, says that run 0's is not among them.
#[test]
fn a_lost_final_population_is_not_silently_left_out() {
    let dir = scratch("damage-population");
    let file = smoke(&dir);
    let buf = std::fs::read(&file).unwrap();
    let at = chunk_of(&buf, "/run0/population", None);
    assert_ne!(
        at,
        chunk_of(&buf, "/run0/summary", None),
        "the population's chunk is not the summary's: losing it leaves the summary"
    );
    let bad = flip_in_chunk(&file, at, &dir, "bad.mcap");
    let generations = read_run(&file).run(0).unwrap().generations.len();
    let fixed = dir.join("fixed.mcap");
    let (out, _) = ok(&["repair", path(&bad), "--out", path(&fixed)]);
    let cut = format!("run 0 cut at generation {generations} by a damaged chunk at byte {at}");
    assert!(
        out.contains(&format!("1 of 2 run(s) finished; {cut}")),
        "{out}"
    );
    let (out, _) = ok(&["generalize", path(&fixed), "--world", "room3"]);
    assert!(
        out.contains("40 controllers"),
        "one run's population: {out}"
    );
    assert!(
        out.contains(&format!(
            "PARTIAL: {}: run 0 ends early, after {generations} generation(s)",
            fixed.display()
        )),
        "{out}"
    );
    let (out, _) = ok(&["generalize", path(&fixed), "--world", "room3", "--json"]);
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["runs"], 1);
    assert!(
        j["incomplete"][0]
            .as_str()
            .unwrap()
            .contains("run 0 ends early")
    );
}

/// One flipped bit in the first chunk, the one holding the config message: the config is
/// still in the metadata and the attachment, so every command reads the file, and repair
/// keeps every record the damage did not cover.
#[test]
fn a_damaged_first_chunk_still_yields_the_config_and_every_chunk_after_it() {
    let dir = scratch("damage-first");
    let file = smoke(&dir);
    let buf = std::fs::read(&file).unwrap();
    let at = chunk_of(&buf, "/gepbot/config", None);
    let bad = flip_in_chunk(&file, at, &dir, "bad.mcap");
    let (out, err) = ok(&["report", path(&bad)]);
    assert!(
        err.contains("damaged:") && err.contains(&format!("at byte {at}")),
        "{err}"
    );
    let (clean, _) = ok(&["report", path(&file)]);
    // the same statistics, and a line for the damage
    let table = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| !l.starts_with("PARTIAL"))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(table(&out), table(&clean));
    let (out, _) = ok(&["replay", path(&bad), "--run", "1"]);
    assert!(out.contains("identical"), "{out}");
    let (out, _) = ok(&["export", path(&bad), "--lang", "c"]);
    assert!(out.contains("int"), "{out}");
    let fixed = dir.join("fixed.mcap");
    let (out, _) = ok(&["repair", path(&bad), "--out", path(&fixed)]);
    assert!(
        out.contains("2 of 2 run(s) finished") && out.contains("dropped:"),
        "{out}"
    );
    // the repaired file is the original again, record for record
    assert_eq!(message_json(&fixed), message_json(&file));
    assert_eq!(read_run(&fixed).config, read_run(&file).config);
}

/// A finished file followed by 50 MB of junk: every reader says how many bytes follow its
/// end and ignores them; none calls it killed, none reads them.
#[test]
fn bytes_after_a_finished_file_are_reported_never_called_killed() {
    let dir = scratch("damage-trailing");
    let file = smoke(&dir);
    let mut buf = std::fs::read(&file).unwrap();
    buf.resize(buf.len() + (50 << 20), 0);
    let junk = dir.join("junk.mcap");
    std::fs::write(&junk, &buf).unwrap();
    let note = format!(
        "{}: 52428800 bytes after the end of the finished file (ignored)",
        junk.display()
    );
    let (out, err) = ok(&["report", path(&junk)]);
    assert!(err.contains(&note), "{err}");
    assert!(
        !out.contains("PARTIAL") && !err.contains("partial"),
        "{out}{err}"
    );
    assert_eq!(out, ok(&["report", path(&file)]).0, "the same statistics");
    let (out, err) = ok(&["replay", path(&junk)]);
    assert!(err.contains(&note), "{err}");
    assert!(
        !err.contains("killed") && !err.contains("ends early"),
        "{err}"
    );
    assert!(!out.contains("PARTIAL"), "{out}");
    let (_, err) = ok(&["generalize", path(&junk), "--world", "room3"]);
    assert!(err.contains(&note), "{err}");
    let (_, err) = ok(&["export", path(&junk), "--lang", "c"]);
    assert!(err.contains(&note), "{err}");
    let fixed = dir.join("fixed.mcap");
    let (out, _) = ok(&["repair", path(&junk), "--out", path(&fixed)]);
    assert!(out.contains(&note) && !out.contains("ended early"), "{out}");
    assert_eq!(message_json(&fixed), message_json(&file));
    assert_eq!(
        RunFile::read(&fixed).unwrap().repaired.unwrap().trailing,
        50 << 20
    );
}
