//! GNSS fusion (beyond the thesis, pipeline.md §2): an error-state Kalman filter over
//! `[E, N, ψ, b_g, s, g_E, g_N, s_g]` — grid position, grid heading, residual gyro bias,
//! odometer scale error, the slowly wandering GNSS error and the gyro's scale-factor
//! error (observable across large turns: a MEMS gyro's 0.5 % over a U-turn's 400° of
//! turning is 2°, which turned the way back of a simulated there-and-back drive 13 m
//! off without the state) — driven by dead reckoning
//! (eq. 3.10–3.11 with the midpoint heading, ground distances reduced to the horizontal
//! and to the grid through the scale factor), updated by NMEA fixes
//! weighted by HDOP and fix quality, innovation-gated, then smoothed by a
//! Rauch–Tung–Striebel backward pass. The error state is folded into the nominal after
//! every update, so the linearisation point is always the best estimate (an EKF on the
//! total state); the smoother runs on the stored linearisations.
//!
//! The heading state is the *grid* heading: a gyro (Earth rate removed with its bias)
//! senses the rotation about the local vertical, which is zero along a geodesic, and a
//! geodesic is a straight grid line to far below the gyro's noise over a drive (the
//! arc-to-chord correction of a transverse Mercator grid is < 1e-6 rad per km). The
//! *true* azimuth of a geodesic turns by the change of the meridian convergence γ
//! instead, so integrating the gyro into a true heading and subtracting the local γ
//! would bend the path by Δγ (≈ 0.01° per km of east–west travel at 48° N). The
//! convergence therefore enters once, where a true heading starts the filter.
//!
//! Without GNSS updates the same propagation is plain dead reckoning with its growing σ.

pub mod align;
mod gnss_model;
pub mod height;
mod propagate;
mod store;

use crate::gnss::{GnssMeasurement, GnssTuning};
use crate::grid::GridModel;
use crate::heading::BiasSample;
use crate::kalman::{rts_each_by, update};
pub use gnss_model::GnssEstimate;
use nalgebra::{SMatrix, SVector};
use propagate::propagate;
use serde::Serialize;
use store::Steps;
use trasse_core::Result;

type VS = SVector<f64, NS>;
type MS = SMatrix<f64, NS, NS>;

const E: usize = 0;
const N: usize = 1;
const PSI: usize = 2;
const BIAS: usize = 3;
const SCALE: usize = 4;
const GE: usize = 5;
const GN: usize = 6;
const GS: usize = 7;
/// Number of states.
const NS: usize = 8;

/// Noise of the dead-reckoning sensors, from their specifications.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DrNoise {
    /// Gyro angle random walk, deg/√s, for drives without a stationary period to measure
    /// it on (the pipeline takes the one the stops show,
    /// [`crate::heading::GyroBias::angle_random_walk_rad_rts`]). Default: the MotionPak
    /// data-sheet bound, output noise ≤ 0.01 °/s/√Hz (thesis table 6.1).
    pub gyro_arw_deg_rts: f64,
    /// Gyro bias instability as a random walk, deg/s/√s. Default: the residual drift the
    /// thesis found after the stationary bias correction, ≈ 0.0025 °/s over its
    /// 20-minute drive (§6.4 results; abstract and ch. 7: "a drift of about 0.0025 °/s"),
    /// taken as the 1σ change of the bias over 1200 s: 0.0025/√1200.
    pub gyro_bias_rw_deg_s_rts: f64,
    /// σ of the gyro bias left after the stationary estimate before the first stationary
    /// period anchors it, deg/s.
    pub gyro_bias_sigma_deg_s: f64,
    /// σ of the gyro bias when the drive has no stationary period to estimate it, deg/s
    /// (a MEMS gyro's turn-on bias; the fusion then estimates it from GNSS).
    pub gyro_bias_unknown_sigma_deg_s: f64,
    /// σ of the odometer scale error at the start (nominal scale factors ±0.3 %).
    pub odometer_scale_sigma: f64,
    /// Prior σ of the yaw gyro's scale-factor error, a constant the pilot pass
    /// estimates (a MEMS gyro's is 0.1–1 %; over a U-turn the data outweigh the prior:
    /// 0.5 % came out as 0.42–0.52 %).
    pub gyro_scale_sigma: f64,
    /// Odometer scale random walk, 1/√s (tyre warm-up, pressure).
    pub odometer_scale_rw_rts: f64,
    /// σ of one distance increment (pulse quantisation of the rear-axle mean), m.
    pub distance_sigma_m: f64,
    /// Position random walk (lateral slip, lever arms, unmodelled motion), m/√s.
    pub position_rw_m_rts: f64,
}

