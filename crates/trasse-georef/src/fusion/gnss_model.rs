//! The GNSS error process of one drive, estimated from the drive itself: the fixes
//! minus the dead-reckoned path, `d(t) = GNSS(t) − DR(t)`, hold the GNSS error plus
//! the slow drift of the dead reckoning. Over lags of seconds to two minutes the
//! wheels and the bias-corrected gyro move by centimetres against the truth, so the
//! variogram of `d`,
//!
//! `V(L) = E[(d(t+L) − d(t))²] = 2σ_w² + 2σ_g²·(1 − e^{−L/τ}) + c·L²`
//!
//! (per axis), is that of a first-order Gauss–Markov error (σ_g, τ) plus a white part
//! σ_w, with `c·L²` for the dead reckoning's velocity error (a heading error of δψ at
//! speed v gives `c = (v·δψ)²`). The fit is weighted least squares on the logarithmic
//! lags 1–120 s, non-negative in (σ_w², σ_g², c), over a grid of τ (Gelb 1974, §4.3 for
//! the Gauss–Markov autocorrelation; the variogram form avoids estimating the mean of a
//! process whose correlation time is comparable to the drive).
//!
//! Before the fit, fixes that stand out from their neighbours — multipath jumps — are
//! screened: `d` minus its running median over ±45 s, per axis, beyond 4 robust σ (and
//! at least 1 m). They are also kept out of the filter: a jump of a few metres for
//! half a minute is what the innovation gate alone cannot tell from a filter gone wrong.
//!
//! Over lags ≪ τ the Gauss–Markov process is indistinguishable from a random walk of
//! intensity `2σ_g²/τ`; the fit then fixes that intensity and σ_w well but σ_g and τ
//! only together, and τ is reported at the top of the grid it could not resolve.

use crate::gnss::GnssMeasurement;
use serde::Serialize;

/// Lags of the variogram, s.
const LAGS_S: [f64; 12] = [1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 18.0, 27.0, 40.0, 60.0, 90.0, 120.0];

/// Half-width of the running median of the screen, s.
const SCREEN_HALF_WINDOW_S: f64 = 45.0;
/// Spacing of the running median's anchors, s (interpolated between).
const SCREEN_STEP_S: f64 = 5.0;
/// Screen threshold in robust σ per axis.
const SCREEN_SIGMAS: f64 = 4.0;
/// Smallest screen threshold, m (below it a fix is not a multipath jump worth removing).
const SCREEN_MIN_M: f64 = 1.0;
/// Fixes below which nothing is estimated.
const MIN_FIXES: usize = 60;
/// Shortest span of fixes that is estimated from, s: twice the longest lag, so that
/// the longest lags have pairs from more than one stretch of the drive (the 60 s
/// comma2k19 segment is too short: its 10 Hz fixes gave a fit that screened 105 of
/// 577 good fixes and made the fused RMS against its pose 2.04 m instead of 1.52 m).
const MIN_SPAN_S: f64 = 240.0;
/// Median of a χ² variable with one degree of freedom: median(x²) = 0.4549·σ² for
/// Gaussian x (robust to the screened jumps that remain).
const CHI2_1_MEDIAN: f64 = 0.454_936;

/// The GNSS error process estimated from one drive (per horizontal axis).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct GnssEstimate {
    /// σ of the white error, m.
    pub white_sigma_m: f64,
    /// σ of the time-correlated (Gauss–Markov) error, m.
    pub correlated_sigma_m: f64,
    /// Its correlation time, s.
    pub correlation_time_s: f64,
    /// Whether τ was resolved (inside the grid, not at its top: over the lags fitted
    /// a longer τ looks like a random walk and only `σ_g²/τ` is known).
    pub correlation_time_resolved: bool,
    /// The dead reckoning's velocity error the fit found (`√c`), m/s.
    pub dr_velocity_error_mps: f64,
    /// RMS misfit of the variogram, relative.
    pub misfit: f64,
    /// The Gauss–Markov σ the filter took, m: the fit's, with τ clamped to
    /// 60–600 s and the random-walk intensity `2σ_g²/τ` of the short lags kept.
    pub filter_correlated_sigma_m: f64,
    /// The correlation time the filter took, s.
    pub filter_correlation_time_s: f64,
    /// Fixes the estimate used.
    pub fixes: usize,
    /// Fixes screened as standing out from their neighbours (multipath).
    pub screened: usize,
}

