//! One generic x/y chart drawn as an inline SVG string with plotters' SVG backend:
//! polylines, point markers and vertical guide lines, optionally with equal axis
//! scales (the map). Every plot of the report is one [`Chart`].

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use trasse_core::{Error, Result};

/// Colour of a series (`RGBColor(r, g, b)`).
pub use plotters::style::RGBColor as Colour;

/// A polyline; non-finite points break it into pieces.
#[derive(Debug, Clone)]
pub struct Line {
    /// The points, x then y.
    pub points: Vec<(f64, f64)>,
    /// Stroke colour.
    pub colour: Colour,
    /// Stroke width, px.
    pub width_px: u32,
    /// Legend entry (`None`: not in the legend).
    pub legend: Option<String>,
}

/// A set of point markers (filled circles).
#[derive(Debug, Clone)]
pub struct Markers {
    /// The points, x then y.
    pub points: Vec<(f64, f64)>,
    /// Fill colour.
    pub colour: Colour,
    /// Radius, px.
    pub radius_px: u32,
    /// Legend entry (`None`: not in the legend).
    pub legend: Option<String>,
    /// Drawn after the lines (boundaries, PVIs); else before them (observations, so
    /// that the fitted line stays visible).
    pub on_top: bool,
}

/// A text placed at a data point (element numbers, R/A, grades, station labels).
#[derive(Debug, Clone)]
pub struct Label {
    /// Where, in data units.
    pub at: (f64, f64),
    /// Shift from there, px (x right, y down).
    pub offset_px: (i32, i32),
    /// The text.
    pub text: String,
    /// Text colour.
    pub colour: Colour,
    /// Font size, px.
    pub size_px: u32,
}

/// A short straight stroke between two data points (station ticks on the map).
#[derive(Debug, Clone)]
pub struct Stroke {
    /// Ends, in data units.
    pub ends: [(f64, f64); 2],
    /// Colour.
    pub colour: Colour,
}

/// Everything one plot shows.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Caption above the plot.
    pub title: String,
    /// Axis descriptions.
    pub x_label: String,
    /// Axis descriptions.
    pub y_label: String,
    /// Size of the SVG, px.
    pub size_px: (u32, u32),
    /// One metre per pixel in both directions (maps).
    pub equal_aspect: bool,
    /// Polylines, drawn in order.
    pub lines: Vec<Line>,
    /// Markers, drawn before or after the lines (see [`Markers::on_top`]).
    pub markers: Vec<Markers>,
    /// x positions of vertical guides (element boundaries), drawn first.
    pub guides_x: Vec<f64>,
    /// Text shown instead of the plot when there is nothing to draw.
    pub empty_note: String,
    /// Texts at data points, drawn last.
    pub labels: Vec<Label>,
    /// Short strokes (ticks), drawn on top of the lines.
    pub strokes: Vec<Stroke>,
}

impl Chart {
    /// An empty chart of `size_px` with its title and axis descriptions.
    pub fn new(title: String, x_label: &str, y_label: &str, size_px: (u32, u32)) -> Self {
        Chart {
            title,
            x_label: x_label.into(),
            y_label: y_label.into(),
            size_px,
            equal_aspect: false,
            lines: vec![],
            markers: vec![],
            guides_x: vec![],
            empty_note: String::new(),
            labels: vec![],
            strokes: vec![],
        }
    }
}

const MARGIN_PX: u32 = 12;
const X_LABEL_AREA_PX: u32 = 44;
const Y_LABEL_AREA_PX: u32 = 84;
const CAPTION_PX: u32 = 30;
/// Element boundaries: orange, like the boundary dots of the map.
const GUIDE: RGBColor = RGBColor(250, 175, 100);

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> Error {
    Error::invalid("report plot", e.to_string())
}

/// The data range of all finite points, padded; `None` when there is no point.
fn data_range(chart: &Chart) -> Option<((f64, f64), (f64, f64))> {
    let pts = chart.lines.iter().flat_map(|l| &l.points).chain(chart.markers.iter().flat_map(|m| &m.points));
    let mut r: Option<((f64, f64), (f64, f64))> = None;
    for &(x, y) in pts.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        r = Some(match r {
            None => ((x, x), (y, y)),
            Some(((x0, x1), (y0, y1))) => ((x0.min(x), x1.max(x)), (y0.min(y), y1.max(y))),
        });
    }
    let ((x0, x1), (y0, y1)) = r?;
    let pad = |a: f64, b: f64| {
        let span = b - a;
        // A flat series (a straight's zero curvature) still gets a visible band.
        let p = if span > 0.0 { 0.04 * span } else { a.abs().max(1.0) * 0.1 };
        (a - p, b + p)
    };
    Some((pad(x0, x1), pad(y0, y1)))
}

