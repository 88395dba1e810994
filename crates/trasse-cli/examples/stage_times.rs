//! Times each stage of `trasse convert` on one drive separately, and each exporter on
//! its own, so that a profiler can be pointed at one of them:
//!
//! ```text
//! cargo build --release -p trasse-cli --example stage_times
//! target/release/examples/stage_times /tmp/long60 [--repeat N] [--only STAGE]
//! perf record -g target/release/examples/stage_times /tmp/long60 --repeat 20 --only gpkg
//! ```
//!
//! STAGE is `checksums`, `import`, `georef`, `accuracy` (the SBET comparison of the
//! summary), an exporter name (`landxml`, `gpkg`, …) or `gpkg-upsert` (a drive into a
//! GeoPackage that holds others, as `batch` writes);
//! with `--only` recovery runs once and only that stage is repeated. Prints the fastest
//! of the N runs of every stage, in seconds.

use std::path::{Path, PathBuf};
use std::time::Instant;
use trasse_cli::pipeline::{self, Settings, DEFAULT_FORMATS};
use trasse_core::registry::ImportOptions;
use trasse_georef::pipeline::{georeference, GeorefOptions};

/// CPU time this thread has run, s (Linux `/proc/thread-self/schedstat`, ns resolution;
/// 0 elsewhere). On a machine shared with other jobs it is steadier than wall time.
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}

/// Wall and CPU time of the fastest of `n` runs of `f`, s.
#[derive(Clone, Copy)]
struct Time {
    wall_s: f64,
    cpu_s: f64,
}

impl std::fmt::Display for Time {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.4} s wall, {:.4} s cpu", self.wall_s, self.cpu_s)
    }
}

fn best(n: usize, mut f: impl FnMut()) -> Time {
    (0..n.max(1))
        .map(|_| {
            let (t, c) = (Instant::now(), thread_cpu_s());
            f();
            Time { wall_s: t.elapsed().as_secs_f64(), cpu_s: thread_cpu_s() - c }
        })
        .fold(Time { wall_s: f64::INFINITY, cpu_s: f64::INFINITY }, |a, b| Time {
            wall_s: a.wall_s.min(b.wall_s),
            cpu_s: a.cpu_s.min(b.cpu_s),
        })
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| args.iter().position(|a| a == flag).and_then(|i| args.get(i + 1)).cloned();
    let Some(dir) = args.first().filter(|a| !a.starts_with("--")).map(PathBuf::from) else {
        eprintln!("usage: stage_times DRIVE [--repeat N] [--only STAGE]");
        std::process::exit(2);
    };
    let repeat: usize = value("--repeat").and_then(|s| s.parse().ok()).unwrap_or(3);
    let only = value("--only");
    let wants = |s: &str| only.as_deref().is_none_or(|o| o == s);
    let n_for = |s: &str| if wants(s) { repeat } else { 1 };
    let settings = Settings::default();
    let dir: &Path = &dir;

    let t = best(n_for("checksums"), || {
        pipeline::checksums(dir, &settings).expect("checksums");
    });
    println!("checksums {t}");
    let t = best(n_for("import"), || {
        trasse_import::import_drive(dir, &ImportOptions::default()).expect("imports");
    });
    println!("import    {t}");
    let imported = trasse_import::import_drive(dir, &ImportOptions::default()).expect("imports");
    let options = GeorefOptions {
        source: trasse_core::TrajectorySource::Fused,
        crs: imported.crs.clone(),
        ..GeorefOptions::default()
    };
    let t = best(n_for("georef"), || {
        georeference(&imported.streams, &imported.van, &options).expect("georeferences");
    });
    println!("georef    {t}");
    let geo = georeference(&imported.streams, &imported.van, &options).expect("georeferences");
    let t = best(n_for("accuracy"), || {
        pipeline::summary::accuracy_vs_reference(&geo.trajectory, &imported.streams, "SBET")
            .expect("accuracy");
    });
    println!("accuracy  {t} (after recovery, in no stage's time)");
    if only.as_deref().is_some_and(|o| ["checksums", "import", "georef", "accuracy"].contains(&o)) {
        return;
    }
    let t = Instant::now();
    let p = pipeline::process_drive(dir, &settings, &|_| {}).expect("processes");
    println!("process   {:.4} (recover {:.4})", t.elapsed().as_secs_f64(), p.timings.recover_s);
    let registry = trasse_cli::registry::build();
    let out = tempfile::tempdir().expect("temp dir");
    let mut total = Time { wall_s: 0.0, cpu_s: 0.0 };
    for f in DEFAULT_FORMATS.iter().chain(&["geojson"]) {
        if !wants(f) {
            continue;
        }
        let formats = [f.to_string()];
        let t = best(repeat, || {
            // A fresh file each time: gpkg would otherwise upsert into the last one.
            let _ =
                std::fs::remove_file(pipeline::output_path(&registry, f, out.path(), &p.drive_id).unwrap());
            pipeline::export_drive(&p, &registry, &formats, out.path(), &|_| {}).expect("exports");
        });
        if DEFAULT_FORMATS.contains(f) {
            total.wall_s += t.wall_s;
            total.cpu_s += t.cpu_s;
        }
        println!("  {f:<8} {t}");
    }
    println!("export    {total} (default formats)");
    if wants("gpkg-upsert") {
        // What `batch` does per drive: upsert into a GeoPackage that holds other drives.
        let db = out.path().join("network.gpkg");
        let _ = std::fs::remove_file(&db);
        trasse_export_gpkg::write_gpkg(&p.input(), &db).expect("first drive");
        // Copies of the drive under other ids: they overlap, as repeated surveys of a
        // road network do, which is the R-tree's hard case.
        let mut each = Vec::new();
        for k in 1..=repeat {
            let mut other = p.clone();
            other.drive_id = format!("{}-copy{k}", p.drive_id);
            each.push(best(1, || trasse_export_gpkg::write_gpkg(&other.input(), &db).expect("upserts")));
        }
        let first = each.first().copied().expect("repeat ≥ 1");
        let last = each.last().copied().expect("repeat ≥ 1");
        println!(
            "  gpkg upsert of a drive into a GeoPackage of 1 drive: {first}; of {repeat} drives: {last}"
        );
    }
}
