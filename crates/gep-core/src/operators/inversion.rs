//! Inversion (Ferreira): a random segment of one gene's head, or of its Dc domain, is
//! reversed. Heads stay heads and Dc domains stay Dc, so every chromosome stays valid.

use rand::RngExt;

use crate::chromosome::Chromosome;
use crate::genome::Genome;
use crate::rng::Prng;

/// Inverts a random segment (at least two symbols) of a random gene's head; returns whether
/// a segment was inverted (a head of one symbol has none).
pub fn inversion(genome: &Genome, c: &mut Chromosome, rng: &mut Prng) -> bool {
    random_segment(genome, genome.gene().head, rng)
        .is_some_and(|(gene, start, end)| inversion_at(genome, c, gene, start, end))
}

/// A random gene and segment `start < end` of a domain of `len` symbols, if it has two.
fn random_segment(genome: &Genome, len: usize, rng: &mut Prng) -> Option<(usize, usize, usize)> {
    if len < 2 {
        return None;
    }
    let gene = rng.random_range(0..genome.genes());
    let start = rng.random_range(0..len - 1);
    Some((gene, start, rng.random_range(start + 1..len)))
}

/// Reverses `start..=end` of the domain of `len` symbols at `offset` in `gene`; false unless
/// `start < end < len`.
fn reverse(
    genome: &Genome,
    c: &mut Chromosome,
    gene: usize,
    offset: usize,
    len: usize,
    (start, end): (usize, usize),
) -> bool {
    if start >= end || end >= len || gene >= genome.genes() {
        return false;
    }
    let at = gene * genome.gene().len() + offset;
    c.symbols[at + start..=at + end].reverse();
    true
}

/// Reverses positions `start..=end` of `gene`'s head; false (nothing changed) unless
/// `start < end < h`.
///
/// ```
/// use gep_core::{Alphabet, Chromosome, Genome, Linking, TerminalKind};
/// use gep_core::operators::inversion_at;
/// let a = Alphabet::builder()
///     .function("+", 2).function("*", 2).function("-", 2)
///     .terminal("a", TerminalKind::Input).terminal("b", TerminalKind::Input)
///     .build()?;
/// let genome = Genome::new(a, 4, 1, Linking::Independent)?;
/// let mut c = Chromosome::parse("+*-aababa", &genome, Vec::new())?;
/// assert!(inversion_at(&genome, &mut c, 0, 1, 3));
/// assert_eq!(c.to_karva(&genome), "+a-*ababa");
/// # Ok::<(), gep_core::GepError>(())
/// ```
pub fn inversion_at(
    genome: &Genome,
    c: &mut Chromosome,
    gene: usize,
    start: usize,
    end: usize,
) -> bool {
    let layout = genome.gene();
    if start >= end || end >= layout.head || gene >= genome.genes() {
        return false;
    }
    let at = gene * layout.len();
    c.symbols[at + start..=at + end].reverse();
    true
}

/// Inverts a random segment (at least two symbols) of a random gene's Dc domain; false when
/// the genome has no Dc domain (no random constants).
pub fn dc_inversion(genome: &Genome, c: &mut Chromosome, rng: &mut Prng) -> bool {
    random_segment(genome, genome.gene().dc, rng)
        .is_some_and(|(gene, start, end)| dc_inversion_at(genome, c, gene, start, end))
}

/// Reverses positions `start..=end` of `gene`'s Dc domain; false unless `start < end < dc`.
pub fn dc_inversion_at(
    genome: &Genome,
    c: &mut Chromosome,
    gene: usize,
    start: usize,
    end: usize,
) -> bool {
    let layout = genome.gene();
    reverse(
        genome,
        c,
        gene,
        layout.coding_len(),
        layout.dc,
        (start, end),
    )
}
