//! The alignment model: an ordered chain of horizontal elements (line, circular arc,
//! clothoid) with exact evaluation at any station, its tangent points, and the
//! vertical profile. Exporters read this model; recovery and the simulator write it.
//!
//! Each element carries its own start pose, so designs read from files (whose
//! elements need not join to the millimetre) keep their geometry; models built with
//! [`Alignment::from_chain`] join exactly (G1, and G2 where curvatures meet).

pub mod compare;
mod element;
pub mod integrate;
mod polyline;
mod profile;
mod stationing;
mod vertical;

pub use element::{Element, ElementKind, ElementQuality, Pose, Rotation};
pub use profile::{Profile, Pvi};
pub use stationing::station_label;
pub use vertical::{VerticalElement, VerticalKind};

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// A horizontal element described without its start pose, for building chains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ElementSpec {
    /// A straight.
    Line {
        /// Length, m.
        length_m: f64,
    },
    /// A circular arc.
    Arc {
        /// Length, m.
        length_m: f64,
        /// Curvature, 1/m, positive left.
        curvature_per_m: f64,
    },
    /// A clothoid.
    Clothoid {
        /// Length, m.
        length_m: f64,
        /// Curvature at the start, 1/m.
        curvature_start_per_m: f64,
        /// Curvature at the end, 1/m.
        curvature_end_per_m: f64,
    },
}

impl ElementSpec {
    /// The spec of an element (its kind, length and curvatures; not its start pose).
    pub fn of(e: &Element) -> ElementSpec {
        match e.kind {
            ElementKind::Line => ElementSpec::Line { length_m: e.length_m },
            ElementKind::Arc => {
                ElementSpec::Arc { length_m: e.length_m, curvature_per_m: e.curvature_start_per_m }
            }
            ElementKind::Clothoid => ElementSpec::Clothoid {
                length_m: e.length_m,
                curvature_start_per_m: e.curvature_start_per_m,
                curvature_end_per_m: e.curvature_end_per_m,
            },
        }
    }

    /// The element this spec describes, starting at `start`.
    pub fn build(self, start: Pose) -> Result<Element> {
        match self {
            ElementSpec::Line { length_m } => Element::line(start, length_m),
            ElementSpec::Arc { length_m, curvature_per_m } => Element::arc(start, length_m, curvature_per_m),
            ElementSpec::Clothoid { length_m, curvature_start_per_m, curvature_end_per_m } => {
                Element::clothoid(start, length_m, curvature_start_per_m, curvature_end_per_m)
            }
        }
    }
}

/// What kind of point an element boundary is (LandXML/RAS naming).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TangentPointKind {
    /// Tangent to spiral.
    TS,
    /// Spiral to curve.
    SC,
    /// Curve to spiral.
    CS,
    /// Spiral to tangent.
    ST,
    /// Point of curvature (tangent to curve).
    PC,
    /// Point of tangency (curve to tangent).
    PT,
    /// Point of compound or reverse curvature (curve to curve).
    PCC,
    /// Spiral to spiral (inflection or egg-shaped junction).
    SS,
    /// Tangent to tangent (point on tangent).
    POT,
    /// Start of the alignment.
    POB,
    /// End of the alignment.
    POE,
}

impl TangentPointKind {
    /// The boundary kind between two element kinds.
    pub fn between(from: ElementKind, to: ElementKind) -> Self {
        use ElementKind::*;
        match (from, to) {
            (Line, Clothoid) => TangentPointKind::TS,
            (Clothoid, Arc) => TangentPointKind::SC,
            (Arc, Clothoid) => TangentPointKind::CS,
            (Clothoid, Line) => TangentPointKind::ST,
            (Line, Arc) => TangentPointKind::PC,
            (Arc, Line) => TangentPointKind::PT,
            (Arc, Arc) => TangentPointKind::PCC,
            (Clothoid, Clothoid) => TangentPointKind::SS,
            (Line, Line) => TangentPointKind::POT,
        }
    }
}

/// An element boundary (tangent point) of an alignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TangentPoint {
    /// Station, m.
    pub station_m: f64,
    /// Position and azimuth.
    pub pose: Pose,
    /// Boundary kind.
    pub kind: TangentPointKind,
    /// Kind of the element before (`None` at the start).
    pub from_kind: Option<ElementKind>,
    /// Kind of the element after (`None` at the end).
    pub to_kind: Option<ElementKind>,
}

