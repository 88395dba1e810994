//! Simulated drives against closed forms and the truth file, read back with the small
//! independent readers of `common`.

mod common;

use common::{interp, read_auto, read_motion, read_sbet, unwrap_counters};
use trasse_core::crs::Crs;
use trasse_sim::{load_track, SimOptions, Truth};

fn opts(seed: u64) -> SimOptions {
    SimOptions { seed, ..SimOptions::default() }
}

fn truth_series(truth: &Truth) -> (Vec<f64>, Vec<f64>) {
    (truth.samples.iter().map(|s| s.time_s).collect(), truth.samples.iter().map(|s| s.station_m).collect())
}

/// Mean grid-to-ground factor along the truth trajectory (flat tracks at 0 m).
fn mean_k(truth: &Truth) -> f64 {
    let crs = Crs::parse(&truth.crs).unwrap();
    let n = truth.samples.len();
    let ks: Vec<f64> = (0..20)
        .map(|i| {
            let s = &truth.samples[i * (n - 1) / 19];
            crs.grid_factors(s.lat_deg, s.lon_deg).unwrap().ground_to_grid(0.0)
        })
        .collect();
    ks.iter().sum::<f64>() / ks.len() as f64
}

#[test]
fn wheel_distance_differences_on_an_arc_equal_b_over_r_times_the_distance() {
    let (r, len) = (300.0, 1500.0);
    let track = common::arc_track(r, len);
    let (dir, summary, truth) = common::simulate(&track, &opts(3));
    let (b, l) = (truth.van.vehicle.track_width_m, truth.van.vehicle.wheelbase_m);
    let k = mean_k(&truth);
    assert!((summary.distance_m - len).abs() < 1e-6);

    // Whole-drive ground paths of the truth against the closed forms.
    let tot = truth.wheels.total_path_m;
    assert!((tot.br - tot.bl - b / r * len).abs() < 1e-4, "{} vs {}", tot.br - tot.bl, b / r * len);
    assert!((tot.bl - len * (1.0 / k - b / (2.0 * r))).abs() < 2e-3);
    assert!((tot.br - len * (1.0 / k + b / (2.0 * r))).abs() < 2e-3);
    let front = |y: f64| len / r * ((r / k - y).powi(2) + l * l).sqrt();
    assert!((tot.fl - front(b / 2.0)).abs() < 2e-3, "{} vs {}", tot.fl, front(b / 2.0));
    assert!((tot.fr - front(-b / 2.0)).abs() < 2e-3);

    // The same from the pulses over 40 s of cruising.
    let auto = read_auto(&dir.path().join("drive/AUTO1.DAT"));
    let cum = unwrap_counters(&auto);
    let sf = truth.errors.wheel_scale_true_m_per_pulse.to_array();
    let (times, stations) = truth_series(&truth);
    let speeds: Vec<f64> = truth.samples.iter().map(|s| s.speed_mps).collect();
    let ta = truth.stops_s[0][1] + 25.0;
    let (ia, ib) = (auto.partition_point(|a| a.time_s < ta), auto.partition_point(|a| a.time_s < ta + 40.0));
    for t in [auto[ia].time_s, auto[ib].time_s] {
        assert!(interp(&times, &speeds, t) > 3.0, "window is cruising");
    }
    let d_grid = interp(&times, &stations, auto[ib].time_s) - interp(&times, &stations, auto[ia].time_s);
    let dist = |i: usize| (cum[ib][i] - cum[ia][i]) as f64 * sf[i];
    let tol = 3.0 * 0.037;
    assert!(
        (dist(2) - dist(3) - b / r * d_grid).abs() < tol,
        "rear: {} vs {}",
        dist(2) - dist(3),
        b / r * d_grid
    );
    assert!((dist(0) - dist(1) - (front(-b / 2.0) - front(b / 2.0)) / len * d_grid).abs() < tol);
    assert!((dist(3) - d_grid * (1.0 / k - b / (2.0 * r))).abs() < tol);
}

