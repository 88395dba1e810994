//! Plausibility ranges of every number in `van.toml` and `drive.toml`, in one table
//! (documented in `formats/van-toml.md` and `formats/drive-toml.md`). A value outside
//! its *hard* range is something no road-survey van has (a scale factor of 1e-300 m per
//! pulse, a track width of 1 km): an error naming the key, the value and the range. A
//! value inside it but outside the *usual* range is merely unusual: a warning.
//!
//! Checks that need the data (the counters wrap at another modulus, the gyro turns
//! against the wheels, the pulses were wired to the other event channel) live where the
//! data are read: [`counter_warnings`] here, the sync-channel check in the drive import,
//! the gyro and distance checks in trasse-georef.

use trasse_core::error::{Error, Location, Result};
use trasse_core::van::VanProfile;

/// The range of one key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The key as written in the file, e.g. `vehicle.track_width_m`; `*` stands for a
    /// wheel (`fr`, `fl`, `br`, `bl`).
    pub key: &'static str,
    /// Values outside `[min, max]` are refused.
    pub hard: (f64, f64),
    /// Values inside `hard` but outside this are warned about.
    pub usual: (f64, f64),
    /// Unit, for messages.
    pub unit: &'static str,
}

/// The van profile's numbers. Track widths of road vehicles are 1.2–2.6 m (2.55 m is
/// the EU width limit); wheelbases of vans and trucks 1.8–7 m. A wheel's metres per pulse
/// is its rolling circumference (about 2 m) over its teeth (40–100): 0.02–0.05 m; the
/// hard range allows any encoder from 1 mm to 1 m. ABS sensors stop giving pulses below
/// walking pace (0.1–1.5 m/s).
pub const VAN: [Range; 6] = [
    Range { key: "vehicle.track_width_m", hard: (0.5, 5.0), usual: (1.2, 2.6), unit: "m" },
    Range { key: "vehicle.wheelbase_m", hard: (0.5, 20.0), usual: (1.8, 7.0), unit: "m" },
    Range { key: "abs.scale_factor_m_per_pulse.*", hard: (1e-3, 1.0), usual: (0.01, 0.1), unit: "m/pulse" },
    Range {
        key: "abs.scale_factor_sigma_m_per_pulse.*",
        hard: (0.0, 0.01),
        usual: (0.0, 0.001),
        unit: "m/pulse",
    },
    Range { key: "abs.threshold_speed_mps", hard: (0.0, 5.0), usual: (0.0, 1.5), unit: "m/s" },
    Range {
        key: "abs.counter_modulus",
        hard: (2.0, 4_294_967_296.0),
        usual: (256.0, 4_294_967_296.0),
        unit: "",
    },
];

/// The manifest's numbers. GPS weeks count from 1980-01-06 (week 2400 is in 2026; 4000
/// in 2056). The clock model `T_gps = T_pc + a0 + a1·T_pc + a2·T_pc²` maps PC seconds to
/// GPS seconds of the week: `a0` is within a week of anything a PC clock counts from
/// (seconds of the day, of the week, since boot), `a1` a crystal's drift (±100 ppm is a
/// poor one), `a2` its ageing; the hard ranges allow 10 times a poor clock.
pub const DRIVE: [Range; 4] = [
    Range { key: "drive.gps_week", hard: (0.0, 4000.0), usual: (1000.0, 3000.0), unit: "" },
    Range { key: "sync.imu_a0", hard: (-1.3e6, 1.3e6), usual: (-6.1e5, 6.1e5), unit: "s" },
    Range { key: "sync.imu_a1", hard: (-1e-3, 1e-3), usual: (-1e-4, 1e-4), unit: "s/s" },
    Range { key: "sync.imu_a2", hard: (-1e-8, 1e-8), usual: (-1e-10, 1e-10), unit: "1/s" },
];

/// Longest `[drive] id`, characters (it names files and database rows).
pub const MAX_ID_CHARS: usize = 200;

/// `Err` when `value` is outside the hard range, `Ok(Some(warning))` when it is
/// outside the usual one. `key` replaces the range's key in messages (a wheel's name
/// for `*`).
pub fn check(range: &Range, key: &str, value: f64, path: &std::path::Path) -> Result<Option<String>> {
    let unit = if range.unit.is_empty() { String::new() } else { format!(" {}", range.unit) };
    let (lo, hi) = range.hard;
    if !(value.is_finite() && (lo..=hi).contains(&value)) {
        return Err(Error::parse(
            Location::file(path),
            format!("{key} between {lo} and {hi}{unit}"),
            Some(number_text(value)),
        ));
    }
    let (ulo, uhi) = range.usual;
    Ok((!(ulo..=uhi).contains(&value)).then(|| {
        format!("{}: {key} = {value}{unit} is unusual (usually {ulo} … {uhi}{unit})", path.display())
    }))
}

