//! Time-tagged sensor streams of one drive, as importers deliver them and the
//! simulator produces them. Units are the physical ones of the drive-format contract
//! (`../shared/spec/drive-formats.md`); times are GPS seconds of week unless a field
//! says `pc_time_s`.

use serde::{Deserialize, Serialize};

/// Index of each wheel in the 4-element wheel arrays, in the column order of `AUTO*.DAT`.
pub mod wheel {
    /// Front right.
    pub const FR: usize = 0;
    /// Front left.
    pub const FL: usize = 1;
    /// Back (rear) right.
    pub const BR: usize = 2;
    /// Back (rear) left.
    pub const BL: usize = 3;
    /// Names in column order.
    pub const NAMES: [&str; 4] = ["fr", "fl", "br", "bl"];
}

/// One ABS logger record (`AUTO*.DAT`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AbsRecord {
    /// GPS seconds of week.
    pub time_s: f64,
    /// Raw cumulative pulse counters `[fr, fl, br, bl]`, wrapping at the counter modulus.
    pub counters: [u32; 4],
    /// Barometer reading in hPa; `0.0` when no barometer is connected.
    pub baro_hpa: f64,
    /// Drive direction: `true` forward, `false` backward.
    pub forward: bool,
}

/// One record of the ABS logger's PC-to-GPS time log (`TIME*.RAW`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AbsTimeRecord {
    /// Logger PC time, s.
    pub pc_time_s: f64,
    /// Raw logger time counters.
    pub counters: [u32; 3],
    /// Day of week, 0 = Sunday.
    pub weekday: u8,
    /// GPS seconds of week (integer seconds).
    pub gps_time_s: f64,
    /// UTC hour, minute, second.
    pub utc_hms: [f64; 3],
    /// GPS − PC time, s.
    pub gps_minus_pc_s: f64,
    /// Logger's stated GPS time error, s.
    pub gps_time_error_s: f64,
    /// Logger's stated PC time error, s.
    pub pc_time_error_s: f64,
}

/// One MotionPak IMU sample (`MOTION*.TXT`/`.BIN`), body axes x forward, y left, z up.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImuSample {
    /// PC-clock time since the start of recording, s.
    pub pc_time_s: f64,
    /// GPS seconds of week after synchronisation (`NaN` until synchronised).
    #[serde(with = "crate::serde_nan")]
    pub time_s: f64,
    /// Angular rates `[wx, wy, wz]`, deg/s.
    pub rate_deg_s: [f64; 3],
    /// Specific force `[ax, ay, az]`, m/s² (`az ≈ −9.81` at rest).
    pub accel_mps2: [f64; 3],
    /// Sensor temperature, °C.
    pub temp_c: f64,
}

/// One Applanix event record channel value (`POSEVENT*.TXT`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PosEvent {
    /// GPS seconds of week of the event.
    pub time_s: f64,
    /// Running event number of the channel, from 1.
    pub number: u64,
}

/// Both channels of an Applanix event file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PosEvents {
    /// Channel 1 events.
    pub channel_1: Vec<PosEvent>,
    /// Channel 2 events.
    pub channel_2: Vec<PosEvent>,
}

/// One SBET epoch (Applanix smoothed best estimate of trajectory), the reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceEpoch {
    /// GPS seconds of week.
    pub time_s: f64,
    /// WGS84 latitude, rad.
    pub lat_rad: f64,
    /// WGS84 longitude, rad.
    pub lon_rad: f64,
    /// Ellipsoidal height, m.
    pub alt_m: f64,
    /// Velocity in the wander frame `[x, y, z]`, m/s (wander 0: north, east, down).
    pub vel_mps: [f64; 3],
    /// Roll, rad.
    pub roll_rad: f64,
    /// Pitch, rad, positive nose up.
    pub pitch_rad: f64,
    /// True heading, rad, clockwise from (true) north.
    pub heading_rad: f64,
    /// Wander angle, rad.
    pub wander_rad: f64,
    /// Body acceleration `[x fwd, y right, z down]`, m/s².
    pub accel_mps2: [f64; 3],
    /// Body angular rates `[x, y, z]`, rad/s.
    pub rate_rad_s: [f64; 3],
}

