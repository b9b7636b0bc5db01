//! Round trips of every record, killed files read back, repair.

use std::path::PathBuf;

use gep_core::{Alphabet, Chromosome, Genome, Linking, Prng, TerminalKind};
use rand::SeedableRng;

use crate::records::*;
use crate::scene;
use crate::topics::{RunTopic, SceneTopic, run_prefix};
use crate::{RunFile, RunWriter, Sink, each_message};

/// A scratch path unique to this test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gep-runfile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn chromosome(seed: u64) -> Chromosome {
    let a = Alphabet::builder()
        .function("+", 2)
        .terminal("x", TerminalKind::Input)
        .build()
        .unwrap();
    let genome = Genome::new(a, 4, 2, Linking::Independent).unwrap();
    Chromosome::random(&genome, &mut Prng::seed_from_u64(seed))
}

fn config() -> ConfigMessage {
    ConfigMessage {
        timestamp: Time::default(),
        config: "runs = 2\n".into(),
        name: "test".into(),
        version: "0".into(),
        seeds: vec![(0, 11), (1, 22)],
        started_unix: 1_700_000_000,
    }
}

fn generation(run: usize, g: usize) -> GenerationMessage {
    GenerationMessage {
        timestamp: Time::from_secs(g as f64),
        run,
        seed: [11, 22][run],
        generation: g,
        best: 10.0 * g as f64 + run as f64,
        mean: 1.5,
        median: 1.25,
        worst: -0.5,
        evaluations: 100 * (g as u64 + 1),
        computed: 90,
        mean_size: 7.25,
        terminal_roots: 3,
        successes: g,
        best_orf_lengths: vec![3, 1],
        linker_usage: vec![4, 5],
        linker_usage_successful: vec![1, 0],
        mutation_effect: Some(EffectMessage {
            positive: 1,
            neutral: 2,
            negative: 3,
            mean_effect: -0.125,
        }),
    }
}

fn best(run: usize, g: usize) -> BestMessage {
    BestMessage {
        timestamp: Time::from_secs(g as f64),
        run,
        generation: g,
        fitness: 10.0 * g as f64,
        karva: "+xx".into(),
        expression: "(x + x)".into(),
        chromosome: chromosome(g as u64),
    }
}

fn population(run: usize) -> PopulationMessage {
    PopulationMessage {
        timestamp: Time::from_secs(2.0),
        run,
        generation: 2,
        chromosomes: vec![chromosome(1), chromosome(2)],
        fitness: vec![1.0, 2.0],
        sizes: vec![3, 5],
    }
}

fn summary(run: usize) -> SummaryMessage {
    SummaryMessage {
        timestamp: Time::from_secs(2.0),
        run,
        seed: [11, 22][run],
        best: 20.0,
        generations: 3,
        evaluations: 300,
        computed: 270,
        first_success: Some(1),
        evaluations_to_success: Some(200),
        tests: vec![("room2".into(), 0.5)],
        gene_use: vec![10, 20],
        interrupted: false,
    }
}

/// Writes run 0 whole and run 1 up to generation 1 without its end; returns the file's
/// length after each flushed chunk.
fn write(path: &std::path::Path) -> Vec<u64> {
    // written in place (as a run's partial file is), so that its length after each chunk shows
    let _ = std::fs::remove_file(path);
    let file = std::fs::File::create(path).unwrap();
    let mut w = RunWriter::create_in(file, path, &config()).unwrap();
    let mut ends = vec![std::fs::metadata(path).unwrap().len()];
    for run in 0..2 {
        let last = if run == 0 { 3 } else { 2 };
        for g in 0..last {
            w.record(&RunTopic::Evolution.of(run), g as u64, &generation(run, g))
                .unwrap();
            w.record(&RunTopic::Best.of(run), g as u64, &best(run, g))
                .unwrap();
            w.flush().unwrap();
            ends.push(std::fs::metadata(path).unwrap().len());
        }
        if run == 0 {
            w.record(&RunTopic::Population.of(run), 2, &population(run))
                .unwrap();
            let prefix = run_prefix(run);
            let t = Time::from_secs(12.0);
            let arena = scene::arena(&[(0.0, 0.0, 1.0, 2.0)], &[(1.0, 1.0, 0.5)], &[]);
            w.record(&SceneTopic::Arena.of(&prefix), 0, &arena).unwrap();
            let robot = scene::robot(t, "robot", (1.0, 2.0, 0.5), 0.3, &[(0.1, 0.3, 0.7)]);
            w.record(&SceneTopic::Robot.of(&prefix), 1, &robot).unwrap();
            let tf = scene::transform(t, "run0_robot", 1.0, 2.0, 0.5);
            w.record(&SceneTopic::Transform.of(&prefix), 1, &tf)
                .unwrap();
            w.record(&RunTopic::Summary.of(run), 2, &summary(run))
                .unwrap();
            w.flush().unwrap();
            ends.push(std::fs::metadata(path).unwrap().len());
        }
    }
    w.finish(1_700_000_100, false).unwrap();
    ends
}

