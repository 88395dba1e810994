//! Writing a drive: every file goes into a staging directory beside the output
//! directory and moves into place only when all files were written, so an error never
//! leaves a half-written drive.

use crate::SimError;
use std::fmt;
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Buffer size of the file writers, bytes.
const BUF_BYTES: usize = 1 << 16;

/// One file of a written drive and how much it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenFile {
    /// File name inside the drive directory, e.g. `AUTO1.DAT`.
    pub name: String,
    /// Number of records (binary and ASCII logs), lines or sentences it holds.
    pub records: u64,
    /// What `records` counts: `records`, `lines` or `sentences`.
    pub unit: &'static str,
    /// Further counts (e.g. `("GGA", n)`, `("channel 2 events", n)`, `("lost", n)`).
    pub parts: Vec<(String, u64)>,
    /// File size, bytes.
    pub bytes: u64,
}

impl WrittenFile {
    /// A further count by name.
    pub fn part(&self, name: &str) -> Option<u64> {
        self.parts.iter().find(|(n, _)| n == name).map(|&(_, c)| c)
    }
}

/// What [`crate::simulate_drive`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveSummary {
    /// The drive directory.
    pub out_dir: PathBuf,
    /// The files, in writing order.
    pub files: Vec<WrittenFile>,
    /// GPS week of the times.
    pub gps_week: u16,
    /// GPS seconds of week at the start of the logs.
    pub start_time_s: f64,
    /// Duration of the logs, s.
    pub duration_s: f64,
    /// Distance driven along the alignment (grid), m.
    pub distance_m: f64,
}

impl DriveSummary {
    /// The entry of a file by name.
    pub fn file(&self, name: &str) -> Option<&WrittenFile> {
        self.files.iter().find(|f| f.name == name)
    }
    /// Number of records/lines/sentences of a file by name.
    pub fn records(&self, name: &str) -> Option<u64> {
        self.file(name).map(|f| f.records)
    }
}

impl fmt::Display for DriveSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "drive {}: GPS week {}, {:.1} s from {:.3} s of week, {:.1} m driven",
            self.out_dir.display(),
            self.gps_week,
            self.duration_s,
            self.start_time_s,
            self.distance_m
        )?;
        for file in &self.files {
            write!(f, "  {:<14} {:>9} {:<9} {:>10} bytes", file.name, file.records, file.unit, file.bytes)?;
            if !file.parts.is_empty() {
                let parts: Vec<String> = file.parts.iter().map(|(n, c)| format!("{n} {c}")).collect();
                write!(f, "  ({})", parts.join(", "))?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

/// Why writing one file failed.
#[derive(Debug)]
pub(crate) enum WriteError {
    /// The file system.
    Io(std::io::Error),
    /// A conversion (CRS) while computing the content.
    Core(trasse_core::Error),
}

impl From<std::io::Error> for WriteError {
    fn from(e: std::io::Error) -> Self {
        WriteError::Io(e)
    }
}

impl From<trasse_core::Error> for WriteError {
    fn from(e: trasse_core::Error) -> Self {
        WriteError::Core(e)
    }
}

/// A staging directory collecting the files of one drive.
pub(crate) struct Staging {
    dir: PathBuf,
    files: Vec<WrittenFile>,
    committed: bool,
}

impl Staging {
    /// A fresh staging directory beside `out_dir`.
    pub fn new(out_dir: &Path) -> Result<Self, SimError> {
        let parent = match out_dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        fs::create_dir_all(&parent).map_err(|e| SimError::io(&parent, e))?;
        let base =
            out_dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "drive".into());
        let dir = parent.join(format!(".{base}.{}.staging", std::process::id()));
        if dir.exists() {
            fs::remove_dir_all(&dir).map_err(|e| SimError::io(&dir, e))?;
        }
        fs::create_dir(&dir).map_err(|e| SimError::io(&dir, e))?;
        Ok(Staging { dir, files: Vec::new(), committed: false })
    }

    /// Writes one file with `write`, which returns `(records, unit, parts)`.
    pub fn write<F>(&mut self, name: &str, write: F) -> Result<(), SimError>
    where
        F: FnOnce(&mut BufWriter<File>) -> Result<(u64, &'static str, Vec<(String, u64)>), WriteError>,
    {
        let path = self.dir.join(name);
        let file = File::create(&path).map_err(|e| SimError::io(&path, e))?;
        let mut w = BufWriter::with_capacity(BUF_BYTES, file);
        let (records, unit, parts) = write(&mut w).map_err(|e| match e {
            WriteError::Io(e) => SimError::io(&path, e),
            WriteError::Core(e) => SimError::Core(e),
        })?;
        w.flush().map_err(|e| SimError::io(&path, e))?;
        drop(w);
        let bytes = fs::metadata(&path).map_err(|e| SimError::io(&path, e))?.len();
        self.files.push(WrittenFile { name: name.to_string(), records, unit, parts, bytes });
        Ok(())
    }

    /// Moves the files into `out_dir` (created when missing; files of the same name are
    /// replaced) and returns what was written.
    pub fn commit(mut self, out_dir: &Path) -> Result<Vec<WrittenFile>, SimError> {
        if !out_dir.exists() {
            fs::rename(&self.dir, out_dir).map_err(|e| SimError::io(out_dir, e))?;
        } else {
            if !out_dir.is_dir() {
                return Err(SimError::io(
                    out_dir,
                    std::io::Error::new(std::io::ErrorKind::AlreadyExists, "exists and is not a directory"),
                ));
            }
            for f in &self.files {
                let target = out_dir.join(&f.name);
                fs::rename(self.dir.join(&f.name), &target).map_err(|e| SimError::io(&target, e))?;
            }
            let _ = fs::remove_dir_all(&self.dir);
        }
        self.committed = true;
        Ok(std::mem::take(&mut self.files))
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.dir);
        }
    }
}

/// Counts lines written through it (for text files whose record count is their line count).
pub(crate) fn count_lines(text: &str) -> u64 {
    text.lines().count() as u64
}

/// Writes a whole text and returns its line count.
pub(crate) fn write_text(w: &mut impl Write, text: &str) -> std::io::Result<u64> {
    w.write_all(text.as_bytes())?;
    Ok(count_lines(text))
}
