//! Segmentation of the observed curvature diagram κ(s) into pieces of the three
//! design kinds (thesis table 2.3): tangent `κ = 0`, arc `κ = const`, clothoid `κ`
//! linear in `s` — by penalised least squares over all segmentations (dynamic
//! programming with PELT pruning, Killick, Fearnhead & Eckley 2012), with the Bayesian
//! information criterion as penalty: a piece costs `RSS/σ² + (p + 1)·ln n` for its `p`
//! curvature parameters and its breakpoint. Each candidate segment's best kind comes in
//! O(1) from prefix sums, and the candidate set is bounded (PELT alone never prunes
//! where nothing changes: the latest and the best older candidates stay), so the
//! search is linear.
//!
//! The pieces are independent here (a clothoid need not meet its neighbours); the
//! position fit afterwards joins them into a G1/G2 chain and revises kinds.

use trasse_core::ElementKind;

/// One segment of the curvature diagram.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Kind.
    pub kind: ElementKind,
    /// Start station, m.
    pub start_m: f64,
    /// End station, m.
    pub end_m: f64,
    /// Fitted curvature at the start, 1/m.
    pub k_start: f64,
    /// Fitted curvature at the end, 1/m.
    pub k_end: f64,
}

/// Prefix sums of a uniformly sampled series (index as abscissa): weight, `x`, `x²`,
/// `y`, `xy`, `y²`, one record per index so that a candidate's sums share a cache line
/// (the search reads them for old, scattered candidates).
struct Prefix {
    sums: Vec<[f64; 6]>,
}

impl Prefix {
    fn new(y: &[f64], w: &[f64]) -> Self {
        let mut sums = Vec::with_capacity(y.len() + 1);
        let mut acc = [0.0; 6];
        sums.push(acc);
        for (i, (&v, &wi)) in y.iter().zip(w).enumerate() {
            let x = i as f64;
            acc[0] += wi;
            acc[1] += wi * x;
            acc[2] += wi * x * x;
            acc[3] += wi * v;
            acc[4] += wi * x * v;
            acc[5] += wi * v * v;
            sums.push(acc);
        }
        Prefix { sums }
    }

    /// Residual sums of squares of the three kinds on `[a, b)`, and the fits.
    #[inline]
    fn fits(&self, a: usize, b: usize) -> [(f64, f64, f64); 3] {
        let (pa, pb) = (&self.sums[a], &self.sums[b]);
        let n = pb[0] - pa[0];
        let sx = pb[1] - pa[1];
        let sxx = pb[2] - pa[2];
        let sy = pb[3] - pa[3];
        let sxy = pb[4] - pa[4];
        let syy = pb[5] - pa[5];
        let mean = sy / n;
        let rss_line = syy;
        let rss_arc = (syy - sy * mean).max(0.0);
        let cxx = sxx - sx * sx / n;
        let cxy = sxy - sx * sy / n;
        let (slope, rss_clo) =
            if cxx > 0.0 { (cxy / cxx, (rss_arc - cxy * cxy / cxx).max(0.0)) } else { (0.0, rss_arc) };
        let xm = sx / n;
        // (weighted rss, value at the first sample, slope per sample)
        [(rss_line, 0.0, 0.0), (rss_arc, mean, 0.0), (rss_clo, mean + slope * (a as f64 - xm), slope)]
    }
}

