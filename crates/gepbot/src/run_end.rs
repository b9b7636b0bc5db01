//! How a run ends: the summary record every run writes last (a GEP run's, a tree GP run's
//! and a network run's alike), and the observer that sees each generation before it.

use gep_core::GenerationRecord;
use gep_runfile::topics::RunTopic;
use gep_runfile::{Sink, SummaryMessage, Time};

/// Sees each generation of each run as it ends (run index, its record), from the thread that
/// ran it.
pub type Observer<'a> = &'a (dyn Fn(usize, &GenerationRecord) + Sync);

/// How a run ended, beside its last generation: what its summary records.
pub struct RunEnd {
    /// The generation and evaluations of the first success, if any.
    pub first_success: Option<(usize, u64)>,
    /// The best's fitness in each test world.
    pub tests: Vec<(String, f64)>,
    /// The steps each gene of the best drove in its replay.
    pub gene_use: Vec<usize>,
    /// Whether a signal stopped the run.
    pub interrupted: bool,
}

/// Writes run `k`'s summary (its seed, its `last` generation, how it `end`ed) and flushes.
pub fn write_summary(
    writer: &mut impl Sink,
    (k, seed): (usize, u64),
    last: &GenerationRecord,
    end: RunEnd,
) -> anyhow::Result<SummaryMessage> {
    let t = Time::from_secs(last.generation as f64);
    let summary = SummaryMessage {
        timestamp: t,
        run: k,
        seed,
        best: last.best,
        generations: last.generation + 1,
        evaluations: last.evaluations,
        computed: last.computed,
        first_success: end.first_success.map(|f| f.0),
        evaluations_to_success: end.first_success.map(|f| f.1),
        tests: end.tests,
        gene_use: end.gene_use,
        interrupted: end.interrupted,
    };
    writer.record(&RunTopic::Summary.of(k), t.nanos(), &summary)?;
    writer.flush()?;
    Ok(summary)
}
