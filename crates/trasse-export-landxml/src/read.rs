//! The LandXML reader: `Alignments/Alignment/CoordGeom` (and `Profile`) into core
//! [`Alignment`]s, trusting the geometry (points) over redundant attributes.

use crate::dom::{Node, Source};
use crate::geometry::{self, DirectionStats};
use crate::profile::read_profile;
use crate::units::Units;
use std::collections::HashMap;
use std::path::Path;
use trasse_core::error::{Error, Location, Result};
use trasse_core::Alignment;

/// What the reader noticed besides the alignments: the file's LandXML version and
/// warnings (`file:line: what`) about attributes that disagree with the geometry,
/// skipped elements and similar.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadReport {
    /// The root's `version` attribute (`1.1`, `1.2`, …).
    pub version: Option<String>,
    /// Human-readable warnings, each starting with `file:line:`.
    pub warnings: Vec<String>,
    /// Number of clothoids read.
    pub spirals: usize,
    /// Largest distance between a clothoid's end as the core model computes it from
    /// the file's start point, direction, radii and length, and the file's `End`, m.
    pub max_spiral_end_miss_m: f64,
}

/// Reads every alignment of a LandXML file (1.0–1.2, InfraModel).
pub fn read_file(path: impl AsRef<Path>) -> Result<Vec<Alignment>> {
    read_file_with_report(path).map(|(a, _)| a)
}

/// Reads every alignment of a LandXML file, with the reader's warnings.
pub fn read_file_with_report(path: impl AsRef<Path>) -> Result<(Vec<Alignment>, ReadReport)> {
    let path = path.as_ref();
    let bytes = trasse_core::input::read_input(path, trasse_core::input::InputKind::Alignment)?;
    read_bytes_with_report(&bytes, Some(path))
}

/// Reads every alignment of a LandXML document given as text.
pub fn read_str(text: &str) -> Result<Vec<Alignment>> {
    read_str_with_report(text, None).map(|(a, _)| a)
}

/// Reads a LandXML document given as text; `path` only names it in errors and warnings.
pub fn read_str_with_report(text: &str, path: Option<&Path>) -> Result<(Vec<Alignment>, ReadReport)> {
    // Offsets are byte offsets of the given text (after a leading BOM, if any).
    let (text, shift) = match text.strip_prefix('\u{feff}') {
        Some(rest) => (rest, 3),
        None => (text, 0),
    };
    read_source(&Source::new(path, text.to_owned(), Some(shift)))
}

/// Reads a LandXML document from raw file bytes (BOM and declared encoding honoured).
pub fn read_bytes_with_report(bytes: &[u8], path: Option<&Path>) -> Result<(Vec<Alignment>, ReadReport)> {
    read_source(&Source::from_bytes(path, bytes)?)
}

/// Reading state shared by the element readers.
pub(crate) struct Ctx<'a> {
    /// The document.
    pub src: &'a Source,
    /// Declared units.
    pub units: Units,
    /// `CgPoint`s by name, for `pntRef` (northing, easting as in the file).
    cg_points: HashMap<String, String>,
    /// Warnings so far.
    pub warnings: Vec<String>,
    /// Direction attributes against the geometry.
    pub directions: DirectionStats,
    /// End-point misses of the clothoids read, m.
    pub spiral_end_misses_m: Vec<f64>,
}