/// Segments a curvature series sampled every `step_m` from `start_m` with noise σ
/// `sigma[j]` per sample (1/m; the residuals are weighted by `1/σ²`). Pieces are at
/// least `min_cells` samples long; `penalty_scale` multiplies the BIC penalty (1 = BIC).
pub fn segment(
    kappa: &[f64],
    start_m: f64,
    step_m: f64,
    sigma: &[f64],
    min_cells: usize,
    penalty_scale: f64,
) -> Vec<Segment> {
    let n = kappa.len();
    if n == 0 {
        return vec![];
    }
    let min_cells = min_cells.clamp(1, n);
    let w: Vec<f64> = sigma.iter().map(|s| 1.0 / (s * s)).collect();
    let pre = Prefix::new(kappa, &w);
    let ln_n = (n as f64).max(2.0).ln() * penalty_scale;
    let kind_pen = [ln_n, 2.0 * ln_n, 3.0 * ln_n]; // p + 1 for p = 0, 1, 2
    let seg_cost = |a: usize, b: usize| -> (f64, usize) {
        let f = pre.fits(a, b);
        (0..3)
            .map(|k| (f[k].0 + kind_pen[k], k))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .unwrap_or((f64::INFINITY, 0))
    };
    let mut best = vec![f64::INFINITY; n + 1];
    let mut from = vec![0usize; n + 1];
    best[0] = 0.0;
    let mut candidates: Vec<usize> = vec![0];
    // Each candidate's `best[a] + cost(a, t)` at the current `t`.
    let mut costs: Vec<f64> = Vec::new();
    let prune_slack = kind_pen[2];
    let recent = RECENT_CANDIDATES.max(2 * min_cells);
    for t in min_cells..=n {
        if t < n && n - t < min_cells {
            // No cut here: the last piece would be too short.
            continue;
        }
        let mut bt = f64::INFINITY;
        let mut arg = 0;
        costs.clear();
        for &a in &candidates {
            // Too recent to end a piece at `t`: kept, not compared.
            let c = if t - a < min_cells { f64::NEG_INFINITY } else { best[a] + seg_cost(a, t).0 };
            costs.push(c);
            if c > f64::NEG_INFINITY && c < bt {
                bt = c;
                arg = a;
            }
        }
        best[t] = bt;
        from[t] = arg;
        // PELT: a candidate that cannot win however the data continue goes (a piece's
        // cost is superadditive up to one piece penalty, at most `prune_slack`).
        let mut j = 0;
        candidates.retain(|_| {
            j += 1;
            costs[j - 1] <= bt + prune_slack
        });
        let mut j = 0;
        costs.retain(|&c| {
            j += 1;
            c <= bt + prune_slack
        });
        if candidates.len() > recent + 2 * BEST_OLD_CANDIDATES {
            keep_best_old(&mut candidates, &mut costs, recent);
        }
        if bt.is_finite() {
            candidates.push(t);
        }
    }
    // Backtrack.
    let mut cuts = vec![n];
    let mut t = n;
    while t > 0 {
        t = from[t];
        cuts.push(t);
    }
    cuts.reverse();
    cuts.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (_, k) = seg_cost(a, b);
            let f = pre.fits(a, b)[k];
            let kind = [ElementKind::Line, ElementKind::Arc, ElementKind::Clothoid][k];
            let k_start = f.1 - 0.5 * f.2;
            let k_end = f.1 + f.2 * ((b - a) as f64 - 0.5);
            Segment {
                kind,
                start_m: start_m + a as f64 * step_m,
                end_m: start_m + b as f64 * step_m,
                k_start: if kind == ElementKind::Line { 0.0 } else { k_start },
                k_end: if kind == ElementKind::Line { 0.0 } else { k_end },
            }
        })
        .collect()
}

/// Candidates the search keeps however good their cost: the latest ones (a boundary
/// still gathering evidence).
const RECENT_CANDIDATES: usize = 48;

/// Older candidates the search keeps beyond [`RECENT_CANDIDATES`]: the best by cost.
const BEST_OLD_CANDIDATES: usize = 48;

/// Bounds the candidate set: PELT's pruning (a candidate goes only when it is more than
/// one piece penalty worse than the best) never prunes inside a stretch where nothing
/// changes — each of its candidates is then exactly one penalty worse — and the search
/// grows quadratic in the stretch's length (a 20 k point straight line took 2.2 s, a
/// million points did not finish). Of the older candidates only the
/// [`BEST_OLD_CANDIDATES`] of lowest cost stay; the `recent` latest all stay, so that a
/// boundary is kept while the evidence for it gathers. A boundary whose evidence takes
/// longer than that to show is found a few cells off, which the position fit moves.
fn keep_best_old(candidates: &mut Vec<usize>, costs: &mut Vec<f64>, recent: usize) {
    let old = candidates.len() - recent;
    let mut order: Vec<usize> = (0..old).collect();
    order.select_nth_unstable_by(BEST_OLD_CANDIDATES, |&x, &y| costs[x].total_cmp(&costs[y]));
    order.truncate(BEST_OLD_CANDIDATES);
    order.sort_unstable();
    order.extend(old..candidates.len());
    *candidates = order.iter().map(|&j| candidates[j]).collect();
    *costs = order.iter().map(|&j| costs[j]).collect();
}

