//! Controllers as standalone code (Rust, C, Python) for a real robot: a continuous controller
//! becomes nested comparisons of its readings (IFLTE), its linker or regulator included; a
//! grid controller, a pure function of the 8-bit sensor mask, becomes its 256-entry table.

use std::fmt::Write;

use anyhow::bail;
use gep_core::{Op, OutputForm, Phenotype, Primitives};
use gep_sim::continuous::{ContinuousTask, DualPrimitives, Terminals};
use gep_sim::grid::{ACTIONS, GridController, SENSORS, WallFollowing};

use crate::experiment::Task;

/// A target language.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Lang {
    /// Rust (a `pub fn controller`).
    Rust,
    /// C99 (a `controller` function).
    C,
    /// Python 3 (a `controller` function).
    Python,
}

impl Lang {
    fn comment(self) -> &'static str {
        match self {
            Lang::Python => "#",
            _ => "//",
        }
    }

    /// `if r[a] <= r[b] then y else z` as an expression.
    fn iflte(self, a: &str, b: &str, y: &str, z: &str) -> String {
        match self {
            Lang::Rust => format!("if r[{a}] <= r[{b}] {{ {y} }} else {{ {z} }}"),
            Lang::C => format!("(r[{a}] <= r[{b}] ? {y} : {z})"),
            Lang::Python => format!("({y} if r[{a}] <= r[{b}] else {z})"),
        }
    }

    fn call(self, gene: usize) -> String {
        format!("gene_{gene}(r)")
    }
}

/// What the header comment says about the controller.
pub struct Provenance {
    /// The run file, run and generation.
    pub source: String,
    /// The run's seed.
    pub seed: u64,
    /// Its recorded fitness.
    pub fitness: f64,
    /// The expression, as gepbot prints it.
    pub expression: String,
}

/// The controller as code in `lang`; with `main`, a main that reads one input per line from
/// standard input and prints the output(s).
pub fn export(
    task: &Task,
    p: &Phenotype,
    lang: Lang,
    why: &Provenance,
    main: bool,
) -> anyhow::Result<String> {
    let mut out = String::new();
    let c = lang.comment();
    let _ = writeln!(
        out,
        "{c} A controller exported by gepbot {}.",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        out,
        "{c} From {}, seed {}, fitness {}.",
        why.source, why.seed, why.fitness
    );
    let _ = writeln!(out, "{c} Expression: {}", why.expression);
    match task {
        Task::Grid(t) => grid(&mut out, t, p, lang, main),
        Task::Continuous(t, _) => continuous(&mut out, t, p, lang, main)?,
    }
    Ok(out)
}

/// The move for each 8-bit sensor mask: 0..3 = MF, MB, MR, ML; -1 = no action.
pub fn grid_table(p: &Phenotype) -> Vec<i8> {
    let mut c = GridController::new(p);
    (0..=255u8)
        .map(|m| c.decide(m).0.map_or(-1, |mv| mv as i8))
        .collect()
}

fn grid(out: &mut String, t: &WallFollowing, p: &Phenotype, lang: Lang, main: bool) {
    let c = lang.comment();
    let names = SENSORS;
    let _ = writeln!(
        out,
        "{c} Input: the sensor mask, bit i set when sensor i sees a wall ({}), read relative to\n{c} the robot's heading ({:?} model). Output: 0 {}, 1 {}, 2 {}, 3 {}, -1 no action (the\n{c} robot then does {:?}, as its [grid] no_action says).",
        names
            .iter()
            .enumerate()
            .map(|(i, n)| format!("{i} {n}"))
            .collect::<Vec<_>>()
            .join(", "),
        t.params().heading,
        ACTIONS[0],
        ACTIONS[1],
        ACTIONS[2],
        ACTIONS[3],
        t.params().no_action,
    );
    let entries: Vec<String> = grid_table(p).iter().map(i8::to_string).collect();
    let rows: Vec<String> = entries.chunks(16).map(|r| r.join(", ")).collect();
    let (table, function, program) = match lang {
        Lang::Rust => (
            "pub const TABLE: [i8; 256] = [",
            "\n/// The move for a sensor mask.\npub fn controller(mask: u8) -> i8 {\n    TABLE[mask as usize]\n}",
            RUST_GRID_MAIN,
        ),
        Lang::C => (
            "static const signed char TABLE[256] = {",
            "\nint controller(unsigned char mask) {\n    return TABLE[mask];\n}",
            C_GRID_MAIN,
        ),
        Lang::Python => (
            "TABLE = [",
            "\n\ndef controller(mask):\n    return TABLE[mask]",
            PY_GRID_MAIN,
        ),
    };
    let close = match lang {
        Lang::Rust => "];",
        Lang::C => "};",
        Lang::Python => "]",
    };
    let _ = writeln!(out, "{table}\n    {},\n{close}", rows.join(",\n    "));
    let _ = writeln!(out, "{function}");
    if main {
        out.push_str(program);
    }
}

