//! Evaluation of a chain against the points: residuals, foot points and the
//! quadratic of every stage (piece) for the step.

use super::MIN_LENGTH_M;
use crate::chain::{Chain, Moments, ZVec, NX, NZ};
use nalgebra::SMatrix;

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
pub(super) fn evaluate_within(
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
