//! Honest σ's of the recovered elements: the least-squares covariance under the
//! correlated noise the residuals show, and absolute positions that carry the
//! trajectory's own σ.
//!
//! The covariance `σ₀²·(JᵀWJ)⁻¹` of a fit holds for independent residuals. A
//! trajectory's errors are correlated along the drive (a fused GNSS/INS track's
//! wander over tens of metres, the smoother's own kernel), and with `n` residuals
//! holding only `n/τ` independent ones every variance is `τ` times larger, `τ` the
//! integrated autocorrelation time of the residuals ([`crate::autocorr`]; the
//! effective-sample-size correction of time-series analysis, e.g. Sokal 1996 §3,
//! Thiébaux & Zwiers 1984). That alone leaves one error unseen: a position error
//! common to a whole stretch (a GNSS bias over minutes) moves the fitted element with
//! the data and leaves no residual. Where the trajectory states a σ per epoch, an
//! element's start position is therefore given no smaller σ than the mean σ of the
//! epochs within one correlation length of it: averaging over fewer independent
//! epochs than one cannot shrink it.

use super::signed_residuals;
use crate::arclength::Cleaned;
use crate::autocorr::integrated_autocorrelation_time;
use crate::chain::Chain;
use crate::fit::{FitOutcome, Points};

/// What the σ's of one fitted model are scaled and floored by.
pub(super) struct Honest {
    /// Integrated autocorrelation time of the residuals, in points (≥ 1).
    pub(super) tau: f64,
    /// Foot station and stated σ (m) of every point, in drive order (σ only where the
    /// trajectory gave one).
    stated: Option<Vec<(f64, f64)>>,
    /// Half the correlation length, m: `τ` points of the mean spacing.
    half_window_m: f64,
}

impl Honest {
    /// From the final fit `out` of `chain` to the
    /// cleaned points `c` at feet `feet`; `sigma_stated`: whether the weights of `c`
    /// are the trajectory's own `1/σ²`.
    pub(super) fn new(
        c: &Cleaned,
        sigma_stated: bool,
        chain: &Chain,
        feet: &[f64],
        out: &FitOutcome,
    ) -> Honest {
        let inv_sigma = super::inv_sigmas(c);
        let pts = Points { e: &c.e, n: &c.n, inv_sigma: &inv_sigma };
        let idx: Vec<usize> = (0..c.e.len()).collect();
        let tau = if out.eval.residuals > 0 {
            integrated_autocorrelation_time(&signed_residuals(chain, &pts, feet, &idx))
        } else {
            1.0
        };
        let length_m = chain.length_m();
        let spacing_m = length_m / (c.e.len().max(2) - 1) as f64;
        let stated = sigma_stated.then(|| {
            let mut v: Vec<(f64, f64)> = feet
                .iter()
                .zip(&c.w)
                .map(|(&f, &w)| (f, if w > 0.0 { 1.0 / w.sqrt() } else { f64::NAN }))
                .collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v
        });
        Honest { tau, stated, half_window_m: 0.5 * (tau * spacing_m).max(spacing_m) }
    }

    /// The σ of a position at station `station_m` of the chain whose fit gives
    /// `fitted_m` (already scaled by `τ`): at least the mean stated σ of the points
    /// within half a correlation length of it (the nearest point's when none is).
    pub(super) fn position_sigma_m(&self, fitted_m: f64, station_m: f64) -> f64 {
        let Some(stated) = &self.stated else { return fitted_m };
        if stated.is_empty() {
            return fitted_m;
        }
        let a = stated.partition_point(|p| p.0 < station_m - self.half_window_m);
        let b = stated.partition_point(|p| p.0 <= station_m + self.half_window_m);
        let (mut sum, mut count) = (0.0, 0usize);
        for p in &stated[a..b] {
            if p.1.is_finite() {
                sum += p.1;
                count += 1;
            }
        }
        let floor = if count > 0 {
            sum / count as f64
        } else {
            let j = a.min(stated.len() - 1);
            stated[j].1
        };
        if floor.is_finite() {
            fitted_m.max(floor)
        } else {
            fitted_m
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_position_is_no_better_than_the_stated_sigma_around_it() {
        // Points every metre: σ 0.5 m up to 100 m, 2 m beyond; correlation length 10 m.
        let stated: Vec<(f64, f64)> = (0..200).map(|i| (i as f64, if i < 100 { 0.5 } else { 2.0 })).collect();
        let h = Honest { tau: 10.0, stated: Some(stated), half_window_m: 5.0 };
        assert_eq!(h.position_sigma_m(0.01, 50.0), 0.5);
        assert_eq!(h.position_sigma_m(0.01, 150.0), 2.0);
        // Across the change: the mean of the window (5 points of each).
        let at_edge = h.position_sigma_m(0.01, 99.5);
        assert!((at_edge - 1.25).abs() < 1e-12, "{at_edge}");
        // A fit less certain than the input keeps its own σ; beyond the points, the nearest.
        assert_eq!(h.position_sigma_m(3.0, 50.0), 3.0);
        assert_eq!(h.position_sigma_m(0.01, 500.0), 2.0);
        // Without stated σ's the fit's σ stands.
        let none = Honest { tau: 10.0, stated: None, half_window_m: 5.0 };
        assert_eq!(none.position_sigma_m(0.01, 50.0), 0.01);
    }
}
