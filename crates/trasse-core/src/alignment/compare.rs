//! Comparing two alignments, typically a recovered one against the design: which
//! elements correspond, how their kinds, radii, lengths and tangent points differ,
//! and how far apart the two centre lines run.
//!
//! Both alignments are put on the **design's stationing**: every boundary point of
//! the other alignment is projected onto the design (foot of the perpendicular,
//! found by Newton's method on `(P − X(s))·t(s) = 0`, whose derivative is
//! `κ·y − 1` with `y` the signed offset), so different station origins do not
//! matter. Elements match when their station intervals overlap by at least half
//! of the shorter one; the candidates are taken greedily in decreasing order of
//! intersection over union, each element at most once. Design elements left over
//! are *missing*, other elements left over are *extra*. The lateral offset samples
//! the other alignment every `spacing_m` and projects each sample onto the design.

use super::{Alignment, ElementKind, Pose};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Default spacing of the lateral-offset samples, m.
pub const DEFAULT_SPACING_M: f64 = 1.0;

/// Most lateral-offset samples of one comparison: longer alignments are sampled more
/// coarsely (the spacing used is in [`LateralOffset::spacing_m`]); 2 000 km at 1 m.
pub const MAX_LATERAL_SAMPLES: f64 = 2e6;

/// The result of [`compare`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Name of the design (reference) alignment.
    pub design_name: String,
    /// Name of the compared alignment.
    pub other_name: String,
    /// Number of design elements.
    pub design_elements: usize,
    /// Number of elements of the other alignment.
    pub other_elements: usize,
    /// Corresponding elements, in design order.
    pub pairs: Vec<MatchedPair>,
    /// Design elements without a counterpart.
    pub missing: Vec<Unmatched>,
    /// Elements of the other alignment without a counterpart.
    pub extra: Vec<Unmatched>,
    /// Fraction of matched pairs of the same kind (`None` without pairs).
    pub kind_agreement: Option<f64>,
    /// Lateral offset of the other alignment from the design.
    pub lateral: LateralOffset,
}

/// Two corresponding elements. Stations are on the design's stationing (the other
/// element's boundary points projected onto the design); differences are other − design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MatchedPair {
    /// Index of the design element.
    pub design_index: usize,
    /// Index of the other element.
    pub other_index: usize,
    /// Kind of the design element.
    pub design_kind: ElementKind,
    /// Kind of the other element.
    pub other_kind: ElementKind,
    /// Whether the kinds agree.
    pub kind_agrees: bool,
    /// Design element start station, m.
    pub design_sta_start_m: f64,
    /// Design element end station, m.
    pub design_sta_end_m: f64,
    /// Other element start, projected onto the design, m.
    pub other_sta_start_m: f64,
    /// Other element end, projected onto the design, m.
    pub other_sta_end_m: f64,
    /// Overlap of the two station intervals, m.
    pub overlap_m: f64,
    /// Design element length, m.
    pub design_length_m: f64,
    /// Other element length, m.
    pub other_length_m: f64,
    /// Length difference, m.
    pub length_diff_m: f64,
    /// Arc radius of the design element, m (arcs only).
    pub design_radius_m: Option<f64>,
    /// Arc radius of the other element, m (arcs only).
    pub other_radius_m: Option<f64>,
    /// Radius difference, m (both arcs).
    pub radius_diff_m: Option<f64>,
    /// Radius difference in percent of the design radius (both arcs).
    pub radius_diff_percent: Option<f64>,
    /// Clothoid parameter difference, m (both clothoids).
    pub clothoid_a_diff_m: Option<f64>,
    /// Distance between the two start points (tangent-point shift), m.
    pub start_shift_m: f64,
    /// Distance between the two end points (tangent-point shift), m.
    pub end_shift_m: f64,
    /// Start station difference along the design, m.
    pub start_station_shift_m: f64,
    /// End station difference along the design, m.
    pub end_station_shift_m: f64,
}

/// An element without a counterpart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unmatched {
    /// Index in its alignment.
    pub index: usize,
    /// Kind.
    pub kind: ElementKind,
    /// Start on the design's stationing (projected for other elements), m.
    pub sta_start_m: f64,
    /// End on the design's stationing (projected for other elements), m.
    pub sta_end_m: f64,
    /// Element length, m.
    pub length_m: f64,
    /// Arc radius, m (arcs only).
    pub radius_m: Option<f64>,
}

