//! Decoding and evaluating every kind of linking on hand-made chromosomes: independent
//! outputs, fixed linkers, evolved linkers (LE), the regulator (RG), random constants and
//! column-wise evaluation.

use gep_core::*;

/// Grid-style Boolean semantics with actions: a value is an action, a sensor bit or a bare
/// bit; `If(x, y, z)` returns x when x is an action (the study's rule), else y or z.
#[derive(Clone, Copy, Debug, PartialEq)]
enum V {
    Action(u16),
    Bit(bool),
    Sensor(u16, bool),
}

struct Grid;

impl Primitives for Grid {
    type Value = V;
    type Env = [bool; 2]; // F, L
    fn terminal(&self, t: TerminalId, env: &[bool; 2]) -> V {
        match t.0 {
            0 | 1 => V::Sensor(t.0, env[t.0 as usize]),
            k => V::Action(k),
        }
    }
    fn constant(&self, c: f64) -> V {
        V::Bit(c != 0.0)
    }
    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> V {
        let bit = |v: V| match v {
            V::Bit(b) | V::Sensor(_, b) => Some(b),
            V::Action(_) => None,
        };
        let x = a.get(0);
        let Some(xb) = bit(x) else { return x };
        match f.0 {
            0 => {
                if xb {
                    a.get(1)
                } else {
                    a.get(2)
                }
            }
            1 => {
                if xb {
                    V::Bit(true)
                } else {
                    a.get(1)
                }
            }
            _ => {
                if !xb {
                    V::Bit(false)
                } else {
                    a.get(1)
                }
            }
        }
    }
    fn symbol_of(&self, v: &V) -> Option<Symbol> {
        match v {
            V::Action(t) | V::Sensor(t, _) => Some(Symbol(3 + t)),
            V::Bit(_) => None,
        }
    }
}

fn grid_alphabet() -> Alphabet {
    Alphabet::builder()
        .function("If", 3)
        .function("Or", 2)
        .function("And", 2)
        .terminal("F", TerminalKind::Input)
        .terminal("L", TerminalKind::Input)
        .terminal("MF", TerminalKind::Action)
        .terminal("ML", TerminalKind::Action)
        .build()
        .unwrap()
}

fn express(g: &Genome, text: &str) -> Phenotype {
    Phenotype::express(
        g,
        &LinkerPrograms::new(g),
        &Chromosome::parse(text, g, vec![]).unwrap(),
    )
}

#[test]
fn fixed_if_linker_picks_gene_by_front_sensor() {
    let a = grid_alphabet();
    let t = LinkerTemplate::parse("IF", "If(F, g1, g2)", &a).unwrap();
    let g = Genome::new(a, 2, 2, Linking::Fixed(t)).unwrap();
    // gene 1 = ML, gene 2 = MF
    let ph = express(&g, "ML MF F L F L F | MF ML F F L L F");
    assert_eq!(ph.eval_traced(&Grid, &[true, false]), (V::Action(3), 0));
    assert_eq!(ph.eval_traced(&Grid, &[false, false]), (V::Action(2), 1));
    assert_eq!(ph.expression(g.alphabet()), "If(F, ML, MF)");
}

#[test]
fn evolved_linkers_follow_the_linker_symbol() {
    let a = grid_alphabet();
    let set = vec![
        LinkerTemplate::parse("If", "If(F, g1, g2)", &a).unwrap(),
        LinkerTemplate::parse("And", "And(g1, g2)", &a).unwrap(),
        LinkerTemplate::parse("Or", "Or(g1, g2)", &a).unwrap(),
    ];
    let g = Genome::new(a, 2, 2, Linking::Evolved(set)).unwrap();
    let env = [false, true];
    // gene 1 = L (reads 1), gene 2 = MF
    let or = express(&g, "L MF F L F L F | MF ML F F L L F @ Or");
    assert_eq!(
        or.eval(&Grid, &env),
        V::Bit(true),
        "Or returns the 1 of gene 1"
    );
    let and = express(&g, "L MF F L F L F | MF ML F F L L F @ And");
    assert_eq!(
        and.eval_traced(&Grid, &env),
        (V::Action(2), 1),
        "And goes on to gene 2"
    );
    // an action from gene 1 wins in Or and And alike
    let act = express(&g, "ML MF F L F L F | MF ML F F L L F @ And");
    assert_eq!(act.eval_traced(&Grid, &env), (V::Action(3), 0));
    assert_eq!(or.linker(), Some(2));
    assert_ne!(or.key(), and.key(), "the cache key includes the linker");
}

#[test]
fn regulator_routes_by_the_symbol_it_returns() {
    let a = grid_alphabet();
    let actions = vec![a.symbol("MF").unwrap(), a.symbol("ML").unwrap()];
    let rule = RegulatorRule {
        routes: vec![(actions, 1)],
        otherwise: 2,
    };
    let g = Genome::new(a, 2, 3, Linking::Regulated(rule)).unwrap();
    // regulator If(F, MF, L): F=1 → MF (an action) → gene 2; F=0 → L (a sensor) → gene 3
    let ph = express(&g, "If F MF L L L L | MF F F F F F F | ML F F F F F F");
    assert_eq!(ph.eval_traced(&Grid, &[true, false]), (V::Action(2), 1));
    assert_eq!(ph.eval_traced(&Grid, &[false, false]), (V::Action(3), 2));
    assert!(
        ph.expression(g.alphabet())
            .starts_with("regulator = If(F, MF, L); g2 = MF")
    );
    assert!(
        Genome::new(
            grid_alphabet(),
            2,
            2,
            Linking::Regulated(RegulatorRule {
                routes: vec![],
                otherwise: 1
            })
        )
        .is_err()
    );
}

