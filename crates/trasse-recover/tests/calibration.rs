//! Calibration of the reported σ's: over seeds 1–8 of correlated position noise on a
//! known alignment, the recovered radii, element lengths and tangent points lie
//! within 2σ of the truth for 85–99 % of them (a right 1σ puts 95 % of a Gaussian
//! error within 2σ; white-noise σ's under correlated errors put far fewer).

mod common;

use common::{arc, clothoid, describe, line, noisy_positions, INF};
use trasse_core::alignment::compare::compare;
use trasse_core::{Alignment, Pose};
use trasse_recover::{recover_points, RecoverOptions, Smoothing};

/// Two curves (R 500 m left, R 800 m right) with their transitions between tangents.
fn road() -> Alignment {
    Alignment::from_chain(
        "calibration",
        Pose::new(600_000.0, 5_300_000.0, 1.1),
        0.0,
        &[
            line(300.0),
            clothoid(120.0, INF, 500.0),
            arc(250.0, 500.0),
            clothoid(120.0, 500.0, INF),
            line(250.0),
            clothoid(100.0, INF, -800.0),
            arc(300.0, -800.0),
            clothoid(100.0, -800.0, INF),
            line(300.0),
        ],
    )
    .unwrap()
}

/// `(quantity, |error| / σ)` of every matched element of one recovery.
fn errors_in_sigma(design: &Alignment, sigma_m: f64, corr_m: f64, seed: u64) -> Vec<(&'static str, f64)> {
    let (e, n) = noisy_positions(design, 1.0, sigma_m, corr_m, seed);
    let opts = RecoverOptions { smoothing: Smoothing::SigmaM(sigma_m), ..Default::default() };
    let rec = recover_points(&e, &n, None, Some(&vec![sigma_m; e.len()]), &opts).expect("recovers");
    let found = &rec.alignment;
    let c = compare(design, found);
    assert_eq!(
        (c.other_elements, c.missing.len(), c.extra.len()),
        (design.elements.len(), 0, 0),
        "seed {seed}: {}",
        describe(found)
    );
    let mut out = vec![];
    for p in &c.pairs {
        let q = found.elements[p.other_index].quality.clone().expect("quality");
        if let (Some(d), Some(s)) = (p.radius_diff_m, q.sigma_radius_m) {
            out.push(("radius", d.abs() / s));
        }
        // Lengths of the curves' elements (a tangent's length is set by its neighbours).
        if p.design_kind != trasse_core::ElementKind::Line {
            out.push(("length", p.length_diff_m.abs() / q.sigma_length_m.expect("σ length")));
        }
        if p.design_index > 0 {
            out.push(("tangent point", p.start_shift_m / q.sigma_position_m.expect("σ position")));
        }
    }
    out
}

#[test]
fn sigmas_cover_the_errors_under_correlated_noise() {
    // 2 cm Gauss–Markov noise of 2 m correlation length every metre (ρ 0.61 between
    // neighbours). Measured: radii 16/16, lengths 45/48, tangent points 59/64 within
    // 2σ; with the white-noise σ's (τ = 1) radii 14/16 and lengths 37/48 (77 %).
    // (At 3–5 m correlation the recovery itself no longer finds every element; 10 cm
    // of 10 m correlation every 5 m gave 88 / 90 / 86 %.)
    coverage(0.02, 2.0);
}

#[test]
fn sigmas_cover_the_errors_under_white_noise() {
    // 2 cm white noise every metre: τ ≈ 1, the σ's must not grow where nothing is
    // correlated. Measured: radii 16/16, lengths 46/48, tangent points 62/64 (96.9 %).
    coverage(0.02, 0.0);
}

/// Asserts that 85–99 % of the errors of every quantity over seeds 1–8 lie within 2σ.
fn coverage(sigma_m: f64, corr_m: f64) {
    let design = road();
    let mut all = vec![];
    for seed in 1..=8 {
        let z = errors_in_sigma(&design, sigma_m, corr_m, seed);
        eprintln!(
            "seed {seed}: {}",
            z.iter().map(|(q, v)| format!("{q} {v:.2}")).collect::<Vec<_>>().join(", ")
        );
        all.extend(z);
    }
    for quantity in ["radius", "length", "tangent point"] {
        let z: Vec<f64> = all.iter().filter(|(q, _)| *q == quantity).map(|(_, v)| *v).collect();
        let within = z.iter().filter(|&&v| v <= 2.0).count() as f64 / z.len() as f64;
        eprintln!(
            "{quantity}: {} of {} within 2σ ({:.0} %)",
            (within * z.len() as f64).round(),
            z.len(),
            100.0 * within
        );
        assert!(z.len() >= 16, "{quantity}: {} samples", z.len());
        assert!(
            (0.85..=0.99).contains(&within) || within == 1.0 && z.len() < 34,
            "{quantity}: {:.0} % within 2σ",
            100.0 * within
        );
    }
    let z: Vec<f64> = all.iter().map(|(_, v)| *v).collect();
    let within = z.iter().filter(|&&v| v <= 2.0).count() as f64 / z.len() as f64;
    eprintln!("all: {:.1} % of {} within 2σ", 100.0 * within, z.len());
    assert!((0.85..=0.99).contains(&within), "all: {:.1} % within 2σ", 100.0 * within);
}
