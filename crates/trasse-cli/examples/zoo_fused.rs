//! The scenario zoo on fused drives: a zoo road is driven by the simulator
//! (`trasse_sim::simulate_drive`, its sensor models as they are: 1 Hz NMEA, ABS, IMU,
//! SBET), the drive goes through `convert`'s own pipeline (import → georef → recovery,
//! default settings), and the recovered alignment is scored against the road as the
//! position-series runner (`crates/trasse-recover/benches/zoo.rs`) scores its cases.
//! Time is recovery's share only (µs per fused epoch).
//!
//! ```text
//! cargo run --release -p trasse-cli --example zoo_fused -- [--families fused-thesis,fused-loop] [--seeds 1-8] [--quick] [--markdown] [--keep DIR]
//! ```
//! `--keep DIR` keeps every simulated drive as `DIR/<family>-seed<N>/` (with its
//! `truth.json`), for `trasse convert` and `trasse compare` on a case.
//! Families: `fused-thesis` (the thesis §5.2 track with its profile), `fused-long-arcs`,
//! `fused-loop` and `fused-short-elements` (the truths of the zoo families of those
//! names for the same seed).

use trasse_cli::pipeline::{process_drive, Settings};
use trasse_sim::zoo::table::{parse_seeds, summarise, table, Outcome};
use trasse_sim::zoo::{self, score};
use trasse_sim::{simulate_drive, SimOptions, Track};

const FAMILIES: [&str; 4] = ["fused-thesis", "fused-long-arcs", "fused-loop", "fused-short-elements"];

fn track(family: &str, seed: u64) -> Track {
    match family {
        "fused-thesis" => zoo::thesis_track(),
        _ => {
            let base = family.trim_start_matches("fused-");
            let truth = zoo::family(base).expect("a zoo family").case(seed).truth;
            Track::from_alignment(truth, "EPSG:25832").expect("zoo roads are drivable")
        }
    }
}

fn main() {
    let mut families: Vec<String> = FAMILIES.iter().map(|s| s.to_string()).collect();
    let mut seeds: Vec<u64> = (1..=8).collect();
    let mut markdown = false;
    let mut keep: Option<std::path::PathBuf> = None;
    let mut it = std::env::args().skip(1);
    let fail = |msg: String| -> ! {
        eprintln!("zoo_fused: {msg}");
        std::process::exit(2)
    };
    while let Some(a) = it.next() {
        match a.as_str() {
            "--families" => {
                let v = it.next().unwrap_or_else(|| fail("--families needs a list".into()));
                families = v.split(',').map(|s| s.trim().to_string()).collect();
                if let Some(bad) = families.iter().find(|f| !FAMILIES.contains(&f.as_str())) {
                    fail(format!("no family {bad:?}; there are {}", FAMILIES.join(", ")));
                }
            }
            "--seeds" => {
                seeds = parse_seeds(&it.next().unwrap_or_else(|| fail("--seeds needs a range".into())))
                    .unwrap_or_else(|e| fail(e))
            }
            "--quick" => seeds = vec![1, 2],
            "--markdown" => markdown = true,
            "--keep" => {
                keep = Some(it.next().unwrap_or_else(|| fail("--keep needs a directory".into())).into())
            }
            "--bench" => {}
            other => fail(format!("unknown argument {other:?}")),
        }
    }
    let t_all = std::time::Instant::now();
    let mut summaries = Vec::new();
    for family in &families {
        println!("## {family}");
        let mut outs = Vec::new();
        for &seed in &seeds {
            let track = track(family, seed);
            let temp = tempfile::tempdir().expect("a temporary directory");
            let dir = match &keep {
                Some(k) => k.join(format!("{family}-seed{seed}")),
                None => temp.path().to_path_buf(),
            };
            let options = SimOptions { seed, imu_binary: true, ..SimOptions::default() };
            if let Err(e) = simulate_drive(&track, &options, &dir) {
                println!("  seed {seed}: simulation failed: {e}");
                continue;
            }
            let out = match process_drive(&dir, &Settings::default(), &|_| {}) {
                Ok(p) => Outcome {
                    seed,
                    points: p.trajectory.epochs.len(),
                    secs: p.timings.recover_s,
                    result: Ok(score(&track.alignment, &p.alignments[0])),
                },
                Err(e) => Outcome { seed, points: 0, secs: 0.0, result: Err(e.to_string()) },
            };
            println!("  {}", out.line(&format!("{:.1} km simulated drive", track.length_m() / 1000.0)));
            outs.push(out);
        }
        if !outs.is_empty() {
            summaries.push(summarise(family, true, &outs));
        }
    }
    println!();
    println!(
        "# Recovery of fused drives on zoo roads: {} families × seeds {seeds:?}, default settings, {:.1} s in all",
        summaries.len(),
        t_all.elapsed().as_secs_f64()
    );
    print!("{}", table(&summaries, markdown));
}
