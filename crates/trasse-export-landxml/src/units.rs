//! LandXML units (`Units/Metric` or `Units/Imperial`) and the direction convention.
//!
//! The XSD (`Units` annotation): "All angular and direction values default to radians
//! unless otherwise noted. Angular values … are measured counter-clockwise from
//! east=0. Horizontal directions … are measured counter-clockwise from 0 degrees =
//! north". So a LandXML direction `d` is the core azimuth (clockwise from north) as
//! `θ = −d`, and the writer writes `d = 2π − θ`.

use crate::dom::{Node, Source};
use std::f64::consts::TAU;
use trasse_core::error::{Error, Result};

/// An angular unit of LandXML (`angularType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngleUnit {
    /// Radians (the default).
    Radians,
    /// Grads (gon), 400 per turn.
    Grads,
    /// Decimal degrees.
    DecimalDegrees,
    /// Degrees written as `dd.mmss` (e.g. `45.3025` = 45°30′25″).
    DecimalDms,
}

impl AngleUnit {
    /// Parses the XSD enumeration value.
    fn parse(s: &str) -> Option<Self> {
        match s.trim() {
            "radians" => Some(AngleUnit::Radians),
            "grads" => Some(AngleUnit::Grads),
            "decimal degrees" => Some(AngleUnit::DecimalDegrees),
            "decimal dd.mm.ss" => Some(AngleUnit::DecimalDms),
            _ => None,
        }
    }

    /// A value in this unit, in radians.
    pub fn to_rad(self, v: f64) -> f64 {
        match self {
            AngleUnit::Radians => v,
            AngleUnit::Grads => v * TAU / 400.0,
            AngleUnit::DecimalDegrees => v.to_radians(),
            AngleUnit::DecimalDms => {
                let sign = v.signum();
                let a = v.abs();
                let deg = a.trunc();
                let minutes = ((a - deg) * 100.0 + 1e-9).trunc();
                let seconds = ((a - deg) * 100.0 - minutes) * 100.0;
                sign * (deg + minutes / 60.0 + seconds / 3600.0).to_radians()
            }
        }
    }
}

/// The units a file declares, as factors to metres and radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Units {
    /// Metres per file length unit.
    pub linear_m: f64,
    /// Metres per file elevation unit.
    pub elevation_m: f64,
    /// Unit of angles (`delta`, `theta`).
    pub angular: AngleUnit,
    /// Unit of directions (`dir`, `dirStart`, `dirEnd`).
    pub direction: AngleUnit,
}

impl Default for Units {
    fn default() -> Self {
        Units { linear_m: 1.0, elevation_m: 1.0, angular: AngleUnit::Radians, direction: AngleUnit::Radians }
    }
}

/// Metres per unit of the XSD's linear unit names (metric and imperial).
fn linear_factor(name: &str) -> Option<f64> {
    Some(match name.trim() {
        "meter" => 1.0,
        "millimeter" => 1e-3,
        "centimeter" => 1e-2,
        "kilometer" => 1e3,
        "foot" | "feet" => 0.3048,
        "USSurveyFoot" => 1200.0 / 3937.0,
        "inch" => 0.0254,
        "mile" | "miles" => 1609.344,
        _ => return None,
    })
}

impl Units {
    /// Reads `Units/Metric` or `Units/Imperial`; `None` (no `Units`) gives metres and
    /// radians. An unknown unit is an error naming the element's line.
    pub(crate) fn read(units: Option<&Node>, src: &Source, warnings: &mut Vec<String>) -> Result<Self> {
        let mut out = Units::default();
        let Some(units) = units else {
            warnings.push(format!("{}: no <Units>: assuming metres and radians", src.location(0)));
            return Ok(out);
        };
        let Some(system) = units.children.iter().find(|c| c.name == "Metric" || c.name == "Imperial") else {
            return Err(Error::parse(
                src.location(units.offset),
                "<Metric> or <Imperial> inside <Units>",
                None,
            ));
        };
        let unit_err = |attr: &str, value: &str, expected: &str| {
            Error::parse(
                src.location(system.offset),
                format!("{attr} of <{}> to be one of {expected}", system.name),
                Some(format!("\"{value}\"")),
            )
        };
        const LINEAR: &str = "meter, millimeter, centimeter, kilometer, foot, USSurveyFoot, inch, mile";
        match system.attr("linearUnit") {
            Some(v) => out.linear_m = linear_factor(v).ok_or_else(|| unit_err("linearUnit", v, LINEAR))?,
            None => warnings.push(format!(
                "{}: <{}> has no linearUnit: assuming meter",
                src.location(system.offset),
                system.name
            )),
        }
        out.elevation_m = match system.attr("elevationUnit") {
            Some(v) => linear_factor(v).ok_or_else(|| unit_err("elevationUnit", v, LINEAR))?,
            None if system.name == "Imperial" => out.linear_m,
            None => 1.0,
        };
        const ANGLES: &str = "radians, grads, decimal degrees, decimal dd.mm.ss";
        for (attr, slot) in [("angularUnit", &mut out.angular), ("directionUnit", &mut out.direction)] {
            if let Some(v) = system.attr(attr) {
                *slot = AngleUnit::parse(v).ok_or_else(|| unit_err(attr, v, ANGLES))?;
            }
        }
        Ok(out)
    }

    /// A LandXML direction value (file unit) as a core azimuth, rad, per the XSD.
    pub fn direction_to_azimuth(&self, dir: f64) -> f64 {
        trasse_core::angle::normalize_azimuth(-self.direction.to_rad(dir))
    }
}

/// A core azimuth as a LandXML direction in decimal degrees (counter-clockwise from
/// north, `[0, 360)`), as the writer declares `directionUnit="decimal degrees"`.
pub fn azimuth_to_direction_deg(azimuth_rad: f64) -> f64 {
    let d = trasse_core::angle::normalize_azimuth(-azimuth_rad).to_degrees();
    if d >= 360.0 {
        0.0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angle_units() {
        assert!((AngleUnit::Grads.to_rad(100.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((AngleUnit::DecimalDegrees.to_rad(180.0) - std::f64::consts::PI).abs() < 1e-15);
        let dms = AngleUnit::DecimalDms.to_rad(45.3025);
        assert!((dms.to_degrees() - (45.0 + 30.0 / 60.0 + 25.0 / 3600.0)).abs() < 1e-9);
    }

    #[test]
    fn directions_are_counter_clockwise_from_north() {
        let u = Units::default();
        // LandXML 90° (west, counter-clockwise from north) is azimuth 270°.
        let az = u.direction_to_azimuth(std::f64::consts::FRAC_PI_2);
        assert!((az.to_degrees() - 270.0).abs() < 1e-12);
        assert!((azimuth_to_direction_deg(std::f64::consts::FRAC_PI_2) - 270.0).abs() < 1e-12);
        assert_eq!(azimuth_to_direction_deg(0.0), 0.0);
    }
}
