//! `trasse recover TRAJ.csv --crs EPSG:XXXX --out DIR`: the geometry recovery stage
//! alone, from any trajectory CSV (georeferenced drive, GNSS track) to the alignment
//! model (`<alignment>.alignment.json`: `<stem>` for one road, `<stem>-r1`, … for
//! more), the passes and connectors (`<stem>.passes.json`), LandXML (`<stem>.xml`) and
//! the other `--format`s.

use super::BadInput;
use anyhow::Context;
use std::path::{Path, PathBuf};
use trasse_core::registry::ExportInput;
use trasse_recover::{recover_drive, HeadingBias, RecoverOptions, Smoothing};

/// Arguments of `trasse recover`.
#[derive(clap::Args)]
pub struct Args {
    /// Trajectory CSV (time,easting,northing[,height,…] or lat/lon columns)
    pub trajectory: PathBuf,
    /// CRS of the easting/northing columns (or the target grid for lat/lon), e.g. EPSG:25832
    #[arg(long)]
    pub crs: Option<String>,
    /// Output directory (created)
    #[arg(long)]
    pub out: PathBuf,
    /// Smoothing of the positions: `auto` (the CSV's σ columns, else generalised
    /// cross-validation), `gcv`, `none` (interpolate), or a σ in metres
    #[arg(long, default_value = "auto")]
    pub smoothing: String,
    /// Further exporters besides LandXML, comma-separated (see `trasse formats`)
    #[arg(long, value_delimiter = ',')]
    pub format: Vec<String>,
    /// Design speed for the RAS-L element checks, km/h
    #[arg(long)]
    pub design_speed: Option<f64>,
    /// Gyro heading-bias estimation: `auto` (when the positions' own residuals show a heading random walk, i.e. dead reckoning, whatever the source column says), `on`, `off`
    #[arg(long, default_value = "auto")]
    pub heading_bias: String,
    /// Largest radius recovered as a curve, m: flatter arcs and clothoids are tangents
    /// (500 m to 10 000 km)
    #[arg(long, default_value_t = 25_000.0)]
    pub max_curve_radius: f64,
    /// Passes over the same road: `merged` (one alignment per road from all its passes,
    /// on the centre of the driven lanes), `separate` (one alignment per pass) or
    /// `whole` (the series is one pass over one road: no splitting at manoeuvres)
    #[arg(long, value_name = "MODE", default_value = "merged")]
    pub passes: String,
}

