//! Wheel calibration (thesis §6.2.3): per-wheel scale factors by the Kalman filter of
//! eq. 6.9–6.11 over `[d_RL, d_RR, d_FL, d_FR, SF_RL, SF_RR, SF_FL, SF_FR]`, updated by
//! the reference's wheel distances of the differential-odometry geometry (eq. 6.12–6.18),
//! and the threshold speed (eq. 6.19).

use crate::kalman::update;
use crate::reference::{reference_increments, ReferenceIncrements};
use crate::van::{validate, VanProfile};
use crate::wheels::WheelIntervals;
use nalgebra::{SMatrix, SVector};
use serde::Serialize;
use trasse_core::stream::{wheel, ReferenceEpoch};
use trasse_core::van::WheelValues;
use trasse_core::{Error, Result};

/// Shortest silence of the rear wheels that counts as falling below the threshold speed, s.
const MIN_SILENCE_S: f64 = 0.5;

/// Thesis state order (eq. 6.9) → core wheel index.
const THESIS_ORDER: [usize; 4] = [wheel::BL, wheel::BR, wheel::FL, wheel::FR];

/// Tuning of the calibration filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationTuning {
    /// Initial σ of every scale factor relative to its nominal value.
    pub initial_scale_sigma_rel: f64,
    /// Process noise of a wheel distance per interval (slip, uneven road), m.
    pub distance_process_sigma_m: f64,
    /// Process noise of a scale factor per interval, m/pulse (scale factors are random
    /// constants, eq. 6.10; a little noise lets them follow tyre warm-up).
    pub scale_process_sigma_m_per_pulse: f64,
    /// σ of a cumulative reference wheel distance, m: the ±½-pulse quantisation
    /// (`SF/√12 ≈ 0.011 m`) and the reference's own noise.
    pub measurement_sigma_m: f64,
    /// Intervals count only when the reference speed is at least this multiple of the
    /// van's threshold speed (so that every wheel surely counted).
    pub min_speed_factor: f64,
}

impl Default for CalibrationTuning {
    fn default() -> Self {
        CalibrationTuning {
            initial_scale_sigma_rel: 0.1,
            distance_process_sigma_m: 0.002,
            scale_process_sigma_m_per_pulse: 1e-9,
            measurement_sigma_m: 0.015,
            min_speed_factor: 2.0,
        }
    }
}

/// Result of [`calibrate`]. Wheel arrays are `[fr, fl, br, bl]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Calibration {
    /// Estimated scale factors, m/pulse.
    pub scale_factor_m_per_pulse: [f64; 4],
    /// Their 1σ from the filter covariance, m/pulse.
    pub scale_factor_sigma_m_per_pulse: [f64; 4],
    /// Mean of (calibrated wheel increment − reference wheel increment), m.
    pub increment_error_mean_m: [f64; 4],
    /// σ of (calibrated wheel increment − reference wheel increment), m.
    pub increment_error_sigma_m: [f64; 4],
    /// σ of the rear-axle distance increment (mean of both rear wheels) against the
    /// reference, m: the distance the rest of georeferencing uses.
    pub rear_increment_error_sigma_m: f64,
    /// Threshold speed by eq. 6.19: one pulse per sampling interval, `SF/Δt`, m/s.
    pub threshold_speed_eq_6_19_mps: f64,
    /// Median reference speed at which the wheels stopped or started counting, m/s
    /// (`None` without such transitions while the reference moved).
    pub observed_cutoff_speed_mps: Option<f64>,
    /// The threshold speed for the van profile: the larger of the two, m/s.
    pub threshold_speed_mps: f64,
    /// Intervals that entered the filter.
    pub intervals_used: usize,
    /// Distance covered by those intervals (reference), m.
    pub distance_used_m: f64,
    /// Scale-factor history `(time_s, [fr, fl, br, bl])`, every 10 s of filter time.
    pub history: Vec<(f64, [f64; 4])>,
}

impl Calibration {
    /// The van profile with these scale factors and threshold speed.
    pub fn apply_to(&self, van: &VanProfile) -> VanProfile {
        let mut out = van.clone();
        out.abs.scale_factor_m_per_pulse = WheelValues::from_array(self.scale_factor_m_per_pulse);
        out.abs.scale_factor_sigma_m_per_pulse =
            Some(WheelValues::from_array(self.scale_factor_sigma_m_per_pulse));
        out.abs.threshold_speed_mps = self.threshold_speed_mps;
        out
    }

