//! The recovery pipeline: clean → arc length → smoothing spline → κ(s) →
//! segmentation → chain → least squares on positions → model selection → σ's,
//! profile, design checks.
//!
//! [`run`] passes the data through the stages in this order, one module each:
//! [`observe`](mod@observe) (spline, arc length, curvature cells, turn check) → [`noise`] (the
//! noise process identified from a probe fit) → [`init`] (initial chain, fitted
//! window by window) → [`selection`] (model selection on the whole chain) →
//! [`plausible`] (significance of each element) → [`blocks`] (the same in parallel
//! blocks for long tracks) → [`finish`](mod@finish) (elements, quality, profile, design checks) →
//! [`uncertainty`] (σ's under the identified noise). What stays here wires them: the
//! fallback to finer segmentations and the noise and evidence measures the stages
//! share.

use crate::arclength::{merge_stationary, Cleaned};
use crate::chain::{Chain, Piece, NX, XK};
use crate::fit::{covariances, fit, Eval, Points, Setup};
use crate::resegment::{misfits, CellSegmentation};
use crate::segment::{noise_sigma, segment, Segment};
use crate::select::{free_parameters, Evidence, Noise};
use crate::simplify::{weakest_split, Cells};
use crate::{HeadingBias, RecoverOptions, Recovery};
use trasse_core::{ElementKind, Error, Result};

// The stages, in the order the data pass them.
mod blocks;
mod finish;
mod init;
mod noise;
mod observe;
mod plausible;
mod selection;
mod uncertainty;
use finish::{bias_of, finish};
use init::{initial_chain, sequential_init};
use observe::{bin, cell_sigmas, check_turns, observe, Observed};
use selection::SelectionContext;

/// Input series, already in drive order.
pub(crate) struct Input<'a> {
    pub e: &'a [f64],
    pub n: &'a [f64],
    pub h: Option<&'a [f64]>,
    pub sigma_m: Option<&'a [f64]>,
    pub speed_mps: Option<&'a [f64]>,
    pub crs: Option<String>,
}

/// Largest ratio of the identified Gauss–Markov variance to the spline's that is taken
/// as the noise rather than as a failed probe fit (those leave 1e4–1e10 times the
/// spline's variance). At 10, zoo `pos-1m-ins` (σ 0.05 m, τ 60 s, 1 m apart: 10.4×)
/// fell through to the finer fits; 100 measured on the quick zoo: `pos-10m-ins` 2/2
/// seeds exact (was 1/2), lane wander 50–107 elements (was 107–222), 31 s CPU for
/// the whole run (was 43 s), no family worse.
const CORRELATED_EXCESS_MAX: f64 = 100.0;

/// What a right alignment leaves, in weight units: the spline's noise variance, or
/// under an identified Gauss–Markov noise its variance where that is larger but within
/// [`CORRELATED_EXCESS_MAX`] of the spline's. The spline follows a correlated error
/// down to its kernel width, an alignment only down to its elements' lengths, so a
/// right fit leaves more than the spline does; taking the spline's as the noise sent
/// such tracks through the fallback's finer fits (zoo `gm-tau100-10hz` and `multipath`
/// seed 2: 16 elements for 13; with this, 13).
fn fit_noise_variance(prep: &Prepared, noise: &crate::NoiseEstimate) -> f64 {
    let gm_var = prep.mean_weight() * noise.sigma_m * noise.sigma_m;
    let spline_var = prep.obs.noise_var;
    if noise.kind == crate::NoiseKind::GaussMarkov
        && gm_var > spline_var
        && gm_var <= CORRELATED_EXCESS_MAX * spline_var
    {
        gm_var
    } else {
        spline_var
    }
}

