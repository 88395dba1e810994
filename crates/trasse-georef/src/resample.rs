//! Resampling of streams onto common epochs by linear interpolation (thesis eq. 6.2)
//! and exact integrals of the linearly interpolated signal between epochs (for rates
//! and accelerations that must be summed, not sampled).

use trasse_core::{Error, Result};

/// Checks that `times` are finite and strictly increasing; names the stream and index.
pub fn check_increasing(stream: &str, times: &[f64]) -> Result<()> {
    for (i, w) in times.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite()) {
            return Err(Error::invalid(format!("{stream} time"), format!("record {} is not finite", i + 1)));
        }
        if w[1] <= w[0] {
            return Err(Error::invalid(
                format!("{stream} time"),
                format!("record {} at {} s is not after record {} at {} s", i + 1, w[1], i, w[0]),
            ));
        }
    }
    Ok(())
}

/// Eq. 6.2: `x = x_i + (x_{i+1} − x_i)/(t_{i+1} − t_i)·(t − t_i)` for `t_i ≤ t ≤ t_{i+1}`;
/// `None` outside `[times[0], times[last]]`. `times` strictly increasing.
pub fn interpolate(times: &[f64], values: &[f64], t: f64) -> Option<f64> {
    interpolate_found(times, values, t, |times| times.partition_point(|&x| x <= t))
}

/// [`interpolate`] with `upper(times)` finding `times.partition_point(|&x| x <= t)`.
fn interpolate_found(
    times: &[f64],
    values: &[f64],
    t: f64,
    upper: impl FnOnce(&[f64]) -> usize,
) -> Option<f64> {
    let n = times.len().min(values.len());
    if n == 0 || !(t >= times[0] && t <= times[n - 1]) {
        return None;
    }
    let k = upper(&times[..n]).clamp(1, n.max(2) - 1);
    if n == 1 {
        return Some(values[0]);
    }
    Some(lerp(times[k - 1], values[k - 1], times[k], values[k], t))
}

/// A position in sorted `times` for a sequence of queries: each answer is the binary
/// search's, found by walking from the previous one — O(1) per query when the queries
/// move little (a window sliding along the epochs), exact for any order.
#[derive(Debug, Clone, Copy, Default)]
pub struct Walk {
    k: usize,
}

impl Walk {
    /// `times.partition_point(|&x| x <= t)` for sorted `times` and a non-NaN `t`.
    pub fn upper(&mut self, times: &[f64], t: f64) -> usize {
        self.partition_point(times, |x| x <= t)
    }

    /// `times.partition_point(|&x| x < t)` for sorted `times` and a non-NaN `t`.
    pub fn lower(&mut self, times: &[f64], t: f64) -> usize {
        self.partition_point(times, |x| x < t)
    }

    /// `times.partition_point(before)`, walked from the last answer (`before` true on
    /// a prefix of `times`).
    fn partition_point(&mut self, times: &[f64], before: impl Fn(f64) -> bool) -> usize {
        let mut k = self.k.min(times.len());
        while k > 0 && !before(times[k - 1]) {
            k -= 1;
        }
        while k < times.len() && before(times[k]) {
            k += 1;
        }
        self.k = k;
        k
    }

    /// [`interpolate`], its search walked.
    pub fn interpolate(&mut self, times: &[f64], values: &[f64], t: f64) -> Option<f64> {
        interpolate_found(times, values, t, |times| self.upper(times, t))
    }
}

fn lerp(t0: f64, x0: f64, t1: f64, x1: f64, t: f64) -> f64 {
    x0 + (x1 - x0) / (t1 - t0) * (t - t0)
}

/// Eq. 6.2 at every epoch (epochs sorted ascending); `NaN` outside the stream's span.
/// One merge pass, O(n + m).
pub fn resample(times: &[f64], values: &[f64], epochs: &[f64]) -> Vec<f64> {
    let n = times.len().min(values.len());
    let mut out = Vec::with_capacity(epochs.len());
    let mut k = 1usize;
    for &t in epochs {
        if n < 2 || !(t >= times[0] && t <= times[n - 1]) {
            out.push(if n == 1 && t == times[0] { values[0] } else { f64::NAN });
            continue;
        }
        while k < n - 1 && times[k] < t {
            k += 1;
        }
        while k > 1 && times[k - 1] > t {
            k -= 1;
        }
        out.push(lerp(times[k - 1], values[k - 1], times[k], values[k], t));
    }
    out
}

/// The integral `∫_{times[0]}^{epoch} x(t) dt` of the linearly interpolated signal at
/// every epoch (sorted ascending), exact for the piecewise-linear signal; `NaN` outside
/// the stream's span. Differences of consecutive outputs are the interval integrals
/// (e.g. heading change from a rate, speed change from an acceleration).
pub fn integral_at(times: &[f64], values: &[f64], epochs: &[f64]) -> Vec<f64> {
    let n = times.len().min(values.len());
    let [out] = integrals_at(&times[..n], |k| [values[k]], epochs);
    out
}