impl Default for DrNoise {
    fn default() -> Self {
        DrNoise {
            gyro_arw_deg_rts: 0.01,
            gyro_bias_rw_deg_s_rts: 0.0025 / 1200f64.sqrt(),
            gyro_bias_sigma_deg_s: 0.005,
            gyro_bias_unknown_sigma_deg_s: 0.5,
            odometer_scale_sigma: 0.004,
            gyro_scale_sigma: 0.001,
            odometer_scale_rw_rts: 1e-6,
            distance_sigma_m: 0.011,
            position_rw_m_rts: 0.005,
        }
    }
}

/// Dead-reckoning inputs, per interval `i` between epochs `i` and `i+1`.
#[derive(Debug, Clone, Copy)]
pub struct DrInputs<'a> {
    /// Common epochs, GPS s.
    pub epochs_s: &'a [f64],
    /// Horizontal ground distance per interval, m.
    pub ground_m: &'a [f64],
    /// Gyro azimuth change per interval (bias from the stationary periods removed), rad.
    pub dpsi_rad: &'a [f64],
    /// Whether the van stood still in the interval (no heading change possible).
    pub still: &'a [bool],
    /// The stationary gyro-bias estimates whose interpolation `dpsi_rad` removed: at each
    /// one the residual bias is that estimate's own error, which anchors the filter's
    /// bias state there (a zero-rate update, σ from the estimate).
    pub stationary_bias: &'a [BiasSample],
    /// Ellipsoidal height for the grid reduction, m.
    pub height_m: f64,
}

/// Initial state of the filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InitialState {
    /// Easting, m.
    pub easting_m: f64,
    /// Northing, m.
    pub northing_m: f64,
    /// True heading, rad.
    pub true_heading_rad: f64,
    /// σ of the position per axis, m.
    pub position_sigma_m: f64,
    /// σ of the heading, rad.
    pub heading_sigma_rad: f64,
}

/// A GNSS outage: no accepted fix between two epochs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outage {
    /// Time of the last accepted fix before, GPS s.
    pub start_s: f64,
    /// Time of the first accepted fix after, GPS s.
    pub end_s: f64,
    /// Largest horizontal σ of the smoothed solution inside, m.
    pub max_sigma_m: f64,
}

/// What the filter did with the fixes.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FusionReport {
    /// Fixes used as updates.
    pub fixes_used: usize,
    /// Fixes rejected by the innovation gate.
    pub fixes_rejected: usize,
    /// Fixes accepted only after `max_consecutive_rejects` rejections, σ inflated.
    pub fixes_forced: usize,
    /// Fixes outside the dead-reckoning time span.
    pub fixes_outside: usize,
    /// Fixes screened before the filter as standing out from their neighbours
    /// (multipath jumps; [`GnssEstimate`]), not counted in `fixes_rejected`.
    pub fixes_screened: usize,
    /// Times of the rejected and screened fixes, GPS s (first 100).
    pub rejected_times_s: Vec<f64>,
    /// Gaps of more than 5 s between accepted fixes.
    pub outages: Vec<Outage>,
    /// The GNSS error process estimated from this drive and used by the filter
    /// (`None`: too few fixes, or the tuning's models were used as they are).
    pub gnss_estimate: Option<GnssEstimate>,
    /// Smoothed residual gyro bias at the end, deg/s.
    pub final_gyro_bias_deg_s: f64,
    /// The yaw gyro's scale-factor error the pilot pass found significant and the
    /// final pass corrected the gyro by (`None`: none found, or no pilot pass).
    pub gyro_scale_error: Option<f64>,
    /// The pass's own estimate of that error and its σ (smoothed), when the pass
    /// estimated one.
    #[serde(skip)]
    pub gyro_scale_estimate: Option<(f64, f64)>,
    /// Smoothed odometer scale error (mean over the drive).
    pub mean_odometer_scale_error: f64,
}