#[test]
fn every_record_reads_back_as_written() {
    let path = scratch("round-trip.mcap");
    write(&path);
    let f = RunFile::read(&path).unwrap();
    assert!(!f.truncated);
    assert_eq!(f.config, config());
    assert_eq!(f.runs.len(), 2);
    let r0 = f.run(0).unwrap();
    assert_eq!(r0.seed, 11);
    assert_eq!(
        r0.generations,
        (0..3).map(|g| generation(0, g)).collect::<Vec<_>>()
    );
    assert_eq!(r0.best, (0..3).map(|g| best(0, g)).collect::<Vec<_>>());
    assert_eq!(r0.population, Some(population(0)));
    assert_eq!(r0.summary, Some(summary(0)));
    let r1 = f.run(1).unwrap();
    assert_eq!(r1.generations.len(), 2);
    assert!(r1.summary.is_none());
    assert!(f.run(2).is_err());
    // without chromosomes: the population keeps its fitness and sizes only
    let lean = RunFile::read_parts(&path, false).unwrap();
    let p = lean.run(0).unwrap().population.clone().unwrap();
    assert!(p.chromosomes.is_empty() && lean.run(0).unwrap().best.is_empty());
    assert_eq!(
        (p.fitness, p.sizes),
        (population(0).fitness, population(0).sizes)
    );
    assert_eq!(RunFile::read_config(&path).unwrap(), config());
}

#[test]
fn scene_messages_read_back_and_declare_foxglove_schemas() {
    let path = scratch("scene.mcap");
    write(&path);
    let buf = std::fs::read(&path).unwrap();
    let mut seen = Vec::new();
    each_message(&buf, |m| {
        if m.topic == "/run0/robot" {
            let u: scene::SceneUpdate = serde_json::from_slice(m.data)?;
            assert_eq!(u.entities[0].lines[0].points.len(), 2);
            assert_eq!(u.entities[0].id, "robot");
        }
        if m.topic == "/run0/tf" {
            let t: scene::FrameTransform = serde_json::from_slice(m.data)?;
            assert_eq!(t.child_frame_id, "run0_robot");
        }
        seen.push((m.topic.to_string(), m.schema.to_string()));
        Ok(())
    })
    .unwrap();
    assert!(seen.contains(&("/run0/arena".into(), "foxglove.SceneUpdate".into())));
    assert!(seen.contains(&("/run0/tf".into(), "foxglove.FrameTransform".into())));
    assert!(seen.contains(&("/run1/evolution".into(), "gepbot.Generation".into())));
}

#[test]
fn a_killed_file_keeps_every_finished_chunk() {
    let path = scratch("killed.mcap");
    let ends = write(&path);
    let whole = std::fs::read(&path).unwrap();
    // cut inside the chunk after run 0's second generation: two generations remain
    let cut = (ends[2] + ends[3]) as usize / 2;
    let f = RunFile::from_bytes(&whole[..cut]).unwrap();
    assert!(f.truncated);
    assert_eq!(f.run(0).unwrap().generations.len(), 2);
    assert!(f.run(0).unwrap().summary.is_none());
    // every prefix reads without a panic, as far as it goes
    for n in (0..whole.len()).step_by(97) {
        if let Ok(f) = RunFile::from_bytes(&whole[..n]) {
            assert!(f.runs.iter().all(|r| r.generations.len() <= 3));
        }
    }
}

