//! Reading one `Line`, `Curve` or `Spiral` into a core [`Element`].
//!
//! Positions and directions come from the points (`Start`, `End`, `Center`, `PI`),
//! which every file states consistently; the redundant attributes (`dir*`, `length`
//! of lines and curves, `radius` of curves, `chord`, `constant`) are only checked
//! against them. A spiral's curvature comes from `radiusStart`/`radiusEnd`/`rot`, its
//! length from `length`, and the end point the core model predicts is checked against
//! the file's `End`.

use crate::dom::Node;
use crate::quality::read_quality;
use crate::read::Ctx;
use std::f64::consts::{FRAC_PI_2, TAU};
use trasse_core::alignment::Rotation;
use trasse_core::angle::{azimuth_of, wrap_pi};
use trasse_core::error::{Error, Result};
use trasse_core::{Element, Pose};

/// Attribute/geometry disagreements below this are rounding, m.
const ATTR_TOLERANCE_M: f64 = 1e-3;
/// A clothoid whose predicted end misses the file's `End` by more is reported, m.
pub const SPIRAL_END_WARN_M: f64 = 0.01;
/// …and by more than this (or 1 % of its length, if larger) is an error, m: the file's
/// spiral is then not the clothoid its attributes describe.
pub const SPIRAL_END_ERROR_M: f64 = 0.5;

/// Largest disagreements of the file's direction attributes with the geometry under
/// three conventions, to tell the user which one the file really uses.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct DirectionStats {
    /// Direction attributes compared.
    pub count: usize,
    /// Largest |difference| under the XSD convention (counter-clockwise from north), rad.
    pub max_xsd_rad: f64,
    /// …under counter-clockwise from east (the mathematical / IFC convention), rad.
    pub max_east_rad: f64,
    /// …under clockwise from north (a plain azimuth), rad.
    pub max_azimuth_rad: f64,
}

impl DirectionStats {
    /// The summary warning, when the attributes do not follow the XSD.
    pub fn summary(&self) -> Option<String> {
        if self.count == 0 || self.max_xsd_rad <= 1e-3 {
            return None;
        }
        let (east, az) = (self.max_east_rad, self.max_azimuth_rad);
        let fits = if east <= 1e-3 {
            "they fit directions counter-clockwise from EAST (the IFC/mathematical convention)".to_owned()
        } else if az <= 1e-3 {
            "they fit azimuths clockwise from north".to_owned()
        } else {
            "they fit no known convention".to_owned()
        };
        Some(format!(
            "{} direction attributes (dir, dirStart, dirEnd) disagree with the element points by up to {:.3}° \
             when read as the XSD says (counter-clockwise from north); {fits}; they are ignored and directions \
             come from the points",
            self.count,
            self.max_xsd_rad.to_degrees()
        ))
    }
}

/// Reads one child of `CoordGeom`; `None` for children that carry no element
/// (`Feature`) or elements skipped with a warning (zero length).
pub(crate) fn read_element(
    ctx: &mut Ctx<'_>,
    node: &Node,
    prev: Option<&Element>,
) -> Result<Option<Element>> {
    // What no road has is refused before anything is computed from it.
    let scale = ctx.units.linear_m;
    for (attr, max) in [
        ("length", trasse_core::alignment::MAX_ELEMENT_LENGTH_M),
        ("radius", trasse_core::alignment::MAX_RADIUS_M),
    ] {
        if let Some(v) = ctx.num(node, attr)?.filter(|v| v.is_finite() && (v * scale).abs() > max) {
            return Err(Error::parse(
                ctx.loc(node),
                format!("{attr} at most {max} m on <{}> (no road element is larger)", node.name),
                Some(format!("{v}")),
            ));
        }
    }
    let element = match node.name.as_str() {
        "Line" => read_line(ctx, node)?,
        "Curve" => read_curve(ctx, node)?,
        "Spiral" => read_spiral(ctx, node, prev)?,
        "Feature" => return Ok(None),
        other => {
            return Err(Error::parse(
                ctx.loc(node),
                "a Line, Curve or Spiral in CoordGeom (the only horizontal elements trasse models)",
                Some(format!("unsupported element <{other}>")),
            ))
        }
    };
    if let Some(e) = &element {
        if let Some(why) = trasse_core::alignment::extent_problem(
            e.length_m,
            e.radius_m(),
            e.start.easting_m,
            e.start.northing_m,
        ) {
            return Err(Error::parse(ctx.loc(node), format!("a road element on <{}>", node.name), Some(why)));
        }
    }
    Ok(element.map(|mut e| {
        e.quality = read_quality(node);
        e
    }))
}

