//! The zoo runner's path (`benches/zoo.rs`) on the two zoo families whose answer is
//! known exactly: exact positions along a straight and along the thesis track
//! (`thesis-clean`) give the true elements, of the true kinds, over all the length;
//! and a correlated-GNSS case that used to come out with extra elements.

use trasse_recover::{recover_points, RecoverOptions};
use trasse_sim::zoo;

fn run(name: &str) -> zoo::Score {
    run_seed(name, 1)
}

/// As the zoo runner recovers a case (with the receiver's σ's where it has them).
fn run_seed(name: &str, seed: u64) -> zoo::Score {
    let c = zoo::family(name).expect("a zoo family").case(seed);
    let r = recover_points(
        &c.easting_m,
        &c.northing_m,
        Some(&c.height_m),
        c.sigma_m.as_deref(),
        &RecoverOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"));
    zoo::score(&c.truth, &r.alignment)
}

#[test]
fn exact_zoo_families_score_full_marks() {
    for name in ["straight", "thesis-clean"] {
        let s = run(name);
        assert!(s.sequence_right, "{name}: {} → {} elements", s.true_elements, s.recovered_elements);
        assert!(s.kind_cover > 0.99, "{name}: kind cover {}", s.kind_cover);
        assert_eq!(s.curves_on_straights, 0, "{name}");
        assert!(
            s.radius_error_percent.iter().all(|e| *e < 0.01),
            "{name}: radius errors {:?}",
            s.radius_error_percent
        );
        assert!(
            s.tangent_point_error_m.iter().all(|e| *e < 0.05),
            "{name}: TP errors {:?}",
            s.tangent_point_error_m
        );
    }
}

/// GNSS at 10 Hz with a Gauss–Markov error (σ 2.8 m, τ 100 s): the fit's residuals
/// are the correlated error, above the spline's; taken as a failed fit, it was fitted
/// again from finer segmentations and came out with 16 elements and two curves on
/// straights (kind cover 66.7 %, radius error 1.3 %). Measured now: 13, 94.1 %, 0.58 %.
///
/// And an INS-like position series every 10 m (σ 0.05 m, τ 60 s), whose right fit
/// leaves 10–100 times the spline's variance: 14 elements for 13 before (TP error
/// 304 m), now 13 with tangent points within 1.7 m. The same every metre: its probe
/// fit missed the road, the "heading walk" it left (8.4e-4 rad/√m) was taken for dead
/// reckoning and 7–8 elements came out in all 8 seeds; now 13 in 7 of 8.
#[test]
fn correlated_noise_is_not_taken_for_a_failed_fit() {
    let cases =
        [("gm-tau100-10hz", 2, 0.9, 1.0), ("pos-10m-ins", 2, 0.99, 0.1), ("pos-1m-ins", 1, 0.99, 0.1)];
    for (name, seed, kind_cover, radius_percent) in cases {
        let s = run_seed(name, seed);
        assert!(s.sequence_right, "{name}: {} → {} elements", s.true_elements, s.recovered_elements);
        assert_eq!(s.curves_on_straights, 0, "{name}");
        assert!(s.kind_cover > kind_cover, "{name}: kind cover {}", s.kind_cover);
        assert!(
            s.radius_error_percent.iter().all(|e| *e < radius_percent),
            "{name}: radius errors {:?}",
            s.radius_error_percent
        );
    }
}
