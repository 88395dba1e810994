//! WGS84 Earth-centred Earth-fixed (ECEF) coordinates to geodetic latitude, longitude
//! and ellipsoidal height, and the local north-east-down (NED) frame — what the
//! comma2k19 `global_pose` (ECEF) needs to become reference epochs.

/// WGS84 semi-major axis, m.
pub const WGS84_A: f64 = 6_378_137.0;
/// WGS84 flattening.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;
/// WGS84 first eccentricity squared `e² = f(2 − f)`.
pub const WGS84_E2: f64 = WGS84_F * (2.0 - WGS84_F);

/// Geodetic `(lat_rad, lon_rad, height_m)` to ECEF `[x, y, z]` in metres.
pub fn geodetic_to_ecef(lat_rad: f64, lon_rad: f64, height_m: f64) -> [f64; 3] {
    let (sl, cl) = lat_rad.sin_cos();
    let n = WGS84_A / (1.0 - WGS84_E2 * sl * sl).sqrt();
    [
        (n + height_m) * cl * lon_rad.cos(),
        (n + height_m) * cl * lon_rad.sin(),
        (n * (1.0 - WGS84_E2) + height_m) * sl,
    ]
}

/// ECEF `[x, y, z]` (m) to geodetic `(lat_rad, lon_rad, height_m)` on WGS84.
///
/// Fixed-point iteration on the latitude, `tan φ = z / (p (1 − e² N/(N + h)))` with
/// `p = √(x² + y²)` (Heiskanen & Moritz, *Physical Geodesy*, 1967, §5-3); it gains
/// about three decimal digits per step near the Earth's surface, so 8 steps reach
/// well below a millimetre. Near the poles the height uses the z form to stay stable.
pub fn ecef_to_geodetic(ecef: [f64; 3]) -> (f64, f64, f64) {
    let [x, y, z] = ecef;
    let lon = y.atan2(x);
    let p = x.hypot(y);
    let mut lat = z.atan2(p * (1.0 - WGS84_E2));
    let mut h = 0.0;
    for _ in 0..8 {
        let s = lat.sin();
        let n = WGS84_A / (1.0 - WGS84_E2 * s * s).sqrt();
        h = if lat.cos().abs() > 1e-3 { p / lat.cos() - n } else { z / s - n * (1.0 - WGS84_E2) };
        lat = z.atan2(p * (1.0 - WGS84_E2 * n / (n + h)));
    }
    (lat, lon, h)
}

/// Rows of the rotation from ECEF to the local NED frame at `(lat, lon)`:
/// `v_ned = R · v_ecef` with `R = [north; east; down]`.
pub fn ecef_to_ned_rotation(lat_rad: f64, lon_rad: f64) -> [[f64; 3]; 3] {
    let (sl, cl) = lat_rad.sin_cos();
    let (so, co) = lon_rad.sin_cos();
    [[-sl * co, -sl * so, cl], [-so, co, 0.0], [-cl * co, -cl * so, -sl]]
}

/// `m · v`.
pub fn mat_vec(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

/// Rotation matrix of a Hamilton unit quaternion `[w, x, y, z]` (normalised first).
pub fn quat_to_matrix(q: [f64; 4]) -> [[f64; 3]; 3] {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let [w, x, y, z] = q.map(|c| c / n);
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

/// Roll, pitch and heading (rad; ZYX Euler angles of the body in NED) of a body whose
/// forward/right/down axes are the columns of `body_to_ecef`, at `(lat, lon)`.
/// Heading is the true azimuth of the forward axis clockwise from north in `[0, 2π)`,
/// pitch positive nose up.
pub fn attitude_in_ned(body_to_ecef: &[[f64; 3]; 3], lat_rad: f64, lon_rad: f64) -> (f64, f64, f64) {
    let r = ecef_to_ned_rotation(lat_rad, lon_rad);
    let col = |j: usize| mat_vec(&r, [body_to_ecef[0][j], body_to_ecef[1][j], body_to_ecef[2][j]]);
    let (f, rt, d) = (col(0), col(1), col(2));
    let heading = f[1].atan2(f[0]).rem_euclid(std::f64::consts::TAU);
    let pitch = (-f[2]).clamp(-1.0, 1.0).asin();
    let roll = rt[2].atan2(d[2]);
    (roll, pitch, heading)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecef_round_trip_is_sub_millimetre() {
        for (lat, lon, h) in
            [(48.78f64, 9.18f64, 300.0), (37.72, -122.47, 33.0), (-33.9, 18.4, 0.0), (89.99, 10.0, 5.0)]
        {
            let x = geodetic_to_ecef(lat.to_radians(), lon.to_radians(), h);
            let (la, lo, hh) = ecef_to_geodetic(x);
            assert!((la.to_degrees() - lat).abs() < 1e-10, "{lat}");
            assert!((lo.to_degrees() - lon).abs() < 1e-10);
            assert!((hh - h).abs() < 1e-3, "{h} vs {hh}");
        }
        // The equator at the prime meridian: x = a exactly.
        let (la, lo, h) = ecef_to_geodetic([WGS84_A + 10.0, 0.0, 0.0]);
        assert!(la.abs() < 1e-15 && lo == 0.0 && (h - 10.0).abs() < 1e-9);
    }

    #[test]
    fn attitude_of_a_level_body_facing_east() {
        let (lat, lon) = (0.8f64, 0.2f64);
        // Body axes in NED: forward = east, right = south, down = down; to ECEF with Rᵀ.
        let r = ecef_to_ned_rotation(lat, lon);
        let ned_cols = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let mut b2e = [[0.0; 3]; 3];
        for (j, c) in ned_cols.iter().enumerate() {
            for i in 0..3 {
                b2e[i][j] = (0..3).map(|k| r[k][i] * c[k]).sum();
            }
        }
        let (roll, pitch, heading) = attitude_in_ned(&b2e, lat, lon);
        assert!(roll.abs() < 1e-12 && pitch.abs() < 1e-12);
        assert!((heading - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let id = quat_to_matrix([2.0, 0.0, 0.0, 0.0]);
        assert_eq!(id, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    }
}
