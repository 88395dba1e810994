//! ABS wheel pulses → per-interval pulse differences, wheel distances (eq. 6.5),
//! the rear-axle distance, the differential-odometry heading change (eq. 3.8) and the
//! stationary periods (no wheel moves).

use crate::van::VanProfile;
use serde::Serialize;
use trasse_core::stream::{wheel, AbsRecord};
use trasse_core::trajectory::MAX_ROAD_SPEED_MPS;
use trasse_core::{Error, Result};

/// The ABS stream as intervals between consecutive records.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelIntervals {
    /// Record times `t_0 … t_n`, GPS s (the common epochs of georeferencing).
    pub epochs_s: Vec<f64>,
    /// Pulse differences of interval `i` (from `t_i` to `t_{i+1}`), `[fr, fl, br, bl]`,
    /// negative when the van drives backwards.
    pub pulses: Vec<[f64; 4]>,
}

impl WheelIntervals {
    /// Number of intervals.
    pub fn len(&self) -> usize {
        self.pulses.len()
    }
    /// Whether there is no interval.
    pub fn is_empty(&self) -> bool {
        self.pulses.is_empty()
    }
    /// Duration of interval `i`, s.
    pub fn dt_s(&self, i: usize) -> f64 {
        self.epochs_s[i + 1] - self.epochs_s[i]
    }
    /// Whether no wheel turned in interval `i`.
    pub fn is_still(&self, i: usize) -> bool {
        self.pulses[i].iter().all(|p| *p == 0.0)
    }
}

/// Pulse differences `(p_i − p_{i−1}) mod M` per wheel (drive-formats.md), signed by the
/// direction flag of the later record. An exact duplicate of the previous record (same
/// time, same counters) is dropped; anything else out of time order is an error naming
/// the record.
pub fn wheel_intervals(abs: &[AbsRecord], counter_modulus: u64) -> Result<WheelIntervals> {
    let deduped: Vec<AbsRecord>;
    let abs = if abs.windows(2).any(|w| w[1] == w[0]) {
        deduped =
            abs.iter().enumerate().filter(|(i, r)| *i == 0 || abs[i - 1] != **r).map(|(_, r)| *r).collect();
        &deduped[..]
    } else {
        abs
    };
    if abs.len() < 2 {
        return Err(Error::invalid("ABS stream", format!("needs at least 2 records, got {}", abs.len())));
    }
    let times: Vec<f64> = abs.iter().map(|r| r.time_s).collect();
    crate::resample::check_increasing("ABS", &times)?;
    let m = counter_modulus;
    let mut pulses = Vec::with_capacity(abs.len() - 1);
    for (i, w) in abs.windows(2).enumerate() {
        let mut p = [0.0; 4];
        for (k, pk) in p.iter_mut().enumerate() {
            let (a, b) = (w[0].counters[k] as u64, w[1].counters[k] as u64);
            if a >= m || b >= m {
                return Err(Error::invalid(
                    "ABS counter",
                    format!(
                        "record {} wheel {}: counter {} is not below the modulus {m}",
                        i + 1,
                        wheel::NAMES[k],
                        a.max(b)
                    ),
                ));
            }
            let d = (b + m - a) % m;
            *pk = if w[1].forward { d as f64 } else { -(d as f64) };
        }
        pulses.push(p);
    }
    Ok(WheelIntervals { epochs_s: times, pulses })
}

