//! `drive.toml` and `van.toml`, written in exactly the layout of drive-formats.md.

use trasse_core::van::VanProfile;

/// The file names of a simulated drive.
pub mod names {
    /// ABS wheel pulses.
    pub const ABS: &str = "AUTO1.DAT";
    /// ABS logger time log.
    pub const ABS_TIME: &str = "TIME1.RAW";
    /// IMU, INTDAQ ASCII.
    pub const IMU_TXT: &str = "MOTION1.TXT";
    /// IMU, INTDAQ binary.
    pub const IMU_BIN: &str = "MOTION1.BIN";
    /// IMU sync pulses on the PC clock.
    pub const IMU_EVENTS: &str = "MPEVENT1.TXT";
    /// Applanix event file.
    pub const POS_EVENTS: &str = "POSEVENT1.TXT";
    /// SBET reference trajectory.
    pub const REFERENCE: &str = "SBET1.OUT";
    /// NMEA GNSS log.
    pub const GNSS: &str = "GPS1.NMEA";
    /// Drive manifest.
    pub const DRIVE: &str = "drive.toml";
    /// Van profile.
    pub const VAN: &str = "van.toml";
    /// Simulation truth.
    pub const TRUTH: &str = "truth.json";
}

/// The text of `drive.toml`.
pub fn drive_toml(id: &str, gps_week: u16, crs: &str, imu_file: &str, pos_event_channel: u8) -> String {
    format!(
        "# Simulated by trasse-sim; the true values are in truth.json.\n\
[drive]\n\
id = \"{id}\"\n\
gps_week = {gps_week}\n\
crs = \"{crs}\"\n\
van = \"{van}\"\n\
\n\
[files]\n\
abs = \"{abs}\"\n\
abs_time = \"{abs_time}\"\n\
imu = \"{imu_file}\"\n\
imu_events = \"{imu_events}\"\n\
pos_events = \"{pos_events}\"\n\
reference = \"{reference}\"\n\
gnss = \"{gnss}\"\n\
\n\
[sync]\n\
pos_event_channel = {pos_event_channel}\n",
        van = names::VAN,
        abs = names::ABS,
        abs_time = names::ABS_TIME,
        imu_events = names::IMU_EVENTS,
        pos_events = names::POS_EVENTS,
        reference = names::REFERENCE,
        gnss = names::GNSS,
    )
}

/// A TOML basic string with quotes and escapes.
fn toml_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The text of `van.toml` (nominal values; the true ones are in truth.json).
pub fn van_toml(van: &VanProfile) -> String {
    let sf = &van.abs.scale_factor_m_per_pulse;
    format!(
        "[vehicle]\n\
name = {name}\n\
track_width_m = {b:?}\n\
wheelbase_m = {l:?}\n\
\n\
[abs]\n\
# nominal metres per pulse\n\
scale_factor_m_per_pulse = {{ fr = {fr:?}, fl = {fl:?}, br = {br:?}, bl = {bl:?} }}\n\
threshold_speed_mps = {thr:?}\n\
counter_modulus = {modulus}\n\
\n\
[imu]\n\
gyro_sign = {gs}\n\
accel_sign = {as_}\n",
        name = toml_string(&van.vehicle.name),
        b = van.vehicle.track_width_m,
        l = van.vehicle.wheelbase_m,
        fr = sf.fr,
        fl = sf.fl,
        br = sf.br,
        bl = sf.bl,
        thr = van.abs.threshold_speed_mps,
        modulus = van.abs.counter_modulus,
        gs = van.imu.gyro_sign,
        as_ = van.imu.accel_sign,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn van_toml_matches_the_spec_layout() {
        let text = van_toml(&VanProfile::nominal());
        assert!(text.contains("track_width_m = 1.72\n"));
        assert!(text.contains(
            "scale_factor_m_per_pulse = { fr = 0.03662, fl = 0.03684, br = 0.03685, bl = 0.03665 }\n"
        ));
        assert!(text.contains("threshold_speed_mps = 0.367\ncounter_modulus = 65536\n"));
        let parsed: VanProfile = toml::from_str(&text).unwrap();
        assert_eq!(parsed, VanProfile::nominal(), "van.toml reads back as the core van profile");
        let mut odd = VanProfile::nominal();
        odd.vehicle.name = "Van \"B\" \\ 2\n".into();
        let back: VanProfile = toml::from_str(&van_toml(&odd)).unwrap();
        assert_eq!(back.vehicle.name, odd.vehicle.name);
        let d: toml::Table = toml::from_str(&drive_toml("x", 2345, "EPSG:25832", "MOTION1.TXT", 2)).unwrap();
        assert_eq!(d["drive"]["gps_week"].as_integer(), Some(2345));
        assert_eq!(d["sync"]["pos_event_channel"].as_integer(), Some(2));
    }
}
