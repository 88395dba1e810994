//! The report's four plots built from the export input: the map, the curvature
//! diagram, the heading profile and the height profile (each a [`chart::Chart`]).

use crate::chart::{self, Chart, Colour, Label, Line, Markers, Stroke};
use crate::place::Placed;
use trasse_core::alignment::{station_label, Element};
use trasse_core::angle::wrap_pi;
use trasse_core::registry::CurvatureSample;
use trasse_core::{Alignment, ElementKind, Result, Trajectory};

/// Plot width, px (the page is 1200 px wide at most).
pub const WIDTH_PX: u32 = 1100;
/// Height of the profile plots, px.
pub const PROFILE_HEIGHT_PX: u32 = 330;
/// Smallest and largest height of the map, px (it follows the drive's extent between).
pub const MAP_HEIGHT_PX: (u32, u32) = (360, 900);

/// The colour of an element kind on the map, in the curvature diagram and the table:
/// line grey, arc red, clothoid blue — the colours of the GeoPackage's QGIS styles
/// (`trasse_export_gpkg::KIND_RGB`), so that the report and QGIS read alike.
pub fn kind_colour(kind: ElementKind) -> Colour {
    match kind {
        ElementKind::Line => Colour(60, 60, 60),
        ElementKind::Arc => Colour(215, 25, 28),
        ElementKind::Clothoid => Colour(43, 131, 186),
    }
}

/// The short tag of element `i` (0-based) on the plots: `#3 R 600`, `#2 A 245`, `#1`.
pub fn element_tag(i: usize, e: &Element) -> String {
    match e.kind {
        ElementKind::Arc => format!("#{} R {:.0}", i + 1, e.radius_m().unwrap_or(f64::NAN)),
        ElementKind::Clothoid => format!("#{} A {:.0}", i + 1, e.clothoid_parameter_m().unwrap_or(f64::NAN)),
        ElementKind::Line => format!("#{}", i + 1),
    }
}

/// Station tick spacing for an alignment of `length_m`: 100 m, or coarser (500 m,
/// 1 km, 5 km) so that a map carries at most about 40 ticks.
pub fn tick_spacing_m(length_m: f64) -> f64 {
    [100.0, 500.0, 1000.0, 5000.0].into_iter().find(|s| length_m / s <= 40.0).unwrap_or(10_000.0)
}

/// The same colour as CSS `#rrggbb`.
pub fn kind_css(kind: ElementKind) -> String {
    let Colour(r, g, b) = kind_colour(kind);
    format!("#{r:02x}{g:02x}{b:02x}")
}

const OBSERVED: Colour = Colour(130, 130, 130);
/// The trajectory on the map: a light band under the elements.
const TRACK: Colour = Colour(200, 200, 200);
const FITTED: Colour = Colour(20, 20, 20);
const BOUNDARY: Colour = Colour(255, 140, 0);
/// Connectors between passes (U-turns, junction turns, …) on the map.
const CONNECTOR: Colour = Colour(190, 0, 160);

/// A map height that fits the north–south extent at the scale the east–west extent
/// needs, within [`MAP_HEIGHT_PX`].
fn map_height_px(lines: &[Line]) -> u32 {
    let mut ext = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for &(x, y) in lines.iter().flat_map(|l| &l.points).filter(|(x, y)| x.is_finite() && y.is_finite()) {
        ext = [ext[0].min(x), ext[1].max(x), ext[2].min(y), ext[3].max(y)];
    }
    let (w, h) = (ext[1] - ext[0], ext[3] - ext[2]);
    if !(w > 0.0 && h > 0.0) {
        return MAP_HEIGHT_PX.0;
    }
    // Plot area ≈ 1000 px wide; 90 px of caption and axis labels.
    let px = 1000.0 * h / w + 90.0;
    (px.round() as u32).clamp(MAP_HEIGHT_PX.0, MAP_HEIGHT_PX.1)
}

