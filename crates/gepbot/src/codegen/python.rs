//! Python 3: a `controller` function, `#` comments.

use super::escape::{c_style, escape};
use super::{ControllerCode, Emitter, one_or_list};

/// Spells an exported controller in Python 3.
pub struct PythonEmitter;

impl Emitter for PythonEmitter {
    fn comment_marker(&self) -> &'static str {
        "#"
    }

    fn escape_char(&self, c: char) -> String {
        c_style(c)
    }

    /// Escaped, and no `coding:` or `coding=`, which in the first two lines would set the
    /// file's encoding (PEP 263; UTF-7 would turn `+AAo-` into a line break).
    fn comment_text(&self, text: &str) -> String {
        escape(text, c_style)
            .replace("coding:", "coding\\x3a")
            .replace("coding=", "coding\\x3d")
    }

    fn grid_table(&self, entries: &str) -> String {
        format!("TABLE = [\n{entries}\n]\n")
    }

    fn grid_controller(&self) -> &'static str {
        "\n\ndef controller(mask):\n    return TABLE[mask]\n"
    }

    fn grid_main(&self) -> &'static str {
        GRID_MAIN
    }

    fn iflte(&self, a: &str, b: &str, y: &str, z: &str) -> String {
        format!("({y} if r[{a}] <= r[{b}] else {z})")
    }

    fn gene_fn(&self, g: usize, _n: usize, e: &str) -> String {
        format!("def gene_{g}(r):\n    return {e}\n\n\n")
    }

    fn route_table(&self, route: &str, _n: usize, _genes: usize) -> String {
        format!("ROUTE = [{route}]\n\n\n")
    }

    fn routed(&self, genes: usize) -> String {
        let fns: Vec<String> = (1..genes).map(|g| format!("gene_{g}")).collect();
        format!("[None, {}][ROUTE[gene_0(r)]](r)", fns.join(", "))
    }

    fn assign(&self, i: usize, v: &str) -> String {
        format!("    r[{i}] = {v}\n")
    }

    fn near(&self) -> &'static str {
        "f32(min(sensors))"
    }

    fn constant(&self, v: f32) -> String {
        format!("f32({v:?})")
    }

    fn controller(&self, c: &ControllerCode) -> String {
        format!(
            "import struct\n\n\ndef f32(x):\n    return struct.unpack(\"f\", struct.pack(\"f\", x))[0]\n\n\ndef controller(sensors, battery=0.0):\n    sensors = [f32(s) for s in sensors]\n    battery = f32(battery)\n    r = [0.0] * {}\n{}    return {}\n",
            c.readings,
            c.fill,
            one_or_list(&c.outputs)
        )
    }

    fn continuous_main(&self, _outputs: usize) -> String {
        CONTINUOUS_MAIN.to_string()
    }
}

/// The main of a grid controller: a mask per line in, the move out.
const GRID_MAIN: &str = r#"


if __name__ == "__main__":
    import sys
    for line in sys.stdin:
        print(controller(int(line)))
"#;

/// The main of a continuous controller: the readings and the battery per line in, the
/// returned terminal(s) out.
const CONTINUOUS_MAIN: &str = r#"


if __name__ == "__main__":
    import sys
    for line in sys.stdin:
        v = [float(x) for x in line.split(",")]
        out = controller(v[:8], v[8] if len(v) > 8 else 0.0)
        print(",".join(str(o) for o in (out if isinstance(out, list) else [out])))
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_comment_declares_an_encoding() {
        let e = PythonEmitter;
        assert_eq!(
            e.comment_text("x -*- coding: utf-7 -*- coding=latin-1"),
            "x -*- coding\\x3a utf-7 -*- coding\\x3dlatin-1"
        );
    }
}
