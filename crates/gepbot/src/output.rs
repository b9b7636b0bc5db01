//! Progress lines and run summaries for the terminal; text from a run file or a config made
//! safe to print ([`terminal`]) and paths made safe to copy into a shell ([`shell_path`]).

use std::borrow::Cow;
use std::io::IsTerminal;
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use gep_runfile::SummaryMessage;

use gep_runfile::shell::needs_escape;

/// `text` safe to print on a terminal: every control character (line breaks, NUL, ESC) and
/// invisible direction mark written as an escape (`\n`, `\x1b`, `\u{202e}`), all else as is.
/// Every text from a run file or a config goes through it on its way to stdout or stderr
/// (files and JSON keep the data).
pub fn terminal(text: &str) -> Cow<'_, str> {
    if !text.chars().any(needs_escape) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if !needs_escape(c) => out.push(c),
            c if c.is_ascii() => out.push_str(&format!("\\x{:02x}", c as u32)),
            c => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
        }
    }
    Cow::Owned(out)
}

/// A path as [`terminal`] prints it.
pub fn terminal_path(path: &Path) -> String {
    terminal(&path.display().to_string()).into_owned()
}

/// A path as one bash word, quoted as every command gepbot prints for copying and every word of
/// its scripts is ([`gep_runfile::shell::path`]).
pub fn shell_path(path: &Path) -> String {
    gep_runfile::shell::path(path)
}

/// Progress over runs × generations (runs may report from several threads): a bar on a terminal; elsewhere (Slurm logs, pipes) a
/// line every `GEPBOT_PROGRESS_SECS` seconds (default 10); nothing when quiet.
pub struct Progress {
    bar: ProgressBar,
    lines: Option<Lines>,
}

/// The state of line progress.
struct Lines {
    every: Duration,
    started: Instant,
    /// When the last line was printed, and the generations done; one lock for both, so that
    /// runs reporting from several threads print their counts in order.
    state: Mutex<(Instant, u64)>,
    total: u64,
}

