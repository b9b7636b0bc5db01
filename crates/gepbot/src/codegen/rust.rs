//! Rust: a `pub fn controller`, `//` comments.

use super::{ControllerCode, Emitter, call, one_or_list};

/// Spells an exported controller in Rust.
pub struct RustEmitter;

impl Emitter for RustEmitter {
    fn comment_marker(&self) -> &'static str {
        "//"
    }

    fn escape_char(&self, c: char) -> String {
        c.escape_default().to_string()
    }

    fn grid_table(&self, entries: &str) -> String {
        format!("pub const TABLE: [i8; 256] = [\n{entries}\n];\n")
    }

    fn grid_controller(&self) -> &'static str {
        "\n/// The move for a sensor mask.\npub fn controller(mask: u8) -> i8 {\n    TABLE[mask as usize]\n}\n"
    }

    fn grid_main(&self) -> &'static str {
        GRID_MAIN
    }

    fn iflte(&self, a: &str, b: &str, y: &str, z: &str) -> String {
        format!("if r[{a}] <= r[{b}] {{ {y} }} else {{ {z} }}")
    }

    fn gene_fn(&self, g: usize, n: usize, e: &str) -> String {
        format!("fn gene_{g}(r: &[f32; {n}]) -> usize {{\n    {e}\n}}\n\n")
    }

    fn route_table(&self, route: &str, n: usize, _genes: usize) -> String {
        format!("const ROUTE: [usize; {n}] = [{route}];\n\n")
    }

    fn routed(&self, genes: usize) -> String {
        let arms: Vec<String> = (1..genes).map(|g| format!("{g} => {},", call(g))).collect();
        format!("match ROUTE[gene_0(r)] {{ {} _ => 0 }}", arms.join(" "))
    }

    fn assign(&self, i: usize, v: &str) -> String {
        format!("    r[{i}] = {v};\n")
    }

    fn near(&self) -> &'static str {
        "sensors.iter().copied().fold(f32::INFINITY, f32::min)"
    }

    fn constant(&self, v: f32) -> String {
        format!("{v:?}_f32")
    }

    fn controller(&self, c: &ControllerCode) -> String {
        let ret = match c.outputs.len() {
            1 => "usize".to_string(),
            k => format!("[usize; {k}]"),
        };
        let battery = if c.battery { " and the battery" } else { "" };
        format!(
            "/// The returned terminal(s) for 8 readings{battery}.\npub fn controller(sensors: [f32; 8], battery: f32) -> {ret} {{\n    let _ = battery;\n    let mut r = [0.0f32; {}];\n{}    let r = &r;\n    {}\n}}\n",
            c.readings,
            c.fill,
            one_or_list(&c.outputs)
        )
    }

    fn continuous_main(&self, outputs: usize) -> String {
        CONTINUOUS_MAIN.replace("OUTPUTS", &outputs.to_string())
    }
}

/// The main of a grid controller: a mask per line in, the move out.
const GRID_MAIN: &str = r#"
fn main() {
    use std::io::BufRead;
    for line in std::io::stdin().lock().lines() {
        let mask: u8 = line.unwrap().trim().parse().unwrap();
        println!("{}", controller(mask));
    }
}
"#;

/// The main of a continuous controller (OUTPUTS: its number of outputs): the readings and
/// the battery per line in, the returned terminal(s) out.
const CONTINUOUS_MAIN: &str = r#"
fn main() {
    use std::io::BufRead;
    for line in std::io::stdin().lock().lines() {
        let v: Vec<f32> = line.unwrap().split(',').map(|x| x.trim().parse().unwrap()).collect();
        let s: [f32; 8] = v[..8].try_into().unwrap();
        let out = controller(s, v.get(8).copied().unwrap_or(0.0));
        let out: Vec<usize> = vec![out].into_iter().flat_map(|o| Outputs::list(o)).collect();
        println!("{}", out.iter().map(|o| o.to_string()).collect::<Vec<_>>().join(","));
    }
}

trait Outputs { fn list(self) -> Vec<usize>; }
impl Outputs for usize { fn list(self) -> Vec<usize> { vec![self] } }
impl Outputs for [usize; OUTPUTS] { fn list(self) -> Vec<usize> { self.to_vec() } }
"#;
