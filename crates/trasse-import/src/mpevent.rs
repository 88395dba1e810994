//! IMU sync pulses `MPEVENT*.TXT` (see `formats/mpevent.md`): one PC time per line,
//! the moments INTDAQ sent a sync pulse to the Applanix system, on the clock of the
//! MOTION file's `t`. Pulse k here is event k of the configured POSEVENT channel.

use crate::discover::pattern_matches;
use crate::text::{floats, parse_lines, read_file, ParseStats};
use std::path::Path;
use trasse_core::error::Result;
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};

/// Parses an `MPEVENT*.TXT` file held in memory: the PC times in s.
pub fn parse_mpevent(data: &[u8], path: &Path, options: &ImportOptions) -> Result<(Vec<f64>, ParseStats)> {
    const WHAT: &str = "PC time of a sync pulse in seconds";
    let parse =
        |line: &[u8]| floats::<1>(line, &[WHAT]).and_then(|[t]| crate::text::check_pc_time(t, line, WHAT));
    parse_lines(data, path, options, 8, "sync pulse time", parse, |t| *t)
}

/// The `MPEVENT*.TXT` importer.
pub struct MpEventImporter;

impl Importer for MpEventImporter {
    fn name(&self) -> &'static str {
        "mpevent"
    }
    fn description(&self) -> &'static str {
        "IMU sync pulses MPEVENT*.TXT (one PC time per line)"
    }
    fn matches(&self, file_name: &str) -> bool {
        pattern_matches(file_name, "mpevent", ".txt")
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let data = read_file(path)?;
        let (t, stats) = parse_mpevent(&data, path, options)?;
        Ok((Imported::ImuEvents(t), stats.to_report()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_time_per_line() {
        let (t, _) =
            parse_mpevent(b"# pulses\n1.5\n2.5\r\n", Path::new("MPEVENT1.TXT"), &Default::default()).unwrap();
        assert_eq!(t, vec![1.5, 2.5]);
        let e = parse_mpevent(b"1.5 2\n", Path::new("MPEVENT1.TXT"), &Default::default()).unwrap_err();
        assert!(e.to_string().ends_with("expected 1 whitespace-separated columns, found 2"), "{e}");
    }
}
