//! # trasse-recover: from a position time series to road design elements
//!
//! Recovers the horizontal alignment (tangents, circular arcs, clothoids) and the
//! vertical profile (grades, parabolic vertical curves) from positions along a road —
//! a georeferenced trajectory, a GNSS track, or plain `(E, N[, h])` series — following
//! Ogonda (2009) ch. 4–5 and appendix 3, and going further where the thesis stopped
//! (it "did not achieve a clearly defined geometric sequence" on real data, ch. 7):
//!
//! 1. **Clean-up and arc length** ([`arclength`], eq. 4.66–4.72): stops (speed ≈ 0,
//!    duplicated positions) collapse to one weighted point; stations are the arc
//!    length of the fitted curve.
//! 2. **Splines** ([`spline`]): not-a-knot interpolation (table 4.3, eq. 4.45–4.50) or
//!    the Reinsch smoothing spline with λ from the measurement σ or from generalised
//!    cross-validation; both O(n) by banded solves ([`banded`]).
//! 3. **Curvature and heading** ([`curvature`], eq. 4.61). A track that turns more
//!    sharply than any vehicle (a radius below 4 m over a few metres: it reverses on
//!    itself, or turns corners on the spot) is refused here, naming the point.
//! 4. **Segmentation** ([`segment`]): the curvature diagram split into line / arc /
//!    clothoid pieces by penalised least squares (BIC, PELT dynamic programming with a
//!    bounded candidate set, so that time stays linear where nothing changes).
//! 5. **Least squares on the positions** ([`chain`], [`fit`]): all element parameters
//!    together (start pose, lengths, arc and junction curvatures; G1 everywhere, G2
//!    where clothoids join), orthogonal distances, Levenberg–Marquardt with each step
//!    solved exactly in O(n) by a Riccati recursion, σ of every parameter.
//! 6. **Model selection on the positions** ([`select`]): clothoids that collapse
//!    become curvature jumps, arcs that are not curved become tangents, neighbours
//!    merge, transitions appear at jumps — each by ΔBIC of a local refit; radii beyond
//!    [`RecoverOptions::max_curve_radius_m`] are tangents.
//!    Pieces left far above the noise are cut by a finer segmentation of their
//!    stretch ([`resegment`]). On dead-reckoned tracks, whose position errors are random walks, splits that
//!    the curvature domain cannot tell from noise are undone ([`simplify`]). Whether a
//!    track is dead-reckoned is identified from its own residuals (white, Gauss–Markov
//!    or heading random walk by BIC: [`NoiseEstimate`], [`Recovery::noise`]), never
//!    from its source label.
//!    After the final fit every element is tested against the simpler design element
//!    with its fitted parameters and their covariance under the residuals' correlated
//!    noise: clothoids between two curves whose end curvatures differ by less than
//!    3σ become arcs, arcs or transitions whose curvature is within 3σ of 0 become
//!    tangents, arcs of one curvature merge (`recover/plausible.rs`).
//!    Tracks longer than [`RecoverOptions::block_points`] go through steps 4–6 in
//!    overlapping blocks (in parallel), joined at a piece boundary both neighbours
//!    found and fitted once more as a whole: time linear in the length.
//! 7. **Vertical profile** ([`profile`]; PVIs whose grade change is below
//!    [`RecoverOptions::min_grade_change_percent`] or 3σ merge) and **design checks**
//!    ([`design`], RAS-L table `schemas/design-speed-ras-l.toml`).
//! 8. **σ's**: the least-squares covariance scaled by the a-posteriori variance factor
//!    and by the integrated autocorrelation time of the residuals (Sokal's window),
//!    raised to those of an element-local least-squares sandwich under the identified
//!    correlated noise (Gauss–Markov, heading random walk), the start positions never
//!    below the trajectory's own σ there
//!    ([`trasse_core::alignment::ElementQuality`] says what each one is).
//!
//! Entry points: [`recover`] for a [`Trajectory`], [`recover_points`] for plain series;
//! both check the options first ([`RecoverOptions::validate`]) and refuse an alignment
//! that misses its trajectory ([`MAX_RESIDUAL_RMS_M`]) or differs from its length.
//! The result is the core [`Alignment`] model (with [`trasse_core::alignment::ElementQuality`] σ's
//! and residual RMS per element) plus the observed and fitted curvature series.

