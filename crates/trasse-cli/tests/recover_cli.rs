//! `trasse recover` end to end: a simulated drive georeferenced to a trajectory CSV,
//! then recovered with and without the CSV's CRS.

mod common;

use std::path::Path;
use std::process::Command;

fn trasse(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

#[test]
fn recover_writes_the_alignment_and_warns_without_a_crs() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).display().to_string();
    let track = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/short.toml");
    let sim = trasse(&["simulate", "--track", track.to_str().unwrap(), "--out", &path("d"), "--seed", "6"]);
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
    let geo = trasse(&["georef", &path("d"), "--out", &path("t.csv")]);
    assert!(geo.status.success(), "{}", String::from_utf8_lossy(&geo.stderr));

    let with = trasse(&["recover", &path("t.csv"), "--out", &path("a"), "--crs", "EPSG:25832"]);
    let stderr = String::from_utf8_lossy(&with.stderr);
    assert!(with.status.success(), "{stderr}");
    assert!(!stderr.contains("warning"), "{stderr}");
    let listed: Vec<&str> = std::str::from_utf8(&with.stdout).unwrap().lines().collect();
    assert_eq!(listed, [path("a/t.alignment.json"), path("a/t.passes.json"), path("a/t.xml")]);
    let layout: trasse_core::passes::DriveLayout =
        serde_json::from_str(&std::fs::read_to_string(path("a/t.passes.json")).unwrap()).unwrap();
    assert_eq!(layout.passes.len(), 1, "one road driven once");
    assert!(layout.connectors.is_empty());
    let xml = std::fs::read_to_string(path("a/t.xml")).unwrap();
    assert!(xml.contains("<CoordinateSystem") && xml.contains("epsgCode=\"25832\""), "{xml}");
    // The short track is 1500 m: line, clothoid, arc, clothoid, line and more.
    let back = trasse_export_landxml::read_file(path("a/t.xml")).unwrap();
    assert!((back[0].length_m() - 1500.0).abs() < 15.0, "{}", back[0].length_m());
    assert!(back[0].elements.len() >= 5, "{} elements", back[0].elements.len());

    let without = trasse(&["recover", &path("t.csv"), "--out", &path("b")]);
    assert!(without.status.success());
    let stderr = String::from_utf8_lossy(&without.stderr);
    assert!(stderr.contains("warning: no --crs"), "{stderr}");
    assert!(!std::fs::read_to_string(path("b/t.xml")).unwrap().contains("<CoordinateSystem"));

    let bad = trasse(&["recover", &path("t.csv"), "--out", &path("c"), "--crs", "EPSG:999999"]);
    assert_eq!(bad.status.code(), Some(2), "{}", String::from_utf8_lossy(&bad.stderr));
    assert!(!Path::new(&path("c")).exists(), "nothing written on bad input");
}

#[test]
fn a_trajectory_that_jumps_faster_than_a_vehicle_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    // 20 m/s east for 100 s at 10 Hz, with a 2 km jump north at t = 50 s.
    let mut csv = String::from(trasse_core::trajectory::CSV_HEADER);
    csv.push('\n');
    for i in 0..1000 {
        let north = if i >= 500 { 2000.0 } else { 0.0 };
        csv.push_str(&format!(
            "{:.3},{:.4},{north:.4},,,,,,fused\n",
            1000.0 + 0.1 * i as f64,
            2.0 * i as f64
        ));
    }
    let t = dir.path().join("t.csv");
    std::fs::write(&t, csv).unwrap();
    let out_dir = dir.path().join("a");
    let out = trasse(&["recover", t.to_str().unwrap(), "--out", out_dir.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("moves 2000.0 m in 0.100 s from GPS time 1049.900 s"), "{stderr}");
    assert!(stderr.contains("1 such step"), "{stderr}");
    assert!(!out_dir.exists(), "nothing written");
}