/// A sample of the alignment at one station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationSample {
    /// Station, m.
    pub station_m: f64,
    /// Index of the element the station lies on.
    pub element: usize,
    /// Position and azimuth.
    pub pose: Pose,
    /// Curvature, 1/m.
    pub curvature_per_m: f64,
}

/// A road alignment: horizontal elements in station order and an optional profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Alignment {
    /// Name (LandXML `Alignment@name`).
    pub name: String,
    /// CRS of the coordinates, e.g. `EPSG:25832` (`None`: local frame).
    #[serde(default)]
    pub crs: Option<String>,
    /// Station of the first element's start, m.
    pub sta_start_m: f64,
    /// The horizontal elements in order.
    pub elements: Vec<Element>,
    /// The vertical profile, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<Profile>,
}

/// Longest element any road has, m: reading refuses longer ones before any work is
/// sized by them (a 1e9 m spiral once made `compare` allocate 48 GB).
pub const MAX_ELEMENT_LENGTH_M: f64 = 100_000.0;

/// Largest arc radius read, m (the real BC001 design has a 94 km one; beyond 1000 km an
/// arc is a line).
pub const MAX_RADIUS_M: f64 = 1_000_000.0;

/// Largest |easting| or |northing| read, m: projected coordinates on Earth, false
/// eastings and zone prefixes included, stay well within it.
pub const MAX_COORDINATE_M: f64 = 1e8;

/// Most elements in one alignment read from a file.
pub const MAX_ELEMENTS: usize = 1_000_000;

impl Alignment {
    /// Checks what no road has: an element longer than [`MAX_ELEMENT_LENGTH_M`], an arc
    /// radius beyond [`MAX_RADIUS_M`], a start point beyond [`MAX_COORDINATE_M`], more
    /// than [`MAX_ELEMENTS`] elements. Readers of alignments from files call it before
    /// anything samples the alignment; the error names the element (1-based).
    pub fn check_extent(&self) -> Result<()> {
        if self.elements.len() > MAX_ELEMENTS {
            return Err(Error::invalid(
                format!("alignment {:?}", self.name),
                format!("{} elements, more than {MAX_ELEMENTS}", self.elements.len()),
            ));
        }
        if !(self.sta_start_m.is_finite() && self.sta_start_m.abs() <= MAX_COORDINATE_M) {
            return Err(Error::invalid(
                format!("alignment {:?}", self.name),
                format!("start station {} m beyond ±{MAX_COORDINATE_M} m", self.sta_start_m),
            ));
        }
        for (i, e) in self.elements.iter().enumerate() {
            let what = || format!("alignment {:?} element {} ({:?})", self.name, i + 1, e.kind);
            if let Some(why) = extent_problem(e.length_m, e.radius_m(), e.start.easting_m, e.start.northing_m)
            {
                return Err(Error::invalid(what(), why));
            }
        }
        Ok(())
    }

    /// Builds a G1-continuous chain: every element starts at the end pose of the one before.
    pub fn from_chain(
        name: impl Into<String>,
        start: Pose,
        sta_start_m: f64,
        specs: &[ElementSpec],
    ) -> Result<Self> {
        let mut elements = Vec::with_capacity(specs.len());
        let mut pose = start;
        for (i, spec) in specs.iter().enumerate() {
            let e = spec
                .build(pose)
                .map_err(|err| Error::invalid(format!("element {}", i + 1), err.to_string()))?;
            pose = e.end();
            elements.push(e);
        }
        if elements.is_empty() {
            return Err(Error::invalid("alignment", "has no elements"));
        }
        Ok(Alignment { name: name.into(), crs: None, sta_start_m, elements, profile: None })
    }

    /// Total horizontal length, m.
    pub fn length_m(&self) -> f64 {
        self.elements.iter().map(|e| e.length_m).sum()
    }