#[test]
fn repair_makes_a_killed_file_whole() {
    let path = scratch("to-repair.partial.mcap");
    let ends = write(&path);
    let whole = std::fs::read(&path).unwrap();
    std::fs::write(&path, &whole[..ends[4] as usize + 10]).unwrap();
    let out = crate::repair::repaired_path(&path);
    let _ = std::fs::remove_file(&out);
    let r = crate::repair::repair(&path, &out, false).unwrap();
    assert!(r.truncated);
    assert_eq!((r.finished, r.runs), (1, 2));
    let fixed = std::fs::read(&out).unwrap();
    assert!(
        fixed.ends_with(mcap::MAGIC),
        "a finished file ends with the magic"
    );
    let f = RunFile::from_bytes(&fixed).unwrap();
    assert!(!f.truncated);
    assert_eq!(f.run(0).unwrap().summary, Some(summary(0)));
    assert_eq!(
        f.run(0).unwrap().best,
        (0..3).map(|g| best(0, g)).collect::<Vec<_>>()
    );
    // the repaired file is never replaced without force
    assert!(crate::repair::repair(&path, &out, false).is_err());
}

#[test]
fn a_foreign_file_is_refused_in_one_line() {
    let e = RunFile::from_bytes(b"not an mcap file")
        .unwrap_err()
        .to_string();
    assert!(e.contains("not an MCAP file") && !e.contains('\n'), "{e}");
}

/// A message as (topic, bytes).
type Raw = (String, Vec<u8>);

/// The messages of a file, and what its reading found.
fn messages(buf: &[u8]) -> anyhow::Result<(Vec<Raw>, crate::Scan)> {
    let mut out = Vec::new();
    let scan = each_message(buf, |m| {
        out.push((m.topic.to_string(), m.data.to_vec()));
        Ok(())
    })?;
    Ok((out, scan))
}

#[test]
fn a_finished_file_reads_without_damage() {
    let path = scratch("clean.mcap");
    write(&path);
    let (_, scan) = messages(&std::fs::read(&path).unwrap()).unwrap();
    assert_eq!(scan, crate::Scan::default());
}

#[test]
fn a_flipped_bit_in_a_chunk_is_reported_and_the_chunks_after_it_kept() {
    let path = scratch("flipped.mcap");
    let ends = write(&path);
    let mut buf = std::fs::read(&path).unwrap();
    // inside the chunk of run 0's generation 1, in its compressed records
    let at = (ends[1] + ends[2]) as usize / 2;
    buf[at] ^= 1 << 5;
    let f = RunFile::from_bytes(&buf).unwrap();
    assert!(!f.truncated, "damaged inside, not killed");
    assert_eq!(f.damaged.len(), 1, "{:?}", f.damaged);
    assert_eq!(f.damaged[0].offset, ends[1], "the damaged chunk's offset");
    // the run with a hole is cut at it (its later generations, population and summary no
    // longer describe one run); the chunks after the damaged one are read, so run 1 is whole
    let r0 = f.run(0).unwrap();
    let gens: Vec<usize> = r0.generations.iter().map(|g| g.generation).collect();
    assert_eq!(gens, [0]);
    assert!(r0.best.len() == 1 && r0.population.is_none() && r0.summary.is_none());
    assert_eq!(f.run(1).unwrap().generations.len(), 2);
    // the messages after the damage are all there for repair to keep
    let (got, _) = messages(&buf).unwrap();
    assert!(got.iter().any(|(t, _)| t == "/run0/summary"));
}

