//! One timed recovery of `N` positions along the benchmark's random design (for profiling).
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, Pose};
use trasse_recover::{recover_points, RecoverOptions, Smoothing};

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut specs = vec![];
    let mut total = 0.0;
    while total < n as f64 {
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
    let a = Alignment::from_chain("bench", Pose::new(500_000.0, 5_400_000.0, 0.7), 0.0, &specs).unwrap();
    let noise = Normal::new(0.0, 0.02).unwrap();
    let s = a.sample(1.0);
    let s = &s[..n.min(s.len())];
    let e: Vec<f64> = s.iter().map(|p| p.pose.easting_m + noise.sample(&mut rng)).collect();
    let no: Vec<f64> = s.iter().map(|p| p.pose.northing_m + noise.sample(&mut rng)).collect();
    let opts = RecoverOptions { smoothing: Smoothing::SigmaM(0.02), ..Default::default() };
    let t0 = std::time::Instant::now();
    let rec = recover_points(&e, &no, None, Some(&vec![0.02; e.len()]), &opts).unwrap();
    println!(
        "{n} points: {:.3} s, {} elements (design {}), rms {:.4} m",
        t0.elapsed().as_secs_f64(),
        rec.alignment.elements.len(),
        specs.len(),
        rec.residual_rms_m
    );
}
