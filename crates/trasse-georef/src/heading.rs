//! Heading from the single-axis gyro (thesis §6.4): bias from the stationary periods
//! (found from the wheels), pitch correction `ψ̇ = ω_z / cos(pitch)`, integration; and
//! the pitch itself from the accelerometer and the wheels when no reference gives it.

use crate::imu::{yaw_rate_stats, ImuIntervals};
use crate::resample::Walk;
use crate::wheels::Period;
use serde::Serialize;
use trasse_core::stream::ImuSample;

/// Standard gravity, m/s².
pub const G_MPS2: f64 = 9.806_65;

/// One stationary gyro-bias estimate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BiasSample {
    /// Middle of the stationary period, GPS s.
    pub time_s: f64,
    /// Mean yaw rate while still (bias plus the Earth rate's vertical part), rad/s, CCW.
    pub bias_rad_s: f64,
    /// Number of IMU samples averaged.
    pub samples: usize,
    /// Length of the period, s.
    pub duration_s: f64,
    /// Standard error of the mean, rad/s: the samples' spread / √n (white rate noise).
    pub sigma_rad_s: f64,
    /// Angle random walk the samples show, rad/√s: their spread × √(sample interval).
    pub angle_random_walk_rad_rts: f64,
}

/// Gyro bias over the drive: the stationary estimates, linearly interpolated between
/// them and held constant before the first and after the last.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct GyroBias {
    /// Estimates in time order.
    pub samples: Vec<BiasSample>,
}

impl GyroBias {
    /// The gyro's angle random walk measured at the stops, rad/√s: the sample spreads
    /// pooled over all periods (weighted by their samples); `None` without a period.
    pub fn angle_random_walk_rad_rts(&self) -> Option<f64> {
        let n: usize = self.samples.iter().map(|b| b.samples).sum();
        (n > 0).then(|| {
            let s: f64 =
                self.samples.iter().map(|b| b.samples as f64 * b.angle_random_walk_rad_rts.powi(2)).sum();
            (s / n as f64).sqrt()
        })
    }

    /// Bias at time `t_s`, rad/s (0 without any stationary period).
    pub fn at(&self, t_s: f64) -> f64 {
        let s = &self.samples;
        match s.len() {
            0 => 0.0,
            1 => s[0].bias_rad_s,
            _ => {
                if t_s <= s[0].time_s {
                    return s[0].bias_rad_s;
                }
                if t_s >= s[s.len() - 1].time_s {
                    return s[s.len() - 1].bias_rad_s;
                }
                let k = s.partition_point(|b| b.time_s <= t_s);
                let (a, b) = (&s[k - 1], &s[k]);
                a.bias_rad_s + (b.bias_rad_s - a.bias_rad_s) * (t_s - a.time_s) / (b.time_s - a.time_s)
            }
        }
    }
}

/// Averages the raw yaw rate over each stationary period (§6.4: "the bias drift is
/// estimated from averaged gyro measurements while the vehicle is stationary"). The
/// average contains the Earth rate's vertical component `Ω·sin φ`, which is exactly what
/// must be removed for a heading relative to north. The spread of the samples gives
/// each estimate's standard error and the gyro's white noise (angle random walk).
/// Periods with fewer than `min_samples` IMU samples (at least 2) are skipped.
pub fn gyro_bias_from_stationary(imu: &[ImuSample], periods: &[Period], min_samples: usize) -> GyroBias {
    let samples = periods
        .iter()
        .filter_map(|p| {
            let r = yaw_rate_stats(imu, p.start_s, p.end_s)?;
            (r.samples >= min_samples.max(2)).then_some(BiasSample {
                time_s: 0.5 * (p.start_s + p.end_s),
                bias_rad_s: r.mean_rad_s,
                samples: r.samples,
                duration_s: p.duration_s(),
                sigma_rad_s: r.std_rad_s / (r.samples as f64).sqrt(),
                angle_random_walk_rad_rts: r.std_rad_s * r.interval_s.sqrt(),
            })
        })
        .collect();
    GyroBias { samples }
}

