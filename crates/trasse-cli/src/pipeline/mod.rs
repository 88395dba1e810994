//! One drive from logs to outputs: import → georeferencing → recovery ([`process_drive`])
//! and export ([`export_drive`]), through the stage crates' public APIs only.
//! `trasse convert` runs both for one drive; `trasse batch` runs them for many in
//! parallel and writes the GeoPackage itself, one drive at a time.
//!
//! Within one drive the steps that do not need each other's results run side by side
//! (rayon, so inside `batch` they share its pool): the checksums with the import, the
//! SBET comparison with recovery, and the formats with each other.

pub mod inputs;
pub mod readme;
pub mod summary;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use trasse_core::atomic::StagedFiles;
use trasse_core::passes::DriveLayout;
use trasse_core::registry::{
    CurvatureSample, DriveMetadata, ExportInput, ImportOptions, Registry, SourceFile,
};
use trasse_core::{Alignment, Trajectory, TrajectorySource};
use trasse_georef::pipeline::{georeference, GeorefOptions};
use trasse_recover::{recover_drive, PassesMode, RecoverOptions};

/// The exporters `convert` runs when `--format` is not given.
pub const DEFAULT_FORMATS: [&str; 5] = ["landxml", "gpkg", "gdf", "adas", "report"];

/// How a drive is processed; part of the digest `batch` compares.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Settings {
    /// Van profile replacing the drive's `van.toml`.
    pub van: Option<PathBuf>,
    /// Output CRS (`EPSG:…`); `None`: the drive's (manifest, else its UTM zone).
    pub crs: Option<String>,
    /// Trajectory source; `None`: fused when the drive has ABS pulses, else GNSS, else the SBET.
    pub source: Option<TrajectorySource>,
    /// Skip and count malformed lines instead of failing.
    pub lenient: bool,
    /// Design speed for the element checks, km/h.
    pub design_speed_kmh: Option<f64>,
    /// Height datum of the outputs; `None`: orthometric, by the geoid separation of the
    /// drive's GNSS where it gives one, else by the EGM96 geoid.
    pub heights: Option<trasse_core::HeightDatum>,
    /// How passes over the same road become alignments (`--passes`).
    pub passes: PassesMode,
}

impl Settings {
    /// The settings as sorted key/value text (the `drives.settings` column), with the
    /// software version: a new trasse reprocesses every drive.
    pub fn to_map(&self) -> BTreeMap<String, String> {
        let mut m = BTreeMap::new();
        m.insert("software".into(), software_version());
        m.insert("crs".into(), self.crs.clone().unwrap_or_else(|| "auto".into()));
        m.insert("source".into(), self.source.map_or("auto".into(), |s| s.as_str().to_string()));
        m.insert("lenient".into(), self.lenient.to_string());
        m.insert("design_speed_kmh".into(), self.design_speed_kmh.map_or("none".into(), |v| v.to_string()));
        if let Some(v) = &self.van {
            m.insert("van".into(), v.display().to_string());
        }
        // Always present: drives a batch wrote before heights had a datum (ellipsoidal)
        // are redone rather than skipped into a database of mixed datums.
        m.insert("heights".into(), self.heights.map_or("auto".into(), |h| h.as_str().to_string()));
        m.insert("passes".into(), self.passes.as_str().into());
        m
    }
}

/// `trasse <version>`.
pub fn software_version() -> String {
    format!("trasse {}", env!("CARGO_PKG_VERSION"))
}

/// A stage of the pipeline, for progress display and error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Hashing the input files.
    Checksums,
    /// Reading the logs.
    Import,
    /// Georeferencing.
    Georef,
    /// Geometry recovery.
    Recover,
    /// Writing outputs.
    Export,
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Stage::Checksums => "checksums",
            Stage::Import => "import",
            Stage::Georef => "georeferencing",
            Stage::Recover => "recovery",
            Stage::Export => "export",
        })
    }
}

/// A stage failed for a drive; the stage's error is the source (exit codes look at it).
#[derive(Debug, thiserror::Error)]
#[error("drive {drive}: {stage} failed")]
pub struct StageError {
    /// The drive directory.
    pub drive: String,
    /// Which stage.
    pub stage: Stage,
    /// Why.
    #[source]
    pub source: trasse_core::Error,
}

/// A pipeline result; the error boxed (it is large and rare).
pub type StageResult<T> = Result<T, Box<StageError>>;

/// Wall time of each stage, s.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Timings {
    /// Hashing the inputs (alongside the import in `convert`, so the stage times may
    /// add up to more than the whole).
    pub checksums_s: f64,
    /// Import.
    pub import_s: f64,
    /// Georeferencing.
    pub georef_s: f64,
    /// Recovery.
    pub recover_s: f64,
    /// Export (all formats).
    pub export_s: f64,
}

