use super::*;
use crate::alignment::ElementSpec::{self, Arc, Clothoid, Line};

fn chain(name: &str, start: Pose, sta: f64, specs: &[ElementSpec]) -> Alignment {
    Alignment::from_chain(name, start, sta, specs).unwrap()
}

/// Line 200 m, left arc R = 300 m of 150 m, line 200 m, heading 30°.
fn design() -> Alignment {
    let specs = [
        Line { length_m: 200.0 },
        Arc { length_m: 150.0, curvature_per_m: 1.0 / 300.0 },
        Line { length_m: 200.0 },
    ];
    chain("design", Pose::new(1000.0, 2000.0, 30f64.to_radians()), 0.0, &specs)
}

#[test]
fn alignment_against_itself_agrees_exactly() {
    let d = design();
    let c = compare(&d, &d);
    assert_eq!(c.pairs.len(), 3);
    assert!(c.missing.is_empty() && c.extra.is_empty());
    assert_eq!(c.kind_agreement, Some(1.0));
    assert!(c.lateral.max_abs_m < 1e-9, "{:?}", c.lateral);
    assert_eq!(c.pairs[1].radius_diff_m, Some(0.0));
    assert!(c.pairs.iter().all(|p| p.start_shift_m < 1e-9 && p.end_shift_m < 1e-9));
    assert_eq!(c.lateral.outside, 0);
}

#[test]
fn parallel_offset_of_half_a_metre() {
    // The parallel 0.5 m to the right: start shifted right, the arc 0.5 m farther
    // from its centre (R + 0.5) over the same angle, and a different station origin.
    let d = design();
    let h = 30f64.to_radians();
    let (te, tn) = (h.sin(), h.cos());
    // Right normal of the heading is (tN, −tE).
    let start = Pose::new(1000.0 + 0.5 * tn, 2000.0 - 0.5 * te, h);
    let specs = [
        Line { length_m: 200.0 },
        Arc { length_m: 150.0 * 300.5 / 300.0, curvature_per_m: 1.0 / 300.5 },
        Line { length_m: 200.0 },
    ];
    let o = chain("offset", start, 5000.0, &specs);
    let c = compare(&d, &o);
    assert!((c.lateral.max_abs_m - 0.5).abs() < 1e-6, "{:?}", c.lateral);
    assert!((c.lateral.max_signed_m + 0.5).abs() < 1e-6, "right of the design is negative");
    assert!((c.lateral.rms_m - 0.5).abs() < 1e-6);
    assert_eq!(c.pairs.len(), 3);
    let arc = &c.pairs[1];
    assert!((arc.radius_diff_m.unwrap() - 0.5).abs() < 1e-9);
    assert!((arc.radius_diff_percent.unwrap() - 100.0 * 0.5 / 300.0).abs() < 1e-9);
    assert!((arc.length_diff_m - 0.25).abs() < 1e-9);
    // Tangent points are 0.5 m apart, at the same design station.
    assert!((arc.start_shift_m - 0.5).abs() < 1e-9 && (arc.end_shift_m - 0.5).abs() < 1e-6);
    assert!(arc.start_station_shift_m.abs() < 1e-6 && arc.end_station_shift_m.abs() < 1e-6);
}

#[test]
fn arc_radius_one_metre_larger() {
    let d = design();
    let specs = [
        Line { length_m: 200.0 },
        Arc { length_m: 150.0, curvature_per_m: 1.0 / 301.0 },
        Line { length_m: 200.0 },
    ];
    let o = chain("r+1", d.elements[0].start, 0.0, &specs);
    let c = compare(&d, &o);
    let arc = &c.pairs[1];
    assert_eq!((arc.design_index, arc.other_index), (1, 1));
    assert!((arc.radius_diff_m.unwrap() - 1.0).abs() < 1e-9);
    assert!(arc.length_diff_m.abs() < 1e-12 && arc.start_shift_m < 1e-9);
    assert_eq!(c.kind_agreement, Some(1.0));
    assert!(arc.end_shift_m > 0.0 && c.lateral.max_abs_m > 0.0);
}

#[test]
fn arc_radius_change_same_deflection_shifts_end_by_chord_difference() {
    // Same start and turn angle φ = 0.4 rad, R 500 → 501 m: the end moves by
    // ΔR·2·sin(φ/2).
    let start = Pose::new(0.0, 0.0, 0.0);
    let d = chain(
        "d",
        start,
        0.0,
        &[Line { length_m: 100.0 }, Arc { length_m: 200.0, curvature_per_m: 1.0 / 500.0 }],
    );
    let o = chain(
        "o",
        start,
        0.0,
        &[Line { length_m: 100.0 }, Arc { length_m: 200.4, curvature_per_m: 1.0 / 501.0 }],
    );
    let c = compare(&d, &o);
    let arc = &c.pairs[1];
    assert!((arc.end_shift_m - 2.0 * 0.2f64.sin()).abs() < 1e-9, "{}", arc.end_shift_m);
}

