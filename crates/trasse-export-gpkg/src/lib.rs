//! # trasse-export-gpkg: GeoPackage 1.3 for QGIS
//!
//! Writes one drive's recovered alignment as an OGC GeoPackage (contract:
//! `shared/spec/outputs.md`, "GeoPackage"), readable by GDAL and QGIS and clean under
//! GDAL's `validate_gpkg.py`:
//!
//! | table | geometry | one row per |
//! |---|---|---|
//! | `alignment_elements` | LineString, ≤ 1 cm chord error | horizontal element, with start/end points, azimuths and σ's |
//! | `tangent_points` | Point | element boundary |
//! | `stations` | Point | station every 100 m, with azimuth and curvature |
//! | `trajectory` | Point Z (heights where known) | epoch, decimated to 1 m |
//! | `vertical_elements` | — (by station) | grade or vertical curve |
//! | `curvature` | — (attributes) | curvature sample |
//! | `drives` | — | drive |
//! | `gdf_attributes` | — | GDF-style attribute (from `trasse-export-gdf`) |
//! | `adas_profile` | Point, WGS84 (EPSG:4326) | ADAS shape point every 5 m (from `trasse-export-gdf`) |
//! | `layer_styles` | — | QGIS default style of each table |
//!
//! `vertical_elements` has no geometry: a grade is a function of station, and its plan
//! trace is the horizontal alignment's own — drawn as a second line it only hid the
//! elements. Join it to the map by station (`sta_start`/`sta_end`).
//!
//! Units: coordinates, stations, lengths and radii in m (lengths in grid metres, the
//! CRS's plane); curvature (`k_*`, `curvature_*`) in 1/m, positive for a left turn;
//! `heading`/`azimuth*` in degrees clockwise from *grid* north (`adas_profile`: true
//! north); grades in percent; `time` in GPS seconds of week with `time_utc` (ISO 8601
//! UTC) beside it; stations also as road stationing `km+mmm.cc` (`*_label`). Every
//! column has its title (with unit) and description in `gpkg_data_columns` (the
//! GeoPackage schema extension) and, as field aliases, in the stored QGIS styles.
//! Element kinds have one colour scheme with the report ([`KIND_RGB`]: line grey, arc
//! red, clothoid blue).
//!
//! Every table has a `drive_id` column. Writing into an existing GeoPackage *upserts*:
//! the drive's rows in every table are replaced in one SQLite transaction, other drives'
//! rows stay. A new file is written to a temporary name and renamed. Every geometry
//! column has the standard R-tree index (`rtree_<table>_geom`, `gpkg_extensions`),
//! packed in one pass for a new layer (`rtree.rs`) — and packed anew when an upsert
//! replaces most of an existing layer's entries — and kept by its triggers otherwise.
//! Layers are in the drive's CRS (`gpkg_spatial_ref_sys` filled from its WKT; a local
//! frame is srs_id −1, and the WGS84 tables `gdf_attributes`/`adas_profile` stay empty;
//! `adas_profile`'s points are in EPSG:4326).
//!
//! Feature `gdal` adds [`export_ogr`]: the same tables through GDAL/OGR to any vector
//! format (Shapefile, FlatGeobuf, PostGIS `PG:` strings …), without upsert or styles.

mod blob;
pub mod layers;
pub mod model;
#[cfg(feature = "gdal")]
mod ogr;
mod rows;
mod rtree;
mod sqlite;
mod station;
mod styles;

pub use layers::{build_tables, MAX_CHORD_ERROR_M, STATION_SPACING_M, TABLE_NAMES, TRAJECTORY_SPACING_M};
#[cfg(feature = "gdal")]
pub use ogr::export_ogr;
pub use sqlite::{
    check_existing, prepare, write_gpkg, Prepared, Srs, APPLICATION_ID, GEOMETRY_COLUMN, USER_VERSION,
};
pub use styles::KIND_RGB;

use std::path::Path;
use trasse_core::registry::{ExportInput, Exporter};
use trasse_core::Result;

/// Exporter `gpkg`: the GeoPackage described in the crate docs.
#[derive(Debug, Clone, Copy, Default)]
pub struct GpkgExporter;

impl Exporter for GpkgExporter {
    fn name(&self) -> &'static str {
        "gpkg"
    }
    fn description(&self) -> &'static str {
        "GeoPackage 1.3 for QGIS: layers, R-tree, styles; upserts by drive"
    }
    fn extension(&self) -> &'static str {
        "gpkg"
    }
    fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        write_gpkg(input, path)
    }
    fn check(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        sqlite::check_existing(path, &Srs::of(input)?)
    }
}

#[cfg(test)]
mod tests;
