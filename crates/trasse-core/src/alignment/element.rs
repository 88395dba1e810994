//! One horizontal design element: line, circular arc or clothoid, with its start pose.

use super::integrate::displacement;
use crate::angle::normalize_azimuth;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// A point with an azimuth in the grid frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Grid easting, m.
    pub easting_m: f64,
    /// Grid northing, m.
    pub northing_m: f64,
    /// Azimuth clockwise from grid north, rad.
    pub heading_rad: f64,
}

impl Pose {
    /// A pose from its parts.
    pub fn new(easting_m: f64, northing_m: f64, heading_rad: f64) -> Self {
        Pose { easting_m, northing_m, heading_rad }
    }
    /// Horizontal distance to another pose, m.
    pub fn distance_to(&self, other: &Pose) -> f64 {
        (self.easting_m - other.easting_m).hypot(self.northing_m - other.northing_m)
    }
}

/// The kind of a horizontal element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ElementKind {
    /// Straight (tangent), κ = 0.
    Line,
    /// Circular arc, κ constant ≠ 0.
    Arc,
    /// Clothoid (Euler spiral), κ linear in station (`A² = R·L`, thesis eq. 2.11).
    Clothoid,
}

impl ElementKind {
    /// Lower-case name (`line`, `arc`, `clothoid`) as used in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            ElementKind::Line => "line",
            ElementKind::Arc => "arc",
            ElementKind::Clothoid => "clothoid",
        }
    }
}

/// Sense of rotation of a curved element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Rotation {
    /// Clockwise, a right turn (κ < 0).
    Cw,
    /// Counter-clockwise, a left turn (κ > 0).
    Ccw,
}

/// Fit quality and design check of one element, filled by recovery (all optional).
///
/// The σ's are 1σ (one standard deviation) of the recovered quantity under the noise
/// the fit's residuals show: the least-squares covariance scaled by the a-posteriori
/// variance factor and by the residuals' integrated autocorrelation time (correlated
/// errors hold fewer independent observations than points), and raised to those under
/// the noise process identified from the data where it is correlated (a Gauss–Markov
/// wander, a dead-reckoned heading's random walk: drifts the fit absorbs and its
/// residuals do not show). An error common to a whole stretch of the trajectory (a
/// GNSS bias) leaves no residual and is not in them, except in the start position's
/// σ, which is never below the trajectory's own stated σ there. Errors along the track
/// (an odometer's noise or scale) are not in the radii's σ.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ElementQuality {
    /// 1σ of the radius (arcs) or of the end radius (clothoids, `R = 1/κ` at the end), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_radius_m: Option<f64>,
    /// 1σ of the element length, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_length_m: Option<f64>,
    /// 1σ of the element's start position (the tangent point), horizontal: the root
    /// of the easting and northing variances, at least the trajectory's stated σ
    /// averaged over one correlation length around it, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma_position_m: Option<f64>,
    /// RMS of the position residuals of the points fitted to this element, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residual_rms_m: Option<f64>,
    /// Number of observed points fitted to this element.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<u64>,
    /// Design-check verdict (`ok`, or what failed), see `schemas/`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design_check: Option<String>,
}

/// A horizontal element: kind, start pose, length and curvature at both ends.
///
/// Curvature is linear in station from `curvature_start_per_m` to
/// `curvature_end_per_m` (equal for arcs, both zero for lines), positive to the left.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Element {
    /// Kind.
    pub kind: ElementKind,
    /// Pose at the element start.
    pub start: Pose,
    /// Length along the element, m (> 0).
    pub length_m: f64,
    /// Curvature at the start, 1/m, positive left.
    pub curvature_start_per_m: f64,
    /// Curvature at the end, 1/m, positive left.
    pub curvature_end_per_m: f64,
    /// Fit quality, when the element was recovered from observations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quality: Option<ElementQuality>,
}

