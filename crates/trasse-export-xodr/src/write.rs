//! The OpenDRIVE 1.8 writer (valid against the official 1.8 XSDs).
//!
//! Numbers are written in Rust's shortest round-trip form, so the reader gets back the
//! written `f64` values bit for bit; the only rounding is the subtraction of the local
//! origin (at most one ulp of the grid coordinate, about 1e-9 m).

use quick_xml::events::{BytesCData, BytesDecl, Event};
use quick_xml::Writer;
use std::io;
use std::path::Path;
use trasse_core::error::{Error, Result};
use trasse_core::{Alignment, Element, ElementKind, Profile};

/// Lane width written when nothing better is known, m (a common rural lane).
pub const DEFAULT_LANE_WIDTH_M: f64 = 3.5;

/// The header's `userData@code` saying what the elevations are above.
pub const HEIGHT_DATUM_CODE: &str = "trasse:heightDatum";

/// The `userData@code` holding an alignment's start station, m.
pub const STA_START_CODE: &str = "trasse:staStart";

/// Bounding boxes closer than this to the CRS origin are written without a local origin, m.
const LOCAL_FRAME_LIMIT_M: f64 = 10_000.0;

/// The local origin is the bounding-box centre rounded to this, m.
const ORIGIN_ROUNDING_M: f64 = 100.0;

/// Consecutive lines whose headings differ by less than this are one line to the ASAM
/// checker ("redundant line geometry", its tolerance), rad.
const COLLINEAR_HDG_RAD: f64 = 1e-6;

/// Such lines are merged when the second moves by at most this, m.
const COLLINEAR_MERGE_M: f64 = 5e-4;

/// What the writer needs besides the alignments.
#[derive(Debug, Clone, PartialEq)]
pub struct WriteOptions {
    /// CRS of the coordinates (`EPSG:25832`); `None`: the first alignment's `crs`.
    pub crs: Option<String>,
    /// The drive (or data set) the roads come from: `header@name`.
    pub drive_id: Option<String>,
    /// Width of the one driving lane each way, m.
    pub lane_width_m: f64,
    /// Unix time of `header@date` (UTC); `None`: `SOURCE_DATE_EPOCH` if set, else now.
    pub unix_time_s: Option<i64>,
    /// What the elevations are above (`userData code="trasse:heightDatum"`), e.g.
    /// [`HeightDatum::describe`](trasse_core::trajectory::HeightDatum::describe); `None`:
    /// not written.
    pub height_datum: Option<String>,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            crs: None,
            drive_id: None,
            lane_width_m: DEFAULT_LANE_WIDTH_M,
            unix_time_s: None,
            height_datum: None,
        }
    }
}

/// Writes the alignments to `path` atomically (temporary file, then rename).
pub fn write_file(path: impl AsRef<Path>, alignments: &[Alignment], options: &WriteOptions) -> Result<()> {
    let text = to_string(alignments, options)?;
    trasse_core::atomic::write_bytes_atomically(path.as_ref(), text.as_bytes())
}

