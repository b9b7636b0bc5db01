//! Point mutation (head → any head symbol, tail → terminals, Dc → another index, linker →
//! another linking symbol) and random-constant mutation.

use rand::RngExt;

use crate::alphabet::Symbol;
use crate::chromosome::Chromosome;
use crate::genome::Genome;
use crate::rng::Prng;

/// Mutates each position with probability `p`, always to a different symbol of its region;
/// returns whether any symbol changed.
pub fn mutate(genome: &Genome, c: &mut Chromosome, p: f64, rng: &mut Prng) -> bool {
    mutate_with(genome, c, p, p, rng)
}

/// Mutates each head and tail position and the linker with probability `p`, each Dc
/// position with probability `p_dc`; returns whether any symbol changed.
pub fn mutate_with(genome: &Genome, c: &mut Chromosome, p: f64, p_dc: f64, rng: &mut Prng) -> bool {
    if p <= 0.0 && p_dc <= 0.0 {
        return false;
    }
    let layout = genome.gene();
    let (h, t) = (layout.head, layout.tail);
    let dcs = genome.constants_per_gene();
    let mut changed = false;
    for (gene, symbols) in c.symbols.chunks_exact_mut(layout.len()).enumerate() {
        let (head, rest) = symbols.split_at_mut(h);
        let (tail, dc) = rest.split_at_mut(t);
        let heads = genome.head_set_of(gene);
        let tails = genome.tail_set_of(gene);
        changed |= mutate_region(head, p, rng, |cur, r| other(heads, cur, r));
        changed |= mutate_region(tail, p, rng, |cur, r| other(tails, cur, r));
        changed |= mutate_region(dc, p_dc, rng, |cur, r| {
            other_index(dcs, cur.0, r).map(Symbol)
        });
    }
    let n = genome.linking().linking_set_len();
    if let Some(cur) = c.linker
        && rng.random::<f64>() < p
        && let Some(l) = other_index(n, cur, rng)
    {
        c.linker = Some(l);
        changed = true;
    }
    changed
}

/// Draws for each symbol of a region whether it mutates (with probability `rate`), and if so
/// replaces it by `draw`'s symbol; returns whether any symbol changed.
#[inline(always)]
fn mutate_region(
    symbols: &mut [Symbol],
    rate: f64,
    rng: &mut Prng,
    mut draw: impl FnMut(Symbol, &mut Prng) -> Option<Symbol>,
) -> bool {
    // the generator's state in a local that is never borrowed, so that it stays in registers
    // between draws; the rare replacement draws from a copy
    let mut r = rng.clone();
    let mut changed = false;
    for s in symbols {
        if r.random::<f64>() < rate {
            let mut spill = r.clone();
            let new = draw(*s, &mut spill);
            r = spill;
            if let Some(new) = new {
                *s = new;
                changed = true;
            }
        }
    }
    *rng = r;
    changed
}

/// Replaces each random constant with probability `p` by a new draw; returns whether any
/// constant changed.
pub fn mutate_constants(genome: &Genome, c: &mut Chromosome, p: f64, rng: &mut Prng) -> bool {
    let Some(cfg) = genome.rnc() else {
        return false;
    };
    let mut changed = false;
    for v in &mut c.constants {
        if rng.random::<f64>() < p {
            *v = cfg.draw(rng);
            changed = true;
        }
    }
    changed
}

fn other(set: &[Symbol], cur: Symbol, rng: &mut Prng) -> Option<Symbol> {
    match set.len() {
        0 => None,
        1 if set[0] == cur => None,
        n => {
            let pos = set.iter().position(|&s| s == cur);
            let k = rng.random_range(0..n - usize::from(pos.is_some()));
            Some(match pos {
                Some(p) if k >= p => set[k + 1],
                _ => set[k],
            })
        }
    }
}

fn other_index(n: usize, cur: u16, rng: &mut Prng) -> Option<u16> {
    if n < 2 {
        return None;
    }
    let k = rng.random_range(0..n as u16 - 1);
    Some(if k >= cur { k + 1 } else { k })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alphabet::{Alphabet, TerminalKind};
    use crate::linking::{LinkerTemplate, Linking};
    use rand::SeedableRng;

    fn genome(linking: Linking, genes: usize) -> Genome {
        let a = Alphabet::builder()
            .function("+", 2)
            .function("*", 2)
            .terminal("a", TerminalKind::Input)
            .terminal("b", TerminalKind::Input)
            .build()
            .unwrap();
        Genome::new(a, 3, genes, linking).unwrap()
    }

    #[test]
    fn every_position_changes_at_rate_one_and_stays_typed() {
        let g = genome(Linking::Independent, 2);
        let mut rng = Prng::seed_from_u64(5);
        let mut c = Chromosome::random(&g, &mut rng);
        let before = c.clone();
        assert!(mutate(&g, &mut c, 1.0, &mut rng));
        for (x, y) in before.symbols.iter().zip(&c.symbols) {
            assert_ne!(x, y);
        }
        c.validate(&g).unwrap();
    }

    #[test]
    fn rate_zero_changes_nothing() {
        let g = genome(Linking::Independent, 1);
        let mut rng = Prng::seed_from_u64(6);
        let mut c = Chromosome::random(&g, &mut rng);
        let before = c.clone();
        assert!(!mutate(&g, &mut c, 0.0, &mut rng));
        assert_eq!(before, c);
    }

    #[test]
    fn linker_mutates_to_another_linking_symbol() {
        let a = genome(Linking::Independent, 1).alphabet().clone();
        let set = vec![
            LinkerTemplate::parse("+", "+(g1, g2)", &a).unwrap(),
            LinkerTemplate::parse("*", "*(g1, g2)", &a).unwrap(),
        ];
        let g = genome(Linking::Evolved(set), 2);
        let mut rng = Prng::seed_from_u64(7);
        let mut c = Chromosome::random(&g, &mut rng);
        let l = c.linker.unwrap();
        mutate(&g, &mut c, 1.0, &mut rng);
        assert_eq!(c.linker, Some(1 - l));
    }
}