#[test]
fn zeroed_bytes_in_the_middle_lose_only_what_they_cover() {
    let path = scratch("zeroed.mcap");
    let ends = write(&path);
    let mut buf = std::fs::read(&path).unwrap();
    // the whole chunk of run 0's generation 1, framing included
    buf[ends[1] as usize..ends[2] as usize].fill(0);
    let f = RunFile::from_bytes(&buf).unwrap();
    assert!(!f.truncated);
    assert_eq!(f.damaged.len(), 1, "{:?}", f.damaged);
    assert_eq!(
        (f.damaged[0].offset, f.damaged[0].bytes),
        (ends[1], ends[2] - ends[1])
    );
    assert_eq!(f.run(0).unwrap().generations.len(), 1, "cut at the hole");
    assert_eq!(f.run(1).unwrap().generations.len(), 2);
    // repair keeps what checks out, says what it dropped, and never calls it killed
    let out = scratch("zeroed.repaired.mcap");
    let _ = std::fs::remove_file(&out);
    std::fs::write(&path, &buf).unwrap();
    let r = crate::repair::repair(&path, &out, false).unwrap();
    assert!(!r.truncated);
    assert_eq!(r.dropped, f.damaged);
    let fixed = RunFile::read(&out).unwrap();
    assert!(
        fixed.damaged.is_empty() && !fixed.truncated,
        "the repaired file checks out"
    );
    assert_eq!(fixed.runs.len(), 2);
    assert_eq!(
        fixed.run(0).unwrap().generations,
        f.run(0).unwrap().generations
    );
}

#[test]
fn no_bit_flip_changes_a_record_unnoticed() {
    let path = scratch("fuzz.mcap");
    write(&path);
    let clean = std::fs::read(&path).unwrap();
    let (want, _) = messages(&clean).unwrap();
    let mut reported = 0;
    for at in 0..clean.len() {
        for bit in [0u8, 3, 7] {
            let mut buf = clean.clone();
            buf[at] ^= 1 << bit;
            match messages(&buf) {
                Err(_) => reported += 1,
                Ok((got, scan)) if scan.truncated || !scan.damaged.is_empty() => {
                    reported += 1;
                    // what is kept is what was written, in order
                    let mut rest = want.iter();
                    for m in &got {
                        assert!(
                            rest.any(|w| w == m),
                            "byte {at} bit {bit}: a record changed"
                        );
                    }
                }
                Ok((got, _)) => assert_eq!(got, want, "byte {at} bit {bit}: changed unnoticed"),
            }
        }
    }
    assert!(
        reported > clean.len(),
        "most flips are reported ({reported})"
    );
}

/// Bytes allocated by this thread (every test runs on a thread of its own).
mod counting {
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    thread_local! {
        static ALLOCATED: Cell<u64> = const { Cell::new(0) };
    }

    /// The system allocator, counting the bytes each thread asks for.
    pub struct Counting;

    fn count(bytes: usize) {
        let _ = ALLOCATED.try_with(|a| a.set(a.get() + bytes as u64));
    }

    // SAFETY: every call is the system allocator's, with the same arguments
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            count(layout.size());
            unsafe { System.alloc(layout) }
        }
        unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
            count(layout.size());
            unsafe { System.alloc_zeroed(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            unsafe { System.dealloc(ptr, layout) }
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
            count(new_size);
            unsafe { System.realloc(ptr, layout, new_size) }
        }
    }

    #[global_allocator]
    static COUNTING: Counting = Counting;

    /// Bytes `f` allocated on this thread.
    pub fn allocated_by<T>(f: impl FnOnce() -> T) -> (T, u64) {
        let before = ALLOCATED.with(Cell::get);
        let out = f();
        (out, ALLOCATED.with(Cell::get) - before)
    }
}

/// Where the chunk holding the first message on `topic` (with `generation`, if given) starts.
fn chunk_of(buf: &[u8], topic: &str, generation: Option<usize>) -> usize {
    let mut at = None;
    each_message(buf, |m| {
        let g = serde_json::from_slice::<serde_json::Value>(m.data)?["generation"].as_u64();
        if at.is_none() && m.topic == topic && generation.is_none_or(|want| g == Some(want as u64))
        {
            at = Some(m.offset as usize);
        }
        Ok(())
    })
    .unwrap();
    at.unwrap_or_else(|| panic!("no chunk holds {topic} {generation:?}"))
}

