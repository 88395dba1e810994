//! Tracks: a horizontal alignment designed in a projected grid plus a vertical profile,
//! read from TOML (`examples/tracks/*.toml`) or wrapped around an existing alignment.
//!
//! ```toml
//! name = "example"
//! crs = "EPSG:25832"              # projected CRS the coordinates are in
//!
//! [start]
//! easting_m = 513000.0
//! northing_m = 5403000.0
//! azimuth_deg = 60.0              # clockwise from grid north
//! station_m = 0.0                 # optional, default 0
//!
//! [[elements]]
//! type = "line"
//! length_m = 300.0
//!
//! [[elements]]
//! type = "clothoid"
//! length_m = 120.0
//! radius_start_m = inf            # `inf`: tangent end
//! radius_end_m = 350.0
//! turn = "left"
//!
//! [[elements]]
//! type = "arc"
//! radius_m = 350.0
//! length_m = 300.0
//! turn = "left"
//!
//! [profile]                       # optional; flat at 0 m when absent
//! start_height_m = 300.0
//! end_grade_percent = -2.0        # grade after the last PVI (required with `pvi`)
//! [[profile.pvi]]
//! station_m = 700.0
//! elevation_m = 321.0
//! curve_length_m = 400.0          # symmetric parabola centred on the PVI
//! ```
//! Instead of `pvi` the profile may list `[[profile.grades]]` with `grade_percent`,
//! `length_m` (all but the last, which runs to the end) and `curve_length_m` (the
//! vertical curve at the grade's end). Unknown keys are errors naming the key.

use crate::SimError;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use trasse_core::alignment::ElementSpec;
use trasse_core::crs::Crs;
use trasse_core::{Alignment, ElementKind, Pose, Profile, Pvi};

/// A drivable track: the horizontal alignment (grid coordinates of `crs`) and its profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Track name (the file stem when the file gives none).
    pub name: String,
    /// Free text from the track file.
    pub description: Option<String>,
    /// Projected CRS of the grid coordinates, e.g. `EPSG:25832`.
    pub crs: String,
    /// The horizontal alignment; its `crs` and `profile` are set.
    pub alignment: Alignment,
    /// The vertical profile (heights are treated as ellipsoidal heights by the sensors).
    pub profile: Profile,
    /// The file the track came from, when it came from one.
    pub source: Option<PathBuf>,
}

impl Track {
    /// Wraps an alignment read elsewhere (e.g. a LandXML design) so it can be driven:
    /// its own profile is used, or a flat profile at 0 m when it has none.
    pub fn from_alignment(mut alignment: Alignment, crs: &str) -> Result<Track, SimError> {
        let crs = Crs::parse(crs)?.name();
        if alignment.elements.is_empty() {
            return Err(SimError::Option("the alignment has no elements".into()));
        }
        check_drivable(&alignment)?;
        let profile = match alignment.profile.clone() {
            Some(p) => p,
            None => flat_profile(alignment.sta_start_m, alignment.sta_end_m(), 0.0)?,
        };
        alignment.crs = Some(crs.clone());
        alignment.profile = Some(profile.clone());
        Ok(Track { name: alignment.name.clone(), description: None, crs, alignment, profile, source: None })
    }

    /// Station of the start, m.
    pub fn sta_start_m(&self) -> f64 {
        self.alignment.sta_start_m
    }

    /// Station of the end, m.
    pub fn sta_end_m(&self) -> f64 {
        self.alignment.sta_end_m()
    }

    /// Horizontal (grid) length, m.
    pub fn length_m(&self) -> f64 {
        self.alignment.length_m()
    }
}

