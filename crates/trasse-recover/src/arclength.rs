//! Arc-length re-parameterisation of a position time series (thesis §4.5,
//! eq. 4.66–4.72) and the clean-up that makes it well defined: stops (speed ≈ 0)
//! give clusters of (nearly) duplicated positions whose chord lengths would be noise,
//! so each cluster becomes one point with the summed weight.

/// Positions after merging stationary clusters, in drive order.
#[derive(Debug, Clone, PartialEq)]
pub struct Cleaned {
    /// Easting relative to the origin of the series, m.
    pub e: Vec<f64>,
    /// Northing relative to the origin, m.
    pub n: Vec<f64>,
    /// Height (mean of the cluster), m; `NaN` when unknown.
    pub h: Vec<f64>,
    /// Weight `Σ 1/σ²` of the merged epochs (σ in m; 1 per epoch when σ is unknown).
    pub w: Vec<f64>,
    /// Index of the first original epoch of each cluster.
    pub first_index: Vec<usize>,
}

/// Merges consecutive epochs closer than `min_step_m` to the first epoch of their
/// cluster, and epochs whose known speed is below `stop_speed_mps`, into their mean.
/// Non-finite positions are dropped. `sigma_m` is the horizontal σ per epoch.
pub fn merge_stationary(
    e: &[f64],
    n: &[f64],
    h: Option<&[f64]>,
    sigma_m: Option<&[f64]>,
    speed_mps: Option<&[f64]>,
    min_step_m: f64,
    stop_speed_mps: f64,
) -> Cleaned {
    let mut out = Cleaned { e: vec![], n: vec![], h: vec![], w: vec![], first_index: vec![] };
    // Running cluster: anchor position and weighted sums.
    let mut anchor: Option<(f64, f64)> = None;
    let mut prev_stopped = false;
    let (mut se, mut sn, mut sh, mut sw, mut shw, mut first) = (0.0, 0.0, 0.0, 0.0, 0.0, 0usize);
    let flush = |out: &mut Cleaned, se: f64, sn: f64, sh: f64, shw: f64, sw: f64, first: usize| {
        out.e.push(se / sw);
        out.n.push(sn / sw);
        out.h.push(if shw > 0.0 { sh / shw } else { f64::NAN });
        out.w.push(sw);
        out.first_index.push(first);
    };
    for i in 0..e.len().min(n.len()) {
        if !e[i].is_finite() || !n[i].is_finite() {
            continue;
        }
        let s = sigma_m.map(|s| s[i]).filter(|s| s.is_finite() && *s > 0.0);
        let wi = s.map(|s| 1.0 / (s * s)).unwrap_or(1.0);
        let hi = h.map(|h| h[i]).unwrap_or(f64::NAN);
        let stopped = speed_mps.map(|v| v[i]).is_some_and(|v| v.is_finite() && v.abs() < stop_speed_mps);
        // A stop's epochs join the cluster that its first stopped epoch opened.
        let join = anchor
            .is_some_and(|(ae, an)| (stopped && prev_stopped) || (e[i] - ae).hypot(n[i] - an) < min_step_m);
        prev_stopped = stopped;
        if !join {
            if anchor.is_some() {
                flush(&mut out, se, sn, sh, shw, sw, first);
            }
            anchor = Some((e[i], n[i]));
            (se, sn, sh, sw, shw, first) = (0.0, 0.0, 0.0, 0.0, 0.0, i);
        }
        se += wi * e[i];
        sn += wi * n[i];
        sw += wi;
        if hi.is_finite() {
            sh += wi * hi;
            shw += wi;
        }
    }
    if anchor.is_some() {
        flush(&mut out, se, sn, sh, shw, sw, first);
    }
    out
}

/// Cumulative chord length from the first point (eq. 4.68): `sᵢ = Σ √(Δxⱼ² + Δyⱼ²)`.
pub fn chord_stations(e: &[f64], n: &[f64]) -> Vec<f64> {
    let mut s = Vec::with_capacity(e.len());
    let mut acc = 0.0;
    for i in 0..e.len() {
        if i > 0 {
            acc += (e[i] - e[i - 1]).hypot(n[i] - n[i - 1]);
        }
        s.push(acc);
    }
    s
}

