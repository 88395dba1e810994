//! The IFC 4.3 reader: the business logic of every `IfcAlignment`
//! (`IfcAlignmentHorizontal` segments, and `IfcAlignmentVertical` when present) into
//! core [`Alignment`]s, placed in the grid frame by the file's `IfcMapConversion`.

use crate::step::{self, Entity, StepFile, Value};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use trasse_core::alignment::ElementQuality;
use trasse_core::angle::normalize_azimuth;
use trasse_core::error::{Error, Location, Result};
use trasse_core::{Alignment, Element, Pose, Profile, Pvi};

/// What the reader noticed besides the alignments.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadReport {
    /// `FILE_SCHEMA` of the file, e.g. `IFC4X3_ADD2`.
    pub schema: Option<String>,
    /// Human-readable warnings, each starting with `file:line:`.
    pub warnings: Vec<String>,
    /// The `IfcProjectedCRS` name, when the file has one.
    pub crs: Option<String>,
}

/// Reads every alignment of an IFC 4.3 file.
pub fn read_file(path: impl AsRef<Path>) -> Result<Vec<Alignment>> {
    read_file_with_report(path).map(|(a, _)| a)
}

/// Reads every alignment of an IFC 4.3 file, with the reader's warnings.
pub fn read_file_with_report(path: impl AsRef<Path>) -> Result<(Vec<Alignment>, ReadReport)> {
    let path = path.as_ref();
    let bytes = trasse_core::input::read_input(path, trasse_core::input::InputKind::Alignment)?;
    let text = String::from_utf8_lossy(&bytes);
    read_str_with_report(&text, Some(path))
}

/// Reads an IFC document given as text; `path` only names it in errors and warnings.
pub fn read_str_with_report(text: &str, path: Option<&Path>) -> Result<(Vec<Alignment>, ReadReport)> {
    let file = step::parse(text, path)?;
    // Property sets by object (IfcRelDefinesByProperties), for stationing and quality.
    let mut psets: HashMap<u64, Vec<u64>> = HashMap::new();
    for (_, rel) in file.of_type("IFCRELDEFINESBYPROPERTIES") {
        let Some(pset) = rel.args.get(5).and_then(Value::as_ref_id) else { continue };
        for object in
            rel.args.get(4).and_then(Value::as_list).unwrap_or(&[]).iter().filter_map(Value::as_ref_id)
        {
            psets.entry(object).or_default().push(pset);
        }
    }
    Reader { file: &file, path: path.map(Path::to_path_buf), warnings: Vec::new(), psets }.read()
}

/// Grid placement of the file's local coordinates (`IfcMapConversion`).
#[derive(Debug, Clone, Copy)]
struct MapConversion {
    eastings_m: f64,
    northings_m: f64,
    height_m: f64,
    /// cos and sin of the rotation of the local x axis from grid east.
    cos: f64,
    sin: f64,
    scale: f64,
}

impl MapConversion {
    const IDENTITY: MapConversion =
        MapConversion { eastings_m: 0.0, northings_m: 0.0, height_m: 0.0, cos: 1.0, sin: 0.0, scale: 1.0 };

    fn grid(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        (
            self.eastings_m + self.scale * (self.cos * x_m - self.sin * y_m),
            self.northings_m + self.scale * (self.sin * x_m + self.cos * y_m),
        )
    }
}

struct Reader<'a> {
    file: &'a StepFile,
    path: Option<PathBuf>,
    warnings: Vec<String>,
    psets: HashMap<u64, Vec<u64>>,
}

/// Length and angle unit factors (to metres and radians).
#[derive(Debug, Clone, Copy)]
struct Units {
    length_m: f64,
    angle_rad: f64,
}

impl<'a> Reader<'a> {
    fn loc(&self, e: &Entity) -> Location {
        Location { path: self.path.clone(), line: Some(e.line), byte_offset: None }
    }