/// Smoothed (or dead-reckoned) state per epoch.
#[derive(Debug, Clone, PartialEq)]
pub struct FusionOutput {
    /// Grid easting, m.
    pub easting_m: Vec<f64>,
    /// Grid northing, m.
    pub northing_m: Vec<f64>,
    /// Grid heading, rad, not normalised.
    pub grid_heading_rad: Vec<f64>,
    /// σ of the easting, m.
    pub sigma_e_m: Vec<f64>,
    /// σ of the northing, m.
    pub sigma_n_m: Vec<f64>,
    /// σ of the heading, rad.
    pub sigma_heading_rad: Vec<f64>,
    /// Residual gyro bias, rad/s.
    pub gyro_bias_rad_s: Vec<f64>,
    /// Odometer scale error.
    pub odometer_scale_error: Vec<f64>,
    /// What happened.
    pub report: FusionReport,
}

/// Runs the filter over the epochs with the GNSS measurements (none: dead reckoning)
/// and smooths backwards when there were updates.
///
/// With [`GnssTuning::estimate_from_drive`] it runs twice: a pilot pass whose GNSS
/// model is loose and ungated (the Gauss–Markov σ of every quality tripled, so that it
/// follows no fix closely and rejects none for being larger than the data sheet says)
/// gives a heading good to a few hundredths of a degree; the ground distances dead
/// reckoned along it are then compared with the fixes to estimate the drive's own
/// GNSS error process and screen multipath jumps ([`GnssEstimate`]), and the final
/// pass uses that estimate. The pilot also estimates the gyro's scale-factor error:
/// one beyond doubt stays a state of the final pass, started from the pilot's value;
/// else the pilot runs again without it (three passes then), so that a drive without
/// such an error is fused as it was before the state existed (but for the held state's
/// σ of 1e-6, see [`GyroScale::NONE`]).
pub fn fuse(
    inp: &DrInputs,
    init: &InitialState,
    meas: &[GnssMeasurement],
    noise: &DrNoise,
    gnss: &GnssTuning,
    crs_grid: &mut GridModel,
) -> Result<FusionOutput> {
    let dominant = dominant_quality(meas);
    let Some((q, _)) = dominant.filter(|d| gnss.estimate_from_drive && d.1.correlated_sigma_m > 0.0) else {
        return fuse_with(inp, init, meas, noise, gnss, crs_grid, (None, GyroScale::NONE));
    };
    // The pilot: loose and ungated, so that no fix can be rejected for being larger
    // than the data sheet says (a model too tight for the drive's GNSS makes the gate
    // reject the good fixes with the bad, and the filter wander off).
    let mut loose = *gnss;
    for m in [&mut loose.autonomous, &mut loose.differential, &mut loose.rtk_float, &mut loose.rtk_fixed] {
        m.correlated_sigma_m *= PILOT_SIGMA_FACTOR;
    }
    loose.gate_nis = f64::INFINITY;
    let estimated = GyroScale { value: 0.0, sigma: noise.gyro_scale_sigma };
    let mut pilot = fuse_with(inp, init, meas, noise, &loose, crs_grid, (None, estimated))?;
    // A scale-factor error the pilot shows beyond doubt (across large turns: a U-turn
    // inside an outage) stays a state of the final pass, from the pilot's value; one
    // it cannot tell from zero is left out, and the pilot run again without it, since
    // a free scale state soaks up GNSS error on the curves of a drive that has none
    // (the thesis track, seed 3: 0.87 → 0.93× the raw GNSS RMS).
    let gyro_scale = match pilot.report.gyro_scale_estimate {
        Some((v, sd)) if v.abs() > GYRO_SCALE_SIGNIFICANT_Z * sd && v.abs() >= MIN_GYRO_SCALE_ERROR => {
            GyroScale { value: v, sigma: sd.max(MIN_GYRO_SCALE_ERROR) }
        }
        _ => {
            pilot = fuse_with(inp, init, meas, noise, &loose, crs_grid, (None, GyroScale::NONE))?;
            GyroScale::NONE
        }
    };
    // The pilot's shape: ground distances (its odometer scale applied) along its heading.
    let k = crs_grid.factors(pilot.easting_m[0], pilot.northing_m[0])?.ground_to_grid(inp.height_m);
    let n = inp.epochs_s.len();
    let (mut pe, mut pn) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut x, mut y) = (pilot.easting_m[0], pilot.northing_m[0]);
    pe.push(x);
    pn.push(y);
    for i in 0..n.saturating_sub(1) {
        let mid = 0.5 * (pilot.grid_heading_rad[i] + pilot.grid_heading_rad[i + 1]);
        let d = k * inp.ground_m[i] * (1.0 + pilot.odometer_scale_error[i]);
        x += d * mid.sin();
        y += d * mid.cos();
        pe.push(x);
        pn.push(y);
    }
    let use_fix: Vec<bool> = meas.iter().map(|m| m.quality == q).collect();
    let dr = |t: f64| -> Option<[f64; 2]> {
        Some([
            crate::resample::interpolate(inp.epochs_s, &pe, t)?,
            crate::resample::interpolate(inp.epochs_s, &pn, t)?,
        ])
    };
    let (est, screened) = gnss_model::estimate(meas, &use_fix, dr);
    let Some(e) = est else {
        return fuse_with(inp, init, meas, noise, gnss, crs_grid, (None, gyro_scale));
    };
    // Per fix: the estimated white σ, scaled by its HDOP relative to the median.
    let mut whites: Vec<f64> =
        meas.iter().zip(&use_fix).filter(|(_, u)| **u).map(|(m, _)| m.white_sigma_m).collect();
    whites.sort_by(f64::total_cmp);
    let median_white = whites[whites.len() / 2].max(1e-6);
    let white = e.white_sigma_m.max(MIN_WHITE_SIGMA_M);
    let white_sigma_m = meas
        .iter()
        .zip(&use_fix)
        .map(|(m, u)| if *u { white * m.white_sigma_m / median_white } else { m.white_sigma_m })
        .collect();
    // Below a minute the fit's τ is short-changed by one drive's few correlation times
    // more often than not (τ 35–140 s fitted on 10-minute drives of τ = 100 s); a τ too
    // short makes the filter average the wandering error away and bend the path to it.
    // The random-walk intensity 2σ_g²/τ that the short lags fix is kept.
    // Above ten minutes the lags of two minutes cannot resolve τ at all (a random walk
    // to them) and σ_g grows without bound with it; the filter then stops trusting the
    // fixes' absolute position through outages.
    let tau_used = e.correlation_time_s.clamp(MIN_CORRELATION_TIME_S, MAX_CORRELATION_TIME_S);
    let sigma_used = e.correlated_sigma_m * (tau_used / e.correlation_time_s).sqrt();
    let tuned = Tuned {
        correlation_time_s: tau_used,
        correlated_sigma_m: sigma_used.max(MIN_CORRELATED_SIGMA_M),
        white_sigma_m,
        screened,
    };
    let mut out = fuse_with(inp, init, meas, noise, gnss, crs_grid, (Some(&tuned), gyro_scale))?;
    out.report.gnss_estimate = Some(GnssEstimate {
        filter_correlated_sigma_m: tuned.correlated_sigma_m,
        filter_correlation_time_s: tuned.correlation_time_s,
        ..e
    });
    Ok(out)
}

