//! The layers and attribute tables of one drive (contract: outputs.md, "GeoPackage"),
//! built once and written by either back end.

use crate::model::{ColumnType::*, Geometry, GeometryType, Table, Value};
use crate::station::StationFinder;
use trasse_core::registry::{CurvatureSample, ExportInput};
use trasse_core::{Alignment, Error, Pose, Result};

/// Largest distance between a written chord and the true element, m (outputs.md: 1 cm).
pub const MAX_CHORD_ERROR_M: f64 = 0.01;
/// The trajectory layer keeps an epoch once it is this far from the last kept one, m.
pub const TRAJECTORY_SPACING_M: f64 = 1.0;

/// Names of every table this crate writes, in writing order.
pub const TABLE_NAMES: [&str; 9] = [
    "alignment_elements",
    "tangent_points",
    "trajectory",
    "vertical_elements",
    "curvature",
    "drives",
    "gdf_attributes",
    "adas_profile",
    "layer_styles",
];

fn line(poses: &[Pose]) -> Geometry {
    Geometry::LineString(poses.iter().map(|p| (p.easting_m, p.northing_m)).collect())
}

fn inverse_radius(k: f64) -> Value {
    if k == 0.0 {
        Value::Null
    } else {
        Value::real(1.0 / k.abs())
    }
}

fn alignment_elements(input: &ExportInput<'_>) -> Table {
    let mut t = Table::new(
        "alignment_elements",
        "Horizontal design elements (line, arc, clothoid), chords within 1 cm of the curve",
        Some(GeometryType::LineString),
        &[
            ("alignment", Text),
            ("seq", Integer),
            ("kind", Text),
            ("sta_start", Real),
            ("sta_end", Real),
            ("length", Real),
            ("radius", Real),
            ("radius_start", Real),
            ("radius_end", Real),
            ("clothoid_a", Real),
            ("rot", Text),
            ("k_start", Real),
            ("k_end", Real),
            ("sigma_radius", Real),
            ("residual_rms", Real),
            ("design_check", Text),
        ],
    );
    for a in input.alignments {
        for (i, (e, sta)) in a.elements.iter().zip(a.element_stations_m()).enumerate() {
            let q = e.quality.clone().unwrap_or_default();
            // LandXML's rot; a clothoid through κ = 0 turns both ways ("ccw-cw").
            let rot = e.rotation().map(|r| match (r, e.inflects()) {
                (trasse_core::alignment::Rotation::Cw, false) => "cw",
                (trasse_core::alignment::Rotation::Ccw, false) => "ccw",
                (trasse_core::alignment::Rotation::Cw, true) => "cw-ccw",
                (trasse_core::alignment::Rotation::Ccw, true) => "ccw-cw",
            });
            t.push(
                input.drive_id,
                Some(line(&e.densify(0.0, e.length_m, MAX_CHORD_ERROR_M))),
                vec![
                    Value::text(&a.name),
                    Value::Integer(i as i64 + 1),
                    Value::text(e.kind.as_str()),
                    Value::real(sta),
                    Value::real(sta + e.length_m),
                    Value::real(e.length_m),
                    Value::opt_real(e.radius_m()),
                    inverse_radius(e.curvature_start_per_m),
                    inverse_radius(e.curvature_end_per_m),
                    Value::opt_real(e.clothoid_parameter_m()),
                    Value::opt_text(rot),
                    Value::real(e.curvature_start_per_m),
                    Value::real(e.curvature_end_per_m),
                    Value::opt_real(q.sigma_radius_m),
                    Value::opt_real(q.residual_rms_m),
                    Value::opt_text(q.design_check),
                ],
            );
        }
    }
    t
}

