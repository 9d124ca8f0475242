//! Where friction acts on the grid (docs/friction.md, sections 1 and 3): one contact per node
//! and pair of adjacent tubes, with the length its node stands for in the GLL rule and, at the
//! points where bending moments jump, the contact couple that bounds the point friction.

use super::grid::{Grid, Precurvature};
use crate::mechanics::torsion::problem::Problem;

/// What lies on one side of a point where bending moments jump.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// Behind s = 0: the tubes are held straight (u_xy = 0), each at its precurvature there.
    Held,
    /// A segment of the torsion problem.
    Segment(usize),
    /// Beyond the robot's tip: no tube.
    Empty,
}

/// A point where bending moments may jump: a segment boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Point {
    /// Just below the point.
    pub left: Side,
    /// Just above it.
    pub right: Side,
}

/// Friction between adjacent tubes a (inside) and b at one node.
#[derive(Debug, Clone)]
pub(crate) struct Contact {
    /// The node.
    pub node: usize,
    /// Compact index of the inner tube.
    pub a: usize,
    /// Compact index of the outer tube.
    pub b: usize,
    /// Unknown of ψ_a at the node.
    pub da: usize,
    /// Unknown of ψ_b at the node.
    pub db: usize,
    /// Length this node stands for (m): Σ w_q h of the GLL rules of the elements on which the
    /// pair is adjacent. The distributed bound is τ × weight.
    pub weight: f64,
    /// The point, if the node is one where the pair exchanges a contact couple.
    pub point: Option<Point>,
    /// The outer tube's inner radius r (m), or 1 mm without diameters: relative insertion Δz
    /// counts as the angle Δz/r.
    pub radius: f64,
}

/// Whether segment `seg` of `p` is of rounding length (cuts that differ by rounding, e.g. a
/// tube's end and another's precurvature step computed as e − curved_length): the grid gives
/// it no element, and friction's points join the segments either side of it.
pub(crate) fn is_tiny(p: &Problem, seg: usize) -> bool {
    let s = &p.segments[seg];
    s.s1 - s.s0 <= 1e-12 * p.length.max(1e-9)
}

/// Default r when the outer tube's inner diameter is not given (CONVENTIONS.md).
pub(crate) const DEFAULT_RADIUS: f64 = 1e-3;

/// Adjacent pairs (a, b) of compact tubes among `0..np`: consecutive in the nesting order
/// (`active[j]`, compact tube j's index in the robot).
pub(crate) fn adjacent_pairs(active: &[usize], np: usize) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..np).collect();
    order.sort_by_key(|&j| active[j]);
    order.windows(2).map(|w| (w[0], w[1])).collect()
}

/// Every contact of the grid, in node order, with `radius[j]` the inner radius of compact
/// tube j (used when it is the outer tube of a pair).
pub(crate) fn build(grid: &Grid, radius: &[f64]) -> Vec<Contact> {
    let m = grid.per_element();
    let mut out: Vec<Contact> = Vec::new();
    let find = |out: &mut Vec<Contact>, node: usize, a: usize, b: usize| -> usize {
        // Contacts of a node are pushed together, so the search looks back over them only.
        let pos = out
            .iter()
            .rposition(|c| c.node != node || (c.a == a && c.b == b))
            .filter(|&i| out[i].node == node);
        pos.unwrap_or_else(|| {
            out.push(Contact {
                node,
                a,
                b,
                da: grid.dof(node, a),
                db: grid.dof(node, b),
                weight: 0.0,
                point: None,
                radius: radius[b],
            });
            out.len() - 1
        })
    };
    let segs = &grid.problem.segments;
    let active = &grid.problem.active;
    // The last segment with elements below the current one: a segment of rounding length
    // has none (see `grid::mesh`), and the point across it joins the segments either side.
    let mut below: Option<usize> = None;
    let mut e = 0;
    while e < grid.elements.len() {
        let si = grid.elements[e].seg;
        let pairs = adjacent_pairs(active, segs[si].np);
        let first_node = grid.elements[e].first;
        // The point at the segment's start: behind the base at s = 0, else the segment below.
        let (left, point_pairs) = match below {
            None => (Side::Held, pairs.clone()),
            Some(b) => (Side::Segment(b), adjacent_pairs(active, segs[b].np)),
        };
        for &(a, b) in &point_pairs {
            let c = find(&mut out, first_node, a, b);
            out[c].point = Some(Point {
                left,
                right: Side::Segment(si),
            });
        }
        while e < grid.elements.len() && grid.elements[e].seg == si {
            let el = &grid.elements[e];
            for q in 0..m {
                for &(a, b) in &pairs {
                    let c = find(&mut out, el.first + q, a, b);
                    out[c].weight += grid.gll.weights[q] * el.h;
                }
            }
            e += 1;
        }
        below = Some(si);
    }
    if let (Some(last), Some(seg)) = (
        grid.node_s.len().checked_sub(1),
        grid.elements.last().map(|e| e.seg),
    ) {
        for (a, b) in adjacent_pairs(active, segs[seg].np) {
            let c = find(&mut out, last, a, b);
            out[c].point = Some(Point {
                left: Side::Segment(seg),
                right: Side::Empty,
            });
        }
    }
    out.sort_by_key(|c| (c.node, grid.problem.active[c.a]));
    out
}