impl Ctx<'_> {
    /// Where a node starts.
    pub fn loc(&self, node: &Node) -> Location {
        self.src.location(node.offset)
    }

    /// Records a warning at a node.
    pub fn warn(&mut self, node: &Node, what: impl AsRef<str>) {
        let w = format!("{}: {}", self.loc(node), what.as_ref());
        self.warnings.push(w);
    }

    /// A numeric attribute; `INF`/`-INF` in any case (and `Infinity`) read as ±∞.
    pub fn num(&self, node: &Node, attr: &str) -> Result<Option<f64>> {
        let Some(raw) = node.attr(attr) else { return Ok(None) };
        parse_number(raw).map(Some).ok_or_else(|| {
            Error::parse(
                self.loc(node),
                format!("a number in attribute {attr} of <{}>", node.name),
                Some(format!("\"{raw}\"")),
            )
        })
    }

    /// A numeric attribute the element cannot do without.
    pub fn req_num(&self, node: &Node, attr: &str) -> Result<f64> {
        self.num(node, attr)?.ok_or_else(|| {
            Error::parse(self.loc(node), format!("attribute {attr} on <{}>", node.name), Some("none".into()))
        })
    }

    /// The numbers of a point-like element's text (or of the `CgPoint` its `pntRef` names).
    pub fn numbers(&self, node: &Node, want: usize) -> Result<Vec<f64>> {
        let mut text = node.text.trim();
        if text.is_empty() {
            if let Some(r) = node.attr("pntRef") {
                text = self.cg_points.get(r).map(|s| s.trim()).ok_or_else(|| {
                    Error::parse(self.loc(node), format!("a CgPoint named \"{r}\" (pntRef)"), None)
                })?;
            }
        }
        let values: Option<Vec<f64>> = text.split_whitespace().map(parse_number).collect();
        match values {
            Some(v) if v.len() >= want && v.iter().take(want).all(|x| x.is_finite()) => Ok(v),
            _ => Err(Error::parse(
                self.loc(node),
                format!("{want} or more finite numbers in <{}>", node.name),
                Some(format!("\"{}\"", shorten(text))),
            )),
        }
    }

    /// A child point (`Start`, `End`, `Center`, `PI`) as (easting, northing) in metres:
    /// LandXML writes northing first.
    pub fn point(&self, parent: &Node, name: &str) -> Result<Option<(f64, f64)>> {
        let Some(p) = parent.child(name) else { return Ok(None) };
        let v = self.numbers(p, 2)?;
        let (e, n) = (v[1] * self.units.linear_m, v[0] * self.units.linear_m);
        let max = trasse_core::alignment::MAX_COORDINATE_M;
        if !(e.abs() <= max && n.abs() <= max) {
            return Err(Error::parse(
                self.loc(p),
                format!("coordinates within ±{max} m in <{name}> (no CRS has larger ones)"),
                Some(format!("\"{}\"", shorten(p.text.trim()))),
            ));
        }
        Ok(Some((e, n)))
    }

    /// A child point the element cannot do without.
    pub fn req_point(&self, parent: &Node, name: &str) -> Result<(f64, f64)> {
        self.point(parent, name)?.ok_or_else(|| {
            Error::parse(
                self.loc(parent),
                format!("a <{name}> point in <{}>", parent.name),
                Some("none".into()),
            )
        })
    }
}

/// Parses an `xs:double`, accepting `INF` in any letter case.
pub(crate) fn parse_number(raw: &str) -> Option<f64> {
    let s = raw.trim();
    let lower = s.to_ascii_lowercase();
    match lower.as_str() {
        "inf" | "+inf" | "infinity" | "+infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        "nan" => None,
        _ => s.parse().ok(),
    }
}

/// At most 40 characters of a text, for error messages.
fn shorten(s: &str) -> String {
    if s.chars().count() <= 40 {
        s.to_owned()
    } else {
        format!("{}…", s.chars().take(40).collect::<String>())
    }
}

/// The whole document.
fn read_source(src: &Source) -> Result<(Vec<Alignment>, ReadReport)> {
    let root = src.parse()?;
    if root.name != "LandXML" {
        return Err(Error::parse(
            src.location(root.offset),
            "a <LandXML> root element",
            Some(format!("<{}>", root.name)),
        ));
    }
    let mut warnings = Vec::new();
    let units = Units::read(root.child("Units"), src, &mut warnings)?;
    let crs = root
        .child("CoordinateSystem")
        .and_then(|c| c.attr("epsgCode"))
        .map(str::trim)
        .filter(|c| !c.is_empty())
        .map(|c| format!("EPSG:{c}"));
    let mut points = Vec::new();
    root.descendants("CgPoint", &mut points);
    let cg_points =
        points.iter().filter_map(|p| p.attr("name").map(|n| (n.to_owned(), p.text.clone()))).collect();
    let mut ctx = Ctx {
        src,
        units,
        cg_points,
        warnings,
        directions: DirectionStats::default(),
        spiral_end_misses_m: Vec::new(),
    };
    let mut nodes = Vec::new();
    root.descendants("Alignment", &mut nodes);
    let mut alignments = Vec::new();
    for (i, node) in nodes.iter().enumerate() {
        if let Some(mut a) = read_alignment(&mut ctx, node, i)? {
            a.crs = crs.clone();
            alignments.push(a);
        }
    }
    let mut warnings = ctx.warnings;
    if let Some(w) = ctx.directions.summary() {
        warnings.push(format!("{}: {w}", src.location(root.offset)));
    }
    let report = ReadReport {
        version: root.attr("version").map(str::to_owned),
        warnings,
        spirals: ctx.spiral_end_misses_m.len(),
        max_spiral_end_miss_m: ctx.spiral_end_misses_m.iter().copied().fold(0.0, f64::max),
    };
    Ok((alignments, report))
}