/// Pitch (rad, nose up) at every epoch from the accelerometer and the wheels: the
/// forward specific force is `f_x = a + g·sin(pitch)` (pipeline.md §2, eq. 6.3), and the
/// wheels give `a`. Both are averaged over `±window_s` around each epoch:
/// `sin(pitch) = (mean f_x − Δv/Δt)/g`, with `v` from the cumulative distance
/// `cum_dist_m` over the same window. An accelerometer bias `b` shows up as a constant
/// pitch offset `b/g` (≈ 0.1° for 0.02 m/s²), harmless for the `cos(pitch)` reductions.
///
/// Where the wheels do not count (`live[i]` false: standing, or crawling below the
/// threshold speed) they do not know the acceleration, so epochs whose windows touch
/// such an interval take the mean of the nearest good pitch on either side, constant
/// across the gap (held at the ends): the road's pitch changes little over the metres
/// of a stop, and a constant error is what the ABS + accelerometer filter's gap bias
/// absorbs (a ramp would not be).
pub fn pitch_from_accel_and_wheels(
    epochs_s: &[f64],
    cum_dist_m: &[f64],
    imu: &ImuIntervals,
    live: &[bool],
    window_s: f64,
) -> Vec<f64> {
    let n = epochs_s.len();
    if n < 3 {
        return vec![0.0; n];
    }
    // Cumulative ∫ f_x dt at the epochs.
    let mut cum_f = vec![0.0; n];
    for i in 1..n {
        cum_f[i] = cum_f[i - 1] + imu.fx_dv_mps[i - 1];
    }
    let t0 = epochs_s[0];
    let t1 = epochs_s[n - 1];
    // Every query below moves forward with the epoch: each keeps its own place in the
    // epochs instead of a binary search (eight per epoch).
    let at = |w: &mut Walk, series: &[f64], t: f64| w.interpolate(epochs_s, series, t.clamp(t0, t1));
    let speed = |w: &mut [Walk; 2], t: f64| -> f64 {
        let (a, b) = ((t - window_s).max(t0), (t + window_s).min(t1));
        match (at(&mut w[0], cum_dist_m, a), at(&mut w[1], cum_dist_m, b)) {
            (Some(da), Some(db)) if b > a => (db - da) / (b - a),
            _ => 0.0,
        }
    };
    // Dead intervals before each epoch, to test a window in O(1).
    let mut dead = vec![0usize; n];
    for i in 1..n {
        dead[i] = dead[i - 1] + usize::from(!live.get(i - 1).copied().unwrap_or(true) || !imu.covered[i - 1]);
    }
    let (mut lo_walk, mut hi_walk, mut fa_walk, mut fb_walk) =
        (Walk::default(), Walk::default(), Walk::default(), Walk::default());
    let (mut speed_a, mut speed_b) = ([Walk::default(); 2], [Walk::default(); 2]);
    let raw: Vec<Option<f64>> = (0..n)
        .map(|i| {
            let t = epochs_s[i];
            let (a, b) = ((t - window_s).max(t0), (t + window_s).min(t1));
            // The speeds at a and b reach another window further out.
            let lo = lo_walk.lower(epochs_s, (a - window_s).max(t0)).saturating_sub(1);
            let hi = hi_walk.upper(epochs_s, (b + window_s).min(t1)).min(n - 1);
            if b - a < 1e-6 || dead[hi] > dead[lo] {
                return None;
            }
            let (fa, fb) = (at(&mut fa_walk, &cum_f, a)?, at(&mut fb_walk, &cum_f, b)?);
            let f_mean = (fb - fa) / (b - a);
            let acc = (speed(&mut speed_b, b) - speed(&mut speed_a, a)) / (b - a);
            Some(((f_mean - acc) / G_MPS2).clamp(-0.5, 0.5).asin())
        })
        .collect();
    fill_gaps(&raw)
}

/// `None` runs between known values take the mean of both neighbours, held at the
/// ends; all zeros when nothing is known.
fn fill_gaps(raw: &[Option<f64>]) -> Vec<f64> {
    let known: Vec<usize> = (0..raw.len()).filter(|&i| raw[i].is_some()).collect();
    if known.is_empty() {
        return vec![0.0; raw.len()];
    }
    let mut out = Vec::with_capacity(raw.len());
    let mut k = 0usize;
    for i in 0..raw.len() {
        while k + 1 < known.len() && known[k + 1] <= i {
            k += 1;
        }
        let (a, va) = (known[k], raw[known[k]].unwrap_or(0.0));
        out.push(match raw[i] {
            Some(v) => v,
            None if i < a || k + 1 >= known.len() => va,
            None => {
                let vb = raw[known[k + 1]].unwrap_or(0.0);
                0.5 * (va + vb)
            }
        });
    }
    out
}

/// Heading (azimuth) change per interval from the gyro, rad, positive clockwise:
/// `Δψ = −(∫ω_z dt − b·Δt)/cos(pitch)` (§6.4 pitch correction; the minus turns the
/// counter-clockwise yaw rate into an azimuth change).
pub fn gyro_heading_increments(
    epochs_s: &[f64],
    imu: &ImuIntervals,
    bias: &GyroBias,
    pitch_rad: &[f64],
) -> Vec<f64> {
    (0..epochs_s.len().saturating_sub(1))
        .map(|i| {
            let dt = epochs_s[i + 1] - epochs_s[i];
            let tm = 0.5 * (epochs_s[i] + epochs_s[i + 1]);
            let pm = 0.5 * (pitch_rad[i] + pitch_rad[i + 1]);
            -(imu.yaw_ccw_rad[i] - bias.at(tm) * dt) / pm.cos()
        })
        .collect()
}

