//! Bounding trees with the **exact bounds** (item 3 of the algorithm, for curves that expose
//! their polynomial pieces, [`DenseCurve::polynomial_pieces`]): the reference g is the dense
//! curve of the reference shape, and each leaf's residual bounds δ = p − g on the polynomial
//! pieces of δ (`geometry::polynomial`), with no Lipschitz slack.

use nalgebra::Vector3;

use super::sample_arc_length;
use super::shape::Shape;
use super::tree::{build_levels, Node, LEAF_SHIFT};
use crate::geometry::polynomial::{chord_deviation_bound, Difference, Lanes};
use crate::geometry::{DenseCurve, PolynomialPiece};

/// A shape's polynomial pieces ([`DenseCurve::polynomial_pieces`]), checked: consecutive
/// without gap from at most 0 to at least L, finite. `None` if the curve has none or they
/// fail the check (its trees then use the sample bounds).
pub(super) struct Pieces {
    lanes: Vec<Lanes>,
    /// Largest jump between consecutive pieces at their shared end (m), for the margin.
    pub(super) jump: f64,
    /// Largest rounding weight of a piece (m), for the margin.
    pub(super) weight: f64,
}

impl Pieces {
    pub(super) fn new<C: DenseCurve>(curve: &C, buf: &mut Vec<PolynomialPiece>) -> Option<Self> {
        if !curve.polynomial_pieces(buf) || buf.is_empty() {
            return None;
        }
        let lanes: Vec<Lanes> = buf.iter().map(Lanes::new).collect::<Option<_>>()?;
        let len = curve.length();
        let (first, last) = (&lanes[0], &lanes[lanes.len() - 1]);
        if first.s0 > 0.0 || last.s1 < len || lanes.windows(2).any(|w| w[0].s1 != w[1].s0) {
            return None;
        }
        let jump = lanes.windows(2).fold(0.0f64, |m, w| {
            m.max((w[0].at(w[0].s1) - w[1].at(w[1].s0)).norm())
        });
        let weight = lanes.iter().fold(0.0f64, |m, p| m.max(p.weight));
        (jump.is_finite() && weight.is_finite()).then_some(Pieces {
            lanes,
            jump,
            weight,
        })
    }

    /// Index of the piece for [u, …): the first from `from` on that ends after u (the last
    /// one if none does).
    #[inline]
    fn find(&self, from: usize, u: f64) -> usize {
        let mut i = from;
        while i + 1 < self.lanes.len() && self.lanes[i].s1 <= u {
            i += 1;
        }
        i
    }
}

/// The reference g of the exact bounds: the dense curve of the group's reference shape (its
/// polynomial pieces) on [0, L_r], constant g(L_r) past it.
pub(super) struct PolyReference<'p> {
    pieces: &'p Pieces,
    len: f64,
    end: Lanes,
}

impl<'p> PolyReference<'p> {
    pub(super) fn new(pieces: &'p Pieces, len: f64) -> Self {
        let i = pieces.find(0, len);
        let end = pieces.lanes[i].at(len);
        PolyReference {
            pieces,
            len,
            end: Lanes::constant(len, f64::INFINITY, end),
        }
    }

    /// (index from which to search next, piece of g for [u, …), where that piece ends).
    #[inline]
    fn piece(&self, from: usize, u: f64) -> (usize, &Lanes, f64) {
        if u >= self.len {
            return (from, &self.end, f64::INFINITY);
        }
        let i = self.pieces.find(from, u);
        let p = &self.pieces.lanes[i];
        (i, p, p.s1.min(self.len))
    }
}

/// Bounding tree of a shape relative to the dense reference g, with residuals bounded on
/// the polynomial pieces of δ = p − g ([`deviation_bound`]) instead of by lens radii: no
/// Lipschitz slack, so that shapes that follow the leader get bounds at the level of their
/// differences. Both residuals (at the samples and on the whole interval) are this bound.
pub(super) fn build_exact_tree<C>(
    shape: &Shape<'_, C>,
    pieces: &Pieces,
    g: &PolyReference<'_>,
) -> Vec<Vec<Node>> {
    let count = shape.pts.len();
    let n = count - 1;
    let len = shape.len;
    let s_of = |j: usize| sample_arc_length(len, j, count);
    // δ at the leaves' ends.
    let ends: Vec<usize> = (0..n)
        .step_by(1 << LEAF_SHIFT)
        .chain(std::iter::once(n))
        .collect();
    let mut ig = 0;
    let delta: Vec<Vector3<f64>> = ends
        .iter()
        .map(|&j| {
            let s = s_of(j);
            let (i, piece, _) = g.piece(ig, s);
            ig = i;
            shape.pts[j] - piece.at(s)
        })
        .collect();
    // δ on chunks of at most CHUNK_LEAVES leaves inside one piece of p and one of g.
    let chunk_len = (1 << (LEAF_SHIFT + CHUNK_SHIFT)) as f64 * (len / n as f64);
    let mut chunks = Chunks::new(pieces, g, chunk_len);
    let mut leaves = Vec::with_capacity(ends.len() - 1);
    for (q, w) in ends.windows(2).enumerate() {
        let (j0, j1) = (w[0], w[1]);
        let (s0, s1) = (s_of(j0), s_of(j1));
        let mut node = Node::new(j0, j1, s0, s1, delta[q], delta[q + 1]);
        let mut res = 0.0f64;
        let mut u = s0;
        while u < s1 {
            let Some(d) = chunks.at(u) else {
                // Cannot happen for checked pieces; no bound then.
                res = f64::INFINITY;
                break;
            };
            let v = s1.min(d.piece.s1);
            res = res.max(chord_deviation_bound(d, u, v, node.chord(u), node.chord(v)));
            u = v;
        }
        node.res_a = res;
        node.res_b = res;
        leaves.push(node);
    }
    build_levels(leaves)
}

/// Leaves per chunk of the exact bounds, as a power of two: δ″ is bounded once per chunk.
const CHUNK_SHIFT: u32 = 2;

/// Walks a shape in increasing arc length in chunks that lie inside one piece of p and one
/// of g and span at most a given length, keeping δ = p − g on the current one
/// ([`Difference`]: one polynomial, with a bound of |δ″|).
struct Chunks<'a, 'p> {
    pieces: &'a Pieces,
    g: &'a PolyReference<'p>,
    max_len: f64,
    ip: usize,
    ig: usize,
    current: Option<Difference>,
}

impl<'a, 'p> Chunks<'a, 'p> {
    fn new(pieces: &'a Pieces, g: &'a PolyReference<'p>, max_len: f64) -> Self {
        Chunks {
            pieces,
            g,
            max_len,
            ip: 0,
            ig: 0,
            current: None,
        }
    }

    /// δ on the chunk that contains [u, …), u not before the previous call's; `None` if
    /// the pieces end before u.
    fn at(&mut self, u: f64) -> Option<&Difference> {
        let stale = match &self.current {
            Some(d) => d.piece.s1 <= u,
            None => true,
        };
        if stale {
            self.ip = self.pieces.find(self.ip, u);
            let pp = &self.pieces.lanes[self.ip];
            let (i, gp, g_end) = self.g.piece(self.ig, u);
            self.ig = i;
            let v = pp.s1.min(g_end).min(u + self.max_len);
            if v <= u {
                return None;
            }
            self.current = Some(Difference::new(pp, gp, u, v));
        }
        self.current.as_ref()
    }
}