/// Metres per pixel of a map of `height_px` over the extent of `lines` (as
/// [`chart::render`] will equalise it), for ticks and label offsets drawn in metres.
fn map_metres_per_px(lines: &[Line], height_px: u32) -> f64 {
    let mut ext = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for &(x, y) in lines.iter().flat_map(|l| &l.points).filter(|(x, y)| x.is_finite() && y.is_finite()) {
        ext = [ext[0].min(x), ext[1].max(x), ext[2].min(y), ext[3].max(y)];
    }
    let (w, h) = ((ext[1] - ext[0]) * 1.08, (ext[3] - ext[2]) * 1.08);
    let m = (w / f64::from(WIDTH_PX - 110)).max(h / f64::from(height_px.saturating_sub(90).max(1)));
    if m.is_finite() && m > 0.0 {
        m
    } else {
        1.0
    }
}

/// The map in real grid coordinates: trajectory in grey, elements coloured by kind
/// and tagged with number and R or A, element boundaries as dots, station ticks with
/// road-stationing labels, a scale bar and a grid-north arrow.
pub fn map(
    alignments: &[Alignment],
    trajectory: Option<&Trajectory>,
    connectors: &[trasse_core::passes::Connector],
) -> Result<String> {
    let mut lines = Vec::new();
    if let Some(t) = trajectory {
        let pts: Vec<(f64, f64)> = t.epochs.iter().map(|e| (e.easting_m, e.northing_m)).collect();
        lines.push(Line {
            // Every epoch: the chart keeps what each pixel shows (chart::decimate_line).
            points: pts,
            colour: TRACK,
            width_px: 6,
            legend: Some("trajectory".into()),
        });
    }
    let mut legend_done = [false; 3];
    let mut boundaries = Vec::new();
    for a in alignments {
        for e in &a.elements {
            let k = e.kind as usize;
            let pts = e.densify(0.0, e.length_m, 0.05).iter().map(|p| (p.easting_m, p.northing_m)).collect();
            let legend = (!legend_done[k]).then(|| e.kind.as_str().to_string());
            legend_done[k] = true;
            lines.push(Line { points: pts, colour: kind_colour(e.kind), width_px: 2, legend });
        }
        boundaries.extend(a.tangent_points().iter().map(|tp| (tp.pose.easting_m, tp.pose.northing_m)));
    }
    let height_px = map_height_px(&lines);
    let m_px = map_metres_per_px(&lines, height_px);
    let mut chart =
        Chart::new("Map (grid coordinates)".into(), "easting, m", "northing, m", (WIDTH_PX, height_px));
    chart.equal_aspect = true;
    chart.empty_note = "no positions".into();
    // A point `px` pixels to the left (negative: right) of the pose's direction.
    let left = |p: &trasse_core::Pose, px: f64| {
        let (s, c) = p.heading_rad.sin_cos();
        (p.easting_m - px * m_px * c, p.northing_m + px * m_px * s)
    };
    for a in alignments {
        let step = tick_spacing_m(a.length_m());
        let every = if a.length_m() / step > 16.0 { 2 } else { 1 };
        let first = (a.sta_start_m / step).ceil() as i64;
        let last = (a.sta_end_m() / step).floor() as i64;
        for k in first..=last {
            let sta = k as f64 * step;
            let p = a.pose_at(sta);
            chart.strokes.push(Stroke { ends: [left(&p, 7.0), left(&p, -7.0)], colour: Colour(0, 0, 0) });
            if k % every == 0 {
                chart.labels.push(Label {
                    at: left(&p, -40.0),
                    offset_px: (0, 0),
                    text: station_label(sta),
                    colour: Colour(0, 0, 0),
                    size_px: 11,
                });
            }
        }
        for (i, (e, s0)) in a.elements.iter().zip(a.element_stations_m()).enumerate() {
            let p = a.pose_at(s0 + 0.5 * e.length_m);
            chart.labels.push(Label {
                at: left(&p, 42.0),
                offset_px: (0, 0),
                text: element_tag(i, e),
                colour: kind_colour(e.kind),
                size_px: 12,
            });
        }
    }
    // A drive of several roads: each road's name at its start.
    if alignments.len() > 1 {
        for a in alignments {
            let p = a.pose_at(a.sta_start_m);
            chart.labels.push(Label {
                at: left(&p, 60.0),
                offset_px: (0, 0),
                text: a.name.clone(),
                colour: Colour(0, 0, 0),
                size_px: 13,
            });
        }
    }
    for c in connectors {
        chart.labels.push(Label {
            at: (c.easting_m, c.northing_m),
            offset_px: (10, -10),
            text: c.kind.as_str().replace('_', " "),
            colour: CONNECTOR,
            size_px: 12,
        });
    }
    chart.lines = lines;
    chart.markers = vec![Markers {
        points: boundaries,
        colour: BOUNDARY,
        radius_px: 3,
        legend: Some("element boundary".into()),
        on_top: true,
    }];
    if !connectors.is_empty() {
        chart.markers.push(Markers {
            points: connectors.iter().map(|c| (c.easting_m, c.northing_m)).collect(),
            colour: CONNECTOR,
            radius_px: 6,
            legend: Some("connector (U-turn, junction turn, …)".into()),
            on_top: true,
        });
    }
    chart::render(&chart)
}

