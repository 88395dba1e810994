//! # trasse-export-landxml: LandXML 1.2 writer and LandXML 1.0–1.2 reader
//!
//! [`write_file`] / [`to_string`] write core [`Alignment`](trasse_core::Alignment)s as LandXML 1.2, valid
//! against the official `LandXML-1.2.xsd`: `Units/Metric` (directions and angles in
//! decimal degrees), `CoordinateSystem@epsgCode` when the CRS is `EPSG:n` (with
//! `verticalDatum` naming what the profile's elevations are above),
//! `Application`, and per alignment a `CoordGeom` of `Line` / `Curve` (`crvType="arc"`,
//! with `Center` and, when the arc turns less than π, `PI`) / `Spiral`
//! (`spiType="clothoid"`, `radiusStart`/`radiusEnd` = `INF` at a tangent end,
//! `constant` = A), the vertical profile as `Profile/ProfAlign` (`PVI`, `ParaCurve`),
//! and the fit quality of recovered elements as a `Feature code="trasseQuality"` with
//! `Property` children (readers that do not know it skip it; the `Feature@name` says
//! what each σ is). [`LandXmlExporter`] is
//! the registry plugin (`--format landxml`, `ID.xml`).
//!
//! [`read_file`] / [`read_str`] read every `Alignment` back into the core model
//! (azimuth clockwise from grid north, curvature positive left); the `_with_report`
//! variants also return warnings.
//!
//! ## Conventions of the format (from the XSD annotations)
//! - Points are `northing easting [elevation]`.
//! - "Horizontal directions, expressed in the specified Units.directionUnit are
//!   measured counter-clockwise from 0 degrees = north" (`Units`), default unit
//!   radians: a LandXML direction `d` is the azimuth `−d`.
//! - `Curve`: "The distance from the Start to the Center provides the radius value";
//!   `rot` is the sense of travel from Start to End (`ccw` = left = κ > 0).
//! - `Spiral`: "An 'infinite' spiral radius is denoted by the value INF".
//!
//! ## What the real files taught (`shared/data/real/landxml/`)
//! - **Direction attributes cannot be trusted.** `BC001_Alignment.xml` (ProVI) and
//!   `InfraModel_M3_RS-CL.tg.xml` (3D-Win) follow the XSD (counter-clockwise from
//!   north), but `STN01_Alignment_exchange.xml` (an IFC-alignment exchange file) and
//!   `Mainbruecke_Klingenberg.xml` (RIB STRATIS, LandXML 1.1) write them
//!   counter-clockwise from **east**, the IFC/mathematical convention. The reader
//!   therefore takes every direction from the points — lines Start→End, curves from
//!   the radius Center→Start turned by ±90°, spirals Start→PI (the PI lies on the
//!   start tangent) — and only reports which convention the attributes fit.
//! - Redundant attributes disagree with the geometry: BC001's alignment `A50034A`
//!   says `length="14028.833820"` but its elements add up to 13946.345 m; curve radii
//!   and lengths differ from |Start − Center| and R·Δφ at the 0.1 mm level in
//!   Mainbruecke (coordinates rounded to 0.1 mm). Lengths, radii and directions of
//!   lines and curves come from the points; disagreements above 1 mm are warnings.
//! - A spiral's points do not fix its curvature, so the clothoid is built from
//!   `radiusStart`/`radiusEnd`/`rot`/`length` at the file's Start with the Start→PI
//!   direction, and the end it reaches is compared with the file's `End` (a warning
//!   above 1 cm, an error above max(0.5 m, 1 % of the length): then the spiral is not
//!   the clothoid its attributes describe). `radiusStart="INF"` is read in any case
//!   (`inf`, `Infinity`), `0` (IFC's "infinite") with a warning.
//! - BC001 has a `Curve` of `length="0.0"` (alignment `A50121A`): zero-length
//!   elements are skipped with a warning.
//! - Encodings: STN01 and BC001 start with a UTF-8 BOM; the InfraModel file declares
//!   `ISO-8859-1` (and is plain ASCII); Latin-1/windows-1252 is transcoded when the
//!   bytes are not UTF-8. The InfraModel variant uses its own namespace
//!   (`http://www.inframodel.fi/inframodel`); elements are matched by local name, so
//!   LandXML 1.1, 1.2 and InfraModel read alike. Its units are grads.
//! - Negative `staStart` (STN01: −153.1 m, Mainbruecke `A1`: −75.932 m) is kept.
//! - Mainbruecke has several `ProfAlign`s per alignment and `ParaCurve`s at the
//!   profile ends (a closed ring road): the `ProfAlign` named like the alignment (or
//!   the first) is read, curves at the ends are dropped with a warning.
//! - `CircCurve` (STN01, BC001, InfraModel; radius sign = crest/sag) becomes the
//!   parabola between the same grades over the circle's horizontal span
//!   `R·|sin α₂ − sin α₁|`; BC001's touching curves then overlap by up to 1.3 cm
//!   (`T50068A`), which the reader trims (≤ 0.1 % of the PVI spacing). Mainbruecke
//!   repeats a PVI (`Z1`, station 265.656): dropped with a warning.
//! - Unsupported elements (`IrregularLine`, `Chain`, spirals other than clothoids)
//!   are errors naming the file, line and byte offset.
//!
//! A clothoid whose curvature changes sign cannot be one `Spiral` (one `rot`, positive
//! radii); the writer splits it at κ = 0 into two spirals.

mod dom;
mod geometry;
mod profile;
pub mod quality;
mod read;
pub mod units;
mod write;

pub use geometry::{SPIRAL_END_ERROR_M, SPIRAL_END_WARN_M};
pub use read::{
    read_bytes_with_report, read_file, read_file_with_report, read_str, read_str_with_report, ReadReport,
};
pub use write::{to_string, write_file, WriteOptions, LANDXML_NS};

use std::path::Path;
use trasse_core::registry::{ExportInput, Exporter};
use trasse_core::Result;

/// The LandXML 1.2 exporter of the registry (`landxml`, `ID.xml`).
#[derive(Debug, Clone, Copy, Default)]
pub struct LandXmlExporter;

/// `Alignment@desc` of road `r` of a drive split into passes: what its reference line
/// is and how many passes in which directions made it (empty for one road driven once).
fn road_description(input: &ExportInput<'_>, r: usize) -> String {
    let Some(layout) = input.layout else { return String::new() };
    if !layout.is_split() {
        return String::new();
    }
    let passes: Vec<_> = layout.passes.iter().filter(|p| p.road == r).collect();
    let forward = passes.iter().filter(|p| p.forward).count();
    format!(
        "reference line: the centre of the driven lanes of {} pass(es) ({forward} in the station direction, {} against it)",
        passes.len(),
        passes.len() - forward
    )
}

impl Exporter for LandXmlExporter {
    fn name(&self) -> &'static str {
        "landxml"
    }
    fn description(&self) -> &'static str {
        "LandXML 1.2: horizontal alignment, vertical profile, per-element quality"
    }
    fn extension(&self) -> &'static str {
        "xml"
    }
    fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        let options = WriteOptions {
            crs: input.crs_name().map(str::to_owned),
            collection_name: Some(input.drive_id.to_owned()),
            unix_time_s: None,
            height_datum: input.height_datum(),
            descriptions: (0..input.alignments.len()).map(|r| road_description(input, r)).collect(),
        };
        write_file(path, input.alignments, &options)
    }
}
