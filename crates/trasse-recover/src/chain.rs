//! The working model of the position fit: a G1 chain of pieces (line, arc, clothoid)
//! from a start state, G2 wherever a clothoid joins, evaluated against observed
//! points by orthogonal (foot-point) distances with analytic Jacobians.
//!
//! ## Parameters
//! The state at a piece boundary is `x = (E, N, θ, κ, b)`: pose, the curvature the
//! previous piece ended with, and a global curvature bias `b` (a dead-reckoned track
//! with a gyro bias turns by `b` per metre everywhere; `b = 0` unless estimated).
//! Each piece has controls `u = (L, κ̂)`: its length and at most one curvature.
//! - line: `u = (L)`, `κ(w) = b`, leaves `κ = 0`;
//! - arc: own curvature `u = (L, κ̂)` unless a clothoid precedes it, then it inherits
//!   the clothoid's end curvature (`u = (L)`): G2 into the arc;
//! - clothoid: starts at the incoming `κ` and ends at `κ̂` (`u = (L, κ̂)`), or at 0
//!   when a line follows (`u = (L)`): G2 at both ends.
//!
//! Points on piece `k` depend only on `(xₖ, uₖ)`, and `xₖ₊₁ = f(xₖ, uₖ)`: the least
//! squares problem has the structure of an optimal-control problem, which
//! [`crate::fit`] solves exactly in O(n) per Gauss–Newton step.
//!
//! ## Jacobians
//! With `θ(w) = θ₀ − (k₀ + b)·w − c·w²/2` along a piece and the unit tangent
//! `t(w) = (sin θ, cos θ)`, the moments `Δ = ∫₀ᵛ t`, `M₁ = ∫₀ᵛ w·t`, `M₂ = ∫₀ᵛ w²·t`
//! give `∂P(v)/∂θ₀ = ⊥Δ`, `∂P/∂k₀ = ∂P/∂b = −⊥M₁`, `∂P/∂c = −½·⊥M₂` with
//! `⊥(a_E, a_N) = (a_N, −a_E)`. They are accumulated point to point along each piece
//! by Gauss–Legendre quadrature, so a point costs a few sines, not an integral from
//! the piece start. At the foot point the distance is stationary along the curve, so
//! its derivative is the normal component of `∂P/∂p` (envelope theorem).

use nalgebra::{SMatrix, SVector};
use trasse_core::ElementKind;

/// State dimension: E, N, θ, κ, b.
pub const NX: usize = 5;
/// Control dimension (L, κ̂); pieces with one control leave the second inactive.
pub const NU: usize = 2;
/// Stage variable dimension.
pub const NZ: usize = NX + NU;
/// Index of the curvature in the state.
pub const XK: usize = 3;
/// Index of the bias in the state.
pub const XB: usize = 4;

/// State vector.
pub type State = SVector<f64, NX>;
/// Stage Jacobian row / gradient.
pub type ZVec = SVector<f64, NZ>;

/// One piece of the working chain. `kappa` always holds the piece's actual arc
/// curvature or clothoid end curvature (inherited values are written back), so any
/// sub-chain can be cut out and refitted on its own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// Kind.
    pub kind: ElementKind,
    /// Length, m.
    pub length_m: f64,
    /// Arc curvature or clothoid end curvature, 1/m (0 for lines).
    pub kappa: f64,
}

/// A chain: start state and pieces.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// State at the start (station 0 of the chain).
    pub start: State,
    /// The pieces in order.
    pub pieces: Vec<Piece>,
    /// Kind of the piece before the first, when the chain is a window of a longer one:
    /// an arc after a clothoid inherits its curvature there too.
    pub kind_before: Option<ElementKind>,
    /// Kind of the piece after the last, when the chain is a window of a longer one:
    /// a clothoid before a line ends at zero curvature there too.
    pub kind_after: Option<ElementKind>,
}

/// Curvature law of one piece, `κ(w) = k0 + c·w + b`, and its dependence on the
/// stage variables `z = (x, u)`.
#[derive(Debug, Clone, Copy)]
pub struct Law {
    /// Curvature at the start without bias, 1/m.
    pub k0: f64,
    /// Rate of change, 1/m².
    pub c: f64,
    /// Bias, 1/m.
    pub b: f64,
    /// ∂k0/∂z.
    pub dk0: ZVec,
    /// ∂c/∂z.
    pub dc: ZVec,
    /// Curvature handed to the next piece.
    pub k_out: f64,
    /// ∂k_out/∂z.
    pub dk_out: ZVec,
    /// Whether the second control (κ̂) is a free parameter.
    pub has_kappa: bool,
}

