//! The accuracy goals of issue 6 on simulated drives with known truth (fixed seeds):
//! wheel calibration against the SBET, distance increments, gyro heading, and the GNSS
//! fusion without SBET (≈ 1.2 m time-correlated NMEA error, τ = 100 s, a 45–60 s outage).

mod common;
use common::*;
use trasse_core::TrajectorySource;
use trasse_georef::calibrate::{calibrate, CalibrationTuning};
use trasse_georef::pipeline::{dead_reckoning_data, georeference, GeorefOptions};
use trasse_georef::resample::interpolate;
use trasse_georef::wheels::wheel_intervals;

#[test]
fn wheel_calibration_against_the_sbet_is_within_0_05_percent() {
    let d = sim_drive("thesis-ch5.toml", 1, 10.0);
    let s = &d.imported.streams;
    let iv = wheel_intervals(&s.abs, d.imported.van.abs.counter_modulus).unwrap();
    let c = calibrate(&iv, &s.reference, &d.imported.van, &CalibrationTuning::default()).unwrap();
    let truth = d.truth.errors.wheel_scale_true_m_per_pulse.to_array();
    let nominal = d.imported.van.abs.scale_factor_m_per_pulse.to_array();
    for w in 0..4 {
        let rel = c.scale_factor_m_per_pulse[w] / truth[w] - 1.0;
        eprintln!(
            "wheel {w}: SF error {:.5} % (nominal was {:.3} %), σ {:.2e}",
            rel * 100.0,
            (nominal[w] / truth[w] - 1.0) * 100.0,
            c.scale_factor_sigma_m_per_pulse[w]
        );
        assert!(rel.abs() < 5e-4, "wheel {w}: {} %", rel * 100.0);
        let sigma = c.scale_factor_sigma_m_per_pulse[w];
        assert!(sigma > 0.0 && sigma < 5e-4 * truth[w], "σ {sigma}");
    }
    // Distance increments of the calibrated rear axle against the reference: thesis ±0.04 m.
    eprintln!("{}", c.summary());
    assert!(c.rear_increment_error_sigma_m <= 0.02, "{}", c.rear_increment_error_sigma_m);
    assert!(c.increment_error_sigma_m.iter().all(|s| *s <= 0.025), "{:?}", c.increment_error_sigma_m);
    // Threshold speed: eq. 6.19 (one pulse per 0.1 s) and what the data show; simulated 0.367 m/s.
    assert!((c.threshold_speed_eq_6_19_mps - 0.367).abs() < 0.005, "{}", c.threshold_speed_eq_6_19_mps);
    let observed = c.observed_cutoff_speed_mps.expect("the drive stops and starts");
    assert!((observed - d.truth.van.abs.threshold_speed_mps).abs() < 0.05, "{observed}");
}

#[test]
fn accelerometer_bridges_the_crawl_before_the_stop() {
    // The stop inside the drive: an 8 s crawl at 0.3 m/s below the ABS threshold, then 20 s still.
    let d = sim_drive("thesis-ch5.toml", 2, 10.0);
    let o = GeorefOptions { crs: d.imported.crs.clone(), ..Default::default() };
    let dr = dead_reckoning_data(&d.imported.streams, &d.imported.van, &o).unwrap();
    let tt: Vec<f64> = d.truth.samples.iter().map(|s| s.time_s).collect();
    let st: Vec<f64> = d.truth.samples.iter().map(|s| s.station_m).collect();
    let inner: Vec<_> = dr.gaps.iter().filter(|g| g.start_s > dr.epochs_s[0] + 1.0).collect();
    assert!(!inner.is_empty(), "{:?}", dr.gaps);
    for g in inner {
        // Stations are grid metres; over a few metres ground and grid differ by < 1 mm.
        let truth = interpolate(&tt, &st, g.end_s).unwrap() - interpolate(&tt, &st, g.start_s).unwrap();
        eprintln!(
            "gap {:.1} s: bridged {:.3} m (σ {:.3}), truth {truth:.3} m, still {:.1} s",
            g.end_s - g.start_s,
            g.bridged_distance_m,
            g.bridged_sigma_m,
            g.still_s
        );
        assert!((g.bridged_distance_m - truth).abs() < 0.3, "{g:?} vs {truth}");
        assert!(g.still_s > 10.0, "the 20 s standstill is recognised: {g:?}");
    }
}

