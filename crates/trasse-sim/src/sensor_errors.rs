//! The true sensor errors of one simulated drive, drawn from the
//! seed and recorded in the truth file.
//!
//! Magnitudes follow the thesis. The MotionPak gyro (Systron Donner QRS11 rate
//! channels, §6.1.1, table 6.1) is
//! - a constant turn-on bias: ≈ −0.2 °/s on z as in the sample record of table 6.6 and
//!   the "drift of up to +0.25 °/s" of the raw integration (§6.4), ±0.05 °/s from drive
//!   to drive, within the data sheet's "bias ≤ 2 °/s";
//! - plus a bias instability, a random walk (the thesis's model of gyro drift,
//!   §3.1.2.1: "modelled using a random walk process", and eq. 5.4) of
//!   0.0025/√1200 °/s/√s: after the stationary bias correction the thesis measured a
//!   residual drift of "about 0.0025 °/s" over its 20-minute drive (§6.4 results,
//!   abstract and ch. 7; pipeline.md §2), taken here as the 1σ change of the bias over
//!   1200 s — an upper bound, since that residual also holds the bias estimates' own
//!   noise. The "bias drift rate of 0.02 °/s" of §6.1.1 read as such a walk
//!   (0.02/√1200) would alone turn a 10-minute drive's heading by ≈ 1.5° (1σ) between
//!   stops, far more than the thesis measured after its stationary correction;
//! - plus white rate noise with an angle random walk of 0.035 °/√h, the value the
//!   thesis uses for the rate gyro in its own simulation (§5.3.3, table 5.1):
//!   5.83e-4 °/√s, σ = 0.00583 °/s per 100 Hz sample. The data sheet's "output noise
//!   (DC to 100 Hz) ≤ 0.01 °/s/√Hz" (table 6.1) is a guaranteed maximum, 17× that.
//!
//! The other magnitudes: the sample record of table 6.6 (accelerometer offsets of a few
//! 0.1 m/s², az ≈ −9.89), the PC clock drift of eq. 6.1 (a1 ≈ 1.0e-5), the ABS logger
//! records of tables 6.2–6.3 (offset ≈ 0.14 ms, jitter ≈ 0.1 ms, PC clock drifting
//! ≈ 137 µs/s against GPS).

use crate::sensors::imu::IMU_INTERVAL_S;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use trasse_core::van::VanProfile;

/// One value per wheel, in the column order of AUTO*.DAT.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wheels<T> {
    /// Front right.
    pub fr: T,
    /// Front left.
    pub fl: T,
    /// Back (rear) right.
    pub br: T,
    /// Back (rear) left.
    pub bl: T,
}

impl<T: Copy> Wheels<T> {
    /// The values in AUTO*.DAT column order (fr, fl, br, bl).
    pub fn to_array(&self) -> [T; 4] {
        [self.fr, self.fl, self.br, self.bl]
    }
    /// From values in AUTO*.DAT column order.
    pub fn from_array(a: [T; 4]) -> Self {
        Wheels { fr: a[0], fl: a[1], br: a[2], bl: a[3] }
    }
}

/// Wheel positions relative to the rear-axle centre, (forward, left) in m, in AUTO*.DAT
/// column order (fr, fl, br, bl).
pub fn wheel_offsets_m(van: &VanProfile) -> [(f64, f64); 4] {
    let (l, b) = (van.vehicle.wheelbase_m, van.vehicle.track_width_m / 2.0);
    [(l, -b), (l, b), (0.0, -b), (0.0, b)]
}

/// PC-clock-to-GPS polynomial of the IMU logger, eq. 6.1: `T_gps = T_pc + a0 + a1·T_pc + a2·T_pc²`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClockModel {
    /// Offset, s.
    pub a0: f64,
    /// Linear drift, s/s.
    pub a1: f64,
    /// Quadratic drift, 1/s.
    pub a2: f64,
}

impl ClockModel {
    /// GPS time of a PC time.
    pub fn gps_time(&self, pc_s: f64) -> f64 {
        pc_s + self.a0 + self.a1 * pc_s + self.a2 * pc_s * pc_s
    }
}

/// The GNSS outage: fix quality 0 from `start_s`, no sentences at all from `silent_from_s`,
/// fixes again from `end_s` (GPS seconds of week).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Outage {
    /// First epoch without a fix.
    pub start_s: f64,
    /// First epoch with no sentences.
    pub silent_from_s: f64,
    /// First epoch with a fix again.
    pub end_s: f64,
}

