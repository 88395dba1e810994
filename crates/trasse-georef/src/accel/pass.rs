//! One forward Kalman pass and RTS backward pass of the ABS + accelerometer filter.

use super::{AccelInputs, AccelTuning};
use crate::heading::G_MPS2;
use crate::kalman::{rts_each, update, Cholesky, Step};
use nalgebra::{Matrix2, Matrix5, SMatrix, Vector1, Vector2, Vector5};

/// σ of a speed pseudo-measurement (bound or standstill), m/s.
const PSEUDO_SIGMA_MPS: f64 = 0.01;

/// Smoothed result of one pass, per epoch; gaps as `(first epoch, last epoch, variance
/// of the bridged distance)`.
pub(super) struct Pass {
    pub distance_m: Vec<f64>,
    pub speed_mps: Vec<f64>,
    pub distance_sigma_m: Vec<f64>,
    pub bias_mps2: Vec<f64>,
    pub scale_error: Vec<f64>,
    pub gaps: Vec<(usize, usize, f64)>,
}

/// The state is `[Δd, Δv, B, S, Δd₀]`: the errors of the accelerometer-only distance and
/// speed (eq. 6.29–6.30), bias and scale error (eq. 6.34–6.35), and `Δd₀`, a clone of
/// `Δd` at the start of the current run of epochs with pulses — the ABS measures the
/// distance since that start, because the pulses lost in a gap are unknown.
/// `targets[k]` is a speed pseudo-measurement at epoch `k` (bounds, standstill).
/// The forward steps of a pass, kept between the passes of
/// [`super::abs_accel_filter`] so that each reuses the memory of the last.
#[derive(Default)]
pub(super) struct Buffers {
    steps: Vec<Step<5>>,
}

