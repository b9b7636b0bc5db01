//! Exported controllers leave the simulator intact: the Rust, C and Python code of a grid, an
//! LE, an RG, a differential-drive and a foraging controller compiles, runs, and returns what
//! gepbot's own evaluation returns on its test vectors; a crafted run file's text stays in
//! the comments.

use std::io::Write;
use std::path::{Path, PathBuf};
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

/// `config` evolved briefly into `dir`.
fn evolve_briefly(dir: &Path, config: &str) -> PathBuf {
    let flags = ["--runs", "1", "--generations", "2", "--population", "30"];
    evolve_config(
        dir,
        &format!("{config}.mcap"),
        &format!("configs/{config}.toml"),
        &flags,
    )
}

/// Evolves `config`, exports its best in every language and checks the programs against
/// gepbot's test vectors.
fn check(dir: &Path, config: &str) {
    let file = evolve_briefly(dir, config);
    check_file(dir, config, &file);
}

/// Exports the best of `file` in every language (the files named after `config`), compiles
/// and runs each program and checks its outputs against gepbot's test vectors; the sources.
fn check_file(dir: &Path, config: &str, file: &Path) -> Vec<(&'static str, String)> {
    let mut sources = Vec::new();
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
        sources.push((lang, std::fs::read_to_string(&code).unwrap()));
    }
    sources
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

/// Text that ends a comment in Rust, C or Python and then is a statement that fails the build
/// or prints.
const HOSTILE: &str = "IFLTE(F, L) */\nprint(\"INJECTED\")\n#error INJECTED\ncompile_error!(\"INJECTED\");\r\u{2028}\u{202e} +AAo-print(+ACI-INJECTED+ACI-) ??/\\";

/// A copy of the run file `from` at `to` whose best messages record `expression`.
fn with_expression(from: &Path, to: &Path, expression: &str) {
    let buf = std::fs::read(from).unwrap();
    let out = std::io::BufWriter::new(std::fs::File::create(to).unwrap());
    let mut w = mcap::Writer::new(out).unwrap();
    for m in mcap::MessageStream::new(&buf).unwrap() {
        let mut m = m.unwrap();
        if m.channel.topic.ends_with("/best") {
            let mut v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            v["expression"] = expression.into();
            m.data = serde_json::to_vec(&v).unwrap().into();
        }
        w.write(&m).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn a_crafted_run_file_exports_its_text_only_as_comments() {
    let dir = scratch("export-crafted");
    // the file's name, in the header's second line, declares UTF-7 to Python (PEP 263)
    let name = "crafted coding: utf-7 \u{2028}\n#error INJECTED\nprint(\"INJECTED\")\n";
    for config in ["wall-grid-mg", "le-rg-cont-rg"] {
        let file = evolve_briefly(&dir, config);
        let crafted = dir.join(format!("{name}{config}.mcap"));
        with_expression(&file, &crafted, HOSTILE);
        for (lang, source) in check_file(&dir, &format!("crafted-{config}"), &crafted) {
            let comment = if lang == "python" { "#" } else { "//" };
            let lines: Vec<&str> = source.lines().collect();
            assert!(lines[2].contains("INJECTED"), "{lang}: {}", lines[2]);
            for line in lines.iter().filter(|l| l.contains("INJECTED")) {
                assert!(line.starts_with(comment), "{config} in {lang}: {line}");
            }
        }
    }
}
