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
