//! Symmetric banded matrices, their LDLᵀ factorisation and the band of their inverse: the
//! linear algebra of the penalised spline fit, whose normal equations (eq. F2 of
//! docs/tube-from-shape.md) have half-bandwidth equal to the spline's degree.
//!
//! nalgebra has no banded solver; a dense one would cost O(M³) per trial smoothing where
//! this costs O(M·w²), and generalised cross-validation needs the hat matrix's trace, which
//! the band of the inverse gives without forming the inverse (Hutchinson & de Hoog 1985).

use nalgebra::Vector3;

/// A symmetric matrix of size `n` with half-bandwidth `w`: A_ij = 0 when |i − j| > w.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Band {
    n: usize,
    w: usize,
    /// A_{i, i+d} at `i·(w + 1) + d`, d = 0..=w (zero past the matrix).
    a: Vec<f64>,
}

impl Band {
    /// The zero matrix.
    pub(super) fn zeros(n: usize, w: usize) -> Band {
        Band {
            n,
            w,
            a: vec![0.0; n * (w + 1)],
        }
    }

    /// Its size.
    #[cfg(test)]
    pub(super) fn size(&self) -> usize {
        self.n
    }

    fn index(&self, i: usize, j: usize) -> Option<usize> {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        (j - i <= self.w && j < self.n).then(|| i * (self.w + 1) + (j - i))
    }

    /// A_ij (zero outside the band).
    pub(super) fn get(&self, i: usize, j: usize) -> f64 {
        self.index(i, j).map_or(0.0, |k| self.a[k])
    }

    /// A_ij += v (and so A_ji); `i`, `j` must lie within the band.
    pub(super) fn add(&mut self, i: usize, j: usize, v: f64) {
        let k = self
            .index(i, j)
            .expect("banded matrix: entry outside the band");
        self.a[k] += v;
    }

    /// `self + factor·other` (same size and band).
    pub(super) fn plus(&self, factor: f64, other: &Band) -> Band {
        let a = self
            .a
            .iter()
            .zip(&other.a)
            .map(|(x, y)| x + factor * y)
            .collect();
        Band {
            n: self.n,
            w: self.w,
            a,
        }
    }

    /// The trace Σ A_ii.
    pub(super) fn trace(&self) -> f64 {
        (0..self.n).map(|i| self.a[i * (self.w + 1)]).sum()
    }

    /// tr(self · other) = Σ_ij A_ij B_ji, for two matrices of the same band.
    pub(super) fn trace_of_product(&self, other: &Band) -> f64 {
        let mut sum = 0.0;
        for i in 0..self.n {
            for d in 0..=self.w {
                let k = i * (self.w + 1) + d;
                let both = self.a[k] * other.a[k];
                sum += if d == 0 { both } else { 2.0 * both };
            }
        }
        sum
    }

    /// The LDLᵀ factorisation A = L D Lᵀ (L unit lower triangular with the same band), or
    /// `None` when A is not positive definite (a pivot D_j ≤ 0 or not finite).
    pub(super) fn ldl(&self) -> Option<BandLdl> {
        let (n, w) = (self.n, self.w);
        let mut f = BandLdl {
            n,
            w,
            l: vec![0.0; n * (w + 1)],
            d: vec![0.0; n],
        };
        for j in 0..n {
            let lo = j.saturating_sub(w);
            let dj = self.get(j, j) - (lo..j).map(|k| f.l(j, k).powi(2) * f.d[k]).sum::<f64>();
            if !(dj > 0.0 && dj.is_finite()) {
                return None;
            }
            f.d[j] = dj;
            for i in j + 1..n.min(j + w + 1) {
                let lo = i.saturating_sub(w);
                let s: f64 = (lo..j).map(|k| f.l(i, k) * f.l(j, k) * f.d[k]).sum();
                f.l[j * (w + 1) + (i - j)] = (self.get(i, j) - s) / dj;
            }
        }
        Some(f)
    }
}

/// A = L D Lᵀ of a banded symmetric positive definite matrix.
#[derive(Debug, Clone)]
pub(super) struct BandLdl {
    n: usize,
    w: usize,
    /// L_{j+d, j} at `j·(w + 1) + d`, d = 1..=w.
    l: Vec<f64>,
    d: Vec<f64>,
}