impl Element {
    /// A straight of `length_m` from `start`.
    pub fn line(start: Pose, length_m: f64) -> Result<Self> {
        Self::new(ElementKind::Line, start, length_m, 0.0, 0.0)
    }

    /// A circular arc; `curvature_per_m` positive for a left turn.
    pub fn arc(start: Pose, length_m: f64, curvature_per_m: f64) -> Result<Self> {
        Self::new(ElementKind::Arc, start, length_m, curvature_per_m, curvature_per_m)
    }

    /// A clothoid with curvature going linearly from `k_start` to `k_end`.
    pub fn clothoid(start: Pose, length_m: f64, k_start_per_m: f64, k_end_per_m: f64) -> Result<Self> {
        Self::new(ElementKind::Clothoid, start, length_m, k_start_per_m, k_end_per_m)
    }

    /// Checks kind against curvatures and that all numbers are finite.
    pub fn new(
        kind: ElementKind,
        start: Pose,
        length_m: f64,
        curvature_start_per_m: f64,
        curvature_end_per_m: f64,
    ) -> Result<Self> {
        let what = || format!("{} element", kind.as_str());
        let finite = [start.easting_m, start.northing_m, start.heading_rad, length_m]
            .into_iter()
            .chain([curvature_start_per_m, curvature_end_per_m])
            .all(f64::is_finite);
        if !finite {
            return Err(Error::invalid(what(), "non-finite coordinate, length or curvature"));
        }
        if length_m <= 0.0 {
            return Err(Error::invalid(what(), format!("length must be > 0 m, got {length_m}")));
        }
        match kind {
            ElementKind::Line if curvature_start_per_m != 0.0 || curvature_end_per_m != 0.0 => {
                return Err(Error::invalid(what(), "a line has zero curvature"));
            }
            ElementKind::Arc
                if curvature_start_per_m == 0.0 || curvature_start_per_m != curvature_end_per_m =>
            {
                return Err(Error::invalid(what(), "an arc has one non-zero curvature"));
            }
            ElementKind::Clothoid if curvature_start_per_m == curvature_end_per_m => {
                return Err(Error::invalid(what(), "a clothoid's curvature must change"));
            }
            _ => {}
        }
        let start = Pose { heading_rad: normalize_azimuth(start.heading_rad), ..start };
        Ok(Element { kind, start, length_m, curvature_start_per_m, curvature_end_per_m, quality: None })
    }

    /// Rate of change of curvature `dκ/ds`, 1/m².
    pub fn curvature_rate_per_m2(&self) -> f64 {
        (self.curvature_end_per_m - self.curvature_start_per_m) / self.length_m
    }

    /// Curvature at local distance `s_m` from the element start (clamped to the element).
    pub fn curvature_at(&self, s_m: f64) -> f64 {
        let s = s_m.clamp(0.0, self.length_m);
        self.curvature_start_per_m + self.curvature_rate_per_m2() * s
    }

    /// Azimuth at local distance `s_m` (not clamped: extends the element's law).
    pub fn heading_at(&self, s_m: f64) -> f64 {
        let turn = self.curvature_start_per_m * s_m + 0.5 * self.curvature_rate_per_m2() * s_m * s_m;
        normalize_azimuth(self.start.heading_rad - turn)
    }

    /// Pose at local distance `s_m` from the start (extends the element's law beyond its ends).
    pub fn pose_at(&self, s_m: f64) -> Pose {
        let (de, dn) = displacement(
            self.start.heading_rad,
            self.curvature_start_per_m,
            self.curvature_rate_per_m2(),
            s_m,
        );
        Pose {
            easting_m: self.start.easting_m + de,
            northing_m: self.start.northing_m + dn,
            heading_rad: self.heading_at(s_m),
        }
    }

    /// Pose at the element end.
    pub fn end(&self) -> Pose {
        self.pose_at(self.length_m)
    }

    /// Total change of azimuth along the element, rad (negative for a left turn).
    pub fn deflection_rad(&self) -> f64 {
        -0.5 * (self.curvature_start_per_m + self.curvature_end_per_m) * self.length_m
    }

