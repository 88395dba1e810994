//! Model selection on the positions: after a global fit, local edits of the chain —
//! remove a piece (a clothoid that collapsed becomes a curvature jump), arc ↔ line,
//! merge two neighbours of one kind, insert a clothoid at a curvature jump, open a
//! tangent inside a clothoid through an inflection — each judged by the change of
//! the Bayesian information criterion
//! `ΔBIC = ΔRSS/σ²_eff + Δp·ln n_eff` on a window of neighbouring pieces refitted
//! with a free start (so nothing upstream has to move). `σ²_eff` is the a-posteriori
//! variance factor inflated for residual autocorrelation (AR(1): `(1+ρ)/(1−ρ)`), so
//! the smooth, correlated errors of a dead-reckoned track are not taken for geometry.

use crate::chain::{Chain, Piece};
use crate::fit::{fit, Points, Setup};
use trasse_core::ElementKind;

/// Noise model the decisions use.
#[derive(Debug, Clone, Copy)]
pub struct Noise {
    /// Variance factor of the weighted residuals, autocorrelation included.
    pub var_eff: f64,
    /// `ln` of the effective number of residuals.
    pub ln_n: f64,
    /// The variance inflation factor applied.
    pub inflation: f64,
    /// Arcs flatter than this curvature (1/m) become tangents: radii beyond any
    /// design (the real designs at hand stop at 30 km). On a dead-reckoned track the
    /// long-wavelength heading errors bend tangents into such radii, and BIC alone
    /// would keep them.
    pub line_below_kappa: f64,
}

/// Per-piece evidence for proposing edits (from the last global fit).
#[derive(Debug, Clone, Copy, Default)]
pub struct Evidence {
    /// σ of the piece length, m.
    pub sigma_length_m: f64,
    /// σ of the piece curvature, 1/m.
    pub sigma_kappa: f64,
    /// Mean observed curvature over the piece (bias removed), 1/m.
    pub observed_kappa: f64,
    /// RMS of the weighted residuals near the piece's end junction / overall RMS.
    pub junction_excess: f64,
}

/// Number of free parameters of a chain (lengths plus free curvatures).
pub fn parameter_count(chain: &Chain) -> usize {
    (0..chain.pieces.len()).map(|k| chain.controls(k)).sum()
}

/// Free parameters of a whole-chain fit: the pieces' controls
/// ([`parameter_count`]), the start pose (E, N, θ), and the curvature bias and
/// start curvature where `setup` frees them.
pub fn free_parameters(chain: &Chain, setup: &Setup) -> usize {
    parameter_count(chain) + 3 + usize::from(setup.free_bias) + usize::from(setup.free_start_kappa)
}

/// Prior weight (in units of `ln n`) in favour of merging two neighbours that no
/// designer would have drawn apart: arcs of one direction whose radii differ by less
/// than 5 %, or clothoids whose curvature rates differ by less than 20 % (compound
/// curves and egg-shaped transitions in the guidelines differ far more). Correlated
/// errors of dead-reckoned tracks otherwise buy such splits even under BIC.
const IMPLAUSIBLE_SPLIT_PRIOR: f64 = 2.0;

/// Whether two neighbours look like one element cut in two.
fn implausible_split(a: &Piece, b: &Piece, k_in_a: f64) -> bool {
    match (a.kind, b.kind) {
        (ElementKind::Arc, ElementKind::Arc) => {
            a.kappa * b.kappa > 0.0 && (a.kappa - b.kappa).abs() < 0.05 * a.kappa.abs().max(b.kappa.abs())
        }
        (ElementKind::Clothoid, ElementKind::Clothoid) => {
            let ca = (a.kappa - k_in_a) / a.length_m;
            let cb = (b.kappa - a.kappa) / b.length_m;
            (ca - cb).abs() < 0.2 * ca.abs().max(cb.abs())
        }
        _ => false,
    }
}

/// A candidate edit: (first piece replaced, count replaced, new pieces).
type Candidate = (usize, usize, Vec<Piece>);

