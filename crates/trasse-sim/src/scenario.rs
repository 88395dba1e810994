//! The error scenarios of thesis chapter 5 on the position series of a track.
//!
//! The true track is sampled every [`SPACING_M`] (§5.2: "sample points at 10 m
//! interval", 10 m/s so one point per second). Consecutive points give the distance
//! increments `Δd_i` and the step azimuths `θ_i + Δθ_i`; positions are rebuilt with
//! eq. 5.1, `x_{i+1} = x_i + Δd_i·sin(θ_i + Δθ_i)`, `y_{i+1} = y_i + Δd_i·cos(θ_i + Δθ_i)`,
//! after contaminating the increments (x = easting, y = northing):
//!
//! | scenario | contamination | magnitude (thesis) |
//! |---|---|---|
//! | `clean` | none (§5.2) | — |
//! | `distance-noise` | `Δd̃ = Δd + ε`, ε white (eq. 5.2) | σ = 0.05 m (§5.3.1) |
//! | `heading-random-walk` | heading error a random walk (eq. 5.4, 5.8) | 0.005° per step → σ ≈ 0.135° after 729 steps (table 5.1, fig. 5.11: ≈ 0.14°) |
//! | `distance-scale` | `Δd̃ = (1 + e/100)·Δd` (eq. 5.10–5.11) | e = 0.2 % (≈ 14.5 m over the track, fig. 5.18) |
//! | `gyro-bias` | heading error growing `b·t` (§5.4.2) | b = 0.1 °/h: 0.02° after 729 s, ≈ 1.2 m position error at the end as in fig. 5.23 (the caption's "0.1°/s" would give kilometres) |
//! | `combined` | all four together (eq. 5.9, §5.5) | as above |

use crate::{SimError, Track};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use trasse_core::trajectory::{Trajectory, TrajectoryEpoch, TrajectorySource};
use trasse_core::Alignment;

/// Spacing of the position series, m (§5.2).
pub const SPACING_M: f64 = 10.0;
/// Assumed constant speed, m/s (§5.2).
pub const SPEED_MPS: f64 = 10.0;
/// σ of the random distance noise per increment, m (§5.3.1).
pub const DISTANCE_NOISE_SIGMA_M: f64 = 0.05;
/// σ of the heading random-walk step per increment, degrees (table 5.1, fig. 5.11).
pub const HEADING_RW_STEP_DEG: f64 = 0.005;
/// Distance scale error, percent (§5.4.1).
pub const DISTANCE_SCALE_PERCENT: f64 = 0.2;
/// Gyro bias turning into a heading drift, degrees per hour (§5.4.2).
pub const GYRO_BIAS_DEG_PER_H: f64 = 0.1;

/// One of the chapter-5 error scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scenario {
    /// The true positions (§5.2).
    Clean,
    /// Random distance noise, σ 0.05 m (§5.3.1).
    DistanceNoise,
    /// Heading random walk (§5.3.2).
    HeadingRandomWalk,
    /// 0.2 % distance scale error (§5.4.1).
    DistanceScale,
    /// Gyro bias: heading drift (§5.4.2).
    GyroBias,
    /// All of the above (§5.5).
    Combined,
}

impl Scenario {
    /// Every scenario, in thesis order.
    pub const ALL: [Scenario; 6] = [
        Scenario::Clean,
        Scenario::DistanceNoise,
        Scenario::HeadingRandomWalk,
        Scenario::DistanceScale,
        Scenario::GyroBias,
        Scenario::Combined,
    ];

    /// The name used on the command line and as the file stem.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Clean => "clean",
            Scenario::DistanceNoise => "distance-noise",
            Scenario::HeadingRandomWalk => "heading-random-walk",
            Scenario::DistanceScale => "distance-scale",
            Scenario::GyroBias => "gyro-bias",
            Scenario::Combined => "combined",
        }
    }

    /// Parses [`name`](Self::name); the error lists the valid names.
    pub fn parse(name: &str) -> Result<Scenario, SimError> {
        Scenario::ALL.into_iter().find(|s| s.name() == name.trim()).ok_or_else(|| {
            let names: Vec<&str> = Scenario::ALL.iter().map(|s| s.name()).collect();
            SimError::Option(format!("unknown scenario {name:?}; expected one of {}", names.join(", ")))
        })
    }

    fn errors(self) -> ErrorSet {
        let none = ErrorSet { noise_m: 0.0, rw_step_deg: 0.0, scale_percent: 0.0, bias_deg_h: 0.0 };
        match self {
            Scenario::Clean => none,
            Scenario::DistanceNoise => ErrorSet { noise_m: DISTANCE_NOISE_SIGMA_M, ..none },
            Scenario::HeadingRandomWalk => ErrorSet { rw_step_deg: HEADING_RW_STEP_DEG, ..none },
            Scenario::DistanceScale => ErrorSet { scale_percent: DISTANCE_SCALE_PERCENT, ..none },
            Scenario::GyroBias => ErrorSet { bias_deg_h: GYRO_BIAS_DEG_PER_H, ..none },
            Scenario::Combined => ErrorSet {
                noise_m: DISTANCE_NOISE_SIGMA_M,
                rw_step_deg: HEADING_RW_STEP_DEG,
                scale_percent: DISTANCE_SCALE_PERCENT,
                bias_deg_h: GYRO_BIAS_DEG_PER_H,
            },
        }
    }
}

