//! Per-element fit quality as a LandXML `Feature` with `Property` children: readers
//! that do not know it skip it (the XSD allows `Feature` in every geometry element).

use crate::dom::Node;
use trasse_core::alignment::ElementQuality;

/// `Feature@code` of the quality feature.
pub const QUALITY_FEATURE_CODE: &str = "trasseQuality";

/// `Feature@name` of the quality feature: what its properties are, so that the file
/// explains itself.
pub const QUALITY_FEATURE_NAME: &str = "fit quality of the recovered element: sigmaRadius_m = 1-sigma \
standard deviation of the radius (arc) or of the end radius (clothoid: of R = 1/curvature \
at its end), m; sigmaLength_m = 1-sigma of the element length, m; sigmaPosition_m = 1-sigma \
of the start point's horizontal position (root of the easting and northing variances), m; residualRms_m = RMS of the orthogonal \
distances of the fitted trajectory points to the element, m; points = trajectory points fitted; \
designCheck = verdict of the design-guideline check; the sigmas are those of the least-squares fit under \
the correlated noise its residuals show (scaled by their autocorrelation time; raised to those under the \
noise process identified from the trajectory where it drifts), sigmaPosition_m at least the \
trajectory's own stated sigma there";

/// `Property@label`s of the quality feature, in writing order.
pub mod labels {
    /// 1σ of the radius (arcs) or end radius (clothoids), m.
    pub const SIGMA_RADIUS_M: &str = "sigmaRadius_m";
    /// 1σ of the element length, m.
    pub const SIGMA_LENGTH_M: &str = "sigmaLength_m";
    /// 1σ of the start position, m.
    pub const SIGMA_POSITION_M: &str = "sigmaPosition_m";
    /// RMS of the fit residuals, m.
    pub const RESIDUAL_RMS_M: &str = "residualRms_m";
    /// Number of points fitted.
    pub const POINTS: &str = "points";
    /// Design-check verdict.
    pub const DESIGN_CHECK: &str = "designCheck";
}

/// The label/value pairs of a quality record (empty when nothing is known).
pub(crate) fn quality_properties(q: &ElementQuality) -> Vec<(&'static str, String)> {
    let mut out = Vec::new();
    let mut num = |label: &'static str, v: Option<f64>| {
        if let Some(v) = v.filter(|v| v.is_finite()) {
            out.push((label, format!("{v}")));
        }
    };
    num(labels::SIGMA_RADIUS_M, q.sigma_radius_m);
    num(labels::SIGMA_LENGTH_M, q.sigma_length_m);
    num(labels::SIGMA_POSITION_M, q.sigma_position_m);
    num(labels::RESIDUAL_RMS_M, q.residual_rms_m);
    if let Some(p) = q.points {
        out.push((labels::POINTS, p.to_string()));
    }
    if let Some(d) = &q.design_check {
        out.push((labels::DESIGN_CHECK, d.clone()));
    }
    out
}

/// The quality feature of a geometry element, when it has one.
pub(crate) fn read_quality(element: &Node) -> Option<ElementQuality> {
    let feature = element.children_named("Feature").find(|f| f.attr("code") == Some(QUALITY_FEATURE_CODE))?;
    let mut q = ElementQuality::default();
    for p in feature.children_named("Property") {
        let (Some(label), Some(value)) = (p.attr("label"), p.attr("value")) else { continue };
        let num = || value.trim().parse::<f64>().ok();
        match label {
            labels::SIGMA_RADIUS_M => q.sigma_radius_m = num(),
            labels::SIGMA_LENGTH_M => q.sigma_length_m = num(),
            labels::SIGMA_POSITION_M => q.sigma_position_m = num(),
            labels::RESIDUAL_RMS_M => q.residual_rms_m = num(),
            labels::POINTS => q.points = value.trim().parse().ok(),
            labels::DESIGN_CHECK => q.design_check = Some(value.to_owned()),
            _ => {}
        }
    }
    Some(q)
}