/// A processed drive: everything the exporters read, owned.
#[derive(Debug, Clone)]
pub struct Processed {
    /// Drive id (manifest `id`, else the directory name).
    pub drive_id: String,
    /// The recovered alignments, one per road ([`trasse_recover::DriveRecovery::roads`]).
    pub alignments: Vec<Alignment>,
    /// The drive's passes over the roads and the connectors between them.
    pub layout: DriveLayout,
    /// The georeferenced trajectory.
    pub trajectory: Trajectory,
    /// Observed and fitted curvature of the first road.
    pub curvature: Vec<CurvatureSample>,
    /// Provenance, sensor summary, accuracy, notes.
    pub meta: DriveMetadata,
    /// Digest of inputs and settings ([`inputs::input_digest`]).
    pub input_sha256: String,
    /// RMS of the orthogonal position residuals of the recovery, m (over all roads).
    pub residual_rms_m: f64,
    /// What the user should know about the result ([`summary::warnings`]); also among
    /// the metadata's notes.
    pub warnings: Vec<String>,
    /// Stage times.
    pub timings: Timings,
}

impl Processed {
    /// The exporters' view of the drive.
    pub fn input(&self) -> ExportInput<'_> {
        ExportInput {
            drive_id: &self.drive_id,
            alignments: &self.alignments,
            trajectory: Some(&self.trajectory),
            curvature: &self.curvature,
            crs: self.trajectory.crs.as_deref(),
            drive: Some(&self.meta),
            layout: Some(&self.layout),
        }
    }
}

/// Settings key holding the input digest in `DriveMetadata::settings` (and so in the
/// GeoPackage's `drives.settings`).
pub const INPUT_DIGEST_KEY: &str = "input_sha256";

/// The trajectory source to produce for these streams.
fn choose_source(
    s: &trasse_core::stream::DriveStreams,
    wanted: Option<TrajectorySource>,
) -> TrajectorySource {
    wanted.unwrap_or(if !s.abs.is_empty() {
        TrajectorySource::Fused
    } else if !s.gnss.is_empty() {
        TrajectorySource::Gnss
    } else {
        TrajectorySource::Reference
    })
}

/// The drive's input files with their SHA-256, and the digest of the files, the
/// settings and the directory's name (two copies of a drive without a manifest id
/// become two drives named after their directories).
pub fn checksums(dir: &Path, settings: &Settings) -> StageResult<(Vec<SourceFile>, String)> {
    let files =
        inputs::source_files(dir, settings.van.as_deref()).map_err(stage_error(dir, Stage::Checksums))?;
    let mut keyed = settings.to_map();
    let name = dir.canonicalize().ok().and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()));
    keyed.insert("drive_dir".into(), name.unwrap_or_default());
    let digest = inputs::input_digest(&files, &keyed);
    Ok((files, digest))
}

/// Wraps an error of `stage` for the drive in `dir`.
fn stage_error(dir: &Path, stage: Stage) -> impl Fn(trasse_core::Error) -> Box<StageError> + '_ {
    move |source| Box::new(StageError { drive: dir.display().to_string(), stage, source })
}

/// A stage's result and its wall time, s.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t0 = Instant::now();
    let out = f();
    (out, t0.elapsed().as_secs_f64())
}

/// Import, georeferencing and recovery of the drive in `dir`; `progress` is called as
/// each stage starts. The checksums are computed alongside the import.
pub fn process_drive(
    dir: &Path,
    settings: &Settings,
    progress: &(dyn Fn(Stage) + Sync),
) -> StageResult<Processed> {
    progress(Stage::Checksums);
    let ((hashed, checksums_s), (imported, import_s)) =
        rayon::join(|| timed(|| checksums(dir, settings)), || timed(|| import(dir, settings, progress)));
    // A drive that cannot be listed or read fails on its checksums, as in `batch`.
    let hashed = hashed?;
    let mut p = process_imported_drive(dir, settings, hashed, imported?, progress)?;
    p.timings.checksums_s = checksums_s;
    p.timings.import_s = import_s;
    Ok(p)
}

/// [`process_drive`] with the [`checksums`] already computed (by `batch`, which needs
/// them first to decide whether to skip the drive).
pub fn process_hashed_drive(
    dir: &Path,
    settings: &Settings,
    hashed: (Vec<SourceFile>, String),
    progress: &(dyn Fn(Stage) + Sync),
) -> StageResult<Processed> {
    let (imported, import_s) = timed(|| import(dir, settings, progress));
    let mut p = process_imported_drive(dir, settings, hashed, imported?, progress)?;
    p.timings.import_s = import_s;
    Ok(p)
}

