//! # trasse-sim: the test bench of trasse
//!
//! Simulated tracks, vehicle motion and van sensors, so that every stage of trasse can
//! be tested against known truth:
//! - [`track`]: tracks from TOML (`examples/tracks/*.toml`) or from an alignment read
//!   elsewhere ([`Track::from_alignment`]);
//! - [`motion`]: the speed profile (standstills, cruising at ≈ 36 km/h, a stop with a
//!   crawl below the ABS threshold) and the van's full state at any GPS time;
//! - sensor models writing a drive directory exactly as `drive-formats.md` says —
//!   ABS wheel pulses (AUTO1.DAT, TIME1.RAW), MotionPak IMU on a drifting PC clock
//!   (MOTION1.TXT or .BIN), sync pulses (MPEVENT1.TXT, POSEVENT1.TXT), an SBET
//!   reference (SBET1.OUT), NMEA GNSS (GPS1.NMEA), drive.toml and van.toml — plus a
//!   [`truth`] file ([`simulate_drive`]);
//! - [`scenario`]: the thesis chapter-5 error scenarios on the 10 m position series
//!   ([`write_scenario`]);
//! - [`zoo`]: the scenario zoo — families of position series (correlated GNSS errors,
//!   multipath, outages, lane wander and changes, dead reckoning, self-crossing and
//!   short-element roads) with their truth, and the score of a recovered alignment.
//!
//! Everything is deterministic for a given seed: every random source is its own
//! ChaCha8 stream of that seed.

#![warn(missing_docs)]

mod error;
mod gpstime;
pub mod manifest;
pub mod motion;
mod output;
pub mod scenario;
pub mod sensor_errors;
pub(crate) mod sensors;
pub mod track;
pub mod truth;
pub mod zoo;

pub use error::SimError;
pub use output::{DriveSummary, WrittenFile};
pub use scenario::{write_scenario, Scenario};
pub use sensor_errors::{GnssErrorOptions, MultipathOptions, SensorErrors, Wheels};
pub use sensors::WheelPaths;
pub use track::{load_track, parse_track, Track};
pub use trasse_core::van::VanProfile;
pub use truth::Truth;

use manifest::names;
use motion::Drive;
use output::{write_text, Staging};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::io::Write as _;
use std::path::Path;
use trasse_core::trajectory::{Trajectory, TrajectoryEpoch, TrajectorySource};

/// Rate of the truth trajectory in truth.json, Hz.
const TRUTH_RATE_HZ: f64 = 10.0;

/// Options of a simulated drive.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Seed of every random source.
    pub seed: u64,
    /// Duration of the drive in minutes, ≥ 0.1 (`None`: drive the track once; see
    /// [`motion::plan`] for truncation and extension).
    pub minutes: Option<f64>,
    /// GPS week of the drive.
    pub gps_week: u16,
    /// GPS seconds of week at the start of the logs.
    pub start_time_s: f64,
    /// Write the IMU as MOTION1.BIN instead of MOTION1.TXT.
    pub imu_binary: bool,
    /// Rate of the SBET records, Hz.
    pub sbet_rate_hz: f64,
    /// The van.
    pub van: VanProfile,
    /// The GNSS receiver's error process (default: today's receiver).
    pub gnss: GnssErrorOptions,
    /// Scale-factor error of the yaw gyro (output = (1 + this)·rate + bias + noise),
    /// default 0: a MEMS gyro's is 0.1–1 %.
    pub gyro_scale_error: f64,
}

impl Default for SimOptions {
    /// Seed 1, the whole track, GPS week 2345 (from Sunday 2024-12-15), starting on
    /// Wednesday 10:00:00 UTC, MOTION1.TXT, SBET at 50 Hz, the thesis van.
    fn default() -> Self {
        SimOptions {
            seed: 1,
            minutes: None,
            gps_week: 2345,
            start_time_s: 3.0 * 86400.0 + 10.0 * 3600.0 + 18.0,
            imu_binary: false,
            sbet_rate_hz: 50.0,
            van: VanProfile::nominal(),
            gnss: GnssErrorOptions::default(),
            gyro_scale_error: 0.0,
        }
    }
}

/// ChaCha8 stream ids: one per random source, so that changing one sensor model never
/// changes the draws of another.
const STREAM_PLAN: u64 = 1;
const STREAM_ERRORS: u64 = 2;
const STREAM_ABS: u64 = 3;
const STREAM_IMU: u64 = 4;
const STREAM_EVENTS: u64 = 5;
const STREAM_GNSS: u64 = 6;

/// Independent random streams of one seed, one per source.
fn stream(seed: u64, id: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(id);
    rng
}

