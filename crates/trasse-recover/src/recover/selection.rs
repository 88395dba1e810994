//! Model selection over a whole chain: passes of local edits judged on their own
//! windows and confirmed by the global BIC, with cycle detection, and the
//! re-segmentation of pieces left far above the noise.

use super::{ar1_inflation, bias_of, evidence, line_below_kappa, noise_model, signed_residuals, Observed};
use crate::chain::{Chain, State};
use crate::fit::{evaluate, fit, fit_unless_hopeless, retrack, tracker, FitOutcome, Points, Setup, Tracker};
use crate::resegment::{misfits, split_piece, CellSegmentation};
use crate::select::{apply_edits, parameter_count, propose_edits, Edit};
use crate::RecoverOptions;
use trasse_core::ElementKind;

/// What model selection needs besides the chain: the points and the fit's settings.
pub(super) struct SelectionContext<'a> {
    pub(super) pts: &'a Points<'a>,
    pub(super) idx: &'a [usize],
    pub(super) obs: &'a Observed,
    pub(super) opts: &'a RecoverOptions,
    pub(super) estimate_bias: bool,
    pub(super) dr_prior: bool,
}

impl SelectionContext<'_> {
    /// How a whole chain is held in its fit.
    pub(super) fn setup(&self, ch: &Chain) -> Setup {
        Setup::whole_chain(ch, self.estimate_bias)
    }

    /// Passes of local edits ([`propose_edits`]): those that pay on their own settled
    /// windows are confirmed by one global fit; failing that, all are applied and
    /// halved down to the best until the global BIC agrees.
    pub(super) fn select(&self, chain: &mut Chain, feet: &mut [f64], out: &mut FitOutcome) {
        // States at the start of each pass: an edit and its reverse can each win under
        // the noise model of their own pass (it is re-estimated from the residuals), and
        // the passes would then alternate until they run out.
        let mut visited: Vec<(Signature, Chain, Vec<f64>, FitOutcome)> = vec![];
        let mut dirty = vec![true; chain.pieces.len()];
        let mut last_noise: Option<(f64, f64)> = None;
        for _pass in 0..self.opts.selection_passes {
            visited.push((signature(chain), chain.clone(), feet.to_vec(), out.clone()));
            let setup = self.setup(chain);
            let mut noise = noise_model(chain, &out.eval, self.pts, feet, self.idx, &setup);
            noise.0.line_below_kappa = line_below_kappa(self.opts, self.dr_prior);
            let evidence =
                evidence(chain, &out.eval, &setup, self.obs, feet, self.pts, bias_of(chain), noise.1);
            let bic =
                |ch: &Chain, cost: f64| cost / noise.0.var_eff + parameter_count(ch) as f64 * noise.0.ln_n;
            let before = (chain.clone(), feet.to_vec(), out.clone(), bic(chain, out.eval.cost));
            // A noise model that moved changes every ΔBIC: then all pieces are looked at.
            let now = (noise.0.var_eff, noise.0.ln_n);
            if last_noise.is_some_and(|(v, l)| {
                (now.0 / v - 1.0).abs() > NOISE_MOVED || (now.1 - l).abs() > NOISE_MOVED * l
            }) {
                dirty = vec![true; chain.pieces.len()];
            }
            last_noise = Some(now);
            let mut edits = propose_edits(
                chain,
                self.pts,
                feet,
                &setup,
                &evidence,
                noise.0,
                self.opts.min_element_m,
                &dirty,
            );
            // Where this pass proposed anything, applied or not, the next one looks
            // again; elsewhere nothing changed that could make it propose.
            let sta = chain.stations();
            let k_n = chain.pieces.len();
            let changed: Vec<(f64, f64)> = edits
                .iter()
                .map(|e| {
                    let end = (e.first + e.count + DIRTY_MARGIN).min(k_n);
                    let to = if end == k_n { f64::INFINITY } else { sta[end] };
                    (sta[e.first.saturating_sub(DIRTY_MARGIN)], to)
                })
                .collect();
            log::debug!(target: crate::debug::DECISIONS,
                "selection: {} edits, var_eff {:.3e} ln n {:.2}",
                edits.len(),
                noise.0.var_eff,
                noise.0.ln_n
            );
            if edits.is_empty() {
                break;
            }
            let mut improved = false;
            // Every edit below is one of this chain, re-aimed by its feedback laws.
            let tr = tracker(chain, &out.eval, &setup);
            if let Some((local, bonus, windows)) =
                self.accept_locally(chain, feet, out, &edits, (noise.0.var_eff, noise.0.ln_n))
            {
                let local = self.refit_edited(local, &windows, tr.as_ref(), feet);
                let b = bic(&local.0, local.2.eval.cost) - bonus;
                let kept = windows.len();
                crate::debug::log(|| format!("  {kept} edits pay locally: BIC {b:.3} vs {:.3}", before.3));
                if b <= before.3 + 1e-9 {
                    adopt((chain, feet, out), local);
                    improved = true;
                    edits.clear();
                }
            }
            // Apply all; if the global BIC disagrees, retry with the better half, down to
            // the single best edit.
            edits.sort_by(|a, b| a.dbic.total_cmp(&b.dbic));
            while !edits.is_empty() {
                let mut edited = chain.clone();
                apply_edits(&mut edited, &edits);
                let windows: Vec<Window> = edits
                    .iter()
                    .map(|e| Window {
                        first: e.first,
                        old_end: e.first + e.count,
                        new_end: e.first + e.pieces.len(),
                    })
                    .collect();
                let edited = self.refit_edited(edited, &windows, tr.as_ref(), feet);
                let bonus: f64 = edits.iter().map(|e| e.bonus).sum();
                let b = bic(&edited.0, edited.2.eval.cost) - bonus;
                if b <= before.3 + 1e-9 {
                    adopt((chain, feet, out), edited);
                    improved = true;
                    break;
                }
                crate::debug::log(|| format!("  {} edits undone: BIC {b:.3} > {:.3}", edits.len(), before.3));
                edits.truncate(edits.len() / 2);
            }
            if !improved {
                break;
            }
            let (sta, len) = (chain.stations(), chain.length_m());
            dirty = (0..chain.pieces.len())
                .map(|k| {
                    let (a, b) = (sta[k], sta.get(k + 1).copied().unwrap_or(len));
                    changed.iter().any(|&(lo, hi)| a < hi && b > lo)
                })
                .collect();
            if let Some(first) = visited.iter().position(|v| v.0 == signature(chain)) {
                // A cycle: keep its best state under this pass's noise model.
                let best = visited[first..]
                    .iter()
                    .min_by(|a, b| bic(&a.1, a.3.eval.cost).total_cmp(&bic(&b.1, b.3.eval.cost)))
                    .expect("the cycle has a state");
                if bic(&best.1, best.3.eval.cost) < bic(chain, out.eval.cost) {
                    adopt((chain, feet, out), (best.1.clone(), best.2.clone(), best.3.clone()));
                }
                crate::debug::log(|| "selection: cycle, stopped".into());
                break;
            }
        }
    }

    /// Cuts pieces whose residuals lie far above the noise by a finer segmentation of
    /// their stretch ([`crate::resegment`]), keeping each cut the BIC of the refitted
    /// chain prefers, then selects again.
    pub(super) fn split_misfits(
        &self,
        chain: &mut Chain,
        feet: &mut [f64],
        out: &mut FitOutcome,
        cells: &CellSegmentation,
    ) {
        let (var, ln_n) = self.cut_noise(chain, feet, out);
        let bic = |ch: &Chain, o: &FitOutcome| o.eval.cost / var + parameter_count(ch) as f64 * ln_n;
        let mut attempts = 0;
        // First every cut that pays on its own window, with one global fit for all.
        if let Some((local, windows)) = self.split_locally(chain, feet, out, cells, (var, ln_n)) {
            let tr = tracker(chain, &out.eval, &self.setup(chain));
            let local = self.refit_edited(local, &windows, tr.as_ref(), feet);
            let kept = windows.len();
            let (old, new) = (bic(chain, out), bic(&local.0, &local.2));
            crate::debug::log(|| format!("{kept} cuts pay locally: BIC {old:.1} → {new:.1}"));
            if new < old {
                adopt((chain, feet, out), local);
                attempts += 1;
            }
        }
        // Stretches (start station, length) whose cut did not pay.
        let mut refused: Vec<(f64, f64)> = vec![];
        while attempts < MAX_SPLIT_ATTEMPTS {
            let mut improved = false;
            for (k, ratio) in misfits(&out.eval.stages, var) {
                let stretch = (chain.stations()[k], chain.pieces[k].length_m);
                if refused.iter().any(|r| (r.0 - stretch.0).abs() < 1.0 && (r.1 - stretch.1).abs() < 1.0) {
                    continue;
                }
                attempts += 1;
                if attempts > MAX_SPLIT_ATTEMPTS {
                    break;
                }
                let Some(mut cand) = split_piece(chain, k, cells) else { continue };
                let setup = self.setup(&cand);
                let mut settled = cand.clone();
                let (xs, sta) = (chain.clone().propagate(), chain.stations());
                let count_new = cand.pieces.len() + 1 - chain.pieces.len();
                self.settle_locally((&xs, &sta, chain.pieces.len()), &mut settled, feet, k, (1, count_new));
                // Held to an end pose that the misfit itself may have put off the data,
                // the window can also end up worse: start from the better of the two.
                let cost = |ch: &mut Chain| evaluate(ch, self.pts, self.idx, &mut feet.to_vec(), &setup).cost;
                if cost(&mut settled) < cost(&mut cand) {
                    cand = settled;
                }
                let mut cand_feet = feet.to_vec();
                // The cost at which the cut would pay.
                let pays = (bic(chain, out) - parameter_count(&cand) as f64 * ln_n) * var;
                let cand_out = fit_unless_hopeless(
                    &mut cand,
                    self.pts,
                    self.idx,
                    &mut cand_feet,
                    &setup,
                    self.opts.max_iterations,
                    pays,
                );
                crate::debug::log(|| {
                    format!(
                        "split piece {k} (residual variance {ratio:.1}× the noise): BIC {:.1} → {:.1}",
                        bic(chain, out),
                        bic(&cand, &cand_out)
                    )
                });
                if bic(&cand, &cand_out) < bic(chain, out) {
                    adopt((chain, feet, out), (cand, cand_feet, cand_out));
                    improved = true;
                    break;
                }
                refused.push(stretch);
            }
            if !improved {
                break;
            }
        }
        if attempts > 0 {
            // The cuts come from a deliberately fine segmentation: tidy them up.
            self.select(chain, feet, out);
        }
    }
}