/// Widens the narrower range so that one data unit is the same number of pixels on
/// both axes of a plot area of `w × h` px.
fn equalise(x: (f64, f64), y: (f64, f64), w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
    let (sx, sy) = ((x.1 - x.0) / w, (y.1 - y.0) / h);
    if sx > sy {
        let half = 0.5 * sx * h;
        let c = 0.5 * (y.0 + y.1);
        (x, (c - half, c + half))
    } else {
        let half = 0.5 * sy * w;
        let c = 0.5 * (x.0 + x.1);
        ((c - half, c + half), y)
    }
}

/// Splits a polyline at non-finite points.
fn pieces(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            out.last_mut().expect("never empty").push((x, y));
        } else if !out.last().expect("never empty").is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|p| !p.is_empty());
    out
}

/// The points of a polyline worth drawing at pixel resolution (`px` maps a point to its
/// pixel): of every run of consecutive points in one pixel column only the first, the
/// lowest, the highest and the last remain, in their order. The run's segments are all
/// vertical strokes in that column, covering exactly its lowest to its highest point,
/// so the drawing is the same, spikes included (the M4 aggregation of Jugel et al.,
/// "M4: a visualization-oriented time series data aggregation", VLDB 2014): a 60-minute
/// drive's 35 000 curvature samples become at most 4 per column.
pub fn decimate_line(points: &[(f64, f64)], px: impl Fn(&(f64, f64)) -> (i32, i32)) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(points.len().min(4096));
    let mut i = 0;
    while i < points.len() {
        let col = px(&points[i]).0;
        let mut j = i + 1;
        let (mut lo, mut hi) = (i, i);
        let (mut lo_y, mut hi_y) = (px(&points[i]).1, px(&points[i]).1);
        while j < points.len() {
            let (x, y) = px(&points[j]);
            if x != col {
                break;
            }
            // Pixel rows grow downwards; either way the extremes are what is drawn.
            if y < lo_y {
                (lo, lo_y) = (j, y);
            }
            if y > hi_y {
                (hi, hi_y) = (j, y);
            }
            j += 1;
        }
        let mut keep = [i, lo.min(hi), lo.max(hi), j - 1];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(points[k]);
                last = k;
            }
        }
        i = j;
    }
    out
}

/// The markers worth drawing: one per pixel position (`px` maps a point to its pixel;
/// the SVG places circles on whole pixels, so a second circle there draws nothing new).
pub fn decimate_markers(points: &[(f64, f64)], px: impl Fn(&(f64, f64)) -> (i32, i32)) -> Vec<(f64, f64)> {
    let mut seen = std::collections::HashSet::with_capacity(points.len().min(1 << 16));
    points.iter().copied().filter(|p| seen.insert(px(p))).collect()
}

