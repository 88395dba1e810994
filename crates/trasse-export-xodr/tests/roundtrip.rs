//! Round trip: alignments written as OpenDRIVE, read back by the crate's reader and
//! evaluated agree with the originals within 1 mm at every 10 m (positions and
//! elevations); the sources are the simulator's thesis track, the example drive's
//! true alignment and the real BC001 design (read by the LandXML reader).

use std::path::{Path, PathBuf};
use trasse_core::Alignment;
use trasse_export_xodr::{read_str, to_string, WriteOptions};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn options() -> WriteOptions {
    WriteOptions { drive_id: Some("test".into()), unix_time_s: Some(0), ..WriteOptions::default() }
}

/// Writes, reads back, and returns the largest plan and elevation differences, m,
/// over samples every 10 m of every alignment; `one_to_one`: one geometry per element
/// (no collinear lines to merge).
fn round_trip(alignments: &[Alignment], options: &WriteOptions, one_to_one: bool) -> (f64, f64, usize) {
    let text = to_string(alignments, options).expect("writes");
    let file = read_str(&text, None).expect("reads back");
    assert_eq!((file.revision, file.roads.len()), ((1, 8), alignments.len()));
    let (mut worst_xy, mut worst_z, mut n) = (0.0f64, 0.0f64, 0);
    for (a, road) in alignments.iter().zip(&file.roads) {
        let b = &road.alignment;
        if one_to_one {
            assert_eq!(b.elements.len(), a.elements.len(), "one geometry per element");
        } else {
            assert!(b.elements.len() <= a.elements.len(), "collinear lines merged, nothing added");
        }
        assert_eq!(b.sta_start_m, a.sta_start_m, "start station restored");
        assert!((road.length_m - a.length_m()).abs() < 1e-9);
        for (ea, eb) in a.elements.iter().zip(&b.elements).take_while(|_| one_to_one) {
            assert_eq!(ea.kind, eb.kind);
            assert_eq!(
                (ea.curvature_start_per_m, ea.curvature_end_per_m),
                (eb.curvature_start_per_m, eb.curvature_end_per_m)
            );
        }
        for p in a.sample(10.0) {
            let q = b.pose_at(p.station_m);
            worst_xy = worst_xy.max(p.pose.distance_to(&q));
            if let Some(profile) = &a.profile {
                let z = road.elevation_at(p.station_m - a.sta_start_m).expect("elevation records");
                worst_z = worst_z.max((profile.evaluate(p.station_m).0 - z).abs());
            } else {
                assert!(road.elevation.is_empty());
            }
            n += 1;
        }
    }
    (worst_xy, worst_z, n)
}

#[test]
fn thesis_track_round_trips_within_a_millimetre() {
    let track = trasse_sim::load_track(&repo().join("examples/tracks/thesis-ch5.toml")).expect("track");
    let a = track.alignment;
    assert_eq!(a.elements.len(), 13);
    let text = to_string(std::slice::from_ref(&a), &options()).unwrap();
    assert!(text.contains("<geoReference><![CDATA[+proj=utm +zone=32"), "PROJ string of EPSG:25832");
    assert!(text.contains("<offset x=\""), "UTM coordinates are written relative to a local origin");
    assert_eq!(text.matches("<spiral ").count(), 6);
    assert_eq!(text.matches("<arc ").count(), 3);
    assert_eq!(text.matches("<line/>").count(), 4);
    // The start: 513000 E, 5403000 N, azimuth 60° = hdg 30°.
    let file = read_str(&text, None).unwrap();
    let first = &file.roads[0].alignment.elements[0];
    assert!(
        (first.start.easting_m - 513_000.0).abs() < 1e-9
            && (first.start.northing_m - 5_403_000.0).abs() < 1e-9
    );
    let g = text.split("<geometry ").nth(1).unwrap();
    let hdg: f64 = g.split("hdg=\"").nth(1).unwrap().split('"').next().unwrap().parse().unwrap();
    assert!((hdg - 30f64.to_radians()).abs() < 1e-12, "hdg {hdg}");
    let (xy, z, n) = round_trip(&[a], &options(), true);
    println!("thesis track: {n} samples, max plan {xy:.2e} m, max elevation {z:.2e} m");
    assert!(n > 700 && xy < 1e-3 && z < 1e-3, "{xy} {z}");
}

#[test]
fn example_drive_truth_round_trips_within_a_millimetre() {
    let text = std::fs::read_to_string(repo().join("examples/drives/short/truth.json")).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let a = Alignment::from_json(&value["alignment"].to_string()).unwrap();
    let (xy, z, n) = round_trip(&[a], &options(), true);
    println!("example drive truth: {n} samples, max plan {xy:.2e} m, max elevation {z:.2e} m");
    assert!(n > 10 && xy < 1e-3 && z < 1e-3, "{xy} {z}");
}

#[test]
fn bc001_round_trips_within_a_millimetre() {
    let path = repo().join("../shared/data/real/landxml/BC001_Alignment.xml");
    if !path.exists() {
        println!("skipping: {} not found (a clone without ../shared)", path.display());
        return;
    }
    let alignments = trasse_export_landxml::read_file(&path).expect("BC001 reads");
    assert!(alignments.len() > 10);
    let spirals: usize = alignments
        .iter()
        .flat_map(|a| &a.elements)
        .filter(|e| e.kind == trasse_core::ElementKind::Clothoid)
        .count();
    let (xy, z, n) = round_trip(&alignments, &options(), false);
    println!(
        "BC001: {} alignments, {spirals} clothoids, {n} samples, max plan {xy:.2e} m, max elevation {z:.2e} m",
        alignments.len()
    );
    assert!(xy < 1e-3 && z < 1e-3, "{xy} {z}");
}

#[test]
fn local_frame_is_written_as_is_and_bad_widths_are_refused() {
    use trasse_core::alignment::ElementSpec;
    let a = Alignment::from_chain(
        "local",
        trasse_core::Pose::new(10.0, 20.0, 0.0),
        -25.0,
        &[
            ElementSpec::Line { length_m: 50.0 },
            ElementSpec::Clothoid { length_m: 40.0, curvature_start_per_m: 0.0, curvature_end_per_m: -0.01 },
            ElementSpec::Clothoid {
                length_m: 60.0,
                curvature_start_per_m: -0.01,
                curvature_end_per_m: 0.005,
            },
        ],
    )
    .unwrap();
    let text = to_string(std::slice::from_ref(&a), &options()).unwrap();
    assert!(!text.contains("<offset") && !text.contains("<geoReference"), "{text}");
    assert!(text.contains("curvStart=\"-0.01\" curvEnd=\"0.005\""), "an S-spiral stays one spiral");
    let (xy, _, _) = round_trip(std::slice::from_ref(&a), &options(), true);
    assert!(xy < 1e-9, "{xy}");
    let e = to_string(&[a], &WriteOptions { lane_width_m: 0.0, ..options() }).unwrap_err();
    assert!(e.to_string().contains("lane width"), "{e}");
    assert!(to_string(&[], &options()).is_err());
}
