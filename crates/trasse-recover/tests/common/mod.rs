//! Shared helpers of the accuracy tests: recovery against a known design.
#![allow(dead_code)]

use trasse_core::alignment::compare::{compare, Comparison};
use trasse_core::Alignment;

/// Accuracy figures of one recovery against its design.
#[derive(Debug, Clone)]
pub struct Accuracy {
    pub design_elements: usize,
    pub found_elements: usize,
    pub kinds_ok: bool,
    pub missing: usize,
    pub extra: usize,
    pub max_radius_err_percent: f64,
    pub max_tangent_shift_m: f64,
    /// Largest tangent-point shift along the design (station difference), m.
    pub max_station_shift_m: f64,
    pub max_lateral_m: f64,
    pub comparison: Comparison,
}

/// Compares `found` with `design`: kinds of matched pairs, radius error of arcs,
/// tangent-point shifts (distance between corresponding boundary points).
pub fn accuracy(design: &Alignment, found: &Alignment) -> Accuracy {
    let c = compare(design, found);
    let max_r = c.pairs.iter().filter_map(|p| p.radius_diff_percent).map(f64::abs).fold(0.0, f64::max);
    let max_shift = c.pairs.iter().map(|p| p.start_shift_m.max(p.end_shift_m)).fold(0.0, f64::max);
    Accuracy {
        design_elements: c.design_elements,
        found_elements: c.other_elements,
        kinds_ok: c.pairs.iter().all(|p| p.kind_agrees),
        missing: c.missing.len(),
        extra: c.extra.len(),
        max_radius_err_percent: max_r,
        max_tangent_shift_m: max_shift,
        max_station_shift_m: c
            .pairs
            .iter()
            .map(|p| p.start_station_shift_m.abs().max(p.end_station_shift_m.abs()))
            .fold(0.0, f64::max),
        max_lateral_m: c.lateral.max_abs_m,
        comparison: c,
    }
}

/// One line for the test log.
pub fn summary(label: &str, a: &Accuracy) -> String {
    format!(
        "{label}: {}/{} elements (missing {}, extra {}), kinds {}, max radius error {:.4} %, max tangent-point shift {:.2} m (along the design {:.2} m), max lateral {:.3} m",
        a.found_elements,
        a.design_elements,
        a.missing,
        a.extra,
        if a.kinds_ok { "ok" } else { "WRONG" },
        a.max_radius_err_percent,
        a.max_tangent_shift_m,
        a.max_station_shift_m,
        a.max_lateral_m
    )
}

/// Kinds and lengths of an alignment, for failure messages.
pub fn describe(a: &Alignment) -> String {
    a.elements
        .iter()
        .map(|e| {
            let r = if e.kind == trasse_core::ElementKind::Line {
                String::new()
            } else {
                format!(" R {:.1}→{:.1}", e.radius_start_m(), e.radius_end_m())
            };
            format!("{} {:.1}{r}", e.kind.as_str(), e.length_m)
        })
        .collect::<Vec<_>>()
        .join(", ")
}
