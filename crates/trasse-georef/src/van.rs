//! What georeferencing needs of the van profile ([`trasse_core::van::VanProfile`], the
//! `van.toml` of `../shared/spec/drive-formats.md`): checks, the rear-axle scale factor,
//! and the `van.toml` text `trasse calibrate` writes.

use trasse_core::stream::wheel;
pub use trasse_core::van::VanProfile;
use trasse_core::van::WheelValues;

/// Checks the numbers georeferencing relies on; names the first bad field.
pub fn validate(van: &VanProfile) -> trasse_core::Result<()> {
    let bad = |what: &str, why: String| Err(trasse_core::Error::invalid(format!("van profile {what}"), why));
    let v = &van.vehicle;
    if !(v.track_width_m.is_finite() && v.track_width_m > 0.1) {
        return bad(
            "vehicle.track_width_m",
            format!("must be a positive width in m, got {}", v.track_width_m),
        );
    }
    if !(v.wheelbase_m.is_finite() && v.wheelbase_m > 0.1) {
        return bad("vehicle.wheelbase_m", format!("must be a positive length in m, got {}", v.wheelbase_m));
    }
    for (k, sf) in van.abs.scale_factor_m_per_pulse.to_array().iter().enumerate() {
        if !(sf.is_finite() && *sf > 0.0 && *sf < 10.0) {
            return bad(
                &format!("abs.scale_factor_m_per_pulse.{}", wheel::NAMES[k]),
                format!("must be metres per pulse in (0, 10), got {sf}"),
            );
        }
    }
    let thr = van.abs.threshold_speed_mps;
    if !(thr.is_finite() && thr >= 0.0) {
        return bad("abs.threshold_speed_mps", format!("must be ≥ 0, got {thr}"));
    }
    if van.abs.counter_modulus < 2 || van.abs.counter_modulus > u64::from(u32::MAX) + 1 {
        return bad("abs.counter_modulus", format!("must be in 2..=2^32, got {}", van.abs.counter_modulus));
    }
    Ok(())
}

/// Scale factors `[fr, fl, br, bl]`, m/pulse.
pub fn scale_factors(van: &VanProfile) -> [f64; 4] {
    van.abs.scale_factor_m_per_pulse.to_array()
}

/// Mean rear-wheel scale factor, m/pulse (the thesis uses the rear wheels for distance, §6.2.3).
pub fn rear_scale_factor_m_per_pulse(van: &VanProfile) -> f64 {
    let sf = scale_factors(van);
    0.5 * (sf[wheel::BR] + sf[wheel::BL])
}

/// The profile as `van.toml` text (drive-formats.md layout), with `header_comment`
/// lines on top as `#` comments. Numbers are rounded to what they mean (9 significant
/// digits for scale factors, 3 for their σ, 0.1 mm/s for the threshold speed) so that
/// the file shows no binary noise.
pub fn to_toml(van: &VanProfile, header_comment: &str) -> String {
    let mut van = van.clone();
    let sf = van.abs.scale_factor_m_per_pulse.to_array().map(|v| round_sig(v, 9));
    van.abs.scale_factor_m_per_pulse = WheelValues::from_array(sf);
    if let Some(s) = van.abs.scale_factor_sigma_m_per_pulse {
        van.abs.scale_factor_sigma_m_per_pulse =
            Some(WheelValues::from_array(s.to_array().map(|v| round_sig(v, 3))));
    }
    van.abs.threshold_speed_mps = (van.abs.threshold_speed_mps * 1e4).round() / 1e4;
    let mut out = String::new();
    for line in header_comment.lines() {
        out.push_str("# ");
        out.push_str(line);
        out.push('\n');
    }
    // Plain numbers and strings always serialise.
    out.push_str(&toml::to_string(&van).unwrap_or_default());
    out
}

/// `v` rounded to `digits` significant digits.
fn round_sig(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(digits - 1 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_has_the_drive_formats_layout() {
        let text = to_toml(&VanProfile::nominal(), "calibrated\nσ 1e-5");
        assert!(text.starts_with("# calibrated\n# σ 1e-5\n"));
        let v: toml::Value = toml::from_str(&text).unwrap();
        assert_eq!(v["vehicle"]["track_width_m"].as_float(), Some(1.72));
        assert_eq!(v["abs"]["scale_factor_m_per_pulse"]["br"].as_float(), Some(0.03685));
        assert_eq!(v["abs"]["counter_modulus"].as_integer(), Some(65536));
        assert_eq!(v["imu"]["gyro_sign"].as_integer(), Some(1));
        let back: VanProfile = toml::from_str(&text).unwrap();
        assert_eq!(back, VanProfile::nominal());
        let mut v = VanProfile::nominal();
        v.abs.scale_factor_m_per_pulse.fr = 0.036_585_852_217_461_16;
        v.abs.threshold_speed_mps = 0.372631378846215;
        let text = to_toml(&v, "");
        assert!(
            text.contains("fr = 0.0365858522\n") && text.contains("threshold_speed_mps = 0.3726\n"),
            "{text}"
        );
    }

    #[test]
    fn validate_names_the_bad_field() {
        let mut v = VanProfile::nominal();
        assert!(validate(&v).is_ok());
        v.abs.scale_factor_m_per_pulse.bl = -1.0;
        assert!(validate(&v).unwrap_err().to_string().contains("scale_factor_m_per_pulse.bl"));
    }
}
