//! Finding a drive's files by the contract's default name patterns (case-insensitive,
//! `*` = digits) when `drive.toml` does not name them.

use std::path::{Path, PathBuf};
use trasse_core::error::{Error, Result};

/// Whether `file_name` is `prefix`, then only ASCII digits (possibly none), then
/// `suffix`, compared without regard to ASCII case (`AUTO*.DAT` = `("auto", ".dat")`).
pub fn pattern_matches(file_name: &str, prefix: &str, suffix: &str) -> bool {
    let (n, p, s) = (file_name.as_bytes(), prefix.as_bytes(), suffix.as_bytes());
    n.len() >= p.len() + s.len()
        && n[..p.len()].eq_ignore_ascii_case(p)
        && n[n.len() - s.len()..].eq_ignore_ascii_case(s)
        && n[p.len()..n.len() - s.len()].iter().all(u8::is_ascii_digit)
}

/// Whether `file_name` ends with `suffix` (any stem), ignoring ASCII case (`*.NMEA`).
pub fn suffix_matches(file_name: &str, suffix: &str) -> bool {
    let (n, s) = (file_name.as_bytes(), suffix.as_bytes());
    n.len() > s.len() && n[n.len() - s.len()..].eq_ignore_ascii_case(s)
}

/// The drive files by stream, each optional: what discovery found, the same shape as
/// drive.toml `[files]`.
pub type DriveFiles = crate::manifest::FilesSection;

/// The stream kinds and their patterns `(prefix, suffixes)`; an empty prefix means
/// "any stem" (the NMEA pattern).
const PATTERNS: [(&str, &str, &[&str]); 7] = [
    ("abs", "auto", &[".dat"]),
    ("abs_time", "time", &[".raw"]),
    ("imu", "motion", &[".txt", ".bin"]),
    ("imu_events", "mpevent", &[".txt"]),
    ("pos_events", "posevent", &[".txt"]),
    ("reference", "sbet", &[".out"]),
    ("gnss", "", &[".nmea"]),
];

/// Scans `dir` (not recursively) for the default name patterns. Two files matching
/// the same pattern are an error naming both: which one is meant must be said in
/// `drive.toml` `[files]`, never guessed.
pub fn discover(dir: &Path) -> Result<DriveFiles> {
    let (files, ambiguous) = scan(dir)?;
    match ambiguous.first() {
        None => Ok(files),
        Some((kind, names)) => Err(ambiguity(dir, kind, names)),
    }
}

/// The error for several files matching the `kind` pattern.
pub(crate) fn ambiguity(dir: &Path, kind: &str, names: &str) -> Error {
    Error::invalid(
        format!("drive {}", dir.display()),
        format!(
            "several files match the {kind} pattern ({names}); name one in drive.toml [files] {kind} = \"…\""
        ),
    )
}

/// The unambiguous matches, and per ambiguous kind the names that matched.
pub(crate) fn scan(dir: &Path) -> Result<(DriveFiles, Vec<(&'static str, String)>)> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut names: Vec<String> = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        if entry.path().is_file() {
            if let Some(n) = entry.file_name().to_str() {
                names.push(n.to_string());
            }
        }
    }
    names.sort();
    let mut files = DriveFiles::default();
    let mut ambiguous = Vec::new();
    for (kind, prefix, suffixes) in PATTERNS {
        let hits: Vec<&String> = names
            .iter()
            .filter(|n| {
                suffixes.iter().any(|s| {
                    if prefix.is_empty() {
                        suffix_matches(n, s)
                    } else {
                        pattern_matches(n, prefix, s)
                    }
                })
            })
            .collect();
        let found = match hits.as_slice() {
            [] => None,
            [one] => Some(dir.join(one)),
            many => {
                ambiguous.push((kind, many.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")));
                None
            }
        };
        *files.slot(kind) = found;
    }
    Ok((files, ambiguous))
}

impl DriveFiles {
    /// The entry of a stream kind (`abs`, `abs_time`, `imu`, `imu_events`,
    /// `pos_events`, `reference`, `gnss`).
    pub(crate) fn slot(&mut self, kind: &str) -> &mut Option<PathBuf> {
        match kind {
            "abs" => &mut self.abs,
            "abs_time" => &mut self.abs_time,
            "imu" => &mut self.imu,
            "imu_events" => &mut self.imu_events,
            "pos_events" => &mut self.pos_events,
            "reference" => &mut self.reference,
            _ => &mut self.gnss,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_are_case_insensitive_and_digits_only() {
        assert!(pattern_matches("AUTO1.DAT", "auto", ".dat"));
        assert!(pattern_matches("auto12.dat", "auto", ".dat"));
        assert!(pattern_matches("Auto.Dat", "auto", ".dat"));
        assert!(!pattern_matches("AUTOX.DAT", "auto", ".dat"));
        assert!(!pattern_matches("AUTO1.DAT.bak", "auto", ".dat"));
        assert!(suffix_matches("gps1.nmea", ".nmea") && suffix_matches("X.NMEA", ".nmea"));
        assert!(!suffix_matches(".nmea", ".nmea"));
    }

    #[test]
    fn discovery_finds_each_stream_and_refuses_ambiguity() {
        let dir = tempfile::tempdir().unwrap();
        for n in ["AUTO1.DAT", "motion1.bin", "SBET1.OUT", "gps.NMEA", "notes.txt"] {
            std::fs::write(dir.path().join(n), b"").unwrap();
        }
        let f = discover(dir.path()).unwrap();
        assert_eq!(f.abs.as_deref(), Some(dir.path().join("AUTO1.DAT").as_path()));
        assert_eq!(f.imu.as_deref(), Some(dir.path().join("motion1.bin").as_path()));
        assert!(f.gnss.is_some() && f.reference.is_some() && f.pos_events.is_none());
        std::fs::write(dir.path().join("MOTION1.TXT"), b"").unwrap();
        let e = discover(dir.path()).unwrap_err().to_string();
        assert!(e.contains("MOTION1.TXT, motion1.bin") && e.contains("[files] imu"), "{e}");
    }
}