fn tangent_points(input: &ExportInput<'_>) -> Table {
    let mut t = Table::new(
        "tangent_points",
        "Element boundaries (TS, SC, CS, ST, PC, PT, ...) with their station",
        Some(GeometryType::Point),
        &[
            ("alignment", Text),
            ("sta", Real),
            ("kind", Text),
            ("from_kind", Text),
            ("to_kind", Text),
            ("heading", Real),
        ],
    );
    for a in input.alignments {
        for tp in a.tangent_points() {
            t.push(
                input.drive_id,
                Some(Geometry::Point(tp.pose.easting_m, tp.pose.northing_m)),
                vec![
                    Value::text(&a.name),
                    Value::real(tp.station_m),
                    Value::text(format!("{:?}", tp.kind)),
                    Value::opt_text(tp.from_kind.map(|k| k.as_str())),
                    Value::opt_text(tp.to_kind.map(|k| k.as_str())),
                    Value::real(tp.pose.heading_rad.to_degrees()),
                ],
            );
        }
    }
    t
}

/// Linear interpolation of the observed curvature at `sta` between samples at most 20 m apart.
fn observed_at(samples: &[CurvatureSample], sta: f64) -> Option<f64> {
    let i = samples.partition_point(|s| s.station_m < sta);
    let b = samples.get(i)?;
    if b.station_m == sta {
        return Some(b.observed_per_m);
    }
    let a = samples.get(i.checked_sub(1)?)?;
    let gap = b.station_m - a.station_m;
    (gap > 0.0 && gap <= 20.0).then(|| {
        let w = (sta - a.station_m) / gap;
        a.observed_per_m + w * (b.observed_per_m - a.observed_per_m)
    })
}

fn trajectory(input: &ExportInput<'_>) -> Result<Table> {
    let mut t = Table::new(
        "trajectory",
        "Trajectory epochs (decimated to 1 m) with observed and fitted curvature",
        Some(GeometryType::Point),
        &[
            ("time", Real),
            ("speed", Real),
            ("heading", Real),
            ("sta", Real),
            ("curvature_observed", Real),
            ("curvature_fitted", Real),
            ("source", Text),
            ("sigma_pos", Real),
        ],
    );
    let Some(traj) = input.trajectory else { return Ok(t) };
    let mut finders: Vec<StationFinder<'_>> = input.alignments.iter().map(StationFinder::new).collect();
    let mut sorted: Vec<CurvatureSample> =
        input.curvature.iter().copied().filter(|c| c.station_m.is_finite()).collect();
    sorted.sort_by(|a, b| a.station_m.total_cmp(&b.station_m));
    let mut last: Option<(f64, f64)> = None;
    // The source's text, shared by the epochs (usually all) with the same source.
    let mut source: Option<(trasse_core::TrajectorySource, Value)> = None;
    let n = traj.epochs.len();
    for (i, ep) in traj.epochs.iter().enumerate() {
        if !(ep.easting_m.is_finite() && ep.northing_m.is_finite()) {
            return Err(Error::invalid(
                format!("trajectory epoch {} of drive {}", i + 1, input.drive_id),
                "non-finite easting/northing",
            ));
        }
        let far =
            last.is_none_or(|(e, n)| (ep.easting_m - e).hypot(ep.northing_m - n) >= TRAJECTORY_SPACING_M);
        if !far && i + 1 < n {
            continue;
        }
        last = Some((ep.easting_m, ep.northing_m));
        // The alignment the epoch lies closest to (usually the only one).
        let hit = finders
            .iter_mut()
            .filter_map(|f| {
                f.find(ep.easting_m, ep.northing_m).map(|(sta, off)| (f.curvature_at(sta), sta, off))
            })
            .min_by(|x, y| x.2.abs().total_cmp(&y.2.abs()));
        let (sta, fitted, observed) = match hit {
            Some((k, sta, _)) => (Value::real(sta), Value::real(k), observed_at(&sorted, sta)),
            None => (Value::Null, Value::Null, None),
        };
        t.push(
            input.drive_id,
            Some(Geometry::Point(ep.easting_m, ep.northing_m)),
            vec![
                Value::real(ep.time_s),
                Value::real(ep.speed_mps),
                Value::real(ep.heading_rad.to_degrees()),
                sta,
                Value::opt_real(observed),
                fitted,
                match &source {
                    Some((s, v)) if *s == ep.source => v.clone(),
                    _ => source.insert((ep.source, Value::text(ep.source.as_str()))).1.clone(),
                },
                Value::real(ep.sigma_e_m.hypot(ep.sigma_n_m)),
            ],
        );
    }
    Ok(t)
}

