//! The IFC 4.3 writer: one `IfcAlignment` per core alignment, its business logic
//! (`IfcAlignmentHorizontal`/`IfcAlignmentVertical` segments) and its geometry
//! (`IfcCompositeCurve`, `IfcGradientCurve` of `IfcCurveSegment`s), as
//! ISO 10303-21 text.

use crate::guid::Guids;
use crate::step::{StepWriter, Value};
use std::path::Path;
use trasse_core::alignment::ElementQuality;
use trasse_core::alignment::VerticalKind;
use trasse_core::angle::{azimuth_to_unit, wrap_pi};
use trasse_core::error::{Error, Result};
use trasse_core::{Alignment, Element, ElementKind, Pose};

/// The schema identifier written in `FILE_SCHEMA`.
pub const IFC_SCHEMA: &str = "IFC4X3_ADD2";

/// What the writer needs besides the alignments.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// CRS of the coordinates (`EPSG:25832`), written as `IfcProjectedCRS` with an
    /// `IfcMapConversion`; `None`: the first alignment's `crs`; no CRS: a local frame.
    pub crs: Option<String>,
    /// `IfcProject.Name`, e.g. the drive id (default `trasse`).
    pub project_name: Option<String>,
    /// Unix time of the header's time stamp (UTC); `None`: `SOURCE_DATE_EPOCH` if
    /// set, else now.
    pub unix_time_s: Option<i64>,
    /// The header's `FILE_NAME` name, e.g. `drive-1.ifc`; `None`: empty. Never taken
    /// from the path written to, which may be a staged temporary
    /// (`.drive-1.ifc.<pid>.staged`) and would make the file differ from run to run.
    pub file_name: Option<String>,
    /// What the profile's heights are above, written as `IfcProjectedCRS.VerticalDatum`
    /// (`EGM96 geoid`, `geoid of the GNSS receiver`, `WGS 84 ellipsoid`); `Unknown`: `$`.
    pub height_datum: trasse_core::HeightDatum,
}

/// The `IfcProjectedCRS.VerticalDatum` (an `IfcIdentifier`) of a height datum; `None`
/// when the source did not state it.
pub fn vertical_datum(d: trasse_core::HeightDatum) -> Option<&'static str> {
    match d {
        trasse_core::HeightDatum::Ellipsoidal => Some("WGS 84 ellipsoid"),
        trasse_core::HeightDatum::Orthometric => Some("geoid of the GNSS receiver"),
        trasse_core::HeightDatum::OrthometricEgm96 => Some("EGM96 geoid"),
        trasse_core::HeightDatum::Unknown => None,
    }
}

/// Writes the alignments to `path` atomically (temporary file, then rename).
pub fn write_file(path: impl AsRef<Path>, alignments: &[Alignment], options: &WriteOptions) -> Result<()> {
    let text = to_string(alignments, options)?;
    trasse_core::atomic::write_bytes_atomically(path.as_ref(), text.as_bytes())
}

/// The CRS to write: the options', else the first alignment's, checked and named by
/// [`trasse_core::crs::Crs::parse`] (`25832` is written `EPSG:25832`); an unknown or
/// non-projected CRS is an error, as in the OpenDRIVE writer, not a name a reader
/// cannot place.
pub(crate) fn crs_name(alignments: &[Alignment], options: &WriteOptions) -> Result<Option<String>> {
    match options.crs.as_deref().or_else(|| alignments.iter().find_map(|a| a.crs.as_deref())) {
        Some(name) => Ok(Some(trasse_core::crs::Crs::parse(name)?.name())),
        None => Ok(None),
    }
}

/// The false origin subtracted from grid coordinates (and restored by the
/// `IfcMapConversion`): the first alignment's start rounded to whole kilometres, so
/// that coordinates in the file stay small for viewers computing in single precision.
pub fn false_origin(alignments: &[Alignment], crs: Option<&str>) -> (f64, f64) {
    match (crs, alignments.first().and_then(|a| a.elements.first())) {
        (Some(_), Some(e)) => {
            ((e.start.easting_m / 1000.0).round() * 1000.0, (e.start.northing_m / 1000.0).round() * 1000.0)
        }
        _ => (0.0, 0.0),
    }
}

