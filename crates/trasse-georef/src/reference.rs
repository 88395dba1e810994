//! The reference trajectory (SBET, or a good GNSS trajectory) on the common epochs:
//! distance and heading increments for the wheel calibration, and the reference as a
//! [`Trajectory`] in the drive CRS.

use crate::resample::{check_increasing, resample};
use trasse_core::crs::Crs;
use trasse_core::stream::{FixQuality, GnssFix, ReferenceEpoch};
use trasse_core::{Error, HeightDatum, Result, Trajectory, TrajectoryEpoch, TrajectorySource};

const WGS84_A: f64 = 6_378_137.0;
const WGS84_E2: f64 = 6.694_379_990_141_3e-3;

/// Meridian and prime-vertical radii of curvature at latitude `lat_rad`, m.
pub fn radii_of_curvature(lat_rad: f64) -> (f64, f64) {
    let w2 = 1.0 - WGS84_E2 * lat_rad.sin().powi(2);
    (WGS84_A * (1.0 - WGS84_E2) / w2.powf(1.5), WGS84_A / w2.sqrt())
}

/// Unwraps a heading series (rad) so that consecutive values differ by less than π.
pub fn unwrap_angles(angles: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(angles.len());
    let mut offset = 0.0;
    for (i, &a) in angles.iter().enumerate() {
        if i > 0 {
            let prev = angles[i - 1];
            let d = a - prev;
            if d > std::f64::consts::PI {
                offset -= std::f64::consts::TAU;
            } else if d < -std::f64::consts::PI {
                offset += std::f64::consts::TAU;
            }
        }
        out.push(a + offset);
    }
    out
}

/// Reference motion over each interval between common epochs.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceIncrements {
    /// Distance travelled along the ground (3-D, along the slope), m; `NaN` where the
    /// reference does not cover the interval.
    pub distance_m: Vec<f64>,
    /// Heading (azimuth) change, rad, positive clockwise.
    pub heading_change_rad: Vec<f64>,
    /// Mean speed, m/s.
    pub speed_mps: Vec<f64>,
}

/// Samples the reference at `epochs_s` (eq. 6.2 on latitude, longitude, height and the
/// unwrapped heading) and differences consecutive samples. Distances use the local
/// radii of curvature at the ellipsoidal height, so they are ground distances.
pub fn reference_increments(reference: &[ReferenceEpoch], epochs_s: &[f64]) -> Result<ReferenceIncrements> {
    if reference.len() < 2 {
        return Err(Error::invalid("reference trajectory", "needs at least 2 epochs"));
    }
    let t: Vec<f64> = reference.iter().map(|r| r.time_s).collect();
    check_increasing("reference", &t)?;
    let lat = resample(&t, &reference.iter().map(|r| r.lat_rad).collect::<Vec<_>>(), epochs_s);
    let lon = resample(&t, &reference.iter().map(|r| r.lon_rad).collect::<Vec<_>>(), epochs_s);
    let alt = resample(&t, &reference.iter().map(|r| r.alt_m).collect::<Vec<_>>(), epochs_s);
    let hdg =
        resample(&t, &unwrap_angles(&reference.iter().map(|r| r.heading_rad).collect::<Vec<_>>()), epochs_s);
    let n = epochs_s.len().saturating_sub(1);
    let mut out = ReferenceIncrements {
        distance_m: Vec::with_capacity(n),
        heading_change_rad: Vec::with_capacity(n),
        speed_mps: Vec::with_capacity(n),
    };
    for i in 0..n {
        let phi = 0.5 * (lat[i] + lat[i + 1]);
        let h = 0.5 * (alt[i] + alt[i + 1]);
        let (m, nr) = radii_of_curvature(phi);
        let dn = (m + h) * (lat[i + 1] - lat[i]);
        let de = (nr + h) * phi.cos() * (lon[i + 1] - lon[i]);
        let du = alt[i + 1] - alt[i];
        let d = (dn * dn + de * de + du * du).sqrt();
        out.distance_m.push(d);
        out.heading_change_rad.push(hdg[i + 1] - hdg[i]);
        out.speed_mps.push(d / (epochs_s[i + 1] - epochs_s[i]));
    }
    Ok(out)
}