/// A multipath jump of the GNSS fixes: from `start_s` to `end_s` every fix is off by
/// (`east_m`, `north_m`) on top of the Gauss–Markov and white errors — the receiver
/// tracking a reflection for a while (urban canyon, a passing truck, a noise barrier).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MultipathJump {
    /// First GPS second of the jump.
    pub start_s: f64,
    /// First GPS second after it.
    pub end_s: f64,
    /// Offset east, m.
    pub east_m: f64,
    /// Offset north, m.
    pub north_m: f64,
}

/// Multipath jumps of a simulated drive: one every `every_s` on average (Poisson), each
/// of a magnitude uniform in `jump_m` and a duration uniform in `duration_s`, in a
/// uniformly random direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MultipathOptions {
    /// Mean time between the starts of jumps, s.
    pub every_s: f64,
    /// Smallest and largest horizontal offset, m.
    pub jump_m: (f64, f64),
    /// Shortest and longest duration, s.
    pub duration_s: (f64, f64),
}

impl Default for MultipathOptions {
    /// One jump every 2 minutes, 2–10 m for 5–30 s (issue 16's family).
    fn default() -> Self {
        MultipathOptions { every_s: 120.0, jump_m: (2.0, 10.0), duration_s: (5.0, 30.0) }
    }
}

/// The GNSS error process of a simulated drive, when it should differ from the default
/// receiver (σ 0.85 m per axis, τ 100 s, no white part, 1 Hz, one 45–60 s outage, no
/// multipath). `None` / the default keeps today's receiver and its random draws.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct GnssErrorOptions {
    /// σ of the Gauss–Markov error per horizontal axis, m.
    pub sigma_horizontal_m: Option<f64>,
    /// Correlation time of the Gauss–Markov errors, s.
    pub tau_s: Option<f64>,
    /// σ of a white error per horizontal axis added to every fix, m (default 0).
    pub white_sigma_m: Option<f64>,
    /// Fix rate, Hz (default 1; 5 and 10 Hz receivers write hhmmss.ss times).
    pub rate_hz: Option<f64>,
    /// Length of the outage, s (default 45–60 s drawn); it still needs a drive of ≥ 200 s
    /// and starts at 45 % of it.
    pub outage_s: Option<f64>,
    /// Multipath jumps (default none).
    pub multipath: Option<MultipathOptions>,
}

impl GnssErrorOptions {
    /// Why the options cannot be simulated, if they cannot.
    pub fn check(&self) -> Result<(), String> {
        let pos = |name: &str, v: Option<f64>, max: f64| match v {
            Some(x) if !(x.is_finite() && x > 0.0 && x <= max) => {
                Err(format!("GNSS {name} must be a number in (0, {max}], got {x}"))
            }
            _ => Ok(()),
        };
        pos("sigma_horizontal_m", self.sigma_horizontal_m, 100.0)?;
        pos("tau_s", self.tau_s, 1e6)?;
        pos("rate_hz", self.rate_hz, 20.0)?;
        pos("outage_s", self.outage_s, 86400.0)?;
        if let Some(w) = self.white_sigma_m.filter(|w| !(w.is_finite() && *w >= 0.0 && *w <= 100.0)) {
            return Err(format!("GNSS white_sigma_m must be a number in [0, 100], got {w}"));
        }
        if let Some(m) = self.multipath {
            let ok = m.every_s.is_finite()
                && m.every_s > 0.0
                && m.jump_m.0.is_finite()
                && 0.0 <= m.jump_m.0
                && m.jump_m.0 <= m.jump_m.1
                && m.jump_m.1 <= 1000.0
                && m.duration_s.0.is_finite()
                && 0.0 < m.duration_s.0
                && m.duration_s.0 <= m.duration_s.1
                && m.duration_s.1 <= 3600.0;
            if !ok {
                return Err(format!("GNSS multipath needs every_s > 0 and ordered ranges ≥ 0, got {m:?}"));
            }
        }
        Ok(())
    }
}

fn default_rate_hz() -> f64 {
    1.0
}

