//! ADAS-style shape-point profile: one row per shape point at a fixed spacing along the
//! road element, as navigation map databases (HERE ADAS, NDS.Live, ADASIS v2) carry it,
//! sampled from the fitted elements.

use crate::catalogue::Direction;
use crate::{road_element_id, travel_directions, true_heading_at};
use trasse_core::registry::ExportInput;
use trasse_core::{HeightDatum, Result};

/// Default spacing of the shape points, m.
pub const DEFAULT_SPACING_M: f64 = 5.0;

/// One shape point.
#[derive(Debug, Clone, PartialEq)]
pub struct AdasRow {
    /// The road element (one per alignment).
    pub road_element_id: String,
    /// Distance from the road element's start, m (in either direction of travel).
    pub offset_m: f64,
    /// WGS84 latitude, degrees.
    pub lat_deg: f64,
    /// WGS84 longitude, degrees.
    pub lon_deg: f64,
    /// Curvature in 1e-6 /m, positive for a left turn in the direction of travel
    /// (κ = 1/500 m → 2000).
    pub curvature_1e6_per_m: i64,
    /// TRUE heading of the direction of travel (clockwise from geodetic north) in 1e-3
    /// degrees, `[0, 360000)`.
    pub heading_1e3_deg: i64,
    /// Slope angle in 1e-3 degrees, positive uphill in the direction of travel (`None`
    /// without a profile).
    pub slope_1e3_deg: Option<i64>,
    /// Profile elevation in cm (`None` without a profile).
    pub elevation_cm: Option<i64>,
    /// The direction of travel the point's values hold in: `Positive` (along the
    /// stations) or `Negative` ([`travel_directions`]).
    pub direction: Direction,
}

/// Shape points of every alignment every `spacing_m` from its start, plus its end: a
/// set per direction the road was driven in ([`travel_directions`]), each with
/// curvature, heading and slope as seen travelling that way, offsets from the start.
///
/// Headings are *true* azimuths: the rows carry WGS84 latitude/longitude, and a map
/// database's heading refers to geodetic north at the point, so the grid azimuth of the
/// model is corrected by the meridian convergence γ (true = grid + γ, see
/// [`trasse_core::crs::GridFactors`]); in a UTM zone |γ| reaches about 3°.
pub fn adas_rows(input: &ExportInput<'_>, spacing_m: f64) -> Result<Vec<AdasRow>> {
    if !(spacing_m > 0.0 && spacing_m.is_finite()) {
        return Err(trasse_core::Error::invalid(
            "ADAS shape-point spacing",
            format!("must be a positive number of metres, got {spacing_m}"),
        ));
    }
    let crs = input.require_crs("ADAS-style")?;
    let mut out = Vec::new();
    for (i, a) in input.alignments.iter().enumerate() {
        if a.elements.is_empty() {
            continue;
        }
        let id = road_element_id(i, a);
        let positive = out.len();
        for s in a.sample(spacing_m) {
            let (lat_deg, lon_deg) = crs.to_geographic(s.pose.easting_m, s.pose.northing_m)?;
            let heading_deg = true_heading_at(&crs, lat_deg, lon_deg, s.pose.heading_rad)?.to_degrees();
            let (slope_1e3_deg, elevation_cm) = match &a.profile {
                Some(p) => {
                    let (z, g) = p.evaluate(s.station_m);
                    (Some((g.atan().to_degrees() * 1e3).round() as i64), Some((z * 100.0).round() as i64))
                }
                None => (None, None),
            };
            out.push(AdasRow {
                road_element_id: id.clone(),
                offset_m: s.station_m - a.sta_start_m,
                lat_deg,
                lon_deg,
                curvature_1e6_per_m: (s.curvature_per_m * 1e6).round() as i64,
                heading_1e3_deg: ((heading_deg * 1e3).round() as i64).rem_euclid(360_000),
                slope_1e3_deg,
                elevation_cm,
                direction: Direction::Positive,
            });
        }
        let directions = travel_directions(input, i);
        if directions.contains(&Direction::Negative) {
            // Against the stations the same points turn the other way, face the other
            // way and climb where the positive direction descends.
            let reversed: Vec<AdasRow> = out[positive..]
                .iter()
                .map(|r| AdasRow {
                    curvature_1e6_per_m: -r.curvature_1e6_per_m,
                    heading_1e3_deg: (r.heading_1e3_deg + 180_000).rem_euclid(360_000),
                    slope_1e3_deg: r.slope_1e3_deg.map(|s| -s),
                    direction: Direction::Negative,
                    ..r.clone()
                })
                .collect();
            if !directions.contains(&Direction::Positive) {
                out.truncate(positive);
            }
            out.extend(reversed);
        }
    }
    Ok(out)
}

/// CSV header of `ID.adas.csv` for heights of an unknown datum: the column names carry
/// the units and signs (curvature positive for a left turn, heading true clockwise from
/// north, slope positive uphill, all in the row's direction of travel: `positive` along
/// increasing offset, `negative` against it); [`adas_csv_header`] names the height
/// datum too.
pub const ADAS_CSV_HEADER: &str = "road_element_id,offset_m,lat,lon,curvature_1e-6_per_m_left_positive,\
true_heading_1e-3_deg,slope_1e-3_deg_uphill_positive,elevation_cm,direction";

/// [`ADAS_CSV_HEADER`] with the elevation column named after its datum
/// (`elevation_orthometric_cm`, `elevation_orthometric_egm96_cm`, `elevation_ellipsoidal_cm`).
pub fn adas_csv_header(datum: HeightDatum) -> String {
    match datum {
        HeightDatum::Unknown => ADAS_CSV_HEADER.to_string(),
        d => ADAS_CSV_HEADER.replace(",elevation_cm,", &format!(",elevation_{}_cm,", d.as_str())),
    }
}

/// The rows as CSV with [`adas_csv_header`]: offsets in mm, lat/lon to 1e-8° (≈ 1 mm),
/// unknown slope/elevation empty.
pub fn adas_csv(rows: &[AdasRow], datum: HeightDatum) -> String {
    use std::fmt::Write as _;
    let mut out = String::with_capacity(rows.len() * 70 + 100);
    out.push_str(&adas_csv_header(datum));
    out.push('\n');
    // Formatted straight into the one buffer (no String per row or field).
    let opt = |out: &mut String, v: Option<i64>| {
        if let Some(v) = v {
            let _ = write!(out, "{v}");
        }
    };
    for r in rows {
        let _ = write!(
            out,
            "{},{:.3},{:.8},{:.8},{},{},",
            crate::csv_field(&r.road_element_id),
            r.offset_m,
            r.lat_deg,
            r.lon_deg,
            r.curvature_1e6_per_m,
            r.heading_1e3_deg,
        );
        opt(&mut out, r.slope_1e3_deg);
        out.push(',');
        opt(&mut out, r.elevation_cm);
        out.push(',');
        out.push_str(r.direction.as_str());
        out.push('\n');
    }
    out
}
