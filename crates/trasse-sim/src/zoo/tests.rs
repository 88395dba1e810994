use super::*;
use rand::SeedableRng;

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

#[test]
fn every_family_reproduces_per_seed_and_is_a_valid_case() {
    let all = families();
    let mut names: Vec<&str> = all.iter().map(|f| f.name.as_str()).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), all.len(), "family names are unique");
    for f in &all {
        let a = f.case(3);
        assert_eq!(a, f.case(3), "{}: same seed, same case", f.name);
        assert_eq!(a.family, f.name);
        assert_eq!(a.seed, 3);
        let n = a.len();
        assert!(n >= 100, "{}: {n} positions", f.name);
        for v in [&a.time_s, &a.northing_m, &a.height_m, &a.truth_station_m] {
            assert_eq!(v.len(), n, "{}: series of equal length", f.name);
        }
        if let Some(s) = &a.sigma_m {
            assert_eq!(s.len(), n, "{}: σ per position", f.name);
        }
        assert!(a.time_s.windows(2).all(|w| w[1] > w[0]), "{}: time increases", f.name);
        assert!(
            a.easting_m.iter().chain(&a.northing_m).chain(&a.height_m).all(|v| v.is_finite()),
            "{}: finite positions",
            f.name
        );
        // The truth is a G1 chain, and the series runs along all of it.
        let (gap_m, kink_rad) = a.truth.continuity_defects();
        assert!(
            gap_m < 1e-6 && kink_rad < 1e-9,
            "{}: truth chain gap {gap_m} m, kink {kink_rad} rad",
            f.name
        );
        assert!(a.truth.profile.is_some(), "{}: truth has a profile", f.name);
        let (s0, s1) = (a.truth_station_m[0], *a.truth_station_m.last().unwrap());
        assert!(s0 - a.truth.sta_start_m < 1e-9, "{}", f.name);
        assert!(
            a.truth.sta_end_m() - s1 < 30.0,
            "{}: series ends {} m short",
            f.name,
            a.truth.sta_end_m() - s1
        );
        // The deterministic ones: no noise, or the thesis' systematic errors alone.
        let fixed = ["straight", "thesis-clean", "thesis-distance-scale", "thesis-gyro-bias"];
        if !fixed.contains(&f.name.as_str()) {
            assert!(a.easting_m != f.case(4).easting_m, "{}: another seed, other errors", f.name);
        }
    }
}

#[test]
fn gauss_markov_has_its_sigma_and_correlation_time() {
    // 200 000 samples at 1 s, τ 100 s: 2 000 correlation times.
    let t: Vec<f64> = (0..200_000).map(|k| k as f64).collect();
    let x = gauss_markov(&t, 1.5, 100.0, &mut rng(7));
    let sd = std_dev(&x);
    assert!((sd - 1.5).abs() < 0.05 * 1.5, "σ {sd}");
    let tau = -1.0 / lag1_correlation(&x).ln();
    assert!((tau - 100.0).abs() < 10.0, "τ {tau} s");
    let w = gauss_markov(&t[..20_000], 0.3, 0.0, &mut rng(8));
    assert!(lag1_correlation(&w).abs() < 0.03, "τ 0 is white");
}

#[test]
fn family_errors_have_the_stated_sigma() {
    // White σ 0.3 m every metre: 2 × 7 290 errors.
    let c = family("pos-1m-gnss").unwrap().case(1);
    let (e, n) = c.errors_m();
    for (axis, v) in [("E", &e), ("N", &n)] {
        let sd = std_dev(v);
        assert!((sd - POS_GNSS_SIGMA_M).abs() < 0.03 * POS_GNSS_SIGMA_M, "{axis}: σ {sd}");
        assert!(lag1_correlation(v).abs() < 0.05, "{axis}: white");
    }
    // Gauss–Markov τ 100 s at 10 Hz: the reported σ is the errors' σ (averaged over the
    // seeds), neighbours correlated as exp(−0.1/100).
    let f = family("gm-tau100-10hz").unwrap();
    // Mean square about 0 (one drive is only ≈ 4 τ long), both axes, 32 seeds.
    let ratio = (1..=32)
        .map(|seed| {
            let c = f.case(seed);
            let (e, n) = c.errors_m();
            let sigma = c.sigma_m.as_ref().unwrap()[0];
            e.iter().chain(&n).map(|v| v * v).sum::<f64>() / (2 * e.len()) as f64 / (sigma * sigma)
        })
        .sum::<f64>()
        / 32.0;
    assert!((0.85..1.15).contains(&ratio), "mean square / σ² over seeds {ratio}");
    let c = f.case(1);
    let (e, _) = c.errors_m();
    let rho = lag1_correlation(&e);
    assert!(rho > 0.99, "τ 100 s at 10 Hz: lag-1 correlation {rho}");
}