/// [`integral_at`] of `C` signals sampled at the same `times`, `values(k)` giving their
/// samples at `times[k]`: one walk over the samples for all of them, and no copy of
/// each signal into a slice of its own (the IMU's 360 000 samples of a 60-minute drive).
/// Every signal's arithmetic is [`integral_at`]'s.
pub fn integrals_at<const C: usize>(
    times: &[f64],
    values: impl Fn(usize) -> [f64; C],
    epochs: &[f64],
) -> [Vec<f64>; C] {
    let n = times.len();
    let mut out: [Vec<f64>; C] = std::array::from_fn(|_| Vec::with_capacity(epochs.len()));
    if n < 2 {
        for o in &mut out {
            o.resize(epochs.len(), f64::NAN);
        }
        return out;
    }
    let mut k = 0usize; // current segment [k, k+1]
    let mut acc = [0.0; C]; // integrals up to times[k]
    let (mut v0, mut v1) = (values(0), values(1)); // the samples at k and k + 1
    for &t in epochs {
        if !(t >= times[0] && t <= times[n - 1]) {
            for o in &mut out {
                o.push(f64::NAN);
            }
            continue;
        }
        if t < times[k] {
            // Epochs went backwards (not expected): restart the running sums.
            k = 0;
            acc = [0.0; C];
            (v0, v1) = (values(0), values(1));
        }
        while k + 1 < n - 1 && times[k + 1] <= t {
            let dt = times[k + 1] - times[k];
            for c in 0..C {
                acc[c] += 0.5 * (v0[c] + v1[c]) * dt;
            }
            k += 1;
            (v0, v1) = (v1, values(k + 1));
        }
        let h = times[k + 1] - times[k];
        let tau = t - times[k];
        for c in 0..C {
            let slope = (v1[c] - v0[c]) / h;
            out[c].push(acc[c] + v0[c] * tau + 0.5 * slope * tau * tau);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_eq_6_2() {
        let t = [0.0, 1.0, 3.0];
        let x = [0.0, 10.0, 30.0 + 10.0];
        assert_eq!(interpolate(&t, &x, 0.5), Some(5.0));
        assert_eq!(interpolate(&t, &x, 2.0), Some(25.0));
        assert_eq!(interpolate(&t, &x, 3.0), Some(40.0));
        assert_eq!(interpolate(&t, &x, 3.1), None);
        let r = resample(&t, &x, &[-1.0, 0.0, 0.25, 2.5, 3.0]);
        assert!(r[0].is_nan());
        assert_eq!(&r[1..], &[0.0, 2.5, 32.5, 40.0]);
    }

    #[test]
    fn integral_of_linear_signal_is_exact() {
        // x(t) = 2 + 3t sampled at uneven times: ∫0^T = 2T + 1.5T².
        let times: Vec<f64> = (0..50).map(|i| (i as f64) * 0.1 + 0.003 * ((i * 7) % 5) as f64).collect();
        let values: Vec<f64> = times.iter().map(|t| 2.0 + 3.0 * t).collect();
        let epochs = [0.0, 0.55, 1.234, 3.0, 4.9];
        let got = integral_at(&times, &values, &epochs);
        for (e, g) in epochs.iter().zip(got) {
            let want = 2.0 * e + 1.5 * e * e;
            assert!((g - want).abs() < 1e-12, "{e}: {g} vs {want}");
        }
    }

    #[test]
    fn walked_searches_are_the_binary_searches() {
        let times = [0.0, 0.5, 0.5, 1.0, 2.0, 2.0, 2.0, 3.5];
        let values: Vec<f64> = times.iter().map(|t| t * t - 1.0).collect();
        let mut w = Walk::default();
        // Forward, backward, repeated and outside queries.
        for t in [-1.0, 0.0, 0.2, 0.5, 0.5, 0.7, 2.0, 3.0, 3.5, 9.0, 0.5, -3.0, 2.0, 1.0, 1.0, 3.4] {
            assert_eq!(w.upper(&times, t), times.partition_point(|&x| x <= t), "upper {t}");
            assert_eq!(w.lower(&times, t), times.partition_point(|&x| x < t), "lower {t}");
            let (a, b) = (w.interpolate(&times, &values, t), interpolate(&times, &values, t));
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "interpolate {t}");
        }
        assert_eq!(Walk::default().upper(&[], 1.0), 0);
        assert_eq!(Walk::default().interpolate(&[1.0], &[4.0], 1.0), Some(4.0));
    }

    #[test]
    fn integrals_of_several_signals_are_each_ones_integral() {
        let times: Vec<f64> = (0..300).map(|i| (i as f64) * 0.01 + 1e-4 * ((i * 13) % 7) as f64).collect();
        let a: Vec<f64> = times.iter().map(|t| (3.0 * t).sin()).collect();
        let b: Vec<f64> = times.iter().map(|t| 1.0 / (1.0 + t)).collect();
        // Inside, outside, on a sample, and once backwards.
        let epochs = [-0.5, 0.0, 0.333, 0.7, 1.5, 1.5, 2.98, 5.0, 1.0, 2.0];
        let [ia, ib] = integrals_at(&times, |k| [a[k], b[k]], &epochs);
        let same = |x: &[f64], y: &[f64]| x.iter().map(|v| v.to_bits()).eq(y.iter().map(|v| v.to_bits()));
        assert!(same(&ia, &integral_at(&times, &a, &epochs)));
        assert!(same(&ib, &integral_at(&times, &b, &epochs)));
        assert!(ia[0].is_nan() && ia[7].is_nan() && ia[1] == 0.0);
    }

    #[test]
    fn time_order_errors_name_the_record() {
        assert!(check_increasing("imu", &[0.0, 1.0, 2.0]).is_ok());
        let e = check_increasing("imu", &[0.0, 1.0, 1.0]).unwrap_err().to_string();
        assert!(e.contains("record 2"), "{e}");
    }
}