// The epoch loop walks eight parallel series by index.
#[allow(clippy::needless_range_loop)]
pub(super) fn one_pass(
    inp: &AccelInputs,
    tuning: &AccelTuning,
    targets: &[Option<f64>],
    buffers: &mut Buffers,
) -> Pass {
    let n = inp.epochs_s.len();
    if n == 0 {
        return Pass {
            distance_m: vec![],
            speed_mps: vec![],
            distance_sigma_m: vec![],
            bias_mps2: vec![],
            scale_error: vec![],
            gaps: vec![],
        };
    }
    // Nominal: accelerometer-only integration (eq. 6.21–6.22), gravity removed (eq. 6.3).
    let dv_m: Vec<f64> = (0..n - 1)
        .map(|i| {
            let dt = inp.epochs_s[i + 1] - inp.epochs_s[i];
            let pm = 0.5 * (inp.pitch_rad[i] + inp.pitch_rad[i + 1]);
            inp.fx_dv_mps[i] - G_MPS2 * pm.sin() * dt
        })
        .collect();
    let mut d_nom = vec![0.0; n];
    let mut v_nom = vec![0.0; n];
    v_nom[0] = abs_speed_at(inp, 0);
    for (i, dv) in dv_m.iter().enumerate() {
        let dt = inp.epochs_s[i + 1] - inp.epochs_s[i];
        v_nom[i + 1] = v_nom[i] + dv;
        d_nom[i + 1] = d_nom[i] + v_nom[i] * dt + 0.5 * dv * dt;
    }

    let mut x = Vector5::zeros();
    let mut p = Matrix5::zeros();
    for k in 0..4 {
        p[(k, k)] = tuning.initial_sigma[k].powi(2);
    }
    if !inp.abs_live.first().copied().unwrap_or(true) {
        // The logs start below the threshold speed (usually standing): the speed lies in
        // [0, threshold], σ of a uniform distribution there.
        p[(1, 1)] = p[(1, 1)].min(tuning.threshold_speed_mps.powi(2) / 3.0);
    }
    p[(4, 4)] = p[(0, 0)];
    p[(0, 4)] = p[(0, 0)];
    p[(4, 0)] = p[(0, 0)];
    let r_abs =
        Matrix2::new(tuning.abs_distance_sigma_m.powi(2), 0.0, 0.0, tuning.abs_speed_sigma_mps.powi(2));
    let h_abs = SMatrix::<f64, 2, 5>::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0);
    let h_v = SMatrix::<f64, 1, 5>::new(0.0, 1.0, 0.0, 0.0, 0.0);
    let r_v = SMatrix::<f64, 1, 1>::new(PSEUDO_SIGMA_MPS.powi(2));

    let Buffers { steps } = buffers;
    steps.clear();
    steps.reserve(n);
    steps.push(Step { f: Matrix5::identity(), x_pred: x, p_pred: p, x_filt: x, p_filt: p });
    // (ABS distance, nominal distance) at the start of the current run with pulses.
    let mut run_start: Option<(f64, f64)> = Some((0.0, 0.0));
    let mut d_abs = 0.0;
    let mut gap_start: Option<usize> = None;
    let mut gaps = Vec::new();
    for i in 0..n - 1 {
        let dt = inp.epochs_s[i + 1] - inp.epochs_s[i];
        let k = i + 1;
        let live = inp.abs_live[i];
        let new_run = live && run_start.is_none();
        let gap_edge = new_run || (!live && gap_start.is_none());
        // Eq. 6.37: error propagation with B, S as random walks.
        let mut f = Matrix5::identity();
        f[(0, 1)] = dt;
        f[(0, 2)] = 0.5 * dt * dt;
        f[(0, 3)] = 0.5 * dv_m[i] * dt;
        f[(1, 2)] = dt;
        f[(1, 3)] = dv_m[i];
        let g = Vector5::new(0.5 * dt, 1.0, 0.0, 0.0, 0.0);
        let mut q = g * g.transpose() * (tuning.velocity_noise_mps_rts.powi(2) * dt);
        q[(2, 2)] = tuning.bias_noise_mps2_rts.powi(2) * dt;
        q[(3, 3)] = tuning.scale_noise_rts.powi(2) * dt;
        if gap_edge {
            // The interpolated pitch inside a gap has its own error: a bias step.
            q[(2, 2)] += tuning.gap_bias_sigma_mps2.powi(2);
        }
        if new_run {
            // Δd₀ ← Δd of the new epoch (row 4 = row 0 of F), plus a whisker of noise so
            // that the predicted covariance stays invertible for the smoother.
            for c in 0..5 {
                f[(4, c)] = f[(0, c)];
            }
            for r in 0..5 {
                q[(4, r)] = q[(0, r)];
                q[(r, 4)] = q[(r, 0)];
            }
            q[(4, 4)] = q[(0, 0)] + 1e-10;
        }
        x = f * x;
        p = f * p * f.transpose() + q;
        let (x_pred, p_pred) = (x, p);
        d_abs += inp.abs_distance_m[i];
        if live {
            if new_run {
                run_start = Some((d_abs, d_nom[k]));
            }
            if let Some(s) = gap_start.take() {
                gaps.push((s, k));
            }
            let (abs0, nom0) = run_start.unwrap_or((0.0, 0.0));
            let nu = Vector2::new(
                (d_nom[k] - nom0) - (d_abs - abs0) - (x[0] - x[4]),
                v_nom[k] - abs_speed_at(inp, k) - x[1],
            );
            update(&mut x, &mut p, nu, &h_abs, &r_abs, f64::INFINITY);
        } else {
            run_start = None;
            gap_start.get_or_insert(i);
            if let Some(vt) = targets[k] {
                let nu = Vector1::new(v_nom[k] - vt - x[1]);
                update(&mut x, &mut p, nu, &h_v, &r_v, f64::INFINITY);
            }
        }
        steps.push(Step { f, x_pred, p_pred, x_filt: x, p_filt: p });
    }
    if let Some(s) = gap_start {
        gaps.push((s, n - 1));
    }

    // The smoothed states go straight into the outputs; of the covariances only those
    // at the ends of the gaps are kept, for the gaps' σ.
    let mut out = Pass {
        distance_m: vec![0.0; n],
        speed_mps: vec![0.0; n],
        distance_sigma_m: vec![0.0; n],
        bias_mps2: vec![0.0; n],
        scale_error: vec![0.0; n],
        gaps: Vec::with_capacity(gaps.len()),
    };
    let mut ends: Vec<usize> = gaps.iter().flat_map(|&(s, e)| [s, e]).collect();
    ends.sort_unstable();
    ends.dedup();
    let mut end_cov = vec![Matrix5::zeros(); ends.len()];
    let mut next_end = ends.len();
    rts_each(steps, |k, xs, ps| {
        out.distance_m[k] = d_nom[k] - xs[0];
        out.speed_mps[k] = v_nom[k] - xs[1];
        out.distance_sigma_m[k] = ps[(0, 0)].max(0.0).sqrt();
        out.bias_mps2[k] = xs[2];
        out.scale_error[k] = xs[3];
        if next_end > 0 && ends[next_end - 1] == k {
            next_end -= 1;
            end_cov[next_end] = *ps;
        }
    });
    let cov = |k: usize| &end_cov[ends.binary_search(&k).expect("every gap end was kept")];
    for (s, e) in gaps {
        let var = cov(e)[(0, 0)] + cov(s)[(0, 0)] - 2.0 * cross_cov_dd(steps, cov(e), s, e);
        out.gaps.push((s, e, var));
    }
    out
}

/// ABS speed at epoch `k`: mean of the interval speeds on both sides (centred on the epoch).
fn abs_speed_at(inp: &AccelInputs, k: usize) -> f64 {
    let n = inp.abs_distance_m.len();
    let speed = |i: usize| inp.abs_distance_m[i] / (inp.epochs_s[i + 1] - inp.epochs_s[i]);
    match (k.checked_sub(1), (k < n).then_some(k)) {
        (Some(a), Some(b)) if inp.abs_live[a] && inp.abs_live[b] => 0.5 * (speed(a) + speed(b)),
        (Some(a), _) if inp.abs_live[a] => speed(a),
        (_, Some(b)) if inp.abs_live[b] => speed(b),
        _ => 0.0,
    }
}

/// Smoothed cross-covariance of the distance error between epochs `s < e`, by chaining
/// the smoother gains (`P_s(k, e) = C_k · P_s(k+1, e)`); a gap's σ needs it because
/// both ends of a short gap share most of their error.
fn cross_cov_dd(steps: &[Step<5>], p_e: &Matrix5<f64>, s: usize, e: usize) -> f64 {
    let mut m: Matrix5<f64> = *p_e;
    for k in (s..e).rev() {
        let fp = steps[k + 1].f * steps[k].p_filt;
        let Some(ch) = Cholesky::new(&steps[k + 1].p_pred) else { return 0.0 };
        m = ch.solve(&fp).transpose() * m;
    }
    m[(0, 0)]
}
