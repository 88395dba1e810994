//! Opening input files safely: only regular files (a drive folder that names
//! `/dev/zero`, a FIFO or a directory as one of its inputs is refused at once instead of
//! being read until memory runs out), each kind with a size limit, and the error naming
//! the file and what was expected. Every reader that takes a whole file goes through
//! [`read_input`] or [`open_input`].

use crate::error::{Error, Location, Result};
use std::io::Read as _;
use std::path::Path;

/// What an input file is, for its size limit and error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// A TOML settings file (`drive.toml`, `van.toml`).
    Settings,
    /// A sensor log of a drive (ABS, IMU, events, NMEA, SBET, comma2k19 arrays).
    Log,
    /// An alignment file (LandXML, JSON alignment model).
    Alignment,
    /// A trajectory CSV.
    Trajectory,
}

impl InputKind {
    /// The largest file of this kind that is read, bytes. Settings are a few hundred
    /// bytes; a 60-minute drive's largest log (100 Hz ASCII IMU) is about 40 MB, so the
    /// log limit leaves room for days of logging and still refuses a runaway file.
    pub const fn max_bytes(self) -> u64 {
        match self {
            InputKind::Settings => 1 << 20,
            InputKind::Log => 8 << 30,
            InputKind::Alignment => 512 << 20,
            InputKind::Trajectory => 4 << 30,
        }
    }

    /// The kind as words for messages.
    pub const fn what(self) -> &'static str {
        match self {
            InputKind::Settings => "settings file",
            InputKind::Log => "log file",
            InputKind::Alignment => "alignment file",
            InputKind::Trajectory => "trajectory file",
        }
    }
}

/// Bytes as `12.3 MiB` for messages.
fn size_text(bytes: u64) -> String {
    const MIB: f64 = (1u64 << 20) as f64;
    if bytes >= 1 << 30 {
        format!("{:.1} GiB", bytes as f64 / (MIB * 1024.0))
    } else {
        format!("{:.1} MiB", bytes as f64 / MIB)
    }
}

/// What a non-regular file is, for the error message.
fn file_type_text(ft: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if ft.is_fifo() {
            return "a named pipe";
        }
        if ft.is_char_device() {
            return "a character device";
        }
        if ft.is_block_device() {
            return "a block device";
        }
        if ft.is_socket() {
            return "a socket";
        }
    }
    if ft.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Checks that `path` is a regular file (symbolic links followed) of at most
/// `kind.max_bytes()`; returns its size. A missing file is an I/O error (not found),
/// anything else that is wrong a [`Error::Parse`] naming the file.
pub fn check_input(path: &Path, kind: InputKind) -> Result<u64> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if !meta.is_file() {
        return Err(Error::parse(
            Location::file(path),
            format!("a regular file as {} {}", article(kind.what()), kind.what()),
            Some(file_type_text(&meta.file_type()).to_string()),
        ));
    }
    let max = kind.max_bytes();
    if meta.len() > max {
        return Err(Error::parse(
            Location::file(path),
            format!("a {} of at most {}", kind.what(), size_text(max)),
            Some(format!("{} ({} bytes)", size_text(meta.len()), meta.len())),
        ));
    }
    Ok(meta.len())
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// Opens `path` for reading after [`check_input`]; with its size.
pub fn open_input(path: &Path, kind: InputKind) -> Result<(std::fs::File, u64)> {
    let len = check_input(path, kind)?;
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    Ok((f, len))
}

/// The whole of `path` in memory, after [`check_input`]. Reading stops at the limit
/// even when the file grows while it is read.
pub fn read_input(path: &Path, kind: InputKind) -> Result<Vec<u8>> {
    let (f, len) = open_input(path, kind)?;
    let max = kind.max_bytes();
    let mut out = Vec::with_capacity(usize::try_from(len).unwrap_or(0));
    f.take(max + 1).read_to_end(&mut out).map_err(|e| Error::io(path, e))?;
    if out.len() as u64 > max {
        return Err(Error::parse(
            Location::file(path),
            format!("a {} of at most {}", kind.what(), size_text(max)),
            Some("a file that grew past the limit while it was read".into()),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_files_are_read_and_others_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("van.toml");
        std::fs::write(&f, b"[vehicle]\n").unwrap();
        assert_eq!(read_input(&f, InputKind::Settings).unwrap(), b"[vehicle]\n");
        let e = read_input(dir.path(), InputKind::Settings).unwrap_err().to_string();
        assert!(e.contains("expected a regular file as a settings file, found a directory"), "{e}");
        let e = read_input(Path::new("/dev/zero"), InputKind::Log).unwrap_err().to_string();
        assert!(e.starts_with("/dev/zero: expected a regular file") && e.contains("character device"), "{e}");
        let e = read_input(&dir.path().join("nope"), InputKind::Log).unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{e}");
    }

    #[test]
    fn size_limits_are_per_kind() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("drive.toml");
        let file = std::fs::File::create(&f).unwrap();
        file.set_len(InputKind::Settings.max_bytes() + 1).unwrap(); // sparse
        let e = check_input(&f, InputKind::Settings).unwrap_err().to_string();
        assert!(e.contains("a settings file of at most 1.0 MiB, found 1.0 MiB (1048577 bytes)"), "{e}");
        assert_eq!(check_input(&f, InputKind::Log).unwrap(), (1 << 20) + 1);
    }
}
