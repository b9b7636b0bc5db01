//! `--live`: a Foxglove WebSocket client (the `foxglove.sdk.v1` subprotocol of the official
//! SDK's server) connects to `gepbot evolve --live` and `gepbot replay --live`, receives the
//! server's info and its advertised channels, subscribes, and decodes the messages: the
//! evolution's statistics and the best controller's scene, on the run file's topics and
//! schemas.

use std::collections::BTreeMap;
use std::net::TcpStream;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use tungstenite::client::IntoClientRequest;
use tungstenite::http::HeaderValue;
use tungstenite::{Message, WebSocket, stream::MaybeTlsStream};

mod common;
use common::*;

type Socket = WebSocket<MaybeTlsStream<TcpStream>>;

/// A port nothing listens on now.
fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A gepbot running in the background, killed when dropped: a test that fails leaves no
/// process behind to load the machine under the tests after it.
struct Running(Child);

impl Drop for Running {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `gepbot ARGS` in the background.
fn start(args: &[&str]) -> Running {
    Running(
        Command::new(env!("CARGO_BIN_EXE_gepbot"))
            .args(args)
            .current_dir(root())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    )
}

/// A client connected to `port` (retried while the server starts).
fn connect(port: u16, child: &mut Running) -> Socket {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let mut req = format!("ws://127.0.0.1:{port}/")
            .into_client_request()
            .unwrap();
        req.headers_mut().insert(
            "sec-websocket-protocol",
            HeaderValue::from_static("foxglove.sdk.v1"),
        );
        match tungstenite::connect(req) {
            Ok((ws, response)) => {
                let proto = response.headers().get("sec-websocket-protocol").cloned();
                assert_eq!(proto.unwrap(), "foxglove.sdk.v1");
                if let MaybeTlsStream::Plain(s) = ws.get_ref() {
                    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
                }
                return ws;
            }
            Err(_) if Instant::now() < deadline => {
                assert!(child.0.try_wait().unwrap().is_none(), "gepbot ended early");
                std::thread::sleep(Duration::from_millis(50));
            }
            Err(e) => panic!("no server on port {port}: {e}"),
        }
    }
}

/// Reads until `n` messages of each `(topic, n)` in `want` arrived (subscribing to every
/// advertised channel whose topic ends with it); the server's info, every channel advertised
/// (topic → schema name), and the decoded messages of each wanted topic, keyed by `want`'s.
fn receive(
    ws: &mut Socket,
    want: &[(&str, usize)],
) -> (
    serde_json::Value,
    BTreeMap<String, String>,
    BTreeMap<String, Vec<serde_json::Value>>,
) {
    let mut info = serde_json::Value::Null;
    let mut channels = BTreeMap::new();
    // subscription id → the entry of `want` it serves
    let mut subscribed: BTreeMap<u32, String> = BTreeMap::new();
    let mut got: BTreeMap<String, Vec<serde_json::Value>> = BTreeMap::new();
    let deadline = Instant::now() + Duration::from_secs(120);
    let done = |got: &BTreeMap<String, Vec<serde_json::Value>>| {
        want.iter()
            .all(|(t, n)| got.get(*t).is_some_and(|v| v.len() >= *n))
    };
    while !done(&got) {
        assert!(
            Instant::now() < deadline,
            "only {got:?} of {want:?} arrived"
        );
        match ws.read().unwrap() {
            Message::Text(t) => {
                let v: serde_json::Value = serde_json::from_str(&t).unwrap();
                match v["op"].as_str() {
                    Some("serverInfo") => info = v,
                    Some("advertise") => {
                        for c in v["channels"].as_array().unwrap() {
                            let topic = c["topic"].as_str().unwrap().to_string();
                            assert_eq!(c["encoding"], "json");
                            assert_eq!(c["schemaEncoding"], "jsonschema");
                            assert!(c["schema"].as_str().unwrap().starts_with('{'));
                            channels
                                .insert(topic.clone(), c["schemaName"].as_str().unwrap().into());
                            if let Some((w, _)) = want.iter().find(|(t, _)| topic.ends_with(t)) {
                                let id = subscribed.len() as u32 + 1;
                                let sub = serde_json::json!({"op": "subscribe",
                                    "subscriptions": [{"id": id, "channelId": c["id"]}]});
                                ws.send(Message::Text(sub.to_string().into())).unwrap();
                                subscribed.insert(id, w.to_string());
                            }
                        }
                    }
                    _ => {}
                }
            }
            Message::Binary(b) => {
                assert_eq!(b[0], 0x01, "message data");
                let id = u32::from_le_bytes(b[1..5].try_into().unwrap());
                let payload: serde_json::Value = serde_json::from_slice(&b[13..]).unwrap();
                got.entry(subscribed[&id].clone())
                    .or_default()
                    .push(payload);
            }
            _ => {}
        }
    }
    (info, channels, got)
}

fn stop(mut child: Running) {
    unsafe { libc::kill(child.0.id() as i32, libc::SIGTERM) };
    let status = child.0.wait().unwrap();
    // a stop by signal closes the run file as an interrupted run does (exit code 130 or 143)
    assert!(status.code().is_some(), "{status:?}");
}

