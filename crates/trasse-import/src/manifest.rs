//! `drive.toml` (the optional drive manifest) and `van.toml` (the van profile),
//! drive-formats.md first two sections; see `formats/drive-toml.md`, `formats/van-toml.md`.
//! Unknown keys are errors that name the key, the file and the line.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use trasse_core::error::{Error, Location, Result};
use trasse_core::van::VanProfile;

/// `drive.toml`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveManifest {
    /// `[drive]`.
    #[serde(default)]
    pub drive: DriveSection,
    /// `[files]`: paths relative to the manifest; each optional.
    #[serde(default)]
    pub files: FilesSection,
    /// `[sync]`.
    #[serde(default)]
    pub sync: SyncSection,
}

/// `[drive]` of drive.toml.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSection {
    /// Drive identifier (default: the directory name).
    pub id: Option<String>,
    /// GPS week of the seconds-of-week times.
    pub gps_week: Option<u16>,
    /// Projected CRS for outputs, e.g. `EPSG:25832` (default: the drive's UTM zone).
    pub crs: Option<String>,
    /// Van profile, relative to the manifest (default `van.toml`).
    pub van: Option<PathBuf>,
}

/// `[files]` of drive.toml (also the result of discovery, [`crate::discover::DriveFiles`]).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilesSection {
    /// ABS pulses (`AUTO*.DAT`).
    pub abs: Option<PathBuf>,
    /// ABS logger time log (`TIME*.RAW`).
    pub abs_time: Option<PathBuf>,
    /// IMU (`MOTION*.TXT` ASCII or `MOTION*.BIN` binary, told apart by the extension).
    pub imu: Option<PathBuf>,
    /// IMU sync pulses (`MPEVENT*.TXT`).
    pub imu_events: Option<PathBuf>,
    /// Applanix events (`POSEVENT*.TXT`).
    pub pos_events: Option<PathBuf>,
    /// Reference trajectory (`SBET*.OUT`).
    pub reference: Option<PathBuf>,
    /// GNSS (`*.NMEA`).
    pub gnss: Option<PathBuf>,
}

/// `[sync]` of drive.toml.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SyncSection {
    /// Applanix event channel (1 or 2) that received the IMU sync pulses.
    pub pos_event_channel: Option<u8>,
    /// `a0` of `T_gps = T_pc + a0 + a1·T_pc + a2·T_pc²`, s.
    pub imu_a0: Option<f64>,
    /// `a1`, s/s.
    pub imu_a1: Option<f64>,
    /// `a2`, 1/s.
    pub imu_a2: Option<f64>,
}

impl SyncSection {
    /// The given clock coefficients (missing ones are 0), when any is given.
    pub fn coefficients(&self) -> Option<[f64; 3]> {
        if self.imu_a0.is_none() && self.imu_a1.is_none() && self.imu_a2.is_none() {
            return None;
        }
        Some([self.imu_a0.unwrap_or(0.0), self.imu_a1.unwrap_or(0.0), self.imu_a2.unwrap_or(0.0)])
    }
}

/// A TOML error with the file, the line of the offending key and toml's message
/// (which names the key, e.g. "unknown field `speed`, expected one of …").
fn toml_error(path: &Path, text: &str, err: &toml::de::Error, what: &str) -> Error {
    let mut loc = Location::file(path);
    if let Some(span) = err.span() {
        let at = span.start.min(text.len());
        loc.line = Some(text.as_bytes()[..at].iter().filter(|b| **b == b'\n').count() as u64 + 1);
        loc.byte_offset = Some(at as u64);
    }
    Error::parse(loc, format!("a valid {what}"), Some(err.message().trim().to_string()))
}

fn read_text(path: &Path) -> Result<String> {
    let bytes = trasse_core::input::read_input(path, trasse_core::input::InputKind::Settings)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        Error::parse(Location::byte(path, e.utf8_error().valid_up_to() as u64), "UTF-8 text", None)
    })?;
    Ok(text.strip_prefix('\u{feff}').map(str::to_string).unwrap_or(text))
}

/// Parses drive.toml text (`path` names it in errors).
pub fn parse_manifest(text: &str, path: &Path) -> Result<DriveManifest> {
    let m: DriveManifest = toml::from_str(text)
        .map_err(|e| toml_error(path, text, &e, "drive.toml ([drive], [files], [sync])"))?;
    if let Some(c) = m.sync.pos_event_channel.filter(|c| !(1..=2).contains(c)) {
        return Err(Error::parse(
            Location::file(path),
            "[sync] pos_event_channel = 1 or 2",
            Some(c.to_string()),
        ));
    }
    for (key, v) in [("imu_a0", m.sync.imu_a0), ("imu_a1", m.sync.imu_a1), ("imu_a2", m.sync.imu_a2)] {
        if v.is_some_and(|v| !v.is_finite()) {
            return Err(Error::parse(Location::file(path), format!("[sync] {key} a finite number"), None));
        }
    }
    crate::plausible::check_drive(&m, path)?;
    Ok(m)
}