impl BandLdl {
    /// L_ij for i > j (zero outside the band), or 1 on the diagonal.
    fn l(&self, i: usize, j: usize) -> f64 {
        match i.checked_sub(j) {
            Some(0) => 1.0,
            Some(d) if d <= self.w => self.l[j * (self.w + 1) + d],
            _ => 0.0,
        }
    }

    /// Solves A x = b for vector right-hand sides, in place.
    pub(super) fn solve(&self, b: &mut [Vector3<f64>]) {
        let (n, w) = (self.n, self.w);
        for i in 0..n {
            let lo = i.saturating_sub(w);
            let s: Vector3<f64> = (lo..i).map(|k| b[k] * self.l(i, k)).sum();
            b[i] -= s;
        }
        for (x, d) in b.iter_mut().zip(&self.d) {
            *x /= *d;
        }
        for i in (0..n).rev() {
            let hi = n.min(i + w + 1);
            let s: Vector3<f64> = (i + 1..hi).map(|k| b[k] * self.l(k, i)).sum();
            b[i] -= s;
        }
    }

    /// The entries of Σ = A⁻¹ within the band, by the recursion
    /// Σ_ij = δ_ij / D_i − Σ_{k = i+1}^{i+w} L_ki Σ_kj (j ≥ i), run from the last row up:
    /// every Σ_kj it needs lies within the band and is already known.
    pub(super) fn inverse_band(&self) -> Band {
        let (n, w) = (self.n, self.w);
        let mut s = Band::zeros(n, w);
        for i in (0..n).rev() {
            let hi = n.min(i + w + 1);
            for j in (i..hi).rev() {
                let sum: f64 = (i + 1..hi).map(|k| self.l(k, i) * s.get(k, j)).sum();
                let diag = if i == j { 1.0 / self.d[i] } else { 0.0 };
                let k = i * (w + 1) + (j - i);
                s.a[k] = diag - sum;
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// A banded SPD matrix: a diagonally dominant band of pseudo-random entries.
    fn sample(n: usize, w: usize) -> Band {
        let mut b = Band::zeros(n, w);
        let mut x = 0.37_f64;
        for i in 0..n {
            for j in i..n.min(i + w + 1) {
                x = (x * 3.7 + 0.13).fract();
                let v = if i == j {
                    2.0 * w as f64 + 1.0 + x
                } else {
                    x - 0.5
                };
                b.add(i, j, v);
            }
        }
        b
    }

    fn dense(b: &Band) -> DMatrix<f64> {
        DMatrix::from_fn(b.size(), b.size(), |i, j| b.get(i, j))
    }

    #[test]
    fn solve_and_inverse_band_match_dense_algebra() {
        for (n, w) in [(1, 5), (4, 5), (12, 5), (30, 2), (9, 1)] {
            let a = sample(n, w);
            let f = a.ldl().expect("positive definite");
            let rhs: Vec<Vector3<f64>> = (0..n)
                .map(|i| Vector3::new(i as f64, 1.0 - i as f64 * 0.3, (i * i) as f64))
                .collect();
            let mut x = rhs.clone();
            f.solve(&mut x);
            let ad = dense(&a);
            for c in 0..3 {
                let xc = nalgebra::DVector::from_iterator(n, x.iter().map(|v| v[c]));
                let bc = nalgebra::DVector::from_iterator(n, rhs.iter().map(|v| v[c]));
                assert!((&ad * xc - bc).norm() < 1e-12 * (1.0 + n as f64));
            }
            let inv = ad.clone().try_inverse().unwrap();
            let band = f.inverse_band();
            for i in 0..n {
                for j in i..n.min(i + w + 1) {
                    let d = (band.get(i, j) - inv[(i, j)]).abs();
                    assert!(d < 1e-13, "n {n} w {w} ({i}, {j}): {d:e}");
                }
            }
            // tr(A⁻¹ A) = n from the band alone.
            assert!((band.trace_of_product(&a) - n as f64).abs() < 1e-12 * n as f64);
        }
    }

    #[test]
    fn an_indefinite_matrix_has_no_factorisation() {
        let mut b = Band::zeros(3, 1);
        b.add(0, 0, 1.0);
        b.add(0, 1, 2.0);
        b.add(1, 1, 1.0);
        b.add(2, 2, 1.0);
        assert!(b.ldl().is_none());
        assert!(Band::zeros(2, 1).ldl().is_none());
    }
}
