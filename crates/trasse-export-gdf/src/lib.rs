//! # trasse-export-gdf: GDF-style attributes and ADAS-style shape-point profiles
//!
//! Two map-database views of a recovered alignment (contract: `shared/spec/outputs.md`):
//!
//! - **GDF-style attributes** (`ID.gdf.csv`, exporter `gdf`): one row per attribute
//!   value, valid over a curvimetric interval along a road element, with codes from
//!   the project's catalogue `schemas/gdf-attributes.toml` ([`catalogue`]).
//! - **ADAS-style profile** (`ID.adas.csv`, exporter `adas`): one shape point every
//!   5 m (default) with WGS84 position, curvature, true heading, slope and elevation.
//!
//! Values are sampled from the *fitted* elements, never the noisy observation. Each
//! alignment is one road element; its id is its name ([`road_element_id`]). A road the
//! drive's layout shows driven against its stations too (the way back of a
//! there-and-back) gets its direction-dependent values for both directions of travel,
//! rows marked `positive` and `negative` ([`travel_directions`]).
//!
//! The row builders ([`gdf_rows`], [`adas_rows`]) are public so that the GeoPackage
//! exporter writes the same rows as its `gdf_attributes` and `adas_profile` tables: a
//! one-way dependency of `trasse-export-gpkg` on this crate (which knows no other
//! format), simpler than moving map-format tables into `trasse-core`.
//!
//! Both formats carry latitude/longitude or true headings, so both need a CRS; a drive
//! in a local frame gets an error saying so.

pub mod adas;
pub mod catalogue;
pub mod gdf;

pub use adas::{adas_csv, adas_csv_header, adas_rows, AdasRow, ADAS_CSV_HEADER, DEFAULT_SPACING_M};
pub use catalogue::Direction;
pub use gdf::{elevation_unit, gdf_csv, gdf_rows, GdfRow, GDF_CSV_HEADER};

use std::path::Path;
use trasse_core::angle::normalize_azimuth;
use trasse_core::atomic::write_bytes_atomically;
use trasse_core::crs::Crs;
use trasse_core::registry::{ExportInput, Exporter};
use trasse_core::{Alignment, Pose, Result};

/// The id of the road element alignment number `index` becomes: its name, or
/// `alignment_<n>` (1-based) when it has none.
pub fn road_element_id(index: usize, alignment: &Alignment) -> String {
    if alignment.name.trim().is_empty() {
        format!("alignment_{}", index + 1)
    } else {
        alignment.name.clone()
    }
}

/// The directions of travel road `index` was driven in: `Negative` too where a pass of
/// the drive's layout drove it against its stations, `Positive` where one drove it
/// along them; a drive without a layout (one road driven once, along its stations) and
/// a road no pass names are `Positive` alone.
pub fn travel_directions(input: &ExportInput<'_>, index: usize) -> Vec<Direction> {
    let passes = input.layout.map(|l| &l.passes[..]).unwrap_or_default();
    let driven = |forward: bool| passes.iter().any(|p| p.road == index && p.forward == forward);
    match (driven(true), driven(false)) {
        (false, true) => vec![Direction::Negative],
        (true, true) => vec![Direction::Positive, Direction::Negative],
        _ => vec![Direction::Positive],
    }
}

/// True (geodetic) azimuth of a grid pose, rad in `[0, 2π)`: grid azimuth + meridian
/// convergence at the point.
pub fn true_heading_rad(crs: &Crs, pose: &Pose) -> Result<f64> {
    let (lat, lon) = crs.to_geographic(pose.easting_m, pose.northing_m)?;
    true_heading_at(crs, lat, lon, pose.heading_rad)
}

/// [`true_heading_rad`] of a grid azimuth at a point whose geographic coordinates
/// (degrees) the caller already has: one inverse projection fewer.
pub fn true_heading_at(crs: &Crs, lat_deg: f64, lon_deg: f64, grid_heading_rad: f64) -> Result<f64> {
    let f = crs.grid_factors(lat_deg, lon_deg)?;
    Ok(normalize_azimuth(grid_heading_rad + f.convergence_rad))
}

/// A CSV field, quoted (RFC 4180) when it holds a comma, quote or line break.
fn csv_field(text: &str) -> std::borrow::Cow<'_, str> {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\"")).into()
    } else {
        text.into()
    }
}

/// `x` with four significant digits, shortest text.
fn significant4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = 3 - x.abs().log10().floor() as i32;
    let p = 10f64.powi(digits);
    format!("{}", (x * p).round() / p)
}

/// Exporter `gdf`: GDF-style road-geometry attributes as CSV.
#[derive(Debug, Clone, Copy, Default)]
pub struct GdfExporter;

impl Exporter for GdfExporter {
    fn name(&self) -> &'static str {
        "gdf"
    }
    fn description(&self) -> &'static str {
        "GDF-style road-geometry attributes on curvimetric intervals (CSV)"
    }
    fn extension(&self) -> &'static str {
        "gdf.csv"
    }
    fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        let rows = gdf_rows(input)?;
        write_bytes_atomically(path, gdf_csv(&rows, input.height_datum()).as_bytes())
    }
}

/// Exporter `adas`: ADAS-style shape-point profile as CSV.
#[derive(Debug, Clone, Copy)]
pub struct AdasExporter {
    /// Shape-point spacing, m.
    pub spacing_m: f64,
}

impl Default for AdasExporter {
    fn default() -> Self {
        AdasExporter { spacing_m: DEFAULT_SPACING_M }
    }
}

impl Exporter for AdasExporter {
    fn name(&self) -> &'static str {
        "adas"
    }
    fn description(&self) -> &'static str {
        "ADAS-style shape points every 5 m: curvature, heading, slope (CSV)"
    }
    fn extension(&self) -> &'static str {
        "adas.csv"
    }
    fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        let rows = adas_rows(input, self.spacing_m)?;
        write_bytes_atomically(path, adas_csv(&rows, input.height_datum()).as_bytes())
    }
}

#[cfg(test)]
mod tests;
