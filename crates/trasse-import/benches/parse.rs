//! Parser throughput on generated in-memory data (one core). Goals (issue 5): the ASCII
//! IMU parser ≥ 150 MB/s, the binary IMU and SBET parsers ≥ 1 GB/s.
//!
//! Sizes: a 20-minute drive (120 000 IMU samples at 100 Hz, 240 000 SBET epochs at
//! 200 Hz), and a 1 000 000-record binary IMU file (2.8 h) for the large-file figure —
//! there the fresh 88 MB output vector's first-touch page faults cost about as much as
//! the parsing itself.
//!
//! Run: `cargo bench -p trasse-import --bench parse`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;
use trasse_core::stream::{ImuSample, ReferenceEpoch};
use trasse_import::ImportOptions;

/// A 100 Hz MotionPak log of `n` samples in INTDAQ ASCII, with varying digits.
fn motion_txt(n: usize) -> String {
    let mut s = String::with_capacity(n * 72);
    for k in 0..n {
        let t = 0.01 * (k + 1) as f64;
        let x = (k as f64 * 0.37).sin();
        let _ = writeln!(
            s,
            "{t:.4} {:.5} {:.5} {:.5} {:.5} {:.5} {:.5} {:.5}",
            0.13173 + 0.01 * x,
            -0.11694 * x,
            -0.10717 + x,
            -0.37759 * x,
            0.01393 + 0.1 * x,
            -9.89282 + 0.01 * x,
            22.1728 + 0.001 * x
        );
    }
    s
}

fn samples(n: usize) -> Vec<ImuSample> {
    (0..n)
        .map(|k| {
            let x = (k as f64 * 0.37).sin();
            ImuSample {
                pc_time_s: 0.01 * (k + 1) as f64,
                time_s: f64::NAN,
                rate_deg_s: [0.13 * x, -0.11 * x, 5.0 * x],
                accel_mps2: [0.3 * x, 0.01, -9.81 + 0.01 * x],
                temp_c: 22.17,
            }
        })
        .collect()
}

fn epochs(n: usize) -> Vec<ReferenceEpoch> {
    (0..n)
        .map(|k| {
            let x = (k as f64 * 0.01).sin();
            ReferenceEpoch {
                time_s: 315_982.0 + 0.005 * k as f64,
                lat_rad: 0.85 + 1e-7 * k as f64,
                lon_rad: 0.16,
                alt_m: 300.0 + x,
                vel_mps: [10.0, 1.0 * x, 0.0],
                roll_rad: 0.01 * x,
                pitch_rad: 0.02,
                heading_rad: 1.5 + x,
                wander_rad: 0.0,
                accel_mps2: [0.1, 0.0, 9.81],
                rate_rad_s: [0.0, 0.0, 0.01 * x],
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let o = ImportOptions::default();
    let mut g = c.benchmark_group("parse");
    g.sample_size(20);

    let txt = motion_txt(120_000);
    g.throughput(Throughput::Bytes(txt.len() as u64));
    g.bench_function("motion_txt_ascii_imu", |b| {
        b.iter(|| {
            trasse_import::motion_txt::parse_motion_txt(black_box(txt.as_bytes()), Path::new("M.TXT"), &o)
                .unwrap()
        })
    });

    for (name, n) in [("motion_bin_binary_imu", 120_000), ("motion_bin_binary_imu_1M_records", 1_000_000)] {
        let bin = trasse_import::motion_bin::encode_motion_bin(&samples(n));
        g.throughput(Throughput::Bytes(bin.len() as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                trasse_import::motion_bin::parse_motion_bin(black_box(&bin), Path::new("M.BIN"), &o).unwrap()
            })
        });
    }

    let sbet = trasse_import::sbet::encode_sbet(&epochs(240_000));
    g.throughput(Throughput::Bytes(sbet.len() as u64));
    g.bench_function("sbet", |b| {
        b.iter(|| trasse_import::sbet::parse_sbet(black_box(&sbet), Path::new("SBET.OUT"), &o).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
