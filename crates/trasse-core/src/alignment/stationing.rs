//! Road stationing as an engineer writes it: kilometres `+` metres.

/// A station in road notation, `km+mmm.cc`: 1046.048 m is `1+046.05`, 0 m `0+000.00`,
/// −12.3 m (before the start of stationing) `-0+012.30`; non-finite stations are `—`.
/// Rounded to the centimetre first, so 999.999 m is `1+000.00`.
pub fn station_label(station_m: f64) -> String {
    if !station_m.is_finite() {
        return "—".into();
    }
    let cm = (station_m.abs() * 100.0).round() as u64;
    let (km, rest_cm) = (cm / 100_000, cm % 100_000);
    let sign = if station_m < 0.0 && cm > 0 { "-" } else { "" };
    format!("{sign}{km}+{:03}.{:02}", rest_cm / 100, rest_cm % 100)
}

#[cfg(test)]
mod tests {
    use super::station_label;

    #[test]
    fn kilometres_plus_metres() {
        assert_eq!(station_label(1046.048), "1+046.05");
        assert_eq!(station_label(0.0), "0+000.00");
        assert_eq!(station_label(999.999), "1+000.00");
        assert_eq!(station_label(12_345.6), "12+345.60");
        assert_eq!(station_label(-12.3), "-0+012.30");
        assert_eq!(station_label(-0.001), "0+000.00");
        assert_eq!(station_label(f64::NAN), "—");
    }
}
