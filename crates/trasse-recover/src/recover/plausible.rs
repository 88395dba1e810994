//! Design-plausible model selection after the final fit: every element is tested
//! against the simpler design element with its fitted parameters and their
//! covariance under the correlated noise the residuals show, and kept only where
//! the data demand it.
//!
//! BIC on the positions ([`crate::select`]) weighs a whole window's fit; it keeps a
//! clothoid from R 703 m to R 697 m (A 5183 m) where the road has one R 700 m arc,
//! because a few centimetres of correlated noise pay for its one extra parameter. A
//! designer asks instead whether the element's defining quantity differs from that
//! of the simpler element by more than its uncertainty: a clothoid whose end
//! curvatures do not differ by [`SIGNIFICANCE_Z`] σ is an arc, an arc whose curvature
//! is not [`SIGNIFICANCE_Z`] σ from 0 is a tangent, neighbouring arcs of one direction
//! whose curvatures agree within [`SIGNIFICANCE_Z`] σ are one arc — a two-sided
//! z-test at 0.27 % (Ghilani, *Adjustment Computations*, 6th ed., §4.9: the
//! significance of an adjusted quantity from its standard deviation). The
//! covariance is the least-squares one scaled by `σ₀²·τ`, `τ` the integrated
//! autocorrelation time of the residuals ([`crate::autocorr`]): the same σ's the
//! recovered elements report. Simpler elements keep the sequence designers use
//! (line – clothoid – arc – clothoid – line) wherever the data cannot decide.

use super::{flatten, line_below_kappa, signed_residuals};
use crate::autocorr::integrated_autocorrelation_time;
use crate::chain::{Chain, Piece, NX, NZ, XK};
use crate::fit::{covariances, fit, FitOutcome, Points, Setup};
use crate::select::free_parameters;
use crate::RecoverOptions;
use nalgebra::SMatrix;
use trasse_core::ElementKind;

/// Changes smaller than this many σ are not significant (two-sided, 0.27 %).
pub(crate) const SIGNIFICANCE_Z: f64 = 3.0;

/// Rounds of demotion and refit at most (each one global fit).
const MAX_ROUNDS: usize = 6;

/// Variance scale of the fit's covariances: `(σ₀², τ)` with `σ₀² = cost/(n − p)`
/// the a-posteriori variance factor of the weighted residuals and `τ` their
/// integrated autocorrelation time along the drive; a parameter's variance is
/// `σ₀²·τ·(JᵀWJ)⁻¹`, the white-noise covariance inflated by the factor by which
/// correlated residuals hold fewer independent ones.
pub(super) fn noise_scale(
    chain: &Chain,
    out: &FitOutcome,
    pts: &Points,
    feet: &[f64],
    idx: &[usize],
    setup: &Setup,
) -> (f64, f64) {
    let params = free_parameters(chain, setup);
    let var0 = out.eval.cost / (out.eval.residuals as f64 - params as f64).max(1.0);
    let r = signed_residuals(chain, pts, feet, idx);
    (var0, integrated_autocorrelation_time(&r))
}

/// A simplification of pieces `first..first + count` into `piece`, with the z of the
/// difference it ignores.
#[derive(Debug, Clone, Copy)]
struct Demotion {
    first: usize,
    count: usize,
    piece: Piece,
    z: f64,
}

/// Curvature at the start and end of piece `k` with their variances and covariance
/// (from the stage covariance `cz`, already scaled): `(κ₀, κ₁, var κ₀, var κ₁, cov)`.
fn end_curvatures(chain: &Chain, k: usize, x_kappa: f64, cz: &SMatrix<f64, NZ, NZ>) -> [f64; 5] {
    let p = chain.pieces[k];
    let own = chain.controls(k) == 2;
    match p.kind {
        ElementKind::Line => [0.0; 5],
        ElementKind::Arc if own => {
            let v = cz[(NX + 1, NX + 1)];
            [p.kappa, p.kappa, v, v, v]
        }
        ElementKind::Arc => {
            let v = cz[(XK, XK)];
            [x_kappa, x_kappa, v, v, v]
        }
        ElementKind::Clothoid if own => {
            [x_kappa, p.kappa, cz[(XK, XK)], cz[(NX + 1, NX + 1)], cz[(XK, NX + 1)]]
        }
        ElementKind::Clothoid => [x_kappa, 0.0, cz[(XK, XK)], 0.0, 0.0],
    }
}

