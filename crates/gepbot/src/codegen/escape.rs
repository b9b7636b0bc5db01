//! Run-file text inside a comment of exported code: every character that could end the
//! comment or hide what the compiler reads from whoever reads the code, as an escape.

/// Whether `c` may not stand verbatim in a comment: a control character (line breaks
/// included), a Unicode line or paragraph separator, or an invisible direction mark.
pub fn needs_escape(c: char) -> bool {
    gep_runfile::shell::needs_escape(c)
}

/// `text` with every character that [`needs_escape`] written as `spell` says.
pub fn escape(text: &str, spell: impl Fn(char) -> String) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if needs_escape(c) {
            out += &spell(c);
        } else {
            out.push(c);
        }
    }
    out
}

/// `c` as C and Python spell it in a string literal: `\n`, `\r`, `\t`, `\xNN`, `\uNNNN`.
pub fn c_style(c: char) -> String {
    match c {
        '\n' => "\\n".to_string(),
        '\r' => "\\r".to_string(),
        '\t' => "\\t".to_string(),
        c if (c as u32) < 0x100 => format!("\\x{:02x}", c as u32),
        c if (c as u32) < 0x10000 => format!("\\u{:04x}", c as u32),
        c => format!("\\U{:08x}", c as u32),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_text_is_kept() {
        let t = "From runs/é x.mcap run 0, IFLTE(F, 0.5, *, /) \\ ?? `~";
        assert_eq!(escape(t, c_style), t);
    }

    #[test]
    fn line_breaks_and_hidden_marks_are_escaped() {
        let t = "a\nb\rc\td\u{0}e\u{1b}f\u{85}g\u{2028}h\u{202e}i\u{2067}j\u{feff}";
        assert_eq!(
            escape(t, c_style),
            "a\\nb\\rc\\td\\x00e\\x1bf\\x85g\\u2028h\\u202ei\\u2067j\\ufeff"
        );
        let rust = escape(t, |c| c.escape_default().to_string());
        assert_eq!(
            rust,
            "a\\nb\\rc\\td\\u{0}e\\u{1b}f\\u{85}g\\u{2028}h\\u{202e}i\\u{2067}j\\u{feff}"
        );
    }
}