// Banded solvers and quadrature read best with explicit indices.
#![allow(clippy::needless_range_loop)]
// The walk through the stages above links the crate-private modules that implement
// them: `cargo doc --document-private-items` renders those links for a maintainer.
#![allow(rustdoc::private_intra_doc_links)]

mod arclength;
mod autocorr;
mod banded;
mod chain;
mod curvature;
mod debug;
mod design;
mod drive;
mod fit;
mod profile;
mod recover;
mod resegment;
mod segment;
mod select;
mod simplify;
mod spline;

pub use drive::{recover_drive, DriveRecovery, PassesMode};

use trasse_core::registry::CurvatureSample;
use trasse_core::{Alignment, Error, Result, Trajectory};

/// How the positions are smoothed before curvature is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Smoothing {
    /// σ unknown: generalised cross-validation.
    Gcv,
    /// Every position has this σ (m): the unbiased-risk λ for it.
    SigmaM(f64),
    /// The trajectory's per-epoch σ where given, else GCV.
    FromTrajectory,
    /// No smoothing: the not-a-knot interpolating spline (exact data, thesis §5.2).
    Interpolate,
}

/// Whether a global curvature bias (a gyro heading drift, dead reckoning) is fitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeadingBias {
    /// Never.
    Off,
    /// Always: tangents then carry the bias, which is removed from the result.
    Estimate,
    /// When the trajectory's own residuals identify its noise as a heading random walk
    /// (dead reckoning, see [`NoiseKind::HeadingRandomWalk`]), whatever its source
    /// label says.
    Auto,
}

/// Options of [`recover`].
#[derive(Debug, Clone, PartialEq)]
pub struct RecoverOptions {
    /// Name of the recovered alignment.
    pub name: String,
    /// Station of the first point, m.
    pub sta_start_m: f64,
    /// Smoothing of the positions.
    pub smoothing: Smoothing,
    /// Heading-bias estimation.
    pub heading_bias: HeadingBias,
    /// Design speed for the element checks, km/h (`None`: no checks).
    pub design_speed_kmh: Option<f64>,
    /// Shortest element the segmentation proposes and selection keeps unquestioned, m.
    pub min_element_m: f64,
    /// Multiplier of the BIC penalty in the curvature segmentation.
    pub penalty_scale: f64,
    /// Consecutive epochs closer than this merge (stops), m.
    pub min_step_m: f64,
    /// Epochs slower than this merge with their stop, m/s.
    pub stop_speed_mps: f64,
    /// Levenberg–Marquardt iterations per fit.
    pub max_iterations: usize,
    /// Passes of model selection.
    pub selection_passes: usize,
    /// Largest radius recovered as a curve, m: an arc flatter than this, or a clothoid
    /// whose curvature stays below its inverse, is a tangent (Civil 3D's Best Fit has
    /// the same setting, "Maximum Radius For Curve Detection"). The default, 25 km, lies
    /// well above the radii designs use (RAS-L's largest recommended radii are a few
    /// kilometres) and below the curvature a straight's noise or drift shows.
    pub max_curve_radius_m: f64,
    /// Smallest grade change a PVI of the vertical profile keeps, % (changes below
    /// it, or below 3σ of the fitted grades, merge the PVI's grades). The default,
    /// 0.1 %, is the finest step designs give grades in.
    pub min_grade_change_percent: f64,
    /// Points per block on long tracks: a track of more points is recovered in
    /// overlapping blocks of about this many, joined and fitted once more as a whole,
    /// so that time grows linearly with its length (and blocks run in parallel). 0: never.
    pub block_points: usize,
}

impl Default for RecoverOptions {
    fn default() -> Self {
        RecoverOptions {
            name: "recovered".into(),
            sta_start_m: 0.0,
            smoothing: Smoothing::FromTrajectory,
            heading_bias: HeadingBias::Auto,
            design_speed_kmh: None,
            min_element_m: 12.0,
            penalty_scale: 1.0,
            min_step_m: 0.05,
            stop_speed_mps: 0.2,
            max_iterations: 40,
            selection_passes: 8,
            max_curve_radius_m: 25_000.0,
            min_grade_change_percent: 100.0 * profile::MIN_GRADE_CHANGE,
            block_points: 60_000,
        }
    }
}

