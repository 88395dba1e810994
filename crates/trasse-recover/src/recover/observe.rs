//! Observation: the smoothing spline through the cleaned points, its arc length and
//! curvature, the turn check, and the curvature cells the segmentation works on.

use crate::arclength::{chord_stations, Cleaned};
use crate::curvature::{self, CurveSeries};
use crate::segment::local_noise_sigma;
use crate::spline::{
    interpolate_not_a_knot, segment_lengths, smooth_pair, smooth_pair_interior, SmoothingChoice,
};
use crate::{RecoverOptions, Smoothing};
use trasse_core::{Error, Result};

/// Observed geometry of the cleaned points.
pub(super) struct Observed {
    pub(super) stations: Vec<f64>,
    pub(super) curve: CurveSeries,
    pub(super) lambda: f64,
    pub(super) bandwidth_m: f64,
    /// Lateral noise variance in weight units, `RSS/(n − dof)` of the smoothing spline
    /// (NaN when interpolating): what a right model leaves.
    pub(super) noise_var: f64,
}

pub(super) fn observe(c: &Cleaned, opts: &RecoverOptions, sigma_known: bool) -> Observed {
    let s0 = chord_stations(&c.e, &c.n);
    let (choice, w): (Option<SmoothingChoice>, Vec<f64>) = match opts.smoothing {
        Smoothing::Interpolate => (None, c.w.clone()),
        Smoothing::Gcv => (Some(SmoothingChoice::Gcv), c.w.clone()),
        Smoothing::SigmaM(s) => {
            // Weights 1/σ² per merged epoch, whatever the trajectory said.
            let count: Vec<f64> = if sigma_known { c.w.iter().map(|_| 1.0).collect() } else { c.w.clone() };
            (Some(SmoothingChoice::KnownSigma), count.iter().map(|k| k / (s * s)).collect())
        }
        Smoothing::FromTrajectory if sigma_known => (Some(SmoothingChoice::KnownSigma), c.w.clone()),
        Smoothing::FromTrajectory => (Some(SmoothingChoice::Gcv), c.w.clone()),
    };
    let (se, sn, lambda, bw) = match choice {
        None => (interpolate_not_a_knot(&s0, &c.e), interpolate_not_a_knot(&s0, &c.n), 0.0, 0.0),
        Some(ch) => {
            let sm = smooth_pair_interior(&s0, &[&c.e, &c.n], Some(&w), ch, 50.0);
            (sm.splines[0].clone(), sm.splines[1].clone(), sm.lambda, sm.bandwidth_m)
        }
    };
    // Arc length of the fitted curve, not of the noisy polygon (eq. 4.56, 4.68): noise
    // lengthens chords by ~σ²/Δ per step.
    let seg = segment_lengths(&se, &sn);
    let mut s = Vec::with_capacity(s0.len());
    let mut acc = 0.0;
    s.push(0.0);
    for l in &seg {
        acc += l.max(1e-9);
        s.push(acc);
    }
    let (se, sn, noise_var) = match choice {
        None => (interpolate_not_a_knot(&s, &c.e), interpolate_not_a_knot(&s, &c.n), f64::NAN),
        Some(_) => {
            let sm = smooth_pair(&s, &[&c.e, &c.n], Some(&w), SmoothingChoice::Lambda(lambda));
            // One residual per point: the stations, taken from the points themselves,
            // absorb the along-track part of the noise.
            let dof_left = s.len() as f64 - sm.dof;
            let var = if dof_left > 1.0 { sm.rss_weighted / dof_left } else { f64::NAN };
            (sm.splines[0].clone(), sm.splines[1].clone(), var)
        }
    };
    let curve = curvature::at_knots(&se, &sn);
    Observed { stations: s, curve, lambda, bandwidth_m: bw, noise_var }
}

/// Radius below which no vehicle turns, m: a van's turning circle has a radius of about
/// 6 m at its outer wheel, a road's tightest hairpin about 10 m.
pub(crate) const MIN_TURN_RADIUS_M: f64 = 4.0;

/// Refuses a trajectory that turns more sharply than any vehicle can
/// ([`MIN_TURN_RADIUS_M`]) over a few metres (and at least two point spacings): one
/// that reverses on itself, or turns corners on the spot (a zigzag of 90° corners). No
/// alignment of tangents, arcs and clothoids describes it. Without this check such a track was
/// "recovered" as one line 0 m long (out and back), or the fit crawled for a minute
/// through clothoids of sub-metre radii and returned nonsense (a zigzag).
pub(super) fn check_turns(obs: &Observed, c: &Cleaned, spacing_m: f64) -> Result<()> {
    let window_m = (2.0 * spacing_m).max(5.0);
    let (st, th) = (&obs.stations, &obs.curve.heading_rad);
    let mut j = 0;
    let mut worst: Option<(f64, usize, f64)> = None;
    for i in 0..st.len() {
        j = j.max(i);
        while j + 1 < st.len() && st[j] < st[i] + window_m {
            j += 1;
        }
        let over_m = st[j] - st[i];
        let turn = (th[j] - th[i]).abs();
        if over_m > 0.0 && turn > over_m / MIN_TURN_RADIUS_M {
            if worst.is_none_or(|w| turn > w.0) {
                worst = Some((turn, i, over_m));
            }
        } else if worst.is_some() {
            // The first such stretch, at its sharpest.
            break;
        }
    }
    let Some((turn, i, over_m)) = worst else { return Ok(()) };
    Err(Error::invalid(
        "trajectory",
        format!(
            "turns {:.0}° within {over_m:.1} m from point {} (station {:.1} m): sharper than any \
             vehicle turns (a radius below {MIN_TURN_RADIUS_M} m) — it reverses on itself or turns \
             a corner on the spot, which no alignment of tangents, arcs and clothoids describes; \
             split the trajectory there",
            turn.to_degrees(),
            c.first_index[i] + 1,
            st[i]
        ),
    ))
}

/// The local noise σ of each curvature cell ([`local_noise_sigma`]), at least the
/// track's `sigma_k` floor; cells within `lag` of each other share their noise.
pub(super) fn cell_sigmas(kappa_cells: &[f64], sigma_k: f64, lag: usize) -> Vec<f64> {
    local_noise_sigma(kappa_cells, 15.max(2 * lag), sigma_k.max(1e-6), lag)
}

/// Bins a series by station into cells of `step` and fills empty cells.
pub(super) fn bin(stations: &[f64], values: &[f64], step: f64) -> Vec<f64> {
    let total = stations[stations.len() - 1];
    let cells = ((total / step).ceil() as usize).max(1);
    let (mut sum, mut cnt) = (vec![0.0; cells], vec![0usize; cells]);
    for (s, v) in stations.iter().zip(values) {
        let c = ((s / step) as usize).min(cells - 1);
        sum[c] += v;
        cnt[c] += 1;
    }
    let mut out: Vec<f64> =
        (0..cells).map(|c| if cnt[c] > 0 { sum[c] / cnt[c] as f64 } else { f64::NAN }).collect();
    let mut last = f64::NAN;
    for v in out.iter_mut() {
        if v.is_finite() {
            last = *v;
        } else {
            *v = last;
        }
    }
    let first = out.iter().copied().find(|v| v.is_finite()).unwrap_or(0.0);
    out.iter_mut().filter(|v| !v.is_finite()).for_each(|v| *v = first);
    out
}
