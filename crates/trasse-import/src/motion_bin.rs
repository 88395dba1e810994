//! MotionPak IMU logged by INTDAQ, binary `MOTION*.BIN` (see `formats/motion.md`):
//! consecutive 36-byte little-endian records, `t` as f64 then `wx wy wz ax ay az temp`
//! as f32, the units of the ASCII file. No header.

use crate::binary::{bad_record, records_in_memory, records_of_file, time_order};
use crate::discover::pattern_matches;
use crate::text::ParseStats;
use std::path::Path;
use trasse_core::error::Result;
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};
use trasse_core::stream::ImuSample;

/// Bytes per INTDAQ binary record.
pub const RECORD_BYTES: usize = 36;

/// Parses an INTDAQ binary file held in memory (`path` names it in errors).
pub fn parse_motion_bin(
    data: &[u8],
    path: &Path,
    options: &ImportOptions,
) -> Result<(Vec<ImuSample>, ParseStats)> {
    let mut prev = f64::NEG_INFINITY;
    let (out, stats) =
        records_in_memory(data, path, RECORD_BYTES, options.lenient, |run, at, stats, out| {
            parse_records(run, at, path, options, stats, &mut prev, out)
        })?;
    finish(out, stats, path)
}

/// [`parse_motion_bin`] of the file at `path`, read in cache-sized runs of records
/// instead of into one buffer of the file's size (same samples, statistics and errors).
pub fn read_motion_bin(path: &Path, options: &ImportOptions) -> Result<(Vec<ImuSample>, ParseStats)> {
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
    out: &mut Vec<ImuSample>,
) -> Result<()> {
    for (i, r) in data.chunks_exact(RECORD_BYTES).enumerate() {
        let at = offset + i * RECORD_BYTES;
        // A fixed-size view: every field offset is checked at compile time.
        let Ok(r) = <&[u8; RECORD_BYTES]>::try_from(r) else { continue };
        let t = f64::from_le_bytes([r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7]]);
        let f = |k: usize| f32::from_le_bytes([r[k], r[k + 1], r[k + 2], r[k + 3]]);
        let c = [f(8), f(12), f(16), f(20), f(24), f(28), f(32)];
        // NaN/∞ have an all-ones exponent; testing the bits of all channels at once is
        // branch-free, so only bad records pay for the detailed message.
        let exp_all_ones = c.iter().fold(false, |acc, v| acc | (v.to_bits() & 0x7f80_0000 == 0x7f80_0000));
        if exp_all_ones || !t.is_finite() {
            bad_record(
                path,
                at,
                "finite values in every field of the record".into(),
                format!("t {t}, channels {c:?}"),
                options.lenient,
                stats,
            )?;
            stats.bad_lines += 1;
            continue;
        }
        if t.abs() > crate::text::MAX_PC_TIME_S {
            let expected = format!("a PC time within ±{} s", crate::text::MAX_PC_TIME_S);
            bad_record(path, at, expected, format!("t {t}"), options.lenient, stats)?;
            stats.bad_lines += 1;
            continue;
        }
        if !time_order(*prev, t, path, at, options.lenient, stats)? {
            continue;
        }
        *prev = t;
        out.push(ImuSample {
            pc_time_s: t,
            time_s: f64::NAN,
            rate_deg_s: [f64::from(c[0]), f64::from(c[1]), f64::from(c[2])],
            accel_mps2: [f64::from(c[3]), f64::from(c[4]), f64::from(c[5])],
            temp_c: f64::from(c[6]),
        });
    }
    Ok(())
}

fn finish(out: Vec<ImuSample>, mut stats: ParseStats, path: &Path) -> Result<(Vec<ImuSample>, ParseStats)> {
    if out.is_empty() {
        return Err(trasse_core::Error::parse(
            trasse_core::Location::file(path),
            "at least one usable 36-byte IMU record (every record was skipped as bad)",
            None,
        ));
    }
    stats.records = out.len() as u64;
    Ok((out, stats))
}