#[test]
fn independent_genes_give_one_output_each() {
    let g = Genome::new(grid_alphabet(), 2, 2, Linking::Independent).unwrap();
    let ph = express(&g, "MF F F F F F F | If F ML MF L L L");
    let mut out = [V::Bit(false); 2];
    ph.eval_outputs(&Grid, &[true, false], &mut out);
    assert_eq!(out, [V::Action(2), V::Action(3)]);
    assert_eq!(ph.outputs(), 2);
    assert_eq!(ph.orf_lens(), vec![1, 4]);
    assert!(ph.terminal_root(0));
}

struct Arith;

impl Primitives for Arith {
    type Value = f64;
    type Env = f64;
    fn terminal(&self, _t: TerminalId, x: &f64) -> f64 {
        *x
    }
    fn constant(&self, c: f64) -> f64 {
        c
    }
    fn symbol_of(&self, _value: &f64) -> Option<Symbol> {
        None
    }
    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> f64 {
        match f.0 {
            0 => a.get(0) + a.get(1),
            _ => a.get(0) * a.get(1),
        }
    }
}

impl BatchPrimitives for Arith {
    type Cases = [f64];
    fn terminal_column(&self, _t: TerminalId, xs: &[f64], out: &mut [f64]) {
        out.copy_from_slice(xs);
    }
    fn function_column(&self, f: FunctionId, ch: &[f64], out: &mut [f64]) {
        let (a, b) = ch.split_at(out.len());
        for i in 0..out.len() {
            out[i] = if f.0 == 0 { a[i] + b[i] } else { a[i] * b[i] };
        }
    }
}

#[test]
fn random_constants_and_columns_agree_with_scalar_evaluation() {
    let a = Alphabet::builder()
        .function("+", 2)
        .function("*", 2)
        .terminal("x", TerminalKind::Input)
        .terminal("?", TerminalKind::RandomConstant)
        .build()
        .unwrap();
    let rnc = RncConfig {
        count: 3,
        ..RncConfig::default()
    };
    let sum = LinkerTemplate::fold("+", Symbol(0), 2);
    let g = Genome::with_constants(a, 3, 2, Linking::Fixed(sum), Some(rnc)).unwrap();
    // gene 1: +(*(x, ?), ?) with Dc 2 0 → x·c0 + c2; gene 2: x
    let c = Chromosome::parse(
        "+*?x??x : 2 0 1 1 | x+*x?xx : 0 0 0 0",
        &g,
        vec![0.5, 0.25, -2.0, 9.0, 9.0, 9.0],
    )
    .unwrap();
    let ph = Phenotype::express(&g, &LinkerPrograms::new(&g), &c);
    // breadth-first: the ?s are read in the order +'s second child, then *'s second child
    assert_eq!(ph.expression(g.alphabet()), "(((x * 0.5) + -2) + x)");
    let xs = [-1.0, 0.0, 2.0, 3.5];
    let mut scratch = Vec::new();
    let col = ph
        .eval_columns(&Arith, &xs[..], xs.len(), &mut scratch)
        .to_vec();
    for (x, y) in xs.iter().zip(&col) {
        assert_eq!(ph.eval(&Arith, x), *y);
        assert_eq!(*y, x * 0.5 - 2.0 + x);
    }
}

/// Semantics that read every terminal as x and look functions up by name.
struct ByName(FunctionTable<char>);

impl Primitives for ByName {
    type Value = f64;
    type Env = f64;
    fn terminal(&self, _t: TerminalId, x: &f64) -> f64 {
        *x
    }
    fn constant(&self, c: f64) -> f64 {
        c
    }
    fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> f64 {
        match self.0[f] {
            '+' => a.get(0) + a.get(1),
            '-' => a.get(0) - a.get(1),
            _ => a.get(0) * a.get(1),
        }
    }
    fn symbol_of(&self, _value: &f64) -> Option<Symbol> {
        None
    }
}

fn by_name(order: &[&str]) -> (Genome, ByName) {
    let mut b = Alphabet::builder();
    for f in order {
        b = b.function(f, 2);
    }
    let a = b
        .terminal("x", TerminalKind::Input)
        .terminal("2", TerminalKind::Constant(2.0))
        .build()
        .unwrap();
    let table = FunctionTable::new(&a, order.iter().map(|&f| (f, f.chars().next().unwrap())));
    let g = Genome::new(a, 3, 1, Linking::Independent).unwrap();
    (g, ByName(table.unwrap()))
}

#[test]
fn constant_terminals_need_no_user_code() {
    // terminal() reads x for every terminal; the constant 2 still counts 2: +x2 at x = 10 is 12
    let (g, p) = by_name(&["+", "-", "*"]);
    let c = Chromosome::parse("+x2xxxx", &g, vec![]).unwrap();
    let ph = Phenotype::express(&g, &LinkerPrograms::new(&g), &c);
    assert_eq!(ph.eval(&p, &10.0), 12.0);
}

#[test]
fn reordering_the_alphabet_keeps_the_semantics() {
    let (g1, p1) = by_name(&["+", "-", "*"]);
    let (g2, p2) = by_name(&["*", "+", "-"]);
    for text in ["-*x2xxx", "+-xx2xx", "*+-x2xx"] {
        let value = |g: &Genome, p: &ByName| {
            let c = Chromosome::parse(text, g, vec![]).unwrap();
            Phenotype::express(g, &LinkerPrograms::new(g), &c).eval(p, &3.0)
        };
        assert_eq!(value(&g1, &p1), value(&g2, &p2), "{text}");
    }
}