/// The candidate edits at piece `i`: (first piece replaced, count replaced, new pieces).
fn candidates(
    chain: &Chain,
    i: usize,
    ev: &[Evidence],
    min_element_m: f64,
) -> Vec<(usize, usize, Vec<Piece>)> {
    let p = chain.pieces[i];
    let k = chain.pieces.len();
    let mut out = vec![];
    let prev = (i > 0).then(|| chain.pieces[i - 1]);
    let next = chain.pieces.get(i + 1).copied();
    // Remove: give the length to the neighbours.
    let insignificant = ev[i].sigma_length_m > 0.25 * p.length_m || p.length_m < min_element_m;
    // Short clothoids may be the smoother's ramp at a curvature jump.
    let short_clothoid =
        p.kind == ElementKind::Clothoid && p.length_m < 3.0 * min_element_m + 3.0 * ev[i].sigma_length_m;
    if k > 1 && (insignificant || short_clothoid) {
        match (prev, next) {
            (Some(a), Some(b)) => {
                let (mut a, mut b) = (a, b);
                a.length_m += 0.5 * p.length_m;
                b.length_m += 0.5 * p.length_m;
                if a.kind == ElementKind::Line && b.kind == ElementKind::Line {
                    a.length_m += b.length_m;
                    out.push((i - 1, 3, vec![a]));
                } else {
                    out.push((i - 1, 3, vec![a, b]));
                }
            }
            (Some(mut a), None) => {
                a.length_m += p.length_m;
                out.push((i - 1, 2, vec![a]));
            }
            (None, Some(mut b)) => {
                b.length_m += p.length_m;
                out.push((i, 2, vec![b]));
            }
            (None, None) => {}
        }
    }
    // Arc → line when its curvature is not clearly non-zero.
    let sagitta_m = p.length_m * p.length_m * p.kappa.abs() / 8.0;
    if p.kind == ElementKind::Arc && (p.kappa.abs() < 30.0 * ev[i].sigma_kappa.max(1e-9) || sagitta_m < 1.0) {
        out.push((i, 1, vec![Piece { kind: ElementKind::Line, length_m: p.length_m, kappa: 0.0 }]));
    }
    // Clothoid → arc when its curvature hardly changes.
    if p.kind == ElementKind::Clothoid {
        let k_in = match prev {
            Some(a) if a.kind != ElementKind::Line => a.kappa,
            Some(_) => 0.0,
            None => chain.start[crate::chain::XK],
        };
        let k_out = if next.is_some_and(|n| n.kind == ElementKind::Line) { 0.0 } else { p.kappa };
        if k_in * k_out > 0.0 && (k_in - k_out).abs() < 0.2 * k_in.abs().max(k_out.abs()) {
            out.push((
                i,
                1,
                vec![Piece { kind: ElementKind::Arc, length_m: p.length_m, kappa: 0.5 * (k_in + k_out) }],
            ));
        }
        // Through an inflection: a short tangent between two transitions (a reverse
        // curve with an intermediate tangent), which the smoothed curvature diagram
        // shows as one ramp through zero.
        if k_in * k_out < 0.0 && p.length_m >= 3.0 * min_element_m {
            let zero_at = p.length_m * k_in / (k_in - k_out);
            let line_m = p.length_m / 3.0;
            let (before, after) = (zero_at - 0.5 * line_m, p.length_m - zero_at - 0.5 * line_m);
            if before > 0.25 * min_element_m && after > 0.25 * min_element_m {
                out.push((
                    i,
                    1,
                    vec![
                        Piece { kind: ElementKind::Clothoid, length_m: before, kappa: 0.0 },
                        Piece { kind: ElementKind::Line, length_m: line_m, kappa: 0.0 },
                        Piece { kind: ElementKind::Clothoid, length_m: after, kappa: k_out },
                    ],
                ));
            }
        }
    }
    // The drive starts or ends inside a transition: an arc at either end of the chain
    // whose other side is a tangent is then a clothoid cut short (same parameters:
    // its length and the curvature at the chain's end; twice the arc's, for the same
    // turn).
    let tangent_inward = |n: Option<Piece>| n.is_some_and(|n| n.kind == ElementKind::Line);
    let at_end = (i + 1 == k && tangent_inward(prev)) || (i == 0 && tangent_inward(next));
    if p.kind == ElementKind::Arc && at_end {
        let kappa = if i == 0 { 0.0 } else { 2.0 * p.kappa };
        out.push((i, 1, vec![Piece { kind: ElementKind::Clothoid, length_m: p.length_m, kappa }]));
    }
    // Line → arc when the observed curvature says so (large radii against tangents).
    if p.kind == ElementKind::Line && ev[i].observed_kappa.abs() > 1e-6 {
        out.push((
            i,
            1,
            vec![Piece { kind: ElementKind::Arc, length_m: p.length_m, kappa: ev[i].observed_kappa }],
        ));
    }
    if let Some(b) = next {
        // Merge two neighbours of one kind.
        if p.kind == b.kind {
            let l = p.length_m + b.length_m;
            let kappa = match p.kind {
                ElementKind::Arc => (p.kappa * p.length_m + b.kappa * b.length_m) / l,
                ElementKind::Clothoid => b.kappa,
                ElementKind::Line => 0.0,
            };
            out.push((i, 2, vec![Piece { kind: p.kind, length_m: l, kappa }]));
        }
        // Insert a clothoid at a curvature jump.
        let jump = p.kind != ElementKind::Clothoid
            && b.kind != ElementKind::Clothoid
            && !(p.kind == ElementKind::Line && b.kind == ElementKind::Line);
        if jump && ev[i].junction_excess > 1.3 {
            let l = 20f64.min(0.3 * p.length_m).min(0.3 * b.length_m);
            if l > 1.0 {
                let (mut a, mut c) = (p, b);
                a.length_m -= 0.5 * l;
                c.length_m -= 0.5 * l;
                let k_end = if c.kind == ElementKind::Line { 0.0 } else { c.kappa };
                out.push((
                    i,
                    2,
                    vec![a, Piece { kind: ElementKind::Clothoid, length_m: l, kappa: k_end }, c],
                ));
            }
        }
    }
    out
}

