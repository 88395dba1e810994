//! The benchmark's input, shared by `benches/recover.rs` and `examples/bench_once.rs`:
//! positions every metre with 2 cm noise along one long random design.

use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, Pose};

/// Noise σ of the positions, m.
pub const SIGMA_M: f64 = 0.02;

/// σ per axis of the Gauss–Markov families' GNSS-like error, m (the drive).
pub const GM_SIGMA_M: f64 = 1.2;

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
        total += push_curve(&mut specs, line, cl, arc, k);
    }
    specs.push(ElementSpec::Line { length_m: 200.0 });
    Alignment::from_chain("bench", Pose::new(500_000.0, 5_400_000.0, 0.7), 0.0, &specs).expect("valid chain")
}

/// Appends a tangent of `line_m`, a clothoid of `clothoid_m` to curvature `kappa`, an
/// arc of `arc_m` and the clothoid back to the tangent; their length, m.
fn push_curve(specs: &mut Vec<ElementSpec>, line_m: f64, clothoid_m: f64, arc_m: f64, kappa: f64) -> f64 {
    let clothoid = |k0: f64, k1: f64| ElementSpec::Clothoid {
        length_m: clothoid_m,
        curvature_start_per_m: k0,
        curvature_end_per_m: k1,
    };
    specs.push(ElementSpec::Line { length_m: line_m });
    specs.push(clothoid(0.0, kappa));
    specs.push(ElementSpec::Arc { length_m: arc_m, curvature_per_m: kappa });
    specs.push(clothoid(kappa, 0.0));
    line_m + 2.0 * clothoid_m + arc_m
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
/// U-turn on the spot), `road` ([`positions`]), `road-gm30`, `road-gm100`, `road-gm300`,
/// `road-gm600` (the road with a GNSS-like first-order Gauss–Markov error of σ 1.2 m
/// per axis and that correlation time in s at 10 m/s, plus the 2 cm noise: time must
/// not grow with the correlation) and `loops` (a coil that crosses itself every
/// 1.2 km: 300 m tangents between full turns of R 150 m with 60 m clothoids, 2 cm
/// noise). `n` points each.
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
        "road-gm30" | "road-gm100" | "road-gm300" | "road-gm600" => {
            let tau_s: f64 = name["road-gm".len()..].parse().expect("a correlation time");
            let (_, mut e, mut no) = positions(n);
            // 1 m apart at 10 m/s: 0.1 s per point.
            let phi = (-0.1 / tau_s).exp();
            let drive = Normal::new(0.0, GM_SIGMA_M * (1.0 - phi * phi).sqrt()).expect("valid σ");
            let mut gm_rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
            let (mut ge, mut gn) = (GM_SIGMA_M * noise.sample(&mut gm_rng) / SIGMA_M, 0.0);
            for (x, y) in e.iter_mut().zip(no.iter_mut()) {
                ge = phi * ge + drive.sample(&mut gm_rng);
                gn = phi * gn + drive.sample(&mut gm_rng);
                *x += ge;
                *y += gn;
            }
            return Some((e, no));
        }
        "loops" => {
            let r = 150.0;
            let (k, cl) = (1.0 / r, 60.0);
            // Clothoids turn k·cl/2 each; the arc the rest of a full turn.
            let arc = (2.0 * std::f64::consts::PI - k * cl) / k;
            let mut specs = vec![];
            let mut total = 0.0;
            while total < n as f64 + 1.0 {
                total += push_curve(&mut specs, 300.0, cl, arc, k);
            }
            specs.push(ElementSpec::Line { length_m: 200.0 });
            let a = Alignment::from_chain("loops", Pose::new(e0, n0, 0.7), 0.0, &specs).expect("valid chain");
            let s = a.sample(1.0);
            s[..n.min(s.len())]
                .iter()
                .map(|p| {
                    (p.pose.easting_m + noise.sample(&mut rng), p.pose.northing_m + noise.sample(&mut rng))
                })
                .collect()
        }
        _ => return None,
    };
    Some(pts.into_iter().unzip())
}