#[test]
fn missing_clothoids_are_reported() {
    // Design with transition curves; the other alignment goes straight into an arc
    // of the same radius and total deflection (0.4 rad).
    let k = 1.0 / 400.0;
    let start = Pose::new(0.0, 0.0, 1.0);
    let d = chain(
        "design",
        start,
        0.0,
        &[
            Line { length_m: 300.0 },
            Clothoid { length_m: 60.0, curvature_start_per_m: 0.0, curvature_end_per_m: k },
            Arc { length_m: 100.0, curvature_per_m: k },
            Clothoid { length_m: 60.0, curvature_start_per_m: k, curvature_end_per_m: 0.0 },
            Line { length_m: 300.0 },
        ],
    );
    let o = chain(
        "no transitions",
        start,
        0.0,
        &[Line { length_m: 300.0 }, Arc { length_m: 160.0, curvature_per_m: k }, Line { length_m: 300.0 }],
    );
    let c = compare(&d, &o);
    let missing: Vec<usize> = c.missing.iter().map(|m| m.index).collect();
    assert_eq!(missing, vec![1, 3], "{c:#?}");
    assert!(c.extra.is_empty());
    let matched: Vec<(usize, usize)> = c.pairs.iter().map(|p| (p.design_index, p.other_index)).collect();
    assert_eq!(matched, vec![(0, 0), (2, 1), (4, 2)]);
    assert_eq!(c.pairs[1].radius_diff_m, Some(0.0));
    // Swapped roles: the clothoids are extra.
    let r = compare(&o, &d);
    assert_eq!(r.extra.iter().map(|m| m.index).collect::<Vec<_>>(), vec![1, 3]);
    assert!(r.missing.is_empty());
}

#[test]
fn kind_disagreement_is_reported() {
    let start = Pose::new(0.0, 0.0, 0.0);
    let d =
        chain("d", start, 0.0, &[Line { length_m: 100.0 }, Arc { length_m: 100.0, curvature_per_m: 1e-3 }]);
    let o = chain(
        "o",
        start,
        0.0,
        &[
            Line { length_m: 100.0 },
            Clothoid { length_m: 100.0, curvature_start_per_m: 0.9e-3, curvature_end_per_m: 1.1e-3 },
        ],
    );
    let c = compare(&d, &o);
    assert_eq!(c.pairs.len(), 2);
    assert!(!c.pairs[1].kind_agrees && c.pairs[1].radius_diff_m.is_none());
    assert_eq!(c.kind_agreement, Some(0.5));
}

#[test]
fn shorter_other_alignment_counts_samples_beyond_the_design() {
    let d = design();
    let start = d.pose_at(-50.0);
    let o = chain("longer", start, 0.0, &[Line { length_m: 100.0 }]);
    let c = compare(&d, &o);
    assert!(c.lateral.outside >= 49 && c.lateral.outside <= 51, "{:?}", c.lateral);
    assert!(c.lateral.max_abs_m < 1e-9);
    let json = serde_json::to_string(&c).unwrap();
    let back: Comparison = serde_json::from_str(&json).unwrap();
    assert_eq!(back.pairs, c.pairs);
}

/// A loop that crosses its own first tangent at a shallow angle: near the crossing,
/// the coarse sample nearest to a point of one branch lies on the other, and the
/// foot must still be found on the branch the point belongs to.
#[test]
fn self_crossing_alignment_against_itself_agrees_exactly() {
    let turn = 2.0 * std::f64::consts::PI - 0.2;
    let specs = [
        Line { length_m: 600.0 },
        Arc { length_m: 100.0 * turn, curvature_per_m: 1.0 / 100.0 },
        Line { length_m: 600.0 },
    ];
    let d = chain("loop", Pose::new(0.0, 0.0, 0.0), 0.0, &specs);
    // The loop's last line crosses its first one.
    let (a, b) = (d.elements[0].start, d.elements[2].end());
    let crossing = (a.easting_m - b.easting_m).hypot(a.northing_m - b.northing_m);
    assert!(crossing > 50.0, "the lines end apart: {crossing}");
    let c = compare_with_spacing(&d, &d, 0.25);
    assert!(c.lateral.max_abs_m < 1e-6, "{:?}", c.lateral);
}
