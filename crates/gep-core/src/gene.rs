//! Gene layout: head, tail (t = h(n−1)+1) and the optional Dc domain.

use serde::{Deserialize, Serialize};

use crate::error::GepError;

/// The regions of every gene of a genome.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GeneLayout {
    /// Head length h: functions or terminals.
    pub head: usize,
    /// Tail length t = h(n−1)+1: terminals only.
    pub tail: usize,
    /// Dc domain length (t when random numerical constants are on, else 0).
    pub dc: usize,
}

impl GeneLayout {
    /// The layout for head length `head` and largest arity `max_arity`, with a Dc domain or not.
    pub fn new(head: usize, max_arity: usize, with_dc: bool) -> Result<Self, GepError> {
        if head == 0 {
            return Err(GepError::Genome(
                "head length must be at least 1".to_string(),
            ));
        }
        let tail = head * (max_arity.max(1) - 1) + 1;
        Ok(GeneLayout {
            head,
            tail,
            dc: if with_dc { tail } else { 0 },
        })
    }

    /// Head plus tail: the symbols Karva decoding reads.
    #[inline]
    pub fn coding_len(&self) -> usize {
        self.head + self.tail
    }

    /// Whole gene length, Dc domain included.
    #[inline]
    pub fn len(&self) -> usize {
        self.head + self.tail + self.dc
    }

    /// Whether the gene has no position (never true for a built layout).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Which region a position within the gene belongs to.
    #[inline]
    pub fn region(&self, pos: usize) -> Region {
        if pos < self.head {
            Region::Head
        } else if pos < self.head + self.tail {
            Region::Tail
        } else {
            Region::Dc
        }
    }

    /// Longest expression a gene can encode: h·n+1 nodes for largest arity n.
    pub fn max_orf(&self) -> usize {
        self.head + self.tail
    }
}

/// A region of a gene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// Functions or terminals.
    Head,
    /// Terminals only.
    Tail,
    /// Indices into the gene's random constants.
    Dc,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_follows_ferreira() {
        let g = GeneLayout::new(4, 2, false).unwrap();
        assert_eq!((g.head, g.tail, g.dc, g.len()), (4, 5, 0, 9));
        let g = GeneLayout::new(4, 4, true).unwrap();
        assert_eq!((g.tail, g.dc, g.len()), (13, 13, 30));
        // max phenotype length with one function of arity n: h·n+1
        assert_eq!(g.max_orf(), 4 * 4 + 1);
        assert_eq!(g.region(3), Region::Head);
        assert_eq!(g.region(4), Region::Tail);
        assert_eq!(g.region(17), Region::Dc);
        assert!(GeneLayout::new(0, 2, false).is_err());
    }
}