/// The OpenDRIVE 1.8 document of the alignments.
pub fn to_string(alignments: &[Alignment], options: &WriteOptions) -> Result<String> {
    if alignments.is_empty() {
        return Err(Error::invalid("OpenDRIVE export", "no alignment to write"));
    }
    for a in alignments {
        a.check_writable()?;
    }
    if !(options.lane_width_m.is_finite() && options.lane_width_m > 0.0) {
        return Err(Error::invalid(
            "OpenDRIVE export",
            format!("lane width {} m: expected a positive width", options.lane_width_m),
        ));
    }
    let crs_name = options.crs.clone().or_else(|| alignments.iter().find_map(|a| a.crs.clone()));
    let proj = match &crs_name {
        Some(name) => {
            let crs = trasse_core::crs::Crs::parse(name)?;
            let proj = crs.proj4();
            if proj.is_empty() {
                return Err(Error::invalid(
                    "OpenDRIVE export",
                    format!("CRS {name} has no PROJ definition for geoReference"),
                ));
            }
            Some(proj)
        }
        None => None,
    };
    let bbox = bounding_box(alignments);
    let origin = local_origin(&bbox);
    let (date, time) = trasse_core::calendar::utc_date_time(
        options.unix_time_s.unwrap_or_else(trasse_core::calendar::source_date_epoch_or_now),
    );
    let date = format!("{date}T{time}Z");
    let (west, east, south, north) =
        (num(bbox[0] - origin.0), num(bbox[1] - origin.0), num(bbox[2] - origin.1), num(bbox[3] - origin.1));
    let name = options.drive_id.clone().unwrap_or_else(|| alignments[0].name.clone());

    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    let io_err = |e: io::Error| Error::invalid("OpenDRIVE export", e.to_string());
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))).map_err(io_err)?;
    w.create_element("OpenDRIVE")
        .write_inner_content(|w| {
            w.create_element("header")
                .with_attributes([
                    ("revMajor", "1"),
                    ("revMinor", "8"),
                    ("name", name.as_str()),
                    ("version", env!("CARGO_PKG_VERSION")),
                    ("date", date.as_str()),
                    ("north", north.as_str()),
                    ("south", south.as_str()),
                    ("east", east.as_str()),
                    ("west", west.as_str()),
                    ("vendor", "trasse"),
                ])
                .write_inner_content(|w| {
                    if let Some(proj) = proj {
                        w.create_element("geoReference")
                            .write_inner_content(|w| w.write_event(Event::CData(BytesCData::new(proj))))?;
                    }
                    if origin != (0.0, 0.0) {
                        let (x, y) = (num(origin.0), num(origin.1));
                        w.create_element("offset")
                            .with_attributes([("x", x.as_str()), ("y", y.as_str()), ("z", "0"), ("hdg", "0")])
                            .write_empty()?;
                    }
                    let source = format!(
                        "trasse {}{}",
                        env!("CARGO_PKG_VERSION"),
                        options.drive_id.as_deref().map(|d| format!(", drive {d}")).unwrap_or_default()
                    );
                    w.create_element("userData")
                        .with_attributes([("code", "trasse:source"), ("value", source.as_str())])
                        .write_empty()?;
                    if let Some(datum) = &options.height_datum {
                        w.create_element("userData")
                            .with_attributes([("code", HEIGHT_DATUM_CODE), ("value", datum.as_str())])
                            .write_empty()?;
                    }
                    Ok(())
                })?;
            for (i, a) in alignments.iter().enumerate() {
                write_road(w, a, i + 1, origin, options.lane_width_m)?;
            }
            Ok(())
        })
        .map_err(io_err)?;
    let mut bytes = w.into_inner();
    bytes.push(b'\n');
    Ok(String::from_utf8(bytes).expect("the writer emits UTF-8"))
}

/// `[west, east, south, north]` of every element's points sampled every 10 m and its ends.
fn bounding_box(alignments: &[Alignment]) -> [f64; 4] {
    let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for e in alignments.iter().flat_map(|a| &a.elements) {
        let n = (e.length_m / 10.0).ceil().max(1.0) as usize;
        for k in 0..=n {
            let p = e.pose_at(e.length_m * k as f64 / n as f64);
            b = [
                b[0].min(p.easting_m),
                b[1].max(p.easting_m),
                b[2].min(p.northing_m),
                b[3].max(p.northing_m),
            ];
        }
    }
    b
}

/// The local origin (easting, northing) the coordinates are written relative to.
fn local_origin(bbox: &[f64; 4]) -> (f64, f64) {
    if bbox.iter().all(|v| v.abs() <= LOCAL_FRAME_LIMIT_M) {
        return (0.0, 0.0);
    }
    let round = |v: f64| (v / ORIGIN_ROUNDING_M).round() * ORIGIN_ROUNDING_M;
    (round(0.5 * (bbox[0] + bbox[1])), round(0.5 * (bbox[2] + bbox[3])))
}

/// OpenDRIVE `hdg` (counter-clockwise from east) of a trasse azimuth (clockwise from
/// north), in `[0, 2π)`.
pub(crate) fn azimuth_to_hdg(azimuth_rad: f64) -> f64 {
    trasse_core::angle::normalize_azimuth(trasse_core::angle::azimuth_to_math_angle(azimuth_rad))
}

/// A number as `xs:double`: shortest round-trip decimal (never `-0`).
pub(crate) fn num(v: f64) -> String {
    if v == 0.0 {
        "0".to_owned()
    } else {
        format!("{v}")
    }
}