/// The curvature diagram of one alignment: observed κ (grey), fitted κ (black, exact:
/// linear along every element), element boundaries as vertical guides; κ in 1/km.
pub fn curvature(a: &Alignment, samples: &[CurvatureSample]) -> Result<String> {
    let observed: Vec<(f64, f64)> = samples.iter().map(|c| (c.station_m, c.observed_per_m * 1e3)).collect();
    let mut lines =
        vec![Line { points: observed, colour: OBSERVED, width_px: 1, legend: Some("observed".into()) }];
    let mut labels = Vec::new();
    let mut legend_done = [false; 3];
    for (i, (e, s)) in a.elements.iter().zip(a.element_stations_m()).enumerate() {
        let (k0, k1) = (e.curvature_start_per_m * 1e3, e.curvature_end_per_m * 1e3);
        let k = e.kind as usize;
        let legend = (!legend_done[k]).then(|| format!("fitted {}", e.kind.as_str()));
        legend_done[k] = true;
        lines.push(Line {
            points: vec![(s, k0), (s + e.length_m, k1)],
            colour: kind_colour(e.kind),
            width_px: 3,
            legend,
        });
        // Above a left curve, below a right one; lines and clothoids a little off the axis.
        let mid = 0.5 * (k0 + k1);
        let up = if mid < 0.0 { 14 } else { -14 };
        labels.push(Label {
            at: (s + 0.5 * e.length_m, mid),
            offset_px: (0, up),
            text: element_tag(i, e),
            colour: kind_colour(e.kind),
            size_px: 12,
        });
    }
    let mut chart = Chart::new(
        format!("Curvature diagram: {}", a.name),
        "station, m",
        "curvature κ, 1/km (left +)",
        (WIDTH_PX, PROFILE_HEIGHT_PX),
    );
    chart.lines = lines;
    chart.labels = labels;
    chart.guides_x = boundaries(a);
    chart.empty_note = "no alignment".into();
    chart::render(&chart)
}

fn boundaries(a: &Alignment) -> Vec<f64> {
    let mut b = a.element_stations_m();
    b.push(a.sta_end_m());
    b
}

/// The heading profile of one alignment: the fitted azimuth (unwrapped, degrees
/// clockwise from grid north) and the trajectory's heading at its stations.
pub fn heading(a: &Alignment, t: Option<&Trajectory>, placed: &[Placed]) -> Result<String> {
    let mut fitted: Vec<(f64, f64)> = Vec::new();
    let mut last: Option<f64> = None;
    for (e, s0) in a.elements.iter().zip(a.element_stations_m()) {
        let steps = 24;
        for i in 0..=steps {
            let s = e.length_m * f64::from(i) / f64::from(steps);
            let h = e.heading_at(s);
            let unwrapped = match last {
                Some(l) => l + wrap_pi(h - l),
                None => h,
            };
            last = Some(unwrapped);
            fitted.push((s0 + s, unwrapped.to_degrees()));
        }
    }
    let observed: Vec<(f64, f64)> = match t {
        Some(t) => placed
            .iter()
            .filter_map(|p| {
                let h = t.epochs[p.epoch].heading_rad;
                h.is_finite().then(|| {
                    let f = fitted_unwrapped_at(&fitted, p.station_m).to_radians();
                    (p.station_m, (f + wrap_pi(h - f)).to_degrees())
                })
            })
            .collect(),
        None => vec![],
    };
    let mut chart = Chart::new(
        format!("Heading: {}", a.name),
        "station, m",
        "azimuth, ° from grid north",
        (WIDTH_PX, PROFILE_HEIGHT_PX),
    );
    chart.lines =
        vec![Line { points: fitted, colour: FITTED, width_px: 2, legend: Some("fitted elements".into()) }];
    chart.markers = vec![Markers {
        points: observed,
        colour: OBSERVED,
        radius_px: 1,
        legend: Some("trajectory".into()),
        on_top: false,
    }];
    chart.guides_x = boundaries(a);
    chart.empty_note = "no alignment".into();
    chart::render(&chart)
}