/// Final heading deviation (deg) of the gyro-only heading started at the reference, and
/// the part of it the true gyro-bias random walk between the stationary periods explains.
fn gyro_only(seed: u64) -> (f64, f64) {
    let d = sim_drive("thesis-ch5.toml", seed, 10.0);
    let o = GeorefOptions {
        crs: d.imported.crs.clone(),
        source: TrajectorySource::Dr,
        init_from_reference: true,
        ..Default::default()
    };
    let g = georeference(&d.imported.streams, &d.imported.van, &o).unwrap();
    let truth = TruthSeries::new(&d.truth.trajectory);
    let last = g.trajectory.epochs.last().unwrap();
    let final_dev = truth.heading_error(last.time_s, last.heading_rad).unwrap().to_degrees();
    let dr = dead_reckoning_data(&d.imported.streams, &d.imported.van, &o).unwrap();
    let bt: Vec<f64> = d.truth.gyro_bias_deg_s.iter().map(|b| b[0]).collect();
    let bz: Vec<f64> = d.truth.gyro_bias_deg_s.iter().map(|b| b[3]).collect();
    let mut unavoidable = 0.0;
    for i in 0..dr.dpsi_rad.len() {
        let tm = 0.5 * (dr.epochs_s[i] + dr.epochs_s[i + 1]);
        if !dr.still[i] {
            let b_true = interpolate(&bt, &bz, tm).unwrap_or(bz[0]).to_radians();
            unavoidable -= (b_true - dr.gyro_bias.at(tm)) * (dr.epochs_s[i + 1] - dr.epochs_s[i]);
        }
    }
    (final_dev, unavoidable.to_degrees())
}

#[test]
fn gyro_heading_over_ten_minutes() {
    // Issue 6: gyro-only final heading deviation ≤ 1° over a 10-minute drive (thesis ±3°
    // over 20 minutes). The simulated MotionPak (trasse-sim sensor_errors: turn-on bias,
    // bias walk 0.0025 °/s per √1200 s, ARW 0.035 °/√h) with stationary periods at the
    // start (30 s) and near minute 8 (20 s); the bias is estimated at both and
    // interpolated between them, the rate divided by cos(pitch) from the accelerometer.
    // Besides the bound, the deviation must be what the true bias walk between the stops
    // explains, to 0.1° (the rest is angle random walk and pitch).
    for seed in 1u64..=8 {
        let (dev, walk) = gyro_only(seed);
        eprintln!(
            "seed {seed}: gyro-only final heading deviation {dev:.3}°, of which the bias walk {walk:.3}°"
        );
        assert!(dev.abs() <= 1.0, "seed {seed}: final heading deviation {dev}°");
        assert!((dev - walk).abs() < 0.1, "seed {seed}: {dev} vs {walk}");
    }
}