/// Lateral offset of the other alignment from the design (positive: to the left).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LateralOffset {
    /// Sample spacing along the other alignment, m.
    pub spacing_m: f64,
    /// Samples whose foot point lies within the design.
    pub samples: usize,
    /// Samples beyond the design's ends (not in the statistics).
    pub outside: usize,
    /// Largest |offset|, m (0 without samples).
    pub max_abs_m: f64,
    /// Signed offset at the largest |offset|, m.
    pub max_signed_m: f64,
    /// Design station of the largest |offset|, m (`NaN`/`null` without samples).
    #[serde(with = "crate::serde_nan")]
    pub max_at_design_station_m: f64,
    /// RMS of the offsets, m.
    pub rms_m: f64,
}

/// Compares `other` against `design` with lateral samples every [`DEFAULT_SPACING_M`].
pub fn compare(design: &Alignment, other: &Alignment) -> Comparison {
    compare_with_spacing(design, other, DEFAULT_SPACING_M)
}

/// [`compare`] with another lateral sample spacing, m (> 0).
pub fn compare_with_spacing(design: &Alignment, other: &Alignment, spacing_m: f64) -> Comparison {
    let spacing_m = if spacing_m > 0.0 && spacing_m.is_finite() { spacing_m } else { DEFAULT_SPACING_M };
    // Bounded work whatever the lengths: at most MAX_LATERAL_SAMPLES samples.
    let spacing_m = spacing_m.max(other.length_m() / MAX_LATERAL_SAMPLES);
    let projector = Projector::new(design);
    let design_sta = design.element_stations_m();
    let design_iv: Vec<(f64, f64)> =
        design.elements.iter().zip(&design_sta).map(|(e, s)| (*s, s + e.length_m)).collect();
    let other_iv: Vec<(f64, f64)> = other
        .elements
        .iter()
        .map(|e| {
            let a = projector.project(&e.start).station_m;
            let b = projector.project(&e.end()).station_m;
            (a.min(b), a.max(b))
        })
        .collect();

    let mut candidates = Vec::new();
    for (i, d) in design_iv.iter().enumerate() {
        for (j, o) in other_iv.iter().enumerate() {
            let overlap = d.1.min(o.1) - d.0.max(o.0);
            let shorter = (d.1 - d.0).min(o.1 - o.0);
            if overlap > 0.0 && overlap >= 0.5 * shorter {
                let union = (d.1 - d.0) + (o.1 - o.0) - overlap;
                candidates.push((overlap / union, i, j, overlap));
            }
        }
    }
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (mut used_d, mut used_o) = (vec![false; design_iv.len()], vec![false; other_iv.len()]);
    let mut pairs = Vec::new();
    for (_, i, j, overlap) in candidates {
        if used_d[i] || used_o[j] {
            continue;
        }
        used_d[i] = true;
        used_o[j] = true;
        pairs.push(pair(design, other, i, j, design_iv[i], other_iv[j], overlap));
    }
    pairs.sort_by_key(|p| p.design_index);

    let unmatched = |a: &Alignment, iv: &[(f64, f64)], used: &[bool]| -> Vec<Unmatched> {
        a.elements
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .map(|(i, e)| Unmatched {
                index: i,
                kind: e.kind,
                sta_start_m: iv[i].0,
                sta_end_m: iv[i].1,
                length_m: e.length_m,
                radius_m: e.radius_m(),
            })
            .collect()
    };
    let kind_agreement = (!pairs.is_empty())
        .then(|| pairs.iter().filter(|p| p.kind_agrees).count() as f64 / pairs.len() as f64);
    Comparison {
        design_name: design.name.clone(),
        other_name: other.name.clone(),
        design_elements: design.elements.len(),
        other_elements: other.elements.len(),
        missing: unmatched(design, &design_iv, &used_d),
        extra: unmatched(other, &other_iv, &used_o),
        pairs,
        kind_agreement,
        lateral: lateral_offset(&projector, other, spacing_m),
    }
}

