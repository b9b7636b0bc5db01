//! Paths and words for a shell and a terminal: how every command gepbot prints for the user
//! to copy (`--resume X.partial.mcap`, `sbatch DIR/study.sbatch`) and every word of the
//! scripts it writes is quoted, and which characters may not reach a terminal raw.

use std::path::Path;

/// Whether `c` may not stand verbatim in a terminal line, a script or a comment of exported
/// code: a control character (line breaks, NUL, ESC), a Unicode line or paragraph separator,
/// or an invisible direction mark.
pub fn needs_escape(c: char) -> bool {
    c.is_control()
        || matches!(
            c,
            '\u{2028}'
                | '\u{2029}'
                | '\u{061c}'
                | '\u{200e}'
                | '\u{200f}'
                | '\u{202a}'..='\u{202e}'
                | '\u{2066}'..='\u{2069}'
                | '\u{feff}'
        )
}

/// Whether `c` stands unquoted in a shell word.
fn plain(c: char) -> bool {
    c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c)
}

/// `word` as one bash word: as is when plainly safe, else in single quotes; a word holding a
/// character that [`needs_escape`] in ANSI-C quotes (`$'a\nb'`), so that nothing reaches the
/// terminal raw and the copied word is still the word.
pub fn word(word: &str) -> String {
    bytes(word.as_bytes())
}

/// A path as one bash word ([`word`]); bytes that are not UTF-8 as `\xNN` escapes.
pub fn path(path: &Path) -> String {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        bytes(path.as_os_str().as_bytes())
    }
    #[cfg(not(unix))]
    {
        word(&path.display().to_string())
    }
}

/// The bytes of a word or path as one bash word.
fn bytes(raw: &[u8]) -> String {
    match std::str::from_utf8(raw) {
        Ok(w) if !w.is_empty() && w.chars().all(plain) => w.to_string(),
        Ok(w) if !w.chars().any(needs_escape) => format!("'{}'", w.replace('\'', r"'\''")),
        _ => {
            let mut out = String::from("$'");
            for chunk in raw.utf8_chunks() {
                for c in chunk.valid().chars() {
                    match c {
                        '\\' => out.push_str("\\\\"),
                        '\'' => out.push_str("\\'"),
                        '\n' => out.push_str("\\n"),
                        '\r' => out.push_str("\\r"),
                        '\t' => out.push_str("\\t"),
                        c if !needs_escape(c) => out.push(c),
                        c if c.is_ascii() => out.push_str(&format!("\\x{:02x}", c as u32)),
                        c if (c as u32) < 0x10000 => out.push_str(&format!("\\u{:04x}", c as u32)),
                        c => out.push_str(&format!("\\U{:08x}", c as u32)),
                    }
                }
                for b in chunk.invalid() {
                    out.push_str(&format!("\\x{b:02x}"));
                }
            }
            out.push('\'');
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_words_stay_and_others_are_quoted() {
        assert_eq!(word("runs/x.partial.mcap"), "runs/x.partial.mcap");
        assert_eq!(word("--scale=0.02"), "--scale=0.02");
        assert_eq!(word(""), "''");
        assert_eq!(word("my runs/x.mcap"), "'my runs/x.mcap'");
        assert_eq!(word("it's"), r"'it'\''s'");
        assert_eq!(word("é"), "'é'");
    }

    #[test]
    fn control_characters_never_stand_raw() {
        assert_eq!(word("a\nb"), r"$'a\nb'");
        assert_eq!(word("x\u{1b}[31m'\\"), r"$'x\x1b[31m\'\\'");
        assert_eq!(word("\u{202e}fdp.exe"), r"$'\u202efdp.exe'");
        assert_eq!(word("\u{85}"), r"$'\u0085'");
        assert!(!word("a\u{0}b\u{7f}").chars().any(needs_escape));
        #[cfg(unix)]
        {
            use std::os::unix::ffi::OsStrExt;
            let p = Path::new(std::ffi::OsStr::from_bytes(b"a\xffb"));
            assert_eq!(path(p), r"$'a\xffb'");
        }
    }

    #[test]
    fn bash_reads_back_the_word() {
        let Ok(o) = std::process::Command::new("bash").arg("--version").output() else {
            return; // no bash here
        };
        assert!(o.status.success());
        for w in [
            "plain",
            "a b",
            "it's",
            "a\nb\u{1b}[31m\u{202e}'\\c",
            "\u{85}x\u{1f600}",
        ] {
            let o = std::process::Command::new("bash")
                .arg("-c")
                .arg(format!("printf %s {}", word(w)))
                .output()
                .unwrap();
            assert_eq!(String::from_utf8(o.stdout).unwrap(), w, "{}", word(w));
        }
    }
}
