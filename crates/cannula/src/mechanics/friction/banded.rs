//! Symmetric banded matrices and their Cholesky factorisation: the Newton systems of the
//! frictional model, whose unknowns are ordered node by node so that an element couples only
//! nearby unknowns (docs/friction.md, section 4).
//!
//! A general sparse solver would first analyse the sparsity pattern on every call; these
//! systems are small (hundreds of unknowns) with a fixed, narrow band, where a band
//! factorisation costs O(n·w²) and nothing else.

/// A symmetric n × n matrix with half-bandwidth w: the lower band stored row by row,
/// `a[i * (w + 1) + (i − j)]` = A[i][j] for i − w ≤ j ≤ i.
#[derive(Debug, Clone, Default)]
pub(crate) struct Band {
    /// Order n.
    pub n: usize,
    /// Half-bandwidth w.
    pub w: usize,
    /// The lower band, row by row.
    pub a: Vec<f64>,
}

impl Band {
    /// Resets to the zero matrix of order `n` and half-bandwidth `w` (keeping the allocation).
    pub fn reset(&mut self, n: usize, w: usize) {
        self.n = n;
        self.w = w;
        self.a.clear();
        self.a.resize(n * (w + 1), 0.0);
    }

    /// Adds `v` to A[i][j] (and so to A[j][i]); |i − j| ≤ w.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        debug_assert!(
            r - c <= self.w,
            "entry ({i}, {j}) outside the band {}",
            self.w
        );
        self.a[r * (self.w + 1) + (r - c)] += v;
    }

    /// A[i][j] (0 outside the band).
    #[cfg(test)]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        if r - c > self.w {
            0.0
        } else {
            self.a[r * (self.w + 1) + (r - c)]
        }
    }

    /// y = A x.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        let w1 = self.w + 1;
        y.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..self.n {
            let row = &self.a[i * w1..(i + 1) * w1];
            y[i] += row[0] * x[i];
            for (k, &v) in row.iter().enumerate().take(self.w.min(i) + 1).skip(1) {
                let j = i - k;
                y[i] += v * x[j];
                y[j] += v * x[i];
            }
        }
    }

    /// Largest diagonal entry's magnitude.
    pub fn max_diagonal(&self) -> f64 {
        (0..self.n)
            .map(|i| self.a[i * (self.w + 1)].abs())
            .fold(0.0, f64::max)
    }

    /// Adds `v` to every diagonal entry.
    pub fn shift(&mut self, v: f64) {
        for i in 0..self.n {
            self.a[i * (self.w + 1)] += v;
        }
    }

    /// Cholesky factorisation A = L Lᵀ in place (L in the lower band); `false` if A is not
    /// (numerically) positive definite, leaving the band overwritten.
    pub fn cholesky(&mut self) -> bool {
        let w1 = self.w + 1;
        for i in 0..self.n {
            let lo = i.saturating_sub(self.w);
            for j in lo..=i {
                let mut sum = self.a[i * w1 + (i - j)];
                for k in lo.max(j.saturating_sub(self.w))..j {
                    sum -= self.a[i * w1 + (i - k)] * self.a[j * w1 + (j - k)];
                }
                if i == j {
                    if sum <= 0.0 || !sum.is_finite() {
                        return false;
                    }
                    self.a[i * w1] = sum.sqrt();
                } else {
                    self.a[i * w1 + (i - j)] = sum / self.a[j * w1];
                }
            }
        }
        true
    }

    /// Solves L Lᵀ x = b in place after [`Band::cholesky`].
    pub fn solve(&self, b: &mut [f64]) {
        let w1 = self.w + 1;
        for i in 0..self.n {
            let mut v = b[i];
            for k in 1..=self.w.min(i) {
                v -= self.a[i * w1 + k] * b[i - k];
            }
            b[i] = v / self.a[i * w1];
        }
        for i in (0..self.n).rev() {
            let mut v = b[i];
            for k in 1..=self.w.min(self.n - 1 - i) {
                v -= self.a[(i + k) * w1 + k] * b[i + k];
            }
            b[i] = v / self.a[i * w1];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    #[test]
    #[ignore]
    fn speed() {
        let (n, w) = (402, 3);
        let mut b = Band::default();
        let t = std::time::Instant::now();
        for _ in 0..10000 {
            b.reset(n, w);
            for i in 0..n {
                b.add(i, i, 4.0);
                if i > 0 {
                    b.add(i, i - 1, -1.0);
                }
            }
            assert!(b.cholesky());
        }
        eprintln!("cholesky + reset: {:?} per call", t.elapsed() / 10000);
    }

    /// Factorisation and solve against nalgebra's dense Cholesky on a random banded SPD matrix.
    #[test]
    fn solves_like_dense_cholesky() {
        let (n, w) = (23, 4);
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut dense = DMatrix::<f64>::zeros(n, n);
        let mut band = Band::default();
        band.reset(n, w);
        for i in 0..n {
            for j in i.saturating_sub(w)..=i {
                let v = if i == j { 4.0 + rnd() } else { rnd() };
                dense[(i, j)] += v;
                if i != j {
                    dense[(j, i)] += v;
                }
                band.add(i, j, v);
            }
        }
        let b: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let mut y = vec![0.0; n];
        band.mul(&b, &mut y);
        let yd = &dense * DVector::from_column_slice(&b);
        for i in 0..n {
            assert!((y[i] - yd[i]).abs() < 1e-13);
        }
        let expect = dense
            .clone()
            .cholesky()
            .unwrap()
            .solve(&DVector::from_column_slice(&b));
        let mut x = b.clone();
        assert!(band.cholesky());
        band.solve(&mut x);
        for i in 0..n {
            assert!((x[i] - expect[i]).abs() < 1e-12, "{i}");
        }
        let mut indefinite = Band::default();
        indefinite.reset(2, 1);
        indefinite.add(0, 0, 1.0);
        indefinite.add(1, 1, 1.0);
        indefinite.add(1, 0, 2.0);
        assert!(!indefinite.cholesky());
    }
}
