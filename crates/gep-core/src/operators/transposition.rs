//! Transposition: IS (insertion sequence), RIS (root insertion sequence), gene
//! transposition and Dc-specific transposition. Tails never change.

use rand::RngExt;

use crate::chromosome::Chromosome;
use crate::genome::Genome;
use crate::rng::Prng;

/// IS transposition: copies a run of `len` coding symbols starting anywhere into the head of
/// a random gene at a non-root position; the head shifts right and keeps its length.
pub fn is_transposition(
    genome: &Genome,
    c: &mut Chromosome,
    lengths: &[usize],
    rng: &mut Prng,
) -> bool {
    let layout = genome.gene();
    let (h, coding, l) = (layout.head, layout.coding_len(), layout.len());
    let len = lengths[rng.random_range(0..lengths.len())];
    let total = genome.genes() * coding;
    if h < 2 || len > total {
        return false;
    }
    let start = rng.random_range(0..=total - len);
    let at = |q: usize| (q / coding) * l + q % coding; // logical coding index → position
    let run: Vec<_> = (start..start + len).map(|q| c.symbols[at(q)]).collect();
    if !run.iter().all(|&s| genome.head_allows(s)) {
        return false;
    }
    let g = rng.random_range(0..genome.genes());
    let ins = rng.random_range(1..h);
    insert_into_head(&mut c.symbols[g * l..g * l + h], ins, &run);
    true
}

/// RIS transposition: from a random head point, scans forward to the first function; the run
/// of `len` symbols starting there is inserted at the root of that gene. Returns false (and
/// does nothing) when the scan finds no function.
pub fn ris_transposition(
    genome: &Genome,
    c: &mut Chromosome,
    lengths: &[usize],
    rng: &mut Prng,
) -> bool {
    let layout = genome.gene();
    let (h, coding, l) = (layout.head, layout.coding_len(), layout.len());
    let a = genome.alphabet();
    let len = lengths[rng.random_range(0..lengths.len())];
    let g = rng.random_range(0..genome.genes());
    let gene = &mut c.symbols[g * l..g * l + coding];
    let point = rng.random_range(0..h);
    let Some(f) = (point..h).find(|&i| a.arity(gene[i]) > 0) else {
        return false;
    };
    let run: Vec<_> = gene[f..(f + len).min(coding)].to_vec();
    if !run.iter().all(|&s| genome.head_allows(s)) {
        return false;
    }
    insert_into_head(&mut gene[..h], 0, &run);
    true
}

/// Gene transposition: a random gene other than the first is moved to the front (and
/// deleted where it was), as Ferreira describes; its constants move with it.
pub fn gene_transposition(genome: &Genome, c: &mut Chromosome, rng: &mut Prng) -> bool {
    let n = genome.genes();
    if n < 2 {
        return false;
    }
    let j = rng.random_range(1..n);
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
