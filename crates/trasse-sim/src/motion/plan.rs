//! The speed profile: how fast the van drives along the track at each moment.
//!
//! The profile is a chain of segments in drive time, each either a constant speed or a
//! raised-cosine change of speed `v(τ) = v₀ + (v₁ − v₀)(1 − cos(πτ/T))/2`, so speed is C¹
//! and acceleration continuous (zero at every segment junction) — what an accelerometer
//! sees of a smooth driver. Distances are *grid* distances along the alignment (the
//! speed over ground follows from the scale factor and the slope, see [`super::Drive`]).
//!
//! The plan ([`plan_drive`]):
//! 1. standstill of [`STILL_START_S`] (gyro bias estimation needs ≥ 20 s);
//! 2. drive to the stop at 55 % of the track (tracks ≥ 800 m): accelerate, cruise around
//!    10 m/s (36 km/h) with random speed changes of up to ±1.5 m/s, then brake to a
//!    crawl of [`CREEP_MPS`] (below the ABS threshold of 0.367 m/s) for
//!    [`CREEP_S`], stop, and stand for [`STILL_STOP_S`];
//! 3. drive on to the end of the track the same way, stop exactly there and stand for
//!    [`STILL_END_S`].
//!
//! `--minutes M` fixes the drive duration: a shorter duration truncates the drive (the
//! van may still be moving when the logs end); a longer one extends the final
//! standstill at the end of the track. The track is driven once, never repeated.

use rand::Rng;

/// Standstill at the start, s.
pub const STILL_START_S: f64 = 30.0;
/// Standstill at the stop inside the drive, s.
pub const STILL_STOP_S: f64 = 20.0;
/// Standstill at the end of the track, s.
pub const STILL_END_S: f64 = 10.0;
/// Crawling speed before the stop inside the drive, m/s (below the ABS threshold).
pub const CREEP_MPS: f64 = 0.3;
/// Duration of the crawl, s.
pub const CREEP_S: f64 = 8.0;
/// Nominal cruising speed, m/s (thesis: "about 36 km/h or 10 m/s").
pub const CRUISE_MPS: f64 = 10.0;
/// Peak acceleration when starting, m/s².
const ACCEL_PEAK_MPS2: f64 = 0.8;
/// Peak deceleration when braking, m/s².
const DECEL_PEAK_MPS2: f64 = 0.8;
/// Shortest track that gets a stop inside the drive, m.
const MIN_LENGTH_FOR_MID_STOP_M: f64 = 800.0;

/// One piece of the speed profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start, s of drive time.
    pub t0_s: f64,
    /// Duration, s.
    pub duration_s: f64,
    /// Distance from the track start at the segment start, m (grid).
    pub d0_m: f64,
    /// Speed at the start, m/s (grid).
    pub v0_mps: f64,
    /// Speed at the end, m/s (grid).
    pub v1_mps: f64,
}

impl Segment {
    /// Distance covered by the whole segment, m.
    pub fn distance_m(&self) -> f64 {
        0.5 * (self.v0_mps + self.v1_mps) * self.duration_s
    }

    /// Distance from the track start, speed and acceleration `tau_s` into the segment.
    fn eval(&self, tau_s: f64) -> Kinematics {
        let t = self.duration_s;
        let dv = self.v1_mps - self.v0_mps;
        if dv == 0.0 {
            return Kinematics {
                distance_m: self.d0_m + self.v0_mps * tau_s,
                speed_mps: self.v0_mps,
                accel_mps2: 0.0,
            };
        }
        let w = std::f64::consts::PI / t;
        let (sin, cos) = (w * tau_s).sin_cos();
        Kinematics {
            distance_m: self.d0_m + self.v0_mps * tau_s + 0.5 * dv * (tau_s - sin / w),
            speed_mps: self.v0_mps + 0.5 * dv * (1.0 - cos),
            accel_mps2: 0.5 * dv * w * sin,
        }
    }
}

/// Distance, speed and acceleration along the track at one moment (grid units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Distance from the track start, m.
    pub distance_m: f64,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Acceleration, m/s².
    pub accel_mps2: f64,
}