/// The `rot` attribute.
fn rotation(ctx: &Ctx<'_>, node: &Node) -> Result<Rotation> {
    match node.attr("rot").map(str::trim) {
        Some("cw") => Ok(Rotation::Cw),
        Some("ccw") => Ok(Rotation::Ccw),
        other => Err(Error::parse(
            ctx.loc(node),
            format!("rot=\"cw\" or rot=\"ccw\" on <{}>", node.name),
            Some(other.map(|s| format!("\"{s}\"")).unwrap_or_else(|| "none".into())),
        )),
    }
}

/// Sign of curvature for a rotation: left (counter-clockwise) is positive.
fn sign(rot: Rotation) -> f64 {
    match rot {
        Rotation::Ccw => 1.0,
        Rotation::Cw => -1.0,
    }
}

/// Compares a direction attribute (file units) with the geometric azimuth.
fn check_direction(ctx: &mut Ctx<'_>, node: &Node, attr: &str, azimuth_rad: f64) -> Result<()> {
    let Some(d) = ctx.num(node, attr)? else { return Ok(()) };
    if !d.is_finite() {
        return Ok(());
    }
    let d = ctx.units.direction.to_rad(d);
    let s = &mut ctx.directions;
    s.count += 1;
    s.max_xsd_rad = s.max_xsd_rad.max(wrap_pi(azimuth_rad + d).abs());
    s.max_east_rad = s.max_east_rad.max(wrap_pi(azimuth_rad - (FRAC_PI_2 - d)).abs());
    s.max_azimuth_rad = s.max_azimuth_rad.max(wrap_pi(azimuth_rad - d).abs());
    Ok(())
}

/// Warns when a length-like attribute disagrees with the geometry.
fn check_length(ctx: &mut Ctx<'_>, node: &Node, attr: &str, geometric_m: f64) -> Result<()> {
    if let Some(v) = ctx.num(node, attr)? {
        let v = v * ctx.units.linear_m;
        if (v - geometric_m).abs() > ATTR_TOLERANCE_M {
            ctx.warn(
                node,
                format!(
                    "<{}> {attr}={v} disagrees with its points ({geometric_m:.4} m): points used",
                    node.name
                ),
            );
        }
    }
    Ok(())
}

fn read_line(ctx: &mut Ctx<'_>, node: &Node) -> Result<Option<Element>> {
    let (e0, n0) = ctx.req_point(node, "Start")?;
    let (e1, n1) = ctx.req_point(node, "End")?;
    let length_m = (e1 - e0).hypot(n1 - n0);
    if length_m < 1e-9 {
        ctx.warn(node, "Line of zero length skipped");
        return Ok(None);
    }
    let heading = azimuth_of(e1 - e0, n1 - n0);
    check_length(ctx, node, "length", length_m)?;
    check_direction(ctx, node, "dir", heading)?;
    Element::line(Pose::new(e0, n0, heading), length_m).map(Some).map_err(|e| located(ctx, node, e))
}

