//! The vertical profile as a sequence of elements — constant grades and symmetric
//! parabolic curves (thesis §2.2.3) — the way exporters tabulate it.

use super::profile::Profile;
use serde::{Deserialize, Serialize};

/// The kind of a vertical element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VerticalKind {
    /// A constant grade between two curves (or profile ends).
    Grade,
    /// A symmetric parabolic vertical curve centred on a PVI.
    Curve,
}

impl VerticalKind {
    /// Lower-case name (`grade`, `curve`) as used in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            VerticalKind::Grade => "grade",
            VerticalKind::Curve => "curve",
        }
    }
}

/// One vertical element with the values at both ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VerticalElement {
    /// Grade or curve.
    pub kind: VerticalKind,
    /// Station where it begins, m.
    pub sta_start_m: f64,
    /// Station where it ends, m.
    pub sta_end_m: f64,
    /// Grade (rise over run) at the start.
    pub grade_start: f64,
    /// Grade at the end (equal to the start for a grade).
    pub grade_end: f64,
    /// Profile elevation at the start, m.
    pub elevation_start_m: f64,
    /// Profile elevation at the end, m.
    pub elevation_end_m: f64,
    /// Index of the PVI: the curve's own PVI, or the PVI a grade leaves from.
    pub pvi: usize,
}

impl Profile {
    /// The profile as grades and curves in station order; a grade of zero length
    /// (two curves touching) is left out.
    pub fn elements(&self) -> Vec<VerticalElement> {
        let n = self.pvis.len();
        let mut out = Vec::with_capacity(2 * n);
        let element = |kind, a: f64, b: f64, pvi| {
            let (za, ga) = self.evaluate(a);
            let (zb, gb) = self.evaluate(b);
            let (ga, gb) = if kind == VerticalKind::Grade {
                let g = self.grade_after(pvi);
                (g, g)
            } else {
                (ga, gb)
            };
            VerticalElement {
                kind,
                sta_start_m: a,
                sta_end_m: b,
                grade_start: ga,
                grade_end: gb,
                elevation_start_m: za,
                elevation_end_m: zb,
                pvi,
            }
        };
        for i in 0..n - 1 {
            let p = &self.pvis[i];
            if p.curve_length_m > 0.0 {
                let half = p.curve_length_m / 2.0;
                out.push(element(VerticalKind::Curve, p.station_m - half, p.station_m + half, i));
            }
            let a = p.station_m + p.curve_length_m / 2.0;
            let b = self.pvis[i + 1].station_m - self.pvis[i + 1].curve_length_m / 2.0;
            if b - a > 1e-9 {
                out.push(element(VerticalKind::Grade, a, b, i));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alignment::Pvi;

    #[test]
    fn crest_profile_splits_into_grade_curve_grade() {
        // +2 % to −1 % with a 300 m curve at station 500 (the profile.rs closed form).
        let pvi = |s, z, l| Pvi { station_m: s, elevation_m: z, curve_length_m: l, sigma_elevation_m: None };
        let p = Profile::new(vec![pvi(0.0, 100.0, 0.0), pvi(500.0, 110.0, 300.0), pvi(1000.0, 105.0, 0.0)])
            .unwrap();
        let e = p.elements();
        assert_eq!(e.len(), 3);
        assert_eq!(
            (e[0].kind, e[1].kind, e[2].kind),
            (VerticalKind::Grade, VerticalKind::Curve, VerticalKind::Grade)
        );
        assert_eq!((e[0].sta_start_m, e[0].sta_end_m), (0.0, 350.0));
        assert_eq!((e[1].sta_start_m, e[1].sta_end_m, e[1].pvi), (350.0, 650.0, 1));
        assert!((e[1].grade_start - 0.02).abs() < 1e-12 && (e[1].grade_end + 0.01).abs() < 1e-12);
        assert!((e[0].elevation_end_m - 107.0).abs() < 1e-9 && (e[2].elevation_start_m - 108.5).abs() < 1e-9);
        assert!((e[2].elevation_end_m - 105.0).abs() < 1e-9 && e[2].grade_end == -0.01);
    }
}