/// What the IFC writer needs of an alignment: the core model's writer checks
/// ([`Alignment::check_writable`]: elements, finite numbers, positive lengths), a
/// profile that passes [`trasse_core::Profile::new`], and parent curves IFC can
/// express: an arc needs a non-zero curvature (an `IfcCircle` of finite radius) and a
/// clothoid a changing one (a finite `IfcClothoid` constant), else the file would hold
/// `inf.` or `NaN.`.
fn check_writable(a: &Alignment) -> Result<()> {
    a.check_writable()?;
    for (i, e) in a.elements.iter().enumerate() {
        let why = match e.kind {
            ElementKind::Arc if e.curvature_start_per_m == 0.0 => {
                "an arc of curvature 0 (infinite radius) has no IfcCircle; it is a line"
            }
            ElementKind::Clothoid
                if !(e.curvature_rate_per_m2().is_finite() && e.curvature_rate_per_m2() != 0.0) =>
            {
                "a clothoid whose curvature does not change has no IfcClothoid; it is a line or an arc"
            }
            _ => continue,
        };
        return Err(Error::invalid(format!("IFC export of alignment \"{}\" element {}", a.name, i + 1), why));
    }
    if let Some(profile) = &a.profile {
        trasse_core::Profile::new(profile.pvis.clone())
            .map_err(|e| Error::invalid(format!("IFC export of alignment \"{}\"", a.name), e.to_string()))?;
    }
    Ok(())
}

/// IFC direction (counter-clockwise from the x axis = east) of an azimuth.
pub(crate) fn ifc_direction_rad(azimuth_rad: f64) -> f64 {
    wrap_pi(trasse_core::angle::azimuth_to_math_angle(azimuth_rad))
}

/// IFC signed radius (positive left, `0` = infinite) of a curvature.
fn ifc_radius_m(curvature_per_m: f64) -> f64 {
    if curvature_per_m == 0.0 {
        0.0
    } else {
        1.0 / curvature_per_m
    }
}

struct Ctx {
    w: StepWriter,
    guids: Guids,
    origin: (f64, f64),
}

impl Ctx {
    fn point2(&mut self, x: f64, y: f64) -> u64 {
        self.w.add("IFCCARTESIANPOINT", vec![Value::reals(&[x, y])])
    }
    fn dir2(&mut self, x: f64, y: f64) -> u64 {
        self.w.add("IFCDIRECTION", vec![Value::reals(&[x, y])])
    }
    fn placement2(&mut self, location: u64, dir: (f64, f64)) -> u64 {
        let d = self.dir2(dir.0, dir.1);
        self.w.add("IFCAXIS2PLACEMENT2D", vec![Value::Ref(location), Value::Ref(d)])
    }
    fn origin_placement2(&mut self) -> u64 {
        let p = self.point2(0.0, 0.0);
        self.placement2(p, (1.0, 0.0))
    }
    fn unit_line(&mut self) -> u64 {
        let p = self.point2(0.0, 0.0);
        let d = self.dir2(1.0, 0.0);
        let v = self.w.add("IFCVECTOR", vec![Value::Ref(d), Value::Real(1.0)]);
        self.w.add("IFCLINE", vec![Value::Ref(p), Value::Ref(v)])
    }
    fn curve_segment(
        &mut self,
        transition: &str,
        placement: u64,
        start: f64,
        length: f64,
        parent: u64,
    ) -> u64 {
        self.w.add(
            "IFCCURVESEGMENT",
            vec![
                Value::en(transition),
                Value::Ref(placement),
                Value::length(start),
                Value::length(length),
                Value::Ref(parent),
            ],
        )
    }
    fn guid(&mut self) -> Value {
        Value::Str(self.guids.next())
    }
    fn nest(&mut self, relating: u64, related: &[u64]) -> u64 {
        let g = self.guid();
        self.w.add(
            "IFCRELNESTS",
            vec![g, Value::Null, Value::Null, Value::Null, Value::Ref(relating), Value::refs(related)],
        )
    }
}

