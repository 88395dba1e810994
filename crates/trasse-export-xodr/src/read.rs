//! A reader of what the writer writes: `header/offset`, and per `road` its `planView`
//! (`line`, `arc`, `spiral`), `elevationProfile` and start station, back into core
//! alignments in grid coordinates. Round-trip tests evaluate the result against the
//! alignments that were written.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::path::Path;
use trasse_core::error::{Error, Location, Result};
use trasse_core::{Alignment, Element, ElementKind, Pose};

/// One `elevation` record: `z(ds) = a + b·ds + c·ds² + d·ds³`, `ds = s − s_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElevationPoly {
    /// Where the record starts, m along the road.
    pub s_m: f64,
    /// Elevation at `s_m`, m.
    pub a: f64,
    /// Grade at `s_m`.
    pub b: f64,
    /// Quadratic coefficient, 1/m.
    pub c: f64,
    /// Cubic coefficient, 1/m².
    pub d: f64,
}

/// One OpenDRIVE `road` as read back.
#[derive(Debug, Clone, PartialEq)]
pub struct XodrRoad {
    /// `road@id`.
    pub id: String,
    /// The plan view as an alignment in grid coordinates (the header's offset added),
    /// its start station from `userData code="trasse:staStart"` (else 0); no profile.
    pub alignment: Alignment,
    /// `road@length`, m.
    pub length_m: f64,
    /// The elevation records in `s` order (the header's offset `z` added to `a`).
    pub elevation: Vec<ElevationPoly>,
}

impl XodrRoad {
    /// Elevation at `s_m` along the road (the record holding it), `None` without records.
    pub fn elevation_at(&self, s_m: f64) -> Option<f64> {
        let i = self.elevation.partition_point(|r| r.s_m <= s_m).saturating_sub(1);
        let r = self.elevation.get(i)?;
        let ds = s_m - r.s_m;
        Some(r.a + ds * (r.b + ds * (r.c + ds * r.d)))
    }
}

/// An OpenDRIVE file as read back.
#[derive(Debug, Clone, PartialEq)]
pub struct XodrFile {
    /// `header@revMajor`, `header@revMinor`.
    pub revision: (u32, u32),
    /// `header/geoReference` text (a PROJ string), when present.
    pub geo_reference: Option<String>,
    /// `header/offset` `x`, `y`, `z`, m (zeros when absent), added to every coordinate.
    pub offset_m: (f64, f64, f64),
    /// The roads in file order.
    pub roads: Vec<XodrRoad>,
}

/// Reads an OpenDRIVE file written by [`crate::write_file`].
pub fn read_file(path: impl AsRef<Path>) -> Result<XodrFile> {
    let path = path.as_ref();
    // Only a regular file within the alignment size limit (never /dev/zero or a pipe).
    let bytes = trasse_core::input::read_input(path, trasse_core::input::InputKind::Alignment)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        Error::invalid(format!("{} (byte {at})", path.display()), "expected UTF-8 text")
    })?;
    read_str(&text, Some(path))
}

/// What the reader collects of the road being read.
struct RoadBuilder {
    id: String,
    name: String,
    length_m: f64,
    sta_start_m: f64,
    /// `(s, x, y, hdg, length, byte offset)` of the open `geometry`.
    geometry: Option<(f64, f64, f64, f64, f64, usize)>,
    /// `(s, local start pose, length, kind, k0, k1, byte offset)` per geometry.
    elements: Vec<(f64, Pose, f64, ElementKind, f64, f64, usize)>,
    elevation: Vec<ElevationPoly>,
}