/// Runs the pipeline.
pub(crate) fn run(input: &Input, opts: &RecoverOptions) -> Result<Recovery> {
    let count = input.e.len();
    if input.n.len() != count {
        return Err(Error::invalid("trajectory", "easting and northing differ in length"));
    }
    let first = (0..count)
        .find(|&i| input.e[i].is_finite() && input.n[i].is_finite())
        .ok_or_else(|| Error::invalid("trajectory", "has no finite position"))?;
    let origin = (input.e[first], input.n[first]);
    let e_rel: Vec<f64> = input.e.iter().map(|v| v - origin.0).collect();
    let n_rel: Vec<f64> = input.n.iter().map(|v| v - origin.1).collect();
    let sigma_known = input.sigma_m.is_some_and(|s| s.iter().any(|v| v.is_finite() && *v > 0.0));
    let min_step = opts.min_step_m;
    let c = merge_stationary(
        &e_rel,
        &n_rel,
        input.h,
        input.sigma_m,
        input.speed_mps,
        min_step,
        opts.stop_speed_mps,
    );
    if c.e.len() < 8 {
        return Err(Error::invalid(
            "trajectory",
            format!("needs at least 8 distinct positions after merging stops, has {}", c.e.len()),
        ));
    }
    let t_obs = std::time::Instant::now();
    let obs = observe(&c, opts, sigma_known);
    log::debug!(target: crate::debug::DECISIONS, "observe: {:.3} s", t_obs.elapsed().as_secs_f64());
    let total = obs.stations[obs.stations.len() - 1];
    if total < 10.0 {
        return Err(Error::invalid("trajectory", format!("covers only {total:.1} m")));
    }
    let spacing = total / (c.e.len() - 1) as f64;
    check_turns(&obs, &c, spacing)?;
    // Segmentation grid: about the smoother's kernel width, never finer than the data
    // nor than a quarter of the shortest element (exact or dense data smooth little,
    // and 1 m cells made the segmentation of an exact 1 M point line most of its 19 s).
    let finest = spacing.max(0.25 * opts.min_element_m);
    let step = (0.75 * obs.bandwidth_m).clamp(finest, 10f64.max(finest));
    let kappa_cells = bin(&obs.stations, &obs.curve.curvature_per_m, step);
    let sigma_k = noise_sigma(&kappa_cells).max(1e-7);
    // Cells closer than ~2 kernel widths share their noise.
    let lag = ((2.0 * obs.bandwidth_m / step).ceil() as usize).max(1);
    let sigma_cells = cell_sigmas(&kappa_cells, sigma_k, lag);
    let min_cells = ((opts.min_element_m / step).ceil() as usize).max(2);
    let prep = Prepared { origin, c, obs, kappa_cells, sigma_cells, step, min_cells, sigma_k, lag };
    // The noise model follows the data, not the trajectory's source label; it is
    // identified whatever the heading-bias mode, for the σ's (`apply_process`).
    let noise = noise::identify(&prep, opts);
    let fit_var = fit_noise_variance(&prep, &noise);
    let dead_reckoning = match opts.heading_bias {
        HeadingBias::Off => false,
        HeadingBias::Estimate => true,
        HeadingBias::Auto => noise.kind == crate::NoiseKind::HeadingRandomWalk,
    };
    let bias_visible = dead_reckoning && {
        let segs =
            segment(&prep.kappa_cells, 0.0, prep.step, &prep.sigma_cells, prep.min_cells, opts.penalty_scale);
        let (b, sigma_b) = tangent_bias(&prep, &segs);
        crate::debug::log(|| format!("tangent bias {b:.3e} ± {sigma_b:.3e} 1/m"));
        b.abs() > BIAS_MIN_SIGMAS * sigma_b
    };
    let fitted = if bias_visible {
        // A gyro bias and the random walk of a dead-reckoned heading look alike on
        // tangents: fit with and without the bias and compare by BIC.
        let with = fit_model(&prep, opts, true, true);
        let without = fit_model(&prep, opts, false, true);
        let f = with.inflation.max(without.inflation);
        let n = with.out.eval.residuals as f64;
        let bic = |m: &Fitted| {
            (n / f) * (m.out.eval.cost / n).max(1e-300).ln() + m.params as f64 * (n / f).max(2.0).ln()
        };
        log::debug!(target: crate::debug::DECISIONS, "bias model BIC {:.2} vs none {:.2} (inflation {f:.1})", bic(&with), bic(&without));
        // Only very strong evidence (ΔBIC > 10, Kass & Raftery 1995) buys the bias: a
        // heading random walk also leans the tangents, and removing it as a bias then
        // rotates the true geometry away.
        if bic(&with) < bic(&without) - 10.0 {
            with
        } else {
            without
        }
    } else if dead_reckoning {
        // No bias the tangents show, but the prior that very large radii are the
        // heading drift stays. (Its residuals are that drift, far above the white
        // noise the fallback's test assumes.)
        fit_model(&prep, opts, false, true)
    } else {
        blocks::fit_in_blocks(&prep, opts, fit_var).unwrap_or_else(|| fit_with_fallback(&prep, opts, fit_var))
    };
    let mut rec = finish(input, opts, &prep, fitted)?;
    uncertainty::apply_process(&mut rec, &noise);
    rec.noise = Some(noise);
    Ok(rec)
}

