//! Least squares on the positions: Levenberg–Marquardt over a [`Chain`], each step
//! solved exactly in O(n + K) by a backward Riccati recursion (the chain is a
//! discrete-time system `xₖ₊₁ = f(xₖ, uₖ)` whose stage costs are the squared
//! orthogonal distances of the points on piece `k`), and the marginal covariance of
//! every piece's parameters from the same structure (forward information and backward
//! value-function Hessians, i.e. a Rauch–Tung–Striebel smoother over the pieces).
//! The same recursion gives each piece a feedback law, so a step is applied as the
//! closed-loop rollout of iterative LQR ([`apply_step`]): on chains of hundreds of
//! kilometres the open-loop step fails on second-order terms alone.

use crate::chain::{Chain, ZVec, NU, NX, NZ};
use nalgebra::{SMatrix, SVector};

// The stages of one Levenberg–Marquardt iteration, in order: evaluate the residuals
// and stage quadratics, solve and apply the step.
mod evaluate;
mod step;
use evaluate::evaluate_within;
pub use evaluate::{evaluate, Eval, Points, Setup, Stage};
use step::step_limit;
pub use step::{apply_step, retrack, solve_step, tracker, Tracker};

/// Initial trust region: largest move of a piece boundary per step, m.
const INITIAL_TRUST_M: f64 = 50.0;
/// Shortest piece length the fit may produce, m.
pub const MIN_LENGTH_M: f64 = 0.05;

/// Scales of `z` that make the normal equations well conditioned (m, m, rad/1000, …).
const SZ: [f64; NZ] = [1.0, 1.0, 1e-3, 1e-5, 1e-6, 1.0, 1e-5];

/// Which start-state components are free.
fn free_start(setup: &Setup) -> [bool; NX] {
    let pose = !setup.fixed_start;
    [pose, pose, pose, setup.free_start_kappa, setup.free_bias]
}

type Mx = SMatrix<f64, NX, NX>;
type Mu = SMatrix<f64, NU, NU>;

/// Scaled blocks of a stage.
fn scaled(st: &Stage) -> (SMatrix<f64, NZ, NZ>, ZVec, SMatrix<f64, NX, NZ>) {
    let s = SVector::<f64, NZ>::from_column_slice(&SZ);
    let h = SMatrix::<f64, NZ, NZ>::from_fn(|r, c| st.h[(r, c)] * s[r] * s[c]);
    let g = ZVec::from_fn(|r, _| st.g[r] * s[r]);
    let f = SMatrix::<f64, NX, NZ>::from_fn(|r, c| st.f[(r, c)] * s[c] / s[r]);
    (h, g, f)
}

/// Outcome of a fit.
#[derive(Debug, Clone)]
pub struct FitOutcome {
    /// The last evaluation (at the returned parameters).
    pub eval: Eval,
    /// LM iterations taken.
    pub iterations: usize,
}

/// Stop when an accepted step gained less than this fraction of the cost. With `n`
/// residuals of unit variance the cost is ≈ `n`, so the threshold is `10⁻⁶·n` in χ²
/// units: far below the `ln n` per parameter that every model decision (BIC) turns
/// on, yet loose enough for the long chains where a poorly determined direction (a
/// clothoid–arc–clothoid trading lengths along a curved valley) would otherwise crawl
/// on for dozens of iterations at a few hundredths of χ² each.
pub const STOP_GAIN: f64 = 1e-6;

/// Stop when the undamped Gauss–Newton model predicts less than this fraction of the
/// cost still to gain (the Newton decrement `gᵀH⁻¹g`): the last, confirming
/// iteration of a quadratically converging fit is then saved.
pub const STOP_REMAINING: f64 = 1e-7;

/// Iterations after which [`fit_unless_hopeless`] may give up.
pub const HOPELESS_AFTER: usize = 8;
/// How far above good enough a candidate's cost may still be after
/// [`HOPELESS_AFTER`] iterations.
pub const HOPELESS_RATIO: f64 = 2.0;

