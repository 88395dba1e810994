//! How many independent residuals a correlated series holds: the integrated
//! autocorrelation time with Sokal's automatic window.
//!
//! Least-squares σ's assume independent residuals. Positions of a fused GNSS/INS or a
//! dead-reckoned track err smoothly over tens to hundreds of metres, so the residuals
//! of a right model are correlated, and the white-noise covariance `σ₀²·(JᵀWJ)⁻¹`
//! understates every parameter's σ by about `√τ`, where
//! `τ = 1 + 2·Σₖ ρₖ` (the integrated autocorrelation time, in samples) is the factor
//! by which the variance of a mean of the series exceeds that of independent samples:
//! `n/τ` is the effective sample size. The sum is truncated at the smallest window
//! `M ≥ c·τ(M)` with `c = 5` (A. D. Sokal, *Monte Carlo Methods in Statistical
//! Mechanics: Foundations and New Algorithms*, Cargèse lectures 1996, §3; the same
//! rule as `emcee`'s `integrated_time`), which keeps the estimate's own noise small
//! without cutting off a real correlation.

/// Sokal's window constant `c`.
const WINDOW_C: f64 = 5.0;

/// Largest lag summed, samples: the estimate stays bounded (and O(n·lag)) on series
/// whose correlation never dies out (a random walk).
const MAX_LAG: usize = 2000;

/// Products per lag at most: longer series are sampled with a stride (the lag
/// products of a stationary series are estimated as well from a subset).
const MAX_TERMS: usize = 50_000;

/// Integrated autocorrelation time `τ ≥ 1` (in samples) of the series `r` (its mean
/// removed), with Sokal's automatic window; 1 for fewer than 8 samples or a series
/// without variance.
pub(crate) fn integrated_autocorrelation_time(r: &[f64]) -> f64 {
    let n = r.len();
    if n < 8 {
        return 1.0;
    }
    let mean = r.iter().sum::<f64>() / n as f64;
    let x: Vec<f64> = r.iter().map(|v| v - mean).collect();
    let c0 = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
    if !c0.is_finite() || c0 <= 0.0 {
        return 1.0;
    }
    let max_lag = MAX_LAG.min(n / 4).max(1);
    let stride = n.div_ceil(MAX_TERMS).max(1);
    let mut tau = 1.0;
    for k in 1..=max_lag {
        let (mut sum, mut count) = (0.0, 0usize);
        let mut j = 0;
        while j + k < n {
            sum += x[j] * x[j + k];
            count += 1;
            j += stride;
        }
        if count == 0 {
            break;
        }
        tau += 2.0 * sum / count as f64 / c0;
        if k as f64 >= WINDOW_C * tau {
            break;
        }
    }
    tau.clamp(1.0, max_lag as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// AR(1) series `xⱼ = ρ·xⱼ₋₁ + eⱼ` from a deterministic generator.
    fn ar1(rho: f64, n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let mut uniform = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let mut x = 0.0;
        (0..n)
            .map(|_| {
                // Box–Muller.
                let e = (-2.0 * uniform().ln()).sqrt() * (std::f64::consts::TAU * uniform()).cos();
                x = rho * x + e;
                x
            })
            .collect()
    }

    #[test]
    fn white_noise_has_tau_one_ar1_has_its_known_tau() {
        let white = ar1(0.0, 20_000, 3);
        let t = integrated_autocorrelation_time(&white);
        assert!((t - 1.0).abs() < 0.1, "white: τ {t}");
        // AR(1): τ = (1 + ρ)/(1 − ρ) = 9 for ρ = 0.8, 39 for ρ = 0.95.
        for (rho, want) in [(0.8, 9.0), (0.95, 39.0)] {
            let t = integrated_autocorrelation_time(&ar1(rho, 200_000, 5));
            assert!((t / want - 1.0).abs() < 0.15, "ρ {rho}: τ {t}, want {want}");
        }
        assert_eq!(integrated_autocorrelation_time(&[1.0; 50]), 1.0);
        assert_eq!(integrated_autocorrelation_time(&[1.0, 2.0]), 1.0);
    }
}