    fn err(&self, id: u64, what: &str, found: Option<String>) -> Error {
        match self.file.entities.get(&id) {
            Some(e) => Error::parse(self.loc(e), format!("#{id} {}: {what}", e.ty), found),
            None => Error::parse(
                Location { path: self.path.clone(), line: None, byte_offset: None },
                format!("an entity instance #{id} ({what})"),
                Some("none".into()),
            ),
        }
    }

    fn warn(&mut self, id: u64, what: String) {
        let at = match self.file.entities.get(&id) {
            Some(e) => format!("{}: #{id} {}", self.loc(e), e.ty),
            None => format!(
                "{}: #{id}",
                self.path.as_deref().map(|p| p.display().to_string()).unwrap_or_default()
            ),
        };
        self.warnings.push(format!("{at}: {what}"));
    }

    fn entity(&self, id: u64, ty: &[&str]) -> Result<&'a Entity> {
        match self.file.entities.get(&id) {
            Some(e) if ty.is_empty() || ty.contains(&e.ty.as_str()) => Ok(e),
            Some(e) => Err(self.err(id, &format!("an instance of {}", ty.join(" or ")), Some(e.ty.clone()))),
            None => Err(self.err(id, &format!("a reference to {}", ty.join(" or ")), None)),
        }
    }

    fn arg(&self, id: u64, e: &'a Entity, k: usize, what: &str) -> Result<&'a Value> {
        e.args.get(k).ok_or_else(|| {
            self.err(id, &format!("{what} (parameter {})", k + 1), Some("too few parameters".into()))
        })
    }

    fn num(&self, id: u64, e: &'a Entity, k: usize, what: &str) -> Result<f64> {
        let v = self.arg(id, e, k, what)?;
        match v.as_f64() {
            Some(x) if x.is_finite() => Ok(x),
            _ => Err(self.err(
                id,
                &format!("a number for {what} (parameter {})", k + 1),
                Some(format!("{v:?}")),
            )),
        }
    }

    fn opt_num(&self, id: u64, e: &'a Entity, k: usize, what: &str) -> Result<Option<f64>> {
        match e.args.get(k) {
            None | Some(Value::Null) => Ok(None),
            Some(_) => self.num(id, e, k, what).map(Some),
        }
    }

    fn reference(&self, id: u64, e: &'a Entity, k: usize, what: &str) -> Result<u64> {
        let v = self.arg(id, e, k, what)?;
        v.as_ref_id().ok_or_else(|| {
            self.err(id, &format!("a reference for {what} (parameter {})", k + 1), Some(format!("{v:?}")))
        })
    }

    /// `related` of every `IfcRelNests` by relating object, in file order.
    fn nests(&self) -> HashMap<u64, Vec<u64>> {
        let mut out: HashMap<u64, Vec<u64>> = HashMap::new();
        for (_, e) in self.file.of_type("IFCRELNESTS") {
            if let (Some(relating), Some(list)) =
                (e.args.get(4).and_then(Value::as_ref_id), e.args.get(5).and_then(Value::as_list))
            {
                out.entry(relating).or_default().extend(list.iter().filter_map(Value::as_ref_id));
            }
        }
        out
    }

    fn units(&self) -> Result<Units> {
        let mut units = Units { length_m: 1.0, angle_rad: 1.0 };
        let Some((_, assignment)) = self.file.of_type("IFCUNITASSIGNMENT").into_iter().next() else {
            return Ok(units);
        };
        let list = assignment.args.first().and_then(Value::as_list).unwrap_or(&[]);
        for id in list.iter().filter_map(Value::as_ref_id) {
            let Some(u) = self.file.entities.get(&id) else { continue };
            let kind = u.args.get(1).and_then(Value::as_enum).unwrap_or("");
            let factor = match u.ty.as_str() {
                "IFCSIUNIT" => {
                    let prefix = match u.args.get(2).and_then(Value::as_enum) {
                        None => 1.0,
                        Some("MILLI") => 1e-3,
                        Some("CENTI") => 1e-2,
                        Some("DECI") => 1e-1,
                        Some("KILO") => 1e3,
                        Some(p) => {
                            return Err(self.err(
                                id,
                                "a unit prefix MILLI, CENTI, DECI or KILO",
                                Some(p.into()),
                            ))
                        }
                    };
                    match (kind, u.args.get(3).and_then(Value::as_enum)) {
                        ("LENGTHUNIT", Some("METRE")) | ("PLANEANGLEUNIT", Some("RADIAN")) => prefix,
                        _ => continue,
                    }
                }
                "IFCCONVERSIONBASEDUNIT" if kind == "LENGTHUNIT" || kind == "PLANEANGLEUNIT" => {
                    // ConversionFactor: IfcMeasureWithUnit(value, SI unit).
                    let m = self.reference(id, u, 3, "ConversionFactor")?;
                    let measure = self.entity(m, &["IFCMEASUREWITHUNIT"])?;
                    self.num(m, measure, 0, "ValueComponent")?
                }
                _ => continue,
            };
            if kind == "LENGTHUNIT" {
                units.length_m = factor;
            } else if kind == "PLANEANGLEUNIT" {
                units.angle_rad = factor;
            }
        }
        Ok(units)
    }

    fn map_conversion(&self) -> Result<(MapConversion, Option<String>)> {
        let mut found = self.file.of_type("IFCMAPCONVERSION");
        found.extend(self.file.of_type("IFCMAPCONVERSIONSCALED"));
        let Some((id, m)) = found.into_iter().next() else { return Ok((MapConversion::IDENTITY, None)) };
        let crs = match m.args.get(1).and_then(Value::as_ref_id).and_then(|c| self.file.entities.get(&c)) {
            Some(c) => c.args.first().and_then(Value::as_str).map(str::to_owned),
            None => None,
        };
        let a = self.opt_num(id, m, 5, "XAxisAbscissa")?.unwrap_or(1.0);
        let o = self.opt_num(id, m, 6, "XAxisOrdinate")?.unwrap_or(0.0);
        let norm = a.hypot(o);
        if norm == 0.0 {
            return Err(self.err(
                id,
                "a non-zero x axis (XAxisAbscissa, XAxisOrdinate)",
                Some("0, 0".into()),
            ));
        }
        let conversion = MapConversion {
            eastings_m: self.num(id, m, 2, "Eastings")?,
            northings_m: self.num(id, m, 3, "Northings")?,
            height_m: self.num(id, m, 4, "OrthogonalHeight")?,
            cos: a / norm,
            sin: o / norm,
            scale: self.opt_num(id, m, 7, "Scale")?.unwrap_or(1.0),
        };
        Ok((conversion, crs))
    }

    fn read(mut self) -> Result<(Vec<Alignment>, ReadReport)> {
        let schema = self.file.schemas.first().cloned();
        if !schema.as_deref().is_some_and(|s| s.to_ascii_uppercase().starts_with("IFC4X3")) {
            return Err(Error::parse(
                Location { path: self.path.clone(), line: None, byte_offset: None },
                "an IFC 4.3 file (FILE_SCHEMA IFC4X3 or IFC4X3_ADD2: IfcAlignment segments as in IFC 4.3)",
                Some(schema.unwrap_or_else(|| "no FILE_SCHEMA".into())),
            ));
        }
        let units = self.units()?;
        let (map, crs) = self.map_conversion()?;
        let nests = self.nests();
        let mut alignments = Vec::new();
        for (id, e) in self.file.of_type("IFCALIGNMENT") {
            let name = match e.args.get(2).and_then(Value::as_str) {
                Some(n) if !n.is_empty() => n.to_owned(),
                _ => {
                    let n = format!("alignment-{id}");
                    self.warn(id, format!("IfcAlignment without a name: called \"{n}\""));
                    n
                }
            };
            let nested = nests.get(&id).map(Vec::as_slice).unwrap_or(&[]);
            let of = |ty: &str| {
                nested
                    .iter()
                    .copied()
                    .filter(|n| self.file.entities.get(n).is_some_and(|x| x.ty == ty))
                    .collect::<Vec<_>>()
            };
            let Some(&horizontal) = of("IFCALIGNMENTHORIZONTAL").first() else {
                self.warn(id, format!("IfcAlignment \"{name}\" has no IfcAlignmentHorizontal: skipped"));
                continue;
            };
            let elements = self.horizontal(horizontal, &nests, units, &map)?;
            if elements.is_empty() {
                self.warn(
                    horizontal,
                    format!("alignment \"{name}\" has no segment of non-zero length: skipped"),
                );
                continue;
            }
            let sta_start_m = self.start_station(&of("IFCREFERENT"), units)?;
            let mut alignment = Alignment { name, crs: crs.clone(), sta_start_m, elements, profile: None };
            self.warn_joints(horizontal, &alignment);
            if let Some(&vertical) = of("IFCALIGNMENTVERTICAL").first() {
                alignment.profile = self.vertical(vertical, &nests, units, &map, sta_start_m)?;
            }
            alignments.push(alignment);
        }
        let report = ReadReport { schema: self.file.schemas.first().cloned(), warnings: self.warnings, crs };
        Ok((alignments, report))
    }

    /// The segments nested in a layout, in order: (IfcAlignmentSegment id, its design
    /// parameters' id, the design parameters).
    fn segments(
        &self,
        layout: u64,
        nests: &HashMap<u64, Vec<u64>>,
        ty: &str,
    ) -> Result<Vec<(u64, u64, &'a Entity)>> {
        let mut out = Vec::new();
        for &s in nests.get(&layout).map(Vec::as_slice).unwrap_or(&[]) {
            let seg = self.entity(s, &["IFCALIGNMENTSEGMENT"])?;
            let p = self.reference(s, seg, 7, "DesignParameters")?;
            out.push((s, p, self.entity(p, &[ty])?));
        }
        Ok(out)
    }

    fn horizontal(
        &mut self,
        layout: u64,
        nests: &HashMap<u64, Vec<u64>>,
        units: Units,
        map: &MapConversion,
    ) -> Result<Vec<Element>> {
        let segments = self.segments(layout, nests, "IFCALIGNMENTHORIZONTALSEGMENT")?;
        let count = segments.len();
        let rotation = map.sin.atan2(map.cos);
        let mut elements = Vec::with_capacity(count);
        for (k, (segment, id, e)) in segments.into_iter().enumerate() {
            let length_m = self.num(id, e, 6, "SegmentLength")? * units.length_m * map.scale;
            if length_m == 0.0 {
                if k + 1 < count {
                    self.warn(id, "zero-length segment before the last: skipped".into());
                }
                continue;
            }
            let p = self.reference(id, e, 2, "StartPoint")?;
            let point = self.entity(p, &["IFCCARTESIANPOINT"])?;
            let coords: Vec<f64> = point
                .args
                .first()
                .and_then(Value::as_list)
                .unwrap_or(&[])
                .iter()
                .filter_map(Value::as_f64)
                .collect();
            if coords.len() < 2 || coords.iter().any(|c| !c.is_finite()) {
                return Err(self.err(p, "two finite coordinates", Some(format!("{coords:?}"))));
            }
            let (easting_m, northing_m) = map.grid(coords[0] * units.length_m, coords[1] * units.length_m);
            let direction = self.num(id, e, 3, "StartDirection")? * units.angle_rad + rotation;
            let start = Pose::new(
                easting_m,
                northing_m,
                normalize_azimuth(trasse_core::angle::azimuth_to_math_angle(direction)),
            );
            // IFC radii are signed (positive: counter-clockwise = left, as trasse's κ); 0 is ∞.
            let curvature = |r: f64| if r == 0.0 { 0.0 } else { 1.0 / (r * map.scale) };
            let k1 = curvature(self.num(id, e, 4, "StartRadiusOfCurvature")? * units.length_m);
            let k2 = curvature(self.num(id, e, 5, "EndRadiusOfCurvature")? * units.length_m);
            let ty = e.args.get(8).and_then(Value::as_enum).unwrap_or("");
            let element = match ty {
                "LINE" => Element::line(start, length_m),
                "CIRCULARARC" => {
                    if (k1 - k2).abs() > 1e-12 {
                        self.warn(
                            id,
                            "CIRCULARARC with different start and end radii: the start radius is used".into(),
                        );
                    }
                    Element::arc(start, length_m, k1)
                }
                "CLOTHOID" => Element::clothoid(start, length_m, k1, k2),
                other => {
                    return Err(self.err(
                        id,
                        "PredefinedType LINE, CIRCULARARC or CLOTHOID (the element kinds trasse models)",
                        Some(format!(".{other}.")),
                    ))
                }
            };
            let mut element =
                element.map_err(|err| self.err(id, "a valid segment", Some(err.to_string())))?;
            element.quality = self.quality(segment);
            elements.push(element);
        }
        Ok(elements)
    }

    /// Station at distance 0: the `Pset_Stationing.Station` of the nested
    /// `IfcReferent` nearest the start, minus its distance along; 0 without one.
    fn start_station(&self, referents: &[u64], units: Units) -> Result<f64> {
        let mut best: Option<(f64, f64)> = None; // (distance along, station)
        for &r in referents {
            let Some(station) = self.stationing(r) else { continue };
            let referent = self.entity(r, &["IFCREFERENT"])?;
            let distance = referent
                .args
                .get(5)
                .and_then(Value::as_ref_id)
                .and_then(|p| self.file.entities.get(&p))
                .filter(|p| p.ty == "IFCLINEARPLACEMENT")
                .and_then(|p| p.args.get(1)?.as_ref_id())
                .and_then(|l| self.file.entities.get(&l)?.args.first()?.as_ref_id())
                .and_then(|d| self.file.entities.get(&d)?.args.first()?.as_f64())
                .unwrap_or(0.0)
                * units.length_m;
            if best.is_none_or(|(d, _)| distance < d) {
                best = Some((distance, station * units.length_m));
            }
        }
        Ok(best.map(|(d, s)| s - d).unwrap_or(0.0))
    }

    /// The value of property `name` in property set `pset` of an object.
    fn property(&self, object: u64, pset: &str, name: &str) -> Option<&'a Value> {
        for id in self.psets.get(&object)? {
            let set = self.file.entities.get(id)?;
            if set.args.get(2).and_then(Value::as_str) != Some(pset) {
                continue;
            }
            for p in set.args.get(4)?.as_list()?.iter().filter_map(Value::as_ref_id) {
                let prop = self.file.entities.get(&p)?;
                if prop.ty == "IFCPROPERTYSINGLEVALUE"
                    && prop.args.first().and_then(Value::as_str) == Some(name)
                {
                    return prop.args.get(2);
                }
            }
        }
        None
    }

    /// `Pset_Stationing.Station` of an object.
    fn stationing(&self, object: u64) -> Option<f64> {
        self.property(object, "Pset_Stationing", "Station")?.as_f64()
    }

    /// The fit quality trasse writes on a segment ([`crate::QUALITY_PSET`]).
    fn quality(&self, segment: u64) -> Option<ElementQuality> {
        use crate::write::quality_names as n;
        self.psets.get(&segment)?;
        let num = |name| self.property(segment, crate::QUALITY_PSET, name).and_then(Value::as_f64);
        let q = ElementQuality {
            sigma_radius_m: num(n::SIGMA_RADIUS),
            sigma_length_m: num(n::SIGMA_LENGTH),
            sigma_position_m: num(n::SIGMA_POSITION),
            residual_rms_m: num(n::RESIDUAL_RMS),
            points: num(n::POINTS).map(|p| p as u64),
            design_check: self
                .property(segment, crate::QUALITY_PSET, n::DESIGN_CHECK)
                .and_then(Value::as_str)
                .map(str::to_owned),
        };
        (q != ElementQuality::default()).then_some(q)
    }

    /// The vertical layout as PVIs: a grade break between two constant gradients is a
    /// PVI without curve; a PARABOLICARC (or CIRCULARARC, read as the parabola between
    /// the same grades over the same horizontal length, as the LandXML reader does)
    /// is a PVI at its middle.
    fn vertical(
        &mut self,
        layout: u64,
        nests: &HashMap<u64, Vec<u64>>,
        units: Units,
        map: &MapConversion,
        sta_start_m: f64,
    ) -> Result<Option<Profile>> {
        let segments = self.segments(layout, nests, "IFCALIGNMENTVERTICALSEGMENT")?;
        let mut pvis: Vec<Pvi> = Vec::new();
        let mut end: Option<(f64, f64)> = None;
        let mut after_grade = false;
        let pvi = |station_m, elevation_m, curve_length_m| Pvi {
            station_m,
            elevation_m,
            curve_length_m,
            sigma_elevation_m: None,
        };
        for (_, id, e) in segments {
            let l = units.length_m;
            let s0 = sta_start_m + self.num(id, e, 2, "StartDistAlong")? * l;
            let len = self.num(id, e, 3, "HorizontalLength")? * l;
            let z0 = self.num(id, e, 4, "StartHeight")? * l + map.height_m;
            let g1 = self.num(id, e, 5, "StartGradient")?;
            let g2 = self.num(id, e, 6, "EndGradient")?;
            if len == 0.0 {
                continue;
            }
            if pvis.is_empty() {
                pvis.push(pvi(s0, z0, 0.0));
            }
            match e.args.get(8).and_then(Value::as_enum).unwrap_or("") {
                "CONSTANTGRADIENT" => {
                    // Two grades meeting without a curve: a sharp grade break.
                    if after_grade && s0 - pvis.last().expect("start PVI pushed").station_m > 1e-9 {
                        pvis.push(pvi(s0, z0, 0.0));
                    }
                    after_grade = true;
                    end = Some((s0 + len, z0 + g1 * len));
                }
                "PARABOLICARC" | "CIRCULARARC" => {
                    pvis.push(pvi(s0 + 0.5 * len, z0 + 0.5 * g1 * len, len));
                    after_grade = false;
                    end = Some((s0 + len, z0 + 0.5 * (g1 + g2) * len));
                }
                other => {
                    return Err(self.err(
                        id,
                        "PredefinedType CONSTANTGRADIENT, PARABOLICARC or CIRCULARARC",
                        Some(format!(".{other}.")),
                    ))
                }
            }
        }
        let Some((s_end, z_end)) = end else { return Ok(None) };
        pvis.push(pvi(s_end, z_end, 0.0));
        // Touching curves may overlap by rounding: trim up to 1 cm.
        for k in 1..pvis.len() {
            let spacing = pvis[k].station_m - pvis[k - 1].station_m;
            let overlap = 0.5 * (pvis[k - 1].curve_length_m + pvis[k].curve_length_m) - spacing;
            if overlap > 0.0 && overlap <= 0.01 {
                for j in [k - 1, k] {
                    if pvis[j].curve_length_m > 0.0 {
                        pvis[j].curve_length_m = (pvis[j].curve_length_m - overlap).max(0.0);
                    }
                }
            }
        }
        Profile::new(pvis)
            .map(Some)
            .map_err(|err| self.err(layout, "a vertical layout trasse can model", Some(err.to_string())))
    }

    fn warn_joints(&mut self, layout: u64, a: &Alignment) {
        let (mut gap, mut kink) = (0.0f64, 0.0f64);
        for w in a.elements.windows(2) {
            let end = w[0].end();
            gap = gap.max(end.distance_to(&w[1].start));
            kink = kink.max(trasse_core::angle::wrap_pi(w[1].start.heading_rad - end.heading_rad).abs());
        }
        if gap > 0.01 {
            self.warn(
                layout,
                format!(
                    "alignment \"{}\": a segment starts {gap:.4} m from the end of the one before",
                    a.name
                ),
            );
        }
        if kink > 1e-4 {
            self.warn(
                layout,
                format!(
                    "alignment \"{}\": a segment starts with a direction {:.5}° off the end of the one before",
                    a.name,
                    kink.to_degrees()
                ),
            );
        }
    }
}
