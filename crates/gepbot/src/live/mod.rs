//! The live view (`--live`): every message a run file receives, shown as it is written in
//! Foxglove (the `live` feature: [`Live`] is its server; without the feature `--live` is refused
//! by name).

use gep_runfile::Sink;

#[cfg(not(feature = "live"))]
mod absent;
#[cfg(feature = "live")]
mod server;

#[cfg(not(feature = "live"))]
pub use absent::Live;
#[cfg(feature = "live")]
pub use server::{EpisodeSink, Live};

/// Where `--live` listens when given no address.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Whether a run's best of fitness `best` is to be played in the live view: it beats the
/// best `shown` last (which it then becomes), or a client has connected since (`shown` falls
/// back while no one watches, so a newcomer sees the next best).
pub fn improves(live: &Live, shown: &mut f64, best: f64) -> bool {
    if !live.watched() {
        *shown = f64::NEG_INFINITY;
        return false;
    }
    let better = best > *shown;
    if better {
        *shown = best;
    }
    better
}

/// A run's sink that also hands every message to the live view, under `prefix` (the study's
/// run set; empty for `evolve`): the file gets the same bytes as without `--live`.
pub struct LiveTee<'a, S: Sink> {
    /// The run file's sink.
    pub inner: &'a mut S,
    /// The live view.
    pub live: &'a Live,
    /// Put before every topic.
    pub prefix: &'a str,
}

impl<S: Sink> Sink for LiveTee<'_, S> {
    fn raw(&mut self, topic: &str, schema: &str, log_ns: u64, data: Vec<u8>) -> anyhow::Result<()> {
        self.live
            .log(&format!("{}{topic}", self.prefix), schema, log_ns, &data);
        self.inner.raw(topic, schema, log_ns, data)
    }

    fn flush(&mut self) -> anyhow::Result<()> {
        self.inner.flush()
    }

    fn generation_written(&mut self) {
        self.inner.generation_written();
    }
}
