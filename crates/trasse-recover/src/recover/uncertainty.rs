//! Honest σ's of the recovered elements: the least-squares covariance under the
//! correlated noise the residuals show, and absolute positions that carry the
//! trajectory's own σ.
//!
//! The covariance `σ₀²·(JᵀWJ)⁻¹` of a fit holds for independent residuals. A
//! trajectory's errors are correlated along the drive (a fused GNSS/INS track's
//! wander over tens of metres, the smoother's own kernel), and with `n` residuals
//! holding only `n/τ` independent ones every variance is `τ` times larger, `τ` the
//! integrated autocorrelation time of the residuals ([`crate::autocorr`]; the
//! effective-sample-size correction of time-series analysis, e.g. Sokal 1996 §3,
//! Thiébaux & Zwiers 1984). That alone leaves one error unseen: a position error
//! common to a whole stretch (a GNSS bias over minutes) moves the fitted element with
//! the data and leaves no residual. Where the trajectory states a σ per epoch, an
//! element's start position is therefore given no smaller σ than the mean σ of the
//! epochs within one correlation length of it: averaging over fewer independent
//! epochs than one cannot shrink it. Drifts the fit absorbs (a Gauss–Markov wander
//! longer than an element, a dead-reckoned heading's random walk) leave no residual
//! either: [`apply_process`] raises the σ's to those under the noise process that
//! [`super::noise`] identified.

use super::signed_residuals;
use crate::arclength::Cleaned;
use crate::autocorr::integrated_autocorrelation_time;
use crate::chain::Chain;
use crate::fit::{FitOutcome, Points};
use crate::{NoiseEstimate, NoiseKind, Recovery};
use nalgebra::{DMatrix, DVector};
use trasse_core::ElementKind;

/// What the σ's of one fitted model are scaled and floored by.
pub(super) struct Honest {
    /// Integrated autocorrelation time of the residuals, in points (≥ 1).
    pub(super) tau: f64,
    /// Foot station and stated σ (m) of every point, in drive order (σ only where the
    /// trajectory gave one).
    stated: Option<Vec<(f64, f64)>>,
    /// Half the correlation length, m: `τ` points of the mean spacing.
    half_window_m: f64,
}

impl Honest {
    /// From the final fit `out` of `chain` to the
    /// cleaned points `c` at feet `feet`; `sigma_stated`: whether the weights of `c`
    /// are the trajectory's own `1/σ²`.
    pub(super) fn new(
        c: &Cleaned,
        sigma_stated: bool,
        chain: &Chain,
        feet: &[f64],
        out: &FitOutcome,
    ) -> Honest {
        let inv_sigma = super::inv_sigmas(c);
        let pts = Points { e: &c.e, n: &c.n, inv_sigma: &inv_sigma };
        let idx: Vec<usize> = (0..c.e.len()).collect();
        let tau = if out.eval.residuals > 0 {
            integrated_autocorrelation_time(&signed_residuals(chain, &pts, feet, &idx))
        } else {
            1.0
        };
        let length_m = chain.length_m();
        let spacing_m = length_m / (c.e.len().max(2) - 1) as f64;
        let stated = sigma_stated.then(|| {
            let mut v: Vec<(f64, f64)> = feet
                .iter()
                .zip(&c.w)
                .map(|(&f, &w)| (f, if w > 0.0 { 1.0 / w.sqrt() } else { f64::NAN }))
                .collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v
        });
        Honest { tau, stated, half_window_m: 0.5 * (tau * spacing_m).max(spacing_m) }
    }

    /// The σ of a position at station `station_m` of the chain whose fit gives
    /// `fitted_m` (already scaled by `τ`): at least the mean stated σ of the points
    /// within half a correlation length of it (the nearest point's when none is).
    pub(super) fn position_sigma_m(&self, fitted_m: f64, station_m: f64) -> f64 {
        let Some(stated) = &self.stated else { return fitted_m };
        if stated.is_empty() {
            return fitted_m;
        }
        let a = stated.partition_point(|p| p.0 < station_m - self.half_window_m);
        let b = stated.partition_point(|p| p.0 <= station_m + self.half_window_m);
        let (mut sum, mut count) = (0.0, 0usize);
        for p in &stated[a..b] {
            if p.1.is_finite() {
                sum += p.1;
                count += 1;
            }
        }
        let floor = if count > 0 {
            sum / count as f64
        } else {
            let j = a.min(stated.len() - 1);
            stated[j].1
        };
        if floor.is_finite() {
            // The stated σ is per axis; the position σ is horizontal (√(σe² + σn²)).
            fitted_m.max(std::f64::consts::SQRT_2 * floor)
        } else {
            fitted_m
        }
    }
}

/// Subsampled points per element at most in the element-local sandwich (its cost is
/// O(m²) per element; block means of the points stand for the rest).
const LOCAL_POINTS: usize = 120;

