//! ABS wheel-pulse log `AUTO*.DAT` (see `formats/abs.md`): 7 whitespace-separated
//! columns `gps_time fr fl br bl baro dir`, and the counter unwrapping that turns the
//! wrapping 16-bit counters into pulses per interval (`(p[i] − p[i−1]) mod 65536`).

use crate::discover::pattern_matches;
use crate::text::{
    f64_field, gps_time_field, parse_lines, read_file, split_exact, u64_field, Bad, ParseStats,
};
use std::path::Path;
use trasse_core::error::{Error, Result};
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};
use trasse_core::stream::{wheel, AbsRecord};

/// The counter modulus of the drive-format contract (16-bit counters).
pub const DEFAULT_COUNTER_MODULUS: u64 = 65_536;

/// Parses an `AUTO*.DAT` file held in memory. `path` only names the file in errors;
/// every counter must be below `counter_modulus` (from `van.toml`).
pub fn parse_abs(
    data: &[u8],
    path: &Path,
    options: &ImportOptions,
    counter_modulus: u64,
) -> Result<(Vec<AbsRecord>, ParseStats)> {
    check_modulus(counter_modulus)?;
    let what = "ABS record (7 columns: gps_time fr fl br bl baro dir)";
    parse_lines(data, path, options, 40, what, |l| parse_line(l, counter_modulus), |r| r.time_s)
}

#[inline]
fn parse_line(line: &[u8], modulus: u64) -> std::result::Result<AbsRecord, Bad> {
    let f = split_exact::<7>(line)?;
    let time_s = gps_time_field(f[0], "GPS time of week in seconds (column 1)")?;
    let mut counters = [0u32; 4];
    for (w, c) in counters.iter_mut().enumerate() {
        let v = u64_field(f[1 + w], COUNTER_WHAT[w])?;
        if v >= modulus {
            return Err(Bad {
                expected: format!("{} counter below the modulus {modulus}", wheel::NAMES[w]).into(),
                found: Some(v.to_string()),
            });
        }
        *c = v as u32;
    }
    let baro_hpa = f64_field(f[5], "barometer reading in hPa (column 6)")?;
    let forward = match f[6] {
        b"1" => true,
        b"0" => false,
        other => {
            return Err(Bad::new("drive direction 1 (forward) or 0 (backward) in column 7", Some(other)))
        }
    };
    Ok(AbsRecord { time_s, counters, baro_hpa, forward })
}

const COUNTER_WHAT: [&str; 4] = [
    "front-right pulse counter, an unsigned integer (column 2)",
    "front-left pulse counter, an unsigned integer (column 3)",
    "rear-right pulse counter, an unsigned integer (column 4)",
    "rear-left pulse counter, an unsigned integer (column 5)",
];

fn check_modulus(m: u64) -> Result<()> {
    if !(2..=1 << 32).contains(&m) {
        return Err(Error::invalid("counter_modulus", format!("{m} is not in 2..=4294967296")));
    }
    Ok(())
}

/// The ABS counters unwrapped per wheel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WheelPulses {
    /// Pulses of each wheel in the interval from record `i` to record `i + 1`
    /// (`(p[i+1] − p[i]) mod modulus`), `[fr, fl, br, bl]`; one fewer than the records.
    pub deltas: Vec<[u32; 4]>,
    /// Unwrapped cumulative counts from the first record (which counts 0).
    pub cumulative: Vec<[u64; 4]>,
    /// How often each wheel's counter wrapped from `modulus − 1` to 0.
    pub wraps: [u64; 4],
}

impl WheelPulses {
    /// Pulses of interval `i` signed by the drive direction recorded at its end
    /// (backward driving counts negative).
    pub fn signed_deltas(&self, records: &[AbsRecord], i: usize) -> [i64; 4] {
        let sign = if records.get(i + 1).is_none_or(|r| r.forward) { 1 } else { -1 };
        self.deltas[i].map(|d| sign * i64::from(d))
    }
}

