//! The cubic smoothing spline (Reinsch 1967; Green & Silverman 1994, §2.3): the
//! minimiser of `Σ wᵢ·(yᵢ − g(tᵢ))² + λ·∫g″²` — natural ends, O(n) per λ through
//! the pentadiagonal system `(R + λ·QᵀW⁻¹Q)·γ = Qᵀy`, `g = y − λ·W⁻¹Q·γ`.
//!
//! The smoothing comes either from the measurement σ (weights `1/σ²`, λ minimising the
//! unbiased risk estimate `RSS_w + 2·tr A`, Craven & Wahba 1979) or, with σ unknown,
//! from generalised cross-validation `n·RSS_w / tr(I − A)²`. Both need the trace of
//! the influence matrix `A`, which is `n − λ·Σ (B⁻¹)ⱼₖ (QᵀW⁻¹Q)ₖⱼ` with `B` the
//! pentadiagonal matrix above: only the central band of `B⁻¹` enters, which the banded
//! Cholesky gives in O(n) (Hutchinson & de Hoog 1985).

use super::Spline;

/// How the smoothing parameter is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SmoothingChoice {
    /// A given λ (units: weight·m³).
    Lambda(f64),
    /// Measurement σ known (the weights are `1/σ²`): minimise the unbiased risk.
    KnownSigma,
    /// σ unknown: minimise the generalised cross-validation score.
    Gcv,
}

/// A fitted smoothing spline (one per coordinate) and how it was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// The splines, one per input series, sharing knots and λ.
    pub splines: Vec<Spline>,
    /// The smoothing parameter used.
    pub lambda: f64,
    /// Trace of the influence matrix (equivalent degrees of freedom per series).
    pub dof: f64,
    /// Equivalent kernel half-width `(λ·Δ/w̄)^{1/4}`, m (Silverman 1984): the scale
    /// below which the spline does not follow the data.
    pub bandwidth_m: f64,
    /// Weighted residual sum of squares, all series together.
    pub rss_weighted: f64,
}

/// Smooths one series `y(t)`; see [`smooth_pair`].
#[cfg(test)] // the pipeline no longer calls it; the tests check against it
pub fn smooth(t: &[f64], y: &[f64], weights: Option<&[f64]>, choice: SmoothingChoice) -> Smoothed {
    smooth_pair(t, &[y], weights, choice)
}

/// Smooths several series over the same knots with one λ (for `E(s)` and `N(s)`).
/// `weights` are `1/σ²` per knot (all 1 when `None`); `t` strictly increasing, n ≥ 3.
pub fn smooth_pair(t: &[f64], ys: &[&[f64]], weights: Option<&[f64]>, choice: SmoothingChoice) -> Smoothed {
    smooth_scored(t, ys, weights, choice, None)
}

/// Like [`smooth_pair`], but λ is scored on the knots more than
/// `max(margin, 8·h(λ))` away from both ends only (`h(λ)` the kernel width, at most
/// the outer quarters are dropped). A natural spline forces `g″ = 0` at its ends; a
/// drive that starts or ends inside a curve has `E″, N″ ≈ κ ≠ 0` there, and that end
/// bias (decaying like `exp(−x/(√2·h))`) would otherwise dominate the criterion and
/// drive it to far too little smoothing. The ends stay biased within a few kernel
/// widths; the position fit does not use the spline.
pub fn smooth_pair_interior(
    t: &[f64],
    ys: &[&[f64]],
    weights: Option<&[f64]>,
    choice: SmoothingChoice,
    margin: f64,
) -> Smoothed {
    smooth_scored(t, ys, weights, choice, Some(margin))
}

/// Golden-section steps after the coarse grid: they narrow the kernel width to about
/// ±3 % (the bracket of two grid steps of ~0.6 in ln h shrinks by 0.618 per step),
/// where the score is flat to well below its sampling noise.
const GOLDEN_STEPS: usize = 6;

