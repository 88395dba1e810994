//! The comma2k19 segment layout (Schafer et al., *A Commute in Data: The comma2k19
//! Dataset*, arXiv:1812.05752; see `formats/comma2k19.md`): NumPy arrays under
//! `processed_log/` (CAN wheel speeds, IMU, u-blox GNSS) and the fused camera pose
//! `global_pose/` (ECEF), so real car data enters the same pipeline as a van drive.
//!
//! Conversions into the trasse streams:
//! - **Clock.** Logs are stamped in device boot time; `global_pose` gives boot time and
//!   GPS week + time of week of every frame. A least-squares fit of the same
//!   polynomial clock model as the IMU sync ([`crate::sync::fit_time`]) maps boot time
//!   to GPS seconds of the first frame's week; its residuals are reported.
//! - **Wheels → ABS pulses.** CAN wheel speeds (m/s, order fl fr rl rr) are integrated
//!   (trapezoid) per wheel into virtual pulse counters of [`PULSE_M`] metres per pulse,
//!   wrapping at 65536, so the ABS path of the pipeline applies unchanged; the van
//!   profile gets that scale factor and a 0 threshold speed.
//! - **IMU.** Body axes forward/right/down, rad/s and m/s² → trasse's x forward, y left,
//!   z up in deg/s: `w = (wx, −wy, −wz)`; specific force `(ax, −ay, az)` keeps the
//!   contract's "az ≈ −9.81 at rest". No temperature (`NaN`).
//! - **GNSS.** `live_gnss_ublox` rows `[lat°, lon°, speed, utc_ms, alt, bearing°]`, timed
//!   by their own UTC stamp (+ leap seconds), quality autonomous (no HDOP given: `NaN`).
//! - **Reference.** `global_pose` ECEF positions → WGS84 lat/lon/height
//!   ([`crate::geodesy::ecef_to_geodetic`]), ECEF velocities → NED, the body→ECEF
//!   quaternion → roll/pitch/heading in NED. Body accelerations and rates are not in
//!   the data (`NaN`).

pub mod npy;

use crate::geodesy::{attitude_in_ned, ecef_to_geodetic, ecef_to_ned_rotation, mat_vec, quat_to_matrix};
use crate::gpstime::{unix_to_gps_seconds, WEEK_S};
use crate::sync::{fit_time, TimeFit};
use crate::text::ParseStats;
use npy::{read_f64, Array2};
use std::path::{Path, PathBuf};
use trasse_core::error::{Error, Location, Result};
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};
use trasse_core::stream::{AbsRecord, DriveStreams, FixQuality, GnssFix, ImuSample, ReferenceEpoch};
use trasse_core::van::{AbsProfile, ImuProfile, VanProfile, Vehicle, WheelValues};

/// Metres per virtual pulse of the counters synthesised from CAN wheel speeds.
pub const PULSE_M: f64 = 0.01;
/// Modulus of the synthesised counters (the van's 16-bit counters).
pub const COUNTER_MODULUS: u64 = 65_536;

/// Whether `dir` looks like a comma2k19 segment (`processed_log/` and `global_pose/`).
pub fn is_segment(dir: &Path) -> bool {
    dir.join("processed_log").is_dir() && dir.join("global_pose").is_dir()
}

/// One imported segment.
#[derive(Debug, Clone)]
pub struct CommaSegment {
    /// The streams (abs from wheel speeds, imu, gnss, reference from global_pose).
    pub streams: DriveStreams,
    /// Van profile for the synthesised pulses and the car (RAV4 or Civic by dongle id).
    pub van: VanProfile,
    /// Boot time → GPS time fit from the pose frames.
    pub clock: TimeFit,
    /// Per stream: the file that gave the values and what the parse noticed.
    pub abs: (PathBuf, ParseStats),
    /// IMU (gyro file).
    pub imu: (PathBuf, ParseStats),
    /// GNSS.
    pub gnss: (PathBuf, ParseStats),
    /// Reference.
    pub reference: (PathBuf, ParseStats),
}

