//! # The scenario zoo: position series that recovery must handle
//!
//! A catalogue of families, each a deterministic function of a seed giving a [`Case`]:
//! the true alignment (with its profile) and a position series along it (time,
//! easting, northing, height, optionally a σ per position) — with **no source
//! label**, so that recovery has to tell the noise from the data. The families cover
//! the error processes and road shapes of issue 15 (item 5):
//!
//! | family | road | series | errors |
//! |---|---|---|---|
//! | `gm-tau{30,100,300,600}-1hz` | thesis §5.2 track | 1 Hz at 15–25 m/s | Gauss–Markov per axis, τ 30–600 s, σ 0.5–3 m (per seed) |
//! | `gm-tau100-{5,10}hz` | thesis track | 5 / 10 Hz | as above, τ 100 s |
//! | `multipath` | thesis track | 1 Hz | Gauss–Markov τ 100 s σ 0.5 m + 3 jumps of 2–10 m for 5–30 s |
//! | `outages` | thesis track | 1 Hz | Gauss–Markov τ 100 s σ 0.5 m, 2 gaps of 1–5 min |
//! | `lane-wander` | thesis track | 10 Hz | survey noise + lateral wander ±0.3 m, 50–300 m wavelengths |
//! | `lane-changes` | thesis track | 10 Hz | survey noise + 3.5 m lane changes over 50–150 m, about every 1.2 km |
//! | `pos-{1,5,10,30}m-gnss` | thesis track | every 1/5/10/30 m (10 m/s) | white, σ 0.3 m |
//! | `pos-{1,5,10,30}m-dr` | thesis track | as above | dead reckoning (thesis eq. 5.1): heading random walk, 0.1 °/h drift, 0.2 % scale, distance noise |
//! | `pos-{1,5,10,30}m-ins` | thesis track | as above | Gauss–Markov σ 0.05 m, τ 60 s |
//! | `thesis-<scenario>` | thesis track | every 10 m | the six chapter-5 scenarios ([`crate::scenario`]) |
//! | `loop` | 270° interchange loop, crosses itself | 10 Hz | survey noise |
//! | `long-arcs` | two arcs of R 1 000–3 000 m (per seed) | 10 Hz | survey noise |
//! | `short-elements` | arcs, clothoids and a line of 15–30 m | 10 Hz at 8–12 m/s | survey noise |
//! | `straight` | a 2 km straight | every 1 m | none |
//!
//! "Survey noise" is white σ 0.02 m plus Gauss–Markov σ 0.05 m, τ 30 s per axis (a
//! post-processed INS). Heights are the profile's plus an error of the horizontal
//! model, independently drawn. Real designs (LandXML read elsewhere) become cases
//! through [`design_case`]. [`score`] compares a recovered alignment with the truth.
//! [`drives`] has drives over several passes and roads (U-turns, junction turns,
//! roundabouts), with the truth of which pass drives which road in which lane.
//!
//! Each family draws from its own ChaCha8 stream (seeded by the seed, stream id from
//! the family name), so adding a family never changes another's cases.

pub mod drives;
mod noise;
mod score;
pub mod table;

pub use noise::{gauss_markov, lag1_correlation, lane_changes, lane_wander, multipath_jumps, std_dev, Jump};
pub use score::{score, Score};

use crate::scenario::{scenario_trajectory, Scenario};
use crate::{parse_track, SimError, Track};
use noise::normal;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;
use trasse_core::alignment::ElementSpec;
use trasse_core::{Alignment, Pose};

/// The thesis §5.2 track (`examples/tracks/thesis-ch5.toml`, compiled in).
const THESIS_TOML: &str = include_str!("../../../../examples/tracks/thesis-ch5.toml");

/// σ of the white part of the survey noise, m.
pub const SURVEY_WHITE_M: f64 = 0.02;
/// σ of the correlated part of the survey noise, m.
pub const SURVEY_GM_M: f64 = 0.05;
/// Correlation time of the correlated part of the survey noise, s.
pub const SURVEY_TAU_S: f64 = 30.0;
/// Speed of the position-only series, m/s (as the thesis, §5.2).
pub const POSITION_ONLY_SPEED_MPS: f64 = 10.0;
/// σ of the GNSS-like white position-only series, m.
pub const POS_GNSS_SIGMA_M: f64 = 0.3;
/// σ of the INS-like position-only series, m.
pub const POS_INS_SIGMA_M: f64 = 0.05;
/// Correlation time of the INS-like position-only series, s.
pub const POS_INS_TAU_S: f64 = 60.0;

