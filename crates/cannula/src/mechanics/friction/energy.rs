//! The discrete elastic energy of docs/friction.md (sections 1 and 3), its gradient and Hessian:
//! exact torsion energy of the element polynomials, the bending energy V by the elements' GLL
//! rule, the transmissions' springs.
//!
//! ```text
//! E = Σ_elements Σ_j ½ G_jJ_j ∫ (ψ_j′ − u*_jz)² ds + Σ_elements Σ_q w_q h V(ψ(s_q))
//!   + Σ_j ½ k_j (ψ_j(0) − rest_j)²,
//! V = Σ_j ½ |E_jI_j u*_j,xy|² / E_jI_j − |S|²/(2EI),   S = Σ_j a_j,  a_j = R(ψ_j) E_jI_j u*_j,xy,
//! ∂V/∂ψ_i = −S·(J a_i)/EI,   ∂²V/∂ψ_i∂ψ_j = −(a_i·a_j − δ_ij S·a_i)/EI,   J = rotation by π/2.
//! ```

use super::banded::Band;
use super::grid::{BaseCondition, Grid};
use crate::geometry::trig::sin_cos;

/// Scratch for the bending terms at one node: a_j per tube.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    a: Vec<[f64; 2]>,
    local: Vec<usize>,
    /// sin and cos of every unknown's angle, formed once per evaluation.
    sc: Vec<(f64, f64)>,
}

impl Scratch {
    fn trig(&mut self, psi: &[f64]) {
        self.sc.clear();
        self.sc.extend(psi.iter().map(|&v| sin_cos(v)));
    }
}

/// a_j = R(ψ_j) k_j and S = Σ a_j at node `node` of an element on segment `seg` (sines and
/// cosines from `sc`); returns S.
#[inline]
fn bending_vectors(
    grid: &Grid,
    seg: usize,
    np: usize,
    node: usize,
    sc: &[(f64, f64)],
    a: &mut [[f64; 2]],
) -> [f64; 2] {
    let mut s = [0.0, 0.0];
    let d0 = grid.node_dof[node];
    for j in 0..np {
        let k = grid.kxy(seg, j);
        let (sn, cs) = sc[d0 + j];
        a[j] = [cs * k[0] - sn * k[1], sn * k[0] + cs * k[1]];
        s[0] += a[j][0];
        s[1] += a[j][1];
    }
    s
}

/// ψ_j′ at the element's GLL node `mq`: Σ_r D[mq][r] ψ_r / h.
#[inline]
fn strain_at(grid: &Grid, psi: &[f64], el: &super::grid::Element, j: usize, mq: usize) -> f64 {
    let m = grid.per_element();
    (0..m)
        .map(|r| grid.gll.diff[mq * m + r] * psi[grid.dof(el.first + r, j)])
        .sum::<f64>()
        / el.h
}

/// The constant Σ_j ½|E_jI_j u*_j,xy|²/E_jI_j of V on segment `seg`.
fn bending_constant(grid: &Grid, seg: usize, np: usize) -> f64 {
    (0..np)
        .map(|j| {
            let k = grid.kxy(seg, j);
            0.5 * (k[0] * k[0] + k[1] * k[1]) / grid.problem.bend[j]
        })
        .sum()
}

/// The elastic energy E(ψ) (J).
pub(crate) fn elastic_energy(grid: &Grid, psi: &[f64], scratch: &mut Scratch) -> f64 {
    let m = grid.per_element();
    let p = &grid.problem;
    scratch.a.resize(grid.n(), [0.0; 2]);
    scratch.trig(psi);
    let mut total = 0.0;
    for el in &grid.elements {
        let seg = &p.segments[el.seg];
        let np = seg.np;
        for j in 0..np {
            // ½ G_jJ_j Σ_m w_m h (ψ′(s_m) − u*_z)², exact for the polynomial; the strain is
            // formed first, so nothing cancels (the angles are large, their differences small).
            let (kt, uz) = (p.tors[j], grid.uz(el.seg, j));
            for mq in 0..m {
                let strain = strain_at(grid, psi, el, j, mq) - uz;
                total += 0.5 * kt * grid.gll.weights[mq] * el.h * strain * strain;
            }
        }
        let c = bending_constant(grid, el.seg, np);
        for q in 0..m {
            let k = el.first + q;
            let s = bending_vectors(grid, el.seg, np, k, &scratch.sc, &mut scratch.a);
            let v = c - (s[0] * s[0] + s[1] * s[1]) / (2.0 * seg.ei);
            total += grid.gll.weights[q] * el.h * v;
        }
    }
    for (j, b) in grid.base.iter().enumerate() {
        if let BaseCondition::Spring { stiffness, rest } = *b {
            let d = psi[j] - rest;
            total += 0.5 * stiffness * d * d;
        }
    }
    total
}

