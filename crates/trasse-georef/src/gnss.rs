//! NMEA fixes as grid measurements with an error model per fix quality: a white part
//! scaled by HDOP and a slowly wandering (first-order Gauss–Markov) part, which is how
//! a single-frequency receiver's error behaves (multipath, ionosphere, orbits).

use serde::Serialize;
use trasse_core::crs::Crs;
use trasse_core::stream::{FixQuality, GnssFix};
use trasse_core::{HeightDatum, Result, Trajectory, TrajectoryEpoch, TrajectorySource};

/// Error model of one fix quality. σ are per horizontal axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GnssErrorModel {
    /// White error per unit HDOP, m.
    pub white_sigma_m_per_hdop: f64,
    /// σ of the time-correlated error, m.
    pub correlated_sigma_m: f64,
    /// Correlation time of that error, s.
    pub correlation_time_s: f64,
    /// σ of the vertical error (white and correlated together), m.
    pub vertical_sigma_m: f64,
}

/// GNSS error models and the rules for using fixes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GnssTuning {
    /// Autonomous fixes (GGA quality 1). Typical single-frequency multi-GNSS receiver
    /// data sheet: CEP ≈ 1.5 m, i.e. ≈ 1 m per axis, nearly all of it slowly varying
    /// (ionosphere, orbits, multipath; τ ≈ 100 s), a few decimetres of white noise.
    pub autonomous: GnssErrorModel,
    /// Differential / SBAS fixes (quality 2).
    pub differential: GnssErrorModel,
    /// RTK float (quality 5).
    pub rtk_float: GnssErrorModel,
    /// RTK fixed (quality 4).
    pub rtk_fixed: GnssErrorModel,
    /// HDOP assumed when a fix has none.
    pub default_hdop: f64,
    /// Fixes with a larger HDOP are not used.
    pub max_hdop: f64,
    /// Innovation gate on the normalised innovation squared (χ², 2 degrees of freedom;
    /// 13.8 is the 99.9 % quantile).
    pub gate_nis: f64,
    /// After this many rejected fixes in a row the next one is accepted with its σ
    /// inflated to the gate, so that a filter that went wrong can come back.
    pub max_consecutive_rejects: usize,
    /// Estimate the GNSS error process (white σ, Gauss–Markov σ and τ) of the commonest
    /// fix quality from the drive itself and use it instead of that quality's model,
    /// and screen the fixes that stand out from their neighbours (multipath); see
    /// [`crate::fusion::GnssEstimate`]. Qualities without a correlated error (RTK
    /// fixed) keep their model.
    pub estimate_from_drive: bool,
}

impl Default for GnssTuning {
    fn default() -> Self {
        let m = |w, c, tau, v| GnssErrorModel {
            white_sigma_m_per_hdop: w,
            correlated_sigma_m: c,
            correlation_time_s: tau,
            vertical_sigma_m: v,
        };
        GnssTuning {
            autonomous: m(0.2, 1.0, 100.0, 3.0),
            differential: m(0.1, 0.5, 100.0, 1.5),
            rtk_float: m(0.1, 0.2, 30.0, 0.5),
            rtk_fixed: m(0.02, 0.0, 30.0, 0.05),
            default_hdop: 2.0,
            max_hdop: 10.0,
            gate_nis: 13.8,
            max_consecutive_rejects: 10,
            estimate_from_drive: true,
        }
    }
}

impl GnssTuning {
    /// The model of a fix quality; `None` for qualities that carry no measurement
    /// (no fix, the receiver's own dead reckoning, unknown codes).
    pub fn model(&self, q: FixQuality) -> Option<&GnssErrorModel> {
        match q {
            FixQuality::Autonomous => Some(&self.autonomous),
            FixQuality::Differential => Some(&self.differential),
            FixQuality::RtkFloat => Some(&self.rtk_float),
            FixQuality::RtkFixed => Some(&self.rtk_fixed),
            FixQuality::NoFix | FixQuality::Estimated | FixQuality::Other(_) => None,
        }
    }
}

