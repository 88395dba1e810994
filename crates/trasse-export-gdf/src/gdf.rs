//! GDF-style attribute rows: one value per attribute and curvimetric interval along a
//! road element (ISO 14825 / ISO 20524 style, codes from the project's catalogue).

use crate::catalogue::{attribute, AttributeCode, Direction};
use crate::{road_element_id, travel_directions, true_heading_rad};
use trasse_core::alignment::VerticalKind;
use trasse_core::registry::ExportInput;
use trasse_core::{Alignment, ElementKind, HeightDatum, Result};

/// One attribute value valid over an interval of a road element.
#[derive(Debug, Clone, PartialEq)]
pub struct GdfRow {
    /// The road element (one per alignment, see [`road_element_id`]).
    pub road_element_id: String,
    /// The catalogue entry (code, unit, resolution, direction dependence).
    pub attribute: &'static AttributeCode,
    /// The direction of travel the value holds in: `Both` for an entry that does not
    /// depend on it, else `Positive` or `Negative` ([`travel_directions`]).
    pub direction: Direction,
    /// The value in the entry's unit, rounded to its resolution, as seen travelling in
    /// [`direction`](Self::direction).
    pub value: f64,
    /// Start of the interval, m from the road element's start.
    pub pos_from_m: f64,
    /// End of the interval, m from the road element's start.
    pub pos_to_m: f64,
    /// Start as a fraction of the road element's length.
    pub rel_from: f64,
    /// End as a fraction of the road element's length.
    pub rel_to: f64,
    /// The drive the value was recovered from.
    pub source_drive: String,
    /// 1σ (standard deviation) of the value in the same unit, propagated from recovery's
    /// σ of the element (radius, length): filled for an arc's `RA` and `CU` and a
    /// clothoid's `CE` and `CP`; empty where recovery estimates none (types, a
    /// clothoid's start curvature — its neighbour's —, headings, the profile).
    pub accuracy: Option<f64>,
}

/// Builds rows for one road element of length `length_m`, driven in `directions`.
struct Rows<'a> {
    id: String,
    length_m: f64,
    directions: Vec<Direction>,
    drive: &'a str,
    out: Vec<GdfRow>,
}

impl Rows<'_> {
    /// One row of `value` (in the station direction), or one per direction driven for a
    /// direction-dependent code; the accuracy is the same either way.
    fn push(&mut self, code: &str, value: f64, from_m: f64, to_m: f64, accuracy: Option<f64>) {
        let attribute = attribute(code).expect("code is in the compiled-in catalogue");
        let both = [Direction::Both];
        let directions =
            if attribute.direction == Direction::Both { &both[..] } else { &self.directions[..] };
        for &direction in directions {
            let value = match (direction, attribute.reverse) {
                (Direction::Negative, Some(reverse)) => reverse.apply(value),
                _ => value,
            };
            let value = (value / attribute.scale).round() * attribute.scale;
            // −0.0 after rounding prints as "-0.000"; normalise.
            let value = if value == 0.0 { 0.0 } else { value };
            self.out.push(GdfRow {
                road_element_id: self.id.clone(),
                attribute,
                direction,
                value,
                pos_from_m: from_m,
                pos_to_m: to_m,
                rel_from: from_m / self.length_m,
                rel_to: to_m / self.length_m,
                source_drive: self.drive.to_string(),
                accuracy: accuracy.filter(|a| a.is_finite()),
            });
        }
    }
}

/// Horizontal geometry: type, radius or curvature, clothoid parameter per element, and
/// the true heading at every element boundary.
fn horizontal_rows(rows: &mut Rows<'_>, a: &Alignment, crs: &trasse_core::crs::Crs) -> Result<()> {
    let stations = a.element_stations_m();
    for (e, sta) in a.elements.iter().zip(&stations) {
        let (from, to) = (sta - a.sta_start_m, sta - a.sta_start_m + e.length_m);
        let sigma_r = e.quality.as_ref().and_then(|q| q.sigma_radius_m);
        match e.kind {
            ElementKind::Line => {
                rows.push("GT", 1.0, from, to, None);
                rows.push("CU", 0.0, from, to, None);
            }
            ElementKind::Arc => {
                let k = e.curvature_start_per_m;
                rows.push("GT", 2.0, from, to, None);
                rows.push("RA", 1.0 / k, from, to, sigma_r);
                // σκ = σR / R² by linear propagation of κ = 1/R.
                rows.push("CU", k, from, to, sigma_r.map(|s| s * k * k));
            }
            ElementKind::Clothoid => {
                let (k0, k1) = (e.curvature_start_per_m, e.curvature_end_per_m);
                let a_m = e.clothoid_parameter_m().unwrap_or(f64::NAN);
                // σ of the end curvature from the end radius's, σκ = σR·κ² (κ = 1/R); the
                // start curvature is the neighbour's, not estimated here. For
                // A = √(L/|Δκ|): σA/A = ½·√((σL/L)² + (σκ/Δκ)²), linear propagation.
                let sigma_k1 = sigma_r.map(|s| s * k1 * k1);
                let sigma_l = e.quality.as_ref().and_then(|q| q.sigma_length_m);
                let sigma_a = match (sigma_k1, sigma_l) {
                    (Some(sk), Some(sl)) if e.length_m > 0.0 && k1 != k0 => {
                        Some(0.5 * a_m * ((sl / e.length_m).powi(2) + (sk / (k1 - k0)).powi(2)).sqrt())
                    }
                    _ => None,
                };
                rows.push("GT", 3.0, from, to, None);
                rows.push("CS", k0, from, to, None);
                rows.push("CE", k1, from, to, sigma_k1);
                rows.push("CP", a_m, from, to, sigma_a);
            }
        }
    }
    for tp in a.tangent_points() {
        let pos = tp.station_m - a.sta_start_m;
        rows.push("HD", true_heading_rad(crs, &tp.pose)?.to_degrees(), pos, pos, None);
    }
    Ok(())
}

