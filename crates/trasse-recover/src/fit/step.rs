//! One step of the fit: solved by the backward Riccati recursion over the pieces and
//! applied as the closed-loop rollout of iterative LQR; the tracker that keeps a
//! re-parameterised chain on its old course.

use super::{free_start, scaled, Eval, Mu, Mx, Setup, Stage, MIN_LENGTH_M, SZ};
use crate::chain::{Chain, Piece, State, ZVec, NU, NX};
use nalgebra::{SMatrix, SVector};

/// A step of the chain parameters and its quadratic model.
#[derive(Debug, Clone)]
pub struct Step {
    /// Change of the start state.
    pub dx0: State,
    /// Change of every piece's controls (open loop, along the linear model's states).
    pub du: Vec<[f64; NU]>,
    /// Every piece's control law in scaled units, `δu = kv + K·δx`.
    gains: Vec<(SMatrix<f64, NU, NX>, SVector<f64, NU>)>,
    /// `gᵀδ` of the undamped model.
    pub linear: f64,
    /// `δᵀHδ` of the undamped model.
    pub quadratic: f64,
    /// Largest displacement of a piece boundary, m.
    pub max_shift_m: f64,
}

impl Step {
    /// Predicted cost reduction of `α·δ`: `−(2α·gᵀδ + α²·δᵀHδ)` (the cost is `Σr²`).
    pub fn predicted(&self, alpha: f64) -> f64 {
        -(2.0 * alpha * self.linear + alpha * alpha * self.quadratic)
    }
}

/// One Gauss–Newton/LM step minimising the quadratic model plus `μ·diag` damping on
/// the free variables. `None` when a block is singular.
pub fn solve_step(stages: &[Stage], setup: &Setup, mu: f64) -> Option<Step> {
    let k_n = stages.len();
    let mut p = Mx::zeros();
    let mut q = SVector::<f64, NX>::zeros();
    let mut gains: Vec<(SMatrix<f64, NU, NX>, SVector<f64, NU>)> = Vec::with_capacity(k_n);
    let mut fs = Vec::with_capacity(k_n);
    for st in stages.iter().rev() {
        let (h, g, f) = scaled(st);
        let a: Mx = f.fixed_view::<NX, NX>(0, 0).into_owned();
        let b: SMatrix<f64, NX, NU> = f.fixed_view::<NX, NU>(0, NX).into_owned();
        let qxx = h.fixed_view::<NX, NX>(0, 0) + a.transpose() * p * a;
        let mut qux: SMatrix<f64, NU, NX> = h.fixed_view::<NU, NX>(NX, 0) + b.transpose() * p * a;
        let mut quu: Mu = h.fixed_view::<NU, NU>(NX, NX) + b.transpose() * p * b;
        let qx = g.fixed_view::<NX, 1>(0, 0) + a.transpose() * q;
        let mut qu: SVector<f64, NU> = g.fixed_view::<NU, 1>(NX, 0) + b.transpose() * q;
        // A piece at its shortest length that the model would shorten further is
        // held there (an active bound): otherwise the step, cut at the bound, falls
        // short of the model's prediction and every direction gets damped.
        let held_length = st.at_min_length && qu[0] > 0.0;
        for (i, held) in [(0, held_length), (1, !st.has_kappa)] {
            if held {
                qux.row_mut(i).fill(0.0);
                quu.row_mut(i).fill(0.0);
                quu.column_mut(i).fill(0.0);
                quu[(i, i)] = 1.0;
                qu[i] = 0.0;
            }
        }
        // Marquardt scaling plus a Levenberg term, so that parameters the data barely
        // see (a piece shorter than the point spacing) cannot take huge steps.
        for i in 0..NU {
            quu[(i, i)] += mu * (quu[(i, i)] + 1.0);
        }
        let inv = quu.try_inverse()?;
        let kk = -inv * qux;
        let kv = -inv * qu;
        p = qxx + qux.transpose() * kk;
        p = 0.5 * (p + p.transpose());
        q = qx + qux.transpose() * kv;
        gains.push((kk, kv));
        fs.push((a, b));
    }
    gains.reverse();
    fs.reverse();
    let free = free_start(setup);
    let mut m = p;
    let mut rhs = -q;
    for i in 0..NX {
        if free[i] {
            m[(i, i)] += mu * (m[(i, i)] + 1.0);
        } else {
            m.row_mut(i).fill(0.0);
            m.column_mut(i).fill(0.0);
            m[(i, i)] = 1.0;
            rhs[i] = 0.0;
        }
    }
    let mut dx = m.try_inverse()? * rhs;
    let dx0 = State::from_fn(|r, _| dx[r] * SZ[r]);
    let mut du = Vec::with_capacity(k_n);
    let (mut linear, mut quadratic, mut max_shift_m) = (0.0, 0.0, dx[0].hypot(dx[1]));
    for (((kk, kv), (a, b)), st) in gains.iter().zip(&fs).zip(stages) {
        let u = kv + kk * dx;
        du.push([u[0] * SZ[NX], u[1] * SZ[NX + 1]]);
        let (h, g, _) = scaled(st);
        let z = ZVec::from_fn(|r, _| if r < NX { dx[r] } else { u[r - NX] });
        linear += g.dot(&z);
        quadratic += z.dot(&(h * z));
        dx = a * dx + b * u;
        max_shift_m = max_shift_m.max(dx[0].hypot(dx[1]));
    }
    Some(Step { dx0, du, gains, linear, quadratic, max_shift_m })
}

