//! The live view's server: a Foxglove WebSocket server (the official SDK) that receives every
//! message a run file receives, on the same topics and schemas, as it is written, and plays
//! the current best controller's episode in a loop, in real time.

use std::collections::{BTreeMap, HashMap};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail};
use foxglove::websocket::ServerListener;
use foxglove::{Context, PartialMetadata, RawChannel, Schema, WebSocketServerHandle};
use gep_runfile::Sink;
use gep_runfile::topics::schema_text;

use super::DEFAULT_ADDR;
use crate::experiment::Task;
use crate::simulate::{replay_controllers, write_scene};

/// The messages (log times from the episode's start) shown again and again.
type Episode = Vec<Message>;

/// One message: topic, schema, log time (ns), JSON bytes.
type Message = (String, String, u64, Vec<u8>);

/// An episode being played: its messages, the next one, when this loop started.
struct Playing {
    messages: Episode,
    next: usize,
    since: Instant,
}

/// A running live view: the server, its channels and the episodes it plays.
pub struct Live {
    context: Arc<Context>,
    server: Mutex<Option<WebSocketServerHandle>>,
    channels: Mutex<HashMap<String, Arc<RawChannel>>>,
    playing: Arc<Mutex<BTreeMap<String, Playing>>>,
    stop: Arc<AtomicBool>,
    player: Mutex<Option<std::thread::JoinHandle<()>>>,
    started: Instant,
    port: u16,
    clients: Arc<Clients>,
}

/// How often at most a line about connections is printed: any local process can open
/// connections by the thousand, and each line would reach the terminal or the Slurm log.
const NOTICE_EVERY: Duration = Duration::from_secs(10);

/// A client connecting or leaving.
#[derive(Clone, Copy)]
enum Event {
    Connected,
    Disconnected,
}

/// The lines about connections, at most one per [`NOTICE_EVERY`]: the first event after a
/// quiet spell is shown at once; the events after it within the spell are counted and shown
/// as one line when it ends ("… and K more connections in the last 10 s"), which starts the
/// next spell.
#[derive(Default)]
struct Notices {
    /// When the last line was shown; `None` when no line was shown for a whole spell.
    shown: Option<Instant>,
    /// Connections not shown since.
    connected: usize,
    /// Disconnections not shown since.
    disconnected: usize,
}

impl Notices {
    /// The line to show for `event` at `now`, if any.
    fn event(&mut self, event: Event, now: Instant) -> Option<String> {
        if let Some(line) = self.flush(now, false) {
            // a spell just ended: its count is this spell's line, the event is counted in it
            self.count(event);
            return Some(line);
        }
        if self.shown.is_some() {
            self.count(event);
            return None;
        }
        self.shown = Some(now);
        Some(
            match event {
                Event::Connected => "live: a Foxglove client connected",
                Event::Disconnected => "live: a Foxglove client disconnected; evolution goes on",
            }
            .to_string(),
        )
    }

    /// Counts `event` in the spell.
    fn count(&mut self, event: Event) {
        match event {
            Event::Connected => self.connected += 1,
            Event::Disconnected => self.disconnected += 1,
        }
    }

    /// The line of the counted events once the spell has ended at `now` (or always, with
    /// `end`: the server stops), if any.
    fn flush(&mut self, now: Instant, end: bool) -> Option<String> {
        let since = self.shown?;
        let spell = now.saturating_duration_since(since);
        if spell < NOTICE_EVERY && !end {
            return None;
        }
        let (c, d) = (self.connected, self.disconnected);
        self.connected = 0;
        self.disconnected = 0;
        if c + d == 0 {
            self.shown = None;
            return None;
        }
        self.shown = Some(now);
        let plural = |n: usize| if n == 1 { "" } else { "s" };
        let what = match (c, d) {
            (0, d) => format!("{d} more disconnection{}", plural(d)),
            (c, 0) => format!("{c} more Foxglove connection{}", plural(c)),
            (c, d) => format!(
                "{c} more Foxglove connection{}, {d} disconnection{}",
                plural(c),
                plural(d)
            ),
        };
        Some(format!(
            "live: … and {what} in the last {} s",
            spell.as_secs_f64().ceil().max(1.0)
        ))
    }
}

/// Says when a Foxglove app connects and leaves, at most one line per [`NOTICE_EVERY`]
/// ([`Notices`]).
struct Clients {
    quiet: bool,
    notices: Mutex<Notices>,
}

impl Clients {
    /// Prints `line` unless quiet.
    fn say(&self, line: Option<String>) {
        if let Some(line) = line.filter(|_| !self.quiet) {
            eprintln!("{line}");
        }
    }

    /// Shows `event` if it is the first of a spell.
    fn event(&self, event: Event) {
        let line = self
            .notices
            .lock()
            .ok()
            .and_then(|mut n| n.event(event, Instant::now()));
        self.say(line);
    }

