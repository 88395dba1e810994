//! Design checks of recovered elements against a design-speed table (thesis §2.2.1,
//! table 2.2, eq. 2.2; clothoid `R/3 ≤ A ≤ R`). The table is data:
//! `schemas/design-speed-ras-l.toml` at the repository root, compiled in.

use serde::Deserialize;
use trasse_core::{Alignment, Element, ElementKind, Error, Result};

/// The RAS-L table as shipped.
pub const RAS_L_TOML: &str = include_str!("../../../schemas/design-speed-ras-l.toml");

/// One row: minimum radius and arc length for a design speed.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct SpeedRow {
    /// Design speed V_e, km/h.
    pub design_speed_kmh: f64,
    /// Minimum arc radius, m.
    pub min_radius_m: f64,
    /// Minimum arc length, m.
    pub min_arc_length_m: f64,
}

/// Clothoid parameter bounds relative to the radius it leads into.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct ClothoidRule {
    /// Lower bound of `A/R` (1/3).
    pub min_parameter_per_radius: f64,
    /// Upper bound of `A/R` (1).
    pub max_parameter_per_radius: f64,
}

/// Longest tangent per km/h of design speed.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct TangentRule {
    /// m per km/h (20).
    pub max_tangent_length_per_kmh: f64,
}

/// A design-speed table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct DesignTable {
    /// Rows in increasing speed.
    pub speed: Vec<SpeedRow>,
    /// Clothoid rule.
    pub clothoid: ClothoidRule,
    /// Tangent rule.
    pub tangent: TangentRule,
}

impl DesignTable {
    /// The shipped RAS-L table.
    pub fn ras_l() -> Self {
        Self::parse(RAS_L_TOML).expect("the shipped design table parses")
    }

    /// Parses a table in the format of `schemas/design-speed-ras-l.toml`.
    pub fn parse(text: &str) -> Result<Self> {
        let mut t: DesignTable = toml::from_str(text).map_err(|e| {
            Error::parse(
                trasse_core::Location {
                    path: None,
                    line: None,
                    byte_offset: e.span().map(|s| s.start as u64),
                },
                "a design-speed table (TOML: [[speed]], [clothoid], [tangent])",
                Some(e.message().to_string()),
            )
        })?;
        if t.speed.is_empty() {
            return Err(Error::invalid("design-speed table", "has no [[speed]] rows"));
        }
        t.speed.sort_by(|a, b| a.design_speed_kmh.total_cmp(&b.design_speed_kmh));
        Ok(t)
    }

    /// The row for a design speed: that speed's or the next higher one's.
    pub fn row(&self, design_speed_kmh: f64) -> Result<SpeedRow> {
        self.speed.iter().copied().find(|r| r.design_speed_kmh >= design_speed_kmh - 1e-9).ok_or_else(|| {
            Error::invalid(
                "design speed",
                format!(
                    "{design_speed_kmh} km/h is above the table's highest speed ({} km/h)",
                    self.speed[self.speed.len() - 1].design_speed_kmh
                ),
            )
        })
    }

    /// Verdict for one element at a design speed: `ok`, or what failed (`; `-joined).
    pub fn check_element(&self, e: &Element, row: &SpeedRow) -> String {
        let mut fails = vec![];
        match e.kind {
            ElementKind::Arc => {
                let r = 1.0 / e.curvature_start_per_m.abs();
                if r < row.min_radius_m {
                    fails.push(format!("radius {r:.1} m < min {} m", row.min_radius_m));
                }
                if e.length_m < row.min_arc_length_m {
                    fails.push(format!("arc length {:.1} m < min {} m", e.length_m, row.min_arc_length_m));
                }
            }
            ElementKind::Clothoid => {
                let k = e.curvature_start_per_m.abs().max(e.curvature_end_per_m.abs());
                if let (Some(a), true) = (e.clothoid_parameter_m(), k > 0.0) {
                    let r = 1.0 / k;
                    let (lo, hi) = (
                        self.clothoid.min_parameter_per_radius * r,
                        self.clothoid.max_parameter_per_radius * r,
                    );
                    if a < lo - 1e-9 {
                        fails.push(format!("clothoid A {a:.1} m < R/3 = {lo:.1} m"));
                    }
                    if a > hi + 1e-9 {
                        fails.push(format!("clothoid A {a:.1} m > R = {hi:.1} m"));
                    }
                }
            }
            ElementKind::Line => {
                let max = self.tangent.max_tangent_length_per_kmh * row.design_speed_kmh;
                if e.length_m > max {
                    fails.push(format!("tangent {:.0} m > max {max:.0} m", e.length_m));
                }
            }
        }
        if fails.is_empty() {
            "ok".into()
        } else {
            fails.join("; ")
        }
    }

    /// Writes every element's verdict into its quality record.
    pub fn check(&self, alignment: &mut Alignment, design_speed_kmh: f64) -> Result<()> {
        let row = self.row(design_speed_kmh)?;
        for e in &mut alignment.elements {
            let verdict = self.check_element(e, &row);
            e.quality.get_or_insert_with(Default::default).design_check = Some(verdict);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::Pose;

    #[test]
    fn table_2_2_rows_and_checks() {
        let t = DesignTable::ras_l();
        assert_eq!(t.speed.len(), 7);
        let r = t.row(80.0).unwrap();
        assert_eq!((r.min_radius_m, r.min_arc_length_m), (250.0, 45.0));
        assert_eq!(t.row(75.0).unwrap().design_speed_kmh, 80.0);
        assert!(t.row(130.0).is_err());
        let p = Pose::new(0.0, 0.0, 0.0);
        let ok = Element::arc(p, 60.0, 1.0 / 300.0).unwrap();
        assert_eq!(t.check_element(&ok, &r), "ok");
        let tight = Element::arc(p, 40.0, -1.0 / 200.0).unwrap();
        assert_eq!(t.check_element(&tight, &r), "radius 200.0 m < min 250 m; arc length 40.0 m < min 45 m");
        // A = √(R·L) = √(500·50) = 158 m ≥ R/3 = 167 m fails; L = 200 → A = 316 ok.
        let short = Element::clothoid(p, 50.0, 0.0, 1.0 / 500.0).unwrap();
        assert!(t.check_element(&short, &r).starts_with("clothoid A 158.1 m < R/3"));
        let good = Element::clothoid(p, 200.0, 0.0, 1.0 / 500.0).unwrap();
        assert_eq!(t.check_element(&good, &r), "ok");
        let long = Element::line(p, 1700.0).unwrap();
        assert_eq!(t.check_element(&long, &r), "tangent 1700 m > max 1600 m");
        assert!(DesignTable::parse("speed = 3").is_err());
    }
}
