//! The IMU stream on the common epochs: interval integrals of the yaw rate and of the
//! forward specific force.

use crate::resample::{check_increasing, integrals_at};
use trasse_core::stream::ImuSample;
use trasse_core::{Error, Result};

/// IMU integrals over the intervals between common epochs.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuIntervals {
    /// Integral of the yaw rate over interval `i`, rad, positive counter-clockwise seen
    /// from above (bias and pitch not yet corrected).
    pub yaw_ccw_rad: Vec<f64>,
    /// Integral of the forward specific force over interval `i`, m/s (gravity not yet
    /// removed).
    pub fx_dv_mps: Vec<f64>,
    /// Whether interval `i` lies inside the IMU's time span.
    pub covered: Vec<bool>,
}

/// Checks the IMU samples (GPS time set, increasing) and integrates the yaw rate and
/// forward specific force over every interval of `epochs_s` (exact for the linearly
/// interpolated signal, eq. 6.2). Intervals outside the IMU span get zeros and
/// `covered = false`. The samples are expected as `trasse-import` delivers them: in the
/// contract's axes, the van's `gyro_sign`/`accel_sign` already applied.
pub fn imu_intervals(imu: &[ImuSample], epochs_s: &[f64]) -> Result<ImuIntervals> {
    if imu.len() < 2 {
        return Err(Error::invalid("IMU stream", format!("needs at least 2 samples, got {}", imu.len())));
    }
    if let Some(k) = imu.iter().position(|s| !s.time_s.is_finite()) {
        return Err(Error::invalid(
            "IMU time",
            format!(
                "sample {k} has no GPS time; synchronise the IMU (MPEVENT/POSEVENT or [sync] in drive.toml)"
            ),
        ));
    }
    let times: Vec<f64> = imu.iter().map(|s| s.time_s).collect();
    check_increasing("IMU", &times)?;
    let [gz, fx] =
        integrals_at(&times, |k| [imu[k].rate_deg_s[2].to_radians(), imu[k].accel_mps2[0]], epochs_s);
    let n = epochs_s.len().saturating_sub(1);
    let mut out =
        ImuIntervals { yaw_ccw_rad: vec![0.0; n], fx_dv_mps: vec![0.0; n], covered: vec![false; n] };
    for i in 0..n {
        let (g0, g1, f0, f1) = (gz[i], gz[i + 1], fx[i], fx[i + 1]);
        if g0.is_finite() && g1.is_finite() {
            out.yaw_ccw_rad[i] = g1 - g0;
            out.fx_dv_mps[i] = f1 - f0;
            out.covered[i] = true;
        }
    }
    Ok(out)
}

/// Statistics of the raw yaw-rate samples inside a time window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateStats {
    /// Mean yaw rate, rad/s, CCW.
    pub mean_rad_s: f64,
    /// Sample standard deviation of the yaw rate, rad/s (0 for a single sample).
    pub std_rad_s: f64,
    /// Number of samples.
    pub samples: usize,
    /// Mean interval between the samples, s (0 for a single sample).
    pub interval_s: f64,
}

/// Mean and spread of the raw yaw-rate samples inside `[start_s, end_s]`; `None`
/// without a sample. Two passes (mean, then squared deviations) keep the variance exact
/// next to a mean of 0.2 °/s.
pub fn yaw_rate_stats(imu: &[ImuSample], start_s: f64, end_s: f64) -> Option<RateStats> {
    let lo = imu.partition_point(|s| s.time_s < start_s);
    let hi = imu.partition_point(|s| s.time_s <= end_s);
    if hi <= lo {
        return None;
    }
    let w = &imu[lo..hi];
    let n = w.len();
    let mean = w.iter().map(|s| s.rate_deg_s[2].to_radians()).sum::<f64>() / n as f64;
    let (std, interval) = if n > 1 {
        let ss: f64 = w.iter().map(|s| (s.rate_deg_s[2].to_radians() - mean).powi(2)).sum();
        ((ss / (n - 1) as f64).sqrt(), (w[n - 1].time_s - w[0].time_s) / (n - 1) as f64)
    } else {
        (0.0, 0.0)
    };
    Some(RateStats { mean_rad_s: mean, std_rad_s: std, samples: n, interval_s: interval })
}