    /// A comment block for the calibrated `van.toml`.
    pub fn summary(&self) -> String {
        let s = &self.scale_factor_sigma_m_per_pulse;
        let e = &self.increment_error_sigma_m;
        format!(
            "calibrated by trasse (thesis §6.2.3, eq. 6.9–6.19) over {} intervals, {:.0} m\n\
             scale factor 1σ [fr fl br bl]: {:.2e} {:.2e} {:.2e} {:.2e} m/pulse\n\
             increment error σ [fr fl br bl]: {:.4} {:.4} {:.4} {:.4} m; rear axle {:.4} m\n\
             threshold speed: eq. 6.19 {:.3} m/s, observed {} m/s",
            self.intervals_used,
            self.distance_used_m,
            s[0],
            s[1],
            s[2],
            s[3],
            e[0],
            e[1],
            e[2],
            e[3],
            self.rear_increment_error_sigma_m,
            self.threshold_speed_eq_6_19_mps,
            self.observed_cutoff_speed_mps.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into()),
        )
    }
}

/// Reference distances of the four wheels over one interval (eq. 6.18a), thesis order
/// `[RL, RR, FL, FR]`: rear `Δd ± (B/2)·Δα`, front `√(Δd² + L²·Δα²) ± (B/2)·Δα`, with
/// `Δα` the azimuth change (clockwise positive, so the left wheel runs outside).
pub fn reference_wheel_distances(
    d_m: f64,
    dalpha_rad: f64,
    track_width_m: f64,
    wheelbase_m: f64,
) -> [f64; 4] {
    let half_b = 0.5 * track_width_m * dalpha_rad;
    let front = d_m.signum() * (d_m * d_m + (wheelbase_m * dalpha_rad).powi(2)).sqrt();
    [d_m + half_b, d_m - half_b, front + half_b, front - half_b]
}

/// Calibrates the four wheels against a reference trajectory (SBET or
/// [`crate::reference::gnss_as_reference`]).
pub fn calibrate(
    iv: &WheelIntervals,
    reference: &[ReferenceEpoch],
    van: &VanProfile,
    tuning: &CalibrationTuning,
) -> Result<Calibration> {
    let inc = reference_increments(reference, &iv.epochs_s)?;
    calibrate_increments(iv, &inc, van, tuning)
}

/// [`calibrate`] on reference increments already sampled at the ABS epochs.
pub fn calibrate_increments(
    iv: &WheelIntervals,
    inc: &ReferenceIncrements,
    van: &VanProfile,
    tuning: &CalibrationTuning,
) -> Result<Calibration> {
    validate(van)?;
    let sf0 = crate::van::scale_factors(van);
    let nominal: [f64; 4] = THESIS_ORDER.map(|w| sf0[w]);
    let min_speed = tuning.min_speed_factor * van.abs.threshold_speed_mps;
    let (track_width_m, wheelbase_m) = (van.vehicle.track_width_m, van.vehicle.wheelbase_m);
    let usable = |i: usize| {
        let (d, s) = (inc.distance_m[i], inc.speed_mps[i]);
        d.is_finite()
            && inc.heading_change_rad[i].is_finite()
            && s >= min_speed
            && iv.pulses[i].iter().all(|p| *p != 0.0)
    };

    let mut x = SVector::<f64, 8>::zeros();
    let mut p = SMatrix::<f64, 8, 8>::zeros();
    for k in 0..4 {
        x[4 + k] = nominal[k];
        p[(k, k)] = 1e-12;
        p[(4 + k, 4 + k)] = (tuning.initial_scale_sigma_rel * nominal[k]).powi(2);
    }
    let mut q = SMatrix::<f64, 8, 8>::zeros();
    for k in 0..4 {
        q[(k, k)] = tuning.distance_process_sigma_m.powi(2);
        q[(4 + k, 4 + k)] = tuning.scale_process_sigma_m_per_pulse.powi(2);
    }
    let h = SMatrix::<f64, 4, 8>::from_fn(|r, c| if r == c { 1.0 } else { 0.0 });
    let r = SMatrix::<f64, 4, 4>::identity() * tuning.measurement_sigma_m.powi(2);
    let mut y = [0.0f64; 4]; // cumulative reference wheel distances
    let mut used = 0usize;
    let mut distance_used = 0.0;
    let mut history = Vec::new();
    let mut next_history = f64::NEG_INFINITY;
    for i in 0..iv.len() {
        if !usable(i) {
            continue;
        }
        let dp: [f64; 4] = THESIS_ORDER.map(|w| iv.pulses[i][w]);
        // Eq. 6.11: d_i = d_{i−1} + ΔP·SF; SF_i = SF_{i−1}.
        let mut f = SMatrix::<f64, 8, 8>::identity();
        for k in 0..4 {
            f[(k, 4 + k)] = dp[k];
        }
        x = f * x;
        p = f * p * f.transpose() + q;
        let yw = reference_wheel_distances(
            inc.distance_m[i],
            inc.heading_change_rad[i],
            track_width_m,
            wheelbase_m,
        );
        for k in 0..4 {
            y[k] += yw[k];
        }
        let nu = SVector::<f64, 4>::from_fn(|k, _| y[k] - x[k]);
        update(&mut x, &mut p, nu, &h, &r, f64::INFINITY);
        used += 1;
        distance_used += inc.distance_m[i];
        let t = iv.epochs_s[i + 1];
        if t >= next_history {
            history.push((t, to_core_order(&[x[4], x[5], x[6], x[7]])));
            next_history = t + 10.0;
        }
    }
    if used < 50 {
        return Err(Error::invalid(
            "wheel calibration",
            format!(
                "only {used} ABS intervals overlap the reference while driving faster than {min_speed:.2} m/s; \
                 need at least 50 (check that the reference and ABS times cover the same drive)"
            ),
        ));
    }
    let sf_thesis = [x[4], x[5], x[6], x[7]];
    let sigma_thesis = [p[(4, 4)].sqrt(), p[(5, 5)].sqrt(), p[(6, 6)].sqrt(), p[(7, 7)].sqrt()];
    let sf = to_core_order(&sf_thesis);

    // Increment errors of the calibrated wheels against the reference (thesis fig. 6.13).
    let mut sum = [0.0; 4];
    let mut sum2 = [0.0; 4];
    let (mut rear_sum, mut rear_sum2) = (0.0, 0.0);
    for i in (0..iv.len()).filter(|&i| usable(i)) {
        let yw = to_core_order(&reference_wheel_distances(
            inc.distance_m[i],
            inc.heading_change_rad[i],
            track_width_m,
            wheelbase_m,
        ));
        for w in 0..4 {
            let e = sf[w] * iv.pulses[i][w] - yw[w];
            sum[w] += e;
            sum2[w] += e * e;
        }
        let rear = 0.5 * (sf[wheel::BR] * iv.pulses[i][wheel::BR] + sf[wheel::BL] * iv.pulses[i][wheel::BL]);
        let e = rear - inc.distance_m[i];
        rear_sum += e;
        rear_sum2 += e * e;
    }
    let n = used as f64;
    let mean: [f64; 4] = std::array::from_fn(|w| sum[w] / n);
    let sigma: [f64; 4] = std::array::from_fn(|w| (sum2[w] / n - mean[w] * mean[w]).max(0.0).sqrt());
    let rear_sigma = (rear_sum2 / n - (rear_sum / n).powi(2)).max(0.0).sqrt();

    let (eq619, observed) = threshold_speeds(iv, inc, &sf);
    Ok(Calibration {
        scale_factor_m_per_pulse: sf,
        scale_factor_sigma_m_per_pulse: to_core_order(&sigma_thesis),
        increment_error_mean_m: mean,
        increment_error_sigma_m: sigma,
        rear_increment_error_sigma_m: rear_sigma,
        threshold_speed_eq_6_19_mps: eq619,
        observed_cutoff_speed_mps: observed,
        threshold_speed_mps: observed.map_or(eq619, |o| o.max(eq619)),
        intervals_used: used,
        distance_used_m: distance_used,
        history,
    })
}

