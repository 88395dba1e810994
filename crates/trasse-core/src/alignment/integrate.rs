//! Position integrals of elements whose curvature is linear in station.
//!
//! Along an element the azimuth is `θ(u) = θ₀ − (κ₀·u + c·u²/2)` (`c = dκ/ds`, the
//! crate's sign convention: a left turn lowers the azimuth) and the position is
//! `E(s) = E₀ + ∫₀ˢ sin θ(u) du`, `N(s) = N₀ + ∫₀ˢ cos θ(u) du` — for a clothoid these
//! are the (generalised) Fresnel integrals of thesis eq. 2.19–2.24.
//!
//! Lines and arcs use closed forms (the arc by its chord `2·sin(κs/2)/κ`, stable for
//! `κ → 0`). Clothoids use composite 10-point Gauss–Legendre quadrature with panels
//! short enough that the azimuth changes by at most 0.3 rad across one; the truncation
//! error is then below 1e-12 of the element length, i.e. ≪ 1 mm over 1 km (tested
//! against the Fresnel power series [`fresnel`] and against the arc closed form).
//! Unlike the textbook route through the clothoid's origin (`κ = 0`), this stays exact
//! for egg-shaped clothoids whose origin lies kilometres away.

/// Gauss–Legendre abscissae on [−1, 1] (positive half) for 10 points.
const GL_X: [f64; 5] = [
    0.148_874_338_981_631_2,
    0.433_395_394_129_247_2,
    0.679_409_568_299_024_4,
    0.865_063_366_688_984_5,
    0.973_906_528_517_171_7,
];
/// Matching Gauss–Legendre weights.
const GL_W: [f64; 5] = [
    0.295_524_224_714_752_9,
    0.269_266_719_309_996_3,
    0.219_086_362_515_982,
    0.149_451_349_150_580_6,
    0.066_671_344_308_688_1,
];

/// Largest azimuth change within one quadrature panel, rad.
const MAX_PANEL_TURN_RAD: f64 = 0.3;

/// `sin(x)/x`, stable at 0.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// Displacement `(dE, dN)` after arc length `s` from azimuth `theta0` with curvature
/// `k0 + c·u` (1/m, positive left).
pub fn displacement(theta0_rad: f64, k0_per_m: f64, c_per_m2: f64, s_m: f64) -> (f64, f64) {
    if c_per_m2 == 0.0 {
        // Line or arc: the chord has length s·sinc(κs/2) along the mean azimuth.
        let half_turn = 0.5 * k0_per_m * s_m;
        let chord = s_m * sinc(half_turn);
        let dir = theta0_rad - half_turn;
        return (chord * dir.sin(), chord * dir.cos());
    }
    let max_k = k0_per_m.abs().max((k0_per_m + c_per_m2 * s_m).abs());
    let total_turn_bound = max_k * s_m.abs();
    let panels = 1 + (total_turn_bound / MAX_PANEL_TURN_RAD) as usize;
    let h = s_m / panels as f64;
    let (mut de, mut dn) = (0.0, 0.0);
    for p in 0..panels {
        let mid = (p as f64 + 0.5) * h;
        for (x, w) in GL_X.iter().zip(GL_W) {
            for u in [mid - 0.5 * h * x, mid + 0.5 * h * x] {
                let th = theta0_rad - (k0_per_m * u + 0.5 * c_per_m2 * u * u);
                let (sn, cs) = th.sin_cos();
                de += w * sn;
                dn += w * cs;
            }
        }
    }
    (de * 0.5 * h, dn * 0.5 * h)
}

/// Normalised Fresnel integrals `C(t) = ∫₀ᵗ cos(πu²/2) du`, `S(t) = ∫₀ᵗ sin(πu²/2) du`
/// by their power series. Meant for `|t| ≤ 3` (absolute error ≤ 1e-10 there), which
/// covers any clothoid with `L ≤ 3·A·√π`; used by tests and closed-form checks.
pub fn fresnel(t: f64) -> (f64, f64) {
    // ∫₀ᵗ exp(iz(u)) du with z = πu²/2 is Σₙ iⁿ zⁿ t / (n!(2n+1)), z = πt²/2:
    // even n feed C, odd n feed S, and the sign flips every second pair.
    let z = std::f64::consts::FRAC_PI_2 * t * t;
    let (mut c, mut s) = (0.0, 0.0);
    let mut magnitude = 1.0; // zⁿ/n!
    for n in 0..400u32 {
        let contrib = magnitude * t / f64::from(2 * n + 1);
        let signed = if n % 4 < 2 { contrib } else { -contrib };
        if n % 2 == 0 {
            c += signed;
        } else {
            s += signed;
        }
        if contrib.abs() < 1e-18 && f64::from(n) > z {
            break;
        }
        magnitude *= z / f64::from(n + 1);
    }
    (c, s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_known_values() {
        // Reference values: composite Simpson with 200 000 panels (independent of the series).
        let (c, s) = fresnel(1.0);
        assert!((c - 0.779_893_400_376_823).abs() < 1e-12, "C(1) = {c}");
        assert!((s - 0.438_259_147_390_355).abs() < 1e-12, "S(1) = {s}");
        let (c, s) = fresnel(2.5);
        assert!((c - 0.457_413_009_641_770).abs() < 1e-10, "C(2.5) = {c}");
        assert!((s - 0.619_181_755_819_606).abs() < 1e-10, "S(2.5) = {s}");
    }

    #[test]
    fn clothoid_from_tangent_matches_fresnel_over_1km() {
        // Clothoid A = 400 m from κ = 0, heading north, turning right (κ < 0):
        // local x along the start tangent, y to the right.
        let a = 400.0f64;
        let c = -1.0 / (a * a);
        let scale = a * std::f64::consts::PI.sqrt();
        for s in [10.0, 250.0, 600.0, 1000.0] {
            let (de, dn) = displacement(0.0, 0.0, c, s);
            let (fc, fs) = fresnel(s / scale);
            let (x, y) = (scale * fc, scale * fs);
            assert!((dn - x).abs() < 1e-9, "s={s}: along {dn} vs {x}");
            assert!((de - y).abs() < 1e-9, "s={s}: offset {de} vs {y}");
        }
    }

    #[test]
    fn near_constant_clothoid_agrees_with_arc() {
        let k = 1.0 / 550.0;
        let (e0, n0) = displacement(1.0, k, 0.0, 800.0);
        let (e1, n1) = displacement(1.0, k, 1e-15, 800.0);
        assert!((e0 - e1).abs() < 1e-6 && (n0 - n1).abs() < 1e-6);
        // The arc closed form: end point on the circle of radius R.
        let r = 1.0 / k;
        let (ce, cn) = (
            (1.0f64 - std::f64::consts::FRAC_PI_2).sin() * r,
            (1.0f64 - std::f64::consts::FRAC_PI_2).cos() * r,
        );
        let d = ((e0 - ce).powi(2) + (n0 - cn).powi(2)).sqrt();
        assert!((d - r).abs() < 1e-9, "distance to centre {d}");
    }
}
