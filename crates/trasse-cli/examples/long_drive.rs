//! Writes the benchmarks' 60-minute simulated drive (`benches/support/long_drive.rs`) to
//! a directory, so that `trasse convert` can be timed and its peak memory measured
//! from outside, e.g.
//!
//! ```text
//! cargo run --release -p trasse-cli --example long_drive -- /tmp/long60 [SEED] [--text-imu]
//! /usr/bin/time -v target/release/trasse convert /tmp/long60 --out /tmp/long60-out --quiet
//! ```
//!
//! `--text-imu` writes MOTION1.TXT instead of MOTION1.BIN (to compare with text parsers).

#[path = "../benches/support/long_drive.rs"]
mod long_drive;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let text_imu = args.iter().any(|a| a == "--text-imu");
    let mut positional = args.iter().filter(|a| !a.starts_with("--"));
    let Some(dir) = positional.next() else {
        eprintln!("usage: long_drive OUT_DIR [SEED] [--text-imu]");
        std::process::exit(2);
    };
    let seed = positional.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let s = long_drive::write_long_drive(std::path::Path::new(dir), seed, text_imu);
    println!("wrote {dir}: {:.0} s, {:.0} m driven, {} files", s.duration_s, s.distance_m, s.files.len());
    for f in &s.files {
        println!("  {:<14} {:>8} {:<9} {:>10} bytes", f.name, f.records, f.unit, f.bytes);
    }
}