/// The covariance of the identified lateral position error between two points at
/// drive stations `si`, `sj` (m), each standing for the mean of `k` neighbouring
/// points `spacing_m` apart.
fn process_cov(noise: &NoiseEstimate, si: f64, sj: f64, k: f64, spacing_m: f64) -> f64 {
    let sigma2 = noise.sigma_m * noise.sigma_m;
    match noise.kind {
        NoiseKind::Exact => 0.0,
        NoiseKind::White => {
            if si == sj {
                sigma2 / k
            } else {
                0.0
            }
        }
        NoiseKind::GaussMarkov => {
            let l = noise.correlation_length_m.max(1e-9);
            if si == sj {
                // Variance of the mean of k AR(1) values: σ²·(1 + 2Σ(1 − j/k)φʲ)/k.
                let phi = (-spacing_m / l).exp();
                let kk = k.round().max(1.0) as usize;
                let mut v = 1.0;
                let mut p = 1.0;
                for j in 1..kk {
                    p *= phi;
                    v += 2.0 * (1.0 - j as f64 / kk as f64) * p;
                }
                sigma2 * v / kk as f64
            } else {
                sigma2 * (-(si - sj).abs() / l).exp()
            }
        }
        NoiseKind::HeadingRandomWalk => {
            // The lateral error is the integral of a heading random walk of intensity q
            // started at the drive's start: Cov(y(s), y(t)) = q·(m³/3 + m²·|s − t|/2),
            // m = min(s, t).
            let q = noise.heading_walk_rad_per_sqrt_m.powi(2);
            let m = si.min(sj).max(0.0);
            q * (m * m * m / 3.0 + m * m * (si - sj).abs() / 2.0)
        }
    }
}

/// Variances of one element's quantities under the identified noise, from the
/// element-local least-squares sandwich: the lateral offset of the element's points
/// is modelled as `y(u) = Σ cⱼ·(u/L)ʲ` (j ≤ 2 for lines and arcs, ≤ 3 for clothoids;
/// `u` the station within the element, `L` its length) fitted by ordinary least
/// squares, whose covariance under correlated errors `Σ` is
/// `(XᵀX)⁻¹ XᵀΣX (XᵀX)⁻¹` (the GLS/OLS sandwich, e.g. Kariya & Kurata 2004, *Generalized
/// Least Squares*, §2.2). Returns `(var_lateral_start_m², var_end_curvature_1/m², the
/// same curvature variance for white noise of unit variance per point)`; the last
/// one lets the fit's own σ's be scaled by the ratio.
fn local_variances(
    noise: &NoiseEstimate,
    start_m: f64,
    length_m: f64,
    points: usize,
    clothoid: bool,
) -> Option<(f64, f64, f64)> {
    if points < 4 || length_m.is_nan() || length_m <= 0.0 {
        return None;
    }
    let p = if clothoid { 4 } else { 3 };
    let m = points.min(LOCAL_POINTS);
    let k = points as f64 / m as f64;
    let spacing_m = length_m / points as f64;
    let us: Vec<f64> = (0..m).map(|i| (i as f64 + 0.5) / m as f64).collect();
    let x = DMatrix::from_fn(m, p, |i, j| us[i].powi(j as i32));
    let sigma = DMatrix::from_fn(m, m, |i, j| {
        process_cov(noise, start_m + us[i] * length_m, start_m + us[j] * length_m, k, spacing_m)
    });
    let xtx_inv = (x.transpose() * &x).try_inverse()?;
    let a = &xtx_inv * x.transpose();
    let s = &a * sigma * a.transpose();
    // y(0) = c₀; y''(L) = (2c₂ + 6c₃)/L² (c₃ = 0 for arcs).
    let mut g = DVector::zeros(p);
    g[2] = 2.0 / (length_m * length_m);
    if clothoid {
        g[3] = 6.0 / (length_m * length_m);
    }
    let var_k = (g.transpose() * &s * &g)[(0, 0)];
    // White noise of unit variance per point: (X_nᵀX_n)⁻¹ ≈ (XᵀX)⁻¹/k.
    let unit_k = (g.transpose() * &xtx_inv * &g)[(0, 0)] / k;
    Some((s[(0, 0)].max(0.0), var_k.max(0.0), unit_k))
}