/// A bad row: an error, or skipped and counted when lenient.
fn bad_row(path: &Path, row: usize, why: String, lenient: bool, st: &mut ParseStats) -> Result<()> {
    let e =
        Error::parse(Location::file(path), format!("finite, time-ordered values in row {row}"), Some(why));
    if !lenient {
        return Err(e);
    }
    st.bad_lines += 1;
    st.note(e.to_string());
    Ok(())
}

fn rows_match(a: &Array2, a_path: &Path, b: &Array2, b_path: &Path, cols: usize) -> Result<()> {
    if b.cols != cols {
        return Err(Error::parse(
            Location::file(b_path),
            format!("{cols} columns"),
            Some(b.cols.to_string()),
        ));
    }
    if a.rows != b.rows {
        return Err(Error::parse(
            Location::file(b_path),
            format!("{} rows like {}", a.rows, a_path.display()),
            Some(b.rows.to_string()),
        ));
    }
    Ok(())
}

fn load(dir: &Path, rel: &str) -> Result<(PathBuf, Array2)> {
    let p = dir.join(rel);
    let a = read_f64(&p)?;
    Ok((p, a))
}

/// Imports a segment directory (e.g. `…/b0c9d2329ad1606b_2018-08-02--08-34-47/40`).
pub fn import_segment(dir: &Path, options: &ImportOptions) -> Result<CommaSegment> {
    let lenient = options.lenient;
    // Clock and reference from the pose frames.
    let (ft_p, ft) = load(dir, "global_pose/frame_times")?;
    let (fg_p, fg) = load(dir, "global_pose/frame_gps_times")?;
    let (pos_p, pos) = load(dir, "global_pose/frame_positions")?;
    let (vel_p, vel) = load(dir, "global_pose/frame_velocities")?;
    let (ori_p, ori) = load(dir, "global_pose/frame_orientations")?;
    rows_match(&ft, &ft_p, &fg, &fg_p, 2)?;
    rows_match(&ft, &ft_p, &pos, &pos_p, 3)?;
    rows_match(&ft, &ft_p, &vel, &vel_p, 3)?;
    rows_match(&ft, &ft_p, &ori, &ori_p, 4)?;
    let week0 = fg.data.first().copied().filter(|w| w.is_finite() && *w >= 0.0 && *w < 65_536.0).ok_or_else(
        || {
            Error::parse(
                Location::file(&fg_p),
                "a GPS week in the first row",
                Some(format!("{:?}", fg.data.first())),
            )
        },
    )?;
    let mut ref_st = ParseStats::default();
    let mut pairs = Vec::with_capacity(ft.rows);
    let mut reference = Vec::with_capacity(ft.rows);
    let mut prev = f64::NEG_INFINITY;
    for i in 0..ft.rows {
        let boot = ft.data[i];
        let g = fg.row(i);
        let t = g[1] + (g[0] - week0) * WEEK_S;
        let vals = [boot, t].into_iter().chain(pos.row(i).iter().copied()).chain(vel.row(i).iter().copied());
        if vals.chain(ori.row(i).iter().copied()).any(|v| !v.is_finite()) || t <= prev {
            bad_row(&pos_p, i, format!("GPS time {t}, previous {prev}"), lenient, &mut ref_st)?;
            continue;
        }
        prev = t;
        pairs.push((boot, t));
        let p = pos.row(i);
        let (lat, lon, h) = ecef_to_geodetic([p[0], p[1], p[2]]);
        let r = ecef_to_ned_rotation(lat, lon);
        let v = vel.row(i);
        let vel_ned = mat_vec(&r, [v[0], v[1], v[2]]);
        let q = ori.row(i);
        let (roll, pitch, heading) = attitude_in_ned(&quat_to_matrix([q[0], q[1], q[2], q[3]]), lat, lon);
        let nan = f64::NAN;
        reference.push(ReferenceEpoch {
            time_s: t,
            lat_rad: lat,
            lon_rad: lon,
            alt_m: h,
            vel_mps: vel_ned,
            roll_rad: roll,
            pitch_rad: pitch,
            heading_rad: heading,
            wander_rad: 0.0,
            accel_mps2: [nan; 3],
            rate_rad_s: [nan; 3],
        });
    }
    ref_st.records = reference.len() as u64;
    let clock = fit_time(&pairs)?;

    let (abs_p, abs, abs_st) = wheels(dir, &clock, lenient)?;
    let (imu_p, imu, imu_st) = imu(dir, &clock, lenient)?;
    let (gnss_p, gnss, gnss_st) = gnss(dir, week0, lenient)?;

    let route = dir.parent().and_then(|p| p.file_name()).and_then(|s| s.to_str()).unwrap_or("route");
    let streams = DriveStreams {
        drive_id: segment_id(dir),
        gps_week: Some(week0 as u16),
        abs,
        imu,
        reference,
        gnss,
        ..Default::default()
    };
    Ok(CommaSegment {
        streams,
        van: van_for(route),
        clock,
        abs: (abs_p, abs_st),
        imu: (imu_p, imu_st),
        gnss: (gnss_p, gnss_st),
        reference: (pos_p, ref_st),
    })
}