fn read_curve(ctx: &mut Ctx<'_>, node: &Node) -> Result<Option<Element>> {
    let rot = rotation(ctx, node)?;
    let start = ctx.req_point(node, "Start")?;
    let end = ctx.req_point(node, "End")?;
    let radius_attr =
        ctx.num(node, "radius")?.map(|r| r.abs() * ctx.units.linear_m).filter(|r| r.is_finite());
    let length_attr = ctx.num(node, "length")?.map(|l| l * ctx.units.linear_m);
    let centre = match ctx.point(node, "Center")? {
        Some(c) => c,
        None => {
            let Some(r) = radius_attr.filter(|r| *r > 0.0) else {
                return Err(Error::parse(
                    ctx.loc(node),
                    "a <Center> point or a radius attribute on <Curve>",
                    Some("neither".into()),
                ));
            };
            centre_from_radius(start, end, r, rot, length_attr).ok_or_else(|| {
                Error::invalid(
                    format!("Curve at {}", ctx.loc(node)),
                    format!("radius {r} m is shorter than half the chord"),
                )
            })?
        }
    };
    let (rs_e, rs_n) = (start.0 - centre.0, start.1 - centre.1);
    let (re_e, re_n) = (end.0 - centre.0, end.1 - centre.1);
    let r = rs_e.hypot(rs_n);
    if r < 1e-6 {
        return Err(Error::invalid(format!("Curve at {}", ctx.loc(node)), "Start coincides with Center"));
    }
    if let Some(ra) = radius_attr {
        if (ra - r).abs() > ATTR_TOLERANCE_M {
            ctx.warn(
                node,
                format!("<Curve> radius={ra} disagrees with |Start − Center| = {r:.4} m: points used"),
            );
        }
    }
    if (re_e.hypot(re_n) - r).abs() > ATTR_TOLERANCE_M {
        ctx.warn(node, format!("<Curve> End is {:.4} m from Center but Start is {r:.4} m", re_e.hypot(re_n)));
    }
    // Angles of the radii in the mathematical sense (counter-clockwise from east).
    let (phi_s, phi_e) = (rs_n.atan2(rs_e), re_n.atan2(re_e));
    let mut sweep = match rot {
        Rotation::Ccw => (phi_e - phi_s).rem_euclid(TAU),
        Rotation::Cw => (phi_s - phi_e).rem_euclid(TAU),
    };
    if sweep < 1e-12 && length_attr.is_some_and(|l| l > r) {
        sweep = TAU; // a full circle: Start = End
    }
    let length_m = r * sweep;
    if length_m < 1e-9 {
        ctx.warn(node, "Curve of zero length skipped");
        return Ok(None);
    }
    check_length(ctx, node, "length", length_m)?;
    // The tangent is the radius turned by +90° (left turn) or −90° (right turn).
    let (te, tn) = match rot {
        Rotation::Ccw => (-rs_n, rs_e),
        Rotation::Cw => (rs_n, -rs_e),
    };
    let heading = azimuth_of(te, tn);
    let element = Element::arc(Pose::new(start.0, start.1, heading), length_m, sign(rot) / r)
        .map_err(|e| located(ctx, node, e))?;
    check_direction(ctx, node, "dirStart", heading)?;
    check_direction(ctx, node, "dirEnd", element.end().heading_rad)?;
    Ok(Some(element))
}

/// The centre of a circle of radius `r` through `start` and `end` for a curve turning
/// `rot`; the major arc when the stated length exceeds half the circumference.
fn centre_from_radius(
    start: (f64, f64),
    end: (f64, f64),
    r: f64,
    rot: Rotation,
    length_m: Option<f64>,
) -> Option<(f64, f64)> {
    let (de, dn) = (end.0 - start.0, end.1 - start.1);
    let half = 0.5 * de.hypot(dn);
    if half > r || half == 0.0 {
        return None;
    }
    let h = (r * r - half * half).sqrt();
    // Unit left normal of the chord (E, N): (−dN, dE)/|d|.
    let (le, ln) = (-dn / (2.0 * half), de / (2.0 * half));
    let major = length_m.is_some_and(|l| l > std::f64::consts::PI * r);
    // For a left turn on the minor arc the centre lies left of the chord.
    let side = sign(rot) * if major { -1.0 } else { 1.0 };
    let (me, mn) = (start.0 + 0.5 * de, start.1 + 0.5 * dn);
    Some((me + side * h * le, mn + side * h * ln))
}

/// Curvature for a spiral radius attribute: `INF` (or `0`, as IFC writes it) is zero.
fn spiral_curvature(ctx: &mut Ctx<'_>, node: &Node, attr: &str, rot: Rotation) -> Result<f64> {
    let r = ctx.req_num(node, attr)? * ctx.units.linear_m;
    if r.is_infinite() {
        return Ok(0.0);
    }
    if r == 0.0 {
        ctx.warn(node, format!("<Spiral> {attr}=0 read as INF (a tangent end)"));
        return Ok(0.0);
    }
    if r < 0.0 {
        return Err(Error::parse(
            ctx.loc(node),
            format!("{attr} > 0 or INF on <Spiral> (the turn sense is rot)"),
            Some(format!("{r}")),
        ));
    }
    Ok(sign(rot) / r)
}