/// The smoother, scoring λ by the residuals and influence of the knots in `scored`.
fn smooth_scored(
    t: &[f64],
    ys: &[&[f64]],
    weights: Option<&[f64]>,
    choice: SmoothingChoice,
    margin: Option<f64>,
) -> Smoothed {
    let n = t.len();
    assert!(n >= 3, "a smoothing spline needs three points");
    let w: Vec<f64> = weights.map(|w| w.to_vec()).unwrap_or_else(|| vec![1.0; n]);
    let mean_w = w.iter().sum::<f64>() / n as f64;
    let mean_h = (t[n - 1] - t[0]) / (n - 1) as f64;
    let lambda_for = |h_eq: f64| h_eq.powi(4) * mean_w / mean_h;
    let scored_range = |lambda: f64| match margin {
        None => 0..n,
        Some(m) => {
            let m = m.max(8.0 * (lambda * mean_h / mean_w).powf(0.25));
            let lo = t.partition_point(|&x| x < t[0] + m).min(n / 4);
            let hi = t.partition_point(|&x| x <= t[n - 1] - m).max(n - n / 4);
            lo..hi
        }
    };
    let system = System::new(t, &w);
    let score_fit = |lambda: f64, keep: bool| -> (f64, Fit) {
        let scored = scored_range(lambda);
        let n_scored = scored.len() as f64;
        let fit = system.fit(ys, &w, lambda, scored, keep);
        let k = ys.len() as f64;
        // Both per scored knot, so that scores over different interiors compare.
        let s = match choice {
            SmoothingChoice::Gcv => n_scored * fit.rss / (k * (n_scored - fit.trace).powi(2)),
            _ => (fit.rss + 2.0 * k * fit.trace) / n_scored,
        };
        let s = if s.is_finite() { s } else { f64::INFINITY };
        (s, fit)
    };
    let score = |lambda: f64| score_fit(lambda, false);
    let lambda = match choice {
        SmoothingChoice::Lambda(l) => l,
        _ => {
            // Coarse log grid over the kernel width, then golden-section refinement.
            let total = t[n - 1] - t[0];
            let (lo, hi) = ((0.3 * mean_h).ln(), (total / 4.0).min(2000.0).max(mean_h).ln());
            let steps = 10;
            let grid: Vec<f64> = (0..=steps).map(|k| lo + (hi - lo) * k as f64 / steps as f64).collect();
            let scores: Vec<f64> = grid.iter().map(|&g| score(lambda_for(g.exp())).0).collect();
            if crate::debug::enabled() {
                for (g, sc) in grid.iter().zip(&scores) {
                    log::debug!(target: crate::debug::DECISIONS, "h {:.2} score {sc:.6e}", g.exp());
                }
            }
            let best = (0..grid.len()).min_by(|&a, &b| scores[a].total_cmp(&scores[b])).unwrap_or(0);
            let (mut a, mut b) = (grid[best.saturating_sub(1)], grid[(best + 1).min(steps)]);
            let phi = 0.5 * (5f64.sqrt() - 1.0);
            let mut c = b - phi * (b - a);
            let mut d = a + phi * (b - a);
            let (mut fc, mut fd) = (score(lambda_for(c.exp())).0, score(lambda_for(d.exp())).0);
            for _ in 0..GOLDEN_STEPS {
                if fc < fd {
                    b = d;
                    d = c;
                    fd = fc;
                    c = b - phi * (b - a);
                    fc = score(lambda_for(c.exp())).0;
                } else {
                    a = c;
                    c = d;
                    fc = fd;
                    d = a + phi * (b - a);
                    fd = score(lambda_for(d.exp())).0;
                }
            }
            lambda_for((0.5 * (a + b)).exp())
        }
    };
    let (mut lambda, mut fit) = (lambda, score_fit(lambda, true).1);
    while fit.values.is_empty() && lambda > 1e-12 {
        lambda *= 0.1;
        fit = score_fit(lambda, true).1;
    }
    log::debug!(target: crate::debug::DECISIONS, "chosen λ {lambda:.6e} h {:.4} m", (lambda * mean_h / mean_w).powf(0.25));
    let splines = fit.values.iter().zip(&fit.gammas).map(|(g, gamma)| hermite(t, g, gamma)).collect();
    Smoothed {
        splines,
        lambda,
        dof: fit.trace,
        bandwidth_m: (lambda * mean_h / mean_w).powf(0.25),
        rss_weighted: fit.rss,
    }
}

struct Fit {
    values: Vec<Vec<f64>>,
    gammas: Vec<Vec<f64>>,
    /// Σ Aᵢᵢ over the scored knots.
    trace: f64,
    rss: f64,
}