/// Lateral residual variance, in multiples of the smoothing spline's noise estimate,
/// above which a fit is taken to have failed (a right chain leaves ≈ 1; a fit caught in
/// a wrong local minimum leaves metres where the noise is centimetres).
const FAILED_FIT_VARIANCE_RATIO: f64 = 2.0;

/// [`fit_model`], and when its residuals are far above the noise the data show, again
/// from finer segmentations (more, shorter initial pieces follow the data closely
/// enough for the least squares to converge; model selection merges them back); the
/// lowest BIC wins. `var`: what a right alignment leaves ([`fit_noise_variance`]).
fn fit_with_fallback(prep: &Prepared, opts: &RecoverOptions, var: f64) -> Fitted {
    let first = fit_model(prep, opts, false, false);
    if !var.is_finite() || var <= 0.0 {
        return first;
    }
    // Below a millimetre the spline's residuals are rounding, not noise (as in
    // `noise_model`): an exact straight line's 1e-20 m² made its exact fit "50 times
    // the noise" and the whole model was fitted twice more.
    let var = var.max(1e-6 * prep.mean_weight());
    // Overall, or on a piece that even its own re-segmentation left far off — far
    // off the rest of the fit where that leaves more than the spline: under correlated
    // noise the spline follows part of the error, and a fit 1.3× its variance overall
    // had one piece 9× it (the 60-minute bench drive after the GNSS error model: two
    // finer global fits that found the same 58 pieces, 3.2 s of its 3.8 s).
    let ratio = |f: &Fitted| {
        let all = f.out.eval.cost / (f.out.eval.residuals.max(1) as f64 * var);
        let worst = misfits(&f.out.eval.stages, var).first().map_or(0.0, |m| m.1);
        all.max(worst / (4.0 * all.max(1.0)))
    };
    crate::debug::log(|| {
        let all = first.out.eval.cost / (first.out.eval.residuals.max(1) as f64 * var);
        let worst = misfits(&first.out.eval.stages, var).first().map(|&(k, r)| {
            let sta: f64 = first.chain.pieces[..k].iter().map(|p| p.length_m).sum();
            let p = &first.chain.pieces[k];
            format!("; worst piece {k} ({:?}, {:.0} m at {sta:.0} m) {r:.1}×", p.kind, p.length_m)
        });
        format!(
            "fit residual variance {all:.2}× the noise ({var:.3e}), criterion {:.2}{}",
            ratio(&first),
            worst.unwrap_or_default()
        )
    });
    if ratio(&first) < FAILED_FIT_VARIANCE_RATIO {
        return first;
    }
    let bic = |f: &Fitted| {
        let n = f.out.eval.residuals.max(2) as f64;
        f.out.eval.cost / var + f.params as f64 * n.ln()
    };
    let mut best = first;
    for scale in [0.5, 0.25] {
        let o = RecoverOptions { penalty_scale: opts.penalty_scale * scale, ..opts.clone() };
        let f = fit_model(prep, &o, false, false);
        crate::debug::log(|| {
            format!(
                "fallback at {scale}× the penalty: {} pieces, BIC {:.1} against {:.1} ({} pieces), criterion {:.2}",
                f.chain.pieces.len(),
                bic(&f),
                bic(&best),
                best.chain.pieces.len(),
                ratio(&f)
            )
        });
        if bic(&f) < bic(&best) {
            best = f;
        }
        if ratio(&best) < FAILED_FIT_VARIANCE_RATIO {
            break;
        }
    }
    best
}