fn write_road<W: io::Write>(
    w: &mut Writer<W>,
    a: &Alignment,
    id: usize,
    origin: (f64, f64),
    lane_width_m: f64,
) -> io::Result<()> {
    let (id, length, sta) = (id.to_string(), num(a.length_m()), num(a.sta_start_m));
    let name = if a.name.is_empty() { "alignment" } else { a.name.as_str() };
    w.create_element("road")
        .with_attributes([
            ("name", name),
            ("length", length.as_str()),
            ("id", id.as_str()),
            ("junction", "-1"),
            ("rule", "RHT"),
        ])
        .write_inner_content(|w| {
            w.create_element("planView").write_inner_content(|w| {
                let mut s = 0.0;
                for e in &merge_collinear_lines(&a.elements) {
                    write_geometry(w, e, s, origin)?;
                    s += e.length_m;
                }
                Ok(())
            })?;
            if let Some(p) = &a.profile {
                let records = elevation_records(p, a.sta_start_m, a.length_m());
                w.create_element("elevationProfile").write_inner_content(|w| {
                    for r in &records {
                        let [s, a, b, c, d] = [r.s_m, r.a, r.b, r.c, r.d].map(num);
                        w.create_element("elevation")
                            .with_attributes([
                                ("s", s.as_str()),
                                ("a", a.as_str()),
                                ("b", b.as_str()),
                                ("c", c.as_str()),
                                ("d", d.as_str()),
                            ])
                            .write_empty()?;
                    }
                    Ok(())
                })?;
            }
            write_lanes(w, lane_width_m)?;
            w.create_element("userData")
                .with_attributes([("code", STA_START_CODE), ("value", sta.as_str())])
                .write_empty()?;
            Ok(())
        })?;
    Ok(())
}

fn write_geometry<W: io::Write>(
    w: &mut Writer<W>,
    e: &Element,
    s_m: f64,
    origin: (f64, f64),
) -> io::Result<()> {
    let [s, x, y, hdg, length] = [
        s_m,
        e.start.easting_m - origin.0,
        e.start.northing_m - origin.1,
        azimuth_to_hdg(e.start.heading_rad),
        e.length_m,
    ]
    .map(num);
    w.create_element("geometry")
        .with_attributes([
            ("s", s.as_str()),
            ("x", x.as_str()),
            ("y", y.as_str()),
            ("hdg", hdg.as_str()),
            ("length", length.as_str()),
        ])
        .write_inner_content(|w| {
            match e.kind {
                ElementKind::Line => {
                    w.create_element("line").write_empty()?;
                }
                ElementKind::Arc => {
                    let k = num(e.curvature_start_per_m);
                    w.create_element("arc").with_attribute(("curvature", k.as_str())).write_empty()?;
                }
                ElementKind::Clothoid => {
                    let (k0, k1) = (num(e.curvature_start_per_m), num(e.curvature_end_per_m));
                    w.create_element("spiral")
                        .with_attributes([("curvStart", k0.as_str()), ("curvEnd", k1.as_str())])
                        .write_empty()?;
                }
            }
            Ok(())
        })?;
    Ok(())
}

/// The elements with consecutive collinear lines merged into one: two lines whose
/// headings differ by less than [`COLLINEAR_HDG_RAD`] (a tangent split by a point on
/// tangent, as in BC001) are "redundant" to the ASAM checker. The merged line keeps
/// the first line's start and heading and the sum of the lengths, so stations do not
/// change; it is merged only when the second line's points move by at most
/// [`COLLINEAR_MERGE_M`] (its start's distance from the first's end plus the heading
/// difference times its length; BC001: at most 0.47 mm).
pub(crate) fn merge_collinear_lines(elements: &[Element]) -> Vec<Element> {
    let mut out: Vec<Element> = Vec::with_capacity(elements.len());
    for e in elements {
        if let Some(last) = out.last_mut() {
            if last.kind == ElementKind::Line && e.kind == ElementKind::Line {
                let turn = trasse_core::angle::wrap_pi(e.start.heading_rad - last.start.heading_rad).abs();
                let moved = last.end().distance_to(&e.start) + turn * e.length_m;
                if turn < COLLINEAR_HDG_RAD && moved <= COLLINEAR_MERGE_M {
                    last.length_m += e.length_m;
                    last.quality = None;
                    continue;
                }
            }
        }
        out.push(e.clone());
    }
    out
}