impl Chain {
    /// A whole chain from its start state and pieces.
    pub fn new(start: State, pieces: Vec<Piece>) -> Self {
        Chain { start, pieces, kind_before: None, kind_after: None }
    }

    /// Pieces `lo..hi` as a chain of their own from state `start`, the same G2 laws at
    /// its ends as inside this chain: refitted on its own, a window must not move
    /// what the whole chain holds fixed (an inherited curvature, a zero one).
    pub fn window(&self, lo: usize, hi: usize, start: State) -> Chain {
        Chain {
            start,
            pieces: self.pieces[lo..hi].to_vec(),
            kind_before: if lo == 0 { self.kind_before } else { Some(self.pieces[lo - 1].kind) },
            kind_after: if hi >= self.pieces.len() { self.kind_after } else { Some(self.pieces[hi].kind) },
        }
    }

    /// Kind of the piece before piece `k`, in this chain or before its start.
    fn kind_ahead_of(&self, k: usize) -> Option<ElementKind> {
        if k == 0 {
            self.kind_before
        } else {
            Some(self.pieces[k - 1].kind)
        }
    }

    /// Whether a line follows piece `k`, in this chain or after its end.
    fn line_follows(&self, k: usize) -> bool {
        self.pieces.get(k + 1).map(|n| n.kind).or(self.kind_after) == Some(ElementKind::Line)
    }

    /// Free controls of piece `k`: its length, and its curvature unless G2 fixes it
    /// (an arc after a clothoid, a clothoid before a line). The same as the piece's
    /// [`Law::has_kappa`], without a state.
    pub fn controls(&self, k: usize) -> usize {
        let own_kappa = match self.pieces[k].kind {
            ElementKind::Line => false,
            ElementKind::Arc => !self.inherits(k),
            ElementKind::Clothoid => !self.line_follows(k),
        };
        1 + usize::from(own_kappa)
    }

    /// Whether piece `k` inherits its curvature from a preceding clothoid (arcs).
    pub fn inherits(&self, k: usize) -> bool {
        self.pieces[k].kind == ElementKind::Arc && self.kind_ahead_of(k) == Some(ElementKind::Clothoid)
    }

    /// Whether the start curvature `κ` of the chain is a free parameter.
    pub fn start_kappa_free(&self) -> bool {
        self.pieces.first().is_some_and(|p| p.kind == ElementKind::Clothoid)
    }

    /// The curvature law of piece `k` entered with state `x`.
    pub fn law(&self, k: usize, x: &State) -> Law {
        let p = &self.pieces[k];
        let z = ZVec::zeros();
        let e = |i: usize| {
            let mut v = ZVec::zeros();
            v[i] = 1.0;
            v
        };
        let b = x[XB];
        match p.kind {
            ElementKind::Line => {
                Law { k0: 0.0, c: 0.0, b, dk0: z, dc: z, k_out: 0.0, dk_out: z, has_kappa: false }
            }
            ElementKind::Arc if self.inherits(k) => {
                Law { k0: x[XK], c: 0.0, b, dk0: e(XK), dc: z, k_out: x[XK], dk_out: e(XK), has_kappa: false }
            }
            ElementKind::Arc => Law {
                k0: p.kappa,
                c: 0.0,
                b,
                dk0: e(NX + 1),
                dc: z,
                k_out: p.kappa,
                dk_out: e(NX + 1),
                has_kappa: true,
            },
            ElementKind::Clothoid => {
                let next_line = self.line_follows(k);
                let k1 = if next_line { 0.0 } else { p.kappa };
                let l = p.length_m;
                let c = (k1 - x[XK]) / l;
                // c = (k1 − κ)/L: ∂c/∂κ = −1/L, ∂c/∂k1 = 1/L, ∂c/∂L = −c/L.
                let mut dc = ZVec::zeros();
                dc[XK] = -1.0 / l;
                dc[NX] = -c / l;
                if !next_line {
                    dc[NX + 1] = 1.0 / l;
                }
                Law {
                    k0: x[XK],
                    c,
                    b,
                    dk0: e(XK),
                    dc,
                    k_out: k1,
                    dk_out: if next_line { z } else { e(NX + 1) },
                    has_kappa: !next_line,
                }
            }
        }
    }

