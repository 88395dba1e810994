//! Wheels, accelerometer and gyro on the common epochs (the ABS record times): the
//! inputs of dead reckoning, and the gyro-vs-wheels heading check (eq. 3.8).

use super::{GeorefOptions, PitchSource};
use crate::accel::{abs_accel_filter, AccelInputs, AccelTuning, GapReport};
use crate::heading::{
    gyro_bias_from_stationary, gyro_heading_increments, pitch_from_accel_and_wheels, GyroBias,
};
use crate::imu::imu_intervals;
use crate::resample::resample;
use crate::van::{scale_factors, validate, VanProfile};
use crate::wheels::{
    checked_wheel_intervals, rear_differential_heading, rear_distances, still_runs, wheel_distances, Period,
};
use serde::Serialize;
use trasse_core::stream::DriveStreams;
use trasse_core::{Error, Result};

/// Everything dead reckoning needs, on the common epochs (interval `i` between epochs
/// `i` and `i+1`).
#[derive(Debug, Clone, PartialEq)]
pub struct DeadReckoningData {
    /// Common epochs (ABS record times), GPS s.
    pub epochs_s: Vec<f64>,
    /// Distance along the ground (slope) per interval, m.
    pub slope_m: Vec<f64>,
    /// Horizontal ground distance per interval, m.
    pub ground_m: Vec<f64>,
    /// Height change per interval from the pitch, m.
    pub climb_m: Vec<f64>,
    /// Gyro azimuth change per interval (stationary bias and pitch corrected), rad;
    /// the rear-wheel differential heading when there is no IMU.
    pub dpsi_rad: Vec<f64>,
    /// Rear-wheel differential heading change per interval (eq. 3.8), rad.
    pub wheel_dpsi_rad: Vec<f64>,
    /// Whether the interval lies in a stationary period.
    pub still: Vec<bool>,
    /// Pitch per epoch, rad.
    pub pitch_rad: Vec<f64>,
    /// Speed per epoch, m/s.
    pub speed_mps: Vec<f64>,
    /// Stationary periods found from the wheels.
    pub stationary: Vec<Period>,
    /// Gyro bias estimates from them.
    pub gyro_bias: GyroBias,
    /// ABS gaps the accelerometer bridged.
    pub gaps: Vec<GapReport>,
    /// Accelerometer bias at the end, m/s² (`NaN` without the filter).
    pub accel_bias_mps2: f64,
    /// Whether an IMU was used for the heading.
    pub gyro_heading: bool,
    /// Things the user should know.
    pub warnings: Vec<String>,
}

/// Comparison of the gyro heading with the rear-wheel differential heading (eq. 3.8)
/// over 10 s windows of driving.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct HeadingCheck {
    /// Windows compared.
    pub windows: usize,
    /// RMS of the window heading-change differences, deg.
    pub rms_difference_deg: f64,
    /// Largest absolute difference, deg.
    pub max_difference_deg: f64,
    /// Wheels' window turn per gyro window turn, fitted by least squares together with
    /// a turn proportional to the distance (`w ≈ gain·g + rate·m`): about 1 when both
    /// measure the same turns, about −1 when the gyro's sign is wrong (`NaN`: too few
    /// windows).
    pub wheel_gain: f64,
    /// The distance-proportional part, deg per km: what a left/right difference of the
    /// rear wheels' scale factors turns them (0.1 % ≈ 33°/km with a 1.72 m track).
    pub wheel_turn_per_km_deg: f64,
    /// RMS of the gyro's window turns, deg: how much turning the gain rests on.
    pub rms_gyro_turn_deg: f64,
}

