//! What an extension moves: the break points of the backbone that travel with a tube, and
//! the jumps they add to the extension's variational column (docs/loads.md, "Compliance and
//! actuation Jacobian").
//!
//! Growing tube i by δe shifts its precurvature distally: every break of it (its end, the
//! ends of its precurvature's pieces) moves by δe, and where the right-hand side jumps from
//! f⁻ (below) to f⁺ at a moving s_b the column jumps by (f⁻ − f⁺) δe, f⁻ − f⁺ being the
//! change of tube i's term alone (other tubes breaking at the same s stay). At the tube's end
//! the growing side is used, so the derivative is one-sided there; a tube ending at the tip
//! moves the tip, adding the rate of the grown backbone f(L⁺) δe; where the tube's
//! precurvature varies along a segment its column is forced there ([`super::general`]).
//! Classic problems (every body one tube of the constant form's shape) are handled by the
//! constant form's own arithmetic; others from the tubes' terms on each segment
//! ([`super::problem::Member`]).

use nalgebra::Vector3;

use super::general::{self, GeneralAt};
use super::problem::{LoadedProblem, Member, PSI};
use super::shooting::{rhs_core, rhs_state, Coefficients, Workspace};
use crate::mechanics::torsion::problem::General;

/// The extension columns of one sensitivity pass.
#[derive(Debug, Clone, Default)]
pub(crate) struct Extensions {
    /// Per extension (index e): its tube and the tube's compact body, bodies in compact
    /// order, each body's members innermost first (for a classic problem e is the body).
    pub tubes: Vec<(usize, usize)>,
    /// Per extension: its column.
    pub col: Vec<usize>,
    /// Per extension: the change of its body's end condition w_b(e_b) per δe (w_b' on the
    /// grown side), where the tube's end is its body's.
    pub end_adjust: Vec<f64>,
    /// Per tube of the robot: the column of its extension where some segment forces it
    /// ([`super::shooting::Pass::slides`]); empty when none does.
    pub slides: Vec<usize>,
}

impl Extensions {
    /// The extensions of `p`'s present tubes, their columns from `first` on, in the order of
    /// their first event (a jump below the tip, or a segment that forces them; those
    /// without one last), so that the columns started are always the leading ones
    /// ([`Workspace::start`]).
    pub fn new(p: &LoadedProblem, first: usize) -> Self {
        let b = &p.base;
        let tubes: Vec<(usize, usize)> = b
            .bodies
            .iter()
            .enumerate()
            .flat_map(|(j, body)| body.members.iter().map(move |m| (m.0, j)))
            .collect();
        let ne = tubes.len();
        let event = |e: usize| match p.classic {
            true => classic_first_jump(p, e),
            false => first_event(p, tubes[e].0),
        };
        let mut order: Vec<usize> = (0..ne).collect();
        order.sort_by_key(|&e| (event(e), e));
        let mut col = vec![0; ne];
        for (rank, &e) in order.iter().enumerate() {
            col[e] = first + rank;
        }
        let forced = p.general.iter().any(|g| !g.slopes.is_empty());
        let mut slides = Vec::new();
        if forced {
            slides = vec![usize::MAX; b.n_tubes];
            for (e, &(tube, _)) in tubes.iter().enumerate() {
                slides[tube] = col[e];
            }
        }
        Extensions {
            tubes,
            col,
            end_adjust: vec![0.0; ne],
            slides,
        }
    }

    /// Jumps of the extension columns at the boundary after segment `si` (below the tip);
    /// starts a column at its first.
    pub fn break_jumps(&mut self, p: &LoadedProblem, si: usize, ws: &mut Workspace) {
        if si + 1 >= p.segs.len() {
            return;
        }
        let d = p.dim();
        let n = p.n();
        let s_b = p.segs[si].s1;
        let y = ws.y[..d].to_vec();
        let (mut f_hi, mut f_new) = (vec![0.0; d], vec![0.0; d]);
        if p.classic {
            let mut sc = vec![(0.0, 0.0); 2 * n];
            rhs_state(p, &p.segs[si + 1], 0.0, 1.0, &y, &mut f_hi, &mut sc);
        } else {
            terms_rhs(p, &terms_at(p, si + 1, s_b, None), &y, &mut f_hi);
        }
        for e in 0..self.tubes.len() {
            let (tube, j) = self.tubes[e];
            let grown = p.base.tube_ext[tube] == s_b;
            let moved = if p.classic {
                let transition = p.base.transition[j] == s_b && s_b > 0.0;
                (grown || transition)
                    .then(|| classic_moved_rhs(p, Some(si + 1), j, grown, &y, &mut f_new))
            } else {
                moved_rhs(p, si, tube, &y, &mut f_new)
            };
            if moved.is_none() {
                continue;
            }
            if grown && p.base.ext[j] == s_b {
                self.end_adjust[e] = f_new[PSI + n + j];
            }
            ws.start(self.col[e]);
            ws.col_add(self.col[e], &f_new, Some(&f_hi));
        }
    }