    /// Start stations of the pieces (chain station 0 at the start).
    pub fn stations(&self) -> Vec<f64> {
        let mut s = 0.0;
        self.pieces
            .iter()
            .map(|p| {
                let v = s;
                s += p.length_m;
                v
            })
            .collect()
    }

    /// Total length, m.
    pub fn length_m(&self) -> f64 {
        self.pieces.iter().map(|p| p.length_m).sum()
    }

    /// States at every piece start plus the end state (`pieces.len() + 1` entries),
    /// writing inherited curvatures back into the pieces.
    pub fn propagate(&mut self) -> Vec<State> {
        let mut xs = Vec::with_capacity(self.pieces.len() + 1);
        let mut x = self.start;
        for k in 0..self.pieces.len() {
            xs.push(x);
            x = self.end_state(k, &x);
        }
        xs.push(x);
        xs
    }

    /// The state at the end of piece `k` entered with state `x`, writing an inherited
    /// curvature back into the piece.
    pub fn end_state(&mut self, k: usize, x: &State) -> State {
        let law = self.law(k, x);
        let p = &mut self.pieces[k];
        if p.kind != ElementKind::Line {
            p.kappa = law.k_out;
        }
        let mut m = Moments::new(x[2], law);
        m.advance(p.length_m);
        State::new(x[0] + m.d[0], x[1] + m.d[1], m.theta(p.length_m), law.k_out, law.b)
    }
}

/// Gauss–Legendre nodes and weights on [−1, 1], 5 points.
const GL5_X: [f64; 5] =
    [-0.906_179_845_938_664, -0.538_469_310_105_683, 0.0, 0.538_469_310_105_683, 0.906_179_845_938_664];
const GL5_W: [f64; 5] = [
    0.236_926_885_056_189,
    0.478_628_670_499_366,
    0.568_888_888_888_889,
    0.478_628_670_499_366,
    0.236_926_885_056_189,
];
/// Most Gauss–Legendre panels of one step: exact to rounding for steps turning up to
/// ~50 rad (eight full turns; a road element turns less than one). Only a trial state no
/// road has turns more — a clothoid wound up to κ ~ 100 1/m by a wild step, evaluated
/// hundreds of metres along — and integrating that exactly cost one panel per 0.2 rad:
/// minutes per fit on a crawling drive, for a step that is rejected anyway.
const MAX_PANELS: usize = 256;
/// Longest step integrated by Simpson's rule, m (the point spacing of a survey).
const SIMPSON_MAX_M: f64 = 12.0;
/// 3-point rule for short steps.
const GL3_X: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
const GL3_W: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];

/// Running moments `Δ, M₁, M₂` of the unit tangent from the piece start to `w`.
#[derive(Debug, Clone, Copy)]
pub struct Moments {
    theta0: f64,
    law: Law,
    /// Current local station, m.
    pub w: f64,
    /// `∫ t`.
    pub d: [f64; 2],
    /// `∫ w·t`.
    pub m1: [f64; 2],
    /// `∫ w²·t`.
    pub m2: [f64; 2],
    /// `(sin θ, cos θ)` at `w`, carried along by small rotations.
    sc: (f64, f64),
    /// Advances since `sc` was last computed exactly.
    since_exact: u32,
}

/// `(sin δ, cos δ)` for a small angle by Taylor series (|δ| ≤ 0.05: error < 1e-16).
#[inline]
pub(crate) fn small_sin_cos(d: f64) -> (f64, f64) {
    let d2 = d * d;
    let s = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
    let c = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
    (s, c)
}

impl Moments {
    /// Moments at the start of a piece with start azimuth `theta0`.
    pub fn new(theta0: f64, law: Law) -> Self {
        Moments {
            theta0,
            law,
            w: 0.0,
            d: [0.0; 2],
            m1: [0.0; 2],
            m2: [0.0; 2],
            sc: theta0.sin_cos(),
            since_exact: 0,
        }
    }

    /// `(sin θ, cos θ)` at the current station.
    pub fn sin_cos(&self) -> (f64, f64) {
        self.sc
    }

    /// Azimuth at local station `w`.
    pub fn theta(&self, w: f64) -> f64 {
        self.theta0 - (self.law.k0 + self.law.b) * w - 0.5 * self.law.c * w * w
    }