/// Encodes samples as INTDAQ binary records (PC time; for tests, benchmarks and the simulator).
pub fn encode_motion_bin(samples: &[ImuSample]) -> Vec<u8> {
    let mut out = Vec::with_capacity(samples.len() * RECORD_BYTES);
    for s in samples {
        out.extend_from_slice(&s.pc_time_s.to_le_bytes());
        for v in s.rate_deg_s.iter().chain(&s.accel_mps2).chain(std::iter::once(&s.temp_c)) {
            out.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    out
}

/// The INTDAQ binary importer.
pub struct MotionBinImporter;

impl Importer for MotionBinImporter {
    fn name(&self) -> &'static str {
        "motion-bin"
    }
    fn description(&self) -> &'static str {
        "MotionPak IMU, INTDAQ binary MOTION*.BIN (36-byte LE records: f64 t + 7 f32)"
    }
    fn matches(&self, file_name: &str) -> bool {
        pattern_matches(file_name, "motion", ".bin")
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let (recs, stats) = read_motion_bin(path, options)?;
        Ok((Imported::Imu(recs), stats.to_report()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64) -> ImuSample {
        ImuSample {
            pc_time_s: t,
            time_s: f64::NAN,
            rate_deg_s: [0.5, -0.25, 0.125],
            accel_mps2: [0.1, 0.2, -9.75],
            temp_c: 22.5,
        }
    }

    #[test]
    fn round_trip_of_exactly_representable_values() {
        let data = encode_motion_bin(&[sample(0.01), sample(0.02)]);
        assert_eq!(data.len(), 72);
        let (r, s) = parse_motion_bin(&data, Path::new("MOTION1.BIN"), &Default::default()).unwrap();
        assert_eq!(s.records, 2);
        assert_eq!(r[1].pc_time_s, 0.02);
        assert_eq!(r[1].rate_deg_s, [0.5, -0.25, 0.125]);
        assert_eq!(r[1].accel_mps2[2], -9.75);
        assert_eq!(r[1].temp_c, 22.5);
    }

    #[test]
    fn partial_record_names_its_offset_and_lenient_counts_it() {
        let mut data = encode_motion_bin(&[sample(0.01), sample(0.02)]);
        data.extend_from_slice(&[1, 2, 3, 4, 5]);
        let p = Path::new("MOTION1.BIN");
        let e = parse_motion_bin(&data, p, &Default::default()).unwrap_err().to_string();
        assert_eq!(
            e,
            "MOTION1.BIN (byte 72): expected a whole 36-byte record (file size 77 is not a multiple of 36), \
             found 5 trailing bytes"
        );
        let (r, s) = parse_motion_bin(&data, p, &ImportOptions { lenient: true }).unwrap();
        assert_eq!((r.len(), s.bad_lines), (2, 1));
    }

    #[test]
    fn a_pc_time_no_clock_reaches_names_its_record() {
        let data = encode_motion_bin(&[sample(0.01), sample(1e300), sample(0.03)]);
        let p = Path::new("MOTION1.BIN");
        let e = parse_motion_bin(&data, p, &Default::default()).unwrap_err().to_string();
        assert!(e.starts_with("MOTION1.BIN (byte 36): expected a PC time within ±10000000000 s"), "{e}");
        let (r, s) = parse_motion_bin(&data, p, &ImportOptions { lenient: true }).unwrap();
        assert_eq!((r.len(), s.bad_lines), (2, 1));
    }

    #[test]
    fn streamed_file_reads_like_the_file_in_memory() {
        // 40 000 records (1.44 MB) span two read chunks; a backward time lies in the second.
        let mut samples: Vec<ImuSample> = (0..40_000).map(|i| sample(0.01 * (i + 1) as f64)).collect();
        samples[35_000].pc_time_s = 1.0;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("MOTION1.BIN");
        let data = encode_motion_bin(&samples);
        std::fs::write(&path, &data).unwrap();
        let strict = ImportOptions::default();
        let e_mem = parse_motion_bin(&data, &path, &strict).unwrap_err().to_string();
        assert_eq!(read_motion_bin(&path, &strict).unwrap_err().to_string(), e_mem);
        assert!(e_mem.contains(&format!("byte {}", 35_000 * RECORD_BYTES)), "{e_mem}");
        let lenient = ImportOptions { lenient: true };
        let (mem, mem_stats) = parse_motion_bin(&data, &path, &lenient).unwrap();
        let (file, file_stats) = read_motion_bin(&path, &lenient).unwrap();
        assert_eq!((mem.len(), mem_stats.backward_times), (39_999, 1));
        // NaN ≠ NaN (`time_s` before synchronisation): compare the parsed fields.
        let fields = |v: &[ImuSample]| -> Vec<[f64; 8]> {
            v.iter()
                .map(|s| {
                    let (r, a) = (s.rate_deg_s, s.accel_mps2);
                    [s.pc_time_s, r[0], r[1], r[2], a[0], a[1], a[2], s.temp_c]
                })
                .collect()
        };
        assert_eq!(fields(&file), fields(&mem));
        assert_eq!(file_stats.problems, mem_stats.problems);
        assert_eq!((file_stats.records, file_stats.backward_times), (mem_stats.records, 1));
    }

    #[test]
    fn nan_and_backward_time_are_errors_with_offsets() {
        let mut bad = sample(0.02);
        bad.accel_mps2[1] = f64::NAN;
        let data = encode_motion_bin(&[sample(0.01), bad]);
        let e = parse_motion_bin(&data, Path::new("M.BIN"), &Default::default()).unwrap_err().to_string();
        assert!(e.starts_with("M.BIN (byte 36): expected finite values"), "{e}");
        let data = encode_motion_bin(&[sample(0.02), sample(0.01), sample(0.03)]);
        let e = parse_motion_bin(&data, Path::new("M.BIN"), &Default::default()).unwrap_err().to_string();
        assert!(e.contains("byte 36") && e.contains("backward"), "{e}");
        let (r, s) = parse_motion_bin(&data, Path::new("M.BIN"), &ImportOptions { lenient: true }).unwrap();
        assert_eq!((r.len(), s.backward_times), (2, 1));
        assert!(parse_motion_bin(&[], Path::new("M.BIN"), &Default::default()).is_err());
    }
}
