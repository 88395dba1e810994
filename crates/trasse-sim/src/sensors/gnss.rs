//! Low-cost GNSS receiver: GGA and RMC sentences at 1 Hz (or the rate of
//! [`SensorErrors::gnss_rate_hz`]) (GPS1.NMEA).
//!
//! The position error is a first-order Gauss–Markov process per axis (east, north,
//! up): `e[k+1] = φ·e[k] + σ·√(1 − φ²)·w`, `φ = exp(−Δt/τ)`, started from its
//! stationary distribution — the slowly wandering error of a single-frequency receiver —
//! plus, where the errors say so, a white part per horizontal axis and multipath jumps
//! (constant offsets for a while).
//! HDOP and the satellite count vary slowly. During the outage the receiver first
//! reports fix quality 0 (GGA) / status V (RMC), then falls silent for its last 10 s.
//! UTC = GPS − 18 s; sentences end with CR LF as NMEA 0183 prescribes.

use crate::gpstime::gps_to_utc;
use crate::motion::Drive;
use crate::output::WriteError;
use crate::sensor_errors::SensorErrors;
use rand::Rng;
use rand_distr::StandardNormal;
use std::fmt::Write as _;
use std::io::{self, Write};

/// Knots per m/s.
const KNOTS_PER_MPS: f64 = 3600.0 / 1852.0;
/// Talker of all sentences (multi-constellation receiver).
const TALKER: &str = "GN";

/// Counts and the true error series of the NMEA log.
pub struct GnssOutput {
    /// GGA sentences.
    pub gga: u64,
    /// GGA sentences with a fix (quality ≠ 0).
    pub gga_fix: u64,
    /// RMC sentences.
    pub rmc: u64,
    /// True position error per epoch with a fix: `[gps_time_s, east_m, north_m, up_m]`.
    pub errors: Vec<[f64; 4]>,
}

/// NMEA checksum: XOR of the bytes between `$` and `*`.
pub fn nmea_checksum(body: &str) -> u8 {
    body.bytes().fold(0, |c, b| c ^ b)
}

/// Appends `ddmm.mmmmmm` (latitude, `deg_digits` = 2) or `dddmm.mmmmmm` (longitude, 3)
/// and the hemisphere letter.
fn push_angle(out: &mut String, value_deg: f64, deg_digits: usize, pos: char, neg: char) {
    let micro_min = (value_deg.abs() * 60.0e6).round() as u64;
    let (deg, rem) = (micro_min / 60_000_000, micro_min % 60_000_000);
    let _ = write!(
        out,
        "{deg:0deg_digits$}{:02}.{:06},{}",
        rem / 1_000_000,
        rem % 1_000_000,
        if value_deg < 0.0 { neg } else { pos }
    );
}

fn finish(out: &mut String, w: &mut impl Write) -> io::Result<()> {
    let cs = nmea_checksum(&out[1..]);
    let _ = write!(out, "*{cs:02X}\r\n");
    w.write_all(out.as_bytes())
}

