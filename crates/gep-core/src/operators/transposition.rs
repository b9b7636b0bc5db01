//! Transposition: IS (insertion sequence), RIS (root insertion sequence), gene
//! transposition and Dc-specific transposition. Tails never change.

use rand::RngExt;

use crate::chromosome::Chromosome;
use crate::genome::Genome;
use crate::rng::Prng;

/// IS transposition: copies a run of coding symbols starting anywhere into the head of a
/// random gene at a non-root position; the head shifts right and keeps its length.
pub fn is_transposition(
    genome: &Genome,
    c: &mut Chromosome,
    lengths: &[usize],
    rng: &mut Prng,
) -> bool {
    let layout = genome.gene();
    let len = lengths[rng.random_range(0..lengths.len())];
    let total = genome.genes() * layout.coding_len();
    if layout.head < 2 || len > total {
        return false;
    }
    let source = rng.random_range(0..=total - len);
    let gene = rng.random_range(0..genome.genes());
    let point = rng.random_range(1..layout.head);
    is_transposition_at(genome, c, source, len, gene, point)
}

/// IS transposition with every choice given: the run of `len` coding symbols starting at
/// `source` (counted over the genes' heads and tails, gene after gene) is inserted at
/// `point` (≥ 1) of `gene`'s head. Returns false, changing nothing, when the run would put
/// a symbol in a head that may not hold it.
pub fn is_transposition_at(
    genome: &Genome,
    c: &mut Chromosome,
    source: usize,
    len: usize,
    gene: usize,
    point: usize,
) -> bool {
    let layout = genome.gene();
    let (h, coding, l) = (layout.head, layout.coding_len(), layout.len());
    let at = |q: usize| (q / coding) * l + q % coding;
    let run: Vec<_> = (source..source + len).map(|q| c.symbols[at(q)]).collect();
    if point == 0 || point >= h || !run.iter().all(|&s| genome.head_allows_in(gene, s)) {
        return false;
    }
    insert_into_head(&mut c.symbols[gene * l..gene * l + h], point, &run);
    true
}

/// RIS transposition: from a random head point, scans forward to the first function; the run
/// starting there is inserted at the root of that gene. Returns false (and does nothing)
/// when the scan finds no function.
pub fn ris_transposition(
    genome: &Genome,
    c: &mut Chromosome,
    lengths: &[usize],
    rng: &mut Prng,
) -> bool {
    let len = lengths[rng.random_range(0..lengths.len())];
    let gene = rng.random_range(0..genome.genes());
    let point = rng.random_range(0..genome.gene().head);
    ris_transposition_at(genome, c, gene, point, len)
}

/// RIS transposition with every choice given: scanning `gene`'s head from `point`, the run of
/// `len` symbols from the first function found becomes the start of the head.
pub fn ris_transposition_at(
    genome: &Genome,
    c: &mut Chromosome,
    gene: usize,
    point: usize,
    len: usize,
) -> bool {
    let layout = genome.gene();
    let (h, coding, l) = (layout.head, layout.coding_len(), layout.len());
    let a = genome.alphabet();
    let symbols = &mut c.symbols[gene * l..gene * l + coding];
    let Some(f) = (point..h).find(|&i| a.arity(symbols[i]) > 0) else {
        return false;
    };
    let run: Vec<_> = symbols[f..(f + len).min(coding)].to_vec();
    if !run.iter().all(|&s| genome.head_allows_in(gene, s)) {
        return false;
    }
    insert_into_head(&mut symbols[..h], 0, &run);
    true
}

/// Gene transposition: a random gene other than the first is moved to the front (and
/// deleted where it was), as Ferreira describes; its constants move with it.
pub fn gene_transposition(genome: &Genome, c: &mut Chromosome, rng: &mut Prng) -> bool {
    // homeotic genes call the conventional ones by index: only those move
    let n = genome.conventional_genes();
    n >= 2 && gene_transposition_at(genome, c, rng.random_range(1..n))
}

/// Gene transposition of gene `j` (≥ 1): genes 0..j shift one place right.
pub fn gene_transposition_at(genome: &Genome, c: &mut Chromosome, j: usize) -> bool {
    if j == 0 || j >= genome.conventional_genes() {
        return false;
    }
    let l = genome.gene().len();
    c.symbols[..(j + 1) * l].rotate_right(l);
    let k = genome.constants_per_gene();
    if k > 0 {
        c.constants[..(j + 1) * k].rotate_right(k);
    }
    true
}

/// Dc-specific transposition: a run of a gene's Dc domain is copied to another point of the
/// same Dc domain, which shifts and keeps its length.
pub fn dc_transposition(
    genome: &Genome,
    c: &mut Chromosome,
    lengths: &[usize],
    rng: &mut Prng,
) -> bool {
    let layout = genome.gene();
    let dc = layout.dc;
    if dc < 2 {
        return false;
    }
    let len = lengths[rng.random_range(0..lengths.len())].min(dc - 1);
    let g = rng.random_range(0..genome.genes());
    let base = g * layout.len() + layout.coding_len();
    let domain = &mut c.symbols[base..base + dc];
    let start = rng.random_range(0..=dc - len);
    let run: Vec<_> = domain[start..start + len].to_vec();
    let ins = rng.random_range(0..dc);
    insert_into_head(domain, ins, &run);
    true
}

/// Inserts `run` into `region` at `ins`, shifting the rest right and cutting at the
/// region's end.
fn insert_into_head<T: Copy>(region: &mut [T], ins: usize, run: &[T]) {
    let h = region.len();
    let fit = run.len().min(h - ins);
    region.copy_within(ins..h - fit, ins + fit);
    region[ins..ins + fit].copy_from_slice(&run[..fit]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn insertion_shifts_right_and_truncates_to_head_length() {
        let mut head = ['a', 'b', 'c', 'd', 'e'];
        insert_into_head(&mut head, 1, &['x', 'y']);
        assert_eq!(head, ['a', 'x', 'y', 'b', 'c']);
        let mut head = ['a', 'b', 'c'];
        insert_into_head(&mut head, 2, &['x', 'y', 'z']);
        assert_eq!(head, ['a', 'b', 'x']);
        let mut head = ['a', 'b', 'c', 'd'];
        insert_into_head(&mut head, 0, &['x']);
        assert_eq!(head, ['x', 'a', 'b', 'c']);
    }
}
