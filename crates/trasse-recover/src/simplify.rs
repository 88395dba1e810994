//! Simplification of a dead-reckoned chain by significance tests in the curvature
//! domain.
//!
//! A dead-reckoned track's position errors are random walks: a heading random walk,
//! and distance noise that the curves rotate into lateral drift. Least squares on the
//! positions reads that drift as geometry and keeps splits no designer drew — an arc
//! cut into two of nearly one radius, an arc drawn as a clothoid whose curvature
//! hardly changes. In the curvature domain the same errors are nearly white (the
//! derivative of a random walk), so a plain z-test on the observed curvature cells
//! tells real changes from drift: a neighbouring pair of arcs whose mean curvatures
//! differ by less than [`MERGE_BELOW_Z`] σ becomes one arc, a clothoid whose curvature
//! slope is below it becomes an arc, two clothoids of one slope become one.

use crate::chain::{Chain, Piece};
use trasse_core::ElementKind;

/// Changes below this many σ of the curvature domain are taken for noise.
pub const MERGE_BELOW_Z: f64 = 3.0;

/// Observed curvature cells of the track, for the tests. Their noise is estimated
/// from the residuals of each piece's own fit.
#[derive(Debug, Clone, Copy)]
pub struct Cells<'a> {
    /// Mean observed curvature per cell, 1/m.
    pub kappa: &'a [f64],
    /// Cell length, m.
    pub step_m: f64,
    /// Cells kept clear of each junction (the smoother blurs a junction over them).
    pub lag: usize,
}

impl Cells<'_> {
    /// Cells inside `[start, end)` m, `lag` cells kept clear of both ends (the
    /// smoother blurs a junction over about that far).
    fn inside(&self, start_m: f64, end_m: f64) -> Option<(usize, usize)> {
        let n = self.kappa.len();
        let a = ((start_m / self.step_m).ceil().max(0.0) as usize + self.lag).min(n);
        let b = ((end_m / self.step_m).floor().max(0.0) as usize).saturating_sub(self.lag).min(n);
        (b >= a + 3).then_some((a, b))
    }

    /// Mean curvature over cells `[a, b)` and its σ.
    fn mean(&self, (a, b): (usize, usize)) -> (f64, f64) {
        let y = &self.kappa[a..b];
        let m = y.iter().sum::<f64>() / y.len() as f64;
        (m, sigma_of_fit(y, |_| m, 1) / (y.len() as f64).sqrt())
    }

    /// Least-squares line through the curvature over cells `[a, b)`: slope (1/m²),
    /// its σ, and the curvature at `x` m.
    fn line(&self, (a, b): (usize, usize)) -> (f64, f64, impl Fn(f64) -> f64) {
        let y = &self.kappa[a..b];
        let x = |j: usize| (a + j) as f64 * self.step_m + 0.5 * self.step_m;
        let n = y.len() as f64;
        let xm = (0..y.len()).map(x).sum::<f64>() / n;
        let ym = y.iter().sum::<f64>() / n;
        let sxx: f64 = (0..y.len()).map(|j| (x(j) - xm).powi(2)).sum();
        let sxy: f64 = (0..y.len()).map(|j| (x(j) - xm) * (y[j] - ym)).sum();
        let slope = sxy / sxx;
        let at = move |s: f64| ym + slope * (s - xm);
        let sigma = sigma_of_fit(y, |j| at(x(j)), 2) / sxx.sqrt();
        (slope, sigma, at)
    }
}

/// Residual σ of a fit to `y` with `params` parameters, inflated for the lag-1
/// autocorrelation of the residuals (AR(1): the variance of a mean grows by
/// `(1 + ρ)/(1 − ρ)`), so that smoothed, correlated cells do not pass for many
/// independent ones.
fn sigma_of_fit(y: &[f64], fitted: impl Fn(usize) -> f64, params: usize) -> f64 {
    let r: Vec<f64> = y.iter().enumerate().map(|(j, v)| v - fitted(j)).collect();
    let ss: f64 = r.iter().map(|v| v * v).sum();
    let dof = (r.len().saturating_sub(params)).max(1) as f64;
    let lag1: f64 = r.windows(2).map(|w| w[0] * w[1]).sum();
    let rho = if ss > 0.0 { (lag1 / ss).clamp(0.0, 0.95) } else { 0.0 };
    (ss / dof * (1.0 + rho) / (1.0 - rho)).sqrt()
}

