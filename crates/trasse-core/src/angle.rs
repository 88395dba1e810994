//! Small angle helpers shared by all stages (the heading convention lives in the crate docs).

use std::f64::consts::{PI, TAU};

/// Normalises an azimuth to `[0, 2π)`.
pub fn normalize_azimuth(azimuth_rad: f64) -> f64 {
    let a = azimuth_rad.rem_euclid(TAU);
    // rem_euclid can return exactly TAU for tiny negative inputs.
    if a >= TAU {
        0.0
    } else {
        a
    }
}

/// Wraps an angle difference to `(−π, π]`.
pub fn wrap_pi(angle_rad: f64) -> f64 {
    let a = (angle_rad + PI).rem_euclid(TAU) - PI;
    if a <= -PI {
        a + TAU
    } else {
        a
    }
}

/// The mathematical angle (counter-clockwise from the x axis = east, as IFC and
/// OpenDRIVE state directions) of an azimuth (clockwise from north), unwrapped:
/// `π/2 − azimuth`. The map is its own inverse, so it also turns such an angle back
/// into an azimuth; callers wrap the result as their format wants.
pub fn azimuth_to_math_angle(azimuth_rad: f64) -> f64 {
    std::f64::consts::FRAC_PI_2 - azimuth_rad
}

/// Unit direction (dE, dN) of an azimuth clockwise from north.
pub fn azimuth_to_unit(azimuth_rad: f64) -> (f64, f64) {
    let (s, c) = azimuth_rad.sin_cos();
    (s, c)
}

/// Azimuth (clockwise from north, `[0, 2π)`) of the vector (dE, dN).
pub fn azimuth_of(d_e: f64, d_n: f64) -> f64 {
    normalize_azimuth(d_e.atan2(d_n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn azimuth_of_cardinal_directions() {
        assert!((azimuth_of(0.0, 1.0) - 0.0).abs() < 1e-15);
        assert!((azimuth_of(1.0, 0.0) - PI / 2.0).abs() < 1e-15);
        assert!((azimuth_of(0.0, -1.0) - PI).abs() < 1e-15);
        assert!((azimuth_of(-1.0, 0.0) - 1.5 * PI).abs() < 1e-15);
    }

    #[test]
    fn wrap_pi_range() {
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(0.5) - 0.5).abs() < 1e-15);
        assert!((normalize_azimuth(-0.1) - (TAU - 0.1)).abs() < 1e-12);
    }
}
