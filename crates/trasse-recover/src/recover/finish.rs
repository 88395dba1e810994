//! Finishing a fitted model: the length check, the elements with their quality, the
//! profile, design checks and the curvature series.

use super::{uncertainty, Fitted, Input, Prepared};
use crate::chain::{Chain, NX, XB, XK};
use crate::fit::covariances;
use crate::{RecoverOptions, Recovery};
use trasse_core::alignment::ElementQuality;
use trasse_core::registry::CurvatureSample;
use trasse_core::{Alignment, Element, ElementKind, Error, Pose, Result};

/// Largest relative difference between a recovered alignment's length and the arc
/// length of the smoothed positions (plus 10 m).
const MAX_LENGTH_MISMATCH: f64 = 0.05;

/// Quality, profile, design checks and the curvature series of a fitted model.
pub(super) fn finish(
    input: &Input,
    opts: &RecoverOptions,
    prep: &Prepared,
    fitted: Fitted,
) -> Result<Recovery> {
    let Prepared { origin, c, obs, .. } = prep;
    let origin = *origin;
    let Fitted { chain, feet, out, setup, params, blocks, .. } = fitted;
    let sum_sq: f64 = out.eval.stages.iter().map(|s| s.sum_sq_m2).sum();
    let n_pts: usize = out.eval.stages.iter().map(|s| s.points).sum();
    let residual_rms_m = (sum_sq / n_pts.max(1) as f64).sqrt();
    if residual_rms_m.is_nan() || residual_rms_m > crate::MAX_RESIDUAL_RMS_M {
        return Err(Error::invalid(
            "trajectory",
            format!(
                "the best alignment found misses it by {residual_rms_m:.1} m RMS (a road's alignment fits \
                 its trajectory within {} m): the positions are too noisy or do not follow a road's \
                 tangents, arcs and clothoids",
                crate::MAX_RESIDUAL_RMS_M
            ),
        ));
    }
    // An alignment much shorter or longer than the track it fits describes another one.
    let observed_m = obs.stations[obs.stations.len() - 1];
    let fitted_m = chain.length_m();
    if (fitted_m - observed_m).abs() > MAX_LENGTH_MISMATCH * observed_m + 10.0 {
        return Err(Error::invalid(
            "trajectory",
            format!(
                "the best alignment found is {fitted_m:.1} m long where the positions cover \
                 {observed_m:.1} m: they do not follow one road's tangents, arcs and clothoids"
            ),
        ));
    }
    let estimate_bias = setup.free_bias;
    let dof = (out.eval.residuals as f64 - params as f64).max(1.0);
    let var0 = out.eval.cost / dof;
    let cov = covariances(&out.eval.stages, &setup);
    let stated = input.sigma_m.is_some_and(|s| s.iter().any(|v| v.is_finite() && *v > 0.0));
    // σ's under the correlated noise the residuals show (σ₀²·τ·(JᵀWJ)⁻¹), and
    // absolute positions no better than the trajectory's own σ there.
    let honest = uncertainty::Honest::new(c, stated, &chain, &feet, &out);
    let sigma0 = var0.sqrt();
    let var0 = var0 * honest.tau;
    let bias_est = bias_of(&chain);
    let mut xs = chain.clone().propagate();
    let mut elements = Vec::with_capacity(chain.pieces.len());
    // Geometry with the bias removed, from the fitted start pose.
    let mut pose = Pose::new(chain.start[0] + origin.0, chain.start[1] + origin.1, chain.start[2]);
    let stations = chain.stations();
    for (k, p) in chain.pieces.iter().enumerate() {
        let sta_k = stations[k];
        let law = chain.law(k, &xs[k]);
        let (k0, k1) = (law.k0, law.k_out);
        let el = make_element(pose, p.length_m, k0, k1, p.kind)?;
        let st = &out.eval.stages[k];
        let cz = &cov[k];
        let sig_l = cz[(NX, NX)].max(0.0).sqrt() * var0.sqrt();
        let sig_k =
            if law.has_kappa { cz[(NX + 1, NX + 1)] } else { cz[(XK, XK)] }.max(0.0).sqrt() * var0.sqrt();
        let kk = if el.kind == ElementKind::Line { 0.0 } else { k1 };
        let quality = ElementQuality {
            sigma_radius_m: (el.kind != ElementKind::Line && kk != 0.0).then(|| sig_k / (kk * kk)),
            sigma_length_m: Some(sig_l),
            sigma_position_m: Some(
                honest.position_sigma_m((cz[(0, 0)] + cz[(1, 1)]).max(0.0).sqrt() * var0.sqrt(), sta_k),
            ),
            residual_rms_m: (st.points > 0).then(|| (st.sum_sq_m2 / st.points as f64).sqrt()),
            points: Some(st.points as u64),
            design_check: None,
        };
        pose = el.end();
        elements.push(Element { quality: Some(quality), ..el });
    }
    xs.clear();
    let mut alignment = Alignment {
        name: opts.name.clone(),
        crs: input.crs.clone(),
        sta_start_m: opts.sta_start_m,
        elements,
        profile: None,
    };
    // Vertical profile on the recovered stationing.
    if c.h.iter().filter(|h| h.is_finite()).count() >= 10 {
        let sta: Vec<f64> = feet.iter().map(|f| f + opts.sta_start_m).collect();
        if let Some(fp) =
            crate::profile::fit_profile_with(&sta, &c.h, &c.w, opts.min_grade_change_percent / 100.0)
        {
            alignment.profile = Some(fp.profile);
        }
    }
    if let Some(v) = opts.design_speed_kmh {
        crate::design::DesignTable::ras_l().check(&mut alignment, v)?;
    }
    let stationed = alignment.stationed();
    let curvature = feet
        .iter()
        .zip(&obs.curve.curvature_per_m)
        .map(|(f, k)| {
            let sta = f + opts.sta_start_m;
            let (el, local) = stationed.locate(sta);
            CurvatureSample {
                station_m: sta,
                observed_per_m: k - bias_est,
                fitted_per_m: alignment.elements[el].curvature_at(local),
                element: el,
            }
        })
        .collect();
    let sigma_bias = cov.first().map(|c| c[(XB, XB)].max(0.0).sqrt() * var0.sqrt()).unwrap_or(f64::NAN);
    Ok(Recovery {
        alignment,
        curvature,
        heading_bias_per_m: estimate_bias.then_some((bias_est, sigma_bias)),
        residual_rms_m,
        sigma0,
        smoothing_lambda: obs.lambda,
        smoothing_bandwidth_m: obs.bandwidth_m,
        points_used: c.e.len(),
        iterations: out.iterations,
        blocks,
        noise: None,
    })
}

pub(super) fn bias_of(chain: &Chain) -> f64 {
    chain.start[XB]
}

/// An element of the given kind, demoted when its curvatures say otherwise.
fn make_element(pose: Pose, l: f64, k0: f64, k1: f64, kind: ElementKind) -> Result<Element> {
    match kind {
        ElementKind::Line => Element::line(pose, l),
        ElementKind::Arc if k0 == 0.0 => Element::line(pose, l),
        ElementKind::Arc => Element::arc(pose, l, k0),
        ElementKind::Clothoid if k0 == k1 && k0 == 0.0 => Element::line(pose, l),
        ElementKind::Clothoid if k0 == k1 => Element::arc(pose, l, k0),
        ElementKind::Clothoid => Element::clothoid(pose, l, k0, k1),
    }
}