#[test]
fn fused_without_sbet_meets_the_accuracy_goals() {
    for seed in 1u64..=6 {
        let d = sim_drive("thesis-ch5.toml", seed, 10.0);
        let mut streams = d.imported.streams.clone();
        streams.reference.clear();
        // The truth's heights are ellipsoidal: compare in that datum.
        let o = GeorefOptions {
            crs: d.imported.crs.clone(),
            heights: trasse_core::HeightDatum::Ellipsoidal,
            ..Default::default()
        };
        let g = georeference(&streams, &d.imported.van, &o).unwrap();
        let truth = TruthSeries::new(&d.truth.trajectory);
        let a = accuracy(&g.trajectory, &truth);
        let raw = raw_gnss_rms(&d, &truth);
        let raw_h = raw_gnss_height_rms(&d, &truth);
        let fusion = g.report.fusion.as_ref().unwrap();
        let outage = fusion
            .outages
            .iter()
            .max_by(|a, b| (a.end_s - a.start_s).total_cmp(&(b.end_s - b.start_s)))
            .unwrap();
        let growth = truth.outage_growth_m(&g.trajectory, outage.start_s, outage.end_s);
        let last = g.trajectory.epochs.last().unwrap();
        let final_heading = truth.heading_error(last.time_s, last.heading_rad).unwrap().to_degrees();
        eprintln!("seed {seed}: height RMS {:.3} m vs raw fixes {raw_h:.3} m", a.height_rms_m);
        assert!(a.height_rms_m <= raw_h, "seed {seed}: height {} vs raw {raw_h}", a.height_rms_m);
        eprintln!(
            "seed {seed}: fused RMS {:.3} m vs raw fixes {raw:.3} m ({:.2}×), shape {:.3} m, heading RMS {:.3}°, final heading {final_heading:.3}°, outage {:.0} s growth {growth:.3} m",
            a.horizontal_rms_m,
            a.horizontal_rms_m / raw,
            a.shape_rms_m,
            a.heading_rms_deg,
            outage.end_s - outage.start_s
        );
        assert!(outage.end_s - outage.start_s >= 45.0, "{outage:?}");
        assert!(a.horizontal_rms_m <= 0.9 * raw, "seed {seed}: {} vs raw {raw}", a.horizontal_rms_m);
        assert!(a.shape_rms_m <= 0.25, "seed {seed}: shape {}", a.shape_rms_m);
        assert!(a.heading_rms_deg <= 0.3, "seed {seed}: heading {}", a.heading_rms_deg);
        assert!(final_heading.abs() <= 1.0, "seed {seed}: final heading {final_heading}");
        assert!(growth <= 1.5, "seed {seed}: outage growth {growth}");
        // σ is honest: most epochs' errors inside 3σ.
        let within = g
            .trajectory
            .epochs
            .iter()
            .filter(|e| {
                truth
                    .error(e.time_s, e.easting_m, e.northing_m)
                    .is_some_and(|(x, y)| x.hypot(y) <= 3.0 * e.sigma_e_m.hypot(e.sigma_n_m))
            })
            .count() as f64
            / g.trajectory.epochs.len() as f64;
        assert!(within > 0.95, "seed {seed}: only {within} within 3σ");
    }
}

#[test]
fn outlier_fixes_are_rejected() {
    let d = sim_drive("thesis-ch5.toml", 3, 6.0);
    let mut streams = d.imported.streams.clone();
    // Three multipath-like jumps of 25–40 m, 60 s apart, while driving.
    let mut bad_times = Vec::new();
    for (k, jump) in [(150usize, 25.0), (210, -40.0), (270, 30.0)] {
        let f = &mut streams.gnss[k];
        f.lat_deg += jump / 111_000.0;
        bad_times.push(f.time_s);
    }
    let o = GeorefOptions { crs: d.imported.crs.clone(), ..Default::default() };
    let g = georeference(&streams, &d.imported.van, &o).unwrap();
    let f = g.report.fusion.as_ref().unwrap();
    for t in &bad_times {
        assert!(f.rejected_times_s.contains(t), "{t} not rejected: {:?}", f.rejected_times_s);
    }
    assert!(f.fixes_rejected <= 5, "good fixes rejected too: {:?}", f.rejected_times_s);
    let clean = georeference(&d.imported.streams, &d.imported.van, &o).unwrap();
    let worst = g
        .trajectory
        .epochs
        .iter()
        .zip(&clean.trajectory.epochs)
        .map(|(a, b)| (a.easting_m - b.easting_m).hypot(a.northing_m - b.northing_m))
        .fold(0.0, f64::max);
    assert!(worst < 0.05, "outliers moved the trajectory by {worst} m");
}
