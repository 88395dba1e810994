use super::*;
use std::f64::consts::FRAC_PI_2;

fn thesis_like() -> Alignment {
    let k = 1.0 / 500.0;
    Alignment::from_chain(
        "t",
        Pose::new(1000.0, 2000.0, 0.3),
        0.0,
        &[
            ElementSpec::Line { length_m: 400.0 },
            ElementSpec::Clothoid { length_m: 200.0, curvature_start_per_m: 0.0, curvature_end_per_m: k },
            ElementSpec::Arc { length_m: 300.0, curvature_per_m: k },
            ElementSpec::Clothoid { length_m: 200.0, curvature_start_per_m: k, curvature_end_per_m: 0.0 },
            ElementSpec::Line { length_m: 400.0 },
        ],
    )
    .unwrap()
}

#[test]
fn stationed_lookups_agree_with_walking_the_elements() {
    let a = Alignment { sta_start_m: 1234.5, ..thesis_like() };
    let starts = a.element_stations_m();
    let st = a.stationed();
    // Before the start, on every boundary, inside each element and beyond the end.
    let mut stations = vec![1000.0, 1234.5, 1234.5 + 1500.0, 3000.0];
    stations.extend(starts.iter().flat_map(|&s| [s - 1e-9, s, s + 0.5, s + 199.9]));
    for s in stations {
        assert_eq!(st.locate(s), a.locate(s), "station {s}");
        assert_eq!(st.pose_at(s), a.pose_at(s), "station {s}");
        assert_eq!(st.curvature_at(s), a.curvature_at(s), "station {s}");
    }
}

#[test]
fn arc_points_lie_on_circle() {
    let a = Element::arc(Pose::new(0.0, 0.0, 0.0), 700.0, -1.0 / 585.0).unwrap();
    let (ce, cn) = a.arc_centre().unwrap();
    assert!((ce - 585.0).abs() < 1e-9 && cn.abs() < 1e-9, "right turn from north: centre east");
    for s in [0.0, 100.0, 350.0, 700.0] {
        let p = a.pose_at(s);
        let r = (p.easting_m - ce).hypot(p.northing_m - cn);
        assert!((r - 585.0).abs() < 1e-9);
        assert!((p.heading_rad - s / 585.0).abs() < 1e-12, "right turn raises azimuth");
    }
}

#[test]
fn clothoid_end_offset_matches_series() {
    // Thesis eq. 2.25–2.26: from a tangent, x = L(1 − L²/(40R²) + L⁴/(3456R⁴)),
    // y = L²/(6R)(1 − L²/(56R²) + L⁴/(7040R⁴)).
    let (l, r) = (300.0f64, 550.0f64);
    let c = Element::clothoid(Pose::new(0.0, 0.0, FRAC_PI_2), l, 0.0, 1.0 / r).unwrap();
    let end = c.end();
    let x = l * (1.0 - l.powi(2) / (40.0 * r * r) + l.powi(4) / (3456.0 * r.powi(4)));
    let y = l * l / (6.0 * r) * (1.0 - l.powi(2) / (56.0 * r * r) + l.powi(4) / (7040.0 * r.powi(4)));
    assert!((end.easting_m - x).abs() < 1e-4, "x {} vs {x}", end.easting_m);
    assert!((end.northing_m - y).abs() < 1e-4, "left turn from east goes north: {} vs {y}", end.northing_m);
    assert!((end.heading_rad - (FRAC_PI_2 - l / (2.0 * r))).abs() < 1e-12);
    assert!((c.clothoid_parameter_m().unwrap() - (r * l).sqrt()).abs() < 1e-9);
}

#[test]
fn chain_is_g1_and_g2_continuous() {
    let a = thesis_like();
    let (gap, kink) = a.continuity_defects();
    assert!(gap < 1e-9 && kink < 1e-12);
    for w in a.elements.windows(2) {
        assert!((w[0].curvature_end_per_m - w[1].curvature_start_per_m).abs() < 1e-15);
    }
    assert_eq!(a.length_m(), 1500.0);
}

