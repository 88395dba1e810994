//! PC → GPS time of the IMU: `T_gps = T_pc + a0 + a1·T_pc + a2·T_pc²`
//! (drive-formats.md, MOTION section; the thesis synchronises the MotionPak PC clock
//! through the Applanix event inputs the same way, §6.2). The coefficients are fitted
//! by least squares to the sync pulses — pulse k of `MPEVENT` (PC time) is event
//! number k of the configured `POSEVENT` channel (GPS time) — or given in drive.toml.

use serde::Serialize;
use trasse_core::error::{Error, Result};
use trasse_core::stream::{ImuSample, PosEvent};

/// Where the coefficients came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitSource {
    /// Least squares over paired MPEVENT/POSEVENT pulses.
    Events,
    /// `[sync] imu_a0/a1/a2` of drive.toml.
    Manifest,
}

/// The fitted (or given) clock model and how well the pulses agree with it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimeFit {
    /// `[a0 (s), a1 (s/s), a2 (1/s)]` of `T_gps = T_pc + a0 + a1·T_pc + a2·T_pc²`.
    pub coefficients: [f64; 3],
    /// Where they came from.
    pub source: FitSource,
    /// POSEVENT channel the pulses were paired with, when events were used.
    pub channel: Option<u8>,
    /// Number of paired pulses.
    pub pairs: usize,
    /// Pulses that found no event of that number (or events without a pulse).
    pub unpaired: usize,
    /// Residual `T_gps,event − model(T_pc)` of each pair, s.
    #[serde(skip)]
    pub residuals_s: Vec<f64>,
    /// RMS of the residuals, s (`None` without pairs).
    pub residual_rms_s: Option<f64>,
    /// Largest absolute residual, s.
    pub residual_max_abs_s: Option<f64>,
}

impl TimeFit {
    /// GPS time of a PC time.
    #[inline]
    pub fn to_gps(&self, pc_time_s: f64) -> f64 {
        let [a0, a1, a2] = self.coefficients;
        pc_time_s + a0 + pc_time_s * (a1 + a2 * pc_time_s)
    }

    /// Sets `time_s` of every sample from its `pc_time_s`.
    pub fn apply(&self, samples: &mut [ImuSample]) {
        for s in samples {
            s.time_s = self.to_gps(s.pc_time_s);
        }
    }

    /// Given coefficients, with the residuals of whatever pairs there are.
    pub fn given(coefficients: [f64; 3], pairs: &[(f64, f64)]) -> Self {
        Self::with_residuals(coefficients, FitSource::Manifest, pairs)
    }

    fn with_residuals(coefficients: [f64; 3], source: FitSource, pairs: &[(f64, f64)]) -> Self {
        let mut fit = TimeFit {
            coefficients,
            source,
            channel: None,
            pairs: pairs.len(),
            unpaired: 0,
            residuals_s: Vec::new(),
            residual_rms_s: None,
            residual_max_abs_s: None,
        };
        fit.set_residuals(pairs);
        fit
    }

    fn set_residuals(&mut self, pairs: &[(f64, f64)]) {
        self.residuals_s = pairs.iter().map(|&(pc, gps)| gps - self.to_gps(pc)).collect();
        if !self.residuals_s.is_empty() {
            let n = self.residuals_s.len() as f64;
            self.residual_rms_s = Some((self.residuals_s.iter().map(|r| r * r).sum::<f64>() / n).sqrt());
            self.residual_max_abs_s = Some(self.residuals_s.iter().fold(0.0f64, |m, r| m.max(r.abs())));
        }
    }
}

/// Pairs pulse k (1-based, PC time) with the event numbered k (GPS time); returns the
/// pairs and how many pulses or events stayed unpaired.
pub fn pair_events(pulses_pc_s: &[f64], events: &[PosEvent]) -> (Vec<(f64, f64)>, usize) {
    let mut pairs = Vec::with_capacity(pulses_pc_s.len().min(events.len()));
    for e in events {
        if let Some(&pc) = usize::try_from(e.number).ok().and_then(|k| pulses_pc_s.get(k.wrapping_sub(1))) {
            pairs.push((pc, e.time_s));
        }
    }
    let unpaired = (pulses_pc_s.len() - pairs.len()) + (events.len() - pairs.len());
    (pairs, unpaired)
}

/// Least-squares fit of `T_gps − T_pc = a0 + a1·T_pc + a2·T_pc²` to `(pc, gps)` pairs.
/// Degree drops to linear with 2 pairs (or when the PC times span too little to
/// separate the quadratic term) and to an offset with 1 pair.
pub fn fit_time(pairs: &[(f64, f64)]) -> Result<TimeFit> {
    if pairs.is_empty() {
        return Err(Error::invalid("IMU time fit", "no paired sync pulses (MPEVENT ↔ POSEVENT)"));
    }
    if pairs.iter().any(|(p, g)| !p.is_finite() || !g.is_finite()) {
        return Err(Error::invalid("IMU time fit", "a sync pulse time is not finite"));
    }
    // Scale T_pc to u = T_pc/s ∈ [−1, 1] so the normal equations stay well conditioned.
    let s = pairs.iter().fold(0.0f64, |m, p| m.max(p.0.abs())).max(1e-9);
    let mut degree = pairs.len().min(3) - 1;
    let b = loop {
        match solve_normal(pairs, s, degree) {
            Some(b) => break b,
            None if degree > 0 => degree -= 1,
            None => return Err(Error::invalid("IMU time fit", "singular system")),
        }
    };
    Ok(TimeFit::with_residuals([b[0], b[1] / s, b[2] / (s * s)], FitSource::Events, pairs))
}

