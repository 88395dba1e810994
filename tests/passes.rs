//! End to end, a drive that is not one road driven once: the there-and-back track
//! (`examples/tracks/there-and-back.toml`: out in the right-hand lane, a lane-to-lane
//! U-turn, back in the other lane) simulated, converted and recovered from its CSV —
//! one road from two passes, the U-turn a connector, lane offsets of ±1.75 m, in every
//! output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn trasse(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

fn track() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/there-and-back.toml")
}

fn simulate(dir: &Path, seed: u64) {
    let out = trasse(&[
        "simulate",
        "--track",
        track().to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--seed",
        &seed.to_string(),
    ]);
    assert!(out.status.success(), "simulate: {}", String::from_utf8_lossy(&out.stderr));
}

/// The lanes are 3.5 m apart, the centre line's arc R 398.25 m (the out lane's R 400 m
/// less half a lane).
const CENTRE_RADIUS_M: f64 = 398.25;

#[test]
fn there_and_back_converts_to_one_road_with_its_lanes_and_the_u_turn() {
    let tmp = tempfile::tempdir().unwrap();
    let drive = tmp.path().join("drive");
    simulate(&drive, 1);
    // The reference trajectory (the simulated SBET): recovery's part alone; the fused
    // trajectory of this drive is discussed in `fused_passes_are_found_whatever_the_fusion`.
    let out_dir = tmp.path().join("out");
    let (d, o) = (drive.to_str().unwrap(), out_dir.to_str().unwrap());
    let out = trasse(&["convert", d, "--out", o, "--source", "reference", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let id = summary["drive_id"].as_str().unwrap().to_string();
    assert_eq!(summary["roads"].as_array().unwrap().len(), 1, "{summary}");
    let connectors = summary["connectors"].as_array().unwrap();
    assert_eq!(connectors.len(), 1);
    assert_eq!(connectors[0]["kind"], "u_turn");
    let passes = summary["passes"].as_array().unwrap();
    assert_eq!(passes.len(), 2);
    for (p, (forward, offset)) in passes.iter().zip([(true, -1.75), (false, 1.75)]) {
        assert_eq!(p["forward"], forward, "{p}");
        let got = p["lane_offset_m"].as_f64().unwrap();
        assert!((got - offset).abs() < 0.2, "lane offset {got} m, truth {offset} m");
    }

    // LandXML: one alignment, named after the drive, saying what its line is; XSD-valid.
    let xml_path = out_dir.join(format!("{id}.xml"));
    let xml = std::fs::read_to_string(&xml_path).unwrap();
    assert_eq!(xml.matches("<Alignment ").count(), 1);
    assert!(xml.contains("desc=\"reference line: the centre of the driven lanes of 2 pass(es)"), "{xml}");
    let back = trasse_export_landxml::read_file(&xml_path).unwrap();
    let arcs: Vec<f64> = back[0].elements.iter().filter_map(|e| e.radius_m()).collect();
    assert!(!arcs.is_empty(), "{:?}", back[0].elements);
    for r in &arcs {
        assert!((r - CENTRE_RADIUS_M).abs() < 0.5, "arc R {r} m, centre line R {CENTRE_RADIUS_M} m");
    }
    let first = &back[0].elements[0];
    assert!(first.length_m > 100.0, "no element from the drive's start or the U-turn: {first:?}");
    if let Some(xsd) = xsd() {
        let v = Command::new("xmllint").arg("--noout").arg("--schema").arg(&xsd).arg(&xml_path).output();
        match v {
            Ok(v) => assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr)),
            Err(e) => eprintln!("skipping the XSD check: xmllint not runnable ({e})"),
        }
    }

    // GeoPackage: the passes table and the connectors layer.
    let db = rusqlite::Connection::open(out_dir.join(format!("{id}.gpkg"))).unwrap();
    let rows: Vec<(String, f64)> = db
        .prepare("SELECT direction, lane_offset FROM passes ORDER BY pass")
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect();
    assert_eq!(rows.iter().map(|r| r.0.as_str()).collect::<Vec<_>>(), ["forward", "reverse"]);
    let kind: String = db.query_row("SELECT kind FROM connectors", [], |r| r.get(0)).unwrap();
    assert_eq!(kind, "u_turn");

    // `recover` of the same trajectory as a plain CSV does what convert did.
    let csv = tmp.path().join("t.csv");
    let geo = trasse(&["georef", d, "--out", csv.to_str().unwrap(), "--source", "reference"]);
    assert!(geo.status.success(), "{}", String::from_utf8_lossy(&geo.stderr));
    let rec_dir = tmp.path().join("rec");
    let rec = trasse(&[
        "recover",
        csv.to_str().unwrap(),
        "--out",
        rec_dir.to_str().unwrap(),
        "--crs",
        "EPSG:25832",
    ]);
    let stderr = String::from_utf8_lossy(&rec.stderr);
    assert!(rec.status.success(), "{stderr}");
    assert!(stderr.contains("1 road (2 passes; connectors: 1 u_turn)"), "{stderr}");
    let layout: trasse_core::passes::DriveLayout =
        serde_json::from_str(&std::fs::read_to_string(rec_dir.join("t.passes.json")).unwrap()).unwrap();
    let offsets: Vec<f64> = layout.passes.iter().map(|p| p.lane_offset_m).collect();
    let converted: Vec<f64> = passes.iter().map(|p| p["lane_offset_m"].as_f64().unwrap()).collect();
    for (a, b) in offsets.iter().zip(&converted) {
        assert!((a - b).abs() < 0.01, "recover {offsets:?} vs convert {converted:?}");
    }

    // `--passes separate`: one alignment per pass, `<id>-r1` and `<id>-r2`.
    let sep_dir = tmp.path().join("sep");
    let sep = trasse(&[
        "convert",
        d,
        "--out",
        sep_dir.to_str().unwrap(),
        "--source",
        "reference",
        "--passes",
        "separate",
        "--format",
        "landxml",
    ]);
    assert!(sep.status.success(), "{}", String::from_utf8_lossy(&sep.stderr));
    let both = trasse_export_landxml::read_file(sep_dir.join(format!("{id}.xml"))).unwrap();
    let names: Vec<&str> = both.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, [format!("{id}-r1"), format!("{id}-r2")]);
}

/// The fused trajectory of this drive puts its GNSS outage at the U-turn (the
/// simulator's outage sits at 45 % of a drive): the passes and the U-turn are found
/// whatever the fusion makes of the return (on some seeds its back pass drifts several
/// metres, and the two passes then do not match as one road — a georeferencing matter).
#[test]
fn fused_passes_are_found_whatever_the_fusion() {
    let tmp = tempfile::tempdir().unwrap();
    let drive = tmp.path().join("drive");
    simulate(&drive, 3);
    let out_dir = tmp.path().join("out");
    let out = trasse(&["convert", drive.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let kinds: Vec<&str> =
        summary["connectors"].as_array().unwrap().iter().map(|c| c["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["u_turn"], "{summary}");
    assert_eq!(summary["passes"].as_array().unwrap().len(), 2);
}

fn xsd() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/schemas/LandXML-1.2.xsd");
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("skipping the XSD check: {} not found", p.display());
        None
    }
}
