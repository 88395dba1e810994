//! The benchmark's input, shared by `benches/recover.rs` and `examples/bench_once.rs`:
//! positions every metre with 2 cm noise along one long random design.

use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, Pose};

/// Noise σ of the positions, m.
pub const SIGMA_M: f64 = 0.02;

/// A random road of at least `length_m`: tangent, clothoid, arc, clothoid, repeated,
/// radii 300–3000 m, turns alternating at random.
pub fn design(length_m: f64, seed: u64) -> Alignment {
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

/// `n` noisy positions (easting, northing, m) 1 m apart along [`design`] (seed 7).
#[allow(dead_code)] // (not every user of this module samples the default design)
pub fn positions(n: usize) -> (Alignment, Vec<f64>, Vec<f64>) {
    positions_on(n, 7)
}

/// [`positions`] along the design of another seed.
pub fn positions_on(n: usize, design_seed: u64) -> (Alignment, Vec<f64>, Vec<f64>) {
    let a = design(n as f64, design_seed);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let noise = Normal::new(0.0, SIGMA_M).expect("valid σ");
    let s = a.sample(1.0);
    let s = &s[..n.min(s.len())];
    let e = s.iter().map(|p| p.pose.easting_m + noise.sample(&mut rng)).collect();
    let no = s.iter().map(|p| p.pose.northing_m + noise.sample(&mut rng)).collect();
    (a, e, no)
}

/// Families of position series that are not a random road, for the time bound and for
/// the result checks: `line` (a straight line, 1 m apart, no noise), `line-noisy` (the
/// same with [`SIGMA_M`] noise), `zigzag` (legs of 20 m turning ±90° at sharp corners,
/// 1 m apart), `out-and-back` (out along a straight line and back along it after a
/// U-turn on the spot) and `road` ([`positions`]). `n` points each.
#[allow(dead_code)] // (not every user of this module samples every family)
pub fn family(name: &str, n: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let noise = Normal::new(0.0, SIGMA_M).expect("valid σ");
    let (e0, n0) = (500_000.0, 5_400_000.0);
    let pts: Vec<(f64, f64)> = match name {
        "line" => (0..n).map(|i| (e0 + 0.6 * i as f64, n0 + 0.8 * i as f64)).collect(),
        "line-noisy" => (0..n)
            .map(|i| {
                (e0 + 0.6 * i as f64 + noise.sample(&mut rng), n0 + 0.8 * i as f64 + noise.sample(&mut rng))
            })
            .collect(),
        "zigzag" => {
            // A staircase: east 20 m, north 20 m, east 20 m, …
            let (mut e, mut no) = (e0, n0);
            (0..n)
                .map(|i| {
                    let p = (e, no);
                    if (i / 20) % 2 == 0 {
                        e += 1.0;
                    } else {
                        no += 1.0;
                    }
                    p
                })
                .collect()
        }
        "out-and-back" => {
            let half = n / 2;
            (0..n)
                .map(|i| {
                    let s = if i < half { i as f64 } else { (2 * half - i) as f64 - 0.5 };
                    (e0 + s, n0)
                })
                .collect()
        }
        "road" => {
            let (_, e, no) = positions(n);
            return Some((e, no));
        }
        _ => return None,
    };
    Some(pts.into_iter().unzip())
}