    /// Curvature at local station `w`, bias included.
    pub fn kappa(&self, w: f64) -> f64 {
        self.law.k0 + self.law.c * w + self.law.b
    }

    /// Moves the running integrals to local station `to` (either direction).
    pub fn advance(&mut self, to: f64) {
        let (a, b) = (self.w, to);
        if a == b {
            return;
        }
        let turn = self.kappa(a).abs().max(self.kappa(b).abs()) * (b - a).abs();
        if turn < 0.02 && self.since_exact < 256 {
            // Short step: the tangent at the nodes by small rotations of the one at
            // `a` (Taylor sin/cos of angles < 0.02 rad), not by sin/cos evaluations,
            // with `θ(a + u) − θ(a) = −u·(κ(a) + c·u/2)`.
            let (sa, ca) = self.sc;
            let h = b - a;
            let (ka, c) = (self.kappa(a), self.law.c);
            let rotated = |u: f64| {
                let (sd, cd) = small_sin_cos(-u * (ka + 0.5 * c * u));
                (sa * cd + ca * sd, ca * cd - sa * sd)
            };
            let (sb, cb) = rotated(h);
            if h.abs() <= SIMPSON_MAX_M {
                // Simpson's rule reuses the tangents at both ends (error h⁵·f⁽⁴⁾/2880:
                // below 1e-9 m per step here).
                let (sm, cm) = rotated(0.5 * h);
                self.add_sc(a, h / 6.0, sa, ca);
                self.add_sc(a + 0.5 * h, 4.0 * h / 6.0, sm, cm);
                self.add_sc(b, h / 6.0, sb, cb);
            } else if h.abs() < 50.0 {
                let mid = 0.5 * (a + b);
                for (x, wt) in GL3_X.iter().zip(GL3_W) {
                    let (s, c) = rotated(0.5 * h * (1.0 + x));
                    self.add_sc(mid + 0.5 * h * x, 0.5 * h * wt, s, c);
                }
            } else {
                return self.advance_exact(to, turn);
            }
            self.sc = (sb, cb);
            self.since_exact += 1;
            self.w = to;
            return;
        }
        self.advance_exact(to, turn);
    }

    /// Gauss–Legendre panels with exact sines and cosines (long or strongly turning
    /// steps), at most [`MAX_PANELS`].
    fn advance_exact(&mut self, to: f64, turn: f64) {
        let (a, b) = (self.w, to);
        let panels = (1 + (turn / 0.2) as usize + ((b - a).abs() / 200.0) as usize).min(MAX_PANELS);
        let h = (b - a) / panels as f64;
        for p in 0..panels {
            let mid = a + (p as f64 + 0.5) * h;
            for (x, wt) in GL5_X.iter().zip(GL5_W) {
                self.add_node(mid + 0.5 * h * x, 0.5 * h * wt);
            }
        }
        self.w = to;
        self.sc = self.theta(to).sin_cos();
        self.since_exact = 0;
    }

    fn add_node(&mut self, w: f64, weight: f64) {
        let (s, c) = self.theta(w).sin_cos();
        self.add_sc(w, weight, s, c);
    }

    #[inline]
    fn add_sc(&mut self, w: f64, weight: f64, s: f64, c: f64) {
        let (a, b) = (weight * s, weight * c);
        self.d[0] += a;
        self.d[1] += b;
        self.m1[0] += w * a;
        self.m1[1] += w * b;
        self.m2[0] += w * w * a;
        self.m2[1] += w * w * b;
    }

