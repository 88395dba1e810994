//! Height: the climb of the wheels (`Δd·sin(pitch)`) fused with the GNSS heights, whose
//! error wanders slowly (a Gauss–Markov state), smoothed by RTS. A third state is the
//! pitch offset (accelerometer bias, sensor mounting): left alone, 0.1° of it climbs
//! 1.7 m per kilometre.

use crate::gnss::GnssMeasurement;
use crate::kalman::{rts_each, update, Step};
use nalgebra::{Matrix3, SMatrix, Vector1, Vector3};

/// Heights per epoch, m (`NaN` everywhere without GNSS heights), and their σ.
pub fn fuse_height(
    epochs_s: &[f64],
    climb_m: &[f64],
    slope_m: &[f64],
    meas: &[GnssMeasurement],
) -> (Vec<f64>, Vec<f64>) {
    let n = epochs_s.len();
    let good: Vec<&GnssMeasurement> = meas.iter().filter(|m| m.height_m.is_finite()).collect();
    let Some(first) = good.first() else { return (vec![f64::NAN; n], vec![f64::NAN; n]) };
    let vert = first.model.vertical_sigma_m.max(0.01);
    let tau = first.model.correlation_time_s.max(1.0);
    // Pitch noise after the offset: ≈ 0.05° (1e-3 of the distance).
    let climb_sigma_per_m = 1e-3;
    // Pitch offset: up to a few degrees of sensor mounting, nearly constant.
    let (offset_sigma_rad, offset_rw_rad_rts) = (3f64.to_radians(), 1e-5f64);
    let mut x = Vector3::new(first.height_m, 0.0, 0.0);
    let mut p =
        Matrix3::from_diagonal(&Vector3::new(vert * vert * 4.0, vert * vert, offset_sigma_rad.powi(2)));
    let h = SMatrix::<f64, 1, 3>::new(1.0, 1.0, 0.0);
    let r = SMatrix::<f64, 1, 1>::new((0.2 * vert).powi(2));
    let mut steps = Vec::with_capacity(n);
    steps.push(Step { f: Matrix3::identity(), x_pred: x, p_pred: p, x_filt: x, p_filt: p });
    let mut j = 0;
    while j < good.len() && good[j].time_s <= epochs_s[0] {
        j += 1;
    }
    for i in 0..n.saturating_sub(1) {
        let dt = epochs_s[i + 1] - epochs_s[i];
        let phi = (-dt / tau).exp();
        let f = Matrix3::new(1.0, 0.0, -slope_m[i], 0.0, phi, 0.0, 0.0, 0.0, 1.0);
        x = Vector3::new(x[0] + climb_m[i] - slope_m[i] * x[2], x[1] * phi, x[2]);
        let q = Matrix3::from_diagonal(&Vector3::new(
            (climb_sigma_per_m * slope_m[i]).powi(2) + 1e-6 * dt,
            (0.8 * vert).powi(2) * (1.0 - phi * phi),
            offset_rw_rad_rts.powi(2) * dt,
        ));
        p = f * p * f.transpose() + q;
        let (xp, pp) = (x, p);
        while j < good.len() && good[j].time_s <= epochs_s[i + 1] {
            let nu = Vector1::new(good[j].height_m - (x[0] + x[1]));
            update(&mut x, &mut p, nu, &h, &r, 25.0);
            j += 1;
        }
        steps.push(Step { f, x_pred: xp, p_pred: pp, x_filt: x, p_filt: p });
    }
    let (mut heights, mut sigmas) = (vec![0.0; steps.len()], vec![0.0; steps.len()]);
    rts_each(&steps, |k, x, p| {
        heights[k] = x[0];
        sigmas[k] = p[(0, 0)].max(0.0).sqrt();
    });
    (heights, sigmas)
}
