//! Each operator on hand-made chromosomes, before → after (Ferreira's semantics).

use gep_core::operators::*;
use gep_core::*;

/// F = {+, *}, T = {a, b, c, 2}; h = 4, t = 5.
fn alphabet() -> Alphabet {
    Alphabet::builder()
        .function("+", 2)
        .function("*", 2)
        .terminal("a", TerminalKind::Input)
        .terminal("b", TerminalKind::Input)
        .terminal("c", TerminalKind::Input)
        .terminal("2", TerminalKind::Constant(2.0))
        .build()
        .unwrap()
}

fn genome(genes: usize, linking: Linking) -> Genome {
    Genome::new(alphabet(), 4, genes, linking).unwrap()
}

fn le_genome() -> Genome {
    let a = alphabet();
    let set = vec![
        LinkerTemplate::parse("+", "+(g1, g2)", &a).unwrap(),
        LinkerTemplate::parse("*", "*(g1, g2)", &a).unwrap(),
    ];
    Genome::new(a, 4, 2, Linking::Evolved(set)).unwrap()
}

fn chrom(g: &Genome, text: &str) -> Chromosome {
    Chromosome::parse(text, g, vec![]).unwrap()
}

fn karva(g: &Genome, c: &Chromosome) -> String {
    c.to_karva(g)
}

#[test]
fn is_inserts_into_head_shifts_and_keeps_tails() {
    let g = genome(2, Linking::Independent);
    let mut c = chrom(&g, "+*ab2abc2 | *+cba2cab");
    // run "ab2" = coding symbols 2..5 of gene 1, into gene 2's head at point 1
    assert!(is_transposition_at(&g, &mut c, 2, 3, 1, 1));
    // head *+cb → * ab2 +cb, cut back to h = 4; the tail a2cab is untouched
    assert_eq!(karva(&g, &c), "+*ab2abc2 | *ab2a2cab");
    // a run crossing from gene 1's tail into gene 2's head: "c2" + "*+", at point 2 of gene 1
    let mut c = chrom(&g, "+*ab2abc2 | *+cba2cab");
    assert!(is_transposition_at(&g, &mut c, 7, 4, 0, 2));
    assert_eq!(karva(&g, &c), "+*c22abc2 | *+cba2cab");
    // the root is never an insertion point
    assert!(!is_transposition_at(&g, &mut c, 0, 1, 0, 0));
}

#[test]
fn ris_scans_to_a_function_and_inserts_at_the_root() {
    let g = genome(1, Linking::Independent);
    let mut c = chrom(&g, "ab*+abc2a");
    // from point 0 the first function is '*' at 2; run "*+a" goes to the root
    assert!(ris_transposition_at(&g, &mut c, 0, 0, 3));
    assert_eq!(karva(&g, &c), "*+aaabc2a");
    // no function at or after the point: nothing happens
    let mut c = chrom(&g, "+ab2abc2a");
    let before = c.clone();
    assert!(!ris_transposition_at(&g, &mut c, 0, 1, 2));
    assert_eq!(c, before);
}

#[test]
fn gene_transposition_moves_a_gene_to_the_front() {
    let g = genome(3, Linking::Independent);
    let mut c = chrom(&g, "+aaaaaaaa | *bbbbbbbb | +cccccccc");
    assert!(gene_transposition_at(&g, &mut c, 2));
    // Ferreira: moved and deleted where it was (not swapped as in geppy)
    assert_eq!(karva(&g, &c), "+cccccccc | +aaaaaaaa | *bbbbbbbb");
    assert!(!gene_transposition_at(&g, &mut c, 0));
}

#[test]
fn one_point_exchanges_the_suffix() {
    let g = genome(2, Linking::Independent);
    let mut a = chrom(&g, "+aaaaaaaa | +aaaaaaaa");
    let mut b = chrom(&g, "*bbbbbbbb | *bbbbbbbb");
    one_point_at(&g, &mut a, &mut b, 12);
    assert_eq!(karva(&g, &a), "+aaaaaaaa | +aabbbbbb");
    assert_eq!(karva(&g, &b), "*bbbbbbbb | *bbaaaaaa");
}

#[test]
fn two_point_exchanges_the_middle() {
    let g = genome(2, Linking::Independent);
    let mut a = chrom(&g, "+aaaaaaaa | +aaaaaaaa");
    let mut b = chrom(&g, "*bbbbbbbb | *bbbbbbbb");
    two_point_at(&g, &mut a, &mut b, 7, 10);
    assert_eq!(karva(&g, &a), "+aaaaaabb | *aaaaaaaa");
    assert_eq!(karva(&g, &b), "*bbbbbbaa | +bbbbbbbb");
}