/// Robust noise σ of a piecewise-linear series: MAD of its second differences
/// (`Var Δ²y = 6σ²` for white noise; breakpoints are outliers the median ignores).
pub fn noise_sigma(y: &[f64]) -> f64 {
    if y.len() < 5 {
        return 0.0;
    }
    let mut d: Vec<f64> = y.windows(3).map(|w| (w[0] - 2.0 * w[1] + w[2]).abs()).collect();
    median(&mut d) * 1.4826 / 6f64.sqrt()
}

/// Local noise σ per sample: the MAD of second differences within `±half` samples,
/// never below `floor`. The noise of an observed curvature is not uniform — distance
/// noise, for one, disturbs curves in proportion to their curvature and leaves
/// tangents exact — and a global σ would cut noisy curves into many pieces.
///
/// `lag` (≥ 1) spaces the differences `y[i−lag] − 2y[i] + y[i+lag]` beyond the
/// correlation length of a smoothed series, whose neighbouring samples share noise
/// and would otherwise understate it.
pub fn local_noise_sigma(y: &[f64], half: usize, floor: f64, lag: usize) -> Vec<f64> {
    let n = y.len();
    let lag = lag.max(1);
    if n < 2 * lag + 3 {
        return vec![noise_sigma(y).max(floor); n];
    }
    let d: Vec<f64> = (0..n)
        .map(|i| {
            let j = i.clamp(lag, n - 1 - lag);
            (y[j - lag] - 2.0 * y[j] + y[j + lag]).abs()
        })
        .collect();
    let mut buf = Vec::with_capacity(2 * half + 1);
    (0..n)
        .map(|i| {
            buf.clear();
            buf.extend_from_slice(&d[i.saturating_sub(half)..(i + half + 1).min(n)]);
            (median(&mut buf) * 1.4826 / 6f64.sqrt()).max(floor)
        })
        .collect()
}

/// The median of `v` (reordering it), the upper one of an even count; `v` not empty.
pub(crate) fn median(v: &mut [f64]) -> f64 {
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, |a, b| a.total_cmp(b));
    *m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_line_clothoid_arc_clothoid_line() {
        // κ every 5 m: 200 m line, 100 m clothoid to 1/500, 150 m arc, 100 m clothoid, line.
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 2e-5).unwrap();
        let k = 1.0 / 500.0;
        let mut y = vec![];
        for i in 0..170 {
            let s = i as f64 * 5.0 + 2.5;
            let v = if s < 200.0 {
                0.0
            } else if s < 300.0 {
                k * (s - 200.0) / 100.0
            } else if s < 450.0 {
                k
            } else if s < 550.0 {
                k * (550.0 - s) / 100.0
            } else {
                0.0
            };
            y.push(v + noise.sample(&mut rng));
        }
        let sigma = noise_sigma(&y);
        assert!(sigma > 5e-6 && sigma < 1e-4, "σ {sigma}");
        let segs = segment(&y, 0.0, 5.0, &vec![sigma; y.len()], 3, 1.0);
        let kinds: Vec<_> = segs.iter().map(|s| s.kind).collect();
        use ElementKind::*;
        assert_eq!(kinds, vec![Line, Clothoid, Arc, Clothoid, Line], "{segs:?}");
        for (s, expect) in segs.iter().zip([200.0, 300.0, 450.0, 550.0]) {
            assert!((s.end_m - expect).abs() <= 10.0, "{s:?}");
        }
        assert!((segs[2].k_start - k).abs() < 1e-5);
    }
}
