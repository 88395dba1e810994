//! Drives that start or end inside a transition: the clothoid cut short by the drive
//! is recovered as a clothoid, not as an arc (both cost the same parameters, so only
//! the positions can tell them apart).

mod common;

use common::describe;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, ElementKind, Pose};
use trasse_recover::{recover_points, RecoverOptions, Smoothing};

/// Samples `design` at 1 m with 2 cm noise (fixed seed) and recovers it.
fn recover_design(design: &Alignment) -> Alignment {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let noise = Normal::new(0.0, 0.02).unwrap();
    let s = design.sample(1.0);
    let e: Vec<f64> = s.iter().map(|p| p.pose.easting_m + noise.sample(&mut rng)).collect();
    let n: Vec<f64> = s.iter().map(|p| p.pose.northing_m + noise.sample(&mut rng)).collect();
    let opts = RecoverOptions { smoothing: Smoothing::SigmaM(0.02), ..Default::default() };
    recover_points(&e, &n, None, Some(&vec![0.02; e.len()]), &opts).expect("recovers").alignment
}

fn kinds(a: &Alignment) -> Vec<ElementKind> {
    a.elements.iter().map(|e| e.kind).collect()
}

/// An alignment of `specs` from one start pose.
fn design(name: &str, specs: &[ElementSpec]) -> Alignment {
    Alignment::from_chain(name, Pose::new(1000.0, 2000.0, 0.3), 0.0, specs).unwrap()
}

#[test]
fn a_drive_ending_inside_a_transition_ends_on_a_clothoid() {
    let design = design(
        "ends in a transition",
        &[
            ElementSpec::Line { length_m: 600.0 },
            // The first 80 m of a transition into R = 500 m (A = 200 m).
            ElementSpec::Clothoid { length_m: 80.0, curvature_start_per_m: 0.0, curvature_end_per_m: 1e-3 },
        ],
    );
    let found = recover_design(&design);
    assert_eq!(kinds(&found), kinds(&design), "found {}", describe(&found));
    let last = found.elements.last().unwrap();
    assert!((last.curvature_end_per_m - 1e-3).abs() < 5e-5, "found {}", describe(&found));
}

#[test]
fn a_drive_starting_inside_a_transition_starts_on_a_clothoid() {
    let design = design(
        "starts in a transition",
        &[
            // The last 60 m of a transition out of R = 600 m (A = 268 m).
            ElementSpec::Clothoid { length_m: 60.0, curvature_start_per_m: -5e-4, curvature_end_per_m: 0.0 },
            ElementSpec::Line { length_m: 600.0 },
        ],
    );
    let found = recover_design(&design);
    assert_eq!(kinds(&found), kinds(&design), "found {}", describe(&found));
    let first = &found.elements[0];
    assert!((first.curvature_start_per_m + 5e-4).abs() < 5e-5, "found {}", describe(&found));
}
