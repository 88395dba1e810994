//! `trasse simulate`: write a simulated drive (or an error scenario) along a track.

use super::BadInput;
use std::path::{Path, PathBuf};
use trasse_sim::{Scenario, SimError, SimOptions, Track};

/// Arguments of `trasse simulate`.
#[derive(clap::Args)]
#[command(
    after_help = "Examples:\n  trasse simulate --track examples/tracks/thesis-ch5.toml --out /tmp/drive\n  \
trasse simulate --track examples/tracks/short.toml --out /tmp/d --minutes 2 --seed 7\n  \
trasse simulate --track examples/tracks/thesis-ch5.toml --out /tmp/scen --scenario all",
    after_long_help = "Writes the drive directory of a measuring-van run along the track: \
AUTO1.DAT + TIME1.RAW (ABS wheel pulses), MOTION1.TXT (MotionPak IMU on a drifting PC clock; \
MOTION1.BIN with --imu-binary), MPEVENT1.TXT + POSEVENT1.TXT (sync pulses), SBET1.OUT (reference \
trajectory), GPS1.NMEA (GNSS with an outage), drive.toml, van.toml, and truth.json with the true \
alignment, trajectory and sensor errors. The van stands 30 s, drives the track once at about \
36 km/h with one stop, and stands again at the end.\n\n\
With --scenario, writes instead a thesis chapter-5 error scenario: the track's positions every 10 m \
with distance/heading errors, as trajectory CSV (<out>/<scenario>.csv) plus <scenario>.truth.json.\n\n\
The same --seed always gives the same bytes.\n\n\
Examples:\n  trasse simulate --track examples/tracks/thesis-ch5.toml --out /tmp/drive\n  \
trasse simulate --track examples/tracks/short.toml --out /tmp/d --minutes 2 --seed 7\n  \
trasse simulate --track examples/tracks/thesis-ch5.toml --out /tmp/scen --scenario all"
)]
pub struct Args {
    /// Track definition (TOML, see examples/tracks/), or a LandXML (.xml) or IFC 4.3 (.ifc) design
    #[arg(long, value_name = "FILE")]
    pub track: PathBuf,
    /// Output directory (created; files of the same name are replaced)
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Random seed; the same seed gives the same files
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Drive duration in minutes: shorter than the drive cuts it, longer extends the final standstill
    #[arg(long, value_name = "M")]
    pub minutes: Option<f64>,
    /// Write a chapter-5 error scenario as trajectory CSV instead of a drive: clean, distance-noise,
    /// heading-random-walk, distance-scale, gyro-bias, combined, or all
    #[arg(long, value_name = "NAME", conflicts_with_all = ["minutes", "imu_binary"])]
    pub scenario: Option<String>,
    /// Write the IMU as binary MOTION1.BIN instead of MOTION1.TXT
    #[arg(long)]
    pub imu_binary: bool,
    /// For a LandXML or IFC --track holding several alignments: the one to drive
    #[arg(long, value_name = "NAME")]
    pub alignment: Option<String>,
    /// For a LandXML or IFC --track: CRS of its coordinates when the file names none (e.g. EPSG:25832)
    #[arg(long, value_name = "CRS")]
    pub crs: Option<String>,
    /// GNSS: σ of the Gauss–Markov position error per horizontal axis, m (default 0.85)
    #[arg(long, value_name = "M")]
    pub gnss_sigma: Option<f64>,
    /// GNSS: correlation time of that error, s (default 100)
    #[arg(long, value_name = "S")]
    pub gnss_tau: Option<f64>,
    /// GNSS: σ of a white position error per horizontal axis, m (default 0)
    #[arg(long, value_name = "M")]
    pub gnss_white: Option<f64>,
    /// GNSS: fix rate, Hz (default 1)
    #[arg(long, value_name = "HZ")]
    pub gnss_rate: Option<f64>,
    /// GNSS: length of the outage, s (default 45–60; drives of 200 s and more have one)
    #[arg(long, value_name = "S")]
    pub gnss_outage: Option<f64>,
    /// GNSS: multipath jumps of 2–10 m for 5–30 s, one every 2 minutes on average
    #[arg(long)]
    pub gnss_multipath: bool,
    /// Scale-factor error of the yaw gyro, e.g. 0.003 for 0.3 % (default 0)
    #[arg(long, value_name = "FRACTION", default_value_t = 0.0)]
    pub gyro_scale_error: f64,
}

/// Bad input from the simulator becomes [`BadInput`] (exit code 2).
fn sim_error(e: SimError) -> anyhow::Error {
    if e.is_bad_input() {
        BadInput(e.to_string()).into()
    } else {
        e.into()
    }
}

/// Reads a track from TOML or a LandXML (`.xml`) or IFC 4.3 (`.ifc`) design.
fn load(path: &Path, alignment: Option<&str>, crs: Option<&str>) -> anyhow::Result<Track> {
    if !path.is_file() {
        return Err(BadInput(format!("{}: track file not found", path.display())).into());
    }
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    if let Some(ext @ ("xml" | "ifc")) = ext.as_deref() {
        let design = super::compare::read_alignment(path, alignment)?;
        let Some(crs) = crs.map(str::to_owned).or_else(|| design.crs.clone()) else {
            let names = if ext == "ifc" {
                "IFC has no IfcProjectedCRS"
            } else {
                "LandXML names no CoordinateSystem epsgCode"
            };
            return Err(
                BadInput(format!("{}: the {names}; pass --crs (e.g. EPSG:25832)", path.display())).into()
            );
        };
        let mut track = Track::from_alignment(design, &crs).map_err(sim_error)?;
        track.source = Some(path.to_path_buf());
        return Ok(track);
    }
    trasse_sim::load_track(path).map_err(sim_error)
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let track = load(&args.track, args.alignment.as_deref(), args.crs.as_deref())?;
    if let Some(name) = &args.scenario {
        let scenarios = if name == "all" {
            Scenario::ALL.to_vec()
        } else {
            vec![Scenario::parse(name).map_err(sim_error)?]
        };
        for s in scenarios {
            let path = trasse_sim::write_scenario(&track, s, args.seed, &args.out).map_err(sim_error)?;
            println!("scenario {:<20} {}", s.name(), path.display());
        }
        return Ok(());
    }
    let options = SimOptions {
        seed: args.seed,
        minutes: args.minutes,
        imu_binary: args.imu_binary,
        gnss: trasse_sim::GnssErrorOptions {
            sigma_horizontal_m: args.gnss_sigma,
            tau_s: args.gnss_tau,
            white_sigma_m: args.gnss_white,
            rate_hz: args.gnss_rate,
            outage_s: args.gnss_outage,
            multipath: args.gnss_multipath.then(trasse_sim::MultipathOptions::default),
        },
        gyro_scale_error: args.gyro_scale_error,
        ..SimOptions::default()
    };
    let summary = trasse_sim::simulate_drive(&track, &options, &args.out).map_err(sim_error)?;
    print!("{summary}");
    Ok(())
}
