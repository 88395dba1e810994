//! # trasse-core: the conventions and domain types every trasse stage shares
//!
//! Stages (import, georeferencing, recovery, export, simulation) depend on this crate
//! and exchange its types, never each other's. Everything here is plain data plus the
//! exact geometry of the alignment model.
//!
//! ## Conventions (stated once, used everywhere)
//!
//! | quantity | convention |
//! |---|---|
//! | plane frame | projected *grid* frame of the drive's CRS: easting `E` and northing `N` in metres. Without a CRS, a local engineering frame with the same axis order. |
//! | heading | azimuth in radians, **clockwise from grid north** (`0` = north, `π/2` = east), normalised to `[0, 2π)` where stored. Gyro headings are true (geodetic) azimuths; they meet grid headings only through the meridian convergence ([`crs::Crs::grid_factors`]). |
//! | curvature | `κ = 1/R` in 1/m, **positive for a left (counter-clockwise) turn**. Along an element, `dθ/ds = −κ` for the azimuth `θ` (a left turn lowers the azimuth). |
//! | station | metres along the alignment, increasing in the drive direction; an alignment starts at `sta_start_m` (may be negative). |
//! | time | GPS seconds of week (`time_s`, f64) plus the GPS week where known (`gps_week`). |
//! | height | metres above the datum the trajectory states ([`HeightDatum`]): orthometric (ellipsoidal − the GNSS receiver's geoid separation N) by default where the drive's GNSS gives N, else orthometric above the EGM96 geoid (ellipsoidal − EGM96's N); ellipsoidal (WGS 84) on request; the vertical profile and every output's heights are in the trajectory's datum, and each output names it. |
//! | distances | measured on the ground (wheels) are *ground* distances; grid distances differ by the point scale factor (see [`crs::GridFactors`]). |
//!
//! Units sit in field names (`length_m`, `rate_deg_s`, `curvature_per_m`), and
//! conversions happen only at the edges (importers, exporters).
//!
//! ## Modules
//! - [`alignment`]: the horizontal alignment model (line, arc, clothoid) with exact
//!   evaluation, and the vertical profile.
//! - [`stream`]: time-tagged sensor streams as imported from a drive.
//! - [`trajectory`]: a georeferenced position time series with per-epoch σ.
//! - [`crs`]: projected coordinate systems (pure Rust through `proj4rs`).
//! - [`registry`]: importer and exporter plugin traits and the registry `trasse formats` prints.
//! - [`error`]: the error type with file/line/byte locations.
//! - [`input`]: opening input files: regular files only, a size limit per kind.
//! - [`passes`]: a drive's passes over roads and the connectors (U-turns, junction
//!   turns, roundabouts, stops, gaps) between them.
//! - [`naming`]: output file names from drive ids that cannot leave the output folder.
//! - [`atomic`]: write-then-rename so that no half-written output is ever left behind.
//! - [`calendar`]: Gregorian dates ↔ day counts (time stamps without a date crate).
//! - [`van`]: the van profile (`van.toml`): vehicle geometry, wheel scale factors, IMU signs.

pub mod alignment;
pub mod angle;
pub mod atomic;
pub mod calendar;
pub mod crs;
pub mod error;
pub mod input;
pub mod naming;
pub mod passes;
pub mod registry;
pub mod serde_nan;
pub mod stream;
pub mod trajectory;
pub mod van;

pub use alignment::{Alignment, Element, ElementKind, Pose, Profile, Pvi};
pub use error::{Error, Location, Result};
pub use trajectory::{HeightDatum, Trajectory, TrajectoryEpoch, TrajectorySource};