/// A number for a message: integers in full, very small or large ones with an exponent.
fn number_text(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e16 {
        format!("{x:.0}")
    } else if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

fn range(table: &'static [Range], key: &str) -> &'static Range {
    table.iter().find(|r| r.key == key).expect("key in the table")
}

/// Checks every number of a van profile read from `path`: the warnings for unusual values.
pub fn check_van(v: &VanProfile, path: &std::path::Path) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    let mut one = |key: &str, table_key: &str, x: f64| -> Result<()> {
        warnings.extend(check(range(&VAN, table_key), key, x, path)?);
        Ok(())
    };
    one("vehicle.track_width_m", "vehicle.track_width_m", v.vehicle.track_width_m)?;
    one("vehicle.wheelbase_m", "vehicle.wheelbase_m", v.vehicle.wheelbase_m)?;
    let names = ["fr", "fl", "br", "bl"];
    for (n, x) in names.iter().zip(v.abs.scale_factor_m_per_pulse.to_array()) {
        one(&format!("abs.scale_factor_m_per_pulse.{n}"), "abs.scale_factor_m_per_pulse.*", x)?;
    }
    if let Some(s) = &v.abs.scale_factor_sigma_m_per_pulse {
        for (n, x) in names.iter().zip(s.to_array()) {
            one(
                &format!("abs.scale_factor_sigma_m_per_pulse.{n}"),
                "abs.scale_factor_sigma_m_per_pulse.*",
                x,
            )?;
        }
    }
    one("abs.threshold_speed_mps", "abs.threshold_speed_mps", v.abs.threshold_speed_mps)?;
    let m = v.abs.counter_modulus;
    one("abs.counter_modulus", "abs.counter_modulus", m as f64)?;
    if !m.is_power_of_two() {
        warnings.push(format!(
            "{}: abs.counter_modulus = {m} is not a power of two (binary counters wrap at 256, 65536, …)",
            path.display()
        ));
    }
    // The four wheels of one van differ by tyre wear and pressure, a few percent.
    let sf = v.abs.scale_factor_m_per_pulse.to_array();
    let (lo, hi) = sf.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    if hi > 1.2 * lo {
        warnings.push(format!(
            "{}: the wheels' abs.scale_factor_m_per_pulse differ by {:.0} % (from {lo} to {hi}); the \
             wheels of one van differ by a few percent",
            path.display(),
            (hi / lo - 1.0) * 100.0
        ));
    }
    Ok(warnings)
}

/// A warning when the counters never came near the van profile's modulus although a
/// much smaller power of two holds them all: a 16-bit counter read with
/// `counter_modulus = 4294967296` counts 4 294 901 761 phantom pulses at its first wrap.
pub fn counter_warnings(
    max_counter: u64,
    wraps: u64,
    modulus: u64,
    path: &std::path::Path,
) -> Option<String> {
    let holds = (max_counter + 1).next_power_of_two().max(256);
    (wraps == 0 && modulus > 65_536 && holds <= 65_536 && max_counter > 0).then(|| {
        format!(
            "{}: the ABS counters stay below {holds} (largest {max_counter}) but the van profile's \
             counter_modulus is {modulus}: if they are {}-bit counters, set counter_modulus = {holds} \
             before a drive in which they wrap",
            path.display(),
            holds.trailing_zeros()
        )
    })
}

/// Checks every number of a drive manifest read from `path`: the warnings for unusual values.
pub fn check_drive(m: &crate::manifest::DriveManifest, path: &std::path::Path) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    if let Some(w) = m.drive.gps_week {
        warnings.extend(check(range(&DRIVE, "drive.gps_week"), "[drive] gps_week", f64::from(w), path)?);
    }
    for (key, v) in
        [("sync.imu_a0", m.sync.imu_a0), ("sync.imu_a1", m.sync.imu_a1), ("sync.imu_a2", m.sync.imu_a2)]
    {
        if let Some(v) = v {
            let shown = format!("[sync] {}", &key[5..]);
            warnings.extend(check(range(&DRIVE, key), &shown, v, path)?);
        }
    }
    if let Some(id) = &m.drive.id {
        let bad = if id.trim().is_empty() {
            Some("an empty or blank id".to_string())
        } else if let Some(c) = id.chars().find(|c| c.is_control()) {
            Some(format!("a control character (U+{:04X})", u32::from(c)))
        } else if id.chars().count() > MAX_ID_CHARS {
            Some(format!("{} characters", id.chars().count()))
        } else {
            None
        };
        if let Some(found) = bad {
            return Err(Error::parse(
                Location::file(path),
                format!("[drive] id a name of 1 to {MAX_ID_CHARS} characters without control characters"),
                Some(found),
            ));
        }
    }
    Ok(warnings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn every_range_holds_its_usual_range_and_the_nominal_van() {
        for r in VAN.iter().chain(&DRIVE) {
            assert!(r.hard.0 <= r.usual.0 && r.usual.1 <= r.hard.1, "{}", r.key);
        }
        assert_eq!(check_van(&VanProfile::nominal(), Path::new("van.toml")).unwrap(), Vec::<String>::new());
    }

    #[test]
    fn implausible_van_values_name_key_value_and_range() {
        let p = Path::new("v/van.toml");
        type Set = fn(&mut VanProfile);
        let cases: [(Set, &str); 4] = [
            (
                |v| v.abs.scale_factor_m_per_pulse.fr = 1e-300,
                "abs.scale_factor_m_per_pulse.fr between 0.001 and 1 m/pulse, found 1e-300",
            ),
            (
                |v| v.abs.threshold_speed_mps = 1e9,
                "abs.threshold_speed_mps between 0 and 5 m/s, found 1000000000",
            ),
            (
                |v| v.vehicle.track_width_m = 1e9,
                "vehicle.track_width_m between 0.5 and 5 m, found 1000000000",
            ),
            (
                |v| v.abs.counter_modulus = 1 << 40,
                "abs.counter_modulus between 2 and 4294967296, found 1099511627776",
            ),
        ];
        for (set, want) in cases {
            let mut v = VanProfile::nominal();
            set(&mut v);
            let e = check_van(&v, p).unwrap_err().to_string();
            assert!(e.starts_with("v/van.toml: expected ") && e.contains(want), "{e}");
        }
        let mut v = VanProfile::nominal();
        v.abs.counter_modulus = 1_000_000_000;
        let w = check_van(&v, p).unwrap();
        assert!(w.len() == 1 && w[0].contains("not a power of two"), "{w:?}");
        v.abs.counter_modulus = 65_536;
        v.vehicle.track_width_m = 3.0;
        let w = check_van(&v, p).unwrap();
        assert!(
            w.len() == 1 && w[0].contains("vehicle.track_width_m = 3 m is unusual (usually 1.2 … 2.6 m)"),
            "{w:?}"
        );
    }

    #[test]
    fn counters_far_below_the_modulus_are_warned_about() {
        let p = Path::new("AUTO1.DAT");
        let w = counter_warnings(40_820, 0, 1 << 32, p).unwrap();
        assert!(
            w.contains("stay below 65536") && w.contains("16-bit") && w.contains("counter_modulus = 65536"),
            "{w}"
        );
        assert_eq!(counter_warnings(40_820, 0, 65_536, p), None);
        assert_eq!(counter_warnings(4_000_000, 0, 1 << 32, p), None);
    }

    #[test]
    fn implausible_manifest_values_are_refused() {
        let p = Path::new("drive.toml");
        let mut m = crate::manifest::DriveManifest::default();
        m.sync.imu_a0 = Some(-1e9);
        let e = check_drive(&m, p).unwrap_err().to_string();
        assert!(e.contains("[sync] imu_a0 between -1300000 and 1300000 s, found -1000000000"), "{e}");
        m.sync.imu_a0 = Some(315_970.5);
        assert!(check_drive(&m, p).unwrap().is_empty());
        m.drive.id = Some("a\u{7}b".into());
        let e = check_drive(&m, p).unwrap_err().to_string();
        assert!(e.contains("control character (U+0007)"), "{e}");
        m.drive.id = Some(String::new());
        assert!(check_drive(&m, p).is_err());
        m.drive.id = Some("../../evil".into());
        assert!(check_drive(&m, p).is_ok(), "a hostile id is data; its file names are made safe");
    }
}
