//! The real LandXML files of `shared/data/real/landxml/` read correctly, STN01 matches
//! its published IFC values, and every file survives write → xmllint → read.

mod common;

use common::{assert_same, shared, xmllint};
use std::f64::consts::FRAC_PI_2;
use trasse_core::angle::wrap_pi;
use trasse_core::ElementKind;
use trasse_export_landxml::{read_file_with_report, to_string, write_file, WriteOptions};

const DIR: &str = "data/real/landxml/";

/// Rows of a CSV of STN01_support (BOM stripped, header dropped).
fn csv_rows(name: &str) -> Option<Vec<Vec<String>>> {
    let path = shared(&format!("{DIR}STN01_support/{name}"))?;
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.trim_start_matches('\u{feff}');
    Some(
        text.lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|c| c.trim().to_owned()).collect())
            .collect(),
    )
}

#[test]
fn stn01_matches_published_ifc_values() {
    let (Some(path), Some(rows)) =
        (shared(&format!("{DIR}STN01_Alignment_exchange.xml")), csv_rows("Alignment_horizontal.csv"))
    else {
        return;
    };
    let (alignments, report) = read_file_with_report(&path).unwrap();
    assert_eq!(alignments.len(), 1);
    let a = &alignments[0];
    assert_eq!(a.name, "Asse_BP");
    assert_eq!(report.version.as_deref(), Some("1.2"));
    assert_eq!(rows.len(), a.elements.len());
    let (mut max_pos, mut max_dir, mut max_r, mut max_len) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (row, e) in rows.iter().zip(&a.elements) {
        let num = |i: usize| row[i].parse::<f64>().unwrap();
        let kind = match row[1].as_str() {
            "LINE" => ElementKind::Line,
            "CLOTHOID" => ElementKind::Clothoid,
            "CIRCULARARC" => ElementKind::Arc,
            other => panic!("unexpected IFC segment type {other}"),
        };
        assert_eq!(e.kind, kind, "{}", row[2]);
        // IFC: X = easting, Y = northing, direction counter-clockwise from +X, radius
        // positive to the left and 0 for infinite.
        max_pos = max_pos.max((e.start.easting_m - num(3)).hypot(e.start.northing_m - num(4)));
        max_dir = max_dir.max(wrap_pi(e.start.heading_rad - (FRAC_PI_2 - num(5))).abs());
        for (r, k) in [(num(6), e.curvature_start_per_m), (num(7), e.curvature_end_per_m)] {
            if r == 0.0 {
                assert_eq!(k, 0.0, "{}: tangent end", row[2]);
            } else {
                assert_eq!(r.signum(), k.signum(), "{}: turn sense", row[2]);
                max_r = max_r.max((1.0 / k.abs() - r.abs()).abs());
            }
        }
        max_len = max_len.max((e.length_m - num(8)).abs());
    }
    eprintln!("STN01 vs IFC: position {max_pos:.2e} m, direction {max_dir:.2e} rad, radius {max_r:.2e} m, length {max_len:.2e} m");
    assert!(max_pos <= 1e-3 && max_r <= 1e-3 && max_len <= 1e-3);
    assert!(max_dir <= 1e-6);

    // Stations of the segments.
    let stations = a.element_stations_m();
    for (row, s) in csv_rows("Stationing_values_horizontal_segments.csv").unwrap().iter().zip(&stations) {
        assert!((row[2].parse::<f64>().unwrap() - s).abs() <= 1e-3, "segment {} starts at {s}", row[0]);
    }
    assert!((a.sta_end_m() - 876.2721).abs() <= 1e-3);

    // Vertical: height and gradient at every IFC vertical segment start (distance along from −153.1).
    let profile = a.profile.as_ref().expect("STN01 has a profile");
    for row in csv_rows("Alignment_vertical.csv").unwrap() {
        let station = a.sta_start_m + row[3].parse::<f64>().unwrap();
        let (z, g) = profile.evaluate(station);
        assert!((z - row[5].parse::<f64>().unwrap()).abs() <= 1e-3, "{}: z = {z}", row[2]);
        assert!((g - row[6].parse::<f64>().unwrap()).abs() <= 1e-5, "{}: grade = {g}", row[2]);
    }
    // The file writes directions counter-clockwise from east: reported, not used.
    assert!(
        report.warnings.iter().any(|w| w.contains("counter-clockwise from EAST")),
        "{:?}",
        report.warnings
    );
    assert!(report.max_spiral_end_miss_m < 1e-6, "{}", report.max_spiral_end_miss_m);
}

#[test]
fn bc001_provi_file() {
    let Some(path) = shared(&format!("{DIR}BC001_Alignment.xml")) else { return };
    let (alignments, report) = read_file_with_report(&path).unwrap();
    assert_eq!(alignments.len(), 11);
    let a = &alignments[0];
    assert_eq!(a.name, "A50034A");
    let first = &a.elements[0];
    assert_eq!(first.kind, ElementKind::Arc);
    assert!((first.radius_m().unwrap() - 575.969).abs() < 1e-3);
    assert!(first.curvature_start_per_m < 0.0, "rot=\"cw\" is a right turn");
    // The file's dirStart (5.6720112330 rad, counter-clockwise from north as the XSD says).
    assert!(wrap_pi(first.start.heading_rad + 5.6720112330).abs() < 1e-6);
    // Its length attribute disagrees with its elements: reported, elements used.
    assert!((a.length_m() - 13946.345).abs() < 1e-3);
    assert!(report.warnings.iter().any(|w| w.contains("length=14028.83382")));
    // The zero-length Curve of A50121A is skipped.
    let z = alignments.iter().find(|a| a.name == "A50121A").unwrap();
    assert_eq!(z.elements.len(), 7, "8 in the file, one of zero length");
    assert!(report.warnings.iter().any(|w| w.contains("zero length")));
    assert_eq!(report.spirals, 118);
    assert!(
        report.max_spiral_end_miss_m < 1e-3,
        "clothoid ends within 1 mm: {}",
        report.max_spiral_end_miss_m
    );
    assert!(!report.warnings.iter().any(|w| w.contains("direction attributes")), "directions follow the XSD");
    assert!(alignments.iter().all(|a| a.continuity_defects().0 < 1e-3));
    assert!(alignments.iter().filter(|a| a.profile.is_some()).count() == 11, "all profiles read");
}

