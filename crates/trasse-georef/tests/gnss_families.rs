//! Issue 16 on a few simulated GNSS families (the full table is the `gnss_families`
//! bench): the GNSS error process estimated from each drive, multipath screened, the
//! shape of the trajectory (error left after removing each 60 s window's mean) held by
//! the wheels and the gyro. Drives of 10 minutes on the thesis track, SBET removed.
//! The cases below all diverged with the fixed per-quality models (bench,
//! `FIXED_MODEL=1`: absolute RMS 51–369 m against 1.5–3.6 m of raw GNSS), except the
//! issue's own drive.

mod common;
use common::families::{all_families, issue_drive, run_family, Family, FamilyRun};

fn family(name: &str) -> Family {
    all_families().into_iter().find(|f| f.name == name).unwrap()
}

fn report(f: &Family, seed: u64, r: &FamilyRun) {
    let fu = r.georef.report.fusion.as_ref().unwrap();
    eprintln!(
        "{} seed {seed}: shape {:.3} m, heading {:.4}°, abs {:.3} m / raw {:.3} m, outage growth {:.3} m; \
         used {} rejected {} screened {}; {:?}",
        f.name,
        r.accuracy.shape_rms_m,
        r.accuracy.heading_rms_deg,
        r.accuracy.horizontal_rms_m,
        r.raw_rms_m,
        r.outage_growth_m,
        fu.fixes_used,
        fu.fixes_rejected,
        fu.fixes_screened,
        fu.gnss_estimate
    );
}

#[test]
fn issue_drive_keeps_its_shape_and_estimates_its_gnss() {
    // σ 1.2 m, τ 100 s, 0.3 m white. Measured: shape 0.109 / 0.108 m, heading 0.036 /
    // 0.020°, abs 0.59 / 0.66 × raw; white σ estimated 0.29 / 0.30 m.
    let f = issue_drive();
    for seed in [1, 2] {
        let r = run_family(&f, seed);
        report(&f, seed, &r);
        let a = r.accuracy;
        assert!(a.shape_rms_m <= 0.15, "seed {seed}: shape {}", a.shape_rms_m);
        assert!(a.heading_rms_deg <= 0.05, "seed {seed}: heading {}", a.heading_rms_deg);
        assert!(
            a.horizontal_rms_m <= 0.9 * r.raw_rms_m,
            "seed {seed}: {} vs {}",
            a.horizontal_rms_m,
            r.raw_rms_m
        );
        let e = r.georef.report.fusion.as_ref().unwrap().gnss_estimate.expect("estimated");
        assert!((e.white_sigma_m - 0.3).abs() < 0.06, "{e:?}");
        assert!((0.6..2.4).contains(&e.correlated_sigma_m), "{e:?}");
        assert!((20.0..400.0).contains(&e.correlation_time_s), "{e:?}");
        assert!(r.outage_growth_m <= 1.0, "seed {seed}: growth {}", r.outage_growth_m);
    }
}

#[test]
fn large_or_fast_gnss_errors_do_not_make_the_filter_diverge() {
    // Before: σ 3 m/τ 100 s seed 2 fused to 369 m RMS, σ 1.2 m/τ 30 s seed 2 to 90 m.
    // Measured now: 2.36 m (raw 3.59 m), shape 0.234 m; 0.55 m (raw 1.77 m), shape 0.103 m.
    for (name, shape) in [("gm3-tau100", 0.3), ("gm1.2-tau30", 0.15)] {
        let f = family(name);
        let r = run_family(&f, 2);
        report(&f, 2, &r);
        let a = r.accuracy;
        assert!(a.horizontal_rms_m <= 0.9 * r.raw_rms_m, "{name}: {} vs {}", a.horizontal_rms_m, r.raw_rms_m);
        assert!(a.shape_rms_m <= shape, "{name}: shape {}", a.shape_rms_m);
        let e = r.georef.report.fusion.as_ref().unwrap().gnss_estimate.expect("estimated");
        let sigma = f.gnss.sigma_horizontal_m.unwrap();
        assert!(e.correlated_sigma_m > 0.5 * sigma && e.correlated_sigma_m < 2.0 * sigma, "{e:?}");
    }
}

#[test]
fn multipath_jumps_are_screened_not_followed() {
    // Jumps of 2–10 m for 5–30 s every 2 minutes. Before: seed 8 fused to 29 m RMS.
    // Measured now: 0.80 m (raw 1.96 m), shape 0.076 m, 60 fixes screened.
    let f = family("multipath");
    let r = run_family(&f, 8);
    report(&f, 8, &r);
    let a = r.accuracy;
    assert!(a.horizontal_rms_m <= 0.9 * r.raw_rms_m, "{} vs {}", a.horizontal_rms_m, r.raw_rms_m);
    assert!(a.shape_rms_m <= 0.15, "shape {}", a.shape_rms_m);
    let fu = r.georef.report.fusion.as_ref().unwrap();
    assert!(fu.fixes_screened >= 10, "{fu:?}");
    // The screened fixes are the jumps' (the simulator's list of them).
    let jumps = &r.truth.errors.gnss_multipath;
    assert!(!jumps.is_empty());
    let inside = fu
        .rejected_times_s
        .iter()
        .filter(|t| jumps.iter().any(|j| **t >= j.start_s - 0.5 && **t < j.end_s + 0.5))
        .count();
    assert!(
        inside as f64 >= 0.8 * fu.rejected_times_s.len() as f64,
        "{inside} of {} screened/rejected fixes inside a jump",
        fu.rejected_times_s.len()
    );
}

#[test]
fn ten_hertz_fixes_and_a_five_minute_outage() {
    // Measured: 10 Hz seed 1 abs 0.99 m (raw 1.58 m), shape 0.072 m; 300 s outage seed 1
    // abs 0.76 m (raw 1.61 m), growth 0.10 m.
    for name in ["rate10hz", "outage300"] {
        let f = family(name);
        let r = run_family(&f, 1);
        let longest = r.georef.report.fusion.as_ref().unwrap().outages.iter().map(|o| o.end_s - o.start_s);
        let longest = longest.fold(0.0, f64::max);
        let expected = if name == "outage300" { 299.0 } else { 44.0 };
        assert!(longest >= expected, "{name}: longest outage {longest} s");
        report(&f, 1, &r);
        let a = r.accuracy;
        assert!(a.horizontal_rms_m <= 0.9 * r.raw_rms_m, "{name}: {} vs {}", a.horizontal_rms_m, r.raw_rms_m);
        assert!(a.shape_rms_m <= 0.15, "{name}: shape {}", a.shape_rms_m);
        assert!(a.heading_rms_deg <= 0.05, "{name}: heading {}", a.heading_rms_deg);
        assert!(r.outage_growth_m <= 1.0, "{name}: growth {}", r.outage_growth_m);
    }
}