/// The expression of node `k`: the index of the terminal it returns.
fn node(ops: &[Op], k: usize, lang: Lang) -> anyhow::Result<String> {
    Ok(match ops[k] {
        Op::Function {
            arity: 4, children, ..
        } => {
            let a: Vec<String> = (0..4)
                .map(|i| node(ops, children as usize + i, lang))
                .collect::<Result<_, _>>()?;
            lang.iflte(&a[0], &a[1], &a[2], &a[3])
        }
        Op::Terminal(t) | Op::FixedConstant(t, _) => t.0.to_string(),
        Op::Gene(g) => lang.call(g as usize),
        _ => bail!("this controller uses a node that export does not know; report it"),
    })
}

fn continuous(
    out: &mut String,
    t: &ContinuousTask,
    p: &Phenotype,
    lang: Lang,
    main: bool,
) -> anyhow::Result<()> {
    let c = lang.comment();
    let terms = t.terminals();
    let names: Vec<String> = terms
        .alphabet
        .terminals()
        .iter()
        .map(|t| t.name.clone())
        .collect();
    let _ = writeln!(
        out,
        "{c} Input: the 8 IR readings (m) {}{}. Output: the index of the\n{c} terminal returned ({}); control mode {:?}.",
        names[..8].join(", "),
        if terms.energy.is_some() {
            " and the battery E"
        } else {
            ""
        },
        names
            .iter()
            .enumerate()
            .map(|(i, n)| format!("{i} {n}"))
            .collect::<Vec<_>>()
            .join(", "),
        t.mode()
    );
    let n = terms.count;
    let genes = p.genes();
    let ops = p.ops();
    let gene_body = |g: usize| node(ops, p.gene_root(g), lang);
    let mut body = String::new();
    for g in 0..genes {
        let e = gene_body(g)?;
        match lang {
            Lang::Rust => {
                let _ = writeln!(
                    body,
                    "fn gene_{g}(r: &[f32; {n}]) -> usize {{\n    {e}\n}}\n"
                );
            }
            Lang::C => {
                let _ = writeln!(
                    body,
                    "static int gene_{g}(const float *r) {{\n    return {e};\n}}\n"
                );
            }
            Lang::Python => {
                let _ = writeln!(body, "def gene_{g}(r):\n    return {e}\n\n");
            }
        }
    }
    // the outputs as expressions; a regulated controller instead routes through ROUTE
    let mut regulated = false;
    let result: Vec<String> = match p.output_form() {
        OutputForm::Root(k) => vec![node(ops, k, lang)?],
        OutputForm::Independent => (0..genes).map(|g| lang.call(g)).collect(),
        OutputForm::Regulated(rule) => {
            // the regulator returns terminal v; DualPrimitives names it Symbol(1 + v)
            let r: Vec<String> = (0..n)
                .map(|v| {
                    rule.route(DualPrimitives.symbol_of(&(v as u16)))
                        .to_string()
                })
                .collect();
            let table = r.join(", ");
            let _ = match lang {
                Lang::Rust => writeln!(body, "const ROUTE: [usize; {n}] = [{table}];\n"),
                Lang::C => writeln!(body, "static const int ROUTE[{n}] = {{{table}}};\n"),
                Lang::Python => writeln!(body, "ROUTE = [{table}]\n\n"),
            };
            regulated = true;
            vec![match lang {
                Lang::Rust => {
                    let arms: Vec<String> = (1..genes)
                        .map(|g| format!("{g} => {},", lang.call(g)))
                        .collect();
                    format!("match ROUTE[gene_0(r)] {{ {} _ => 0 }}", arms.join(" "))
                }
                Lang::C => "routed(r)".to_string(),
                Lang::Python => {
                    let fns: Vec<String> = (1..genes).map(|g| format!("gene_{g}")).collect();
                    format!("[None, {}][ROUTE[gene_0(r)]](r)", fns.join(", "))
                }
            }]
        }
        _ => bail!("this controller's output form is not exportable"),
    };
    if regulated && lang == Lang::C {
        let arms: Vec<String> = (1..genes)
            .map(|g| format!("    case {g}: return gene_{g}(r);"))
            .collect();
        let _ = writeln!(
            body,
            "static int routed(const float *r) {{\n    switch (ROUTE[gene_0(r)]) {{\n{}\n    default: return 0;\n    }}\n}}\n",
            arms.join("\n")
        );
    }
    let consts: Vec<(usize, f32)> = terms.constants.clone();
    let fill = |lang: Lang| -> String {
        let mut s = String::new();
        let set = |s: &mut String, i: usize, v: &str| {
            let _ = match lang {
                Lang::Python => writeln!(s, "    r[{i}] = {v}"),
                _ => writeln!(s, "    r[{i}] = {v};"),
            };
        };
        for i in 0..8 {
            set(&mut s, i, &format!("sensors[{i}]"));
        }
        if let Some(e) = terms.energy {
            set(&mut s, e, "battery");
        }
        let near = match lang {
            Lang::Rust => "sensors.iter().copied().fold(f32::INFINITY, f32::min)".to_string(),
            Lang::C => "near".to_string(),
            Lang::Python => "f32(min(sensors))".to_string(),
        };
        set(&mut s, terms.near, &near);
        for &(i, v) in &consts {
            let lit = match lang {
                Lang::Rust => format!("{v:?}_f32"),
                Lang::C => format!("{v:?}f"),
                Lang::Python => format!("f32({v:?})"),
            };
            set(&mut s, i, &lit);
        }
        s
    };
    out.push('\n');
    out.push_str(&body);
    let outputs = result.len();
    match lang {
        Lang::Rust => {
            let ret = if outputs == 1 {
                "usize".to_string()
            } else {
                format!("[usize; {outputs}]")
            };
            let value = if outputs == 1 {
                result[0].clone()
            } else {
                format!("[{}]", result.join(", "))
            };
            let _ = writeln!(
                out,
                "/// The returned terminal(s) for 8 readings{}.\npub fn controller(sensors: [f32; 8], battery: f32) -> {ret} {{\n    let _ = battery;\n    let mut r = [0.0f32; {n}];\n{}    let r = &r;\n    {value}\n}}",
                if terms.energy.is_some() {
                    " and the battery"
                } else {
                    ""
                },
                fill(lang)
            );
            if main {
                let _ = write!(
                    out,
                    "{}",
                    RUST_CONT_MAIN.replace("OUTPUTS", &outputs.to_string())
                );
            }
        }
        Lang::C => {
            let _ = writeln!(
                out,
                "/* writes the returned terminal(s) into out[0..{outputs}] */"
            );
            let _ = writeln!(
                out,
                "void controller(const float sensors[8], float battery, int *out) {{\n    float r[{n}] = {{0}};\n    float near = sensors[0];\n    for (int i = 1; i < 8; i++) if (sensors[i] < near) near = sensors[i];\n    (void)battery;\n{}",
                fill(lang)
            );
            for (i, e) in result.iter().enumerate() {
                let _ = writeln!(out, "    out[{i}] = {e};");
            }
            out.push_str("}\n");
            if main {
                let _ = write!(
                    out,
                    "{}",
                    C_CONT_MAIN.replace("OUTPUTS", &outputs.to_string())
                );
            }
        }
        Lang::Python => {
            let value = if outputs == 1 {
                result[0].clone()
            } else {
                format!("[{}]", result.join(", "))
            };
            let _ = writeln!(
                out,
                "import struct\n\n\ndef f32(x):\n    return struct.unpack(\"f\", struct.pack(\"f\", x))[0]\n\n\ndef controller(sensors, battery=0.0):\n    sensors = [f32(s) for s in sensors]\n    battery = f32(battery)\n    r = [0.0] * {n}\n{}    return {value}",
                fill(lang)
            );
            if main {
                out.push_str(PY_CONT_MAIN);
            }
        }
    }
    Ok(())
}

