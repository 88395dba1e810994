//! The thesis's own test of the filter (§6.3.2, eq. 6.55–6.60): a speed profile
//! `v = 9.4248 − 300·ω·cos(ωt)`, ω = 2π/200, that falls to zero every 200 s (so the
//! wheels stop counting around those moments), an accelerometer with bias 0.02 m/s²
//! and scale error 3.5 %, and ABS pulses quantised at 0.0367 m.

use super::*;
use crate::resample::integral_at;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

const W: f64 = std::f64::consts::TAU / 200.0;
const SF: f64 = 0.0367;

fn true_d(t: f64) -> f64 {
    9.4248 * t - 300.0 * (W * t).sin()
}
fn true_v(t: f64) -> f64 {
    9.4248 - 300.0 * W * (W * t).cos()
}
fn true_a(t: f64) -> f64 {
    300.0 * W * W * (W * t).sin()
}

struct Sim {
    epochs: Vec<f64>,
    abs_d: Vec<f64>,
    live: Vec<bool>,
    fx: Vec<f64>,
}

fn simulate(seconds: f64, threshold: f64, accel_noise: f64, seed: u64) -> Sim {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, accel_noise).unwrap();
    let imu_t: Vec<f64> = (0..=(seconds * 100.0) as usize).map(|i| i as f64 * 0.01).collect();
    let imu_a: Vec<f64> = imu_t.iter().map(|&t| 1.035 * true_a(t) + 0.02 + noise.sample(&mut rng)).collect();
    let epochs: Vec<f64> = (0..=(seconds * 10.0) as usize).map(|i| i as f64 * 0.1).collect();
    let cum = integral_at(&imu_t, &imu_a, &epochs);
    let fx = cum.windows(2).map(|w| w[1] - w[0]).collect();
    let (abs_d, live) = wheels(&epochs, true_v, threshold);
    Sim { epochs, abs_d, live, fx }
}

/// ABS distance per interval and whether it counted pulses, for the speed `v`: the
/// wheels count only above the threshold, so the counted distance is integrated finely.
fn wheels(epochs: &[f64], v: impl Fn(f64) -> f64, threshold: f64) -> (Vec<f64>, Vec<bool>) {
    let (mut counted, mut pulses_prev, mut abs_d, mut live) = (0.0, 0.0, Vec::new(), Vec::new());
    for w in epochs.windows(2) {
        let sub = 50;
        for j in 0..sub {
            let t = w[0] + (j as f64 + 0.5) * (w[1] - w[0]) / sub as f64;
            if v(t) > threshold {
                counted += v(t) * (w[1] - w[0]) / sub as f64;
            }
        }
        let pulses = (counted / SF).floor();
        abs_d.push((pulses - pulses_prev) * SF);
        live.push(pulses > pulses_prev);
        pulses_prev = pulses;
    }
    (abs_d, live)
}

/// The filter over a simulated drive, pitch nil.
fn filter(sim: &Sim, tuning: &AccelTuning) -> AccelFilterOutput {
    let pitch = vec![0.0; sim.epochs.len()];
    let inp = AccelInputs {
        epochs_s: &sim.epochs,
        abs_distance_m: &sim.abs_d,
        abs_live: &sim.live,
        fx_dv_mps: &sim.fx,
        pitch_rad: &pitch,
    };
    abs_accel_filter(&inp, tuning)
}

#[test]
fn thesis_simulation_recovers_bias_scale_and_bridges_gaps() {
    let sim = simulate(600.0, 0.367, 0.025, 7);
    let tuning = AccelTuning { still_below_mps: None, ..AccelTuning::from_specs(0.367) };
    let out = filter(&sim, &tuning);
    let n = sim.epochs.len();
    let b = out.bias_mps2[n / 2];
    let s = out.scale_error[n / 2];
    eprintln!("bias {b} scale {s}; gaps {:?}", out.gaps);
    assert!((b - 0.02).abs() < 0.002, "bias {b}");
    assert!((s - 0.035).abs() < 0.01, "scale {s}");
    // Gaps around t = 200 s and 400 s (and the start and end): bridged distance vs truth.
    let inner: Vec<_> = out.gaps.iter().filter(|g| g.start_s > 1.0 && g.end_s < 599.0).collect();
    assert_eq!(inner.len(), 2, "{:?}", out.gaps);
    for g in inner {
        let truth = true_d(g.end_s) - true_d(g.start_s);
        let err = g.bridged_distance_m - truth;
        eprintln!(
            "gap {:.1}–{:.1} s: bridged {:.3} m, truth {truth:.3} m, σ {:.3}",
            g.start_s, g.end_s, g.bridged_distance_m, g.bridged_sigma_m
        );
        assert!(err.abs() < 0.15, "gap {g:?}: truth {truth}");
        assert!(
            err.abs() < 4.0 * g.bridged_sigma_m + 0.02,
            "σ {} too optimistic for error {err}",
            g.bridged_sigma_m
        );
    }
    // Distance increments against the truth while the wheels count.
    let mut se = 0.0;
    let mut cnt = 0.0;
    let inc = out.increments_m();
    #[allow(clippy::needless_range_loop)]
    for i in 0..n - 1 {
        if sim.live[i] {
            let e = inc[i] - (true_d(sim.epochs[i + 1]) - true_d(sim.epochs[i]));
            se += e * e;
            cnt += 1.0;
        }
    }
    let rms = (se / cnt).sqrt();
    eprintln!("increment RMS {rms}");
    assert!(rms < 0.01, "increment RMS {rms}");
}