/// The simplifications the significance tests allow, least significant first.
///
/// Pieces shorter than `min_element_m` are left alone (model selection removes
/// them; their curvature is never significant) unless they are curves between two
/// tangents, which become tangents; an arc next to another arc stays curved: a
/// tangent between two curves is no simpler design.
fn demotions(chain: &Chain, cov: &[SMatrix<f64, NZ, NZ>], scale: f64, min_element_m: f64) -> Vec<Demotion> {
    let xs = chain.clone().propagate();
    let ends: Vec<[f64; 5]> = (0..chain.pieces.len())
        .map(|k| {
            let cz = cov[k] * scale;
            end_curvatures(chain, k, xs[k][XK], &cz)
        })
        .collect();
    let z_of = |d: f64, var: f64| if var > 0.0 { d.abs() / var.sqrt() } else { f64::INFINITY };
    let mut out = vec![];
    let is_arc =
        |k: Option<usize>| k.and_then(|k| chain.pieces.get(k)).is_some_and(|p| p.kind == ElementKind::Arc);
    for (k, p) in chain.pieces.iter().enumerate() {
        let [k0, k1, v0, v1, c01] = ends[k];
        if p.length_m < min_element_m {
            // Shorter than any element the data resolve and between two tangents (a
            // 0.3 m arc holding a 0.006° kink once survived with a σ of 0): a tangent,
            // if the refit allows it.
            let line = |k: Option<usize>| {
                k.and_then(|k| chain.pieces.get(k)).is_none_or(|p| p.kind == ElementKind::Line)
            };
            if p.kind != ElementKind::Line && line(k.checked_sub(1)) && line(Some(k + 1)) {
                let piece = Piece { kind: ElementKind::Line, length_m: p.length_m, kappa: 0.0 };
                out.push(Demotion { first: k, count: 1, piece, z: 0.0 });
            }
            continue;
        }
        match p.kind {
            ElementKind::Line => {}
            ElementKind::Arc if is_arc(k.checked_sub(1)) || is_arc(Some(k + 1)) => {}
            ElementKind::Arc => {
                let z = z_of(k0, v0);
                if z < SIGNIFICANCE_Z {
                    let piece = Piece { kind: ElementKind::Line, length_m: p.length_m, kappa: 0.0 };
                    out.push(Demotion { first: k, count: 1, piece, z });
                }
            }
            ElementKind::Clothoid if chain.controls(k) == 1 || k0 == 0.0 && v0 == 0.0 => {
                // A transition from or to a tangent is the designers' element there
                // (line – clothoid – arc): it only goes when its curved end is not
                // significantly curved either, and then as a tangent.
                let (kc, vc) = if chain.controls(k) == 1 { (k0, v0) } else { (k1, v1) };
                let z = z_of(kc, vc);
                if z < SIGNIFICANCE_Z {
                    let piece = Piece { kind: ElementKind::Line, length_m: p.length_m, kappa: 0.0 };
                    out.push(Demotion { first: k, count: 1, piece, z });
                }
            }
            ElementKind::Clothoid => {
                let z = z_of(k1 - k0, v0 + v1 - 2.0 * c01);
                if z < SIGNIFICANCE_Z {
                    // An arc of the mean curvature — or a tangent, when that is not
                    // significant either.
                    let mean = 0.5 * (k0 + k1);
                    let z_mean = z_of(mean, 0.25 * (v0 + v1 + 2.0 * c01));
                    let piece = if z_mean < SIGNIFICANCE_Z {
                        Piece { kind: ElementKind::Line, length_m: p.length_m, kappa: 0.0 }
                    } else {
                        Piece { kind: ElementKind::Arc, length_m: p.length_m, kappa: mean }
                    };
                    out.push(Demotion { first: k, count: 1, piece, z });
                }
            }
        }
        // Two arcs of one direction and one curvature: one arc. (Their covariance
        // across pieces is not at hand; ignoring it errs towards merging.)
        if let Some(q) = chain.pieces.get(k + 1) {
            if p.kind == ElementKind::Arc
                && q.kind == ElementKind::Arc
                && q.length_m >= min_element_m
                && k0 * ends[k + 1][0] > 0.0
            {
                let z = z_of(k0 - ends[k + 1][0], v0 + ends[k + 1][2]);
                if z < SIGNIFICANCE_Z {
                    let length_m = p.length_m + q.length_m;
                    let kappa = (k0 * p.length_m + ends[k + 1][0] * q.length_m) / length_m;
                    let piece = Piece { kind: ElementKind::Arc, length_m, kappa };
                    out.push(Demotion { first: k, count: 2, piece, z });
                }
            }
        }
    }
    out.sort_by(|a, b| a.z.total_cmp(&b.z));
    out
}

