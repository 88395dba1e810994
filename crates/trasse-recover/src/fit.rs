//! Least squares on the positions: Levenberg–Marquardt over a [`Chain`], each step
//! solved exactly in O(n + K) by a backward Riccati recursion (the chain is a
//! discrete-time system `xₖ₊₁ = f(xₖ, uₖ)` whose stage costs are the squared
//! orthogonal distances of the points on piece `k`), and the marginal covariance of
//! every piece's parameters from the same structure (forward information and backward
//! value-function Hessians, i.e. a Rauch–Tung–Striebel smoother over the pieces).
//! The same recursion gives each piece a feedback law, so a step is applied as the
//! closed-loop rollout of iterative LQR ([`apply_step`]): on chains of hundreds of
//! kilometres the open-loop step fails on second-order terms alone.

use crate::chain::{Chain, Moments, Piece, State, ZVec, NU, NX, NZ};
use nalgebra::{SMatrix, SVector};

/// Observed points (grid frame relative to the origin of the series).
#[derive(Debug, Clone, Copy)]
pub struct Points<'a> {
    /// Easting, m.
    pub e: &'a [f64],
    /// Northing, m.
    pub n: &'a [f64],
    /// `1/σ` per point, 1/m.
    pub inv_sigma: &'a [f64],
}

/// How the ends of a (sub-)chain are held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// The first point is the chain start: both its coordinates are residuals.
    pub anchor_first: bool,
    /// The last point is the chain end: both its coordinates are residuals.
    pub anchor_last: bool,
    /// Weak prior `(E, N, σ)` on the start position (windows, whose start is free).
    pub start_prior: Option<(f64, f64, f64)>,
    /// Prior on the end pose: `(E, N, θ)` and their σ (m, m, rad). A window refitted
    /// inside a chain ends where the chain continues from, so that nothing downstream
    /// has to move.
    pub end_prior: Option<([f64; 3], [f64; 3])>,
    /// Whether the curvature bias `b` is estimated.
    pub free_bias: bool,
    /// Whether the start curvature is free (clothoid or arc first).
    pub free_start_kappa: bool,
    /// Whether the start pose is held (a window continuing a fitted chain).
    pub fixed_start: bool,
}

impl Setup {
    /// A whole chain: both ends on the first and last points, the start pose free, the
    /// start curvature free when the chain starts on a curve, the bias when asked.
    pub fn whole_chain(chain: &Chain, free_bias: bool) -> Setup {
        Setup {
            anchor_first: true,
            anchor_last: true,
            start_prior: None,
            end_prior: None,
            free_bias,
            free_start_kappa: chain.start_kappa_free(),
            fixed_start: false,
        }
    }
}

/// Quadratic model of one stage: `H = JᵀJ`, `g = Jᵀr`, end-state Jacobian `F`.
#[derive(Debug, Clone)]
pub struct Stage {
    /// Gauss–Newton Hessian over `z = (x, u)`.
    pub h: SMatrix<f64, NZ, NZ>,
    /// Gradient.
    pub g: ZVec,
    /// `∂xₖ₊₁/∂z`.
    pub f: SMatrix<f64, NX, NZ>,
    /// Whether the second control is free.
    pub has_kappa: bool,
    /// Whether the piece is at (about) the shortest length the fit allows.
    pub at_min_length: bool,
    /// Weighted squared residuals of this stage.
    pub cost: f64,
    /// Points on this piece.
    pub points: usize,
    /// Sum of squared unweighted orthogonal distances, m².
    pub sum_sq_m2: f64,
}

/// Result of one evaluation.
#[derive(Debug, Clone)]
pub struct Eval {
    /// Σ r².
    pub cost: f64,
    /// Number of residuals.
    pub residuals: usize,
    /// Per piece.
    pub stages: Vec<Stage>,
}