impl GnssEstimate {
    /// One line for a summary: the estimated process and what was screened.
    pub fn describe(&self) -> String {
        format!(
            "GNSS error estimated from the drive: white σ {:.2} m, Gauss–Markov σ {:.2} m, τ {:.0} s{} per axis, \
             filtered as σ {:.2} m, τ {:.0} s ({} fixes; {} screened as multipath)",
            self.white_sigma_m,
            self.correlated_sigma_m,
            self.correlation_time_s,
            if self.correlation_time_resolved { "" } else { " (not resolved: longer)" },
            self.filter_correlated_sigma_m,
            self.filter_correlation_time_s,
            self.fixes,
            self.screened
        )
    }
}

/// Grid of τ, s: logarithmic from 3 s to 3000 s.
fn tau_grid() -> impl Iterator<Item = f64> {
    (0..=45).map(|i| 3.0 * 10f64.powf(i as f64 / 15.0))
}

/// Screens and estimates. `dr` gives the dead-reckoned grid position at a time (`None`
/// outside its span); `use_fix[k]` says which measurements to consider (one fix
/// quality). Returns the estimate (`None` with fewer than [`MIN_FIXES`] fixes or a
/// span shorter than [`MIN_SPAN_S`], and then nothing is screened) and a flag per
/// measurement: screened.
pub(super) fn estimate(
    meas: &[GnssMeasurement],
    use_fix: &[bool],
    dr: impl Fn(f64) -> Option<[f64; 2]>,
) -> (Option<GnssEstimate>, Vec<bool>) {
    let mut screened = vec![false; meas.len()];
    // d = GNSS − DR at every fix considered.
    let mut idx = Vec::new();
    let mut t = Vec::new();
    let mut d: Vec<[f64; 2]> = Vec::new();
    for (k, m) in meas.iter().enumerate() {
        if !use_fix[k] {
            continue;
        }
        if let Some(p) = dr(m.time_s) {
            idx.push(k);
            t.push(m.time_s);
            d.push([m.easting_m - p[0], m.northing_m - p[1]]);
        }
    }
    if idx.len() < MIN_FIXES || t[t.len() - 1] - t[0] < MIN_SPAN_S {
        return (None, screened);
    }
    let mut bad = vec![false; idx.len()];
    for _round in 0..2 {
        let med = running_median(&t, &d, &bad);
        let r: Vec<[f64; 2]> = d.iter().zip(&med).map(|(a, b)| [a[0] - b[0], a[1] - b[1]]).collect();
        let mut abs: Vec<f64> =
            r.iter().zip(&bad).filter(|(_, b)| !**b).flat_map(|(x, _)| [x[0].abs(), x[1].abs()]).collect();
        if abs.is_empty() {
            break;
        }
        let sigma = 1.4826 * median_in_place(&mut abs);
        let limit = (SCREEN_SIGMAS * sigma).max(SCREEN_MIN_M);
        for (b, x) in bad.iter_mut().zip(&r) {
            *b = x[0].abs() > limit || x[1].abs() > limit;
        }
    }
    for (j, &k) in idx.iter().enumerate() {
        screened[k] = bad[j];
    }
    let n_screened = bad.iter().filter(|b| **b).count();

    // Variogram: for each lag, pairs (i, j) of kept fixes with t_j − t_i = L (to a
    // quarter of the smallest fix interval), median of the squared increments per axis.
    let dt_min = t.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min).max(1e-3);
    let tol = 0.25 * dt_min;
    let mut lags = Vec::new();
    let mut values = Vec::new();
    for &lag in &LAGS_S {
        if lag < 0.75 * dt_min {
            continue;
        }
        let mut sq = Vec::new();
        let mut j = 0usize;
        for i in 0..t.len() {
            if bad[i] {
                continue;
            }
            while j < t.len() && t[j] < t[i] + lag - tol {
                j += 1;
            }
            if j < t.len() && !bad[j] && (t[j] - t[i] - lag).abs() <= tol {
                sq.push((d[j][0] - d[i][0]).powi(2));
                sq.push((d[j][1] - d[i][1]).powi(2));
            }
        }
        if sq.len() >= 40 {
            lags.push(lag);
            values.push(median_in_place(&mut sq) / CHI2_1_MEDIAN);
        }
    }
    if lags.len() < 5 {
        return (None, screened);
    }
    let mut best: Option<(f64, f64, [f64; 3])> = None; // (sse, tau, coefficients)
    let top = tau_grid().last().unwrap_or(3000.0);
    for tau in tau_grid() {
        let basis = |l: f64| [1.0, 1.0 - (-l / tau).exp(), l * l];
        if let Some((sse, c)) = nnls3(&lags, &values, basis) {
            if best.is_none_or(|b| sse < b.0) {
                best = Some((sse, tau, c));
            }
        }
    }
    let Some((sse, tau, c)) = best else { return (None, screened) };
    let est = GnssEstimate {
        white_sigma_m: (c[0] / 2.0).sqrt(),
        correlated_sigma_m: (c[1] / 2.0).sqrt(),
        correlation_time_s: tau,
        correlation_time_resolved: tau < top * 0.99,
        dr_velocity_error_mps: c[2].sqrt(),
        misfit: (sse / lags.len() as f64).sqrt(),
        filter_correlated_sigma_m: (c[1] / 2.0).sqrt(),
        filter_correlation_time_s: tau,
        fixes: idx.len() - n_screened,
        screened: n_screened,
    };
    (Some(est), screened)
}

