//! The Kalman filter steps (thesis eq. 6.43–6.47) and the Rauch–Tung–Striebel backward
//! pass (Rauch, Tung & Striebel 1965), for small fixed-size states.

use nalgebra::{SMatrix, SVector};

/// Cholesky factorisation `A = L·Lᵀ` of a small symmetric positive-definite matrix and
/// solves with it. The operations and their order are those of nalgebra 0.35's
/// `Cholesky::new` and `Cholesky::solve` (column `axpy` updates, then the forward and the
/// transposed substitution with sequential dot products), so the results are the same
/// to the bit; but the loops run over the fixed-size column-major array, where nalgebra
/// walks dynamically sized column views — that overhead was a third of the
/// georeferencing of a 60-minute drive (three ABS + accelerometer passes and the GNSS
/// fusion, each factorising and solving at every epoch of the RTS pass).
#[derive(Debug, Clone, Copy)]
pub struct Cholesky<const N: usize> {
    /// `L` in the lower triangle and on the diagonal; the strict upper triangle is `A`'s.
    l: SMatrix<f64, N, N>,
}

impl<const N: usize> Cholesky<N> {
    /// Factorises `a` (only its lower triangle is read); `None` when a pivot is zero,
    /// negative or NaN (`a` not positive definite).
    #[inline]
    pub fn new(a: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut l = *a;
        let m = l.as_mut_slice();
        for j in 0..N {
            for k in 0..j {
                let factor = -m[j + k * N];
                for r in j..N {
                    m[r + j * N] += factor * m[r + k * N];
                }
            }
            let diag = m[j + j * N];
            // nalgebra's test: a zero pivot, or one without a real square root (< 0, NaN).
            if diag == 0.0 || diag.is_nan() || diag < 0.0 {
                return None;
            }
            let d = diag.sqrt();
            m[j + j * N] = d;
            for r in j + 1..N {
                m[r + j * N] /= d;
            }
        }
        Some(Cholesky { l })
    }

    /// The solution `X` of `A·X = B`.
    #[inline]
    pub fn solve<const M: usize>(&self, b: &SMatrix<f64, N, M>) -> SMatrix<f64, N, M> {
        let l = self.l.as_slice();
        let mut x = *b;
        let cols = x.as_mut_slice();
        // Column by column the order is nalgebra's; the columns are interleaved (row `i`
        // of every column before row `i + 1`) so that their independent divisions overlap.
        // L·Y = B.
        for i in 0..N {
            let d = l[i + i * N];
            for c in 0..M {
                let col = &mut cols[c * N..(c + 1) * N];
                let coeff = col[i] / d;
                col[i] = coeff;
                for r in i + 1..N {
                    col[r] += -coeff * l[r + i * N];
                }
            }
        }
        // Lᵀ·X = Y.
        for i in (0..N).rev() {
            let d = l[i + i * N];
            for c in 0..M {
                let col = &mut cols[c * N..(c + 1) * N];
                let mut dot = 0.0;
                for r in i + 1..N {
                    dot += l[r + i * N] * col[r];
                }
                col[i] = (col[i] - dot) / d;
            }
        }
        x
    }
}

/// What the forward pass keeps of one epoch for the backward pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step<const N: usize> {
    /// Transition (or its Jacobian) from the previous epoch to this one.
    pub f: SMatrix<f64, N, N>,
    /// Predicted state at this epoch.
    pub x_pred: SVector<f64, N>,
    /// Predicted covariance.
    pub p_pred: SMatrix<f64, N, N>,
    /// Filtered (updated) state.
    pub x_filt: SVector<f64, N>,
    /// Filtered covariance.
    pub p_filt: SMatrix<f64, N, N>,
}

/// Outcome of one measurement update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Update {
    /// Normalised innovation squared `νᵀ S⁻¹ ν`.
    pub nis: f64,
    /// Whether the update was applied.
    pub applied: bool,
}

