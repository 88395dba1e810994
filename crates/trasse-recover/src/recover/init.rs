//! The initial chain: pieces from the curvature segmentation, their curvatures set
//! from the observed heading, then fitted window by window along the drive.

use super::Observed;
use crate::chain::{Chain, Piece, State, XK};
use crate::fit::{fit, Points, Setup};
use crate::segment::Segment;
use trasse_core::ElementKind;

/// Chain from segments, curvatures adjusted so that each piece turns as much as the
/// observed heading does across it (keeps the initial chain on the data).
pub(super) fn initial_chain(segs: &[Segment], obs: &Observed, start: (f64, f64), bias: f64) -> Chain {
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
pub(super) fn sequential_init(chain: &mut Chain, pts: &Points, feet: &mut [f64], estimate_bias: bool) {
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
            log::debug!(target: crate::debug::DECISIONS,
                "init window {w0}..{hi} at {s0:.0} m: {} points, cost/point {:.3e}, {} it",
                b - a,
                o.eval.cost / (b - a) as f64,
                o.iterations
            );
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
