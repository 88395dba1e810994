//! `trasse compare` and `trasse simulate --track design.xml` end to end.

use std::path::{Path, PathBuf};
use std::process::Command;

fn trasse(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

/// STN01 from `shared/`, or `None` (reason printed) on a fresh clone.
fn stn01() -> Option<PathBuf> {
    let p = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/real/landxml/STN01_Alignment_exchange.xml"
    ))
    .to_path_buf();
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipping: {} not found", p.display());
        None
    }
}

#[test]
fn compare_a_design_with_its_simulated_truth() {
    let Some(design) = stn01() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("drive");
    let o = trasse(&[
        "simulate",
        "--track",
        design.to_str().unwrap(),
        "--crs",
        "EPSG:32633",
        "--out",
        out.to_str().unwrap(),
        "--minutes",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let truth = out.join("truth.json");
    let o = trasse(&["compare", design.to_str().unwrap(), truth.to_str().unwrap(), "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["pairs"].as_array().unwrap().len(), 9);
    assert_eq!(v["kind_agreement"], 1.0);
    assert!(v["lateral"]["max_abs_m"].as_f64().unwrap() < 1e-6);
    let o = trasse(&["compare", design.to_str().unwrap(), truth.to_str().unwrap()]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("matched 9 pairs, kind agreement 100.0 %, 0 missing, 0 extra"), "{text}");
}

#[test]
fn compare_bad_input_exits_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("cut.xml");
    std::fs::write(&bad, "<LandXML version=\"1.2\">\n<Alignments>\n<Alignment name=\"x\"").unwrap();
    let o = trasse(&["compare", bad.to_str().unwrap(), bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("cut.xml:3"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = trasse(&["compare", "no/such.xml", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no/such.xml"));
}

#[test]
fn simulate_needs_a_crs_for_a_design_without_one() {
    let Some(design) = stn01() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let o = trasse(&["simulate", "--track", design.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--crs"));
    assert!(!out.exists(), "nothing written on failure");
}