#[test]
fn sampling_covers_ends_and_matches_locate() {
    let a = thesis_like();
    let s = a.sample(7.0);
    assert_eq!(s.first().unwrap().station_m, 0.0);
    assert_eq!(s.last().unwrap().station_m, 1500.0);
    for p in &s {
        let q = a.pose_at(p.station_m);
        assert!(p.pose.distance_to(&q) < 1e-9);
    }
    // Consecutive samples are one spacing apart along the curve (chord ≤ arc).
    for w in s.windows(2) {
        let chord = w[0].pose.distance_to(&w[1].pose);
        let ds = w[1].station_m - w[0].station_m;
        assert!(chord <= ds + 1e-9 && chord > ds * 0.9999);
    }
}

#[test]
fn tangent_points_are_named() {
    let a = thesis_like();
    let kinds: Vec<_> = a.tangent_points().iter().map(|t| t.kind).collect();
    use TangentPointKind::*;
    assert_eq!(kinds, vec![POB, TS, SC, CS, ST, POE]);
}

#[test]
fn deflection_of_symmetric_curve() {
    let a = thesis_like();
    let total: f64 = a.elements.iter().map(|e| e.deflection_rad()).sum();
    // Two clothoids (L/2R each) and the arc (L/R): −(0.2 + 0.6 + 0.2) rad.
    assert!((total + 1.0).abs() < 1e-12);
    let end = a.elements.last().unwrap().end();
    assert!((crate::angle::wrap_pi(end.heading_rad - (0.3 - 1.0))).abs() < 1e-12);
}

#[test]
fn json_round_trip() {
    let mut a = thesis_like();
    a.crs = Some("EPSG:25832".into());
    a.profile = Some(
        Profile::new(vec![
            Pvi { station_m: 0.0, elevation_m: 300.0, curve_length_m: 0.0, sigma_elevation_m: None },
            Pvi {
                station_m: 800.0,
                elevation_m: 310.0,
                curve_length_m: 200.0,
                sigma_elevation_m: Some(0.02),
            },
            Pvi { station_m: 1500.0, elevation_m: 305.0, curve_length_m: 0.0, sigma_elevation_m: None },
        ])
        .unwrap(),
    );
    let back = Alignment::from_json(&a.to_json()).unwrap();
    assert_eq!(a, back);
}

#[test]
fn invalid_elements_are_rejected() {
    let p = Pose::new(0.0, 0.0, 0.0);
    assert!(Element::line(p, -1.0).is_err());
    assert!(Element::arc(p, 10.0, 0.0).is_err());
    assert!(Element::clothoid(p, 10.0, 0.01, 0.01).is_err());
    assert!(Element::line(Pose::new(f64::NAN, 0.0, 0.0), 1.0).is_err());
    assert!(Alignment::from_json("{not json").is_err());
}

mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn clothoid_quadrature_equals_fine_trapezoid(k0 in -0.01f64..0.01, k1 in -0.01f64..0.01, len in 10.0f64..1000.0, th in 0.0f64..std::f64::consts::TAU) {
            prop_assume!((k1 - k0).abs() > 1e-6);
            let e = Element::clothoid(Pose::new(0.0, 0.0, th), len, k0, k1).unwrap();
            // Independent check: chained tiny arcs following the same curvature law.
            let n = 20_000;
            let h = len / n as f64;
            let (mut x, mut y, mut az) = (0.0f64, 0.0f64, th);
            for i in 0..n {
                let k = k0 + (k1 - k0) * (i as f64 + 0.5) / n as f64;
                let mid = az - 0.5 * k * h;
                x += h * mid.sin();
                y += h * mid.cos();
                az -= k * h;
            }
            let end = e.end();
            prop_assert!((end.easting_m - x).abs() < 2e-3 && (end.northing_m - y).abs() < 2e-3);
        }
    }
}