/// The import stage: the drive's logs, with the van profile override applied.
fn import(
    dir: &Path,
    settings: &Settings,
    progress: &(dyn Fn(Stage) + Sync),
) -> StageResult<trasse_import::ImportedDrive> {
    let fail = stage_error(dir, Stage::Import);
    progress(Stage::Import);
    let mut imported =
        trasse_import::import_drive(dir, &ImportOptions { lenient: settings.lenient }).map_err(&fail)?;
    if let Some(v) = &settings.van {
        let van = trasse_import::manifest::read_van(v).map_err(&fail)?;
        let unusual = trasse_import::plausible::check_van(&van, v).map_err(&fail)?;
        imported.diagnostics.warnings.extend(unusual);
        // The importer applied the drive's IMU signs; undo them and apply the override's (±1 each).
        let gyro = f64::from(imported.van.imu.gyro_sign * van.imu.gyro_sign);
        let accel = f64::from(imported.van.imu.accel_sign * van.imu.accel_sign);
        for s in &mut imported.streams.imu {
            s.rate_deg_s[2] *= gyro;
            s.accel_mps2[0] *= accel;
        }
        imported.van = van;
    }
    Ok(imported)
}

/// Georeferencing and recovery of an imported drive; the SBET comparison runs alongside
/// recovery.
fn process_imported_drive(
    dir: &Path,
    settings: &Settings,
    (source_files, digest): (Vec<SourceFile>, String),
    imported: trasse_import::ImportedDrive,
    progress: &(dyn Fn(Stage) + Sync),
) -> StageResult<Processed> {
    let mut timings = Timings::default();
    let streams = &imported.streams;
    let drive_id = streams.drive_id.clone();

    progress(Stage::Georef);
    let options = GeorefOptions {
        source: choose_source(streams, settings.source),
        crs: settings.crs.clone().or_else(|| imported.crs.clone()),
        heights: settings.heights.unwrap_or(trasse_core::HeightDatum::Orthometric),
        ..GeorefOptions::default()
    };
    let (geo, georef_s) = timed(|| georeference(streams, &imported.van, &options));
    timings.georef_s = georef_s;
    let geo = geo.map_err(stage_error(dir, Stage::Georef))?;

    progress(Stage::Recover);
    let ropts = RecoverOptions {
        name: drive_id.clone(),
        design_speed_kmh: settings.design_speed_kmh,
        ..RecoverOptions::default()
    };
    let ((rec, recover_s), accuracy) = rayon::join(
        || timed(|| recover_drive(&geo.trajectory, &ropts, settings.passes)),
        || summary::accuracy_vs_reference(&geo.trajectory, streams, summary::reference_name(dir)),
    );
    timings.recover_s = recover_s;
    let rec = rec.map_err(stage_error(dir, Stage::Recover))?;
    let accuracy = accuracy.map_err(stage_error(dir, Stage::Georef))?;
    let mut settings_map = settings.to_map();
    settings_map.insert(INPUT_DIGEST_KEY.into(), digest.clone());
    settings_map.insert("trajectory_source".into(), geo.report.source.as_str().into());
    settings_map.insert("height_datum".into(), geo.trajectory.height_datum.as_str().into());
    let ep = &geo.trajectory.epochs;
    let warnings = summary::warnings(&imported.diagnostics, &geo.report);
    let meta = DriveMetadata {
        source_files,
        start_time_s: ep.first().map(|e| e.time_s),
        end_time_s: ep.last().map(|e| e.time_s),
        gps_week: geo.trajectory.gps_week,
        software_version: Some(software_version()),
        settings: settings_map,
        sensor_summary: summary::sensor_summary(&imported.diagnostics),
        accuracy,
        notes: summary::notes(warnings.clone(), &imported.diagnostics, &geo.report),
    };
    Ok(Processed {
        drive_id,
        alignments: rec.alignments(),
        layout: rec.layout.clone(),
        trajectory: geo.trajectory,
        curvature: rec.roads.first().map(|r| r.curvature.clone()).unwrap_or_default(),
        meta,
        input_sha256: digest,
        residual_rms_m: rec.residual_rms_m(),
        warnings,
        timings,
    })
}

/// One written output.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Written {
    /// Exporter name.
    pub format: String,
    /// The file.
    pub path: PathBuf,
    /// Its size, bytes.
    pub bytes: u64,
}

/// The output path of `format` for a drive: `DIR/<stem>.<extension>`, the stem being the
/// drive id made safe as a file name ([`trasse_core::naming::file_stem`]); `None` for an
/// unknown format or a name that would not lie inside `DIR`.
pub fn output_path(registry: &Registry, format: &str, out_dir: &Path, drive_id: &str) -> Option<PathBuf> {
    let e = registry.exporter(format)?;
    trasse_core::naming::output_file(out_dir, drive_id, e.extension()).ok()
}