/// The horizontal alignment `base` driven `copies` times in a row, every other copy
/// mirrored (curvatures negated), so that the road winds on instead of circling back
/// over itself: the long drives of the benchmarks and the GNSS-family tests. Starts at
/// `base`'s start pose, station 0; no profile.
pub fn repeat_mirrored(base: &Alignment, copies: usize, name: &str) -> Result<Alignment, SimError> {
    let mut specs = Vec::with_capacity(copies * base.elements.len());
    for copy in 0..copies {
        let sign = if copy % 2 == 0 { 1.0 } else { -1.0 };
        for e in &base.elements {
            let (k0, k1) = (sign * e.curvature_start_per_m, sign * e.curvature_end_per_m);
            specs.push(match e.kind {
                ElementKind::Line => ElementSpec::Line { length_m: e.length_m },
                ElementKind::Arc => ElementSpec::Arc { length_m: e.length_m, curvature_per_m: k0 },
                ElementKind::Clothoid => ElementSpec::Clothoid {
                    length_m: e.length_m,
                    curvature_start_per_m: k0,
                    curvature_end_per_m: k1,
                },
            });
        }
    }
    let start =
        base.elements.first().ok_or_else(|| SimError::Option("the alignment has no elements".into()))?;
    Alignment::from_chain(name, start.start, 0.0, &specs).map_err(|e| SimError::Option(e.to_string()))
}

/// Largest heading change at an element joint that a simulated van drives through, deg:
/// designs join their elements tangentially (BC001's joints differ by < 0.001°), but a
/// design may hold an angle point (Mainbrücke's A1 turns 41° between two lines at a
/// junction). A van cannot turn on the spot, and a drive whose truth does would give
/// its gyro and its reference trajectory different turns.
const MAX_ANGLE_POINT_DEG: f64 = 0.5;
/// Largest gap between one element's end and the next one's start, m.
const MAX_JOINT_GAP_M: f64 = 0.05;

/// Checks that every element starts where and in the direction its predecessor ends.
fn check_drivable(alignment: &Alignment) -> Result<(), SimError> {
    let mut station_m = alignment.sta_start_m;
    for (k, w) in alignment.elements.windows(2).enumerate() {
        station_m += w[0].length_m;
        let (end, start) = (w[0].end(), w[1].start);
        let turn_deg = trasse_core::angle::wrap_pi(start.heading_rad - end.heading_rad).to_degrees();
        let gap_m = (start.easting_m - end.easting_m).hypot(start.northing_m - end.northing_m);
        if turn_deg.abs() > MAX_ANGLE_POINT_DEG || gap_m > MAX_JOINT_GAP_M {
            let name = &alignment.name;
            return Err(SimError::Option(format!(
                "{name}: element {} (a {}) ends at station {station_m:.1} m where element {} (a {}) starts \
                 {gap_m:.2} m away and turned by {turn_deg:.1}°: a van cannot drive an angle point or a gap, \
                 so no drive along it can be simulated (at most {MAX_ANGLE_POINT_DEG}° and {MAX_JOINT_GAP_M} m)",
                k + 1,
                w[0].kind.as_str(),
                k + 2,
                w[1].kind.as_str(),
            )));
        }
    }
    Ok(())
}

/// Reads a track file. TOML tracks are read here; `.xml` (LandXML) tracks give
/// [`SimError::NeedsLandXml`] (the LandXML reader lives in another crate).
pub fn load_track(path: &Path) -> Result<Track, SimError> {
    let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    if ext.as_deref() == Some("xml") {
        return Err(SimError::NeedsLandXml(path.to_path_buf()));
    }
    let text = std::fs::read_to_string(path).map_err(|e| SimError::io(path, e))?;
    parse_track(&text, path)
}