/// One driving lane each way on the reference line, with road marks (a broken centre
/// line, solid edges) so that viewers draw the road as one.
fn write_lanes<W: io::Write>(w: &mut Writer<W>, lane_width_m: f64) -> io::Result<()> {
    let width = num(lane_width_m);
    let lane = |w: &mut Writer<W>, id: &str| -> io::Result<()> {
        w.create_element("lane")
            .with_attributes([("id", id), ("type", "driving"), ("level", "false")])
            .write_inner_content(|w| {
                w.create_element("width")
                    .with_attributes([
                        ("sOffset", "0"),
                        ("a", width.as_str()),
                        ("b", "0"),
                        ("c", "0"),
                        ("d", "0"),
                    ])
                    .write_empty()?;
                road_mark(w, "solid")
            })?;
        Ok(())
    };
    w.create_element("lanes").write_inner_content(|w| {
        w.create_element("laneSection").with_attribute(("s", "0")).write_inner_content(|w| {
            w.create_element("left").write_inner_content(|w| lane(w, "1"))?;
            w.create_element("center").write_inner_content(|w| {
                w.create_element("lane")
                    .with_attributes([("id", "0"), ("type", "none"), ("level", "false")])
                    .write_inner_content(|w| road_mark(w, "broken"))?;
                Ok(())
            })?;
            w.create_element("right").write_inner_content(|w| lane(w, "-1"))?;
            Ok(())
        })?;
        Ok(())
    })?;
    Ok(())
}

fn road_mark<W: io::Write>(w: &mut Writer<W>, kind: &str) -> io::Result<()> {
    w.create_element("roadMark")
        .with_attributes([("sOffset", "0"), ("type", kind), ("weight", "standard"), ("color", "standard")])
        .with_attributes([("width", "0.12"), ("laneChange", "none")])
        .write_empty()?;
    Ok(())
}

/// One `elevation` record: `z(ds) = a + b·ds + c·ds² + d·ds³` from `s_m` on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Poly3 {
    pub s_m: f64,
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub d: f64,
}