#[test]
fn a_live_evolution_streams_its_statistics_and_best_episode() {
    streams_statistics_and_best_episode("live-evolve", "configs/wall-grid-mg.toml");
}

/// A network's run (`kind = "neural"`) plays its best network's episode as a GEP run plays
/// its best program's.
#[test]
fn a_live_neural_evolution_streams_the_best_networks_episode() {
    streams_statistics_and_best_episode("live-neural", "configs/neural-grid.toml");
}

/// `evolve --live` of `config` streams each generation's statistics and the best
/// controller's scene; the killed run's file keeps what it finished.
fn streams_statistics_and_best_episode(name: &str, config: &str) {
    let dir = scratch(name);
    let out = dir.join("live.mcap");
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let mut child = start(&[
        "evolve",
        "--config",
        config,
        "--runs",
        "2",
        "--generations",
        "1000000",
        // one run at a time: a core left for the server and this client, so the best
        // episode is not lost among thousands of generations a second
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--live",
        &addr,
        "--quiet",
    ]);
    let mut ws = connect(port, &mut child);
    let (info, channels, got) = receive(&mut ws, &[("/run0/evolution", 2), ("/run0/robot", 1)]);
    assert_eq!(info["name"], "gepbot evolve");
    assert_eq!(channels["/run0/evolution"], "gepbot.Generation");
    assert_eq!(channels["/run0/robot"], "foxglove.SceneUpdate");
    let g = &got["/run0/evolution"];
    assert_eq!(g[0]["run"], 0);
    let (g0, g1) = (
        g[0]["generation"].as_u64().unwrap(),
        g[1]["generation"].as_u64().unwrap(),
    );
    assert!(g1 > g0, "generations in order: {g0} then {g1}");
    assert!(g[0]["best"].is_number(), "{}", g[0]);
    let scene = &got["/run0/robot"][0];
    assert!(!scene["entities"].as_array().unwrap().is_empty(), "{scene}");
    drop(ws);
    stop(child);
    // the killed run's file keeps every finished generation
    let partial = dir.join("live.partial.mcap");
    assert!(partial.exists() || out.exists());
}

#[test]
fn a_live_replay_streams_the_scene_until_stopped() {
    let dir = scratch("live-replay");
    let file = evolve_smoke(&dir, "smoke", &[]);
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let mut child = start(&[
        "replay",
        file.to_str().unwrap(),
        "--live",
        &addr,
        "--speed",
        "20",
    ]);
    let mut ws = connect(port, &mut child);
    // the arena is sent at every loop's start: two of them mean it played again
    let (info, channels, got) = receive(&mut ws, &[("/replay/robot", 3), ("/replay/arena", 2)]);
    assert_eq!(info["name"], "gepbot replay");
    assert_eq!(channels["/replay/robot"], "foxglove.SceneUpdate");
    assert!(
        !got["/replay/arena"][0]["entities"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    assert!(
        got["/replay/robot"]
            .iter()
            .all(|m| m["entities"].is_array())
    );
    drop(ws);
    stop(child);
}

#[test]
fn a_port_in_use_is_refused_with_one_line() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    let dir = scratch("live-taken");
    let out = dir.join("x.mcap");
    let o = gepbot(&[
        "evolve",
        "--config",
        "configs/smoke.toml",
        "--out",
        out.to_str().unwrap(),
        "--live",
        &format!("127.0.0.1:{port}"),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("cannot listen there"), "{err}");
    assert!(!out.exists(), "nothing written");
}

/// A run file is the same bytes with and without `--live` (no client connected).
#[test]
fn live_leaves_the_run_file_unchanged() {
    let dir = scratch("live-bytes");
    let plain = evolve_fixed_clock("configs/smoke.toml", &dir.join("plain.mcap"), &[]);
    let live = evolve_fixed_clock(
        "configs/smoke.toml",
        &dir.join("live.mcap"),
        &["--live", "127.0.0.1:0"],
    );
    assert_eq!(std::fs::read(plain).unwrap(), std::fs::read(live).unwrap());
}

/// `study --live` shows the run sets in flight, each under its own name.
#[test]
fn a_live_study_streams_each_run_set_under_its_name() {
    let dir = scratch("live-study");
    let port = free_port();
    let addr = format!("127.0.0.1:{port}");
    let mut child = start(&[
        "study",
        dir.to_str().unwrap(),
        "--scale",
        "0.1",
        "--only",
        "le-rg-cont",
        "--live",
        &addr,
        "--quiet",
    ]);
    let mut ws = connect(port, &mut child);
    // whichever run set is in flight when the client subscribes: every one is under its name
    let (info, channels, got) = receive(&mut ws, &[("/run0/evolution", 1)]);
    assert_eq!(info["name"], "gepbot study");
    let topics: Vec<&String> = channels
        .keys()
        .filter(|t| t.ends_with("/run0/evolution"))
        .collect();
    assert!(!topics.is_empty());
    for t in topics {
        assert!(t.starts_with("/le-rg-cont-"), "{t}");
        assert_eq!(channels[t], "gepbot.Generation");
    }
    assert_eq!(got["/run0/evolution"][0]["run"], 0);
    drop(ws);
    stop(child);
}
