//! Applanix SBET `SBET*.OUT` (see `formats/sbet.md`): records of 17 little-endian f64
//! (136 bytes), no header: time, lat, lon (rad), alt (m), vx vy vz (m/s, wander
//! frame), roll pitch heading wander (rad), ax ay az (m/s², body), wx wy wz (rad/s).

use crate::binary::{bad_record, f64_at, records_in_memory, records_of_file, time_order};
use crate::discover::pattern_matches;
use crate::text::ParseStats;
use std::path::Path;
use trasse_core::error::Result;
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};
use trasse_core::stream::ReferenceEpoch;

/// Bytes per SBET record.
pub const RECORD_BYTES: usize = 136;

/// Parses an SBET file held in memory (`path` names it in errors).
pub fn parse_sbet(
    data: &[u8],
    path: &Path,
    options: &ImportOptions,
) -> Result<(Vec<ReferenceEpoch>, ParseStats)> {
    let mut prev = f64::NEG_INFINITY;
    let (out, stats) =
        records_in_memory(data, path, RECORD_BYTES, options.lenient, |run, at, stats, out| {
            parse_records(run, at, path, options, stats, &mut prev, out)
        })?;
    finish(out, stats, path)
}

/// [`parse_sbet`] of the file at `path`, read in cache-sized runs of records instead of
/// into one buffer of the file's size (same records, statistics and errors).
pub fn read_sbet(path: &Path, options: &ImportOptions) -> Result<(Vec<ReferenceEpoch>, ParseStats)> {
    let mut prev = f64::NEG_INFINITY;
    let (out, stats) = records_of_file(path, RECORD_BYTES, options.lenient, |run, at, stats, out| {
        parse_records(run, at, path, options, stats, &mut prev, out)
    })?;
    finish(out, stats, path)
}

/// Parses whole records starting at byte `offset` of the file, appending to `out`;
/// `prev` is the time of the last record kept.
fn parse_records(
    data: &[u8],
    offset: usize,
    path: &Path,
    options: &ImportOptions,
    stats: &mut ParseStats,
    prev: &mut f64,
    out: &mut Vec<ReferenceEpoch>,
) -> Result<()> {
    for (i, r) in data.chunks_exact(RECORD_BYTES).enumerate() {
        let at = offset + i * RECORD_BYTES;
        let mut v = [0.0f64; 17];
        let mut sum = 0.0;
        for (k, x) in v.iter_mut().enumerate() {
            *x = f64_at(r, 8 * k);
            sum += *x * 0.0;
        }
        // `x·0` is 0 for finite x and NaN for NaN/∞, so one test covers all 17 fields.
        let (h0, h1) = crate::text::HEIGHT_RANGE_M;
        let t_max = crate::text::MAX_GPS_TIME_S;
        let in_range = (0.0..=t_max).contains(&v[0]) && (h0..=h1).contains(&v[3]);
        if sum.is_nan() || !plausible(&v) || !in_range {
            let field = v.iter().position(|x| !x.is_finite());
            let found = match field {
                Some(k) => format!("{} = {}", FIELDS[k], v[k]),
                None if !in_range => format!("time {} s, alt {} m", v[0], v[3]),
                None => format!("lat {} rad, lon {} rad", v[1], v[2]),
            };
            bad_record(
                path,
                at,
                format!(
                    "finite values, |lat| ≤ π/2 and |lon| ≤ 2π rad, time 0 … {t_max} s, alt {h0} … {h1} m"
                ),
                found,
                options.lenient,
                stats,
            )?;
            stats.bad_lines += 1;
            continue;
        }
        if !time_order(*prev, v[0], path, at, options.lenient, stats)? {
            continue;
        }
        *prev = v[0];
        out.push(ReferenceEpoch {
            time_s: v[0],
            lat_rad: v[1],
            lon_rad: v[2],
            alt_m: v[3],
            vel_mps: [v[4], v[5], v[6]],
            roll_rad: v[7],
            pitch_rad: v[8],
            heading_rad: v[9],
            wander_rad: v[10],
            accel_mps2: [v[11], v[12], v[13]],
            rate_rad_s: [v[14], v[15], v[16]],
        });
    }
    Ok(())
}

fn finish(
    out: Vec<ReferenceEpoch>,
    mut stats: ParseStats,
    path: &Path,
) -> Result<(Vec<ReferenceEpoch>, ParseStats)> {
    if out.is_empty() {
        return Err(trasse_core::Error::parse(
            trasse_core::Location::file(path),
            "at least one usable 136-byte SBET record (every record was skipped as bad)",
            None,
        ));
    }
    stats.records = out.len() as u64;
    Ok((out, stats))
}

#[inline]
fn plausible(v: &[f64; 17]) -> bool {
    v[1].abs() <= std::f64::consts::FRAC_PI_2 + 1e-9 && v[2].abs() <= std::f64::consts::TAU + 1e-9
}

const FIELDS: [&str; 17] = [
    "time", "lat", "lon", "alt", "vx", "vy", "vz", "roll", "pitch", "heading", "wander", "ax", "ay", "az",
    "wx", "wy", "wz",
];

