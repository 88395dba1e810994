//! `trasse calibrate DRIVE --out van-calibrated.toml`: per-wheel scale factors and the
//! threshold speed against the drive's reference trajectory (thesis §6.2.3).

use crate::commands::BadInput;
use std::path::PathBuf;
use trasse_core::atomic::write_bytes_atomically;
use trasse_georef::calibrate::{calibrate, CalibrationTuning};
use trasse_georef::reference::gnss_as_reference;
use trasse_georef::wheels::checked_wheel_intervals;
use trasse_import::{import_drive, ImportOptions};

/// Arguments of `trasse calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// Drive directory with ABS logs and a reference trajectory (SBET, or RTK GNSS)
    pub drive: PathBuf,
    /// Calibrated van profile to write (van.toml layout)
    #[arg(long)]
    pub out: PathBuf,
    /// Van profile to start from instead of the drive's van.toml
    #[arg(long)]
    pub van: Option<PathBuf>,
    /// Also print the calibration (scale factors, σ, increment errors, history) as JSON
    #[arg(long)]
    pub json: bool,
    /// Skip and count malformed lines instead of stopping at the first
    #[arg(long)]
    pub lenient: bool,
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let out = args.out.display();
    super::check_drive_dir(&args.drive, &args.out, &|d| format!("trasse calibrate {d} --out {out}"), None)?;
    super::check_out_file("--out", &args.out)?;
    let drive = import_drive(&args.drive, &ImportOptions { lenient: args.lenient })?;
    let van = match &args.van {
        Some(p) => trasse_import::manifest::read_van(p)?,
        None => drive.van.clone(),
    };
    let s = &drive.streams;
    if s.abs.is_empty() {
        return Err(BadInput(format!(
            "{}: the drive has no ABS wheel pulses to calibrate",
            args.drive.display()
        ))
        .into());
    }
    let (reference, kind) = if s.reference.len() >= 2 {
        (s.reference.clone(), "SBET")
    } else if let Some(r) = gnss_as_reference(&s.gnss) {
        (r, "RTK GNSS")
    } else {
        return Err(BadInput(format!(
            "{}: calibration needs a reference trajectory (SBET) or RTK GNSS fixes; the drive has neither",
            args.drive.display()
        ))
        .into());
    };
    let iv = checked_wheel_intervals(&s.abs, &van)?;
    let cal = calibrate(&iv, &reference, &van, &CalibrationTuning::default())?;
    let out = cal.apply_to(&van);
    let header = format!("drive {} against its {kind}\n{}", s.drive_id, cal.summary());
    write_bytes_atomically(&args.out, trasse_georef::van::to_toml(&out, &header).as_bytes())?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&cal)?);
    }
    eprintln!("{}\n→ {}", cal.summary(), args.out.display());
    Ok(())
}
