//! The EGM96 geoid, for the heights of drives whose GNSS receiver reports no geoid
//! separation (comma2k19's u-blox, an SBET-only drive).
//!
//! N comes from the `egm96` crate: NGA's F477 program (Rapp 1996; Lemoine et al. 1998,
//! NASA/TP-1998-206861), the EGM96 potential coefficients and the height-anomaly-to-
//! undulation correction term to degree and order 360, evaluated as spherical
//! harmonics — no grid, no file, no network. It agrees with NGA's 15′ grid
//! (`WW15MGH.GRD`) to centimetres (the tests check NGA's six published points). A
//! receiver's own geoid model (often a coarse EGM96 grid, sometimes EGM2008) can differ
//! from it by decimetres, which is why the datum is named `orthometric_egm96`.
//!
//! One evaluation costs 1.25 ms (measured: 200 calls near San Jose in `cargo test`,
//! dependencies at opt-level 2, on the 2-core development machine), so
//! [`undulation_along`] evaluates N every [`SAMPLE_SPACING_M`] along the trajectory and
//! interpolates linearly by distance between those points.

use trasse_core::crs::Crs;
use trasse_core::{Result, Trajectory};

/// Distance along the trajectory between two evaluations of EGM96, m. N changes by
/// centimetres per kilometre; linear interpolation over this spacing departed from
/// evaluating every epoch by 6 µm at most on the 1 km comma2k19 segment and 4 µm on a
/// 20 km line near Stuttgart (measured by the tests in tests/heights.rs).
pub const SAMPLE_SPACING_M: f64 = 250.0;

/// EGM96 geoid undulation N (geoid above the WGS 84 ellipsoid) at a WGS 84 point, m:
/// orthometric height = ellipsoidal height − N.
pub fn egm96_undulation_m(lat_deg: f64, lon_deg: f64) -> f64 {
    egm96::egm96_compute_altitude_offset(lat_deg, lon_deg)
}

/// EGM96 N at every epoch of `t` (positions in `crs`), m: evaluated at the first epoch
/// with a finite position and then each time the horizontal distance travelled since
/// the last evaluation reaches [`SAMPLE_SPACING_M`], plus at the last such epoch;
/// linear in distance travelled between them and held beyond. Epochs without a finite
/// position take N at the distance reached so far. Empty when no epoch has a position.
pub fn undulation_along(t: &Trajectory, crs: &Crs) -> Result<Vec<f64>> {
    // Distance travelled at each epoch (non-finite positions do not advance it).
    let mut along = Vec::with_capacity(t.epochs.len());
    let (mut s, mut last) = (0.0, None::<(f64, f64)>);
    for e in &t.epochs {
        if e.easting_m.is_finite() && e.northing_m.is_finite() {
            if let Some((x, y)) = last {
                s += (e.easting_m - x).hypot(e.northing_m - y);
            }
            last = Some((e.easting_m, e.northing_m));
        }
        along.push(s);
    }
    let finite: Vec<usize> = (0..t.epochs.len())
        .filter(|&k| t.epochs[k].easting_m.is_finite() && t.epochs[k].northing_m.is_finite())
        .collect();
    let (Some(&first), Some(&end)) = (finite.first(), finite.last()) else {
        return Ok(Vec::new());
    };
    let mut samples = vec![first];
    for &k in &finite {
        if along[k] - along[*samples.last().unwrap_or(&first)] >= SAMPLE_SPACING_M {
            samples.push(k);
        }
    }
    if *samples.last().unwrap_or(&first) != end {
        samples.push(end);
    }
    let mut at = Vec::with_capacity(samples.len());
    let mut n = Vec::with_capacity(samples.len());
    for &k in &samples {
        let e = &t.epochs[k];
        let (lat_deg, lon_deg) = crs.to_geographic(e.easting_m, e.northing_m)?;
        at.push(along[k]);
        n.push(egm96_undulation_m(lat_deg, lon_deg));
    }
    let mut j = 0;
    Ok(along
        .iter()
        .map(|&s| {
            while j + 1 < at.len() && at[j + 1] <= s {
                j += 1;
            }
            if s <= at[0] || j + 1 == at.len() {
                n[j]
            } else {
                n[j] + (n[j + 1] - n[j]) * (s - at[j]) / (at[j + 1] - at[j])
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NGA's EGM96 README (earth-info.nga.mil, files WW15MGH.GRD / INPUT.DAT /
    /// OUTINTPT.DAT): N interpolated from the 15′ grid at its six test points. The
    /// spherical-harmonic evaluation and the grid agree to a few centimetres.
    #[test]
    fn nga_published_points() {
        let points = [
            (38.628155, 269.779155, -31.628),
            (-14.621217, 305.021114, -2.969),
            (46.874319, 102.448729, -43.575),
            (-23.617446, 133.874712, 15.871),
            (38.625473, 359.999500, 50.066),
            (-0.466744, 0.002300, 17.329),
        ];
        for (lat, lon, want) in points {
            let got = egm96_undulation_m(lat, lon);
            assert!((got - want).abs() < 0.05, "N at {lat} {lon}: {got} m, NGA's grid {want} m");
        }
        // The longitude convention does not matter: 269.78° E = −90.22°.
        let a = egm96_undulation_m(38.628155, 269.779155);
        let b = egm96_undulation_m(38.628155, 269.779155 - 360.0);
        assert!((a - b).abs() < 1e-9);
    }
}