/// The car of a route by its dongle id (README.upstream: chunks 1–2 RAV4, rest Civic);
/// dimensions from the manufacturers' data sheets.
fn van_for(route: &str) -> VanProfile {
    let (name, track, base) = if route.starts_with("99c94dc769b5d96e") {
        ("Honda Civic 2016 (comma2k19)", 1.547, 2.700)
    } else {
        ("Toyota RAV4 2017 (comma2k19)", 1.570, 2.660)
    };
    VanProfile {
        vehicle: Vehicle { name: name.into(), track_width_m: track, wheelbase_m: base },
        abs: AbsProfile {
            scale_factor_m_per_pulse: WheelValues::from_array([PULSE_M; 4]),
            scale_factor_sigma_m_per_pulse: None,
            threshold_speed_mps: 0.0,
            counter_modulus: COUNTER_MODULUS,
        },
        imu: ImuProfile::default(),
    }
}

fn wheels(dir: &Path, clock: &TimeFit, lenient: bool) -> Result<(PathBuf, Vec<AbsRecord>, ParseStats)> {
    let (t_p, t) = load(dir, "processed_log/CAN/wheel_speed/t")?;
    let (v_p, v) = load(dir, "processed_log/CAN/wheel_speed/value")?;
    rows_match(&t, &t_p, &v, &v_p, 4)?;
    let mut st = ParseStats::default();
    let mut out = Vec::with_capacity(t.rows);
    let mut dist_m = [0.0f64; 4];
    let mut last: Option<(f64, [f64; 4])> = None;
    for i in 0..t.rows {
        let boot = t.data[i];
        let r = v.row(i);
        // comma order fl fr rl rr → trasse order fr fl br bl.
        let speed = [r[1], r[0], r[3], r[2]];
        let ok = boot.is_finite() && speed.iter().all(|s| s.is_finite() && *s >= 0.0);
        if !ok || last.is_some_and(|(b, _)| boot <= b) {
            bad_row(&v_p, i, format!("time {boot}, speeds {speed:?} m/s (must be ≥ 0)"), lenient, &mut st)?;
            continue;
        }
        if let Some((b, s)) = last {
            for w in 0..4 {
                dist_m[w] += 0.5 * (s[w] + speed[w]) * (boot - b);
            }
        }
        last = Some((boot, speed));
        let counters = dist_m.map(|d| ((d / PULSE_M).floor() as u64 % COUNTER_MODULUS) as u32);
        out.push(AbsRecord { time_s: clock.to_gps(boot), counters, baro_hpa: 0.0, forward: true });
    }
    st.records = out.len() as u64;
    Ok((v_p, out, st))
}