/// Largest foot-point correction per Newton step, m.
const MAX_FOOT_STEP_M: f64 = 50.0;
/// Foot-point corrections beyond this are Newton steps on the curve itself; below
/// it, on the osculating circle (error `c·δ³/6` for a clothoid of rate `c`).
const NEWTON_FOOT_M: f64 = 1e-3;
/// Foot-point corrections beyond this take a second Newton step.
const FAR_FOOT_M: f64 = 0.5;

/// `Σ jᵀj` (lower triangle) and `Σ jᵀr` of one stage's point residuals: half the
/// products of the full rank-one updates, the same sums.
#[derive(Default)]
struct Lower {
    h: [f64; NZ * (NZ + 1) / 2],
    g: [f64; NZ],
}

impl Lower {
    #[inline]
    fn add(&mut self, j: &ZVec, r: f64) {
        let mut at = 0;
        for a in 0..NZ {
            for b in 0..=a {
                self.h[at] += j[a] * j[b];
                at += 1;
            }
            self.g[a] += j[a] * r;
        }
    }

    /// Adds the sums to a stage's `H` (both triangles) and `g`.
    fn add_to(&self, h: &mut SMatrix<f64, NZ, NZ>, g: &mut ZVec) {
        let mut at = 0;
        for a in 0..NZ {
            for b in 0..=a {
                h[(a, b)] += self.h[at];
                if a != b {
                    h[(b, a)] += self.h[at];
                }
                at += 1;
            }
            g[a] += self.g[a];
        }
    }
}

/// A point seen from a curve station: along-track and lateral offsets and the
/// Newton step towards the foot of the perpendicular.
#[derive(Debug, Clone, Copy)]
struct Foot {
    /// Tangent `(sin θ, cos θ)` at the station.
    t: (f64, f64),
    /// Component of `P − C` along the tangent, m.
    along: f64,
    /// Component of `P − C` along the left normal, m.
    lat: f64,
    /// Curvature at the station, 1/m.
    kappa: f64,
    /// Newton step `δ = along / (1 − κ·lat)` towards the foot, m.
    step: f64,
}

impl Foot {
    /// The point offset `(dE, dN)` from the piece start, seen from local station `v`.
    #[inline]
    fn at(mo: &Moments, v: f64, de: f64, dn: f64) -> Foot {
        let (s, c) = mo.sin_cos();
        let d = [de - mo.d[0], dn - mo.d[1]];
        let along = d[0] * s + d[1] * c;
        let lat = -d[0] * c + d[1] * s;
        let kappa = mo.kappa(v);
        let denom = 1.0 - kappa * lat;
        let step = if denom > 0.2 { along / denom } else { along };
        Foot { t: (s, c), along, lat, kappa, step }
    }

    /// Signed distance to the osculating circle at the station, the left normal at
    /// the station moved by `delta`, and the tangent half-way there. With
    /// `q = 1 − κ·lat`, the distance `1/κ − √(along² + (1/κ − lat)²)` is written as
    /// `(lat·(1 + q) − κ·along²) / (1 + √(κ²·along² + q²))`, exact for lines too.
    #[inline]
    fn on_circle(&self, mo: &Moments, v: f64, delta: f64) -> (f64, [f64; 2], (f64, f64)) {
        let (k, a, l) = (self.kappa, self.along, self.lat);
        let q = 1.0 - k * l;
        let dist = (l * (1.0 + q) - k * a * a) / (1.0 + (k * k * a * a + q * q).sqrt());
        let rotate = |phi: f64| {
            let (sd, cd) = if phi.abs() < 0.05 { crate::chain::small_sin_cos(phi) } else { phi.sin_cos() };
            let (s, c) = self.t;
            (s * cd + c * sd, c * cd - s * sd)
        };
        let th = mo.theta(v);
        let (s1, c1) = rotate(mo.theta(v + delta) - th);
        let t_mid = rotate(mo.theta(v + 0.5 * delta) - th);
        (dist, [-c1, s1], t_mid)
    }
}
/// Initial trust region: largest move of a piece boundary per step, m.
const INITIAL_TRUST_M: f64 = 50.0;
/// Shortest piece length the fit may produce, m.
pub const MIN_LENGTH_M: f64 = 0.05;