/// How much looser than the tuning the pilot pass's Gauss–Markov σ is.
const PILOT_SIGMA_FACTOR: f64 = 3.0;
/// A gyro scale-factor error of the pilot's beyond this many of its σ is corrected.
const GYRO_SCALE_SIGNIFICANT_Z: f64 = 4.0;
/// Smallest gyro scale-factor error corrected (below it, the heading error it makes over
/// a U-turn's 400° is under 0.4°).
const MIN_GYRO_SCALE_ERROR: f64 = 0.001;

impl FusionReport {
    /// One line on the gyro scale-factor error corrected, if one was.
    pub fn describe_gyro_scale(&self) -> Option<String> {
        self.gyro_scale_error.map(|e| {
            format!("gyro scale-factor error estimated from the drive: {:+.2} %, corrected", 100.0 * e)
        })
    }
}

/// The yaw gyro's scale-factor error a pass starts from, and its σ.
#[derive(Debug, Clone, Copy)]
struct GyroScale {
    value: f64,
    sigma: f64,
}

impl GyroScale {
    /// None, held there: a σ of 1e-6 (7e-6 rad over a U-turn) rather than 0, since the
    /// smoother's Cholesky factor of a covariance with a zero row fails, and each
    /// epoch then keeps its filtered state (no smoothing at all).
    const NONE: GyroScale = GyroScale { value: 0.0, sigma: 1e-6 };
}