/// Adds the gradient of E to `grad` and its Hessian to `hess` (both over every unknown; the
/// caller zeroes them).
pub(crate) fn add_derivatives(
    grid: &Grid,
    psi: &[f64],
    grad: &mut [f64],
    hess: &mut Band,
    scratch: &mut Scratch,
) {
    let m = grid.per_element();
    let p = &grid.problem;
    scratch.a.resize(grid.n(), [0.0; 2]);
    scratch.local.resize(m, 0);
    scratch.trig(psi);
    for el in &grid.elements {
        let seg = &p.segments[el.seg];
        let np = seg.np;
        for j in 0..np {
            let (kt, uz) = (p.tors[j], grid.uz(el.seg, j));
            for q in 0..m {
                scratch.local[q] = grid.dof(el.first + q, j);
            }
            let local = &scratch.local;
            // ∂/∂ψ_q = G_jJ_j Σ_m w_m (ψ′(s_m) − u*_z) D_mq; the Hessian G_jJ_j K_ref / h.
            for mq in 0..m {
                let strain = strain_at(grid, psi, el, j, mq) - uz;
                let f = kt * grid.gll.weights[mq] * strain;
                for q in 0..m {
                    grad[local[q]] += f * grid.gll.diff[mq * m + q];
                }
            }
            for q in 0..m {
                for r in 0..=q {
                    hess.add(local[q], local[r], kt * grid.stiffness[q * m + r] / el.h);
                }
            }
        }
        for q in 0..m {
            let k = el.first + q;
            let w = grid.gll.weights[q] * el.h / seg.ei;
            let s = bending_vectors(grid, el.seg, np, k, &scratch.sc, &mut scratch.a);
            let a = &scratch.a;
            for i in 0..np {
                let di = grid.dof(k, i);
                grad[di] -= w * (s[1] * a[i][0] - s[0] * a[i][1]);
                let sa = s[0] * a[i][0] + s[1] * a[i][1];
                for jj in 0..=i {
                    let aa = a[i][0] * a[jj][0] + a[i][1] * a[jj][1];
                    let v = if jj == i { aa - sa } else { aa };
                    hess.add(di, grid.dof(k, jj), -w * v);
                }
            }
        }
    }
    for (j, b) in grid.base.iter().enumerate() {
        if let BaseCondition::Spring { stiffness, rest } = *b {
            grad[j] += stiffness * (psi[j] - rest);
            hess.add(j, j, stiffness);
        }
    }
}

/// ∂E/∂ψ_j(0) for every compact tube j (the unknowns of node 0), from the elements that hold
/// node 0 (the first one; with one node per element end, node 0 is in no other).
pub(crate) fn base_gradient(grid: &Grid, psi: &[f64]) -> Vec<f64> {
    let n = grid.n();
    let mut out = vec![0.0; n];
    let Some(el) = grid.elements.first() else {
        return out;
    };
    let m = grid.per_element();
    let p = &grid.problem;
    let seg = &p.segments[el.seg];
    for (j, g) in out.iter_mut().enumerate().take(seg.np) {
        let (kt, uz) = (p.tors[j], grid.uz(el.seg, j));
        for mq in 0..m {
            let strain = strain_at(grid, psi, el, j, mq) - uz;
            *g += kt * grid.gll.weights[mq] * strain * grid.gll.diff[mq * m];
        }
    }
    let mut a = vec![[0.0; 2]; n];
    let sc: Vec<(f64, f64)> = psi[..grid.node_np[0]].iter().map(|&v| sin_cos(v)).collect();
    let s = bending_vectors(grid, el.seg, seg.np, 0, &sc, &mut a);
    let w = grid.gll.weights[0] * el.h / seg.ei;
    for (i, g) in out.iter_mut().enumerate().take(seg.np) {
        *g -= w * (s[1] * a[i][0] - s[0] * a[i][1]);
    }
    for (j, b) in grid.base.iter().enumerate() {
        if let BaseCondition::Spring { stiffness, rest } = *b {
            out[j] += stiffness * (psi[j] - rest);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::friction::gll::Gll;
    use crate::mechanics::torsion::problem::Problem;
    use std::sync::Arc;

    /// The gradient and Hessian against central differences of the energy, on the three-tube
    /// robot (straight transmissions, actuator input: springs, steps of precurvature, ends).
    #[test]
    fn derivatives_match_central_differences() {
        let (robot, config) = crate::test_problems::nitinol_three();
        let p = Arc::new(Problem::new(&robot, &config, 0.01, 0.5).unwrap());
        let grid = Grid::new(p, Arc::new(Gll::new(3)), true, &robot);
        let n = grid.n_dof;
        let psi: Vec<f64> = (0..n)
            .map(|i| 0.3 * (i as f64 * 0.7).sin() + 0.01 * i as f64)
            .collect();
        let mut sc = Scratch::default();
        let mut g = vec![0.0; n];
        let mut h = Band::default();
        h.reset(n, grid.bandwidth);
        add_derivatives(&grid, &psi, &mut g, &mut h, &mut sc);
        let step = 1e-5;
        let mut x = psi.clone();
        let mut gp = vec![0.0; n];
        let mut gm = vec![0.0; n];
        let mut scratch_band = Band::default();
        for i in (0..n).step_by(3) {
            x[i] = psi[i] + step;
            let ep = elastic_energy(&grid, &x, &mut sc);
            gp.iter_mut().for_each(|v| *v = 0.0);
            scratch_band.reset(n, grid.bandwidth);
            add_derivatives(&grid, &x, &mut gp, &mut scratch_band, &mut sc);
            x[i] = psi[i] - step;
            let em = elastic_energy(&grid, &x, &mut sc);
            gm.iter_mut().for_each(|v| *v = 0.0);
            scratch_band.reset(n, grid.bandwidth);
            add_derivatives(&grid, &x, &mut gm, &mut scratch_band, &mut sc);
            x[i] = psi[i];
            let fd = (ep - em) / (2.0 * step);
            assert!(
                (fd - g[i]).abs() <= 1e-6 * (1.0 + g[i].abs()),
                "∂E/∂ψ{i}: {} vs {fd}",
                g[i]
            );
            for j in 0..n {
                let fd = (gp[j] - gm[j]) / (2.0 * step);
                let an = h.get(i, j);
                assert!(
                    (fd - an).abs() <= 1e-6 * (1.0 + an.abs()),
                    "H[{i}][{j}]: {an} vs {fd}"
                );
            }
        }
    }
}
