//! The noise model follows the data, not the labels: the thesis chapter-5 scenarios as
//! position-only series (what a `time,easting,northing` CSV gives: no source, σ, speed
//! or heading) recover with default options as they do with heading-bias estimation
//! forced on, and the same positions give the same alignment whatever source they are
//! labelled with.

mod common;

use common::{accuracy, describe, summary};
use std::path::Path;
use trasse_core::{Trajectory, TrajectorySource};
use trasse_recover::{recover, HeadingBias, NoiseKind, RecoverOptions};
use trasse_sim::scenario::{scenario_trajectory, Scenario};

fn track() -> trasse_sim::Track {
    let p = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/tracks/thesis-ch5.toml"));
    trasse_sim::load_track(p).expect("thesis track loads")
}

/// The positions (and heights) only, labelled `source`.
fn positions_only(t: &Trajectory, source: TrajectorySource) -> Trajectory {
    let mut t = t.clone();
    for e in &mut t.epochs {
        e.source = source;
        e.speed_mps = f64::NAN;
        e.heading_rad = f64::NAN;
        e.sigma_e_m = f64::NAN;
        e.sigma_n_m = f64::NAN;
    }
    t
}

#[test]
fn unlabelled_dead_reckoning_scenarios_are_identified_and_recover_all_13_elements() {
    let t = track();
    // (scenario, radius tolerance %, tangent-point tolerance m), as thesis_ch5.rs asks
    // with heading-bias estimation on. Measured with default options, seed 1: radius
    // 0.089 / 0.040 / 0.200 / 0.004 / 0.373 %, tangent points 2.2 / 3.9 / 10.2 / 0.9 /
    // 19.5 m — the figures of `HeadingBias::Estimate` (before: 53, 14, 13, 13, 20 elements).
    for (scenario, radius_tol, shift_tol) in [
        (Scenario::DistanceNoise, 0.1, 10.0),
        (Scenario::HeadingRandomWalk, 0.1, 10.0),
        (Scenario::DistanceScale, 0.25, 15.0),
        (Scenario::GyroBias, 0.1, 10.0),
        (Scenario::Combined, 0.4, 25.0),
    ] {
        let traj = positions_only(&scenario_trajectory(&t, scenario, 1), TrajectorySource::External);
        let rec = recover(&traj, &RecoverOptions::default()).expect("recovers");
        let a = accuracy(&t.alignment, &rec.alignment);
        let noise = rec.noise.expect("identified under HeadingBias::Auto");
        eprintln!("{} [{noise}]", summary(scenario.name(), &a));
        assert_eq!(a.found_elements, 13, "{}: {}", scenario.name(), describe(&rec.alignment));
        assert!(a.kinds_ok && a.missing == 0 && a.extra == 0, "{}", describe(&rec.alignment));
        assert!(a.max_radius_err_percent < radius_tol, "{}", summary(scenario.name(), &a));
        assert!(a.max_tangent_shift_m < shift_tol, "{}", summary(scenario.name(), &a));
        // A distance scale alone leaves the positions on a (longer) design: exact.
        let expected =
            if scenario == Scenario::DistanceScale { NoiseKind::Exact } else { NoiseKind::HeadingRandomWalk };
        assert_eq!(noise.kind, expected, "{}: {noise}", scenario.name());
        // Same as forcing the dead-reckoning treatment.
        let forced = RecoverOptions { heading_bias: HeadingBias::Estimate, ..Default::default() };
        let on = recover(&traj, &forced).expect("recovers");
        assert_eq!(on.alignment, rec.alignment, "{}", scenario.name());
    }
}

#[test]
fn the_heading_walk_identified_is_the_scenarios() {
    // 0.005° per 10 m step is 2.76e-5 rad/√m.
    let t = track();
    let traj =
        positions_only(&scenario_trajectory(&t, Scenario::HeadingRandomWalk, 1), TrajectorySource::External);
    let noise = recover(&traj, &RecoverOptions::default()).expect("recovers").noise.expect("identified");
    let truth = 0.005f64.to_radians() / 10f64.sqrt();
    eprintln!("{noise}, truth {truth:.3e} rad/√m");
    assert_eq!(noise.kind, NoiseKind::HeadingRandomWalk);
    assert!((noise.heading_walk_rad_per_sqrt_m / truth - 1.0).abs() < 0.2, "{noise}");
}

#[test]
fn the_same_positions_give_the_same_alignment_whatever_their_label() {
    let t = track();
    // A dead-reckoned series, and a GNSS-like one (the true points with 0.3 m white
    // noise, seed fixed): the source label once decided the noise model, so a GNSS
    // series labelled `dr` was treated as dead reckoning.
    let dr = scenario_trajectory(&t, Scenario::Combined, 2);
    let mut gnss = scenario_trajectory(&t, Scenario::Clean, 1);
    {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let noise = Normal::new(0.0, 0.3).expect("valid σ");
        for e in &mut gnss.epochs {
            e.easting_m += noise.sample(&mut rng);
            e.northing_m += noise.sample(&mut rng);
        }
    }
    for (name, traj, kinds) in [
        ("dead-reckoned", &dr, &[NoiseKind::HeadingRandomWalk][..]),
        ("GNSS-like", &gnss, &[NoiseKind::White, NoiseKind::GaussMarkov][..]),
    ] {
        let runs: Vec<_> = [TrajectorySource::Dr, TrajectorySource::Gnss, TrajectorySource::External]
            .into_iter()
            .map(|s| (s, recover(&positions_only(traj, s), &RecoverOptions::default()).expect("recovers")))
            .collect();
        let first = &runs[0].1;
        let noise = first.noise.expect("identified");
        eprintln!("{name}: {} [{noise}]", summary(name, &accuracy(&t.alignment, &first.alignment)));
        assert!(kinds.contains(&noise.kind), "{name}: {noise}");
        for (source, rec) in &runs[1..] {
            assert_eq!(rec.alignment, first.alignment, "{name} labelled {source:?}");
            let n = rec.noise.expect("identified");
            assert!(n.kind == noise.kind && n.sigma_m == noise.sigma_m, "{name} labelled {source:?}: {n}");
        }
    }
}
