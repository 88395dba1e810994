//! `trasse georef DRIVE --out traj.csv [--source fused|dr|gnss|reference] [--json]`:
//! the georeferenced trajectory of a drive in its CRS.

use crate::commands::BadInput;
use anyhow::Context as _;
use std::path::PathBuf;
use trasse_core::atomic::write_bytes_atomically;
use trasse_core::TrajectorySource;
use trasse_georef::pipeline::{georeference, GeorefOptions, GeorefReport};
use trasse_import::{import_drive, ImportOptions};

/// Arguments of `trasse georef`.
#[derive(clap::Args)]
pub struct Args {
    /// Drive directory (van logs with an optional drive.toml, or a comma2k19 segment)
    pub drive: PathBuf,
    /// Output file: trajectory CSV (time,easting,northing,height,heading_deg,speed_mps,sigma_e_m,sigma_n_m,source), or JSON with --json
    #[arg(long)]
    pub out: PathBuf,
    /// Which trajectory: fused (dead reckoning + GNSS, smoothed), dr (dead reckoning only), gnss (the fixes), reference (the SBET)
    #[arg(long, default_value = "fused", value_parser = ["fused", "dr", "gnss", "reference"])]
    pub source: String,
    /// Write the trajectory model as JSON instead of CSV
    #[arg(long)]
    pub json: bool,
    /// Output CRS as an EPSG code (default: drive.toml's crs, else the drive's UTM zone)
    #[arg(long)]
    pub crs: Option<String>,
    /// Van profile to use instead of the drive's van.toml (e.g. one written by `trasse calibrate`)
    #[arg(long)]
    pub van: Option<PathBuf>,
    /// Start dead reckoning at the reference trajectory (SBET) instead of aligning it to GNSS
    #[arg(long)]
    pub init_from_reference: bool,
    /// Also write what georeferencing did (gaps, outages, rejected fixes, bias) as JSON
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Skip and count malformed lines instead of stopping at the first
    #[arg(long)]
    pub lenient: bool,
    /// Height datum: orthometric (GNSS height minus the receiver's geoid separation where
    /// the drive's GGA gives one, else minus the EGM96 geoid's N) or ellipsoidal (WGS 84)
    #[arg(long, value_name = "DATUM", default_value = "orthometric", value_parser = ["orthometric", "ellipsoidal"])]
    pub heights: String,
    /// No summary on stderr (errors still go there)
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let out = args.out.display();
    super::check_drive_dir(&args.drive, &args.out, &|d| format!("trasse georef {d} --out {out}"), None)?;
    super::check_out_file("--out", &args.out)?;
    if let Some(report) = &args.report {
        super::check_out_file("--report", report)?;
    }
    let drive = import_drive(&args.drive, &ImportOptions { lenient: args.lenient })?;
    let van = match &args.van {
        Some(p) => trasse_import::manifest::read_van(p)?,
        None => drive.van.clone(),
    };
    let source = TrajectorySource::parse(&args.source).ok_or_else(|| {
        BadInput(format!("--source {}: expected fused, dr, gnss or reference", args.source))
    })?;
    let options = GeorefOptions {
        source,
        crs: args.crs.clone().or_else(|| drive.crs.clone()),
        init_from_reference: args.init_from_reference,
        heights: trasse_core::HeightDatum::parse(&args.heights)
            .unwrap_or(trasse_core::HeightDatum::Orthometric),
        ..GeorefOptions::default()
    };
    let g = georeference(&drive.streams, &van, &options)
        .with_context(|| format!("georeferencing {}", args.drive.display()))?;
    let bytes = if args.json {
        serde_json::to_vec_pretty(&g.trajectory)?
    } else {
        g.trajectory.to_csv().into_bytes()
    };
    write_bytes_atomically(&args.out, &bytes)?;
    if let Some(p) = &args.report {
        write_bytes_atomically(p, &serde_json::to_vec_pretty(&g.report)?)?;
    }
    if !args.quiet {
        eprint!("{}", summary(&g.report, &args.out));
    }
    Ok(())
}

/// A few lines on what was done.
fn summary(r: &GeorefReport, out: &std::path::Path) -> String {
    let mut s = format!(
        "{} epochs ({}) in {}, {} heights → {}\n",
        r.epochs,
        r.source.as_str(),
        r.crs.as_deref().unwrap_or("a local frame"),
        r.height_datum.as_str(),
        out.display()
    );
    if let Some(f) = &r.fusion {
        if r.source == TrajectorySource::Fused {
            s += &format!(
                "GNSS: {} fixes used, {} rejected (gate), {} forced; {} outage(s)",
                f.fixes_used,
                f.fixes_rejected,
                f.fixes_forced,
                f.outages.len()
            );
            if let Some(o) =
                f.outages.iter().max_by(|a, b| (a.end_s - a.start_s).total_cmp(&(b.end_s - b.start_s)))
            {
                s += &format!(", longest {:.0} s (σ ≤ {:.2} m)", o.end_s - o.start_s, o.max_sigma_m);
            }
            s.push('\n');
            if let Some(e) = &f.gnss_estimate {
                s += &e.describe();
                s.push('\n');
            }
            if let Some(g) = f.describe_gyro_scale() {
                s += &g;
                s.push('\n');
            }
        }
    }
    if !r.gaps.is_empty() {
        let bridged: f64 = r.gaps.iter().map(|g| g.bridged_distance_m).sum();
        s += &format!("ABS gaps bridged by the accelerometer: {} ({bridged:.2} m in all)\n", r.gaps.len());
    }
    for w in &r.warnings {
        s += &format!("warning: {w}\n");
    }
    s
}