/// Kalman update with `M` measurements (eq. 6.45–6.47; the covariance `P − K·H·P`
/// written as `P − K·(H·P)` and symmetrised); skipped when `nis` exceeds `gate` (innovation
/// gating) or when the innovation covariance is singular.
pub fn update<const N: usize, const M: usize>(
    x: &mut SVector<f64, N>,
    p: &mut SMatrix<f64, N, N>,
    innovation: SVector<f64, M>,
    h: &SMatrix<f64, M, N>,
    r: &SMatrix<f64, M, M>,
    gate: f64,
) -> Update {
    // (H·P)·Hᵀ is what `h * *p * h.transpose()` evaluates; H·P is needed again for K.
    let hp = h * *p;
    let s = hp * h.transpose() + r;
    let Some(s_chol) = Cholesky::new(&s) else { return Update { nis: f64::INFINITY, applied: false } };
    let s_inv_nu = s_chol.solve(&innovation);
    let nis = innovation.dot(&s_inv_nu);
    if nis.is_nan() || nis > gate {
        return Update { nis, applied: false };
    }
    // K = P Hᵀ S⁻¹ = (S⁻¹ H P)ᵀ.
    let k = s_chol.solve(&hp).transpose();
    *x += k * innovation;
    let updated = *p - k * hp;
    *p = (updated + updated.transpose()) * 0.5;
    Update { nis, applied: true }
}

/// Rauch–Tung–Striebel smoothing of a forward pass: returns the smoothed state and
/// covariance of every step. `steps[0].f` is not used.
pub fn rts<const N: usize>(steps: &[Step<N>]) -> Vec<(SVector<f64, N>, SMatrix<f64, N, N>)> {
    let mut out = Vec::new();
    rts_into(steps, &mut out);
    out
}

/// [`rts`] into `out` (cleared first), so that repeated passes over a long drive reuse
/// one allocation.
pub fn rts_into<const N: usize>(steps: &[Step<N>], out: &mut Vec<(SVector<f64, N>, SMatrix<f64, N, N>)>) {
    out.clear();
    out.resize(steps.len(), (SVector::<f64, N>::zeros(), SMatrix::<f64, N, N>::zeros()));
    rts_each(steps, |k, xs, ps| out[k] = (*xs, *ps));
}

/// [`rts`] without storing the smoothed states: `visit(k, x_s, P_s)` gets step `k`'s
/// smoothed state and covariance, from the last step to the first. A caller that keeps
/// only what it needs saves the `N + N²` values per epoch of [`rts`]'s result (16 MB
/// for the GNSS fusion of a 60-minute drive, whose fresh pages cost as much as the
/// arithmetic).
pub fn rts_each<const N: usize>(
    steps: &[Step<N>],
    visit: impl FnMut(usize, &SVector<f64, N>, &SMatrix<f64, N, N>),
) {
    rts_each_by(steps.len(), |k| steps[k], visit);
}

