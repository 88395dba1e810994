//! A georeferenced trajectory: positions in the grid frame with heading, speed and
//! per-epoch σ, the hand-over between georeferencing and geometry recovery.

use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Where a trajectory's positions came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrajectorySource {
    /// Dead reckoning from wheels and gyro.
    Dr,
    /// GNSS fixes alone.
    Gnss,
    /// Dead reckoning fused with GNSS (filter + smoother).
    Fused,
    /// The reference system (SBET).
    Reference,
    /// Simulated truth or a simulated error scenario.
    Simulated,
    /// Positions given by the user (trajectory CSV).
    External,
}

impl TrajectorySource {
    /// Lower-case name as written in CSV and GeoPackage attributes.
    pub fn as_str(self) -> &'static str {
        match self {
            TrajectorySource::Dr => "dr",
            TrajectorySource::Gnss => "gnss",
            TrajectorySource::Fused => "fused",
            TrajectorySource::Reference => "reference",
            TrajectorySource::Simulated => "simulated",
            TrajectorySource::External => "external",
        }
    }
    /// Parses [`as_str`](Self::as_str) names.
    pub fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "dr" => TrajectorySource::Dr,
            "gnss" => TrajectorySource::Gnss,
            "fused" => TrajectorySource::Fused,
            "reference" => TrajectorySource::Reference,
            "simulated" => TrajectorySource::Simulated,
            "external" => TrajectorySource::External,
            _ => return None,
        })
    }
}

/// The surface heights are measured from (the convention of every `height_m` of a
/// [`Trajectory`] and of the vertical profile recovered from it).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeightDatum {
    /// Above the WGS 84 ellipsoid (GNSS and SBET heights as measured).
    Ellipsoidal,
    /// Orthometric: above the geoid, as the GNSS receiver's geoid model gives it (GGA
    /// altitude above mean sea level = ellipsoidal height − geoid separation N).
    Orthometric,
    /// Orthometric above the EGM96 geoid (ellipsoidal height − EGM96's N), for drives
    /// whose GNSS reports no geoid separation. EGM96 and a receiver's own geoid model
    /// can differ by decimetres, so outputs name which geoid.
    OrthometricEgm96,
    /// Not stated by the source (e.g. a trajectory CSV with a plain `height` column).
    #[default]
    Unknown,
}

impl HeightDatum {
    /// `ellipsoidal`, `orthometric`, `orthometric_egm96` or `unknown`.
    pub fn as_str(self) -> &'static str {
        match self {
            HeightDatum::Ellipsoidal => "ellipsoidal",
            HeightDatum::Orthometric => "orthometric",
            HeightDatum::OrthometricEgm96 => "orthometric_egm96",
            HeightDatum::Unknown => "unknown",
        }
    }
    /// Parses [`as_str`](Self::as_str) names.
    pub fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "ellipsoidal" => HeightDatum::Ellipsoidal,
            "orthometric" => HeightDatum::Orthometric,
            "orthometric_egm96" => HeightDatum::OrthometricEgm96,
            "unknown" => HeightDatum::Unknown,
            _ => return None,
        })
    }
    /// One phrase for outputs: what the heights are above.
    pub fn describe(self) -> &'static str {
        match self {
            HeightDatum::Ellipsoidal => "ellipsoidal heights above the WGS 84 ellipsoid",
            HeightDatum::Orthometric => {
                "orthometric heights above the geoid of the GNSS receiver (GGA altitude above mean sea level)"
            }
            HeightDatum::OrthometricEgm96 => {
                "orthometric heights above the EGM96 geoid (WGS 84 ellipsoidal height minus EGM96's geoid undulation N)"
            }
            HeightDatum::Unknown => "heights as the input gave them (datum not stated)",
        }
    }
    /// Whether heights in this datum are above a geoid (the receiver's or EGM96).
    pub fn is_orthometric(self) -> bool {
        matches!(self, HeightDatum::Orthometric | HeightDatum::OrthometricEgm96)
    }
    /// The trajectory-CSV column name of heights in this datum.
    pub fn csv_column(self) -> &'static str {
        match self {
            HeightDatum::Ellipsoidal => "height_ellipsoidal",
            HeightDatum::Orthometric => "height_orthometric",
            HeightDatum::OrthometricEgm96 => "height_orthometric_egm96",
            HeightDatum::Unknown => "height",
        }
    }
}