/// How element `a` meets element `b` (IfcTransitionCode).
fn transition(a: &Element, b: Option<&Element>) -> &'static str {
    let end = a.end();
    let (start, k_next) = match b {
        Some(b) => (b.start, b.curvature_start_per_m),
        None => (end, 0.0),
    };
    if end.distance_to(&start) > 1e-3 {
        "DISCONTINUOUS"
    } else if wrap_pi(start.heading_rad - end.heading_rad).abs() > 1e-6 {
        "CONTINUOUS"
    } else if (a.curvature_end_per_m - k_next).abs() > 1e-9 {
        "CONTSAMEGRADIENT"
    } else {
        "CONTSAMEGRADIENTSAMECURVATURE"
    }
}

/// The IFC 4.3 file of the alignments.
pub fn to_string(alignments: &[Alignment], options: &WriteOptions) -> Result<String> {
    if alignments.is_empty() {
        return Err(Error::invalid("IFC export", "no alignment to write"));
    }
    for a in alignments {
        check_writable(a)?;
    }
    let crs = crs_name(alignments, options)?;
    let project_name = options.project_name.clone().unwrap_or_else(|| "trasse".into());
    let origin = false_origin(alignments, crs.as_deref());
    let mut c = Ctx { w: StepWriter::new(), guids: Guids::new(&project_name), origin };

    // Units, context, CRS.
    let metre =
        c.w.add("IFCSIUNIT", vec![Value::Derived, Value::en("LENGTHUNIT"), Value::Null, Value::en("METRE")]);
    let radian = c.w.add(
        "IFCSIUNIT",
        vec![Value::Derived, Value::en("PLANEANGLEUNIT"), Value::Null, Value::en("RADIAN")],
    );
    let units = c.w.add("IFCUNITASSIGNMENT", vec![Value::refs(&[metre, radian])]);
    let o3 = c.w.add("IFCCARTESIANPOINT", vec![Value::reals(&[0.0, 0.0, 0.0])]);
    let wcs = c.w.add("IFCAXIS2PLACEMENT3D", vec![Value::Ref(o3), Value::Null, Value::Null]);
    let context = c.w.add(
        "IFCGEOMETRICREPRESENTATIONCONTEXT",
        vec![
            Value::Null,
            Value::str("Model"),
            Value::Int(3),
            Value::Real(1e-5),
            Value::Ref(wcs),
            Value::Null,
        ],
    );
    let axis_context = c.w.add(
        "IFCGEOMETRICREPRESENTATIONSUBCONTEXT",
        vec![
            Value::str("Axis"),
            Value::str("Model"),
            Value::Derived,
            Value::Derived,
            Value::Derived,
            Value::Derived,
            Value::Ref(context),
            Value::Null,
            Value::en("MODEL_VIEW"),
            Value::Null,
        ],
    );
    let g = c.guid();
    let project = c.w.add(
        "IFCPROJECT",
        vec![
            g,
            Value::Null,
            Value::str(&project_name),
            Value::str("road alignments recovered by trasse"),
            Value::Null,
            Value::Null,
            Value::Null,
            Value::refs(&[context]),
            Value::Ref(units),
        ],
    );
    if let Some(crs) = &crs {
        let projected = c.w.add(
            "IFCPROJECTEDCRS",
            vec![
                Value::str(crs),
                Value::Null,
                Value::Null,
                vertical_datum(options.height_datum).map_or(Value::Null, Value::str),
                Value::Null,
                Value::Null,
                Value::Ref(metre),
            ],
        );
        c.w.add(
            "IFCMAPCONVERSION",
            vec![
                Value::Ref(context),
                Value::Ref(projected),
                Value::Real(origin.0),
                Value::Real(origin.1),
                Value::Real(0.0),
                Value::Real(1.0),
                Value::Real(0.0),
                Value::Real(1.0),
            ],
        );
    }

    let mut alignment_ids = Vec::with_capacity(alignments.len());
    for a in alignments {
        alignment_ids.push(write_alignment(&mut c, a, axis_context)?);
    }
    let g = c.guid();
    c.w.add(
        "IFCRELAGGREGATES",
        vec![g, Value::Null, Value::Null, Value::Null, Value::Ref(project), Value::refs(&alignment_ids)],
    );
    let (date, time) = trasse_core::calendar::utc_date_time(
        options.unix_time_s.unwrap_or_else(trasse_core::calendar::source_date_epoch_or_now),
    );
    let app = format!("trasse {}", env!("CARGO_PKG_VERSION"));
    let file_name = options.file_name.as_deref().unwrap_or("");
    Ok(c.w.finish(file_name, &format!("{date}T{time}"), &app, IFC_SCHEMA))
}