/// Quality of a GNSS fix (NMEA GGA field 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FixQuality {
    /// 0: no fix (kept as a gap, never as a position).
    NoFix,
    /// 1: autonomous GNSS.
    Autonomous,
    /// 2: differential.
    Differential,
    /// 4: RTK fixed.
    RtkFixed,
    /// 5: RTK float.
    RtkFloat,
    /// 6: dead reckoning (estimated).
    Estimated,
    /// Any other code.
    Other(u8),
}

impl FixQuality {
    /// From the GGA quality digit.
    pub fn from_gga(code: u8) -> Self {
        match code {
            0 => FixQuality::NoFix,
            1 => FixQuality::Autonomous,
            2 => FixQuality::Differential,
            4 => FixQuality::RtkFixed,
            5 => FixQuality::RtkFloat,
            6 => FixQuality::Estimated,
            c => FixQuality::Other(c),
        }
    }
    /// The GGA quality digit.
    pub fn gga_code(self) -> u8 {
        match self {
            FixQuality::NoFix => 0,
            FixQuality::Autonomous => 1,
            FixQuality::Differential => 2,
            FixQuality::RtkFixed => 4,
            FixQuality::RtkFloat => 5,
            FixQuality::Estimated => 6,
            FixQuality::Other(c) => c,
        }
    }
}

/// One GNSS epoch from NMEA (GGA, completed by RMC/VTG/GSA of the same second).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GnssFix {
    /// GPS seconds of week.
    pub time_s: f64,
    /// Fix quality; `NoFix` epochs carry no position (`NaN` coordinates).
    pub quality: FixQuality,
    /// WGS84 latitude, degrees.
    #[serde(with = "crate::serde_nan")]
    pub lat_deg: f64,
    /// WGS84 longitude, degrees.
    #[serde(with = "crate::serde_nan")]
    pub lon_deg: f64,
    /// Height above the ellipsoid, m (GGA altitude + geoid separation).
    #[serde(with = "crate::serde_nan")]
    pub height_m: f64,
    /// The receiver's geoid separation N (geoid above the ellipsoid, GGA field 11), m;
    /// the orthometric height is `height_m − N`. `NaN` when the source gives none.
    #[serde(default = "crate::serde_nan::nan", with = "crate::serde_nan")]
    pub geoid_separation_m: f64,
    /// Horizontal dilution of precision.
    #[serde(with = "crate::serde_nan")]
    pub hdop: f64,
    /// Satellites used.
    pub satellites: u8,
    /// Speed over ground, m/s (`NaN` when not reported).
    #[serde(with = "crate::serde_nan")]
    pub speed_mps: f64,
    /// Course over ground, degrees clockwise from true north (`NaN` when not reported).
    #[serde(with = "crate::serde_nan")]
    pub course_deg: f64,
}

/// All streams of one drive, each possibly empty.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DriveStreams {
    /// Drive identifier (manifest `id`, default the directory name).
    pub drive_id: String,
    /// GPS week of the seconds-of-week times, when known.
    pub gps_week: Option<u16>,
    /// ABS wheel-pulse records.
    pub abs: Vec<AbsRecord>,
    /// ABS logger time log.
    pub abs_time: Vec<AbsTimeRecord>,
    /// IMU samples.
    pub imu: Vec<ImuSample>,
    /// IMU sync pulses, PC time, s.
    pub imu_events_pc_s: Vec<f64>,
    /// Applanix event channels.
    pub pos_events: PosEvents,
    /// Reference trajectory (SBET).
    pub reference: Vec<ReferenceEpoch>,
    /// GNSS epochs.
    pub gnss: Vec<GnssFix>,
}
