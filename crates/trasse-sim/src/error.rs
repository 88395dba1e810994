//! The simulator's error type.

use std::path::PathBuf;

/// Errors of the simulator: bad track files, impossible options, failed writes.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A track file that cannot be read as a track: names the file, the line when known,
    /// and what was wrong (unknown key, bad value, missing field).
    #[error("{}{}: {message}", path.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Track {
        /// The track file.
        path: PathBuf,
        /// 1-based line of the problem, when known.
        line: Option<u64>,
        /// What is wrong.
        message: String,
    },
    /// A track given in a format this crate cannot read by itself.
    #[error("{}: LandXML tracks need the LandXML reader (read the design with it, then use Track::from_alignment)", .0.display())]
    NeedsLandXml(PathBuf),
    /// An option that makes no sense (negative duration, unknown scenario, …).
    #[error("invalid option: {0}")]
    Option(String),
    /// An error of the core model (alignment construction, CRS, …).
    #[error(transparent)]
    Core(#[from] trasse_core::Error),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

impl SimError {
    /// True when the error is the user's input being wrong (bad track, bad option,
    /// invalid geometry or CRS) rather than a failure while running; the CLI exits 2 then.
    pub fn is_bad_input(&self) -> bool {
        match self {
            SimError::Track { .. } | SimError::NeedsLandXml(_) | SimError::Option(_) => true,
            SimError::Core(e) => !matches!(e, trasse_core::Error::Io { .. }),
            SimError::Io { .. } => false,
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        SimError::Io { path: path.into(), source }
    }
}
