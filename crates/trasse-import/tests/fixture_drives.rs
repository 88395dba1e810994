//! Hand-written drives exactly per drive-formats.md (`tests/fixtures/`): one with a
//! manifest naming every file, one found by name patterns only.

use std::path::{Path, PathBuf};
use trasse_core::stream::FixQuality;
use trasse_import::{import_drive, ImportOptions};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

#[test]
fn manifest_drive_imports_every_stream_with_its_counts() {
    let d = import_drive(&fixture("drive-a"), &ImportOptions::default()).unwrap();
    let s = &d.streams;
    assert_eq!(
        (s.drive_id.as_str(), s.gps_week, d.crs.as_deref()),
        ("fixture-a", Some(1402), Some("EPSG:25832"))
    );
    assert_eq!(s.abs.len(), 40);
    assert_eq!(s.abs_time.len(), 3);
    assert_eq!(s.imu.len(), 300);
    assert_eq!(s.imu_events_pc_s, vec![0.5, 1.5, 2.5]);
    assert_eq!((s.pos_events.channel_1.len(), s.pos_events.channel_2.len()), (5, 3));
    assert_eq!(s.reference.len(), 5);
    assert_eq!(s.gnss.len(), 5);
    assert_eq!(d.van.vehicle.name, "VW LT 35");

    // Clock: channel 2 carries T_gps = T_pc + 315982.4 + 1e-5·T_pc; three pulses → exact quadratic.
    let fit = d.imu_time_fit.as_ref().unwrap();
    assert_eq!((fit.channel, fit.pairs), (Some(2), 3));
    assert!(fit.residual_max_abs_s.unwrap() < 1e-6, "{fit:?}");
    let expect = |pc: f64| pc + 315_982.4 + 1e-5 * pc;
    assert!((s.imu[0].time_s - expect(0.01)).abs() < 2e-6);
    assert!((s.imu[299].time_s - expect(3.0)).abs() < 2e-6);

    let diag = &d.diagnostics.streams;
    let w = diag.abs.counter_wraps.unwrap();
    assert_eq!((w.fr, w.fl, w.br, w.bl), (1, 0, 0, 0));
    assert_eq!(diag.abs.gaps, 1);
    assert!((diag.abs.longest_gap_s.unwrap() - 0.2).abs() < 1e-3);
    assert!((diag.abs.rate_hz.unwrap() - 10.0).abs() < 0.02);
    let st = diag.abs.stationary.as_ref().unwrap();
    assert_eq!(st.periods, 1);
    assert!((st.longest_s - 1.5).abs() < 1e-3, "{st:?}");

    // GNSS: epoch 3 has no fix (a gap, no position), epoch 5 lost its GGA to a bad checksum
    // and keeps the RMC position without height.
    assert_eq!(s.gnss[0].time_s, 315_983.0);
    assert_eq!(s.gnss[2].quality, FixQuality::NoFix);
    assert!(s.gnss[2].lat_deg.is_nan());
    assert!(s.gnss[4].height_m.is_nan() && (s.gnss[4].lat_deg - 48.78).abs() < 1e-12);
    assert_eq!(s.gnss[0].height_m, 298.0);
    assert_eq!(
        (diag.gnss.no_fix_epochs, diag.gnss.bad_checksums, diag.gnss.bad_lines),
        (Some(1), Some(1), 1)
    );
    assert_eq!(diag.gnss.gaps, 1);
    assert!(d.diagnostics.warnings.is_empty(), "{:?}", d.diagnostics.warnings);

    // The JSON of `trasse inspect --json`.
    let j = serde_json::to_value(&d.diagnostics).unwrap();
    assert_eq!(j["drive_id"], "fixture-a");
    for k in ["abs", "imu", "reference", "gnss"] {
        for f in ["records", "start_gps_s", "end_gps_s", "rate_hz", "gaps", "bad_lines"] {
            assert!(j["streams"][k].get(f).is_some(), "streams.{k}.{f}");
        }
    }
    assert_eq!(j["streams"]["abs"]["counter_wraps"]["fr"], 1);
    assert_eq!(j["streams"]["imu"]["records"], 300);
    assert!((j["streams"]["imu"]["start_gps_s"].as_f64().unwrap() - expect(0.01)).abs() < 2e-6);
}

#[test]
fn pattern_drive_without_manifest_or_van_profile() {
    let d = import_drive(&fixture("drive-b"), &ImportOptions::default()).unwrap();
    assert_eq!(d.streams.drive_id, "drive-b");
    assert_eq!((d.streams.abs.len(), d.streams.imu.len()), (5, 10));
    assert_eq!(d.streams.imu[9].accel_mps2[2], -9.75);
    assert!(d.van_path.is_none() && d.imu_time_fit.is_none());
    assert!(d.streams.imu[0].time_s.is_nan());
    let w = &d.diagnostics.warnings;
    assert!(
        w.iter().any(|w| w.contains("no van.toml")) && w.iter().any(|w| w.contains("not synchronised")),
        "{w:?}"
    );
    assert_eq!(d.diagnostics.streams.imu.start_gps_s, None);
}

#[test]
fn drive_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let e = import_drive(dir.path(), &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.contains("no drive files found"), "{e}");
    std::fs::write(dir.path().join("drive.toml"), "[files]\nabs = \"A.DAT\"\nimu_rate = 5\n").unwrap();
    let e = import_drive(dir.path(), &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.contains("drive.toml:3") && e.contains("unknown field `imu_rate`"), "{e}");
    std::fs::write(dir.path().join("drive.toml"), "[files]\nabs = \"A.DAT\"\n").unwrap();
    let e = import_drive(dir.path(), &ImportOptions::default()).unwrap_err().to_string();
    assert!(
        e.contains("drive.toml: expected [files] abs naming an existing file") && e.contains("A.DAT"),
        "{e}"
    );
    std::fs::write(dir.path().join("A.DAT"), "1.0 0 0 0 0 0.00 1\n1.1 0 0 0 0.00 1\n").unwrap();
    let e = import_drive(dir.path(), &ImportOptions::default()).unwrap_err().to_string();
    assert!(e.contains("A.DAT:2 (byte 19): expected 7 whitespace-separated columns, found 6"), "{e}");
    let d = import_drive(dir.path(), &ImportOptions { lenient: true }).unwrap();
    assert_eq!((d.streams.abs.len(), d.diagnostics.streams.abs.bad_lines), (1, 1));
}
