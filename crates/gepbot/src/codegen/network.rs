//! A network (`algorithm.kind = "neural"`) as standalone code: its weights as constants and
//! the forward pass gepbot computes, in f64 with the same sums in the same order and the C
//! library's tanh, so the code returns what gepbot's own evaluation returns. Continuous
//! worlds: the 8 readings (m, f32) over each sensor's range (in f32) and the battery in,
//! the chosen terminal (0 F .. 7 FR), or under differential drive the two wheel speeds
//! (tanh × the top speed, as f32), out; grid rooms: the sensor mask in, the move out.

use std::fmt::Write;

use gep_core::{Prng, RngExt, SeedableRng};
use gep_sim::network::Network;

use super::{Lang, Provenance, comments, header};
use crate::experiment::Task;

/// What the exported function reads and returns.
struct Shape {
    /// Grid room: the mask's 8 bits are the inputs.
    grid: bool,
    /// Continuous: each sensor's range (the divisor of its reading).
    ranges: [f32; 8],
    /// Continuous: whether the battery is the 9th input.
    battery: bool,
    /// Differential drive: the top wheel speed the outputs' tanh is scaled by.
    wheels: Option<f64>,
}

fn shape(task: &Task) -> Shape {
    match task {
        Task::Grid(_) => Shape {
            grid: true,
            ranges: [1.0; 8],
            battery: false,
            wheels: None,
        },
        Task::Continuous(t) => Shape {
            grid: false,
            ranges: t.network_scales(),
            battery: t.network_inputs() == 9,
            wheels: (t.network_outputs() == 2).then(|| t.mode().top_speed(t.robot()) as f64),
        },
    }
}

/// A float as a literal every language reads back exactly (Rust's shortest round trip).
fn lit(v: f64) -> String {
    format!("{v:?}")
}

/// The network of `task` as code in `lang`; with `main`, a main that reads one input per
/// line from standard input and prints the output(s), as the test vectors write them.
pub fn export_network(
    task: &Task,
    net: &Network,
    lang: Lang,
    why: &Provenance,
    main: bool,
) -> String {
    let e = lang.emitter();
    let s = shape(task);
    let (names_in, names_out) = crate::neural::io_names(task);
    let mut out = header(e, why);
    out += &comments(
        e,
        &[
            format!(
                "A {}-{}-{} network: inputs {}{}; hidden units tanh;",
                net.inputs(),
                net.hidden(),
                net.outputs(),
                names_in.join(", "),
                if s.grid {
                    " (1: a wall)"
                } else {
                    " (each reading over its range)"
                }
            ),
            match s.wheels {
                Some(top) => format!(
                    "outputs {}: tanh × {top} m/s, each wheel's speed.",
                    names_out.join(", ")
                ),
                None => format!(
                    "outputs {}: the largest is chosen (its index returned).",
                    super::numbered(&names_out)
                ),
            },
        ],
    );
    out += &match lang {
        Lang::C => c(net, &s, main),
        Lang::Rust => rust(net, &s, main),
        Lang::Python => python(net, &s, main),
    };
    out
}

/// The rows of a layer's weights (one per receiving unit) and its biases.
fn layer(net: &Network, second: bool) -> (Vec<Vec<f64>>, Vec<f64>) {
    let (ni, nh, no) = (net.inputs(), net.hidden(), net.outputs());
    let w = net.weights();
    let (base, rows, width) = if second {
        (nh * (ni + 1), no, nh)
    } else {
        (0, nh, ni)
    };
    let row = |j: usize| &w[base + j * (width + 1)..base + (j + 1) * (width + 1)];
    (
        (0..rows).map(|j| row(j)[1..].to_vec()).collect(),
        (0..rows).map(|j| row(j)[0]).collect(),
    )
}

fn joined(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| lit(*v))
        .collect::<Vec<_>>()
        .join(", ")
}