#[test]
fn gene_recombination_exchanges_one_whole_gene() {
    let g = genome(3, Linking::Independent);
    let mut a = chrom(&g, "+aaaaaaaa | +aaaaaaaa | +aaaaaaaa");
    let mut b = chrom(&g, "*bbbbbbbb | *bbbbbbbb | *bbbbbbbb");
    gene_recombination_at(&g, &mut a, &mut b, 1);
    assert_eq!(karva(&g, &a), "+aaaaaaaa | *bbbbbbbb | +aaaaaaaa");
    assert_eq!(karva(&g, &b), "*bbbbbbbb | +aaaaaaaa | *bbbbbbbb");
}

#[test]
fn linker_symbol_moves_with_one_and_two_point_only() {
    let g = le_genome();
    let mut a = chrom(&g, "+aaaaaaaa | +aaaaaaaa @ +");
    let mut b = chrom(&g, "*bbbbbbbb | *bbbbbbbb @ *");
    // one-point: the linker is the last position, so it always goes with the suffix
    one_point_at(&g, &mut a, &mut b, 17);
    assert_eq!(karva(&g, &a), "+aaaaaaaa | +aaaaaaab @ *");
    // two-point ending before the linker leaves it in place
    two_point_at(&g, &mut a, &mut b, 0, 1);
    assert_eq!(karva(&g, &a), "*aaaaaaaa | +aaaaaaab @ *");
    // two-point over the linker position (18) exchanges it
    two_point_at(&g, &mut a, &mut b, 18, 19);
    assert_eq!(karva(&g, &a), "*aaaaaaaa | +aaaaaaab @ +");
    // gene operators never touch it
    gene_recombination_at(&g, &mut a, &mut b, 0);
    gene_transposition_at(&g, &mut a, 1);
    assert_eq!(a.linker, Some(0));
}

#[test]
fn constants_travel_with_their_genes() {
    let a = Alphabet::builder()
        .function("+", 2)
        .terminal("x", TerminalKind::Input)
        .terminal("?", TerminalKind::RandomConstant)
        .build()
        .unwrap();
    let rnc = RncConfig {
        count: 2,
        ..RncConfig::default()
    };
    let g = Genome::with_constants(a, 2, 2, Linking::Independent, Some(rnc)).unwrap();
    let mut c = Chromosome::parse(
        "+?xx? : 1 0 1 | +xx?? : 0 0 0",
        &g,
        vec![0.1, 0.2, 0.3, 0.4],
    )
    .unwrap();
    assert!(gene_transposition_at(&g, &mut c, 1));
    assert_eq!(c.constants, vec![0.3, 0.4, 0.1, 0.2]);
    // the first ? of the ORF reads Dc[0] = 1 → constant 0.2 of (now) gene 2
    let ph = Phenotype::express(&g, &LinkerPrograms::new(&g), &c);
    assert_eq!(ph.ops()[ph.ops().len() - 2], Op::Constant(0.2));
}

#[test]
fn inversion_reverses_a_head_segment_and_nothing_else() {
    let g = genome(2, Linking::Independent);
    let mut c = chrom(&g, "+*ab2abc2 | *+cba2cab");
    // positions 0..=2 of gene 2's head: "*+c" → "c+*"
    assert!(inversion_at(&g, &mut c, 1, 0, 2));
    assert_eq!(karva(&g, &c), "+*ab2abc2 | c+*ba2cab");
    // a segment needs two symbols inside the head
    assert!(!inversion_at(&g, &mut c, 0, 2, 2));
    assert!(
        !inversion_at(&g, &mut c, 0, 2, 4),
        "the tail is never inverted"
    );
    // random inversions keep every chromosome valid and the tails untouched
    let mut rng = <Prng as SeedableRng>::seed_from_u64(3);
    for _ in 0..200 {
        let before = c.clone();
        assert!(inversion(&g, &mut c, &mut rng));
        c.validate(&g).unwrap();
        for gene in 0..2 {
            let tail = gene * 9 + 4..gene * 9 + 9;
            assert_eq!(c.symbols[tail.clone()], before.symbols[tail]);
        }
    }
}

/// F = {+}, T = {a, ?}, h = 3, random constants on (10 per gene).
fn rnc_genome() -> Genome {
    let a = Alphabet::builder()
        .function("+", 2)
        .terminal("a", TerminalKind::Input)
        .terminal("?", TerminalKind::RandomConstant)
        .build()
        .unwrap();
    let rnc = RncConfig {
        count: 10,
        ..Default::default()
    };
    Genome::with_constants(a, 3, 1, Linking::Independent, Some(rnc)).unwrap()
}

