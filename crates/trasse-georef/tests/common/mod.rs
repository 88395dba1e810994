//! Simulated drives with known truth for the accuracy tests: simulate with a fixed
//! seed, read back through the importer, compare with `truth.json`.
#![allow(dead_code)]

pub mod families;

use std::path::{Path, PathBuf};
use trasse_core::crs::Crs;
use trasse_core::Trajectory;
use trasse_georef::resample::interpolate;

/// One simulated drive, imported.
pub struct SimDrive {
    pub dir: tempfile::TempDir,
    pub imported: trasse_import::ImportedDrive,
    pub truth: trasse_sim::Truth,
}

pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Simulates `track` (a file of examples/tracks) for `minutes` with `seed` and imports it.
pub fn sim_drive(track: &str, seed: u64, minutes: f64) -> SimDrive {
    sim_drive_with(track, seed, minutes, trasse_sim::GnssErrorOptions::default())
}

/// [`sim_drive`] with the GNSS error process of `gnss`.
pub fn sim_drive_with(track: &str, seed: u64, minutes: f64, gnss: trasse_sim::GnssErrorOptions) -> SimDrive {
    let track = trasse_sim::load_track(&repo_root().join("examples/tracks").join(track)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let opts = trasse_sim::SimOptions { seed, minutes: Some(minutes), gnss, ..Default::default() };
    trasse_sim::simulate_drive(&track, &opts, dir.path()).unwrap();
    let imported = trasse_import::import_drive(dir.path(), &Default::default()).unwrap();
    let truth = trasse_sim::Truth::read(&dir.path().join("truth.json")).unwrap();
    SimDrive { dir, imported, truth }
}

/// The true trajectory as columns.
pub struct TruthSeries {
    pub t: Vec<f64>,
    pub e: Vec<f64>,
    pub n: Vec<f64>,
    pub heading: Vec<f64>,
    pub speed: Vec<f64>,
    pub height: Vec<f64>,
}

impl TruthSeries {
    pub fn new(traj: &Trajectory) -> Self {
        let heading: Vec<f64> = traj.epochs.iter().map(|e| e.heading_rad).collect();
        TruthSeries {
            t: traj.epochs.iter().map(|e| e.time_s).collect(),
            e: traj.epochs.iter().map(|e| e.easting_m).collect(),
            n: traj.epochs.iter().map(|e| e.northing_m).collect(),
            heading: trasse_georef::reference::unwrap_angles(&heading),
            speed: traj.epochs.iter().map(|e| e.speed_mps).collect(),
            height: traj.epochs.iter().map(|e| e.height_m).collect(),
        }
    }
    /// Error vector of a position at time t.
    pub fn error(&self, t: f64, e: f64, n: f64) -> Option<(f64, f64)> {
        Some((e - interpolate(&self.t, &self.e, t)?, n - interpolate(&self.t, &self.n, t)?))
    }
    pub fn heading_error(&self, t: f64, h: f64) -> Option<f64> {
        Some(trasse_core::angle::wrap_pi(h - interpolate(&self.t, &self.heading, t)?))
    }
    pub fn height_error(&self, t: f64, h: f64) -> Option<f64> {
        Some(h - interpolate(&self.t, &self.height, t)?)
    }
    pub fn speed(&self, t: f64) -> f64 {
        interpolate(&self.t, &self.speed, t).unwrap_or(0.0)
    }
    /// How much the horizontal error of `traj` grows through an outage from `start_s`
    /// to `end_s`: its largest inside against the smaller at the two ends (the epoch at
    /// or after each time), m.
    pub fn outage_growth_m(&self, traj: &Trajectory, start_s: f64, end_s: f64) -> f64 {
        let ep = &traj.epochs;
        let err_at = |t: f64| -> f64 {
            let k = ep.partition_point(|e| e.time_s < t).min(ep.len() - 1);
            let (x, y) = self.error(ep[k].time_s, ep[k].easting_m, ep[k].northing_m).unwrap_or((0.0, 0.0));
            x.hypot(y)
        };
        let inside = ep
            .iter()
            .filter(|e| e.time_s > start_s && e.time_s < end_s)
            .map(|e| err_at(e.time_s))
            .fold(0.0, f64::max);
        inside - err_at(start_s).min(err_at(end_s))
    }
}

/// Accuracy figures of a trajectory against the truth.
#[derive(Debug)]
pub struct Accuracy {
    pub horizontal_rms_m: f64,
    pub shape_rms_m: f64,
    pub heading_rms_deg: f64,
    pub height_rms_m: f64,
}

pub fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// Horizontal RMS, shape RMS (mean error removed per 60 s window,
/// [`trasse_georef::diagnostics::shape_rms_m`]) and heading RMS (while moving faster
/// than 1 m/s).
pub fn accuracy(traj: &Trajectory, truth: &TruthSeries) -> Accuracy {
    let mut h = Vec::new();
    let mut errors = Vec::new();
    let mut head = Vec::new();
    let mut height = Vec::new();
    for ep in &traj.epochs {
        let Some((de, dn)) = truth.error(ep.time_s, ep.easting_m, ep.northing_m) else { continue };
        h.push(de.hypot(dn));
        if let Some(dh) = truth.height_error(ep.time_s, ep.height_m).filter(|d| d.is_finite()) {
            height.push(dh);
        }
        errors.push((ep.time_s, de, dn));
        if truth.speed(ep.time_s) > 1.0 && ep.heading_rad.is_finite() {
            if let Some(dh) = truth.heading_error(ep.time_s, ep.heading_rad) {
                head.push(dh.to_degrees());
            }
        }
    }
    use trasse_georef::diagnostics::{shape_rms_m, SHAPE_WINDOW_S};
    Accuracy {
        horizontal_rms_m: rms(&h),
        shape_rms_m: shape_rms_m(&errors, SHAPE_WINDOW_S),
        heading_rms_deg: rms(&head),
        height_rms_m: rms(&height),
    }
}

/// RMS height error of the raw GNSS fixes against the truth.
pub fn raw_gnss_height_rms(d: &SimDrive, truth: &TruthSeries) -> f64 {
    let errs: Vec<f64> = d
        .imported
        .streams
        .gnss
        .iter()
        .filter(|f| f.height_m.is_finite() && f.quality != trasse_core::stream::FixQuality::NoFix)
        .filter_map(|f| truth.height_error(f.time_s, f.height_m))
        .collect();
    rms(&errs)
}

/// RMS horizontal error of the raw GNSS fixes against the truth.
pub fn raw_gnss_rms(d: &SimDrive, truth: &TruthSeries) -> f64 {
    let crs = Crs::parse(&d.truth.crs).unwrap();
    let errs: Vec<f64> = d
        .imported
        .streams
        .gnss
        .iter()
        .filter(|f| f.lat_deg.is_finite() && f.quality != trasse_core::stream::FixQuality::NoFix)
        .filter_map(|f| {
            let (e, n) = crs.to_grid(f.lat_deg, f.lon_deg).ok()?;
            truth.error(f.time_s, e, n).map(|(a, b)| a.hypot(b))
        })
        .collect();
    rms(&errs)
}
