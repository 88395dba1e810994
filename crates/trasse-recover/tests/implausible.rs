//! Position series that no road alignment describes, and options outside their range:
//! each is a clear error, quickly — never an alignment that misses the trajectory, a
//! minute of fitting, or a panic.

#[path = "../benches/common/mod.rs"]
mod common;

use trasse_recover::{recover_points, RecoverOptions, Smoothing};

fn error_of(family: &str, n: usize) -> String {
    let (e, no) = common::family(family, n).expect("a family of the benchmark");
    match recover_points(&e, &no, None, None, &RecoverOptions::default()) {
        Ok(r) => panic!(
            "{family}: recovered {} elements over {:.1} m, residual RMS {:.3} m",
            r.alignment.elements.len(),
            r.alignment.length_m(),
            r.residual_rms_m
        ),
        Err(err) => err.to_string(),
    }
}

#[test]
fn a_track_that_turns_back_on_itself_is_an_error() {
    // Out 500 m along a straight line and back along it: once "1 elements over 0.1 m".
    let text = error_of("out-and-back", 1000);
    assert!(text.contains("turns 180°") && text.contains("reverses on itself"), "{text}");
    assert!(text.contains("from point 49"), "names where: {text}");
}

#[test]
fn a_zigzag_of_right_angles_is_an_error() {
    // Legs of 20 m at 90° corners: once 74.7 s of fitting and 84 elements 5.5 m off.
    let text = error_of("zigzag", 1000);
    assert!(text.contains("turns 9") && text.contains("sharper than any vehicle turns"), "{text}");
    assert!(text.contains("from point 1") || text.contains("from point 2"), "the first corner: {text}");
}

#[test]
fn an_exact_straight_line_is_one_tangent() {
    let (e, n) = common::family("line", 5000).unwrap();
    let r = recover_points(&e, &n, None, None, &RecoverOptions::default()).unwrap();
    assert_eq!(r.alignment.elements.len(), 1);
    assert_eq!(r.alignment.elements[0].kind, trasse_core::ElementKind::Line);
    assert!((r.alignment.length_m() - 4999.0).abs() < 1e-3, "{}", r.alignment.length_m());
}

#[test]
fn options_out_of_range_are_refused_by_name() {
    let (e, n) = common::family("line", 200).unwrap();
    let run = |o: RecoverOptions| recover_points(&e, &n, None, None, &o).unwrap_err().to_string();
    // A σ of 1e308 m once made every weight 0 and recovery panic.
    for s in [1e308, f64::INFINITY, f64::NAN, 0.0, -1.0, 1e-9] {
        let text = run(RecoverOptions { smoothing: Smoothing::SigmaM(s), ..Default::default() });
        assert!(text.contains("recovery option smoothing σ") && text.contains("outside"), "{s}: {text}");
    }
    let text = run(RecoverOptions { min_element_m: f64::NAN, ..Default::default() });
    assert!(text.contains("min_element_m"), "{text}");
    let text = run(RecoverOptions { max_curve_radius_m: 0.0, ..Default::default() });
    assert!(text.contains("max_curve_radius_m"), "{text}");
    let text = run(RecoverOptions { design_speed_kmh: Some(1e9), ..Default::default() });
    assert!(text.contains("design speed"), "{text}");
    assert!(RecoverOptions::default().validate().is_ok());
}
