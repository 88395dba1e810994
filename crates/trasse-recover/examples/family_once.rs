//! One timed recovery of a position family of the benchmark's (`line`, `line-noisy`,
//! `zigzag`, `out-and-back`, `road`): `cargo run --release --example family_once --
//! zigzag 1000`. Prints the time, µs per point and the result (or the error).

#[path = "../benches/common/mod.rs"]
mod common;

use trasse_recover::{recover_points, RecoverOptions};

fn main() {
    let name = std::env::args().nth(1).unwrap_or_else(|| "line".into());
    let n: usize = std::env::args().nth(2).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let Some((e, no)) = common::family(&name, n) else {
        eprintln!("unknown family {name}");
        std::process::exit(2);
    };
    let t0 = std::time::Instant::now();
    let rec = recover_points(&e, &no, None, None, &RecoverOptions::default());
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