#[test]
fn abs_counters_wrap_and_unwrapped_pulses_times_scale_factor_give_each_wheel_path() {
    let track = load_track(&common::example_track("thesis-ch5.toml")).unwrap();
    let (dir, summary, truth) = common::simulate(&track, &opts(1));
    let auto = read_auto(&dir.path().join("drive/AUTO1.DAT"));
    assert_eq!(summary.records("AUTO1.DAT"), Some(auto.len() as u64));
    assert!(auto.iter().all(|a| a.counters.iter().all(|&c| c < 65536)));
    let cum = unwrap_counters(&auto);
    let last = cum.last().unwrap();
    let sf = truth.errors.wheel_scale_true_m_per_pulse.to_array();
    let sensed = truth.wheels.sensed_path_m.to_array();
    let total = truth.wheels.total_path_m.to_array();
    let wraps = truth.wheels.wraps.to_array();
    for i in 0..4 {
        assert!((last[i] as f64 * sf[i] - sensed[i]).abs() < 1.5 * sf[i], "wheel {i}");
        assert_eq!(last[i] / 65536, wraps[i]);
        assert!(wraps[i] >= 3, "7.3 km at ≈ 0.037 m/pulse wraps three times");
        // Distance lost below the threshold: the crawl (≈ 2.4 m) and the slow ends of the stops.
        let lost = total[i] - sensed[i];
        assert!(lost > 2.0 && lost < 5.0, "wheel {i}: {lost} m below the threshold");
    }
    // No pulses while crawling below the threshold speed.
    let (times, _) = truth_series(&truth);
    let speeds: Vec<f64> = truth.samples.iter().map(|s| s.speed_mps).collect();
    let mut crawl_pairs = 0;
    for (w, c) in auto.windows(2).zip(cum.windows(2)) {
        let (va, vb) = (interp(&times, &speeds, w[0].time_s), interp(&times, &speeds, w[1].time_s));
        if va > 0.05 && vb > 0.05 && va < 0.33 && vb < 0.33 {
            assert_eq!(c[0], c[1], "no pulses at {:.3}", w[0].time_s);
            crawl_pairs += 1;
        }
    }
    assert!(crawl_pairs >= 60, "the 8 s crawl is in the log ({crawl_pairs} pairs)");
    // 10 Hz with ~0.1 ms jitter and lost records.
    let mut gaps = 0;
    for w in auto.windows(2) {
        let dt = w[1].time_s - w[0].time_s;
        let n = (dt / 0.1).round();
        assert!(n >= 1.0 && (dt - 0.1 * n).abs() < 5e-4, "interval {dt}");
        gaps += n as u64 - 1;
    }
    assert_eq!(gaps, truth.wheels.lost_records);
    assert!(gaps > 0);
    assert_eq!(summary.file("AUTO1.DAT").unwrap().part("lost"), Some(gaps));
}

/// GPS time of an IMU PC time with the truth clock (eq. 6.1), written out independently.
fn imu_gps(truth: &Truth, pc: f64) -> f64 {
    let c = &truth.errors.imu_clock;
    pc + c.a0 + c.a1 * pc + c.a2 * pc * pc
}

#[test]
fn gyro_integrates_to_the_heading_change_minus_the_modelled_bias() {
    let track = load_track(&common::example_track("short.toml")).unwrap();
    let (dir, _, truth) = common::simulate(&track, &opts(4));
    let imu = read_motion(&dir.path().join("drive/MOTION1.TXT"));
    assert_eq!(imu[0].0, 0.01);
    let bt: Vec<f64> = truth.gyro_bias_deg_s.iter().map(|b| b[0]).collect();
    let bz: Vec<f64> = truth.gyro_bias_deg_s.iter().map(|b| b[3]).collect();
    let (mut turned, mut raw) = (0.0, 0.0);
    for w in imu.windows(2) {
        let (t, t1) = (imu_gps(&truth, w[0].0), imu_gps(&truth, w[1].0));
        let bias = if t < bt[0] { bz[0] } else { interp(&bt, &bz, t) };
        turned += (w[0].1[2] - bias) * (t1 - t);
        raw += w[0].1[2] * (t1 - t);
    }
    // Grid heading change over the IMU span, unwrapped from the 10 Hz truth.
    let t_first = imu_gps(&truth, imu[0].0);
    let t_last = imu_gps(&truth, imu.last().unwrap().0);
    let mut change = 0.0;
    let tr = &truth.trajectory.epochs;
    for w in tr.windows(2) {
        if w[0].time_s >= t_first - 0.05 && w[1].time_s <= t_last + 0.05 {
            change += trasse_core::angle::wrap_pi(w[1].heading_rad - w[0].heading_rad);
        }
    }
    // Counter-clockwise gyro vs clockwise azimuth: ∫wz = −Δθ. The short track turns 68.75° left.
    let want_deg = -change.to_degrees();
    assert!((want_deg - 68.755).abs() < 0.1, "{want_deg}");
    assert!((turned - want_deg).abs() < 0.7, "gyro {turned}° vs truth {want_deg}°");
    assert!((raw - want_deg).abs() > 5.0, "the bias matters: raw {raw}°");
}

