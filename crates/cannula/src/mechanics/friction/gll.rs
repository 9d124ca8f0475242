//! Gauss–Lobatto–Legendre (GLL) points on the reference element [0, 1]: the nodes, quadrature
//! weights and differentiation matrix of the spectral elements (docs/friction.md, section 3).

/// The GLL rule of degree p: p + 1 nodes t_0 = 0 < … < t_p = 1 (the ends and the roots of
/// P_p′ mapped to [0, 1]), weights w_q = 1/(p(p+1) P_p(x_q)²) (summing to 1; exact for
/// polynomials of degree 2p − 1), the differentiation matrix D (D[q][r] = ℓ_r′(t_q)) and the
/// barycentric weights of the Lagrange basis ℓ_r on the nodes.
#[derive(Debug, Clone)]
pub(crate) struct Gll {
    /// Nodes on [0, 1], increasing, ends included.
    pub nodes: Vec<f64>,
    /// Quadrature weights on [0, 1].
    pub weights: Vec<f64>,
    /// D[q * (p + 1) + r] = ℓ_r′(t_q) (d/dt on [0, 1]).
    pub diff: Vec<f64>,
    /// Barycentric weights λ_r = 1 / Π_{k≠r} (t_r − t_k).
    bary: Vec<f64>,
}

/// P_p(x) and P_{p−1}(x) by the three-term recurrence.
fn legendre(p: usize, x: f64) -> (f64, f64) {
    let (mut prev, mut cur) = (1.0, x);
    if p == 0 {
        return (1.0, 0.0);
    }
    for k in 1..p {
        let next = ((2 * k + 1) as f64 * x * cur - k as f64 * prev) / (k + 1) as f64;
        prev = cur;
        cur = next;
    }
    (cur, prev)
}