/// Wheels, accelerometer and gyro on the common epochs: the inputs of dead reckoning.
pub fn dead_reckoning_data(
    streams: &DriveStreams,
    van: &VanProfile,
    options: &GeorefOptions,
) -> Result<DeadReckoningData> {
    validate(van)?;
    let iv = checked_wheel_intervals(&streams.abs, van)?;
    let epochs = iv.epochs_s.clone();
    let n = epochs.len();
    let wd = wheel_distances(&iv, &scale_factors(van));
    let rear = rear_distances(&wd);
    let wheel_dpsi = rear_differential_heading(&wd, van.vehicle.track_width_m);
    let live: Vec<bool> = iv.pulses.iter().map(|p| p[2] != 0.0 || p[3] != 0.0).collect();
    let mut cum = vec![0.0; n];
    for i in 0..n - 1 {
        cum[i + 1] = cum[i] + rear[i];
    }
    let reference_pitch = || -> Option<Vec<f64>> {
        if streams.reference.len() < 2 {
            return None;
        }
        let t: Vec<f64> = streams.reference.iter().map(|r| r.time_s).collect();
        let p: Vec<f64> = streams.reference.iter().map(|r| r.pitch_rad).collect();
        let s = resample(&t, &p, &epochs);
        Some(s.into_iter().map(|v| if v.is_finite() { v } else { 0.0 }).collect())
    };

    let has_imu = streams.imu.len() >= 2;
    let imu = if has_imu { Some(imu_intervals(&streams.imu, &epochs)?) } else { None };
    let pitch = match (options.pitch, &imu) {
        (PitchSource::Reference, _) => reference_pitch().ok_or_else(|| {
            Error::invalid("pitch source", "the reference pitch needs a reference trajectory")
        })?,
        (PitchSource::Accelerometer, Some(imu)) => {
            pitch_from_accel_and_wheels(&epochs, &cum, imu, &live, 1.0)
        }
        (PitchSource::Accelerometer, None) => vec![0.0; n],
    };
    // Distances: the ABS + accelerometer filter, or the rear wheels alone.
    let (slope, speed, gaps, accel_bias, filter_speed) = match (&imu, options.use_accel_filter) {
        (Some(imu), true) => {
            let tuning =
                options.accel.unwrap_or_else(|| AccelTuning::from_specs(van.abs.threshold_speed_mps));
            let out = abs_accel_filter(
                &AccelInputs {
                    epochs_s: &epochs,
                    abs_distance_m: &rear,
                    abs_live: &live,
                    fx_dv_mps: &imu.fx_dv_mps,
                    pitch_rad: &pitch,
                },
                &tuning,
            );
            let ab = out.bias_mps2.last().copied().unwrap_or(f64::NAN);
            (out.increments_m(), out.speed_mps.clone(), out.gaps, ab, Some(out.speed_mps))
        }
        _ => (rear.clone(), wheel_speed(&epochs, &rear), Vec::new(), f64::NAN, None),
    };
    // Standing still: no wheel turns and (with the filter) no crawl either — a crawl
    // below the threshold on a curve turns the van, so it must not feed the gyro bias.
    let still_flags: Vec<bool> = (0..n - 1)
        .map(|i| {
            iv.is_still(i) && filter_speed.as_ref().is_none_or(|v| v[i].abs() < 0.05 && v[i + 1].abs() < 0.05)
        })
        .collect();
    let stationary = still_runs(&epochs, &still_flags, 2.0, 0.5);
    let in_still = |t: f64| {
        let k = stationary.partition_point(|p| p.end_s < t);
        k < stationary.len() && stationary[k].start_s <= t
    };
    let still: Vec<bool> = (0..n - 1).map(|i| in_still(0.5 * (epochs[i] + epochs[i + 1]))).collect();
    let mut warnings = Vec::new();
    let (dpsi, gyro_bias) = match &imu {
        Some(imu) => {
            let bias = gyro_bias_from_stationary(&streams.imu, &stationary, 100);
            let mut dpsi = gyro_heading_increments(&epochs, imu, &bias, &pitch);
            // Outside the IMU's span the wheels (eq. 3.8) are the only heading source.
            // That matters only while the wheels turn: a logger started before the IMU
            // at a standstill loses nothing.
            let mut uncovered_s = 0.0;
            for i in (0..n - 1).filter(|&i| !imu.covered[i]) {
                dpsi[i] = wheel_dpsi[i];
                if rear[i] > 0.0 {
                    uncovered_s += epochs[i + 1] - epochs[i];
                }
            }
            if uncovered_s >= 0.5 {
                warnings.push(format!(
                    "{uncovered_s:.1} s of driving lie outside the IMU's time span: heading from the rear wheels there"
                ));
            }
            (dpsi, bias)
        }
        None => {
            warnings
                .push("no IMU: heading from the rear wheels (eq. 3.8), ±1.2° per pulse of difference".into());
            (wheel_dpsi.clone(), GyroBias::default())
        }
    };
    let mut ground = Vec::with_capacity(n - 1);
    let mut climb = Vec::with_capacity(n - 1);
    for i in 0..n - 1 {
        let pm = 0.5 * (pitch[i] + pitch[i + 1]);
        ground.push(slope[i] * pm.cos());
        climb.push(slope[i] * pm.sin());
    }
    Ok(DeadReckoningData {
        epochs_s: epochs,
        slope_m: slope,
        ground_m: ground,
        climb_m: climb,
        dpsi_rad: dpsi,
        wheel_dpsi_rad: wheel_dpsi,
        still,
        pitch_rad: pitch,
        speed_mps: speed,
        stationary,
        gyro_bias,
        gaps,
        accel_bias_mps2: accel_bias,
        gyro_heading: has_imu,
        warnings,
    })
}