/// Everything before the model: cleaned points, observed curvature, segmentation grid.
struct Prepared {
    origin: (f64, f64),
    c: Cleaned,
    obs: Observed,
    kappa_cells: Vec<f64>,
    sigma_cells: Vec<f64>,
    step: f64,
    min_cells: usize,
    sigma_k: f64,
    /// Cells that share their noise (about two kernel widths).
    lag: usize,
}

impl Prepared {
    /// Mean weight (`1/σ²`) of the cleaned points: converts a σ in metres into the
    /// weight units of the variances.
    fn mean_weight(&self) -> f64 {
        self.c.w.iter().sum::<f64>() / self.c.w.len().max(1) as f64
    }
}

/// A fitted model.
struct Fitted {
    chain: Chain,
    feet: Vec<f64>,
    out: crate::fit::FitOutcome,
    setup: Setup,
    /// Free parameters.
    params: usize,
    /// Variance inflation of correlated residuals.
    inflation: f64,
    /// Blocks the model was recovered in (1: whole).
    blocks: usize,
}

/// Segmentation, chain, fit and model selection; `estimate_bias` frees the curvature
/// bias, `dr_prior` treats very large radii as the drift of a dead-reckoned track.
fn fit_model(prep: &Prepared, opts: &RecoverOptions, estimate_bias: bool, dr_prior: bool) -> Fitted {
    let Prepared { c, obs, kappa_cells, sigma_cells, step, min_cells, sigma_k, .. } = prep;
    let (step, min_cells, sigma_k) = (*step, *min_cells, *sigma_k);
    let mut bias = 0.0;
    let mut segs = segment(kappa_cells, 0.0, step, sigma_cells, min_cells, opts.penalty_scale);
    if estimate_bias {
        bias = tangent_bias(prep, &segs).0;
        let shifted: Vec<f64> = kappa_cells.iter().map(|k| k - bias).collect();
        segs = segment(&shifted, 0.0, step, sigma_cells, min_cells, opts.penalty_scale);
    }
    let mut chain = initial_chain(&segs, obs, (c.e[0], c.n[0]), bias);
    let debug = crate::debug::enabled();
    if debug {
        log::debug!(target: crate::debug::DECISIONS,
            "λ {:.3e} h {:.2} m step {step:.2} σκ {sigma_k:.3e} bias0 {bias:.3e}",
            obs.lambda, obs.bandwidth_m
        );
        for sg in &segs {
            log::debug!(target: crate::debug::DECISIONS,
                "  seg {:?} {:.1}..{:.1} κ {:.3e}→{:.3e}",
                sg.kind, sg.start_m, sg.end_m, sg.k_start, sg.k_end
            );
        }
    }
    let inv_sigma = inv_sigmas(c);
    let pts = Points { e: &c.e, n: &c.n, inv_sigma: &inv_sigma };
    let idx: Vec<usize> = (0..c.e.len()).collect();
    // Station scale: the chain's lengths are those of the fitted curve.
    let mut feet = obs.stations.clone();
    let setup_of = |ch: &Chain| Setup::whole_chain(ch, estimate_bias);
    let t_init = std::time::Instant::now();
    sequential_init(&mut chain, &pts, &mut feet, estimate_bias);
    if debug {
        log::debug!(target: crate::debug::DECISIONS, "sequential init: {:.3} s", t_init.elapsed().as_secs_f64());
    }
    let setup = setup_of(&chain);
    let mut out = fit(&mut chain, &pts, &idx, &mut feet, &setup, opts.max_iterations);
    if debug {
        log::debug!(target: crate::debug::DECISIONS,
            "initial fit: cost {:.4e} after {} it ({:.3} s)",
            out.eval.cost,
            out.iterations,
            t_init.elapsed().as_secs_f64()
        );
        for p in &chain.pieces {
            log::debug!(target: crate::debug::DECISIONS, "  {:?} {:.2} κ {:.4e}", p.kind, p.length_m, p.kappa);
        }
    }
    // Radii beyond any design are tangents, whatever the fit prefers; and before model
    // selection too, where runs of such pieces (a long tangent as nearly straight
    // clothoids of any lengths) leave every global fit a flat valley to crawl along.
    let flat = line_below_kappa(opts, dr_prior);
    if flatten(&mut chain, flat) {
        let setup = setup_of(&chain);
        out = fit(&mut chain, &pts, &idx, &mut feet, &setup, opts.max_iterations);
    }
    let ctx = SelectionContext { pts: &pts, idx: &idx, obs, opts, estimate_bias, dr_prior };
    ctx.select(&mut chain, &mut feet, &mut out);
    if !dr_prior && obs.noise_var.is_finite() && obs.noise_var > 0.0 {
        let cells = CellSegmentation { kappa: kappa_cells, sigma: sigma_cells, step_m: step, min_cells };
        ctx.split_misfits(&mut chain, &mut feet, &mut out, &cells);
    }
    if dr_prior {
        let cells = Cells { kappa: kappa_cells, step_m: step, lag: prep.lag };
        for _ in 0..chain.pieces.len() {
            let Some((first, count, piece, z)) = weakest_split(&chain, &cells) else { break };
            crate::debug::log(|| {
                format!("curvature domain: pieces {first}+{count} → {:?} (z {z:.2})", piece.kind)
            });
            chain.pieces.splice(first..first + count, [piece]);
            let setup = setup_of(&chain);
            fit(&mut chain, &pts, &idx, &mut feet, &setup, opts.max_iterations);
        }
    }
    settle_model((&pts, &idx), opts, chain, feet, estimate_bias, dr_prior)
}