/// Vertical geometry: grades (SL), curves (SS/SE) and elevations (EL) at the element
/// boundaries, clipped to the road element.
fn vertical_rows(rows: &mut Rows<'_>, a: &Alignment) {
    let Some(profile) = &a.profile else { return };
    let length_m = rows.length_m;
    let to_pos = |sta: f64| (sta - a.sta_start_m).clamp(0.0, length_m);
    let mut last_el: Option<f64> = None;
    for v in profile.elements() {
        let (from, to) = (to_pos(v.sta_start_m), to_pos(v.sta_end_m));
        if to - from <= 1e-9 {
            continue;
        }
        let (z_from, g_from) = profile.evaluate(from + a.sta_start_m);
        let (z_to, g_to) = profile.evaluate(to + a.sta_start_m);
        match v.kind {
            VerticalKind::Grade => rows.push("SL", v.grade_start * 100.0, from, to, None),
            VerticalKind::Curve => {
                rows.push("SS", g_from * 100.0, from, to, None);
                rows.push("SE", g_to * 100.0, from, to, None);
            }
        }
        if last_el.is_none_or(|p| (p - from).abs() > 1e-9) {
            rows.push("EL", z_from, from, from, None);
        }
        rows.push("EL", z_to, to, to, None);
        last_el = Some(to);
    }
}

/// The GDF-style rows of every alignment of the drive, in alignment order: per element
/// geometry type, radius/curvature, clothoid parameter; true headings at the element
/// boundaries; grades and elevations of the profile when there is one. A
/// direction-dependent value gets a row per direction the road was driven in
/// ([`travel_directions`]). Needs a CRS (headings are true azimuths through the
/// meridian convergence).
pub fn gdf_rows(input: &ExportInput<'_>) -> Result<Vec<GdfRow>> {
    let crs = input.require_crs("GDF-style")?;
    let mut out = Vec::new();
    for (i, a) in input.alignments.iter().enumerate() {
        let length_m = a.length_m();
        if length_m <= 0.0 {
            continue;
        }
        let mut rows = Rows {
            id: road_element_id(i, a),
            length_m,
            directions: travel_directions(input, i),
            drive: input.drive_id,
            out: Vec::new(),
        };
        horizontal_rows(&mut rows, a, &crs)?;
        vertical_rows(&mut rows, a);
        out.append(&mut rows.out);
    }
    Ok(out)
}

/// CSV header of `ID.gdf.csv` (outputs.md).
pub const GDF_CSV_HEADER: &str = "road_element_id,attribute_code,value,unit,pos_from_m,pos_to_m,rel_from,rel_to,direction,source_drive,accuracy";

/// The `unit` field of elevations (`EL`): metres, with the height datum they are in.
pub fn elevation_unit(datum: HeightDatum) -> &'static str {
    match datum {
        HeightDatum::Orthometric => "m (orthometric)",
        HeightDatum::OrthometricEgm96 => "m (orthometric EGM96)",
        HeightDatum::Ellipsoidal => "m (ellipsoidal)",
        HeightDatum::Unknown => "m",
    }
}

/// The rows as CSV with [`GDF_CSV_HEADER`]: values with the decimals of their resolution,
/// positions in mm, fractions to 1e-6, unknown accuracies empty; elevations' unit names
/// their `datum` ([`elevation_unit`]).
pub fn gdf_csv(rows: &[GdfRow], datum: HeightDatum) -> String {
    let mut out = String::with_capacity(rows.len() * 80 + 200);
    out.push_str(GDF_CSV_HEADER);
    out.push('\n');
    for r in rows {
        let a = r.attribute;
        let accuracy = r.accuracy.map(crate::significant4).unwrap_or_default();
        let unit = if a.code == "EL" { elevation_unit(datum).into() } else { crate::csv_field(&a.unit) };
        out.push_str(&format!(
            "{},{},{:.*},{},{:.3},{:.3},{:.6},{:.6},{},{},{}\n",
            crate::csv_field(&r.road_element_id),
            a.code,
            a.decimals(),
            r.value,
            unit,
            r.pos_from_m,
            r.pos_to_m,
            r.rel_from,
            r.rel_to,
            r.direction.as_str(),
            crate::csv_field(&r.source_drive),
            accuracy
        ));
    }
    out
}
