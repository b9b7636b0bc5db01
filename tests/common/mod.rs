//! Helpers shared by the end-to-end tests of `gepbot`.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use gep_runfile::{RunFile, each_message};
use serde::de::DeserializeOwned;

/// A grid room file of two starts (`name = "tiny"`), for tests of world files.
pub const TINY_ROOM: &str =
    "name = \"tiny\"\ngrid = \"\"\"\n#######\n#S....#\n#.....#\n#....S#\n#######\n\"\"\"\n";

/// Runs gepbot from the repository root.
pub fn gepbot(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("gepbot runs")
}

/// Runs gepbot from the repository root, failing the test if it has not ended after `secs`
/// seconds (then it is killed): for inputs that could block or never end.
pub fn gepbot_within(args: &[&str], secs: u64) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_gepbot"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("gepbot runs");
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("gepbot {}: still running after {secs} s", args.join(" "));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().unwrap()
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

/// A whole run file read back through gep-runfile: its records as typed structs. Fails the
/// test if the file cannot be read or ends early (every file a test reads whole is closed).
pub fn read_run(path: &Path) -> RunFile {
    let file = RunFile::read(path).unwrap_or_else(|e| panic!("{e}"));
    assert!(!file.truncated, "{}: the file ends early", path.display());
    file
}

/// Topic → the JSON text of its messages in file order, byte for byte, of a whole file (one
/// that does not end early): for comparing files message by message, and for the topics a
/// file has.
pub fn message_json(path: &Path) -> BTreeMap<String, Vec<String>> {
    let buf = std::fs::read(path).unwrap();
    let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let scan = each_message(&buf, |m| {
        let json = String::from_utf8(m.data.to_vec())?;
        out.entry(m.topic.to_string()).or_default().push(json);
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(!scan.truncated, "{}: the file ends early", path.display());
    assert!(
        scan.damaged.is_empty(),
        "{}: damaged: {:?}",
        path.display(),
        scan.damaged
    );
    out
}

/// The messages on `topic` of a whole file, in file order, as typed records (a scene's
/// Foxglove messages, which [`RunFile`] does not hold).
pub fn records<T: DeserializeOwned>(path: &Path, topic: &str) -> Vec<T> {
    message_json(path)
        .remove(topic)
        .unwrap_or_default()
        .iter()
        .map(|json| {
            serde_json::from_str(json).unwrap_or_else(|e| panic!("a message on {topic}: {e}"))
        })
        .collect()
}

/// Compares the table between `<!-- NAME -->` and `<!-- /NAME -->` in docs/RELIABILITY.md
/// with `rows` under `header` (the table's own first two lines when `None`); `GEPBOT_BLESS=1`
/// writes it instead, naming `target` (the test target) in the message of a stale one.
pub fn check_doc_table(name: &str, header: Option<&str>, rows: &[String], target: &str) {
    let path = root().join("docs/RELIABILITY.md");
    let doc = std::fs::read_to_string(&path).unwrap();
    let (open, close) = (format!("<!-- {name} -->\n"), format!("<!-- /{name} -->"));
    let (Some(a), Some(b)) = (doc.find(&open), doc.find(&close)) else {
        panic!("docs/RELIABILITY.md has no table {name}");
    };
    let a = a + open.len();
    let own = doc[a..b].lines().take(2).collect::<Vec<_>>().join("\n");
    let table = format!("{}\n{}\n", header.unwrap_or(&own), rows.join("\n"));
    if std::env::var("GEPBOT_BLESS").is_ok() {
        std::fs::write(&path, format!("{}{table}{}", &doc[..a], &doc[b..])).unwrap();
        return;
    }
    assert_eq!(
        doc[a..b],
        table,
        "docs/RELIABILITY.md table {name} is stale: run `GEPBOT_BLESS=1 cargo test --release --test {target}`"
    );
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

/// `gepbot study --scale 0.02 --only EXPERIMENT` in the scratch folder `name` (which must
/// succeed): its REPORT.md.
pub fn quick_study(name: &str, experiment: &str) -> String {
    let dir = scratch(name);
    let o = gepbot(&[
        "study",
        dir.to_str().unwrap(),
        "--scale",
        "0.02",
        "--only",
        experiment,
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    std::fs::read_to_string(dir.join("REPORT.md")).unwrap()
}
