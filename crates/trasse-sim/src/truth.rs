//! The truth file (`truth.json`) beside each simulated drive: the true alignment, the
//! true trajectory and every true sensor error, for tests and accuracy reports.

use crate::sensor_errors::{SensorErrors, Wheels};
use crate::SimError;
use serde::{Deserialize, Serialize};
use std::path::Path;
use trasse_core::van::VanProfile;
use trasse_core::{Alignment, Trajectory};

/// Format tag of the truth file.
pub const TRUTH_FORMAT: &str = "trasse-sim truth 1";

/// What the wheels truly did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WheelTruth {
    /// Ground path (along the slope) of each wheel over the drive, m.
    pub total_path_m: Wheels<f64>,
    /// The part covered above the threshold speed (pulses × true scale factor), m.
    pub sensed_path_m: Wheels<f64>,
    /// Counter wraps (65535 → 0) of each wheel in the written records.
    pub wraps: Wheels<u64>,
    /// ABS records lost (not written).
    pub lost_records: u64,
}

/// One true sample of the van's state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TruthSample {
    /// GPS seconds of week.
    pub time_s: f64,
    /// Station on the alignment, m.
    pub station_m: f64,
    /// True azimuth (grid + convergence), rad.
    pub heading_true_rad: f64,
    /// Pitch, rad, nose up positive.
    pub pitch_rad: f64,
    /// Yaw rate about the vertical, rad/s, counter-clockwise positive.
    pub yaw_rate_rad_s: f64,
    /// Speed over ground along the slope, m/s.
    pub speed_mps: f64,
    /// Acceleration along the path, m/s².
    pub accel_mps2: f64,
    /// WGS84 latitude, degrees.
    pub lat_deg: f64,
    /// WGS84 longitude, degrees.
    pub lon_deg: f64,
}

/// Everything true about one simulated drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// [`TRUTH_FORMAT`].
    pub format: String,
    /// Track name.
    pub track: String,
    /// CRS of the grid coordinates.
    pub crs: String,
    /// Seed of the simulation.
    pub seed: u64,
    /// GPS week.
    pub gps_week: u16,
    /// GPS seconds of week at the start of the logs.
    pub start_time_s: f64,
    /// Duration of the logs, s.
    pub duration_s: f64,
    /// Which point of the van the trajectory, SBET and GNSS describe.
    pub reference_point: String,
    /// Gravity used for the accelerometers, m/s².
    pub gravity_mps2: f64,
    /// Heights of the profile are treated as ellipsoidal heights.
    pub heights: String,
    /// The true alignment with its profile (the design elements to recover).
    pub alignment: Alignment,
    /// The van profile written to van.toml (nominal values).
    pub van: VanProfile,
    /// True sensor errors.
    pub errors: SensorErrors,
    /// Standstills `[start, end]`, GPS seconds of week.
    pub stops_s: Vec<[f64; 2]>,
    /// What the wheels truly did.
    pub wheels: WheelTruth,
    /// Gyro biases once per IMU PC second: `[gps_time_s, bx, by, bz]`, deg/s.
    pub gyro_bias_deg_s: Vec<[f64; 4]>,
    /// GNSS position errors per fix: `[gps_time_s, east_m, north_m, up_m]` (grid metres).
    pub gnss_error_m: Vec<[f64; 4]>,
    /// The true trajectory (grid heading, horizontal ground speed, σ 0).
    pub trajectory: Trajectory,
    /// Further true quantities at the epochs of `trajectory`.
    pub samples: Vec<TruthSample>,
}

impl Truth {
    /// Reads a truth file.
    pub fn read(path: &Path) -> Result<Truth, SimError> {
        let text = std::fs::read_to_string(path).map_err(|e| SimError::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| {
            SimError::Core(trasse_core::Error::parse(
                trasse_core::Location::line(path, e.line() as u64),
                "a trasse-sim truth file (JSON)",
                Some(e.to_string()),
            ))
        })
    }
}
