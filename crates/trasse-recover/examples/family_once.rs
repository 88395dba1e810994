//! One timed recovery of a position family of the benchmark's (`line`, `line-noisy`,
//! `zigzag`, `out-and-back`, `road`): `cargo run --release --example family_once --
//! zigzag 1000 [SKIP]` (SKIP: drop the first points). Prints the time, µs per point and the result (or the error).

#[path = "../benches/common/mod.rs"]
mod common;

use trasse_recover::{recover_points, RecoverOptions};

fn main() {
    // RUST_LOG=trasse_recover::decisions=debug prints the recovery's traces.
    env_logger::Builder::from_default_env().format_timestamp(None).format_target(false).init();
    let name = std::env::args().nth(1).unwrap_or_else(|| "line".into());
    let n: usize = std::env::args().nth(2).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    // Optional: recover only from this point on (to look at one stretch of a family).
    let skip: usize = std::env::args().nth(3).and_then(|a| a.parse().ok()).unwrap_or(0);
    let Some((mut e, mut no)) = common::family(&name, n) else {
        eprintln!("unknown family {name}");
        std::process::exit(2);
    };
    e.drain(..skip.min(n));
    no.drain(..skip.min(n));
    let n = e.len();
    let t0 = std::time::Instant::now();
    // `BENCH_BLOCK_POINTS` overrides `RecoverOptions::block_points` (0: whole track).
    let mut opts = RecoverOptions::default();
    if let Some(b) = std::env::var("BENCH_BLOCK_POINTS").ok().and_then(|v| v.parse().ok()) {
        opts.block_points = b;
    }
    let rec = recover_points(&e, &no, None, None, &opts);
    let secs = t0.elapsed().as_secs_f64();
    let per = 1e6 * secs / n as f64;
    match rec {
        Ok(r) => {
            let kinds: Vec<String> = r
                .alignment
                .elements
                .iter()
                .take(12)
                .map(|e| format!("{:?} {:.0} m", e.kind, e.length_m))
                .collect();
            println!(
                "{name} {n}: {secs:.3} s ({per:.2} µs/point), {} elements, rms {:.4} m: {}",
                r.alignment.elements.len(),
                r.residual_rms_m,
                kinds.join(", ")
            )
        }
        Err(err) => println!("{name} {n}: {secs:.3} s ({per:.2} µs/point), error: {err}"),
    }
}