/// One `IfcAlignment` with its layouts, representation and start station; returns its id.
fn write_alignment(c: &mut Ctx, a: &Alignment, axis_context: u64) -> Result<u64> {
    // Horizontal business logic and its composite curve, element by element.
    let mut h_segments = Vec::new();
    let mut curve_segments = Vec::new();
    for (i, e) in a.elements.iter().enumerate() {
        let ty = match e.kind {
            ElementKind::Line => "LINE",
            ElementKind::Arc => "CIRCULARARC",
            ElementKind::Clothoid => "CLOTHOID",
        };
        let (p, segment) =
            horizontal_segment(c, e.start, e.curvature_start_per_m, e.curvature_end_per_m, e.length_m, ty);
        h_segments.push(segment);
        if let Some(q) = &e.quality {
            write_quality(c, segment, q);
        }
        let placement = c.placement2(p, azimuth_to_unit(e.start.heading_rad));
        let code = transition(e, a.elements.get(i + 1));
        let seg = match e.kind {
            ElementKind::Line => {
                let line = c.unit_line();
                c.curve_segment(code, placement, 0.0, e.length_m, line)
            }
            ElementKind::Arc => {
                // IfcCircle is parameterised by arc length counter-clockwise from (R, 0);
                // a negative length runs clockwise (a right turn).
                let pos = c.origin_placement2();
                let circle = c.w.add(
                    "IFCCIRCLE",
                    vec![Value::Ref(pos), Value::Real(1.0 / e.curvature_start_per_m.abs())],
                );
                c.curve_segment(code, placement, 0.0, e.length_m * e.curvature_start_per_m.signum(), circle)
            }
            ElementKind::Clothoid => {
                // IfcClothoid: κ(t) = t / (A·|A|) at arc length t from its inflection point;
                // A·|A| = 1 / (dκ/ds), and the element starts at t = κ₁ / (dκ/ds).
                let rate = e.curvature_rate_per_m2();
                let constant = rate.signum() / rate.abs().sqrt();
                let pos = c.origin_placement2();
                let clothoid = c.w.add("IFCCLOTHOID", vec![Value::Ref(pos), Value::Real(constant)]);
                c.curve_segment(code, placement, e.curvature_start_per_m / rate, e.length_m, clothoid)
            }
        };
        curve_segments.push(seg);
    }
    // IFC 4.3 ends every layout and curve with a zero-length segment at the end point.
    let last = a.elements.last().expect("checked: alignment has elements");
    let end = last.end();
    let (p_end, segment) = horizontal_segment(c, end, 0.0, 0.0, 0.0, "LINE");
    h_segments.push(segment);
    let placement = c.placement2(p_end, azimuth_to_unit(end.heading_rad));
    let line = c.unit_line();
    curve_segments.push(c.curve_segment("DISCONTINUOUS", placement, 0.0, 0.0, line));
    let composite = c.w.add("IFCCOMPOSITECURVE", vec![Value::refs(&curve_segments), Value::en("F")]);

    let g = c.guid();
    let horizontal = c.w.add(
        "IFCALIGNMENTHORIZONTAL",
        vec![g, Value::Null, Value::Null, Value::Null, Value::Null, Value::Null, Value::Null],
    );
    c.nest(horizontal, &h_segments);
    let mut layouts = vec![horizontal];

    // Vertical business logic and gradient curve.
    let mut representations = Vec::new();
    if let Some(profile) = &a.profile {
        let mut v_segments = Vec::new();
        let mut gradient_segments = Vec::new();
        let elements = profile.elements();
        for v in &elements {
            let dist = v.sta_start_m - a.sta_start_m;
            let length = v.sta_end_m - v.sta_start_m;
            let dg = v.grade_end - v.grade_start;
            let curve = v.kind == VerticalKind::Curve && dg != 0.0;
            let (g1, g2) = (v.grade_start, v.grade_end);
            v_segments.push(vertical_segment(c, dist, length, v.elevation_start_m, (g1, g2), curve));
            let p = c.point2(dist, v.elevation_start_m);
            let g0 = v.grade_start;
            let placement = c.placement2(p, (1.0 / g0.hypot(1.0), g0 / g0.hypot(1.0)));
            let seg = if curve {
                let pos = c.origin_placement2();
                let poly = c.w.add(
                    "IFCPOLYNOMIALCURVE",
                    vec![
                        Value::Ref(pos),
                        Value::reals(&[0.0, 1.0]),
                        Value::reals(&[0.0, g0, dg / (2.0 * length)]),
                        Value::Null,
                    ],
                );
                c.curve_segment(
                    "CONTSAMEGRADIENT",
                    placement,
                    0.0,
                    parabola_length_m(g0, dg / length, length),
                    poly,
                )
            } else {
                let line = c.unit_line();
                c.curve_segment("CONTSAMEGRADIENT", placement, 0.0, length * g0.hypot(1.0), line)
            };
            gradient_segments.push(seg);
        }
        if let Some(v) = elements.last() {
            let dist = v.sta_end_m - a.sta_start_m;
            v_segments.push(vertical_segment(
                c,
                dist,
                0.0,
                v.elevation_end_m,
                (v.grade_end, v.grade_end),
                false,
            ));
            let p = c.point2(dist, v.elevation_end_m);
            let g1 = v.grade_end;
            let placement = c.placement2(p, (1.0 / g1.hypot(1.0), g1 / g1.hypot(1.0)));
            let line = c.unit_line();
            gradient_segments.push(c.curve_segment("DISCONTINUOUS", placement, 0.0, 0.0, line));
            let gradient = c.w.add(
                "IFCGRADIENTCURVE",
                vec![Value::refs(&gradient_segments), Value::en("F"), Value::Ref(composite), Value::Null],
            );
            let g = c.guid();
            let vertical = c.w.add(
                "IFCALIGNMENTVERTICAL",
                vec![g, Value::Null, Value::Null, Value::Null, Value::Null, Value::Null, Value::Null],
            );
            c.nest(vertical, &v_segments);
            layouts.push(vertical);
            representations.push(shape(c, axis_context, "FootPrint", "Curve2D", composite));
            representations.push(shape(c, axis_context, "Axis", "Curve3D", gradient));
        }
    }
    if representations.is_empty() {
        representations.push(shape(c, axis_context, "Axis", "Curve2D", composite));
    }
    let product_shape =
        c.w.add("IFCPRODUCTDEFINITIONSHAPE", vec![Value::Null, Value::Null, Value::refs(&representations)]);
    let o3 = c.w.add("IFCCARTESIANPOINT", vec![Value::reals(&[0.0, 0.0, 0.0])]);
    let rel = c.w.add("IFCAXIS2PLACEMENT3D", vec![Value::Ref(o3), Value::Null, Value::Null]);
    let local = c.w.add("IFCLOCALPLACEMENT", vec![Value::Null, Value::Ref(rel)]);
    let g = c.guid();
    let alignment = c.w.add(
        "IFCALIGNMENT",
        vec![
            g,
            Value::Null,
            Value::str(&a.name),
            Value::Null,
            Value::Null,
            Value::Ref(local),
            Value::Ref(product_shape),
            Value::en("NOTDEFINED"),
        ],
    );
    c.nest(alignment, &layouts);
    let referent = start_station_referent(c, a, composite);
    c.nest(alignment, &[referent]);
    Ok(alignment)
}