/// The λ-independent parts of the Reinsch system `(R + λ·QᵀW⁻¹Q)·γ = Qᵀy` for one
/// set of knots and weights, by bands (index `a` = interior knot `a + 1`): the
/// search over λ then costs one pentadiagonal factorisation and solve per candidate.
struct System {
    /// Column `a` of `Q` has the entries `q[k][a]` at rows `a + k`, k = 0, 1, 2.
    q: [Vec<f64>; 3],
    /// `R`: diagonal and first sub-diagonal.
    r: [Vec<f64>; 2],
    /// `QᵀW⁻¹Q`: diagonal, first and second sub-diagonals.
    qwq: [Vec<f64>; 3],
}

impl System {
    fn new(t: &[f64], w: &[f64]) -> Self {
        let m = t.len() - 2;
        let h: Vec<f64> = t.windows(2).map(|p| p[1] - p[0]).collect();
        let mut q = [vec![0.0; m], vec![0.0; m], vec![0.0; m]];
        for a in 0..m {
            q[0][a] = 1.0 / h[a];
            q[1][a] = -1.0 / h[a] - 1.0 / h[a + 1];
            q[2][a] = 1.0 / h[a + 1];
        }
        let mut r = [vec![0.0; m], vec![0.0; m]];
        let mut qwq = [vec![0.0; m], vec![0.0; m], vec![0.0; m]];
        for a in 0..m {
            r[0][a] = (h[a] + h[a + 1]) / 3.0;
            if a > 0 {
                r[1][a] = h[a] / 6.0;
            }
            // Σ_rows Q[row][a]·Q[row][b]/w_row over the rows columns a and b share.
            qwq[0][a] =
                q[0][a] * q[0][a] / w[a] + q[1][a] * q[1][a] / w[a + 1] + q[2][a] * q[2][a] / w[a + 2];
            if a >= 1 {
                qwq[1][a] = q[0][a] * q[1][a - 1] / w[a] + q[1][a] * q[2][a - 1] / w[a + 1];
            }
            if a >= 2 {
                qwq[2][a] = q[0][a] * q[2][a - 2] / w[a];
            }
        }
        System { q, r, qwq }
    }