/// Result of refitting a window.
struct WindowFit {
    cost: f64,
    params: usize,
    chain: Chain,
}

/// Fits pieces `[lo, hi)` of `chain` (with `replace` applied) on the points whose
/// feet lie on them.
#[allow(clippy::too_many_arguments)]
fn fit_window(
    chain: &Chain,
    xs: &[crate::chain::State],
    sta: &[f64],
    lo: usize,
    hi: usize,
    replacement: Option<(usize, usize, &[Piece])>,
    pts: &Points,
    feet: &[f64],
    global: &Setup,
) -> Option<WindowFit> {
    let total = chain.length_m();
    let (s0, s1) = (sta[lo], if hi < chain.pieces.len() { sta[hi] } else { total + 1e9 });
    let s_lo = if lo == 0 { -1e9 } else { s0 };
    let a = feet.partition_point(|&f| f < s_lo);
    let b = feet.partition_point(|&f| f < s1);
    let (a, b) = if hi == chain.pieces.len() { (a, feet.len()) } else { (a, b) };
    if b <= a + 3 {
        return None;
    }
    let idx: Vec<usize> = (a..b).collect();
    let mut wfeet: Vec<f64> = feet[a..b].iter().map(|f| f - s0).collect();
    let mut w = chain.window(lo, hi, xs[lo]);
    if let Some((first, count, new)) = replacement {
        w.pieces.splice(first - lo..first - lo + count, new.iter().copied());
    }
    if w.pieces.iter().any(|p| p.length_m <= 0.0) {
        return None;
    }
    let setup = Setup {
        anchor_first: lo == 0 && global.anchor_first,
        anchor_last: hi == chain.pieces.len() && global.anchor_last,
        start_prior: (lo > 0).then(|| (xs[lo][0], xs[lo][1], 1.0)),
        end_prior: None,
        free_bias: false,
        free_start_kappa: w.start_kappa_free(),
        fixed_start: false,
    };
    let out = fit(&mut w, pts, &idx, &mut wfeet, &setup, 12);
    Some(WindowFit { cost: out.eval.cost, params: parameter_count(&w), chain: w })
}

/// An accepted local edit: pieces `first..first + count` become `pieces`.
#[derive(Debug, Clone)]
pub struct Edit {
    /// First piece replaced.
    pub first: usize,
    /// Number of pieces replaced.
    pub count: usize,
    /// The new pieces (refitted values).
    pub pieces: Vec<Piece>,
    /// Local ΔBIC, priors included (< 0).
    pub dbic: f64,
    /// Part of the gain due to priors rather than the data (≥ 0).
    pub bonus: f64,
}

/// Applies non-overlapping edits (in any order) to a chain.
pub fn apply_edits(chain: &mut Chain, edits: &[Edit]) {
    let mut sorted: Vec<&Edit> = edits.iter().collect();
    sorted.sort_by_key(|e| std::cmp::Reverse(e.first));
    for e in sorted {
        chain.pieces.splice(e.first..e.first + e.count, e.pieces.iter().copied());
    }
}