/// `buf` with one bit flipped in the middle of the chunk at `chunk` (in its compressed
/// records).
fn flipped(buf: &[u8], chunk: usize) -> Vec<u8> {
    let len = u64::from_le_bytes(buf[chunk + 1..chunk + 9].try_into().unwrap()) as usize;
    let mut out = buf.to_vec();
    out[chunk + 9 + len * 3 / 4] ^= 1 << 4;
    out
}

/// Repairs `buf` (written to `name`) into `name`.repaired.mcap; the report and the repaired
/// file read back.
fn repaired(name: &str, buf: &[u8]) -> (crate::repair::Repaired, RunFile, Vec<Raw>) {
    let path = scratch(name);
    std::fs::write(&path, buf).unwrap();
    let out = crate::repair::repaired_path(&path);
    let _ = std::fs::remove_file(&out);
    let r = crate::repair::repair(&path, &out, false).unwrap();
    let fixed = std::fs::read(&out).unwrap();
    let (kept, scan) = messages(&fixed).unwrap();
    assert!(scan.damaged.is_empty() && !scan.truncated && scan.trailing == 0);
    (r, RunFile::from_bytes(&fixed).unwrap(), kept)
}

#[test]
fn a_run_whose_last_generation_is_damaged_is_cut_and_repaired_cut() {
    let path = scratch("last-generation.mcap");
    write(&path);
    let clean = std::fs::read(&path).unwrap();
    let at = chunk_of(&clean, "/run0/evolution", Some(2));
    let buf = flipped(&clean, at);
    // the run's end is intact, but it does not close the generations kept: not claimed
    let f = RunFile::from_bytes(&buf).unwrap();
    let r0 = f.run(0).unwrap();
    assert_eq!(r0.generations.len(), 2);
    assert!(r0.summary.is_none() && r0.population.is_none());
    let cut = crate::Cut {
        generation: 2,
        damage: Some(at as u64),
        repaired: false,
    };
    assert_eq!(r0.cut, Some(cut.clone()));
    assert_eq!(
        cut.to_string(),
        format!("cut at generation 2 by a damaged chunk at byte {at}")
    );
    assert!(f.run(1).unwrap().cut.is_none(), "run 1 is only unfinished");
    // the repaired file holds what the reader uses, and says what was dropped and cut
    let (r, fixed, kept) = repaired("last-generation.partial.mcap", &buf);
    assert_eq!((r.finished, r.runs), (0, 2));
    assert_eq!(r.cut, vec![(0, cut.clone())]);
    let fr0 = fixed.run(0).unwrap();
    assert_eq!(fr0.generations, r0.generations);
    assert!(fr0.summary.is_none() && fr0.population.is_none());
    let repaired_cut = crate::Cut {
        repaired: true,
        ..cut.clone()
    };
    assert_eq!(fr0.cut, Some(repaired_cut.clone()));
    assert!(
        repaired_cut
            .to_string()
            .ends_with("of the file it was repaired from")
    );
    let record = fixed.repaired.clone().expect("a repaired file says so");
    assert_eq!(record.dropped, f.damaged);
    assert_eq!(record.cut, vec![(0, cut)]);
    assert!(!record.ended_early);
    for gone in [
        "/run0/population",
        "/run0/summary",
        "/run0/arena",
        "/run0/robot",
    ] {
        assert!(kept.iter().all(|(t, _)| t != gone), "{gone} was kept");
    }
    // run 1, not cut, is copied whole
    assert_eq!(
        fixed.run(1).unwrap().generations,
        f.run(1).unwrap().generations
    );
}

#[test]
fn a_run_whose_end_is_damaged_is_cut_where_its_generations_end() {
    let path = scratch("end.mcap");
    write(&path);
    let clean = std::fs::read(&path).unwrap();
    let at = chunk_of(&clean, "/run0/summary", None);
    let f = RunFile::from_bytes(&flipped(&clean, at)).unwrap();
    let r0 = f.run(0).unwrap();
    assert_eq!(r0.generations.len(), 3, "every generation is kept");
    assert_eq!(
        r0.cut,
        Some(crate::Cut {
            generation: 3,
            damage: Some(at as u64),
            repaired: false
        })
    );
    // a killed run without damage after it is not cut
    assert!(f.run(1).unwrap().cut.is_none());
    let (r, fixed, _) = repaired("end.partial.mcap", &flipped(&clean, at));
    assert_eq!(r.cut.len(), 1);
    assert!(
        fixed
            .run(0)
            .unwrap()
            .cut
            .as_ref()
            .is_some_and(|c| c.repaired)
    );
}

