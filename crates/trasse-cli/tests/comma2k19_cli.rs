//! `trasse convert` of the real comma2k19 segment: what the outputs say about its
//! heights and its reference.

mod common;

use std::process::Command;

#[test]
fn comma2k19_outputs_name_their_datum_and_reference() {
    let Some(seg) = common::comma2k19_segment() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_trasse"))
        .args(["convert", seg, "--out", dir.path().to_str().unwrap(), "--json", "--quiet"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // No geoid separation in the segment: ellipsoidal heights, said and warned.
    let warnings = j["warnings"].as_array().unwrap();
    assert!(warnings.iter().any(|w| w.as_str().unwrap().contains("no geoid separation")), "{warnings:?}");
    let id = j["drive_id"].as_str().unwrap();
    let xml = std::fs::read_to_string(dir.path().join(format!("{id}.xml"))).unwrap();
    assert!(xml.contains("verticalDatum=\"ellipsoidal: WGS 84 ellipsoid\""));
    let readme = std::fs::read_to_string(dir.path().join(format!("{id}.README.txt"))).unwrap();
    assert!(readme.contains("Heights: ellipsoidal heights above the WGS 84 ellipsoid."), "{readme}");
    // The reference is named as what it is, and headings are compared with its direction
    // of travel (its orientation's heading points 0.9° off it: 0.92° RMS before).
    let acc = j["accuracy"].as_array().unwrap();
    assert!(acc.iter().all(|a| a["detail"].as_str().unwrap().contains("vs ")), "{acc:?}");
    assert!(acc.iter().all(|a| a["detail"].as_str().unwrap().contains("comma2k19 global_pose")), "{acc:?}");
    assert!(acc.iter().all(|a| !a["detail"].as_str().unwrap().contains("SBET")), "{acc:?}");
    let heading = acc.iter().find(|a| a["quantity"] == "heading difference RMS (moving)").unwrap();
    assert!(heading["detail"].as_str().unwrap().contains("direction of travel"));
    let v = heading["value"].as_f64().unwrap();
    assert!(v < 0.3, "heading difference {v}° RMS");
    // The drive is one straight kilometre (once a line, an R 85 777 m arc and a clothoid
    // through an inflection): one tangent, so no curve and no turn in any output. How an
    // inflecting clothoid is labelled is tested in the GeoPackage and report crates.
    assert_eq!(xml.matches("<Line").count(), 1, "one tangent");
    assert_eq!(xml.matches("<Spiral").count() + xml.matches("<Curve").count(), 0);
}
