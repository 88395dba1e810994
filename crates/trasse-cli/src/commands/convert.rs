//! `trasse convert DRIVE --out DIR`: one drive from logs to LandXML, GeoPackage, GDF,
//! ADAS and the HTML report (`DIR/<drive id>.{xml,gpkg,gdf.csv,adas.csv,report.html}`).

use super::BadInput;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use trasse_cli::pipeline::{self, Processed, Settings, Stage, Written};
use trasse_core::TrajectorySource;

/// Arguments of `trasse convert`.
#[derive(clap::Args)]
#[command(after_help = "Example:\n  trasse convert examples/drives/short --out out/")]
pub struct Args {
    /// Drive directory (van logs with an optional drive.toml, or a comma2k19 segment)
    pub drive: PathBuf,
    /// Output directory (created); files are named after the drive id
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub settings: SettingsArgs,
    /// Exporters to run, comma-separated (see `trasse formats`)
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_values_t = pipeline::DEFAULT_FORMATS.map(String::from))]
    pub format: Vec<String>,
    /// No progress bar and no summary line (errors still go to stderr)
    #[arg(long, short)]
    pub quiet: bool,
    /// Print a JSON summary on stdout
    #[arg(long)]
    pub json: bool,
}

/// Processing settings shared by `convert` and `batch`.
#[derive(clap::Args, Clone)]
pub struct SettingsArgs {
    /// Van profile to use instead of the drive's van.toml
    #[arg(long, value_name = "VAN.toml")]
    pub van: Option<PathBuf>,
    /// Output CRS, e.g. EPSG:25832 (default: the drive's, else its UTM zone)
    #[arg(long, value_name = "EPSG:XXXX")]
    pub crs: Option<String>,
    /// Trajectory to recover from: fused, dr, gnss or reference (default: fused when the
    /// drive has wheel pulses, else gnss, else reference)
    #[arg(long, value_name = "SOURCE")]
    pub source: Option<String>,
    /// Design speed for the element checks (RAS-L), km/h
    #[arg(long, value_name = "KMH")]
    pub design_speed: Option<f64>,
    /// Skip and count malformed lines instead of stopping at the first
    #[arg(long)]
    pub lenient: bool,
    /// Height datum of the outputs: orthometric (GNSS height minus the receiver's geoid
    /// separation where the drive's GGA gives one, else minus the EGM96 geoid's N; the
    /// default) or ellipsoidal (WGS 84)
    #[arg(long, value_name = "DATUM", value_parser = ["orthometric", "ellipsoidal"])]
    pub heights: Option<String>,
    /// Passes over the same road: `merged` (one alignment per road from all its passes,
    /// on the centre of the driven lanes), `separate` (one alignment per pass) or
    /// `whole` (the drive is one pass over one road: no splitting at manoeuvres)
    #[arg(long, value_name = "MODE", default_value = "merged")]
    pub passes: String,
}

impl SettingsArgs {
    /// Checks the arguments and turns them into pipeline settings.
    pub fn to_settings(&self) -> anyhow::Result<Settings> {
        if let Some(v) = &self.van {
            if !v.is_file() {
                return Err(BadInput(format!("{}: van profile not found", v.display())).into());
            }
        }
        if let Some(c) = &self.crs {
            trasse_core::crs::Crs::parse(c)?;
        }
        let source = match self.source.as_deref() {
            None => None,
            Some(s) => match TrajectorySource::parse(s) {
                Some(
                    src @ (TrajectorySource::Fused
                    | TrajectorySource::Dr
                    | TrajectorySource::Gnss
                    | TrajectorySource::Reference),
                ) => Some(src),
                _ => {
                    return Err(
                        BadInput(format!("--source {s}: expected fused, dr, gnss or reference")).into()
                    )
                }
            },
        };
        if let Some(v) = self.design_speed {
            if !(v.is_finite() && v > 0.0) {
                return Err(BadInput(format!("--design-speed {v}: expected a speed in km/h > 0")).into());
            }
        }
        Ok(Settings {
            van: self.van.clone(),
            crs: self.crs.clone(),
            source,
            lenient: self.lenient,
            design_speed_kmh: self.design_speed,
            heights: self.heights.as_deref().and_then(trasse_core::HeightDatum::parse),
            passes: super::passes_mode(&self.passes)?,
        })
    }
}