    /// Radius of an arc, m (`None` for lines and clothoids).
    pub fn radius_m(&self) -> Option<f64> {
        (self.kind == ElementKind::Arc).then(|| 1.0 / self.curvature_start_per_m.abs())
    }

    /// Radius at the start, m (`inf` for zero curvature).
    pub fn radius_start_m(&self) -> f64 {
        1.0 / self.curvature_start_per_m.abs()
    }

    /// Radius at the end, m (`inf` for zero curvature).
    pub fn radius_end_m(&self) -> f64 {
        1.0 / self.curvature_end_per_m.abs()
    }

    /// Clothoid parameter `A = √(L / |Δκ|)`, m (`A² = R·L` from a tangent, eq. 2.11).
    pub fn clothoid_parameter_m(&self) -> Option<f64> {
        (self.kind == ElementKind::Clothoid)
            .then(|| (self.length_m / (self.curvature_end_per_m - self.curvature_start_per_m).abs()).sqrt())
    }

    /// Sense of rotation (`None` for lines), as LandXML's `rot` means it: the direction
    /// the curve turns. A clothoid through κ = 0 (an S-shaped reverse spiral) turns both
    /// ways: LandXML gets it as two spirals, each with its own `rot`; this is the sense
    /// of its *start* (the first of the two), and [`rotation_end`](Self::rotation_end)
    /// that of its end.
    pub fn rotation(&self) -> Option<Rotation> {
        let k = if self.inflects() || self.curvature_start_per_m.abs() >= self.curvature_end_per_m.abs() {
            self.curvature_start_per_m
        } else {
            self.curvature_end_per_m
        };
        match self.kind {
            ElementKind::Line => None,
            _ if k > 0.0 => Some(Rotation::Ccw),
            _ => Some(Rotation::Cw),
        }
    }

    /// Sense of rotation at the end: [`rotation`](Self::rotation) except for a clothoid
    /// through κ = 0, whose end turns the other way.
    pub fn rotation_end(&self) -> Option<Rotation> {
        match (self.rotation(), self.inflects()) {
            (Some(Rotation::Ccw), true) => Some(Rotation::Cw),
            (Some(Rotation::Cw), true) => Some(Rotation::Ccw),
            (r, _) => r,
        }
    }

    /// Whether the element is a clothoid whose curvature changes sign (an inflection).
    pub fn inflects(&self) -> bool {
        self.kind == ElementKind::Clothoid && self.curvature_start_per_m * self.curvature_end_per_m < 0.0
    }

    /// Centre of an arc (`None` for other kinds).
    pub fn arc_centre(&self) -> Option<(f64, f64)> {
        let r = self.radius_m()?;
        // The centre lies to the left for κ > 0, i.e. at azimuth θ − π/2.
        let side = if self.curvature_start_per_m > 0.0 { -1.0 } else { 1.0 };
        let az = self.start.heading_rad + side * std::f64::consts::FRAC_PI_2;
        Some((self.start.easting_m + r * az.sin(), self.start.northing_m + r * az.cos()))
    }

    /// Intersection of the start and end tangents (the PI), `None` when they are
    /// (nearly) parallel or the element is a line.
    pub fn tangent_intersection(&self) -> Option<(f64, f64)> {
        if self.kind == ElementKind::Line {
            return None;
        }
        let a = self.start;
        let b = self.end();
        let (ua, va) = (a.heading_rad.sin(), a.heading_rad.cos());
        let (ub, vb) = (b.heading_rad.sin(), b.heading_rad.cos());
        let det = ua * vb - va * ub;
        if det.abs() < 1e-12 {
            return None;
        }
        let (de, dn) = (b.easting_m - a.easting_m, b.northing_m - a.northing_m);
        let t = (de * vb - dn * ub) / det;
        Some((a.easting_m + t * ua, a.northing_m + t * va))
    }
}