impl SelectionContext<'_> {
    /// The noise model `(σ², ln n_eff)` that misfits and their cuts are judged by: the
    /// smoother's estimate of the white noise, times the AR(1) variance inflation
    /// `(1+ρ)/(1−ρ)` of the residuals on the pieces that fit, and the number of
    /// residuals divided by that inflation. A fused GNSS/INS track's
    /// errors wander smoothly over hundreds of metres, and against white noise every
    /// such wander is a "misfit" that model selection merges away again after costly
    /// fits; the misfits themselves are left out of ρ, or their own systematic
    /// residuals would hide them.
    fn cut_noise(&self, chain: &Chain, feet: &[f64], out: &FitOutcome) -> (f64, f64) {
        let white = self.obs.noise_var;
        let mut bad = vec![false; chain.pieces.len()];
        for (k, _) in misfits(&out.eval.stages, white) {
            bad[k] = true;
        }
        let r = signed_residuals(chain, self.pts, feet, self.idx);
        let sta = chain.stations();
        let piece = |f: f64| sta.partition_point(|&v| v <= f).saturating_sub(1);
        let (mut num, mut den) = (0.0, 0.0);
        let mut k_before = feet.first().map(|&f| piece(f));
        for j in 1..r.len() {
            let k = piece(feet[j]);
            let same_piece = k_before == Some(k);
            k_before = Some(k);
            if !same_piece || bad.get(k).copied().unwrap_or(false) {
                continue;
            }
            num += r[j] * r[j - 1];
            den += r[j] * r[j];
        }
        let (rho, inflation) = ar1_inflation(num, den);
        crate::debug::log(|| format!("cut noise: ρ {rho:.3} on fitting pieces, inflation {inflation:.2}"));
        let n_eff = (out.eval.residuals as f64 / inflation).max(2.0);
        (white * inflation, n_eff.ln())
    }

    /// Fits the `count_new` pieces of `cand` from `first` on that replaced pieces
    /// `first..first + count_old` of `old`, with one neighbour on either side, to the points on them: from the
    /// state `old` has at the window's start (held) to the one it has at the window's
    /// end (a tight prior). Pieces cut from a segmentation of the curvature turn by
    /// a little more or less than the piece they replace, and that alone would swing
    /// the whole chain downstream far off the data before the global fit. `xs` and
    /// `sta` are the states and stations of `old`; the window's cost and the pieces
    /// of `old` it spans are returned (`None`: too few points to refit).
    fn settle_locally(
        &self,
        old: (&[State], &[f64], usize),
        cand: &mut Chain,
        feet: &[f64],
        first: usize,
        (count_old, count_new): (usize, usize),
    ) -> Option<(f64, std::ops::Range<usize>)> {
        let (xs, sta, k_old) = old;
        let lo = first.saturating_sub(1);
        let hi_new = (first + count_new + 1).min(cand.pieces.len());
        let hi_old = hi_new + count_old - count_new;
        let s0 = sta[lo];
        let a = if lo == 0 { 0 } else { feet.partition_point(|&f| f < s0) };
        let at_end = hi_old >= k_old;
        let b = if at_end { feet.len() } else { feet.partition_point(|&f| f < sta[hi_old]) };
        if b <= a + 3 {
            return None;
        }
        let idx: Vec<usize> = self.idx[a..b].to_vec();
        let mut wfeet: Vec<f64> = feet[a..b].iter().map(|f| f - s0).collect();
        let mut w = cand.window(lo, hi_new, xs[lo]);
        let end = xs[hi_old];
        let setup = Setup {
            anchor_first: lo == 0,
            anchor_last: at_end,
            start_prior: None,
            end_prior: (!at_end).then_some(([end[0], end[1], end[2]], SETTLE_END_SIGMA)),
            free_bias: false,
            free_start_kappa: lo == 0 && w.start_kappa_free(),
            fixed_start: lo > 0,
        };
        let out = fit(&mut w, self.pts, &idx, &mut wfeet, &setup, self.opts.max_iterations);
        if lo == 0 {
            cand.start = w.start;
        }
        cand.pieces.splice(lo..hi_new, w.pieces);
        Some((out.eval.cost, lo..hi_old))
    }

    /// Replaces pieces `first..first + count` of `result` by `pieces`, settles them
    /// ([`Self::settle_locally`]) and keeps the change when it pays on its window:
    /// `ΔRSS/σ² + Δp·ln n − bonus < 0` with `noise = (σ², ln n)`. `old` holds the
    /// states, stations and piece count of the chain `out` was fitted to, which
    /// `result` still equals up to the window's end (changes go from the last). The
    /// window replaced, when it pays.
    #[allow(clippy::too_many_arguments)]
    fn replace_if_it_pays(
        &self,
        result: &mut Chain,
        old: (&[State], &[f64], usize),
        feet: &[f64],
        out: &FitOutcome,
        (first, count, pieces): (usize, usize, &[crate::chain::Piece]),
        (var, ln_n): (f64, f64),
        bonus: f64,
    ) -> Option<Window> {
        let mut cand = result.clone();
        cand.pieces.splice(first..first + count, pieces.iter().copied());
        let (cost, span) = self.settle_locally(old, &mut cand, feet, first, (count, pieces.len()))?;
        let old_cost: f64 = out.eval.stages[span.clone()].iter().map(|st| st.cost).sum();
        // Only pieces inside the window can change their number of controls: the
        // neighbours at its ends keep their kinds.
        let new_span = span.start..span.end + pieces.len() - count;
        let dp = new_span.map(|k| cand.controls(k)).sum::<usize>() as f64
            - span.clone().map(|k| result.controls(k)).sum::<usize>() as f64;
        let pays = (cost - old_cost) / var + dp * ln_n - bonus < 0.0;
        pays.then(|| {
            *result = cand;
            Window { first: span.start, old_end: span.end, new_end: span.end + pieces.len() - count }
        })
    }

    /// `edited`, the chain `tr` tracks with `windows` replaced, re-aimed downstream of
    /// each window at the states that chain was fitted to ([`retrack`]) and then fitted
    /// as a whole from its feet `feet`: the chain, its feet and its fit.
    fn refit_edited(
        &self,
        mut edited: Chain,
        windows: &[Window],
        tr: Option<&Tracker>,
        feet: &[f64],
    ) -> (Chain, Vec<f64>, FitOutcome) {
        if let Some(tr) = tr {
            let old_of = old_indices(windows, edited.pieces.len());
            retrack(&mut edited, tr, &old_of);
        }
        let mut edited_feet = feet.to_vec();
        let setup = self.setup(&edited);
        let out = fit(&mut edited, self.pts, self.idx, &mut edited_feet, &setup, self.opts.max_iterations);
        (edited, edited_feet, out)
    }

    /// The cuts of misfit pieces ([`split_piece`]) that pay on their own windows,
    /// each settled between the chain's poses, misfits nearer than two pieces to a
    /// kept cut left for later; the chain with them and their windows, or `None`.
    fn split_locally(
        &self,
        chain: &Chain,
        feet: &[f64],
        out: &FitOutcome,
        cells: &CellSegmentation,
        (var, ln_n): (f64, f64),
    ) -> Option<(Chain, Vec<Window>)> {
        let xs = chain.clone().propagate();
        let sta = chain.stations();
        let k_n = chain.pieces.len();
        let mut ks: Vec<usize> = misfits(&out.eval.stages, var).into_iter().map(|m| m.0).collect();
        ks.sort_unstable();
        let mut result = chain.clone();
        let mut kept: Vec<usize> = vec![];
        let mut windows = vec![];
        // From the last, so that the pieces before each cut keep their indices.
        for &k in ks.iter().rev() {
            if kept.iter().any(|&j| j <= k + 2) {
                continue;
            }
            let Some(split) = split_piece(chain, k, cells) else { continue };
            let added = split.pieces.len() - k_n;
            let cut = &split.pieces[k..k + added + 1];
            if let Some(w) = self.replace_if_it_pays(
                &mut result,
                (&xs, &sta, k_n),
                feet,
                out,
                (k, 1, cut),
                (var, ln_n),
                0.0,
            ) {
                kept.push(k);
                windows.push(w);
            }
        }
        (!kept.is_empty()).then_some((result, windows))
    }

    /// The edits that pay on their own windows: each settled between the chain's
    /// poses ([`Self::settle_locally`]) and kept when its window's BIC falls, so
    /// that one global fit checks them all (a global fit per rejected set would make
    /// long tracks quadratic). Of edits closer than two pieces to each other, the
    /// better is tried and the other left to later passes. Returns the chain with the
    /// kept edits, their prior bonus and their windows, or `None` when none pays.
    fn accept_locally(
        &self,
        chain: &Chain,
        feet: &[f64],
        out: &FitOutcome,
        edits: &[Edit],
        noise: (f64, f64),
    ) -> Option<(Chain, f64, Vec<Window>)> {
        let xs = chain.clone().propagate();
        let sta = chain.stations();
        let k_n = chain.pieces.len();
        // The best edits first, each at least two pieces clear of those taken.
        let mut by_gain: Vec<&Edit> = edits.iter().collect();
        by_gain.sort_by(|a, b| a.dbic.total_cmp(&b.dbic));
        let mut order: Vec<&Edit> = vec![];
        for e in by_gain {
            let clear = |o: &&Edit| o.first + o.count + 2 <= e.first || e.first + e.count + 2 <= o.first;
            if order.iter().all(clear) {
                order.push(e);
            }
        }
        order.sort_by_key(|e| e.first);
        let mut result = chain.clone();
        let (mut bonus, mut windows) = (0.0, vec![]);
        // From the last, so that the pieces before each edit keep their indices.
        for e in order.iter().rev() {
            let change = (e.first, e.count, &e.pieces[..]);
            if let Some(w) =
                self.replace_if_it_pays(&mut result, (&xs, &sta, k_n), feet, out, change, noise, e.bonus)
            {
                bonus += e.bonus;
                windows.push(w);
            }
        }
        (!windows.is_empty()).then_some((result, bonus, windows))
    }
}

