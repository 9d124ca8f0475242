//! The bounding trees of the shapes: one node per run of sample intervals, with the chord of
//! δ = p − g over it and residuals bounding |δ − chord| there, and the levels from the leaves
//! up to a single root. Their leaves are built by `sampled.rs` (sample bounds) or
//! `polynomial.rs` (exact bounds).

use nalgebra::Vector3;

/// Sample intervals per leaf of the bounding trees, as a power of two.
pub(super) const LEAF_SHIFT: u32 = 4;

/// One node of a bounding tree: sample intervals j0..j1 of a shape, the chord of δ = p − g
/// over them and residuals bounding |δ − chord| there.
#[derive(Debug, Clone, Copy)]
pub(super) struct Node {
    pub(super) j0: u32,
    pub(super) j1: u32,
    pub(super) s0: f64,
    pub(super) s1: f64,
    pub(super) d0: Vector3<f64>,
    pub(super) d1: Vector3<f64>,
    pub(super) slope: Vector3<f64>,
    /// Bound of |δ − chord| at the node's sample arc lengths (role of the shorter shape).
    pub(super) res_a: f64,
    /// Bound of |δ − chord| on the whole arc-length interval (role of the longer shape).
    pub(super) res_b: f64,
}

impl Node {
    #[inline]
    pub(super) fn chord(&self, s: f64) -> Vector3<f64> {
        self.d0 + self.slope * (s - self.s0)
    }

    #[inline]
    pub(super) fn new(
        j0: usize,
        j1: usize,
        s0: f64,
        s1: f64,
        d0: Vector3<f64>,
        d1: Vector3<f64>,
    ) -> Self {
        let w = s1 - s0;
        let slope = if w > 0.0 {
            (d1 - d0) / w
        } else {
            Vector3::zeros()
        };
        Node {
            j0: j0 as u32,
            j1: j1 as u32,
            s0,
            s1,
            d0,
            d1,
            slope,
            res_a: 0.0,
            res_b: 0.0,
        }
    }
}

/// The levels of a bounding tree from its leaves up to a single root: each parent's chord
/// joins its children's outer ends, its residuals bound theirs plus the distance between
/// the chords.
pub(super) fn build_levels(leaves: Vec<Node>) -> Vec<Vec<Node>> {
    let mut levels = vec![leaves];
    while levels.last().map_or(0, Vec::len) > 1 {
        let below = levels.last().expect("non-empty");
        let parents = below
            .chunks(2)
            .map(|ch| {
                let (first, last) = (&ch[0], &ch[ch.len() - 1]);
                let mut p = Node::new(
                    first.j0 as usize,
                    last.j1 as usize,
                    first.s0,
                    last.s1,
                    first.d0,
                    last.d1,
                );
                for c in ch {
                    // |δ − chord_P| ≤ |δ − chord_c| + |chord_c − chord_P|; the last is affine,
                    // largest at the child's ends, where chord_c = δ.
                    let e = (c.d0 - p.chord(c.s0))
                        .norm()
                        .max((c.d1 - p.chord(c.s1)).norm());
                    p.res_a = p.res_a.max(c.res_a + e);
                    p.res_b = p.res_b.max(c.res_b + e);
                }
                p
            })
            .collect();
        levels.push(parents);
    }
    levels
}
