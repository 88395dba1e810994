//! Applanix SBET reference trajectory (SBET*.OUT): 136-byte records of 17 little-endian
//! f64, the true state of the reference point without added error.

use crate::motion::Drive;
use crate::output::WriteError;
use std::io::Write;

/// Record size, bytes.
pub const SBET_RECORD_BYTES: usize = 136;

/// Writes one record every `1/rate_hz` s over the drive; returns the record count.
///
/// Velocities are north/east/down (wander angle 0); body accelerations are the
/// kinematic accelerations (gravity removed) and body rates are in x forward, y right,
/// z down.
pub fn write_sbet(drive: &Drive, rate_hz: f64, w: &mut impl Write) -> Result<u64, WriteError> {
    let n = (drive.duration_s() * rate_hz + 1e-9).floor() as u64;
    let mut rec = [0u8; SBET_RECORD_BYTES];
    for k in 0..=n {
        let t = drive.t0_s + k as f64 / rate_hz;
        let s = drive.state(t);
        let (lat, lon) = drive.geographic(&s)?;
        let v_h = s.speed_grid_mps / s.ground_to_grid;
        let (sin_h, cos_h) = s.heading_true_rad.sin_cos();
        let (sin_p, cos_p) = s.pitch_rad.sin_cos();
        let fields = [
            t,
            lat.to_radians(),
            lon.to_radians(),
            s.height_m,
            v_h * cos_h,
            v_h * sin_h,
            -s.speed_mps * sin_p,
            0.0,
            s.pitch_rad,
            s.heading_true_rad,
            0.0,
            s.accel_mps2,
            -s.lateral_accel_mps2,
            -s.speed_mps * s.speed_mps * s.vertical_curvature_per_m,
            s.yaw_rate_rad_s * sin_p,
            s.pitch_rate_rad_s,
            -s.yaw_rate_rad_s * cos_p,
        ];
        for (i, v) in fields.iter().enumerate() {
            rec[i * 8..i * 8 + 8].copy_from_slice(&v.to_le_bytes());
        }
        w.write_all(&rec)?;
    }
    Ok(n + 1)
}