    /// Shows the count of a spell that has ended (or, with `end`, of the last one).
    fn flush(&self, end: bool) {
        let line = self
            .notices
            .lock()
            .ok()
            .and_then(|mut n| n.flush(Instant::now(), end));
        self.say(line);
    }
}

impl ServerListener for Clients {
    fn on_client_connect(&self) {
        self.event(Event::Connected);
    }

    fn on_client_disconnect(&self) {
        self.event(Event::Disconnected);
    }
}

/// `HOST:PORT` of `--live`, or a one-line error saying what to give.
fn parse_addr(addr: &str) -> anyhow::Result<(String, u16)> {
    let (host, port) = addr
        .rsplit_once(':')
        .ok_or_else(|| anyhow!("--live {addr}: give HOST:PORT, e.g. --live {DEFAULT_ADDR}"))?;
    let port = port.parse::<u16>().map_err(|_| {
        anyhow!("--live {addr}: {port:?} is no port (0-65535); give HOST:PORT, e.g. --live {DEFAULT_ADDR}")
    })?;
    let host = host.trim_start_matches('[').trim_end_matches(']');
    if host.is_empty() {
        bail!("--live {addr}: no host; give HOST:PORT, e.g. --live {DEFAULT_ADDR}");
    }
    Ok((host.to_string(), port))
}

impl Live {
    /// Starts a server on `addr` (`HOST:PORT`, port 0: any free one) named `name`; prints
    /// where to connect unless `quiet`.
    pub fn start(addr: &str, name: &str, quiet: bool) -> anyhow::Result<Arc<Live>> {
        let (host, port) = parse_addr(addr)?;
        let context = Context::new();
        let clients = Arc::new(Clients {
            quiet,
            notices: Mutex::new(Notices::default()),
        });
        let server = context
            .websocket_server()
            .name(name)
            .bind(&host, port)
            .listener(clients.clone())
            .start_blocking()
            .map_err(|e| {
                anyhow!("--live {addr}: cannot listen there ({e}); give another address, e.g. --live {host}:0 for any free port")
            })?;
        let port = server.port();
        let live = Arc::new(Live {
            context,
            server: Mutex::new(Some(server)),
            channels: Mutex::new(HashMap::new()),
            playing: Arc::new(Mutex::new(BTreeMap::new())),
            stop: Arc::new(AtomicBool::new(false)),
            player: Mutex::new(None),
            started: Instant::now(),
            port,
            clients,
        });
        let player = {
            let live = Arc::downgrade(&live);
            std::thread::spawn(move || {
                while let Some(l) = live.upgrade() {
                    if l.stop.load(Ordering::Relaxed) {
                        break;
                    }
                    l.play_due();
                    l.clients.flush(false);
                    drop(l);
                    std::thread::sleep(Duration::from_millis(20));
                }
            })
        };
        *live.player.lock().expect("player lock") = Some(player);
        if !quiet {
            eprintln!(
                "live: ws://{host}:{} (Foxglove: Open connection → Foxglove WebSocket; layout foxglove/gepbot-layout.json)",
                live.port()
            );
        }
        Ok(live)
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Whether a client is connected (episodes are computed only then).
    pub fn watched(&self) -> bool {
        self.server
            .lock()
            .ok()
            .and_then(|s| s.as_ref().map(|s| s.client_count() > 0))
            .unwrap_or(false)
    }

    /// Logs `data` on `topic` (created on first use with the run file's schema `schema`)
    /// at `log_ns`. Never blocks: a slow client loses its oldest messages.
    pub fn log(&self, topic: &str, schema: &str, log_ns: u64, data: &[u8]) {
        let channel = {
            let Ok(mut channels) = self.channels.lock() else {
                return;
            };
            if let Some(c) = channels.get(topic) {
                c.clone()
            } else {
                let built = self
                    .context
                    .channel_builder(topic)
                    .message_encoding("json")
                    .schema(Schema::new(
                        schema,
                        "jsonschema",
                        schema_text(schema).into_bytes(),
                    ))
                    .build_raw();
                let Ok(c) = built else { return };
                channels.insert(topic.to_string(), c.clone());
                c
            }
        };
        if channel.has_sinks() {
            channel.log_with_meta(data, PartialMetadata::with_log_time(log_ns));
        }
    }

    /// Plays `messages` (log times from the episode's start) under `key` in a loop, in real
    /// time times `speed`, instead of what played there before.
    pub fn show(&self, key: &str, messages: Episode, speed: f64) {
        let mut messages = messages;
        for m in &mut messages {
            m.2 = (m.2 as f64 / speed.max(1e-6)) as u64;
        }
        messages.sort_by_key(|m| m.2);
        if let Ok(mut p) = self.playing.lock() {
            p.insert(
                key.to_string(),
                Playing {
                    messages,
                    next: 0,
                    since: Instant::now(),
                },
            );
        }
    }

    /// Stops playing the episode under `key` (a run that ended).
    pub fn forget(&self, key: &str) {
        if let Ok(mut p) = self.playing.lock() {
            p.remove(key);
        }
    }

    /// Plays the episode of `best` (a program or a network) in `task` under `prefix` (its
    /// scene topics), in a loop. The episode is the one `best` met under the noise of `key`.
    pub fn show_best(
        &self,
        prefix: &str,
        task: &Task,
        best: gep_sim::network::Controller<'_>,
        key: gep_sim::continuous::NoiseKey,
    ) -> anyhow::Result<()> {
        let r = replay_controllers(task, &[best], key);
        let mut episode = EpisodeSink::default();
        write_scene(&mut episode, prefix, task, &r, usize::MAX, 0.0)?;
        self.show(prefix, episode.messages, 1.0);
        Ok(())
    }

    /// Logs every message of the playing episodes that is due; a finished episode starts
    /// again a second after its end.
    fn play_due(&self) {
        let now = self.started.elapsed().as_nanos() as u64;
        let mut due = Vec::new();
        if let Ok(mut playing) = self.playing.lock() {
            for p in playing.values_mut() {
                let at = p.since.elapsed().as_nanos() as u64;
                while let Some(m) = p.messages.get(p.next).filter(|m| m.2 <= at) {
                    due.push((m.0.clone(), m.1.clone(), m.3.clone()));
                    p.next += 1;
                }
                let end = p.messages.last().map_or(0, |m| m.2);
                if p.next >= p.messages.len() && at > end + 1_000_000_000 {
                    p.next = 0;
                    p.since = Instant::now();
                }
            }
        }
        for (topic, schema, data) in due {
            self.log(&topic, &schema, now, &data);
        }
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(s) = self.server.get_mut().ok().and_then(Option::take) {
            s.stop().wait_blocking();
        }
        self.clients.flush(true);
    }
}

/// The scene messages of an episode, kept in memory.
#[derive(Default)]
pub struct EpisodeSink {
    /// Topic, schema, log time, JSON bytes, in the order written.
    pub messages: Episode,
}

impl Sink for EpisodeSink {
    fn raw(&mut self, topic: &str, schema: &str, log_ns: u64, data: Vec<u8>) -> anyhow::Result<()> {
        self.messages
            .push((topic.to_string(), schema.to_string(), log_ns, data));
        Ok(())
    }