/// A progress bar on stderr when it is a terminal and not `--quiet`, else hidden.
pub fn progress_bar(len: u64, quiet: bool) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(len),
        if quiet || !std::io::stderr().is_terminal() {
            ProgressDrawTarget::hidden()
        } else {
            ProgressDrawTarget::stderr()
        },
    );
    if let Ok(style) = ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed})") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// The JSON summary of one converted drive (also one entry of the batch summary).
pub fn drive_summary(p: &Processed, written: &[Written], total_s: f64) -> serde_json::Value {
    let elements = || p.alignments.iter().flat_map(|a| &a.elements);
    let count = |k: trasse_core::ElementKind| elements().filter(|e| e.kind == k).count();
    serde_json::json!({
        "drive_id": p.drive_id,
        "input_sha256": p.input_sha256,
        "roads": p.alignments.iter().map(|a| serde_json::json!({
            "name": a.name,
            "elements": a.elements.len(),
            "length_m": a.length_m(),
        })).collect::<Vec<_>>(),
        "passes": p.layout.passes,
        "connectors": p.layout.connectors,
        "elements": elements().count(),
        "lines": count(trasse_core::ElementKind::Line),
        "arcs": count(trasse_core::ElementKind::Arc),
        "clothoids": count(trasse_core::ElementKind::Clothoid),
        "length_m": p.alignments.iter().map(trasse_core::Alignment::length_m).sum::<f64>(),
        "residual_rms_m": p.residual_rms_m,
        "crs": p.trajectory.crs,
        "trajectory_epochs": p.trajectory.epochs.len(),
        "trajectory_source": p.meta.settings.get("trajectory_source"),
        "accuracy": p.meta.accuracy,
        "warnings": p.warnings,
        "outputs": written,
        "timings": p.timings,
        "total_s": total_s,
    })
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let start = Instant::now();
    let out = args.out.display();
    super::check_drive_dir(
        &args.drive,
        &args.out,
        &|d| format!("trasse convert {d} --out {out}"),
        Some(format!("trasse batch {} --out {out}", args.drive.display())),
    )?;
    super::check_out_dir(&args.out)?;
    let settings = args.settings.to_settings()?;
    let registry = trasse_cli::registry::build();
    pipeline::check_formats(&registry, &args.format).map_err(BadInput)?;
    let bar = progress_bar(4 + args.format.len() as u64, args.quiet);
    bar.set_prefix(trasse_import::drive_id(&args.drive).unwrap_or_else(|| short_name(&args.drive)));
    let on_stage = |s: Stage| {
        if s != Stage::Checksums {
            bar.inc(1);
        }
        bar.set_message(s.to_string());
    };
    let mut p = pipeline::process_drive(&args.drive, &settings, &on_stage)?;
    let export_start = Instant::now();
    let written = pipeline::export_drive(&p, &registry, &args.format, &args.out, &|f| {
        bar.inc(1);
        bar.set_message(format!("writing {f}"));
    })?;
    p.timings.export_s = export_start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let total_s = start.elapsed().as_secs_f64();
    if !args.quiet {
        for w in &p.warnings {
            eprintln!("warning: {w}");
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&drive_summary(&p, &written, total_s))?);
    } else if !args.quiet {
        println!(
            "drive {}: {}{} elements, {:.1} m, residual RMS {:.3} m ({} trajectory, {} epochs) in {:.2} s",
            p.drive_id,
            trasse_cli::pipeline::summary::layout_phrase(&p.layout, p.alignments.len()),
            p.alignments.iter().map(|a| a.elements.len()).sum::<usize>(),
            p.alignments.iter().map(trasse_core::Alignment::length_m).sum::<f64>(),
            p.residual_rms_m,
            p.meta.settings.get("trajectory_source").map_or("?", String::as_str),
            p.trajectory.epochs.len(),
            total_s
        );
        for w in &written {
            println!("  {:<8} {} ({} bytes)", w.format, w.path.display(), w.bytes);
        }
    }
    Ok(())
}

/// The last path component, for progress prefixes.
pub fn short_name(p: &Path) -> String {
    p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned())
}