/// Every sensor error of one drive (true values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorErrors {
    /// True metres per pulse of each wheel (the nominal values of van.toml differ by ≤ 0.3 %).
    pub wheel_scale_true_m_per_pulse: Wheels<f64>,
    /// Fraction of a pulse each counter has already turned at the start, in [0, 1).
    pub wheel_phase_pulses: Wheels<f64>,
    /// Constant delay of the ABS record times after the 10 Hz grid, s.
    pub abs_time_offset_s: f64,
    /// σ of the small jitter of the ABS record times, s.
    pub abs_jitter_sigma_s: f64,
    /// Probability that an ABS record is delayed by up to [`Self::abs_delay_max_s`].
    pub abs_delay_probability: f64,
    /// Largest extra delay of a delayed ABS record, s.
    pub abs_delay_max_s: f64,
    /// Probability that an ABS record is lost.
    pub abs_loss_probability: f64,
    /// PC time of the ABS logger at drive start, s (TIME*.RAW).
    pub abs_pc_at_start_s: f64,
    /// Rate error of the ABS logger's PC clock (pc runs 1 + this as fast as GPS).
    pub abs_pc_drift: f64,
    /// Gyro biases x, y, z at the start of the recording (turn-on bias), deg/s.
    pub gyro_bias_deg_s: [f64; 3],
    /// Bias instability as a random walk, deg/s per √s (0.0025 °/s per √1200 s, §6.4).
    pub gyro_bias_rw_deg_s_per_sqrt_s: f64,
    /// Scale-factor error of the z (yaw) gyro: it reads (1 + this)·rate (0 unless the
    /// simulation options set one).
    #[serde(default)]
    pub gyro_scale_error: f64,
    /// White rate noise per 100 Hz sample (σ), deg/s: angle random walk 0.035 °/√h
    /// (table 5.1) = 5.83e-4 °/√s, × √100 Hz.
    pub gyro_noise_deg_s: f64,
    /// Accelerometer biases x, y, z, m/s² (added to the output channel).
    pub accel_bias_mps2: [f64; 3],
    /// Accelerometer scale errors x, y, z (output = (1 + e)·signal + bias + noise).
    pub accel_scale_error: [f64; 3],
    /// White accelerometer noise per sample (σ), m/s².
    pub accel_noise_mps2: f64,
    /// IMU temperature at the start, °C.
    pub imu_temp_start_c: f64,
    /// IMU PC clock against GPS time.
    pub imu_clock: ClockModel,
    /// σ of the Applanix event time tags, s.
    pub event_time_sigma_s: f64,
    /// GNSS: σ of the first-order Gauss–Markov position error per horizontal axis, m.
    pub gnss_sigma_horizontal_m: f64,
    /// GNSS: σ of the vertical Gauss–Markov error, m.
    pub gnss_sigma_vertical_m: f64,
    /// GNSS: correlation time of the Gauss–Markov errors, s.
    pub gnss_tau_s: f64,
    /// GNSS: σ of the speed-over-ground noise, m/s.
    pub gnss_speed_sigma_mps: f64,
    /// Geoid separation written in GGA (ellipsoidal = MSL altitude + this), m.
    pub geoid_separation_m: f64,
    /// The GNSS outage, when the drive is long enough to hold one.
    pub gnss_outage: Option<Outage>,
    /// GNSS: σ of the white position error per horizontal axis, m.
    #[serde(default)]
    pub gnss_white_sigma_m: f64,
    /// GNSS: fix rate, Hz.
    #[serde(default = "default_rate_hz")]
    pub gnss_rate_hz: f64,
    /// GNSS: multipath jumps, in time order.
    #[serde(default)]
    pub gnss_multipath: Vec<MultipathJump>,
}

/// Residual gyro drift after the stationary bias correction, deg/s (thesis §6.4, ch. 7).
pub const GYRO_BIAS_INSTABILITY_DEG_S: f64 = 0.0025;
/// The drive over which the thesis measured it, s (20 minutes).
pub const GYRO_BIAS_INSTABILITY_SPAN_S: f64 = 1200.0;
/// Gyro angle random walk, deg/√h (thesis §5.3.3, table 5.1).
pub const GYRO_ARW_DEG_PER_SQRT_H: f64 = 0.035;

fn normal(rng: &mut impl Rng) -> f64 {
    rng.sample(StandardNormal)
}

impl SensorErrors {
    /// Draws the errors of one drive from `rng`; `t0_s` and `duration_s` place the outage.
    pub fn draw(van: &VanProfile, t0_s: f64, duration_s: f64, rng: &mut impl Rng) -> Self {
        Self::draw_with(van, t0_s, duration_s, &GnssErrorOptions::default(), rng)
    }