/// Linear interpolation in a station-ordered series.
fn fitted_unwrapped_at(series: &[(f64, f64)], station_m: f64) -> f64 {
    let i = series.partition_point(|p| p.0 < station_m).clamp(1, series.len().max(2) - 1);
    if series.len() < 2 {
        return series.first().map_or(0.0, |p| p.1);
    }
    let ((x0, y0), (x1, y1)) = (series[i - 1], series[i]);
    if x1 > x0 {
        y0 + (y1 - y0) * ((station_m - x0) / (x1 - x0)).clamp(0.0, 1.0)
    } else {
        y1
    }
}

/// The height profile of one alignment: the trajectory's heights at their stations,
/// the fitted vertical profile and its PVIs.
pub fn height(a: &Alignment, t: Option<&Trajectory>, placed: &[Placed]) -> Result<String> {
    let observed: Vec<(f64, f64)> = match t {
        Some(t) => placed
            .iter()
            .map(|p| (p.station_m, t.epochs[p.epoch].height_m))
            .filter(|p| p.1.is_finite())
            .collect(),
        None => vec![],
    };
    let mut lines = Vec::new();
    let mut labels = Vec::new();
    let mut markers = vec![Markers {
        points: observed,
        colour: OBSERVED,
        radius_px: 1,
        legend: Some("trajectory".into()),
        on_top: false,
    }];
    if let Some(p) = &a.profile {
        let (s0, s1) = (p.pvis[0].station_m, p.pvis[p.pvis.len() - 1].station_m);
        let n = 1000;
        let pts = (0..=n)
            .map(|i| {
                let s = s0 + (s1 - s0) * f64::from(i) / f64::from(n);
                (s, p.evaluate(s).0)
            })
            .collect();
        lines.push(Line { points: pts, colour: FITTED, width_px: 2, legend: Some("fitted profile".into()) });
        markers.push(Markers {
            points: p.pvis.iter().map(|v| (v.station_m, v.elevation_m)).collect(),
            colour: BOUNDARY,
            radius_px: 4,
            legend: Some("PVI".into()),
            on_top: true,
        });
        // Grades above their line, K values below their curve.
        for v in p.elements() {
            let mid = 0.5 * (v.sta_start_m + v.sta_end_m);
            let (text, dy) = match v.kind {
                trasse_core::alignment::VerticalKind::Grade => {
                    (format!("{:+.2} %", v.grade_start * 100.0), -14)
                }
                trasse_core::alignment::VerticalKind::Curve => {
                    (format!("K {:.0}", p.k_value(v.pvi).unwrap_or(f64::NAN)), 16)
                }
            };
            labels.push(Label {
                at: (mid, p.evaluate(mid).0),
                offset_px: (0, dy),
                text,
                colour: Colour(120, 60, 0),
                size_px: 12,
            });
        }
    }
    let mut chart =
        Chart::new(format!("Height: {}", a.name), "station, m", "height, m", (WIDTH_PX, PROFILE_HEIGHT_PX));
    chart.lines = lines;
    chart.markers = markers;
    chart.labels = labels;
    chart.empty_note = "no heights in this drive".into();
    chart::render(&chart)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_in_a_series() {
        let s = [(0.0, 0.0), (10.0, 20.0), (20.0, 20.0)];
        assert_eq!(fitted_unwrapped_at(&s, 5.0), 10.0);
        assert_eq!(fitted_unwrapped_at(&s, 15.0), 20.0);
        assert_eq!(fitted_unwrapped_at(&s, -3.0), 0.0);
    }
}
