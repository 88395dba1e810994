//! Batch speed-up (issue 7: "a batch of 50 such drives on 2 cores: near-linear
//! speed-up"): simulates N drives of the thesis §5.2 track, converts them all with
//! `trasse batch` on 1 and on 2 worker threads (what `trasse batch ROOT --out OUT
//! --jobs J --force` runs), and prints the wall times, the speed-up and where the
//! rest goes — the serialised GeoPackage transactions and the waits for them.
//!
//! ```text
//! cargo run --release -p trasse-cli --example batch_speedup -- /tmp/batch [DRIVES] [MINUTES]
//! ```
//!
//! Defaults: 50 drives of 10 minutes (≈ 10 MB of logs each; a 60-minute drive is
//! 40 MB, so 50 of them would need 2 GB and minutes per run). Drives already in the
//! directory from an earlier run with the same size are reused. Each run writes a fresh
//! output directory and network GeoPackage, which must hold every drive under its own id.

use std::path::{Path, PathBuf};
use std::time::Instant;
use trasse_cli::batch::{run_batch, BatchOptions, BatchSummary};
use trasse_cli::pipeline::Settings;
use trasse_sim::{load_track, simulate_drive, SimOptions};

/// CPU time of this process so far, s (user + system, from `/proc/self/stat`).
fn process_cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else { return f64::NAN };
    // Fields after the command name (which may hold spaces) start after the last ')'.
    let after = stat.rsplit_once(')').map_or("", |(_, rest)| rest);
    let f: Vec<f64> = after.split_whitespace().filter_map(|x| x.parse().ok()).collect();
    // utime and stime are fields 14 and 15 of the line: 11 and 12 after the state.
    match (f.get(10), f.get(11)) {
        (Some(u), Some(s)) => (u + s) / 100.0, // clock ticks; USER_HZ is 100 on Linux
        _ => f64::NAN,
    }
}

/// Writes the drives unless a previous run left the same set.
fn drives(root: &Path, n: u64, minutes: f64) -> Vec<PathBuf> {
    let stamp = root.join(".batch_speedup");
    let want = format!("{n} {minutes}");
    let dirs: Vec<PathBuf> = (1..=n).map(|seed| root.join(format!("d{seed:02}"))).collect();
    if std::fs::read_to_string(&stamp).ok().as_deref() == Some(want.as_str()) {
        return dirs;
    }
    let _ = std::fs::remove_dir_all(root);
    let track =
        load_track(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/tracks/thesis-ch5.toml"))
            .expect("thesis track");
    let t = Instant::now();
    for (seed, dir) in (1..=n).zip(&dirs) {
        let options = SimOptions { seed, minutes: Some(minutes), imu_binary: true, ..SimOptions::default() };
        simulate_drive(&track, &options, dir).expect("simulates");
    }
    std::fs::write(&stamp, want).expect("stamp");
    eprintln!("simulated {n} drives of {minutes} min in {:.0} s", t.elapsed().as_secs_f64());
    dirs
}

fn run(root: &Path, out: &Path, jobs: usize) -> (BatchSummary, f64, f64) {
    let _ = std::fs::remove_dir_all(out);
    let o = BatchOptions {
        root: root.to_path_buf(),
        out_dir: out.to_path_buf(),
        db: out.join("network.gpkg"),
        jobs,
        formats: ["landxml", "gdf", "adas", "report"].map(String::from).to_vec(),
        settings: Settings::default(),
        force: true,
        shard: None,
    };
    let (t, c) = (Instant::now(), process_cpu_s());
    let s = run_batch(&o, &|_| {}).expect("batch runs");
    (s, t.elapsed().as_secs_f64(), process_cpu_s() - c)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(base) = args.first().map(PathBuf::from) else {
        eprintln!("usage: batch_speedup DIR [DRIVES] [MINUTES]");
        std::process::exit(2);
    };
    let n: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(50);
    let minutes: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10.0);
    let root = base.join("drives");
    let dirs = drives(&root, n, minutes);
    let bytes: u64 = dirs
        .iter()
        .flat_map(|d| std::fs::read_dir(d).into_iter().flatten().flatten())
        .filter(|e| e.file_name() != "truth.json")
        .filter_map(|e| e.metadata().ok().map(|m| m.len()))
        .sum();
    println!("{n} drives of {minutes} min, {:.0} MB of logs (without truth.json)", bytes as f64 / 1e6);
    let mut walls = Vec::new();
    for jobs in [1, 2] {
        let out = base.join(format!("out-jobs{jobs}"));
        let (s, wall, cpu) = run(&root, &out, jobs);
        assert_eq!((s.converted, s.failed), (n as usize, 0), "every drive converts");
        let db = rusqlite::Connection::open(out.join("network.gpkg")).expect("database");
        let ids: i64 = db
            .query_row("SELECT count(DISTINCT drive_id) FROM drives", [], |r| r.get(0))
            .expect("drives table");
        let rows: i64 = db
            .query_row("SELECT count(DISTINCT drive_id) FROM trajectory", [], |r| r.get(0))
            .expect("trajectory");
        assert_eq!((ids, rows), (n as i64, n as i64), "one id per drive directory");
        let sum = |f: fn(&trasse_cli::batch::DriveResult) -> Option<f64>| {
            s.results.iter().filter_map(f).sum::<f64>()
        };
        let drive_s: f64 = s.results.iter().map(|r| r.seconds).sum();
        println!(
            "--jobs {jobs}: {wall:.1} s wall, {cpu:.1} s CPU; per drive {:.2} s; database writes {:.1} s \
             (serialised), waits for the lock {:.1} s; {ids} distinct drive ids",
            drive_s / n as f64,
            sum(|r| r.db_write_s),
            sum(|r| r.db_wait_s),
        );
        // The database grows by a drive per write: its writes must not slow down with it.
        let writes: Vec<f64> = s.results.iter().filter_map(|r| r.db_write_s).collect();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64 * 1e3;
        let k = (writes.len() / 5).max(1);
        println!(
            "          database write per drive: {:.0} ms for the first {k}, {:.0} ms for the last {k}; \
             {:.2} cores busy on average",
            mean(&writes[..k]),
            mean(&writes[writes.len() - k..]),
            cpu / wall
        );
        walls.push(wall);
    }
    println!("speed-up 1 → 2 jobs: {:.2}×", walls[0] / walls[1]);
}
