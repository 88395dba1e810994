//! The geometry cases issue 4 lists, in one road sampled at 1 m with 2 cm noise: arcs
//! without transitions, a reverse curve through an inflection point, an egg-shaped
//! clothoid between two arcs of the same direction, a broken-back curve, a large radius
//! against tangents, short elements and a stop.

mod common;

use common::{arc, clothoid, describe, line, INF};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use trasse_core::alignment::compare::compare;
use trasse_core::{Alignment, ElementKind, Pose, Trajectory, TrajectoryEpoch, TrajectorySource};
use trasse_recover::{recover, RecoverOptions, Smoothing};

fn the_road() -> Alignment {
    Alignment::from_chain(
        "cases",
        Pose::new(500_000.0, 5_400_000.0, 0.4),
        0.0,
        &[
            line(300.0),
            // An arc without transitions: curvature jumps at both ends.
            arc(200.0, 600.0),
            line(250.0),
            clothoid(100.0, INF, 500.0),
            arc(150.0, 500.0),
            // A reverse curve: two transitions of different rates through the inflection.
            clothoid(80.0, 500.0, INF),
            clothoid(100.0, INF, -700.0),
            arc(200.0, -700.0),
            // An egg-shaped transition between two arcs turning the same way.
            clothoid(90.0, -700.0, -400.0),
            arc(120.0, -400.0),
            clothoid(80.0, -400.0, INF),
            // A broken-back curve: a short tangent between two curves of one direction.
            line(40.0),
            clothoid(80.0, INF, -450.0),
            arc(100.0, -450.0),
            clothoid(80.0, -450.0, INF),
            line(400.0),
            // A large radius against tangents.
            arc(300.0, 3500.0),
            line(300.0),
            // Short elements (30 m).
            clothoid(30.0, INF, 300.0),
            arc(30.0, 300.0),
            clothoid(30.0, 300.0, INF),
            line(300.0),
        ],
    )
    .unwrap()
}

/// The road sampled every metre with 2 cm noise (fixed seed), with a 60 s stop of
/// 10 Hz epochs (speed 0, the positions scattered by the same noise) at `stop_at_m`.
fn drive(road: &Alignment, stop_at_m: f64) -> Trajectory {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let noise = Normal::new(0.0, 0.02).unwrap();
    let mut epochs = vec![];
    let mut push = |e: f64, n: f64, speed_mps: f64, rng: &mut rand_chacha::ChaCha8Rng| {
        epochs.push(TrajectoryEpoch {
            time_s: epochs.len() as f64 * 0.1,
            easting_m: e + noise.sample(rng),
            northing_m: n + noise.sample(rng),
            height_m: f64::NAN,
            heading_rad: f64::NAN,
            speed_mps,
            sigma_e_m: 0.02,
            sigma_n_m: 0.02,
            source: TrajectorySource::Simulated,
        });
    };
    for s in road.sample(1.0) {
        push(s.pose.easting_m, s.pose.northing_m, 10.0, &mut rng);
        if s.station_m == stop_at_m {
            for _ in 0..600 {
                push(s.pose.easting_m, s.pose.northing_m, 0.0, &mut rng);
            }
        }
    }
    Trajectory { crs: None, gps_week: None, height_datum: Default::default(), epochs }
}

#[test]
fn every_listed_geometry_case_is_recovered_with_its_kind() {
    let road = the_road();
    // The stop lies inside the R 500 arc.
    let opts = RecoverOptions { smoothing: Smoothing::FromTrajectory, ..Default::default() };
    let rec = recover(&drive(&road, 720.0), &opts).expect("recovers");
    let found = &rec.alignment;
    let c = compare(&road, found);
    println!("design {}\nfound  {}", describe(&road), describe(found));
    println!(
        "missing {}, extra {}, max lateral {:.3} m, {} of {} epochs used",
        c.missing.len(),
        c.extra.len(),
        c.lateral.max_abs_m,
        rec.points_used,
        road.sample(1.0).len() + 600
    );
    let kinds = |a: &Alignment| a.elements.iter().map(|e| e.kind).collect::<Vec<ElementKind>>();
    assert_eq!(kinds(found), kinds(&road), "found {}", describe(found));
    assert!(c.lateral.max_abs_m < 0.03, "max lateral {:.3} m", c.lateral.max_abs_m);
    // The stop is one weighted point, not 600 that pull the fit.
    assert!(rec.points_used <= road.sample(1.0).len() + 1, "{} points used", rec.points_used);
    for p in &c.pairs {
        let (Some(r), Some(rf)) = (p.design_radius_m, p.other_radius_m) else { continue };
        if p.design_kind != ElementKind::Arc {
            continue;
        }
        let found_el = &found.elements[p.other_index];
        let sigma = found_el.quality.as_ref().and_then(|q| q.sigma_radius_m).unwrap_or(f64::NAN);
        let err = (rf - r).abs();
        println!(
            "arc R {r:.0}: found {rf:.1} ± {sigma:.1} m, tangent points shifted {:.2} / {:.2} m",
            p.start_shift_m, p.end_shift_m
        );
        // Within 3σ of the estimate, and the 0.1 % where the arc is long enough
        // for it (the 30 m arc's σ is 1 %).
        let limit = if p.design_length_m >= 100.0 { 0.001 } else { 0.01 };
        assert!(err < 3.0 * sigma && err < limit * r.abs(), "R {r}: {rf} ± {sigma}");
        assert!(p.start_shift_m.abs() < 2.0 && p.end_shift_m.abs() < 2.0, "R {r}: tangent points");
    }
}
