//! Noise identification: which process the trajectory's lateral position errors
//! follow, decided from the positions themselves, never from a source label.
//!
//! A probe fit (the initial segmentation's chain, initialised window by window and
//! fitted once, before any model selection) leaves lateral residuals `rᵢ` that are the
//! noise plus what the unselected chain misses. Three processes are fitted to them by
//! maximum likelihood and compared by BIC (Schwarz 1978):
//!
//! - **white**: `rᵢ ~ N(0, σ²)` independent (GNSS fixes, a survey);
//! - **Gauss–Markov** (AR(1) in the point index): `rᵢ = φ·rᵢ₋₁ + eᵢ`, the position
//!   error of a GNSS receiver or a fused trajectory, correlation length `−Δ̄/ln φ`;
//! - **heading random walk**: the heading error is a random walk in distance, so the
//!   lateral error is its integral and the change of its slope between neighbouring
//!   chords, `uᵢ = (rᵢ₊₁ − rᵢ)/Δᵢ − (rᵢ − rᵢ₋₁)/Δᵢ₋₁`, is white with variance `q·ℓᵢ`
//!   (`ℓᵢ` the mean of the two chords): dead reckoning from wheels and gyro, thesis
//!   eq. 5.4–5.8. Its density of `r` includes the Jacobian `∏ 1/Δᵢ` of that transform,
//!   so the three likelihoods are densities of the same residual vector and compare.
//!
//! The heading random walk is chosen only with very strong evidence (ΔBIC > 10, Kass &
//! Raftery 1995) over both others, and only where the probe fit leaves far more than
//! the smoothing spline does (a random walk is locally smooth but drifts: a fused or
//! GNSS trajectory whose short-range error looks like a walk stays within its GNSS
//! σ and is no dead reckoning); it then switches on the dead-reckoning treatment
//! (heading-bias test, very flat arcs are drift, splits the curvature domain cannot
//! tell from noise undone). Residuals below a millimetre RMS are exact data: nothing is
//! identified from rounding.

use super::{initial_chain, inv_sigmas, sequential_init, signed_residuals, Prepared};
use crate::fit::{fit, Points, Setup};
use crate::segment::segment;
use crate::{NoiseEstimate, NoiseKind, RecoverOptions};

/// Levenberg–Marquardt iterations of the probe fit: its chain starts on the data
/// (window by window), and the residuals need not be converged to the last millimetre.
const PROBE_ITERATIONS: usize = 8;

/// Shortest spacing at which the residual processes are compared, m (the thesis ch. 5
/// series' spacing; at 1 m, positions written to 0.1 mm made a dead-reckoned track's
/// slope changes white).
const PROBE_SPACING_M: f64 = 10.0;

/// Points the probe fits at most (the first ones of the track).
const PROBE_POINTS: usize = 20_000;

/// RMS of the probe's residuals below which the data count as exact, m.
const EXACT_RMS_M: f64 = 1e-3;

/// Ratio of the probe fit's residual variance to the smoothing spline's below which
/// the residuals are the local noise itself, not its integral: a heading random walk
/// leaves the positions locally exact (the spline's residuals tiny) but metres off any
/// design (measured: thesis ch. 5 dead-reckoning scenarios at 10 m spacing
/// 9 000–130 000, at 30 m 7–36; fused GNSS + dead-reckoning drives of the simulator with
/// their σ columns 0.02–0.03, their drift bounded by the GNSS; GNSS fixes 0.2; exact
/// designs with 2 cm noise 0.6–2).
const MIN_DRIFT_RATIO: f64 = 10.0;

/// Largest heading random walk taken for dead reckoning, rad/√m: a MEMS gyro's angle
/// random walk of 1 °/√h is 9·10⁻⁵ rad/√m at 10 m/s, 3·10⁻⁴ at 0.9 m/s (the thesis
/// scenario's 0.005° per 10 m step is 2.8·10⁻⁵; the zoo's dead-reckoned series show
/// 3–4·10⁻⁵). A larger "walk" is a probe fit that missed a stretch of the road: INS-like
/// positions every metre (zoo `pos-1m-ins`, whose smoothing spline followed the
/// correlated error) showed 8.4·10⁻⁴ and, taken for dead reckoning, came out as 7–8
/// elements for 13 (at 1·10⁻³ as the limit; 13 with this one); BC001 A50114A, 2 cm
/// white noise, showed 2.4·10⁻³.
const MAX_HEADING_WALK_RAD_PER_SQRT_M: f64 = 3e-4;