fn vertical_elements(input: &ExportInput<'_>) -> Table {
    let mut t = Table::new(
        "vertical_elements",
        "Vertical elements (grades and parabolic curves) drawn along the horizontal alignment",
        Some(GeometryType::LineString),
        &[
            ("alignment", Text),
            ("seq", Integer),
            ("kind", Text),
            ("sta_start", Real),
            ("sta_end", Real),
            ("grade_start_pct", Real),
            ("grade_end_pct", Real),
            ("elev_start", Real),
            ("elev_end", Real),
            ("curve_length", Real),
            ("k_value", Real),
            ("pvi_sta", Real),
            ("pvi_elev", Real),
        ],
    );
    for a in input.alignments {
        let Some(p) = &a.profile else { continue };
        for (i, v) in p.elements().iter().enumerate() {
            let poses = a.densify(v.sta_start_m, v.sta_end_m, MAX_CHORD_ERROR_M);
            let geometry = (poses.len() >= 2).then(|| line(&poses));
            let curve = v.kind == trasse_core::alignment::VerticalKind::Curve;
            let pvi = &p.pvis[v.pvi];
            t.push(
                input.drive_id,
                geometry,
                vec![
                    Value::text(&a.name),
                    Value::Integer(i as i64 + 1),
                    Value::text(v.kind.as_str()),
                    Value::real(v.sta_start_m),
                    Value::real(v.sta_end_m),
                    Value::real(v.grade_start * 100.0),
                    Value::real(v.grade_end * 100.0),
                    Value::real(v.elevation_start_m),
                    Value::real(v.elevation_end_m),
                    if curve { Value::real(pvi.curve_length_m) } else { Value::Null },
                    if curve { Value::opt_real(p.k_value(v.pvi)) } else { Value::Null },
                    if curve { Value::real(pvi.station_m) } else { Value::Null },
                    if curve { Value::real(pvi.elevation_m) } else { Value::Null },
                ],
            );
        }
    }
    t
}

fn curvature(input: &ExportInput<'_>) -> Table {
    let mut t = Table::new(
        "curvature",
        "Observed and fitted curvature along the alignment (1/m, positive left)",
        None,
        &[("sta", Real), ("curvature_observed", Real), ("curvature_fitted", Real), ("element_seq", Integer)],
    );
    for c in input.curvature {
        t.push(
            input.drive_id,
            None,
            vec![
                Value::real(c.station_m),
                Value::real(c.observed_per_m),
                Value::real(c.fitted_per_m),
                Value::Integer(c.element as i64 + 1),
            ],
        );
    }
    t
}

fn drives(input: &ExportInput<'_>) -> Table {
    let mut t = Table::new(
        "drives",
        "One row per drive: provenance, time span, length, software and settings",
        None,
        &[
            ("source_files", Text),
            ("start_time", Real),
            ("end_time", Real),
            ("gps_week", Integer),
            ("length", Real),
            ("alignments", Integer),
            ("elements", Integer),
            ("crs", Text),
            ("software_version", Text),
            ("settings", Text),
            ("height_datum", Text),
        ],
    );
    let meta = input.drive.cloned().unwrap_or_default();
    let epochs = input.trajectory.map(|t| t.epochs.as_slice()).unwrap_or_default();
    let start = meta.start_time_s.or_else(|| epochs.first().map(|e| e.time_s));
    let end = meta.end_time_s.or_else(|| epochs.last().map(|e| e.time_s));
    let week = meta.gps_week.or_else(|| input.trajectory.and_then(|t| t.gps_week));
    let files = serde_json::to_string(&meta.source_files).expect("plain data serialises");
    let settings = serde_json::to_string(&meta.settings).expect("plain data serialises");
    let software = meta.software_version.unwrap_or_else(|| format!("trasse {}", env!("CARGO_PKG_VERSION")));
    t.push(
        input.drive_id,
        None,
        vec![
            Value::text(files),
            Value::opt_real(start),
            Value::opt_real(end),
            week.map_or(Value::Null, |w| Value::Integer(w.into())),
            Value::real(input.alignments.iter().map(Alignment::length_m).sum()),
            Value::Integer(input.alignments.len() as i64),
            Value::Integer(input.alignments.iter().map(|a| a.elements.len() as i64).sum()),
            Value::opt_text(input.crs_name()),
            Value::text(software),
            Value::text(settings),
            // What every height of the drive's layers is above.
            Value::text(input.height_datum().describe()),
        ],
    );
    t
}