    /// Checks what a writer needs: at least one element, finite numbers and positive
    /// lengths (the fields are public, so a model need not have gone through the
    /// checking constructors).
    pub fn check_writable(&self) -> Result<()> {
        if self.elements.is_empty() {
            return Err(Error::invalid(format!("alignment \"{}\"", self.name), "has no elements"));
        }
        for (i, e) in self.elements.iter().enumerate() {
            let nums = [e.start.easting_m, e.start.northing_m, e.start.heading_rad, e.length_m];
            if !nums.iter().chain([&e.curvature_start_per_m, &e.curvature_end_per_m]).all(|v| v.is_finite())
                || e.length_m <= 0.0
            {
                return Err(Error::invalid(
                    format!("alignment \"{}\" element {}", self.name, i + 1),
                    "non-finite number or non-positive length",
                ));
            }
        }
        if !self.sta_start_m.is_finite() {
            return Err(Error::invalid(format!("alignment \"{}\"", self.name), "non-finite start station"));
        }
        Ok(())
    }

    /// Station at the end, m.
    pub fn sta_end_m(&self) -> f64 {
        self.sta_start_m + self.length_m()
    }

    /// Start station of each element, m.
    pub fn element_stations_m(&self) -> Vec<f64> {
        let mut sta = self.sta_start_m;
        self.elements
            .iter()
            .map(|e| {
                let s = sta;
                sta += e.length_m;
                s
            })
            .collect()
    }

    /// The element holding `station_m` and the local distance into it; stations before
    /// the start or after the end fall on the first or last element (local distance
    /// negative or beyond its length).
    pub fn locate(&self, station_m: f64) -> (usize, f64) {
        let mut sta = self.sta_start_m;
        let last = self.elements.len().saturating_sub(1);
        for (i, e) in self.elements.iter().enumerate() {
            if station_m < sta + e.length_m || i == last {
                return (i, station_m - sta);
            }
            sta += e.length_m;
        }
        (0, station_m - self.sta_start_m)
    }

    /// The alignment with its element stations computed once, for many station
    /// lookups in O(log K) each ([`Self::locate`] walks the elements: O(K) per
    /// station, which on a long alignment sampled every metre is quadratic).
    pub fn stationed(&self) -> Stationed<'_> {
        Stationed { alignment: self, starts_m: self.element_stations_m() }
    }

    /// [`Self::locate`] by binary search in `starts_m`, this alignment's
    /// [`Self::element_stations_m`] (for callers that own the alignment and keep its
    /// stations beside it; otherwise [`Self::stationed`]).
    pub fn locate_in(&self, starts_m: &[f64], station_m: f64) -> (usize, f64) {
        let last = self.elements.len().saturating_sub(1);
        let i = starts_m.partition_point(|&s| s <= station_m).saturating_sub(1).min(last);
        (i, station_m - starts_m.get(i).copied().unwrap_or(self.sta_start_m))
    }

    /// Pose at a station.
    pub fn pose_at(&self, station_m: f64) -> Pose {
        let (i, s) = self.locate(station_m);
        self.elements[i].pose_at(s)
    }

    /// Curvature at a station, 1/m.
    pub fn curvature_at(&self, station_m: f64) -> f64 {
        let (i, s) = self.locate(station_m);
        self.elements[i].curvature_at(s)
    }

    /// Samples every `spacing_m` from the start, plus the end station.
    pub fn sample(&self, spacing_m: f64) -> Vec<StationSample> {
        assert!(spacing_m > 0.0, "spacing must be positive");
        let mut out = Vec::with_capacity((self.length_m() / spacing_m) as usize + 2);
        let mut el_start = self.sta_start_m;
        let end = self.sta_end_m();
        let mut k = 0u64;
        for (i, e) in self.elements.iter().enumerate() {
            let el_end = el_start + e.length_m;
            loop {
                let sta = self.sta_start_m + k as f64 * spacing_m;
                if sta >= el_end && i + 1 < self.elements.len() || sta > end + 1e-9 {
                    break;
                }
                let s = sta - el_start;
                out.push(StationSample {
                    station_m: sta,
                    element: i,
                    pose: e.pose_at(s),
                    curvature_per_m: e.curvature_at(s),
                });
                k += 1;
            }
            el_start = el_end;
        }
        if out.last().is_none_or(|l| end - l.station_m > 1e-9) {
            let i = self.elements.len() - 1;
            let e = &self.elements[i];
            out.push(StationSample {
                station_m: end,
                element: i,
                pose: e.end(),
                curvature_per_m: e.curvature_end_per_m,
            });
        }
        out
    }

    /// The element boundaries including the start (POB) and end (POE).
    pub fn tangent_points(&self) -> Vec<TangentPoint> {
        let stations = self.element_stations_m();
        let mut out = Vec::with_capacity(self.elements.len() + 1);
        for (i, e) in self.elements.iter().enumerate() {
            let kind = if i == 0 {
                TangentPointKind::POB
            } else {
                TangentPointKind::between(self.elements[i - 1].kind, e.kind)
            };
            out.push(TangentPoint {
                station_m: stations[i],
                pose: e.start,
                kind,
                from_kind: (i > 0).then(|| self.elements[i - 1].kind),
                to_kind: Some(e.kind),
            });
        }
        let last = self.elements.last().expect("alignment has elements");
        out.push(TangentPoint {
            station_m: self.sta_end_m(),
            pose: last.end(),
            kind: TangentPointKind::POE,
            from_kind: Some(last.kind),
            to_kind: None,
        });
        out
    }

    /// Largest gap between an element's end and the next element's start, m, and the
    /// largest heading jump there, rad: how far the chain is from G1 continuity.
    pub fn continuity_defects(&self) -> (f64, f64) {
        let mut gap: f64 = 0.0;
        let mut kink: f64 = 0.0;
        for w in self.elements.windows(2) {
            let end = w[0].end();
            gap = gap.max(end.distance_to(&w[1].start));
            kink = kink.max(crate::angle::wrap_pi(w[1].start.heading_rad - end.heading_rad).abs());
        }
        (gap, kink)
    }

    /// The model as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("alignment serialises")
    }

    /// Reads a model written by [`to_json`](Self::to_json).
    pub fn from_json(text: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| {
            Error::parse(
                crate::Location { path: None, line: Some(e.line() as u64), byte_offset: None },
                "an alignment model (JSON)",
                Some(e.to_string()),
            )
        })
    }
}