/// [`wheel_intervals`] checked against the van's nominal scale factors: an interval in
/// which a wheel would have run faster than [`MAX_ROAD_SPEED_MPS`] is an error naming
/// its GPS times, the wheel and the pulses. A wrong `counter_modulus` shows this way at
/// every wrap (a counter wrapping at 65 536 read with 2²⁰ counts 983 041 pulses too
/// many), so the error names the power of two the counters do wrap at when one explains
/// the jump.
pub fn checked_wheel_intervals(abs: &[AbsRecord], van: &VanProfile) -> Result<WheelIntervals> {
    let m = van.abs.counter_modulus;
    let iv = wheel_intervals(abs, m)?;
    let sf = crate::van::scale_factors(van);
    // One metre of slack keeps a pulse between two records microseconds apart from
    // reading as a speed.
    let limit_pulses = |i: usize, k: usize| (MAX_ROAD_SPEED_MPS * iv.dt_s(i) + 1.0) / sf[k];
    let too_fast = |i: usize| (0..4).find(|&k| iv.pulses[i][k].abs() > limit_pulses(i, k));
    let mut fast = (0..iv.len()).filter_map(|i| too_fast(i).map(|k| (i, k)));
    let Some((i, k)) = fast.next() else { return Ok(iv) };
    let count = 1 + fast.count();
    let d = iv.pulses[i][k].abs();
    let limit = limit_pulses(i, k);
    let fits = (1..64)
        .map(|b| 1u64 << b)
        .take_while(|&mm| mm < m)
        .find(|&mm| (0.0..=limit).contains(&(d - (m - mm) as f64)));
    let moving = iv.pulses.iter().filter(|p| p.iter().any(|v| *v != 0.0)).count();
    let cause = match fits {
        Some(mm) => {
            format!(
                "the counters look like they wrap at {mm}, not at the van profile's counter_modulus = {m}"
            )
        }
        // Wraps and resets are rare; a wheel too fast all along is a scale factor.
        None if count >= 10 && count * 100 > moving => format!(
            "as in {count} of the {moving} intervals of driving: the van profile's \
             scale_factor_m_per_pulse look too large"
        ),
        None => "a counter jumped (a logger reset, a corrupted record, or a wrong counter_modulus in \
                 the van profile)"
            .to_string(),
    };
    Err(Error::invalid(
        "ABS stream",
        format!(
            "between GPS times {:.3} and {:.3} s the {} wheel ({}) counted {d:.0} pulses, {:.0} m at {} \
             m/pulse, faster than {MAX_ROAD_SPEED_MPS} m/s: {cause}",
            iv.epochs_s[i],
            iv.epochs_s[i + 1],
            ["front-right", "front-left", "rear-right", "rear-left"][k],
            wheel::NAMES[k],
            d * sf[k],
            sf[k],
        ),
    ))
}

/// Wheel distances of every interval (eq. 6.5: `Δd = ΔP·SF`), `[fr, fl, br, bl]`, m.
pub fn wheel_distances(iv: &WheelIntervals, scale_factor_m_per_pulse: &[f64; 4]) -> Vec<[f64; 4]> {
    iv.pulses.iter().map(|p| std::array::from_fn(|k| p[k] * scale_factor_m_per_pulse[k])).collect()
}

/// Distance of the rear-axle centre per interval: the mean of the rear wheels (§6.2.3).
pub fn rear_distances(wheel_d: &[[f64; 4]]) -> Vec<f64> {
    wheel_d.iter().map(|d| 0.5 * (d[wheel::BR] + d[wheel::BL])).collect()
}

/// Differential-odometry heading change per interval from the rear wheels (eq. 3.8):
/// `Δθ = (Δd_L − Δd_R)/B`, rad, positive clockwise (an azimuth increase).
pub fn rear_differential_heading(wheel_d: &[[f64; 4]], track_width_m: f64) -> Vec<f64> {
    wheel_d.iter().map(|d| (d[wheel::BL] - d[wheel::BR]) / track_width_m).collect()
}

/// A time span, GPS s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Period {
    /// Start, GPS s.
    pub start_s: f64,
    /// End, GPS s.
    pub end_s: f64,
}

