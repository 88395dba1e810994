//! Polylines of the alignment for map formats (GeoPackage, GeoJSON, reports): chords
//! short enough that the sagitta — the largest distance between a chord and the curve —
//! stays below a bound.
//!
//! On a circle of radius `R` a chord spanning arc length `L` has the sagitta
//! `e = R·(1 − cos(L / 2R))`, so `L = 2R·acos(1 − e/R)`. A clothoid is bounded by the
//! circle of its largest `|κ|` on the interval (its chords bend less than that circle's).

use super::{Alignment, Element, ElementKind, Pose};

/// Longest arc length whose chord deviates at most `max_chord_error_m` from a curve of
/// curvature `|κ| ≤ k_max_per_m`, m (`inf` for a straight).
fn max_chord_span_m(k_max_per_m: f64, max_chord_error_m: f64) -> f64 {
    if k_max_per_m <= 0.0 {
        return f64::INFINITY;
    }
    let r = 1.0 / k_max_per_m;
    // Beyond e = R the chord would span more than a half circle; cap at a quarter turn.
    let cos_half = (1.0 - max_chord_error_m / r).max(std::f64::consts::FRAC_1_SQRT_2);
    2.0 * r * cos_half.acos()
}

impl Element {
    /// Poses from local distance `s_from_m` to `s_to_m` (both clamped to the element, at
    /// least the two ends) whose chords deviate at most `max_chord_error_m` from the element.
    pub fn densify(&self, s_from_m: f64, s_to_m: f64, max_chord_error_m: f64) -> Vec<Pose> {
        let a = s_from_m.clamp(0.0, self.length_m);
        let b = s_to_m.clamp(a, self.length_m);
        let span = b - a;
        let segments = if self.kind == ElementKind::Line || span == 0.0 {
            1
        } else {
            let k_max = self.curvature_at(a).abs().max(self.curvature_at(b).abs());
            let max_span = max_chord_span_m(k_max, max_chord_error_m.max(1e-6));
            ((span / max_span).ceil() as usize).max(1)
        };
        (0..=segments).map(|i| self.pose_at(a + span * i as f64 / segments as f64)).collect()
    }
}

impl Alignment {
    /// Poses along the alignment from station `sta_from_m` to `sta_to_m` (clamped to the
    /// alignment) with chord error at most `max_chord_error_m`; a point shared by two
    /// elements appears once (when the elements join within 1 mm).
    pub fn densify(&self, sta_from_m: f64, sta_to_m: f64, max_chord_error_m: f64) -> Vec<Pose> {
        let mut out: Vec<Pose> = Vec::new();
        let mut el_start = self.sta_start_m;
        for e in &self.elements {
            let el_end = el_start + e.length_m;
            if el_end > sta_from_m && el_start < sta_to_m || out.is_empty() && el_end >= sta_to_m {
                let part = e.densify(sta_from_m - el_start, sta_to_m - el_start, max_chord_error_m);
                let skip = usize::from(out.last().is_some_and(|l| l.distance_to(&part[0]) < 1e-3));
                out.extend(part.into_iter().skip(skip));
            }
            el_start = el_end;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use crate::alignment::{Alignment, ElementSpec, Pose};

    /// Largest distance between chord midpoints and the curve at the middle station.
    fn worst_sagitta(a: &Alignment, pts: &[Pose]) -> f64 {
        let mut sta = a.sta_start_m;
        let mut worst: f64 = 0.0;
        for w in pts.windows(2) {
            let chord = w[0].distance_to(&w[1]);
            // Stations of the chord ends are the running sums of chord lengths (≈ arc length).
            let mid = a.pose_at(sta + chord / 2.0);
            let (me, mn) =
                ((w[0].easting_m + w[1].easting_m) / 2.0, (w[0].northing_m + w[1].northing_m) / 2.0);
            worst = worst.max((mid.easting_m - me).hypot(mid.northing_m - mn));
            sta += chord;
        }
        worst
    }

    #[test]
    fn chord_error_bound_holds_and_is_not_wasteful() {
        let a = Alignment::from_chain(
            "t",
            Pose::new(1000.0, 2000.0, 0.3),
            0.0,
            &[
                ElementSpec::Line { length_m: 200.0 },
                ElementSpec::Clothoid {
                    length_m: 80.0,
                    curvature_start_per_m: 0.0,
                    curvature_end_per_m: 0.002,
                },
                ElementSpec::Arc { length_m: 300.0, curvature_per_m: 0.002 },
            ],
        )
        .unwrap();
        let pts = a.densify(a.sta_start_m, a.sta_end_m(), 0.01);
        let worst = worst_sagitta(&a, &pts);
        assert!(worst <= 0.01, "sagitta {worst}");
        // R 500, e 1 cm: L = 2R acos(1 − e/R) = 6.3246 m → 300 m arc needs 48 chords.
        let arc = a.elements[2].densify(0.0, 300.0, 0.01);
        assert_eq!(arc.len(), 49);
        assert!(worst > 0.005, "too dense: {worst}");
        // The line is two points, joints are not repeated.
        assert_eq!(a.elements[0].densify(0.0, 200.0, 0.01).len(), 2);
        let first = pts.first().unwrap();
        assert!(first.distance_to(&a.elements[0].start) < 1e-12);
        assert!(pts.last().unwrap().distance_to(&a.elements[2].end()) < 1e-9);
        assert!(pts.windows(2).all(|w| w[0].distance_to(&w[1]) > 1e-3));
        // A station range inside one element.
        let part = a.densify(250.0, 260.0, 0.01);
        assert!(part[0].distance_to(&a.pose_at(250.0)) < 1e-9);
        assert!(part.last().unwrap().distance_to(&a.pose_at(260.0)) < 1e-9);
    }
}
