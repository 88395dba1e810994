//! # trasse-import: readers for every survey-van log format
//!
//! One module per format of `../shared/spec/drive-formats.md` (documented for users in
//! `formats/<name>.md`), each an [`trasse_core::registry::Importer`], plus the drive
//! level: the `drive.toml` manifest and `van.toml` profile ([`manifest`]), discovery by
//! name pattern ([`discover`]), the IMU PC→GPS time fit ([`sync`]), the real comma2k19
//! segment layout ([`comma2k19`]), and [`import_drive`] that reads a whole drive into
//! [`trasse_core::stream::DriveStreams`] with per-stream [`diagnostics`].
//!
//! Every parser reads the whole file from memory in one pass, without allocating per
//! line, and reports bad input as [`trasse_core::Error::Parse`] naming file, line (or
//! byte offset) and what was expected; with [`ImportOptions::lenient`] bad lines are
//! skipped and counted instead ([`text::ParseStats`]). Parsers never panic on any input
//! (fuzzed: `fuzz/` at the repository root).

#![warn(missing_docs)]

pub mod abs;
pub mod abs_time;
mod binary;
pub mod comma2k19;
pub mod diagnostics;
pub mod discover;
mod drive;
pub mod geodesy;
pub mod gpstime;
pub mod manifest;
pub mod motion_bin;
pub mod motion_txt;
pub mod mpevent;
pub mod nmea;
pub mod plausible;
pub mod posevent;
pub mod sbet;
pub mod sync;
pub mod text;
pub mod traj_csv;

pub use drive::{drive_id, drive_input_files, import_drive, ImportedDrive};
pub use traj_csv::read_trajectory_csv;
pub use trasse_core::registry::ImportOptions;
