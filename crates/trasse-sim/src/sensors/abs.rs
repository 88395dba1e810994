//! ABS wheel-pulse logger: AUTO*.DAT (10 Hz counters) and TIME*.RAW (1 Hz PC-to-GPS log).
//!
//! Each wheel runs on its own path (differential odometry, thesis eq. 3.8 and the
//! calibration model of §6.2.3): a point at body offset (x forward, y left) of the
//! rear-axle centre moves with `v·√((1 − κy)² + (κx)²)` for the centre's speed `v` and
//! path curvature `κ` — for the rear wheels `v(1 ∓ κB/2)`, for the front wheels the
//! radius `√((R ∓ B/2)² + L²)`. Curvature and distances are on the ground (grid
//! curvature × k, grid distance ÷ k, along the slope). A counter moves only while its
//! wheel turns faster than the threshold speed.

use super::{StepClock, WheelPaths};
use crate::gpstime::gps_to_utc;
use crate::motion::Drive;
use crate::sensor_errors::SensorErrors;
use rand::Rng;
use rand_distr::StandardNormal;
use std::io::{self, Write};
use trasse_core::van::VanProfile;

/// Nominal ABS record interval, s.
pub const ABS_INTERVAL_S: f64 = 0.1;
/// Step of the wheel-path integration, s.
pub const PATH_STEP_S: f64 = 0.01;

/// Counts of the ABS logs.
pub struct AbsCounts {
    /// Records written to AUTO*.DAT.
    pub records: u64,
    /// Records dropped (lost).
    pub lost: u64,
    /// Counter wraps per wheel (fr, fl, br, bl).
    pub wraps: [u64; 4],
}

/// Integrates each wheel's ground path over the drive and writes AUTO*.DAT.
pub fn write_auto(
    drive: &Drive,
    van: &VanProfile,
    err: &SensorErrors,
    rng: &mut impl Rng,
    w: &mut impl Write,
) -> io::Result<(AbsCounts, WheelPaths)> {
    let sf = err.wheel_scale_true_m_per_pulse.to_array();
    let phase = err.wheel_phase_pulses.to_array();
    let modulus = van.abs.counter_modulus;
    let mut clock = StepClock::new(drive, van, PATH_STEP_S);
    let mut counts = AbsCounts { records: 0, lost: 0, wraps: [0; 4] };
    let mut last_pulses = [0u64; 4];
    let duration = drive.duration_s();
    let mut k = 0u64;
    loop {
        let mut tau = k as f64 * ABS_INTERVAL_S + err.abs_time_offset_s;
        tau += err.abs_jitter_sigma_s * rng.sample::<f64, _>(StandardNormal);
        if rng.random_bool(err.abs_delay_probability) {
            tau += rng.random_range(0.0..err.abs_delay_max_s);
        }
        let lost = rng.random_bool(err.abs_loss_probability);
        if tau > duration {
            break;
        }
        k += 1;
        clock.advance_to(tau);
        if lost {
            counts.lost += 1;
            continue;
        }
        let sensed = clock.sensed_at(tau);
        write!(w, "{:.6}", drive.t0_s + tau)?;
        for i in 0..4 {
            let pulses = (sensed[i] / sf[i] + phase[i]).floor().max(0.0) as u64;
            counts.wraps[i] += pulses / modulus - last_pulses[i] / modulus;
            last_pulses[i] = pulses;
            write!(w, " {}", pulses % modulus)?;
        }
        w.write_all(b" 0.00 1\n")?;
        counts.records += 1;
    }
    clock.advance_to(duration);
    Ok((counts, clock.paths_at(duration)))
}

/// Writes TIME*.RAW: one line per whole GPS second of the drive, returns the line count.
///
/// Columns: `pc_time c1 c2 c3 weekday gps_time utc_h utc_m utc_s gps_minus_pc
/// gps_time_error pc_time_error`. The counters mimic the DOS logger of table 6.3: c1/c2
/// the high/low word of the BIOS tick count (1193182/65536 Hz), c3 the 8254 timer's
/// down-counter; the two error columns are the constants of the thesis sample (5, 0).
pub fn write_time_raw(
    drive: &Drive,
    err: &SensorErrors,
    gps_week: u16,
    w: &mut impl Write,
) -> io::Result<u64> {
    const PIT_HZ: f64 = 1_193_182.0;
    let mut lines = 0;
    let mut g = drive.t0_s.ceil();
    while g <= drive.t_end_s() {
        let pc = err.abs_pc_at_start_s + (g - drive.t0_s) * (1.0 + err.abs_pc_drift);
        let pit = (pc * PIT_HZ).floor() as u64;
        let ticks = pit / 65536;
        let c3 = 65535 - pit % 65536;
        let weekday = (g / 86400.0).floor() as u64 % 7;
        let utc = gps_to_utc(gps_week, g);
        writeln!(
            w,
            "{pc:.6} {} {} {c3:05} {weekday} {} {:02} {:02} {:02} {:.6} 5 0",
            ticks >> 16,
            ticks & 0xffff,
            g as u64,
            utc.hour,
            utc.minute,
            utc.second as u32,
            g - pc
        )?;
        lines += 1;
        g += 1.0;
    }
    Ok(lines)
}