    /// `n·∂P(w + δ)/∂z` (NZ) for a unit vector `n`: the position Jacobian projected on
    /// `n` at a station `δ` beyond the current one, the moments carried there by the
    /// midpoint rule with the tangent `t_mid = (sin θ, cos θ)` at `w + δ/2` (error
    /// O(δ³); the foot-point update moves a point by millimetres once converged).
    /// With `⊥(a_E, a_N) = (a_N, −a_E)`: `n·∂P/∂θ₀ = n·⊥Δ`, `n·∂P/∂k₀ = −n·⊥M₁`,
    /// `n·∂P/∂c = −½·n·⊥M₂`, as in [`Moments::position_jacobian`].
    #[inline]
    pub fn normal_jacobian(&self, n: [f64; 2], delta: f64, t_mid: (f64, f64)) -> ZVec {
        let wm = self.w + 0.5 * delta;
        let (ts, tc) = (delta * t_mid.0, delta * t_mid.1);
        let perp = |v: [f64; 2]| n[0] * v[1] - n[1] * v[0];
        let p_theta = perp([self.d[0] + ts, self.d[1] + tc]);
        let p_k0 = -perp([self.m1[0] + wm * ts, self.m1[1] + wm * tc]);
        let p_c = -0.5 * perp([self.m2[0] + wm * wm * ts, self.m2[1] + wm * wm * tc]);
        let mut j = self.law.dk0 * p_k0 + self.law.dc * p_c;
        j[0] += n[0];
        j[1] += n[1];
        j[2] += p_theta;
        j[XB] += p_k0;
        j
    }

    /// `∂P(w)/∂z` (2 × NZ) at the current station, for the piece's law; the length
    /// column excludes the explicit end-point motion (add `t(L)` for the end pose).
    pub fn position_jacobian(&self) -> SMatrix<f64, 2, NZ> {
        let perp = |v: [f64; 2]| [v[1], -v[0]];
        let dtheta = perp(self.d);
        let dk0 = perp(self.m1).map(|v| -v);
        let dc = perp(self.m2).map(|v| -0.5 * v);
        let mut j = SMatrix::<f64, 2, NZ>::zeros();
        j[(0, 0)] = 1.0;
        j[(1, 1)] = 1.0;
        for r in 0..2 {
            j[(r, 2)] = dtheta[r];
            j[(r, XB)] = dk0[r];
            for col in 0..NZ {
                j[(r, col)] += dk0[r] * self.law.dk0[col] + dc[r] * self.law.dc[col];
            }
        }
        j
    }