/// Parses the text of a TOML track; `path` names it in errors and gives the default name.
pub fn parse_track(text: &str, path: &Path) -> Result<Track, SimError> {
    let err =
        |line: Option<u64>, message: String| SimError::Track { path: path.to_path_buf(), line, message };
    let file: TrackFile = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() as u64 + 1);
        err(line, e.message().trim().to_string())
    })?;
    let name = file
        .name
        .clone()
        .unwrap_or_else(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    let crs = Crs::parse(&file.crs).map_err(|e| err(None, e.to_string()))?.name();
    let s = &file.start;
    if ![s.easting_m, s.northing_m, s.azimuth_deg, s.station_m].iter().all(|v| v.is_finite()) {
        return Err(err(
            None,
            "[start]: easting_m, northing_m, azimuth_deg and station_m must be finite".into(),
        ));
    }
    if file.elements.is_empty() {
        return Err(err(None, "the track has no [[elements]]".into()));
    }
    let specs = file
        .elements
        .iter()
        .enumerate()
        .map(|(i, e)| e.spec().map_err(|why| err(None, format!("element {} ({}): {why}", i + 1, e.kind()))))
        .collect::<Result<Vec<_>, _>>()?;
    let start = Pose::new(s.easting_m, s.northing_m, s.azimuth_deg.to_radians());
    let mut alignment = Alignment::from_chain(name.clone(), start, s.station_m, &specs)
        .map_err(|e| err(None, e.to_string()))?;
    let profile = match &file.profile {
        Some(p) => p.build(alignment.sta_start_m, alignment.sta_end_m()).map_err(|why| err(None, why))?,
        None => flat_profile(alignment.sta_start_m, alignment.sta_end_m(), 0.0)?,
    };
    alignment.crs = Some(crs.clone());
    alignment.profile = Some(profile.clone());
    Ok(Track {
        name,
        description: file.description,
        crs,
        alignment,
        profile,
        source: Some(path.to_path_buf()),
    })
}

fn flat_profile(sta_start_m: f64, sta_end_m: f64, height_m: f64) -> Result<Profile, SimError> {
    Ok(Profile::new(vec![pvi(sta_start_m, height_m, 0.0), pvi(sta_end_m, height_m, 0.0)])?)
}