/// The chart as an `<svg>` element.
pub fn render(chart: &Chart) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, chart.size_px).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let Some((mut xr, mut yr)) = data_range(chart) else {
            let (w, h) = chart.size_px;
            let style = ("sans-serif", 18).into_font().color(&BLACK).pos(text_anchor_centre());
            root.draw(&Text::new(
                format!("{}: {}", chart.title, chart.empty_note),
                (w as i32 / 2, h as i32 / 2),
                style,
            ))
            .map_err(draw_err)?;
            root.present().map_err(draw_err)?;
            drop(root);
            return Ok(svg);
        };
        if !chart.labels.is_empty() && !chart.equal_aspect {
            // Room for the labels above the highest and below the lowest value.
            let pad = 0.1 * (yr.1 - yr.0);
            yr = (yr.0 - pad, yr.1 + pad);
        }
        if chart.equal_aspect {
            let w = f64::from(chart.size_px.0.saturating_sub(Y_LABEL_AREA_PX + 2 * MARGIN_PX).max(1));
            let h = f64::from(
                chart.size_px.1.saturating_sub(X_LABEL_AREA_PX + CAPTION_PX + 2 * MARGIN_PX).max(1),
            );
            (xr, yr) = equalise(xr, yr, w, h);
        }
        let mut c = ChartBuilder::on(&root)
            .caption(&chart.title, ("sans-serif", 20))
            .margin(MARGIN_PX)
            .x_label_area_size(X_LABEL_AREA_PX)
            .y_label_area_size(Y_LABEL_AREA_PX)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(draw_err)?;
        // Whole metres on a map's axes (real grid coordinates, no offset); else plotters' own.
        let whole = |v: &f64| format!("{v:.0}");
        let mut mesh = c.configure_mesh();
        mesh.x_desc(&chart.x_label)
            .y_desc(&chart.y_label)
            .light_line_style(WHITE.mix(0.0))
            .label_style(("sans-serif", 13));
        if chart.equal_aspect {
            mesh.x_label_formatter(&whole).y_label_formatter(&whole).x_labels(6);
        }
        mesh.draw().map_err(draw_err)?;
        c.draw_series(
            chart
                .guides_x
                .iter()
                .map(|&x| PathElement::new(vec![(x, yr.0), (x, yr.1)], GUIDE.stroke_width(1))),
        )
        .map_err(draw_err)?;
        let mut with_legend = false;
        for m in chart.markers.iter().filter(|m| !m.on_top) {
            with_legend |= draw_markers(&mut c, m)?;
        }
        for line in &chart.lines {
            let style = line.colour.stroke_width(line.width_px);
            let mut first = true;
            for piece in pieces(&line.points) {
                let piece = decimate_line(&piece, |p| c.backend_coord(p));
                let series = c.draw_series(LineSeries::new(piece, style)).map_err(draw_err)?;
                if first {
                    if let Some(label) = &line.legend {
                        let colour = line.colour;
                        series.label(label).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(3))
                        });
                        with_legend = true;
                    }
                }
                first = false;
            }
        }
        for m in chart.markers.iter().filter(|m| m.on_top) {
            with_legend |= draw_markers(&mut c, m)?;
        }
        c.draw_series(
            chart.strokes.iter().map(|s| PathElement::new(s.ends.to_vec(), s.colour.stroke_width(2))),
        )
        .map_err(draw_err)?;
        for l in &chart.labels {
            let style = ("sans-serif", l.size_px).into_font().color(&l.colour).pos(text_anchor_centre());
            let (px, py) = c.backend_coord(&l.at);
            root.draw(&Text::new(l.text.clone(), (px + l.offset_px.0, py + l.offset_px.1), style))
                .map_err(draw_err)?;
        }
        let (xs, ys) = c.plotting_area().get_pixel_range();
        if chart.equal_aspect {
            let metres_per_px = (xr.1 - xr.0) / f64::from((xs.end - xs.start).max(1));
            map_furniture(&root, (xs.start, ys.start), (xs.end, ys.end), metres_per_px)?;
        }
        if with_legend {
            let corner = emptiest_corner(chart, &c, (&xs, &ys));
            c.configure_series_labels()
                .position(corner)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.4))
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

/// The legend's place: the corner of the plot area (a quarter of its width, a third
/// of its height) with the fewest data points, so that it covers as little as it can.
fn emptiest_corner(
    chart: &Chart,
    c: &Plot<'_, '_>,
    (xs, ys): (&std::ops::Range<i32>, &std::ops::Range<i32>),
) -> SeriesLabelPosition {
    let (w, h) = (xs.end - xs.start, ys.end - ys.start);
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let mut counts = [0usize; 4];
    let pts = chart.lines.iter().flat_map(|l| &l.points).chain(chart.markers.iter().flat_map(|m| &m.points));
    for p in pts.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        let (px, py) = c.backend_coord(p);
        for (i, &(_, right, top)) in corners.iter().enumerate() {
            let in_x = if right { px > xs.end - w / 4 } else { px < xs.start + w / 4 };
            let in_y = if top { py < ys.start + h / 3 } else { py > ys.end - h / 3 };
            counts[i] += usize::from(in_x && in_y);
        }
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(0);
    corners[best].0.clone()
}