/// One test case: the truth and a position series along it.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Family name.
    pub family: String,
    /// Seed.
    pub seed: u64,
    /// The parameters drawn for this seed, in words (e.g. `σ 1.23 m, 18.4 m/s`).
    pub parameters: String,
    /// The true alignment, with its profile.
    pub truth: Alignment,
    /// Time of each position, s from the start.
    pub time_s: Vec<f64>,
    /// Easting of each position, m.
    pub easting_m: Vec<f64>,
    /// Northing of each position, m.
    pub northing_m: Vec<f64>,
    /// Height of each position, m.
    pub height_m: Vec<f64>,
    /// 1σ of each position per axis as a receiver would report it, m (GNSS families only).
    pub sigma_m: Option<Vec<f64>>,
    /// Station on the truth of the point each position was made from, m.
    pub truth_station_m: Vec<f64>,
}

impl Case {
    /// Number of positions.
    pub fn len(&self) -> usize {
        self.easting_m.len()
    }

    /// Whether the series is empty (never for a family's case).
    pub fn is_empty(&self) -> bool {
        self.easting_m.is_empty()
    }

    /// Position errors (observed − true point), m, east and north.
    pub fn errors_m(&self) -> (Vec<f64>, Vec<f64>) {
        let st = self.truth.stationed();
        self.truth_station_m
            .iter()
            .zip(self.easting_m.iter().zip(&self.northing_m))
            .map(|(s, (e, n))| {
                let p = st.pose_at(*s);
                (e - p.easting_m, n - p.northing_m)
            })
            .unzip()
    }

    /// The series as a trajectory CSV without source or σ columns
    /// (`time,easting,northing,height`), as `trasse recover` reads it.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("time,easting,northing,height\n");
        for k in 0..self.len() {
            out.push_str(&format!(
                "{:.3},{:.4},{:.4},{:.4}\n",
                self.time_s[k], self.easting_m[k], self.northing_m[k], self.height_m[k]
            ));
        }
        out
    }

    /// The series as a trajectory (source `external`; the receiver σ per axis where the
    /// family has one, else no σ's).
    pub fn trajectory(&self) -> trasse_core::Trajectory {
        let columns = [&self.time_s[..], &self.easting_m, &self.northing_m, &self.height_m];
        series_trajectory(columns, self.sigma_m.as_deref(), self.truth.crs.clone())
    }
}

/// A position series (time, easting, northing, height; a σ per axis where given) as a
/// trajectory of source `external` without heading or speed.
fn series_trajectory(
    [time_s, easting_m, northing_m, height_m]: [&[f64]; 4],
    sigma_m: Option<&[f64]>,
    crs: Option<String>,
) -> trasse_core::Trajectory {
    let epochs = (0..time_s.len())
        .map(|k| {
            let sigma = sigma_m.map_or(f64::NAN, |s| s[k]);
            trasse_core::TrajectoryEpoch {
                time_s: time_s[k],
                easting_m: easting_m[k],
                northing_m: northing_m[k],
                height_m: height_m[k],
                heading_rad: f64::NAN,
                speed_mps: f64::NAN,
                sigma_e_m: sigma,
                sigma_n_m: sigma,
                source: trasse_core::TrajectorySource::External,
            }
        })
        .collect();
    trasse_core::Trajectory { crs, gps_week: None, height_datum: Default::default(), epochs }
}

/// What a family's errors are.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Recipe {
    Gnss { tau_s: f64, rate_hz: f64 },
    Multipath,
    Outages,
    LaneWander,
    LaneChanges,
    PositionOnly { spacing_m: f64, errors: PositionErrors },
    Thesis(Scenario),
    Loop,
    LongArcs,
    ShortElements,
    Straight,
}

/// Error model of a position-only family.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PositionErrors {
    Gnss,
    Dr,
    Ins,
}

/// One family of the zoo.
#[derive(Debug, Clone, PartialEq)]
pub struct Family {
    /// Name, e.g. `gm-tau100-1hz`.
    pub name: String,
    /// What it holds, in words.
    pub about: String,
    /// Whether every true element is identifiable from the series (long enough against
    /// the noise), so that recovery should give exactly the true element sequence.
    pub identifiable: bool,
    recipe: Recipe,
}