/// The profile as OpenDRIVE elevation records over `s ∈ [0, length_m]` of an
/// alignment starting at station `sta_start_m`.
///
/// Pieces start at s = 0 and at every vertical element start inside the road; each
/// piece's polynomial is taken from the profile at the piece's middle (where it is
/// one grade or one parabola, so `c` is exact) and re-expanded at its start. A piece
/// that continues the one before (same value, slope and `c`) is left out.
pub(crate) fn elevation_records(p: &Profile, sta_start_m: f64, length_m: f64) -> Vec<Poly3> {
    let end = sta_start_m + length_m;
    let elements = p.elements();
    let mut knots = vec![sta_start_m];
    knots
        .extend(elements.iter().map(|e| e.sta_start_m).filter(|&s| s > sta_start_m + 1e-9 && s < end - 1e-9));
    let mut out: Vec<Poly3> = Vec::with_capacity(knots.len());
    for (i, &k) in knots.iter().enumerate() {
        let next = knots.get(i + 1).copied().unwrap_or(end);
        let mid = 0.5 * (k + next);
        let c = elements
            .iter()
            .find(|e| {
                e.sta_start_m <= mid
                    && mid <= e.sta_end_m
                    && e.kind == trasse_core::alignment::VerticalKind::Curve
            })
            .map(|e| 0.5 * (e.grade_end - e.grade_start) / (e.sta_end_m - e.sta_start_m))
            .unwrap_or(0.0);
        let (z_mid, g_mid) = p.evaluate(mid);
        let h = mid - k;
        let b = g_mid - 2.0 * c * h;
        let a = z_mid - b * h - c * h * h;
        let rec = Poly3 { s_m: k - sta_start_m, a, b, c, d: 0.0 };
        if let Some(prev) = out.last() {
            let ds = rec.s_m - prev.s_m;
            let (za, ga) = (prev.a + prev.b * ds + prev.c * ds * ds, prev.b + 2.0 * prev.c * ds);
            if (za - a).abs() < 1e-9 && (ga - b).abs() < 1e-12 && (prev.c - c).abs() < 1e-15 {
                continue;
            }
        }
        out.push(rec);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, TAU};
    use trasse_core::Pvi;

    #[test]
    fn hdg_is_counter_clockwise_from_east() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(azimuth_to_hdg(0.0), FRAC_PI_2), "north");
        assert!(close(azimuth_to_hdg(FRAC_PI_2), 0.0), "east");
        assert!(close(azimuth_to_hdg(std::f64::consts::PI), 1.5 * std::f64::consts::PI), "south");
        assert!(close(azimuth_to_hdg(1.5 * std::f64::consts::PI), std::f64::consts::PI), "west");
        assert!(close(azimuth_to_hdg(60f64.to_radians()), 30f64.to_radians()));
        assert!((0.0..TAU).contains(&azimuth_to_hdg(FRAC_PI_2 + 1e-17)));
    }

    #[test]
    fn crest_profile_as_polynomials() {
        // +2 % to −1 % with a 300 m curve at station 500, elevation 110 (profile.rs's
        // closed form), on a road from station 100 to 900.
        let pvi = |s, z, l| Pvi { station_m: s, elevation_m: z, curve_length_m: l, sigma_elevation_m: None };
        let p = Profile::new(vec![pvi(0.0, 100.0, 0.0), pvi(500.0, 110.0, 300.0), pvi(1000.0, 105.0, 0.0)])
            .unwrap();
        let r = elevation_records(&p, 100.0, 800.0);
        assert_eq!(r.len(), 3, "{r:?}");
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(r[0].s_m, 0.0) && close(r[0].a, 102.0) && close(r[0].b, 0.02) && r[0].c == 0.0);
        assert!(close(r[1].s_m, 250.0) && close(r[1].a, 107.0) && close(r[1].b, 0.02));
        assert!(close(r[1].c, -0.03 / 600.0), "c = (g2 − g1)/(2L): {}", r[1].c);
        assert!(close(r[2].s_m, 550.0) && close(r[2].a, 108.5) && close(r[2].b, -0.01) && r[2].c == 0.0);
        // The parabola's middle: PVI elevation − A·L/800 (A in %).
        let ds = 150.0;
        assert!(close(r[1].a + r[1].b * ds + r[1].c * ds * ds, 110.0 - 3.0 * 300.0 / 800.0));
    }

    #[test]
    fn collinear_pvis_give_one_record_and_roads_before_the_profile_get_its_grade() {
        let pvi = |s, z| Pvi { station_m: s, elevation_m: z, curve_length_m: 0.0, sigma_elevation_m: None };
        let p = Profile::new(vec![pvi(0.0, 100.0), pvi(100.0, 101.0), pvi(300.0, 103.0)]).unwrap();
        let r = elevation_records(&p, -50.0, 400.0);
        assert_eq!(r.len(), 1, "{r:?}");
        assert!((r[0].a - 99.5).abs() < 1e-9 && (r[0].b - 0.01).abs() < 1e-12);
    }

    #[test]
    fn only_collinear_lines_that_join_are_merged() {
        use trasse_core::Pose;
        let line = |e: f64, n: f64, az: f64, l: f64| Element::line(Pose::new(e, n, az), l).unwrap();
        let az = 0.3f64;
        let (u, v) = (az.sin(), az.cos());
        // 100 m, then 50 m continuing within 1e-7 rad and 0.1 mm: one line of 150 m.
        let a = line(0.0, 0.0, az, 100.0);
        let b = line(100.0 * u + 1e-4, 100.0 * v, az + 1e-7, 50.0);
        let merged = merge_collinear_lines(&[a.clone(), b.clone()]);
        assert_eq!(merged.len(), 1);
        assert_eq!((merged[0].length_m, merged[0].start), (150.0, a.start));
        // A real angle point, or a 1 mm gap, stays two lines; so does a line after an arc.
        assert_eq!(merge_collinear_lines(&[a.clone(), line(100.0 * u, 100.0 * v, az + 1e-5, 50.0)]).len(), 2);
        assert_eq!(merge_collinear_lines(&[a.clone(), line(100.0 * u + 1e-3, 100.0 * v, az, 50.0)]).len(), 2);
        let arc = Element::arc(Pose::new(0.0, 0.0, az), 10.0, 0.01).unwrap();
        assert_eq!(
            merge_collinear_lines(&[
                arc.clone(),
                line(arc.end().easting_m, arc.end().northing_m, arc.end().heading_rad, 5.0)
            ])
            .len(),
            2
        );
    }

    #[test]
    fn origin_is_the_rounded_centre_unless_already_local() {
        assert_eq!(local_origin(&[-500.0, 800.0, 0.0, 900.0]), (0.0, 0.0));
        assert_eq!(local_origin(&[513_000.0, 517_020.0, 5_403_000.0, 5_405_060.0]), (515_000.0, 5_404_000.0));
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(1e-7), "0.0000001");
    }
}