/// A "nice" length (1, 2 or 5 × 10ⁿ m) close to `approx_m`.
pub fn nice_length_m(approx_m: f64) -> f64 {
    if !(approx_m.is_finite() && approx_m > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(approx_m.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|f| f * p).rfind(|l| *l <= approx_m).unwrap_or(p)
}

/// Scale bar (lower left) and grid-north arrow (upper left) of a map whose plot area
/// spans the pixels `top_left`–`bottom_right` at `metres_per_px`.
fn map_furniture(
    root: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    top_left: (i32, i32),
    bottom_right: (i32, i32),
    metres_per_px: f64,
) -> Result<()> {
    let black = BLACK.stroke_width(2);
    let font = |size: u32| ("sans-serif", size).into_font().color(&BLACK).pos(text_anchor_centre());
    // Scale bar: a nice length near a fifth of the plot width, in two halves.
    let len_m = nice_length_m(0.2 * f64::from(bottom_right.0 - top_left.0) * metres_per_px);
    let len_px = (len_m / metres_per_px).round() as i32;
    let (x0, y0) = (top_left.0 + 16, bottom_right.1 - 18);
    root.draw(&Rectangle::new([(x0 - 6, y0 - 22), (x0 + len_px + 6, y0 + 8)], WHITE.mix(0.85).filled()))
        .map_err(draw_err)?;
    root.draw(&Rectangle::new([(x0, y0 - 4), (x0 + len_px / 2, y0)], BLACK.filled())).map_err(draw_err)?;
    root.draw(&Rectangle::new([(x0, y0 - 4), (x0 + len_px, y0)], black)).map_err(draw_err)?;
    let text = if len_m >= 1000.0 { format!("{} km", len_m / 1000.0) } else { format!("{len_m} m") };
    root.draw(&Text::new(text, (x0 + len_px / 2, y0 - 13), font(13))).map_err(draw_err)?;
    // North arrow: grid north is up on the map.
    let (ax, ay) = (top_left.0 + 28, top_left.1 + 16);
    root.draw(&Polygon::new(
        vec![(ax, ay), (ax - 8, ay + 26), (ax, ay + 20), (ax + 8, ay + 26)],
        BLACK.filled(),
    ))
    .map_err(draw_err)?;
    root.draw(&Text::new("N", (ax, ay + 38), font(14))).map_err(draw_err)?;
    root.draw(&Text::new("(grid)", (ax, ay + 52), font(10))).map_err(draw_err)?;
    Ok(())
}

type Plot<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws one marker set; whether it has a legend entry.
fn draw_markers(c: &mut Plot<'_, '_>, m: &Markers) -> Result<bool> {
    let style = m.colour.filled();
    let r = m.radius_px;
    let finite: Vec<(f64, f64)> =
        m.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
    let pts = decimate_markers(&finite, |p| c.backend_coord(p));
    let series = c.draw_series(pts.into_iter().map(|p| Circle::new(p, r, style))).map_err(draw_err)?;
    if let Some(label) = &m.legend {
        let colour = m.colour;
        series.label(label).legend(move |(x, y)| Circle::new((x + 11, y), 4, colour.filled()));
        return Ok(true);
    }
    Ok(false)
}

fn text_anchor_centre() -> plotters::style::text_anchor::Pos {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    Pos::new(HPos::Center, VPos::Center)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_bar_lengths_are_one_two_or_five() {
        assert_eq!(nice_length_m(1234.0), 1000.0);
        assert_eq!(nice_length_m(260.0), 200.0);
        assert_eq!(nice_length_m(7.5), 5.0);
        assert_eq!(nice_length_m(0.0), 1.0);
    }

    #[test]
    fn equal_aspect_gives_same_scale_on_both_axes() {
        let ((x0, x1), (y0, y1)) = equalise((0.0, 100.0), (0.0, 10.0), 200.0, 100.0);
        assert!(((x1 - x0) / 200.0 - (y1 - y0) / 100.0).abs() < 1e-12);
        assert_eq!((x0, x1), (0.0, 100.0));
        assert!((y0 + 20.0).abs() < 1e-12 && (y1 - 30.0).abs() < 1e-12);
    }

    #[test]
    fn decimation_keeps_what_each_pixel_column_shows() {
        // 100 points per column over 10 columns, a spike in column 3, a dip in column 7.
        let pts: Vec<(f64, f64)> = (0..1000)
            .map(|i| {
                let y = match i {
                    345 => 50.0,
                    777 => -40.0,
                    _ => (i as f64 * 0.37).sin(),
                };
                (i as f64, y)
            })
            .collect();
        let px = |p: &(f64, f64)| ((p.0 / 100.0).floor() as i32, (-p.1 * 10.0).round() as i32);
        let d = decimate_line(&pts, px);
        assert!(d.len() <= 40, "{}", d.len());
        assert!(d.contains(&pts[345]) && d.contains(&pts[777]), "spikes survive");
        // Per column the same pixel extent and the same first and last point, in order.
        for col in 0..10 {
            let of = |v: &[(f64, f64)]| -> Vec<(f64, f64)> {
                v.iter().copied().filter(|p| px(p).0 == col).collect()
            };
            let (full, kept) = (of(&pts), of(&d));
            let rows = |v: &[(f64, f64)]| {
                let r: Vec<i32> = v.iter().map(|p| px(p).1).collect();
                (r.iter().min().copied(), r.iter().max().copied())
            };
            assert_eq!(rows(&full), rows(&kept), "column {col}");
            assert_eq!((full[0], full[full.len() - 1]), (kept[0], kept[kept.len() - 1]));
        }
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0), "order kept");
        // A path that leaves a column and comes back keeps both visits.
        let zig = [(0.0, 0.0), (150.0, 0.0), (20.0, 0.0)];
        assert_eq!(decimate_line(&zig, px).len(), 3);
        let m = decimate_markers(&pts, px);
        let distinct: std::collections::HashSet<_> = pts.iter().map(px).collect();
        assert_eq!(m.len(), distinct.len());
        assert!(m.contains(&pts[345]));
    }

    #[test]
    fn polylines_break_at_gaps() {
        let p = pieces(&[(0.0, 1.0), (1.0, f64::NAN), (2.0, 2.0), (3.0, 3.0), (f64::NAN, 0.0)]);
        assert_eq!(p, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
