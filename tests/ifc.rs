//! End-to-end tests of IFC 4.3 in the `trasse` binary: `convert --format ifc` writes
//! the recovered alignment, and `compare` and `simulate --track` read `.ifc` designs
//! (ours and the real ones in ../shared/data/real/ifc/).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn trasse(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

/// `trasse compare A B --json [extra]`: (max lateral offset m, pairs, missing + extra).
fn compare(a: &Path, b: &Path, extra: &[&str]) -> (f64, usize, usize) {
    let mut args = vec!["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    let out = trasse(&args);
    assert!(out.status.success(), "compare: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let n = |k: &str| v[k].as_array().map(Vec::len).unwrap_or(usize::MAX);
    (v["lateral"]["max_abs_m"].as_f64().unwrap(), n("pairs"), n("missing") + n("extra"))
}

#[test]
fn convert_writes_ifc_that_reads_back_as_the_landxml_alignment() {
    let listing = String::from_utf8(trasse(&["formats"]).stdout).unwrap();
    assert!(
        listing.contains("  ifc          IFC 4.3 IfcAlignment") && listing.contains("(.ifc)"),
        "{listing}"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let drive = repo("examples/drives/short");
    let run = trasse(&[
        "convert",
        drive.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--format",
        "ifc,landxml",
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let (ifc, xml) = (out.join("sim-short-seed1.ifc"), out.join("sim-short-seed1.xml"));
    let text = std::fs::read_to_string(&ifc).unwrap();
    assert!(
        text.contains("FILE_SCHEMA(('IFC4X3_ADD2'));") && text.contains("IFCPROJECTEDCRS('EPSG:"),
        "{text}"
    );
    let (offset, pairs, unmatched) = compare(&xml, &ifc, &[]);
    assert!(
        offset < 1e-3 && pairs >= 3 && unmatched == 0,
        "{offset} m, {pairs} pairs, {unmatched} unmatched"
    );
}

#[test]
fn simulate_drives_an_ifc_design_and_compare_reads_it() {
    // The thesis track written as IFC (the library), then driven by the simulator.
    let track = trasse_sim::load_track(&repo("examples/tracks/thesis-ch5.toml")).unwrap();
    let mut design = track.alignment.clone();
    design.crs = Some(track.crs.clone());
    design.profile = Some(track.profile.clone());
    let dir = tempfile::tempdir().unwrap();
    let ifc = dir.path().join("thesis.ifc");
    trasse_export_ifc::write_file(&ifc, &[design], &Default::default()).unwrap();
    let sim = dir.path().join("sim");
    let run = trasse(&[
        "simulate",
        "--track",
        ifc.to_str().unwrap(),
        "--out",
        sim.to_str().unwrap(),
        "--minutes",
        "1",
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let (offset, pairs, unmatched) = compare(&sim.join("truth.json"), &ifc, &[]);
    assert!(
        offset < 1e-3 && pairs == 13 && unmatched == 0,
        "{offset} m, {pairs} pairs, {unmatched} unmatched"
    );
}

#[test]
fn real_ifc_files_are_read_and_bad_ones_named() {
    let real = repo("../shared/data/real");
    if !real.exists() {
        println!("skipping: {} not found", real.display());
        return;
    }
    // ODA's BC001 IFC against the LandXML it was converted from.
    let (ifc, xml) =
        (real.join("ifc/BC001_AL01_OpenDesignAlliance.ifc"), real.join("landxml/BC001_Alignment.xml"));
    let (offset, pairs, unmatched) = compare(&xml, &ifc, &["--alignment", "A50034A"]);
    assert!(
        offset < 1e-3 && pairs == 103 && unmatched == 0,
        "{offset} m, {pairs} pairs, {unmatched} unmatched"
    );
    // buildingSMART's clothoid test file has no CRS: simulate asks for one.
    let clothoid = real.join("ifc/Clothoid_100.0_inf_300_1_Meter.ifc");
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("sim");
    let out = trasse(&["simulate", "--track", clothoid.to_str().unwrap(), "--out", sim.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("the IFC has no IfcProjectedCRS; pass --crs"), "{err}");
    assert!(!sim.exists());
    // A damaged copy: the error names the file, the line and the entity.
    let bad = dir.path().join("bad.ifc");
    let text = std::fs::read_to_string(&clothoid).unwrap().replace(".CLOTHOID.", ".HELMERTCURVE.");
    std::fs::write(&bad, text).unwrap();
    let out = trasse(&["compare", bad.to_str().unwrap(), clothoid.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.ifc:31: expected #29 IFCALIGNMENTHORIZONTALSEGMENT: PredefinedType LINE"),
        "{err}"
    );
}