fn wheel_speed(epochs: &[f64], d: &[f64]) -> Vec<f64> {
    let n = epochs.len();
    (0..n)
        .map(|k| {
            let a = k.saturating_sub(1);
            let b = (k + 1).min(n - 1);
            if b > a {
                d[a..b].iter().sum::<f64>() / (epochs[b] - epochs[a])
            } else {
                0.0
            }
        })
        .collect()
}

/// Gyro vs rear-wheel heading changes over 10 s windows with the van moving.
pub fn heading_check(dr: &DeadReckoningData) -> HeadingCheck {
    let n = dr.dpsi_rad.len();
    let mut turns = Vec::new();
    let mut i = 0;
    while i < n {
        let t0 = dr.epochs_s[i];
        let mut j = i;
        let (mut g, mut w, mut moved) = (0.0, 0.0, 0.0);
        while j < n && dr.epochs_s[j + 1] - t0 <= 10.0 {
            g += dr.dpsi_rad[j];
            w += dr.wheel_dpsi_rad[j];
            moved += dr.slope_m[j].abs();
            j += 1;
        }
        if moved > 20.0 {
            turns.push((g.to_degrees(), w.to_degrees(), moved));
        }
        i = j.max(i + 1);
    }
    if turns.is_empty() {
        return HeadingCheck::default();
    }
    let count = turns.len() as f64;
    let sum = |f: &dyn Fn(f64, f64, f64) -> f64| turns.iter().map(|&(g, w, m)| f(g, w, m)).sum::<f64>();
    // Normal equations of w ≈ gain·g + rate·m.
    let (gg, gm, mm) = (sum(&|g, _, _| g * g), sum(&|g, _, m| g * m), sum(&|_, _, m| m * m));
    let (gw, mw) = (sum(&|g, w, _| g * w), sum(&|_, w, m| m * w));
    let det = gg * mm - gm * gm;
    let (gain, rate) = if turns.len() >= 3 && det > 1e-12 * gg * mm {
        ((gw * mm - gm * mw) / det, (gg * mw - gm * gw) / det)
    } else {
        (f64::NAN, f64::NAN)
    };
    HeadingCheck {
        windows: turns.len(),
        rms_difference_deg: (sum(&|g, w, _| (g - w).powi(2)) / count).sqrt(),
        max_difference_deg: turns.iter().fold(0.0f64, |acc, (g, w, _)| acc.max((g - w).abs())),
        wheel_gain: gain,
        wheel_turn_per_km_deg: rate * 1000.0,
        rms_gyro_turn_deg: (gg / count).sqrt(),
    }
}