fn ranges_text(s: &Shape, suffix: &str) -> String {
    s.ranges
        .iter()
        .map(|r| format!("{r:?}{suffix}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn c(net: &Network, s: &Shape, main: bool) -> String {
    let (ni, nh, no) = (net.inputs(), net.hidden(), net.outputs());
    let (w1, b1) = layer(net, false);
    let (w2, b2) = layer(net, true);
    let rows = |w: &[Vec<f64>]| {
        w.iter()
            .map(|r| format!("    {{{}}}", joined(r)))
            .collect::<Vec<_>>()
            .join(",\n")
    };
    let mut o = format!(
        "\n#include <math.h>\n\n/* compile with -lm (tanh) */\nstatic const double W1[{nh}][{ni}] = {{\n{}\n}};\nstatic const double B1[{nh}] = {{{}}};\nstatic const double W2[{no}][{nh}] = {{\n{}\n}};\nstatic const double B2[{no}] = {{{}}};\n",
        rows(&w1),
        joined(&b1),
        rows(&w2),
        joined(&b2)
    );
    let (sig, fill) = if s.grid {
        (
            "int controller(unsigned char mask)".to_string(),
            format!("    for (int i = 0; i < {ni}; i++) x[i] = (double)((mask >> i) & 1);\n"),
        )
    } else {
        o += &format!(
            "static const float RANGE[8] = {{{}}};\n",
            ranges_text(s, "f")
        );
        let battery = if s.battery {
            "    x[8] = (double)battery;\n"
        } else {
            ""
        };
        let sig = match s.wheels {
            Some(_) => "void controller(const float sensors[8], float battery, float wheels[2])",
            None => "int controller(const float sensors[8], float battery)",
        };
        (
            sig.to_string(),
            format!(
                "    (void)battery;\n    for (int i = 0; i < 8; i++) x[i] = (double)(sensors[i] / RANGE[i]);\n{battery}"
            ),
        )
    };
    o += &format!(
        "\n{sig} {{\n    double x[{ni}], h[{nh}], o[{no}];\n{fill}    for (int j = 0; j < {nh}; j++) {{\n        double s = B1[j];\n        for (int i = 0; i < {ni}; i++) s += W1[j][i] * x[i];\n        h[j] = tanh(s);\n    }}\n    for (int k = 0; k < {no}; k++) {{\n        double s = B2[k];\n        for (int j = 0; j < {nh}; j++) s += W2[k][j] * h[j];\n        o[k] = s;\n    }}\n"
    );
    o += &match s.wheels {
        Some(top) => format!(
            "    wheels[0] = (float)(tanh(o[0]) * {t});\n    wheels[1] = (float)(tanh(o[1]) * {t});\n}}\n",
            t = lit(top)
        ),
        None => format!(
            "    int best = 0;\n    for (int k = 1; k < {no}; k++) if (o[k] > o[best]) best = k;\n    return best;\n}}\n"
        ),
    };
    if main {
        o += &if s.grid {
            "\n#include <stdio.h>\nint main(void) {\n    unsigned mask;\n    while (scanf(\"%u\", &mask) == 1) printf(\"%d\\n\", controller((unsigned char)mask));\n    return 0;\n}\n".to_string()
        } else {
            let call = match s.wheels {
                Some(_) => {
                    "float w[2];\n        controller(v, v[8], w);\n        printf(\"%.9f,%.9f\\n\", (double)w[0], (double)w[1]);"
                }
                None => "printf(\"%d\\n\", controller(v, v[8]));",
            };
            format!(
                "\n#include <stdio.h>\n#include <stdlib.h>\n#include <string.h>\nint main(void) {{\n    char line[1024];\n    while (fgets(line, sizeof line, stdin)) {{\n        float v[9] = {{0}};\n        int n = 0;\n        for (char *t = strtok(line, \",\"); t && n < 9; t = strtok(NULL, \",\")) v[n++] = strtof(t, NULL);\n        {call}\n    }}\n    return 0;\n}}\n"
            )
        };
    }
    o
}

fn rust(net: &Network, s: &Shape, main: bool) -> String {
    let (ni, nh, no) = (net.inputs(), net.hidden(), net.outputs());
    let (w1, b1) = layer(net, false);
    let (w2, b2) = layer(net, true);
    let rows = |w: &[Vec<f64>]| {
        w.iter()
            .map(|r| format!("    [{}],", joined(r)))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let mut o = format!(
        "\npub const W1: [[f64; {ni}]; {nh}] = [\n{}\n];\npub const B1: [f64; {nh}] = [{}];\npub const W2: [[f64; {nh}]; {no}] = [\n{}\n];\npub const B2: [f64; {no}] = [{}];\n",
        rows(&w1),
        joined(&b1),
        rows(&w2),
        joined(&b2)
    );
    let (sig, fill) = if s.grid {
        (
            "pub fn controller(mask: u8) -> usize".to_string(),
            format!(
                "    let x: [f64; {ni}] = std::array::from_fn(|i| f64::from((mask >> i) & 1));\n"
            ),
        )
    } else {
        o += &format!("pub const RANGE: [f32; 8] = [{}];\n", ranges_text(s, ""));
        let ret = if s.wheels.is_some() {
            "[f32; 2]"
        } else {
            "usize"
        };
        let battery = if s.battery {
            "    x[8] = battery as f64;\n"
        } else {
            "    let _ = battery;\n"
        };
        (
            format!("pub fn controller(sensors: &[f32; 8], battery: f32) -> {ret}"),
            format!(
                "    let mut x = [0.0f64; {ni}];\n    for i in 0..8 {{\n        x[i] = (sensors[i] / RANGE[i]) as f64;\n    }}\n{battery}"
            ),
        )
    };
    o += &format!(
        "\n/// The network's output for its input.\n{sig} {{\n{fill}    let mut h = [0.0f64; {nh}];\n    for j in 0..{nh} {{\n        let mut s = B1[j];\n        for i in 0..{ni} {{\n            s += W1[j][i] * x[i];\n        }}\n        h[j] = s.tanh();\n    }}\n    let mut o = [0.0f64; {no}];\n    for k in 0..{no} {{\n        let mut s = B2[k];\n        for j in 0..{nh} {{\n            s += W2[k][j] * h[j];\n        }}\n        o[k] = s;\n    }}\n"
    );
    o += &match s.wheels {
        Some(top) => format!(
            "    [(o[0].tanh() * {t}) as f32, (o[1].tanh() * {t}) as f32]\n}}\n",
            t = lit(top)
        ),
        None => format!(
            "    let mut best = 0;\n    for k in 1..{no} {{\n        if o[k] > o[best] {{\n            best = k;\n        }}\n    }}\n    best\n}}\n"
        ),
    };
    if main {
        o += &if s.grid {
            "\nfn main() {\n    use std::io::BufRead;\n    for line in std::io::stdin().lock().lines() {\n        let Ok(mask) = line.unwrap_or_default().trim().parse::<u8>() else { continue };\n        println!(\"{}\", controller(mask));\n    }\n}\n".to_string()
        } else {
            let print = match s.wheels {
                Some(_) => {
                    "let w = controller(&s, v[8]);\n        println!(\"{:.9},{:.9}\", w[0], w[1]);"
                }
                None => "println!(\"{}\", controller(&s, v[8]));",
            };
            format!(
                "\nfn main() {{\n    use std::io::BufRead;\n    for line in std::io::stdin().lock().lines() {{\n        let line = line.unwrap_or_default();\n        let mut v = [0.0f32; 9];\n        for (i, t) in line.trim().split(',').take(9).enumerate() {{\n            v[i] = t.trim().parse().unwrap_or(0.0);\n        }}\n        let s: [f32; 8] = v[..8].try_into().unwrap();\n        {print}\n    }}\n}}\n"
            )
        };
    }
    o
}

fn python(net: &Network, s: &Shape, main: bool) -> String {
    let (ni, nh, no) = (net.inputs(), net.hidden(), net.outputs());
    let (w1, b1) = layer(net, false);
    let (w2, b2) = layer(net, true);
    let rows = |w: &[Vec<f64>]| {
        w.iter()
            .map(|r| format!("    [{}],", joined(r)))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let mut o = format!(
        "\nimport math\nimport struct\nimport sys\n\n\ndef _f32(v):\n    \"\"\"v rounded to a 32-bit float, as the robot's readings are.\"\"\"\n    return struct.unpack(\"f\", struct.pack(\"f\", v))[0]\n\n\nW1 = [\n{}\n]\nB1 = [{}]\nW2 = [\n{}\n]\nB2 = [{}]\n",
        rows(&w1),
        joined(&b1),
        rows(&w2),
        joined(&b2)
    );
    let (sig, fill) = if s.grid {
        (
            "def controller(mask):".to_string(),
            format!("    x = [float((mask >> i) & 1) for i in range({ni})]\n"),
        )
    } else {
        o += &format!("RANGE = [_f32(r) for r in [{}]]\n", ranges_text(s, ""));
        let battery = if s.battery {
            "    x.append(_f32(battery))\n"
        } else {
            ""
        };
        (
            "def controller(sensors, battery=0.0):".to_string(),
            format!("    x = [_f32(_f32(sensors[i]) / RANGE[i]) for i in range(8)]\n{battery}"),
        )
    };
    o += &format!(
        "\n\n{sig}\n    \"\"\"The network's output for its input.\"\"\"\n{fill}    h = []\n    for j in range({nh}):\n        s = B1[j]\n        for i in range({ni}):\n            s += W1[j][i] * x[i]\n        h.append(math.tanh(s))\n    o = []\n    for k in range({no}):\n        s = B2[k]\n        for j in range({nh}):\n            s += W2[k][j] * h[j]\n        o.append(s)\n"
    );
    o += &match s.wheels {
        Some(top) => format!(
            "    return [_f32(math.tanh(o[0]) * {t}), _f32(math.tanh(o[1]) * {t})]\n",
            t = lit(top)
        ),
        None => format!(
            "    best = 0\n    for k in range(1, {no}):\n        if o[k] > o[best]:\n            best = k\n    return best\n"
        ),
    };
    if main {
        o += &if s.grid {
            "\n\nif __name__ == \"__main__\":\n    for line in sys.stdin:\n        if line.strip():\n            print(controller(int(line)))\n".to_string()
        } else {
            let print = match s.wheels {
                Some(_) => {
                    "w = controller(v[:8], v[8])\n            print(\"%.9f,%.9f\" % (w[0], w[1]))"
                }
                None => "print(controller(v[:8], v[8]))",
            };
            format!(
                "\n\nif __name__ == \"__main__\":\n    for line in sys.stdin:\n        if line.strip():\n            v = [_f32(float(t)) for t in line.split(\",\")][:9]\n            v += [0.0] * (9 - len(v))\n            {print}\n"
            )
        };
    }
    o
}

/// Test vectors of a network: for a grid room every mask and its move; for a continuous
/// world `count` seeded draws of the readings in [0, range] and the battery in [0, 1], and
/// the chosen terminal or the two wheel speeds (9 decimals), as gepbot computes them.
pub fn network_vectors(task: &Task, net: &Network, count: usize) -> String {
    let mut out = String::new();
    let mut hidden = vec![0.0; net.hidden()];
    let mut o = vec![0.0; net.outputs()];
    match task {
        Task::Grid(_) => {
            for (m, k) in gep_sim::grid::network_moves(net).iter().enumerate() {
                let _ = writeln!(out, "{m};{k}");
            }
        }
        Task::Continuous(t) => {
            let s = shape(task);
            let mut rng = Prng::seed_from_u64(1);
            let range = t.robot().range;
            for _ in 0..count {
                let sensors: Vec<f32> = (0..8)
                    .map(|_| {
                        if rng.random_bool(0.25) {
                            range
                        } else {
                            rng.random_range(0.0..range)
                        }
                    })
                    .collect();
                let battery: f32 = rng.random_range(0.0..1.0);
                let mut x: Vec<f64> = (0..8).map(|i| (sensors[i] / s.ranges[i]) as f64).collect();
                if s.battery {
                    x.push(battery as f64);
                }
                let inputs: Vec<String> = sensors
                    .iter()
                    .chain([&battery])
                    .map(|v| v.to_string())
                    .collect();
                let result = match s.wheels {
                    Some(top) => {
                        net.forward(&x, &mut hidden, &mut o);
                        let w = |v: f64| (v.tanh() * top) as f32;
                        format!("{:.9},{:.9}", w(o[0]), w(o[1]))
                    }
                    None => net.choose(&x, &mut hidden, &mut o).to_string(),
                };
                let _ = writeln!(out, "{};{result}", inputs.join(","));
            }
        }
    }
    out
}
