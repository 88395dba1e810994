//! The LandXML 1.2 writer (valid against the official `LandXML-1.2.xsd`).
//!
//! Numbers are written in Rust's shortest round-trip form, so reading the file back
//! gives the model's `f64` values bit for bit where they are stored directly (points,
//! radii, lengths). Directions (`dir`, `dirStart`, `dirEnd`) are redundant and
//! follow the XSD: decimal degrees counter-clockwise from north.

use crate::quality::{quality_properties, QUALITY_FEATURE_CODE, QUALITY_FEATURE_NAME};
use crate::units::azimuth_to_direction_deg;
use quick_xml::events::{BytesDecl, BytesText, Event};
use quick_xml::Writer;
use std::io;
use std::path::Path;
use trasse_core::error::{Error, Result};
use trasse_core::{Alignment, Element, ElementKind, Profile};

/// The LandXML 1.2 namespace.
pub const LANDXML_NS: &str = "http://www.landxml.org/schema/LandXML-1.2";

/// What the writer needs besides the alignments.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// CRS of the coordinates (`EPSG:25832`); `None`: the first alignment's `crs`.
    pub crs: Option<String>,
    /// `Alignments@name`, e.g. the drive id.
    pub collection_name: Option<String>,
    /// Unix time of the `date`/`time` stamp (UTC); `None`: `SOURCE_DATE_EPOCH` if set,
    /// else now (so that reproducible builds can pin it).
    pub unix_time_s: Option<i64>,
    /// What the profile's elevations are above (`CoordinateSystem@verticalDatum`).
    pub height_datum: trasse_core::HeightDatum,
    /// `Alignment@desc` of each alignment, by index (none where missing or empty).
    pub descriptions: Vec<String>,
}

/// `CoordinateSystem@verticalDatum` for a datum (the XSD leaves the text free).
pub fn vertical_datum_text(d: trasse_core::HeightDatum) -> &'static str {
    match d {
        trasse_core::HeightDatum::Orthometric => {
            "orthometric: geoid of the GNSS receiver (GGA altitude above mean sea level)"
        }
        trasse_core::HeightDatum::OrthometricEgm96 => "orthometric: EGM96 geoid",
        trasse_core::HeightDatum::Ellipsoidal => "ellipsoidal: WGS 84 ellipsoid",
        trasse_core::HeightDatum::Unknown => "unknown: heights as the input gave them",
    }
}

/// Writes the alignments to `path` atomically (temporary file, then rename).
pub fn write_file(path: impl AsRef<Path>, alignments: &[Alignment], options: &WriteOptions) -> Result<()> {
    let text = to_string(alignments, options)?;
    trasse_core::atomic::write_bytes_atomically(path.as_ref(), text.as_bytes())
}

/// The LandXML 1.2 document of the alignments.
pub fn to_string(alignments: &[Alignment], options: &WriteOptions) -> Result<String> {
    if alignments.is_empty() {
        return Err(Error::invalid("LandXML export", "no alignment to write"));
    }
    for a in alignments {
        a.check_writable()?;
    }
    let (date, time) = trasse_core::calendar::utc_date_time(
        options.unix_time_s.unwrap_or_else(trasse_core::calendar::source_date_epoch_or_now),
    );
    let crs = options.crs.clone().or_else(|| alignments.iter().find_map(|a| a.crs.clone()));
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    let io_err = |e: io::Error| Error::invalid("LandXML export", e.to_string());
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))).map_err(io_err)?;
    w.create_element("LandXML")
        .with_attributes([
            ("xmlns", LANDXML_NS),
            ("xmlns:xsi", "http://www.w3.org/2001/XMLSchema-instance"),
            ("xsi:schemaLocation", "http://www.landxml.org/schema/LandXML-1.2 http://www.landxml.org/schema/LandXML-1.2/LandXML-1.2.xsd"),
            ("version", "1.2"),
            ("date", date.as_str()),
            ("time", time.as_str()),
        ])
        .write_inner_content(|w| {
            w.create_element("Units").write_inner_content(|w| {
                w.create_element("Metric")
                    .with_attributes([
                        ("areaUnit", "squareMeter"),
                        ("linearUnit", "meter"),
                        ("volumeUnit", "cubicMeter"),
                        ("temperatureUnit", "celsius"),
                        ("pressureUnit", "HPA"),
                        ("angularUnit", "decimal degrees"),
                        ("directionUnit", "decimal degrees"),
                    ])
                    .write_empty()?;
                Ok(())
            })?;
            if let Some(crs) = &crs {
                let mut cs = w.create_element("CoordinateSystem").with_attribute(("name", crs.as_str()));
                if let Some(code) = epsg_code(crs) {
                    cs = cs.with_attribute(("epsgCode", code));
                }
                cs = cs.with_attribute(("verticalDatum", vertical_datum_text(options.height_datum)));
                cs.write_empty()?;
            }
            w.create_element("Application")
                .with_attributes([
                    ("name", "trasse"),
                    ("manufacturer", "trasse"),
                    ("version", env!("CARGO_PKG_VERSION")),
                    ("desc", "road design elements recovered from survey-van logs"),
                ])
                .write_empty()?;
            let mut el = w.create_element("Alignments");
            if let Some(n) = &options.collection_name {
                el = el.with_attribute(("name", n.as_str()));
            }
            el.write_inner_content(|w| {
                for (i, (a, name)) in alignments.iter().zip(unique_names(alignments)).enumerate() {
                    let desc = options.descriptions.get(i).map(String::as_str).filter(|d| !d.is_empty());
                    write_alignment(w, a, &name, desc)?;
                }
                Ok(())
            })?;
            Ok(())
        })
        .map_err(io_err)?;
    let mut bytes = w.into_inner();
    bytes.push(b'\n');
    Ok(String::from_utf8(bytes).expect("the writer emits UTF-8"))
}

