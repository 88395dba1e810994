//! Recovery time against input size: 10 k, 100 k, 300 k and 1 M positions (1 m
//! spacing, 2 cm noise) along one long random design of tangents, clothoids and arcs.
//! Goal: 100 k positions in under 1 s on one core, time growing linearly with the input.
//!
//! Criterion measures 10 k and 100 k; the scaling table at the end times one run of
//! each size and prints the time per point (flat = linear) and how far the result lies
//! from the design. Tracks of more than 60 k points are recovered in blocks
//! ([`RecoverOptions::block_points`]), which is what keeps the time per point flat;
//! pinned to one core (`taskset -c 0 cargo bench -p trasse-recover`) it runs on one.
//! `examples/bench_once.rs` times a single run of any size (for profiling). A last
//! table times the position families of `common::family` (straight lines with and
//! without noise, a zigzag, an out-and-back, a coil that crosses itself, a road with a
//! GNSS-like Gauss–Markov error), `examples/family_once.rs` one of them.

mod common;

use criterion::{BenchmarkId, Criterion, Throughput};
use trasse_recover::{recover_points, RecoverOptions, Smoothing};

fn options() -> RecoverOptions {
    RecoverOptions { smoothing: Smoothing::SigmaM(common::SIGMA_M), ..Default::default() }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("recover");
    group.sample_size(10);
    for n in [10_000usize, 100_000] {
        let (_, e, no) = common::positions(n);
        let sigma = vec![common::SIGMA_M; e.len()];
        group.throughput(Throughput::Elements(e.len() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| recover_points(&e, &no, None, Some(&sigma), &options()).expect("recovers"))
        });
    }
    group.finish();
}

/// One timed run per size, with the time per point and the distance from the design.
fn scaling(sizes: &[usize]) {
    println!("scaling (one run each):");
    for &n in sizes {
        let (design, e, no) = common::positions(n);
        let sigma = vec![common::SIGMA_M; e.len()];
        let t0 = std::time::Instant::now();
        let rec = recover_points(&e, &no, None, Some(&sigma), &options()).expect("recovers");
        let secs = t0.elapsed().as_secs_f64();
        let c = trasse_core::alignment::compare::compare(&design, &rec.alignment);
        println!(
            "  {n:>9} points: {secs:8.3} s, {:6.2} µs/point, {} block(s), {} elements (design {}), \
             max lateral {:.3} m, rms {:.4} m",
            1e6 * secs / n as f64,
            rec.blocks,
            rec.alignment.elements.len(),
            design.elements.len(),
            c.lateral.max_abs_m,
            rec.residual_rms_m
        );
    }
}

/// One timed run per family and size with default options (σ unknown): µs per point,
/// and what came out — a time that grows with the absence of curvature, or with a track
/// no road describes, shows here (an exact straight line was quadratic: 20 k points
/// 2.2 s, 1 M did not finish; a 1 000 point zigzag of right angles took over a minute).
/// `loops` crosses itself; `road-gm100` carries a GNSS-like Gauss–Markov error (τ 100 s,
/// σ 1.2 m): time must not grow with either.
fn families(sizes: &[usize]) {
    println!("families (one run each, default options):");
    for family in ["line", "line-noisy", "zigzag", "out-and-back", "loops", "road-gm100"] {
        for &n in sizes {
            // (Until their time is bounded, these two stop at 100 k: 100 k loops took
            // 20 s, 35 k points of road-gm100 10 s.)
            if n > 100_000 && matches!(family, "loops" | "road-gm100") {
                continue;
            }
            let (e, no) = common::family(family, n).expect("a family");
            let t0 = std::time::Instant::now();
            let rec = recover_points(&e, &no, None, None, &RecoverOptions::default());
            let secs = t0.elapsed().as_secs_f64();
            let what = match rec {
                Ok(r) => format!("{} elements, rms {:.4} m", r.alignment.elements.len(), r.residual_rms_m),
                Err(err) => format!("error: {}", err.to_string().chars().take(60).collect::<String>()),
            };
            println!(
                "  {family:>12} {n:>9} points: {secs:8.3} s, {:6.2} µs/point, {what}",
                1e6 * secs / n as f64
            );
        }
    }
}

fn main() {
    // `cargo test --benches` runs this with `--test`: one quick pass.
    let quick = std::env::args().any(|a| a == "--test");
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
    let sizes = if quick { vec![10_000] } else { vec![10_000, 100_000, 300_000, 1_000_000] };
    scaling(&sizes);
    families(if quick { &[10_000] } else { &[10_000, 100_000, 1_000_000] });
}
