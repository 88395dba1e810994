//! MotionPak IMU logged by INTDAQ, ASCII `MOTION*.TXT` (see `formats/motion.md`): 8
//! columns `t wx wy wz ax ay az temp`, PC time in s, rates in deg/s, specific force
//! in m/s², temperature in °C. Times are PC times; `time_s` stays `NaN` until the
//! drive's time fit ([`crate::sync`]) gives GPS time.

use crate::discover::pattern_matches;
use crate::text::{floats, parse_lines, read_file, ParseStats};
use std::path::Path;
use trasse_core::error::Result;
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};
use trasse_core::stream::ImuSample;

const WHAT: [&str; 8] = [
    "PC time in seconds (column 1)",
    "angular rate wx in deg/s (column 2)",
    "angular rate wy in deg/s (column 3)",
    "angular rate wz in deg/s (column 4)",
    "specific force ax in m/s² (column 5)",
    "specific force ay in m/s² (column 6)",
    "specific force az in m/s² (column 7)",
    "temperature in °C (column 8)",
];

/// Parses an INTDAQ ASCII file held in memory (`path` names it in errors).
pub fn parse_motion_txt(
    data: &[u8],
    path: &Path,
    options: &ImportOptions,
) -> Result<(Vec<ImuSample>, ParseStats)> {
    let parse = |line: &[u8]| {
        floats::<8>(line, &WHAT).and_then(|v| crate::text::check_pc_time(v[0], line, WHAT[0]).map(|_| v)).map(
            |v| ImuSample {
                pc_time_s: v[0],
                time_s: f64::NAN,
                rate_deg_s: [v[1], v[2], v[3]],
                accel_mps2: [v[4], v[5], v[6]],
                temp_c: v[7],
            },
        )
    };
    // A record line is ~70 bytes; reserving avoids regrowth on large files.
    parse_lines(data, path, options, 64, "IMU record (8 columns: t wx wy wz ax ay az temp)", parse, |s| {
        s.pc_time_s
    })
}

/// The INTDAQ ASCII importer.
pub struct MotionTxtImporter;

impl Importer for MotionTxtImporter {
    fn name(&self) -> &'static str {
        "motion-txt"
    }
    fn description(&self) -> &'static str {
        "MotionPak IMU, INTDAQ ASCII MOTION*.TXT (PC time, deg/s, m/s², °C)"
    }
    fn matches(&self, file_name: &str) -> bool {
        pattern_matches(file_name, "motion", ".txt")
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let data = read_file(path)?;
        let (recs, stats) = parse_motion_txt(&data, path, options)?;
        Ok((Imported::Imu(recs), stats.to_report()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_sample_parses_in_units() {
        let text = "0.0100 0.13173 -0.11694 -0.10717 -0.37759 0.01393 -9.89282 22.17280\r\n\
                    0.0200\t0.1 0.2 0.3 0.4 0.5 -9.8 22.2\n";
        let (r, s) =
            parse_motion_txt(text.as_bytes(), Path::new("MOTION1.TXT"), &Default::default()).unwrap();
        assert_eq!(s.records, 2);
        assert_eq!(r[0].pc_time_s, 0.01);
        assert_eq!(r[0].rate_deg_s, [0.13173, -0.11694, -0.10717]);
        assert_eq!(r[0].accel_mps2, [-0.37759, 0.01393, -9.89282]);
        assert_eq!(r[0].temp_c, 22.1728);
        assert!(r[1].time_s.is_nan());
    }

    #[test]
    fn errors_name_the_column() {
        let p = Path::new("MOTION1.TXT");
        let o = ImportOptions::default();
        let e = parse_motion_txt(b"0.01 1 2 3 4 5 NaN 7\n", p, &o).unwrap_err().to_string();
        assert_eq!(e, "MOTION1.TXT:1 (byte 0): expected specific force az in m/s² (column 7), found NaN");
        let e = parse_motion_txt(b"0.01 1 2 3 4 5 6 7 8\n", p, &o).unwrap_err().to_string();
        assert!(e.ends_with("expected 8 whitespace-separated columns, found 9"), "{e}");
        let e = parse_motion_txt(b"0.01 1 2 3 4 5 6\n", p, &o).unwrap_err().to_string();
        assert!(e.ends_with("found 7"), "{e}");
        let e = parse_motion_txt(b"0.02 1 2 3 4 5 6 7\n0.02 1 2 3 4 5 6 7\n", p, &o).unwrap_err().to_string();
        assert!(e.contains("duplicated"), "{e}");
    }
}
