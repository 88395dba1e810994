//! ABS logger PC-to-GPS time log `TIME*.RAW` (see `formats/abs-time.md`): 12
//! whitespace-separated columns, 1 Hz, diagnostic only.

use crate::discover::pattern_matches;
use crate::text::{f64_field, parse_lines, read_file, split_exact, u64_field, Bad, ParseStats};
use std::path::Path;
use trasse_core::error::Result;
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};
use trasse_core::stream::AbsTimeRecord;

/// Largest |time error| a `TIME*.RAW` record may state, s: a day. The logger's
/// estimates are milliseconds; anything near a day is a broken record.
const MAX_TIME_ERROR_S: f64 = 86_400.0;

/// Parses a `TIME*.RAW` file held in memory (`path` names it in errors).
pub fn parse_abs_time(
    data: &[u8],
    path: &Path,
    options: &ImportOptions,
) -> Result<(Vec<AbsTimeRecord>, ParseStats)> {
    let what = "time record (12 columns: pc_time c1 c2 c3 weekday gps_time h m s gps−pc errors)";
    parse_lines(data, path, options, 60, what, parse_line, |r| r.pc_time_s)
}

fn parse_line(line: &[u8]) -> std::result::Result<AbsTimeRecord, Bad> {
    let f = split_exact::<12>(line)?;
    let pc_time_s = f64_field(f[0], "PC time in seconds (column 1)")?;
    let pc_time_s = crate::text::check_pc_time(pc_time_s, f[0], "PC time in seconds (column 1)")?;
    let mut counters = [0u32; 3];
    for (i, c) in counters.iter_mut().enumerate() {
        let v = u64_field(f[1 + i], "a raw time counter, an unsigned integer (columns 2–4)")?;
        *c = u32::try_from(v).map_err(|_| Bad::new("a raw time counter below 2^32", Some(f[1 + i])))?;
    }
    let weekday = u64_field(f[4], "weekday 0 (Sunday) to 6 (column 5)")?;
    if weekday > 6 {
        return Err(Bad::new("weekday 0 (Sunday) to 6 (column 5)", Some(f[4])));
    }
    let gps_time_s = f64_field(f[5], "GPS time of week in seconds (column 6)")?;
    if !(0.0..=604_800.0).contains(&gps_time_s) {
        return Err(Bad::new("GPS time of week within 0..604800 s (column 6)", Some(f[5])));
    }
    let h = f64_field(f[6], "UTC hour (column 7)")?;
    let m = f64_field(f[7], "UTC minute (column 8)")?;
    let s = f64_field(f[8], "UTC second (column 9)")?;
    if !(0.0..24.0).contains(&h) || !(0.0..60.0).contains(&m) || !(0.0..61.0).contains(&s) {
        return Err(Bad::new("UTC time h m s within 0–23, 0–59, 0–60 (columns 7–9)", Some(line)));
    }
    // The offset is a GPS time less a PC time, so it lies within their ranges' sum.
    let gps_minus_pc_s = f64_field(f[9], "GPS − PC time in seconds (column 10)")?;
    if gps_minus_pc_s.abs() > crate::text::MAX_PC_TIME_S + crate::text::MAX_GPS_TIME_S {
        return Err(Bad::new("GPS − PC time within ±(1e10 + 1209600) s (column 10)", Some(f[9])));
    }
    let error = |tok: &[u8], what: &'static str| {
        let v = f64_field(tok, what)?;
        if v.abs() <= MAX_TIME_ERROR_S {
            Ok(v)
        } else {
            Err(Bad::new(what, Some(tok)))
        }
    };
    Ok(AbsTimeRecord {
        pc_time_s,
        counters,
        weekday: weekday as u8,
        gps_time_s,
        utc_hms: [h, m, s],
        gps_minus_pc_s,
        gps_time_error_s: error(f[10], "GPS time error within ±86400 s (column 11)")?,
        pc_time_error_s: error(f[11], "PC time error within ±86400 s (column 12)")?,
    })
}

/// The `TIME*.RAW` importer.
pub struct AbsTimeImporter;

impl Importer for AbsTimeImporter {
    fn name(&self) -> &'static str {
        "abs-time"
    }
    fn description(&self) -> &'static str {
        "ABS logger PC-to-GPS time log TIME*.RAW (1 Hz, diagnostic)"
    }
    fn matches(&self, file_name: &str) -> bool {
        pattern_matches(file_name, "time", ".raw")
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let data = read_file(path)?;
        let (recs, stats) = parse_abs_time(&data, path, options)?;
        Ok((Imported::AbsTime(recs), stats.to_report()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_parses_with_all_twelve_columns() {
        let text = "# pc c1 c2 c3 wd gps h m s gps-pc gerr perr\n\
                    12.500 100 200 300 3 315983 15 46 5.0 315970.5 0.001 0.002\n";
        let (r, _) = parse_abs_time(text.as_bytes(), Path::new("TIME1.RAW"), &Default::default()).unwrap();
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].counters, [100, 200, 300]);
        assert_eq!((r[0].weekday, r[0].gps_time_s, r[0].utc_hms), (3, 315983.0, [15.0, 46.0, 5.0]));
        assert_eq!(r[0].gps_minus_pc_s, 315970.5);
    }

    #[test]
    fn offsets_and_errors_beyond_their_ranges_are_errors() {
        let o = ImportOptions::default();
        let p = Path::new("TIME1.RAW");
        let e = parse_abs_time(b"1 1 1 1 3 5 1 1 1 1e308 0 0\n", p, &o).unwrap_err().to_string();
        assert!(e.contains("GPS − PC time within") && e.contains("TIME1.RAW:1"), "{e}");
        let e = parse_abs_time(b"1 1 1 1 3 5 1 1 1 4 0 -1e9\n", p, &o).unwrap_err().to_string();
        assert!(e.contains("PC time error within ±86400 s (column 12)"), "{e}");
        assert!(parse_abs_time(b"1 1 1 1 3 5 1 1 1 4 0.001 -0.002\n", p, &o).is_ok());
    }

    #[test]
    fn bad_weekday_and_column_count_are_errors() {
        let o = ImportOptions::default();
        let p = Path::new("TIME1.RAW");
        let e = parse_abs_time(b"1 1 1 1 7 5 1 1 1 1 1 1\n", p, &o).unwrap_err().to_string();
        assert!(e.contains("weekday"), "{e}");
        let e = parse_abs_time(b"1 1 1 1 3 5 1 1 1 1 1\n", p, &o).unwrap_err().to_string();
        assert!(e.contains("12 whitespace-separated columns, found 11"), "{e}");
    }
}