/// Levenberg–Marquardt (Nielsen's damping update, Madsen, Nielsen & Tingleff 2004)
/// until an accepted step gains less than [`STOP_GAIN`] of the cost, the Gauss–Newton
/// model (solved in O(K) by the same recursion) predicts less than
/// [`STOP_REMAINING`] still to gain, or `max_iter` iterations.
pub fn fit(
    chain: &mut Chain,
    pts: &Points,
    idx: &[usize],
    feet: &mut [f64],
    setup: &Setup,
    max_iter: usize,
) -> FitOutcome {
    fit_unless_hopeless(chain, pts, idx, feet, setup, max_iter, f64::INFINITY)
}

/// [`fit`] for a candidate that only counts if its cost ends below `good_enough`:
/// given up when, after [`HOPELESS_AFTER`] iterations, the cost is still more than
/// [`HOPELESS_RATIO`] times that (a long chain an edit threw off the data crawls
/// back over dozens of iterations of the whole chain, only to be rejected).
pub fn fit_unless_hopeless(
    chain: &mut Chain,
    pts: &Points,
    idx: &[usize],
    feet: &mut [f64],
    setup: &Setup,
    max_iter: usize,
    good_enough: f64,
) -> FitOutcome {
    let (trace, timed) = (crate::debug::lm_steps(), crate::debug::fits());
    let started = timed.then(std::time::Instant::now);
    let mut evaluations = 2;
    // Foot points converge by themselves: one more evaluation before the first step.
    evaluate(chain, pts, idx, feet, setup);
    let mut eval = evaluate(chain, pts, idx, feet, setup);
    let mut mu = 1e-4;
    let mut nu = 2.0;
    let mut iterations = 0;
    let mut radius = INITIAL_TRUST_M;
    let mut damping_rounds = 0;
    let mut trial_feet = feet.to_vec();
    // The cost of residuals of 10 nm RMS: gains below it are rounding. An exact
    // straight line otherwise took 15–18 iterations at a cost of 1e-13, most of them
    // steps refused at residuals that no data resolve (below a micrometre).
    let weight: f64 = idx.iter().map(|&i| pts.inv_sigma[i].powi(2)).sum();
    let floor = NUMERICAL_RMS_M * NUMERICAL_RMS_M * weight;
    let resolved = RESOLVED_RMS_M * RESOLVED_RMS_M * weight;
    while iterations < max_iter {
        iterations += 1;
        let Some(step) = solve_step(&eval.stages, setup, mu) else {
            mu *= 10.0;
            if mu > 1e8 {
                break;
            }
            continue;
        };
        let alpha = step_limit(chain, &step, radius);
        if alpha < 0.1 && mu < 1e6 && damping_rounds < 30 {
            // Far outside the trust region: damp more instead of cutting every component.
            mu *= 4.0;
            damping_rounds += 1;
            iterations -= 1;
            continue;
        }
        let predicted = step.predicted(alpha);
        let mut trial = chain.clone();
        apply_step(&mut trial, &step, alpha, setup, &eval.stages);
        trial_feet.copy_from_slice(feet);
        let te = evaluate_within(&mut trial, pts, idx, &mut trial_feet, setup, eval.cost);
        evaluations += 1;
        let gain = eval.cost - te.cost;
        let rho = if predicted > 0.0 { gain / predicted } else { -1.0 };
        if trace {
            log::debug!(target: crate::debug::LM,
                "  LM {iterations}: cost {:.6e} → {:.6e} μ {mu:.1e} α {alpha:.2} ρ {rho:.2} ({} pieces)",
                eval.cost,
                te.cost,
                chain.pieces.len()
            );
        }
        let shift = alpha * step.max_shift_m;
        if rho > 0.75 {
            radius = radius.max(3.0 * shift).min(2000.0);
        } else if rho < 0.25 {
            radius = (0.5 * shift).max(0.5);
        }
        if te.cost.is_finite() && gain >= 0.0 {
            *chain = trial;
            feet.copy_from_slice(&trial_feet);
            eval = te;
            mu *= (1.0 / 3.0f64).max(1.0 - (2.0 * rho.clamp(0.0, 1.0) - 1.0).powi(3));
            mu = mu.max(1e-12);
            nu = 2.0;
            if gain <= STOP_GAIN * eval.cost + floor || predicted <= 1e-9 * eval.cost {
                break;
            }
            if converged(&eval, setup) {
                break;
            }
            if iterations >= HOPELESS_AFTER && eval.cost > HOPELESS_RATIO * good_enough {
                break;
            }
        } else {
            mu *= nu;
            nu *= 2.0;
            // A step refused at a cost that is rounding already: no damping helps.
            if mu > 1e8 || eval.cost <= resolved {
                break;
            }
        }
    }
    if let Some(t0) = started {
        log::debug!(target: crate::debug::FITS,
            "fit: {} points, {} pieces, {iterations} it, {evaluations} evaluations, {:.4} s, cost {:.6e}",
            idx.len(),
            chain.pieces.len(),
            t0.elapsed().as_secs_f64(),
            eval.cost
        );
    }
    FitOutcome { eval, iterations }
}

