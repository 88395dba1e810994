//! The recovery pipeline: clean → arc length → smoothing spline → κ(s) →
//! segmentation → chain → least squares on positions → model selection → σ's,
//! profile, design checks.

use crate::arclength::{chord_stations, merge_stationary, Cleaned};
use crate::chain::{Chain, Piece, State, NX, XB, XK};
use crate::curvature::{self, CurveSeries};
use crate::fit::{covariances, fit, Eval, Points, Setup};
use crate::resegment::{misfits, CellSegmentation};
use crate::segment::{local_noise_sigma, noise_sigma, segment, Segment};
use crate::select::{free_parameters, Evidence, Noise};
use crate::simplify::{weakest_split, Cells};
use crate::spline::{
    interpolate_not_a_knot, segment_lengths, smooth_pair, smooth_pair_interior, SmoothingChoice,
};
use crate::{HeadingBias, RecoverOptions, Recovery, Smoothing};
use trasse_core::alignment::ElementQuality;
use trasse_core::registry::CurvatureSample;
use trasse_core::{Alignment, Element, ElementKind, Error, Pose, Result};

mod blocks;
mod noise;
mod plausible;
mod selection;
mod uncertainty;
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

/// Observed geometry of the cleaned points.
struct Observed {
    stations: Vec<f64>,
    curve: CurveSeries,
    lambda: f64,
    bandwidth_m: f64,
    /// Lateral noise variance in weight units, `RSS/(n − dof)` of the smoothing spline
    /// (NaN when interpolating): what a right model leaves.
    noise_var: f64,
    /// What a right alignment leaves, same units: `noise_var`, or under an identified
    /// correlated (Gauss–Markov) noise its probe fit's variance where that is larger
    /// but within [`CORRELATED_EXCESS_MAX`] of it — the spline follows the correlated
    /// error down to its kernel width, an alignment only down to its elements' lengths,
    /// so a right fit leaves more than the spline does, and taking the spline's as the
    /// noise sent such tracks through the fallback's finer fits (zoo `gm-tau100-10hz`
    /// and `multipath` seed 2: 16 elements for 13; with this, 13).
    model_noise_var: f64,
}

/// Largest ratio of the identified Gauss–Markov variance to the spline's that is taken
/// as the noise rather than as a failed probe fit (those leave 1e4–1e10 times the
/// spline's variance). At 10, zoo `pos-1m-ins` (σ 0.05 m, τ 60 s, 1 m apart: 10.4×)
/// fell through to the finer fits; 100 measured on the quick zoo: `pos-10m-ins` 2/2
/// seeds exact (was 1/2), lane wander 50–107 elements (was 107–222), 31 s CPU for
/// the whole run (was 43 s), no family worse.
const CORRELATED_EXCESS_MAX: f64 = 100.0;