/// Parses `--smoothing`.
fn smoothing(text: &str) -> Result<Smoothing, BadInput> {
    match text.trim() {
        "auto" => Ok(Smoothing::FromTrajectory),
        "gcv" => Ok(Smoothing::Gcv),
        "none" => Ok(Smoothing::Interpolate),
        other => match other.parse::<f64>() {
            Ok(s) if s > 0.0 && s.is_finite() => Ok(Smoothing::SigmaM(s)),
            _ => Err(BadInput(format!(
                "--smoothing {other}: expected auto, gcv, none or a positive σ in metres"
            ))),
        },
    }
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    if !args.trajectory.is_file() {
        return Err(BadInput(format!("{}: no such file", args.trajectory.display())).into());
    }
    super::check_out_dir(&args.out)?;
    let smoothing = smoothing(&args.smoothing)?;
    let heading_bias = match args.heading_bias.as_str() {
        "auto" => HeadingBias::Auto,
        "on" => HeadingBias::Estimate,
        "off" => HeadingBias::Off,
        other => return Err(BadInput(format!("--heading-bias {other}: expected auto, on or off")).into()),
    };
    let passes = super::passes_mode(&args.passes)?;
    let registry = crate::registry::build();
    let mut formats = vec!["landxml".to_string()];
    for f in &args.format {
        let f = f.trim();
        if f.is_empty() || formats.iter().any(|g| g == f) {
            continue;
        }
        if registry.exporter(f).is_none() {
            let names: Vec<&str> = registry.exporters().iter().map(|e| e.name()).collect();
            return Err(
                BadInput(format!("--format {f}: unknown; this build knows {}", names.join(", "))).into()
            );
        }
        formats.push(f.to_string());
    }
    let traj = trasse_import::read_trajectory_csv(&args.trajectory, args.crs.as_deref())?;
    let stem = stem_of(&args.trajectory);
    let options = RecoverOptions {
        name: stem.clone(),
        smoothing,
        heading_bias,
        design_speed_kmh: args.design_speed,
        max_curve_radius_m: args.max_curve_radius,
        ..RecoverOptions::default()
    };
    let rec = recover_drive(&traj, &options, passes)
        .with_context(|| format!("recovering the alignment of {}", args.trajectory.display()))?;
    std::fs::create_dir_all(&args.out).map_err(|e| trasse_core::Error::io(&args.out, e))?;
    // All outputs or none, as in `convert`: staged beside their targets, renamed together.
    let mut staged = trasse_core::atomic::StagedFiles::new();
    let mut written = vec![];
    for r in &rec.roads {
        let path = args.out.join(format!("{}.alignment.json", r.alignment.name));
        std::fs::write(staged.stage(&path)?, r.alignment.to_json().as_bytes())
            .map_err(|e| trasse_core::Error::io(&path, e))?;
        written.push(path);
    }
    let layout_path = args.out.join(format!("{stem}.passes.json"));
    let layout_json = serde_json::to_string_pretty(&rec.layout).expect("the layout serialises");
    std::fs::write(staged.stage(&layout_path)?, layout_json.as_bytes())
        .map_err(|e| trasse_core::Error::io(&layout_path, e))?;
    written.push(layout_path);
    let alignments = rec.alignments();
    let crs = alignments[0].crs.clone().or_else(|| traj.crs.clone());
    let input = ExportInput {
        drive_id: &stem,
        alignments: &alignments,
        trajectory: Some(&traj),
        curvature: &rec.roads[0].curvature,
        crs: crs.as_deref(),
        drive: None,
        layout: Some(&rec.layout),
    };
    let targets: Vec<_> = formats
        .iter()
        .map(|f| {
            let exporter = registry.exporter(f).expect("checked above");
            (exporter, args.out.join(format!("{stem}.{}", exporter.extension())))
        })
        .collect();
    for (exporter, path) in &targets {
        exporter.check(&input, path)?;
    }
    for (exporter, path) in targets {
        let temp = staged.stage(&path)?;
        exporter.export(&input, &temp).with_context(|| format!("writing {}", path.display()))?;
        written.push(path);
    }
    staged.commit()?;
    for r in &rec.roads {
        let a = &r.alignment;
        eprintln!(
            "{}: {}{} elements over {:.1} m, residual RMS {:.3} m{}{}",
            args.trajectory.display(),
            if rec.roads.len() > 1 { format!("{}: ", a.name) } else { String::new() },
            a.elements.len(),
            a.length_m(),
            r.residual_rms_m,
            r.noise.map(|n| format!(", noise {n}")).unwrap_or_default(),
            r.heading_bias_per_m
                .map(|(b, s)| format!(", heading bias {b:.3e} ± {s:.1e} 1/m"))
                .unwrap_or_default()
        );
    }
    let phrase = trasse_cli::pipeline::summary::layout_phrase(&rec.layout, rec.roads.len());
    if !phrase.is_empty() {
        eprintln!("{}: {}", args.trajectory.display(), phrase.trim_end_matches([',', ' ']));
    }
    if input.crs.is_none() {
        eprintln!(
            "warning: no --crs: the outputs name no coordinate system (LandXML without \
             CoordinateSystem, GeoPackage layers in an undefined cartesian SRS); give the grid of \
             the easting/northing columns, e.g. --crs EPSG:25832"
        );
    }
    for p in written {
        println!("{}", p.display());
    }
    Ok(())
}

/// File stem of the trajectory, used for the output names.
fn stem_of(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "trajectory".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_values() {
        assert_eq!(smoothing("auto").unwrap(), Smoothing::FromTrajectory);
        assert_eq!(smoothing("0.02").unwrap(), Smoothing::SigmaM(0.02));
        assert!(smoothing("-1").is_err() && smoothing("lots").is_err());
    }
}
