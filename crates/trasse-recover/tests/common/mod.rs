//! Shared helpers of the accuracy tests: recovery against a known design.
#![allow(dead_code)]

use trasse_core::alignment::compare::{compare, Comparison};
use trasse_core::Alignment;

/// Accuracy figures of one recovery against its design.
#[derive(Debug, Clone)]
pub struct Accuracy {
    pub design_elements: usize,
    pub found_elements: usize,
    pub kinds_ok: bool,
    pub missing: usize,
    pub extra: usize,
    pub max_radius_err_percent: f64,
    pub max_tangent_shift_m: f64,
    /// Largest tangent-point shift along the design (station difference), m.
    pub max_station_shift_m: f64,
    pub max_lateral_m: f64,
    pub comparison: Comparison,
}

/// Compares `found` with `design`: kinds of matched pairs, radius error of arcs,
/// tangent-point shifts (distance between corresponding boundary points).
pub fn accuracy(design: &Alignment, found: &Alignment) -> Accuracy {
    let c = compare(design, found);
    let max_r = c.pairs.iter().filter_map(|p| p.radius_diff_percent).map(f64::abs).fold(0.0, f64::max);
    let max_shift = c.pairs.iter().map(|p| p.start_shift_m.max(p.end_shift_m)).fold(0.0, f64::max);
    Accuracy {
        design_elements: c.design_elements,
        found_elements: c.other_elements,
        kinds_ok: c.pairs.iter().all(|p| p.kind_agrees),
        missing: c.missing.len(),
        extra: c.extra.len(),
        max_radius_err_percent: max_r,
        max_tangent_shift_m: max_shift,
        max_station_shift_m: c
            .pairs
            .iter()
            .map(|p| p.start_station_shift_m.abs().max(p.end_station_shift_m.abs()))
            .fold(0.0, f64::max),
        max_lateral_m: c.lateral.max_abs_m,
        comparison: c,
    }
}

/// One line for the test log.
pub fn summary(label: &str, a: &Accuracy) -> String {
    format!(
        "{label}: {}/{} elements (missing {}, extra {}), kinds {}, max radius error {:.4} %, max tangent-point shift {:.2} m (along the design {:.2} m), max lateral {:.3} m",
        a.found_elements,
        a.design_elements,
        a.missing,
        a.extra,
        if a.kinds_ok { "ok" } else { "WRONG" },
        a.max_radius_err_percent,
        a.max_tangent_shift_m,
        a.max_station_shift_m,
        a.max_lateral_m
    )
}

/// Kinds and lengths of an alignment, for failure messages.
pub fn describe(a: &Alignment) -> String {
    a.elements
        .iter()
        .map(|e| {
            // Signed radii (negative: a right turn), so that a clothoid through an
            // inflection reads differently from one between two radii of one side.
            let r = if e.kind == trasse_core::ElementKind::Line {
                String::new()
            } else {
                let signed = |k: f64| if k == 0.0 { f64::INFINITY } else { 1.0 / k };
                format!(" R {:.1}→{:.1}", signed(e.curvature_start_per_m), signed(e.curvature_end_per_m))
            };
            format!("{} {:.1}{r}", e.kind.as_str(), e.length_m)
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Gauss–Markov (AR(1)) noise sampled every `spacing_m`: `σ` stationary, correlation
/// length `corr_m` (`ρ = exp(−spacing/corr)`), deterministic per seed.
pub fn gauss_markov(n: usize, sigma_m: f64, corr_m: f64, spacing_m: f64, seed: u64) -> Vec<f64> {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let rho = if corr_m > 0.0 { (-spacing_m / corr_m).exp() } else { 0.0 };
    let drive = Normal::new(0.0, sigma_m * (1.0 - rho * rho).sqrt()).unwrap();
    let mut x = Normal::new(0.0, sigma_m).unwrap().sample(&mut rng);
    (0..n)
        .map(|_| {
            let v = x;
            x = rho * x + drive.sample(&mut rng);
            v
        })
        .collect()
}

/// A design sampled every `spacing_m` with independent Gauss–Markov noise
/// ([`gauss_markov`]) on easting and northing: `(E, N)`.
pub fn noisy_positions(
    design: &Alignment,
    spacing_m: f64,
    sigma_m: f64,
    corr_m: f64,
    seed: u64,
) -> (Vec<f64>, Vec<f64>) {
    let s = design.sample(spacing_m);
    let de = gauss_markov(s.len(), sigma_m, corr_m, spacing_m, 2 * seed);
    let dn = gauss_markov(s.len(), sigma_m, corr_m, spacing_m, 2 * seed + 1);
    let e = s.iter().zip(&de).map(|(p, d)| p.pose.easting_m + d).collect();
    let n = s.iter().zip(&dn).map(|(p, d)| p.pose.northing_m + d).collect();
    (e, n)
}

/// A tangent of `length_m`.
pub fn line(length_m: f64) -> trasse_core::alignment::ElementSpec {
    trasse_core::alignment::ElementSpec::Line { length_m }
}

/// An arc of `radius_m` (negative: a right turn).
pub fn arc(length_m: f64, radius_m: f64) -> trasse_core::alignment::ElementSpec {
    trasse_core::alignment::ElementSpec::Arc { length_m, curvature_per_m: 1.0 / radius_m }
}

/// A clothoid between two radii (`f64::INFINITY`: a tangent; negative: a right turn).
pub fn clothoid(length_m: f64, from_radius_m: f64, to_radius_m: f64) -> trasse_core::alignment::ElementSpec {
    trasse_core::alignment::ElementSpec::Clothoid {
        length_m,
        curvature_start_per_m: 1.0 / from_radius_m,
        curvature_end_per_m: 1.0 / to_radius_m,
    }
}

/// The radius of a tangent.
pub const INF: f64 = f64::INFINITY;
