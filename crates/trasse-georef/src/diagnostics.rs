//! Accuracy of a trajectory against a known truth (a simulated drive's `truth.json`, a
//! reference INS): absolute horizontal RMS, heading RMS and the **shape error** — what
//! is left of the position error after removing its mean over every window of 60 s.
//!
//! The shape error is the measure of issue 16: a slowly wandering GNSS error moves a
//! whole arc without changing its radius, but one that bends the trajectory within the
//! length of an element changes the element. A constant offset over a window is
//! harmless to the geometry (every element is shifted alike), so the window's mean is
//! removed; what remains is the part that distorts curvature and length.

use crate::reference::unwrap_angles;
use crate::resample::Walk;
use serde::Serialize;
use trasse_core::angle::wrap_pi;
use trasse_core::Trajectory;

/// Window of the shape error, s (issue 16: 60 s ≈ 600 m at the survey speed, the length
/// of a long arc).
pub const SHAPE_WINDOW_S: f64 = 60.0;

/// Speed below which headings are not compared, m/s (a standing van's heading is the
/// gyro's alone and nothing a road element depends on).
pub const HEADING_MIN_SPEED_MPS: f64 = 1.0;

/// Accuracy figures of a trajectory against the truth.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Accuracy {
    /// Epochs compared (inside the truth's time span).
    pub epochs: usize,
    /// RMS of the horizontal position error, m.
    pub horizontal_rms_m: f64,
    /// Shape error: RMS of the horizontal error after removing its mean over every
    /// window of [`SHAPE_WINDOW_S`] ([`shape_rms_m`]), m.
    pub shape_rms_m: f64,
    /// RMS of the heading error while the truth moves faster than
    /// [`HEADING_MIN_SPEED_MPS`], degrees.
    pub heading_rms_deg: f64,
    /// Largest horizontal error, m.
    pub max_horizontal_m: f64,
}

/// Root mean square of `v` (0 for none).
pub fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// The shape error of a series of horizontal errors `(time_s, east_m, north_m)` in time
/// order: consecutive windows of `window_s` are cut from the first epoch on (a window
/// holds the epochs from its first to before `window_s` later), the mean error vector
/// of each is removed, and the RMS of the lengths of what remains is returned, m.
pub fn shape_rms_m(errors: &[(f64, f64, f64)], window_s: f64) -> f64 {
    let mut sum2 = 0.0;
    let mut count = 0usize;
    let mut start = 0usize;
    while start < errors.len() {
        let t0 = errors[start].0;
        let end = start + errors[start..].partition_point(|e| e.0 - t0 < window_s);
        let w = &errors[start..end.max(start + 1)];
        let k = w.len() as f64;
        let me = w.iter().map(|e| e.1).sum::<f64>() / k;
        let mn = w.iter().map(|e| e.2).sum::<f64>() / k;
        sum2 += w.iter().map(|e| (e.1 - me).powi(2) + (e.2 - mn).powi(2)).sum::<f64>();
        count += w.len();
        start += w.len();
    }
    (sum2 / count.max(1) as f64).sqrt()
}

/// Compares `t` with `truth` (both in the same grid, headings grid azimuths) at the
/// epochs of `t` inside the truth's time span, the truth interpolated linearly.
pub fn compare(t: &Trajectory, truth: &Trajectory) -> Accuracy {
    let tt: Vec<f64> = truth.epochs.iter().map(|e| e.time_s).collect();
    let te: Vec<f64> = truth.epochs.iter().map(|e| e.easting_m).collect();
    let tn: Vec<f64> = truth.epochs.iter().map(|e| e.northing_m).collect();
    let tv: Vec<f64> = truth.epochs.iter().map(|e| e.speed_mps).collect();
    let th = unwrap_angles(&truth.epochs.iter().map(|e| e.heading_rad).collect::<Vec<_>>());
    let mut errors = Vec::with_capacity(t.epochs.len());
    let mut heading = Vec::new();
    let mut at = Walk::default();
    for ep in &t.epochs {
        let (Some(e), Some(n)) = (at.interpolate(&tt, &te, ep.time_s), at.interpolate(&tt, &tn, ep.time_s))
        else {
            continue;
        };
        errors.push((ep.time_s, ep.easting_m - e, ep.northing_m - n));
        let fast = at.interpolate(&tt, &tv, ep.time_s).is_some_and(|v| v > HEADING_MIN_SPEED_MPS);
        if fast && ep.heading_rad.is_finite() {
            if let Some(h) = at.interpolate(&tt, &th, ep.time_s) {
                heading.push(wrap_pi(ep.heading_rad - h).to_degrees());
            }
        }
    }
    let horizontal: Vec<f64> = errors.iter().map(|e| e.1.hypot(e.2)).collect();
    Accuracy {
        epochs: errors.len(),
        horizontal_rms_m: rms(&horizontal),
        shape_rms_m: shape_rms_m(&errors, SHAPE_WINDOW_S),
        heading_rms_deg: rms(&heading),
        max_horizontal_m: horizontal.iter().copied().fold(0.0, f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_removes_each_windows_mean_only() {
        // A constant offset per window has no shape; a ramp within a window has.
        let offsets: Vec<(f64, f64, f64)> =
            (0..1200).map(|i| (i as f64 * 0.1, if i < 600 { 3.0 } else { -2.0 }, 1.0)).collect();
        assert!(shape_rms_m(&offsets, 60.0) < 1e-12);
        // 0..1 m linearly over each 60 s window: the residual is uniform on ±0.5, RMS 1/√12.
        let ramp: Vec<(f64, f64, f64)> =
            (0..1200).map(|i| (i as f64 * 0.1, (i % 600) as f64 / 600.0, 0.0)).collect();
        let s = shape_rms_m(&ramp, 60.0);
        assert!((s - 12f64.sqrt().recip()).abs() < 2e-3, "{s}");
        // One window over everything: the ramp's two halves no longer cancel.
        assert!(shape_rms_m(&ramp, 1000.0) > 0.28);
        assert_eq!(shape_rms_m(&[], 60.0), 0.0);
    }
}
