//! Integration of ABS and accelerometer (thesis §6.3, eq. 6.20–6.53, appendix 2): a
//! 4-state Kalman filter over `[Δd, Δv, B, S]` — the errors of the accelerometer-derived
//! cumulative distance and speed, the accelerometer bias and its scale-factor error —
//! updated by the ABS distance and speed above the threshold speed, the accelerometer
//! alone bridging the gaps below it. A Rauch–Tung–Striebel pass smooths the result.
//!
//! Beyond the thesis (whose gap bridging failed, §6.3.4): the smoother ties each gap to
//! the ABS speeds on both sides, a gap-local bias absorbs the pitch error there, and
//! the physical bounds of a gap (speed in `[0, threshold]`, standstill when the speed
//! is nil) enter as pseudo-measurements in repeated passes wherever the previous
//! smoothed solution broke them. A gap longer than a minute is taken as a stop from the
//! start ([`AccelTuning::stop_after_s`]): no bound holds the speed at zero there.

use crate::heading::G_MPS2;
mod pass;

use pass::{one_pass, Buffers, Pass};
use serde::Serialize;

/// Tuning of the ABS + accelerometer filter. Process noises are densities (per √s) so
/// that the filter behaves the same at any epoch rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelTuning {
    /// σ of an ABS cumulative distance, m (eq. 6.61: 0.0185, half a pulse).
    pub abs_distance_sigma_m: f64,
    /// σ of an ABS speed, m/s (eq. 6.61: 0.185, half a pulse per 0.1 s).
    pub abs_speed_sigma_mps: f64,
    /// Initial σ of `[Δd, Δv, B, S]` (eq. 6.62: 0.8 each).
    pub initial_sigma: [f64; 4],
    /// Velocity random walk of the accelerometer (vibration and noise), m/s/√s.
    pub velocity_noise_mps_rts: f64,
    /// Bias random walk, m/s²/√s.
    pub bias_noise_mps2_rts: f64,
    /// Scale-error random walk, 1/√s.
    pub scale_noise_rts: f64,
    /// Threshold speed of the wheels, m/s: in a gap the speed is kept within `[0, this]`.
    pub threshold_speed_mps: f64,
    /// Extra uncertainty of the bias at each end of a gap, m/s²: inside a gap the
    /// pitch is interpolated, and a pitch error δ acts as a bias `g·δ` there (0.2° →
    /// 0.034 m/s²); the smoother estimates it from the ABS speeds on both sides.
    pub gap_bias_sigma_mps2: f64,
    /// In a gap, where the smoothed speed of the previous pass is below this, the van is
    /// taken to stand still (zero-velocity update). `None` never assumes a standstill;
    /// a crawl below the threshold keeps its speed, so it is not mistaken for a stop.
    pub still_below_mps: Option<f64>,
    /// An ABS gap longer than this, s, is a stop: the van stands in it except within
    /// [`GAP_EDGE_S`] of a side where the wheels turn (zero-velocity updates). Without
    /// pulses the speed is known only to lie in `[0, threshold]`, and over minutes the
    /// accelerometer's bias walk lifts it to the threshold: a van parked for 45 minutes
    /// at the end of a drive rolled on for a kilometre. A crawl below 1.3 km/h lasting
    /// longer than this is what it gives up. `None`: gaps of any length are bridged.
    pub stop_after_s: Option<f64>,
}

impl AccelTuning {
    /// The thesis's tuning (eq. 6.61–6.63; the process noise of eq. 6.63 was per 0.01 s
    /// step of the 100 Hz filter and is converted to densities here).
    pub fn thesis(threshold_speed_mps: f64) -> Self {
        AccelTuning {
            abs_distance_sigma_m: 0.0185,
            abs_speed_sigma_mps: 0.185,
            initial_sigma: [0.8; 4],
            velocity_noise_mps_rts: 0.05 / 0.01f64.sqrt(),
            bias_noise_mps2_rts: 0.00005 / 0.01f64.sqrt(),
            scale_noise_rts: 0.00005 / 0.01f64.sqrt(),
            threshold_speed_mps,
            gap_bias_sigma_mps2: G_MPS2 * 0.2f64.to_radians(),
            still_below_mps: None,
            stop_after_s: None,
        }
    }

