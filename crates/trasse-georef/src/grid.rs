//! Where ground measurements meet grid coordinates: the point scale factor (with the
//! height reduction) and the meridian convergence of the drive's CRS
//! ([`trasse_core::crs::Crs::grid_factors`]), cached along the drive because both vary
//! by less than 1e-7 and 1e-5 rad per kilometre.

use trasse_core::crs::{Crs, GridFactors};
use trasse_core::Result;

/// Re-evaluate the factors when the van has moved farther than this from the last
/// evaluation point, m. The scale factor of a UTM zone changes by < 2e-8 per 100 m
/// and the convergence by < 2e-6 rad, far below the odometry's noise.
const REFRESH_DISTANCE_M: f64 = 100.0;

/// Scale factor and convergence along the drive, in a CRS or in a local frame (1 and 0).
#[derive(Debug)]
pub struct GridModel<'a> {
    crs: Option<&'a Crs>,
    at: (f64, f64),
    factors: GridFactors,
}

impl<'a> GridModel<'a> {
    /// A model for `crs`; `None` is a local engineering frame (ground = grid).
    pub fn new(crs: Option<&'a Crs>) -> Self {
        GridModel {
            crs,
            at: (f64::NAN, f64::NAN),
            factors: GridFactors { scale_factor: 1.0, convergence_rad: 0.0 },
        }
    }

    /// The factors at grid point `(easting_m, northing_m)`.
    pub fn factors(&mut self, easting_m: f64, northing_m: f64) -> Result<GridFactors> {
        let Some(crs) = self.crs else { return Ok(self.factors) };
        let moved = (easting_m - self.at.0).hypot(northing_m - self.at.1);
        if moved.is_nan() || moved > REFRESH_DISTANCE_M {
            let (lat, lon) = crs.to_geographic(easting_m, northing_m)?;
            self.factors = crs.grid_factors(lat, lon)?;
            self.at = (easting_m, northing_m);
        }
        Ok(self.factors)
    }

    /// Whether this is a real CRS (not a local frame).
    pub fn has_crs(&self) -> bool {
        self.crs.is_some()
    }
}

/// Grid displacement `(dE, dN)` of a horizontal ground distance `ground_m` along the
/// true azimuth `true_azimuth_rad` at ellipsoidal height `height_m`:
/// grid length = ground × `k·R/(R+h)`, grid azimuth = true azimuth − γ.
pub fn ground_to_grid_step(
    f: &GridFactors,
    height_m: f64,
    ground_m: f64,
    true_azimuth_rad: f64,
) -> (f64, f64) {
    let h = if height_m.is_finite() { height_m } else { 0.0 };
    let len = ground_m * f.ground_to_grid(h);
    let (s, c) = (true_azimuth_rad - f.convergence_rad).sin_cos();
    (len * s, len * c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_step_applies_scale_and_convergence() {
        let crs = Crs::from_epsg(25832).unwrap();
        let (e, n) = crs.to_grid(48.78, 9.9).unwrap();
        let mut g = GridModel::new(Some(&crs));
        let f = g.factors(e, n).unwrap();
        assert!(f.convergence_rad > 0.005, "east of 9°E: γ > 0, got {}", f.convergence_rad);
        // A 1000 m step due true north at h = 0 ends at grid azimuth −γ.
        let (de, dn) = ground_to_grid_step(&f, 0.0, 1000.0, 0.0);
        assert!((de.hypot(dn) - 1000.0 * f.scale_factor).abs() < 1e-9);
        assert!((de.atan2(dn) + f.convergence_rad).abs() < 1e-12);
        // Cross-check with the projection: walk 1000 m north on the ellipsoid.
        let m = 6_378_137.0 * (1.0 - 6.694_379_990_141_3e-3)
            / (1.0 - 6.694_379_990_141_3e-3 * 48.78f64.to_radians().sin().powi(2)).powf(1.5);
        let (e2, n2) = crs.to_grid(48.78 + (1000.0 / m).to_degrees(), 9.9).unwrap();
        assert!(
            ((e2 - e) - de).abs() < 0.01 && ((n2 - n) - dn).abs() < 0.01,
            "{} {}",
            e2 - e - de,
            n2 - n - dn
        );
        let local = GridModel::new(None).factors(0.0, 0.0).unwrap();
        assert_eq!(local.scale_factor, 1.0);
    }
}
