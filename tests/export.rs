//! Exported controllers leave the simulator intact: the Rust, C and Python code of a grid, an
//! LE, an RG, a differential-drive and a foraging controller compiles, runs, and returns what
//! gepbot's own evaluation returns on its test vectors.

use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

mod common;
use common::*;

/// Runs `program` with `input` on stdin; its stdout.
fn run_with(program: &mut Command, input: &str) -> String {
    let mut child = program
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success());
    text(&o.stdout)
}

fn check(dir: &Path, config: &str) {
    let flags = ["--runs", "1", "--generations", "2", "--population", "30"];
    let file = evolve_config(
        dir,
        &format!("{config}.mcap"),
        &format!("configs/{config}.toml"),
        &flags,
    );
    let vectors = dir.join(format!("{config}.vec"));
    let mut expected = String::new();
    for lang in ["c", "rust", "python"] {
        let code = dir.join(format!("{config}-export.{lang}"));
        let mut args = vec![
            "export",
            file.to_str().unwrap(),
            "--lang",
            lang,
            "--main",
            "--out",
            code.to_str().unwrap(),
        ];
        let v = vectors.to_str().unwrap().to_string();
        if lang == "c" {
            args.extend(["--vectors", &v]);
        }
        let o = gepbot(&args);
        assert!(o.status.success(), "{}", text(&o.stderr));
        if lang == "c" {
            let vec_text = std::fs::read_to_string(&vectors).unwrap();
            let (inputs, outputs): (Vec<&str>, Vec<&str>) =
                vec_text.lines().map(|l| l.split_once(';').unwrap()).unzip();
            expected = outputs.join("\n") + "\n";
            std::fs::write(dir.join("inputs"), inputs.join("\n") + "\n").unwrap();
        }
        let input = std::fs::read_to_string(dir.join("inputs")).unwrap();
        let exe = dir.join(format!("{config}-{lang}"));
        let got = match lang {
            "c" => {
                let src = dir.join(format!("{config}.c"));
                std::fs::copy(&code, &src).unwrap();
                let cc = Command::new("cc")
                    .args(["-std=c99", "-Wall", "-Werror", "-O1", "-o"])
                    .arg(&exe)
                    .arg(&src)
                    .output()
                    .unwrap();
                assert!(cc.status.success(), "{config}: {}", text(&cc.stderr));
                run_with(&mut Command::new(&exe), &input)
            }
            "rust" => {
                let rc = Command::new("rustc")
                    .args(["--edition", "2021", "-O", "-o"])
                    .arg(&exe)
                    .arg(&code)
                    .output()
                    .unwrap();
                assert!(rc.status.success(), "{config}: {}", text(&rc.stderr));
                run_with(&mut Command::new(&exe), &input)
            }
            _ => run_with(Command::new("python3").arg(&code), &input),
        };
        assert_eq!(got, expected, "{config} in {lang} differs from gepbot");
    }
}

#[test]
fn exported_controllers_return_what_gepbot_evaluates() {
    let dir = scratch("export");
    for config in [
        "wall-grid-mg",
        "le-grid",
        "le-rg-cont-rg",
        "le-rg-cont-mg",
        "multi-out-dd",
        "forage-oa",
    ] {
        check(&dir, config);
    }
}
