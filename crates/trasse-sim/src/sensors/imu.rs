//! MotionPak IMU logged by INTDAQ on a drifting PC clock (MOTION*.TXT / .BIN), its
//! sync pulses (MPEVENT*.TXT) and the Applanix event file that received them
//! (POSEVENT*.TXT).
//!
//! Body axes x forward, y left, z up; the van neither rolls nor slips, so with pitch
//! `p` (nose up) and yaw rate `ψ̇` about the vertical:
//! - gyro: `wx = ψ̇·sin p`, `wy = −ṗ`, `wz = ψ̇·cos p` (the pitch effect the thesis
//!   corrects with `ψ̇ = wz / cos p`, §6.4), plus bias (random walk) and white noise;
//!   `ψ̇` is the mean yaw rate over the sample's interval (the heading change across it
//!   over its length), as a band-limited MEMS gyro reads it: the tracks' curvature
//!   jumps at element joins (an R 10 m U-turn: 46°/s at once) point-sampled made the
//!   integrated heading across a U-turn up to 0.9° wrong, which no real van shows;
//! - accelerometer: specific force `fx = a + g·sin p` (eq. 6.3), `fy = v²κ` (centripetal),
//!   `fz = g·cos p + v²·r` (r the vertical curvature), each `(1 + scale)·f + bias + noise`;
//!   the z channel is written with INTDAQ's sign, so it reads ≈ −9.81 at rest.
//!
//! Samples are taken every 0.01 s of *PC* time from 0.0100 on; their GPS time is
//! `T_gps = T_pc + a0 + a1·T_pc + a2·T_pc²` (eq. 6.1). Every whole PC second INTDAQ
//! sends a sync pulse: its PC time goes to MPEVENT, its GPS time (± the event timing
//! σ) to channel 2 of POSEVENT. Channel 1 holds distance-triggered events (a camera
//! every [`CAMERA_SPACING_M`] of travel).

use crate::motion::Drive;
use crate::sensor_errors::SensorErrors;
use rand::Rng;
use rand_distr::StandardNormal;
use std::io::{self, Write};

/// IMU sample interval on the PC clock, s.
pub const IMU_INTERVAL_S: f64 = 0.01;
/// Samples between sync pulses (one pulse per PC second).
const SAMPLES_PER_PULSE: u64 = 100;
/// Spacing of the channel-1 (camera) events, m of travel.
pub const CAMERA_SPACING_M: f64 = 25.0;
/// Quantisation of the temperature channel (table 6.6), °C.
const TEMP_STEP_C: f64 = 0.0299;
/// Temperature rise per hour of recording, °C.
const TEMP_RISE_C_PER_H: f64 = 1.5;

/// Sign of each accelerometer channel against the specific force in x forward, y left,
/// z up: INTDAQ writes z negative (az ≈ −9.81 at rest, drive-formats.md).
const ACCEL_CHANNEL_SIGN: [f64; 3] = [1.0, 1.0, -1.0];

/// What the IMU writer produced besides the file.
pub struct ImuOutput {
    /// Records written.
    pub records: u64,
    /// PC times of the sync pulses, s.
    pub pulses_pc_s: Vec<f64>,
    /// Gyro biases once per PC second: `[gps_time_s, bx, by, bz]` (deg/s).
    pub gyro_bias: Vec<[f64; 4]>,
}

fn normal(rng: &mut impl Rng) -> f64 {
    rng.sample(StandardNormal)
}