/// Demotes, in rounds, every element that its fitted parameters do not show to differ
/// significantly from the simpler design element, refitting the whole chain after
/// each round. A round is kept when the cost rises by less than `z²` per demotion in
/// units of the correlated noise (what an insignificant change can cost), else only
/// its least significant demotion is tried next.
#[allow(clippy::too_many_arguments)]
pub(super) fn demote_insignificant(
    (pts, idx): (&Points, &[usize]),
    opts: &RecoverOptions,
    chain: &mut Chain,
    feet: &mut Vec<f64>,
    out: &mut FitOutcome,
    estimate_bias: bool,
    dr_prior: bool,
) {
    let mut only_one = false;
    for _ in 0..MAX_ROUNDS {
        let setup = Setup::whole_chain(chain, estimate_bias);
        let (var0, tau) = noise_scale(chain, out, pts, feet, idx, &setup);
        let cov = covariances(&out.eval.stages, &setup);
        let all = demotions(chain, &cov, var0 * tau, opts.min_element_m);
        if all.is_empty() {
            return;
        }
        // Least significant first, each two pieces clear of those taken: the tests are
        // marginal, and neighbours share their junction's curvature (two halves of
        // one transition are each insignificant given the other, not together).
        let mut taken: Vec<Demotion> = vec![];
        for d in all {
            let clear = |t: &Demotion| t.first + t.count + 2 <= d.first || d.first + d.count + 2 <= t.first;
            if taken.iter().all(clear) {
                taken.push(d);
            }
            if only_one {
                break;
            }
        }
        let mut cand = chain.clone();
        taken.sort_by_key(|d| std::cmp::Reverse(d.first));
        for d in &taken {
            cand.pieces.splice(d.first..d.first + d.count, [d.piece]);
        }
        flatten(&mut cand, line_below_kappa(opts, dr_prior));
        let mut cand_feet = feet.clone();
        let setup = Setup::whole_chain(&cand, estimate_bias);
        let cand_out = fit(&mut cand, pts, idx, &mut cand_feet, &setup, opts.max_iterations);
        let allowed = var0 * tau * SIGNIFICANCE_Z * SIGNIFICANCE_Z * taken.len() as f64;
        let rise = cand_out.eval.cost - out.eval.cost;
        crate::debug::log(|| {
            let what: Vec<String> = taken
                .iter()
                .map(|d| format!("{}+{}→{} (z {:.2})", d.first, d.count, d.piece.kind.as_str(), d.z))
                .collect();
            format!(
                "significance: {} → cost {rise:+.3e} (allowed {allowed:.3e}, τ {tau:.1})",
                what.join(", ")
            )
        });
        if rise <= allowed {
            *chain = cand;
            *feet = cand_feet;
            *out = cand_out;
            only_one = false;
        } else if taken.len() > 1 && !only_one {
            only_one = true;
        } else {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::State;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    use trasse_core::alignment::ElementSpec;
    use trasse_core::{Alignment, Pose};

    fn piece(kind: ElementKind, length_m: f64, kappa: f64) -> Piece {
        Piece { kind, length_m, kappa }
    }

    /// Fits `model` to `design` sampled every metre with 2 cm white noise, demotes what
    /// is insignificant, and returns the chain.
    fn fit_and_demote(design: &[ElementSpec], model: Vec<Piece>, seed: u64) -> Chain {
        let truth = Alignment::from_chain("t", Pose::new(0.0, 0.0, 0.7), 0.0, design).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let s = truth.sample(1.0);
        let e: Vec<f64> = s.iter().map(|p| p.pose.easting_m + noise.sample(&mut rng)).collect();
        let n: Vec<f64> = s.iter().map(|p| p.pose.northing_m + noise.sample(&mut rng)).collect();
        let inv_sigma = vec![50.0; e.len()];
        let pts = Points { e: &e, n: &n, inv_sigma: &inv_sigma };
        let idx: Vec<usize> = (0..e.len()).collect();
        let mut feet: Vec<f64> = s.iter().map(|p| p.station_m).collect();
        let mut chain = Chain::new(State::new(0.0, 0.0, 0.7, 0.0, 0.0), model);
        let setup = Setup::whole_chain(&chain, false);
        let mut out = fit(&mut chain, &pts, &idx, &mut feet, &setup, 40);
        let opts = RecoverOptions::default();
        demote_insignificant((&pts, &idx), &opts, &mut chain, &mut feet, &mut out, false, false);
        chain.clone().propagate();
        chain
    }

    fn clothoid(length_m: f64, from_radius_m: f64, to_radius_m: f64) -> ElementSpec {
        ElementSpec::Clothoid {
            length_m,
            curvature_start_per_m: 1.0 / from_radius_m,
            curvature_end_per_m: 1.0 / to_radius_m,
        }
    }

    fn arc(length_m: f64, radius_m: f64) -> ElementSpec {
        ElementSpec::Arc { length_m, curvature_per_m: 1.0 / radius_m }
    }

    const INF: f64 = f64::INFINITY;

    #[test]
    fn a_clothoid_between_nearly_equal_radii_becomes_the_arc_a_transition_stays() {
        use ElementKind::{Arc, Clothoid, Line};
        // The case: the R 700 m arc between an egg-shaped transition from
        // R 1500 m and a transition to the tangent, modelled as a clothoid from R 703 m
        // to R 697 m (A 5183 m).
        let design = [
            ElementSpec::Line { length_m: 200.0 },
            clothoid(100.0, INF, 1500.0),
            arc(120.0, 1500.0),
            clothoid(90.0, 1500.0, 700.0),
            arc(335.0, 700.0),
            clothoid(120.0, 700.0, INF),
            ElementSpec::Line { length_m: 300.0 },
        ];
        let model = vec![
            piece(Line, 200.0, 0.0),
            piece(Clothoid, 100.0, 1.0 / 1500.0),
            piece(Arc, 120.0, 1.0 / 1500.0),
            piece(Clothoid, 90.0, 1.0 / 703.0),
            piece(Clothoid, 335.0, 1.0 / 697.0),
            piece(Clothoid, 120.0, 0.0),
            piece(Line, 300.0, 0.0),
        ];
        for seed in 1..=3 {
            let chain = fit_and_demote(&design, model.clone(), seed);
            let kinds: Vec<ElementKind> = chain.pieces.iter().map(|p| p.kind).collect();
            assert_eq!(kinds, [Line, Clothoid, Arc, Clothoid, Arc, Clothoid, Line], "seed {seed}: {chain:?}");
            let r = 1.0 / chain.pieces[4].kappa;
            assert!((r / 700.0 - 1.0).abs() < 0.003, "seed {seed}: R {r}");
            // The real transitions (A 387 m, A 290 m, the egg A 340 m) are kept.
            let a1 = (chain.pieces[1].length_m / chain.pieces[1].kappa).sqrt();
            assert!((a1 / (100.0f64 * 1500.0).sqrt() - 1.0).abs() < 0.05, "seed {seed}: A {a1}");
        }
    }

    #[test]
    fn an_arc_of_no_significant_curvature_becomes_a_tangent() {
        use ElementKind::{Arc, Line};
        // A straight kilometre modelled as line – arc R 80 km – line.
        let design = [ElementSpec::Line { length_m: 1000.0 }];
        let model = vec![piece(Line, 300.0, 0.0), piece(Arc, 400.0, 1.0 / 80_000.0), piece(Line, 300.0, 0.0)];
        for seed in 1..=3 {
            let chain = fit_and_demote(&design, model.clone(), seed);
            assert_eq!(chain.pieces.len(), 1, "seed {seed}: {chain:?}");
            assert_eq!(chain.pieces[0].kind, Line);
        }
        // R 3000 m over 300 m between tangents (a 3.75 m sagitta) stays.
        let design = [
            ElementSpec::Line { length_m: 300.0 },
            arc(300.0, 3000.0),
            ElementSpec::Line { length_m: 300.0 },
        ];
        let model = vec![piece(Line, 300.0, 0.0), piece(Arc, 300.0, 1.0 / 3000.0), piece(Line, 300.0, 0.0)];
        let chain = fit_and_demote(&design, model, 1);
        assert_eq!(chain.pieces.len(), 3, "{chain:?}");
        assert!((1.0 / chain.pieces[1].kappa / 3000.0 - 1.0).abs() < 0.01, "{chain:?}");
    }
}
