//! # trasse-export-geojson: the alignment as GeoJSON for web maps
//!
//! An RFC 7946 `FeatureCollection` in WGS84 longitude/latitude (RFC 7946 §4: no `crs`
//! member, positions `[lon, lat]`), one `LineString` feature per horizontal element,
//! densified so that chords stay within 1 cm of the element (in the grid, before the
//! conversion) and rounded to 7 decimals (≤ 1.1 cm, RFC 7946 §11.2 advises 6–7).
//! Properties: `drive_id`, `alignment`, `seq`, `kind`, `length`, `sta_start`, `sta_end`,
//! `radius` (arcs), `radius_start`/`radius_end` (`null` for a straight end), `clothoid_a`,
//! `rot` (`cw`/`ccw`), `k_start`/`k_end` (1/m, positive left). The collection carries a
//! `bbox`. A drive without a CRS cannot be placed on the globe: an error says so.

use serde_json::{json, Map, Value};
use std::path::Path;
use trasse_core::alignment::Rotation;
use trasse_core::atomic::write_bytes_atomically;
use trasse_core::registry::{ExportInput, Exporter};
use trasse_core::{Element, Result};

/// Largest distance between a written chord and the element, m.
pub const MAX_CHORD_ERROR_M: f64 = 0.01;
/// Decimals of the written longitudes/latitudes.
pub const DECIMALS: i32 = 7;

fn round(deg: f64) -> f64 {
    let p = 10f64.powi(DECIMALS);
    (deg * p).round() / p
}

