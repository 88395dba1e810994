//! End-to-end speed (issue 7 goals): a 60-minute drive converted to every output on one
//! thread (goal < 1 s wall; peak memory is measured from outside, see
//! `examples/long_drive.rs`), each stage but recovery on its own, and a batch of drives
//! on 1 and 2 worker threads (goal: near-linear speed-up; `examples/batch_speedup.rs`
//! runs the 50-drive version and says where the time goes).
//!
//! `cargo bench -p trasse-cli --bench convert`

#[path = "support/long_drive.rs"]
mod long_drive;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::path::Path;
use trasse_cli::batch::{run_batch, BatchOptions};
use trasse_cli::pipeline::{self, Settings, DEFAULT_FORMATS};
use trasse_georef::pipeline::{georeference, GeorefOptions};
use trasse_sim::{load_track, simulate_drive, SimOptions};

fn formats() -> Vec<String> {
    DEFAULT_FORMATS.iter().map(|f| f.to_string()).collect()
}

fn sixty_minute_drive(c: &mut Criterion) {
    let tmp = tempfile::tempdir().expect("temp dir");
    let drive = tmp.path().join("long60");
    long_drive::write_long_drive(&drive, 1, false);
    let registry = trasse_cli::registry::build();
    let settings = Settings::default();
    let mut group = c.benchmark_group("convert");
    group.sample_size(10);
    group.bench_function("60 min drive, all formats, 1 thread", |b| {
        b.iter_batched(
            || tempfile::tempdir().expect("output dir"),
            |out| {
                let p = pipeline::process_drive(&drive, &settings, &|_| {}).expect("converts");
                pipeline::export_drive(&p, &registry, &formats(), out.path(), &|_| {}).expect("exports");
                out
            },
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

/// Each stage but recovery on its own (recovery has its own benchmarks in
/// trasse-recover), on the same 60-minute drive: checksums, import, georeferencing,
/// the SBET comparison of the summary, and every default export.
fn stages(c: &mut Criterion) {
    let tmp = tempfile::tempdir().expect("temp dir");
    let drive = tmp.path().join("long60");
    long_drive::write_long_drive(&drive, 1, false);
    let settings = Settings::default();
    let registry = trasse_cli::registry::build();
    let p = pipeline::process_drive(&drive, &settings, &|_| {}).expect("converts");
    let imported = trasse_import::import_drive(&drive, &Default::default()).expect("imports");
    let options = GeorefOptions {
        source: trasse_core::TrajectorySource::Fused,
        crs: imported.crs.clone(),
        ..GeorefOptions::default()
    };
    let mut group = c.benchmark_group("stages of a 60 min drive");
    group.sample_size(10);
    group.bench_function("checksums", |b| b.iter(|| pipeline::checksums(&drive, &settings).expect("hashes")));
    group.bench_function("import", |b| {
        b.iter(|| trasse_import::import_drive(&drive, &Default::default()).expect("imports"))
    });
    group.bench_function("georef", |b| {
        b.iter(|| georeference(&imported.streams, &imported.van, &options).expect("georeferences"))
    });
    group.bench_function("accuracy vs SBET", |b| {
        b.iter(|| {
            pipeline::summary::accuracy_vs_reference(&p.trajectory, &imported.streams, "SBET")
                .expect("accuracy")
        })
    });
    for f in DEFAULT_FORMATS {
        let formats = [f.to_string()];
        group.bench_function(format!("export {f}"), |b| {
            b.iter_batched(
                || tempfile::tempdir().expect("output dir"),
                |out| {
                    pipeline::export_drive(&p, &registry, &formats, out.path(), &|_| {}).expect("exports");
                    out
                },
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

/// Drives in the batch benchmark.
const BATCH_DRIVES: u64 = 8;

fn batch(c: &mut Criterion) {
    let tmp = tempfile::tempdir().expect("temp dir");
    let root = tmp.path().join("drives");
    let track =
        load_track(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/thesis-ch5.toml"))
            .expect("thesis track");
    for seed in 1..=BATCH_DRIVES {
        let options = SimOptions { seed, minutes: Some(10.0), imu_binary: true, ..SimOptions::default() };
        simulate_drive(&track, &options, &root.join(format!("d{seed}"))).expect("simulates");
    }
    let mut group = c.benchmark_group("batch");
    group.sample_size(10);
    for jobs in [1, 2] {
        group.bench_function(format!("{BATCH_DRIVES} drives of 10 min, {jobs} jobs"), |b| {
            b.iter_batched(
                || tempfile::tempdir().expect("output dir"),
                |out| {
                    let o = BatchOptions {
                        root: root.clone(),
                        out_dir: out.path().to_path_buf(),
                        db: out.path().join("network.gpkg"),
                        jobs,
                        formats: ["landxml", "gdf", "adas", "report"].map(String::from).to_vec(),
                        settings: Settings::default(),
                        force: true,
                        shard: None,
                    };
                    let s = run_batch(&o, &|_| {}).expect("batch runs");
                    assert_eq!(s.converted as u64, BATCH_DRIVES, "every drive converts");
                    out
                },
                BatchSize::PerIteration,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, sixty_minute_drive, stages, batch);
criterion_main!(benches);