/// One pass of proposals over the chain: the best edit per place whose local ΔBIC is
/// negative, non-overlapping, in chain order, at the pieces marked `dirty` (those
/// whose neighbourhood changed since the last pass; all on the first). `feet` are the global fit's foot
/// stations in drive order (nearly monotone).
#[allow(clippy::too_many_arguments)]
pub fn propose_edits(
    chain: &Chain,
    pts: &Points,
    feet: &[f64],
    global: &Setup,
    evidence: &[Evidence],
    noise: Noise,
    min_element_m: f64,
    dirty: &[bool],
) -> Vec<Edit> {
    let mut sorted_feet = feet.to_vec();
    // Nearly sorted already; make the window search safe.
    for j in 1..sorted_feet.len() {
        if sorted_feet[j] < sorted_feet[j - 1] {
            sorted_feet[j] = sorted_feet[j - 1];
        }
    }
    let mut i = 0;
    let base = chain.clone();
    let mut edits: Vec<Edit> = vec![];
    let xs = base.clone().propagate();
    let sta = base.stations();
    let mut originals: std::collections::HashMap<(usize, usize), Option<WindowFit>> = Default::default();
    while i < base.pieces.len() {
        if !dirty.get(i).copied().unwrap_or(true) {
            i += 1;
            continue;
        }
        let cands = candidates(&base, i, evidence, min_element_m);
        let mut best: Option<(f64, Candidate)> = None;
        let mut best_bonus = 0.0;
        let mut next_i = i + 1;
        for c in cands {
            let (first, count, ref new) = c;
            // Two untouched pieces on either side: the window's free ends (start pose,
            // last length) never belong to the edit.
            let lo = first.saturating_sub(2);
            let hi = (first + count + 2).min(base.pieces.len());
            let orig = originals
                .entry((lo, hi))
                .or_insert_with(|| fit_window(&base, &xs, &sta, lo, hi, None, pts, &sorted_feet, global));
            let Some(orig) = orig.as_ref() else { continue };
            let (orig_cost, orig_params) = (orig.cost, orig.params);
            let Some(wf) =
                fit_window(&base, &xs, &sta, lo, hi, Some((first, count, new)), pts, &sorted_feet, global)
            else {
                continue;
            };
            let dp = wf.params as f64 - orig_params as f64;
            let data_bic = (wf.cost - orig_cost) / noise.var_eff + dp * noise.ln_n;
            let mut dbic = data_bic;
            let to_line = count == 1
                && new.len() == 1
                && new[0].kind == ElementKind::Line
                && base.pieces[first].kind == ElementKind::Arc;
            if to_line && base.pieces[first].kappa.abs() < noise.line_below_kappa {
                // Flatter than any design uses: a tangent, whatever the fit says.
                dbic = dbic.min(-1e-9);
            }
            if count == 2 && new.len() == 1 {
                let k_in = if first == 0 {
                    base.start[crate::chain::XK]
                } else if base.pieces[first - 1].kind == ElementKind::Line {
                    0.0
                } else {
                    base.pieces[first - 1].kappa
                };
                if implausible_split(&base.pieces[first], &base.pieces[first + 1], k_in) {
                    dbic -= IMPLAUSIBLE_SPLIT_PRIOR * noise.ln_n;
                }
            }
            if crate::debug::enabled() {
                let kinds: Vec<&str> = new.iter().map(|p| p.kind.as_str()).collect();
                log::debug!(target: crate::debug::DECISIONS,
                    "    cand at {first}+{count} → {kinds:?}: Δcost {:.3e} Δp {dp} ΔBIC {dbic:.2}",
                    wf.cost - orig_cost
                );
            }
            let off = first - lo;
            let refit: Vec<Piece> = wf.chain.pieces[off..off + new.len()].to_vec();
            let replaced: f64 = base.pieces[first..first + count].iter().map(|p| p.length_m).sum();
            let kept: f64 = refit.iter().map(|p| p.length_m).sum();
            let sane = (kept - replaced).abs() < 0.5 * replaced + 20.0;
            if sane && dbic < 0.0 && best.as_ref().is_none_or(|b| dbic < b.0) {
                best = Some((dbic, (first, count, refit)));
                best_bonus = (data_bic - dbic).max(0.0);
                next_i = first + count + 1;
            }
        }
        if let Some((dbic, (first, count, pieces))) = best {
            edits.push(Edit { first, count, pieces, dbic, bonus: best_bonus });
            // Later edits start behind this one's window.
            i = next_i.max(i + 1);
        } else {
            i += 1;
        }
    }
    edits
}
