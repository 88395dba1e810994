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
    simulate_with(dir, seed, &[]);
}

fn simulate_with(dir: &Path, seed: u64, options: &[&str]) {
    let (seed, track) = (seed.to_string(), track());
    let mut args =
        vec!["simulate", "--track", track.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--seed", &seed];
    args.extend_from_slice(options);
    let out = trasse(&args);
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
    // trajectory of this drive is `the_fused_there_and_back_is_one_road_with_its_lanes`.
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

    // GDF and ADAS: the road was driven both ways, so its radii come once per direction
    // of travel, the way back with the other sign; the geometry type once, for both.
    let gdf = std::fs::read_to_string(out_dir.join(format!("{id}.gdf.csv"))).unwrap();
    let radii = |direction: &str| -> Vec<f64> {
        gdf.lines()
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|f| f[1] == "RA" && f[8] == direction)
            .map(|f| f[2].parse().unwrap())
            .collect()
    };
    let (there, driven_back) = (radii("positive"), radii("negative"));
    assert_eq!(there.len(), arcs.len(), "{gdf}");
    assert_eq!(driven_back, there.iter().map(|r| -r).collect::<Vec<_>>());
    let types = gdf.lines().filter(|l| l.split(',').nth(1) == Some("GT"));
    assert!(
        types.clone().count() == back[0].elements.len() && types.clone().all(|l| l.contains(",both,")),
        "{gdf}"
    );
    let adas = std::fs::read_to_string(out_dir.join(format!("{id}.adas.csv"))).unwrap();
    let per_direction = |d: &str| adas.lines().filter(|l| l.ends_with(&format!(",{d}"))).count();
    assert!(
        per_direction("positive") > 100 && per_direction("positive") == per_direction("negative"),
        "{adas:.400}"
    );
    let gpkg_back: i64 = db
        .query_row("SELECT count(*) FROM adas_profile WHERE direction = 'negative'", [], |r| r.get(0))
        .unwrap();
    assert_eq!(gpkg_back as usize, per_direction("negative"));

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

/// The same drive on its fused trajectory (wheels, gyro and GNSS; the simulator puts
/// its GNSS outage at 45 % of a drive, i.e. at the U-turn): one road, the U-turn, the
/// lanes within 0.2 m. (Until the simulated gyro read the mean rate over each sample,
/// the U-turn's point-sampled curvature jumps turned the dead-reckoned heading by up to
/// 0.9° across the outage, the back pass drifted metres and seeds 1–2 gave two roads.)
#[test]
fn the_fused_there_and_back_is_one_road_with_its_lanes() {
    for seed in [1, 2] {
        let tmp = tempfile::tempdir().unwrap();
        let drive = tmp.path().join("drive");
        simulate(&drive, seed);
        fused_is_one_road_with_its_lanes(&drive, tmp.path(), seed);
    }
}

/// The same with a gyro whose scale factor is 0.5 % off (a MEMS gyro's): the U-turn's
/// 400° of turning make that 2° of heading, which turned the way back 13 m off and
/// swapped the lanes until the fusion estimated the error from the drive (its pilot
/// pass, across the U-turn) and corrected it.
#[test]
fn a_gyro_scale_error_is_found_and_the_there_and_back_stays_one_road() {
    for seed in [1, 2] {
        let tmp = tempfile::tempdir().unwrap();
        let drive = tmp.path().join("drive");
        simulate_with(&drive, seed, &["--gyro-scale-error", "0.005"]);
        let csv = tmp.path().join("t.csv");
        let geo = trasse(&["georef", drive.to_str().unwrap(), "--out", csv.to_str().unwrap()]);
        let said = String::from_utf8_lossy(&geo.stdout).to_string() + &String::from_utf8_lossy(&geo.stderr);
        assert!(geo.status.success(), "{said}");
        let at = said
            .find("gyro scale-factor error estimated from the drive: +")
            .unwrap_or_else(|| panic!("{said}"));
        let percent: f64 = said[at..].split('+').nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
        assert!((percent - 0.5).abs() < 0.1, "seed {seed}: {percent} % for 0.5 %");
        fused_is_one_road_with_its_lanes(&drive, tmp.path(), seed);
    }
}

/// `convert` of `drive` (fused): one road, the U-turn, lanes within 0.2 m of ∓1.75 m.
fn fused_is_one_road_with_its_lanes(drive: &Path, tmp: &Path, seed: u64) {
    let out_dir = tmp.join("out");
    let out = trasse(&[
        "convert",
        drive.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--json",
        "--format",
        "landxml",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let kinds: Vec<&str> =
        summary["connectors"].as_array().unwrap().iter().map(|c| c["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["u_turn"], "seed {seed}: {summary}");
    assert_eq!(summary["roads"].as_array().unwrap().len(), 1, "seed {seed}: {summary}");
    for (p, truth) in summary["passes"].as_array().unwrap().iter().zip([-1.75, 1.75]) {
        let got = p["lane_offset_m"].as_f64().unwrap();
        assert!((got - truth).abs() < 0.2, "seed {seed}: lane offset {got} m, truth {truth} m");
    }
}

/// Three roads round a block (two junction turns, a roundabout, the first road driven
/// again) as a plain position CSV through `trasse recover`: three alignments, named by
/// their first passes, the first road of two passes, three connectors; its GDF rows
/// are for the one direction each road was driven.
#[test]
fn recover_of_a_csv_round_a_block_gives_its_three_roads() {
    let tmp = tempfile::tempdir().unwrap();
    let d = trasse_sim::zoo::drives::round_the_block(1);
    let csv = tmp.path().join("block.csv");
    std::fs::write(&csv, d.to_csv()).unwrap();
    let out_dir = tmp.path().join("out");
    let out = trasse(&[
        "recover",
        csv.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--crs",
        "EPSG:25832",
        "--format",
        "gdf",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("3 roads (4 passes; connectors: 2 junction_turn, 1 roundabout)"), "{stderr}");
    let layout: trasse_core::passes::DriveLayout =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("block.passes.json")).unwrap()).unwrap();
    assert_eq!(layout.passes.iter().map(|p| p.road).collect::<Vec<_>>(), [0, 1, 2, 0]);
    let xml = out_dir.join("block.xml");
    let roads = trasse_export_landxml::read_file(&xml).unwrap();
    let names: Vec<&str> = roads.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["block-r1", "block-r2", "block-r3"]);
    for (k, r) in roads.iter().enumerate() {
        assert_eq!(r.elements.len(), d.roads[k].elements.len(), "{}: {:?}", r.name, r.elements);
    }
    if let Some(xsd) = xsd() {
        if let Ok(v) = Command::new("xmllint").arg("--noout").arg("--schema").arg(&xsd).arg(&xml).output() {
            assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
        }
    }
    let gdf = std::fs::read_to_string(out_dir.join("block.gdf.csv")).unwrap();
    let directions: std::collections::BTreeSet<&str> =
        gdf.lines().skip(1).map(|l| l.split(',').nth(8).unwrap()).collect();
    assert_eq!(directions.into_iter().collect::<Vec<_>>(), ["both", "positive"], "every road driven one way");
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