/// The error magnitudes of one scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorSet {
    /// σ of the distance noise per increment, m.
    pub noise_m: f64,
    /// σ of the heading random-walk step per increment, degrees.
    pub rw_step_deg: f64,
    /// Distance scale error, percent.
    pub scale_percent: f64,
    /// Heading drift rate, degrees per hour.
    pub bias_deg_h: f64,
}

/// What `<scenario>.truth.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioTruth {
    /// The scenario.
    pub scenario: Scenario,
    /// Seed of the noise.
    pub seed: u64,
    /// Spacing of the true points, m.
    pub spacing_m: f64,
    /// Assumed speed, m/s (time = distance / speed).
    pub speed_mps: f64,
    /// The error magnitudes applied.
    pub errors: ErrorSet,
    /// The true alignment.
    pub alignment: Alignment,
}

/// The position series of a scenario (time from 0 at the start, 1 s per 10 m).
pub fn scenario_trajectory(track: &Track, scenario: Scenario, seed: u64) -> Trajectory {
    let e = scenario.errors();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(0x5ce0 + scenario as u64);
    let pts = track.alignment.sample(SPACING_M);
    let p0 = pts[0].pose;
    let (mut x, mut y) = (p0.easting_m, p0.northing_m);
    let (mut heading_err_rad, mut t_s) = (0.0, 0.0);
    let mut epochs = Vec::with_capacity(pts.len());
    let mut push = |t_s: f64, x: f64, y: f64, station_m: f64, heading_rad: f64| {
        epochs.push(TrajectoryEpoch {
            time_s: t_s,
            easting_m: x,
            northing_m: y,
            height_m: track.profile.evaluate(station_m).0,
            heading_rad: trasse_core::angle::normalize_azimuth(heading_rad),
            speed_mps: SPEED_MPS,
            sigma_e_m: f64::NAN,
            sigma_n_m: f64::NAN,
            source: TrajectorySource::Simulated,
        })
    };
    let mut last_heading = p0.heading_rad;
    for w in pts.windows(2) {
        let (a, b) = (w[0].pose, w[1].pose);
        let (de, dn) = (b.easting_m - a.easting_m, b.northing_m - a.northing_m);
        let dd = de.hypot(dn);
        let az = de.atan2(dn);
        let step_heading = az + heading_err_rad;
        push(t_s, x, y, w[0].station_m, step_heading);
        last_heading = step_heading;
        let n1: f64 = StandardNormal.sample(&mut rng);
        let n2: f64 = StandardNormal.sample(&mut rng);
        let dd_obs = dd * (1.0 + e.scale_percent / 100.0) + e.noise_m * n1;
        x += dd_obs * step_heading.sin();
        y += dd_obs * step_heading.cos();
        let dt = (w[1].station_m - w[0].station_m) / SPEED_MPS;
        t_s += dt;
        heading_err_rad += e.rw_step_deg.to_radians() * n2 + (e.bias_deg_h / 3600.0).to_radians() * dt;
    }
    let last = pts.last().expect("a sample has points");
    push(t_s, x, y, last.station_m, last_heading);
    Trajectory { crs: Some(track.crs.clone()), gps_week: None, height_datum: Default::default(), epochs }
}

/// Writes `<out_dir>/<scenario>.csv` (trajectory CSV) and `<scenario>.truth.json`
/// atomically; returns the CSV path.
pub fn write_scenario(
    track: &Track,
    scenario: Scenario,
    seed: u64,
    out_dir: &Path,
) -> Result<PathBuf, SimError> {
    let traj = scenario_trajectory(track, scenario, seed);
    let csv = out_dir.join(format!("{}.csv", scenario.name()));
    let truth = ScenarioTruth {
        scenario,
        seed,
        spacing_m: SPACING_M,
        speed_mps: SPEED_MPS,
        errors: scenario.errors(),
        alignment: track.alignment.clone(),
    };
    let json = serde_json::to_string_pretty(&truth).expect("scenario truth serialises");
    trasse_core::atomic::write_bytes_atomically(
        &out_dir.join(format!("{}.truth.json", scenario.name())),
        json.as_bytes(),
    )?;
    trasse_core::atomic::write_bytes_atomically(&csv, traj.to_csv().as_bytes())?;
    Ok(csv)
}