    /// The Reinsch solve for one λ; the spline values and second derivatives only
    /// when `keep`. Bands are stored with two leading zeros (index `a + 2` for column
    /// `a`), so that the recursions need no boundary tests.
    fn fit(&self, ys: &[&[f64]], w: &[f64], lambda: f64, scored: std::ops::Range<usize>, keep: bool) -> Fit {
        const P: usize = 2;
        let n = w.len();
        let m = n - 2;
        let q = &self.q;
        // Pentadiagonal Cholesky B = L·Lᵀ by bands: l0 diagonal (kept as 1/l0), l1, l2.
        let mut inv0 = vec![0.0; m + P];
        let mut l1 = vec![0.0; m + P];
        let mut l2 = vec![0.0; m + P];
        for i in 0..m {
            let k = i + P;
            let v2 = lambda * self.qwq[2][i] * inv0[k - 2];
            let v1 = (self.r[1][i] + lambda * self.qwq[1][i] - v2 * l1[k - 1]) * inv0[k - 1];
            let d = self.r[0][i] + lambda * self.qwq[0][i] - v2 * v2 - v1 * v1;
            // Positive definite in exact arithmetic; at extreme λ rounding can break
            // that, and such a λ is simply not a candidate.
            if d <= 0.0 || !d.is_finite() {
                return Fit { values: vec![], gammas: vec![], trace: f64::NAN, rss: f64::INFINITY };
            }
            (l2[k], l1[k], inv0[k]) = (v2, v1, 1.0 / d.sqrt());
        }
        let mut trace = 0.0;
        if !scored.is_empty() {
            // Central band of B⁻¹ (Takahashi recursion, see [`crate::banded`]), two
            // trailing zeros: z0 = Z[a][a], z1 = Z[a][a−1], z2 = Z[a][a−2] at index a.
            let (mut z0, mut z1, mut z2) = (vec![0.0; m + P], vec![0.0; m + P], vec![0.0; m + P]);
            for a in (0..m).rev() {
                let il = inv0[a + P];
                let l2n = if a + 2 < m { l2[a + 2 + P] } else { 0.0 };
                let l1n = if a + 1 < m { l1[a + 1 + P] } else { 0.0 };
                let v2 = -(l1n * z1[a + 2] + l2n * z0[a + 2]) * il;
                let v1 = -(l1n * z0[a + 1] + l2n * z1[a + 2]) * il;
                z2[a + 2] = v2;
                z1[a + 1] = v1;
                z0[a] = (il - l1n * v1 - l2n * v2) * il;
            }
            // Aᵢᵢ = 1 − (λ/wᵢ)·Σₐ,ᵦ Q[i][a]·Z[a][b]·Q[i][b] over the columns
            // a ∈ {i−2, i−1, i} touching row i.
            let col = |k: usize, a: isize| if a >= 0 && (a as usize) < m { q[k][a as usize] } else { 0.0 };
            let zz = |v: &[f64], a: isize| if a >= 0 && (a as usize) < m + P { v[a as usize] } else { 0.0 };
            for i in scored.clone() {
                let ii = i as isize;
                let (c0, c1, c2) = (col(2, ii - 2), col(1, ii - 1), col(0, ii));
                let s = c0 * c0 * zz(&z0, ii - 2)
                    + c1 * c1 * zz(&z0, ii - 1)
                    + c2 * c2 * zz(&z0, ii)
                    + 2.0 * (c0 * c1 * zz(&z1, ii - 1) + c1 * c2 * zz(&z1, ii) + c0 * c2 * zz(&z2, ii));
                trace += 1.0 - lambda * s / w[i];
            }
        }
        let mut values = Vec::with_capacity(ys.len());
        let mut gammas = Vec::with_capacity(ys.len());
        let mut rss = 0.0;
        let mut gamma = vec![0.0; m + 2 * P];
        let mut g = vec![0.0; n];
        for y in ys {
            // Qᵀy, then forward and backward substitution with L.
            for i in 0..m {
                let k = i + P;
                let rhs = q[0][i] * y[i] + q[1][i] * y[i + 1] + q[2][i] * y[i + 2];
                gamma[k] = (rhs - l2[k] * gamma[k - 2] - l1[k] * gamma[k - 1]) * inv0[k];
            }
            for i in (0..m).rev() {
                let k = i + P;
                let (b1, b2) =
                    (if i + 1 < m { l1[k + 1] } else { 0.0 }, if i + 2 < m { l2[k + 2] } else { 0.0 });
                gamma[k] = (gamma[k] - b1 * gamma[k + 1] - b2 * gamma[k + 2]) * inv0[k];
            }
            // g = y − λ·W⁻¹·Q·γ, row by row (row r meets columns r−2, r−1, r).
            let gm = &gamma[P..P + m];
            for r in 0..n {
                let mut qg = 0.0;
                if r >= 2 {
                    qg += q[2][r - 2] * gm[r - 2];
                }
                if r >= 1 && r - 1 < m {
                    qg += q[1][r - 1] * gm[r - 1];
                }
                if r < m {
                    qg += q[0][r] * gm[r];
                }
                g[r] = y[r] - lambda * qg / w[r];
            }
            rss += scored.clone().map(|i| w[i] * (y[i] - g[i]).powi(2)).sum::<f64>();
            if keep {
                let mut full = vec![0.0; n];
                full[1..n - 1].copy_from_slice(gm);
                values.push(g.clone());
                gammas.push(full);
            }
        }
        Fit { values, gammas, trace, rss }
    }
}