/// `IfcReferent` of the start station (`Pset_Stationing.Station`) at distance 0.
fn start_station_referent(c: &mut Ctx, a: &Alignment, composite: u64) -> u64 {
    let first = &a.elements[0];
    let distance = c.w.add(
        "IFCPOINTBYDISTANCEEXPRESSION",
        vec![Value::length(0.0), Value::Null, Value::Null, Value::Null, Value::Ref(composite)],
    );
    let linear = c.w.add("IFCAXIS2PLACEMENTLINEAR", vec![Value::Ref(distance), Value::Null, Value::Null]);
    let (e0, n0) = c.origin;
    let p = c.w.add(
        "IFCCARTESIANPOINT",
        vec![Value::reals(&[first.start.easting_m - e0, first.start.northing_m - n0, 0.0])],
    );
    let z = c.w.add("IFCDIRECTION", vec![Value::reals(&[0.0, 0.0, 1.0])]);
    let (dx, dy) = azimuth_to_unit(first.start.heading_rad);
    let x = c.w.add("IFCDIRECTION", vec![Value::reals(&[dx, dy, 0.0])]);
    let cartesian = c.w.add("IFCAXIS2PLACEMENT3D", vec![Value::Ref(p), Value::Ref(z), Value::Ref(x)]);
    let placement =
        c.w.add("IFCLINEARPLACEMENT", vec![Value::Null, Value::Ref(linear), Value::Ref(cartesian)]);
    let g = c.guid();
    let referent = c.w.add(
        "IFCREFERENT",
        vec![
            g,
            Value::Null,
            Value::Str(format!("{:.3}", a.sta_start_m)),
            Value::Null,
            Value::Null,
            Value::Ref(placement),
            Value::Null,
            Value::en("STATION"),
        ],
    );
    let station = c.w.add(
        "IFCPROPERTYSINGLEVALUE",
        vec![Value::str("Station"), Value::Null, Value::length(a.sta_start_m), Value::Null],
    );
    let g = c.guid();
    let pset = c.w.add(
        "IFCPROPERTYSET",
        vec![g, Value::Null, Value::str("Pset_Stationing"), Value::Null, Value::refs(&[station])],
    );
    let g = c.guid();
    c.w.add(
        "IFCRELDEFINESBYPROPERTIES",
        vec![g, Value::Null, Value::Null, Value::Null, Value::refs(&[referent]), Value::Ref(pset)],
    );
    referent
}

