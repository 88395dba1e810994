//! Error processes of the zoo's position series. Each takes its own random stream and
//! returns the errors at the given sample times or stations; the families add them to
//! the true positions.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// One standard normal draw.
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}

/// First-order Gauss–Markov (AR(1) at the sample times) errors of standard deviation
/// `sigma_m` and correlation time `tau_s`: `x_{k+1} = φ·x_k + σ·√(1 − φ²)·w_k`,
/// `φ = exp(−Δt/τ)`, started in the stationary distribution so that every sample has
/// σ. Uneven times (outages) are handled exactly; `tau_s = 0` gives white noise.
pub fn gauss_markov(times_s: &[f64], sigma_m: f64, tau_s: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut out = Vec::with_capacity(times_s.len());
    let mut x = sigma_m * normal(rng);
    for (k, t) in times_s.iter().enumerate() {
        if k > 0 {
            let dt = t - times_s[k - 1];
            let phi = if tau_s > 0.0 { (-dt / tau_s).exp() } else { 0.0 };
            x = phi * x + sigma_m * (1.0 - phi * phi).sqrt() * normal(rng);
        }
        out.push(x);
    }
    out
}

/// A multipath episode: a constant position jump for a while.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    /// Start time, s.
    pub start_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Easting jump, m.
    pub easting_m: f64,
    /// Northing jump, m.
    pub northing_m: f64,
}

/// `count` multipath jumps of 2–10 m (uniform, random direction) lasting 5–30 s,
/// starting uniformly in `[t0, t1 − 30 s]`.
pub fn multipath_jumps(t0_s: f64, t1_s: f64, count: usize, rng: &mut ChaCha8Rng) -> Vec<Jump> {
    (0..count)
        .map(|_| {
            let start_s = rng.random_range(t0_s..(t1_s - 30.0).max(t0_s + 1.0));
            let duration_s = rng.random_range(5.0..30.0);
            let size_m = rng.random_range(2.0..10.0);
            let dir = rng.random_range(0.0..std::f64::consts::TAU);
            Jump { start_s, duration_s, easting_m: size_m * dir.sin(), northing_m: size_m * dir.cos() }
        })
        .collect()
}

/// Lane wander: a lateral offset (m, positive to the left) that is a sum of three
/// sinusoids of wavelengths 50–300 m whose amplitudes add up to `amplitude_m`, so
/// that |offset| ≤ `amplitude_m` everywhere.
pub fn lane_wander(stations_m: &[f64], amplitude_m: f64, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
    let waves: Vec<(f64, f64, f64)> = (0..3)
        .map(|_| {
            (
                rng.random_range(0.2..1.0),
                rng.random_range(50.0..300.0),
                rng.random_range(0.0..std::f64::consts::TAU),
            )
        })
        .collect();
    let total: f64 = waves.iter().map(|w| w.0).sum();
    let offsets = stations_m
        .iter()
        .map(|s| {
            waves
                .iter()
                .map(|(w, l, p)| amplitude_m * w / total * (std::f64::consts::TAU * s / l + p).sin())
                .sum()
        })
        .collect();
    (offsets, waves.iter().map(|w| w.1).collect())
}

/// Lane changes of `width_m` (3.5 m), each a cosine ramp over 50–150 m, alternately to
/// the left and back, one every `every_m` or so along `[s0, s1]`. Returns the lateral
/// offset at each station (m, positive to the left) and the changes as
/// `(start station, ramp length)`.
pub fn lane_changes(
    stations_m: &[f64],
    s0_m: f64,
    s1_m: f64,
    width_m: f64,
    every_m: f64,
    rng: &mut ChaCha8Rng,
) -> (Vec<f64>, Vec<(f64, f64)>) {
    let mut changes = Vec::new();
    let mut s = s0_m + rng.random_range(0.3..1.0) * every_m;
    while s + 150.0 < s1_m {
        let len = rng.random_range(50.0..150.0);
        changes.push((s, len));
        s += len + rng.random_range(0.5..1.5) * every_m;
    }
    let offsets = stations_m
        .iter()
        .map(|&st| {
            changes
                .iter()
                .enumerate()
                .map(|(k, &(a, len))| {
                    let u = ((st - a) / len).clamp(0.0, 1.0);
                    let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                    sign * width_m * 0.5 * (1.0 - (std::f64::consts::PI * u).cos())
                })
                .sum()
        })
        .collect();
    (offsets, changes)
}

/// Sample standard deviation.
pub fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// Lag-1 autocorrelation of an evenly sampled series.
pub fn lag1_correlation(x: &[f64]) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let var: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
    let cov: f64 = x.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
    cov / var
}