impl RecoverOptions {
    /// Checks every option against the range in which recovery means something; the
    /// error names the option, its value and the range. [`recover`] and
    /// [`recover_points`] call it first (a σ of 1e308 m once made the smoothing's
    /// weights 0 and recovery panic).
    pub fn validate(&self) -> Result<()> {
        fn within(name: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(())
            } else {
                Err(Error::invalid(
                    format!("recovery option {name}"),
                    format!("{v}{unit} is outside {lo}–{hi}{unit}"),
                ))
            }
        }
        if let Smoothing::SigmaM(s) = self.smoothing {
            within("smoothing σ", s, 1e-4, 100.0, " m")?;
        }
        within("sta_start_m", self.sta_start_m, -1e8, 1e8, " m")?;
        if let Some(v) = self.design_speed_kmh {
            within("design speed", v, 10.0, 300.0, " km/h")?;
        }
        within("min_element_m", self.min_element_m, 1.0, 1000.0, " m")?;
        within("penalty_scale", self.penalty_scale, 1e-3, 1e3, "")?;
        within("min_step_m", self.min_step_m, 0.0, 100.0, " m")?;
        within("stop_speed_mps", self.stop_speed_mps, 0.0, 10.0, " m/s")?;
        within("max_iterations", self.max_iterations as f64, 1.0, 10_000.0, "")?;
        within("max_curve_radius_m", self.max_curve_radius_m, 500.0, 1e7, " m")?;
        within("min_grade_change_percent", self.min_grade_change_percent, 0.0, 5.0, " %")?;
        within("selection_passes", self.selection_passes as f64, 0.0, 1000.0, "")?;
        if self.block_points != 0 {
            within("block_points", self.block_points as f64, 1000.0, 1e9, " (or 0)")?;
        }
        Ok(())
    }
}

/// Largest RMS of the position residuals a recovered alignment may have, m. A road's
/// alignment fits a survey trajectory to centimetres and a GNSS-only one to a few
/// metres; an alignment further off (a fit that could not follow 15 m of noise at 20 m
/// spacing ended 731 m off, one of a heading random walk 960 m off) describes no road,
/// and recovery fails instead of returning it.
pub const MAX_RESIDUAL_RMS_M: f64 = 10.0;

/// Which process the lateral position errors follow, identified from the trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseKind {
    /// Residuals below a millimetre RMS: exact data, nothing to identify.
    Exact,
    /// Independent errors (GNSS fixes, a survey).
    White,
    /// First-order Gauss–Markov (AR(1)) errors: a GNSS receiver's or a fused
    /// trajectory's slowly varying position error.
    GaussMarkov,
    /// A heading random walk integrated into the positions: dead reckoning.
    HeadingRandomWalk,
}

impl NoiseKind {
    /// Lower-case name for reports.
    pub fn as_str(self) -> &'static str {
        match self {
            NoiseKind::Exact => "exact",
            NoiseKind::White => "white",
            NoiseKind::GaussMarkov => "gauss-markov",
            NoiseKind::HeadingRandomWalk => "heading-random-walk",
        }
    }
}

/// The noise model identified from a trajectory's own residuals (a probe fit before
/// model selection; white, Gauss–Markov and heading random walk compared by BIC). It
/// decides [`HeadingBias::Auto`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseEstimate {
    /// The process with the lowest BIC.
    pub kind: NoiseKind,
    /// 1σ (RMS) of the probe fit's lateral residuals, m.
    pub sigma_m: f64,
    /// Gauss–Markov correlation length (1/e distance of the lag correlation), m; NaN
    /// for the other kinds.
    pub correlation_length_m: f64,
    /// Heading random walk: 1σ of the heading change per √m of track, rad/√m; NaN for
    /// the other kinds.
    pub heading_walk_rad_per_sqrt_m: f64,
    /// BIC margin of the chosen process over the next best (≥ 0; > 10 is very strong).
    pub evidence: f64,
}

impl std::fmt::Display for NoiseEstimate {
    /// One line for logs, e.g. `gauss-markov σ 0.031 m, correlation 1870 m`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} σ {:.3} m", self.kind.as_str(), self.sigma_m)?;
        match self.kind {
            NoiseKind::GaussMarkov => write!(f, ", correlation {:.0} m", self.correlation_length_m),
            NoiseKind::HeadingRandomWalk => {
                write!(f, ", heading walk {:.2e} rad/√m", self.heading_walk_rad_per_sqrt_m)
            }
            _ => Ok(()),
        }
    }
}

