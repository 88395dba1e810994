//! Symmetric positive-definite banded matrices: Cholesky factorisation, solves and
//! the central band of the inverse, all O(n·b²) for bandwidth `b`.
//!
//! The smoothing spline (pentadiagonal, b = 2) and the vertical profile's normal
//! equations use it. The band of the inverse is what generalised cross-validation
//! needs for the trace of the influence matrix (Hutchinson & de Hoog 1985): it comes
//! from the factor by the backward recursion of Takahashi et al. (1973).

/// A symmetric banded matrix stored by its lower band: `band[i·(b+1) + k] = A[i][i−k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BandedSym {
    n: usize,
    bw: usize,
    band: Vec<f64>,
}

impl BandedSym {
    /// A zero `n × n` matrix with bandwidth `bw` (number of sub-diagonals).
    pub fn zeros(n: usize, bw: usize) -> Self {
        BandedSym { n, bw, band: vec![0.0; n * (bw + 1)] }
    }

    /// Entry `A[i][j]`; zero outside the band.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.bw {
            0.0
        } else {
            self.band[i * (self.bw + 1) + (i - j)]
        }
    }

    /// Adds `v` to `A[i][j]` (and so to `A[j][i]`); `|i − j|` must be within the band.
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        debug_assert!(i - j <= self.bw, "entry outside the band");
        self.band[i * (self.bw + 1) + (i - j)] += v;
    }

    /// Cholesky factor `L` (same band layout, `A = L·Lᵀ`); `None` when the matrix is
    /// not (numerically) positive definite.
    pub fn cholesky(&self) -> Option<BandedCholesky> {
        let (n, b) = (self.n, self.bw);
        let w = b + 1;
        let mut l = self.band.clone();
        for i in 0..n {
            let j0 = i.saturating_sub(b);
            for j in j0..=i {
                // L[i][j] = (A[i][j] − Σ_k L[i][k]·L[j][k]) / L[j][j]
                let mut sum = l[i * w + (i - j)];
                let k0 = j0.max(j.saturating_sub(b));
                for k in k0..j {
                    sum -= l[i * w + (i - k)] * l[j * w + (j - k)];
                }
                if i == j {
                    if sum <= 0.0 || !sum.is_finite() {
                        return None;
                    }
                    l[i * w] = sum.sqrt();
                } else {
                    l[i * w + (i - j)] = sum / l[j * w];
                }
            }
        }
        Some(BandedCholesky { n, bw: b, l })
    }
}

/// The Cholesky factor of a [`BandedSym`].
#[derive(Debug, Clone)]
pub struct BandedCholesky {
    n: usize,
    bw: usize,
    l: Vec<f64>,
}

impl BandedCholesky {
    fn at(&self, i: usize, j: usize) -> f64 {
        self.l[i * (self.bw + 1) + (i - j)]
    }

    /// Solves `A·x = rhs` in place.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        let (n, b) = (self.n, self.bw);
        for i in 0..n {
            let mut s = x[i];
            for k in i.saturating_sub(b)..i {
                s -= self.at(i, k) * x[k];
            }
            x[i] = s / self.at(i, i);
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for k in i + 1..(i + b + 1).min(n) {
                s -= self.at(k, i) * x[k];
            }
            x[i] = s / self.at(i, i);
        }
    }

    /// The entries of `A⁻¹` within the band (same layout as [`BandedSym`]), by the
    /// Takahashi recursion on `Z = L⁻ᵀ·L⁻¹`, run backwards from the last row.
    pub fn inverse_band(&self) -> BandedSym {
        let (n, b) = (self.n, self.bw);
        let w = b + 1;
        let mut z = BandedSym::zeros(n, b);
        // With A = L Lᵀ: Z = L⁻ᵀ L⁻¹, and for j ≥ i:
        // Z[i][j] = (δ_ij / L_ii − Σ_{k=i+1}^{i+b} L[k][i]·Z[k][j]) / L_ii.
        for i in (0..n).rev() {
            let lii = self.at(i, i);
            let kmax = (i + b).min(n - 1);
            for j in (i..=kmax).rev() {
                let mut s = if i == j { 1.0 / lii } else { 0.0 };
                for k in i + 1..=kmax {
                    s -= self.at(k, i) * z.get(k, j);
                }
                z.band[j * w + (j - i)] = s / lii;
            }
        }
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_spd(n: usize, b: usize, seed: u64) -> BandedSym {
        let mut a = BandedSym::zeros(n, b);
        let mut x = seed as f64 + 0.5;
        let mut next = || {
            x = (x * 7919.0 + 0.37).fract();
            x - 0.5
        };
        for i in 0..n {
            for j in i.saturating_sub(b)..i {
                a.add(i, j, next());
            }
            a.add(i, i, 2.0 * b as f64 + 1.0 + next().abs());
        }
        a
    }

    #[test]
    fn solve_matches_product() {
        let a = random_spd(50, 3, 3);
        let x_true: Vec<f64> = (0..50).map(|i| (i as f64 * 0.3).sin()).collect();
        let mut rhs = vec![0.0; 50];
        for i in 0..50 {
            for j in 0..50 {
                rhs[i] += a.get(i, j) * x_true[j];
            }
        }
        a.cholesky().unwrap().solve_in_place(&mut rhs);
        for i in 0..50 {
            assert!((rhs[i] - x_true[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn inverse_band_matches_dense_inverse() {
        let n = 30;
        let a = random_spd(n, 2, 5);
        let dense = nalgebra::DMatrix::from_fn(n, n, |i, j| a.get(i, j));
        let inv = dense.try_inverse().unwrap();
        let z = a.cholesky().unwrap().inverse_band();
        for i in 0..n {
            for j in i.saturating_sub(2)..=i {
                assert!((z.get(i, j) - inv[(i, j)]).abs() < 1e-13, "({i},{j})");
            }
        }
    }

    #[test]
    fn not_positive_definite_is_refused() {
        let mut a = BandedSym::zeros(3, 1);
        a.add(0, 0, 1.0);
        a.add(1, 0, 2.0);
        a.add(1, 1, 1.0);
        a.add(2, 2, 1.0);
        assert!(a.cholesky().is_none());
    }
}