impl Family {
    /// The case of `seed`.
    pub fn case(&self, seed: u64) -> Case {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream_id(&self.name));
        let mut c = build(self.recipe, seed, &mut rng);
        c.family = self.name.clone();
        c
    }
}

/// FNV-1a of the family name: its random stream.
fn stream_id(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

/// Every family, in the order of the table above.
pub fn families() -> Vec<Family> {
    let f = |name: String, about: String, identifiable: bool, recipe: Recipe| Family {
        name,
        about,
        identifiable,
        recipe,
    };
    let mut out = Vec::new();
    for tau_s in [30.0, 100.0, 300.0, 600.0] {
        out.push(f(
            format!("gm-tau{tau_s}-1hz"),
            format!("thesis track, 1 Hz, Gauss–Markov τ {tau_s} s, σ 0.5–3 m"),
            false,
            Recipe::Gnss { tau_s, rate_hz: 1.0 },
        ));
    }
    for rate_hz in [5.0, 10.0] {
        out.push(f(
            format!("gm-tau100-{rate_hz}hz"),
            format!("thesis track, {rate_hz} Hz, Gauss–Markov τ 100 s, σ 0.5–3 m"),
            false,
            Recipe::Gnss { tau_s: 100.0, rate_hz },
        ));
    }
    out.push(f(
        "multipath".into(),
        "thesis track, 1 Hz, Gauss–Markov τ 100 s σ 0.5 m, 3 jumps of 2–10 m for 5–30 s".into(),
        false,
        Recipe::Multipath,
    ));
    out.push(f(
        "outages".into(),
        "thesis track, 1 Hz, Gauss–Markov τ 100 s σ 0.5 m, 2 outages of 1–5 min".into(),
        false,
        Recipe::Outages,
    ));
    out.push(f(
        "lane-wander".into(),
        "thesis track, 10 Hz, survey noise + wander ±0.3 m, 50–300 m".into(),
        true,
        Recipe::LaneWander,
    ));
    out.push(f(
        "lane-changes".into(),
        "thesis track, 10 Hz, survey noise + 3.5 m lane changes over 50–150 m".into(),
        true,
        Recipe::LaneChanges,
    ));
    for errors in [PositionErrors::Gnss, PositionErrors::Dr, PositionErrors::Ins] {
        for spacing_m in [1.0, 5.0, 10.0, 30.0] {
            let (tag, what) = match errors {
                PositionErrors::Gnss => ("gnss", format!("white σ {POS_GNSS_SIGMA_M} m")),
                PositionErrors::Dr => ("dr", "dead reckoning: heading random walk, drift, scale".into()),
                PositionErrors::Ins => {
                    ("ins", format!("Gauss–Markov σ {POS_INS_SIGMA_M} m τ {POS_INS_TAU_S} s"))
                }
            };
            out.push(f(
                format!("pos-{spacing_m}m-{tag}"),
                format!("thesis track, a position every {spacing_m} m, {what}"),
                // 30 m spacing leaves 10 points on the 300 m clothoids: still identifiable
                // for the small errors; white 0.3 m is identifiable at every spacing.
                true,
                Recipe::PositionOnly { spacing_m, errors },
            ));
        }
    }
    for s in Scenario::ALL {
        out.push(f(
            format!("thesis-{}", s.name()),
            format!("thesis ch. 5 scenario {} every 10 m", s.name()),
            true,
            Recipe::Thesis(s),
        ));
    }
    out.push(f(
        "loop".into(),
        "270° loop crossing itself, R 120 m, 10 Hz, survey noise".into(),
        true,
        Recipe::Loop,
    ));
    out.push(f(
        "long-arcs".into(),
        "two arcs of R 1000–3000 m, 900 m long, 10 Hz, survey noise".into(),
        true,
        Recipe::LongArcs,
    ));
    out.push(f(
        "short-elements".into(),
        "elements of 15–30 m (R 60, 80 m), 10 Hz at 8–12 m/s, survey noise".into(),
        true,
        Recipe::ShortElements,
    ));
    out.push(f(
        "straight".into(),
        "a 2 km straight, a point every metre, no noise".into(),
        true,
        Recipe::Straight,
    ));
    out
}

/// The family called `name`.
pub fn family(name: &str) -> Option<Family> {
    families().into_iter().find(|f| f.name == name)
}

/// The thesis §5.2 track (13 elements, 7 290 m, with its profile).
pub fn thesis_track() -> Track {
    parse_track(THESIS_TOML, Path::new("examples/tracks/thesis-ch5.toml")).expect("the thesis track parses")
}

/// A case driving along a design read elsewhere (e.g. a LandXML alignment): 10 Hz at
/// 15–25 m/s with survey noise. Fails when the design cannot be driven (angle points,
/// gaps; see [`Track::from_alignment`]).
pub fn design_case(name: &str, alignment: Alignment, crs: &str, seed: u64) -> Result<Case, SimError> {
    let track = Track::from_alignment(alignment, crs)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream_id(name));
    let speed = rng.random_range(15.0..25.0);
    let mut c = survey_case(&track, 10.0, speed, &mut rng);
    c.family = name.to_string();
    c.seed = seed;
    Ok(c)
}