    /// [`Self::draw`] with the GNSS error process of `gnss`. The draws of the default
    /// receiver come first and unchanged, so that the other sensors' errors of a seed
    /// do not depend on the GNSS options; multipath jumps are drawn after them.
    pub fn draw_with(
        van: &VanProfile,
        t0_s: f64,
        duration_s: f64,
        gnss: &GnssErrorOptions,
        rng: &mut impl Rng,
    ) -> Self {
        let nominal = van.abs.scale_factor_m_per_pulse.to_array();
        let true_sf = nominal.map(|sf| sf * (1.0 + rng.random_range(-0.003..0.003)));
        let phase = [0; 4].map(|_| rng.random_range(0.0..1.0));
        let gyro_bias_deg_s = [0.05 * normal(rng), 0.05 * normal(rng), -0.2 + 0.05 * normal(rng)]
            .map(|b: f64| b.clamp(-2.0, 2.0));
        let accel_bias_mps2 = [0.01 * normal(rng), 0.01 * normal(rng), 0.01 * normal(rng)];
        let accel_scale_error = [0.002 * normal(rng), 0.002 * normal(rng), 0.002 * normal(rng)];
        let a1 = 1.0249e-5 * (1.0 + rng.random_range(-0.2..0.2));
        let imu_clock = ClockModel { a0: t0_s + rng.random_range(0.2..0.8), a1, a2: 2.0e-11 * normal(rng) };
        let gnss_outage = (duration_s >= 200.0).then(|| {
            let start_s = (t0_s + 0.45 * duration_s).ceil();
            let drawn_s = rng.random_range(45..=60) as f64;
            let length_s = gnss.outage_s.map_or(drawn_s, f64::ceil);
            Outage { start_s, silent_from_s: start_s + length_s - 10.0, end_s: start_s + length_s }
        });
        let mut gnss_multipath = Vec::new();
        if let Some(m) = gnss.multipath {
            let mut t = t0_s;
            loop {
                t += -m.every_s * (1.0 - rng.random_range(0.0..1.0f64)).ln();
                if t >= t0_s + duration_s {
                    break;
                }
                let size = m.jump_m.0 + (m.jump_m.1 - m.jump_m.0) * rng.random_range(0.0..=1.0);
                let length = m.duration_s.0 + (m.duration_s.1 - m.duration_s.0) * rng.random_range(0.0..=1.0);
                let dir = rng.random_range(0.0..std::f64::consts::TAU);
                gnss_multipath.push(MultipathJump {
                    start_s: t,
                    end_s: t + length,
                    east_m: size * dir.sin(),
                    north_m: size * dir.cos(),
                });
                t += length;
            }
        }
        SensorErrors {
            wheel_scale_true_m_per_pulse: Wheels::from_array(true_sf),
            wheel_phase_pulses: Wheels::from_array(phase),
            abs_time_offset_s: 0.000143,
            abs_jitter_sigma_s: 3e-6,
            abs_delay_probability: 0.05,
            abs_delay_max_s: 0.0002,
            abs_loss_probability: 0.004,
            abs_pc_at_start_s: 36000.0 + rng.random_range(0.0..28800.0),
            abs_pc_drift: 1.37e-4 * (1.0 + rng.random_range(-0.1..0.1)),
            gyro_bias_deg_s,
            gyro_bias_rw_deg_s_per_sqrt_s: GYRO_BIAS_INSTABILITY_DEG_S / GYRO_BIAS_INSTABILITY_SPAN_S.sqrt(),
            gyro_noise_deg_s: GYRO_ARW_DEG_PER_SQRT_H / 60.0 * (1.0 / IMU_INTERVAL_S).sqrt(),
            accel_bias_mps2,
            accel_scale_error,
            gyro_scale_error: 0.0,
            accel_noise_mps2: 0.006,
            imu_temp_start_c: 22.0 + rng.random_range(0.0..1.0),
            imu_clock,
            event_time_sigma_s: 2e-5,
            gnss_sigma_horizontal_m: gnss.sigma_horizontal_m.unwrap_or(0.85),
            gnss_sigma_vertical_m: 2.0,
            gnss_tau_s: gnss.tau_s.unwrap_or(100.0),
            gnss_speed_sigma_mps: 0.05,
            geoid_separation_m: 48.0,
            gnss_outage,
            gnss_white_sigma_m: gnss.white_sigma_m.unwrap_or(0.0),
            gnss_rate_hz: gnss.rate_hz.unwrap_or(1.0),
            gnss_multipath,
        }
    }
}
