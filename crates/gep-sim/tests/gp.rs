//! Tree GP in the grid world: a GP tree and the GEP phenotype of the same expression give the
//! same action for every one of the 256 sensor masks, and both give what Lazarus & Hu's
//! execution rule gives (the program ends at the first action terminal executed).

use gep_core::gp::{GpConfig, Tree, TreeGp};
use gep_core::{Alphabet, Chromosome, LinkerPrograms, Phenotype, Prng, SeedableRng};
use gep_sim::Algorithm;
use gep_sim::grid::{self, GridPrimitives, Move};

/// Lazarus & Hu's execution of a prefix tree on a sensor mask: left to right, lazily, ending
/// at the first action terminal executed (`Err(move)`); `Ok(bit)` when none is reached.
fn execute(t: &Tree, a: &Alphabet, i: &mut usize, mask: u8) -> Result<bool, Move> {
    let name = a.name(t.nodes[*i]).to_string();
    *i += 1;
    let skip = |i: &mut usize| *i = t.subtree_end(a, *i);
    if let Some(k) = grid::ACTIONS.iter().position(|&n| n == name) {
        return Err(Move::ALL[k]);
    }
    if let Some(k) = grid::SENSORS.iter().position(|&n| n == name) {
        return Ok(mask >> k & 1 == 1);
    }
    let x = execute(t, a, i, mask)?;
    match name.as_str() {
        "If" if x => {
            let v = execute(t, a, i, mask);
            skip(i);
            v
        }
        "If" => {
            skip(i);
            execute(t, a, i, mask)
        }
        "And" if x => execute(t, a, i, mask),
        "Or" if !x => execute(t, a, i, mask),
        "And" | "Or" => {
            skip(i);
            Ok(x)
        }
        _ => Ok(!x),
    }
}

fn tree(a: &Alphabet, prefix: &str) -> Tree {
    Tree {
        nodes: prefix
            .split_whitespace()
            .map(|n| a.symbol(n).unwrap())
            .collect(),
    }
}

/// For every mask: the GP tree (through its carrier chromosome), the GEP phenotype of the same
/// expression and Lazarus & Hu's execution give the same action.
fn agree(t: &Tree) {
    let a = grid::alphabet();
    let carrier = gep_core::gp::carrier(a.clone(), &GpConfig::default()).unwrap();
    let gp = Phenotype::express(
        &carrier,
        &LinkerPrograms::new(&carrier),
        &t.to_chromosome(&carrier),
    );
    let expr = t.expression(&a);
    let gep_genome = grid::genome(&Algorithm::Unigenic, 100, 1).unwrap();
    let c = Chromosome::from_expressions(&[&expr], &gep_genome, None).unwrap();
    let gep = Phenotype::express(&gep_genome, &LinkerPrograms::new(&gep_genome), &c);
    for mask in 0..=255u8 {
        let by_gp = gp.eval(&GridPrimitives, &mask).action();
        let by_gep = gep.eval(&GridPrimitives, &mask).action();
        let by_rule = execute(t, &a, &mut 0, mask).err();
        assert_eq!(by_gp, by_gep, "{expr} at mask {mask:08b}");
        assert_eq!(by_gp, by_rule, "{expr} at mask {mask:08b}");
    }
}

#[test]
fn hand_written_trees_act_alike_in_gp_gep_and_lazarus_hus_rule() {
    let a = grid::alphabet();
    for prefix in [
        // If(F, MR, If(L, MF, ML))
        "If F MR If L MF ML",
        // And(Or(F, FR), MB): MB only when something is ahead
        "And Or F FR MB",
        // Or(MF, ML): the first action executed wins, ML is never reached
        "Or MF ML",
        // Not(And(L, MR)): MR when L, otherwise no action (¬0)
        "Not And L MR",
        // If(And(F, R), Or(B, MB), If(MF, ML, MR)): an action as If's condition
        "If And F R Or B MB If MF ML MR",
    ] {
        agree(&tree(&a, prefix));
    }
    // the rule on one tree, by hand: Or(MF, ML) always moves forward
    let t = tree(&a, "Or MF ML");
    assert!((0..=255).all(|m| execute(&t, &a, &mut 0, m) == Err(Move::Forward)));
    // And(L, MR) moves right only when L is set
    let t = tree(&a, "And L MR");
    assert_eq!(execute(&t, &a, &mut 0, 1 << 6), Err(Move::Right));
    assert_eq!(execute(&t, &a, &mut 0, 0), Ok(false));
}

#[test]
fn random_ramped_trees_act_alike_in_gp_gep_and_lazarus_hus_rule() {
    let a = grid::alphabet();
    let tool = TreeGp::new(GpConfig::default());
    for i in 0..300 {
        let t = tool.ramped(&a, i, &mut Prng::seed_from_u64(i as u64));
        agree(&t);
    }
}