/// Running sum of increments from `start`: `out[0] = start`, `out[i+1] = out[i] + inc[i]`.
pub fn integrate(start: f64, increments: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(increments.len() + 1);
    let mut acc = start;
    out.push(acc);
    for d in increments {
        acc += d;
        out.push(acc);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn imu_sample(t: f64, wz_deg_s: f64, ax: f64) -> ImuSample {
        ImuSample {
            pc_time_s: t,
            time_s: t,
            rate_deg_s: [0.0, 0.0, wz_deg_s],
            accel_mps2: [ax, 0.0, -G_MPS2],
            temp_c: 20.0,
        }
    }

    #[test]
    fn bias_interpolates_between_stationary_periods() {
        let imu: Vec<ImuSample> = (0..10_000)
            .map(|i| {
                let t = i as f64 * 0.01;
                imu_sample(t, (0.01 + 0.0001 * t).to_degrees(), 0.0)
            })
            .collect();
        let periods = [Period { start_s: 0.0, end_s: 10.0 }, Period { start_s: 80.0, end_s: 90.0 }];
        let b = gyro_bias_from_stationary(&imu, &periods, 100);
        assert_eq!(b.samples.len(), 2);
        assert!((b.at(5.0) - 0.0105).abs() < 1e-9);
        assert!((b.at(45.0) - (0.01 + 0.0045)).abs() < 1e-9, "{}", b.at(45.0));
        assert!((b.at(200.0) - 0.0185).abs() < 1e-9);
    }

    #[test]
    fn stationary_spread_gives_standard_error_and_angle_random_walk() {
        // 30 s at 100 Hz: bias 0.2 °/s plus a deterministic ±0.05 °/s square wave, whose
        // spread is exactly 0.05 °/s (as white noise of that σ would be on average).
        let imu: Vec<ImuSample> = (0..3000)
            .map(|i| imu_sample(i as f64 * 0.01, 0.2 + if i % 2 == 0 { 0.05 } else { -0.05 }, 0.0))
            .collect();
        let b = gyro_bias_from_stationary(&imu, &[Period { start_s: 0.0, end_s: 30.0 }], 100);
        let s = &b.samples[0];
        assert!((s.bias_rad_s.to_degrees() - 0.2).abs() < 1e-12);
        let sd = 0.05 * (3000.0f64 / 2999.0).sqrt();
        assert!((s.sigma_rad_s.to_degrees() - sd / 3000f64.sqrt()).abs() < 1e-12, "{}", s.sigma_rad_s);
        // Angle random walk = σ·√Δt: 0.05 °/s × √0.01 s = 0.005 °/√s.
        let arw = b.angle_random_walk_rad_rts().unwrap().to_degrees();
        assert!((arw - sd * 0.1).abs() < 1e-9, "{arw}");
        assert_eq!(GyroBias::default().angle_random_walk_rad_rts(), None);
    }

    #[test]
    fn circle_heading_rate_and_pitch_correction() {
        // Constant CCW yaw of v/R on a 3° ramp: the body-z gyro sees ψ̇·cos(pitch).
        let (v, r, pitch) = (10.0f64, 250.0f64, 3f64.to_radians());
        let yaw = v / r;
        let imu: Vec<ImuSample> = (0..6001)
            .map(|i| imu_sample(i as f64 * 0.01, (yaw * pitch.cos()).to_degrees(), G_MPS2 * pitch.sin()))
            .collect();
        let epochs: Vec<f64> = (0..601).map(|i| i as f64 * 0.1).collect();
        let iv = crate::imu::imu_intervals(&imu, &epochs).unwrap();
        let cum: Vec<f64> = epochs.iter().map(|t| v * t * pitch.cos() / pitch.cos()).collect();
        let p = pitch_from_accel_and_wheels(&epochs, &cum, &iv, &vec![true; 600], 1.0);
        assert!(p.iter().all(|x| (x - pitch).abs() < 1e-9), "{:?}", &p[..3]);
        let inc = gyro_heading_increments(&epochs, &iv, &GyroBias::default(), &p);
        let h = integrate(1.0, &inc);
        // 60 s at v/R CCW: azimuth falls by 60·v/R.
        assert!((h[600] - (1.0 - 60.0 * yaw)).abs() < 1e-9, "{}", h[600]);
    }
}