fn pvi(station_m: f64, elevation_m: f64, curve_length_m: f64) -> Pvi {
    Pvi { station_m, elevation_m, curve_length_m, sigma_elevation_m: None }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrackFile {
    name: Option<String>,
    description: Option<String>,
    crs: String,
    start: StartToml,
    #[serde(default)]
    elements: Vec<ElementToml>,
    profile: Option<ProfileToml>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StartToml {
    easting_m: f64,
    northing_m: f64,
    azimuth_deg: f64,
    #[serde(default)]
    station_m: f64,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum Turn {
    Left,
    Right,
}

impl Turn {
    /// Curvature sign: positive for a left turn (crate convention).
    fn sign(self) -> f64 {
        match self {
            Turn::Left => 1.0,
            Turn::Right => -1.0,
        }
    }
}

#[derive(Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
enum ElementToml {
    Line { length_m: f64 },
    Arc { radius_m: f64, length_m: f64, turn: Turn },
    Clothoid { length_m: f64, radius_start_m: f64, radius_end_m: f64, turn: Turn },
}

fn check_length(length_m: f64) -> Result<(), String> {
    if length_m.is_finite() && length_m > 0.0 {
        Ok(())
    } else {
        Err(format!("length_m must be a positive finite number of metres, got {length_m}"))
    }
}

impl ElementToml {
    fn kind(&self) -> &'static str {
        match self {
            ElementToml::Line { .. } => "line",
            ElementToml::Arc { .. } => "arc",
            ElementToml::Clothoid { .. } => "clothoid",
        }
    }

    fn spec(&self) -> Result<ElementSpec, String> {
        match *self {
            ElementToml::Line { length_m } => {
                check_length(length_m)?;
                Ok(ElementSpec::Line { length_m })
            }
            ElementToml::Arc { radius_m, length_m, turn } => {
                check_length(length_m)?;
                if !(radius_m.is_finite() && radius_m > 0.0) {
                    return Err(format!(
                        "radius_m must be a positive finite number of metres, got {radius_m}"
                    ));
                }
                Ok(ElementSpec::Arc { length_m, curvature_per_m: turn.sign() / radius_m })
            }
            ElementToml::Clothoid { length_m, radius_start_m, radius_end_m, turn } => {
                check_length(length_m)?;
                for (key, r) in [("radius_start_m", radius_start_m), ("radius_end_m", radius_end_m)] {
                    if r.is_nan() || r <= 0.0 {
                        return Err(format!("{key} must be > 0 m or inf (tangent end), got {r}"));
                    }
                }
                if radius_start_m == radius_end_m {
                    return Err(format!(
                        "radius_start_m and radius_end_m must differ, both are {radius_start_m}"
                    ));
                }
                // 1/inf = 0: a tangent end.
                Ok(ElementSpec::Clothoid {
                    length_m,
                    curvature_start_per_m: turn.sign() / radius_start_m,
                    curvature_end_per_m: turn.sign() / radius_end_m,
                })
            }
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProfileToml {
    start_height_m: f64,
    #[serde(default)]
    pvi: Vec<PviToml>,
    end_grade_percent: Option<f64>,
    #[serde(default)]
    grades: Vec<GradeToml>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PviToml {
    station_m: f64,
    elevation_m: f64,
    #[serde(default)]
    curve_length_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GradeToml {
    grade_percent: f64,
    length_m: Option<f64>,
    #[serde(default)]
    curve_length_m: f64,
}

impl ProfileToml {
    fn build(&self, sta_start_m: f64, sta_end_m: f64) -> Result<Profile, String> {
        let h0 = self.start_height_m;
        if !h0.is_finite() {
            return Err("[profile] start_height_m must be finite".into());
        }
        let mut pvis = vec![pvi(sta_start_m, h0, 0.0)];
        match (self.pvi.is_empty(), self.grades.is_empty()) {
            (false, false) => {
                return Err("[profile]: give either [[profile.pvi]] or [[profile.grades]], not both".into())
            }
            (true, true) => {
                if self.end_grade_percent.is_some() {
                    return Err("[profile]: end_grade_percent needs [[profile.pvi]]".into());
                }
                pvis.push(pvi(sta_end_m, h0, 0.0));
            }
            (false, true) => {
                let g_end = self
                    .end_grade_percent
                    .ok_or("[profile]: end_grade_percent (the grade after the last PVI) is required with [[profile.pvi]]")?;
                for (i, p) in self.pvi.iter().enumerate() {
                    if !(p.station_m > sta_start_m && p.station_m < sta_end_m) {
                        return Err(format!(
                            "[[profile.pvi]] {}: station_m {} must lie inside the track ({sta_start_m} .. {sta_end_m})",
                            i + 1,
                            p.station_m
                        ));
                    }
                    pvis.push(pvi(p.station_m, p.elevation_m, p.curve_length_m));
                }
                let last = *pvis.last().expect("has the start PVI");
                pvis.push(pvi(
                    sta_end_m,
                    last.elevation_m + g_end / 100.0 * (sta_end_m - last.station_m),
                    0.0,
                ));
            }
            (true, false) => {
                if self.end_grade_percent.is_some() {
                    return Err("[profile]: end_grade_percent is only for [[profile.pvi]]; the last grade runs to the end".into());
                }
                let (mut sta, mut h) = (sta_start_m, h0);
                let n = self.grades.len();
                for (i, g) in self.grades.iter().enumerate() {
                    let last = i + 1 == n;
                    let len = match (g.length_m, last) {
                        (Some(_), true) => {
                            return Err(format!(
                                "[[profile.grades]] {}: the last grade runs to the end of the track; omit its length_m",
                                i + 1
                            ))
                        }
                        (None, true) => sta_end_m - sta,
                        (None, false) => return Err(format!("[[profile.grades]] {}: length_m is required", i + 1)),
                        (Some(l), false) => l,
                    };
                    if !(len.is_finite() && len > 0.0 && g.grade_percent.is_finite()) {
                        return Err(format!(
                            "[[profile.grades]] {}: needs a finite grade and a positive length that ends inside the track",
                            i + 1
                        ));
                    }
                    if last && g.curve_length_m != 0.0 {
                        return Err(format!(
                            "[[profile.grades]] {}: the last grade has no curve at its end",
                            i + 1
                        ));
                    }
                    sta += len;
                    h += g.grade_percent / 100.0 * len;
                    pvis.push(pvi(sta, h, if last { 0.0 } else { g.curve_length_m }));
                }
            }
        }
        Profile::new(pvis).map_err(|e| e.to_string())
    }
}