#[test]
fn lateral_families_wander_and_change_lanes_as_stated() {
    let lateral = |c: &Case| -> Vec<f64> {
        let st = c.truth.stationed();
        (0..c.len())
            .map(|k| {
                let p = st.pose_at(c.truth_station_m[k]);
                let (de, dn) = (c.easting_m[k] - p.easting_m, c.northing_m[k] - p.northing_m);
                -de * p.heading_rad.cos() + dn * p.heading_rad.sin()
            })
            .collect()
    };
    let w = lateral(&family("lane-wander").unwrap().case(2));
    let max = w.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    // ±0.3 m of wander plus ≈ 0.06 m of survey noise.
    assert!((0.2..0.6).contains(&max), "wander max {max} m");
    let l = lateral(&family("lane-changes").unwrap().case(2));
    let max = l.iter().fold(f64::MIN, |m, v| m.max(*v));
    let min = l.iter().fold(f64::MAX, |m, v| m.min(*v));
    assert!((3.3..3.8).contains(&max) && min > -0.4, "lane changes span {min}..{max} m");
}

#[test]
fn multipath_outages_and_dead_reckoning_are_there() {
    let c = family("multipath").unwrap().case(5);
    let (e, n) = c.errors_m();
    let big = e.iter().zip(&n).filter(|(a, b)| a.hypot(**b) > 3.0).count();
    // 3 jumps of 5–30 s at 1 Hz, at least one of them ≥ 3 m beyond σ 0.5 m noise in most seeds.
    assert!((3..=95).contains(&big), "{big} epochs off by > 3 m");

    let c = family("outages").unwrap().case(5);
    let gaps: Vec<f64> = c.time_s.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 1.5).collect();
    assert_eq!(gaps.len(), 2, "two outages: {gaps:?}");
    assert!(gaps.iter().all(|g| (59.0..=301.0).contains(g)), "1–5 min: {gaps:?}");

    // Dead reckoning: the path is 0.2 % longer, and the error grows along it.
    let c = family("pos-10m-dr").unwrap().case(1);
    let path: f64 = (1..c.len())
        .map(|k| (c.easting_m[k] - c.easting_m[k - 1]).hypot(c.northing_m[k] - c.northing_m[k - 1]))
        .sum();
    let truth_m = c.truth_station_m.last().unwrap() - c.truth_station_m[0];
    let scale = path / truth_m - 1.0;
    // 729 increments with distance noise σ 0.05 m: their sum has σ 1.35 m (0.00019).
    assert!((scale - 0.002).abs() < 0.0006, "scale {scale}");
    let (e, n) = c.errors_m();
    let end = e.last().unwrap().hypot(*n.last().unwrap());
    assert!(end > 3.0 && e[10].hypot(n[10]) < 0.5, "DR error 0.5 → {end} m");
}

#[test]
fn the_loop_crosses_itself() {
    let t = loop_track();
    let p: Vec<(f64, f64)> =
        t.alignment.sample(2.0).iter().map(|s| (s.pose.easting_m, s.pose.northing_m)).collect();
    let cross = |a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)| {
        let o = |p: (f64, f64), q: (f64, f64), r: (f64, f64)| {
            (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0)
        };
        o(a, b, c) * o(a, b, d) < 0.0 && o(c, d, a) * o(c, d, b) < 0.0
    };
    let mut crossings = 0;
    for i in 0..p.len() - 1 {
        for j in i + 2..p.len() - 1 {
            if cross(p[i], p[i + 1], p[j], p[j + 1]) {
                crossings += 1;
            }
        }
    }
    assert_eq!(crossings, 1, "a loop crosses itself once");
}

