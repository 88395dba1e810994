//! Proleptic Gregorian calendar ↔ day counts from 1970-01-01, by H. Hinnant's
//! algorithms ("chrono-Compatible Low-Level Date Algorithms"), for time stamps in
//! outputs and GPS-time conversions without a date crate.

/// Days from 1970-01-01 to a proleptic Gregorian date (`days_from_civil`).
pub fn days_from_civil(year: i32, month: u32, day: u32) -> i64 {
    let y = i64::from(year) - i64::from(month <= 2);
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let m = i64::from(month);
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + i64::from(day) - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The civil date `(year, month, day)` of a day count from 1970-01-01 (inverse of
/// [`days_from_civil`]).
pub fn civil_from_days(days: i64) -> (i32, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    ((yoe + era * 400 + i64::from(m <= 2)) as i32, m, d)
}

/// UTC `YYYY-MM-DD` and `hh:mm:ss` of a Unix time, s (as `xs:date` / `xs:time`).
pub fn utc_date_time(unix_s: i64) -> (String, String) {
    let (y, m, d) = civil_from_days(unix_s.div_euclid(86_400));
    let secs = unix_s.rem_euclid(86_400);
    (format!("{y:04}-{m:02}-{d:02}"), format!("{:02}:{:02}:{:02}", secs / 3600, secs / 60 % 60, secs % 60))
}

/// Unix time of an output's time stamp: `SOURCE_DATE_EPOCH` when set (reproducible
/// outputs), else the current time, s.
pub fn source_date_epoch_or_now() -> i64 {
    if let Some(t) = std::env::var("SOURCE_DATE_EPOCH").ok().and_then(|v| v.trim().parse().ok()) {
        return t;
    }
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0)
}

/// Days from 1970-01-01 to the GPS epoch 1980-01-06.
pub const GPS_EPOCH_DAYS: i64 = 3657;

/// Seconds per GPS week.
const GPS_WEEK_S: f64 = 604_800.0;

/// GPS − UTC in seconds from each UTC date on (the leap second was inserted at the
/// end of the day before). Source: IERS Bulletin C / USNO tai-utc table.
const LEAP_TABLE: [((i32, u32, u32), i32); 18] = [
    ((1981, 7, 1), 1),
    ((1982, 7, 1), 2),
    ((1983, 7, 1), 3),
    ((1985, 7, 1), 4),
    ((1988, 1, 1), 5),
    ((1990, 1, 1), 6),
    ((1991, 1, 1), 7),
    ((1992, 7, 1), 8),
    ((1993, 7, 1), 9),
    ((1994, 7, 1), 10),
    ((1996, 1, 1), 11),
    ((1997, 7, 1), 12),
    ((1999, 1, 1), 13),
    ((2006, 1, 1), 14),
    ((2009, 1, 1), 15),
    ((2012, 7, 1), 16),
    ((2015, 7, 1), 17),
    ((2017, 1, 1), 18),
];

/// GPS − UTC in seconds on a UTC date; `None` before the GPS epoch.
pub fn gps_minus_utc_s(year: i32, month: u32, day: u32) -> Option<i32> {
    if days_from_civil(year, month, day) < GPS_EPOCH_DAYS {
        return None;
    }
    Some(LEAP_TABLE.iter().rev().find(|(d, _)| (year, month, day) >= *d).map_or(0, |(_, s)| *s))
}

/// ISO 8601 UTC date-time `YYYY-MM-DDThh:mm:ss.sssZ` (milliseconds) of a GPS time given
/// as week and seconds of week, with GPS − UTC leap seconds of [`gps_minus_utc_s`];
/// `None` for a non-finite or absurd time. (A time inside an inserted leap second
/// shows as the first second of the next day.)
pub fn gps_to_utc_iso(gps_week: u16, seconds_of_week: f64) -> Option<String> {
    let gps_s = f64::from(gps_week) * GPS_WEEK_S + seconds_of_week;
    if !gps_s.is_finite() || !(0.0..1e11).contains(&gps_s) {
        return None;
    }
    // Whole milliseconds first, so that rounding can carry into the seconds and the date.
    let gps_ms = (gps_s * 1e3).round() as i64;
    let epoch_ms = GPS_EPOCH_DAYS * 86_400_000;
    let date_of = |unix_ms: i64| civil_from_days(unix_ms.div_euclid(86_400_000));
    // The leap seconds of the UTC date, which itself depends on them: two rounds settle it.
    let mut leap = 0i64;
    for _ in 0..2 {
        let (y, m, d) = date_of(epoch_ms + gps_ms - leap * 1000);
        leap = i64::from(gps_minus_utc_s(y, m, d).unwrap_or(0));
    }
    let unix_ms = epoch_ms + gps_ms - leap * 1000;
    let (y, m, d) = date_of(unix_ms);
    let ms = unix_ms.rem_euclid(86_400_000);
    let s = ms / 1000;
    Some(format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{:03}Z", s / 3600, s / 60 % 60, s % 60, ms % 1000))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_dates() {
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(days_from_civil(1980, 1, 6), 3657, "GPS epoch");
        assert_eq!(civil_from_days(19_782), (2024, 2, 29));
        for days in [-800_000, -1, 0, 59, 60, 3657, 19_782, 2_932_896] {
            let (y, m, d) = civil_from_days(days);
            assert_eq!(days_from_civil(y, m, d), days);
        }
        // 2024-02-29 12:34:56 UTC (a leap day) and one second before the epoch.
        assert_eq!(utc_date_time(1_709_210_096), ("2024-02-29".into(), "12:34:56".into()));
        assert_eq!(utc_date_time(-1), ("1969-12-31".into(), "23:59:59".into()));
    }

    #[test]
    fn gps_week_and_seconds_to_utc() {
        // The GPS epoch itself, and week 1520 (2009-02-22) when GPS − UTC was 15 s.
        assert_eq!(gps_to_utc_iso(0, 0.0).as_deref(), Some("1980-01-06T00:00:00.000Z"));
        assert_eq!(gps_to_utc_iso(1520, 1000.0).as_deref(), Some("2009-02-22T00:16:25.000Z"));
        // 2017-01-01 00:00:00 UTC is GPS week 1930, second 18 (after the 18th leap second);
        // one second earlier in GPS time is 2016-12-31 23:59:60 UTC, shown as the next day.
        assert_eq!(gps_to_utc_iso(1930, 18.0).as_deref(), Some("2017-01-01T00:00:00.000Z"));
        assert_eq!(gps_to_utc_iso(1930, 16.0).as_deref(), Some("2016-12-31T23:59:59.000Z"));
        // Milliseconds round, carrying into the seconds.
        assert_eq!(gps_to_utc_iso(2345, 295_218.000_144).as_deref(), Some("2024-12-18T10:00:00.000Z"));
        assert_eq!(gps_to_utc_iso(2345, 295_217.999_6).as_deref(), Some("2024-12-18T10:00:00.000Z"));
        assert_eq!(gps_to_utc_iso(1, f64::NAN), None);
        assert_eq!(gps_minus_utc_s(2016, 12, 31), Some(17));
        assert_eq!(gps_minus_utc_s(1979, 1, 1), None);
    }
}