    /// Defaults from a MEMS accelerometer's specification: noise density 0.005 m/s²/√Hz
    /// (≈ 0.05 m/s² RMS at 100 Hz, five times the thesis's stationary ARMA noise of
    /// table 6.10 for the vibration of a slowly rolling van — the accelerometer matters
    /// only below the threshold speed, where the ABS is silent), bias instability
    /// ≈ 1e-4 m/s² per √s, scale stability 1e-5 per √s; ABS noise of eq. 6.61.
    pub fn from_specs(threshold_speed_mps: f64) -> Self {
        AccelTuning {
            abs_distance_sigma_m: 0.0185,
            abs_speed_sigma_mps: 0.185,
            initial_sigma: [0.05, 0.5, 0.1, 0.05],
            velocity_noise_mps_rts: 0.005,
            bias_noise_mps2_rts: 1e-4,
            scale_noise_rts: 1e-5,
            threshold_speed_mps,
            gap_bias_sigma_mps2: G_MPS2 * 0.2f64.to_radians(),
            still_below_mps: Some(0.05),
            stop_after_s: Some(60.0),
        }
    }
}

/// What the filter did in one ABS gap (no pulses: below the threshold speed or still).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GapReport {
    /// Last epoch with pulses before the gap, GPS s.
    pub start_s: f64,
    /// First epoch with pulses after it, GPS s.
    pub end_s: f64,
    /// Distance the accelerometer bridged (smoothed), m.
    pub bridged_distance_m: f64,
    /// σ of that distance, m.
    pub bridged_sigma_m: f64,
    /// Highest speed inside the gap (smoothed), m/s.
    pub max_speed_mps: f64,
    /// Epochs where the speed had to be held inside `[0, threshold]`.
    pub speed_bound_updates: usize,
    /// Epochs of the gap at which the van was taken to stand still.
    pub still_epochs: usize,
    /// Time the van stood still in the gap, s.
    pub still_s: f64,
}

/// Output of [`abs_accel_filter`], per epoch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AccelFilterOutput {
    /// Corrected cumulative distance from the first epoch, m.
    pub distance_m: Vec<f64>,
    /// Corrected speed, m/s.
    pub speed_mps: Vec<f64>,
    /// σ of the cumulative distance, m.
    pub distance_sigma_m: Vec<f64>,
    /// Estimated accelerometer bias, m/s².
    pub bias_mps2: Vec<f64>,
    /// Estimated accelerometer scale error (fraction).
    pub scale_error: Vec<f64>,
    /// What happened in every gap.
    pub gaps: Vec<GapReport>,
}

impl AccelFilterOutput {
    /// Distance increments per interval, m.
    pub fn increments_m(&self) -> Vec<f64> {
        self.distance_m.windows(2).map(|w| w[1] - w[0]).collect()
    }
}

/// Inputs of [`abs_accel_filter`], per interval `i` between epochs `i` and `i+1`.
#[derive(Debug, Clone, Copy)]
pub struct AccelInputs<'a> {
    /// Common epochs, s.
    pub epochs_s: &'a [f64],
    /// ABS distance per interval (calibrated rear-axle distance), m.
    pub abs_distance_m: &'a [f64],
    /// Whether the wheels counted pulses in the interval.
    pub abs_live: &'a [bool],
    /// ∫ f_x dt per interval (accelerometer, sign applied), m/s.
    pub fx_dv_mps: &'a [f64],
    /// Pitch at every epoch, rad (for the gravity term `g·sin(pitch)`, eq. 6.3).
    pub pitch_rad: &'a [f64],
}

/// Time at each side of a long gap ([`AccelTuning::stop_after_s`]) left to the
/// accelerometer, s: braking from the threshold speed to a stop, or starting off, takes
/// under a second at 0.5 m/s².
pub const GAP_EDGE_S: f64 = 5.0;

/// Passes of bound enforcement (each adds pseudo-measurements where the last broke a bound).
const MAX_PASSES: usize = 8;
/// A bound counts as broken beyond this margin, m/s.
const BOUND_MARGIN_MPS: f64 = 0.02;