/// Inverse of a non-decreasing cumulative length `cum(param)` at the `targets`
/// (eq. 4.70–4.71): the parameter `t̃ = tᵢ + (L − L(tᵢ))/(L(tᵢ₊₁) − L(tᵢ))·(tᵢ₊₁ − tᵢ)`
/// on the interval holding each target. Targets must be sorted; O(n + m) by a merge
/// walk (the thesis uses bisection per target, with the same result).
#[cfg(test)] // the pipeline no longer calls it; the tests check against it
pub fn invert_cumulative(cum: &[f64], param: &[f64], targets: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(targets.len());
    let mut i = 0;
    let last = cum.len().saturating_sub(1);
    for &l in targets {
        while i + 1 < last && cum[i + 1] < l {
            i += 1;
        }
        if last == 0 {
            out.push(param[0]);
            continue;
        }
        let span = cum[i + 1] - cum[i];
        let f = if span > 0.0 { (l - cum[i]) / span } else { 0.0 };
        out.push(param[i] + f * (param[i + 1] - param[i]));
    }
    out
}

/// Equally spaced stations `0, Δ, 2Δ, …` up to `total_m` (eq. 4.69) and the last one.
#[cfg(test)] // the pipeline no longer calls it; the tests check against it
pub fn uniform_stations(total_m: f64, step_m: f64) -> Vec<f64> {
    let m = (total_m / step_m).floor() as usize;
    let mut v: Vec<f64> = (0..=m).map(|k| k as f64 * step_m).collect();
    if total_m - v[m] > 1e-9 * step_m.max(1.0) {
        v.push(total_m);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chord_length_of_a_sampled_circle() {
        // 10 m arc steps on R = 500 m: chord = 2R·sin(5/R), a 6.7e-6 relative shortfall.
        let r = 500.0;
        let pts: Vec<(f64, f64)> =
            (0..=100).map(|i| i as f64 * 10.0 / r).map(|a| (r * a.sin(), r * (1.0 - a.cos()))).collect();
        let e: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let n: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let s = chord_stations(&e, &n);
        let expect = 100.0 * 2.0 * r * (5.0 / r).sin();
        assert!((s[100] - expect).abs() < 1e-9, "{} vs {expect}", s[100]);
    }

    #[test]
    fn stops_collapse_to_one_point_and_keep_order() {
        let e = [0.0, 1.0, 2.0, 2.01, 1.99, 2.0, 3.0, 4.0];
        let n = [0.0; 8];
        let c = merge_stationary(&e, &n, None, None, None, 0.1, 0.2);
        assert_eq!(c.e.len(), 5);
        assert!((c.e[2] - 2.0).abs() < 1e-12 && c.w[2] == 4.0);
        assert_eq!(c.first_index, vec![0, 1, 2, 6, 7]);
        // Speed says stopped even though the positions jitter by more than min_step.
        let e = [0.0, 1.0, 1.3, 0.7, 2.0];
        let v = [1.0, 0.0, 0.0, 0.0, 1.0];
        let c = merge_stationary(&e, &[0.0; 5], None, None, Some(&v), 0.1, 0.2);
        assert_eq!(c.e.len(), 3);
        assert!((c.e[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn inversion_of_cumulative_length_is_linear_within_intervals() {
        let cum = [0.0, 10.0, 10.0, 30.0];
        let t = [0.0, 1.0, 2.0, 3.0];
        let r = invert_cumulative(&cum, &t, &[0.0, 5.0, 10.0, 20.0, 30.0]);
        assert_eq!(r, vec![0.0, 0.5, 1.0, 2.5, 3.0]);
        assert_eq!(uniform_stations(25.0, 10.0), vec![0.0, 10.0, 20.0, 25.0]);
    }
}