/// Largest fraction of a step that stays within a trust region: no piece boundary
/// moves by more than `radius_m` (beyond what the model predicted well, the foot
/// points, and with them the orthogonal distances, change faster than the linear
/// model knows), lengths change by at most half + 5 m, curvatures by half + 2e-4 1/m.
pub(super) fn step_limit(chain: &Chain, step: &Step, radius_m: f64) -> f64 {
    let mut ratio: f64 = step.max_shift_m / radius_m;
    for (p, d) in chain.pieces.iter().zip(&step.du) {
        let bound = control_bounds(p);
        ratio = ratio.max(d[0].abs() / bound[0]).max(d[1].abs() / bound[1]);
    }
    if ratio > 1.0 {
        1.0 / ratio
    } else {
        1.0
    }
}

/// Largest change of a piece's length and curvature in one step.
fn control_bounds(p: &Piece) -> [f64; NU] {
    [0.5 * p.length_m + 5.0, 0.5 * p.kappa.abs() + 2e-4]
}

/// Applies `α` times a step to a chain (lengths kept ≥ [`MIN_LENGTH_M`]) as the
/// closed-loop rollout of iterative LQR / DDP (Li & Todorov 2004; Mayne 1966): each
/// piece's controls follow the step's feedback law on the state the chain actually
/// reaches, `δuₖ = α·kvₖ + Kₖ·(x̂ₖ − x̄ₖ)`, not the state the linear model predicted.
/// Along kilometres of single-shooting chain the linear model's heading and position
/// errors would otherwise accumulate downstream (second-order terms of rotations with
/// long lever arms), so that a step good piece by piece fails as a whole and
/// Levenberg–Marquardt has to damp every direction.
pub fn apply_step(chain: &mut Chain, step: &Step, alpha: f64, setup: &Setup, stages: &[Stage]) {
    let before = chain.propagate();
    let free = free_start(setup);
    for i in 0..NX {
        if free[i] {
            chain.start[i] += alpha * step.dx0[i];
        }
    }
    let mut x = chain.start;
    for (k, (kk, kv)) in step.gains.iter().enumerate() {
        let dev = SVector::<f64, NX>::from_fn(|r, _| (x[r] - before[k][r]) / SZ[r]);
        let u = kv * alpha + kk * dev;
        // The feedback answers the deviations of the states, which the trust region
        // does not bound: its controls are held within the open-loop step's bounds.
        change_controls(&mut chain.pieces[k], &u, stages[k].has_kappa);
        x = chain.end_state(k, &x);
    }
}