/// One epoch of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryEpoch {
    /// GPS seconds of week (`NaN` when the series has no time).
    #[serde(with = "crate::serde_nan")]
    pub time_s: f64,
    /// Grid easting, m.
    pub easting_m: f64,
    /// Grid northing, m.
    pub northing_m: f64,
    /// Height, m (`NaN` when unknown).
    #[serde(with = "crate::serde_nan")]
    pub height_m: f64,
    /// Grid azimuth clockwise from grid north, rad (`NaN` when unknown).
    #[serde(with = "crate::serde_nan")]
    pub heading_rad: f64,
    /// Speed over ground, m/s (`NaN` when unknown).
    #[serde(with = "crate::serde_nan")]
    pub speed_mps: f64,
    /// 1σ of the easting, m (`NaN` when unknown).
    #[serde(with = "crate::serde_nan")]
    pub sigma_e_m: f64,
    /// 1σ of the northing, m (`NaN` when unknown).
    #[serde(with = "crate::serde_nan")]
    pub sigma_n_m: f64,
    /// Where this epoch's position came from.
    pub source: TrajectorySource,
}

/// A position time series in one CRS.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// CRS of easting/northing, e.g. `EPSG:25832`; `None` for a local frame.
    pub crs: Option<String>,
    /// GPS week of the times, when known.
    pub gps_week: Option<u16>,
    /// What the epochs' `height_m` are above.
    #[serde(default)]
    pub height_datum: HeightDatum,
    /// The epochs in time order.
    pub epochs: Vec<TrajectoryEpoch>,
}

/// Fastest a road vehicle drives, m/s (360 km/h): a faster step between two epochs, or
/// a faster wheel, is a fault of the source (a counter, a fix, a time stamp), not motion.
pub const MAX_ROAD_SPEED_MPS: f64 = 100.0;

/// A step between consecutive epochs faster than [`MAX_ROAD_SPEED_MPS`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpossibleStep {
    /// Index of the later epoch.
    pub index: usize,
    /// Horizontal distance of the step, m.
    pub distance_m: f64,
    /// Time of the step, s.
    pub dt_s: f64,
}

/// Header of the trajectory CSV that trasse writes (`trasse georef`, simulator scenarios)
/// for heights of an unknown datum; [`Trajectory::csv_header`] names the datum.
pub const CSV_HEADER: &str = "time,easting,northing,height,heading_deg,speed_mps,sigma_e_m,sigma_n_m,source";

impl Trajectory {
    /// The steps between consecutive timed epochs that cover more ground than
    /// [`MAX_ROAD_SPEED_MPS`] allows, with 1 m of slack for time-stamp jitter. Epochs
    /// without a time or a position are passed over.
    pub fn impossible_steps(&self) -> Vec<ImpossibleStep> {
        let ok =
            |e: &TrajectoryEpoch| e.time_s.is_finite() && e.easting_m.is_finite() && e.northing_m.is_finite();
        let mut out = Vec::new();
        let mut last: Option<&TrajectoryEpoch> = None;
        for (index, e) in self.epochs.iter().enumerate() {
            if !ok(e) {
                continue;
            }
            if let Some(p) = last {
                let dt_s = e.time_s - p.time_s;
                let distance_m = (e.easting_m - p.easting_m).hypot(e.northing_m - p.northing_m);
                if distance_m > MAX_ROAD_SPEED_MPS * dt_s.max(0.0) + 1.0 {
                    out.push(ImpossibleStep { index, distance_m, dt_s });
                }
            }
            last = Some(e);
        }
        out
    }

