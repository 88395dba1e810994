//! Recovery time against input size: 10 k, 100 k and 1 M positions (1 m spacing, 2 cm
//! noise) along one long random design of tangents, clothoids and arcs. The time per
//! point should stay flat (linear growth); goal: 100 k positions in under 1 s.
//! `examples/bench_once.rs` times a single run of any size (for profiling).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, Pose};
use trasse_recover::{recover_points, RecoverOptions, Smoothing};

/// A random road of at least `length_m`: tangent, clothoid, arc, clothoid, repeated,
/// radii 300–3000 m, turns alternating at random.
fn design(length_m: f64, seed: u64) -> Alignment {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut specs = vec![];
    let mut total = 0.0;
    while total < length_m {
        let line = rng.random_range(80.0..600.0);
        let r: f64 = rng.random_range(300.0..3000.0);
        let k = if rng.random_bool(0.5) { 1.0 / r } else { -1.0 / r };
        let cl = rng.random_range(40.0..200.0);
        let arc = rng.random_range(50.0..400.0);
        specs.push(ElementSpec::Line { length_m: line });
        specs.push(ElementSpec::Clothoid {
            length_m: cl,
            curvature_start_per_m: 0.0,
            curvature_end_per_m: k,
        });
        specs.push(ElementSpec::Arc { length_m: arc, curvature_per_m: k });
        specs.push(ElementSpec::Clothoid {
            length_m: cl,
            curvature_start_per_m: k,
            curvature_end_per_m: 0.0,
        });
        total += line + 2.0 * cl + arc;
    }
    specs.push(ElementSpec::Line { length_m: 200.0 });
    Alignment::from_chain("bench", Pose::new(500_000.0, 5_400_000.0, 0.7), 0.0, &specs).expect("valid chain")
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("recover");
    group.sample_size(10);
    // 1 M positions take minutes per run at present (and the fit does not yet
    // converge there): only with TRASSE_BENCH_1M=1.
    let mut sizes = vec![10_000usize, 100_000];
    if std::env::var("TRASSE_BENCH_1M").is_ok() {
        sizes.push(1_000_000);
    }
    for n in sizes {
        let a = design(n as f64, 7);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let s = a.sample(1.0);
        let s = &s[..n.min(s.len())];
        let e: Vec<f64> = s.iter().map(|p| p.pose.easting_m + noise.sample(&mut rng)).collect();
        let no: Vec<f64> = s.iter().map(|p| p.pose.northing_m + noise.sample(&mut rng)).collect();
        let sigma = vec![0.02; e.len()];
        let opts = RecoverOptions { smoothing: Smoothing::SigmaM(0.02), ..Default::default() };
        group.throughput(Throughput::Elements(e.len() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| recover_points(&e, &no, None, Some(&sigma), &opts).expect("recovers"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