fn observe(c: &Cleaned, opts: &RecoverOptions, sigma_known: bool) -> Observed {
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
    Observed { stations: s, curve, lambda, bandwidth_m: bw, noise_var, model_noise_var: noise_var }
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
fn check_turns(obs: &Observed, c: &Cleaned, spacing_m: f64) -> Result<()> {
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
fn cell_sigmas(kappa_cells: &[f64], sigma_k: f64, lag: usize) -> Vec<f64> {
    local_noise_sigma(kappa_cells, 15.max(2 * lag), sigma_k.max(1e-6), lag)
}

/// Bins a series by station into cells of `step` and fills empty cells.
fn bin(stations: &[f64], values: &[f64], step: f64) -> Vec<f64> {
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

/// Chain from segments, curvatures adjusted so that each piece turns as much as the
/// observed heading does across it (keeps the initial chain on the data).
fn initial_chain(segs: &[Segment], obs: &Observed, start: (f64, f64), bias: f64) -> Chain {
    let heading_at = |s: f64| {
        let st = &obs.stations;
        let i = st.partition_point(|&x| x < s).min(st.len() - 1);
        obs.curve.heading_rad[i]
    };
    let mut pieces: Vec<Piece> = Vec::with_capacity(segs.len());
    for sg in segs {
        let l = (sg.end_m - sg.start_m).max(1.0);
        let p = match sg.kind {
            ElementKind::Line => Piece { kind: ElementKind::Line, length_m: l, kappa: 0.0 },
            ElementKind::Arc => {
                Piece { kind: ElementKind::Arc, length_m: l, kappa: 0.5 * (sg.k_start + sg.k_end) }
            }
            ElementKind::Clothoid => Piece { kind: ElementKind::Clothoid, length_m: l, kappa: sg.k_end },
        };
        // Merge a piece into a same-kind predecessor straight away where trivial.
        if let Some(last) = pieces.last_mut() {
            if last.kind == ElementKind::Line && p.kind == ElementKind::Line {
                last.length_m += p.length_m;
                continue;
            }
        }
        pieces.push(p);
    }
    let first = segs.first().map(|s| s.k_start).unwrap_or(0.0);
    let th0 = heading_at(0.0);
    let mut chain = Chain::new(State::new(start.0, start.1, th0, first, bias), pieces);
    // Heading-consistent curvatures: the deflection −(κ₀ + κ₁)/2·L − b·L = Δθ_obs.
    let mut s = 0.0;
    let mut k_in = chain.start[XK];
    for k in 0..chain.pieces.len() {
        let inherits = chain.inherits(k);
        let p = &mut chain.pieces[k];
        let dth = heading_at(s + p.length_m) - heading_at(s);
        match p.kind {
            ElementKind::Arc if !inherits => {
                let v = -dth / p.length_m - bias;
                if v * p.kappa > 0.0 && (v / p.kappa) < 2.0 && (v / p.kappa) > 0.5 {
                    p.kappa = v;
                }
            }
            ElementKind::Clothoid => {
                let v = -2.0 * (dth / p.length_m + bias) - k_in;
                if (v - p.kappa).abs() < 0.5 * p.kappa.abs().max(k_in.abs()) {
                    p.kappa = v;
                }
            }
            _ => {}
        }
        k_in = match p.kind {
            ElementKind::Line => 0.0,
            ElementKind::Arc if inherits => k_in,
            _ => p.kappa,
        };
        s += p.length_m;
    }
    chain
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
    if crate::debug::enabled() {
        log::debug!(target: crate::debug::DECISIONS, "observe: {:.3} s", t_obs.elapsed().as_secs_f64());
    }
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
    let mut prep = Prepared { origin, c, obs, kappa_cells, sigma_cells, step, min_cells, sigma_k, lag };
    // The noise model follows the data, not the trajectory's source label; it is
    // identified whatever the heading-bias mode, for the σ's (`apply_process`).
    let noise = noise::identify(&prep, opts);
    // Under a correlated noise a right alignment leaves more than the spline does.
    let gm_var = prep.mean_weight() * noise.sigma_m * noise.sigma_m;
    let spline_var = prep.obs.noise_var;
    if noise.kind == crate::NoiseKind::GaussMarkov
        && gm_var > spline_var
        && gm_var <= CORRELATED_EXCESS_MAX * spline_var
    {
        prep.obs.model_noise_var = gm_var;
    }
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
        if crate::debug::enabled() {
            log::debug!(target: crate::debug::DECISIONS, "bias model BIC {:.2} vs none {:.2} (inflation {f:.1})", bic(&with), bic(&without));
        }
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
        blocks::fit_in_blocks(&prep, opts).unwrap_or_else(|| fit_with_fallback(&prep, opts))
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
/// lowest BIC wins.
fn fit_with_fallback(prep: &Prepared, opts: &RecoverOptions) -> Fitted {
    let first = fit_model(prep, opts, false, false);
    let var = prep.obs.model_noise_var;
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

/// Pieces per window of [`sequential_init`].
const INIT_WINDOW: usize = 8;

/// Iterations per window of [`sequential_init`]: most take 3–5, but a window that
/// ends off the data hands a bad held start to the next one, and so on downstream.
const INIT_MAX_ITERATIONS: usize = 30;

/// Fits the chain window by window from the start (each window starting near where
/// the windows before it ended, half of each window refitted by the next), so
/// that the single-shooting chain follows the data before the global fit: errors of
/// the initial curvatures would otherwise accumulate along kilometres of chain and
/// cost the global Levenberg–Marquardt many damped iterations. O(n) overall.
fn sequential_init(chain: &mut Chain, pts: &Points, feet: &mut [f64], estimate_bias: bool) {
    let k_n = chain.pieces.len();
    if k_n <= INIT_WINDOW {
        return;
    }
    // The state and station at piece `at`, carried forward piece by piece, and the
    // feet from `frontier` on, which lag by `pending` m the stations of the pieces
    // refitted so far: no pass over the whole chain or all the points per window.
    let (mut at, mut x_at, mut sta_at) = (0usize, chain.start, 0.0);
    let mut feet = LaggingFeet { feet, frontier: 0, pending: 0.0 };
    let mut lo = 0;
    // Cost per point of the windows so far, and the pieces the last window fitted
    // beyond what it kept (from index `lo` on): the start of a retry.
    let mut costs: Vec<f64> = vec![];
    let mut tail: Vec<Piece> = vec![];
    while lo < k_n {
        // Each later window starts INIT_BACK pieces behind `lo`, from the chain's own
        // state there (held): the pieces behind absorb what the chain so far left
        // off the data, so nothing drifts, and the chain stays one G1/G2 curve.
        let w0 = lo.saturating_sub(if lo == 0 { 0 } else { INIT_BACK });
        let hi = (lo + INIT_WINDOW).min(k_n);
        while at < w0 {
            x_at = chain.end_state(at, &x_at);
            sta_at += chain.pieces[at].length_m;
            at += 1;
        }
        let s0 = sta_at;
        let sta_of = |k: usize| s0 + chain.pieces[w0..k].iter().map(|p| p.length_m).sum::<f64>();
        let a = if w0 == 0 { 0 } else { feet.partition(s0) };
        let b = if hi == k_n { feet.len() } else { feet.partition(sta_of(hi)) };
        feet.settle(b);
        if b > a + 3 {
            let idx: Vec<usize> = (a..b).collect();
            let mut wfeet: Vec<f64> = feet.feet[a..b].iter().map(|f| f - s0).collect();
            let mut w = chain.window(w0, hi, x_at);
            let setup = Setup {
                anchor_first: w0 == 0,
                anchor_last: hi == k_n,
                start_prior: None,
                end_prior: None,
                free_bias: estimate_bias && w0 == 0,
                free_start_kappa: w0 == 0 && w.start_kappa_free(),
                fixed_start: w0 > 0,
            };
            let mut o = fit(&mut w, pts, &idx, &mut wfeet, &setup, INIT_MAX_ITERATIONS);
            let per_point = |o: &crate::fit::FitOutcome| o.eval.cost / (b - a) as f64;
            if !tail.is_empty()
                && per_point(&o)
                    > INIT_RETRY_RATIO * median(&costs[costs.len().saturating_sub(INIT_RETRY_OF)..])
            {
                // A window that began metres off can settle in a wrong basin (on a coil
                // crossing itself every 1.3 km, bench family `loops`, at 135 times the
                // noise, and model selection took 7.7 s instead of 1.1 s to repair it):
                // again from the pieces the window before fitted here.
                let mut retry = chain.window(w0, hi, x_at);
                let from = lo - w0;
                let to = (from + tail.len()).min(retry.pieces.len());
                retry.pieces[from..to].copy_from_slice(&tail[..to - from]);
                let mut retry_feet: Vec<f64> = feet.feet[a..b].iter().map(|f| f - s0).collect();
                let r = fit(&mut retry, pts, &idx, &mut retry_feet, &setup, INIT_MAX_ITERATIONS);
                crate::debug::log(|| {
                    format!(
                        "init window {w0}..{hi}: cost/point {:.3e}, from the last window's pieces {:.3e}",
                        per_point(&o),
                        per_point(&r)
                    )
                });
                if r.eval.cost < o.eval.cost {
                    (w, wfeet, o) = (retry, retry_feet, r);
                }
            }
            costs.push(per_point(&o));
            if crate::debug::enabled() {
                log::debug!(target: crate::debug::DECISIONS,
                    "init window {w0}..{hi} at {s0:.0} m: {} points, cost/point {:.3e}, {} it",
                    b - a,
                    o.eval.cost / (b - a) as f64,
                    o.iterations
                );
            }
            if w0 == 0 {
                chain.start = w.start;
                x_at = w.start;
            }
            // Keep up to the middle of the window (seen with data on both sides); the
            // next window refits the rest from there. The last window keeps everything.
            let keep_to = if hi == k_n { hi } else { lo + INIT_WINDOW / 2 };
            let keep = keep_to - w0;
            tail = w.pieces[keep..].to_vec();
            let keep_end_old = sta_of(keep_to);
            chain.pieces[w0..keep_to].copy_from_slice(&w.pieces[..keep]);
            let keep_end_new = s0 + w.pieces[..keep].iter().map(|p| p.length_m).sum::<f64>();
            // Feet are only nearly monotone: on a track that wanders back on itself
            // the one found for the kept end may lie before the window's first.
            let c = if hi == k_n { b } else { feet.partition(keep_end_old).clamp(a, b) };
            for (f, wf) in feet.feet[a..c].iter_mut().zip(&wfeet) {
                *f = wf + s0;
            }
            // Points further on keep their place relative to the kept pieces' end.
            feet.shift_from(c, keep_end_new - keep_end_old);
        } else {
            tail.clear();
        }
        if hi == k_n {
            break;
        }
        lo += INIT_WINDOW / 2;
    }
    feet.settle(feet.len());
}

/// Foot stations of which those from `frontier` on still lack `pending` m: shifts of
/// everything beyond a point, applied lazily.
struct LaggingFeet<'a> {
    feet: &'a mut [f64],
    frontier: usize,
    pending: f64,
}

impl LaggingFeet<'_> {
    fn len(&self) -> usize {
        self.feet.len()
    }

    /// The first index whose (shifted) foot station is not below `station_m` (feet
    /// are nearly monotone).
    fn partition(&self, station_m: f64) -> usize {
        let settled = self.feet[..self.frontier].partition_point(|&f| f < station_m);
        if settled < self.frontier {
            return settled;
        }
        let pending = self.pending;
        self.frontier + self.feet[self.frontier..].partition_point(|&f| f + pending < station_m)
    }

    /// Applies the pending shift to the feet before `to`.
    fn settle(&mut self, to: usize) {
        if to > self.frontier {
            self.feet[self.frontier..to].iter_mut().for_each(|f| *f += self.pending);
            self.frontier = to;
        }
    }

    /// Shifts the feet from index `from` on by `shift_m`.
    fn shift_from(&mut self, from: usize, shift_m: f64) {
        self.settle(from);
        self.feet[from..self.frontier].iter_mut().for_each(|f| *f += shift_m);
        self.pending += shift_m;
    }
}

/// A window of [`sequential_init`] whose cost per point ends above this many times the
/// median of the [`INIT_RETRY_OF`] windows before it is fitted again from the pieces the window before
/// fitted there (the better of the two is kept).
const INIT_RETRY_RATIO: f64 = 10.0;

/// Windows before it that a window of [`sequential_init`] is compared with.
const INIT_RETRY_OF: usize = 15;

/// The median of `values` (`+∞` when there are none).
fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::INFINITY;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Pieces behind its first new piece that each window of [`sequential_init`] refits.
const INIT_BACK: usize = 3;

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

/// Largest relative difference between a recovered alignment's length and the arc
/// length of the smoothed positions (plus 10 m).
const MAX_LENGTH_MISMATCH: f64 = 0.05;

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

/// Quality, profile, design checks and the curvature series of a fitted model.
fn finish(input: &Input, opts: &RecoverOptions, prep: &Prepared, fitted: Fitted) -> Result<Recovery> {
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

fn bias_of(chain: &Chain) -> f64 {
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