    /// [`CSV_HEADER`] with the height column named after the datum
    /// ([`HeightDatum::csv_column`]).
    pub fn csv_header(&self) -> String {
        CSV_HEADER.replacen(",height,", &format!(",{},", self.height_datum.csv_column()), 1)
    }

    /// The trajectory as CSV with [`Trajectory::csv_header`]: microseconds for times (a 100 Hz CAN
    /// drive has epochs 9 ms apart, which milliseconds rounded onto one time), 0.1 mm
    /// for positions, heading in degrees clockwise from grid north; unknown values are
    /// empty fields.
    pub fn to_csv(&self) -> String {
        let mut out = String::with_capacity(self.epochs.len() * 90 + 100);
        out.push_str(&self.csv_header());
        out.push('\n');
        for e in &self.epochs {
            push_num(&mut out, e.time_s, 6);
            out.push(',');
            push_num(&mut out, e.easting_m, 4);
            out.push(',');
            push_num(&mut out, e.northing_m, 4);
            out.push(',');
            push_num(&mut out, e.height_m, 4);
            out.push(',');
            push_num(&mut out, e.heading_rad.to_degrees(), 6);
            out.push(',');
            push_num(&mut out, e.speed_mps, 3);
            out.push(',');
            push_num(&mut out, e.sigma_e_m, 4);
            out.push(',');
            push_num(&mut out, e.sigma_n_m, 4);
            out.push(',');
            out.push_str(e.source.as_str());
            out.push('\n');
        }
        out
    }
}

fn push_num(out: &mut String, v: f64, decimals: usize) {
    if v.is_finite() {
        let _ = write!(out, "{v:.decimals$}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_header_and_empty_unknowns() {
        let t = Trajectory {
            crs: Some("EPSG:25832".into()),
            gps_week: None,
            height_datum: HeightDatum::Unknown,
            epochs: vec![TrajectoryEpoch {
                time_s: 1.0,
                easting_m: 500000.125,
                northing_m: 5400000.0,
                height_m: f64::NAN,
                heading_rad: std::f64::consts::FRAC_PI_2,
                speed_mps: 10.0,
                sigma_e_m: f64::NAN,
                sigma_n_m: f64::NAN,
                source: TrajectorySource::Simulated,
            }],
        };
        let csv = t.to_csv();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(CSV_HEADER));
        assert_eq!(lines.next(), Some("1.000000,500000.1250,5400000.0000,,90.000000,10.000,,,simulated"));
    }

    #[test]
    fn steps_faster_than_a_vehicle_are_found() {
        let at = |time_s: f64, easting_m: f64| TrajectoryEpoch {
            time_s,
            easting_m,
            northing_m: 0.0,
            height_m: f64::NAN,
            heading_rad: f64::NAN,
            speed_mps: f64::NAN,
            sigma_e_m: f64::NAN,
            sigma_n_m: f64::NAN,
            source: TrajectorySource::Fused,
        };
        // 40 m/s, a 1 km jump in 0.1 s, an untimed epoch, 40 m/s again, a repeated time.
        let t = Trajectory {
            crs: None,
            gps_week: None,
            height_datum: HeightDatum::Unknown,
            epochs: vec![
                at(0.0, 0.0),
                at(0.1, 4.0),
                at(0.2, 1004.0),
                at(f64::NAN, 0.0),
                at(0.3, 1008.0),
                at(0.3, 1008.5),
            ],
        };
        let steps = t.impossible_steps();
        assert_eq!(steps.len(), 1, "{steps:?}");
        assert_eq!(steps[0].index, 2);
        assert!((steps[0].distance_m - 1000.0).abs() < 1e-9 && (steps[0].dt_s - 0.1).abs() < 1e-9);
        let mut twice = t.clone();
        twice.epochs[5].easting_m = 1010.0;
        assert_eq!(twice.impossible_steps().len(), 2, "2 m at one time stamp");
    }
}
