//! Small independent readers of the drive files and helpers shared by the tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use trasse_sim::{DriveSummary, SimOptions, Track, Truth};

/// A track file of the repository.
pub fn example_track(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks").join(name)
}

/// A track from TOML text.
pub fn track(text: &str) -> Track {
    trasse_sim::parse_track(text, Path::new("test.toml")).expect("test track parses")
}

/// A flat single-arc track (left turn) of radius `r` and length `len`.
pub fn arc_track(r: f64, len: f64) -> Track {
    track(&format!(
        "crs = \"EPSG:25832\"\n[start]\neasting_m = 513000.0\nnorthing_m = 5403000.0\nazimuth_deg = 90.0\n\
         [[elements]]\ntype = \"arc\"\nradius_m = {r}\nlength_m = {len}\nturn = \"left\"\n"
    ))
}

/// Simulates a drive into a temporary directory.
pub fn simulate(track: &Track, options: &SimOptions) -> (tempfile::TempDir, DriveSummary, Truth) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("drive");
    let summary = trasse_sim::simulate_drive(track, options, &out).expect("simulation runs");
    let truth = Truth::read(&out.join("truth.json")).unwrap();
    (dir, summary, truth)
}

/// One AUTO*.DAT record.
#[derive(Debug, Clone, Copy)]
pub struct Auto {
    pub time_s: f64,
    pub counters: [u64; 4],
}

pub fn read_auto(path: &Path) -> Vec<Auto> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(f.len(), 7, "{l}");
            Auto {
                time_s: f[0].parse().unwrap(),
                counters: std::array::from_fn(|i| f[1 + i].parse().unwrap()),
            }
        })
        .collect()
}

/// Cumulative unwrapped pulse counts (first record = its raw counters).
pub fn unwrap_counters(records: &[Auto]) -> Vec<[u64; 4]> {
    let mut out = Vec::with_capacity(records.len());
    let mut acc = records[0].counters;
    out.push(acc);
    for w in records.windows(2) {
        for (i, a) in acc.iter_mut().enumerate() {
            *a += (w[1].counters[i] + 65536 - w[0].counters[i]) % 65536;
        }
        out.push(acc);
    }
    out
}

/// MOTION*.TXT records: PC time and the seven channels.
pub fn read_motion(path: &Path) -> Vec<(f64, [f64; 7])> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            assert_eq!(v.len(), 8, "{l}");
            (v[0], std::array::from_fn(|i| v[1 + i]))
        })
        .collect()
}

/// SBET records.
pub fn read_sbet(path: &Path) -> Vec<[f64; 17]> {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(bytes.len() % 136, 0);
    bytes
        .chunks_exact(136)
        .map(|r| std::array::from_fn(|i| f64::from_le_bytes(r[i * 8..i * 8 + 8].try_into().unwrap())))
        .collect()
}

/// Linear interpolation of `value` over truth samples at `time_s`.
pub fn interp(times: &[f64], values: &[f64], time_s: f64) -> f64 {
    let i = times.partition_point(|&t| t <= time_s).clamp(1, times.len() - 1);
    let w = (time_s - times[i - 1]) / (times[i] - times[i - 1]);
    values[i - 1] + w * (values[i] - values[i - 1])
}

/// NMEA latitude/longitude field pair to degrees.
pub fn nmea_angle(value: &str, hemi: &str, deg_digits: usize) -> f64 {
    let deg: f64 = value[..deg_digits].parse().unwrap();
    let min: f64 = value[deg_digits..].parse().unwrap();
    let a = deg + min / 60.0;
    if hemi == "S" || hemi == "W" {
        -a
    } else {
        a
    }
}