/// Property names of the quality set ([`crate::QUALITY_PSET`]).
pub mod quality_names {
    /// 1σ of the radius (arcs) or of the end radius (clothoids), m.
    pub const SIGMA_RADIUS: &str = "SigmaRadius";
    /// 1σ of the element length, m.
    pub const SIGMA_LENGTH: &str = "SigmaLength";
    /// 1σ of the start position, m.
    pub const SIGMA_POSITION: &str = "SigmaPosition";
    /// RMS of the position residuals of the fitted points, m.
    pub const RESIDUAL_RMS: &str = "ResidualRms";
    /// Number of observed points fitted.
    pub const POINTS: &str = "Points";
    /// Design-check verdict (`ok`, or what failed).
    pub const DESIGN_CHECK: &str = "DesignCheck";
}

/// The fit quality of a recovered element as a property set on its segment.
fn write_quality(c: &mut Ctx, segment: u64, q: &ElementQuality) {
    use quality_names as n;
    let mut props = Vec::new();
    for (name, v) in [
        (n::SIGMA_RADIUS, q.sigma_radius_m),
        (n::SIGMA_LENGTH, q.sigma_length_m),
        (n::SIGMA_POSITION, q.sigma_position_m),
        (n::RESIDUAL_RMS, q.residual_rms_m),
    ] {
        if let Some(v) = v.filter(|v| v.is_finite()) {
            props.push(property(c, name, Value::length(v)));
        }
    }
    if let Some(p) = q.points {
        let count = Value::Typed("IFCCOUNTMEASURE".into(), Box::new(Value::Int(p as i64)));
        props.push(property(c, n::POINTS, count));
    }
    if let Some(d) = &q.design_check {
        props.push(property(c, n::DESIGN_CHECK, Value::Typed("IFCLABEL".into(), Box::new(Value::str(d)))));
    }
    if props.is_empty() {
        return;
    }
    let g = c.guid();
    let pset = c.w.add(
        "IFCPROPERTYSET",
        vec![g, Value::Null, Value::str(crate::QUALITY_PSET), Value::Null, Value::refs(&props)],
    );
    let g = c.guid();
    c.w.add(
        "IFCRELDEFINESBYPROPERTIES",
        vec![g, Value::Null, Value::Null, Value::Null, Value::refs(&[segment]), Value::Ref(pset)],
    );
}

fn property(c: &mut Ctx, name: &str, value: Value) -> u64 {
    c.w.add("IFCPROPERTYSINGLEVALUE", vec![Value::str(name), Value::Null, value, Value::Null])
}