/// The speed profile of one drive.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    /// Segments in time order, gap-free.
    pub segments: Vec<Segment>,
    /// Duration of the drive (the logs), s.
    pub duration_s: f64,
    /// Drive times of the standstills `(start, end)`, s, clipped to the duration.
    pub stops: Vec<(f64, f64)>,
}

impl SpeedProfile {
    /// Kinematics at drive time `t_s` (before the start: standing at the start; after the
    /// last segment: standing at its end).
    pub fn at(&self, t_s: f64) -> Kinematics {
        let i = self.segments.partition_point(|s| s.t0_s <= t_s).saturating_sub(1);
        let seg = &self.segments[i];
        let tau = (t_s - seg.t0_s).clamp(0.0, seg.duration_s);
        let mut k = seg.eval(tau);
        if t_s > seg.t0_s + seg.duration_s {
            k.accel_mps2 = 0.0;
        }
        k
    }
}

/// Raised-cosine speed change duration for a peak acceleration, s.
fn transition_s(dv_mps: f64, peak_mps2: f64) -> f64 {
    (std::f64::consts::PI * dv_mps.abs() / (2.0 * peak_mps2)).max(1.0)
}

struct Builder {
    segments: Vec<Segment>,
    stops: Vec<(f64, f64)>,
    t_s: f64,
    d_m: f64,
    v_mps: f64,
}

impl Builder {
    fn push(&mut self, duration_s: f64, v1_mps: f64) {
        if duration_s <= 0.0 {
            return;
        }
        let seg = Segment { t0_s: self.t_s, duration_s, d0_m: self.d_m, v0_mps: self.v_mps, v1_mps };
        self.t_s += duration_s;
        self.d_m += seg.distance_m();
        self.v_mps = v1_mps;
        self.segments.push(seg);
    }

    fn stand(&mut self, duration_s: f64) {
        self.stops.push((self.t_s, self.t_s + duration_s));
        self.push(duration_s, 0.0);
    }

    /// Distance needed to brake from `v` to a standstill (with or without the crawl).
    fn stop_distance_m(v_mps: f64, creep: bool) -> f64 {
        if creep {
            let t = transition_s(v_mps - CREEP_MPS, DECEL_PEAK_MPS2);
            0.5 * (v_mps + CREEP_MPS) * t + CREEP_MPS * CREEP_S + 0.5 * CREEP_MPS * 2.0
        } else {
            0.5 * v_mps * transition_s(v_mps, DECEL_PEAK_MPS2)
        }
    }

    /// Drives from standstill to a standstill exactly `leg_m` further on.
    fn leg(&mut self, leg_m: f64, creep: bool, rng: &mut impl Rng) {
        let end_m = self.d_m + leg_m;
        // Highest speed whose start and stop fit into 80 % of the leg.
        let fit = (0.8 * leg_m * 4.0
            / (std::f64::consts::PI * (1.0 / ACCEL_PEAK_MPS2 + 1.0 / DECEL_PEAK_MPS2)))
            .sqrt();
        let v_cap = (CRUISE_MPS + 1.5).min(fit);
        let first = (CRUISE_MPS + rng.random_range(-1.0..1.0)).min(v_cap);
        self.push(transition_s(first, ACCEL_PEAK_MPS2), first);
        loop {
            let target = (CRUISE_MPS + rng.random_range(-1.5..1.5)).min(v_cap);
            let t_change = rng.random_range(8.0..16.0);
            let hold_s = rng.random_range(10.0..40.0);
            let need = 0.5 * (self.v_mps + target) * t_change
                + target * hold_s
                + Self::stop_distance_m(target, creep);
            if self.d_m + need > end_m {
                break;
            }
            self.push(t_change, target);
            self.push(hold_s, target);
        }
        let v = self.v_mps;
        let hold_m = (end_m - self.d_m - Self::stop_distance_m(v, creep)).max(0.0);
        self.push(hold_m / v, v);
        if creep {
            self.push(transition_s(v - CREEP_MPS, DECEL_PEAK_MPS2), CREEP_MPS);
            self.push(CREEP_S, CREEP_MPS);
            self.push(2.0, 0.0);
        } else {
            self.push(transition_s(v, DECEL_PEAK_MPS2), 0.0);
        }
        // Land exactly on the planned end despite rounding.
        self.d_m = end_m;
    }
}