/// Writes MOTION*.TXT (`binary = false`) or MOTION*.BIN.
pub fn write_motion(
    drive: &Drive,
    err: &SensorErrors,
    rng: &mut impl Rng,
    binary: bool,
    w: &mut impl Write,
) -> io::Result<ImuOutput> {
    let deg = 180.0 / std::f64::consts::PI;
    let g = drive.gravity_mps2;
    let mut bias = err.gyro_bias_deg_s;
    let rw_step = err.gyro_bias_rw_deg_s_per_sqrt_s * IMU_INTERVAL_S.sqrt();
    let mut out = ImuOutput { records: 0, pulses_pc_s: Vec::new(), gyro_bias: Vec::new() };
    let mut k = 1u64;
    // The grid heading half a sample before the current one (GPS time, rad).
    let half_before = |pc: f64| {
        let t = err.imu_clock.gps_time(pc - 0.5 * IMU_INTERVAL_S).max(drive.t0_s);
        (t, drive.grid_heading_at(t))
    };
    let mut before = half_before(IMU_INTERVAL_S);
    loop {
        let pc = k as f64 * IMU_INTERVAL_S;
        let t = err.imu_clock.gps_time(pc);
        if t > drive.t_end_s() {
            break;
        }
        let s = drive.state(t);
        let after = half_before(pc + IMU_INTERVAL_S);
        // Yaw rate is positive to the left, where the azimuth decreases.
        let mean_yaw_rate = if after.0 > before.0 {
            -trasse_core::angle::wrap_pi(after.1 - before.1) / (after.0 - before.0)
        } else {
            s.yaw_rate_rad_s
        };
        before = after;
        for b in &mut bias {
            *b += rw_step * normal(rng);
        }
        let (sin_p, cos_p) = s.pitch_rad.sin_cos();
        let yaw_deg_s = mean_yaw_rate * deg;
        let gyro = [yaw_deg_s * sin_p, -s.pitch_rate_rad_s * deg, yaw_deg_s * cos_p];
        let force = [
            s.accel_mps2 + g * sin_p,
            s.lateral_accel_mps2,
            g * cos_p + s.speed_mps * s.speed_mps * s.vertical_curvature_per_m,
        ];
        let mut ch = [0.0f64; 6];
        let gyro_scale = [1.0, 1.0, 1.0 + err.gyro_scale_error];
        for i in 0..3 {
            ch[i] = gyro_scale[i] * gyro[i] + bias[i] + err.gyro_noise_deg_s * normal(rng);
            let f = ACCEL_CHANNEL_SIGN[i] * (1.0 + err.accel_scale_error[i]) * force[i];
            ch[3 + i] = f + err.accel_bias_mps2[i] + err.accel_noise_mps2 * normal(rng);
        }
        let temp_c = err.imu_temp_start_c + TEMP_RISE_C_PER_H * pc / 3600.0 + 0.01 * normal(rng);
        let temp_c = (temp_c / TEMP_STEP_C).round() * TEMP_STEP_C;
        if binary {
            w.write_all(&pc.to_le_bytes())?;
            for v in ch.iter().chain(std::iter::once(&temp_c)) {
                w.write_all(&(*v as f32).to_le_bytes())?;
            }
        } else {
            writeln!(
                w,
                "{pc:.4} {:.5} {:.5} {:.5} {:.5} {:.5} {:.5} {temp_c:.5}",
                ch[0], ch[1], ch[2], ch[3], ch[4], ch[5]
            )?;
        }
        out.records += 1;
        if k % SAMPLES_PER_PULSE == 0 {
            out.pulses_pc_s.push(pc);
            out.gyro_bias.push([t, bias[0], bias[1], bias[2]]);
        }
        k += 1;
    }
    Ok(out)
}

/// Writes MPEVENT*.TXT (one PC time per line), returns the line count.
pub fn write_mpevent(pulses_pc_s: &[f64], w: &mut impl Write) -> io::Result<u64> {
    for pc in pulses_pc_s {
        writeln!(w, "{pc:.6}")?;
    }
    Ok(pulses_pc_s.len() as u64)
}

/// GPS times at which the van passed each further [`CAMERA_SPACING_M`] of track.
pub fn camera_events(drive: &Drive) -> Vec<f64> {
    let step = 0.01;
    let mut out = Vec::new();
    let mut next = CAMERA_SPACING_M;
    let mut prev = (0.0, drive.plan.at(0.0).distance_m);
    let n = (drive.duration_s() / step).ceil() as u64;
    for j in 1..=n {
        let tau = (j as f64 * step).min(drive.duration_s());
        let d = drive.plan.at(tau).distance_m;
        while d >= next {
            let w = (next - prev.1) / (d - prev.1);
            out.push(drive.t0_s + prev.0 + w * (tau - prev.0));
            next += CAMERA_SPACING_M;
        }
        prev = (tau, d);
    }
    out
}

/// Writes POSEVENT*.TXT: channel 1 the camera events, channel 2 the sync pulses (their
/// GPS times with the event timing noise). Returns (data rows, ch1 events, ch2 events).
pub fn write_posevent(
    err: &SensorErrors,
    camera_s: &[f64],
    pulses_pc_s: &[f64],
    rng: &mut impl Rng,
    w: &mut impl Write,
) -> io::Result<(u64, u64, u64)> {
    writeln!(w, "Time_1 Event_1 Time_2 Event_2")?;
    let rows = camera_s.len().max(pulses_pc_s.len());
    for i in 0..rows {
        match camera_s.get(i) {
            Some(t) => write!(w, "{t:.6} {}", i + 1)?,
            None => w.write_all(b"- -")?,
        }
        match pulses_pc_s.get(i) {
            Some(&pc) => {
                let t = err.imu_clock.gps_time(pc) + err.event_time_sigma_s * normal(rng);
                writeln!(w, " {t:.6} {}", i + 1)?
            }
            None => w.write_all(b" - -\n")?,
        }
    }
    Ok((rows as u64, camera_s.len() as u64, pulses_pc_s.len() as u64))
}
