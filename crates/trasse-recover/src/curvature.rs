//! Curvature κ(s) and heading θ(s) of a plane curve given as splines `E(s)`, `N(s)`.
//!
//! Thesis eq. 4.61, `κ = (x′y″ − y′x″)/(x′² + y′²)^{3/2}`, taken with `x = E`, `y = N`:
//! in that right-handed frame it is positive for a counter-clockwise (left) turn, which
//! is trasse's convention. The heading is the azimuth `θ = atan2(E′, N′)`, unwrapped
//! along the series so that the heading diagram is continuous; `dθ/ds = −κ`.

use crate::spline::{Spline, SplinePoint};

/// Curvature (1/m, positive left) from first and second derivatives of `E(s)`, `N(s)`.
pub fn curvature(e: SplinePoint, n: SplinePoint) -> f64 {
    let speed2 = e.d1 * e.d1 + n.d1 * n.d1;
    (e.d1 * n.d2 - n.d1 * e.d2) / (speed2 * speed2.sqrt())
}

/// Observed curvature and heading at stations.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSeries {
    /// Station, m.
    pub station_m: Vec<f64>,
    /// Azimuth, rad, unwrapped (continuous, may leave `[0, 2π)`).
    pub heading_rad: Vec<f64>,
    /// Curvature, 1/m, positive left.
    pub curvature_per_m: Vec<f64>,
}

/// κ and θ at the knots of the two splines (which share their knots).
pub fn at_knots(e: &Spline, n: &Spline) -> CurveSeries {
    let (pe, pn) = (e.at_knots(), n.at_knots());
    let mut heading = Vec::with_capacity(pe.len());
    let mut prev: Option<f64> = None;
    for (a, b) in pe.iter().zip(&pn) {
        let mut th = a.d1.atan2(b.d1);
        if let Some(p) = prev {
            th = p + trasse_core::angle::wrap_pi(th - p);
        }
        heading.push(th);
        prev = Some(th);
    }
    CurveSeries {
        station_m: e.t.clone(),
        heading_rad: heading,
        curvature_per_m: pe.iter().zip(&pn).map(|(a, b)| curvature(*a, *b)).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::interpolate_not_a_knot;

    #[test]
    fn circle_left_and_right() {
        // Points every 5 m on R = 400 m: curvature ±1/400 to 1e-7, heading slope −κ.
        let r = 400.0;
        for sign in [1.0, -1.0] {
            let s: Vec<f64> = (0..=80).map(|i| i as f64 * 5.0).collect();
            // Start heading north at the origin; left turn: centre to the west.
            let e: Vec<f64> = s.iter().map(|&u| sign * (r * (u / r).cos() - r)).collect();
            let n: Vec<f64> = s.iter().map(|&u| r * (u / r).sin()).collect();
            let c = at_knots(&interpolate_not_a_knot(&s, &e), &interpolate_not_a_knot(&s, &n));
            for k in 5..75 {
                assert!((c.curvature_per_m[k] - sign / r).abs() < 1e-7, "{}", c.curvature_per_m[k]);
                assert!((c.heading_rad[k] + sign * s[k] / r).abs() < 1e-7);
            }
        }
    }
}