/// The GDF-style rows (`trasse_export_gdf::gdf_rows`) as a table; empty without a CRS.
fn gdf_attributes(input: &ExportInput<'_>) -> Result<Table> {
    let mut t = Table::new(
        "gdf_attributes",
        "GDF-style road-geometry attributes on curvimetric intervals (schemas/gdf-attributes.toml)",
        None,
        &[
            ("road_element_id", Text),
            ("attribute_code", Text),
            ("value", Real),
            ("unit", Text),
            ("pos_from_m", Real),
            ("pos_to_m", Real),
            ("rel_from", Real),
            ("rel_to", Real),
            ("direction", Text),
            ("source_drive", Text),
            ("accuracy", Real),
        ],
    );
    if input.crs_name().is_none() {
        return Ok(t);
    }
    for r in trasse_export_gdf::gdf_rows(input)? {
        t.push(
            input.drive_id,
            None,
            vec![
                Value::text(&r.road_element_id),
                Value::text(&r.attribute.code),
                Value::real(r.value),
                Value::text(&r.attribute.unit),
                Value::real(r.pos_from_m),
                Value::real(r.pos_to_m),
                Value::real(r.rel_from),
                Value::real(r.rel_to),
                Value::text(r.attribute.direction.as_str()),
                Value::text(&r.source_drive),
                Value::opt_real(r.accuracy),
            ],
        );
    }
    Ok(t)
}

/// The ADAS-style shape points (5 m) as a table; empty without a CRS.
fn adas_profile(input: &ExportInput<'_>) -> Result<Table> {
    let mut t = Table::new(
        "adas_profile",
        "ADAS-style shape points every 5 m: WGS84 position, curvature, true heading, slope, elevation",
        None,
        &[
            ("road_element_id", Text),
            ("offset_m", Real),
            ("lat", Real),
            ("lon", Real),
            ("curvature_1e-6_per_m", Integer),
            ("heading_1e-3_deg", Integer),
            ("slope_1e-3_deg", Integer),
            ("elevation_cm", Integer),
        ],
    );
    if input.crs_name().is_none() {
        return Ok(t);
    }
    let int = |v: Option<i64>| v.map_or(Value::Null, Value::Integer);
    for r in trasse_export_gdf::adas_rows(input, trasse_export_gdf::DEFAULT_SPACING_M)? {
        t.push(
            input.drive_id,
            None,
            vec![
                Value::text(&r.road_element_id),
                Value::real(r.offset_m),
                Value::real(r.lat_deg),
                Value::real(r.lon_deg),
                Value::Integer(r.curvature_1e6_per_m),
                Value::Integer(r.heading_1e3_deg),
                int(r.slope_1e3_deg),
                int(r.elevation_cm),
            ],
        );
    }
    Ok(t)
}

/// Every table of one drive, in [`TABLE_NAMES`] order (without `layer_styles`).
pub fn build_tables(input: &ExportInput<'_>) -> Result<Vec<Table>> {
    Ok(vec![
        alignment_elements(input),
        tangent_points(input),
        trajectory(input)?,
        vertical_elements(input),
        curvature(input),
        drives(input),
        gdf_attributes(input)?,
        adas_profile(input)?,
    ])
}
