//! Bounding trees with the **sample bounds** (item 3 of the algorithm, for curves without
//! polynomial pieces): the reference g is the piecewise-linear interpolant of the reference
//! shape's samples, and the residuals add the lens radii of p and of g.

use nalgebra::Vector3;

use super::sample_arc_length;
use super::shape::{lens, Shape};
use super::tree::{build_levels, Node, LEAF_SHIFT};

/// The reference curve g: piecewise-linear interpolant of a shape's samples, constant past
/// its end. Any g works (it cancels in p_a − p_b = δ_a − δ_b); this one is 1-Lipschitz like
/// the shapes, so the lens bound holds for it too, and close to them, so δ is small.
pub(super) struct Reference<'p> {
    pub(super) len: f64,
    pub(super) scale: f64,
    pub(super) pts: &'p [Vector3<f64>],
}

impl Reference<'_> {
    #[inline]
    pub(super) fn at(&self, s: f64) -> Vector3<f64> {
        let n = self.pts.len() - 1;
        if s >= self.len {
            return self.pts[n];
        }
        let x = s.max(0.0) * self.scale;
        let j = (x as usize).min(n - 1);
        let t = x - j as f64;
        self.pts[j] + (self.pts[j + 1] - self.pts[j]) * t
    }
}

/// Bounding tree of a shape relative to the reference g: levels from the leaves (of
/// 2^[`LEAF_SHIFT`] sample intervals) up to a single root.
#[inline(never)]
pub(super) fn build_tree<C>(shape: &Shape<'_, C>, g: &Reference<'_>, eta: f64) -> Vec<Vec<Node>> {
    let count = shape.pts.len();
    let n = count - 1;
    let len = shape.len;
    let hh = (1.0 + eta) * len / n as f64;
    let s_of = |j: usize| sample_arc_length(len, j, count);
    // Arc lengths within an ulp of the samples' (the bounds' margin covers the difference).
    let step = len / n as f64;
    let mut leaves = Vec::with_capacity(shape.min_chord2.len());
    let mut g_prev = g.at(0.0);
    let mut delta = [Vector3::zeros(); (1 << LEAF_SHIFT) + 1];
    for (q, &rho) in shape.rho.iter().enumerate() {
        let j0 = q << LEAF_SHIFT;
        let j1 = (j0 + (1 << LEAF_SHIFT)).min(n);
        let mut min_g2 = f64::INFINITY;
        delta[0] = shape.pts[j0] - g_prev;
        for j in j0 + 1..=j1 {
            let gj = g.at(j as f64 * step);
            min_g2 = min_g2.min((gj - g_prev).norm_squared());
            delta[j - j0] = shape.pts[j] - gj;
            g_prev = gj;
        }
        let (s0, s1) = (s_of(j0), s_of(j1));
        let mut node = Node::new(j0, j1, s0, s1, delta[0], delta[j1 - j0]);
        let mut res2 = 0.0f64;
        for j in j0 + 1..j1 {
            res2 = res2.max((delta[j - j0] - node.chord(j as f64 * step)).norm_squared());
        }
        node.res_a = res2.sqrt();
        node.res_b = node.res_a + rho + lens(hh * hh, min_g2);
        leaves.push(node);
    }
    build_levels(leaves)
}
