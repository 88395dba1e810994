//! Heights in the agency's datum (issue 20): orthometric by default where the GGA
//! gives the geoid separation, EGM96 where it gives none, ellipsoidal on request.

mod common;
use common::*;
use std::path::Path;
use trasse_core::{HeightDatum, TrajectorySource};
use trasse_georef::pipeline::{georeference, GeorefOptions};

#[test]
fn heights_are_orthometric_by_the_receivers_geoid_separation() {
    // The simulator writes GGA altitude = ellipsoidal truth − 48.0 m, separation 48.0 m.
    let d = sim_drive("short.toml", 7, 3.0);
    let n_m = d.truth.errors.geoid_separation_m;
    assert_eq!(n_m, 48.0);
    let truth = TruthSeries::new(&d.truth.trajectory);
    let run = |source, heights| {
        let o = GeorefOptions { crs: d.imported.crs.clone(), source, heights, ..Default::default() };
        georeference(&d.imported.streams, &d.imported.van, &o).unwrap()
    };
    // The reference (SBET) carries the true heights: orthometric = truth − N to 0.1 m.
    let r = run(TrajectorySource::Reference, HeightDatum::Orthometric);
    assert_eq!(r.trajectory.height_datum, HeightDatum::Orthometric);
    assert_eq!(r.report.height_datum, HeightDatum::Orthometric);
    let worst = r
        .trajectory
        .epochs
        .iter()
        .filter_map(|e| truth.height_error(e.time_s, e.height_m + n_m))
        .fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(worst < 0.1, "reference heights {worst} m off the orthometric truth");
    // The fused trajectory: the same epochs 48.0 m lower than its ellipsoidal heights,
    // and no farther from the orthometric truth than the GNSS fixes (σ 2 m, τ 100 s).
    let ortho = run(TrajectorySource::Fused, HeightDatum::Orthometric);
    let ell = run(TrajectorySource::Fused, HeightDatum::Ellipsoidal);
    assert_eq!(ell.trajectory.height_datum, HeightDatum::Ellipsoidal);
    assert!(ortho.report.warnings.iter().all(|w| !w.contains("geoid")), "{:?}", ortho.report.warnings);
    for (o, e) in ortho.trajectory.epochs.iter().zip(&ell.trajectory.epochs) {
        assert!((e.height_m - o.height_m - n_m).abs() < 1e-9, "{} vs {}", o.height_m, e.height_m);
    }
    let err: Vec<f64> = ortho
        .trajectory
        .epochs
        .iter()
        .filter_map(|e| truth.height_error(e.time_s, e.height_m + n_m))
        .collect();
    let raw = raw_gnss_height_rms(&d, &truth);
    eprintln!("fused orthometric heights: RMS {:.3} m off the truth, the GNSS fixes {raw:.3} m", rms(&err));
    assert!(rms(&err) <= raw, "RMS {} vs the fixes' {raw}", rms(&err));
}

#[test]
fn comma2k19_heights_are_orthometric_by_egm96() {
    let dir = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/real/comma2k19-example1/b0c9d2329ad1606b_2018-08-02--08-34-47/40"
    ));
    if !dir.is_dir() {
        eprintln!("skipping: {} not found", dir.display());
        return;
    }
    let drive = trasse_import::import_drive(dir, &Default::default()).unwrap();
    assert!(drive.streams.gnss.iter().all(|f| f.geoid_separation_m.is_nan()));
    // global_pose (ellipsoidal) reduced by EGM96, sampled every 250 m and interpolated:
    // against EGM96 evaluated at every epoch, the orthometric truth.
    let pose = |heights| {
        let o = GeorefOptions { source: TrajectorySource::Reference, heights, ..Default::default() };
        georeference(&drive.streams, &drive.van, &o).unwrap()
    };
    let (ortho, ell) = (pose(HeightDatum::Orthometric), pose(HeightDatum::Ellipsoidal));
    assert_eq!(ortho.trajectory.height_datum, HeightDatum::OrthometricEgm96);
    assert_eq!(ell.trajectory.height_datum, HeightDatum::Ellipsoidal);
    assert!(ortho.report.warnings.iter().all(|w| !w.contains("geoid")), "{:?}", ortho.report.warnings);
    let crs = trasse_core::crs::Crs::parse(ell.trajectory.crs.as_deref().unwrap()).unwrap();
    let mut worst: f64 = 0.0;
    for (o, e) in ortho.trajectory.epochs.iter().zip(&ell.trajectory.epochs) {
        let (lat, lon) = crs.to_geographic(e.easting_m, e.northing_m).unwrap();
        let truth = e.height_m - trasse_georef::geoid::egm96_undulation_m(lat, lon);
        worst = worst.max((o.height_m - truth).abs());
    }
    eprintln!("comma2k19: interpolated EGM96 N departs from N at every epoch by {worst:.1e} m at most");
    assert!(worst < 0.01, "interpolated EGM96 heights {worst} m off the orthometric truth");
    // San Francisco: N ≈ −32.3 m, so heights rise by ≈ 32 m.
    let rise = ortho.trajectory.epochs[0].height_m - ell.trajectory.epochs[0].height_m;
    assert!((rise - 32.4).abs() < 1.0, "EGM96 N at the drive {} m", -rise);

    // The u-blox altitude is ellipsoidal like global_pose's (measured: 1.1 m apart on
    // average; an altitude above sea level would be ≈ 32 m above it in San Francisco):
    // both reduced by EGM96, they stay that close.
    let o = GeorefOptions { source: TrajectorySource::Gnss, ..Default::default() };
    let g = georeference(&drive.streams, &drive.van, &o).unwrap();
    assert_eq!(g.trajectory.height_datum, HeightDatum::OrthometricEgm96);
    assert!(g.report.warnings.iter().all(|w| !w.contains("geoid")), "{:?}", g.report.warnings);
    let t: Vec<f64> = ortho.trajectory.epochs.iter().map(|e| e.time_s).collect();
    let h: Vec<f64> = ortho.trajectory.epochs.iter().map(|e| e.height_m).collect();
    let d: Vec<f64> = g
        .trajectory
        .epochs
        .iter()
        .filter_map(|e| Some(e.height_m - trasse_georef::resample::interpolate(&t, &h, e.time_s)?))
        .collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    assert!(mean.abs() < 3.0, "u-blox orthometric height {mean} m off global_pose's");
    // Asked for ellipsoidal heights: ellipsoidal, no warning.
    let o = GeorefOptions { heights: HeightDatum::Ellipsoidal, ..o };
    let quiet = georeference(&drive.streams, &drive.van, &o).unwrap();
    assert_eq!(quiet.trajectory.height_datum, HeightDatum::Ellipsoidal);
    assert!(quiet.report.warnings.iter().all(|w| !w.contains("geoid")), "{:?}", quiet.report.warnings);
}

