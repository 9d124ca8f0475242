//! A primal–dual interior-point estimate of the subproblem's stick and slip sets, for when the
//! active-set method would take many iterations (docs/friction.md, section 4).
//!
//! The active-set method changes the sets where the last solve says they are wrong; a stuck
//! chain passes torque on one node at a time, so a slip front that must move by many nodes (after
//! a reversal, say) moves by about one node per iteration. The interior-point method has no
//! sets: it follows the central path of
//!
//! ```text
//! H d + g + Bᵀ f = 0,     x_c = Δφ_c + B_c d = χ(f_c) = 2μ f_c / (b_c² − f_c²),     |f_c| < b_c,
//! ```
//!
//! (the optimality conditions of the subproblem with the barrier −μ Σ ln(b_c² − f_c²) on the
//! friction torques) as μ → 0, each Newton step one banded solve of
//! (H + Bᵀ diag(1/χ′) B) δd = −r₁ − Bᵀ(r₂/χ′), whatever the sets. Its iterate then shows the
//! sets — |x_c| well above μ/b_c slips, the rest sticks — and the active-set method finishes
//! from them exactly.

use super::active_set::{Role, Slip, Subproblem};
use super::banded::Band;

/// Stages of μ (each a tenth of the one before).
const STAGES: usize = 6;

/// Newton steps per stage.
const STEPS: usize = 2;

/// Scratch space of the interior-point estimate.
#[derive(Debug, Clone, Default)]
pub(crate) struct Interior {
    m: Band,
    d: Vec<f64>,
    f: Vec<f64>,
    rhs: Vec<f64>,
    r1: Vec<f64>,
    hd: Vec<f64>,
}

impl Interior {
    /// Overwrites the Sharp contacts' sets in `state` with the interior-point estimate.
    /// `last` is the active-set method's last step, whose size sets the scale of μ.
    pub fn estimate(&mut self, sp: &Subproblem, state: &mut [Slip], last: &[f64]) {
        let n = sp.grid.n_dof;
        self.d.clear();
        self.d.resize(n, 0.0);
        self.f.clear();
        self.f.extend(
            sp.contacts
                .iter()
                .enumerate()
                .map(|(c, _)| 0.5 * state[c].sign() * sp.bound[c]),
        );
        let sharp = |c: usize| sp.role[c] == Role::Sharp;
        let angle = last
            .iter()
            .chain(sp.slip)
            .fold(1e-9f64, |a, v| a.max(v.abs()));
        let bound = (0..sp.contacts.len())
            .filter(|&c| sharp(c))
            .map(|c| sp.bound[c])
            .fold(0.0f64, f64::max);
        let scale = angle * bound;
        let mut mu = scale.max(1e-300);
        for _ in 0..STAGES {
            for _ in 0..STEPS {
                self.newton(sp, mu);
            }
            mu *= 0.1;
        }
        for (c, ct) in sp.contacts.iter().enumerate() {
            if sharp(c) {
                let x = sp.slip[c] + self.d[ct.db] - self.d[ct.da];
                state[c] = if x.abs() * sp.bound[c] > 100.0 * mu {
                    if x > 0.0 {
                        Slip::Forward
                    } else {
                        Slip::Backward
                    }
                } else {
                    Slip::Stick
                };
            }
        }
    }

    /// One damped Newton step on the central path at μ.
    fn newton(&mut self, sp: &Subproblem, mu: f64) {
        let (h, n) = (sp.hess, sp.grid.n_dof);
        self.hd.resize(n, 0.0);
        h.mul(&self.d, &mut self.hd);
        self.r1.clear();
        self.r1.extend((0..n).map(|i| sp.grad[i] + self.hd[i]));
        self.m.n = h.n;
        self.m.w = h.w;
        self.m.a.clone_from(&h.a);
        let chi = |f: f64, b: f64| 2.0 * mu * f / (b * b - f * f);
        let dchi =
            |f: f64, b: f64| 2.0 * mu * (b * b + f * f) / ((b * b - f * f) * (b * b - f * f));
        for (c, ct) in sp.contacts.iter().enumerate() {
            if sp.role[c] != Role::Sharp {
                continue;
            }
            let (f, b) = (self.f[c], sp.bound[c]);
            self.r1[ct.db] += f;
            self.r1[ct.da] -= f;
            let k = 1.0 / dchi(f, b);
            self.m.add(ct.db, ct.db, k);
            self.m.add(ct.da, ct.da, k);
            self.m.add(ct.db, ct.da, -k);
        }
        self.rhs.clear();
        self.rhs.extend(self.r1.iter().map(|v| -v));
        for (c, ct) in sp.contacts.iter().enumerate() {
            if sp.role[c] != Role::Sharp {
                continue;
            }
            let (f, b) = (self.f[c], sp.bound[c]);
            let x = sp.slip[c] + self.d[ct.db] - self.d[ct.da];
            let t = (x - chi(f, b)) / dchi(f, b);
            self.rhs[ct.db] -= t;
            self.rhs[ct.da] += t;
        }
        // Held unknowns stay: their rows and columns become the identity.
        let w1 = self.m.w + 1;
        for i in 0..n {
            if sp.held[i] {
                self.rhs[i] = 0.0;
                for k in 0..w1 {
                    if k <= i {
                        self.m.a[i * w1 + k] = if k == 0 { 1.0 } else { 0.0 };
                    }
                    if i + k < n && k > 0 {
                        self.m.a[(i + k) * w1 + k] = 0.0;
                    }
                }
            }
        }
        if !self.m.cholesky() {
            return;
        }
        self.m.solve(&mut self.rhs);
        let step = &self.rhs;
        // δf_c = (x_c − χ + B_c δd)/χ′; the largest step that keeps every |f| below 0.99 b.
        let mut alpha = 1.0f64;
        let mut df = vec![0.0; sp.contacts.len()];
        for (c, ct) in sp.contacts.iter().enumerate() {
            if sp.role[c] != Role::Sharp {
                continue;
            }
            let (f, b) = (self.f[c], sp.bound[c]);
            let x = sp.slip[c] + self.d[ct.db] - self.d[ct.da];
            df[c] = (x - chi(f, b) + step[ct.db] - step[ct.da]) / dchi(f, b);
            if df[c] > 0.0 {
                alpha = alpha.min(0.99 * (b - f) / df[c]);
            } else if df[c] < 0.0 {
                alpha = alpha.min(0.99 * (-b - f) / df[c]);
            }
        }
        for (di, v) in self.d.iter_mut().zip(step) {
            *di += alpha * v;
        }
        for (c, v) in df.iter().enumerate() {
            self.f[c] += alpha * v;
        }
    }
}
