//! Recombination: one-point and two-point (cuts anywhere along the whole chromosome, the
//! linker symbol being its last position) and gene recombination.

use rand::RngExt;

use crate::chromosome::Chromosome;
use crate::genome::Genome;
use crate::rng::Prng;

/// One-point recombination: both parents are cut at the same random point and exchange
/// everything after it.
pub fn one_point(genome: &Genome, a: &mut Chromosome, b: &mut Chromosome, rng: &mut Prng) {
    let total = positions(genome, a);
    if total < 2 {
        return;
    }
    let cut = rng.random_range(1..total);
    exchange(genome, a, b, cut, total);
}

/// One-point recombination at `cut`: positions `cut..` (the linker symbol last) are exchanged.
pub fn one_point_at(genome: &Genome, a: &mut Chromosome, b: &mut Chromosome, cut: usize) {
    let total = positions(genome, a);
    exchange(genome, a, b, cut.min(total), total);
}

/// Two-point recombination: the segment between two random cut points is exchanged.
pub fn two_point(genome: &Genome, a: &mut Chromosome, b: &mut Chromosome, rng: &mut Prng) {
    let total = positions(genome, a);
    if total < 2 {
        return;
    }
    let x = rng.random_range(0..=total);
    let mut y = rng.random_range(0..total);
    if y >= x {
        y += 1;
    }
    let (lo, hi) = (x.min(y), x.max(y));
    exchange(genome, a, b, lo, hi);
}

/// Two-point recombination exchanging positions `lo..hi` (the linker symbol is position
/// genes × gene length).
pub fn two_point_at(genome: &Genome, a: &mut Chromosome, b: &mut Chromosome, lo: usize, hi: usize) {
    let total = positions(genome, a);
    exchange(genome, a, b, lo.min(total), hi.min(total));
}

/// Gene recombination: the parents exchange one whole gene at the same index.
pub fn gene_recombination(genome: &Genome, a: &mut Chromosome, b: &mut Chromosome, rng: &mut Prng) {
    let n = genome.genes();
    if n < 2 {
        return;
    }
    gene_recombination_at(genome, a, b, rng.random_range(0..n));
}

/// Gene recombination exchanging gene `g` and its constants.
pub fn gene_recombination_at(genome: &Genome, a: &mut Chromosome, b: &mut Chromosome, g: usize) {
    let l = genome.gene().len();
    a.symbols[g * l..(g + 1) * l].swap_with_slice(&mut b.symbols[g * l..(g + 1) * l]);
    let k = genome.constants_per_gene();
    a.constants[g * k..(g + 1) * k].swap_with_slice(&mut b.constants[g * k..(g + 1) * k]);
}

/// Positions a cut can fall between: the gene symbols plus the linker symbol, if any.
fn positions(genome: &Genome, c: &Chromosome) -> usize {
    genome.len() + usize::from(c.linker.is_some())
}

/// Exchanges positions `lo..hi`; a gene's constants go with the first symbol of its Dc
/// domain.
fn exchange(genome: &Genome, a: &mut Chromosome, b: &mut Chromosome, lo: usize, hi: usize) {
    let n = genome.len();
    let end = hi.min(n);
    if lo < end {
        a.symbols[lo..end].swap_with_slice(&mut b.symbols[lo..end]);
    }
    if lo <= n && hi > n {
        std::mem::swap(&mut a.linker, &mut b.linker);
    }
    let k = genome.constants_per_gene();
    if k == 0 {
        return;
    }
    let layout = genome.gene();
    for g in 0..genome.genes() {
        let dc_start = g * layout.len() + layout.coding_len();
        if (lo..hi).contains(&dc_start) {
            a.constants[g * k..(g + 1) * k].swap_with_slice(&mut b.constants[g * k..(g + 1) * k]);
        }
    }
}