/// What [`recover`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovery {
    /// The recovered alignment (elements with σ's and residual RMS, profile when heights were given).
    pub alignment: Alignment,
    /// Observed (bias removed) and fitted curvature at every point used.
    pub curvature: Vec<CurvatureSample>,
    /// Estimated curvature bias and its σ, 1/m (when estimated).
    pub heading_bias_per_m: Option<(f64, f64)>,
    /// RMS of the orthogonal position residuals, m.
    pub residual_rms_m: f64,
    /// A-posteriori σ of unit weight (≈ 1 when the given σ's were right).
    pub sigma0: f64,
    /// Smoothing parameter used (0 for interpolation).
    pub smoothing_lambda: f64,
    /// Equivalent kernel width of the smoothing, m.
    pub smoothing_bandwidth_m: f64,
    /// Points after merging stops.
    pub points_used: usize,
    /// LM iterations of the final fit.
    pub iterations: usize,
    /// Blocks the track was recovered in (1: as a whole; see [`RecoverOptions::block_points`]).
    pub blocks: usize,
    /// The noise identified from the trajectory's residuals: what decides
    /// [`HeadingBias::Auto`] and raises the σ's of [`trasse_core::alignment::ElementQuality`] under a
    /// correlated process (identified in every heading-bias mode; `None` only for a
    /// recovery not made by [`recover`] or [`recover_points`]).
    pub noise: Option<NoiseEstimate>,
}

/// Recovers the alignment of a trajectory (grid coordinates of its CRS).
///
/// A trajectory that steps faster than a road vehicle drives
/// ([`trasse_core::trajectory::MAX_ROAD_SPEED_MPS`]) is an error: its jumps are faults
/// of its source, and no alignment fits them.
pub fn recover(trajectory: &Trajectory, options: &RecoverOptions) -> Result<Recovery> {
    options.validate()?;
    let ep = &trajectory.epochs;
    let jumps = trajectory.impossible_steps();
    if let Some(j) = jumps.first() {
        return Err(Error::invalid(
            "trajectory",
            format!(
                "moves {:.1} m in {:.3} s from GPS time {:.3} s, faster than {} m/s: \
                 not a vehicle's path ({} such step(s); check the source, e.g. the van profile's counter_modulus or the GNSS)",
                j.distance_m,
                j.dt_s,
                ep[j.index].time_s - j.dt_s,
                trasse_core::trajectory::MAX_ROAD_SPEED_MPS,
                jumps.len()
            ),
        ));
    }
    let e: Vec<f64> = ep.iter().map(|x| x.easting_m).collect();
    let n: Vec<f64> = ep.iter().map(|x| x.northing_m).collect();
    let h: Vec<f64> = ep.iter().map(|x| x.height_m).collect();
    let sigma: Vec<f64> = ep
        .iter()
        .map(|x| {
            let (a, b) = (x.sigma_e_m, x.sigma_n_m);
            match (a.is_finite(), b.is_finite()) {
                (true, true) => ((a * a + b * b) / 2.0).sqrt(),
                (true, false) => a,
                (false, true) => b,
                _ => f64::NAN,
            }
        })
        .collect();
    let speed: Vec<f64> = ep.iter().map(|x| x.speed_mps).collect();
    let input = recover::Input {
        e: &e,
        n: &n,
        h: h.iter().any(|v| v.is_finite()).then_some(&h[..]),
        sigma_m: sigma.iter().any(|v| v.is_finite()).then_some(&sigma[..]),
        speed_mps: speed.iter().any(|v| v.is_finite()).then_some(&speed[..]),
        crs: trajectory.crs.clone(),
    };
    recover::run(&input, options)
}

/// Recovers the alignment of plain series: easting, northing (m, drive order) and
/// optionally heights (m, `NaN` where unknown) and a σ per position (m).
pub fn recover_points(
    easting_m: &[f64],
    northing_m: &[f64],
    height_m: Option<&[f64]>,
    sigma_m: Option<&[f64]>,
    options: &RecoverOptions,
) -> Result<Recovery> {
    options.validate()?;
    let input =
        recover::Input { e: easting_m, n: northing_m, h: height_m, sigma_m, speed_mps: None, crs: None };
    recover::run(&input, options)
}
