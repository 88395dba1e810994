//! The catalogue of GDF-style attribute codes, kept as data in
//! `schemas/gdf-attributes.toml` at the repository root and compiled in.

use serde::Deserialize;
use std::sync::OnceLock;

/// The catalogue file's text.
pub const CATALOGUE_TOML: &str = include_str!("../../../schemas/gdf-attributes.toml");

/// Over which part of its interval a value holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Extent {
    /// One value over the whole interval.
    Interval,
    /// A value at one position (`pos_from_m == pos_to_m`).
    Point,
    /// The value at the interval's start, varying linearly to the matching `End` code.
    Start,
    /// The value at the interval's end.
    End,
}

/// Whether a value depends on the direction of travel (a catalogue entry: `Both` or
/// `Positive`), and in which direction a row's value holds (any of the three).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Valid in both directions.
    Both,
    /// Measured in the direction of increasing station.
    Positive,
    /// Measured travelling against the stations (rows only, never a catalogue entry).
    Negative,
}

impl Direction {
    /// The name written in the `direction` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Both => "both",
            Direction::Positive => "positive",
            Direction::Negative => "negative",
        }
    }
}

/// How a direction-dependent value reads travelling against the stations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reverse {
    /// The value changes sign (curvature, radius, slope: left becomes right, uphill downhill).
    Negate,
    /// The value is an azimuth and turns by 180° (heading).
    Azimuth,
}

impl Reverse {
    /// `value` (in the positive direction) as seen travelling against the stations.
    pub fn apply(self, value: f64) -> f64 {
        match self {
            Reverse::Negate => -value,
            Reverse::Azimuth => (value + 180.0).rem_euclid(360.0),
        }
    }
}

/// One attribute code of the catalogue.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct AttributeCode {
    /// Two-letter code, e.g. `RA`.
    pub code: String,
    /// What the value is.
    pub name: String,
    /// Unit of the written value.
    pub unit: String,
    /// Resolution: values are rounded to a multiple of it.
    pub scale: f64,
    /// Over which part of its interval the value holds.
    pub extent: Extent,
    /// Direction dependence (`Both` or `Positive`).
    pub direction: Direction,
    /// For a `Positive` entry, how its value reads against the stations.
    #[serde(default)]
    pub reverse: Option<Reverse>,
    /// Sign conventions and enumerations.
    #[serde(default)]
    pub note: String,
}

impl AttributeCode {
    /// Decimals needed to write a multiple of [`scale`](Self::scale).
    pub fn decimals(&self) -> usize {
        let d = -self.scale.log10();
        if d <= 0.0 {
            0
        } else {
            (d - 1e-9).ceil() as usize
        }
    }
}

#[derive(Deserialize)]
struct CatalogueFile {
    attribute: Vec<AttributeCode>,
}

/// Parses catalogue text (the format of `schemas/gdf-attributes.toml`).
pub fn parse_catalogue(text: &str) -> Result<Vec<AttributeCode>, String> {
    let file: CatalogueFile = toml::from_str(text).map_err(|e| e.to_string())?;
    for (i, a) in file.attribute.iter().enumerate() {
        if a.code.len() != 2 || !a.code.bytes().all(|b| b.is_ascii_uppercase()) {
            return Err(format!("attribute {}: code {:?} is not two upper-case letters", i + 1, a.code));
        }
        if !(a.scale > 0.0 && a.scale.is_finite()) {
            return Err(format!("attribute {}: scale must be positive", a.code));
        }
        match (a.direction, a.reverse) {
            (Direction::Negative, _) => {
                return Err(format!(
                    "attribute {}: direction is both or positive (negative is a row's)",
                    a.code
                ))
            }
            (Direction::Positive, None) => {
                return Err(format!(
                    "attribute {}: a positive entry needs reverse = \"negate\" or \"azimuth\"",
                    a.code
                ))
            }
            (Direction::Both, Some(_)) => {
                return Err(format!("attribute {}: reverse is for direction = \"positive\" entries", a.code))
            }
            _ => {}
        }
        if file.attribute[..i].iter().any(|b| b.code == a.code) {
            return Err(format!("attribute code {} appears twice", a.code));
        }
    }
    Ok(file.attribute)
}

/// The compiled-in catalogue.
pub fn catalogue() -> &'static [AttributeCode] {
    static CAT: OnceLock<Vec<AttributeCode>> = OnceLock::new();
    // The file is part of the source tree and checked by a test, so a parse failure is a build defect.
    CAT.get_or_init(|| parse_catalogue(CATALOGUE_TOML).expect("schemas/gdf-attributes.toml is valid"))
}

/// The catalogue entry of `code`.
pub fn attribute(code: &str) -> Option<&'static AttributeCode> {
    catalogue().iter().find(|a| a.code == code)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalogue_parses_and_has_the_required_codes() {
        let cat = parse_catalogue(CATALOGUE_TOML).unwrap();
        for (code, unit) in
            [("GT", ""), ("RA", "m"), ("CU", "1/m"), ("CP", "m"), ("HD", "deg"), ("SL", "%"), ("EL", "m")]
        {
            let a = cat.iter().find(|a| a.code == code).unwrap_or_else(|| panic!("{code} missing"));
            assert_eq!(a.unit, unit, "{code}");
        }
        assert_eq!(attribute("RA").unwrap().decimals(), 3);
        assert_eq!(attribute("CU").unwrap().decimals(), 7);
        assert_eq!(attribute("GT").unwrap().decimals(), 0);
        assert_eq!(attribute("EL").unwrap().decimals(), 2);
        assert_eq!(attribute("CS").unwrap().extent, Extent::Start);
        assert_eq!(attribute("HD").unwrap().direction, Direction::Positive);
        assert_eq!(attribute("HD").unwrap().reverse, Some(Reverse::Azimuth));
        assert_eq!(attribute("RA").unwrap().reverse, Some(Reverse::Negate));
        assert_eq!(attribute("EL").unwrap().reverse, None);
        assert_eq!(Reverse::Azimuth.apply(270.5), 90.5);
        assert_eq!(Reverse::Azimuth.apply(90.0), 270.0);
        assert_eq!(Reverse::Negate.apply(-2.5), 2.5);
    }

    #[test]
    fn bad_catalogues_are_rejected() {
        let one = |code: &str, scale: f64| {
            format!("[[attribute]]\ncode = \"{code}\"\nname = \"x\"\nunit = \"m\"\nscale = {scale}\nextent = \"point\"\ndirection = \"both\"\n")
        };
        assert!(parse_catalogue(&one("R", 1.0)).unwrap_err().contains("two upper-case"));
        assert!(parse_catalogue(&one("RA", 0.0)).unwrap_err().contains("positive"));
        assert!(parse_catalogue(&(one("RA", 1.0) + &one("RA", 1.0))).unwrap_err().contains("twice"));
        assert!(parse_catalogue("[[attribute]]\ncode = 1").is_err());
        let directed =
            |direction: &str, reverse: &str| one("RA", 1.0).replace("\"both\"", direction) + reverse;
        assert!(parse_catalogue(&directed("\"positive\"", "")).unwrap_err().contains("needs reverse"));
        assert!(parse_catalogue(&directed("\"negative\"", "")).unwrap_err().contains("is a row's"));
        assert!(parse_catalogue(&directed("\"both\"", "reverse = \"negate\"\n"))
            .unwrap_err()
            .contains("for direction"));
        assert!(parse_catalogue(&directed("\"positive\"", "reverse = \"negate\"\n")).is_ok());
    }
}
