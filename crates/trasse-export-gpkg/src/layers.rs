//! The layers and attribute tables of one drive (contract: outputs.md, "GeoPackage"),
//! built once and written by either back end.

use crate::model::{ColumnType::*, Geometry, GeometryType, Table, Value};
use crate::station::StationFinder;
use trasse_core::alignment::station_label;
use trasse_core::calendar::gps_to_utc_iso;
use trasse_core::registry::{CurvatureSample, ExportInput};
use trasse_core::{Alignment, Error, Pose, Result};

/// Largest distance between a written chord and the true element, m (outputs.md: 1 cm).
pub const MAX_CHORD_ERROR_M: f64 = 0.01;
/// The trajectory layer keeps an epoch once it is this far from the last kept one, m.
pub const TRAJECTORY_SPACING_M: f64 = 1.0;
/// Spacing of the `stations` points, m (a station every 100 m, as on a road's markers).
pub const STATION_SPACING_M: f64 = 100.0;

/// Names of every table this crate writes, in writing order.
pub const TABLE_NAMES: [&str; 12] = [
    "alignment_elements",
    "tangent_points",
    "stations",
    "trajectory",
    "vertical_elements",
    "curvature",
    "drives",
    "passes",
    "connectors",
    "gdf_attributes",
    "adas_profile",
    "layer_styles",
];

fn line(poses: &[Pose]) -> Geometry {
    Geometry::LineString(poses.iter().map(|p| (p.easting_m, p.northing_m)).collect())
}

/// Grid azimuth in degrees `[0, 360)`, clockwise from grid north.
fn azimuth_deg(heading_rad: f64) -> Value {
    Value::real(heading_rad.to_degrees().rem_euclid(360.0))
}

/// The UTC date-time of a GPS time of week, when the GPS week is known.
fn utc(week: Option<u16>, time_s: f64) -> Value {
    Value::opt_text(week.and_then(|w| gps_to_utc_iso(w, time_s)))
}