/// GNSS fixes good enough to serve as a calibration reference (RTK fixed or float),
/// as reference epochs with the course over ground as heading. `None` when fewer than
/// 10 such fixes exist.
pub fn gnss_as_reference(gnss: &[GnssFix]) -> Option<Vec<ReferenceEpoch>> {
    let good: Vec<ReferenceEpoch> = gnss
        .iter()
        .filter(|f| {
            matches!(f.quality, FixQuality::RtkFixed | FixQuality::RtkFloat)
                && f.lat_deg.is_finite()
                && f.lon_deg.is_finite()
                && f.course_deg.is_finite()
        })
        .map(|f| ReferenceEpoch {
            time_s: f.time_s,
            lat_rad: f.lat_deg.to_radians(),
            lon_rad: f.lon_deg.to_radians(),
            alt_m: if f.height_m.is_finite() { f.height_m } else { 0.0 },
            vel_mps: [0.0; 3],
            roll_rad: 0.0,
            pitch_rad: 0.0,
            heading_rad: f.course_deg.to_radians(),
            wander_rad: 0.0,
            accel_mps2: [0.0; 3],
            rate_rad_s: [0.0; 3],
        })
        .collect();
    (good.len() >= 10).then_some(good)
}

/// The reference (SBET) as a trajectory in `crs`: grid positions, grid heading (true
/// heading − convergence), horizontal speed from the wander-frame velocity; σ unknown.
pub fn reference_trajectory(
    reference: &[ReferenceEpoch],
    crs: &Crs,
    gps_week: Option<u16>,
) -> Result<Trajectory> {
    let mut epochs = Vec::with_capacity(reference.len());
    let mut factors: Option<(f64, f64, trasse_core::crs::GridFactors)> = None;
    for r in reference {
        let (lat, lon) = (r.lat_rad.to_degrees(), r.lon_rad.to_degrees());
        let (e, n) = crs.to_grid(lat, lon)?;
        let f = match factors {
            Some((pe, pn, f)) if (e - pe).hypot(n - pn) < 100.0 => f,
            _ => {
                let f = crs.grid_factors(lat, lon)?;
                factors = Some((e, n, f));
                f
            }
        };
        // Wander frame → north/east: rotate by the wander angle.
        let (sw, cw) = r.wander_rad.sin_cos();
        let vn = r.vel_mps[0] * cw - r.vel_mps[1] * sw;
        let ve = r.vel_mps[0] * sw + r.vel_mps[1] * cw;
        epochs.push(TrajectoryEpoch {
            time_s: r.time_s,
            easting_m: e,
            northing_m: n,
            height_m: r.alt_m,
            heading_rad: trasse_core::angle::normalize_azimuth(r.heading_rad - f.convergence_rad),
            speed_mps: vn.hypot(ve),
            sigma_e_m: f64::NAN,
            sigma_n_m: f64::NAN,
            source: TrajectorySource::Reference,
        });
    }
    Ok(Trajectory { crs: Some(crs.name()), gps_week, height_datum: HeightDatum::Ellipsoidal, epochs })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn epoch(t: f64, lat: f64, lon: f64, hdg: f64) -> ReferenceEpoch {
        ReferenceEpoch {
            time_s: t,
            lat_rad: lat,
            lon_rad: lon,
            alt_m: 300.0,
            vel_mps: [0.0; 3],
            roll_rad: 0.0,
            pitch_rad: 0.0,
            heading_rad: hdg,
            wander_rad: 0.0,
            accel_mps2: [0.0; 3],
            rate_rad_s: [0.0; 3],
        }
    }

    #[test]
    fn straight_north_at_constant_speed() {
        let (m, _) = radii_of_curvature(0.85);
        let v = 10.0;
        let refs: Vec<_> =
            (0..101).map(|i| epoch(i as f64, 0.85 + v * i as f64 / (m + 300.0), 0.16, 0.0)).collect();
        let epochs: Vec<f64> = (0..500).map(|i| 0.05 + i as f64 * 0.1).collect();
        let inc = reference_increments(&refs, &epochs).unwrap();
        assert!(inc.distance_m.iter().all(|d| (d - 1.0).abs() < 1e-6), "{:?}", &inc.distance_m[..3]);
        assert!(inc.heading_change_rad.iter().all(|d| d.abs() < 1e-15));
    }

    #[test]
    fn unwrap_removes_jumps() {
        let u = unwrap_angles(&[6.2, 0.05, 0.1, 6.25]);
        assert!((u[1] - (0.05 + std::f64::consts::TAU)).abs() < 1e-12);
        assert!((u[3] - 6.25).abs() < 1e-12);
    }
}