#[test]
fn a_damaged_config_chunk_leaves_the_config_in_the_header() {
    let path = scratch("header.mcap");
    write(&path);
    let clean = std::fs::read(&path).unwrap();
    let at = chunk_of(&clean, crate::topics::CONFIG, None);
    let buf = flipped(&clean, at);
    let (got, _) = messages(&buf).unwrap();
    assert!(got.iter().all(|(t, _)| t != crate::topics::CONFIG));
    let f = RunFile::from_bytes(&buf).unwrap();
    assert_eq!(f.config, config(), "from the metadata and the attachment");
    assert_eq!(f.damaged.len(), 1);
    assert_eq!(f.damaged[0].offset, at as u64);
    let whole = RunFile::from_bytes(&clean).unwrap();
    assert_eq!(f.runs.len(), 2);
    for (a, b) in f.runs.iter().zip(&whole.runs) {
        assert_eq!((&a.generations, &a.summary), (&b.generations, &b.summary));
    }
    let damaged = scratch("header-damaged.mcap");
    std::fs::write(&damaged, &buf).unwrap();
    assert_eq!(RunFile::read_config(&damaged).unwrap(), config());
    // repair keeps the config and every chunk after the damaged one
    let (r, fixed, kept) = repaired("header.partial.mcap", &buf);
    assert_eq!((r.finished, r.runs), (1, 2));
    assert_eq!(fixed.config, config());
    let (want, _) = messages(&clean).unwrap();
    assert_eq!(kept, want, "the repaired file holds every message again");
}

#[test]
fn bytes_after_a_finished_file_are_counted_never_read() {
    let path = scratch("trailing.mcap");
    write(&path);
    let clean = std::fs::read(&path).unwrap();
    let ((), alone) = counting::allocated_by(|| {
        RunFile::from_bytes(&clean).unwrap();
    });
    // xorshift bytes: every opcode, and lengths that land inside the file
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let junk: Vec<u8> = (0..50 << 20)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect();
    for tail in [vec![0u8; 50 << 20], junk, b"trailing text\n".to_vec()] {
        let mut buf = clean.clone();
        buf.extend_from_slice(&tail);
        let (f, with_tail) = counting::allocated_by(|| RunFile::from_bytes(&buf).unwrap());
        assert!(
            !f.truncated,
            "a finished file with bytes after it was not killed"
        );
        assert!(f.damaged.is_empty(), "{:?}", f.damaged);
        assert_eq!(f.trailing, tail.len() as u64);
        assert_eq!(f.runs.len(), 2);
        // nothing is allocated for the bytes after the end
        assert!(
            with_tail <= alone + 4096,
            "{with_tail} bytes allocated with {} bytes after the end, {alone} without",
            tail.len()
        );
        let (got, scan) = messages(&buf).unwrap();
        assert_eq!(scan.trailing, tail.len() as u64);
        assert_eq!(got, messages(&clean).unwrap().0);
    }
    let mut buf = clean.clone();
    buf.extend_from_slice(&[0; 4096]);
    let (r, fixed, _) = repaired("trailing.partial.mcap", &buf);
    assert!(!r.truncated && r.trailing == 4096);
    assert_eq!(fixed.repaired.unwrap().trailing, 4096);
    // a killed file with bytes after it is still a killed file
    let ends = {
        let p = scratch("trailing-killed.mcap");
        write(&p)
    };
    let mut killed = clean[..ends[3] as usize + 5].to_vec();
    killed.extend_from_slice(&[0; 4096]);
    assert!(RunFile::from_bytes(&killed).unwrap().truncated);
}