/// ΔBIC by which the heading random walk must beat both other models (Kass & Raftery
/// 1995: "very strong" evidence).
const RANDOM_WALK_EVIDENCE: f64 = 10.0;

/// Identifies the noise of the prepared trajectory from the residuals of a probe fit.
pub(super) fn identify(prep: &Prepared, opts: &RecoverOptions) -> NoiseEstimate {
    let t0 = std::time::Instant::now();
    let c = &prep.c;
    // The first PROBE_POINTS points (a noise process is stationary along the drive):
    // the probe's time stays bounded however long the track.
    let m = c.e.len().min(PROBE_POINTS);
    let s_end = prep.obs.stations[m - 1];
    let cells = ((s_end / prep.step).ceil() as usize).clamp(1, prep.kappa_cells.len());
    let mut segs = segment(
        &prep.kappa_cells[..cells],
        0.0,
        prep.step,
        &prep.sigma_cells[..cells],
        prep.min_cells,
        opts.penalty_scale,
    );
    segs.retain(|sg| sg.start_m < s_end);
    if let Some(last) = segs.last_mut() {
        last.end_m = last.end_m.min(s_end).max(last.start_m + 1.0);
    }
    let mut chain = initial_chain(&segs, &prep.obs, (c.e[0], c.n[0]), 0.0);
    let inv_sigma = inv_sigmas(c);
    let pts = Points { e: &c.e[..m], n: &c.n[..m], inv_sigma: &inv_sigma[..m] };
    let idx: Vec<usize> = (0..m).collect();
    let mut feet = prep.obs.stations[..m].to_vec();
    sequential_init(&mut chain, &pts, &mut feet, false);
    let setup = Setup::whole_chain(&chain, false);
    fit(&mut chain, &pts, &idx, &mut feet, &setup, PROBE_ITERATIONS.min(opts.max_iterations));
    let weighted = signed_residuals(&chain, &pts, &feet, &idx);
    // What the fit leaves against what the smoothing spline leaves (both in weight
    // units): an integrated error leaves the first far above the second.
    let leaves = weighted.iter().map(|v| v * v).sum::<f64>() / weighted.len().max(1) as f64;
    let drift_ratio = leaves / prep.obs.noise_var;
    let r: Vec<f64> =
        weighted.iter().zip(&inv_sigma).map(|(r, w)| if *w > 0.0 { r / w } else { 0.0 }).collect();
    // (No spline noise to compare with, as when interpolating: the BIC decides alone.)
    let walk_possible = drift_ratio.is_nan() || drift_ratio > MIN_DRIFT_RATIO;
    // Compared at a spacing of at least PROBE_SPACING_M: closer points resolve what the
    // positions' rounding and a filter's own steps do between fixes, not the process.
    let spacing = s_end / (r.len() - 1).max(1) as f64;
    let stride = ((PROBE_SPACING_M / spacing).round() as usize).max(1);
    let rs: Vec<f64> = r.iter().step_by(stride).copied().collect();
    let fs: Vec<f64> = feet.iter().step_by(stride).copied().collect();
    let est = from_residuals(&rs, &fs, walk_possible);
    crate::debug::log(|| {
        format!(
            "noise identified: {est:?} (fit/spline residual variance {drift_ratio:.3e}; probe of {m} \
             points, {:.3} s)",
            t0.elapsed().as_secs_f64()
        )
    });
    est
}