/// Checks that every requested format is a registered exporter; the unknown one's name
/// and the known ones otherwise.
pub fn check_formats(registry: &Registry, formats: &[String]) -> Result<(), String> {
    for f in formats {
        if registry.exporter(f).is_none() {
            let known: Vec<&str> = registry.exporters().iter().map(|e| e.name()).collect();
            return Err(format!("unknown format {f:?}; this build writes {}", known.join(", ")));
        }
    }
    Ok(())
}

/// Writes `formats` of the drive into `out_dir` (as `<stem>.<extension>`, see
/// [`output_path`]), all or nothing: every exporter's
/// [`check`](trasse_core::registry::Exporter::check) runs first, then each output is
/// staged beside its target ([`StagedFiles`]: a copy of an existing file, so the
/// GeoPackage upserts into the copy) and written there, the formats side by side;
/// only when every format succeeded are all renamed into place. A failure leaves the
/// earlier outputs byte-identical and no temporary file. `progress` is called with each
/// format as it starts. Formats must have passed [`check_formats`]. On failure the
/// error is the first failed format's, in the order given. Beside the formats goes
/// `<id>.README.txt` ([`readme`]), staged and renamed with them (format `readme`).
pub fn export_drive(
    p: &Processed,
    registry: &Registry,
    formats: &[String],
    out_dir: &Path,
    progress: &(dyn Fn(&str) + Sync),
) -> StageResult<Vec<Written>> {
    use rayon::prelude::*;
    let input = p.input();
    let fail = |source| Box::new(StageError { drive: p.drive_id.clone(), stage: Stage::Export, source });
    let targets: Vec<(&String, &dyn trasse_core::registry::Exporter, PathBuf)> = formats
        .iter()
        .map(|f| {
            let exporter = registry.exporter(f).expect("formats checked before");
            // The id comes from the drive folder: it names the files but never chooses their folder.
            let path =
                trasse_core::naming::output_file(out_dir, &p.drive_id, exporter.extension()).map_err(fail)?;
            Ok((f, exporter, path))
        })
        .collect::<StageResult<_>>()?;
    for (_, exporter, path) in &targets {
        exporter.check(&input, path).map_err(fail)?;
    }
    // What a run killed while writing here left behind (its process gone).
    trasse_core::atomic::remove_stale_temps(out_dir);
    let mut staged = StagedFiles::new();
    let mut temps = Vec::with_capacity(targets.len());
    for (_, _, path) in &targets {
        temps.push(staged.stage(path).map_err(fail)?);
    }
    let written: Vec<StageResult<()>> = targets
        .par_iter()
        .zip(&temps)
        .map(|((f, exporter, path), temp)| {
            progress(f);
            exporter.export(&input, temp).map_err(|e| fail(named_as_target(e, temp, path)))
        })
        .collect();
    written.into_iter().collect::<StageResult<Vec<()>>>()?;
    let mut outputs: Vec<(String, PathBuf)> =
        targets.into_iter().map(|(f, _, path)| (f.clone(), path)).collect();
    if !outputs.is_empty() {
        // The README that explains the files, renamed with them.
        let path =
            trasse_core::naming::output_file(out_dir, &p.drive_id, readme::README_EXTENSION).map_err(fail)?;
        let names: Vec<String> = outputs
            .iter()
            .filter_map(|(_, path)| path.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        let temp = staged.stage(&path).map_err(fail)?;
        std::fs::write(&temp, readme::readme_text(p, &names))
            .map_err(|e| fail(trasse_core::Error::io(&path, e)))?;
        outputs.push(("readme".into(), path));
    }
    staged.commit().map_err(fail)?;
    Ok(outputs
        .into_iter()
        .map(|(format, path)| {
            let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            Written { format, path, bytes }
        })
        .collect())
}

/// An exporter's error about the staged file `temp` (or its own temporary beside it),
/// told of the output `target` the user knows.
fn named_as_target(e: trasse_core::Error, temp: &Path, target: &Path) -> trasse_core::Error {
    let temp_text = temp.display().to_string();
    match e {
        trasse_core::Error::Io { path, source }
            if path.display().to_string().starts_with(&temp_text) || path.file_name() == temp.file_name() =>
        {
            trasse_core::Error::Io { path: target.to_path_buf(), source }
        }
        trasse_core::Error::Invalid { what, why } => trasse_core::Error::Invalid {
            what: what.replace(&temp_text, &target.display().to_string()),
            why: why.replace(&temp_text, &target.display().to_string()),
        },
        other => other,
    }
}