/// [`rts_each`] over `n` steps that `step(k)` returns (called once per step, from the
/// last to the first), for a forward pass stored more compactly than in [`Step`]s.
pub fn rts_each_by<const N: usize>(
    n: usize,
    mut step: impl FnMut(usize) -> Step<N>,
    mut visit: impl FnMut(usize, &SVector<f64, N>, &SMatrix<f64, N, N>),
) {
    if n == 0 {
        return;
    }
    let mut next = step(n - 1);
    let (mut xs_next, mut ps_next) = (next.x_filt, next.p_filt);
    visit(n - 1, &xs_next, &ps_next);
    for k in (0..n - 1).rev() {
        let cur = step(k);
        // Cᵀ = P_pred⁻¹ F P_filt; without a Cholesky factor the step keeps its filtered value.
        let fp = next.f * cur.p_filt;
        (xs_next, ps_next) = match Cholesky::new(&next.p_pred) {
            Some(ch) => {
                let ct = ch.solve(&fp);
                let c = ct.transpose();
                let xs = cur.x_filt + c * (xs_next - next.x_pred);
                let ps = cur.p_filt + c * (ps_next - next.p_pred) * ct;
                (xs, 0.5 * (ps + ps.transpose()))
            }
            None => (cur.x_filt, cur.p_filt),
        };
        visit(k, &xs_next, &ps_next);
        next = cur;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix1, Matrix2, Vector1, Vector2};
    use rand::{Rng, SeedableRng};

    /// Bit patterns, so that the comparisons below are exact (and NaN-safe).
    fn bits<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<u64> {
        m.iter().map(|v| v.to_bits()).collect()
    }

    fn check_cholesky_like_nalgebra<const N: usize>(rng: &mut rand_chacha::ChaCha8Rng) {
        for _ in 0..200 {
            // A covariance-like SPD matrix with entries over many magnitudes, made
            // asymmetric in its upper triangle (as F·P·Fᵀ + Q is, by rounding).
            let g = SMatrix::<f64, N, N>::from_fn(|_, _| {
                rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-4..3))
            });
            let mut a = g * g.transpose() + SMatrix::<f64, N, N>::identity() * 1e-9;
            a[(0, N - 1)] += 1e-3;
            let b = SMatrix::<f64, N, 3>::from_fn(|_, _| rng.random_range(-5.0..5.0));
            let ours = Cholesky::new(&a).expect("positive definite");
            let theirs = a.cholesky().expect("positive definite");
            assert_eq!(bits(&ours.solve(&b)), bits(&theirs.solve(&b)), "{a}");
        }
        let mut singular = SMatrix::<f64, N, N>::identity();
        singular[(N - 1, N - 1)] = 0.0;
        assert!(Cholesky::new(&singular).is_none() && singular.cholesky().is_none());
        singular[(N - 1, N - 1)] = -1.0;
        assert!(Cholesky::new(&singular).is_none());
        singular[(N - 1, N - 1)] = f64::NAN;
        assert!(Cholesky::new(&singular).is_none());
    }

    #[test]
    fn cholesky_solves_are_nalgebras_to_the_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        check_cholesky_like_nalgebra::<1>(&mut rng);
        check_cholesky_like_nalgebra::<2>(&mut rng);
        check_cholesky_like_nalgebra::<3>(&mut rng);
        check_cholesky_like_nalgebra::<5>(&mut rng);
        check_cholesky_like_nalgebra::<7>(&mut rng);
    }

    #[test]
    fn smoother_of_a_random_constant_is_the_mean() {
        // x constant, measured 4 times: every smoothed value is the mean with σ²/4.
        let z = [1.0, 3.0, 2.0, 6.0];
        let mut x = Vector1::new(0.0);
        let mut p = Matrix1::new(1e9);
        let mut steps = Vec::new();
        for zi in z {
            let (xp, pp) = (x, p);
            let nu = Vector1::new(zi - x[0]);
            let u = update(&mut x, &mut p, nu, &Matrix1::new(1.0), &Matrix1::new(1.0), 1e12);
            assert!(u.applied);
            steps.push(Step { f: Matrix1::new(1.0), x_pred: xp, p_pred: pp, x_filt: x, p_filt: p });
        }
        let s = rts(&steps);
        for (xs, ps) in &s {
            assert!((xs[0] - 3.0).abs() < 1e-6 && (ps[(0, 0)] - 0.25).abs() < 1e-6, "{xs} {ps}");
        }
    }

    #[test]
    fn gate_rejects_outliers() {
        let mut x = Vector2::new(0.0, 0.0);
        let mut p = Matrix2::identity();
        let u =
            update(&mut x, &mut p, Vector2::new(10.0, 0.0), &Matrix2::identity(), &Matrix2::identity(), 13.8);
        assert!(!u.applied && (u.nis - 50.0).abs() < 1e-9);
        assert_eq!(x, Vector2::zeros());
    }
}