    /// Jacobian of the end state `f(x, u)` (NX × NZ) when at `w = L`.
    pub fn end_jacobian(&self) -> SMatrix<f64, NX, NZ> {
        let l = self.w;
        let pj = self.position_jacobian();
        let mut f = SMatrix::<f64, NX, NZ>::zeros();
        for r in 0..2 {
            for col in 0..NZ {
                f[(r, col)] = pj[(r, col)];
            }
        }
        let (s, c) = self.theta(l).sin_cos();
        f[(0, NX)] += s;
        f[(1, NX)] += c;
        // θ(L) = θ₀ − (k0 + b)L − cL²/2.
        f[(2, 2)] = 1.0;
        f[(2, XB)] = -l;
        f[(2, NX)] = -(self.law.k0 + self.law.b + self.law.c * l);
        for col in 0..NZ {
            f[(2, col)] += -l * self.law.dk0[col] - 0.5 * l * l * self.law.dc[col];
            f[(XK, col)] = self.law.dk_out[col];
        }
        f[(XB, XB)] = 1.0;
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::{Element, Pose};

    fn chain() -> Chain {
        let k = 1.0 / 400.0;
        Chain::new(
            State::new(10.0, 20.0, 0.4, 0.0, 0.0),
            vec![
                Piece { kind: ElementKind::Line, length_m: 120.0, kappa: 0.0 },
                Piece { kind: ElementKind::Clothoid, length_m: 80.0, kappa: k },
                Piece { kind: ElementKind::Arc, length_m: 150.0, kappa: k },
                Piece { kind: ElementKind::Clothoid, length_m: 60.0, kappa: -0.5 * k },
                Piece { kind: ElementKind::Arc, length_m: 90.0, kappa: -0.5 * k },
            ],
        )
    }

    /// A window keeps the laws its ends have inside the chain: an arc after a clothoid
    /// inherits its curvature, a clothoid before a line ends at zero, whatever the
    /// window's own pieces say, so pieces refitted in a window mean the same in the
    /// chain they go back into.
    #[test]
    fn a_window_keeps_the_g2_laws_of_its_ends() {
        let k = 1.0 / 300.0;
        let mut whole = Chain::new(
            State::new(0.0, 0.0, 0.2, 0.0, 0.0),
            vec![
                Piece { kind: ElementKind::Line, length_m: 100.0, kappa: 0.0 },
                Piece { kind: ElementKind::Clothoid, length_m: 60.0, kappa: k },
                Piece { kind: ElementKind::Arc, length_m: 80.0, kappa: k },
                Piece { kind: ElementKind::Clothoid, length_m: 60.0, kappa: 0.0 },
                Piece { kind: ElementKind::Line, length_m: 100.0, kappa: 0.0 },
            ],
        );
        let xs = whole.propagate();
        let mut w = whole.window(2, 4, xs[2]);
        // What a window fit could do to controls the chain does not have.
        w.pieces[0].kappa = 2.0 * k;
        w.pieces[1].kappa = 0.5 * k;
        assert!(!w.law(0, &xs[2]).has_kappa && !w.law(1, &xs[3]).has_kappa);
        let end = w.propagate()[2];
        assert!((end - xs[4]).norm() < 1e-12, "{end:?} vs {:?}", xs[4]);
        assert_eq!(w.pieces[0].kappa, k, "the inherited curvature is written back");
    }

    #[test]
    fn propagation_matches_core_elements() {
        let mut c = chain();
        let xs = c.propagate();
        let mut pose = Pose::new(10.0, 20.0, 0.4);
        let mut k_in = 0.0;
        for (i, p) in c.pieces.iter().enumerate() {
            let e = match p.kind {
                ElementKind::Line => Element::line(pose, p.length_m),
                ElementKind::Arc => Element::arc(pose, p.length_m, p.kappa),
                ElementKind::Clothoid => Element::clothoid(pose, p.length_m, k_in, p.kappa),
            }
            .unwrap();
            k_in = e.curvature_end_per_m;
            pose = e.end();
            let x = xs[i + 1];
            assert!((x[0] - pose.easting_m).abs() < 1e-9 && (x[1] - pose.northing_m).abs() < 1e-9);
            assert!(trasse_core::angle::wrap_pi(x[2] - pose.heading_rad).abs() < 1e-12);
        }
    }

    #[test]
    fn jacobians_match_finite_differences() {
        // Perturb each stage variable of piece 3 (a clothoid) and of piece 2 (an
        // inheriting arc): position at w and end state.
        let mut base = chain();
        base.start[XB] = 2e-5;
        let xs = base.propagate();
        for k in [1usize, 2, 3, 4] {
            let law = base.law(k, &xs[k]);
            let l = base.pieces[k].length_m;
            let mut m = Moments::new(xs[k][2], law);
            m.advance(0.6 * l);
            let pj = m.position_jacobian();
            m.advance(l);
            let fj = m.end_jacobian();
            for col in 0..NZ {
                let h = if col == 2 {
                    1e-7
                } else if col == XK || col == XB || col == NX + 1 {
                    1e-8
                } else {
                    1e-4
                };
                let eval = |sign: f64| {
                    let mut c = base.clone();
                    let mut x = xs[k];
                    if col < NX {
                        x[col] += sign * h;
                    } else if col == NX {
                        c.pieces[k].length_m += sign * h;
                    } else {
                        c.pieces[k].kappa += sign * h;
                    }
                    let law = c.law(k, &x);
                    let l = c.pieces[k].length_m;
                    let mut m = Moments::new(x[2], law);
                    m.advance(0.6 * l);
                    let p = (x[0] + m.d[0], x[1] + m.d[1]);
                    m.advance(l);
                    (p, [x[0] + m.d[0], x[1] + m.d[1], m.theta(l), law.k_out, law.b])
                };
                if col == NX + 1 && !law.has_kappa {
                    continue;
                }
                let (pp, ep) = eval(1.0);
                let (pm, em) = eval(-1.0);
                // Points at a fixed fraction of L move with L too: compare at fixed w only for
                // the non-length columns.
                if col != NX {
                    let fd = [(pp.0 - pm.0) / (2.0 * h), (pp.1 - pm.1) / (2.0 * h)];
                    for r in 0..2 {
                        let tol = 1e-5 * (1.0 + fd[r].abs());
                        assert!(
                            (pj[(r, col)] - fd[r]).abs() < tol,
                            "piece {k} col {col}: {} vs {}",
                            pj[(r, col)],
                            fd[r]
                        );
                    }
                }
                for r in 0..NX {
                    let fd = (ep[r] - em[r]) / (2.0 * h);
                    let tol = 1e-5 * (1.0 + fd.abs());
                    assert!(
                        (fj[(r, col)] - fd).abs() < tol,
                        "end piece {k} row {r} col {col}: {} vs {fd}",
                        fj[(r, col)]
                    );
                }
            }
        }
    }
}