fn check_options(o: &SimOptions) -> Result<(), SimError> {
    o.gnss.check().map_err(SimError::Option)?;
    if !(o.gyro_scale_error.is_finite() && o.gyro_scale_error.abs() <= 0.05) {
        return Err(SimError::Option(format!(
            "gyro scale error must be within ±0.05 (5 %), got {}",
            o.gyro_scale_error
        )));
    }
    if let Some(m) = o.minutes {
        // Below 0.1 min (6 s) the IMU, which starts up to 0.8 s late, would log almost nothing.
        if !(m.is_finite() && m >= 0.1) {
            return Err(SimError::Option(format!("minutes must be a number ≥ 0.1, got {m}")));
        }
        if m > 24.0 * 60.0 {
            return Err(SimError::Option(format!("minutes must be at most one day (1440), got {m}")));
        }
    }
    if !(o.sbet_rate_hz.is_finite() && o.sbet_rate_hz > 0.0 && o.sbet_rate_hz <= 1000.0) {
        return Err(SimError::Option(format!("SBET rate must be in (0, 1000] Hz, got {}", o.sbet_rate_hz)));
    }
    if !(o.start_time_s.is_finite() && (0.0..604_800.0).contains(&o.start_time_s)) {
        return Err(SimError::Option(format!(
            "start time must be a GPS second of week, got {}",
            o.start_time_s
        )));
    }
    let v = &o.van;
    let sf = v.abs.scale_factor_m_per_pulse.to_array();
    let ok = v.vehicle.track_width_m > 0.0
        && v.vehicle.wheelbase_m > 0.0
        && sf.iter().all(|s| *s > 0.0)
        && v.abs.counter_modulus > 1
        && v.abs.threshold_speed_mps >= 0.0;
    if !ok {
        return Err(SimError::Option(
            "van: track width, wheelbase, scale factors and counter modulus must be > 0".into(),
        ));
    }
    Ok(())
}

/// Simulates a drive along `track` and writes its directory (all files of
/// drive-formats.md plus `truth.json`) into `out_dir`. Files appear only when all were
/// written; same-named files of an earlier run are replaced.
pub fn simulate_drive(track: &Track, options: &SimOptions, out_dir: &Path) -> Result<DriveSummary, SimError> {
    check_options(options)?;
    let seed = options.seed;
    let plan = motion::plan::plan_drive(track.length_m(), options.minutes, &mut stream(seed, STREAM_PLAN));
    let drive = Drive::new(track, plan, options.start_time_s)?;
    let van = &options.van;
    let mut err = SensorErrors::draw_with(
        van,
        drive.t0_s,
        drive.duration_s(),
        &options.gnss,
        &mut stream(seed, STREAM_ERRORS),
    );
    err.gyro_scale_error = options.gyro_scale_error;
    let mut staging = Staging::new(out_dir)?;

    let mut abs_result = None;
    staging.write(names::ABS, |w| {
        let (c, paths) = sensors::abs::write_auto(&drive, van, &err, &mut stream(seed, STREAM_ABS), w)?;
        let parts = vec![("lost".to_string(), c.lost)];
        let records = c.records;
        abs_result = Some((c, paths));
        Ok((records, "records", parts))
    })?;
    let (abs_counts, paths) = abs_result.expect("AUTO written");
    staging.write(names::ABS_TIME, |w| {
        Ok((sensors::abs::write_time_raw(&drive, &err, options.gps_week, w)?, "lines", vec![]))
    })?;
    let imu_name = if options.imu_binary { names::IMU_BIN } else { names::IMU_TXT };
    let mut imu = None;
    staging.write(imu_name, |w| {
        let out =
            sensors::imu::write_motion(&drive, &err, &mut stream(seed, STREAM_IMU), options.imu_binary, w)?;
        let n = out.records;
        imu = Some(out);
        Ok((n, "records", vec![]))
    })?;
    let imu = imu.expect("IMU written");
    staging.write(names::IMU_EVENTS, |w| {
        Ok((sensors::imu::write_mpevent(&imu.pulses_pc_s, w)?, "lines", vec![]))
    })?;
    let camera = sensors::imu::camera_events(&drive);
    staging.write(names::POS_EVENTS, |w| {
        let (rows, n1, n2) = sensors::imu::write_posevent(
            &err,
            &camera,
            &imu.pulses_pc_s,
            &mut stream(seed, STREAM_EVENTS),
            w,
        )?;
        Ok((
            rows,
            "records",
            vec![("channel 1 events".to_string(), n1), ("channel 2 events".to_string(), n2)],
        ))
    })?;
    staging.write(names::REFERENCE, |w| {
        Ok((sensors::sbet::write_sbet(&drive, options.sbet_rate_hz, w)?, "records", vec![]))
    })?;
    let mut gnss = None;
    staging.write(names::GNSS, |w| {
        let out =
            sensors::gnss::write_nmea(&drive, &err, options.gps_week, &mut stream(seed, STREAM_GNSS), w)?;
        let parts = vec![
            ("GGA".to_string(), out.gga),
            ("GGA fix".to_string(), out.gga_fix),
            ("RMC".to_string(), out.rmc),
        ];
        let n = out.gga + out.rmc;
        gnss = Some(out);
        Ok((n, "sentences", parts))
    })?;
    let gnss = gnss.expect("NMEA written");
    let name: String = track
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '-' })
        .collect();
    let id = format!("sim-{name}-seed{seed}");
    staging.write(names::DRIVE, |w| {
        let text = manifest::drive_toml(&id, options.gps_week, &track.crs, imu_name, 2);
        Ok((write_text(w, &text)?, "lines", vec![]))
    })?;
    staging.write(names::VAN, |w| Ok((write_text(w, &manifest::van_toml(van))?, "lines", vec![])))?;
    let truth = build_truth(&drive, options, err, &abs_counts, paths, imu.gyro_bias, gnss.errors)?;
    staging.write(names::TRUTH, |w| {
        serde_json::to_writer(&mut *w, &truth).map_err(std::io::Error::other)?;
        w.write_all(b"\n")?;
        Ok((1, "lines", vec![]))
    })?;

    let files = staging.commit(out_dir)?;
    // A drive holds one IMU file: drop the other format left by an earlier run.
    let other = if options.imu_binary { names::IMU_TXT } else { names::IMU_BIN };
    let stale = out_dir.join(other);
    if stale.exists() {
        std::fs::remove_file(&stale).map_err(|e| SimError::io(&stale, e))?;
    }
    let distance_m = drive.plan.at(drive.duration_s()).distance_m.min(track.length_m());
    Ok(DriveSummary {
        out_dir: out_dir.to_path_buf(),
        files,
        gps_week: options.gps_week,
        start_time_s: drive.t0_s,
        duration_s: drive.duration_s(),
        distance_m,
    })
}

