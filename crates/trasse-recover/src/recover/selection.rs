//! Model selection over a whole chain: passes of local edits judged by the global
//! BIC, with cycle detection, and the re-segmentation of pieces left far above the
//! noise.

use super::{bias_of, evidence, noise_model, Observed, DR_TANGENT_KAPPA, MAX_DESIGN_KAPPA};
use crate::chain::Chain;
use crate::fit::{evaluate, fit, fit_unless_hopeless, FitOutcome, Points, Setup};
use crate::resegment::{misfits, split_piece, CellSegmentation};
use crate::select::{apply_edits, parameter_count, propose_edits};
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
        Setup {
            anchor_first: true,
            anchor_last: true,
            start_prior: None,
            end_prior: None,
            free_bias: self.estimate_bias,
            free_start_kappa: ch.start_kappa_free(),
            fixed_start: false,
        }
    }

    /// Passes of local edits ([`propose_edits`]), each kept when the global BIC agrees.
    pub(super) fn select(&self, chain: &mut Chain, feet: &mut [f64], out: &mut FitOutcome) {
        // States at the start of each pass: an edit and its reverse can each win under
        // the noise model of their own pass (it is re-estimated from the residuals), and
        // the passes would then alternate until they run out.
        let mut visited: Vec<(Signature, Chain, Vec<f64>, FitOutcome)> = vec![];
        for _pass in 0..self.opts.selection_passes {
            visited.push((signature(chain), chain.clone(), feet.to_vec(), out.clone()));
            let setup = self.setup(chain);
            let mut noise = noise_model(chain, &out.eval, self.pts, feet, self.idx, &setup);
            noise.0.line_below_kappa = if self.dr_prior { DR_TANGENT_KAPPA } else { MAX_DESIGN_KAPPA };
            let evidence =
                evidence(chain, &out.eval, &setup, self.obs, feet, self.pts, bias_of(chain), noise.1);
            let bic =
                |ch: &Chain, cost: f64| cost / noise.0.var_eff + parameter_count(ch) as f64 * noise.0.ln_n;
            let before = (chain.clone(), feet.to_vec(), out.clone(), bic(chain, out.eval.cost));
            let mut edits =
                propose_edits(chain, self.pts, feet, &setup, &evidence, noise.0, self.opts.min_element_m);
            if crate::debug::enabled() {
                eprintln!(
                    "selection: {} edits, var_eff {:.3e} ln n {:.2}",
                    edits.len(),
                    noise.0.var_eff,
                    noise.0.ln_n
                );
            }
            if edits.is_empty() {
                break;
            }
            // Apply all; if the global BIC disagrees, retry with the better half, down to
            // the single best edit.
            edits.sort_by(|a, b| a.dbic.total_cmp(&b.dbic));
            let mut improved = false;
            while !edits.is_empty() {
                apply_edits(chain, &edits);
                let bonus: f64 = edits.iter().map(|e| e.bonus).sum();
                let setup = self.setup(chain);
                *out = fit(chain, self.pts, self.idx, feet, &setup, self.opts.max_iterations);
                if bic(chain, out.eval.cost) - bonus <= before.3 + 1e-9 {
                    improved = true;
                    break;
                }
                if crate::debug::enabled() {
                    eprintln!(
                        "  {} edits undone: BIC {:.3} > {:.3}",
                        edits.len(),
                        bic(chain, out.eval.cost) - bonus,
                        before.3
                    );
                }
                (*chain, *out) = (before.0.clone(), before.2.clone());
                feet.copy_from_slice(&before.1);
                edits.truncate(edits.len() / 2);
            }
            if !improved {
                break;
            }
            if let Some(first) = visited.iter().position(|v| v.0 == signature(chain)) {
                // A cycle: keep its best state under this pass's noise model.
                let best = visited[first..]
                    .iter()
                    .min_by(|a, b| bic(&a.1, a.3.eval.cost).total_cmp(&bic(&b.1, b.3.eval.cost)))
                    .expect("the cycle has a state");
                if bic(&best.1, best.3.eval.cost) < bic(chain, out.eval.cost) {
                    (*chain, *out) = (best.1.clone(), best.3.clone());
                    feet.copy_from_slice(&best.2);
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
        let var = self.obs.noise_var;
        let bic = |ch: &Chain, o: &FitOutcome| {
            o.eval.cost / var + parameter_count(ch) as f64 * (o.eval.residuals.max(2) as f64).ln()
        };
        let mut attempts = 0;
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
                self.settle_locally(chain, &mut settled, feet, k, 1);
                // Held to an end pose that the misfit itself may have put off the data,
                // the window can also end up worse: start from the better of the two.
                let cost = |ch: &mut Chain| evaluate(ch, self.pts, self.idx, &mut feet.to_vec(), &setup).cost;
                if cost(&mut settled) < cost(&mut cand) {
                    cand = settled;
                }
                let mut cand_feet = feet.to_vec();
                // The cost at which the cut would pay.
                let n_ln = (out.eval.residuals.max(2) as f64).ln();
                let pays = (bic(chain, out) - parameter_count(&cand) as f64 * n_ln) * var;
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
                    (*chain, *out) = (cand, cand_out);
                    feet.copy_from_slice(&cand_feet);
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
    /// Fits the pieces of `cand` that replaced pieces `first..first + count_old` of
    /// `old`, with one neighbour on either side, to the points on them: from the
    /// state `old` has at the window's start (held) to the one it has at the window's
    /// end (a tight prior). Pieces cut from a segmentation of the curvature turn by
    /// a little more or less than the piece they replace, and that alone would swing
    /// the whole chain downstream far off the data before the global fit.
    fn settle_locally(&self, old: &Chain, cand: &mut Chain, feet: &[f64], first: usize, count_old: usize) {
        let count_new = cand.pieces.len() + count_old - old.pieces.len();
        let lo = first.saturating_sub(1);
        let hi_new = (first + count_new + 1).min(cand.pieces.len());
        let hi_old = hi_new + count_old - count_new;
        let xs = old.clone().propagate();
        let sta = old.stations();
        let s0 = sta[lo];
        let a = if lo == 0 { 0 } else { feet.partition_point(|&f| f < s0) };
        let at_end = hi_old >= old.pieces.len();
        let b = if at_end { feet.len() } else { feet.partition_point(|&f| f < sta[hi_old]) };
        if b <= a + 3 {
            return;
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
        fit(&mut w, self.pts, &idx, &mut wfeet, &setup, self.opts.max_iterations);
        if lo == 0 {
            cand.start = w.start;
        }
        cand.pieces.splice(lo..hi_new, w.pieces);
    }
}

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