/// The figures of one matched pair.
fn pair(
    design: &Alignment,
    other: &Alignment,
    i: usize,
    j: usize,
    d_iv: (f64, f64),
    o_iv: (f64, f64),
    overlap_m: f64,
) -> MatchedPair {
    let (d, o) = (&design.elements[i], &other.elements[j]);
    let (dr, or) = (d.radius_m(), o.radius_m());
    let radius_diff_m = dr.zip(or).map(|(a, b)| b - a);
    MatchedPair {
        design_index: i,
        other_index: j,
        design_kind: d.kind,
        other_kind: o.kind,
        kind_agrees: d.kind == o.kind,
        design_sta_start_m: d_iv.0,
        design_sta_end_m: d_iv.1,
        other_sta_start_m: o_iv.0,
        other_sta_end_m: o_iv.1,
        overlap_m,
        design_length_m: d.length_m,
        other_length_m: o.length_m,
        length_diff_m: o.length_m - d.length_m,
        design_radius_m: dr,
        other_radius_m: or,
        radius_diff_m,
        radius_diff_percent: radius_diff_m.zip(dr).map(|(diff, r)| 100.0 * diff / r),
        clothoid_a_diff_m: d.clothoid_parameter_m().zip(o.clothoid_parameter_m()).map(|(a, b)| b - a),
        start_shift_m: d.start.distance_to(&o.start),
        end_shift_m: d.end().distance_to(&o.end()),
        start_station_shift_m: o_iv.0 - d_iv.0,
        end_station_shift_m: o_iv.1 - d_iv.1,
    }
}

/// Samples `other` and projects every sample onto the design.
fn lateral_offset(projector: &Projector<'_>, other: &Alignment, spacing_m: f64) -> LateralOffset {
    let mut out = LateralOffset {
        spacing_m,
        samples: 0,
        outside: 0,
        max_abs_m: 0.0,
        max_signed_m: 0.0,
        max_at_design_station_m: f64::NAN,
        rms_m: 0.0,
    };
    let mut sum_sq = 0.0;
    for s in other.sample(spacing_m) {
        let f = projector.project(&s.pose);
        if !f.inside {
            out.outside += 1;
            continue;
        }
        out.samples += 1;
        sum_sq += f.offset_m * f.offset_m;
        if f.offset_m.abs() > out.max_abs_m || out.samples == 1 {
            out.max_abs_m = f.offset_m.abs();
            out.max_signed_m = f.offset_m;
            out.max_at_design_station_m = f.station_m;
        }
    }
    if out.samples > 0 {
        out.rms_m = (sum_sq / out.samples as f64).sqrt();
    }
    out
}

/// The foot of the perpendicular from a point onto an alignment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foot {
    /// Station of the foot point, m.
    pub station_m: f64,
    /// Signed offset of the point, m, positive to the left of the alignment.
    pub offset_m: f64,
    /// Whether the foot lies within the alignment (not clamped to an end).
    pub inside: bool,
}

/// Projects points onto an alignment: a grid of coarse samples gives the start
/// station, Newton's method the foot point.
pub struct Projector<'a> {
    alignment: &'a Alignment,
    /// The same with its element stations, for the Newton steps' lookups.
    stationed: super::Stationed<'a>,
    coarse: Vec<(f64, f64, f64)>,
    spacing_m: f64,
    cell_m: f64,
    grid: HashMap<(i64, i64), Vec<usize>>,
}

impl<'a> Projector<'a> {
    /// Prepares the coarse samples of `alignment`.
    pub fn new(alignment: &'a Alignment) -> Self {
        let spacing = (alignment.length_m() / 20_000.0).max(2.0);
        let coarse: Vec<(f64, f64, f64)> = alignment
            .sample(spacing)
            .iter()
            .map(|s| (s.station_m, s.pose.easting_m, s.pose.northing_m))
            .collect();
        let cell_m = 20.0 * spacing;
        let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
        for (i, c) in coarse.iter().enumerate() {
            grid.entry(cell(c.1, c.2, cell_m)).or_default().push(i);
        }
        Projector { alignment, stationed: alignment.stationed(), coarse, spacing_m: spacing, cell_m, grid }
    }

