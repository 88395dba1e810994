//! Whole georeferencing of a simulated 20-minute drive (≈ 120 000 IMU samples at 100 Hz,
//! 12 000 ABS records, 1 200 NMEA fixes): wheels, ABS + accelerometer filter, gyro
//! heading, GNSS fusion with the RTS pass, output trajectory. Goal: < 0.2 s on one core.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use trasse_georef::pipeline::{georeference, GeorefOptions};

fn bench(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let track = trasse_sim::load_track(&root.join("examples/tracks/thesis-ch5.toml")).expect("track");
    let dir = tempfile::tempdir().expect("temp dir");
    let opts = trasse_sim::SimOptions { seed: 7, minutes: Some(20.0), ..Default::default() };
    trasse_sim::simulate_drive(&track, &opts, dir.path()).expect("simulated drive");
    let drive = trasse_import::import_drive(dir.path(), &Default::default()).expect("import");
    let s = &drive.streams;
    eprintln!(
        "drive: {} IMU samples, {} ABS records, {} GNSS epochs",
        s.imu.len(),
        s.abs.len(),
        s.gnss.len()
    );
    let options = GeorefOptions { crs: drive.crs.clone(), ..Default::default() };
    let mut group = c.benchmark_group("georef");
    group.sample_size(10);
    group.bench_function("fused_20_min_drive", |b| {
        b.iter(|| georeference(black_box(s), &drive.van, &options).expect("georeference"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