/// The GNSS model of the final pass, from the drive's estimate.
struct Tuned {
    correlation_time_s: f64,
    correlated_sigma_m: f64,
    /// White σ per measurement, m.
    white_sigma_m: Vec<f64>,
    /// Measurements screened out.
    screened: Vec<bool>,
}

/// One filter and smoother pass; `tuned` replaces the GNSS model of the commonest
/// quality and screens fixes; `gyro_scale` is the gyro scale-factor error it starts
/// from, with its σ.
fn fuse_with(
    inp: &DrInputs,
    init: &InitialState,
    meas: &[GnssMeasurement],
    noise: &DrNoise,
    gnss: &GnssTuning,
    crs_grid: &mut GridModel,
    (tuned, gyro_scale): (Option<&Tuned>, GyroScale),
) -> Result<FusionOutput> {
    let n = inp.epochs_s.len();
    // One Gauss–Markov process for the wandering error: the model of the commonest quality.
    let gm = dominant_quality(meas).map_or(gnss.autonomous, |d| d.1);
    let (tau, sigma_g) = match tuned {
        Some(t) => (t.correlation_time_s.max(1.0), t.correlated_sigma_m),
        None => (gm.correlation_time_s.max(1.0), gm.correlated_sigma_m),
    };

    let mut x = VS::zeros();
    x[E] = init.easting_m;
    x[N] = init.northing_m;
    x[PSI] = init.true_heading_rad - crs_grid.factors(x[E], x[N])?.convergence_rad;
    let mut p = MS::zeros();
    p[(E, E)] = init.position_sigma_m.powi(2);
    p[(N, N)] = init.position_sigma_m.powi(2);
    p[(PSI, PSI)] = init.heading_sigma_rad.powi(2);
    p[(BIAS, BIAS)] = noise.gyro_bias_sigma_deg_s.to_radians().powi(2);
    p[(SCALE, SCALE)] = noise.odometer_scale_sigma.powi(2);
    x[GS] = gyro_scale.value;
    p[(GS, GS)] = gyro_scale.sigma.powi(2);
    p[(GE, GE)] = sigma_g.powi(2).max(1e-8);
    p[(GN, GN)] = sigma_g.powi(2).max(1e-8);

    let mut steps = Steps::with_capacity(n);
    steps.push(&MS::identity(), x, p, None);
    let mut report = FusionReport::default();
    let mut accepted_times: Vec<f64> = Vec::new();
    let mut j = 0usize; // next measurement
    while j < meas.len() && meas[j].time_s <= inp.epochs_s[0] {
        report.fixes_outside += 1;
        j += 1;
    }
    let mut consecutive_rejects = 0usize;
    let mut anchors = inp.stationary_bias.iter().peekable();
    let bias_rw = noise.gyro_bias_rw_deg_s_rts.to_radians();
    for i in 0..n.saturating_sub(1) {
        let (f, q, disp) = propagate(&mut x, i, inp, crs_grid, noise, tau, sigma_g)?;
        p = f * p * f.transpose() + q;
        let (x_pred, p_pred) = (x, p);
        // Whether an update changed the prediction (a rejected one leaves it untouched).
        let mut updated = false;
        let (t0, t1) = (inp.epochs_s[i], inp.epochs_s[i + 1]);
        while j < meas.len() && meas[j].time_s <= t1 {
            let m = &meas[j];
            let white_sigma_m = tuned.map_or(m.white_sigma_m, |t| t.white_sigma_m[j]);
            if tuned.is_some_and(|t| t.screened[j]) {
                report.fixes_screened += 1;
                if report.rejected_times_s.len() < 100 {
                    report.rejected_times_s.push(m.time_s);
                }
                j += 1;
                continue;
            }
            j += 1;
            // Shift the fix to the epoch with the interval's own displacement.
            let frac = (t1 - m.time_s) / (t1 - t0);
            let z = [m.easting_m + frac * disp[0], m.northing_m + frac * disp[1]];
            let correlated = m.model.correlated_sigma_m > 0.0;
            let mut h = SMatrix::<f64, 2, NS>::zeros();
            h[(0, E)] = 1.0;
            h[(1, N)] = 1.0;
            if correlated {
                h[(0, GE)] = 1.0;
                h[(1, GN)] = 1.0;
            }
            let zhat = h * x;
            let nu = SVector::<f64, 2>::new(z[0] - zhat[0], z[1] - zhat[1]);
            let mut r = SMatrix::<f64, 2, 2>::identity() * white_sigma_m.max(0.01).powi(2);
            if !correlated {
                // Without a Gauss–Markov state the whole σ is white.
                r *= 1.0 + (m.model.correlated_sigma_m / white_sigma_m.max(0.01)).powi(2);
            }
            let mut u = update(&mut x, &mut p, nu, &h, &r, gnss.gate_nis);
            if !u.applied && u.nis.is_finite() {
                consecutive_rejects += 1;
                if consecutive_rejects > gnss.max_consecutive_rejects {
                    r *= u.nis / gnss.gate_nis * 1.01;
                    u = update(&mut x, &mut p, nu, &h, &r, gnss.gate_nis);
                    if u.applied {
                        report.fixes_forced += 1;
                    }
                }
            }
            updated |= u.applied;
            if u.applied {
                consecutive_rejects = 0;
                report.fixes_used += 1;
                accepted_times.push(m.time_s);
            } else {
                report.fixes_rejected += 1;
                if report.rejected_times_s.len() < 100 {
                    report.rejected_times_s.push(m.time_s);
                }
            }
        }
        while let Some(b) = anchors.next_if(|b| b.time_s <= t1) {
            if b.time_s > inp.epochs_s[0] {
                // Zero-rate update: residual = 0 ± (white-noise standard error, plus the
                // bias's own walk within the period: q²·T/12 between its mean and middle).
                let mut h = SMatrix::<f64, 1, NS>::zeros();
                h[(0, BIAS)] = 1.0;
                let r2 = b.sigma_rad_s.powi(2) + bias_rw.powi(2) * b.duration_s / 12.0;
                let r = SMatrix::<f64, 1, 1>::new(r2.max(1e-20));
                let nu = SVector::<f64, 1>::new(-x[BIAS]);
                updated |= update(&mut x, &mut p, nu, &h, &r, f64::INFINITY).applied;
            }
        }
        steps.push(&f, x_pred, p_pred, updated.then_some((x, p)));
    }
    report.fixes_outside += meas.len() - j;

    let m = steps.len();
    let mut out = FusionOutput {
        easting_m: vec![0.0; m],
        northing_m: vec![0.0; m],
        grid_heading_rad: vec![0.0; m],
        sigma_e_m: vec![0.0; m],
        sigma_n_m: vec![0.0; m],
        sigma_heading_rad: vec![0.0; m],
        gyro_bias_rad_s: vec![0.0; m],
        odometer_scale_error: vec![0.0; m],
        report: FusionReport::default(),
    };
    // The scale-factor error is a constant: its smoothed value and σ at any epoch.
    let mut smoothed_scale = (0.0, 0.0);
    let mut emit = |k: usize, xs: &VS, ps: &MS| {
        if k == 0 {
            smoothed_scale = (xs[GS], ps[(GS, GS)].max(0.0).sqrt());
        }
        out.easting_m[k] = xs[E];
        out.northing_m[k] = xs[N];
        out.grid_heading_rad[k] = xs[PSI];
        out.sigma_e_m[k] = ps[(E, E)].max(0.0).sqrt();
        out.sigma_n_m[k] = ps[(N, N)].max(0.0).sqrt();
        out.sigma_heading_rad[k] = ps[(PSI, PSI)].max(0.0).sqrt();
        out.gyro_bias_rad_s[k] = xs[BIAS];
        out.odometer_scale_error[k] = xs[SCALE];
    };
    if report.fixes_used > 0 {
        rts_each_by(m, |k| steps.step(k), emit);
    } else {
        for k in 0..m {
            let (xs, ps) = steps.filtered(k);
            emit(k, xs, ps);
        }
    }
    drop(steps);
    report.final_gyro_bias_deg_s = out.gyro_bias_rad_s.last().map_or(0.0, |b| b.to_degrees());
    report.gyro_scale_estimate = (gyro_scale.sigma > GyroScale::NONE.sigma).then_some(smoothed_scale);
    report.gyro_scale_error = (gyro_scale.value != 0.0).then_some(smoothed_scale.0);
    report.mean_odometer_scale_error =
        out.odometer_scale_error.iter().sum::<f64>() / out.odometer_scale_error.len().max(1) as f64;
    for w in accepted_times.windows(2) {
        if w[1] - w[0] > 5.0 {
            let lo = inp.epochs_s.partition_point(|t| *t < w[0]);
            let hi = inp.epochs_s.partition_point(|t| *t <= w[1]);
            let max_sigma = (lo..hi).map(|k| out.sigma_e_m[k].hypot(out.sigma_n_m[k])).fold(0.0, f64::max);
            report.outages.push(Outage { start_s: w[0], end_s: w[1], max_sigma_m: max_sigma });
        }
    }
    out.report = report;
    Ok(out)
}

/// Smallest white σ the filter takes from an estimate, m (a fit can find none).
const MIN_WHITE_SIGMA_M: f64 = 0.03;
/// Shortest correlation time the filter takes from an estimate, s.
const MIN_CORRELATION_TIME_S: f64 = 60.0;
/// Longest correlation time the filter takes from an estimate, s.
const MAX_CORRELATION_TIME_S: f64 = 600.0;
/// Smallest Gauss–Markov σ the filter takes from an estimate, m.
const MIN_CORRELATED_SIGMA_M: f64 = 0.05;

/// The commonest fix quality and its error model.
fn dominant_quality(
    meas: &[GnssMeasurement],
) -> Option<(trasse_core::stream::FixQuality, crate::gnss::GnssErrorModel)> {
    let mut counts: Vec<(trasse_core::stream::FixQuality, usize, crate::gnss::GnssErrorModel)> = Vec::new();
    for m in meas {
        match counts.iter_mut().find(|c| c.0 == m.quality) {
            Some(c) => c.1 += 1,
            None => counts.push((m.quality, 1, m.model)),
        }
    }
    counts.into_iter().max_by_key(|c| c.1).map(|c| (c.0, c.2))
}

#[cfg(test)]
mod tests;
