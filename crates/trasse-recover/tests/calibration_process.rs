//! Calibration of the reported σ's under the noise processes a fitted alignment's
//! residuals do not show: over seeds 1–8, how many recovered radii, element lengths and
//! tangent points of the thesis ch. 5 dead-reckoning scenarios (unlabelled `easting,
//! northing` series every 10 m) and of a Gauss–Markov zoo family lie within 2σ of the
//! truth. Measured 2026-12-22 (`cargo test --release -p trasse-recover --test
//! calibration_process -- --nocapture`): with the identified process's σ's, 94 % of all
//! quantities of the three dead-reckoning scenarios (radii 64 %, lengths 96 %, tangent
//! points 99 %) and 96 % of the Gauss–Markov family's; with the fit's σ's alone, scaled
//! by the residuals' autocorrelation time, 29 % (radii 25, lengths 48, tangent points
//! 9 %) and 55 %: the fit absorbs the drift.

use trasse_core::alignment::compare::compare;
use trasse_core::Alignment;
use trasse_recover::{recover_points, RecoverOptions};
use trasse_sim::zoo;

/// `(quantity, |error| / σ)` of every matched element of the same kind.
fn errors_in_sigma(truth: &Alignment, found: &Alignment) -> Vec<(&'static str, f64)> {
    let c = compare(truth, found);
    let mut out = vec![];
    for p in c.pairs.iter().filter(|p| p.kind_agrees) {
        let q = found.elements[p.other_index].quality.clone().expect("quality");
        if let (Some(d), Some(s)) = (p.radius_diff_m, q.sigma_radius_m) {
            out.push(("radius", d.abs() / s));
        }
        out.push(("length", p.length_diff_m.abs() / q.sigma_length_m.expect("σ length")));
        if std::env::var("CALIBRATION_VERBOSE").is_ok() {
            eprintln!(
                "  {} {:?} L {:.1} dL {:.2} σL {:.2} dR {:?} σR {:?} dTP {:.2} σTP {:.2} pts {:?}",
                p.design_index,
                p.design_kind,
                found.elements[p.other_index].length_m,
                p.length_diff_m,
                q.sigma_length_m.unwrap_or(f64::NAN),
                p.radius_diff_m,
                q.sigma_radius_m,
                p.start_shift_m,
                q.sigma_position_m.unwrap_or(f64::NAN),
                q.points
            );
        }
        if p.design_index > 0 {
            out.push(("tangent point", p.start_shift_m / q.sigma_position_m.expect("σ position")));
        }
    }
    out
}

/// Coverage (fraction within 2σ) of each quantity and of all, over seeds 1–8 of the
/// zoo families `names`, positions only (no σ, no source).
fn coverage(names: &[&str]) -> Vec<(&'static str, f64, usize)> {
    let mut all = vec![];
    for name in names {
        let family = zoo::family(name).expect("a zoo family");
        for seed in 1..=8 {
            let c = family.case(seed);
            let r = recover_points(
                &c.easting_m,
                &c.northing_m,
                None,
                c.sigma_m.as_deref(),
                &RecoverOptions::default(),
            )
            .unwrap_or_else(|e| panic!("{name} seed {seed}: {e}"));
            let z = errors_in_sigma(&c.truth, &r.alignment);
            let within = z.iter().filter(|(_, v)| *v <= 2.0).count();
            eprintln!(
                "{name} seed {seed}: {within} of {} within 2σ ({})",
                z.len(),
                r.noise.map(|n| n.to_string()).unwrap_or_default()
            );
            all.extend(z);
        }
    }
    let mut out = vec![];
    for quantity in ["radius", "length", "tangent point", "all"] {
        let z: Vec<f64> =
            all.iter().filter(|(q, _)| quantity == "all" || *q == quantity).map(|(_, v)| *v).collect();
        let within = z.iter().filter(|&&v| v <= 2.0).count() as f64 / z.len().max(1) as f64;
        let mut sorted = z.clone();
        sorted.sort_by(f64::total_cmp);
        let at = |f: f64| {
            sorted.get(((sorted.len() as f64 - 1.0) * f).round() as usize).copied().unwrap_or(f64::NAN)
        };
        eprintln!(
            "{quantity}: {:.0} % of {} within 2σ (|error|/σ p50 {:.2}, p90 {:.2}, max {:.2})",
            100.0 * within,
            z.len(),
            at(0.5),
            at(0.9),
            at(1.0)
        );
        out.push((quantity, within, z.len()));
    }
    out
}

/// Asserts that each quantity of `names` (over seeds 1–8) lies within 2σ of the truth
/// for at least `floor` of the cases (`radius_floor` for radii) and at most all of them,
/// with at least 20 samples.
fn assert_calibrated(names: &[&str], floor: f64, radius_floor: f64) {
    for (quantity, within, n) in coverage(names) {
        assert!(n >= 20, "{quantity}: {n} samples");
        let lo = if quantity == "radius" { radius_floor } else { floor };
        assert!(
            within >= lo,
            "{names:?} {quantity}: {:.0} % within 2σ, expected ≥ {:.0} %",
            100.0 * within,
            100.0 * lo
        );
    }
}

#[test]
#[ignore = "diagnostic: the coverage of each family in CALIBRATION_FAMILIES alone"]
fn coverage_per_family() {
    for name in std::env::var("CALIBRATION_FAMILIES").unwrap_or_default().split(',').filter(|s| !s.is_empty())
    {
        eprintln!("## {name}");
        coverage(&[name]);
    }
}

/// A heading random walk and a gyro bias integrated into the positions: radii, lengths
/// and tangent points 98–100 % within 2σ.
#[test]
fn sigmas_cover_heading_errors() {
    assert_calibrated(&["thesis-heading-random-walk", "thesis-gyro-bias"], 0.9, 0.9);
}

/// Odometer noise (and, in the combined scenario, a 0.2 % distance scale no position
/// series can show) move points along the track, which the lateral process model does
/// not carry: lengths and tangent points are covered (91–99 % per scenario), radii of
/// those two only 25–67 %.
#[test]
fn sigmas_cover_dead_reckoning_errors() {
    assert_calibrated(
        &["thesis-distance-noise", "thesis-heading-random-walk", "thesis-combined"],
        0.85,
        0.55,
    );
}

/// A 10 m position series with an INS's Gauss–Markov error: 87–97 % within 2σ (the
/// fit's σ's alone: 43–58 %; 23 radii only, hence the looser floor).
#[test]
fn sigmas_cover_gauss_markov_errors() {
    assert_calibrated(&["pos-10m-ins"], 0.85, 0.8);
}