/// Runs the filter forward over the epochs and smooths it backwards, repeating while the
/// smoothed speed breaks the bounds of a gap.
pub fn abs_accel_filter(inp: &AccelInputs, tuning: &AccelTuning) -> AccelFilterOutput {
    let n = inp.epochs_s.len();
    let mut targets: Vec<Option<f64>> = vec![None; n];
    let mut still: Vec<bool> = vec![false; n];
    if let Some(stop_after_s) = tuning.stop_after_s {
        for k in long_gap_stops(inp, stop_after_s) {
            targets[k] = Some(0.0);
            still[k] = true;
        }
    }
    let mut buffers = Buffers::default();
    let mut pass = one_pass(inp, tuning, &targets, &mut buffers);
    for _ in 1..MAX_PASSES {
        let mut changed = false;
        for k in 1..n {
            if inp.abs_live[k - 1] || targets[k].is_some() {
                continue;
            }
            let v = pass.speed_mps[k];
            let t = if tuning.still_below_mps.is_some_and(|a| v.abs() < a) {
                still[k] = true;
                Some(0.0)
            } else if v < -BOUND_MARGIN_MPS {
                Some(0.0)
            } else if v > tuning.threshold_speed_mps + BOUND_MARGIN_MPS {
                Some(tuning.threshold_speed_mps)
            } else {
                None
            };
            if t.is_some() {
                targets[k] = t;
                changed = true;
            }
        }
        if !changed {
            break;
        }
        pass = one_pass(inp, tuning, &targets, &mut buffers);
    }
    report(inp, pass, &targets, &still)
}

/// The epochs at which the van stands in the gaps longer than `stop_after_s`: all but
/// those within [`GAP_EDGE_S`] of a side where pulses resume (a gap that runs to the
/// start or end of the log has no such side there: the log starts or ends at a stop).
fn long_gap_stops(inp: &AccelInputs, stop_after_s: f64) -> Vec<usize> {
    let (t, live) = (inp.epochs_s, inp.abs_live);
    let n = t.len();
    let mut out = Vec::new();
    let mut i = 0;
    while i + 1 < n {
        if live[i] {
            i += 1;
            continue;
        }
        // Intervals i..j have no pulses: epochs i..=j bound the gap.
        let mut j = i;
        while j + 1 < n && !live[j] {
            j += 1;
        }
        if t[j] - t[i] > stop_after_s {
            let from = if i == 0 { t[0] } else { t[i] + GAP_EDGE_S };
            let to = if j == n - 1 { t[j] } else { t[j] - GAP_EDGE_S };
            out.extend((i + 1..j).filter(|&k| t[k] >= from && t[k] <= to));
        }
        i = j;
    }
    out
}

fn report(inp: &AccelInputs, pass: Pass, targets: &[Option<f64>], still: &[bool]) -> AccelFilterOutput {
    let mut gaps = Vec::with_capacity(pass.gaps.len());
    for &(s, e, var) in &pass.gaps {
        let max_speed = pass.speed_mps[s..=e].iter().cloned().fold(0.0, f64::max);
        let bounds = (s + 1..=e).filter(|&k| targets[k].is_some() && !still[k]).count();
        let still_epochs = (s + 1..=e).filter(|&k| still[k]).count();
        let still_s = (s + 1..=e).filter(|&k| still[k]).map(|k| inp.epochs_s[k] - inp.epochs_s[k - 1]).sum();
        gaps.push(GapReport {
            start_s: inp.epochs_s[s],
            end_s: inp.epochs_s[e],
            bridged_distance_m: pass.distance_m[e] - pass.distance_m[s],
            bridged_sigma_m: var.max(0.0).sqrt(),
            max_speed_mps: max_speed,
            speed_bound_updates: bounds,
            still_epochs,
            still_s,
        });
    }
    AccelFilterOutput {
        distance_m: pass.distance_m,
        speed_mps: pass.speed_mps,
        distance_sigma_m: pass.distance_sigma_m,
        bias_mps2: pass.bias_mps2,
        scale_error: pass.scale_error,
        gaps,
    }
}

#[cfg(test)]
mod tests;