fn imu(dir: &Path, clock: &TimeFit, lenient: bool) -> Result<(PathBuf, Vec<ImuSample>, ParseStats)> {
    let (gt_p, gt) = load(dir, "processed_log/IMU/gyro/t")?;
    let (g_p, g) = load(dir, "processed_log/IMU/gyro/value")?;
    let (at_p, at) = load(dir, "processed_log/IMU/accelerometer/t")?;
    let (a_p, a) = load(dir, "processed_log/IMU/accelerometer/value")?;
    rows_match(&gt, &gt_p, &g, &g_p, 3)?;
    rows_match(&gt, &gt_p, &at, &at_p, 1)?;
    rows_match(&gt, &gt_p, &a, &a_p, 3)?;
    let mut st = ParseStats::default();
    let mut out: Vec<ImuSample> = Vec::with_capacity(gt.rows);
    for i in 0..gt.rows {
        let boot = gt.data[i];
        let (w, f) = (g.row(i), a.row(i));
        let finite = boot.is_finite() && w.iter().chain(f).all(|x| x.is_finite());
        if !finite || at.data[i] != boot || out.last().is_some_and(|s| boot <= s.pc_time_s) {
            let why = format!("gyro time {boot}, accelerometer time {}", at.data[i]);
            bad_row(&g_p, i, why, lenient, &mut st)?;
            continue;
        }
        out.push(ImuSample {
            pc_time_s: boot,
            time_s: clock.to_gps(boot),
            rate_deg_s: [w[0].to_degrees(), -w[1].to_degrees(), -w[2].to_degrees()],
            accel_mps2: [f[0], -f[1], f[2]],
            temp_c: f64::NAN,
        });
    }
    st.records = out.len() as u64;
    Ok((g_p, out, st))
}

fn gnss(dir: &Path, week0: f64, lenient: bool) -> Result<(PathBuf, Vec<GnssFix>, ParseStats)> {
    let (p, v) = load(dir, "processed_log/GNSS/live_gnss_ublox/value")?;
    if v.cols != 6 {
        return Err(Error::parse(Location::file(&p), "6 columns", Some(v.cols.to_string())));
    }
    let mut st = ParseStats::default();
    let mut out: Vec<GnssFix> = Vec::with_capacity(v.rows);
    for i in 0..v.rows {
        let r = v.row(i);
        let t = unix_to_gps_seconds(r[3] / 1000.0).map(|s| s - week0 * WEEK_S);
        let Some(t) = t.filter(|t| out.last().is_none_or(|f| *t > f.time_s)) else {
            bad_row(&p, i, format!("UTC stamp {} ms", r[3]), lenient, &mut st)?;
            continue;
        };
        let has_fix = r[0].is_finite() && r[1].is_finite() && r[0].abs() <= 90.0 && r[1].abs() <= 180.0;
        let nan = f64::NAN;
        out.push(GnssFix {
            time_s: t,
            quality: if has_fix { FixQuality::Autonomous } else { FixQuality::NoFix },
            lat_deg: if has_fix { r[0] } else { nan },
            lon_deg: if has_fix { r[1] } else { nan },
            height_m: if has_fix { r[4] } else { nan },
            geoid_separation_m: nan,
            hdop: nan,
            satellites: 0,
            speed_mps: if has_fix { r[2] } else { nan },
            course_deg: if has_fix { r[5] } else { nan },
        });
    }
    st.records = out.len() as u64;
    Ok((p, out, st))
}

/// The drive id of the segment in `dir`: `<route>--<segment>`.
pub fn segment_id(dir: &Path) -> String {
    let segment = dir.file_name().and_then(|s| s.to_str()).unwrap_or("segment");
    let route = dir.parent().and_then(|p| p.file_name()).and_then(|s| s.to_str()).unwrap_or("route");
    format!("{route}--{segment}")
}

/// The comma2k19 importer: given a segment directory it delivers the fused
/// `global_pose` as the reference; [`crate::import_drive`] reads all streams.
pub struct Comma2k19Importer;

impl Importer for Comma2k19Importer {
    fn name(&self) -> &'static str {
        "comma2k19"
    }
    fn description(&self) -> &'static str {
        "comma2k19 segment directory (numpy: CAN wheel speeds, IMU, u-blox GNSS, global_pose)"
    }
    fn matches(&self, file_name: &str) -> bool {
        file_name == "global_pose" || file_name == "processed_log"
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let dir = if self.matches(path.file_name().and_then(|n| n.to_str()).unwrap_or("")) {
            path.parent().unwrap_or(path)
        } else {
            path
        };
        let seg = import_segment(dir, options)?;
        Ok((Imported::Reference(seg.streams.reference), seg.reference.1.to_report()))
    }
}
