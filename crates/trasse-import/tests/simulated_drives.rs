//! Every simulator drive and scenario imports with the counts the simulator wrote.

use std::path::Path;
use trasse_core::stream::FixQuality;
use trasse_import::{import_drive, read_trajectory_csv, ImportOptions};
use trasse_sim::{load_track, simulate_drive, write_scenario, Scenario, SimOptions};

fn track(name: &str) -> trasse_sim::Track {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks").join(name);
    load_track(&p).unwrap()
}

fn check_drive(track_name: &str, options: &SimOptions) {
    let dir = tempfile::tempdir().unwrap();
    let sum = simulate_drive(&track(track_name), options, dir.path()).unwrap();
    let d = import_drive(dir.path(), &ImportOptions::default()).unwrap();
    let s = &d.streams;
    let n = |name: &str| sum.records(name).unwrap_or_else(|| panic!("{name} not written"));
    assert_eq!(s.abs.len() as u64, n("AUTO1.DAT"));
    assert_eq!(s.abs_time.len() as u64, n("TIME1.RAW"));
    let imu_name = if options.imu_binary { "MOTION1.BIN" } else { "MOTION1.TXT" };
    assert_eq!(s.imu.len() as u64, n(imu_name));
    assert_eq!(s.imu_events_pc_s.len() as u64, n("MPEVENT1.TXT"));
    let pe = sum.file("POSEVENT1.TXT").unwrap();
    assert_eq!(d.diagnostics.streams.pos_events.records, pe.records);
    assert_eq!(s.pos_events.channel_1.len() as u64, pe.part("channel 1 events").unwrap());
    assert_eq!(s.pos_events.channel_2.len() as u64, pe.part("channel 2 events").unwrap());
    assert_eq!(s.reference.len() as u64, n("SBET1.OUT"));
    let g = sum.file("GPS1.NMEA").unwrap();
    assert_eq!(s.gnss.len() as u64, g.part("GGA").unwrap());
    let with_fix = s.gnss.iter().filter(|f| f.quality != FixQuality::NoFix).count() as u64;
    assert_eq!(with_fix, g.part("GGA fix").unwrap());
    assert_eq!(s.gps_week, Some(sum.gps_week));
    // Every line was good: nothing skipped, no warnings.
    let st = &d.diagnostics.streams;
    for (k, sd) in [("abs", &st.abs), ("imu", &st.imu), ("gnss", &st.gnss), ("reference", &st.reference)] {
        assert_eq!(sd.bad_lines, 0, "{k}: {:?}", sd.problems);
    }
    assert!(d.diagnostics.warnings.is_empty(), "{:?}", d.diagnostics.warnings);
    // The IMU is on GPS time: within the drive, and the sync pulses fit to well under a ms.
    let fit = d.imu_time_fit.as_ref().expect("synchronised");
    assert!(fit.residual_rms_s.unwrap() < 1e-3, "{fit:?}");
    let (t0, t1) = (sum.start_time_s, sum.start_time_s + sum.duration_s);
    assert!(s.imu[0].time_s > t0 - 1.0 && s.imu.last().unwrap().time_s < t1 + 1.0);
    assert!((s.abs[0].time_s - t0).abs() < 1.0);
}

#[test]
fn simulated_ascii_drive_imports_with_written_counts() {
    check_drive("short.toml", &SimOptions { seed: 3, minutes: Some(2.0), ..Default::default() });
}

#[test]
fn simulated_binary_drive_imports_with_written_counts() {
    check_drive(
        "short.toml",
        &SimOptions { seed: 4, minutes: Some(1.0), imu_binary: true, ..Default::default() },
    );
}

#[test]
fn simulated_thesis_track_drive_imports_with_written_counts() {
    check_drive("thesis-ch5.toml", &SimOptions { seed: 5, minutes: Some(1.5), ..Default::default() });
}

#[test]
fn every_scenario_reads_back_as_a_trajectory() {
    let t = track("thesis-ch5.toml");
    let dir = tempfile::tempdir().unwrap();
    for sc in Scenario::ALL {
        let csv = write_scenario(&t, sc, 1, dir.path()).unwrap();
        let expected = trasse_sim::scenario::scenario_trajectory(&t, sc, 1);
        let got = read_trajectory_csv(&csv, Some(&t.crs)).unwrap();
        assert_eq!(got.epochs.len(), expected.epochs.len(), "{}", sc.name());
        let (a, b) = (got.epochs.last().unwrap(), expected.epochs.last().unwrap());
        assert!((a.easting_m - b.easting_m).abs() < 1e-3 && (a.northing_m - b.northing_m).abs() < 1e-3);
    }
}
