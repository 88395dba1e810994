//! `trasse georef` and `trasse calibrate` end to end on a simulated drive.

use std::path::Path;
use std::process::Command;

fn trasse(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

fn simulate(dir: &Path) -> String {
    let track = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/short.toml");
    let drive = dir.join("drive");
    let o = trasse(&[
        "simulate",
        "--track",
        track.to_str().unwrap(),
        "--out",
        drive.to_str().unwrap(),
        "--seed",
        "4",
        "--minutes",
        "4",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    drive.display().to_string()
}

#[test]
fn georef_writes_every_source_and_calibrate_writes_a_usable_van() {
    let dir = tempfile::tempdir().unwrap();
    let drive = simulate(dir.path());
    let out = |name: &str| dir.path().join(name).display().to_string();

    let o = trasse(&["georef", &drive, "--out", &out("fused.csv"), "--report", &out("report.json")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out("fused.csv")).unwrap();
    let mut lines = csv.lines();
    // The height column names the datum: orthometric by the GGA's geoid separation.
    assert_eq!(
        lines.next(),
        Some("time,easting,northing,height_orthometric,heading_deg,speed_mps,sigma_e_m,sigma_n_m,source")
    );
    let summary = String::from_utf8_lossy(&o.stderr);
    assert!(summary.contains("orthometric heights"), "{summary}");
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 2000, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r.ends_with(",fused") && r.split(',').count() == 9));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out("report.json")).unwrap()).unwrap();
    assert_eq!(report["crs"], "EPSG:25832");
    assert!(report["fusion"]["fixes_used"].as_u64().unwrap() > 100);

    for (source, rows_at_least) in [("dr", 2000), ("gnss", 100), ("reference", 5000)] {
        let o = trasse(&["georef", &drive, "--out", &out(&format!("{source}.csv")), "--source", source]);
        assert!(o.status.success(), "{source}: {}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(out(&format!("{source}.csv"))).unwrap();
        assert!(csv.lines().count() > rows_at_least, "{source}");
        assert!(csv.lines().nth(1).unwrap().ends_with(&format!(",{source}")));
    }

    // Ellipsoidal on request: 48.0 m higher at every epoch (the simulated separation),
    // and -q prints nothing.
    let o = trasse(&["georef", &drive, "--out", &out("ell.csv"), "--heights", "ellipsoidal", "-q"]);
    assert!(o.status.success() && o.stderr.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
    let ell = std::fs::read_to_string(out("ell.csv")).unwrap();
    assert!(ell.starts_with("time,easting,northing,height_ellipsoidal,"));
    let h = |row: &str| row.split(',').nth(3).unwrap().parse::<f64>().unwrap();
    for (o, e) in rows.iter().zip(ell.lines().skip(1)).step_by(97) {
        assert!((h(e) - h(o) - 48.0).abs() < 2e-4, "{o} vs {e}");
    }

    let o = trasse(&["georef", &drive, "--out", &out("traj.json"), "--json"]);
    assert!(o.status.success());
    let t: trasse_core::Trajectory =
        serde_json::from_str(&std::fs::read_to_string(out("traj.json")).unwrap()).unwrap();
    assert_eq!(t.crs.as_deref(), Some("EPSG:25832"));
    assert_eq!(t.height_datum, trasse_core::HeightDatum::Orthometric);
    assert_eq!(t.epochs.len(), rows.len());

    let o = trasse(&["calibrate", &drive, "--out", &out("van-calibrated.toml")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let van = trasse_import::manifest::read_van(Path::new(&out("van-calibrated.toml"))).unwrap();
    assert!(van.abs.scale_factor_sigma_m_per_pulse.is_some());
    let o = trasse(&["georef", &drive, "--out", &out("cal.csv"), "--van", &out("van-calibrated.toml")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn georef_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nothing").display().to_string();
    let out = dir.path().join("x.csv").display().to_string();
    let o = trasse(&["georef", &missing, "--out", &out]);
    assert_eq!(o.status.code(), Some(2));
    let o = trasse(&["georef", &missing, "--out", &out, "--source", "simulated"]);
    assert_eq!(o.status.code(), Some(2));
    // A drive without a reference trajectory: --source reference and calibrate are bad input.
    let drive = simulate(dir.path());
    std::fs::remove_file(Path::new(&drive).join("SBET1.OUT")).unwrap();
    let manifest = Path::new(&drive).join("drive.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let kept: Vec<&str> = text.lines().filter(|l| !l.trim_start().starts_with("reference")).collect();
    std::fs::write(&manifest, kept.join("\n")).unwrap();
    let o = trasse(&["georef", &drive, "--out", &out, "--source", "reference"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!Path::new(&out).exists(), "no output on failure");
    let o = trasse(&["calibrate", &drive, "--out", &out]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("reference trajectory"));
    let o = trasse(&["georef", &drive, "--out", &out, "--crs", "EPSG:4326"]);
    assert_eq!(o.status.code(), Some(2));
}