const RUST_GRID_MAIN: &str = r#"
fn main() {
    use std::io::BufRead;
    for line in std::io::stdin().lock().lines() {
        let mask: u8 = line.unwrap().trim().parse().unwrap();
        println!("{}", controller(mask));
    }
}
"#;

const C_GRID_MAIN: &str = r#"
#include <stdio.h>
int main(void) {
    unsigned mask;
    while (scanf("%u", &mask) == 1) printf("%d\n", controller((unsigned char)mask));
    return 0;
}
"#;

const PY_GRID_MAIN: &str = r#"


if __name__ == "__main__":
    import sys
    for line in sys.stdin:
        print(controller(int(line)))
"#;

const RUST_CONT_MAIN: &str = r#"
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

const C_CONT_MAIN: &str = r#"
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

const PY_CONT_MAIN: &str = r#"


if __name__ == "__main__":
    import sys
    for line in sys.stdin:
        v = [float(x) for x in line.split(",")]
        out = controller(v[:8], v[8] if len(v) > 8 else 0.0)
        print(",".join(str(o) for o in (out if isinstance(out, list) else [out])))
"#;

/// Random inputs (seeded) and gepbot's own outputs for them, as CSV lines: for a grid
/// controller every mask and its move; for a continuous one `count` draws of the readings in
/// [0, range] (and the battery in [0, 1]) and the returned terminal(s).
pub fn vectors(task: &Task, p: &Phenotype, count: usize) -> String {
    use gep_core::{RngExt, SeedableRng};
    let mut out = String::new();
    match task {
        Task::Grid(_) => {
            for (m, a) in grid_table(p).iter().enumerate() {
                let _ = writeln!(out, "{m};{a}");
            }
        }
        Task::Continuous(t, _) => {
            let terms: &Terminals = t.terminals();
            let range = t.robot().range;
            let mut rng = gep_core::Prng::seed_from_u64(1);
            for _ in 0..count {
                let sensors: Vec<f32> = (0..8)
                    .map(|_| {
                        // a quarter of the readings at the range: nothing in sight
                        if rng.random_bool(0.25) {
                            range
                        } else {
                            rng.random_range(0.0..range)
                        }
                    })
                    .collect();
                let battery: f32 = rng.random_range(0.0..1.0);
                let mut r = terms.readings();
                r[..8].copy_from_slice(&sensors);
                r[terms.near] = sensors.iter().copied().fold(f32::INFINITY, f32::min);
                if let Some(e) = terms.energy {
                    r[e] = battery;
                }
                let outs: Vec<u16> = if t.mode().outputs() == 2 && p.outputs() == 2 {
                    let mut o = [0u16; 2];
                    p.eval_outputs(&DualPrimitives, &r, &mut o);
                    o.to_vec()
                } else {
                    vec![p.eval(&DualPrimitives, &r)]
                };
                let inputs: Vec<String> = sensors
                    .iter()
                    .chain([&battery])
                    .map(|v| v.to_string())
                    .collect();
                let outs: Vec<String> = outs.iter().map(u16::to_string).collect();
                let _ = writeln!(out, "{};{}", inputs.join(","), outs.join(","));
            }
        }
    }
    out
}
