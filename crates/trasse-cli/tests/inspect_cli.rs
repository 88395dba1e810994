//! `trasse inspect`: the summary, the JSON keys scripts rely on, and exit codes.

mod common;

use std::path::Path;
use std::process::Command;

fn trasse(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_trasse")).args(args).output().expect("trasse runs")
}

fn fixture(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../trasse-import/tests/fixtures")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn inspect_json_has_the_documented_keys() {
    let out = trasse(&["inspect", &fixture("drive-a"), "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["drive_id"], "fixture-a");
    for k in ["abs", "imu", "reference", "gnss"] {
        for f in ["records", "start_gps_s", "end_gps_s", "rate_hz", "gaps", "bad_lines"] {
            assert!(j["streams"][k].get(f).is_some(), "streams.{k}.{f} missing");
        }
    }
    assert_eq!(j["streams"]["abs"]["records"], 40);
    assert_eq!(j["streams"]["abs"]["counter_wraps"]["fr"], 1);
    // IMU times are GPS times after synchronisation: PC 0.01 s + 315982.4 + 1e-5·0.01.
    let t0 = j["streams"]["imu"]["start_gps_s"].as_f64().unwrap();
    assert!((t0 - 315_982.410_000_1).abs() < 1e-5, "{t0}");
    assert!(j["streams"]["imu"]["time_fit"]["residual_rms_s"].as_f64().unwrap() < 1e-6);
}

#[test]
fn inspect_table_summarises_each_stream() {
    let out = trasse(&["inspect", &fixture("drive-a")]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("drive fixture-a (van), GPS week 1402"), "{text}");
    assert!(text.contains("abs: counter wraps fr 1 fl 0 br 0 bl 0"), "{text}");
    assert!(text.contains("1 stationary periods"), "{text}");
    assert!(text.contains("fitted to POSEVENT channel 2"), "{text}");
    assert!(text.contains("gnss: 1 epochs without fix"), "{text}");
}

#[test]
fn bad_input_exits_2_naming_file_and_line_and_lenient_counts() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("AUTO1.DAT"),
        "1.0 0 0 0 0 0.00 1\n1.1 0 0 x 0 0.00 1\n1.2 1 1 1 1 0.00 1\n",
    )
    .unwrap();
    let d = dir.path().to_str().unwrap();
    let out = trasse(&["inspect", d]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("AUTO1.DAT:2 (byte 19)") && err.contains("rear-right pulse counter"), "{err}");
    let out = trasse(&["inspect", d, "--lenient", "--json"]);
    assert_eq!(out.status.code(), Some(0));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (j["streams"]["abs"]["records"].as_u64(), j["streams"]["abs"]["bad_lines"].as_u64()),
        (Some(2), Some(1))
    );
    assert_eq!(trasse(&["inspect", "no/such/drive"]).status.code(), Some(2));
}

#[test]
fn inspect_reads_the_comma2k19_segment() {
    let Some(seg) = common::comma2k19_segment() else { return };
    let out = trasse(&["inspect", seg, "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["layout"], "comma2k19");
    assert_eq!(j["streams"]["reference"]["records"], 1200);
    assert_eq!(j["streams"]["gnss"]["records"], 579);
    // The CAN wheel speeds arrive bunched (2-26 ms apart, median 11 ms): jitter, not the
    // 694 gaps of a 1.5-median rule; the u-blox's 19 missing 10 Hz fixes are gaps.
    assert_eq!(j["streams"]["abs"]["gaps"], 0);
    assert_eq!(j["streams"]["gnss"]["gaps"], 19);
}