    fn flush(&mut self) -> anyhow::Result<()> {
        Ok(())
    }

    fn generation_written(&mut self) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flood_of_connections_is_one_line_per_spell() {
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        let mut n = Notices::default();
        assert_eq!(
            n.event(Event::Connected, at(0)).as_deref(),
            Some("live: a Foxglove client connected")
        );
        for k in 1..=500 {
            assert_eq!(n.event(Event::Connected, at(k)), None);
            assert_eq!(n.event(Event::Disconnected, at(k)), None);
        }
        assert_eq!(n.flush(at(9_999), false), None);
        assert_eq!(
            n.flush(at(10_000), false).as_deref(),
            Some("live: … and 500 more Foxglove connections, 500 disconnections in the last 10 s")
        );
        // the line starts a spell: what follows within it is counted, shown when it ends
        assert_eq!(n.event(Event::Disconnected, at(12_000)), None);
        assert_eq!(n.flush(at(15_000), false), None);
        assert_eq!(
            n.event(Event::Connected, at(20_000)).as_deref(),
            Some("live: … and 1 more disconnection in the last 10 s")
        );
        // the stop shows what is left of the last spell
        assert_eq!(
            n.flush(at(21_500), true).as_deref(),
            Some("live: … and 1 more Foxglove connection in the last 2 s")
        );
        // a spell with nothing counted ends quietly, and the next event is shown at once
        assert_eq!(n.flush(at(40_000), false), None);
        assert_eq!(
            n.event(Event::Disconnected, at(40_001)).as_deref(),
            Some("live: a Foxglove client disconnected; evolution goes on")
        );
        assert_eq!(n.flush(at(60_000), true), None);
    }

    #[test]
    fn addresses_are_host_and_port() {
        assert_eq!(
            parse_addr("127.0.0.1:8765").unwrap(),
            ("127.0.0.1".into(), 8765)
        );
        assert_eq!(parse_addr("[::1]:0").unwrap(), ("::1".into(), 0));
        for bad in ["8765", "localhost:", "localhost:99999", ":80"] {
            let e = parse_addr(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--live {bad}:")), "{e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn a_port_in_use_is_a_one_line_error() {
        let first = Live::start("127.0.0.1:0", "test", true).unwrap();
        let addr = format!("127.0.0.1:{}", first.port());
        let e = Live::start(&addr, "test", true).err().unwrap().to_string();
        assert!(e.contains("cannot listen there"), "{e}");
        assert!(!e.contains('\n'), "{e}");
        // an address of no interface of this machine (TEST-NET-1) cannot be bound
        let e = Live::start("192.0.2.1:0", "test", true)
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.starts_with("--live 192.0.2.1:0: cannot listen there"),
            "{e}"
        );
        assert!(!e.contains('\n'), "{e}");
    }
}