    /// Starting stations for the foot search: the nearest coarse sample of every
    /// stretch of the alignment that passes about as close to the point as the
    /// nearest one. Where a road crosses or runs beside itself, the coarse sample
    /// nearest to a point may lie on the other branch, so each branch is searched.
    fn starts(&self, e: f64, n: f64) -> Vec<f64> {
        let (ci, cj) = cell(e, n, self.cell_m);
        let d2 = |k: usize| (self.coarse[k].1 - e).powi(2) + (self.coarse[k].2 - n).powi(2);
        // Within this distance of the nearest sample a branch's own nearest sample
        // may still hold the true foot point (samples are `spacing` apart).
        let margin = 2.0 * self.spacing_m;
        let mut found: Vec<(usize, f64)> = vec![];
        let mut best = f64::INFINITY;
        for ring in 0..=MAX_RINGS {
            for di in -ring..=ring {
                for dj in -ring..=ring {
                    if di.abs() != ring && dj.abs() != ring {
                        continue;
                    }
                    for &k in self.grid.get(&(ci + di, cj + dj)).into_iter().flatten() {
                        let d = d2(k).sqrt();
                        best = best.min(d);
                        found.push((k, d));
                    }
                }
            }
            // Samples outside rings 0..=ring are at least ring·cell away.
            if best + margin <= ring as f64 * self.cell_m {
                return self.branch_starts(found, best + margin);
            }
        }
        let all = (0..self.coarse.len()).map(|k| (k, d2(k).sqrt())).collect::<Vec<_>>();
        let best = all.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
        self.branch_starts(all, best + margin)
    }

    /// The nearest sample of each run of consecutive samples within `limit_m`.
    fn branch_starts(&self, mut found: Vec<(usize, f64)>, limit_m: f64) -> Vec<f64> {
        found.retain(|c| c.1 <= limit_m);
        found.sort_by_key(|c| c.0);
        let mut starts: Vec<(usize, f64)> = vec![];
        for (k, d) in found {
            match starts.last_mut() {
                Some(last) if k <= last.0 + 2 || (k - last.0) as f64 * self.spacing_m <= 2.0 * limit_m => {
                    if d < last.1 {
                        *last = (k, d);
                    }
                }
                _ => starts.push((k, d)),
            }
        }
        starts.into_iter().map(|(k, _)| self.coarse[k].0).collect()
    }

    /// The foot point of `p` on the alignment: of the feet reached from every
    /// branch near `p`, the nearest one.
    pub fn project(&self, p: &Pose) -> Foot {
        let mut best: Option<(Foot, f64)> = None;
        for s in self.starts(p.easting_m, p.northing_m) {
            let (f, dist) = self.foot_from(p, s);
            if best.is_none_or(|b| dist < b.1) {
                best = Some((f, dist));
            }
        }
        best.map_or_else(|| self.foot_from(p, self.alignment.sta_start_m).0, |b| b.0)
    }

    /// Newton's method for the foot point from station `s`, and the distance of `p`
    /// from it, m.
    fn foot_from(&self, p: &Pose, mut s: f64) -> (Foot, f64) {
        let a = self.alignment;
        let (lo, hi) = (a.sta_start_m, a.sta_end_m());
        let mut along = 0.0;
        let mut offset = 0.0;
        for _ in 0..50 {
            let (el, local) = self.stationed.locate(s);
            let x = a.elements[el].pose_at(local);
            let (te, tn) = crate::angle::azimuth_to_unit(x.heading_rad);
            let (de, dn) = (p.easting_m - x.easting_m, p.northing_m - x.northing_m);
            along = de * te + dn * tn;
            // Left normal of the tangent (tE, tN) is (−tN, tE).
            offset = -de * tn + dn * te;
            let denom = 1.0 - a.elements[el].curvature_at(local) * offset;
            let step = along / if denom > 0.1 { denom } else { 1.0 };
            let next = (s + step).clamp(lo, hi);
            let moved = (next - s).abs();
            s = next;
            if moved < 1e-10 {
                break;
            }
        }
        let clamped = (s <= lo || s >= hi) && along.abs() > 1e-6;
        let dist = if clamped { along.hypot(offset) } else { offset.abs() };
        (Foot { station_m: s, offset_m: offset, inside: !clamped }, dist)
    }
}

/// Grid rings searched before falling back to all samples.
const MAX_RINGS: i64 = 8;

/// Grid cell of a point.
fn cell(e: f64, n: f64, size_m: f64) -> (i64, i64) {
    ((e / size_m).floor() as i64, (n / size_m).floor() as i64)
}

#[cfg(test)]
#[path = "compare_tests.rs"]
mod tests;
