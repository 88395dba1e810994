//! The vertical profile: grades between points of vertical intersection (PVI) and
//! symmetric parabolic vertical curves centred on them (thesis §2.2.3, eq. 2.31–2.37).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// A point of vertical intersection.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pvi {
    /// Station, m.
    pub station_m: f64,
    /// Elevation of the intersection of the grades, m.
    pub elevation_m: f64,
    /// Length of the symmetric parabolic curve centred here, m (0: a sharp grade break;
    /// always 0 at the first and last PVI).
    #[serde(default)]
    pub curve_length_m: f64,
    /// 1σ of the elevation, m, when recovered.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_elevation_m: Option<f64>,
}

/// A vertical profile: PVIs in station order, the first and last being the ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// The PVIs, at least two.
    pub pvis: Vec<Pvi>,
}

impl Profile {
    /// Checks station order and that curves do not overlap.
    pub fn new(pvis: Vec<Pvi>) -> Result<Self> {
        if pvis.len() < 2 {
            return Err(Error::invalid("vertical profile", "needs at least two PVIs"));
        }
        for (i, w) in pvis.windows(2).enumerate() {
            if w[1].station_m.partial_cmp(&w[0].station_m) != Some(std::cmp::Ordering::Greater) {
                return Err(Error::invalid(
                    "vertical profile",
                    format!("PVI {} is not after PVI {}", i + 2, i + 1),
                ));
            }
            if w[0].curve_length_m / 2.0 + w[1].curve_length_m / 2.0 > w[1].station_m - w[0].station_m + 1e-9
            {
                return Err(Error::invalid(
                    "vertical profile",
                    format!("vertical curves at PVI {} and {} overlap", i + 1, i + 2),
                ));
            }
        }
        if pvis
            .iter()
            .any(|p| !p.station_m.is_finite() || !p.elevation_m.is_finite() || p.curve_length_m < 0.0)
        {
            return Err(Error::invalid(
                "vertical profile",
                "non-finite station/elevation or negative curve length",
            ));
        }
        Ok(Profile { pvis })
    }

    /// Grade (rise over run, dimensionless) of the tangent leaving PVI `i`.
    pub fn grade_after(&self, i: usize) -> f64 {
        let (a, b) = (&self.pvis[i], &self.pvis[i + 1]);
        (b.elevation_m - a.elevation_m) / (b.station_m - a.station_m)
    }

    /// K value (curve length per percent of grade change, m/%) of the curve at PVI `i`.
    pub fn k_value(&self, i: usize) -> Option<f64> {
        if i == 0 || i + 1 >= self.pvis.len() || self.pvis[i].curve_length_m == 0.0 {
            return None;
        }
        let dg_percent = (self.grade_after(i) - self.grade_after(i - 1)) * 100.0;
        Some(self.pvis[i].curve_length_m / dg_percent.abs())
    }

    /// Elevation and grade at a station (the end grades extend beyond the ends).
    pub fn evaluate(&self, station_m: f64) -> (f64, f64) {
        let n = self.pvis.len();
        // The tangent segment the station is on, before applying any curve.
        let seg = self.pvis.windows(2).position(|w| station_m < w[1].station_m).unwrap_or(n - 2);
        for i in 1..n - 1 {
            let p = &self.pvis[i];
            let half = p.curve_length_m / 2.0;
            if half > 0.0 && (station_m - p.station_m).abs() < half {
                let (g1, g2) = (self.grade_after(i - 1), self.grade_after(i));
                let x = station_m - (p.station_m - half);
                let z_bvc = p.elevation_m - g1 * half;
                let r = (g2 - g1) / p.curve_length_m;
                return (z_bvc + g1 * x + 0.5 * r * x * x, g1 + r * x);
            }
        }
        let g = self.grade_after(seg);
        let a = &self.pvis[seg];
        (a.elevation_m + g * (station_m - a.station_m), g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pvi(station_m: f64, elevation_m: f64, curve_length_m: f64) -> Pvi {
        Pvi { station_m, elevation_m, curve_length_m, sigma_elevation_m: None }
    }

    #[test]
    fn crest_curve_closed_form() {
        // +2 % to −1 % with a 300 m curve at station 500, elevation 110.
        let p = Profile::new(vec![pvi(0.0, 100.0, 0.0), pvi(500.0, 110.0, 300.0), pvi(1000.0, 105.0, 0.0)])
            .unwrap();
        assert!((p.k_value(1).unwrap() - 100.0).abs() < 1e-9);
        let (z, g) = p.evaluate(350.0);
        assert!((z - 107.0).abs() < 1e-9 && (g - 0.02).abs() < 1e-12);
        // Midpoint of a symmetric curve: PVI elevation minus A·L/800 (A in %): 110 − 3·300/800.
        let (z, g) = p.evaluate(500.0);
        assert!((z - (110.0 - 3.0 * 300.0 / 800.0)).abs() < 1e-9, "z = {z}");
        assert!((g - 0.005).abs() < 1e-12);
        let (z, g) = p.evaluate(650.0);
        assert!((z - 108.5).abs() < 1e-9 && (g + 0.01).abs() < 1e-12);
    }

    #[test]
    fn rejects_overlapping_curves() {
        let r = Profile::new(vec![
            pvi(0.0, 0.0, 0.0),
            pvi(100.0, 1.0, 150.0),
            pvi(200.0, 0.0, 100.0),
            pvi(300.0, 0.0, 0.0),
        ]);
        assert!(r.is_err());
    }
}