/// `Alignment@name` must be unique within `Alignments` (XSD `uAlnName`): repeated
/// names get a `-2`, `-3`, … suffix.
fn unique_names(alignments: &[Alignment]) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(alignments.len());
    for a in alignments {
        let base = if a.name.is_empty() { "alignment".to_owned() } else { a.name.clone() };
        let mut name = base.clone();
        let mut n = 1;
        while out.contains(&name) {
            n += 1;
            name = format!("{base}-{n}");
        }
        out.push(name);
    }
    out
}

/// The code of an `EPSG:nnnn` CRS.
fn epsg_code(crs: &str) -> Option<&str> {
    let (auth, code) = crs.split_once(':')?;
    (auth.trim().eq_ignore_ascii_case("EPSG") && code.trim().chars().all(|c| c.is_ascii_digit()))
        .then(|| code.trim())
}

/// A number as `xs:double`: shortest round-trip decimal, `INF` for infinity.
pub(crate) fn num(v: f64) -> String {
    if v.is_infinite() {
        if v > 0.0 { "INF" } else { "-INF" }.to_owned()
    } else {
        format!("{v}")
    }
}

/// A point as LandXML text: northing first.
fn point_text(easting_m: f64, northing_m: f64) -> String {
    format!("{} {}", num(northing_m), num(easting_m))
}

/// Writes `<name>N E</name>`.
fn write_point<W: io::Write>(w: &mut Writer<W>, name: &str, e: f64, n: f64) -> io::Result<()> {
    w.create_element(name).write_text_content(BytesText::new(&point_text(e, n)))?;
    Ok(())
}

fn write_alignment<W: io::Write>(
    w: &mut Writer<W>,
    a: &Alignment,
    name: &str,
    desc: Option<&str>,
) -> io::Result<()> {
    let (length, sta) = (num(a.length_m()), num(a.sta_start_m));
    let mut el = w.create_element("Alignment").with_attributes([
        ("name", name),
        ("length", length.as_str()),
        ("staStart", sta.as_str()),
    ]);
    if let Some(d) = desc {
        el = el.with_attribute(("desc", d));
    }
    el.write_inner_content(|w| {
        w.create_element("CoordGeom").write_inner_content(|w| {
            let mut station = a.sta_start_m;
            for e in &a.elements {
                for part in split_at_inflection(e) {
                    write_element(w, &part, station)?;
                    station += part.length_m;
                }
            }
            Ok(())
        })?;
        if let Some(p) = &a.profile {
            write_profile(w, p, name)?;
        }
        Ok(())
    })?;
    Ok(())
}

/// A clothoid whose curvature changes sign cannot be one LandXML `Spiral` (one `rot`,
/// positive radii): it is split at κ = 0 into two spirals. Other elements pass as is.
fn split_at_inflection(e: &Element) -> Vec<Element> {
    let (k0, k1) = (e.curvature_start_per_m, e.curvature_end_per_m);
    if e.kind != ElementKind::Clothoid || k0 * k1 >= 0.0 {
        return vec![e.clone()];
    }
    let s0 = -k0 / e.curvature_rate_per_m2();
    let mut first = e.clone();
    first.length_m = s0;
    first.curvature_end_per_m = 0.0;
    let mut second = e.clone();
    second.start = e.pose_at(s0);
    second.length_m = e.length_m - s0;
    second.curvature_start_per_m = 0.0;
    vec![first, second]
}