#[test]
fn dc_inversion_reverses_a_dc_segment() {
    let g = rnc_genome();
    let mut rng = <Prng as SeedableRng>::seed_from_u64(4);
    let mut c = Chromosome::random(&g, &mut rng);
    let coding = g.gene().coding_len();
    let before = c.symbols.clone();
    assert!(dc_inversion_at(&g, &mut c, 0, 1, 3));
    let mut want = before.clone();
    want[coding + 1..=coding + 3].reverse();
    assert_eq!(c.symbols, want);
    assert!(!dc_inversion_at(&g, &mut c, 0, 3, 4), "past the Dc domain");
    // without random constants there is no Dc domain to invert
    let plain = genome(1, Linking::Independent);
    let mut p = chrom(&plain, "+*ab2abc2");
    assert!(!dc_inversion(&plain, &mut p, &mut rng));
}

#[test]
fn dc_positions_mutate_at_their_own_rate() {
    let g = rnc_genome();
    let mut rng = <Prng as SeedableRng>::seed_from_u64(5);
    let coding = g.gene().coding_len();
    for _ in 0..100 {
        let mut c = Chromosome::random(&g, &mut rng);
        let before = c.clone();
        mutate_with(&g, &mut c, 0.0, 1.0, &mut rng);
        assert_eq!(c.symbols[..coding], before.symbols[..coding]);
        assert!(
            c.symbols[coding..]
                .iter()
                .zip(&before.symbols[coding..])
                .all(|(x, y)| x != y)
        );
    }
}

#[test]
fn homeotic_genes_hold_only_functions_and_adf_references() {
    let a = Alphabet::builder()
        .function("+", 2)
        .function("*", 2)
        .terminal("x", TerminalKind::Input)
        .linker_terminal("A1", TerminalKind::Gene(0))
        .linker_terminal("A2", TerminalKind::Gene(1))
        .build()
        .unwrap();
    let plus = a.symbol("+").unwrap();
    let times = a.symbol("*").unwrap();
    let g = Genome::new(
        a,
        3,
        3,
        Linking::Homeotic {
            cells: 1,
            functions: vec![plus, times],
        },
    )
    .unwrap();
    assert_eq!(g.conventional_genes(), 2);
    // ADF 1 = x*x, ADF 2 = x+x; the cell *(A1, +(A1, A2)) = x²·(x² + 2x)
    let c = Chromosome::parse(
        "* x x x x x x | + x x x x x x | * A1 + A1 A2 A2 A2",
        &g,
        vec![],
    )
    .unwrap();
    let p = Phenotype::express(&g, &LinkerPrograms::new(&g), &c);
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
        fn function(&self, f: FunctionId, a: &Args<'_, Self>) -> f64 {
            if f.0 == 0 {
                a.get(0) + a.get(1)
            } else {
                a.get(0) * a.get(1)
            }
        }
        fn symbol_of(&self, _v: &f64) -> Option<Symbol> {
            None
        }
    }
    assert_eq!(p.eval(&Arith, &3.0), 9.0 * (9.0 + 6.0));
    assert_eq!(p.outputs(), 1);
    // an ADF reference may not stand in a conventional gene, nor x in the homeotic one
    assert!(
        Chromosome::parse(
            "* A1 x x x x x | + x x x x x x | * A1 + A1 A2 A2 A2",
            &g,
            vec![]
        )
        .is_err()
    );
    assert!(
        Chromosome::parse(
            "* x x x x x x | + x x x x x x | * x + A1 A2 A2 A2",
            &g,
            vec![]
        )
        .is_err()
    );
    // every operator keeps the homeotic gene homeotic
    let mut rng = <Prng as SeedableRng>::seed_from_u64(9);
    let mut c = Chromosome::random(&g, &mut rng);
    c.validate(&g).unwrap();
    for _ in 0..300 {
        let mut d = Chromosome::random(&g, &mut rng);
        mutate(&g, &mut c, 0.2, &mut rng);
        is_transposition(&g, &mut c, &[1, 2, 3], &mut rng);
        ris_transposition(&g, &mut c, &[1, 2, 3], &mut rng);
        gene_transposition(&g, &mut c, &mut rng);
        inversion(&g, &mut c, &mut rng);
        one_point(&g, &mut c, &mut d, &mut rng);
        two_point(&g, &mut c, &mut d, &mut rng);
        gene_recombination(&g, &mut c, &mut d, &mut rng);
        c.validate(&g).unwrap();
        d.validate(&g).unwrap();
    }
    // references must name conventional genes
    let bad = Alphabet::builder()
        .function("+", 2)
        .terminal("x", TerminalKind::Input)
        .linker_terminal("A3", TerminalKind::Gene(2))
        .build()
        .unwrap();
    let plus = bad.symbol("+").unwrap();
    assert!(
        Genome::new(
            bad,
            3,
            3,
            Linking::Homeotic {
                cells: 1,
                functions: vec![plus]
            }
        )
        .is_err()
    );
}
