//! C99: a `controller` function writing its outputs, `//` comments.

use super::escape::{c_style, escape};
use super::{ControllerCode, Emitter};

/// Spells an exported controller in C99.
pub struct CEmitter;

impl Emitter for CEmitter {
    fn comment_marker(&self) -> &'static str {
        "//"
    }

    fn escape_char(&self, c: char) -> String {
        c_style(c)
    }

    /// Escaped, `*/` broken (it would end a block comment) and no line splice at the end.
    fn comment_text(&self, text: &str) -> String {
        unspliced(escape(text, c_style).replace("*/", "*\\/"))
    }

    fn grid_table(&self, entries: &str) -> String {
        format!("static const signed char TABLE[256] = {{\n{entries}\n}};\n")
    }

    fn grid_controller(&self) -> &'static str {
        "\nint controller(unsigned char mask) {\n    return TABLE[mask];\n}\n"
    }

    fn grid_main(&self) -> &'static str {
        GRID_MAIN
    }

    fn iflte(&self, a: &str, b: &str, y: &str, z: &str) -> String {
        format!("(r[{a}] <= r[{b}] ? {y} : {z})")
    }

    fn gene_fn(&self, g: usize, _n: usize, e: &str) -> String {
        format!("static int gene_{g}(const float *r) {{\n    return {e};\n}}\n\n")
    }

    /// The table and `routed`, which calls the gene the table names.
    fn route_table(&self, route: &str, n: usize, genes: usize) -> String {
        let arms: Vec<String> = (1..genes)
            .map(|g| format!("    case {g}: return gene_{g}(r);"))
            .collect();
        format!(
            "static const int ROUTE[{n}] = {{{route}}};\n\nstatic int routed(const float *r) {{\n    switch (ROUTE[gene_0(r)]) {{\n{}\n    default: return 0;\n    }}\n}}\n\n",
            arms.join("\n")
        )
    }

    fn routed(&self, _genes: usize) -> String {
        "routed(r)".to_string()
    }

    fn assign(&self, i: usize, v: &str) -> String {
        format!("    r[{i}] = {v};\n")
    }

    fn near(&self) -> &'static str {
        "near"
    }

    fn constant(&self, v: f32) -> String {
        format!("{v:?}f")
    }

    fn controller(&self, c: &ControllerCode) -> String {
        let outs: String = c
            .outputs
            .iter()
            .enumerate()
            .map(|(i, e)| format!("    out[{i}] = {e};\n"))
            .collect();
        format!(
            "/* writes the returned terminal(s) into out[0..{}] */\nvoid controller(const float sensors[8], float battery, int *out) {{\n    float r[{}] = {{0}};\n    float near = sensors[0];\n    for (int i = 1; i < 8; i++) if (sensors[i] < near) near = sensors[i];\n    (void)battery;\n{}\n{outs}}}\n",
            c.outputs.len(),
            c.readings,
            c.fill
        )
    }

    fn continuous_main(&self, outputs: usize) -> String {
        CONTINUOUS_MAIN.replace("OUTPUTS", &outputs.to_string())
    }
}

/// `line` not ending in a line splice, which would join the next line to the comment: a
/// last `\` (spaces may follow) is written `\x5c`, the `/` of a last trigraph `??/` `\x2f`.
fn unspliced(mut line: String) -> String {
    let end = line.trim_end_matches(' ').len();
    if line[..end].ends_with('\\') {
        line.replace_range(end - 1..end, "\\x5c");
    } else if line[..end].ends_with("??/") {
        line.replace_range(end - 1..end, "\\x2f");
    }
    line
}

/// The main of a grid controller: a mask per line in, the move out.
const GRID_MAIN: &str = r#"
#include <stdio.h>
int main(void) {
    unsigned mask;
    while (scanf("%u", &mask) == 1) printf("%d\n", controller((unsigned char)mask));
    return 0;
}
"#;

/// The main of a continuous controller (OUTPUTS: its number of outputs): the readings and
/// the battery per line in, the returned terminal(s) out.
const CONTINUOUS_MAIN: &str = r#"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
int main(void) {
    char line[1024];
    while (fgets(line, sizeof line, stdin)) {
        float v[9] = {0};
        int n = 0;
        for (char *t = strtok(line, ","); t && n < 9; t = strtok(NULL, ",")) v[n++] = strtof(t, NULL);
        int out[OUTPUTS];
        controller(v, v[8], out);
        for (int i = 0; i < OUTPUTS; i++) printf(i ? ",%d" : "%d", out[i]);
        printf("\n");
    }
    return 0;
}
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_comment_line_ends_in_a_splice() {
        let e = CEmitter;
        assert_eq!(e.comment_text("a\\"), "a\\x5c");
        assert_eq!(e.comment_text("a\\  "), "a\\x5c  ");
        assert_eq!(e.comment_text("a??/"), "a??\\x2f");
        assert_eq!(e.comment_text("a */ b"), "a *\\/ b");
        assert_eq!(e.comment_text("a\\b ??/ c"), "a\\b ??/ c");
    }
}