#[test]
fn out_of_range_smoothing_and_a_track_that_reverses_exit_2_without_outputs() {
    let dir = tempfile::tempdir().unwrap();
    // 10 m/s east for 60 s at 10 Hz, then back west along the same line.
    let mut csv = String::from(trasse_core::trajectory::CSV_HEADER);
    csv.push('\n');
    for i in 0..1200 {
        let east = if i < 600 { i as f64 } else { 1199.5 - i as f64 };
        csv.push_str(&format!("{:.3},{east:.4},0.0,,,,,,fused\n", 1000.0 + 0.1 * i as f64));
    }
    let t = dir.path().join("t.csv");
    std::fs::write(&t, csv).unwrap();
    let out_dir = dir.path().join("a");
    let (t, o) = (t.to_str().unwrap(), out_dir.to_str().unwrap());
    // `--smoothing 1e308` once panicked (index out of bounds, exit 101).
    let out = trasse(&["recover", t, "--out", o, "--smoothing", "1e308"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("smoothing σ") && stderr.contains("outside"), "{stderr}");
    assert!(!out_dir.exists(), "nothing written");
    let out = trasse(&["recover", t, "--out", o, "--max-curve-radius", "1e308"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("max_curve_radius_m") && stderr.contains("outside"), "{stderr}");
    assert!(!out_dir.exists(), "nothing written");
    // Out and back as one pass (once exit 0 and "1 elements over 0.1 m"): refused.
    let out = trasse(&["recover", t, "--out", o, "--passes", "whole"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("reverses on itself"), "{stderr}");
    assert!(!out_dir.exists(), "nothing written");
    let out = trasse(&["recover", t, "--out", o, "--passes", "both"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--passes both: expected merged, separate or whole")
    );
    // By default the reversal splits it into two passes over one road: one line.
    let out = trasse(&["recover", t, "--out", o]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("1 road (2 passes; connectors: 1 u_turn)"), "{stderr}");
    let back = trasse_export_landxml::read_file(out_dir.join("t.xml")).unwrap();
    assert_eq!(back.len(), 1);
    assert_eq!(back[0].elements.len(), 1, "one line");
    assert!(back[0].length_m() > 500.0 && back[0].length_m() < 600.0, "{}", back[0].length_m());
}

#[test]
fn what_georef_writes_of_a_100_hz_drive_reads_back_into_recover() {
    let Some(seg) = common::comma2k19_segment() else { return };
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("t.csv");
    let geo = trasse(&["georef", seg, "--out", csv.to_str().unwrap()]);
    assert!(geo.status.success(), "{}", String::from_utf8_lossy(&geo.stderr));
    // Its CAN epochs lie 9-10 ms apart: in milliseconds two of them shared a time, and
    // recover refused the file georef had written.
    let text = std::fs::read_to_string(&csv).unwrap();
    let times: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert!(times.len() > 4900 && times.windows(2).all(|w| w[0] != w[1]), "{} epochs", times.len());
    let rec = trasse(&["recover", csv.to_str().unwrap(), "--out", dir.path().join("a").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&rec.stderr);
    assert!(rec.status.success(), "{stderr}");
    // The 60 s drive covers about 1 km of road.
    let back = trasse_export_landxml::read_file(dir.path().join("a/t.xml")).unwrap();
    assert!((back[0].length_m() - 1010.0).abs() < 20.0, "{}", back[0].length_m());
    // It is one straight kilometre: once a line, an arc of R 85 777 m (σ 8 745 m) and a
    // clothoid through an inflection (radii beyond 25 km are tangents now).
    let kinds: Vec<_> = back[0].elements.iter().map(|e| e.kind).collect();
    assert_eq!(kinds, [trasse_core::ElementKind::Line], "{:?}", back[0].elements);
}

#[test]
fn the_bundled_example_converts_to_its_five_design_elements() {
    // Its last straight was once a line and a 207.6 m clothoid from R 55 772 m to ∞
    // ("1 extra"), the arc's exit clothoid ending at R 55 772 m instead of ∞.
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/drives/short");
    let out = dir.path().join("o");
    let conv = trasse(&["convert", root.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(conv.status.success(), "{}", String::from_utf8_lossy(&conv.stderr));
    let truth = root.join("truth.json");
    let xml = out.join("sim-short-seed1.xml");
    let cmp = trasse(&["compare", truth.to_str().unwrap(), xml.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&cmp.stdout);
    assert!(cmp.status.success(), "{}", String::from_utf8_lossy(&cmp.stderr));
    assert!(text.contains("(5 elements, 1500.0") && text.contains("0 missing, 0 extra"), "{text}");
}

#[test]
fn a_position_only_dead_reckoned_csv_is_identified_from_its_positions() {
    // The thesis ch. 5 combined scenario cut to `time,easting,northing` (no source, σ,
    // speed or heading column): the noise is identified from the positions, and the
    // 13 elements come out as with --heading-bias on (with the source label deciding,
    // default options gave 20 elements).
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).display().to_string();
    let track = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/thesis-ch5.toml");
    let sim = trasse(&[
        "simulate",
        "--track",
        track.to_str().unwrap(),
        "--scenario",
        "combined",
        "--out",
        &path("s"),
    ]);
    assert!(sim.status.success(), "{}", String::from_utf8_lossy(&sim.stderr));
    let csv = std::fs::read_to_string(path("s/combined.csv")).unwrap();
    let bare: String = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(',').take(3).collect::<Vec<_>>().join(",") + "\n")
        .collect();
    assert!(bare.starts_with("time,easting,northing\n"), "{}", &bare[..80.min(bare.len())]);
    std::fs::write(path("p.csv"), bare).unwrap();
    let out = trasse(&["recover", &path("p.csv"), "--out", &path("a"), "--crs", "EPSG:25832"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("13 elements") && stderr.contains("noise heading-random-walk"), "{stderr}");
    // Forced off, the noise is still identified and printed (the σ's follow it), but
    // no heading bias is fitted: the drift comes out as extra elements (18 measured).
    let off = trasse(&["recover", &path("p.csv"), "--out", &path("b"), "--heading-bias", "off"]);
    let stderr = String::from_utf8_lossy(&off.stderr);
    assert!(off.status.success(), "{stderr}");
    assert!(stderr.contains("noise heading-random-walk") && !stderr.contains(" 13 elements"), "{stderr}");
}