/// Normal equations of the polynomial of `degree` in `u = pc/s`, solved by Gaussian
/// elimination with partial pivoting; `None` when (nearly) singular.
fn solve_normal(pairs: &[(f64, f64)], s: f64, degree: usize) -> Option<[f64; 3]> {
    let m = degree + 1;
    let mut a = [[0.0f64; 4]; 3];
    for &(pc, gps) in pairs {
        let u = pc / s;
        let y = gps - pc;
        let basis = [1.0, u, u * u];
        for i in 0..m {
            for j in 0..m {
                a[i][j] += basis[i] * basis[j];
            }
            a[i][3] += basis[i] * y;
        }
    }
    let scale = a[0][0];
    for col in 0..m {
        let piv = (col..m).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() < 1e-10 * scale {
            return None;
        }
        a.swap(col, piv);
        let pivot_row = a[col];
        for (row, r) in a.iter_mut().enumerate().take(m) {
            if row != col {
                let f = r[col] / pivot_row[col];
                for (x, p) in r[col..].iter_mut().zip(&pivot_row[col..]) {
                    *x -= f * p;
                }
            }
        }
    }
    let mut b = [0.0; 3];
    for i in 0..m {
        b[i] = a[i][3] / a[i][i];
    }
    Some(b)
}

/// Fits the clock from the pulses and the configured channel, or — without a
/// configured channel — from whichever non-empty channel fits with the smaller RMS.
pub fn fit_from_events(
    pulses_pc_s: &[f64],
    channels: [&[PosEvent]; 2],
    channel: Option<u8>,
) -> Result<TimeFit> {
    let candidates: Vec<u8> = match channel {
        Some(c @ (1 | 2)) => vec![c],
        Some(c) => return Err(Error::invalid("[sync] pos_event_channel", format!("{c} is not 1 or 2"))),
        None => (1..=2u8).filter(|c| !channels[usize::from(*c) - 1].is_empty()).collect(),
    };
    let mut best: Option<TimeFit> = None;
    let mut last_err = None;
    for c in candidates {
        let (pairs, unpaired) = pair_events(pulses_pc_s, channels[usize::from(c) - 1]);
        match fit_time(&pairs) {
            Ok(mut f) => {
                f.channel = Some(c);
                f.unpaired = unpaired;
                let better = best.as_ref().is_none_or(|b| {
                    f.residual_rms_s.unwrap_or(f64::INFINITY) < b.residual_rms_s.unwrap_or(f64::INFINITY)
                });
                if better {
                    best = Some(f);
                }
            }
            Err(e) => last_err = Some(e),
        }
    }
    best.ok_or_else(|| {
        last_err
            .unwrap_or_else(|| Error::invalid("IMU time fit", "the POSEVENT file has no events to pair with"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_clock_is_recovered_exactly() {
        let a = [315_970.25, 2.0e-5, -3.0e-10];
        let pairs: Vec<(f64, f64)> = (0..50)
            .map(|k| {
                let pc = 0.5 + 20.0 * k as f64;
                (pc, pc + a[0] + a[1] * pc + a[2] * pc * pc)
            })
            .collect();
        let f = fit_time(&pairs).unwrap();
        assert!((f.coefficients[0] - a[0]).abs() < 1e-7, "{:?}", f.coefficients);
        assert!((f.coefficients[1] - a[1]).abs() < 1e-11);
        assert!((f.coefficients[2] - a[2]).abs() < 1e-14);
        assert!(f.residual_max_abs_s.unwrap() < 1e-7);
    }

    #[test]
    fn pairing_is_by_event_number_and_degree_drops_with_few_pairs() {
        let pulses = [10.0, 20.0, 30.0];
        let events = [PosEvent { time_s: 1010.0, number: 1 }, PosEvent { time_s: 1030.0, number: 3 }];
        let (pairs, unpaired) = pair_events(&pulses, &events);
        assert_eq!((pairs, unpaired), (vec![(10.0, 1010.0), (30.0, 1030.0)], 1));
        let f = fit_from_events(&pulses, [&[], &events], None).unwrap();
        assert_eq!((f.channel, f.pairs), (Some(2), 2));
        assert!((f.to_gps(20.0) - 1020.0).abs() < 1e-9);
        let one = fit_time(&[(5.0, 105.0)]).unwrap();
        assert_eq!(one.coefficients, [100.0, 0.0, 0.0]);
        assert!(fit_time(&[]).is_err());
        assert!(fit_from_events(&pulses, [&events, &[]], Some(3)).is_err());
    }

    #[test]
    fn residuals_show_a_bad_pulse() {
        let mut pairs: Vec<(f64, f64)> = (0..20).map(|k| (k as f64, k as f64 + 100.0)).collect();
        pairs[7].1 += 0.01;
        let f = fit_time(&pairs).unwrap();
        assert!(f.residual_max_abs_s.unwrap() > 0.008 && f.residual_rms_s.unwrap() > 0.001);
    }
}
