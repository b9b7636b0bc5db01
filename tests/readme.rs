//! The README works as written: its main job and every command block of "Looking at the
//! results" run in order in a fresh folder (evolve at reduced sizes), and none fails.

use std::path::Path;
use std::process::Command;

mod common;
use common::*;

/// The `sh` blocks of a Markdown section, in order.
fn sh_blocks(readme: &str, section: &str) -> Vec<String> {
    let start = readme.find(section).expect("the section");
    let rest = &readme[start + section.len()..];
    let end = rest.find("\n## ").unwrap_or(rest.len());
    rest[..end]
        .split("```sh\n")
        .skip(1)
        .map(|b| b.split("```").next().unwrap_or("").to_string())
        .collect()
}

#[test]
fn every_readme_command_works_in_order() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let main: Vec<String> = sh_blocks(&readme, "## The two commands");
    assert_eq!(main.len(), 2, "the main job and the test command");
    let looking = sh_blocks(&readme, "## Looking at the results");
    assert!(looking.len() >= 2);
    let dir = scratch("readme");
    std::os::unix::fs::symlink(root().join("configs"), dir.join("configs")).unwrap();
    let script = format!(
        "set -euo pipefail\n\
         gepbot() {{ if [ \"$1\" = evolve ]; then \"$BIN\" \"$@\" --runs 4 --generations 3 --population 20 --quiet; else \"$BIN\" \"$@\"; fi; }}\n\
         {}\n{}",
        main[0].replace("cargo run --release -p gep-cli --", "gepbot"),
        looking
            .join("\n")
            .replace("cargo run --release -p gep-cli --", "gepbot")
    );
    let o = Command::new("bash")
        .arg("-c")
        .arg(&script)
        .env("BIN", env!("CARGO_BIN_EXE_gepbot"))
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "a README command failed:\n{}\n{}",
        text(&o.stdout),
        text(&o.stderr)
    );
    for made in [
        "runs/forage.mcap",
        "runs/best.svg",
        "runs/test1.svg",
        "runs/report.md",
        "runs/csv/generations.csv",
        "runs/plots-heads/success-by-head.svg",
        "runs/adapt-complex.mcap",
    ] {
        assert!(Path::new(&dir.join(made)).exists(), "{made}");
    }
}