/// Pieces `first..old_end` of a chain replaced by `first..new_end` of its edit.
#[derive(Debug, Clone, Copy)]
struct Window {
    first: usize,
    old_end: usize,
    new_end: usize,
}

/// Makes `fitted` (a chain, its feet and its fit) the current state.
fn adopt(
    (chain, feet, out): (&mut Chain, &mut [f64], &mut FitOutcome),
    fitted: (Chain, Vec<f64>, FitOutcome),
) {
    (*chain, *out) = (fitted.0, fitted.2);
    feet.copy_from_slice(&fitted.1);
}

/// For each of the `count` pieces of a chain edited in `windows`, the index the same
/// piece had before the edit (`None` inside a window).
fn old_indices(windows: &[Window], count: usize) -> Vec<Option<usize>> {
    let mut sorted = windows.to_vec();
    sorted.sort_by_key(|w| w.first);
    let mut old_of = Vec::with_capacity(count);
    let mut shift = 0isize;
    let mut next = sorted.iter().peekable();
    let mut k = 0usize;
    while k < count {
        match next.peek() {
            Some(w) if k as isize >= w.first as isize + shift => {
                let new_len = w.new_end - w.first;
                old_of.extend(std::iter::repeat_n(None, new_len.min(count - k)));
                k += new_len;
                shift += w.new_end as isize - w.old_end as isize;
                next.next();
            }
            _ => {
                old_of.push(usize::try_from(k as isize - shift).ok());
                k += 1;
            }
        }
    }
    old_of
}

