//! `trasse convert` of the real comma2k19 segment: what the outputs say about its
//! heights (orthometric by EGM96) and its reference.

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
    // No geoid separation in the segment: orthometric by EGM96, said, and no warning.
    let warnings = j["warnings"].as_array().unwrap();
    assert!(warnings.iter().all(|w| !w.as_str().unwrap().contains("geoid")), "{warnings:?}");
    let id = j["drive_id"].as_str().unwrap();
    let xml = std::fs::read_to_string(dir.path().join(format!("{id}.xml"))).unwrap();
    assert!(xml.contains("verticalDatum=\"orthometric: EGM96 geoid\""));
    let readme = std::fs::read_to_string(dir.path().join(format!("{id}.README.txt"))).unwrap();
    assert!(readme.contains("Heights: orthometric heights above the EGM96 geoid"), "{readme}");
    let adas = std::fs::read_to_string(dir.path().join(format!("{id}.adas.csv"))).unwrap();
    assert!(
        adas.lines().next().unwrap().ends_with(",elevation_orthometric_egm96_cm,direction"),
        "ADAS header"
    );
    let gdf = std::fs::read_to_string(dir.path().join(format!("{id}.gdf.csv"))).unwrap();
    assert!(gdf.contains(",m (orthometric EGM96),"), "GDF EL unit");
    let db = rusqlite::Connection::open(dir.path().join(format!("{id}.gpkg"))).unwrap();
    let datum: String = db.query_row("SELECT height_datum FROM drives", [], |r| r.get(0)).unwrap();
    assert!(datum.contains("EGM96"), "GeoPackage drives.height_datum: {datum}");
    // The heights: those of --heights ellipsoidal minus EGM96's N there (≈ −32.3 m in
    // San Francisco), PVI by PVI in the LandXML, to 0.1 m.
    let ell_dir = tempfile::tempdir().unwrap();
    let ell = Command::new(env!("CARGO_BIN_EXE_trasse"))
        .args(["convert", seg, "--out", ell_dir.path().to_str().unwrap(), "--heights", "ellipsoidal", "-q"])
        .output()
        .unwrap();
    assert_eq!(ell.status.code(), Some(0), "{}", String::from_utf8_lossy(&ell.stderr));
    let ell_xml = std::fs::read_to_string(ell_dir.path().join(format!("{id}.xml"))).unwrap();
    assert!(ell_xml.contains("verticalDatum=\"ellipsoidal: WGS 84 ellipsoid\""));
    let pvis = |xml: &str| -> Vec<f64> {
        xml.split("<PVI>")
            .skip(1)
            .filter_map(|p| p.split('<').next()?.split_whitespace().nth(1)?.parse().ok())
            .collect()
    };
    let (ortho_h, ell_h) = (pvis(&xml), pvis(&ell_xml));
    assert!(!ortho_h.is_empty() && ortho_h.len() == ell_h.len(), "{ortho_h:?} {ell_h:?}");
    let first = adas.lines().nth(1).unwrap().split(',').collect::<Vec<_>>();
    let (lat, lon): (f64, f64) = (first[2].parse().unwrap(), first[3].parse().unwrap());
    let n = trasse_georef::geoid::egm96_undulation_m(lat, lon);
    assert!((n + 32.3).abs() < 0.5, "EGM96 N {n} m at {lat} {lon}");
    for (o, e) in ortho_h.iter().zip(&ell_h) {
        assert!((o - (e - n)).abs() < 0.1, "PVI elevation {o} m, ellipsoidal {e} m − N {n} m");
    }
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
