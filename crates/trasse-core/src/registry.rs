//! Plugin traits for input and output formats and the registry that lists them.
//!
//! Adding a format is one module or crate implementing [`Importer`] or [`Exporter`]
//! plus one `register_*` line where the CLI builds its [`Registry`].

use crate::alignment::Alignment;
use crate::error::Result;
use crate::stream::{AbsRecord, AbsTimeRecord, GnssFix, ImuSample, PosEvents, ReferenceEpoch};
use crate::trajectory::Trajectory;
use std::path::Path;

/// What one importer call produced.
#[derive(Debug, Clone, PartialEq)]
pub enum Imported {
    /// ABS wheel-pulse records.
    Abs(Vec<AbsRecord>),
    /// ABS logger time log.
    AbsTime(Vec<AbsTimeRecord>),
    /// IMU samples (PC time; GPS time once synchronised).
    Imu(Vec<ImuSample>),
    /// IMU sync pulses, PC time, s.
    ImuEvents(Vec<f64>),
    /// Applanix event channels.
    PosEvents(PosEvents),
    /// Reference trajectory epochs.
    Reference(Vec<ReferenceEpoch>),
    /// GNSS epochs.
    Gnss(Vec<GnssFix>),
    /// A ready trajectory.
    Trajectory(Trajectory),
}

/// Options every importer honours.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ImportOptions {
    /// Skip and count malformed lines instead of failing on the first.
    pub lenient: bool,
}

/// What an importer noticed besides the data.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImportReport {
    /// Lines or records skipped in lenient mode (or bad checksums, which are always skipped).
    pub bad_lines: u64,
    /// The first few problems, `file:line: why`.
    pub problems: Vec<String>,
}

/// A reader of one input format.
pub trait Importer: Send + Sync {
    /// Short name, e.g. `abs`, `nmea`.
    fn name(&self) -> &'static str;
    /// One line for `trasse formats`.
    fn description(&self) -> &'static str;
    /// Whether a file name matches this format's default name pattern.
    fn matches(&self, file_name: &str) -> bool;
    /// Reads one file.
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)>;
}

/// Observed and fitted curvature at one station (from recovery; for plots and tables).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CurvatureSample {
    /// Station, m.
    pub station_m: f64,
    /// Curvature observed from the positions, 1/m.
    pub observed_per_m: f64,
    /// Curvature of the fitted elements, 1/m.
    pub fitted_per_m: f64,
    /// Index of the fitted element at this station.
    pub element: usize,
}

/// Everything an exporter may write about one drive.
#[derive(Debug, Clone, Copy)]
pub struct ExportInput<'a> {
    /// Drive identifier.
    pub drive_id: &'a str,
    /// The alignments (usually one per drive).
    pub alignments: &'a [Alignment],
    /// The trajectory the alignments were recovered from, when there is one.
    pub trajectory: Option<&'a Trajectory>,
    /// Observed vs fitted curvature along the alignment, possibly empty.
    pub curvature: &'a [CurvatureSample],
    /// CRS of all coordinates, e.g. `EPSG:25832`.
    pub crs: Option<&'a str>,
    /// Provenance of the drive (source files, times, settings), when the caller knows it.
    pub drive: Option<&'a DriveMetadata>,
    /// The drive's passes over its roads ([`alignments`](Self::alignments), by index) and
    /// the connectors between them, when recovery split it ([`crate::passes`]).
    pub layout: Option<&'a crate::passes::DriveLayout>,
}

impl ExportInput<'_> {
    /// The CRS name of the coordinates: [`crs`](Self::crs), else the first alignment's, else the
    /// trajectory's.
    pub fn crs_name(&self) -> Option<&str> {
        self.crs
            .or_else(|| self.alignments.iter().find_map(|a| a.crs.as_deref()))
            .or_else(|| self.trajectory.and_then(|t| t.crs.as_deref()))
    }

    /// What the heights (trajectory, profile) are above: the trajectory's datum, else
    /// unknown.
    pub fn height_datum(&self) -> crate::trajectory::HeightDatum {
        self.trajectory.map(|t| t.height_datum).unwrap_or_default()
    }

    /// The parsed CRS, or an error saying that `format` needs one (formats in WGS84
    /// latitude/longitude cannot be written from a local frame).
    pub fn require_crs(&self, format: &str) -> Result<crate::crs::Crs> {
        match self.crs_name() {
            Some(name) => crate::crs::Crs::parse(name),
            None => Err(crate::error::Error::invalid(
                format!("{format} export of drive {}", self.drive_id),
                "needs a CRS (e.g. EPSG:25832) to convert grid coordinates to WGS84 latitude/longitude; \
                 the alignment is in a local frame",
            )),
        }
    }
}

/// One input file of a drive and its SHA-256, for provenance tables.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SourceFile {
    /// The path as given to trasse.
    pub path: String,
    /// SHA-256 of the file's bytes, lower-case hex.
    pub sha256: String,
    /// File size, bytes.
    pub size_bytes: u64,
}