/// Reads OpenDRIVE text; `path` only names the file in errors.
pub fn read_str(text: &str, path: Option<&Path>) -> Result<XodrFile> {
    let line_of = |offset: usize| Location {
        path: path.map(Path::to_path_buf),
        line: Some(text[..offset.min(text.len())].matches('\n').count() as u64 + 1),
        byte_offset: Some(offset as u64),
    };
    let mut reader = Reader::from_str(text);
    let mut file =
        XodrFile { revision: (0, 0), geo_reference: None, offset_m: (0.0, 0.0, 0.0), roads: Vec::new() };
    let mut roads: Vec<RoadBuilder> = Vec::new();
    let mut road: Option<RoadBuilder> = None;
    let mut in_geo_reference = false;
    let mut seen_root = false;
    loop {
        let offset = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            Error::parse(line_of(reader.error_position() as usize), "well-formed XML", Some(e.to_string()))
        })?;
        let attr = |e: &BytesStart<'_>, name: &str| -> Result<Option<String>> {
            for a in e.attributes() {
                let a = a.map_err(|err| {
                    Error::parse(line_of(offset), "well-formed attributes", Some(err.to_string()))
                })?;
                if a.key.local_name().as_ref() == name {
                    let v = a.normalized_value(quick_xml::XmlVersion::Implicit1_0).map_err(|err| {
                        Error::parse(line_of(offset), "an attribute value", Some(err.to_string()))
                    })?;
                    return Ok(Some(v.into_owned()));
                }
            }
            Ok(None)
        };
        let number = |e: &BytesStart<'_>, name: &str| -> Result<f64> {
            let tag = e.local_name().as_ref().to_owned();
            let v = attr(e, name)?
                .ok_or_else(|| Error::parse(line_of(offset), format!("attribute {name} of <{tag}>"), None))?;
            v.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                Error::parse(
                    line_of(offset),
                    format!("a finite number in {tag}@{name}"),
                    Some(format!("\"{v}\"")),
                )
            })
        };
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let name = e.local_name();
                match name.as_ref() {
                    "OpenDRIVE" => seen_root = true,
                    _ if !seen_root => {
                        return Err(Error::parse(
                            line_of(offset),
                            "an <OpenDRIVE> root element",
                            Some(format!("<{}>", name.as_ref())),
                        ))
                    }
                    "header" => {
                        file.revision = (number(e, "revMajor")? as u32, number(e, "revMinor")? as u32);
                    }
                    "geoReference" => in_geo_reference = matches!(event, Event::Start(_)),
                    "offset" if road.is_none() => {
                        let hdg = number(e, "hdg")?;
                        if hdg != 0.0 {
                            return Err(Error::parse(
                                line_of(offset),
                                "an offset without rotation (hdg=\"0\")",
                                Some(format!("hdg=\"{hdg}\"")),
                            ));
                        }
                        file.offset_m = (number(e, "x")?, number(e, "y")?, number(e, "z")?);
                    }
                    "road" => {
                        road = Some(RoadBuilder {
                            id: attr(e, "id")?.unwrap_or_default(),
                            name: attr(e, "name")?.unwrap_or_default(),
                            length_m: number(e, "length")?,
                            sta_start_m: 0.0,
                            geometry: None,
                            elements: Vec::new(),
                            elevation: Vec::new(),
                        });
                    }
                    "geometry" => {
                        let r = road.as_mut().ok_or_else(|| {
                            Error::parse(line_of(offset), "<geometry> inside a <road>", None)
                        })?;
                        r.geometry = Some((
                            number(e, "s")?,
                            number(e, "x")?,
                            number(e, "y")?,
                            number(e, "hdg")?,
                            number(e, "length")?,
                            offset,
                        ));
                    }
                    kind @ ("line" | "arc" | "spiral" | "poly3" | "paramPoly3") => {
                        let Some(r) = road.as_mut() else { continue };
                        let Some((s, x, y, hdg, length, _)) = r.geometry.take() else {
                            return Err(Error::parse(
                                line_of(offset),
                                "<geometry> around the plan-view element",
                                None,
                            ));
                        };
                        let (kind, k0, k1) = match kind {
                            "line" => (ElementKind::Line, 0.0, 0.0),
                            "arc" => {
                                let k = number(e, "curvature")?;
                                (ElementKind::Arc, k, k)
                            }
                            "spiral" => {
                                (ElementKind::Clothoid, number(e, "curvStart")?, number(e, "curvEnd")?)
                            }
                            other => {
                                return Err(Error::parse(
                                    line_of(offset),
                                    "a <line>, <arc> or <spiral> geometry",
                                    Some(format!("<{other}> (not supported)")),
                                ))
                            }
                        };
                        r.elements.push((
                            s,
                            Pose::new(x, y, trasse_core::angle::azimuth_to_math_angle(hdg)),
                            length,
                            kind,
                            k0,
                            k1,
                            offset,
                        ));
                    }
                    "elevation" => {
                        if let Some(r) = road.as_mut() {
                            r.elevation.push(ElevationPoly {
                                s_m: number(e, "s")?,
                                a: number(e, "a")?,
                                b: number(e, "b")?,
                                c: number(e, "c")?,
                                d: number(e, "d")?,
                            });
                        }
                    }
                    "userData" => {
                        if let Some(r) = road.as_mut() {
                            if attr(e, "code")?.as_deref() == Some(crate::STA_START_CODE) {
                                r.sta_start_m = number(e, "value")?;
                            }
                        }
                    }
                    _ => {}
                }
            }
            Event::CData(t) if in_geo_reference => {
                file.geo_reference = Some(t.xml10_content().trim().to_owned());
            }
            Event::Text(t) if in_geo_reference => {
                let t = t.xml10_content().trim().to_owned();
                if !t.is_empty() {
                    file.geo_reference = Some(t);
                }
            }
            Event::End(ref e) => match e.local_name().as_ref() {
                "geoReference" => in_geo_reference = false,
                "road" => roads.extend(road.take()),
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    if !seen_root {
        return Err(Error::parse(line_of(0), "an <OpenDRIVE> root element", Some("no element".into())));
    }
    let (ox, oy, oz) = file.offset_m;
    for r in roads {
        if r.elements.is_empty() {
            return Err(Error::invalid(
                format!("{} road {}", path.map(|p| p.display().to_string()).unwrap_or_default(), r.id),
                "has no <line>, <arc> or <spiral> geometry",
            ));
        }
        let mut elements = Vec::with_capacity(r.elements.len());
        let mut s_end = 0.0;
        for (s, start, length, kind, k0, k1, at) in r.elements {
            // Stations come from the lengths, so each geometry must start where the
            // ones before end (1 µm: the writer's sums are exact to far less).
            if (s - s_end).abs() > 1e-6 {
                return Err(Error::parse(
                    line_of(at),
                    format!("geometry@s = {s_end} (the sum of the lengths before it)"),
                    Some(s.to_string()),
                ));
            }
            s_end += length;
            let start = Pose::new(start.easting_m + ox, start.northing_m + oy, start.heading_rad);
            let e = Element::new(kind, start, length, k0, k1)
                .map_err(|err| Error::parse(line_of(at), "a valid geometry", Some(err.to_string())))?;
            elements.push(e);
        }
        let alignment =
            Alignment { name: r.name, crs: None, sta_start_m: r.sta_start_m, elements, profile: None };
        let elevation = r.elevation.into_iter().map(|e| ElevationPoly { a: e.a + oz, ..e }).collect();
        file.roads.push(XodrRoad { id: r.id, alignment, length_m: r.length_m, elevation });
    }
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_line_and_what_was_expected() {
        let text = "<OpenDRIVE>\n<header revMajor=\"1\" revMinor=\"8\"/>\n<road id=\"1\" length=\"10\" junction=\"-1\">\n<planView>\n<geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><paramPoly3 aU=\"0\"/></geometry>\n</planView></road></OpenDRIVE>";
        let e = read_str(text, Some(Path::new("bad.xodr"))).unwrap_err().to_string();
        assert!(e.contains("bad.xodr:5") && e.contains("paramPoly3"), "{e}");
        let e = read_str(&text.replace("hdg=\"0\"", "hdg=\"north\""), Some(Path::new("bad.xodr")))
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.xodr:5") && e.contains("geometry@hdg") && e.contains("north"), "{e}");
        let gap = text.replace("<paramPoly3 aU=\"0\"/>", "<line/>").replace("s=\"0\" x=", "s=\"2\" x=");
        let e = read_str(&gap, Some(Path::new("gap.xodr"))).unwrap_err().to_string();
        assert!(e.contains("gap.xodr:5") && e.contains("geometry@s"), "{e}");
        let e = read_str("<LandXML/>", None).unwrap_err().to_string();
        assert!(e.contains("OpenDRIVE"), "{e}");
    }
}
