//! The chapter-5 error scenarios against their defining equations (5.1–5.11).

mod common;

use trasse_sim::scenario::{
    scenario_trajectory, DISTANCE_NOISE_SIGMA_M, DISTANCE_SCALE_PERCENT, GYRO_BIAS_DEG_PER_H,
    HEADING_RW_STEP_DEG,
};
use trasse_sim::{load_track, write_scenario, Scenario, Track};

fn thesis() -> Track {
    load_track(&common::example_track("thesis-ch5.toml")).unwrap()
}

/// (easting, northing, heading_deg) rows of a scenario CSV, read independently.
fn read_csv(text: &str) -> Vec<(f64, f64, f64)> {
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(trasse_core::trajectory::CSV_HEADER));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 9);
            (f[1].parse().unwrap(), f[2].parse().unwrap(), f[4].parse().unwrap())
        })
        .collect()
}

fn step_lengths(p: &[(f64, f64, f64)]) -> Vec<f64> {
    p.windows(2).map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1)).collect()
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt())
}

#[test]
fn clean_scenario_is_the_track_sampled_every_10_m() {
    let t = thesis();
    let dir = tempfile::tempdir().unwrap();
    let path = write_scenario(&t, Scenario::Clean, 1, dir.path()).unwrap();
    assert_eq!(path, dir.path().join("clean.csv"));
    assert!(dir.path().join("clean.truth.json").exists());
    let rows = read_csv(&std::fs::read_to_string(&path).unwrap());
    let samples = t.alignment.sample(10.0);
    assert_eq!(rows.len(), samples.len());
    assert_eq!(rows.len(), 730, "7290 m at 10 m: 729 intervals");
    for (r, s) in rows.iter().zip(&samples) {
        assert!((r.0 - s.pose.easting_m).abs() < 1e-4 && (r.1 - s.pose.northing_m).abs() < 1e-4);
    }
}

#[test]
fn distance_scale_error_stretches_the_track_by_0_2_percent() {
    let t = thesis();
    let clean = scenario_trajectory(&t, Scenario::Clean, 1);
    let scaled = scenario_trajectory(&t, Scenario::DistanceScale, 1);
    let p0 = &clean.epochs[0];
    let f = 1.0 + DISTANCE_SCALE_PERCENT / 100.0;
    for (c, s) in clean.epochs.iter().zip(&scaled.epochs) {
        // Every chord scaled by (1 + e/100) (eq. 5.11): positions scale about the start.
        assert!((s.easting_m - p0.easting_m - f * (c.easting_m - p0.easting_m)).abs() < 1e-6);
        assert!((s.northing_m - p0.northing_m - f * (c.northing_m - p0.northing_m)).abs() < 1e-6);
    }
    let len = |tr: &trasse_core::Trajectory| {
        tr.epochs
            .windows(2)
            .map(|w| (w[1].easting_m - w[0].easting_m).hypot(w[1].northing_m - w[0].northing_m))
            .sum::<f64>()
    };
    // Thesis fig. 5.18: ≈ 14.5 m cumulative distance error.
    assert!((len(&scaled) - len(&clean) - 14.58).abs() < 0.01);
}

#[test]
fn distance_noise_has_sigma_0_05_m() {
    let t = thesis();
    let dir = tempfile::tempdir().unwrap();
    let clean = read_csv(
        &std::fs::read_to_string(write_scenario(&t, Scenario::Clean, 2, dir.path()).unwrap()).unwrap(),
    );
    let noisy = read_csv(
        &std::fs::read_to_string(write_scenario(&t, Scenario::DistanceNoise, 2, dir.path()).unwrap())
            .unwrap(),
    );
    let d: Vec<f64> = step_lengths(&noisy).iter().zip(step_lengths(&clean)).map(|(a, b)| a - b).collect();
    let (m, s) = mean_std(&d);
    assert!(m.abs() < 0.006, "mean {m}");
    assert!((s - DISTANCE_NOISE_SIGMA_M).abs() < 0.006, "σ {s}");
    // Headings are untouched.
    assert!(noisy.iter().zip(&clean).all(|(a, b)| (a.2 - b.2).abs() < 1e-6));
}

fn heading_errors_deg(s: Scenario, seed: u64) -> Vec<f64> {
    let t = thesis();
    let clean = scenario_trajectory(&t, Scenario::Clean, seed);
    let x = scenario_trajectory(&t, s, seed);
    clean
        .epochs
        .iter()
        .zip(&x.epochs)
        .map(|(c, e)| trasse_core::angle::wrap_pi(e.heading_rad - c.heading_rad).to_degrees())
        .collect()
}

#[test]
fn heading_random_walk_steps_and_gyro_bias_drift() {
    let rw = heading_errors_deg(Scenario::HeadingRandomWalk, 3);
    let steps: Vec<f64> = rw.windows(2).take(rw.len() - 2).map(|w| w[1] - w[0]).collect();
    let (m, s) = mean_std(&steps);
    assert!(m.abs() < 0.001 && (s - HEADING_RW_STEP_DEG).abs() < 0.0005, "steps {m} ± {s}");
    // Gyro bias: heading error grows b·t, 0.1 °/h over 728 s before the last step.
    let b = heading_errors_deg(Scenario::GyroBias, 3);
    let n = b.len();
    assert!((b[n - 2] - GYRO_BIAS_DEG_PER_H / 3600.0 * 728.0).abs() < 1e-9, "{}", b[n - 2]);
    assert!((b[1] - b[0] - GYRO_BIAS_DEG_PER_H / 3600.0).abs() < 1e-12);
    // Combined: drift plus the random walk.
    let c = heading_errors_deg(Scenario::Combined, 3);
    let steps: Vec<f64> = c.windows(2).take(n - 2).map(|w| w[1] - w[0]).collect();
    let (m, s) = mean_std(&steps);
    assert!((m - GYRO_BIAS_DEG_PER_H / 3600.0).abs() < 0.001 && (s - HEADING_RW_STEP_DEG).abs() < 0.0005);
    // The gyro-bias position error at the end is about a metre (fig. 5.23: max ≈ 1.2 m).
    let t = thesis();
    let clean = scenario_trajectory(&t, Scenario::Clean, 3);
    let gb = scenario_trajectory(&t, Scenario::GyroBias, 3);
    let (a, z) = (clean.epochs.last().unwrap(), gb.epochs.last().unwrap());
    let end = (a.easting_m - z.easting_m).hypot(a.northing_m - z.northing_m);
    assert!(end > 0.5 && end < 2.0, "{end}");
}

#[test]
fn scenario_names_and_determinism() {
    for s in Scenario::ALL {
        assert_eq!(Scenario::parse(s.name()).unwrap(), s);
    }
    let e = Scenario::parse("noise").unwrap_err().to_string();
    assert!(e.contains("distance-noise") && e.contains("combined"), "{e}");
    let t = thesis();
    let a = scenario_trajectory(&t, Scenario::Combined, 4).to_csv();
    assert_eq!(a, scenario_trajectory(&t, Scenario::Combined, 4).to_csv());
    assert_ne!(a, scenario_trajectory(&t, Scenario::Combined, 5).to_csv());
}