impl Gll {
    /// The rule of degree `p` ≥ 1.
    pub fn new(p: usize) -> Self {
        assert!(p >= 1, "GLL degree must be at least 1");
        let pf = p as f64;
        // Newton's iteration x ← x − (x P_p − P_{p−1}) / ((p + 1) P_p) from the Chebyshev–Gauss–
        // Lobatto points, which converges to the GLL points, ends included.
        let mut x: Vec<f64> = (0..=p)
            .map(|i| -(std::f64::consts::PI * i as f64 / pf).cos())
            .collect();
        for xi in x.iter_mut().skip(1).take(p.saturating_sub(1)) {
            for _ in 0..100 {
                let (pp, pm) = legendre(p, *xi);
                let dx = (*xi * pp - pm) / ((pf + 1.0) * pp);
                *xi -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
        }
        x[0] = -1.0;
        x[p] = 1.0;
        let lp: Vec<f64> = x.iter().map(|&xi| legendre(p, xi).0).collect();
        let weights: Vec<f64> = lp.iter().map(|v| 1.0 / (pf * (pf + 1.0) * v * v)).collect();
        let m = p + 1;
        let mut diff = vec![0.0; m * m];
        for q in 0..m {
            for r in 0..m {
                // d/dx on [−1, 1], times 2 for d/dt on [0, 1].
                diff[q * m + r] = 2.0
                    * if q != r {
                        lp[q] / (lp[r] * (x[q] - x[r]))
                    } else if q == 0 {
                        -pf * (pf + 1.0) / 4.0
                    } else if q == p {
                        pf * (pf + 1.0) / 4.0
                    } else {
                        0.0
                    };
            }
        }
        let nodes: Vec<f64> = x.iter().map(|&xi| 0.5 * (1.0 + xi)).collect();
        let bary = (0..m)
            .map(|r| {
                1.0 / (0..m)
                    .filter(|&k| k != r)
                    .map(|k| nodes[r] - nodes[k])
                    .product::<f64>()
            })
            .collect();
        Gll {
            nodes,
            weights,
            diff,
            bary,
        }
    }

    /// Number of nodes, p + 1.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// The Lagrange basis ℓ_r(t) at t ∈ [0, 1] (barycentric form), written to `out`.
    pub fn basis(&self, t: f64, out: &mut [f64]) {
        if self.nodes.len() == 2 {
            out[0] = 1.0 - t;
            out[1] = t;
            return;
        }
        if let Some(q) = self.nodes.iter().position(|&n| n == t) {
            out.iter_mut().for_each(|v| *v = 0.0);
            out[q] = 1.0;
            return;
        }
        let mut total = 0.0;
        for (r, v) in out.iter_mut().enumerate() {
            *v = self.bary[r] / (t - self.nodes[r]);
            total += *v;
        }
        out.iter_mut().for_each(|v| *v /= total);
    }

    /// The basis derivatives ℓ_r′(t) at t ∈ [0, 1] (d/dt), written to `out`.
    pub fn basis_derivative(&self, t: f64, out: &mut [f64]) {
        let m = self.len();
        if m == 2 {
            out[0] = -1.0;
            out[1] = 1.0;
            return;
        }
        if let Some(q) = self.nodes.iter().position(|&n| n == t) {
            out.copy_from_slice(&self.diff[q * m..(q + 1) * m]);
            return;
        }
        // ℓ_r′(t) = ℓ_r(t) Σ_{k≠r} 1/(t − t_k).
        self.basis(t, out);
        let sum: f64 = self.nodes.iter().map(|&n| 1.0 / (t - n)).sum();
        for (r, v) in out.iter_mut().enumerate() {
            *v *= sum - 1.0 / (t - self.nodes[r]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Degree 4 against the published points ±1, ±√(3/7), 0 and weights 1/10, 49/90, 32/45
    /// (on [−1, 1]); every degree integrates monomials up to 2p − 1 exactly and differentiates
    /// polynomials up to p exactly.
    #[test]
    fn rules_are_exact() {
        let g = Gll::new(4);
        let x: Vec<f64> = g.nodes.iter().map(|t| 2.0 * t - 1.0).collect();
        let expect = [
            -1.0,
            -(3.0f64 / 7.0).sqrt(),
            0.0,
            (3.0f64 / 7.0).sqrt(),
            1.0,
        ];
        for (a, b) in x.iter().zip(expect) {
            assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        }
        let w = [0.1, 49.0 / 90.0, 32.0 / 45.0, 49.0 / 90.0, 0.1];
        for (a, b) in g.weights.iter().zip(w) {
            assert!((2.0 * a - b).abs() < 1e-15);
        }
        for p in 1..=8 {
            let g = Gll::new(p);
            for k in 0..=(2 * p - 1) {
                let q: f64 = g
                    .nodes
                    .iter()
                    .zip(&g.weights)
                    .map(|(t, w)| w * t.powi(k as i32))
                    .sum();
                assert!((q - 1.0 / (k as f64 + 1.0)).abs() < 1e-14, "p {p} k {k}");
            }
            let m = p + 1;
            let f = |t: f64| t.powi(p as i32) - 0.5 * t;
            let df = |t: f64| p as f64 * t.powi(p as i32 - 1) - 0.5;
            let vals: Vec<f64> = g.nodes.iter().map(|&t| f(t)).collect();
            for q in 0..m {
                let d: f64 = (0..m).map(|r| g.diff[q * m + r] * vals[r]).sum();
                assert!((d - df(g.nodes[q])).abs() < 1e-12, "p {p}");
            }
            let mut l = vec![0.0; m];
            let mut dl = vec![0.0; m];
            for t in [0.0, 0.123, 0.5, 0.77, 1.0] {
                g.basis(t, &mut l);
                g.basis_derivative(t, &mut dl);
                let v: f64 = l.iter().zip(&vals).map(|(a, b)| a * b).sum();
                let dv: f64 = dl.iter().zip(&vals).map(|(a, b)| a * b).sum();
                assert!((v - f(t)).abs() < 1e-14, "p {p} t {t}");
                assert!((dv - df(t)).abs() < 1e-11, "p {p} t {t}: {dv} vs {}", df(t));
            }
        }
    }
}
