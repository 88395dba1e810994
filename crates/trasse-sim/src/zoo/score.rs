//! Scoring a recovered alignment against the truth of a case, on top of
//! [`trasse_core::alignment::compare::compare`] (the matcher of `trasse compare`:
//! elements correspond when their station intervals on the truth's stationing overlap
//! by at least half the shorter one).

use trasse_core::alignment::compare::{compare, Comparison};
use trasse_core::{Alignment, ElementKind};

/// Spacing of the samples along the truth for the kind cover, m.
const COVER_SPACING_M: f64 = 1.0;

/// How a recovered alignment compares with the truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Score {
    /// True elements.
    pub true_elements: usize,
    /// Recovered elements.
    pub recovered_elements: usize,
    /// Same number of elements and the same kinds in the same order.
    pub sequence_right: bool,
    /// Fraction of the true length (sampled every metre) where the recovered element
    /// there has the true element's kind.
    pub kind_cover: f64,
    /// Recovered curves (arcs, clothoids) lying for more than half their length on a
    /// true line: elements on a straight.
    pub curves_on_straights: usize,
    /// |radius error| in percent of the true radius, of every matched pair of arcs.
    pub radius_error_percent: Vec<f64>,
    /// Distance of every matched interior tangent point from the true one, m
    /// (the alignment's own start and end are not tangent points).
    pub tangent_point_error_m: Vec<f64>,
    /// σ checks made: matched pairs of the same kind whose recovered element carries a
    /// σ, for its radius (arcs), length, and start position (interior tangent points).
    pub sigma_checks: usize,
    /// Of those, the errors within 2σ.
    pub sigma_within_2: usize,
    /// The comparison behind the score.
    pub comparison: Comparison,
}

impl Score {
    /// Fraction of the σ checks within 2σ (`None` without checks).
    pub fn sigma_coverage(&self) -> Option<f64> {
        (self.sigma_checks > 0).then(|| self.sigma_within_2 as f64 / self.sigma_checks as f64)
    }
}

/// Scores `recovered` against `truth`.
pub fn score(truth: &Alignment, recovered: &Alignment) -> Score {
    let c = compare(truth, recovered);
    // Every recovered element on the truth's stationing, by start.
    let mut pieces: Vec<(f64, f64, ElementKind)> = c
        .pairs
        .iter()
        .map(|p| (p.other_sta_start_m, p.other_sta_end_m, p.other_kind))
        .chain(c.extra.iter().map(|u| (u.sta_start_m, u.sta_end_m, u.kind)))
        .collect();
    pieces.sort_by(|a, b| a.0.total_cmp(&b.0));
    let kind_at = |s: f64| -> Option<ElementKind> {
        let k = pieces.partition_point(|p| p.0 <= s);
        // The latest-starting piece that still covers s (pieces may overlap a little).
        pieces[..k].iter().rev().take(3).find(|p| s <= p.1).map(|p| p.2)
    };
    // Mid-points of metre cells, so that no sample falls on a boundary.
    let cells = (truth.length_m() / COVER_SPACING_M).ceil().max(1.0) as usize;
    let stationed = truth.stationed();
    let right = (0..cells)
        .map(|k| (truth.sta_start_m + (k as f64 + 0.5) * COVER_SPACING_M).min(truth.sta_end_m()))
        .filter(|s| kind_at(*s) == Some(truth.elements[stationed.locate(*s).0].kind))
        .count();
    let kind_cover = right as f64 / cells as f64;

    let starts = truth.element_stations_m();
    let line_overlap = |a: f64, b: f64| -> f64 {
        truth
            .elements
            .iter()
            .zip(&starts)
            .filter(|(e, _)| e.kind == ElementKind::Line)
            .map(|(e, s)| (b.min(s + e.length_m) - a.max(*s)).max(0.0))
            .sum()
    };
    let curves_on_straights = pieces
        .iter()
        .filter(|p| p.2 != ElementKind::Line && p.1 > p.0 && line_overlap(p.0, p.1) > 0.5 * (p.1 - p.0))
        .count();

    let last = truth.elements.len().saturating_sub(1);
    let (mut radius, mut tp) = (vec![], vec![]);
    let (mut checks, mut within) = (0, 0);
    let mut check = |err: f64, sigma: Option<f64>| {
        if let Some(s) = sigma.filter(|s| s.is_finite() && *s >= 0.0) {
            checks += 1;
            if err.abs() <= 2.0 * s {
                within += 1;
            }
        }
    };
    for p in &c.pairs {
        if let Some(d) = p.radius_diff_percent {
            radius.push(d.abs());
        }
        if p.design_index > 0 {
            tp.push(p.start_shift_m);
        }
        if p.design_index < last {
            tp.push(p.end_shift_m);
        }
        if !p.kind_agrees {
            continue;
        }
        let q = recovered.elements[p.other_index].quality.clone().unwrap_or_default();
        if let Some(dr) = p.radius_diff_m {
            check(dr, q.sigma_radius_m);
        }
        check(p.length_diff_m, q.sigma_length_m);
        if p.design_index > 0 {
            check(p.start_shift_m, q.sigma_position_m);
        }
    }
    Score {
        true_elements: truth.elements.len(),
        recovered_elements: recovered.elements.len(),
        sequence_right: truth.elements.len() == recovered.elements.len()
            && truth.elements.iter().zip(&recovered.elements).all(|(a, b)| a.kind == b.kind),
        kind_cover,
        curves_on_straights,
        radius_error_percent: radius,
        tangent_point_error_m: tp,
        sigma_checks: checks,
        sigma_within_2: within,
        comparison: c,
    }
}
