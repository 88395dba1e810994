//! # trasse-export-ifc: IFC 4.3 alignment writer and reader
//!
//! [`write_file`] / [`to_string`] write core [`Alignment`](trasse_core::Alignment)s as
//! IFC 4.3 ADD2 (`FILE_SCHEMA(('IFC4X3_ADD2'))`, ISO 10303-21 text, metres and
//! radians): an `IfcProject` aggregating one `IfcAlignment` per alignment, each with
//! - the business logic: an `IfcAlignmentHorizontal` nesting `IfcAlignmentSegment`s
//!   whose `IfcAlignmentHorizontalSegment`s are `LINE`, `CIRCULARARC` or `CLOTHOID`,
//!   and, with a profile, an `IfcAlignmentVertical` of `CONSTANTGRADIENT` and
//!   `PARABOLICARC` segments; both end with the zero-length segment IFC 4.3 asks for;
//! - the geometry: an `IfcCompositeCurve` of `IfcCurveSegment`s over `IfcLine`,
//!   `IfcCircle` and `IfcClothoid` parent curves (`Axis`, or `FootPrint` when there is
//!   a profile) and an `IfcGradientCurve` over it (`Axis`, 3D) with `IfcLine` and
//!   `IfcPolynomialCurve` segments;
//! - the start station as an `IfcReferent` (`STATION`) with `Pset_Stationing.Station`;
//! - the fit quality of recovered elements (σ of radius, length and start position,
//!   residual RMS, points, design check) as the property set [`QUALITY_PSET`] on
//!   their `IfcAlignmentSegment`, read back by the reader;
//! - with a CRS, an `IfcProjectedCRS` (`Name` = `EPSG:25832`, …) and an
//!   `IfcMapConversion` from the model context: coordinates in the file are grid
//!   coordinates minus a false origin (the first start point
//!   rounded to whole kilometres), which the map conversion's `Eastings`/`Northings`
//!   add back.
//!
//! [`IfcExporter`] is the registry plugin (`--format ifc`, `ID.ifc`).
//!
//! [`read_file`] / [`read_file_with_report`] read the business logic of every
//! `IfcAlignment` of an IFC 4.3 file back into the core model (horizontal, and the
//! vertical profile when there is one), placed by the file's `IfcMapConversion`.
//!
//! ## Conventions of the format
//! - Directions (`StartDirection`) are angles counter-clockwise from the local x
//!   axis (east): an IFC direction `φ` is the azimuth `π/2 − φ`.
//! - Radii are signed, positive counter-clockwise (left), as trasse's curvature;
//!   `0` stands for an infinite radius (IFC 4.3 `IfcAlignmentHorizontalSegment`).
//! - `IfcCurveSegment` lengths are arc lengths along the parent curve
//!   (`IFCLENGTHMEASURE`). `IfcCircle` runs counter-clockwise from `(R, 0)`: a right
//!   turn is a negative `SegmentLength`. `IfcClothoid` has curvature
//!   `κ(t) = t / (A·|A|)` at arc length `t` from its inflection point, so a clothoid
//!   from κ₁ to κ₂ over `L` has `A = sign(Δκ)·√(L/|Δκ|)` (A² = R·L, thesis eq. 2.11)
//!   and starts at `t = κ₁·L/Δκ`. The placement puts the parent curve's point at
//!   `SegmentStart` on the segment's start point, its tangent along the start direction.
//! - The vertical's `RadiusOfCurvature` of a `PARABOLICARC` is `L / (g₂ − g₁)`
//!   (negative for a crest); its `IfcPolynomialCurve` is `y = g₁·x + (g₂ − g₁)/(2L)·x²`.
//!
//! ## What the real files taught (`shared/data/real/ifc/`)
//! - `Clothoid_100.0_inf_300_1_Meter.ifc` (buildingSMART's atomic test set, schema
//!   `IFC4X3`) has business logic only — no representation, no zero-length segment,
//!   no vertical — and a clothoid with `StartRadiusOfCurvature` `0.` (infinite).
//! - `BC001_AL01_OpenDesignAlliance.ifc` (ODA's LandXML→IFC of BC001) writes 11
//!   alignments with full grid coordinates and no map conversion, vertical
//!   `CIRCULARARC`s (read, like the LandXML reader's `CircCurve`, as the parabola
//!   between the same grades over the same horizontal length), cant layouts (ignored)
//!   and curve segments measured by `IFCPARAMETERVALUE`; the reader uses the business
//!   logic only, which all these files carry.
//! - Errors name the file, the line and the entity `#id`; segment types other than
//!   line, arc and clothoid (cubic, Bloss, …) are errors, not silent approximations.

mod guid;
mod read;
mod step;
mod write;

pub use read::{read_file, read_file_with_report, read_str_with_report, ReadReport};
pub use write::{check_points_csv, quality_names, to_string, write_file, WriteOptions, IFC_SCHEMA};

use std::path::Path;
use trasse_core::registry::{ExportInput, Exporter};
use trasse_core::Result;

/// Name of the property set with the fit quality of a recovered element (names in
/// [`quality_names`]; not `Pset_`, which is buildingSMART's).
pub const QUALITY_PSET: &str = "trasse_Quality";

/// The IFC 4.3 exporter of the registry (`ifc`, `ID.ifc`).
#[derive(Debug, Clone, Copy, Default)]
pub struct IfcExporter;

impl Exporter for IfcExporter {
    fn name(&self) -> &'static str {
        "ifc"
    }
    fn description(&self) -> &'static str {
        "IFC 4.3 IfcAlignment: horizontal and vertical segments with their curve geometry"
    }
    fn extension(&self) -> &'static str {
        "ifc"
    }
    /// Refuses an unknown or non-projected CRS before any file is written.
    fn check(&self, input: &ExportInput<'_>, _path: &Path) -> Result<()> {
        if let Some(name) = input.crs_name() {
            trasse_core::crs::Crs::parse(name)?;
        }
        Ok(())
    }
    fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        let options = WriteOptions {
            crs: input.crs_name().map(str::to_owned),
            project_name: Some(input.drive_id.to_owned()),
            unix_time_s: None,
            file_name: Some(format!("{}.ifc", trasse_core::naming::file_stem(input.drive_id))),
            height_datum: input.height_datum(),
        };
        write_file(path, input.alignments, &options)
    }
}

#[cfg(test)]
mod tests;