/// Provenance of one drive, filled by the stages that know it (CLI, import); every field
/// is optional so exporters write what there is.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DriveMetadata {
    /// The drive's input files.
    #[serde(default)]
    pub source_files: Vec<SourceFile>,
    /// First epoch, GPS seconds of week.
    #[serde(default)]
    pub start_time_s: Option<f64>,
    /// Last epoch, GPS seconds of week.
    #[serde(default)]
    pub end_time_s: Option<f64>,
    /// GPS week of the times.
    #[serde(default)]
    pub gps_week: Option<u16>,
    /// Software that produced the results, e.g. `trasse 0.1.0`.
    #[serde(default)]
    pub software_version: Option<String>,
    /// Processing settings as key/value text (sorted, for reproducible output).
    #[serde(default)]
    pub settings: std::collections::BTreeMap<String, String>,
    /// A free-form summary of the sensor streams (what `trasse inspect` reports), for
    /// reports; empty when unknown.
    #[serde(default, skip_serializing_if = "SummaryTable::is_empty")]
    pub sensor_summary: SummaryTable,
    /// Accuracy of the trajectory against a reference (SBET), when one was present.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub accuracy: Vec<AccuracyFigure>,
    /// Things the user should know about this drive's processing (warnings of the stages).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// A small text table (column headings and rows of cells) for reports.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SummaryTable {
    /// Column headings.
    pub columns: Vec<String>,
    /// Rows, each with (ideally) one cell per column.
    pub rows: Vec<Vec<String>>,
}

impl SummaryTable {
    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }
}

/// One accuracy figure of a drive, e.g. the RMS horizontal position difference to the SBET.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AccuracyFigure {
    /// What was measured, e.g. `horizontal position RMS`.
    pub quantity: String,
    /// The value, in `unit`.
    pub value: f64,
    /// Unit of `value`, e.g. `m` or `deg`.
    pub unit: String,
    /// Against what and over which epochs, e.g. `fused vs SBET, 2561 epochs`.
    #[serde(default)]
    pub detail: String,
}

/// A writer of one output format.
pub trait Exporter: Send + Sync {
    /// Short name used by `--format`, e.g. `landxml`.
    fn name(&self) -> &'static str;
    /// One line for `trasse formats`.
    fn description(&self) -> &'static str;
    /// File extension after the drive id, e.g. `xml` or `gdf.csv`.
    fn extension(&self) -> &'static str;
    /// Writes the output to `path` (atomically: see [`crate::atomic`]). The CLI hands a
    /// staged temporary path holding a copy of the existing output, if any
    /// ([`crate::atomic::StagedFiles`]), and renames all formats into place together.
    fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()>;
    /// Refuses, before any file is written, an export to `path` that would fail on what
    /// is already there (e.g. a GeoPackage of another CRS). The default accepts.
    fn check(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        let _ = (input, path);
        Ok(())
    }
}

/// The formats this build knows.
#[derive(Default)]
pub struct Registry {
    importers: Vec<Box<dyn Importer>>,
    exporters: Vec<Box<dyn Exporter>>,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }
    /// Adds an importer.
    pub fn register_importer(&mut self, importer: Box<dyn Importer>) -> &mut Self {
        self.importers.push(importer);
        self
    }
    /// Adds an exporter.
    pub fn register_exporter(&mut self, exporter: Box<dyn Exporter>) -> &mut Self {
        self.exporters.push(exporter);
        self
    }
    /// The importers in registration order.
    pub fn importers(&self) -> &[Box<dyn Importer>] {
        &self.importers
    }
    /// The exporters in registration order.
    pub fn exporters(&self) -> &[Box<dyn Exporter>] {
        &self.exporters
    }
    /// The importer of that name.
    pub fn importer(&self, name: &str) -> Option<&dyn Importer> {
        self.importers.iter().find(|i| i.name() == name).map(|b| b.as_ref())
    }
    /// The exporter of that name.
    pub fn exporter(&self, name: &str) -> Option<&dyn Exporter> {
        self.exporters.iter().find(|e| e.name() == name).map(|b| b.as_ref())
    }
    /// The listing `trasse formats` prints: one line per format, importers first.
    pub fn listing(&self) -> String {
        let mut out = String::from("Importers (read):\n");
        for i in &self.importers {
            out.push_str(&format!("  {:<12} {}\n", i.name(), i.description()));
        }
        if self.importers.is_empty() {
            out.push_str("  (none in this build)\n");
        }
        out.push_str("Exporters (write):\n");
        for e in &self.exporters {
            out.push_str(&format!("  {:<12} {} (.{})\n", e.name(), e.description(), e.extension()));
        }
        if self.exporters.is_empty() {
            out.push_str("  (none in this build)\n");
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Dummy;
    impl Exporter for Dummy {
        fn name(&self) -> &'static str {
            "dummy"
        }
        fn description(&self) -> &'static str {
            "writes nothing useful"
        }
        fn extension(&self) -> &'static str {
            "txt"
        }
        fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
            crate::atomic::write_bytes_atomically(path, input.drive_id.as_bytes())
        }
    }

    #[test]
    fn registry_lists_and_finds_by_name() {
        let mut r = Registry::new();
        r.register_exporter(Box::new(Dummy));
        assert!(r.exporter("dummy").is_some() && r.exporter("nope").is_none());
        let l = r.listing();
        assert!(l.contains("  dummy        writes nothing useful (.txt)"), "{l}");
        assert!(l.contains("(none in this build)"));
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.txt");
        let input = ExportInput {
            drive_id: "d1",
            alignments: &[],
            trajectory: None,
            curvature: &[],
            crs: None,
            drive: None,
            layout: None,
        };
        r.exporter("dummy").unwrap().export(&input, &p).unwrap();
        assert_eq!(std::fs::read_to_string(p).unwrap(), "d1");
    }
}