/// One `Alignment`; `None` (with a warning) when it has no horizontal geometry.
fn read_alignment(ctx: &mut Ctx<'_>, node: &Node, index: usize) -> Result<Option<Alignment>> {
    let name = match node.attr("name") {
        Some(n) => n.to_owned(),
        None => {
            ctx.warn(node, "Alignment without a name: called \"alignment-N\"");
            format!("alignment-{}", index + 1)
        }
    };
    let sta_start_m = match ctx.num(node, "staStart")? {
        Some(s) if (s * ctx.units.linear_m).abs() <= trasse_core::alignment::MAX_COORDINATE_M => {
            s * ctx.units.linear_m
        }
        Some(s) if s.is_finite() => {
            return Err(Error::parse(
                ctx.loc(node),
                format!("a staStart within ±{} m", trasse_core::alignment::MAX_COORDINATE_M),
                Some(format!("{s:e}")),
            ))
        }
        Some(_) => return Err(Error::parse(ctx.loc(node), "a finite staStart", None)),
        None => {
            ctx.warn(node, format!("Alignment \"{name}\" has no staStart: 0 assumed"));
            0.0
        }
    };
    let Some(coord_geom) = node.child("CoordGeom") else {
        ctx.warn(node, format!("Alignment \"{name}\" has no CoordGeom: skipped"));
        return Ok(None);
    };
    let mut elements = Vec::new();
    let mut offsets = Vec::new();
    let mut station_m = sta_start_m;
    let mut largest_station_jump: (f64, usize) = (0.0, 0);
    if coord_geom.children.len() > trasse_core::alignment::MAX_ELEMENTS {
        return Err(Error::parse(
            ctx.loc(coord_geom),
            format!("at most {} elements in <CoordGeom>", trasse_core::alignment::MAX_ELEMENTS),
            Some(coord_geom.children.len().to_string()),
        ));
    }
    for child in &coord_geom.children {
        let prev = elements.last();
        let Some(element) = geometry::read_element(ctx, child, prev)? else { continue };
        if let Some(s) = ctx.num(child, "staStart")? {
            let jump = s * ctx.units.linear_m - station_m;
            if jump.abs() > largest_station_jump.0.abs() {
                largest_station_jump = (jump, child.offset);
            }
        }
        station_m += element.length_m;
        elements.push(element);
        offsets.push(child.offset);
    }
    if elements.is_empty() {
        ctx.warn(node, format!("Alignment \"{name}\" has no Line, Curve or Spiral: skipped"));
        return Ok(None);
    }
    if largest_station_jump.0.abs() > 1e-3 {
        let at = ctx.src.location(largest_station_jump.1);
        ctx.warnings.push(format!(
            "{at}: element staStart differs by {:.4} m from the sum of the lengths before it (alignment \
             \"{name}\"); stations follow the lengths",
            largest_station_jump.0
        ));
    }
    let length_m: f64 = elements.iter().map(|e| e.length_m).sum();
    if let Some(l) = ctx.num(node, "length")? {
        let l = l * ctx.units.linear_m;
        if (l - length_m).abs() > 1e-3 {
            ctx.warn(
                node,
                format!("Alignment \"{name}\" length={l} but its elements add up to {length_m:.4} m; the elements are used"),
            );
        }
    }
    let mut alignment = Alignment { name, crs: None, sta_start_m, elements, profile: None };
    warn_joints(ctx, &alignment, &offsets);
    alignment.profile = read_profile(ctx, node, &alignment.name)?;
    Ok(Some(alignment))
}

/// Warns at the element with the largest gap (> 1 cm) and the one with the largest
/// kink (> 1e-4 rad) to the element before it: designs may have them on purpose
/// (Mainbruecke `A1` turns 41° between two lines), but a simulator driving the
/// alignment should know.
fn warn_joints(ctx: &mut Ctx<'_>, a: &Alignment, offsets: &[usize]) {
    let (mut gap, mut kink) = ((0.0f64, 0usize), (0.0f64, 0usize));
    for (i, w) in a.elements.windows(2).enumerate() {
        let end = w[0].end();
        let g = end.distance_to(&w[1].start);
        let k = trasse_core::angle::wrap_pi(w[1].start.heading_rad - end.heading_rad).abs();
        if g > gap.0 {
            gap = (g, i + 1);
        }
        if k > kink.0 {
            kink = (k, i + 1);
        }
    }
    if gap.0 > 0.01 {
        let at = ctx.src.location(offsets[gap.1]);
        ctx.warnings.push(format!(
            "{at}: element starts {:.4} m from the end of the one before (alignment \"{}\")",
            gap.0, a.name
        ));
    }
    if kink.0 > 1e-4 {
        let at = ctx.src.location(offsets[kink.1]);
        ctx.warnings.push(format!(
            "{at}: element starts with a direction {:.5}° off the end of the one before (alignment \"{}\")",
            kink.0.to_degrees(),
            a.name
        ));
    }
}
