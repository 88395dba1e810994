//! # trasse-export-xodr: ASAM OpenDRIVE 1.8 writer and planView reader
//!
//! [`write_file`] / [`to_string`] write core [`Alignment`](trasse_core::Alignment)s as
//! ASAM OpenDRIVE 1.8 (`.xodr`), valid against the official 1.8 XSDs (as shipped by the
//! ASAM Quality Checker, `asam-qc-opendrive`). [`XodrExporter`] is the registry plugin
//! (`--format xodr`, `ID.xodr`).
//!
//! ## What is written
//! - `header`: `revMajor="1" revMinor="8"`, `name` = the drive id, `vendor` = `trasse`,
//!   `version` = the trasse version, `date` (UTC, ISO 8601; `SOURCE_DATE_EPOCH` pins
//!   it), `north`/`south`/`east`/`west` (the bounding box of the written coordinates),
//!   `geoReference` (the CRS as a PROJ string, in CDATA, when there is a CRS) and an
//!   `offset` (see below).
//! - one `road` per alignment (`id` 1, 2, …, `name` = the alignment's name,
//!   `junction="-1"`, `rule="RHT"`), with
//!   - `planView`: one `geometry` per element: a line is `<line/>`, an arc
//!     `<arc curvature>`, a clothoid `<spiral curvStart curvEnd>` (a clothoid through
//!     κ = 0 stays one spiral: OpenDRIVE's curvatures are signed). Each geometry keeps
//!     the element's own start (`x`, `y`, `hdg`), so designs read from files whose
//!     elements do not join to the millimetre keep their geometry. The one exception:
//!     consecutive lines within 1e-6 rad of each other (a tangent split by a point on
//!     tangent) are one line, which the ASAM checker otherwise reports as redundant;
//!     they are merged only when no point moves by more than 0.5 mm.
//!   - `elevationProfile`: the vertical profile as cubic polynomials
//!     `z(ds) = a + b·ds + c·ds² + d·ds³` (`d` = 0): a grade is `a + b·ds`, a
//!     symmetric parabola (thesis eq. 2.31–2.37) has `c = (g₂ − g₁)/(2L)`. Records
//!     start at `s` = 0 (the end grades extend to the road's ends, as
//!     [`Profile::evaluate`](trasse_core::Profile::evaluate) does); a record that
//!     only continues the one before (collinear PVIs) is left out.
//!   - `lanes`: one lane section on the reference line with one `driving` lane each
//!     way (`id` 1 left, −1 right), [`DEFAULT_LANE_WIDTH_M`] wide (or
//!     [`WriteOptions::lane_width_m`]), a broken centre line and solid edge lines.
//!   - in the header, `userData code="trasse:heightDatum"`: what the elevations are
//!     above (orthometric, EGM96 or ellipsoidal), when the drive has a trajectory;
//!   - `userData code="trasse:staStart"`: the alignment's start station (OpenDRIVE's
//!     `s` starts at 0 on every road; the reader restores the station from it).
//!
//! ## Conventions of the format (ASAM OpenDRIVE 1.8, §2.3 and §9)
//! - `x`, `y` are inertial coordinates, east and north; `hdg` is measured
//!   counter-clockwise from the x (east) axis, so `hdg = π/2 − azimuth` (trasse's
//!   azimuth is clockwise from grid north); written in `[0, 2π)`.
//! - Curvature is positive for a left (counter-clockwise) turn, as in trasse.
//! - `s` runs along the reference line from 0 at the road's start: `s = station −
//!   sta_start`.
//!
//! ## Local origin (`<offset>`)
//! Simulation tools work in single precision (CARLA's Unreal meshes, esmini's
//! OpenSceneGraph view): at a UTM northing of 5 400 000 m a float32 resolves only
//! 0.5 m, so a map written in grid coordinates renders jagged. The writer therefore
//! writes coordinates relative to a local origin — the centre of the alignments'
//! bounding box rounded to 100 m — and states that origin in the header's `offset`
//! (`hdg="0"`, `z="0"`): **grid easting = x + offset.x, grid northing = y + offset.y**
//! (the 1.8 reading: the dataset is translated by `x`, `y`, `z` into the frame of
//! `geoReference`). Designs already within 10 km of the CRS origin (local frames)
//! are written as they are, without an `offset`. A tool that ignores `offset` sees
//! the right geometry at a shifted place.
//!
//! [`read_file`] / [`read_str`] read back what the writer writes — `planView`
//! (`line`, `arc`, `spiral`), `elevationProfile`, `offset` and the start station —
//! into core alignments in grid coordinates; other geometry (`poly3`,
//! `paramPoly3`) and rotated offsets are errors naming the line.