/// `1/σ` of each cleaned point (the square root of its weight), 1/m.
fn inv_sigmas(c: &Cleaned) -> Vec<f64> {
    c.w.iter().map(|w| w.sqrt()).collect()
}

/// The final fit of a selected model (after flattening the radii beyond any design)
/// to the points `idx` of `pts`, with what BIC needs of it.
fn settle_model(
    (pts, idx): (&Points, &[usize]),
    opts: &RecoverOptions,
    mut chain: Chain,
    mut feet: Vec<f64>,
    estimate_bias: bool,
    dr_prior: bool,
) -> Fitted {
    flatten(&mut chain, line_below_kappa(opts, dr_prior));
    let setup = Setup::whole_chain(&chain, estimate_bias);
    let mut out = fit(&mut chain, pts, idx, &mut feet, &setup, opts.max_iterations);
    plausible::demote_insignificant(
        (pts, idx),
        opts,
        &mut chain,
        &mut feet,
        &mut out,
        estimate_bias,
        dr_prior,
    );
    // The fit may have flattened an arc beyond the largest curve radius since it was
    // flattened above (a 37 m arc of R 40 km between two lines, holding a kink of
    // 0.05°): that is a tangent whatever it costs, as the option says.
    if flatten(&mut chain, line_below_kappa(opts, dr_prior)) {
        let setup = Setup::whole_chain(&chain, estimate_bias);
        out = fit(&mut chain, pts, idx, &mut feet, &setup, opts.max_iterations);
    }
    let setup = Setup::whole_chain(&chain, estimate_bias);
    let params = free_parameters(&chain, &setup);
    let noise = noise_model(&chain, &out.eval, pts, &feet, idx, &setup);
    let inflation = noise.0.inflation;
    Fitted { chain, feet, out, setup, params, inflation, blocks: 1 }
}

/// The curvature bias as the tangents show it, and its σ (1/m): the mean observed
/// curvature over the near-straight segments, weighted by the cells' noise, whose
/// neighbours within `lag` cells share their noise. In the curvature domain a
/// dead-reckoned track's errors are nearly white (a heading random walk differentiates
/// to white noise), so this σ is honest where the position residuals are not.
fn tangent_bias(prep: &Prepared, segs: &[Segment]) -> (f64, f64) {
    let (cells, sigma, step) = (&prep.kappa_cells, &prep.sigma_cells, prep.step);
    let (mut sum, mut weight, mut count) = (0.0, 0.0, 0usize);
    for sg in segs {
        let mean = 0.5 * (sg.k_start + sg.k_end);
        if sg.kind == ElementKind::Line || (sg.kind == ElementKind::Arc && mean.abs() < 2e-4) {
            let (a, b) = ((sg.start_m / step) as usize, ((sg.end_m / step) as usize).min(cells.len()));
            for j in a..b {
                let w = 1.0 / (sigma[j] * sigma[j]);
                sum += w * cells[j];
                weight += w;
                count += 1;
            }
        }
    }
    if count == 0 || weight <= 0.0 {
        return (0.0, f64::INFINITY);
    }
    (sum / weight, (prep.lag as f64 / weight).sqrt())
}

