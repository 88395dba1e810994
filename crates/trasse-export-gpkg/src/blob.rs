//! GeoPackage geometry blobs (GeoPackage 1.3 §2.1.3): the `GP` header with srs_id and
//! envelope, followed by ISO WKB, little-endian.
//!
//! Hand-written rather than through geozero: two geometry types, ~60 lines, no extra
//! dependency; GDAL's `validate_gpkg.py` checks every blob we write (see `.ci/checks/gpkg.sh`).

use crate::model::Geometry;

/// WKB geometry type codes (ISO: + 1000 with Z).
const WKB_POINT: u32 = 1;
const WKB_POINT_Z: u32 = 1001;
const WKB_LINESTRING: u32 = 2;

/// Flags byte: little-endian header (bit 0), envelope `[minx, maxx, miny, maxy]` (bits 1–3 = 1).
const FLAGS_LE_XY_ENVELOPE: u8 = 0b0000_0011;
/// Flags byte: little-endian header, no envelope (what GDAL writes for points).
const FLAGS_LE_NO_ENVELOPE: u8 = 0b0000_0001;

/// ISO WKB (little-endian) of `geometry`.
#[cfg(feature = "gdal")]
pub fn wkb(geometry: &Geometry) -> Vec<u8> {
    let mut b = Vec::with_capacity(32);
    wkb_into(geometry, &mut b);
    b
}