mod read;
mod write;

pub use read::{read_file, read_str, ElevationPoly, XodrFile, XodrRoad};
pub use write::{
    to_string, write_file, WriteOptions, DEFAULT_LANE_WIDTH_M, HEIGHT_DATUM_CODE, STA_START_CODE,
};

use std::path::Path;
use trasse_core::registry::{ExportInput, Exporter};
use trasse_core::Result;

/// The OpenDRIVE 1.8 exporter of the registry (`xodr`, `ID.xodr`).
#[derive(Debug, Clone, Copy, Default)]
pub struct XodrExporter;

impl Exporter for XodrExporter {
    fn name(&self) -> &'static str {
        "xodr"
    }
    fn description(&self) -> &'static str {
        "ASAM OpenDRIVE 1.8: one road per alignment (line/arc/spiral, elevation, one lane each way)"
    }
    fn extension(&self) -> &'static str {
        "xodr"
    }
    fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        let options = WriteOptions {
            crs: input.crs_name().map(str::to_owned),
            drive_id: Some(input.drive_id.to_owned()),
            height_datum: input.trajectory.map(|_| input.height_datum().describe().to_owned()),
            ..WriteOptions::default()
        };
        write_file(path, input.alignments, &options)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::alignment::ElementSpec;
    use trasse_core::{Alignment, Pose};

    #[test]
    fn the_registry_plugin_names_the_drive_and_georeferences() {
        let a = Alignment::from_chain(
            "A1",
            Pose::new(513_000.0, 5_403_000.0, 1.0),
            0.0,
            &[
                ElementSpec::Line { length_m: 100.0 },
                ElementSpec::Arc { length_m: 50.0, curvature_per_m: 0.002 },
            ],
        )
        .unwrap();
        let input = ExportInput {
            drive_id: "drive-7",
            alignments: std::slice::from_ref(&a),
            trajectory: None,
            curvature: &[],
            crs: Some("EPSG:25832"),
            drive: None,
            layout: None,
        };
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let path = dir.join("drive-7.xodr");
        XodrExporter.export(&input, &path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("name=\"drive-7\"") && text.contains("vendor=\"trasse\""), "{text}");
        let source = format!("value=\"trasse {}, drive drive-7\"", env!("CARGO_PKG_VERSION"));
        assert!(text.contains(&source), "{text}");
        assert!(text.contains("+proj=utm +zone=32") && text.contains("<road name=\"A1\""), "{text}");
        assert!(!text.contains("trasse:heightDatum"), "no trajectory, no heights to name: {text}");
        let t = trasse_core::Trajectory {
            crs: Some("EPSG:25832".into()),
            gps_week: None,
            height_datum: trasse_core::trajectory::HeightDatum::OrthometricEgm96,
            epochs: Vec::new(),
        };
        XodrExporter.export(&ExportInput { trajectory: Some(&t), ..input }, &path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let value = t.height_datum.describe().replace('\'', "&apos;");
        let datum = format!("code=\"trasse:heightDatum\" value=\"{value}\"");
        assert!(text.contains(&datum), "{text}");
        // A CRS that is not an EPSG code is refused rather than written without georeference.
        let bad = ExportInput { crs: Some("my local grid"), ..input };
        let e = XodrExporter.export(&bad, &dir.join("x.xodr")).unwrap_err().to_string();
        assert!(e.contains("my local grid") && !dir.join("x.xodr").exists(), "{e}");
    }
}