/// The least significant of the simplifications the curvature cells allow, as
/// `(first piece, count, replacement, z)`, or `None` when every change is significant.
pub fn weakest_split(chain: &Chain, cells: &Cells) -> Option<(usize, usize, Piece, f64)> {
    let sta = chain.stations();
    let span = |k: usize| (sta[k], sta[k] + chain.pieces[k].length_m);
    let mut best: Option<(usize, usize, Piece, f64)> = None;
    let mut consider = |cand: (usize, usize, Piece, f64)| {
        if cand.3 < MERGE_BELOW_Z && best.as_ref().is_none_or(|b| cand.3 < b.3) {
            best = Some(cand);
        }
    };
    for k in 0..chain.pieces.len() {
        let p = chain.pieces[k];
        let (s0, s1) = span(k);
        let Some(here) = cells.inside(s0, s1) else { continue };
        if p.kind == ElementKind::Clothoid {
            // Curvature of one sign that hardly changes: an arc.
            let (slope, sigma, at) = cells.line(here);
            let (mean, _) = cells.mean(here);
            if at(s0) * at(s1) > 0.0 {
                let z = slope.abs() / sigma;
                let arc = Piece { kind: ElementKind::Arc, length_m: p.length_m, kappa: mean };
                consider((k, 1, arc, z));
            }
        }
        let Some(&q) = chain.pieces.get(k + 1) else { continue };
        let (_, t1) = span(k + 1);
        let Some(there) = cells.inside(s1, t1) else { continue };
        let length_m = p.length_m + q.length_m;
        match (p.kind, q.kind) {
            (ElementKind::Arc, ElementKind::Arc) if p.kappa * q.kappa > 0.0 => {
                let ((ma, sa), (mb, sb)) = (cells.mean(here), cells.mean(there));
                let z = (ma - mb).abs() / sa.hypot(sb);
                let kappa = (p.kappa * p.length_m + q.kappa * q.length_m) / length_m;
                consider((k, 2, Piece { kind: ElementKind::Arc, length_m, kappa }, z));
            }
            (ElementKind::Clothoid, ElementKind::Clothoid) => {
                let ((ca, sa, _), (cb, sb, _)) = (cells.line(here), cells.line(there));
                let z = (ca - cb).abs() / sa.hypot(sb);
                consider((k, 2, Piece { kind: ElementKind::Clothoid, length_m, kappa: q.kappa }, z));
            }
            _ => {}
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chain::State;

    fn chain(pieces: Vec<Piece>) -> Chain {
        Chain::new(State::new(0.0, 0.0, 0.0, 0.0, 0.0), pieces)
    }

    fn arc(length_m: f64, kappa: f64) -> Piece {
        Piece { kind: ElementKind::Arc, length_m, kappa }
    }

    /// Cells every 10 m of a known curvature law plus deterministic ±σ noise.
    fn cells_of(law: impl Fn(f64) -> f64, length_m: f64, sigma: f64) -> Vec<f64> {
        let n = (length_m / 10.0) as usize;
        (0..n).map(|j| law((j as f64 + 0.5) * 10.0) + if j % 2 == 0 { sigma } else { -sigma }).collect()
    }

    #[test]
    fn two_arcs_of_one_radius_merge_two_radii_stay() {
        // One radius (R 585) cut at 300 m, cell noise 1e-5: nothing to tell them apart.
        let k = cells_of(|_| 1.0 / 585.0, 800.0, 1e-5);
        let cells = Cells { kappa: &k, step_m: 10.0, lag: 1 };
        let c = chain(vec![arc(300.0, 1.0 / 586.0), arc(500.0, 1.0 / 584.0)]);
        let (first, count, piece, z) = weakest_split(&c, &cells).expect("merges");
        assert_eq!((first, count, piece.kind), (0, 2, ElementKind::Arc));
        assert!(z < 1.0 && (piece.length_m - 800.0).abs() < 1e-9, "{z} {piece:?}");
        // R 585 then R 500 (a compound curve): a difference of 2.9e-4 1/m is ≫ σ.
        let k = cells_of(|x| if x < 300.0 { 1.0 / 585.0 } else { 1.0 / 500.0 }, 800.0, 1e-5);
        let cells = Cells { kappa: &k, step_m: 10.0, lag: 1 };
        let c = chain(vec![arc(300.0, 1.0 / 585.0), arc(500.0, 1.0 / 500.0)]);
        assert!(weakest_split(&c, &cells).is_none());
    }

    #[test]
    fn flat_clothoid_becomes_an_arc_a_real_one_stays() {
        let flat = (|_| 1.0 / 585.0, 1.0 / 586.0);
        let k = cells_of(flat.0, 800.0, 1e-5);
        let cells = Cells { kappa: &k, step_m: 10.0, lag: 1 };
        let c = chain(vec![Piece { kind: ElementKind::Clothoid, length_m: 800.0, kappa: flat.1 }]);
        let (_, count, piece, _) = weakest_split(&c, &cells).expect("becomes an arc");
        assert_eq!((count, piece.kind), (1, ElementKind::Arc));
        assert!((1.0 / piece.kappa - 585.0).abs() < 1.0, "{piece:?}");
        // A transition from R 2000 to R 500 over 300 m keeps its slope.
        let k = cells_of(|x| 1.0 / 2000.0 + (1.0 / 500.0 - 1.0 / 2000.0) * x / 300.0, 300.0, 1e-5);
        let cells = Cells { kappa: &k, step_m: 10.0, lag: 1 };
        let c = chain(vec![Piece { kind: ElementKind::Clothoid, length_m: 300.0, kappa: 1.0 / 500.0 }]);
        assert!(weakest_split(&c, &cells).is_none());
    }
}