/// Times and truth stations of a drive at constant speed, `rate_hz` samples a second.
fn drive_samples(track: &Track, rate_hz: f64, speed_mps: f64) -> (Vec<f64>, Vec<f64>) {
    let (s0, s1) = (track.sta_start_m(), track.sta_end_m());
    let n = ((s1 - s0) / speed_mps * rate_hz).floor() as usize;
    let times: Vec<f64> = (0..=n).map(|k| k as f64 / rate_hz).collect();
    let stations = times.iter().map(|t| (s0 + speed_mps * t).min(s1)).collect();
    (times, stations)
}

/// A case from truth stations plus per-sample errors: (east, north, up) and a lateral
/// offset (positive left).
#[allow(clippy::too_many_arguments)]
fn assemble(
    track: &Track,
    seed: u64,
    parameters: String,
    times: Vec<f64>,
    stations: Vec<f64>,
    err: [Vec<f64>; 3],
    lateral_m: Option<Vec<f64>>,
    sigma_m: Option<Vec<f64>>,
) -> Case {
    let st = track.alignment.stationed();
    let mut e = Vec::with_capacity(times.len());
    let mut n = Vec::with_capacity(times.len());
    let mut h = Vec::with_capacity(times.len());
    for (k, s) in stations.iter().enumerate() {
        let p = st.pose_at(*s);
        let off = lateral_m.as_ref().map_or(0.0, |l| l[k]);
        // Left normal of the tangent (sin θ, cos θ) in (E, N): (−cos θ, sin θ).
        e.push(p.easting_m + err[0][k] - off * p.heading_rad.cos());
        n.push(p.northing_m + err[1][k] + off * p.heading_rad.sin());
        h.push(track.profile.evaluate(*s).0 + err[2][k]);
    }
    Case {
        family: String::new(),
        seed,
        parameters,
        truth: track.alignment.clone(),
        time_s: times,
        easting_m: e,
        northing_m: n,
        height_m: h,
        sigma_m,
        truth_station_m: stations,
    }
}

/// Survey noise at the sample times: white + Gauss–Markov per axis.
fn survey_noise(times: &[f64], rng: &mut ChaCha8Rng) -> [Vec<f64>; 3] {
    std::array::from_fn(|_| {
        let gm = gauss_markov(times, SURVEY_GM_M, SURVEY_TAU_S, rng);
        gm.into_iter().map(|x| x + SURVEY_WHITE_M * normal(rng)).collect()
    })
}

/// A 10 Hz-or-so drive with survey noise.
fn survey_case(track: &Track, rate_hz: f64, speed_mps: f64, rng: &mut ChaCha8Rng) -> Case {
    let (times, stations) = drive_samples(track, rate_hz, speed_mps);
    let err = survey_noise(&times, rng);
    let p = format!("{rate_hz} Hz at {speed_mps:.1} m/s, survey noise");
    assemble(track, 0, p, times, stations, err, None, None)
}

