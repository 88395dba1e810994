//! One dead-reckoning step of the fusion filter: the nominal state moved by the
//! interval's distance and heading change (eq. 3.10–3.11, midpoint heading), its
//! Jacobian and the process noise of the sensors.

use super::{DrInputs, DrNoise, BIAS, E, GE, GN, GS, MS, N, PSI, SCALE, VS};
use crate::grid::GridModel;
use trasse_core::Result;

/// One propagation step: the nominal update of `x` and the Jacobian and process noise.
pub(super) fn propagate(
    x: &mut VS,
    i: usize,
    inp: &DrInputs,
    grid: &mut GridModel,
    noise: &DrNoise,
    gnss_tau_s: f64,
    gnss_sigma_m: f64,
) -> Result<(MS, MS, [f64; 2])> {
    let dt = inp.epochs_s[i + 1] - inp.epochs_s[i];
    let gf = grid.factors(x[E], x[N])?;
    let k = gf.ground_to_grid(inp.height_m);
    let ds = inp.ground_m[i];
    let still = inp.still[i];
    // The gyro reads (1 + s_g) times the turn: the turn is its increment, bias removed,
    // over (1 + s_g) ≈ times (1 − s_g).
    let (turn, bias_gain) = if still { (0.0, 0.0) } else { (inp.dpsi_rad[i] - x[BIAS] * dt, dt) };
    let dpsi = turn * (1.0 - x[GS]);
    let psi_mid = x[PSI] + 0.5 * dpsi;
    let (s, c) = psi_mid.sin_cos();
    let d = (1.0 + x[SCALE]) * k * ds;
    let de = d * s;
    let dn = d * c;
    let phi = (-dt / gnss_tau_s).exp();

    let mut f = MS::identity();
    f[(E, PSI)] = d * c;
    f[(E, BIAS)] = -0.5 * bias_gain * d * c;
    f[(E, SCALE)] = k * ds * s;
    f[(N, PSI)] = -d * s;
    f[(N, BIAS)] = 0.5 * bias_gain * d * s;
    f[(N, SCALE)] = k * ds * c;
    f[(PSI, BIAS)] = -bias_gain;
    f[(E, GS)] = -0.5 * turn * d * c;
    f[(N, GS)] = 0.5 * turn * d * s;
    f[(PSI, GS)] = -turn;
    f[(GE, GE)] = phi;
    f[(GN, GN)] = phi;

    let mut q = MS::zeros();
    // Distance noise along the track.
    let sd2 = (k * noise.distance_sigma_m).powi(2) * if ds == 0.0 { 0.0 } else { 1.0 };
    q[(E, E)] += sd2 * s * s;
    q[(E, N)] += sd2 * s * c;
    q[(N, E)] += sd2 * s * c;
    q[(N, N)] += sd2 * c * c;
    // Heading noise, also moving the position through the midpoint heading.
    if !still {
        let qpsi = noise.gyro_arw_deg_rts.to_radians().powi(2) * dt;
        let g = [0.5 * d * c, -0.5 * d * s, 1.0];
        let idx = [E, N, PSI];
        for a in 0..3 {
            for b in 0..3 {
                q[(idx[a], idx[b])] += qpsi * g[a] * g[b];
            }
        }
    }
    let qp = noise.position_rw_m_rts.powi(2) * dt * if ds == 0.0 { 0.0 } else { 1.0 };
    q[(E, E)] += qp;
    q[(N, N)] += qp;
    q[(BIAS, BIAS)] = noise.gyro_bias_rw_deg_s_rts.to_radians().powi(2) * dt;
    q[(SCALE, SCALE)] = noise.odometer_scale_rw_rts.powi(2) * dt;
    let qg = gnss_sigma_m.powi(2) * (1.0 - phi * phi);
    q[(GE, GE)] = qg;
    q[(GN, GN)] = qg;

    x[E] += de;
    x[N] += dn;
    x[PSI] += dpsi;
    x[GE] *= phi;
    x[GN] *= phi;
    Ok((f, q, [de, dn]))
}