/// Bias estimates below this many σ (of [`tangent_bias`]) are not taken for a bias.
const BIAS_MIN_SIGMAS: f64 = 3.0;

/// Curvature below which a dead-reckoned track's arcs are taken for drift (R > 20 km),
/// see [`crate::select::Noise::line_below_kappa`].
const DR_TANGENT_KAPPA: f64 = 5e-5;
/// Turns arcs flatter than `kappa`, and clothoids whose curvature stays below it at
/// both ends, into lines and merges neighbouring lines; whether anything changed.
fn flatten(chain: &mut Chain, kappa: f64) -> bool {
    let mut changed = false;
    let mut k_in = chain.start[XK];
    for k in 0..chain.pieces.len() {
        let next_line = chain.pieces.get(k + 1).is_some_and(|n| n.kind == ElementKind::Line);
        let p = &mut chain.pieces[k];
        let k_out = match p.kind {
            ElementKind::Line => 0.0,
            ElementKind::Clothoid if next_line => 0.0,
            _ => p.kappa,
        };
        // An arc, or a clothoid that never leaves that band, is a tangent.
        let flat = match p.kind {
            ElementKind::Arc => p.kappa.abs() < kappa,
            ElementKind::Clothoid => k_in.abs() < kappa && k_out.abs() < kappa,
            ElementKind::Line => false,
        };
        k_in = if flat { 0.0 } else { k_out };
        if flat {
            *p = Piece { kind: ElementKind::Line, length_m: p.length_m, kappa: 0.0 };
            changed = true;
        }
    }
    let mut merged: Vec<Piece> = Vec::with_capacity(chain.pieces.len());
    for p in chain.pieces.drain(..) {
        match merged.last_mut() {
            Some(last) if last.kind == ElementKind::Line && p.kind == ElementKind::Line => {
                last.length_m += p.length_m
            }
            _ => merged.push(p),
        }
    }
    chain.pieces = merged;
    changed
}

/// Curvature below which any arc is a tangent: that of
/// [`RecoverOptions::max_curve_radius_m`], on a dead-reckoned track at least
/// [`DR_TANGENT_KAPPA`].
pub(crate) fn line_below_kappa(opts: &RecoverOptions, dr_prior: bool) -> f64 {
    let k = 1.0 / opts.max_curve_radius_m;
    if dr_prior {
        k.max(DR_TANGENT_KAPPA)
    } else {
        k
    }
}

/// (BIC noise model, overall weighted RMS) from the residuals of the last fit.
fn noise_model(
    chain: &Chain,
    eval: &Eval,
    pts: &Points,
    feet: &[f64],
    idx: &[usize],
    setup: &Setup,
) -> (Noise, f64) {
    let params = free_parameters(chain, setup);
    let n = eval.residuals as f64;
    let var0 = (eval.cost / (n - params as f64).max(1.0)).max(1e-30);
    // Lag-1 autocorrelation of the signed residuals along the drive.
    let r = signed_residuals(chain, pts, feet, idx);
    let (mut num, mut den) = (0.0, 0.0);
    for w in r.windows(2) {
        num += w[0] * w[1];
    }
    for v in &r {
        den += v * v;
    }
    let (_, inflation) = ar1_inflation(num, den);
    let n_eff = (n / inflation).max(2.0);
    // Below a millimetre, differences are the fit's convergence, not the data.
    let mean_w = pts.inv_sigma.iter().map(|w| w * w).sum::<f64>() / pts.inv_sigma.len().max(1) as f64;
    let var_eff = (var0 * inflation).max(1e-6 * mean_w);
    (Noise { var_eff, ln_n: n_eff.ln(), inflation, line_below_kappa: 0.0 }, var0.sqrt())
}