/// Across the there-and-back track's U-turn (R 10 m arcs: the yaw rate jumps by up to
/// 46°/s at their joins) the gyro, bias removed, integrates to the heading change to
/// hundredths of a degree: it reads the mean rate over each sample (point samples of
/// the jumps once put the integral 0.7–0.9° off, and the fused back pass metres off);
/// with a scale-factor error set, to (1 + e) times it.
#[test]
fn gyro_integrates_across_a_u_turn_of_curvature_jumps() {
    let track = load_track(&common::example_track("there-and-back.toml")).unwrap();
    for (seed, scale) in [(1, 0.0), (2, 0.0), (3, 0.005)] {
        let (dir, _, truth) = common::simulate(&track, &SimOptions { gyro_scale_error: scale, ..opts(seed) });
        let imu = read_motion(&dir.path().join("drive/MOTION1.TXT"));
        let tight: Vec<f64> =
            truth.samples.iter().filter(|s| s.yaw_rate_rad_s.abs() > 0.2).map(|s| s.time_s).collect();
        let (ta, tb) = (tight[0] - 3.0, tight[tight.len() - 1] + 3.0);
        let bt: Vec<f64> = truth.gyro_bias_deg_s.iter().map(|b| b[0]).collect();
        let bz: Vec<f64> = truth.gyro_bias_deg_s.iter().map(|b| b[3]).collect();
        let mut turned = 0.0;
        let mut span = (f64::NAN, f64::NAN);
        for w in imu.windows(2) {
            let (t, t1) = (imu_gps(&truth, w[0].0), imu_gps(&truth, w[1].0));
            if t < ta || t1 > tb {
                continue;
            }
            if span.0.is_nan() {
                span.0 = t - 0.5 * (t1 - t);
            }
            span.1 = t + 0.5 * (t1 - t);
            turned += (w[0].1[2] - interp(&bt, &bz, t)) * (t1 - t);
        }
        let heading = |t: f64| {
            let tr = &truth.trajectory.epochs;
            let k = tr.partition_point(|e| e.time_s < t).min(tr.len() - 1);
            tr[k].heading_rad
        };
        // The trajectory is still straight 3 s either side of the tight arcs, so its
        // heading there is exact at any time; counter-clockwise gyro, clockwise azimuth.
        let want_deg = -trasse_core::angle::wrap_pi(heading(span.1) - heading(span.0)).to_degrees();
        assert!((want_deg.abs() - 180.0).abs() < 1e-3, "a U-turn: {want_deg}°");
        // With a scale-factor error the gyro reads (1 + e) times the turn.
        let want_deg = want_deg * (1.0 + scale);
        assert_eq!(truth.errors.gyro_scale_error, scale);
        assert!(
            (trasse_core::angle::wrap_pi((turned - want_deg).to_radians())).to_degrees().abs() < 0.02,
            "seed {seed}, scale error {scale}: gyro {turned:.3}° against {want_deg:.3}°"
        );
    }
}