    /// Extension columns of tubes ending at the tip: the tip moves by δL with the rate of
    /// the grown backbone.
    pub fn tip_jumps(&mut self, p: &LoadedProblem, ws: &mut Workspace) {
        let n = p.n();
        let d = p.dim();
        let l = p.base.length;
        let mut f_new = vec![0.0; d];
        let last = p.segs.len() - 1;
        let prefix = p.segs[last].np;
        for e in 0..self.tubes.len() {
            let (tube, j) = self.tubes[e];
            if p.base.tube_ext[tube] != l {
                continue;
            }
            // Beyond L, tube i alone is present: the tubes above are none; when it was alone
            // at L already this is the last segment's rate.
            let y = ws.y[..d].to_vec();
            if !p.classic {
                terms_rhs(p, &terms_at(p, last, l, Some(tube)), &y, &mut f_new);
            } else if prefix == 1 {
                let seg = &p.segs[last];
                let mut sc = vec![(0.0, 0.0); 2 * n];
                rhs_state(p, seg, seg.s1 - seg.s0, 1.0, &y, &mut f_new, &mut sc);
            } else {
                classic_moved_rhs(p, None, j, true, &y, &mut f_new);
            }
            self.end_adjust[e] = f_new[PSI + n + j];
            ws.col_add(self.col[e], &f_new, None);
        }
    }

    /// Adds every extension's end adjustment to its body's end condition in `ws`.
    pub fn adjust_ends(&self, ws: &mut Workspace) {
        let stride = ws.cols + 1;
        for (e, adjust) in self.end_adjust.iter().enumerate() {
            let j = self.tubes[e].1;
            ws.ends[j * stride + 1 + self.col[e]] += adjust;
        }
    }
}

/// The classic problem's first boundary below the tip where body `j` (one tube) breaks:
/// its end, or its straight-to-curved transition inside (0, L).
fn classic_first_jump(p: &LoadedProblem, j: usize) -> usize {
    let b = &p.base;
    let below_tip = p.segs.len().saturating_sub(1);
    (0..below_tip)
        .find(|&si| {
            let s_b = p.segs[si].s1;
            b.ext[j] == s_b || b.transition[j] == s_b && s_b > 0.0
        })
        .map_or(usize::MAX, |si| 2 * si + 1)
}

/// The first event of `tube`'s extension column: 2·si before segment si where its
/// precurvature varies (the column is forced there), 2·si + 1 after boundary si where its
/// term jumps; `usize::MAX` for none.
fn first_event(p: &LoadedProblem, tube: usize) -> usize {
    let below_tip = p.segs.len().saturating_sub(1);
    (0..p.segs.len())
        .find_map(|si| {
            let seg = &p.segs[si];
            let forced = seg
                .general
                .is_some_and(|gi| p.general[gi].slopes.iter().any(|s| s.tube == tube));
            if forced {
                return Some(2 * si);
            }
            (si < below_tip && breaks(p, si, tube)).then_some(2 * si + 1)
        })
        .unwrap_or(usize::MAX)
}

/// Tube `tube`'s term on segment `si` at arc length `s`.
fn term(p: &LoadedProblem, si: usize, tube: usize, s: f64) -> Option<(Member, Vector3<f64>)> {
    let ts = p.segs[si].tseg;
    let s0 = p.base.segments[ts].s0;
    p.members[ts]
        .iter()
        .find(|m| m.tube == tube)
        .map(|m| (*m, m.u_at(s0, s)))
}

/// Whether tube `tube`'s term changes across the boundary after segment `si`: it ends
/// there, or its precurvature jumps.
fn breaks(p: &LoadedProblem, si: usize, tube: usize) -> bool {
    let s_b = p.segs[si].s1;
    match (term(p, si, tube, s_b), term(p, si + 1, tube, s_b)) {
        (Some(below), Some(above)) => below.1 != above.1,
        (Some(_), None) => true,
        _ => false,
    }
}

/// The tubes' terms of segment `si` at `s`; with `only`, tube `only`'s alone.
fn terms_at(
    p: &LoadedProblem,
    si: usize,
    s: f64,
    only: Option<usize>,
) -> Vec<(Member, Vector3<f64>)> {
    let ts = p.segs[si].tseg;
    let s0 = p.base.segments[ts].s0;
    p.members[ts]
        .iter()
        .filter(|m| only.map_or(true, |t| t == m.tube))
        .map(|m| (*m, m.u_at(s0, s)))
        .collect()
}