/// What is wrong with an element of `length_m`, arc `radius_m`, starting at
/// (`easting_m`, `northing_m`), against the limits of [`Alignment::check_extent`];
/// `None` when nothing is.
pub fn extent_problem(
    length_m: f64,
    radius_m: Option<f64>,
    easting_m: f64,
    northing_m: f64,
) -> Option<String> {
    if !(length_m.is_finite() && length_m <= MAX_ELEMENT_LENGTH_M) {
        return Some(format!(
            "length {length_m} m, more than {MAX_ELEMENT_LENGTH_M} m (no road element is longer)"
        ));
    }
    if let Some(r) = radius_m.filter(|r| !(r.is_finite() && r.abs() <= MAX_RADIUS_M)) {
        return Some(format!("radius {r} m, more than {MAX_RADIUS_M} m"));
    }
    if !(easting_m.abs() <= MAX_COORDINATE_M && northing_m.abs() <= MAX_COORDINATE_M) {
        return Some(format!(
            "start point ({easting_m}, {northing_m}) beyond ±{MAX_COORDINATE_M} m (no CRS has such coordinates)"
        ));
    }
    None
}

/// An [`Alignment`] and the start station of each of its elements: [`Alignment::locate`],
/// [`Alignment::pose_at`] and [`Alignment::curvature_at`] by binary search.
#[derive(Debug, Clone)]
pub struct Stationed<'a> {
    alignment: &'a Alignment,
    starts_m: Vec<f64>,
}

impl Stationed<'_> {
    /// As [`Alignment::locate`]: the element holding `station_m` and the local distance into it.
    pub fn locate(&self, station_m: f64) -> (usize, f64) {
        self.alignment.locate_in(&self.starts_m, station_m)
    }

    /// As [`Alignment::pose_at`].
    pub fn pose_at(&self, station_m: f64) -> Pose {
        let (i, s) = self.locate(station_m);
        self.alignment.elements[i].pose_at(s)
    }

    /// As [`Alignment::curvature_at`], 1/m.
    pub fn curvature_at(&self, station_m: f64) -> f64 {
        let (i, s) = self.locate(station_m);
        self.alignment.elements[i].curvature_at(s)
    }
}

#[cfg(test)]
mod tests;