/// Unwraps the per-wheel counters: a counter that is smaller than its predecessor
/// has wrapped once (at 10 Hz a wheel gives far fewer than `modulus` pulses per
/// interval, so one wrap is the only reading).
pub fn unwrap_counters(records: &[AbsRecord], counter_modulus: u64) -> Result<WheelPulses> {
    check_modulus(counter_modulus)?;
    let mut out = WheelPulses {
        deltas: Vec::with_capacity(records.len().saturating_sub(1)),
        cumulative: Vec::with_capacity(records.len()),
        wraps: [0; 4],
    };
    let Some(first) = records.first() else { return Ok(out) };
    let mut acc = [0u64; 4];
    out.cumulative.push(acc);
    let mut prev = first.counters;
    for (i, r) in records.iter().enumerate().skip(1) {
        let mut d = [0u32; 4];
        for w in 0..4 {
            let (p, c) = (u64::from(prev[w]), u64::from(r.counters[w]));
            if p >= counter_modulus || c >= counter_modulus {
                return Err(Error::invalid(
                    format!("ABS record {i} ({} counter)", wheel::NAMES[w]),
                    format!("counter {} is not below the modulus {counter_modulus}", p.max(c)),
                ));
            }
            let delta = if c >= p {
                c - p
            } else {
                out.wraps[w] += 1;
                c + counter_modulus - p
            };
            d[w] = delta as u32;
            acc[w] += delta;
        }
        out.deltas.push(d);
        out.cumulative.push(acc);
        prev = r.counters;
    }
    Ok(out)
}

/// The `AUTO*.DAT` importer.
pub struct AbsImporter;

impl Importer for AbsImporter {
    fn name(&self) -> &'static str {
        "abs"
    }
    fn description(&self) -> &'static str {
        "ABS wheel-pulse log AUTO*.DAT (GPS time, 4 wrapping counters, baro, direction)"
    }
    fn matches(&self, file_name: &str) -> bool {
        pattern_matches(file_name, "auto", ".dat")
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let data = read_file(path)?;
        let (recs, stats) = parse_abs(&data, path, options, DEFAULT_COUNTER_MODULUS)?;
        Ok((Imported::Abs(recs), stats.to_report()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, lenient: bool) -> Result<(Vec<AbsRecord>, ParseStats)> {
        parse_abs(text.as_bytes(), Path::new("AUTO1.DAT"), &ImportOptions { lenient }, 65536)
    }

    #[test]
    fn spec_sample_parses() {
        let (r, s) = parse("315982.900143 0 0 0 0 0.00 1\n390416.700152 3 4 3 4 0.00 1\n", false).unwrap();
        assert_eq!(s.records, 2);
        assert_eq!(
            r[1],
            AbsRecord { time_s: 390416.700152, counters: [3, 4, 3, 4], baro_hpa: 0.0, forward: true }
        );
    }

    #[test]
    fn counters_unwrap_across_the_modulus() {
        let text =
            "1.0 65530 10 0 0 0.00 1\n1.1 4 20 0 0 0.00 1\n1.2 65535 30 0 0 0.00 0\n1.3 1 40 0 0 0.00 1\n";
        let (r, _) = parse(text, false).unwrap();
        let p = unwrap_counters(&r, 65536).unwrap();
        assert_eq!(p.deltas.iter().map(|d| d[0]).collect::<Vec<_>>(), vec![10, 65531, 2]);
        assert_eq!(p.wraps, [2, 0, 0, 0]);
        assert_eq!(p.cumulative[3][0], 10 + 65531 + 2);
        assert_eq!(p.signed_deltas(&r, 1)[1], -10);
    }

    #[test]
    fn errors_name_line_and_expectation() {
        let e = parse("1.0 0 0 0 0 0.00 1\n1.1 0 0 0 0.00 1\n", false).unwrap_err().to_string();
        assert_eq!(e, "AUTO1.DAT:2 (byte 19): expected 7 whitespace-separated columns, found 6");
        let e = parse("1.0 0 0 0 65536 0.00 1\n", false).unwrap_err().to_string();
        assert!(e.contains("bl counter below the modulus 65536"), "{e}");
        let e = parse("1.0 0 0 0 0 0.00 2\n", false).unwrap_err().to_string();
        assert!(e.contains("drive direction"), "{e}");
        let e = parse("1.0 0 0 0 0 0.00 1\n0.9 0 0 0 0 0.00 1\n", false).unwrap_err().to_string();
        assert!(e.contains(":2 ") && e.contains("backward"), "{e}");
        assert!(parse("# only a comment\n\n", false).unwrap_err().to_string().contains("at least one"));
    }

    #[test]
    fn lenient_skips_and_counts() {
        let text = "1.0 0 0 0 0 0.00 1\nnan 0 0 0 0 0.00 1\n1.0 0 0 0 0 0.00 1\n0.5 0 0 0 0 0.00 1\n1.1 1 1 1 1 0.00 1\n";
        let (r, s) = parse(text, true).unwrap();
        assert_eq!((r.len(), s.bad_lines, s.duplicate_times, s.backward_times), (2, 1, 1, 1));
        assert_eq!(s.to_report().bad_lines, 3);
    }
}