/// The right-hand side just beyond the boundary after segment `si` with `tube`'s break
/// moved past it: the terms of the segment above with the tube's term from below (added,
/// at its end). `None`, and `dy` untouched, where the tube does not break there.
fn moved_rhs(p: &LoadedProblem, si: usize, tube: usize, y: &[f64], dy: &mut [f64]) -> Option<()> {
    if !breaks(p, si, tube) {
        return None;
    }
    let s_b = p.segs[si].s1;
    let below = term(p, si, tube, s_b)?;
    let mut terms = terms_at(p, si + 1, s_b, None);
    match terms.iter_mut().find(|t| t.0.tube == tube) {
        Some(t) => *t = below,
        None => terms.push(below),
    }
    terms_rhs(p, &terms, y, dy);
    Some(())
}

/// The state derivative at `y` from explicit tube terms (each tube with its u*), through
/// the general equations ([`general::rhs_core`]): every body's K_b, τ_b, r_b summed from
/// its members present, EI and the line force (distributed force and weights) from them.
fn terms_rhs(p: &LoadedProblem, terms: &[(Member, Vector3<f64>)], y: &[f64], dy: &mut [f64]) {
    let n = p.n();
    let b = &p.base;
    let mut c = General {
        kx: vec![0.0; n],
        ky: vec![0.0; n],
        dkx: vec![0.0; n],
        dky: vec![0.0; n],
        tau: vec![0.0; n],
        dtau: vec![0.0; n],
        ratio: vec![0.0; n],
        ..General::default()
    };
    let mut gj = vec![0.0; n];
    let (mut ei, mut line_force) = (0.0, p.distributed);
    for (m, u) in terms {
        let (so, co) = m.offset.sin_cos();
        c.kx[m.body] += m.ei * (co * u.x - so * u.y);
        c.ky[m.body] += m.ei * (so * u.x + co * u.y);
        c.tau[m.body] += m.gj * u.z;
        gj[m.body] += m.gj;
        ei += m.ei;
        line_force += p.weight[m.tube];
    }
    let mut inv_gj = vec![0.0; n];
    for j in 0..n {
        if gj[j] > 0.0 {
            c.tau[j] /= gj[j];
            c.ratio[j] = b.tors[j] / gj[j];
            inv_gj[j] = 1.0 / b.tors[j];
        }
    }
    let at = GeneralAt {
        np: n,
        c: &c,
        inv_gj: &inv_gj,
        t: 0.0,
        ei,
        line_force,
    };
    let mut sc = vec![(0.0, 0.0); 2 * n];
    general::rhs_core(p, &at, 1.0, y, dy, &mut sc);
}

/// The classic right-hand side just beyond a break point s_b that moves with e_j: the
/// coefficients of the segment above (`next`, `None` beyond the tip) with tube j added at
/// its end (`grown`: curved there if its curved part is) or, at its straight-to-curved
/// transition, still straight.
fn classic_moved_rhs(
    p: &LoadedProblem,
    next: Option<usize>,
    j: usize,
    grown: bool,
    y: &[f64],
    dy: &mut [f64],
) {
    let n = p.n();
    let b = &p.base;
    let (mut k, mut tau, mut ei, mut lf) = (vec![0.0; n], vec![0.0; n], 0.0, p.distributed);
    if let Some(si) = next {
        let seg = &p.segs[si];
        k.copy_from_slice(&b.seg_k[seg.tseg * n..(seg.tseg + 1) * n]);
        tau.copy_from_slice(&b.seg_tau[seg.tseg * n..(seg.tseg + 1) * n]);
        ei = seg.ei;
        lf = seg.line_force;
    }
    let curved = grown && b.transition[j] < b.ext[j];
    k[j] = if curved { b.bend[j] * b.kappa[j] } else { 0.0 };
    tau[j] = if curved { b.tau[j] } else { 0.0 };
    let kt: Vec<f64> = k.iter().zip(&b.tors).map(|(k, g)| k / g).collect();
    if grown {
        ei += b.bend[j];
        lf += p.weight[b.active[j]];
    }
    let coef = Coefficients {
        np: n,
        k: &k,
        kt: &kt,
        tau: &tau,
        ei,
        line_force: lf,
    };
    let mut sc = vec![(0.0, 0.0); n];
    rhs_core(p, &coef, 1.0, y, dy, &mut sc);
}
