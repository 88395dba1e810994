//! Real data: the comma2k19 example segment (Toyota RAV4, 60 s at ≈ 8 m/s in San
//! Francisco). CAN wheel speeds + the device gyro + u-blox fixes, fused, against the
//! segment's `global_pose` (the dataset's own fused pose, itself good to about a metre).
//! Parameters are the defaults from the sensor specifications — nothing is tuned to
//! this segment. Skipped (passes) when `../shared` is absent.

mod common;
use common::rms;
use std::path::Path;
use trasse_core::angle::wrap_pi;
use trasse_core::TrajectorySource;
use trasse_georef::pipeline::{georeference, GeorefOptions};
use trasse_georef::resample::interpolate;

const SEGMENT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/real/comma2k19-example1/b0c9d2329ad1606b_2018-08-02--08-34-47/40"
);

#[test]
fn fused_trajectory_matches_global_pose() {
    let dir = Path::new(SEGMENT);
    if !dir.is_dir() {
        eprintln!("skipping: {} not found", dir.display());
        return;
    }
    let drive = trasse_import::import_drive(dir, &Default::default()).unwrap();
    // The pose is the reference: keep it out of the fusion.
    let mut streams = drive.streams.clone();
    streams.reference.clear();
    let fused = georeference(&streams, &drive.van, &GeorefOptions::default()).unwrap();
    let crs = fused.trajectory.crs.clone();
    assert_eq!(crs.as_deref(), Some("EPSG:32610"), "UTM zone 10N for San Francisco");
    let gnss = georeference(
        &streams,
        &drive.van,
        &GeorefOptions { source: TrajectorySource::Gnss, ..Default::default() },
    )
    .unwrap();
    let pose = georeference(
        &drive.streams,
        &drive.van,
        &GeorefOptions { source: TrajectorySource::Reference, crs: crs.clone(), ..Default::default() },
    )
    .unwrap();
    // Reference course = direction of its velocity, to grid (the pose's own heading is
    // the device's, mounted ≈ 0.9° off the car's axis).
    let rc = trasse_core::crs::Crs::parse(crs.as_deref().unwrap()).unwrap();
    let rt: Vec<f64> = drive.streams.reference.iter().map(|r| r.time_s).collect();
    let re: Vec<f64> = pose.trajectory.epochs.iter().map(|e| e.easting_m).collect();
    let rn: Vec<f64> = pose.trajectory.epochs.iter().map(|e| e.northing_m).collect();
    let course: Vec<f64> = drive
        .streams
        .reference
        .iter()
        .map(|r| {
            let g = rc.grid_factors(r.lat_rad.to_degrees(), r.lon_rad.to_degrees()).unwrap().convergence_rad;
            r.vel_mps[1].atan2(r.vel_mps[0]) - g
        })
        .collect();
    let course = trasse_georef::reference::unwrap_angles(&course);
    let compare = |t: &trasse_core::Trajectory| -> (f64, f64) {
        let mut pos = Vec::new();
        let mut head = Vec::new();
        for e in &t.epochs {
            let (Some(x), Some(y), Some(c)) = (
                interpolate(&rt, &re, e.time_s),
                interpolate(&rt, &rn, e.time_s),
                interpolate(&rt, &course, e.time_s),
            ) else {
                continue;
            };
            pos.push((e.easting_m - x).hypot(e.northing_m - y));
            if e.heading_rad.is_finite() && e.speed_mps > 2.0 {
                head.push(wrap_pi(e.heading_rad - c).to_degrees());
            }
        }
        (rms(&pos), rms(&head))
    };
    let (fp, fh) = compare(&fused.trajectory);
    let (gp, gh) = compare(&gnss.trajectory);
    eprintln!(
        "comma2k19: fused vs global_pose RMS {fp:.3} m, heading vs pose course {fh:.3}°; raw u-blox {gp:.3} m, course {gh:.3}°; {:?}",
        fused.report.fusion.as_ref().map(|f| (f.fixes_used, f.fixes_rejected))
    );
    // Measured: fused 1.52 m / 0.14°, u-blox 2.09 m / 0.32° — most of the position
    // difference is a constant ≈ 1.4 m along the track (the pose's reference point and
    // time tags differ from the receiver's), which no filter can see.
    assert!(fp <= 2.0, "fused position RMS {fp}");
    assert!(fp <= gp, "fused {fp} worse than the raw fixes {gp}");
    assert!(fh <= 0.5, "fused heading RMS {fh}°");
    assert!(fused.trajectory.epochs.iter().all(|e| e.sigma_e_m.is_finite() && e.sigma_e_m < 5.0));
}