/// Hermite form of the natural cubic with knot values `g` and second derivatives `γ`.
fn hermite(t: &[f64], g: &[f64], gamma: &[f64]) -> Spline {
    let n = t.len();
    let mut s = vec![0.0; n];
    for i in 0..n - 1 {
        let h = t[i + 1] - t[i];
        s[i] = (g[i + 1] - g[i]) / h - h * (2.0 * gamma[i] + gamma[i + 1]) / 6.0;
    }
    let h = t[n - 1] - t[n - 2];
    s[n - 1] = (g[n - 1] - g[n - 2]) / h + h * (gamma[n - 2] + 2.0 * gamma[n - 1]) / 6.0;
    Spline { t: t.to_vec(), y: g.to_vec(), s }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn straight_line_is_left_alone_for_any_lambda() {
        // ∫g″² = 0 for a line, so the smoother reproduces it exactly.
        let t: Vec<f64> = (0..40).map(|i| i as f64 * 1.5 + (i as f64 * 0.7).sin() * 0.3).collect();
        let y: Vec<f64> = t.iter().map(|x| 3.0 - 0.25 * x).collect();
        let sm = smooth(&t, &y, None, SmoothingChoice::Lambda(1e12));
        for (a, b) in sm.splines[0].y.iter().zip(&y) {
            assert!((a - b).abs() < 1e-9);
        }
        assert!((sm.dof - 2.0).abs() < 1e-6, "a huge λ leaves the two line parameters: {}", sm.dof);
    }

    #[test]
    fn tiny_lambda_interpolates_and_trace_is_n() {
        let t: Vec<f64> = (0..30).map(|i| i as f64).collect();
        let y: Vec<f64> = t.iter().map(|x| (x * 0.3).sin()).collect();
        let sm = smooth(&t, &y, None, SmoothingChoice::Lambda(1e-9));
        for (a, b) in sm.splines[0].y.iter().zip(&y) {
            assert!((a - b).abs() < 1e-8);
        }
        assert!((sm.dof - 30.0).abs() < 1e-4);
    }

    #[test]
    fn trace_matches_dense_influence_matrix() {
        // A = (W + λK)⁻¹W with K = Q R⁻¹ Qᵀ, built densely.
        let n = 12;
        let t: Vec<f64> = (0..n).map(|i| i as f64 + 0.2 * (i as f64).cos()).collect();
        let w: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * i as f64).collect();
        let lambda = 0.7;
        let h: Vec<f64> = t.windows(2).map(|p| p[1] - p[0]).collect();
        let mut q = nalgebra::DMatrix::zeros(n, n - 2);
        let mut r = nalgebra::DMatrix::zeros(n - 2, n - 2);
        for j in 1..n - 1 {
            q[(j - 1, j - 1)] = 1.0 / h[j - 1];
            q[(j, j - 1)] = -1.0 / h[j - 1] - 1.0 / h[j];
            q[(j + 1, j - 1)] = 1.0 / h[j];
            r[(j - 1, j - 1)] = (h[j - 1] + h[j]) / 3.0;
            if j < n - 2 {
                r[(j - 1, j)] = h[j] / 6.0;
                r[(j, j - 1)] = h[j] / 6.0;
            }
        }
        let k = &q * r.try_inverse().unwrap() * q.transpose();
        let wm = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_vec(w.clone()));
        let a = (&wm + k * lambda).try_inverse().unwrap() * &wm;
        let y: Vec<f64> = t.iter().map(|x| (x * 0.5).sin() + 0.1 * x).collect();
        let sm = smooth(&t, &y, Some(&w), SmoothingChoice::Lambda(lambda));
        assert!((sm.dof - a.trace()).abs() < 1e-10, "{} vs {}", sm.dof, a.trace());
        let g = &a * nalgebra::DVector::from_vec(y.clone());
        for i in 0..n {
            assert!((sm.splines[0].y[i] - g[i]).abs() < 1e-10);
        }
    }

    #[test]
    fn gcv_and_known_sigma_recover_a_smooth_signal() {
        // Noisy samples of a circle arc coordinate; both criteria must beat the raw
        // noise clearly and give the second derivative to a few per cent.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let r = 300.0;
        let t: Vec<f64> = (0..600).map(|i| i as f64).collect();
        let truth: Vec<f64> = t.iter().map(|s| r * (s / r).cos()).collect();
        let y: Vec<f64> = truth.iter().map(|v| v + noise.sample(&mut rng)).collect();
        for (choice, w) in
            [(SmoothingChoice::Gcv, None), (SmoothingChoice::KnownSigma, Some(vec![2500.0; 600]))]
        {
            let sm = smooth_pair_interior(&t, &[&y], w.as_deref(), choice, 60.0);
            // Interior only: the natural ends are biased where y″ ≠ 0.
            let rms = (sm.splines[0].y[100..500]
                .iter()
                .zip(&truth[100..500])
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                / 400.0)
                .sqrt();
            assert!(rms < 0.01, "{choice:?}: rms {rms}");
            let mid = sm.splines[0].eval(300.0);
            eprintln!("{choice:?}: h {} dof {} rms {rms} d2 {}", sm.bandwidth_m, sm.dof, mid.d2);
            let d2 = -(300.0f64 / r).cos() / r;
            assert!((mid.d2 - d2).abs() < 0.05 * d2.abs(), "{choice:?}: y″ {} vs {d2}", mid.d2);
        }
    }
}