fn build_truth(
    drive: &Drive,
    options: &SimOptions,
    errors: SensorErrors,
    abs: &sensors::abs::AbsCounts,
    paths: WheelPaths,
    gyro_bias_deg_s: Vec<[f64; 4]>,
    gnss_error_m: Vec<[f64; 4]>,
) -> Result<Truth, SimError> {
    let n = (drive.duration_s() * TRUTH_RATE_HZ + 1e-9).floor() as usize;
    let mut epochs = Vec::with_capacity(n + 1);
    let mut samples = Vec::with_capacity(n + 1);
    for k in 0..=n {
        let t = drive.t0_s + k as f64 / TRUTH_RATE_HZ;
        let s = drive.state(t);
        let (lat_deg, lon_deg) = drive.geographic(&s)?;
        epochs.push(TrajectoryEpoch {
            time_s: t,
            easting_m: s.easting_m,
            northing_m: s.northing_m,
            height_m: s.height_m,
            heading_rad: s.heading_grid_rad,
            speed_mps: s.speed_grid_mps / s.ground_to_grid,
            sigma_e_m: 0.0,
            sigma_n_m: 0.0,
            source: TrajectorySource::Simulated,
        });
        samples.push(truth::TruthSample {
            time_s: t,
            station_m: s.station_m,
            heading_true_rad: s.heading_true_rad,
            pitch_rad: s.pitch_rad,
            yaw_rate_rad_s: s.yaw_rate_rad_s,
            speed_mps: s.speed_mps,
            accel_mps2: s.accel_mps2,
            lat_deg,
            lon_deg,
        });
    }
    let track = drive.track;
    Ok(Truth {
        format: truth::TRUTH_FORMAT.to_string(),
        track: track.name.clone(),
        crs: track.crs.clone(),
        seed: options.seed,
        gps_week: options.gps_week,
        start_time_s: drive.t0_s,
        duration_s: drive.duration_s(),
        reference_point: "centre of the rear axle, on the alignment; IMU and GNSS antenna there too".into(),
        gravity_mps2: drive.gravity_mps2,
        heights: "profile elevations, used as WGS84 ellipsoidal heights".into(),
        alignment: track.alignment.clone(),
        van: options.van.clone(),
        errors,
        stops_s: drive.plan.stops.iter().map(|&(a, b)| [drive.t0_s + a, drive.t0_s + b]).collect(),
        wheels: truth::WheelTruth {
            total_path_m: Wheels::from_array(paths.total_m),
            sensed_path_m: Wheels::from_array(paths.sensed_m),
            wraps: Wheels::from_array(abs.wraps),
            lost_records: abs.lost,
        },
        gyro_bias_deg_s,
        gnss_error_m,
        trajectory: Trajectory {
            crs: Some(track.crs.clone()),
            gps_week: Some(options.gps_week),
            height_datum: trasse_core::HeightDatum::Ellipsoidal,
            epochs,
        },
        samples,
    })
}