fn read_spiral(ctx: &mut Ctx<'_>, node: &Node, prev: Option<&Element>) -> Result<Option<Element>> {
    let spi_type = node.attr("spiType").map(str::trim).unwrap_or("");
    if !spi_type.eq_ignore_ascii_case("clothoid") {
        return Err(Error::parse(
            ctx.loc(node),
            "spiType=\"clothoid\" (the only spiral trasse models)",
            Some(if spi_type.is_empty() { "no spiType".into() } else { format!("spiType=\"{spi_type}\"") }),
        ));
    }
    let rot = rotation(ctx, node)?;
    let length_m = ctx.req_num(node, "length")? * ctx.units.linear_m;
    if !(length_m.is_finite() && length_m > 0.0) {
        return Err(Error::parse(ctx.loc(node), "length > 0 on <Spiral>", Some(format!("{length_m}"))));
    }
    let k0 = spiral_curvature(ctx, node, "radiusStart", rot)?;
    let k1 = spiral_curvature(ctx, node, "radiusEnd", rot)?;
    let start = ctx.req_point(node, "Start")?;
    let end = ctx.req_point(node, "End")?;
    let heading = match ctx.point(node, "PI")? {
        // The PI is on the start tangent: the start direction is Start → PI.
        Some(pi) if (pi.0 - start.0).hypot(pi.1 - start.1) > 1e-6 => {
            azimuth_of(pi.0 - start.0, pi.1 - start.1)
        }
        _ => match prev {
            Some(p) if p.end().distance_to(&Pose::new(start.0, start.1, 0.0)) < SPIRAL_END_WARN_M => {
                ctx.warn(node, "<Spiral> without a usable PI: start direction taken from the element before");
                p.end().heading_rad
            }
            _ => {
                return Err(Error::parse(
                    ctx.loc(node),
                    "a <PI> point on <Spiral> (its start direction)",
                    Some("none, and no joining element before it".into()),
                ))
            }
        },
    };
    let pose = Pose::new(start.0, start.1, heading);
    let element = if k0 == k1 {
        ctx.warn(node, "<Spiral> with equal start and end radius read as a line or arc");
        if k0 == 0.0 {
            Element::line(pose, length_m)
        } else {
            Element::arc(pose, length_m, k0)
        }
    } else {
        Element::clothoid(pose, length_m, k0, k1)
    }
    .map_err(|e| located(ctx, node, e))?;
    let predicted = element.end();
    let miss = predicted.distance_to(&Pose::new(end.0, end.1, 0.0));
    if miss > SPIRAL_END_ERROR_M.max(0.01 * length_m) {
        return Err(Error::invalid(
            format!("Spiral at {}", ctx.loc(node)),
            format!(
                "the clothoid of length {length_m} m from radius {} to {} ({:?}) ends {miss:.3} m from the file's \
                 End point: the file's spiral is not that clothoid",
                element.radius_start_m(),
                element.radius_end_m(),
                rot
            ),
        ));
    }
    if miss > SPIRAL_END_WARN_M {
        ctx.warn(
            node,
            format!("<Spiral>: the clothoid its attributes define ends {miss:.4} m from its End point"),
        );
    }
    if let (Some(a), Some(model_a)) = (ctx.num(node, "constant")?, element.clothoid_parameter_m()) {
        let a = a * ctx.units.linear_m;
        if ((a - model_a) / model_a).abs() > 1e-3 {
            ctx.warn(node, format!("<Spiral> constant={a} but √(L/|Δκ|) = {model_a:.4} m"));
        }
    }
    check_direction(ctx, node, "dirStart", heading)?;
    check_direction(ctx, node, "dirEnd", predicted.heading_rad)?;
    ctx.spiral_end_misses_m.push(miss);
    Ok(Some(element))
}

/// Adds the element's location to a core validation error.
fn located(ctx: &Ctx<'_>, node: &Node, e: Error) -> Error {
    Error::invalid(format!("<{}> at {}", node.name, ctx.loc(node)), e.to_string())
}
