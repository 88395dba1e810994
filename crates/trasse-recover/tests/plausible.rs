//! Design-plausible model selection: elements the data do not demand become the
//! simpler design element; elements they do demand stay.

mod common;

use common::{accuracy, arc, clothoid, describe, line, noisy_positions, summary, INF};
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, ElementKind, Pose};
use trasse_recover::{recover_points, RecoverOptions, Smoothing};

fn design(specs: &[ElementSpec]) -> Alignment {
    Alignment::from_chain("case", Pose::new(500_000.0, 5_400_000.0, 0.7), 0.0, specs).unwrap()
}

fn recover(design: &Alignment, sigma_m: f64, corr_m: f64, seed: u64) -> trasse_recover::Recovery {
    let (e, n) = noisy_positions(design, 1.0, sigma_m, corr_m, seed);
    let opts = RecoverOptions { smoothing: Smoothing::SigmaM(sigma_m), ..Default::default() };
    recover_points(&e, &n, None, Some(&vec![sigma_m; e.len()]), &opts).expect("recovers")
}

#[test]
fn r700_arc_between_an_egg_clothoid_and_a_transition_is_an_arc() {
    // The case: an R 700 m arc after an egg-shaped transition from R 1500 m and
    // before a transition to the tangent came out as a 335 m clothoid from R 703 m to
    // R 697 m (A 5183 m). Correlated noise (5 cm, 30 m) as a fused track leaves it.
    let d = design(&[
        line(250.0),
        clothoid(100.0, INF, 1500.0),
        arc(120.0, 1500.0),
        clothoid(90.0, 1500.0, 700.0),
        arc(335.0, 700.0),
        clothoid(120.0, 700.0, INF),
        line(300.0),
    ]);
    for seed in 1..=4 {
        let rec = recover(&d, 0.02, 0.0, seed);
        let a = accuracy(&d, &rec.alignment);
        eprintln!("{}", summary(&format!("R 700 (seed {seed})"), &a));
        eprintln!("  found: {}", describe(&rec.alignment));
        let found = &rec.alignment.elements;
        let r700 = found
            .iter()
            .find(|e| e.kind == ElementKind::Arc && (e.radius_m().unwrap() - 700.0).abs() < 0.003 * 700.0);
        assert!(r700.is_some(), "seed {seed}: no R 700 arc within 0.3 %: {}", describe(&rec.alignment));
        assert!(
            !found.iter().any(|e| {
                e.kind == ElementKind::Clothoid
                    && e.curvature_start_per_m * e.curvature_end_per_m > 0.0
                    && (e.curvature_end_per_m / e.curvature_start_per_m - 1.0).abs() < 0.05
            }),
            "seed {seed}: a clothoid between two nearly equal radii: {}",
            describe(&rec.alignment)
        );
    }
}

#[test]
fn a_real_transition_stays_a_clothoid() {
    // A 300: R ∞ → 500 m over 180 m, then the arc and the transition back; 2 cm
    // Gauss–Markov noise of 5 m correlation length every metre.
    let d = design(&[
        line(300.0),
        clothoid(180.0, INF, 500.0),
        arc(200.0, 500.0),
        clothoid(180.0, 500.0, INF),
        line(300.0),
    ]);
    for seed in 1..=4 {
        let rec = recover(&d, 0.02, 5.0, seed);
        let a = accuracy(&d, &rec.alignment);
        eprintln!("{}", summary(&format!("A 300 (seed {seed})"), &a));
        assert_eq!(
            (a.found_elements, a.missing, a.extra),
            (5, 0, 0),
            "seed {seed}: {}",
            describe(&rec.alignment)
        );
        assert!(a.kinds_ok, "seed {seed}: {}", describe(&rec.alignment));
        let first = &rec.alignment.elements[1];
        let big_a = first.clothoid_parameter_m().expect("a clothoid");
        assert!((big_a - 300.0).abs() < 6.0, "seed {seed}: A {big_a}");
    }
}