fn build(recipe: Recipe, seed: u64, rng: &mut ChaCha8Rng) -> Case {
    let mut c = match recipe {
        Recipe::Gnss { tau_s, rate_hz } => {
            let track = thesis_track();
            let speed = rng.random_range(15.0..25.0);
            let sigma = rng.random_range(0.5..3.0);
            let (times, stations) = drive_samples(&track, rate_hz, speed);
            let err = std::array::from_fn(|_| gauss_markov(&times, sigma, tau_s, rng));
            let sig = Some(vec![sigma; times.len()]);
            let p = format!("{rate_hz} Hz at {speed:.1} m/s, σ {sigma:.2} m, τ {tau_s} s");
            assemble(&track, seed, p, times, stations, err, None, sig)
        }
        Recipe::Multipath => {
            let track = thesis_track();
            let speed = rng.random_range(15.0..25.0);
            let (times, stations) = drive_samples(&track, 1.0, speed);
            let mut err: [Vec<f64>; 3] = std::array::from_fn(|_| gauss_markov(&times, 0.5, 100.0, rng));
            let t1 = *times.last().expect("samples");
            let jumps = multipath_jumps(0.0, t1, 3, rng);
            for (k, t) in times.iter().enumerate() {
                for j in jumps.iter().filter(|j| (j.start_s..j.start_s + j.duration_s).contains(t)) {
                    err[0][k] += j.easting_m;
                    err[1][k] += j.northing_m;
                }
            }
            let sizes: Vec<String> = jumps
                .iter()
                .map(|j| format!("{:.1} m/{:.0} s", j.easting_m.hypot(j.northing_m), j.duration_s))
                .collect();
            let p = format!("1 Hz at {speed:.1} m/s, σ 0.5 m τ 100 s, jumps {}", sizes.join(", "));
            let n = times.len();
            assemble(&track, seed, p, times, stations, err, None, Some(vec![0.5; n]))
        }
        Recipe::Outages => {
            let track = thesis_track();
            let speed = rng.random_range(15.0..25.0);
            let (times, stations) = drive_samples(&track, 1.0, speed);
            let t1 = *times.last().expect("samples");
            // Two outages, one in each half, clear of the ends.
            let gaps: Vec<(f64, f64)> = (0..2)
                .map(|i| {
                    let len = rng.random_range(60.0..300.0_f64).min(0.3 * t1);
                    let lo = (0.05 + 0.5 * i as f64) * t1;
                    let a = rng.random_range(lo..(lo + 0.45 * t1 - len).max(lo + 1.0));
                    (a, a + len)
                })
                .collect();
            let keep: Vec<usize> = (0..times.len())
                .filter(|&k| !gaps.iter().any(|g| times[k] > g.0 && times[k] < g.1))
                .collect();
            let times: Vec<f64> = keep.iter().map(|&k| times[k]).collect();
            let stations: Vec<f64> = keep.iter().map(|&k| stations[k]).collect();
            let err = std::array::from_fn(|_| gauss_markov(&times, 0.5, 100.0, rng));
            let g: Vec<String> = gaps.iter().map(|g| format!("{:.0} s", g.1 - g.0)).collect();
            let p = format!("1 Hz at {speed:.1} m/s, σ 0.5 m τ 100 s, outages {}", g.join(", "));
            let n = times.len();
            assemble(&track, seed, p, times, stations, err, None, Some(vec![0.5; n]))
        }
        Recipe::LaneWander => {
            let track = thesis_track();
            let speed = rng.random_range(15.0..25.0);
            let (times, stations) = drive_samples(&track, 10.0, speed);
            let err = survey_noise(&times, rng);
            let (lat, waves) = lane_wander(&stations, 0.3, rng);
            let w: Vec<String> = waves.iter().map(|l| format!("{l:.0}")).collect();
            let p = format!("10 Hz at {speed:.1} m/s, wander ±0.3 m at {} m", w.join("/"));
            assemble(&track, seed, p, times, stations, err, Some(lat), None)
        }
        Recipe::LaneChanges => {
            let track = thesis_track();
            let speed = rng.random_range(15.0..25.0);
            let (times, stations) = drive_samples(&track, 10.0, speed);
            let err = survey_noise(&times, rng);
            let (s0, s1) = (track.sta_start_m(), track.sta_end_m());
            let (lat, changes) = lane_changes(&stations, s0, s1, 3.5, 1200.0, rng);
            let p = format!("10 Hz at {speed:.1} m/s, {} lane changes of 3.5 m", changes.len());
            assemble(&track, seed, p, times, stations, err, Some(lat), None)
        }
        Recipe::PositionOnly { spacing_m, errors } => position_only(spacing_m, errors, seed, rng),
        Recipe::Thesis(s) => {
            let track = thesis_track();
            let traj = scenario_trajectory(&track, s, seed);
            let stations: Vec<f64> =
                track.alignment.sample(crate::scenario::SPACING_M).iter().map(|p| p.station_m).collect();
            let ep = &traj.epochs;
            Case {
                family: String::new(),
                seed,
                parameters: format!("scenario {} every {} m", s.name(), crate::scenario::SPACING_M),
                truth: track.alignment.clone(),
                time_s: ep.iter().map(|e| e.time_s).collect(),
                easting_m: ep.iter().map(|e| e.easting_m).collect(),
                northing_m: ep.iter().map(|e| e.northing_m).collect(),
                height_m: ep.iter().map(|e| e.height_m).collect(),
                sigma_m: None,
                truth_station_m: stations,
            }
        }
        Recipe::Loop => {
            let track = loop_track();
            let speed = rng.random_range(12.0..18.0);
            survey_case(&track, 10.0, speed, rng)
        }
        Recipe::LongArcs => {
            let r1 = rng.random_range(1000.0..3000.0);
            let r2 = rng.random_range(1000.0..3000.0);
            let track = long_arcs_track(r1, r2);
            let speed = rng.random_range(15.0..25.0);
            let mut c = survey_case(&track, 10.0, speed, rng);
            c.parameters = format!("R {r1:.0} m and {r2:.0} m, {}", c.parameters);
            c
        }
        Recipe::ShortElements => {
            let track = short_elements_track();
            let speed = rng.random_range(8.0..12.0);
            survey_case(&track, 10.0, speed, rng)
        }
        Recipe::Straight => {
            let track = chain_track("straight", 90.0, &[ElementSpec::Line { length_m: 2000.0 }]);
            let (times, stations) = drive_samples(&track, 1.0, 1.0);
            let zero = vec![0.0; times.len()];
            let err = [zero.clone(), zero.clone(), zero];
            assemble(&track, seed, "a point every 1 m, exact".into(), times, stations, err, None, None)
        }
    };
    c.seed = seed;
    c
}