fn write_element<W: io::Write>(w: &mut Writer<W>, e: &Element, station_m: f64) -> io::Result<()> {
    let start = e.start;
    let end = e.end();
    let (len, sta) = (num(e.length_m), num(station_m));
    let dir_start = num(azimuth_to_direction_deg(start.heading_rad));
    let dir_end = num(azimuth_to_direction_deg(end.heading_rad));
    let quality = e.quality.as_ref().map(quality_properties).unwrap_or_default();
    let rot = if e.curvature_start_per_m + e.curvature_end_per_m > 0.0 { "ccw" } else { "cw" };
    let write_quality = |w: &mut Writer<W>| -> io::Result<()> {
        if quality.is_empty() {
            return Ok(());
        }
        w.create_element("Feature")
            .with_attributes([("name", QUALITY_FEATURE_NAME), ("code", QUALITY_FEATURE_CODE)])
            .write_inner_content(|w| {
                for (label, value) in &quality {
                    w.create_element("Property")
                        .with_attributes([("label", *label), ("value", value.as_str())])
                        .write_empty()?;
                }
                Ok(())
            })?;
        Ok(())
    };
    match e.kind {
        ElementKind::Line => {
            w.create_element("Line")
                .with_attributes([
                    ("dir", dir_start.as_str()),
                    ("length", len.as_str()),
                    ("staStart", sta.as_str()),
                ])
                .write_inner_content(|w| {
                    write_point(w, "Start", start.easting_m, start.northing_m)?;
                    write_point(w, "End", end.easting_m, end.northing_m)?;
                    write_quality(w)
                })?;
        }
        ElementKind::Arc => {
            let radius = num(1.0 / e.curvature_start_per_m.abs());
            let chord = num(start.distance_to(&end));
            let (ce, cn) = e.arc_centre().expect("an arc has a centre");
            w.create_element("Curve")
                .with_attributes([
                    ("rot", rot),
                    ("crvType", "arc"),
                    ("radius", radius.as_str()),
                    ("length", len.as_str()),
                    ("chord", chord.as_str()),
                    ("dirStart", dir_start.as_str()),
                    ("dirEnd", dir_end.as_str()),
                    ("staStart", sta.as_str()),
                ])
                .write_inner_content(|w| {
                    write_point(w, "Start", start.easting_m, start.northing_m)?;
                    write_point(w, "Center", ce, cn)?;
                    write_point(w, "End", end.easting_m, end.northing_m)?;
                    if let Some((pe, pn)) = proper_pi(e) {
                        write_point(w, "PI", pe, pn)?;
                    }
                    write_quality(w)
                })?;
        }
        ElementKind::Clothoid => {
            let (rs, re) = (num(e.radius_start_m()), num(e.radius_end_m()));
            let a = num(e.clothoid_parameter_m().expect("a clothoid has a parameter"));
            // The PI is required; when the tangents do not meet ahead (parallel ends of
            // an S-shaped spiral) a point on the start tangent keeps the start direction.
            let (pe, pn) = proper_pi(e).unwrap_or_else(|| {
                let (se, sn) = trasse_core::angle::azimuth_to_unit(start.heading_rad);
                (start.easting_m + 0.5 * e.length_m * se, start.northing_m + 0.5 * e.length_m * sn)
            });
            w.create_element("Spiral")
                .with_attributes([
                    ("spiType", "clothoid"),
                    ("length", len.as_str()),
                    ("radiusStart", rs.as_str()),
                    ("radiusEnd", re.as_str()),
                    ("rot", rot),
                    ("constant", a.as_str()),
                    ("dirStart", dir_start.as_str()),
                    ("dirEnd", dir_end.as_str()),
                    ("staStart", sta.as_str()),
                ])
                .write_inner_content(|w| {
                    write_point(w, "Start", start.easting_m, start.northing_m)?;
                    write_point(w, "PI", pe, pn)?;
                    write_point(w, "End", end.easting_m, end.northing_m)?;
                    write_quality(w)
                })?;
        }
    }
    Ok(())
}

/// The intersection of the start and end tangents when it lies ahead of the start
/// and behind the end (so the element turns less than π).
fn proper_pi(e: &Element) -> Option<(f64, f64)> {
    let (pe, pn) = e.tangent_intersection()?;
    let (s, t) = (e.start, e.end());
    let (us, vs) = trasse_core::angle::azimuth_to_unit(s.heading_rad);
    let (ut, vt) = trasse_core::angle::azimuth_to_unit(t.heading_rad);
    let ahead = (pe - s.easting_m) * us + (pn - s.northing_m) * vs;
    let behind = (t.easting_m - pe) * ut + (t.northing_m - pn) * vt;
    (ahead > 1e-9 && behind > 1e-9).then_some((pe, pn))
}

fn write_profile<W: io::Write>(w: &mut Writer<W>, p: &Profile, name: &str) -> io::Result<()> {
    w.create_element("Profile").write_inner_content(|w| {
        w.create_element("ProfAlign").with_attribute(("name", name)).write_inner_content(|w| {
            let last = p.pvis.len() - 1;
            for (i, pvi) in p.pvis.iter().enumerate() {
                let text = format!("{} {}", num(pvi.station_m), num(pvi.elevation_m));
                if pvi.curve_length_m > 0.0 && i > 0 && i < last {
                    let l = num(pvi.curve_length_m);
                    w.create_element("ParaCurve")
                        .with_attribute(("length", l.as_str()))
                        .write_text_content(BytesText::new(&text))?;
                } else {
                    w.create_element("PVI").write_text_content(BytesText::new(&text))?;
                }
            }
            Ok(())
        })?;
        Ok(())
    })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_epsg() {
        assert_eq!(num(f64::INFINITY), "INF");
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(1e-7), "0.0000001");
        assert_eq!(epsg_code("EPSG:25832"), Some("25832"));
        assert_eq!(epsg_code("+proj=utm"), None);
    }
}