/// Residual RMS below which gains are rounding, not data, m (10 nm).
const NUMERICAL_RMS_M: f64 = 1e-8;

/// Residual RMS below which a refused step ends a fit, m: no survey resolves a
/// micrometre, and more damping only costs evaluations.
const RESOLVED_RMS_M: f64 = 1e-6;

/// Whether the undamped Gauss–Newton step from `eval` would gain less than
/// [`STOP_REMAINING`] of the cost.
fn converged(eval: &Eval, setup: &Setup) -> bool {
    solve_step(&eval.stages, setup, 1e-12).is_some_and(|gn| gn.predicted(1.0) < STOP_REMAINING * eval.cost)
}

/// Marginal covariance of every stage's `z = (xₖ, uₖ)` (unscaled), for unit-weight
/// residuals (multiply by σ̂² when the weights were relative).
///
/// The backward Riccati pass is a sequence of Schur complements: it leaves the
/// marginal precision `P₀` of the start state and the conditionals
/// `uₖ | xₖ ~ N(Kₖ·xₖ + kₖ, Q_uu,ₖ⁻¹)` (the future marginalised). Running them forward,
/// `Σ_u = Q_uu⁻¹ + K·Σₓ·Kᵀ`, `Σ_xu = Σₓ·Kᵀ`, `Σₓ,ₖ₊₁ = Fₖ·Cov(zₖ)·Fₖᵀ`, gives the exact
/// marginals without ever inverting the (singular) information of a partial chain.
pub fn covariances(stages: &[Stage], setup: &Setup) -> Vec<SMatrix<f64, NZ, NZ>> {
    let k_n = stages.len();
    let mut p = Mx::zeros();
    let mut conds: Vec<(SMatrix<f64, NU, NX>, Mu)> = Vec::with_capacity(k_n);
    let mut fs = Vec::with_capacity(k_n);
    for st in stages.iter().rev() {
        let (h, _, f) = scaled(st);
        let a: Mx = f.fixed_view::<NX, NX>(0, 0).into_owned();
        let b: SMatrix<f64, NX, NU> = f.fixed_view::<NX, NU>(0, NX).into_owned();
        let qxx = h.fixed_view::<NX, NX>(0, 0) + a.transpose() * p * a;
        let mut qux: SMatrix<f64, NU, NX> = h.fixed_view::<NU, NX>(NX, 0) + b.transpose() * p * a;
        let mut quu: Mu = h.fixed_view::<NU, NU>(NX, NX) + b.transpose() * p * b;
        if !st.has_kappa {
            qux.row_mut(1).fill(0.0);
            quu.row_mut(1).fill(0.0);
            quu.column_mut(1).fill(0.0);
            quu[(1, 1)] = 1.0;
        }
        let inv = quu
            .try_inverse()
            .or_else(|| (quu + Mu::identity() * 1e-9 * (1.0 + quu.trace())).try_inverse())
            .unwrap_or_else(Mu::zeros);
        let kk = -inv * qux;
        p = qxx + qux.transpose() * kk;
        p = 0.5 * (p + p.transpose());
        let mut cu = inv;
        if !st.has_kappa {
            cu.row_mut(1).fill(0.0);
            cu.column_mut(1).fill(0.0);
        }
        conds.push((kk, cu));
        fs.push(f);
    }
    conds.reverse();
    fs.reverse();
    // Start-state covariance: P₀ restricted to the free components.
    let free = free_start(setup);
    let mut m = p;
    for i in 0..NX {
        if !free[i] {
            m.row_mut(i).fill(0.0);
            m.column_mut(i).fill(0.0);
            m[(i, i)] = 1.0;
        }
    }
    let mut sx = m.try_inverse().unwrap_or_else(Mx::zeros);
    for i in 0..NX {
        if !free[i] {
            sx.row_mut(i).fill(0.0);
            sx.column_mut(i).fill(0.0);
        }
    }
    let mut out = Vec::with_capacity(k_n);
    for ((kk, cu), f) in conds.iter().zip(&fs) {
        let sxu = sx * kk.transpose();
        let su = cu + kk * sx * kk.transpose();
        let mut cz = SMatrix::<f64, NZ, NZ>::zeros();
        cz.fixed_view_mut::<NX, NX>(0, 0).copy_from(&sx);
        cz.fixed_view_mut::<NX, NU>(0, NX).copy_from(&sxu);
        cz.fixed_view_mut::<NU, NX>(NX, 0).copy_from(&sxu.transpose());
        cz.fixed_view_mut::<NU, NU>(NX, NX).copy_from(&su);
        out.push(SMatrix::<f64, NZ, NZ>::from_fn(|r, c| cz[(r, c)] * SZ[r] * SZ[c]));
        sx = f * cz * f.transpose();
        sx = 0.5 * (sx + sx.transpose());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::{Moments, State};
    use crate::chain::{Piece, XK};
    use trasse_core::ElementKind;

    fn truth() -> Chain {
        let k = 1.0 / 400.0;
        Chain::new(
            State::new(10.0, 20.0, 0.4, 0.0, 0.0),
            vec![
                Piece { kind: ElementKind::Line, length_m: 300.0, kappa: 0.0 },
                Piece { kind: ElementKind::Clothoid, length_m: 120.0, kappa: k },
                Piece { kind: ElementKind::Arc, length_m: 250.0, kappa: k },
                Piece { kind: ElementKind::Clothoid, length_m: 100.0, kappa: -0.6 * k },
                Piece { kind: ElementKind::Arc, length_m: 200.0, kappa: -0.6 * k },
                Piece { kind: ElementKind::Line, length_m: 200.0, kappa: 0.0 },
            ],
        )
    }

    /// Points every `step` m along a chain.
    fn sample(c: &Chain, step: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut c = c.clone();
        let xs = c.propagate();
        let sta = c.stations();
        let total = c.length_m();
        let (mut e, mut n, mut s) = (vec![], vec![], vec![]);
        let mut k = 0;
        let mut u = 0.0;
        while u <= total + 1e-9 {
            while k + 1 < c.pieces.len() && u >= sta[k + 1] {
                k += 1;
            }
            let mut m = Moments::new(xs[k][2], c.law(k, &xs[k]));
            m.advance(u - sta[k]);
            e.push(xs[k][0] + m.d[0]);
            n.push(xs[k][1] + m.d[1]);
            s.push(u);
            u += step;
        }
        (e, n, s)
    }

    #[test]
    fn retracking_an_edit_brings_the_chain_downstream_back_onto_the_data() {
        // The fitted truth, then its first curve 0.5 % sharper (as a window settled
        // with a slightly different end heading would leave it): downstream, the
        // chain swings off the points until the pieces after it are re-aimed.
        let t = truth();
        let (e, n, s) = sample(&t, 2.0);
        let w = vec![1.0 / 0.01; e.len()];
        let pts = Points { e: &e, n: &n, inv_sigma: &w };
        let idx: Vec<usize> = (0..e.len()).collect();
        let setup = Setup::whole_chain(&t, false);
        let mut fitted = t.clone();
        let eval = evaluate(&mut fitted, &pts, &idx, &mut s.clone(), &setup);
        let tr = tracker(&fitted, &eval, &setup).expect("the fit's Riccati pass is regular");
        let mut edited = t.clone();
        // The arc takes the curvature its clothoid ends with (G2).
        edited.pieces[1].kappa *= 1.005;
        // Pieces 0..=2 are the edited window; the rest are the old pieces.
        let old_of = [None, None, None, Some(3), Some(4), Some(5)];
        let cost = |c: &mut Chain| evaluate(c, &pts, &idx, &mut s.clone(), &setup).cost;
        let swung = cost(&mut edited.clone());
        retrack(&mut edited, &tr, &old_of);
        let retracked = cost(&mut edited);
        // Measured: 8.2e6 → 1.3e6 (the damped gains answer only part of it; the
        // global fit does the rest).
        assert!(retracked < 0.2 * swung, "cost {swung:.3e} → {retracked:.3e}");
        // Only the pieces after the window moved.
        assert_eq!(
            edited.pieces[..3],
            {
                let mut p = t.pieces[..3].to_vec();
                p[1].kappa *= 1.005;
                p[2].kappa = p[1].kappa;
                p
            }[..]
        );
    }

    #[test]
    fn recovers_a_perturbed_chain_exactly_with_sigmas() {
        let t = truth();
        let (e, n, s) = sample(&t, 2.0);
        let w = vec![1.0 / 0.01; e.len()];
        let pts = Points { e: &e, n: &n, inv_sigma: &w };
        let mut c = t.clone();
        c.start[2] += 0.003;
        for (i, p) in c.pieces.iter_mut().enumerate() {
            p.length_m *= 1.0 + 0.03 * ((i as f64) - 2.5) / 2.5;
            p.kappa *= 1.02;
        }
        let idx: Vec<usize> = (0..e.len()).collect();
        let mut feet = s.clone();
        let setup = Setup::whole_chain(&c, false);
        let out = fit(&mut c, &pts, &idx, &mut feet, &setup, 50);
        assert!(out.eval.cost < 1e-12, "cost {} after {} iterations", out.eval.cost, out.iterations);
        for (a, b) in c.pieces.iter().zip(&t.pieces) {
            assert!((a.length_m - b.length_m).abs() < 1e-5, "{a:?} vs {b:?}");
            assert!((a.kappa - b.kappa).abs() < 1e-10, "{a:?} vs {b:?}");
        }
        // σ's: compare with the dense normal matrix Σ Tₖᵀ Hₖ Tₖ of the chain
        // parameters p = (E, N, θ, then L and active κ̂ per piece), Tₖ = ∂zₖ/∂p.
        let cov = covariances(&out.eval.stages, &setup);
        let mut cols = vec![];
        for (k, st) in out.eval.stages.iter().enumerate() {
            cols.push((k, 0));
            if st.has_kappa {
                cols.push((k, 1));
            }
        }
        let np = 3 + cols.len();
        let mut normal = nalgebra::DMatrix::<f64>::zeros(np, np);
        let mut tx = nalgebra::DMatrix::<f64>::zeros(NX, np);
        for i in 0..3 {
            tx[(i, i)] = 1.0;
        }
        for (k, st) in out.eval.stages.iter().enumerate() {
            let mut tz = nalgebra::DMatrix::<f64>::zeros(NZ, np);
            tz.rows_mut(0, NX).copy_from(&tx);
            for (c, &(kk, u)) in cols.iter().enumerate() {
                if kk == k {
                    tz[(NX + u, 3 + c)] = 1.0;
                }
            }
            let h = nalgebra::DMatrix::from_fn(NZ, NZ, |r, c| st.h[(r, c)]);
            normal += tz.transpose() * h * &tz;
            let f = nalgebra::DMatrix::from_fn(NX, NZ, |r, c| st.f[(r, c)]);
            tx = f * tz;
        }
        let dense = normal.try_inverse().unwrap();
        let c_l2 = 3 + cols.iter().position(|&c| c == (2, 0)).unwrap();
        let c_k1 = 3 + cols.iter().position(|&c| c == (1, 1)).unwrap();
        let sig_l2 = cov[2][(NX, NX)].sqrt();
        let sig_k2 = cov[2][(XK, XK)].sqrt();
        assert!(
            (sig_l2 / dense[(c_l2, c_l2)].sqrt() - 1.0).abs() < 1e-4,
            "σ(L) {sig_l2} vs {}",
            dense[(c_l2, c_l2)].sqrt()
        );
        assert!(
            (sig_k2 / dense[(c_k1, c_k1)].sqrt() - 1.0).abs() < 1e-4,
            "σ(κ) {sig_k2} vs {}",
            dense[(c_k1, c_k1)].sqrt()
        );
        assert!(sig_l2 < 0.5 && sig_k2 < 1e-6);
    }
}