/// The noise process of lateral residuals `r` (m) at stations `stations_m` (drive order).
/// The heading random walk is a candidate only when `walk_possible`.
pub(crate) fn from_residuals(r: &[f64], stations_m: &[f64], walk_possible: bool) -> NoiseEstimate {
    let n = r.len();
    let rms = (r.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64).sqrt();
    let exact = NoiseEstimate {
        kind: NoiseKind::Exact,
        sigma_m: rms,
        correlation_length_m: f64::NAN,
        heading_walk_rad_per_sqrt_m: f64::NAN,
        evidence: 0.0,
    };
    if n < 8 || !rms.is_finite() || rms < EXACT_RMS_M {
        return exact;
    }
    let ln2pi = (2.0 * std::f64::consts::PI).ln();
    let ln_n = (n as f64).ln();
    // White.
    let v = rms * rms;
    let ll_white = -0.5 * n as f64 * (ln2pi + v.ln() + 1.0);
    // AR(1) in the point index.
    let (mut num, mut den) = (0.0, 0.0);
    for w in r.windows(2) {
        num += w[0] * w[1];
        den += w[0] * w[0];
    }
    let phi = if den > 0.0 { (num / den).clamp(0.0, 0.9999) } else { 0.0 };
    let ve = (r.windows(2).map(|w| (w[1] - phi * w[0]).powi(2)).sum::<f64>() / (n - 1) as f64).max(1e-300);
    let v0 = ve / (1.0 - phi * phi);
    let ll_ar1 = -0.5 * (n - 1) as f64 * (ln2pi + ve.ln() + 1.0) - 0.5 * (ln2pi + v0.ln() + r[0] * r[0] / v0);
    // Heading random walk: the slope changes, white with variance q·ℓ.
    let mut terms = Vec::with_capacity(n - 2);
    let mut jacobian = 0.0;
    for i in 1..n - 1 {
        let da = (stations_m[i] - stations_m[i - 1]).max(1e-3);
        let db = (stations_m[i + 1] - stations_m[i]).max(1e-3);
        let u = (r[i + 1] - r[i]) / db - (r[i] - r[i - 1]) / da;
        let l = 0.5 * (da + db);
        terms.push((u, l));
        jacobian -= db.ln();
    }
    let m = terms.len() as f64;
    let q = (terms.iter().map(|(u, l)| u * u / l).sum::<f64>() / m).max(1e-300);
    // A walk faster than any vehicle's gyro drifts is a probe fit that missed a stretch.
    let walk_possible = walk_possible && q.sqrt() <= MAX_HEADING_WALK_RAD_PER_SQRT_M;
    // The first two residuals (the walk's start) as white.
    let ll_rw = terms.iter().map(|(u, l)| -0.5 * (ln2pi + (q * l).ln() + u * u / (q * l))).sum::<f64>()
        + jacobian
        - 0.5 * (r[0] * r[0] + r[1] * r[1]) / v
        - (ln2pi + v.ln());
    let bic_white = -2.0 * ll_white + ln_n;
    let bic_ar1 = -2.0 * ll_ar1 + 2.0 * ln_n;
    let bic_rw = -2.0 * ll_rw + 2.0 * ln_n;
    let spacing = (stations_m[n - 1] - stations_m[0]) / (n - 1) as f64;
    crate::debug::log(|| {
        format!(
            "noise BIC: white {bic_white:.1}, Gauss–Markov {bic_ar1:.1} (φ {phi:.4}), heading walk {bic_rw:.1} \
             ({:.2e} rad/√m)",
            q.sqrt()
        )
    });
    if walk_possible && bic_rw < bic_white.min(bic_ar1) - RANDOM_WALK_EVIDENCE {
        return NoiseEstimate {
            kind: NoiseKind::HeadingRandomWalk,
            sigma_m: rms,
            correlation_length_m: f64::NAN,
            heading_walk_rad_per_sqrt_m: q.sqrt(),
            evidence: bic_white.min(bic_ar1) - bic_rw,
        };
    }
    if bic_ar1 < bic_white {
        NoiseEstimate {
            kind: NoiseKind::GaussMarkov,
            sigma_m: rms,
            correlation_length_m: if phi > 0.0 { -spacing / phi.ln() } else { 0.0 },
            heading_walk_rad_per_sqrt_m: f64::NAN,
            evidence: (bic_white.min(if walk_possible { bic_rw } else { f64::INFINITY }) - bic_ar1).max(0.0),
        }
    } else {
        NoiseEstimate {
            kind: NoiseKind::White,
            sigma_m: rms,
            correlation_length_m: f64::NAN,
            heading_walk_rad_per_sqrt_m: f64::NAN,
            evidence: (bic_ar1.min(if walk_possible { bic_rw } else { f64::INFINITY }) - bic_white).max(0.0),
        }
    }
}
