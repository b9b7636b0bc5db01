//! Helpers shared by the end-to-end tests of `gepbot`.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs gepbot from the repository root.
pub fn gepbot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("gepbot runs")
}

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn text(o: &[u8]) -> String {
    String::from_utf8_lossy(o).into_owned()
}

/// Topic → messages (JSON) of a run file, read with the official mcap crate.
pub fn messages(path: &Path) -> BTreeMap<String, Vec<serde_json::Value>> {
    let buf = std::fs::read(path).unwrap();
    let mut out: BTreeMap<String, Vec<serde_json::Value>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&buf).unwrap() {
        let m = m.unwrap();
        out.entry(m.channel.topic.clone())
            .or_default()
            .push(serde_json::from_slice(&m.data).unwrap());
    }
    out
}

/// Runs `evolve --quiet` of `config` into `out` with `extra` flags; its output.
pub fn evolve_raw(config: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "evolve",
        "--config",
        config,
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    gepbot(&args)
}

/// `config` evolved into `dir/name` (which must succeed).
pub fn evolve_config(dir: &Path, name: &str, config: &str, extra: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let o = evolve_raw(config, &out, extra);
    assert!(o.status.success(), "{}", text(&o.stderr));
    out
}

/// The smoke config evolved into `dir/name`.
pub fn evolve_smoke(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    evolve_config(dir, name, "configs/smoke.toml", extra)
}

/// `evolve --quiet` of `config` into `out` with the recorded clock fixed by
/// SOURCE_DATE_EPOCH (byte-for-byte comparable files); fails the test if it fails.
pub fn evolve_fixed_clock(config: &str, out: &Path, extra: &[&str]) -> PathBuf {
    let o = Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args(["evolve", "--config", config, "--quiet"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .env("SOURCE_DATE_EPOCH", "1700000000")
        .current_dir(root())
        .output()
        .expect("gepbot runs");
    assert!(o.status.success(), "{}", text(&o.stderr));
    out.to_path_buf()
}
