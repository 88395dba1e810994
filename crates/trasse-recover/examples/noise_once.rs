//! The thesis chapter-5 scenarios as position-only series (no source, σ or speed: what
//! a `time,easting,northing` CSV gives), recovered with default options and with
//! `HeadingBias::Estimate`: `cargo run --release --example noise_once -- [seed [thin]]` (thin: keep every
//! thin-th point).
//! Prints per scenario the elements found, radius and tangent-point errors, the
//! identified noise and the time.

#[path = "../tests/common/mod.rs"]
mod common;

use std::path::Path;
use trasse_core::TrajectorySource;
use trasse_recover::{recover, HeadingBias, RecoverOptions};
use trasse_sim::scenario::{scenario_trajectory, Scenario};

fn main() {
    // RUST_LOG=trasse_recover::decisions=debug prints the recovery's traces.
    env_logger::Builder::from_default_env().format_timestamp(None).format_target(false).init();
    let seed: u64 = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(1);
    // Optional: keep every THIN-th point (20, 30 m … spacing).
    let thin: usize = std::env::args().nth(2).and_then(|a| a.parse().ok()).unwrap_or(1).max(1);
    let p = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/tracks/thesis-ch5.toml"));
    let track = trasse_sim::load_track(p).expect("thesis track loads");
    for scenario in Scenario::ALL {
        let mut traj = scenario_trajectory(&track, scenario, seed);
        let last = traj.epochs.len() - 1;
        traj.epochs = traj
            .epochs
            .iter()
            .enumerate()
            .filter(|(i, _)| i % thin == 0 || *i == last)
            .map(|(_, e)| *e)
            .collect();
        for e in &mut traj.epochs {
            e.source = TrajectorySource::External;
            e.speed_mps = f64::NAN;
            e.heading_rad = f64::NAN;
        }
        for (label, hb) in [("default", HeadingBias::Auto), ("estimate", HeadingBias::Estimate)] {
            let opts = RecoverOptions { heading_bias: hb, ..Default::default() };
            let t0 = std::time::Instant::now();
            match recover(&traj, &opts) {
                Ok(rec) => {
                    let a = common::accuracy(&track.alignment, &rec.alignment);
                    println!(
                        "{:20} {label:8} {:2} elements (extra {}, missing {}), kinds {}, radius {:.3} %, tangent points {:.1} m, {:.2} s, noise {} bias {:?}",
                        scenario.name(),
                        a.found_elements,
                        a.extra,
                        a.missing,
                        if a.kinds_ok { "ok" } else { "WRONG" },
                        a.max_radius_err_percent,
                        a.max_tangent_shift_m,
                        t0.elapsed().as_secs_f64(),
                        rec.noise.map(|n| n.to_string()).unwrap_or_default(), rec.heading_bias_per_m,
                    );
                }
                Err(e) => println!("{:20} {label:8} error: {e}", scenario.name()),
            }
        }
    }
}