/// An `IfcAlignmentSegment` with its `IfcAlignmentHorizontalSegment` starting at
/// `start`; returns the start point's id (shared with the curve segment) and the
/// segment's.
fn horizontal_segment(c: &mut Ctx, start: Pose, k1: f64, k2: f64, length_m: f64, ty: &str) -> (u64, u64) {
    let (e0, n0) = c.origin;
    let p = c.point2(start.easting_m - e0, start.northing_m - n0);
    let params = c.w.add(
        "IFCALIGNMENTHORIZONTALSEGMENT",
        vec![
            Value::Null,
            Value::Null,
            Value::Ref(p),
            Value::Real(ifc_direction_rad(start.heading_rad)),
            Value::Real(ifc_radius_m(k1)),
            Value::Real(ifc_radius_m(k2)),
            Value::Real(length_m),
            Value::Null,
            Value::en(ty),
        ],
    );
    (p, alignment_segment(c, params))
}

/// An `IfcAlignmentSegment` with its `IfcAlignmentVerticalSegment`: a constant
/// gradient, or (`curve`) a parabolic arc from grade `g.0` to `g.1`.
fn vertical_segment(c: &mut Ctx, dist_m: f64, length_m: f64, z_m: f64, g: (f64, f64), curve: bool) -> u64 {
    let params = c.w.add(
        "IFCALIGNMENTVERTICALSEGMENT",
        vec![
            Value::Null,
            Value::Null,
            Value::Real(dist_m),
            Value::Real(length_m),
            Value::Real(z_m),
            Value::Real(g.0),
            Value::Real(g.1),
            if curve { Value::Real(length_m / (g.1 - g.0)) } else { Value::Null },
            Value::en(if curve { "PARABOLICARC" } else { "CONSTANTGRADIENT" }),
        ],
    );
    alignment_segment(c, params)
}

fn alignment_segment(c: &mut Ctx, params: u64) -> u64 {
    let g = c.guid();
    c.w.add(
        "IFCALIGNMENTSEGMENT",
        vec![
            g,
            Value::Null,
            Value::Null,
            Value::Null,
            Value::Null,
            Value::Null,
            Value::Null,
            Value::Ref(params),
        ],
    )
}

fn shape(c: &mut Ctx, context: u64, identifier: &str, ty: &str, item: u64) -> u64 {
    c.w.add(
        "IFCSHAPEREPRESENTATION",
        vec![Value::Ref(context), Value::str(identifier), Value::str(ty), Value::refs(&[item])],
    )
}

/// Arc length of `z = g·x + r·x²/2` over `0 ≤ x ≤ l`, m (closed form of
/// ∫√(1 + (g + r·x)²) dx).
pub(crate) fn parabola_length_m(g: f64, r: f64, l: f64) -> f64 {
    if r.abs() < 1e-15 {
        return l * g.hypot(1.0);
    }
    let f = |u: f64| 0.5 * (u * u.hypot(1.0) + u.asinh());
    (f(g + r * l) - f(g)) / r
}

/// trasse's own evaluation of the alignments every `spacing_m` (and at each end), as
/// CSV `alignment,distance_m,station_m,easting_m,northing_m,heading_rad,elevation_m`
/// (elevation empty without a profile): what an independent reader of the IFC file
/// (ifcopenshell in `.ci/checks/ifc.sh`) must reproduce from the file's curves.
/// `distance_m` is the distance along the alignment from its start, the parameter of
/// the `IfcCompositeCurve` and `IfcGradientCurve`.
pub fn check_points_csv(alignments: &[Alignment], spacing_m: f64) -> String {
    let mut out =
        String::from("alignment,distance_m,station_m,easting_m,northing_m,heading_rad,elevation_m\n");
    for a in alignments {
        let name = a.name.replace([',', '\n', '"'], "_");
        for s in a.sample(spacing_m) {
            let z =
                a.profile.as_ref().map(|p| format!("{:?}", p.evaluate(s.station_m).0)).unwrap_or_default();
            out.push_str(&format!(
                "{name},{:?},{:?},{:?},{:?},{:?},{z}\n",
                s.station_m - a.sta_start_m,
                s.station_m,
                s.pose.easting_m,
                s.pose.northing_m,
                s.pose.heading_rad
            ));
        }
    }
    out
}