/// Lag-1 autocorrelation `ρ = Σ rⱼ·rⱼ₋₁ / Σ r²` of residuals (from those two sums,
/// within `[0, 0.98]`) and the variance inflation `(1+ρ)/(1−ρ)` of an AR(1) series:
/// how many times fewer independent residuals there are than residuals.
fn ar1_inflation(lag1_sum: f64, square_sum: f64) -> (f64, f64) {
    let rho = if square_sum > 0.0 { (lag1_sum / square_sum).clamp(0.0, 0.98) } else { 0.0 };
    (rho, (1.0 + rho) / (1.0 - rho))
}

/// Weighted signed lateral residuals at the current feet (drive order).
fn signed_residuals(chain: &Chain, pts: &Points, feet: &[f64], idx: &[usize]) -> Vec<f64> {
    let mut c = chain.clone();
    let xs = c.propagate();
    let sta = c.stations();
    let k_n = c.pieces.len();
    let mut out = Vec::with_capacity(idx.len());
    let mut cur: Option<(usize, crate::chain::Moments)> = None;
    for (j, &i) in idx.iter().enumerate() {
        let k = sta.partition_point(|&v| v <= feet[j]).saturating_sub(1).min(k_n - 1);
        let mo = match &mut cur {
            Some((kk, m)) if *kk == k => m,
            _ => {
                cur = Some((k, crate::chain::Moments::new(xs[k][2], c.law(k, &xs[k]))));
                &mut cur.as_mut().expect("just set").1
            }
        };
        let v = feet[j] - sta[k];
        mo.advance(v);
        let (s, co) = mo.theta(v).sin_cos();
        let d = [pts.e[i] - xs[k][0] - mo.d[0], pts.n[i] - xs[k][1] - mo.d[1]];
        out.push((-d[0] * co + d[1] * s) * pts.inv_sigma[i]);
    }
    out
}

/// Evidence per piece for the candidate edits.
#[allow(clippy::too_many_arguments)]
fn evidence(
    chain: &Chain,
    eval: &Eval,
    setup: &Setup,
    obs: &Observed,
    feet: &[f64],
    pts: &Points,
    bias: f64,
    rms_all: f64,
) -> Vec<Evidence> {
    let cov = covariances(&eval.stages, setup);
    let n_p = free_parameters(chain, setup);
    let var0 = eval.cost / (eval.residuals as f64 - n_p as f64).max(1.0);
    let sta = chain.stations();
    let idx: Vec<usize> = (0..feet.len()).collect();
    let r = signed_residuals(chain, pts, feet, &idx);
    let xs = chain.clone().propagate();
    (0..chain.pieces.len())
        .map(|k| {
            let p = chain.pieces[k];
            let law = chain.law(k, &xs[k]);
            let cz = &cov[k];
            let sk = if law.has_kappa { cz[(NX + 1, NX + 1)] } else { cz[(XK, XK)] };
            let (a, b) = (sta[k], sta[k] + p.length_m);
            let (i0, i1) =
                (obs.stations.partition_point(|&s| s < a), obs.stations.partition_point(|&s| s < b));
            let observed = if i1 > i0 {
                obs.curve.curvature_per_m[i0..i1].iter().sum::<f64>() / (i1 - i0) as f64 - bias
            } else {
                0.0
            };
            // Residuals within 15 m of the end junction.
            let (j0, j1) = (feet.partition_point(|&f| f < b - 15.0), feet.partition_point(|&f| f < b + 15.0));
            let excess = if j1 > j0 + 2 {
                let ms = r[j0..j1].iter().map(|v| v * v).sum::<f64>() / (j1 - j0) as f64;
                ms.sqrt() / rms_all.max(1e-12)
            } else {
                0.0
            };
            Evidence {
                sigma_length_m: (cz[(NX, NX)] * var0).max(0.0).sqrt(),
                sigma_kappa: (sk * var0).max(0.0).sqrt(),
                observed_kappa: observed,
                junction_excess: excess,
            }
        })
        .collect()
}