#[test]
fn exact_data_scores_full_marks() {
    // The runner's scoring on a tiny family: the truth against itself.
    let c = family("short-elements").unwrap().case(1);
    let s = score(&c.truth, &c.truth);
    assert!(s.sequence_right);
    assert_eq!((s.true_elements, s.recovered_elements), (9, 9));
    assert!(s.kind_cover > 0.999, "kind cover {}", s.kind_cover);
    assert_eq!(s.curves_on_straights, 0);
    assert_eq!(s.radius_error_percent.len(), 2);
    assert!(s.radius_error_percent.iter().all(|e| *e < 1e-9));
    assert_eq!(s.tangent_point_error_m.len(), 16, "8 interior tangent points, each from both sides");
    assert!(s.tangent_point_error_m.iter().all(|e| *e < 1e-6));
    assert_eq!(s.sigma_coverage(), None, "the truth has no σ");
}

#[test]
fn scoring_measures_radius_errors_spurious_curves_and_sigma() {
    let truth = long_arcs_track(2000.0, 1500.0).alignment;
    // First arc 5 % flatter, in place (the elements after it stay where they are).
    let mut other = truth.clone();
    other.elements[2].curvature_start_per_m = -1.0 / 2100.0;
    other.elements[2].curvature_end_per_m = -1.0 / 2100.0;
    for e in &mut other.elements {
        e.quality = Some(trasse_core::alignment::ElementQuality {
            sigma_radius_m: Some(60.0),
            sigma_length_m: Some(1e-6),
            ..Default::default()
        });
    }
    let s = score(&truth, &other);
    assert!(s.sequence_right);
    let r = &s.radius_error_percent;
    assert_eq!(r.len(), 2);
    assert!((r[0] - 5.0).abs() < 1e-9 && r[1] < 1e-9, "radius errors {r:?}");
    // Radius: 100 m off with σ 60 m is within 2σ, the second arc exactly; lengths: exact
    // (σ 1e-6 m) for the 7 elements that did not change, and the arcs' neighbours
    // changed not at all in length either: 9 lengths, 2 radii checked.
    assert_eq!(s.sigma_checks, 11);
    assert_eq!(s.sigma_within_2, 11);
    assert!(s.kind_cover > 0.99, "kind cover {}", s.kind_cover);

    // An arc where the truth has a line: a curve on a straight, and its length lost.
    let straight = chain_track("s", 0.0, &[ElementSpec::Line { length_m: 1000.0 }]).alignment;
    let bent = chain_track(
        "b",
        0.0,
        &[
            ElementSpec::Line { length_m: 400.0 },
            ElementSpec::Arc { length_m: 200.0, curvature_per_m: 1.0 / 50_000.0 },
            ElementSpec::Line { length_m: 400.0 },
        ],
    )
    .alignment;
    let s = score(&straight, &bent);
    assert!(!s.sequence_right);
    assert_eq!(s.curves_on_straights, 1);
    assert!((s.kind_cover - 0.8).abs() < 0.01, "kind cover {}", s.kind_cover);
}

#[test]
fn the_table_summarises_outcomes() {
    assert_eq!(table::parse_seeds("1-3,7").unwrap(), vec![1, 2, 3, 7]);
    assert!(table::parse_seeds("3-1").is_err() && table::parse_seeds("x").is_err());
    let c = family("long-arcs").unwrap().case(1);
    let outs = vec![
        table::Outcome { seed: 1, points: 1000, secs: 0.01, result: Ok(score(&c.truth, &c.truth)) },
        table::Outcome { seed: 2, points: 1000, secs: 0.03, result: Err("too noisy".into()) },
    ];
    let s = table::summarise("long-arcs", true, &outs);
    assert_eq!((s.exact.as_str(), s.elements.as_str(), s.failed), ("1/2", "9 → 9", 1));
    assert_eq!(s.kind_cover, "100.0 / 100.0");
    assert_eq!(s.us_per_point, "20 / 30");
    let md = table::table(&[s], true);
    assert_eq!(md.lines().count(), 3, "{md}");
    assert!(md.lines().nth(2).unwrap().starts_with("| long-arcs | 1000 | 1/2 | 9 → 9 |"), "{md}");
    assert!(outs[1].line("p").contains("recovery failed: too noisy [p]"));
}