#[test]
fn a_drive_without_gnss_gets_egm96_heights() {
    // An SBET-only drive: no GNSS fixes at all. 20 km north-east from Stuttgart in
    // UTM 32N, an epoch every 50 m, one without a position.
    use trasse_core::crs::{Crs, CrsBackend};
    use trasse_core::{Trajectory, TrajectoryEpoch};
    let crs = Crs::parse("EPSG:32632").unwrap();
    let (e0, n0) = crs.to_grid(48.78, 9.18).unwrap();
    let epochs: Vec<TrajectoryEpoch> = (0..400)
        .map(|k| {
            let s = 50.0 * k as f64;
            let nan = if k == 7 { f64::NAN } else { 0.0 };
            TrajectoryEpoch {
                time_s: k as f64,
                easting_m: e0 + s * 0.6 + nan,
                northing_m: n0 + s * 0.8,
                height_m: 300.0,
                heading_rad: 0.6f64.atan2(0.8),
                speed_mps: 50.0,
                sigma_e_m: 0.05,
                sigma_n_m: 0.05,
                source: TrajectorySource::Reference,
            }
        })
        .collect();
    let mut t = Trajectory {
        crs: Some("EPSG:32632".into()),
        gps_week: None,
        height_datum: HeightDatum::Ellipsoidal,
        epochs,
    };
    let before = t.clone();
    let w = trasse_georef::pipeline::apply_height_datum(
        &mut t,
        &[],
        HeightDatum::Orthometric,
        CrsBackend::Proj4rs,
    );
    assert_eq!(w, None);
    assert_eq!(t.height_datum, HeightDatum::OrthometricEgm96);
    let mut worst: f64 = 0.0;
    for (a, b) in t.epochs.iter().zip(&before.epochs) {
        if !b.easting_m.is_finite() {
            // Takes N at the distance reached: the previous epoch's.
            assert!(a.height_m.is_finite());
            continue;
        }
        let (lat, lon) = crs.to_geographic(b.easting_m, b.northing_m).unwrap();
        let n = trasse_georef::geoid::egm96_undulation_m(lat, lon);
        if b.time_s == 0.0 {
            eprintln!("EGM96 N at {lat:.4} {lon:.4}: {n:.3} m");
        }
        worst = worst.max((a.height_m - (b.height_m - n)).abs());
    }
    eprintln!(
        "20 km near Stuttgart: interpolated EGM96 N departs from N at every epoch by {worst:.1e} m at most"
    );
    assert!(worst < 0.005, "{worst} m");
    // Ellipsoidal asked for: nothing changes.
    let mut e = before.clone();
    assert_eq!(
        trasse_georef::pipeline::apply_height_datum(
            &mut e,
            &[],
            HeightDatum::Ellipsoidal,
            CrsBackend::Proj4rs
        ),
        None
    );
    assert_eq!(e.height_datum, HeightDatum::Ellipsoidal);
    assert!(e.epochs.iter().all(|p| p.height_m == 300.0), "heights unchanged");
}