/// Scales of `z` that make the normal equations well conditioned (m, m, rad/1000, …).
const SZ: [f64; NZ] = [1.0, 1.0, 1e-3, 1e-5, 1e-6, 1.0, 1e-5];

/// Residuals, foot points and stage quadratics. `idx` are the point indices in drive
/// order, `feet` their chain stations, updated by a Newton step towards the foot of
/// the perpendicular, `δ = (P−X)·t / (1 − κ·y)`: taken on the curve itself (two when
/// far) while `|δ|` exceeds 1 mm, and on the osculating circle below
/// that, where the distance is stationary in the foot and the running moments need
/// no second quadrature step (so a converged point costs one step of
/// [`Moments::advance`]).
pub fn evaluate(chain: &mut Chain, pts: &Points, idx: &[usize], feet: &mut [f64], setup: &Setup) -> Eval {
    evaluate_within(chain, pts, idx, feet, setup, f64::INFINITY)
}

/// [`evaluate`] that gives up, with an infinite cost and partly updated feet, as soon
/// as the cost exceeds `limit`: a trial step worse than the current parameters is
/// rejected whatever its cost, and a wild one (feet tens of metres off, running
/// moments restarted point after point) would cost many evaluations' time.
fn evaluate_within(
    chain: &mut Chain,
    pts: &Points,
    idx: &[usize],
    feet: &mut [f64],
    setup: &Setup,
    limit: f64,
) -> Eval {
    let xs = chain.propagate();
    let sta = chain.stations();
    let k_n = chain.pieces.len();
    let m = idx.len();
    // The piece of every point by a cursor over the (nearly monotone) feet, then the
    // points grouped by piece, drive order within a piece (a counting sort, needed
    // only when some feet went backwards across a boundary).
    let mut owner = vec![0usize; m];
    let mut cursor = 0usize;
    let mut monotone = true;
    for j in 0..m {
        let k = if setup.anchor_first && j == 0 {
            0
        } else if setup.anchor_last && j + 1 == m {
            k_n - 1
        } else {
            let s = feet[j];
            while cursor + 1 < k_n && sta[cursor + 1] <= s {
                cursor += 1;
            }
            while cursor > 0 && sta[cursor] > s {
                cursor -= 1;
            }
            cursor
        };
        monotone &= j == 0 || k >= owner[j - 1];
        owner[j] = k;
    }
    let mut counts = vec![0usize; k_n + 1];
    for &k in &owner {
        counts[k + 1] += 1;
    }
    for k in 0..k_n {
        counts[k + 1] += counts[k];
    }
    let order: Vec<usize> = if monotone {
        (0..m).collect()
    } else {
        let mut order = vec![0usize; m];
        let mut fill = counts.clone();
        for j in 0..m {
            order[fill[owner[j]]] = j;
            fill[owner[j]] += 1;
        }
        order
    };
    let mut stages = Vec::with_capacity(k_n);
    let (mut cost, mut residuals) = (0.0, 0usize);
    for k in 0..k_n {
        let x = xs[k];
        let law = chain.law(k, &x);
        let l = chain.pieces[k].length_m;
        let mut mo = Moments::new(x[2], law);
        let mut st = Stage {
            h: SMatrix::zeros(),
            g: ZVec::zeros(),
            f: SMatrix::zeros(),
            has_kappa: law.has_kappa,
            at_min_length: l <= 1.5 * MIN_LENGTH_M,
            cost: 0.0,
            points: 0,
            sum_sq_m2: 0.0,
        };
        if k == 0 {
            if let Some((e0, n0, s)) = setup.start_prior {
                for (r, (val, refv)) in [(0usize, (x[0], e0)), (1, (x[1], n0))] {
                    let res = (val - refv) / s;
                    let mut jr = ZVec::zeros();
                    jr[r] = 1.0 / s;
                    st.h += jr * jr.transpose();
                    st.g += jr * res;
                    st.cost += res * res;
                }
            }
        }
        let mut lower = Lower::default();
        for &j in &order[counts[k]..counts[k + 1]] {
            // Every term is a square: once over the limit, the rest cannot bring it back.
            if cost + st.cost > limit {
                return Eval { cost: f64::INFINITY, residuals, stages };
            }
            let i = idx[j];
            let (pe, pn, w) = (pts.e[i], pts.n[i], pts.inv_sigma[i]);
            let anchor_end = setup.anchor_last && j + 1 == m;
            if (setup.anchor_first && j == 0) || anchor_end {
                // Both coordinates against the chain's start or end point.
                let v = if anchor_end { l } else { 0.0 };
                mo.advance(v);
                let mut pj = mo.position_jacobian();
                if anchor_end {
                    let (s, c) = mo.theta(v).sin_cos();
                    pj[(0, NX)] += s;
                    pj[(1, NX)] += c;
                }
                let d = [pe - (x[0] + mo.d[0]), pn - (x[1] + mo.d[1])];
                for r in 0..2 {
                    let res = d[r] * w;
                    let jr: ZVec = pj.row(r).transpose() * (-w);
                    st.h += jr * jr.transpose();
                    st.g += jr * res;
                    st.cost += res * res;
                    st.sum_sq_m2 += d[r] * d[r];
                }
                residuals += 2;
                st.points += 1;
                feet[j] = sta[k] + v;
                continue;
            }
            let mut v = feet[j] - sta[k];
            mo.advance(v);
            let foot = Foot::at(&mo, v, pe - x[0], pn - x[1]);
            let (lat, nl, delta, t_mid) = if foot.step.abs() > NEWTON_FOOT_M {
                // Away from the foot (the geometry moved): Newton steps on the curve
                // itself (a second one when far), the distance taken where they end.
                v += foot.step.clamp(-MAX_FOOT_STEP_M, MAX_FOOT_STEP_M);
                mo.advance(v);
                let mut last = Foot::at(&mo, v, pe - x[0], pn - x[1]);
                if foot.step.abs() > FAR_FOOT_M {
                    v += last.step.clamp(-MAX_FOOT_STEP_M, MAX_FOOT_STEP_M);
                    mo.advance(v);
                    last = Foot::at(&mo, v, pe - x[0], pn - x[1]);
                }
                (last.lat, [-last.t.1, last.t.0], 0.0, last.t)
            } else {
                // At it: the step taken on the osculating circle, without moving the
                // running moments (one quadrature step per point).
                let (lat, nl, t_mid) = foot.on_circle(&mo, v, foot.step);
                (lat, nl, foot.step, t_mid)
            };
            let res = lat * w;
            let jr: ZVec = mo.normal_jacobian(nl, delta, t_mid) * (-w);
            lower.add(&jr, res);
            st.cost += res * res;
            st.sum_sq_m2 += lat * lat;
            st.points += 1;
            residuals += 1;
            v += delta;
            feet[j] = sta[k] + v;
        }
        if cost + st.cost > limit {
            return Eval { cost: f64::INFINITY, residuals, stages };
        }
        lower.add_to(&mut st.h, &mut st.g);
        mo.advance(l);
        st.f = mo.end_jacobian();
        if let (Some((target, sigma)), true) = (setup.end_prior, k + 1 == k_n) {
            let end = xs[k_n];
            for r in 0..3 {
                let diff =
                    if r == 2 { trasse_core::angle::wrap_pi(end[r] - target[r]) } else { end[r] - target[r] };
                let res = diff / sigma[r];
                let jr: ZVec = st.f.row(r).transpose() / sigma[r];
                st.h += jr * jr.transpose();
                st.g += jr * res;
                st.cost += res * res;
            }
        }
        cost += st.cost;
        stages.push(st);
    }
    Eval { cost, residuals, stages }
}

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
fn step_limit(chain: &Chain, step: &Step, radius_m: f64) -> f64 {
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
