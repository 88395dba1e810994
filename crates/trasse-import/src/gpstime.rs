//! UTC ↔ GPS time: civil dates to days, and GPS − UTC leap seconds by date.
//!
//! GPS time started at 1980-01-06 00:00:00 UTC and has no leap seconds; UTC has
//! inserted 18 since (IERS Bulletin C; none announced after 2017-01-01 as of 2025).
//! Day counts come from [`trasse_core::calendar`].

pub use trasse_core::calendar::{civil_from_days, days_from_civil, gps_minus_utc_s, GPS_EPOCH_DAYS};

/// Seconds per GPS week.
pub const WEEK_S: f64 = 604_800.0;

/// Whether a civil date exists (month 1–12, day within the month).
pub fn valid_date(year: i32, month: u32, day: u32) -> bool {
    (1..=12).contains(&month)
        && day >= 1
        && civil_from_days(days_from_civil(year, month, day)) == (year, month, day)
}

/// GPS seconds since the GPS epoch of a UTC date and seconds of that day.
pub fn utc_to_gps_seconds(year: i32, month: u32, day: u32, seconds_of_day: f64) -> Option<f64> {
    let leap = gps_minus_utc_s(year, month, day)?;
    let days = days_from_civil(year, month, day) - GPS_EPOCH_DAYS;
    Some(days as f64 * 86_400.0 + seconds_of_day + f64::from(leap))
}

/// GPS seconds since the GPS epoch of a Unix time (UTC seconds since 1970).
pub fn unix_to_gps_seconds(unix_s: f64) -> Option<f64> {
    if !unix_s.is_finite() {
        return None;
    }
    let days = (unix_s / 86_400.0).floor();
    if days.abs() > 1e7 {
        return None;
    }
    let (y, m, d) = civil_from_days(days as i64);
    utc_to_gps_seconds(y, m, d, unix_s - days * 86_400.0)
}

/// `(week, seconds of week)` of GPS seconds since the epoch.
pub fn week_and_seconds(gps_s: f64) -> (i64, f64) {
    let week = (gps_s / WEEK_S).floor();
    (week as i64, gps_s - week * WEEK_S)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_days_round_trip_and_epoch() {
        assert_eq!(days_from_civil(1980, 1, 6), GPS_EPOCH_DAYS);
        assert_eq!(days_from_civil(2000, 3, 1), 11_017);
        for d in [-1000, 0, 3657, 11_016, 17_745, 20_000] {
            assert_eq!(days_from_civil_t(civil_from_days(d)), d);
        }
        assert!(valid_date(2024, 2, 29) && !valid_date(2023, 2, 29) && !valid_date(2023, 13, 1));
    }

    fn days_from_civil_t((y, m, d): (i32, u32, u32)) -> i64 {
        days_from_civil(y, m, d)
    }

    #[test]
    fn leap_seconds_by_date() {
        assert_eq!(gps_minus_utc_s(1980, 1, 5), None);
        assert_eq!(gps_minus_utc_s(1980, 1, 6), Some(0));
        assert_eq!(gps_minus_utc_s(2006, 11, 22), Some(14));
        assert_eq!(gps_minus_utc_s(2016, 12, 31), Some(17));
        assert_eq!(gps_minus_utc_s(2017, 1, 1), Some(18));
        assert_eq!(gps_minus_utc_s(2025, 6, 1), Some(18));
    }

    #[test]
    fn known_gps_weeks() {
        // 2006-11-22 (Wednesday) 12:00:00 UTC: GPS week 1402, 3 days + 12 h + 14 s.
        let (w, s) = week_and_seconds(utc_to_gps_seconds(2006, 11, 22, 43_200.0).unwrap());
        assert_eq!((w, s), (1402, 3.0 * 86_400.0 + 43_200.0 + 14.0));
        // comma2k19: Unix 1533226488.299 = 2018-08-02 16:14:48.299 UTC → week 2012, 404106.299 s.
        let (w, s) = week_and_seconds(unix_to_gps_seconds(1_533_226_488.299).unwrap());
        assert_eq!(w, 2012);
        assert!((s - 404_106.299).abs() < 1e-6, "{s}");
    }
}