/// Plans the drive along a track of `length_m` (grid), for `minutes` when given.
pub fn plan_drive(length_m: f64, minutes: Option<f64>, rng: &mut impl Rng) -> SpeedProfile {
    let mut b = Builder { segments: Vec::new(), stops: Vec::new(), t_s: 0.0, d_m: 0.0, v_mps: 0.0 };
    b.stand(STILL_START_S);
    if length_m >= MIN_LENGTH_FOR_MID_STOP_M {
        b.leg(0.55 * length_m, true, rng);
        b.stand(STILL_STOP_S);
        b.leg(length_m - b.d_m, false, rng);
    } else {
        b.leg(length_m, false, rng);
    }
    let natural_end = b.t_s + STILL_END_S;
    let duration_s = minutes.map(|m| m * 60.0).unwrap_or(natural_end);
    b.stand((duration_s - b.t_s).max(STILL_END_S));
    let stops = b.stops.iter().filter(|s| s.0 < duration_s).map(|&(a, e)| (a, e.min(duration_s))).collect();
    SpeedProfile { segments: b.segments, duration_s, stops }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn plan_stops_exactly_at_the_end_and_is_continuous() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let p = plan_drive(7290.0, None, &mut rng);
        for w in p.segments.windows(2) {
            let end = w[0].eval(w[0].duration_s);
            assert!((end.distance_m - w[1].d0_m).abs() < 1e-6);
            assert!((end.speed_mps - w[1].v0_mps).abs() < 1e-12);
            assert!((w[0].t0_s + w[0].duration_s - w[1].t0_s).abs() < 1e-9);
        }
        let last = p.at(p.duration_s);
        assert!((last.distance_m - 7290.0).abs() < 1e-6, "{}", last.distance_m);
        assert_eq!(last.speed_mps, 0.0);
        assert_eq!(p.stops.len(), 3);
        assert!(p.at(10.0).speed_mps == 0.0 && p.at(10.0).distance_m == 0.0);
        // The crawl before the stop inside the drive is below the ABS threshold.
        let creep = p.segments.iter().find(|s| s.v0_mps == CREEP_MPS && s.v1_mps == CREEP_MPS).unwrap();
        assert!(creep.v0_mps < 0.367 && creep.duration_s == CREEP_S);
        let vmax = p.segments.iter().map(|s| s.v1_mps).fold(0.0, f64::max);
        assert!(vmax <= CRUISE_MPS + 1.5 && vmax > 8.0);
    }

    #[test]
    fn minutes_truncate_or_extend() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let p = plan_drive(1500.0, Some(1.0), &mut rng);
        assert_eq!(p.duration_s, 60.0);
        assert!(p.at(60.0).speed_mps > 1.0, "still driving when the logs end");
        let p = plan_drive(1500.0, Some(30.0), &mut rng);
        assert_eq!(p.duration_s, 1800.0);
        assert!((p.at(1800.0).distance_m - 1500.0).abs() < 1e-6);
        let p = plan_drive(40.0, None, &mut rng);
        assert!((p.at(p.duration_s).distance_m - 40.0).abs() < 1e-6);
    }

    #[test]
    fn cosine_segment_integrates_its_speed() {
        let s = Segment { t0_s: 0.0, duration_s: 12.0, d0_m: 5.0, v0_mps: 2.0, v1_mps: 10.0 };
        let n = 12000;
        let h = 12.0 / n as f64;
        let d: f64 = (0..n).map(|i| s.eval((i as f64 + 0.5) * h).speed_mps * h).sum();
        assert!((s.eval(12.0).distance_m - 5.0 - d).abs() < 1e-6);
        let a = (s.eval(6.0 + 1e-5).speed_mps - s.eval(6.0 - 1e-5).speed_mps) / 2e-5;
        assert!((a - s.eval(6.0).accel_mps2).abs() < 1e-6);
    }
}