/// Appends the ISO WKB (little-endian) of `geometry` to `b`.
fn wkb_into(geometry: &Geometry, b: &mut Vec<u8>) {
    b.push(1); // little-endian
    match geometry {
        Geometry::Point(x, y) => {
            b.extend_from_slice(&WKB_POINT.to_le_bytes());
            b.extend_from_slice(&x.to_le_bytes());
            b.extend_from_slice(&y.to_le_bytes());
        }
        Geometry::PointZ(x, y, z) => {
            b.extend_from_slice(&WKB_POINT_Z.to_le_bytes());
            for v in [x, y, z] {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        Geometry::LineString(pts) => {
            b.extend_from_slice(&WKB_LINESTRING.to_le_bytes());
            b.extend_from_slice(&(pts.len() as u32).to_le_bytes());
            for (x, y) in pts {
                b.extend_from_slice(&x.to_le_bytes());
                b.extend_from_slice(&y.to_le_bytes());
            }
        }
    }
}

/// Encodes `geometry` as a GeoPackage blob in `srs_id`: points without an envelope (as
/// GDAL writes them), line strings with their xy envelope.
#[cfg(test)]
pub fn encode(geometry: &Geometry, srs_id: i32) -> Vec<u8> {
    let mut b = Vec::with_capacity(64);
    encode_into(geometry, srs_id, &mut b);
    b
}

/// The GeoPackage blob of `geometry` in `srs_id` (points without an envelope, as GDAL
/// writes them; line strings with their xy envelope) appended to `b`: the writer reuses
/// one buffer for all rows.
pub fn encode_into(geometry: &Geometry, srs_id: i32, b: &mut Vec<u8>) {
    b.extend_from_slice(b"GP");
    b.push(0); // version 1 of the blob format
    match geometry {
        Geometry::Point(..) | Geometry::PointZ(..) => {
            b.push(FLAGS_LE_NO_ENVELOPE);
            b.extend_from_slice(&srs_id.to_le_bytes());
        }
        Geometry::LineString(_) => {
            let (min_x, min_y, max_x, max_y) = geometry.envelope();
            b.push(FLAGS_LE_XY_ENVELOPE);
            b.extend_from_slice(&srs_id.to_le_bytes());
            for v in [min_x, max_x, min_y, max_y] {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    wkb_into(geometry, b);
}

fn f64_at(b: &[u8], at: usize, le: bool) -> Option<f64> {
    let bytes: [u8; 8] = b.get(at..at + 8)?.try_into().ok()?;
    Some(if le { f64::from_le_bytes(bytes) } else { f64::from_be_bytes(bytes) })
}

fn u32_at(b: &[u8], at: usize, le: bool) -> Option<u32> {
    let bytes: [u8; 4] = b.get(at..at + 4)?.try_into().ok()?;
    Some(if le { u32::from_le_bytes(bytes) } else { u32::from_be_bytes(bytes) })
}

/// Envelope of a 2D point or line-string WKB, `[minx, maxx, miny, maxy]`.
fn wkb_envelope(w: &[u8]) -> Option<[f64; 4]> {
    let le = *w.first()? == 1;
    let ty = u32_at(w, 1, le)? % 1000;
    let pts: Vec<(f64, f64)> = match ty {
        WKB_POINT => vec![(f64_at(w, 5, le)?, f64_at(w, 13, le)?)],
        WKB_LINESTRING => {
            let n = u32_at(w, 5, le)? as usize;
            (0..n)
                .map(|i| Some((f64_at(w, 9 + 16 * i, le)?, f64_at(w, 17 + 16 * i, le)?)))
                .collect::<Option<_>>()?
        }
        _ => return None,
    };
    Some(
        pts.iter()
            .fold([f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY], |e, &(x, y)| {
                [e[0].min(x), e[1].max(x), e[2].min(y), e[3].max(y)]
            }),
    )
}

/// What the `ST_*` SQL functions of the R-tree triggers need from a blob: `None` for an
/// empty geometry (or one this decoder does not understand), else `[minx, maxx, miny, maxy]`.
pub fn envelope(blob: &[u8]) -> Option<[f64; 4]> {
    if blob.len() < 8 || &blob[..2] != b"GP" {
        return None;
    }
    let flags = blob[3];
    let le = flags & 1 == 1;
    if flags & 0b0001_0000 != 0 {
        return None; // empty geometry
    }
    let env_len = match (flags >> 1) & 0b111 {
        0 => 0,
        1 => 32,
        2 | 3 => 48,
        4 => 64,
        _ => return None,
    };
    if env_len > 0 {
        return Some([
            f64_at(blob, 8, le)?,
            f64_at(blob, 16, le)?,
            f64_at(blob, 24, le)?,
            f64_at(blob, 32, le)?,
        ]);
    }
    wkb_envelope(blob.get(8..)?)
}

/// Registers `ST_MinX`, `ST_MaxX`, `ST_MinY`, `ST_MaxY` and `ST_IsEmpty`, the functions
/// the standard GeoPackage R-tree triggers call (GDAL registers its own when it opens a file).
pub fn register_functions(conn: &rusqlite::Connection) -> rusqlite::Result<()> {
    use rusqlite::functions::FunctionFlags;
    use rusqlite::types::ValueRef;
    let flags = FunctionFlags::SQLITE_UTF8 | FunctionFlags::SQLITE_DETERMINISTIC;
    for (name, idx) in [("ST_MinX", 0usize), ("ST_MaxX", 1), ("ST_MinY", 2), ("ST_MaxY", 3)] {
        conn.create_scalar_function(name, 1, flags, move |ctx| {
            Ok(match ctx.get_raw(0) {
                ValueRef::Blob(b) => envelope(b).map(|e| e[idx]),
                _ => None,
            })
        })?;
    }
    conn.create_scalar_function("ST_IsEmpty", 1, flags, |ctx| {
        Ok(match ctx.get_raw(0) {
            ValueRef::Blob(b) => Some(i64::from(envelope(b).is_none())),
            _ => None,
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_and_line_blobs_round_trip_their_envelope() {
        let p = encode(&Geometry::Point(513_223.5, 5_403_015.5), 25832);
        assert_eq!(&p[..4], b"GP\x00\x01");
        assert_eq!(i32::from_le_bytes(p[4..8].try_into().unwrap()), 25832);
        assert_eq!(p.len(), 8 + 21);
        assert_eq!(envelope(&p), Some([513_223.5, 513_223.5, 5_403_015.5, 5_403_015.5]));
        let l = encode(&Geometry::LineString(vec![(1.0, 5.0), (3.0, -2.0), (2.0, 0.0)]), -1);
        assert_eq!(l.len(), 8 + 32 + 9 + 3 * 16);
        assert_eq!(envelope(&l), Some([1.0, 3.0, -2.0, 5.0]));
        // Without the header envelope the WKB is read.
        let mut no_env = l[..8].to_vec();
        no_env[3] = FLAGS_LE_NO_ENVELOPE;
        no_env.extend_from_slice(&l[40..]);
        assert_eq!(envelope(&no_env), Some([1.0, 3.0, -2.0, 5.0]));
        let mut empty = p.clone();
        empty[3] |= 0b0001_0000;
        assert_eq!(envelope(&empty), None);
        assert_eq!(envelope(b"XX"), None);
    }
}
