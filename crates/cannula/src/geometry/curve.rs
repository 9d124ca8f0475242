//! Dense curves: shapes that can be evaluated at any arc length, and their samples.

use nalgebra::Vector3;

use super::polynomial::PolynomialPiece;

/// The m-th of `count` evenly spaced arc lengths on [0, `length`], ends included:
/// `(length/(count − 1))·m`, exactly `length` for the last and 0 when `count` ≤ 1. Every
/// sampler of the crate uses it, so samples taken in different places agree bit for bit.
#[inline]
pub fn sample_arc_length(length: f64, m: usize, count: usize) -> f64 {
    if count <= 1 {
        0.0
    } else if m + 1 == count {
        length
    } else {
        length / (count - 1) as f64 * m as f64
    }
}

/// A shape with dense evaluation, as needed by the FTL error of eq. 14.
///
/// The curve must be parametrised by arc length (|p′(s)| = 1, so |p(s) − p(s′)| ≤ |s − s′|)
/// on [0, [`length`](DenseCurve::length)]; the sample bounds of the follow-the-leader error
/// (`analysis::ftl::ftl_error`) rely on it (up to a relative slack of 10⁻⁶, see
/// `analysis::ftl::metric`), its exact bounds for curves that expose their polynomial pieces
/// ([`polynomial_pieces`](DenseCurve::polynomial_pieces)) do not. Implemented for
/// the torsion model's `Solution` and for references to implementors (`&T`, `&dyn DenseCurve`).
pub trait DenseCurve: Sync {
    /// The curve's length L (m).
    fn length(&self) -> f64;

    /// Position p(s) (m) at arc length s ∈ [0, L], evaluated densely (not interpolated from
    /// samples).
    fn position(&self, s: f64) -> Vector3<f64>;

    /// Positions at the `count` evenly spaced arc lengths
    /// [`sample_arc_length`]`(L, m, count)`, m = 0..count, written to `out` (cleared first;
    /// exactly `count` of them). Should equal [`position`](Self::position) there: where arc
    /// lengths of two shapes coincide the follow-the-leader error (`analysis::ftl::ftl_error`) uses samples instead of dense evaluations,
    /// so any difference shows up as a difference from its brute-force reference. The default
    /// calls `position` in a loop; implementations may be faster.
    fn sample_positions(&self, count: usize, out: &mut Vec<Vector3<f64>>) {
        out.clear();
        let l = self.length();
        out.extend((0..count).map(|m| self.position(sample_arc_length(l, m, count))));
    }

    /// The curve as consecutive polynomial pieces, if it is one: writes to `out` (cleared
    /// first) pieces whose intervals follow each other without gap (each `s1` the next
    /// `s0`) from at most 0 to at least L, such that [`position`](Self::position) and
    /// [`sample_positions`](Self::sample_positions) evaluate them (to rounding) at every
    /// s ∈ [0, L] (at a shared end, either piece's value), and returns `true`. With them the
    /// follow-the-leader error (`analysis::ftl::ftl_error`) bounds differences of shapes
    /// between samples exactly (no Lipschitz slack), which makes shapes that (nearly) follow
    /// the leader cheap. The default returns `false` (the curve is bounded through its
    /// samples and |p′| ≤ 1 alone); so may implementations whose pieces would not meet
    /// these conditions.
    fn polynomial_pieces(&self, out: &mut Vec<PolynomialPiece>) -> bool {
        out.clear();
        false
    }
}

impl<T: DenseCurve + ?Sized> DenseCurve for &T {
    fn length(&self) -> f64 {
        (**self).length()
    }

    fn position(&self, s: f64) -> Vector3<f64> {
        (**self).position(s)
    }

    fn sample_positions(&self, count: usize, out: &mut Vec<Vector3<f64>>) {
        (**self).sample_positions(count, out)
    }

    fn polynomial_pieces(&self, out: &mut Vec<PolynomialPiece>) -> bool {
        (**self).polynomial_pieces(out)
    }
}

/// Backbone samples: arc lengths and positions. Serialises as `s` and `position` (a list of
/// [x, y, z]).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Backbone {
    /// Arc lengths (m), evenly spaced from 0 to L, ends included.
    pub s: Vec<f64>,
    /// Positions (m).
    #[serde(serialize_with = "crate::geometry::serialize_points")]
    pub position: Vec<Vector3<f64>>,
}

impl Backbone {
    /// `count` evenly spaced samples of `curve` from 0 to L, ends included: the arc lengths
    /// [`sample_arc_length`] and the curve's [`DenseCurve::sample_positions`] there.
    pub fn of<C: DenseCurve + ?Sized>(curve: &C, count: usize) -> Backbone {
        let l = curve.length();
        let s = (0..count).map(|m| sample_arc_length(l, m, count)).collect();
        let mut position = Vec::with_capacity(count);
        curve.sample_positions(count, &mut position);
        Backbone { s, position }
    }
}

/// Serialises points as a list of [x, y, z] (for `#[serde(serialize_with)]`).
pub fn serialize_points<S: serde::Serializer>(
    points: &[Vector3<f64>],
    s: S,
) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(points.len()))?;
    for p in points {
        seq.serialize_element(&[p.x, p.y, p.z])?;
    }
    seq.end()
}