/// Pieces on either side of a proposed edit that the next pass of model selection
/// looks at again.
const DIRTY_MARGIN: usize = 3;

/// Relative change of the noise model (variance factor, `ln n`) between passes of
/// model selection beyond which every piece is looked at again.
const NOISE_MOVED: f64 = 0.01;

/// σ of the end pose (m, m, rad) that [`SelectionContext::settle_locally`] holds a
/// window to: about what the fitted chain itself knows of its pose.
const SETTLE_END_SIGMA: [f64; 3] = [0.02, 0.02, 2e-5];

/// Kinds and lengths (to 0.1 m) of a chain's pieces: equal for the same model.
type Signature = Vec<(ElementKind, i64)>;

/// The [`Signature`] of a chain.
fn signature(chain: &Chain) -> Signature {
    chain.pieces.iter().map(|p| (p.kind, (p.length_m * 10.0).round() as i64)).collect()
}

/// Re-segmentations tried per fit (each costs a global fit).
const MAX_SPLIT_ATTEMPTS: usize = 6;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn old_indices_skip_the_windows_and_shift_behind_them() {
        // Ten pieces: 2..5 became one piece, 7..8 became three (windows given in
        // the numbering before the edit, in any order).
        let windows =
            [Window { first: 7, old_end: 8, new_end: 10 }, Window { first: 2, old_end: 5, new_end: 3 }];
        let got = old_indices(&windows, 10);
        let want = [Some(0), Some(1), None, Some(5), Some(6), None, None, None, Some(8), Some(9)];
        assert_eq!(got, want);
    }
}