/// Writes GPS1.NMEA for the drive.
pub fn write_nmea(
    drive: &Drive,
    err: &SensorErrors,
    gps_week: u16,
    rng: &mut impl Rng,
    w: &mut impl Write,
) -> Result<GnssOutput, WriteError> {
    let rate_hz = err.gnss_rate_hz;
    let phi = (-1.0 / (rate_hz * err.gnss_tau_s)).exp();
    let drive_sigma = (1.0 - phi * phi).sqrt();
    let sig = [err.gnss_sigma_horizontal_m, err.gnss_sigma_horizontal_m, err.gnss_sigma_vertical_m];
    let mut e: [f64; 3] = std::array::from_fn(|i| sig[i] * rng.sample::<f64, _>(StandardNormal));
    let hdop_phase = rng.random_range(0.0..std::f64::consts::TAU);
    let mut out = GnssOutput { gga: 0, gga_fix: 0, rmc: 0, errors: Vec::new() };
    let mut line = String::with_capacity(128);
    let (mut hms, mut date) = (String::with_capacity(12), String::with_capacity(8));
    let mut last_cog = drive.state(drive.t0_s).heading_true_rad.to_degrees();
    let first = drive.t0_s.ceil();
    // Epoch k at first + k/rate (exact integers at 1 Hz, no accumulated rounding).
    for k in 0u64.. {
        let epoch_g = first + k as f64 / rate_hz;
        if epoch_g > drive.t_end_s() {
            break;
        }
        if k > 0 {
            for (i, ei) in e.iter_mut().enumerate() {
                *ei = phi * *ei + sig[i] * drive_sigma * rng.sample::<f64, _>(StandardNormal);
            }
        }
        let speed_noise: f64 = err.gnss_speed_sigma_mps * rng.sample::<f64, _>(StandardNormal);
        let outage = err.gnss_outage.filter(|o| epoch_g >= o.start_s && epoch_g < o.end_s);
        if outage.is_some_and(|o| epoch_g >= o.silent_from_s) {
            continue;
        }
        let utc = gps_to_utc(gps_week, epoch_g);
        hms.clear();
        let _ = write!(hms, "{:02}{:02}{:05.2}", utc.hour, utc.minute, utc.second);
        // Multipath and white error on top of the wandering one (drawn only when the
        // errors have them, so that the default receiver's draws stay as they were).
        let jump = err.gnss_multipath.iter().find(|j| epoch_g >= j.start_s && epoch_g < j.end_s);
        let (mut ex, mut ey) = jump.map_or((0.0, 0.0), |j| (j.east_m, j.north_m));
        if err.gnss_white_sigma_m > 0.0 {
            ex += err.gnss_white_sigma_m * rng.sample::<f64, _>(StandardNormal);
            ey += err.gnss_white_sigma_m * rng.sample::<f64, _>(StandardNormal);
        }
        date.clear();
        let _ = write!(date, "{:02}{:02}{:02}", utc.day, utc.month, utc.year.rem_euclid(100));
        line.clear();
        if outage.is_some() {
            let _ = write!(line, "${TALKER}GGA,{hms},,,,,0,00,99.99,,,,,,");
            finish(&mut line, w)?;
            line.clear();
            let _ = write!(line, "${TALKER}RMC,{hms},V,,,,,,,{date},,,N");
            finish(&mut line, w)?;
            out.gga += 1;
            out.rmc += 1;
            continue;
        }
        let s = drive.state(epoch_g);
        let (lat, lon) = drive.crs.to_geographic(s.easting_m + e[0] + ex, s.northing_m + e[1] + ey)?;
        let tau = epoch_g - drive.t0_s;
        let hdop = 1.1 + 0.35 * (std::f64::consts::TAU * tau / 600.0 + hdop_phase).sin();
        let sats = (13.0 - 4.0 * hdop).round().clamp(4.0, 12.0) as u32;
        let _ = write!(line, "${TALKER}GGA,{hms},");
        push_angle(&mut line, lat, 2, 'N', 'S');
        line.push(',');
        push_angle(&mut line, lon, 3, 'E', 'W');
        let _ = write!(
            line,
            ",1,{sats:02},{hdop:.2},{:.3},M,{:.3},M,,",
            s.height_m + e[2] - err.geoid_separation_m,
            err.geoid_separation_m
        );
        finish(&mut line, w)?;
        let sog_mps = (s.speed_grid_mps / s.ground_to_grid + speed_noise).abs();
        if s.speed_grid_mps > 1.0 {
            last_cog = s.heading_true_rad.to_degrees();
        }
        line.clear();
        let _ = write!(line, "${TALKER}RMC,{hms},A,");
        push_angle(&mut line, lat, 2, 'N', 'S');
        line.push(',');
        push_angle(&mut line, lon, 3, 'E', 'W');
        let _ = write!(line, ",{:.3},{last_cog:.2},{date},,,A", sog_mps * KNOTS_PER_MPS);
        finish(&mut line, w)?;
        out.gga += 1;
        out.gga_fix += 1;
        out.rmc += 1;
        out.errors.push([epoch_g, e[0] + ex, e[1] + ey, e[2]]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_of_a_known_sentence() {
        // The classic example from the NMEA literature.
        let body = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,";
        assert_eq!(nmea_checksum(body), 0x47);
        let mut s = String::new();
        push_angle(&mut s, 48.1173, 2, 'N', 'S');
        assert_eq!(s, "4807.038000,N");
        s.clear();
        push_angle(&mut s, -9.999_999_999_9, 3, 'E', 'W');
        assert_eq!(s, "01000.000000,W");
    }
}