/// Adds the scaled control change `u` to a piece, each component within
/// [`control_bounds`] and the length at least [`MIN_LENGTH_M`]; the curvature only
/// when the piece has its own.
fn change_controls(p: &mut Piece, u: &SVector<f64, NU>, has_kappa: bool) {
    let bound = control_bounds(p);
    p.length_m = (p.length_m + (u[0] * SZ[NX]).clamp(-bound[0], bound[0])).max(MIN_LENGTH_M);
    if has_kappa {
        p.kappa += (u[1] * SZ[NX + 1]).clamp(-bound[1], bound[1]);
    }
}

/// The states a fitted chain passes through and the feedback law of its fit at every
/// piece, `δuₖ = Kₖ·δxₖ` (scaled units, from a damped Riccati pass at the optimum):
/// how its controls would answer a deviation of the state entering each piece. See
/// [`retrack`].
pub struct Tracker {
    states: Vec<State>,
    gains: Vec<SMatrix<f64, NU, NX>>,
    has_kappa: Vec<bool>,
}

impl Tracker {
    /// A tracker whose piece `k` is piece `from[k].1` of `trackers[from[k].0]`: the
    /// pieces of several fitted chains joined into one, each tracked as in its own.
    pub fn gather(trackers: &[Tracker], from: &[(usize, usize)]) -> Tracker {
        let pick = |&(t, k): &(usize, usize)| {
            (trackers[t].states[k], trackers[t].gains[k], trackers[t].has_kappa[k])
        };
        let (mut states, mut gains, mut has_kappa) = (vec![], vec![], vec![]);
        for (x, g, h) in from.iter().map(pick) {
            states.push(x);
            gains.push(g);
            has_kappa.push(h);
        }
        Tracker { states, gains, has_kappa }
    }
}

/// Levenberg–Marquardt damping `μ` of the Riccati pass behind a [`Tracker`]. The
/// undamped gains of directions the data barely see (lengths traded within a
/// clothoid–arc–clothoid) answer centimetres with hundreds of metres, and the
/// rollout diverged on a 1000 km chain (tried: 1e-12, 1e-4, 1e-2 diverge or
/// overshoot there; 1 does not).
const TRACKER_DAMPING: f64 = 1.0;

/// The [`Tracker`] of `chain` as fitted (`eval` its evaluation under `setup`);
/// `None` when a block of the Riccati pass is singular.
pub fn tracker(chain: &Chain, eval: &Eval, setup: &Setup) -> Option<Tracker> {
    let step = solve_step(&eval.stages, setup, TRACKER_DAMPING)?;
    Some(Tracker {
        states: chain.clone().propagate(),
        gains: step.gains.iter().map(|g| g.0).collect(),
        has_kappa: eval.stages.iter().map(|st| st.has_kappa).collect(),
    })
}

/// Re-aims the pieces of `chain`, an edit of the tracker's chain, at the states the
/// tracker's chain passed through: piece `k` with `old_of[k] = Some(j)` (the same
/// piece before the edit) takes the feedback `Kⱼ·(x̂ₖ − x̄ⱼ)` on the state `x̂ₖ` it
/// is actually reached with (the closed-loop rollout of [`apply_step`] with no step).
/// An edited stretch ends in a pose a little off the old one, and over hundreds of
/// kilometres of single-shooting chain that rotates everything downstream by metres:
/// the global fit would spend dozens of iterations bringing it back.
pub fn retrack(chain: &mut Chain, tr: &Tracker, old_of: &[Option<usize>]) {
    let mut x = chain.start;
    let mut worst_m: f64 = 0.0;
    for (k, old) in old_of.iter().enumerate().take(chain.pieces.len()) {
        // (A piece the tracker does not know is left as it is.)
        let known = old.and_then(|j| Some((tr.states.get(j)?, tr.gains.get(j)?, *tr.has_kappa.get(j)?)));
        if let Some((x_old, gain, has_kappa)) = known {
            let dev = SVector::<f64, NX>::from_fn(|r, _| (x[r] - x_old[r]) / SZ[r]);
            worst_m = worst_m.max(dev[0].hypot(dev[1]));
            change_controls(&mut chain.pieces[k], &(gain * dev), has_kappa);
        }
        x = chain.end_state(k, &x);
    }
    crate::debug::log(|| format!("retrack: largest deviation {worst_m:.3} m"));
}