#[test]
fn accelerometer_senses_gravity_on_the_slope_at_rest() {
    let track = load_track(&common::example_track("short.toml")).unwrap();
    let o = SimOptions { minutes: Some(0.5), ..opts(9) };
    let (dir, _, truth) = common::simulate(&track, &o);
    let imu = read_motion(&dir.path().join("drive/MOTION1.TXT"));
    let still: Vec<&[f64; 7]> = imu
        .iter()
        .filter(|(pc, _)| imu_gps(&truth, *pc) < truth.start_time_s + 25.0)
        .map(|(_, c)| c)
        .collect();
    let n = still.len() as f64;
    let mean = |i: usize| still.iter().map(|c| c[i]).sum::<f64>() / n;
    let e = &truth.errors;
    let (g, p) = (truth.gravity_mps2, truth.samples[0].pitch_rad);
    // atan(g·k): the grade per ground metre differs from 3 % by the grid factor k ≈ 0.99957.
    assert!((p - (0.03f64).atan()).abs() < 5e-5, "standing on +3 %");
    let tol = 5.0 * e.accel_noise_mps2 / n.sqrt();
    let ax = (1.0 + e.accel_scale_error[0]) * g * p.sin() + e.accel_bias_mps2[0];
    assert!((mean(3) - ax).abs() < tol, "ax {} vs {ax}", mean(3));
    let az = -(1.0 + e.accel_scale_error[2]) * g * p.cos() + e.accel_bias_mps2[2];
    assert!((mean(5) - az).abs() < tol, "az {} vs {az}", mean(5));
    assert!((mean(5) + 9.81).abs() < 0.1);
    assert!((mean(4) - e.accel_bias_mps2[1]).abs() < tol);
    assert!((mean(2) - e.gyro_bias_deg_s[2]).abs() < 0.002, "at rest the gyro reads its bias");
    // … plus its white noise: angle random walk 0.035 °/√h (thesis table 5.1) at 100 Hz.
    let sd = (still.iter().map(|c| (c[2] - mean(2)).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    assert!((e.gyro_noise_deg_s - 0.035 / 60.0 * 10.0).abs() < 1e-9);
    assert!((sd / e.gyro_noise_deg_s - 1.0).abs() < 0.1, "gyro noise {sd} vs {}", e.gyro_noise_deg_s);
}

fn nmea_checksum_ok(line: &str) -> bool {
    let Some((body, cs)) = line.strip_prefix('$').and_then(|l| l.split_once('*')) else { return false };
    let x = body.bytes().fold(0u8, |a, b| a ^ b);
    u8::from_str_radix(cs, 16) == Ok(x) && cs.len() == 2
}

#[test]
fn nmea_checksums_are_valid_and_positions_follow_the_error_model() {
    let track = load_track(&common::example_track("short.toml")).unwrap();
    let (dir, summary, truth) = common::simulate(&track, &opts(5));
    let text = std::fs::read_to_string(dir.path().join("drive/GPS1.NMEA")).unwrap();
    assert!(text.ends_with("\r\n"));
    let lines: Vec<&str> = text.split("\r\n").filter(|l| !l.is_empty()).collect();
    assert_eq!(summary.records("GPS1.NMEA"), Some(lines.len() as u64));
    let crs = Crs::parse(&truth.crs).unwrap();
    let tr = &truth.trajectory.epochs;
    let outage = truth.errors.gnss_outage.expect("a drive of minutes has an outage");
    let (mut fixes, mut no_fix) = (0, 0);
    let err_at = |t: f64| truth.gnss_error_m.iter().find(|e| e[0] == t).copied();
    for l in &lines {
        assert!(nmea_checksum_ok(l), "{l}");
        let f: Vec<&str> = l.split('*').next().unwrap().split(',').collect();
        let hms = f[1];
        let sod = hms[..2].parse::<f64>().unwrap() * 3600.0
            + hms[2..4].parse::<f64>().unwrap() * 60.0
            + hms[4..].parse::<f64>().unwrap();
        let gps = sod + 18.0 + 3.0 * 86400.0; // Wednesday of the week
        assert!(gps >= truth.start_time_s && gps <= truth.start_time_s + truth.duration_s);
        let in_outage = gps >= outage.start_s && gps < outage.end_s;
        assert!(!(gps >= outage.silent_from_s && in_outage), "silent part has no sentences");
        match f[0] {
            "$GNGGA" => {
                assert_eq!(f.len(), 15, "{l}");
                if f[6] == "0" {
                    assert!(in_outage);
                    no_fix += 1;
                    continue;
                }
                fixes += 1;
                let lat = common::nmea_angle(f[2], f[3], 2);
                let lon = common::nmea_angle(f[4], f[5], 3);
                let (e, n) = crs.to_grid(lat, lon).unwrap();
                let i = tr.partition_point(|x| x.time_s < gps - 1e-6);
                assert!((tr[i].time_s - gps).abs() < 1e-6);
                let err = err_at(gps).expect("error recorded for every fix");
                assert!(
                    (e - tr[i].easting_m - err[1]).abs() < 0.01
                        && (n - tr[i].northing_m - err[2]).abs() < 0.01
                );
                let alt: f64 = f[9].parse().unwrap();
                let sep: f64 = f[11].parse().unwrap();
                assert!((alt + sep - tr[i].height_m - err[3]).abs() < 0.002);
                let sigma = truth.errors.gnss_sigma_horizontal_m;
                assert!(err[1].abs() < 5.0 * sigma && err[2].abs() < 5.0 * sigma);
                let hdop: f64 = f[8].parse().unwrap();
                assert!((0.5..2.0).contains(&hdop));
            }
            "$GNRMC" => {
                assert_eq!(f.len(), 13, "{l}");
                assert_eq!(f[9], "181224", "UTC date of GPS week 2345, Wednesday");
                assert_eq!(f[2] == "V", in_outage);
            }
            other => panic!("unexpected sentence {other}"),
        }
    }
    assert_eq!(no_fix as f64, outage.silent_from_s - outage.start_s);
    assert!((45.0..=60.0).contains(&(outage.end_s - outage.start_s)));
    let file = summary.file("GPS1.NMEA").unwrap();
    assert_eq!(file.part("GGA fix"), Some(fixes));
    assert_eq!(file.part("GGA"), Some(fixes + no_fix));
    // Time-correlated: successive errors differ far less than the error itself.
    let e = &truth.gnss_error_m;
    let step = e.windows(2).map(|w| (w[1][1] - w[0][1]).powi(2)).sum::<f64>() / (e.len() - 1) as f64;
    assert!(step.sqrt() < 0.3, "1 s change {} m", step.sqrt());
}

#[test]
fn sbet_records_hold_the_true_trajectory() {
    let track = load_track(&common::example_track("short.toml")).unwrap();
    let o = SimOptions { minutes: Some(1.5), ..opts(6) };
    let (dir, summary, truth) = common::simulate(&track, &o);
    let path = dir.path().join("drive/SBET1.OUT");
    let size = std::fs::metadata(&path).unwrap().len();
    let sbet = read_sbet(&path);
    assert_eq!(sbet.len() as u64, size / 136);
    assert_eq!(summary.records("SBET1.OUT"), Some(sbet.len() as u64));
    assert_eq!(sbet.len(), 90 * 50 + 1);
    let crs = Crs::parse(&truth.crs).unwrap();
    for (k, rec) in sbet.iter().enumerate().step_by(5) {
        assert!((rec[0] - truth.start_time_s - k as f64 / 50.0).abs() < 1e-9);
        let ep = &truth.trajectory.epochs[k / 5];
        let s = &truth.samples[k / 5];
        assert_eq!(ep.time_s, rec[0]);
        let (e, n) = crs.to_grid(rec[1].to_degrees(), rec[2].to_degrees()).unwrap();
        assert!((e - ep.easting_m).abs() < 1e-3 && (n - ep.northing_m).abs() < 1e-3);
        assert!((rec[3] - ep.height_m).abs() < 1e-9);
        assert!(trasse_core::angle::wrap_pi(rec[9] - s.heading_true_rad).abs() < 1e-12);
        assert!((rec[4].hypot(rec[5]) - ep.speed_mps).abs() < 1e-9);
        assert_eq!(rec[7], 0.0);
        assert_eq!(rec[10], 0.0);
        assert!((rec[8] - s.pitch_rad).abs() < 1e-12);
    }
}

#[test]
fn sync_pulses_pair_mpevent_with_posevent_channel_two() {
    let track = load_track(&common::example_track("short.toml")).unwrap();
    let (dir, summary, truth) = common::simulate(&track, &opts(8));
    let mp: Vec<f64> = std::fs::read_to_string(dir.path().join("drive/MPEVENT1.TXT"))
        .unwrap()
        .lines()
        .map(|l| l.trim().parse().unwrap())
        .collect();
    let pos = std::fs::read_to_string(dir.path().join("drive/POSEVENT1.TXT")).unwrap();
    let mut ch1 = Vec::new();
    let mut ch2 = Vec::new();
    for l in pos.lines().skip(1) {
        let f: Vec<&str> = l.split_whitespace().collect();
        if f[0] != "-" {
            ch1.push(f[0].parse::<f64>().unwrap());
        }
        if f[2] != "-" {
            ch2.push(f[2].parse::<f64>().unwrap());
        }
    }
    assert_eq!(mp.len(), ch2.len());
    let file = summary.file("POSEVENT1.TXT").unwrap();
    assert_eq!(file.part("channel 2 events"), Some(ch2.len() as u64));
    // Camera every 25 m on channel 1.
    assert_eq!(ch1.len(), (1500.0f64 / 25.0) as usize);
    // Least-squares line T_gps − T_pc = a0 + a1·T_pc recovers the clock drift.
    let n = mp.len() as f64;
    let (sx, sy) = (mp.iter().sum::<f64>(), mp.iter().zip(&ch2).map(|(p, g)| g - p).sum::<f64>());
    let sxx = mp.iter().map(|p| p * p).sum::<f64>();
    let sxy = mp.iter().zip(&ch2).map(|(p, g)| p * (g - p)).sum::<f64>();
    let a1 = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    let a0 = (sy - a1 * sx) / n;
    let c = &truth.errors.imu_clock;
    assert!((a1 - c.a1).abs() < 2e-7, "a1 {a1} vs {}", c.a1);
    assert!((a0 - c.a0).abs() < 1e-4, "a0 {a0} vs {}", c.a0);
    for (p, g) in mp.iter().zip(&ch2) {
        assert!((g - imu_gps(&truth, *p)).abs() < 5.0 * truth.errors.event_time_sigma_s + 1e-6);
    }
}

#[test]
fn same_seed_same_bytes_other_seed_other_bytes() {
    let track = load_track(&common::example_track("short.toml")).unwrap();
    let o = SimOptions { minutes: Some(1.0), ..opts(5) };
    let (a, sa, _) = common::simulate(&track, &o);
    let (b, _, _) = common::simulate(&track, &o);
    let (c, _, _) = common::simulate(&track, &SimOptions { seed: 6, ..o.clone() });
    let read = |d: &tempfile::TempDir, f: &str| std::fs::read(d.path().join("drive").join(f)).unwrap();
    for f in &sa.files {
        assert_eq!(read(&a, &f.name), read(&b, &f.name), "{} differs for the same seed", f.name);
        assert_eq!(read(&a, &f.name).len() as u64, f.bytes);
    }
    for f in ["AUTO1.DAT", "MOTION1.TXT", "GPS1.NMEA", "POSEVENT1.TXT", "truth.json"] {
        assert_ne!(read(&a, f), read(&c, f), "{f} equal for another seed");
    }
    assert_eq!(sa.duration_s, 60.0);
}

#[test]
fn binary_imu_holds_the_same_samples_and_replaces_the_text_file() {
    let track = load_track(&common::example_track("short.toml")).unwrap();
    let o = SimOptions { minutes: Some(0.5), ..opts(2) };
    let (dir, _, _) = common::simulate(&track, &o);
    let out = dir.path().join("drive");
    let txt = read_motion(&out.join("MOTION1.TXT"));
    let summary = trasse_sim::simulate_drive(&track, &SimOptions { imu_binary: true, ..o }, &out).unwrap();
    assert!(!out.join("MOTION1.TXT").exists(), "one IMU file per drive");
    let bin = std::fs::read(out.join("MOTION1.BIN")).unwrap();
    assert_eq!(bin.len(), txt.len() * 36);
    assert_eq!(summary.records("MOTION1.BIN"), Some(txt.len() as u64));
    for (rec, (t, ch)) in bin.chunks_exact(36).zip(&txt) {
        assert!((f64::from_le_bytes(rec[..8].try_into().unwrap()) - t).abs() < 1e-9);
        for i in 0..7 {
            let v = f32::from_le_bytes(rec[8 + 4 * i..12 + 4 * i].try_into().unwrap()) as f64;
            assert!((v - ch[i]).abs() < 6e-6 + 1e-6 * v.abs(), "channel {i}: {v} vs {}", ch[i]);
        }
    }
}

#[test]
fn errors_leave_no_half_written_drive() {
    let track = load_track(&common::example_track("short.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("drive");
    let e =
        trasse_sim::simulate_drive(&track, &SimOptions { minutes: Some(-1.0), ..opts(1) }, &out).unwrap_err();
    assert!(e.is_bad_input() && e.to_string().contains("minutes"));
    assert!(!out.exists());
    // The output path is a file: the drive cannot be placed, nothing else is left behind.
    std::fs::write(&out, b"x").unwrap();
    let o = SimOptions { minutes: Some(0.2), ..opts(1) };
    assert!(trasse_sim::simulate_drive(&track, &o, &out).is_err());
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, ["drive"]);
    assert_eq!(std::fs::read(&out).unwrap(), b"x");
}

#[test]
fn gnss_error_options_set_rate_white_noise_outage_and_multipath() {
    // Issue 16's families: 5 Hz, σ 1.2 m / τ 100 s + 0.3 m white, a 90 s outage, jumps.
    let track = load_track(&common::example_track("thesis-ch5.toml")).unwrap();
    let gnss = trasse_sim::GnssErrorOptions {
        sigma_horizontal_m: Some(1.2),
        tau_s: Some(100.0),
        white_sigma_m: Some(0.3),
        rate_hz: Some(5.0),
        outage_s: Some(90.0),
        multipath: Some(trasse_sim::MultipathOptions::default()),
    };
    let o = SimOptions { minutes: Some(6.0), gnss, ..opts(4) };
    let (_dir, summary, truth) = common::simulate(&track, &o);
    let e = &truth.errors;
    assert_eq!((e.gnss_rate_hz, e.gnss_white_sigma_m, e.gnss_sigma_horizontal_m), (5.0, 0.3, 1.2));
    let outage = e.gnss_outage.unwrap();
    assert_eq!(outage.end_s - outage.start_s, 90.0);
    // 5 fixes a second outside the outage.
    let fixes = summary.file("GPS1.NMEA").unwrap().part("GGA fix").unwrap() as f64;
    let expected = 5.0 * (truth.duration_s - 90.0);
    assert!((fixes - expected).abs() <= 10.0, "{fixes} fixes, expected ≈ {expected}");
    // Multipath: jumps of 2–10 m lasting 5–30 s, and the recorded errors hold them.
    assert!(!e.gnss_multipath.is_empty());
    for j in &e.gnss_multipath {
        let size = j.east_m.hypot(j.north_m);
        assert!((2.0..=10.0).contains(&size) && (5.0..=30.0).contains(&(j.end_s - j.start_s)), "{j:?}");
    }
    // White part: successive 0.2 s differences are ≈ √2·0.3 m per axis, far more than
    // the Gauss–Markov part moves in 0.2 s (1.2·√(2·0.2/100) = 0.08 m).
    let steps: Vec<f64> = truth
        .gnss_error_m
        .windows(2)
        .filter(|w| (w[1][0] - w[0][0] - 0.2).abs() < 1e-6)
        .filter(|w| !e.gnss_multipath.iter().any(|j| w[1][0] >= j.start_s - 1.0 && w[0][0] < j.end_s + 1.0))
        .map(|w| w[1][1] - w[0][1])
        .collect();
    let sd = (steps.iter().map(|d| d * d).sum::<f64>() / steps.len() as f64).sqrt();
    assert!((sd - 0.3 * 2f64.sqrt()).abs() < 0.05, "step σ {sd} from {} steps", steps.len());
    // Bad options are refused.
    let bad =
        SimOptions { gnss: trasse_sim::GnssErrorOptions { rate_hz: Some(0.0), ..Default::default() }, ..o };
    let out = tempfile::tempdir().unwrap();
    let err = trasse_sim::simulate_drive(&track, &bad, out.path()).unwrap_err();
    assert!(err.to_string().contains("rate_hz"), "{err}");
}
