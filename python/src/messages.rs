//! The library's messages in Python terms: the CLI's flags as the keyword arguments of
//! `gepbot.evolve` (`--force` as `force=True`, `gepbot evolve --resume F` as
//! `gepbot.evolve(resume="F")`), and a dict config's temporary file as the dict it came from.

use std::path::Path;

/// The flags of `gepbot evolve` and the keyword argument of `gepbot.evolve` each is.
const FLAGS: [(&str, &str); 7] = [
    ("--resume", "resume"),
    ("--out", "out"),
    ("--config", "config"),
    ("--generations", "generations"),
    ("--runs", "runs"),
    ("--seed", "seed"),
    ("--threads", "threads"),
];

/// `message` with the CLI's commands and flags written as Python calls and arguments.
pub fn python_terms(message: &str) -> String {
    let mut out = String::new();
    let mut rest = message;
    // the commands quoted in backticks: `gepbot evolve --resume F [--out G] [--force]`
    while let Some(start) = rest.find("`gepbot evolve ") {
        let Some(len) = rest[start + 1..].find('`') else {
            break;
        };
        out.push_str(&flags(&rest[..start]));
        out.push_str(&call(&rest[start + 1..start + 1 + len]));
        rest = &rest[start + len + 2..];
    }
    out.push_str(&flags(rest));
    out
}

/// A `gepbot evolve ...` command line as the `gepbot.evolve(...)` call that does the same.
fn call(command: &str) -> String {
    let words: Vec<&str> = command.split_whitespace().skip(2).collect();
    let mut args = Vec::new();
    let mut i = 0;
    while i < words.len() {
        let w = words[i];
        if w == "--force" {
            args.push("force=True".to_string());
        } else if let Some((_, kw)) = FLAGS.iter().find(|(f, _)| *f == w)
            && let Some(v) = words.get(i + 1)
        {
            let v = v.trim_matches('\'');
            let value = if v.parse::<u64>().is_ok() {
                v.to_string()
            } else {
                format!("{v:?}")
            };
            args.push(format!("{kw}={value}"));
            i += 1;
        } else {
            args.push(w.to_string());
        }
        i += 1;
    }
    format!("`gepbot.evolve({})`", args.join(", "))
}

/// The flags outside commands: `add --force` as `pass force=True`, `--resume F` as
/// `resume=F`, `give --generations N` as `give generations=N`.
fn flags(text: &str) -> String {
    let mut s = text
        .replace("add --force", "pass force=True")
        .replace("--force", "force=True")
        .replace("--set", "overrides");
    for (flag, kw) in FLAGS {
        s = s.replace(&format!("{flag} "), &format!("{kw}="));
    }
    s.replace("config=FILE", "config")
        .replace("resume=FILE", "resume")
}

/// `message` with the temporary file a config was written to (`path`, and its folder) named
/// as the user gave it (`shown`).
pub fn named(message: &str, path: &Path, shown: &str) -> String {
    let text = message.replace(&path.display().to_string(), shown);
    match path.parent() {
        Some(dir) => text.replace(&dir.display().to_string(), "a temporary folder"),
        None => text,
    }
}