/// Non-negative weighted least squares of `values ≈ Σ c_i·basis(lag)_i` with relative
/// weights (1/value²): every subset of the three coefficients is tried and the best
/// non-negative solution kept. Returns the weighted SSE and the coefficients.
fn nnls3(lags: &[f64], values: &[f64], basis: impl Fn(f64) -> [f64; 3]) -> Option<(f64, [f64; 3])> {
    let mut best: Option<(f64, [f64; 3])> = None;
    for mask in 1u8..8 {
        let active: Vec<usize> = (0..3).filter(|i| mask & (1 << i) != 0).collect();
        let m = active.len();
        let mut ata = nalgebra::DMatrix::<f64>::zeros(m, m);
        let mut atb = nalgebra::DVector::<f64>::zeros(m);
        for (l, v) in lags.iter().zip(values) {
            let w = 1.0 / v.max(1e-12);
            let b = basis(*l);
            for (a, &ia) in active.iter().enumerate() {
                atb[a] += w * w * b[ia] * v;
                for (c, &ic) in active.iter().enumerate() {
                    ata[(a, c)] += w * w * b[ia] * b[ic];
                }
            }
        }
        let Some(sol) = ata.lu().solve(&atb) else { continue };
        if sol.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            continue;
        }
        let mut coef = [0.0; 3];
        for (a, &ia) in active.iter().enumerate() {
            coef[ia] = sol[a];
        }
        let sse: f64 = lags
            .iter()
            .zip(values)
            .map(|(l, v)| {
                let b = basis(*l);
                let fit = coef[0] * b[0] + coef[1] * b[1] + coef[2] * b[2];
                ((fit - v) / v.max(1e-12)).powi(2)
            })
            .sum();
        if best.is_none_or(|b| sse < b.0) {
            best = Some((sse, coef));
        }
    }
    best
}

/// Running median of `d` (per axis) over ±[`SCREEN_HALF_WINDOW_S`], the fixes flagged
/// `bad` left out, computed every [`SCREEN_STEP_S`] and interpolated linearly.
fn running_median(t: &[f64], d: &[[f64; 2]], bad: &[bool]) -> Vec<[f64; 2]> {
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let steps = ((t1 - t0) / SCREEN_STEP_S).ceil() as usize + 1;
    let mut at = Vec::with_capacity(steps);
    let mut vals: Vec<[f64; 2]> = Vec::with_capacity(steps);
    let (mut lo, mut hi) = (0usize, 0usize);
    let mut bufs = (Vec::new(), Vec::new());
    for s in 0..steps {
        let c = t0 + s as f64 * SCREEN_STEP_S;
        while lo < t.len() && t[lo] < c - SCREEN_HALF_WINDOW_S {
            lo += 1;
        }
        while hi < t.len() && t[hi] <= c + SCREEN_HALF_WINDOW_S {
            hi += 1;
        }
        bufs.0.clear();
        bufs.1.clear();
        for k in lo..hi {
            if !bad[k] {
                bufs.0.push(d[k][0]);
                bufs.1.push(d[k][1]);
            }
        }
        if bufs.0.len() >= 3 {
            at.push(c);
            vals.push([median_in_place(&mut bufs.0), median_in_place(&mut bufs.1)]);
        }
    }
    let mut walk = crate::resample::Walk::default();
    t.iter()
        .map(|&x| {
            if at.is_empty() {
                return [0.0, 0.0];
            }
            let k = walk.upper(&at, x);
            if k == 0 {
                vals[0]
            } else if k >= at.len() {
                vals[at.len() - 1]
            } else {
                let w = (x - at[k - 1]) / (at[k] - at[k - 1]);
                [
                    vals[k - 1][0] + w * (vals[k][0] - vals[k - 1][0]),
                    vals[k - 1][1] + w * (vals[k][1] - vals[k - 1][1]),
                ]
            }
        })
        .collect()
}

/// Median of `v` (reordered), 0 for none.
fn median_in_place(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}
