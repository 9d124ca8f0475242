//! The exact candidates of one leaf of the shorter shape against the longer one (items 2 and
//! 5 of the algorithm): the interpolation bounds from the longer shape's samples, and a dense
//! evaluation only where a candidate could still win.

use super::context::Context;
use super::sample_arc_length;
use super::tolerance;
use super::tree::{Node, LEAF_SHIFT};
use crate::geometry::DenseCurve;

impl<C: DenseCurve> Context<'_, C> {
    /// Resolves one leaf (samples j0..j1) of a against b: updates `best` (value, s) with exact
    /// candidate values, evaluating b densely only where the interpolation bound could win.
    pub(super) fn leaf(
        &self,
        a: usize,
        b: usize,
        node: &Node,
        best: &mut (f64, f64),
        queue: &mut Vec<(f64, usize)>,
    ) {
        let count = self.count;
        let n = count - 1;
        let (sa, sb) = (&self.shapes[a], &self.shapes[b]);
        let (j0, j1) = (node.j0 as usize, node.j1 as usize);
        // The shared end sample belongs to the next leaf, except at the tip.
        let last = if j1 == n { j1 } else { j1 - 1 };
        if sa.len == sb.len {
            // Same sample arc lengths: the candidates are distances between samples.
            for m in j0..=last {
                let v = (sa.pts[m] - sb.pts[m]).norm();
                if v > best.0 {
                    *best = (v, sample_arc_length(sa.len, m, count));
                }
            }
            return;
        }
        // Upper bounds from b's linear interpolant, |p_a − ℓ_b| + slack, with one slack for
        // the leaf (b's lens radius: a's leaf overlaps at most two of b's), compared squared.
        // Arc lengths here are right to an ulp, which the margin covers. With exact bounds
        // (no lens radii) every candidate of a leaf reached is evaluated.
        let step = sa.len / n as f64;
        let leaf_of = |m: usize| (((m as f64 * step * sb.scale) as usize).min(n - 1)) >> LEAF_SHIFT;
        let slack = if self.exact {
            f64::INFINITY
        } else {
            sb.rho[leaf_of(j0)].max(sb.rho[leaf_of(last)]) + self.margin
        };
        let beats = |e2: f64, best: f64| {
            let thr = best + tolerance(best, self.relative) - slack;
            thr < 0.0 || e2 > thr * thr
        };
        // Exact value of candidate m, updating `best`; where s is one of b's sample arc
        // lengths, b's sample is its position there.
        let exact = |m: usize, best: &mut (f64, f64)| {
            let (d2, s) = self.candidate2(a, b, m);
            // |d| = √d2 (correctly rounded) cannot exceed best below this; skips the root.
            if best.0 < 0.0 || d2 >= best.0 * best.0 * (1.0 - 4.0 * f64::EPSILON) {
                let v = d2.sqrt();
                if v > best.0 {
                    *best = (v, s);
                }
            }
        };
        if self.exact || (0.0..slack).contains(&best.0) {
            // Nothing can be dismissed yet (as in deployments that follow the leader), or
            // there are no lens radii: no bounds needed.
            for m in j0..=last {
                exact(m, best);
            }
            return;
        }
        queue.clear();
        for m in j0..=last {
            let x = m as f64 * step * sb.scale;
            let j = (x as usize).min(n - 1);
            let t = x - j as f64;
            let e2 = (sa.pts[m] - (sb.pts[j] + (sb.pts[j + 1] - sb.pts[j]) * t)).norm_squared();
            if beats(e2, best.0) {
                queue.push((e2, m));
            }
        }
        // Highest bounds first, so that the first exact values dismiss the rest.
        if queue.len() > 1 {
            queue.sort_unstable_by(|x, y| y.0.total_cmp(&x.0));
        }
        for &(e2, m) in queue.iter() {
            if !beats(e2, best.0) {
                break;
            }
            exact(m, best);
        }
    }

    /// The squared exact candidate m of the pair (a shorter, b longer) and its arc length s:
    /// |p_a(s) − p_b(s)|² at a's sample arc length s, with b's sample where s is one of b's
    /// sample arc lengths bit for bit, else b evaluated densely (the brute force's
    /// expression).
    #[inline]
    pub(super) fn candidate2(&self, a: usize, b: usize, m: usize) -> (f64, f64) {
        let (sa, sb) = (&self.shapes[a], &self.shapes[b]);
        let (count, n) = (self.count, self.count - 1);
        let s = sample_arc_length(sa.len, m, count);
        let x = s * sb.scale;
        let j = ((x + 0.5) as usize).min(n);
        let coincide = (x - j as f64).abs() <= 8.0 * f64::EPSILON * x.max(1.0)
            && sample_arc_length(sb.len, j, count) == s;
        let pb = if coincide {
            sb.pts[j]
        } else {
            sb.curve.position(s)
        };
        ((sa.pts[m] - pb).norm_squared(), s)
    }
}