impl Period {
    /// Duration, s.
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

/// Stationary periods: runs of intervals without a single pulse on any wheel lasting at
/// least `min_duration_s`, shrunk by `margin_s` at both ends (the van may still roll
/// below the threshold speed just after the last and before the next pulse).
pub fn stationary_periods(iv: &WheelIntervals, min_duration_s: f64, margin_s: f64) -> Vec<Period> {
    let still: Vec<bool> = (0..iv.len()).map(|i| iv.is_still(i)).collect();
    still_runs(&iv.epochs_s, &still, min_duration_s, margin_s)
}

/// Runs of intervals flagged `still[i]` (interval `i` from `epochs_s[i]` to
/// `epochs_s[i+1]`) lasting at least `min_duration_s`, shrunk by `margin_s` at both ends.
pub fn still_runs(epochs_s: &[f64], still: &[bool], min_duration_s: f64, margin_s: f64) -> Vec<Period> {
    let mut out = Vec::new();
    let mut start: Option<usize> = None;
    for i in 0..=still.len() {
        let s_i = i < still.len() && still[i];
        match (s_i, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                let p = Period { start_s: epochs_s[s] + margin_s, end_s: epochs_s[i] - margin_s };
                if epochs_s[i] - epochs_s[s] >= min_duration_s && p.duration_s() > 0.0 {
                    out.push(p);
                }
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// Wheel distances with the van's nominal scale factors, plus the rear distance: the
/// usual first step of every filter.
pub fn nominal_rear_distances(iv: &WheelIntervals, van: &VanProfile) -> Vec<f64> {
    rear_distances(&wheel_distances(iv, &crate::van::scale_factors(van)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::van::WheelValues;

    fn rec(t: f64, c: [u32; 4]) -> AbsRecord {
        AbsRecord { time_s: t, counters: c, baro_hpa: 0.0, forward: true }
    }

    #[test]
    fn counters_wrap_at_the_modulus_and_direction_signs() {
        let mut abs = vec![rec(0.0, [65534, 10, 0, 0]), rec(0.1, [2, 13, 5, 5]), rec(0.2, [2, 13, 5, 6])];
        let iv = wheel_intervals(&abs, 65536).unwrap();
        assert_eq!(iv.pulses[0], [4.0, 3.0, 5.0, 5.0]);
        assert_eq!(iv.pulses[1], [0.0, 0.0, 0.0, 1.0]);
        abs[2].forward = false;
        assert_eq!(wheel_intervals(&abs, 65536).unwrap().pulses[1][3], -1.0);
        let mut dup = abs.clone();
        dup.insert(1, dup[1]);
        assert_eq!(wheel_intervals(&dup, 65536).unwrap().len(), 2, "exact duplicate dropped");
        dup[1].counters[0] += 1;
        assert!(wheel_intervals(&dup, 65536).unwrap_err().to_string().contains("record 2"));
        abs[1].counters[2] = 70000;
        let e = wheel_intervals(&abs, 65536).unwrap_err().to_string();
        assert!(e.contains("record 1 wheel br"), "{e}");
    }

    #[test]
    fn a_wheel_faster_than_a_vehicle_is_a_counter_fault() {
        let mut van = VanProfile::nominal();
        // 30 pulses per 0.1 s (11 m/s), wrapping at 65536.
        let abs: Vec<AbsRecord> =
            (0..30u32).map(|i| rec(0.1 * i as f64, [(65_500 + 30 * i) % 65_536; 4])).collect();
        assert_eq!(checked_wheel_intervals(&abs, &van).unwrap().pulses[1], [30.0; 4], "across the wrap");
        van.abs.counter_modulus = 1 << 20;
        let e = checked_wheel_intervals(&abs, &van).unwrap_err().to_string();
        assert!(
            e.contains(
                "between GPS times 0.100 and 0.200 s the front-right wheel (fr) counted 983070 pulses"
            ),
            "{e}"
        );
        assert!(e.contains("wrap at 65536, not at the van profile's counter_modulus = 1048576"), "{e}");
        // A jump no modulus explains.
        van.abs.counter_modulus = 65_536;
        let mut reset = abs.clone();
        reset[5].counters[3] = 40_000;
        let e = checked_wheel_intervals(&reset, &van).unwrap_err().to_string();
        assert!(e.contains("rear-left wheel (bl)") && e.contains("a counter jumped"), "{e}");
        // Scale factors twenty times too large: 220 m/s all along.
        van.abs.scale_factor_m_per_pulse = WheelValues { fr: 0.7324, fl: 0.7368, br: 0.737, bl: 0.733 };
        let e = checked_wheel_intervals(&abs, &van).unwrap_err().to_string();
        assert!(
            e.contains("as in 29 of the 29 intervals of driving") && e.contains("scale_factor_m_per_pulse"),
            "{e}"
        );
    }

    #[test]
    fn circle_gives_differential_heading_b_over_r() {
        // Left turn on R = 100 m: rear-left travels (R − B/2)/R·d, rear-right (R + B/2)/R·d.
        let (r, b, d) = (100.0, 1.72, 1.0);
        let wd = [[0.0, 0.0, d * (r + b / 2.0) / r, d * (r - b / 2.0) / r]];
        let dth = rear_differential_heading(&wd, b)[0];
        assert!((dth - (-d / r)).abs() < 1e-15, "{dth}");
        assert!((rear_distances(&wd)[0] - d).abs() < 1e-15);
    }

    #[test]
    fn stationary_periods_need_all_wheels_still() {
        let mut abs = Vec::new();
        let mut c = [0u32; 4];
        for i in 0..200 {
            let t = i as f64 * 0.1;
            if !(50..150).contains(&i) {
                c = c.map(|x| x + 3);
            }
            abs.push(rec(t, c));
        }
        let iv = wheel_intervals(&abs, 65536).unwrap();
        let p = stationary_periods(&iv, 3.0, 0.5);
        assert_eq!(p.len(), 1);
        assert!((p[0].start_s - 5.4).abs() < 1e-9 && (p[0].end_s - 14.4).abs() < 1e-9, "{p:?}");
    }
}