#[test]
fn inframodel_file_in_grads() {
    let Some(path) = shared(&format!("{DIR}InfraModel_M3_RS-CL.tg.xml")) else { return };
    let (alignments, report) = read_file_with_report(&path).unwrap();
    assert_eq!(alignments.len(), 1);
    let a = &alignments[0];
    assert_eq!(a.crs.as_deref(), Some("EPSG:3875"));
    assert_eq!(a.elements.len(), 15);
    assert!((a.length_m() - 1266.246238).abs() < 1e-3);
    // First line dir = 372.175565 grads counter-clockwise from north.
    let az = (400.0 - 372.175565) * std::f64::consts::TAU / 400.0;
    assert!(wrap_pi(a.elements[0].start.heading_rad - az).abs() < 1e-6);
    assert!((a.elements[1].radius_m().unwrap() - 250.0).abs() < 1e-6);
    assert!(a.elements[1].curvature_start_per_m < 0.0);
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    let p = a.profile.as_ref().unwrap();
    assert!((p.evaluate(0.0).0 - 16.881249).abs() < 1e-6);
}

#[test]
fn mainbruecke_landxml_1_1() {
    let Some(path) = shared(&format!("{DIR}Mainbruecke_Klingenberg.xml")) else { return };
    let (alignments, report) = read_file_with_report(&path).unwrap();
    assert_eq!(report.version.as_deref(), Some("1.1"));
    let names: Vec<&str> = alignments.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["KREIS1", "A1", "KREIS2", "BAUSTR", "PROV2"]);
    let a1 = &alignments[1];
    assert!((a1.sta_start_m + 75.932).abs() < 1e-9, "negative staStart kept");
    let kinds: Vec<ElementKind> = a1.elements.iter().map(|e| e.kind).collect();
    use ElementKind::*;
    assert_eq!(kinds, [Line, Clothoid, Arc, Clothoid, Line, Line, Arc, Arc, Line]);
    // Line dir="290.4945" degrees is counter-clockwise from east: azimuth 90° − 290.4945°.
    let az = (90.0f64 - 290.4945).to_radians();
    assert!(wrap_pi(a1.elements[0].start.heading_rad - az).abs() < 1e-5);
    assert!(report.warnings.iter().any(|w| w.contains("counter-clockwise from EAST")));
    assert!(report.max_spiral_end_miss_m < 1e-3);
    // Every alignment keeps a profile (A1's repeated PVI at 265.656 is dropped).
    assert!(alignments.iter().all(|a| a.profile.is_some()));
    assert!(report.warnings.iter().any(|w| w.contains("repeated PVI at station 265.656")));
    // KREIS1 is a closed ring of three R = 15 m arcs.
    let ring = &alignments[0];
    assert!(ring.elements.iter().all(|e| (e.radius_m().unwrap() - 15.0).abs() < 2e-4));
    assert!(ring.elements[0].start.distance_to(&ring.elements[2].end()) < 1e-3);
}

#[test]
fn real_files_round_trip_and_validate() {
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "STN01_Alignment_exchange.xml",
        "BC001_Alignment.xml",
        "InfraModel_M3_RS-CL.tg.xml",
        "Mainbruecke_Klingenberg.xml",
    ] {
        let Some(path) = shared(&format!("{DIR}{name}")) else { return };
        let (alignments, _) = read_file_with_report(&path).unwrap();
        let out = dir.path().join(name);
        write_file(&out, &alignments, &WriteOptions { unix_time_s: Some(0), ..Default::default() }).unwrap();
        if let Some(result) = xmllint(&out) {
            result.unwrap_or_else(|e| panic!("{name}: written LandXML fails the XSD:\n{e}"));
        }
        let (back, report) = read_file_with_report(&out).unwrap();
        assert!(
            !report.warnings.iter().any(|w| w.contains("direction attributes")),
            "{name}: {:?}",
            report.warnings
        );
        assert_eq!(back.len(), alignments.len());
        for (a, b) in alignments.iter().zip(&back) {
            assert_same(a, b, 1e-6, 1e-12);
            assert_eq!(a.profile.is_some(), b.profile.is_some());
            if let (Some(p), Some(q)) = (&a.profile, &b.profile) {
                assert_eq!(p, q, "{name} {}: profile", a.name);
            }
        }
        // Deterministic output for a fixed time stamp.
        let again = to_string(&back, &WriteOptions { unix_time_s: Some(0), ..Default::default() }).unwrap();
        assert!(again.contains("date=\"1970-01-01\" time=\"00:00:00\""));
    }
}
