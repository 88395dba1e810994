//! Initial position and heading: the dead-reckoned path of the first few hundred metres
//! (heading from 0) rotated and shifted onto the GNSS fixes by least squares (2-D
//! Procrustes without scale), so that the filter starts within a degree or so.

use crate::gnss::GnssMeasurement;
use serde::Serialize;

/// The start of the drive in the grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InitialAlignment {
    /// Easting at the first epoch, m.
    pub easting_m: f64,
    /// Northing at the first epoch, m.
    pub northing_m: f64,
    /// Grid heading at the first epoch, rad.
    pub grid_heading_rad: f64,
    /// 1σ of that heading, rad.
    pub heading_sigma_rad: f64,
    /// RMS of the fit residuals, m.
    pub residual_rms_m: f64,
    /// Fixes used.
    pub fixes: usize,
    /// Dead-reckoned distance the fit spans, m.
    pub distance_m: f64,
}

/// Fits the first `fit_distance_m` of the dead-reckoned path (`ground_m`, `dpsi_rad` per
/// interval; grid scale ≈ 1 is good enough here) to the fixes. `None` when the fixes
/// in reach span less than 20 m of path.
pub fn align_to_gnss(
    epochs_s: &[f64],
    ground_m: &[f64],
    dpsi_rad: &[f64],
    meas: &[GnssMeasurement],
    fit_distance_m: f64,
) -> Option<InitialAlignment> {
    let n = epochs_s.len();
    if n < 2 || meas.is_empty() {
        return None;
    }
    // Dead reckoning from heading 0 in complex form z = N + iE (azimuth = arg z).
    let mut zn = vec![0.0; n];
    let mut ze = vec![0.0; n];
    let mut dist = vec![0.0; n];
    let mut psi = 0.0;
    for i in 0..n - 1 {
        let pm = psi + 0.5 * dpsi_rad[i];
        zn[i + 1] = zn[i] + ground_m[i] * pm.cos();
        ze[i + 1] = ze[i] + ground_m[i] * pm.sin();
        dist[i + 1] = dist[i] + ground_m[i].abs();
        psi += dpsi_rad[i];
    }
    let mut pairs: Vec<Pair> = Vec::new();
    let mut k = 0usize;
    for m in meas {
        if m.time_s < epochs_s[0] || m.time_s > epochs_s[n - 1] {
            continue;
        }
        while k + 2 < n && epochs_s[k + 1] < m.time_s {
            k += 1;
        }
        let w = ((m.time_s - epochs_s[k]) / (epochs_s[k + 1] - epochs_s[k])).clamp(0.0, 1.0);
        let d = dist[k] + w * (dist[k + 1] - dist[k]);
        if d > fit_distance_m && pairs.len() >= 5 {
            break;
        }
        let p = [zn[k] + w * (zn[k + 1] - zn[k]), ze[k] + w * (ze[k + 1] - ze[k])];
        pairs.push((p, [m.northing_m, m.easting_m]));
    }
    let mut fit = procrustes(&pairs)?;
    // One round of outlier removal (3× the median residual, at least 3 m).
    let mut res: Vec<f64> = pairs.iter().map(|(p, g)| residual(&fit, p, g)).collect();
    let mut sorted = res.clone();
    sorted.sort_by(f64::total_cmp);
    let limit = (3.0 * sorted[sorted.len() / 2]).max(3.0);
    let kept: Vec<_> = pairs.iter().zip(&res).filter(|(_, r)| **r <= limit).map(|(p, _)| *p).collect();
    if kept.len() >= 3 && kept.len() < pairs.len() {
        fit = procrustes(&kept)?;
        res = kept.iter().map(|(p, g)| residual(&fit, p, g)).collect();
    }
    let rms = (res.iter().map(|r| r * r).sum::<f64>() / res.len() as f64).sqrt();
    Some(InitialAlignment {
        easting_m: fit.t[1],
        northing_m: fit.t[0],
        grid_heading_rad: fit.angle,
        heading_sigma_rad: (rms.max(1.0) * 2.0 / fit.spread_m).max(0.2f64.to_radians()),
        residual_rms_m: rms,
        fixes: res.len(),
        distance_m: pairs.last().map_or(0.0, |_| dist[k.min(n - 1)]),
    })
}