/// Raises the σ's of `rec`'s elements to those under the identified noise process
/// `noise` (element-local sandwich, [`local_variances`]) where they are larger: a
/// heading random walk's drift accumulated since the start, a Gauss–Markov error's
/// long wavelengths, which the fit absorbs and its residuals do not show.
///
/// - radius: `σ_R = σ_κ/κ²` with `σ_κ` the sandwich σ of the end curvature;
/// - start position: the sandwich σ of the lateral offset at the element's start
///   (for dead reckoning it carries the drift since the drive's start, `q·s³/3`);
/// - length: the fit's σ scaled by the ratio of the sandwich curvature σ to the
///   white-noise one at the fit's residual RMS (a tangent point is placed where the
///   curvature changes, so its σ grows as the curvature's does).
pub(super) fn apply_process(rec: &mut Recovery, noise: &NoiseEstimate) {
    if !matches!(noise.kind, NoiseKind::GaussMarkov | NoiseKind::HeadingRandomWalk) {
        return;
    }
    let rms2 = rec.residual_rms_m * rec.residual_rms_m;
    let mut start_m = 0.0;
    // Lateral variance at each element's start (None: no σ's to raise).
    let mut var_start: Vec<Option<f64>> = Vec::with_capacity(rec.alignment.elements.len());
    for el in &mut rec.alignment.elements {
        let length_m = el.length_m;
        let clothoid = el.kind == ElementKind::Clothoid;
        let kappa = el.curvature_end_per_m;
        let here = start_m;
        start_m += length_m;
        let local = el
            .quality
            .as_ref()
            .and_then(|q| local_variances(noise, here, length_m, q.points.unwrap_or(0) as usize, clothoid));
        let (Some(q), Some((var_y, var_k, unit_k))) = (el.quality.as_mut(), local) else {
            var_start.push(None);
            continue;
        };
        var_start.push(Some(var_y));
        if let Some(sr) = q.sigma_radius_m.as_mut() {
            if kappa != 0.0 {
                *sr = sr.max(var_k.sqrt() / (kappa * kappa));
            }
        }
        if let Some(sl) = q.sigma_length_m.as_mut() {
            let white = unit_k * rms2;
            if white > 0.0 && var_k > white {
                *sl *= (var_k / white).sqrt();
            }
        }
    }
    // A tangent point is placed no better than the worse-determined of the two
    // elements it joins: under a drift both ends of a short element move with those of
    // its neighbours (the fit's marginal σ of a clothoid's length between a line and an
    // arc was a tenth of its error on dead-reckoned tracks). Placement σ of the start
    // of element k: max(σ_L(k − 1), σ_L(k))/√2; an element's length σ is at least the
    // root sum of squares of its two ends'.
    let lengths: Vec<f64> = rec
        .alignment
        .elements
        .iter()
        .map(|e| e.quality.as_ref().and_then(|q| q.sigma_length_m).unwrap_or(0.0))
        .collect();
    let count = lengths.len();
    let placement = |k: usize| -> f64 {
        if k == 0 || k >= count {
            return 0.0;
        }
        (lengths[k - 1] * lengths[k]).sqrt()
    };
    for (k, (el, var_y)) in rec.alignment.elements.iter_mut().zip(var_start).enumerate() {
        let (Some(q), Some(var_y)) = (el.quality.as_mut(), var_y) else { continue };
        let (p0, p1) = (placement(k), placement(k + 1));
        if let Some(sl) = q.sigma_length_m.as_mut() {
            *sl = sl.max(p0.hypot(p1));
        }
        if let Some(sp) = q.sigma_position_m.as_mut() {
            // Horizontal σ: a Gauss–Markov position error is isotropic (the along-track
            // variance equals the lateral one); a heading walk's drift is lateral. The
            // tangent point also moves along the track by its placement error.
            let axes = if noise.kind == NoiseKind::GaussMarkov { 2.0 } else { 1.0 };
            *sp = sp.max((axes * var_y + p0 * p0).sqrt());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_position_is_no_better_than_the_stated_sigma_around_it() {
        // Points every metre: σ 0.5 m up to 100 m, 2 m beyond; correlation length 10 m.
        let stated: Vec<(f64, f64)> = (0..200).map(|i| (i as f64, if i < 100 { 0.5 } else { 2.0 })).collect();
        let h = Honest { tau: 10.0, stated: Some(stated), half_window_m: 5.0 };
        // Stated σ's are per axis; a position's σ is horizontal: √2 times.
        let r2 = std::f64::consts::SQRT_2;
        assert_eq!(h.position_sigma_m(0.01, 50.0), 0.5 * r2);
        assert_eq!(h.position_sigma_m(0.01, 150.0), 2.0 * r2);
        // Across the change: the mean of the window (5 points of each).
        let at_edge = h.position_sigma_m(0.01, 99.5);
        assert!((at_edge - 1.25 * r2).abs() < 1e-12, "{at_edge}");
        // A fit less certain than the input keeps its own σ; beyond the points, the nearest.
        assert_eq!(h.position_sigma_m(3.0, 50.0), 3.0);
        assert_eq!(h.position_sigma_m(0.01, 500.0), 2.0 * r2);
        // Without stated σ's the fit's σ stands.
        let none = Honest { tau: 10.0, stated: None, half_window_m: 5.0 };
        assert_eq!(none.position_sigma_m(0.01, 50.0), 0.01);
    }
}