fn to_core_order(thesis: &[f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (k, &w) in THESIS_ORDER.iter().enumerate() {
        out[w] = thesis[k];
    }
    out
}

/// Eq. 6.19 (one pulse per sampling interval: `v = SF_rear/Δt` with the median Δt) and
/// the observed cut-off: the median reference speed where the rear wheels stop or start
/// counting at the ends of silent runs of at least [`MIN_SILENCE_S`] (a stop or a
/// crawl, not one empty interval between pulses) while the reference still moves.
fn threshold_speeds(iv: &WheelIntervals, inc: &ReferenceIncrements, sf: &[f64; 4]) -> (f64, Option<f64>) {
    let mut dts: Vec<f64> = (0..iv.len()).map(|i| iv.dt_s(i)).collect();
    dts.sort_by(f64::total_cmp);
    let dt_median = dts[dts.len() / 2];
    let eq619 = 0.5 * (sf[wheel::BR] + sf[wheel::BL]) / dt_median;
    let rear_still = |i: usize| iv.pulses[i][wheel::BR] == 0.0 && iv.pulses[i][wheel::BL] == 0.0;
    let mut speeds = Vec::new();
    let mut push = |a: usize, b: usize| {
        // The transition lies between intervals a and b: their mean speed.
        let s = 0.5 * (inc.speed_mps[a] + inc.speed_mps[b]);
        if s.is_finite() && s > 0.02 {
            speeds.push(s);
        }
    };
    let mut i = 0;
    while i < iv.len() {
        if !rear_still(i) {
            i += 1;
            continue;
        }
        let start = i;
        while i < iv.len() && rear_still(i) {
            i += 1;
        }
        if iv.epochs_s[i] - iv.epochs_s[start] >= MIN_SILENCE_S {
            if start > 0 {
                push(start - 1, start);
            }
            if i < iv.len() {
                push(i - 1, i);
            }
        }
    }
    if speeds.len() < 2 {
        return (eq619, None);
    }
    speeds.sort_by(f64::total_cmp);
    (eq619, Some(speeds[speeds.len() / 2]))
}