/// A dead-reckoned point and its fix, both `[N, E]`.
type Pair = ([f64; 2], [f64; 2]);

struct Fit {
    angle: f64,
    t: [f64; 2],
    spread_m: f64,
}

fn residual(f: &Fit, p: &[f64; 2], g: &[f64; 2]) -> f64 {
    let (s, c) = f.angle.sin_cos();
    let rn = c * p[0] - s * p[1] + f.t[0];
    let re = s * p[0] + c * p[1] + f.t[1];
    (rn - g[0]).hypot(re - g[1])
}

/// `g ≈ e^{iθ}·p + t` in the least-squares sense (complex numbers `N + iE`).
fn procrustes(pairs: &[Pair]) -> Option<Fit> {
    let n = pairs.len() as f64;
    if pairs.len() < 3 {
        return None;
    }
    let mean = |sel: fn(&Pair) -> [f64; 2]| {
        let s = pairs.iter().map(sel).fold([0.0, 0.0], |a, b| [a[0] + b[0], a[1] + b[1]]);
        [s[0] / n, s[1] / n]
    };
    let pm = mean(|x| x.0);
    let gm = mean(|x| x.1);
    let (mut re, mut im, mut spread) = (0.0, 0.0, 0.0);
    for (p, g) in pairs {
        let (a, b) = (p[0] - pm[0], p[1] - pm[1]);
        let (c, d) = (g[0] - gm[0], g[1] - gm[1]);
        // conj(a + ib)·(c + id)
        re += a * c + b * d;
        im += a * d - b * c;
        spread += a * a + b * b;
    }
    let spread_m = (spread / n).sqrt();
    if spread_m < 10.0 {
        return None;
    }
    let angle = im.atan2(re);
    let (s, c) = angle.sin_cos();
    let t = [gm[0] - (c * pm[0] - s * pm[1]), gm[1] - (s * pm[0] + c * pm[1])];
    Some(Fit { angle, t, spread_m })
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::stream::FixQuality;

    #[test]
    fn straight_line_alignment_recovers_heading_and_start() {
        // 10 m/s along grid azimuth 60° from (1000, 2000), with ±0.5 m fix noise pattern.
        let epochs: Vec<f64> = (0..=600).map(|i| i as f64 * 0.1).collect();
        let ground = vec![1.0; 600];
        let dpsi = vec![0.0; 600];
        let az = 60f64.to_radians();
        let model = crate::gnss::GnssTuning::default().autonomous;
        let meas: Vec<GnssMeasurement> = (0..60)
            .map(|j| {
                let t = j as f64;
                let wiggle = if j % 2 == 0 { 0.5 } else { -0.5 };
                GnssMeasurement {
                    time_s: t,
                    easting_m: 1000.0 + 10.0 * t * az.sin() + wiggle,
                    northing_m: 2000.0 + 10.0 * t * az.cos() - wiggle,
                    height_m: 0.0,
                    white_sigma_m: 0.5,
                    model,
                    quality: FixQuality::Autonomous,
                    speed_mps: 10.0,
                    course_rad: az,
                }
            })
            .collect();
        let a = align_to_gnss(&epochs, &ground, &dpsi, &meas, 300.0).unwrap();
        assert!((a.grid_heading_rad - az).abs() < 0.2f64.to_radians(), "{}", a.grid_heading_rad.to_degrees());
        assert!((a.easting_m - 1000.0).abs() < 0.5 && (a.northing_m - 2000.0).abs() < 0.5, "{a:?}");
        assert!(a.fixes >= 30);
    }
}