/// Encodes epochs as SBET records (for tests, benchmarks and the simulator).
pub fn encode_sbet(epochs: &[ReferenceEpoch]) -> Vec<u8> {
    let mut out = Vec::with_capacity(epochs.len() * RECORD_BYTES);
    for e in epochs {
        let v = [
            e.time_s,
            e.lat_rad,
            e.lon_rad,
            e.alt_m,
            e.vel_mps[0],
            e.vel_mps[1],
            e.vel_mps[2],
            e.roll_rad,
            e.pitch_rad,
            e.heading_rad,
            e.wander_rad,
            e.accel_mps2[0],
            e.accel_mps2[1],
            e.accel_mps2[2],
            e.rate_rad_s[0],
            e.rate_rad_s[1],
            e.rate_rad_s[2],
        ];
        for x in v {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out
}

/// The SBET importer.
pub struct SbetImporter;

impl Importer for SbetImporter {
    fn name(&self) -> &'static str {
        "sbet"
    }
    fn description(&self) -> &'static str {
        "Applanix SBET*.OUT reference trajectory (136-byte LE records of 17 f64)"
    }
    fn matches(&self, file_name: &str) -> bool {
        pattern_matches(file_name, "sbet", ".out")
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let (recs, stats) = read_sbet(path, options)?;
        Ok((Imported::Reference(recs), stats.to_report()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An epoch with every field distinct, so a field-order mistake shows.
    pub(crate) fn epoch(t: f64) -> ReferenceEpoch {
        ReferenceEpoch {
            time_s: t,
            lat_rad: 0.85,
            lon_rad: 0.16,
            alt_m: 300.0,
            vel_mps: [1.0, 2.0, 3.0],
            roll_rad: 0.01,
            pitch_rad: 0.02,
            heading_rad: 1.5,
            wander_rad: 0.0,
            accel_mps2: [0.1, 0.2, 9.8],
            rate_rad_s: [0.001, 0.002, 0.003],
        }
    }

    #[test]
    fn records_round_trip_field_by_field() {
        let data = encode_sbet(&[epoch(1.0), epoch(1.005)]);
        let (r, s) = parse_sbet(&data, Path::new("SBET1.OUT"), &Default::default()).unwrap();
        assert_eq!(s.records, 2);
        assert_eq!(r[1], epoch(1.005));
        // Field 9 (0-based) is the heading, at byte 72 of the record.
        assert_eq!(f64_at(&data, 72), 1.5);
    }

    #[test]
    fn streamed_file_reads_like_the_file_in_memory() {
        // 10 000 records (1.36 MB) span two read chunks; a bad one lies in the second.
        let mut epochs: Vec<ReferenceEpoch> = (0..10_000).map(|i| epoch(1.0 + 0.005 * i as f64)).collect();
        epochs[9_000].lat_rad = f64::NAN;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("SBET1.OUT");
        let mut data = encode_sbet(&epochs);
        std::fs::write(&path, &data).unwrap();
        let strict = ImportOptions::default();
        let e_mem = parse_sbet(&data, &path, &strict).unwrap_err().to_string();
        assert_eq!(read_sbet(&path, &strict).unwrap_err().to_string(), e_mem);
        assert!(e_mem.contains(&format!("(byte {})", 9_000 * RECORD_BYTES)), "{e_mem}");
        let lenient = ImportOptions { lenient: true };
        data.extend_from_slice(&[0; 7]);
        std::fs::write(&path, &data).unwrap();
        let (mem, mem_stats) = parse_sbet(&data, &path, &lenient).unwrap();
        let (file, file_stats) = read_sbet(&path, &lenient).unwrap();
        assert_eq!((mem.len(), mem_stats.bad_lines), (9_999, 2));
        assert_eq!(file, mem);
        assert_eq!(file_stats.problems, mem_stats.problems);
        assert_eq!((file_stats.records, file_stats.bad_lines), (mem_stats.records, mem_stats.bad_lines));
        let e = read_sbet(&dir.path().join("missing.OUT"), &strict).unwrap_err().to_string();
        assert!(e.contains("missing.OUT"), "{e}");
    }

    #[test]
    fn size_not_a_multiple_and_nan_are_rejected_with_offsets() {
        let mut data = encode_sbet(&[epoch(1.0)]);
        data.push(0);
        let e = parse_sbet(&data, Path::new("SBET1.OUT"), &Default::default()).unwrap_err().to_string();
        assert!(e.starts_with("SBET1.OUT (byte 136): expected a whole 136-byte record"), "{e}");
        let mut bad = epoch(2.0);
        bad.vel_mps[2] = f64::INFINITY;
        let data = encode_sbet(&[epoch(1.0), bad]);
        let e = parse_sbet(&data, Path::new("SBET1.OUT"), &Default::default()).unwrap_err().to_string();
        assert!(e.contains("(byte 136)") && e.contains("vz = inf"), "{e}");
        let e = parse_sbet(&[], Path::new("SBET1.OUT"), &Default::default()).unwrap_err().to_string();
        assert!(e.contains("at least one 136-byte record"), "{e}");
    }
}