/// Position-only series of the thesis track (10 m/s, one position every `spacing_m`).
fn position_only(spacing_m: f64, errors: PositionErrors, seed: u64, rng: &mut ChaCha8Rng) -> Case {
    let track = thesis_track();
    let stations: Vec<f64> = track.alignment.sample(spacing_m).iter().map(|p| p.station_m).collect();
    let times: Vec<f64> = stations.iter().map(|s| (s - stations[0]) / POSITION_ONLY_SPEED_MPS).collect();
    match errors {
        PositionErrors::Gnss => {
            let err = std::array::from_fn(|_| gauss_markov(&times, POS_GNSS_SIGMA_M, 0.0, rng));
            let p = format!("every {spacing_m} m, white σ {POS_GNSS_SIGMA_M} m");
            assemble(&track, seed, p, times, stations, err, None, None)
        }
        PositionErrors::Ins => {
            let err = std::array::from_fn(|_| gauss_markov(&times, POS_INS_SIGMA_M, POS_INS_TAU_S, rng));
            let p = format!("every {spacing_m} m, σ {POS_INS_SIGMA_M} m τ {POS_INS_TAU_S} s");
            assemble(&track, seed, p, times, stations, err, None, None)
        }
        PositionErrors::Dr => dead_reckoned(&track, spacing_m, &stations, times, seed, rng),
    }
}

/// Dead reckoning as thesis eq. 5.1 with the chapter-5 magnitudes scaled to the
/// spacing: heading random walk 0.005° per √10 m, drift 0.1 °/h, scale 0.2 %,
/// distance noise 0.05 m per √10 m.
fn dead_reckoned(
    track: &Track,
    spacing_m: f64,
    stations: &[f64],
    times: Vec<f64>,
    seed: u64,
    rng: &mut ChaCha8Rng,
) -> Case {
    use crate::scenario::{
        DISTANCE_NOISE_SIGMA_M, DISTANCE_SCALE_PERCENT, GYRO_BIAS_DEG_PER_H, HEADING_RW_STEP_DEG,
    };
    let st = track.alignment.stationed();
    let per_step = (spacing_m / crate::scenario::SPACING_M).sqrt();
    let rw_rad = HEADING_RW_STEP_DEG.to_radians() * per_step;
    let noise_m = DISTANCE_NOISE_SIGMA_M * per_step;
    let bias_rad_s = (GYRO_BIAS_DEG_PER_H / 3600.0).to_radians();
    let p0 = st.pose_at(stations[0]);
    let (mut x, mut y, mut heading_err) = (p0.easting_m, p0.northing_m, 0.0);
    let (mut e, mut n) = (vec![x], vec![y]);
    for w in stations.windows(2) {
        let (a, b) = (st.pose_at(w[0]), st.pose_at(w[1]));
        let (de, dn) = (b.easting_m - a.easting_m, b.northing_m - a.northing_m);
        let az = de.atan2(dn) + heading_err;
        let dd = de.hypot(dn) * (1.0 + DISTANCE_SCALE_PERCENT / 100.0) + noise_m * normal(rng);
        x += dd * az.sin();
        y += dd * az.cos();
        e.push(x);
        n.push(y);
        heading_err += rw_rad * normal(rng) + bias_rad_s * (w[1] - w[0]) / POSITION_ONLY_SPEED_MPS;
    }
    let err_e: Vec<f64> = stations.iter().zip(&e).map(|(s, x)| x - st.pose_at(*s).easting_m).collect();
    let err_n: Vec<f64> = stations.iter().zip(&n).map(|(s, y)| y - st.pose_at(*s).northing_m).collect();
    let p = format!("every {spacing_m} m, dead reckoning (thesis ch. 5 magnitudes)");
    let zero = vec![0.0; stations.len()];
    assemble(track, seed, p, times, stations.to_vec(), [err_e, err_n, zero], None, None)
}