/// One usable fix in grid coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GnssMeasurement {
    /// GPS s.
    pub time_s: f64,
    /// Grid easting, m.
    pub easting_m: f64,
    /// Grid northing, m.
    pub northing_m: f64,
    /// Ellipsoidal height, m (`NaN` if unknown).
    pub height_m: f64,
    /// σ of the white error per axis, m.
    pub white_sigma_m: f64,
    /// The error model of the fix's quality.
    pub model: GnssErrorModel,
    /// Fix quality.
    pub quality: FixQuality,
    /// Speed over ground, m/s (`NaN` when absent).
    pub speed_mps: f64,
    /// Course over ground, rad, true (`NaN` when absent).
    pub course_rad: f64,
}

/// Counts of fixes that were not turned into measurements.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct GnssSkipped {
    /// Quality 0, 6 or unknown.
    pub no_position: usize,
    /// HDOP above the limit.
    pub high_hdop: usize,
    /// Times not increasing (duplicates).
    pub out_of_order: usize,
}

/// Converts fixes to grid measurements in `crs`.
pub fn gnss_measurements(
    fixes: &[GnssFix],
    crs: Option<&Crs>,
    tuning: &GnssTuning,
) -> Result<(Vec<GnssMeasurement>, GnssSkipped)> {
    let mut out: Vec<GnssMeasurement> = Vec::with_capacity(fixes.len());
    let mut skipped = GnssSkipped::default();
    for f in fixes {
        let Some(model) = tuning.model(f.quality) else {
            skipped.no_position += 1;
            continue;
        };
        if !(f.lat_deg.is_finite() && f.lon_deg.is_finite() && f.time_s.is_finite()) {
            skipped.no_position += 1;
            continue;
        }
        let hdop = if f.hdop.is_finite() && f.hdop > 0.0 { f.hdop } else { tuning.default_hdop };
        if hdop > tuning.max_hdop {
            skipped.high_hdop += 1;
            continue;
        }
        if out.last().is_some_and(|l| f.time_s <= l.time_s) {
            skipped.out_of_order += 1;
            continue;
        }
        let (e, n) = match crs {
            Some(c) => c.to_grid(f.lat_deg, f.lon_deg)?,
            None => (f.lon_deg, f.lat_deg),
        };
        out.push(GnssMeasurement {
            time_s: f.time_s,
            easting_m: e,
            northing_m: n,
            height_m: f.height_m,
            white_sigma_m: model.white_sigma_m_per_hdop * hdop,
            model: *model,
            quality: f.quality,
            speed_mps: f.speed_mps,
            course_rad: f.course_deg.to_radians(),
        });
    }
    Ok((out, skipped))
}

/// The fixes alone as a trajectory: heading from the course over ground (true → grid
/// through the convergence), σ = the quality's total σ per axis.
pub fn gnss_trajectory(meas: &[GnssMeasurement], crs: &Crs, gps_week: Option<u16>) -> Result<Trajectory> {
    let mut epochs = Vec::with_capacity(meas.len());
    for m in meas {
        let (lat, lon) = crs.to_geographic(m.easting_m, m.northing_m)?;
        let gamma = crs.grid_factors(lat, lon)?.convergence_rad;
        let sigma = m.white_sigma_m.hypot(m.model.correlated_sigma_m);
        epochs.push(TrajectoryEpoch {
            time_s: m.time_s,
            easting_m: m.easting_m,
            northing_m: m.northing_m,
            height_m: m.height_m,
            heading_rad: if m.course_rad.is_finite() {
                trasse_core::angle::normalize_azimuth(m.course_rad - gamma)
            } else {
                f64::NAN
            },
            speed_mps: m.speed_mps,
            sigma_e_m: sigma,
            sigma_n_m: sigma,
            source: TrajectorySource::Gnss,
        });
    }
    Ok(Trajectory { crs: Some(crs.name()), gps_week, height_datum: HeightDatum::Ellipsoidal, epochs })
}
