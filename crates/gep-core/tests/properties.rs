//! Property tests: random and operated chromosomes keep their gene lengths and
//! terminals-only tails, and always decode to valid programs.

use gep_core::operators::*;
use gep_core::*;
use proptest::prelude::*;
use rand::{RngExt, SeedableRng};

fn alphabet(rnc: bool) -> Alphabet {
    let mut b = Alphabet::builder()
        .function("+", 2)
        .function("Not", 1)
        .function("If", 3)
        .function("IFLTE", 4)
        .terminal("a", TerminalKind::Input)
        .terminal("b", TerminalKind::Dual)
        .terminal("0.5", TerminalKind::Constant(0.5));
    if rnc {
        b = b.terminal("?", TerminalKind::RandomConstant);
    }
    b.build().unwrap()
}

fn genome(head: usize, genes: usize, linking: u8, rnc: bool) -> Genome {
    let a = alphabet(rnc);
    let linking = match (linking, genes) {
        (_, 1) | (0, _) => Linking::Independent,
        (1, _) => Linking::Fixed(LinkerTemplate::fold("+", Symbol(0), genes)),
        (2, _) => Linking::Evolved(vec![
            LinkerTemplate::fold("+", Symbol(0), genes),
            LinkerTemplate::parse("If", "If(a, g1, g2)", &a).unwrap(),
        ]),
        _ if genes >= 3 => Linking::Regulated(RegulatorRule {
            routes: vec![(vec![Symbol(5)], 1)],
            otherwise: 2,
        }),
        _ => Linking::Independent,
    };
    let rnc = rnc.then(|| RncConfig {
        count: 4,
        ..RncConfig::default()
    });
    Genome::with_constants(a, head, genes, linking, rnc).unwrap()
}

fn check(g: &Genome, c: &Chromosome) -> Result<(), TestCaseError> {
    prop_assert!(c.validate(g).is_ok(), "{:?}", c.validate(g));
    let layout = g.gene();
    prop_assert_eq!(c.symbols.len(), g.genes() * layout.len());
    for gene in 0..g.genes() {
        for &s in &c.gene(g, gene)[layout.head..layout.coding_len()] {
            prop_assert_eq!(g.alphabet().arity(s), 0, "tails hold terminals only");
        }
    }
    let ph = Phenotype::express(g, &LinkerPrograms::new(g), c);
    let ops = ph.ops();
    for i in 0..g.genes() {
        prop_assert!(ph.orf_len(i) >= 1 && ph.orf_len(i) <= layout.coding_len());
    }
    for (k, op) in ops.iter().enumerate() {
        if let Op::Function {
            arity, children, ..
        } = *op
        {
            prop_assert!(children as usize > k);
            prop_assert!(children as usize + arity as usize <= ops.len());
        }
    }
    let back = Chromosome::parse(&c.to_karva(g), g, c.constants.clone()).unwrap();
    prop_assert_eq!(&back, c);
    // each gene's prefix expression, written back as Karva, expresses the same ORF
    if g.rnc().is_none() && matches!(g.linking(), Linking::Independent) {
        let genes: Vec<String> = (0..g.genes())
            .map(|i| {
                let one = Genome::new(g.alphabet().clone(), g.gene().head, 1, Linking::Independent)
                    .unwrap();
                let single = Chromosome {
                    symbols: c.gene(g, i).to_vec(),
                    linker: None,
                    constants: vec![],
                };
                Phenotype::express(&one, &LinkerPrograms::new(&one), &single).prefix(g.alphabet())
            })
            .collect();
        let refs: Vec<&str> = genes.iter().map(String::as_str).collect();
        let rebuilt = Chromosome::from_expressions(&refs, g, None).unwrap();
        let again = Phenotype::express(g, &LinkerPrograms::new(g), &rebuilt);
        prop_assert_eq!(again.key(), ph.key());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn random_and_operated_chromosomes_stay_valid(
        seed in any::<u64>(), head in 1usize..9, genes in 1usize..5,
        linking in 0u8..4, rnc in any::<bool>(), steps in 1usize..30,
    ) {
        let g = genome(head, genes, linking, rnc);
        let mut rng = Prng::seed_from_u64(seed);
        let mut a = Chromosome::random(&g, &mut rng);
        let mut b = Chromosome::random(&g, &mut rng);
        check(&g, &a)?;
        let lengths = [1, 2, 3, 5];
        for _ in 0..steps {
            match rng.random_range(0..9) {
                0 => { mutate(&g, &mut a, 0.2, &mut rng); }
                1 => { is_transposition(&g, &mut a, &lengths, &mut rng); }
                2 => { ris_transposition(&g, &mut a, &lengths, &mut rng); }
                3 => { gene_transposition(&g, &mut a, &mut rng); }
                4 => one_point(&g, &mut a, &mut b, &mut rng),
                5 => two_point(&g, &mut a, &mut b, &mut rng),
                6 => gene_recombination(&g, &mut a, &mut b, &mut rng),
                7 => { dc_transposition(&g, &mut a, &lengths, &mut rng); }
                _ => { mutate_constants(&g, &mut a, 0.5, &mut rng); }
            }
            check(&g, &a)?;
            check(&g, &b)?;
        }
    }

    #[test]
    fn tails_never_change_under_transposition(
        seed in any::<u64>(), head in 2usize..9, genes in 1usize..4,
    ) {
        let g = genome(head, genes, 0, false);
        let mut rng = Prng::seed_from_u64(seed);
        let mut c = Chromosome::random(&g, &mut rng);
        let layout = g.gene();
        let tails = |c: &Chromosome| -> Vec<Symbol> {
            (0..g.genes()).flat_map(|i| c.gene(&g, i)[layout.head..].to_vec()).collect()
        };
        let before = tails(&c);
        for _ in 0..20 {
            is_transposition(&g, &mut c, &[1, 2, 3], &mut rng);
            ris_transposition(&g, &mut c, &[1, 2, 3], &mut rng);
        }
        prop_assert_eq!(tails(&c), before);
    }
}