/// Tube j's bending moment M_j = E_jI_j u_xy − R(ψ_j) E_jI_j u*_j,xy (Bishop frame) on one side
/// of a point, for every compact tube j < n (0 where absent), written to `out`.
fn moments(
    p: &Problem,
    pre: &Precurvature,
    side: Side,
    psi_at: &dyn Fn(usize) -> f64,
    out: &mut [[f64; 2]],
) {
    let n = p.n();
    out.iter_mut().for_each(|m| *m = [0.0, 0.0]);
    let rotate = |k: [f64; 2], psi: f64| {
        let (s, c) = psi.sin_cos();
        [c * k[0] - s * k[1], s * k[0] + c * k[1]]
    };
    match side {
        Side::Empty => {}
        Side::Held => {
            for (j, m) in out.iter_mut().enumerate() {
                let a = rotate(pre.behind_base[j], psi_at(j));
                *m = [-a[0], -a[1]];
            }
        }
        Side::Segment(si) => {
            let seg = &p.segments[si];
            let a: Vec<[f64; 2]> = (0..seg.np)
                .map(|j| rotate(pre.kxy[si * n + j], psi_at(j)))
                .collect();
            let s = a
                .iter()
                .fold([0.0, 0.0], |acc, v| [acc[0] + v[0], acc[1] + v[1]]);
            for j in 0..seg.np {
                let f = p.bend[j] / seg.ei;
                out[j] = [f * s[0] - a[j][0], f * s[1] - a[j][1]];
            }
        }
    }
}

/// The contact couple C = |Σ_{j inside or = a} [M_j]| that the pair of `c` exchanges at its
/// point (0 if it has none), from the node's angles in `psi`.
pub(crate) fn couple(grid: &Grid, c: &Contact, psi: &[f64]) -> f64 {
    let Some(point) = c.point else {
        return 0.0;
    };
    let np = grid.node_np[c.node];
    let psi_at = |j: usize| {
        if j < np {
            psi[grid.dof(c.node, j)]
        } else {
            0.0
        }
    };
    point_couple(&grid.problem, &grid.pre, point, c.a, np, &psi_at)
}

/// The contact couple C = |Σ_{j inside or = a} [M_j]| at `point` of the pair whose inner tube
/// is compact tube `a`, with compact tubes `0..np` present there at the angles `psi_at(j)`.
pub(crate) fn point_couple(
    p: &Problem,
    pre: &Precurvature,
    point: Point,
    a: usize,
    np: usize,
    psi_at: &dyn Fn(usize) -> f64,
) -> f64 {
    let n = p.n();
    let mut left = vec![[0.0; 2]; n];
    let mut right = vec![[0.0; 2]; n];
    moments(p, pre, point.left, psi_at, &mut left);
    moments(p, pre, point.right, psi_at, &mut right);
    let limit = p.active[a];
    let mut jump = [0.0, 0.0];
    for j in 0..np {
        if p.active[j] <= limit {
            jump[0] += right[j][0] - left[j][0];
            jump[1] += right[j][1] - left[j][1];
        }
    }
    jump[0].hypot(jump[1])
}