/// A track from a chain of elements starting at a fixed point, with a flat profile.
fn chain_track(name: &str, azimuth_deg: f64, specs: &[ElementSpec]) -> Track {
    let start = Pose::new(500_000.0, 5_400_000.0, azimuth_deg.to_radians());
    let a = Alignment::from_chain(name, start, 0.0, specs).expect("a valid chain");
    Track::from_alignment(a, "EPSG:25832").expect("a drivable track")
}

fn clothoid(length_m: f64, k0: f64, k1: f64) -> ElementSpec {
    ElementSpec::Clothoid { length_m, curvature_start_per_m: k0, curvature_end_per_m: k1 }
}

/// A 270° interchange loop: line – clothoid – arc R 120 m – clothoid – line, the last
/// line crossing the first.
pub fn loop_track() -> Track {
    let (r, lc) = (120.0, 80.0);
    let k = 1.0 / r;
    let arc_rad = 1.5 * std::f64::consts::PI - lc / r;
    chain_track(
        "loop",
        0.0,
        &[
            ElementSpec::Line { length_m: 400.0 },
            clothoid(lc, 0.0, k),
            ElementSpec::Arc { length_m: arc_rad * r, curvature_per_m: k },
            clothoid(lc, k, 0.0),
            ElementSpec::Line { length_m: 400.0 },
        ],
    )
}

/// A curve: clothoid from the tangent, arc of curvature `k_per_m`, clothoid back.
fn curve(transition_m: f64, arc_m: f64, k_per_m: f64) -> [ElementSpec; 3] {
    [
        clothoid(transition_m, 0.0, k_per_m),
        ElementSpec::Arc { length_m: arc_m, curvature_per_m: k_per_m },
        clothoid(transition_m, k_per_m, 0.0),
    ]
}

/// Line, curve, line, curve, line.
fn two_curves(name: &str, azimuth_deg: f64, lines_m: [f64; 3], curves: [[ElementSpec; 3]; 2]) -> Track {
    let line = |length_m| ElementSpec::Line { length_m };
    let mut specs = vec![line(lines_m[0])];
    specs.extend(curves[0]);
    specs.push(line(lines_m[1]));
    specs.extend(curves[1]);
    specs.push(line(lines_m[2]));
    chain_track(name, azimuth_deg, &specs)
}

/// Two long flat arcs (radii `r1_m` right, `r2_m` left, 900 m) with 150 m clothoids.
pub fn long_arcs_track(r1_m: f64, r2_m: f64) -> Track {
    let curves = [curve(150.0, 900.0, -1.0 / r1_m), curve(150.0, 900.0, 1.0 / r2_m)];
    two_curves("long-arcs", 30.0, [400.0; 3], curves)
}

/// Elements of 15–30 m: two tight curves (R 60 m left, R 80 m right) joined by a 30 m line.
pub fn short_elements_track() -> Track {
    let curves = [curve(20.0, 25.0, 1.0 / 60.0), curve(15.0, 30.0, -1.0 / 80.0)];
    two_curves("short-elements", 90.0, [120.0, 30.0, 120.0], curves)
}

#[cfg(test)]
mod tests;
