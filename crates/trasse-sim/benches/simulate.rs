//! Speed of a 10-minute simulated drive on the thesis track (goal: well under a few
//! seconds in release, all files written).

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use trasse_sim::{load_track, simulate_drive, SimOptions};

fn ten_minute_drive(c: &mut Criterion) {
    let track =
        load_track(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/thesis-ch5.toml"))
            .expect("thesis track");
    let dir = tempfile::tempdir().expect("temp dir");
    let options = SimOptions { minutes: Some(10.0), ..SimOptions::default() };
    let mut group = c.benchmark_group("simulate");
    group.sample_size(10);
    group.bench_function("thesis-ch5 10 min", |b| {
        b.iter(|| simulate_drive(&track, &options, &dir.path().join("drive")).expect("simulates"))
    });
    group.finish();
}

criterion_group!(benches, ten_minute_drive);
criterion_main!(benches);
