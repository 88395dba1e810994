//! The real comma2k19 example segment (`../shared/data/real/comma2k19-example1/`) imports.

use std::path::Path;
use trasse_core::stream::FixQuality;
use trasse_import::{import_drive, ImportOptions};

const SEGMENT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/real/comma2k19-example1/b0c9d2329ad1606b_2018-08-02--08-34-47/40"
);

#[test]
fn comma2k19_segment_imports_with_consistent_clocks() {
    let dir = Path::new(SEGMENT);
    if !dir.is_dir() {
        eprintln!("skipping: {SEGMENT} not found");
        return;
    }
    let d = import_drive(dir, &ImportOptions::default()).unwrap();
    let s = &d.streams;
    assert_eq!(s.drive_id, "b0c9d2329ad1606b_2018-08-02--08-34-47--40");
    assert_eq!(s.gps_week, Some(2012));
    // Array lengths of the segment (see the .npy headers).
    assert_eq!((s.abs.len(), s.imu.len(), s.gnss.len(), s.reference.len()), (4974, 6256, 579, 1200));
    // Boot→GPS clock: frame 0 is boot 46408.547498 = GPS 404106.397; residuals well below 1 ms.
    let fit = d.imu_time_fit.as_ref().unwrap();
    assert!((fit.to_gps(46408.547498) - 404106.397).abs() < 1e-3);
    assert!(fit.residual_rms_s.unwrap() < 1e-3, "{fit:?}");
    // The first u-blox fix, stamped 2018-08-02 16:14:48.299 UTC, is GPS 404106.299 s of week 2012.
    assert!((s.gnss[0].time_s - 404106.299).abs() < 1e-6);
    assert_eq!(s.gnss[0].quality, FixQuality::Autonomous);
    assert!((s.gnss[0].lat_deg - 37.7209977).abs() < 1e-9);
    // global_pose and u-blox agree within GNSS accuracy at the first fix (ECEF → geodetic).
    let r = s
        .reference
        .iter()
        .min_by(|a, b| (a.time_s - 404106.299).abs().total_cmp(&(b.time_s - 404106.299).abs()))
        .unwrap();
    let dn = (r.lat_rad.to_degrees() - s.gnss[0].lat_deg) * 111_000.0;
    let de = (r.lon_rad.to_degrees() - s.gnss[0].lon_deg) * 111_000.0 * r.lat_rad.cos();
    assert!(dn.hypot(de) < 10.0, "pose vs u-blox {dn} m N, {de} m E");
    // The car drives north-northeast (bearing ≈ 2°..30°) and heading agrees with the u-blox bearing.
    let heading = r.heading_rad.to_degrees();
    assert!((heading - s.gnss[0].course_deg).abs() < 10.0, "heading {heading} vs {}", s.gnss[0].course_deg);
    // Velocity in NED has the speed of the GNSS and points along the heading.
    let v = r.vel_mps;
    assert!((v[0].hypot(v[1]) - s.gnss[0].speed_mps).abs() < 1.0, "{v:?}");
    // Wheels: synthesised pulses reproduce the distance driven (≈ CAN speed × time).
    let pulses = trasse_import::abs::unwrap_counters(&s.abs, 65536).unwrap();
    let dist_m = pulses.cumulative.last().unwrap()[0] as f64 * trasse_import::comma2k19::PULSE_M;
    let ecef: Vec<[f64; 3]> = s
        .reference
        .iter()
        .map(|r| trasse_import::geodesy::geodetic_to_ecef(r.lat_rad, r.lon_rad, r.alt_m))
        .collect();
    let path_m: f64 =
        ecef.windows(2).map(|w| (0..3).map(|k| (w[1][k] - w[0][k]).powi(2)).sum::<f64>().sqrt()).sum();
    // The wheels cover a slightly longer time span than the poses; CAN speeds are within ~2 %.
    assert!((dist_m / path_m - 1.0).abs() < 0.03, "wheels {dist_m} m, pose path {path_m} m");
    assert_eq!(d.diagnostics.streams.abs.counter_wraps.unwrap().fr, (dist_m / 0.01 / 65536.0) as u64);
    // IMU at rest-free highway driving: gravity on z is ≈ −9.8 on average.
    let az = s.imu.iter().map(|x| x.accel_mps2[2]).sum::<f64>() / s.imu.len() as f64;
    assert!((az + 9.8).abs() < 0.3, "{az}");
    // IMU and wheel times are GPS times inside the pose's span.
    assert!(s.imu[0].time_s > 404106.0 && s.imu[0].time_s < 404107.0);
    assert!(s.abs[0].time_s > 404106.0 && s.abs[0].time_s < 404107.0);
}