/// A number, or `null` when not finite (JSON has no NaN/inf).
fn num(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn radius_or_null(k: f64) -> Value {
    if k == 0.0 {
        Value::Null
    } else {
        num(1.0 / k.abs())
    }
}

fn properties(
    drive_id: &str,
    alignment: &str,
    seq: usize,
    e: &Element,
    sta_start: f64,
) -> Map<String, Value> {
    let mut p = Map::new();
    p.insert("drive_id".into(), json!(drive_id));
    p.insert("alignment".into(), json!(alignment));
    p.insert("seq".into(), json!(seq));
    p.insert("kind".into(), json!(e.kind.as_str()));
    p.insert("length".into(), num(e.length_m));
    p.insert("sta_start".into(), num(sta_start));
    p.insert("sta_end".into(), num(sta_start + e.length_m));
    p.insert("radius".into(), e.radius_m().map_or(Value::Null, num));
    p.insert("radius_start".into(), radius_or_null(e.curvature_start_per_m));
    p.insert("radius_end".into(), radius_or_null(e.curvature_end_per_m));
    p.insert("clothoid_a".into(), e.clothoid_parameter_m().map_or(Value::Null, num));
    let rot = e.rotation().map(|r| if r == Rotation::Cw { "cw" } else { "ccw" });
    p.insert("rot".into(), rot.map_or(Value::Null, |r| json!(r)));
    p.insert("k_start".into(), num(e.curvature_start_per_m));
    p.insert("k_end".into(), num(e.curvature_end_per_m));
    p
}

/// The drive's alignments as a GeoJSON `FeatureCollection` value.
pub fn feature_collection(input: &ExportInput<'_>) -> Result<Value> {
    let crs = input.require_crs("GeoJSON")?;
    let mut features = Vec::new();
    let mut bbox = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for a in input.alignments {
        for (i, (e, sta)) in a.elements.iter().zip(a.element_stations_m()).enumerate() {
            let mut coords = Vec::new();
            for p in e.densify(0.0, e.length_m, MAX_CHORD_ERROR_M) {
                let (lat, lon) = crs.to_geographic(p.easting_m, p.northing_m)?;
                let (lon, lat) = (round(lon), round(lat));
                bbox = [bbox[0].min(lon), bbox[1].min(lat), bbox[2].max(lon), bbox[3].max(lat)];
                coords.push(json!([lon, lat]));
            }
            features.push(json!({
                "type": "Feature",
                "geometry": { "type": "LineString", "coordinates": coords },
                "properties": properties(input.drive_id, &a.name, i + 1, e, sta),
            }));
        }
    }
    let mut fc = json!({ "type": "FeatureCollection", "features": features });
    if bbox[0].is_finite() {
        fc["bbox"] = json!(bbox);
    }
    Ok(fc)
}

/// Exporter `geojson`: the FeatureCollection described in the crate docs.
#[derive(Debug, Clone, Copy, Default)]
pub struct GeoJsonExporter;

impl Exporter for GeoJsonExporter {
    fn name(&self) -> &'static str {
        "geojson"
    }
    fn description(&self) -> &'static str {
        "GeoJSON (RFC 7946, WGS84 lon/lat): one LineString per element, for web maps"
    }
    fn extension(&self) -> &'static str {
        "geojson"
    }
    fn export(&self, input: &ExportInput<'_>, path: &Path) -> Result<()> {
        let mut text = serde_json::to_string(&feature_collection(input)?).expect("JSON values serialise");
        text.push('\n');
        write_bytes_atomically(path, text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trasse_core::alignment::ElementSpec;
    use trasse_core::crs::Crs;
    use trasse_core::{Alignment, Pose};

    fn alignment() -> Alignment {
        Alignment::from_chain(
            "A1",
            Pose::new(513_223.539, 5_403_015.518, 0.2),
            100.0,
            &[
                ElementSpec::Line { length_m: 120.0 },
                ElementSpec::Clothoid {
                    length_m: 60.0,
                    curvature_start_per_m: 0.0,
                    curvature_end_per_m: -1.0 / 300.0,
                },
                ElementSpec::Arc { length_m: 90.0, curvature_per_m: -1.0 / 300.0 },
            ],
        )
        .unwrap()
    }

    fn input<'a>(a: &'a [Alignment], crs: Option<&'a str>) -> ExportInput<'a> {
        ExportInput {
            drive_id: "d9",
            alignments: a,
            trajectory: None,
            curvature: &[],
            crs,
            drive: None,
            layout: None,
        }
    }

    #[test]
    fn parses_back_with_coordinates_of_the_crs() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("d9.geojson");
        let a = [alignment()];
        GeoJsonExporter.export(&input(&a, Some("EPSG:25832")), &path).unwrap();
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        assert_eq!(v["type"], "FeatureCollection");
        assert!(v.get("crs").is_none(), "RFC 7946 has no crs member");
        let features = v["features"].as_array().unwrap();
        assert_eq!(features.len(), 3);
        let crs = Crs::parse("EPSG:25832").unwrap();
        for (f, e) in features.iter().zip(&a[0].elements) {
            assert_eq!(f["geometry"]["type"], "LineString");
            let coords = f["geometry"]["coordinates"].as_array().unwrap();
            let poses = e.densify(0.0, e.length_m, MAX_CHORD_ERROR_M);
            assert_eq!(coords.len(), poses.len());
            for (c, p) in coords.iter().zip(&poses) {
                let (lat, lon) = crs.to_geographic(p.easting_m, p.northing_m).unwrap();
                let (x, y) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
                assert!(
                    (x - lon).abs() <= 0.5e-7 + 1e-12 && (y - lat).abs() <= 0.5e-7 + 1e-12,
                    "{x} {y} vs {lon} {lat}"
                );
            }
        }
        // The start is the point of dependencies.md: (9.18°, 48.78°) in EPSG:25832.
        let first = &features[0]["geometry"]["coordinates"][0];
        assert_eq!((first[0].as_f64().unwrap(), first[1].as_f64().unwrap()), (9.18, 48.78));
        let p = &features[2]["properties"];
        assert_eq!(
            (p["kind"].as_str(), p["rot"].as_str(), p["seq"].as_u64()),
            (Some("arc"), Some("cw"), Some(3))
        );
        assert!((p["radius"].as_f64().unwrap() - 300.0).abs() < 1e-9);
        assert_eq!(
            (p["sta_start"].as_f64(), p["sta_end"].as_f64(), p["length"].as_f64()),
            (Some(280.0), Some(370.0), Some(90.0))
        );
        let s = &features[1]["properties"];
        assert!(s["radius"].is_null() && s["radius_start"].is_null());
        assert!((s["clothoid_a"].as_f64().unwrap() - (300.0f64 * 60.0).sqrt()).abs() < 1e-9);
        let bbox = v["bbox"].as_array().unwrap();
        assert_eq!(bbox[0].as_f64(), Some(9.18));
        assert!(bbox[3].as_f64().unwrap() > 48.78);
    }

    #[test]
    fn no_crs_fails_and_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let a = [alignment()];
        let e =
            GeoJsonExporter.export(&input(&a, None), &dir.path().join("x.geojson")).unwrap_err().to_string();
        assert!(e.contains("GeoJSON") && e.contains("needs a CRS"), "{e}");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