#[test]
fn thesis_tuning_runs_and_follows_the_wheels() {
    let sim = simulate(300.0, 0.367, 0.025, 9);
    let out = filter(&sim, &AccelTuning::thesis(0.367));
    let k = 1500; // t = 150 s, far from the gaps
    let err = out.distance_m[k] - out.distance_m[1000] - (true_d(150.0) - true_d(100.0));
    assert!(err.abs() < 0.1, "{err}");
    assert!((out.speed_mps[k] - true_v(150.0)).abs() < 0.1);
}

/// Wheels, accelerometer and epochs of a drive at 5 m/s that brakes at 0.8 m/s² at
/// t = 60 s and stands from 66.25 s until `resume_s` (then starts off at 0.8 m/s²
/// back to 5 m/s), logged until `seconds`; the accelerometer's bias drifts by
/// 1e-6 m/s² per second, as a MEMS bias walks over an hour.
fn stop_and_stand(seconds: f64, resume_s: f64) -> (Sim, impl Fn(f64) -> f64) {
    let v = move |t: f64| {
        if t < 60.0 {
            5.0
        } else if t < resume_s {
            (5.0 - 0.8 * (t - 60.0)).max(0.0)
        } else {
            (0.8 * (t - resume_s)).min(5.0)
        }
    };
    let a = move |t: f64| {
        let dt = 1e-3;
        (v(t + dt) - v(t - dt)) / (2.0 * dt)
    };
    let imu_t: Vec<f64> = (0..=(seconds * 100.0) as usize).map(|i| i as f64 * 0.01).collect();
    let imu_a: Vec<f64> = imu_t.iter().map(|&t| a(t) + 0.02 + 1e-6 * t).collect();
    let epochs: Vec<f64> = (0..=(seconds * 10.0) as usize).map(|i| i as f64 * 0.1).collect();
    let cum = integral_at(&imu_t, &imu_a, &epochs);
    let fx = cum.windows(2).map(|w| w[1] - w[0]).collect();
    let (abs_d, live) = wheels(&epochs, v, 0.367);
    let d = move |t: f64| {
        let n = (t * 100.0) as usize;
        (0..n).map(|i| v((i as f64 + 0.5) * 0.01) * 0.01).sum::<f64>()
    };
    (Sim { epochs, abs_d, live, fx }, d)
}

#[test]
fn a_van_parked_at_the_end_of_the_log_stands_still() {
    // 45 minutes parked with the logger running, the bias walking away meanwhile.
    let (sim, true_d) = stop_and_stand(2800.0, f64::INFINITY);
    let out = filter(&sim, &AccelTuning::from_specs(0.367));
    let last = out.distance_m.len() - 1;
    let err = out.distance_m[last] - true_d(2800.0);
    assert!(err.abs() < 0.3, "parked van moved {err} m");
    assert!(out.speed_mps[last / 2].abs() < 0.01, "{}", out.speed_mps[last / 2]);
    let parked = out.gaps.last().unwrap();
    assert!(parked.still_s > 2700.0, "{parked:?}");
    // Bridging the whole gap instead rolls the van on at the threshold speed.
    let bridged = filter(&sim, &AccelTuning { stop_after_s: None, ..AccelTuning::from_specs(0.367) });
    assert!(bridged.distance_m[last] - true_d(2800.0) > 100.0, "{}", bridged.distance_m[last]);
}

#[test]
fn a_long_stop_inside_the_drive_keeps_the_distance() {
    // Two minutes at a level crossing, then on: the distance after the stop is the truth's.
    let (sim, true_d) = stop_and_stand(300.0, 186.25);
    let out = filter(&sim, &AccelTuning::from_specs(0.367));
    let k = sim.epochs.len() - 1;
    let err = out.distance_m[k] - true_d(300.0);
    assert!(err.abs() < 0.3, "{err} m after the stop");
    let stop = out.gaps.iter().find(|g| g.start_s > 60.0 && g.end_s < 200.0).expect("the stop's gap");
    assert!(stop.still_s > 100.0 && stop.bridged_distance_m < 0.5, "{stop:?}");
}

#[test]
fn long_gaps_are_stops_but_for_their_edges_towards_driving() {
    // 10 Hz: parked for the first 100 s, a 30 s crawl at 200 s, parked from 400 s on.
    let epochs: Vec<f64> = (0..=5000).map(|i| i as f64 * 0.1).collect();
    let live: Vec<bool> =
        epochs[..5000].iter().map(|&t| !(t < 100.0 || (200.0..230.0).contains(&t) || t >= 400.0)).collect();
    let (zeros, pitch) = (vec![0.0; 5000], vec![0.0; 5001]);
    let inp = AccelInputs {
        epochs_s: &epochs,
        abs_distance_m: &zeros,
        abs_live: &live,
        fx_dv_mps: &zeros,
        pitch_rad: &pitch,
    };
    let stops: Vec<f64> = long_gap_stops(&inp, 60.0).iter().map(|&k| epochs[k]).collect();
    let within = |a: f64, b: f64| stops.iter().filter(|&&t| t >= a - 1e-9 && t <= b + 1e-9).count();
    // The log starts parked: no edge at its start, 5 s before the wheels turn.
    assert_eq!(within(0.0, 95.0), 950, "epochs 0.1 … 95 s (epoch 0 bounds the gap)");
    assert_eq!(within(95.05, 399.95), 0, "nothing near driving, nothing in the 30 s crawl");
    // Parked to the end of the log: from 5 s after the wheels stop to the last epoch but one.
    assert_eq!(within(400.0, 500.0), 950, "epochs 405 … 499.9 s");
    assert_eq!(stops.len(), 1900);
}