/// What every station column says of its unit.
const STA_DOC: &str = "m along the alignment from its start of stationing";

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
            ("alignment", Text, "alignment", "Name of the alignment (one per drive as a rule)"),
            ("seq", Integer, "element no.", "Element number along the alignment, from 1"),
            (
                "kind",
                Text,
                "kind",
                "Element kind: line (tangent), arc (circular curve) or clothoid (transition)",
            ),
            ("sta_start", Real, "station start, m", STA_DOC),
            ("sta_end", Real, "station end, m", STA_DOC),
            ("sta_start_label", Text, "station start (km+m)", "Start station in road notation km+mmm.cc"),
            ("sta_end_label", Text, "station end (km+m)", "End station in road notation km+mmm.cc"),
            (
                "length",
                Real,
                "length, m",
                "Element length along the curve in grid metres (the CRS's plane, not the ground)",
            ),
            ("radius", Real, "radius, m", "Radius of an arc, m; empty for lines and clothoids"),
            (
                "radius_start",
                Real,
                "radius at start, m",
                "Radius at the element start, m; empty where straight (infinite)",
            ),
            (
                "radius_end",
                Real,
                "radius at end, m",
                "Radius at the element end, m; empty where straight (infinite)",
            ),
            (
                "clothoid_a",
                Real,
                "clothoid parameter A, m",
                "Clothoid parameter A = sqrt(R·L) of a transition, m",
            ),
            ("rot", Text, "rotation", "Turn direction: ccw = left turn, cw = right turn (LandXML rot)"),
            (
                "k_start",
                Real,
                "curvature at start, 1/m",
                "Curvature at the start, 1/m, positive for a left turn",
            ),
            ("k_end", Real, "curvature at end, 1/m", "Curvature at the end, 1/m, positive for a left turn"),
            ("start_easting", Real, "start easting, m", "Easting of the element start in the layer's CRS, m"),
            (
                "start_northing",
                Real,
                "start northing, m",
                "Northing of the element start in the layer's CRS, m",
            ),
            ("end_easting", Real, "end easting, m", "Easting of the element end in the layer's CRS, m"),
            ("end_northing", Real, "end northing, m", "Northing of the element end in the layer's CRS, m"),
            (
                "azimuth_start",
                Real,
                "azimuth at start, ° (grid)",
                "Tangent direction at the start, degrees clockwise from grid north [0, 360)",
            ),
            (
                "azimuth_end",
                Real,
                "azimuth at end, ° (grid)",
                "Tangent direction at the end, degrees clockwise from grid north [0, 360)",
            ),
            (
                "sigma_radius",
                Real,
                "σ radius, m",
                "1σ of the radius of an arc, or of the end radius (the arc side) of a clothoid, m",
            ),
            ("sigma_length", Real, "σ length, m", "1σ of the element length, m"),
            (
                "sigma_position",
                Real,
                "σ start position, m",
                "1σ of the element's start position (horizontal), m",
            ),
            (
                "residual_rms",
                Real,
                "residual RMS, m",
                "RMS of the lateral residuals of the trajectory points fitted to the element, m",
            ),
            ("points", Integer, "points fitted", "Number of trajectory points the element was fitted to"),
            ("design_check", Text, "design check", "Design-guideline check: ok, or what failed"),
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
            let end = e.pose_at(e.length_m);
            t.push(
                input.drive_id,
                Some(line(&e.densify(0.0, e.length_m, MAX_CHORD_ERROR_M))),
                vec![
                    Value::text(&a.name),
                    Value::Integer(i as i64 + 1),
                    Value::text(e.kind.as_str()),
                    Value::real(sta),
                    Value::real(sta + e.length_m),
                    Value::text(station_label(sta)),
                    Value::text(station_label(sta + e.length_m)),
                    Value::real(e.length_m),
                    Value::opt_real(e.radius_m()),
                    inverse_radius(e.curvature_start_per_m),
                    inverse_radius(e.curvature_end_per_m),
                    Value::opt_real(e.clothoid_parameter_m()),
                    Value::opt_text(rot),
                    Value::real(e.curvature_start_per_m),
                    Value::real(e.curvature_end_per_m),
                    Value::real(e.start.easting_m),
                    Value::real(e.start.northing_m),
                    Value::real(end.easting_m),
                    Value::real(end.northing_m),
                    azimuth_deg(e.start.heading_rad),
                    azimuth_deg(end.heading_rad),
                    Value::opt_real(q.sigma_radius_m),
                    Value::opt_real(q.sigma_length_m),
                    Value::opt_real(q.sigma_position_m),
                    Value::opt_real(q.residual_rms_m),
                    q.points.map_or(Value::Null, |p| Value::Integer(p as i64)),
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
            ("alignment", Text, "alignment", "Name of the alignment"),
            ("sta", Real, "station, m", STA_DOC),
            ("sta_label", Text, "station (km+m)", "Station in road notation km+mmm.cc"),
            ("kind", Text, "point kind", "POB/POE begin/end of alignment; TS, SC, CS, ST (tangent–spiral–curve), PC, PT (arc without transition), SS (spiral–spiral)…"),
            ("from_kind", Text, "element before", "Kind of the element ending here"),
            ("to_kind", Text, "element after", "Kind of the element starting here"),
            ("heading", Real, "azimuth, ° (grid)", "Tangent direction, degrees clockwise from grid north"),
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
                    Value::text(station_label(tp.station_m)),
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

fn stations(input: &ExportInput<'_>) -> Table {
    let mut t = Table::new(
        "stations",
        "Station points every 100 m along the alignment with azimuth and curvature",
        Some(GeometryType::Point),
        &[
            ("alignment", Text, "alignment", "Name of the alignment"),
            ("sta", Real, "station, m", STA_DOC),
            ("sta_label", Text, "station (km+m)", "Station in road notation km+mmm.cc"),
            (
                "azimuth",
                Real,
                "azimuth, ° (grid)",
                "Tangent direction, degrees clockwise from grid north [0, 360)",
            ),
            (
                "curvature",
                Real,
                "curvature, 1/m",
                "Curvature of the alignment, 1/m, positive for a left turn",
            ),
            ("radius", Real, "radius, m", "1/|curvature|, m; empty on a straight"),
            (
                "element_seq",
                Integer,
                "element no.",
                "Number of the element the station lies on (alignment_elements.seq)",
            ),
            ("kind", Text, "element kind", "Kind of that element"),
        ],
    );
    for a in input.alignments {
        let (s0, s1) = (a.sta_start_m, a.sta_end_m());
        if !(s0.is_finite() && s1.is_finite()) {
            continue;
        }
        let first = (s0 / STATION_SPACING_M - 1e-9).ceil() as i64;
        let last = (s1 / STATION_SPACING_M + 1e-9).floor() as i64;
        for k in first..=last {
            let sta = k as f64 * STATION_SPACING_M;
            let (element, _) = a.locate(sta);
            let Some(e) = a.elements.get(element) else { continue };
            let p = a.pose_at(sta);
            let kappa = a.curvature_at(sta);
            t.push(
                input.drive_id,
                Some(Geometry::Point(p.easting_m, p.northing_m)),
                vec![
                    Value::text(&a.name),
                    Value::real(sta),
                    Value::text(station_label(sta)),
                    azimuth_deg(p.heading_rad),
                    Value::real(kappa),
                    inverse_radius(kappa),
                    Value::Integer(element as i64 + 1),
                    Value::text(e.kind.as_str()),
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
            (
                "time",
                Real,
                "GPS time, s of week",
                "GPS time of the epoch, seconds of the GPS week (drives.gps_week)",
            ),
            (
                "time_utc",
                Text,
                "time (UTC)",
                "The same instant as an ISO 8601 UTC date-time (GPS − UTC leap seconds applied)",
            ),
            ("speed", Real, "speed, m/s", "Speed over ground, m/s"),
            ("heading", Real, "heading, ° (grid)", "Direction of travel, degrees clockwise from grid north"),
            ("height", Real, "height, m", "Height of the epoch (also the point's Z), m"),
            ("sta", Real, "station, m", "Station of the epoch's foot point on the alignment, m"),
            (
                "curvature_observed",
                Real,
                "observed curvature, 1/m",
                "Curvature observed from the trajectory at that station, 1/m, positive left",
            ),
            (
                "curvature_fitted",
                Real,
                "fitted curvature, 1/m",
                "Curvature of the recovered elements at that station, 1/m, positive left",
            ),
            ("source", Text, "position source", "What the position comes from (fused, gnss, reference…)"),
            ("sigma_pos", Real, "σ position, m", "1σ of the horizontal position, sqrt(σE² + σN²), m"),
        ],
    );
    let Some(traj) = input.trajectory else { return Ok(t) };
    let week = input.drive.and_then(|d| d.gps_week).or(traj.gps_week);
    let (mut with_height, mut without) = (false, false);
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
        let geometry = if ep.height_m.is_finite() {
            with_height = true;
            Geometry::PointZ(ep.easting_m, ep.northing_m, ep.height_m)
        } else {
            without = true;
            Geometry::Point(ep.easting_m, ep.northing_m)
        };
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
            Some(geometry),
            vec![
                Value::real(ep.time_s),
                utc(week, ep.time_s),
                Value::real(ep.speed_mps),
                Value::real(ep.heading_rad.to_degrees()),
                Value::real(ep.height_m),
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
    t.z = match (with_height, without) {
        (true, false) => 1,
        (true, true) => 2,
        _ => 0,
    };
    Ok(t)
}

fn vertical_elements(input: &ExportInput<'_>) -> Table {
    let mut t = Table::new(
        "vertical_elements",
        "Vertical elements (grades and parabolic curves) by station; a table, since their plan trace is the horizontal alignment's",
        None,
        &[
            ("alignment", Text, "alignment", "Name of the alignment"),
            ("seq", Integer, "vertical element no.", "Vertical element number along the alignment, from 1"),
            ("kind", Text, "kind", "grade (constant grade) or curve (parabolic vertical curve)"),
            ("sta_start", Real, "station start, m", STA_DOC),
            ("sta_end", Real, "station end, m", STA_DOC),
            ("sta_start_label", Text, "station start (km+m)", "Start station in road notation km+mmm.cc"),
            ("sta_end_label", Text, "station end (km+m)", "End station in road notation km+mmm.cc"),
            ("grade_start_pct", Real, "grade at start, %", "Grade at the start, percent, positive uphill in the direction of stationing"),
            ("grade_end_pct", Real, "grade at end, %", "Grade at the end, percent, positive uphill"),
            ("elev_start", Real, "height at start, m", "Profile height at the start, m"),
            ("elev_end", Real, "height at end, m", "Profile height at the end, m"),
            ("curve_length", Real, "curve length, m", "Length of a vertical curve (horizontal projection), m"),
            ("k_value", Real, "K, m/%", "K value of a vertical curve: curve length per percent of grade change, m/%"),
            ("pvi_sta", Real, "PVI station, m", "Station of the curve's point of vertical intersection, m"),
            ("pvi_elev", Real, "PVI height, m", "Height of the curve's point of vertical intersection, m"),
        ],
    );
    for a in input.alignments {
        let Some(p) = &a.profile else { continue };
        for (i, v) in p.elements().iter().enumerate() {
            let curve = v.kind == trasse_core::alignment::VerticalKind::Curve;
            let pvi = &p.pvis[v.pvi];
            t.push(
                input.drive_id,
                None,
                vec![
                    Value::text(&a.name),
                    Value::Integer(i as i64 + 1),
                    Value::text(v.kind.as_str()),
                    Value::real(v.sta_start_m),
                    Value::real(v.sta_end_m),
                    Value::text(station_label(v.sta_start_m)),
                    Value::text(station_label(v.sta_end_m)),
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
        &[
            ("sta", Real, "station, m", STA_DOC),
            (
                "curvature_observed",
                Real,
                "observed curvature, 1/m",
                "Curvature observed from the trajectory, 1/m, positive for a left turn",
            ),
            (
                "curvature_fitted",
                Real,
                "fitted curvature, 1/m",
                "Curvature of the recovered elements, 1/m, positive for a left turn",
            ),
            (
                "element_seq",
                Integer,
                "element no.",
                "Number of the element the sample lies on (alignment_elements.seq)",
            ),
        ],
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
            ("source_files", Text, "source files", "The drive's input files as JSON (path, size, SHA-256)"),
            ("start_time", Real, "start, GPS s of week", "First epoch, GPS seconds of the week gps_week"),
            ("start_utc", Text, "start (UTC)", "First epoch as an ISO 8601 UTC date-time"),
            ("end_time", Real, "end, GPS s of week", "Last epoch, GPS seconds of the week gps_week"),
            ("end_utc", Text, "end (UTC)", "Last epoch as an ISO 8601 UTC date-time"),
            (
                "gps_week",
                Integer,
                "GPS week",
                "GPS week number (weeks since 1980-01-06, not wrapped at 1024)",
            ),
            ("length", Real, "length, m", "Total length of the drive's alignments, grid metres"),
            ("alignments", Integer, "alignments", "Number of alignments"),
            ("elements", Integer, "elements", "Number of horizontal elements"),
            ("crs", Text, "CRS", "Coordinate reference system of the layers, e.g. EPSG:25832"),
            ("software_version", Text, "software", "Software and version that wrote the rows"),
            ("settings", Text, "settings", "Processing settings as JSON"),
            (
                "height_datum",
                Text,
                "height datum",
                "Datum of every height in the file: orthometric above the receiver's geoid, orthometric above the EGM96 geoid, or WGS 84 ellipsoidal",
            ),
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
            start.map_or(Value::Null, |s| utc(week, s)),
            Value::opt_real(end),
            end.map_or(Value::Null, |s| utc(week, s)),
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

/// The drive's passes over its roads ([`trasse_core::passes`]); one row, the drive as
/// one pass over its one road, when recovery did not split it.
fn passes(input: &ExportInput<'_>) -> Table {
    let mut t = Table::new(
        "passes",
        "One row per pass over a road: which road (alignment), direction, lane offset, stations and times",
        None,
        &[
            ("pass", Integer, "pass", "Number of the pass in the drive, from 1 in time order"),
            ("alignment", Text, "alignment", "Name of the road's alignment the pass belongs to"),
            ("direction", Text, "direction", "forward: in the alignment's station direction; reverse: against it"),
            ("lane_offset", Real, "lane offset, m", "Lateral offset of the pass from the alignment (the centre of the driven lanes), m, positive left of the station direction"),
            ("lane_offset_sigma", Real, "σ lane offset, m", "1σ of the lane offset under the residuals' correlation, m (empty for a road driven once)"),
            ("sta_start", Real, "from station, m", "Lowest station of the road the pass covers, m"),
            ("sta_end", Real, "to station, m", "Highest station of the road the pass covers, m"),
            ("start_time", Real, "start, GPS s of week", "Time of the pass's first epoch, GPS seconds of the week"),
            ("end_time", Real, "end, GPS s of week", "Time of the pass's last epoch, GPS seconds of the week"),
            ("epoch_start", Integer, "first epoch", "Index of the pass's first trajectory epoch, from 1"),
            ("epoch_end", Integer, "last epoch", "Index of the pass's last trajectory epoch, from 1"),
        ],
    );
    let one;
    let layout = match input.layout {
        Some(l) => l,
        None => {
            one = single_pass(input);
            &one
        }
    };
    for (i, p) in layout.passes.iter().enumerate() {
        let Some(a) = input.alignments.get(p.road) else { continue };
        t.push(
            input.drive_id,
            None,
            vec![
                Value::Integer(i as i64 + 1),
                Value::text(&a.name),
                Value::text(if p.forward { "forward" } else { "reverse" }),
                Value::real(p.lane_offset_m),
                Value::opt_real(p.lane_offset_sigma_m.is_finite().then_some(p.lane_offset_sigma_m)),
                Value::opt_real(p.station_m.0.is_finite().then_some(p.station_m.0)),
                Value::opt_real(p.station_m.1.is_finite().then_some(p.station_m.1)),
                Value::opt_real(p.time_s.0.is_finite().then_some(p.time_s.0)),
                Value::opt_real(p.time_s.1.is_finite().then_some(p.time_s.1)),
                Value::Integer(p.epochs.0 as i64 + 1),
                Value::Integer(p.epochs.1 as i64),
            ],
        );
    }
    t
}

/// The layout of a drive that was not split: one pass over each alignment in turn (a
/// caller without recovery's layout, e.g. a design written as a drive).
fn single_pass(input: &ExportInput<'_>) -> trasse_core::passes::DriveLayout {
    let n = input.trajectory.map_or(0, |t| t.epochs.len());
    let time = |i: usize| input.trajectory.and_then(|t| t.epochs.get(i)).map_or(f64::NAN, |e| e.time_s);
    let passes = match input.alignments {
        [a] => vec![trasse_core::passes::Pass {
            road: 0,
            epochs: (0, n),
            forward: true,
            lane_offset_m: 0.0,
            lane_offset_sigma_m: f64::NAN,
            station_m: (a.sta_start_m, a.sta_end_m()),
            time_s: (time(0), time(n.saturating_sub(1))),
        }],
        _ => vec![],
    };
    trasse_core::passes::DriveLayout { passes, connectors: vec![] }
}

/// The manoeuvres between passes (U-turns, junction turns, roundabouts, stops, gaps),
/// reported instead of fitted.
fn connectors(input: &ExportInput<'_>) -> Table {
    let mut t = Table::new(
        "connectors",
        "Manoeuvres between passes (u_turn, junction_turn, roundabout, stop, gap, off_road), not fitted as design elements",
        Some(GeometryType::Point),
        &[
            ("kind", Text, "kind", "u_turn, junction_turn, roundabout, stop, gap (no positions, and the drive did not go on along its road) or off_road"),
            ("turn", Real, "turn, °", "Heading change from the pass before to the pass after, degrees, positive left"),
            ("length", Real, "length, m", "Length driven through the manoeuvre, m (across a gap: the straight jump)"),
            ("start_time", Real, "start, GPS s of week", "Time of the manoeuvre's first epoch, GPS seconds of the week"),
            ("end_time", Real, "end, GPS s of week", "Time of the manoeuvre's last epoch, GPS seconds of the week"),
            ("pass_before", Integer, "pass before", "Number of the pass before (passes.pass), empty at the drive's start"),
            ("pass_after", Integer, "pass after", "Number of the pass after (passes.pass), empty at the drive's end"),
        ],
    );
    for c in input.layout.map(|l| l.connectors.as_slice()).unwrap_or_default() {
        let pass = |p: Option<usize>| p.map_or(Value::Null, |p| Value::Integer(p as i64 + 1));
        t.push(
            input.drive_id,
            Some(Geometry::Point(c.easting_m, c.northing_m)),
            vec![
                Value::text(c.kind.as_str()),
                Value::real(c.turn_deg),
                Value::real(c.length_m),
                Value::opt_real(c.time_s.0.is_finite().then_some(c.time_s.0)),
                Value::opt_real(c.time_s.1.is_finite().then_some(c.time_s.1)),
                pass(c.between.0),
                pass(c.between.1),
            ],
        );
    }
    t
}

/// The GDF-style rows (`trasse_export_gdf::gdf_rows`) as a table; empty without a CRS.
fn gdf_attributes(input: &ExportInput<'_>) -> Result<Table> {
    let mut t = Table::new(
        "gdf_attributes",
        "GDF-style road-geometry attributes on curvimetric intervals (schemas/gdf-attributes.toml)",
        None,
        &[
            ("road_element_id", Text, "road element", "Road element the attribute belongs to (one per alignment)"),
            ("attribute_code", Text, "attribute code", "GDF-style code: GT geometry type, RA radius, CU/CS/CE curvature, CP clothoid parameter, HD heading, SL/SS/SE slope…"),
            ("value", Real, "value (see unit)", "The attribute's value in the unit of the unit column"),
            ("unit", Text, "unit", "Unit of value (m, 1/m, deg, %; empty for codes)"),
            ("pos_from_m", Real, "from, m", "Start of the interval, m from the road element's start"),
            ("pos_to_m", Real, "to, m", "End of the interval, m from the road element's start"),
            ("rel_from", Real, "from (fraction)", "Start of the interval as a fraction of the road element's length"),
            ("rel_to", Real, "to (fraction)", "End of the interval as a fraction of the road element's length"),
            ("direction", Text, "direction", "Direction the value applies to (both, positive, negative)"),
            ("source_drive", Text, "source drive", "Drive the value was recovered from"),
            ("accuracy", Real, "accuracy (1σ, unit of value)", "1σ of the value in its unit, where the recovery estimated one (radii); else empty"),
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
                Value::text(r.direction.as_str()),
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
        Some(GeometryType::Point),
        &[
            (
                "road_element_id",
                Text,
                "road element",
                "Road element the point belongs to (one per alignment)",
            ),
            ("offset_m", Real, "offset, m", "Distance from the road element's start, m"),
            ("lat", Real, "latitude, °", "WGS84 latitude, degrees"),
            ("lon", Real, "longitude, °", "WGS84 longitude, degrees"),
            (
                "curvature_1e-6_per_m",
                Integer,
                "curvature, 1e-6/m",
                "Curvature in millionths per metre, positive for a left turn in the direction of travel (R 500 m left = 2000)",
            ),
            (
                "heading_1e-3_deg",
                Integer,
                "heading, 0.001° (true)",
                "TRUE heading of the direction of travel, clockwise from geodetic north, thousandths of a degree [0, 360000)",
            ),
            (
                "slope_1e-3_deg",
                Integer,
                "slope, 0.001°",
                "Slope angle, thousandths of a degree, positive uphill in the direction of travel",
            ),
            ("elevation_cm", Integer, "height, cm", "Profile height, cm"),
            (
                "direction",
                Text,
                "direction",
                "Direction of travel curvature, heading and slope hold in: positive (along the stations) or negative",
            ),
        ],
    );
    t.wgs84 = true;
    if input.crs_name().is_none() {
        return Ok(t);
    }
    let int = |v: Option<i64>| v.map_or(Value::Null, Value::Integer);
    for r in trasse_export_gdf::adas_rows(input, trasse_export_gdf::DEFAULT_SPACING_M)? {
        t.push(
            input.drive_id,
            Some(Geometry::Point(r.lon_deg, r.lat_deg)),
            vec![
                Value::text(&r.road_element_id),
                Value::real(r.offset_m),
                Value::real(r.lat_deg),
                Value::real(r.lon_deg),
                Value::Integer(r.curvature_1e6_per_m),
                Value::Integer(r.heading_1e3_deg),
                int(r.slope_1e3_deg),
                int(r.elevation_cm),
                Value::text(r.direction.as_str()),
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
        stations(input),
        trajectory(input)?,
        vertical_elements(input),
        curvature(input),
        drives(input),
        passes(input),
        connectors(input),
        gdf_attributes(input)?,
        adas_profile(input)?,
    ])
}
