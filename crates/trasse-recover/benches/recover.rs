//! Recovery time against input size: 10 k, 100 k and 1 M positions (1 m spacing, 2 cm
//! noise) along one long random design of tangents, clothoids and arcs. Goal: 100 k
//! positions in under 1 s on one core, time growing linearly with the input.
//!
//! Criterion measures 10 k and 100 k; the scaling table at the end times one run of
//! each size and prints the time per point (flat = linear). The 1 M run joins it with
//! `TRASSE_BENCH_1M=1`: it converges (within 0.04 m of the design everywhere) but takes
//! 25–28 s (`bench_once`, one core), 45× the 100 k run: the time does not yet grow
//! linearly (the global fits take more iterations on longer chains; issue 4's notes).
//! `examples/bench_once.rs` times a single run of any size (for profiling).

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

/// One timed run per size, with the time per point.
fn scaling(sizes: &[usize]) {
    println!("scaling (one run each):");
    for &n in sizes {
        let (design, e, no) = common::positions(n);
        let sigma = vec![common::SIGMA_M; e.len()];
        let t0 = std::time::Instant::now();
        let rec = recover_points(&e, &no, None, Some(&sigma), &options()).expect("recovers");
        let secs = t0.elapsed().as_secs_f64();
        println!(
            "  {n:>9} points: {secs:8.3} s, {:6.2} µs/point, {} elements (design {}), rms {:.4} m",
            1e6 * secs / n as f64,
            rec.alignment.elements.len(),
            design.elements.len(),
            rec.residual_rms_m
        );
    }
}

fn main() {
    // `cargo test --benches` runs this with `--test`: one quick pass.
    let quick = std::env::args().any(|a| a == "--test");
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
    let mut sizes = if quick { vec![10_000] } else { vec![10_000, 100_000] };
    if !quick && std::env::var_os("TRASSE_BENCH_1M").is_some() {
        sizes.push(1_000_000);
    }
    scaling(&sizes);
}