/// Reads drive.toml.
pub fn read_manifest(path: &Path) -> Result<DriveManifest> {
    parse_manifest(&read_text(path)?, path)
}

/// Parses van.toml text (`path` names it in errors) and checks every value's range.
pub fn parse_van(text: &str, path: &Path) -> Result<VanProfile> {
    let v: VanProfile =
        toml::from_str(text).map_err(|e| toml_error(path, text, &e, "van.toml ([vehicle], [abs], [imu])"))?;
    let bad = |key: &str, expected: &str, found: String| {
        Error::parse(Location::file(path), format!("{key} {expected}"), Some(found))
    };
    // Every number against its plausible range (crate::plausible); the warnings for
    // merely unusual values are collected again by the drive import.
    crate::plausible::check_van(&v, path)?;
    for (key, s) in [("imu.gyro_sign", v.imu.gyro_sign), ("imu.accel_sign", v.imu.accel_sign)] {
        if s != 1 && s != -1 {
            return Err(bad(key, "1 or -1", s.to_string()));
        }
    }
    Ok(v)
}

/// Reads van.toml.
pub fn read_van(path: &Path) -> Result<VanProfile> {
    parse_van(&read_text(path)?, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC_MANIFEST: &str = r#"
[drive]
id = "stuttgart-2006-11-22-a"   # default: the directory name
gps_week = 1402                 # GPS week of the seconds-of-week times (optional)
crs = "EPSG:25832"              # projected CRS for outputs (default: UTM zone of the drive)
van = "van.toml"                # van profile, relative to this file (default: ./van.toml)

[files]                         # each optional; defaults are the name patterns below
abs = "AUTO1.DAT"
abs_time = "TIME1.RAW"
imu = "MOTION1.TXT"             # INTDAQ ASCII (.TXT) or binary (.BIN)
imu_events = "MPEVENT1.TXT"
pos_events = "POSEVENT1.TXT"
reference = "SBET1.OUT"
gnss = "GPS1.NMEA"

[sync]
pos_event_channel = 2           # which Applanix event channel received the IMU sync pulses
"#;

    const SPEC_VAN: &str = r#"
[vehicle]
name = "VW LT 35"
track_width_m = 1.72            # B, distance between left and right wheels
wheelbase_m = 3.55              # L, distance between front and rear axle

[abs]
# nominal metres per pulse; `trasse calibrate` refines them into a new profile
scale_factor_m_per_pulse = { fr = 0.03662, fl = 0.03684, br = 0.03685, bl = 0.03665 }
threshold_speed_mps = 0.367     # below this speed the sensors give no pulses
counter_modulus = 65536         # counters wrap from 65535 to 0

[imu]
gyro_sign = 1                   # +1: positive wz = counter-clockwise seen from above
accel_sign = 1                  # +1: positive ax = forward acceleration
"#;

    #[test]
    fn spec_examples_parse() {
        let m = parse_manifest(SPEC_MANIFEST, Path::new("drive.toml")).unwrap();
        assert_eq!(m.drive.gps_week, Some(1402));
        assert_eq!(m.files.imu.as_deref(), Some(Path::new("MOTION1.TXT")));
        assert_eq!((m.sync.pos_event_channel, m.sync.coefficients()), (Some(2), None));
        let v = parse_van(SPEC_VAN, Path::new("van.toml")).unwrap();
        assert_eq!(v, VanProfile::nominal());
    }

    #[test]
    fn unknown_keys_name_key_file_and_line() {
        let e = parse_manifest("[drive]\nid = \"a\"\nspeed = 3\n", Path::new("d/drive.toml")).unwrap_err();
        let s = e.to_string();
        assert!(s.starts_with("d/drive.toml:3") && s.contains("unknown field `speed`"), "{s}");
        let e = parse_van(&SPEC_VAN.replace("counter_modulus", "counter_mod"), Path::new("van.toml"))
            .unwrap_err();
        assert!(e.to_string().contains("unknown field `counter_mod`"), "{e}");
        let e = parse_manifest("[sync]\npos_event_channel = 3\n", Path::new("drive.toml")).unwrap_err();
        assert!(e.to_string().contains("pos_event_channel = 1 or 2, found 3"), "{e}");
    }

    #[test]
    fn van_ranges_are_checked_by_key() {
        let e = parse_van(&SPEC_VAN.replace("fl = 0.03684", "fl = -1.0"), Path::new("van.toml")).unwrap_err();
        assert!(
            e.to_string().contains("abs.scale_factor_m_per_pulse.fl between 0.001 and 1 m/pulse, found -1"),
            "{e}"
        );
        let e = parse_van(&SPEC_VAN.replace("gyro_sign = 1", "gyro_sign = 2"), Path::new("van.toml"))
            .unwrap_err();
        assert!(e.to_string().contains("imu.gyro_sign 1 or -1"), "{e}");
        let m = parse_manifest("[sync]\nimu_a0 = 315970.5\n", Path::new("drive.toml")).unwrap();
        assert_eq!(m.sync.coefficients(), Some([315970.5, 0.0, 0.0]));
    }
}