impl Progress {
    /// Progress over `total` generations.
    pub fn new(total: u64, quiet: bool) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        if quiet || !terminal {
            bar.set_draw_target(ProgressDrawTarget::hidden());
        }
        let style = ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} generations  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar());
        bar.set_style(style);
        let every = std::env::var("GEPBOT_PROGRESS_SECS")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|v| v.is_finite() && *v >= 0.0)
            .unwrap_or(10.0);
        let now = Instant::now();
        let lines = (!quiet && !terminal).then(|| Lines {
            every: Duration::from_secs_f64(every),
            started: now,
            state: Mutex::new((now, 0)),
            total,
        });
        Progress { bar, lines }
    }

    /// Counts generations copied from a resumed file.
    pub fn skip(&self, n: u64) {
        self.bar.inc(n);
        if let Some(l) = &self.lines {
            l.state.lock().unwrap_or_else(|e| e.into_inner()).1 += n;
        }
    }

    /// Counts one evolved generation of run `k`.
    pub fn generation(&self, k: usize, generation: usize, best: f64, rate: f64) {
        self.bar.inc(1);
        self.bar
            .set_message(format!("run {k} best {best:.1}  {rate:.0} evaluations/s"));
        let Some(l) = &self.lines else {
            return;
        };
        let mut state = l.state.lock().unwrap_or_else(|e| e.into_inner());
        state.1 += 1;
        let now = Instant::now();
        if now - state.0 < l.every {
            return;
        }
        let done = state.1;
        state.0 = now;
        let total = l.total.max(1);
        let elapsed = (now - l.started).as_secs_f64();
        let eta = elapsed / done.max(1) as f64 * total.saturating_sub(done) as f64;
        eprintln!(
            "gepbot: {done}/{total} generations ({:.0}%), run {k} generation {generation}, best {best:.2}, {rate:.0} evaluations/s, ETA {}",
            100.0 * done as f64 / total as f64,
            clock(eta)
        );
    }

    /// Prints a line (on stdout) above the bar.
    pub fn bar_println(&self, line: &str) {
        self.bar.suspend(|| println!("{line}"));
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Seconds as h:mm:ss.
fn clock(secs: f64) -> String {
    let s = secs.round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// A finished co-evolved team-run's line for the terminal.
pub fn team_line(s: &SummaryMessage, success: f64) -> String {
    let line = run_line(s, success);
    format!("team{}", line.strip_prefix("run").unwrap_or(&line))
}

/// One line per finished run.
pub fn run_line(s: &SummaryMessage, success: f64) -> String {
    let solved = match s.first_success {
        Some(g) => format!(
            "success at generation {g} ({} evaluations)",
            s.evaluations_to_success.unwrap_or(0)
        ),
        None => format!("no success (predicate {success})"),
    };
    let tests: Vec<String> = s
        .tests
        .iter()
        .map(|(w, f)| format!("{} {f}", terminal(w)))
        .collect();
    let tests = if tests.is_empty() {
        String::new()
    } else {
        format!("; test worlds: {}", tests.join(", "))
    };
    format!(
        "run {:>3} seed {:>20}: best {:>9.2} after {} generations, {} evaluations ({} computed); {solved}{tests}{}",
        s.run,
        s.seed,
        s.best,
        s.generations,
        s.evaluations,
        s.computed,
        if s.interrupted { " [interrupted]" } else { "" }
    )
}

/// `n thing` or `n things`.
pub fn count(n: usize, thing: &str) -> String {
    if n == 1 {
        format!("1 {thing}")
    } else {
        format!("{n} {thing}s")
    }
}

/// Pretty JSON as every `--json` output prints it: serde_json's text with every character
/// that [`needs_escape`] and serde_json leaves raw (DEL, the C1 controls, line and paragraph
/// separators, direction marks such as U+202E) written as a `\uXXXX` escape, so that no text
/// from a run file or a config reorders or hides what a terminal shows. The value is the
/// same JSON: such characters stand only inside strings, where the escape means the character.
pub fn json(v: &impl serde::Serialize) -> anyhow::Result<String> {
    Ok(escape_json(serde_json::to_string_pretty(v)?))
}

/// Pretty JSON ([`json`]) with its object keys in sorted order: the order the `--json`
/// outputs of `report`, `generalize` and `worlds` have always had, whatever the field order
/// of the struct they serialize.
pub fn sorted_json(v: &impl serde::Serialize) -> anyhow::Result<String> {
    json(&serde_json::to_value(v)?)
}

/// Whether `c` stands raw in serde_json's text but is to be escaped: serde_json escapes every
/// character below U+0020 inside strings, so a raw line break is the pretty layout's own.
fn json_escape(c: char) -> bool {
    c != '\n' && needs_escape(c)
}

/// JSON text with every raw character that [`json_escape`] as `\uXXXX` (all of them are in
/// the Basic Multilingual Plane, so one escape each).
fn escape_json(text: String) -> String {
    if !text.chars().any(json_escape) {
        return text;
    }
    let mut out = String::with_capacity(text.len() + 16);
    for c in text.chars() {
        if json_escape(c) {
            out.push_str(&format!("\\u{:04x}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_escapes_what_serde_json_leaves_raw() {
        let evil = "a\u{202e}b\u{2066}\u{7f}\u{85}\u{2028}\u{feff}\n\u{1b}é → µ";
        let v = serde_json::json!({ "name": evil, evil: [evil] });
        for text in [json(&v).unwrap(), sorted_json(&v).unwrap()] {
            assert!(!text.chars().any(json_escape), "{text:?}");
            assert!(
                text.contains(r#""a\u202eb\u2066\u007f\u0085\u2028\ufeff\n\u001bé → µ""#),
                "{text}"
            );
            let back: serde_json::Value = serde_json::from_str(&text).unwrap();
            assert_eq!(back, v);
        }
        assert_eq!(json(&"plain").unwrap(), r#""plain""#);
    }

    #[test]
    fn plain_text_is_printed_as_it_is() {
        let t = "wall-grid-mg: If(F, Not(MR), And(BL, B)) é → µ | \\ 'x'";
        assert!(matches!(terminal(t), Cow::Borrowed(s) if s == t));
    }

    #[test]
    fn control_characters_and_direction_marks_are_escaped() {
        assert_eq!(
            terminal("a\nb\r\tc\u{0}\u{1b}[31m\u{7f}\u{85}\u{202e}\u{2066}\u{feff}d"),
            r"a\nb\r\tc\x00\x1b[31m\x7f\u{85}\u{202e}\u{2066}\u{feff}d"
        );
        assert_eq!(
            terminal_path(Path::new("runs/a\nb.mcap")),
            r"runs/a\nb.mcap"
        );
    }
}
