//! Trajectory CSV (drive-formats.md, last section; see `formats/trajectory-csv.md`):
//! a header row naming the columns, then one point per row. Recognised columns
//! (case-insensitive): `time`; `x`/`easting`/`e`, `y`/`northing`/`n`,
//! `z`/`alt`/`height` (or `height_orthometric`/`height_orthometric_egm96`/`height_ellipsoidal`, which also set the
//! trajectory's [`HeightDatum`]); or `lat`, `lon` in WGS84 degrees. The columns trasse itself
//! writes (`heading_deg`, `speed_mps`, `sigma_e_m`, `sigma_n_m`, `source`) are read
//! too, others ignored. Delimiter: `,` (or `;`/tab when the header has no comma).

use crate::text::{is_comment, read_file, Bad, Ctx, Lines, ParseStats};
use std::path::Path;
use trasse_core::crs::Crs;
use trasse_core::error::{Error, Location, Result};
use trasse_core::registry::{ImportOptions, ImportReport, Imported, Importer};
use trasse_core::{HeightDatum, Trajectory, TrajectoryEpoch, TrajectorySource};

const MAX_COLUMNS: usize = 64;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Col {
    Time,
    X,
    Y,
    Z,
    Lat,
    Lon,
    HeadingDeg,
    Speed,
    SigmaE,
    SigmaN,
    Source,
}

fn column_of(name: &str) -> Option<Col> {
    Some(match name {
        "time" | "t" | "time_s" | "gps_time" => Col::Time,
        "x" | "easting" | "e" => Col::X,
        "y" | "northing" | "n" => Col::Y,
        "z" | "alt" | "height" | "height_ellipsoidal" | "height_orthometric" | "height_orthometric_egm96" => {
            Col::Z
        }
        "lat" | "latitude" => Col::Lat,
        "lon" | "longitude" => Col::Lon,
        "heading_deg" => Col::HeadingDeg,
        "speed_mps" => Col::Speed,
        "sigma_e_m" => Col::SigmaE,
        "sigma_n_m" => Col::SigmaN,
        "source" => Col::Source,
        _ => return None,
    })
}

/// Reads a trajectory CSV strictly (the first bad row is an error). `crs` is the CRS
/// of x/y (`--crs`), or the target grid for lat/lon input (default: the UTM zone of
/// the first point); without it x/y are a local engineering frame.
pub fn read_trajectory_csv(path: &Path, crs: Option<&str>) -> Result<Trajectory> {
    let data = read_file(path)?;
    Ok(parse_trajectory_csv(&data, path, crs, &ImportOptions::default())?.0)
}

/// Parses a trajectory CSV held in memory (`path` names it in errors).
pub fn parse_trajectory_csv(
    data: &[u8],
    path: &Path,
    crs: Option<&str>,
    options: &ImportOptions,
) -> Result<(Trajectory, ParseStats)> {
    let mut ctx = Ctx::new(path, options);
    let mut lines = Lines::new(data).filter(|(_, _, l)| !is_comment(l));
    let Some((hline, hoff, header)) = lines.next() else {
        return Err(Error::parse(
            Location::file(path),
            "a header row naming the columns",
            Some("nothing".into()),
        ));
    };
    let delim = [b',', b';', b'\t'].into_iter().find(|d| header.contains(d)).unwrap_or(b',');
    let mut cols: [Option<Col>; MAX_COLUMNS] = [None; MAX_COLUMNS];
    let mut ncols = 0;
    for name in header.split(|b| *b == delim) {
        if ncols == MAX_COLUMNS {
            return Err(Error::parse(ctx.at(hline, hoff), "at most 64 columns", None));
        }
        let name = String::from_utf8_lossy(name).trim().trim_matches('"').to_ascii_lowercase();
        let col = column_of(&name);
        if let Some(c) = col.filter(|c| cols[..ncols].contains(&Some(*c))) {
            return Err(Error::parse(
                ctx.at(hline, hoff),
                format!("each column once (column `{name}` repeats {c:?})"),
                None,
            ));
        }
        cols[ncols] = col;
        ncols += 1;
    }
    let has = |c: Col| cols[..ncols].contains(&Some(c));
    // The datum as trasse's own header names it (`height_orthometric`, …), else unknown.
    let header_text = String::from_utf8_lossy(header).to_ascii_lowercase();
    let height_datum = [HeightDatum::Ellipsoidal, HeightDatum::Orthometric, HeightDatum::OrthometricEgm96]
        .into_iter()
        .find(|d| header_text.split(delim as char).any(|n| n.trim().trim_matches('"') == d.csv_column()))
        .unwrap_or(HeightDatum::Unknown);
    let geographic = !(has(Col::X) && has(Col::Y));
    if geographic && !(has(Col::Lat) && has(Col::Lon)) {
        return Err(Error::parse(
            ctx.at(hline, hoff),
            "a header with columns x/easting/e and y/northing/n, or lat and lon",
            Some(crate::text::show(header)),
        ));
    }
    let mut grid = match crs {
        Some(c) => Some(Crs::parse(c)?),
        None => None,
    };
    let mut epochs: Vec<TrajectoryEpoch> = Vec::with_capacity(data.len() / 40);
    let mut prev_t: Option<f64> = None;
    for (line_no, offset, line) in lines {
        let row = match parse_row(line, delim, &cols[..ncols], geographic) {
            Ok(r) => r,
            Err(bad) => {
                ctx.bad(line_no, offset, bad)?;
                continue;
            }
        };
        let mut e = row;
        if geographic {
            let g = match &grid {
                Some(g) => g,
                None => grid.insert(Crs::utm_for(e.easting_m, e.northing_m)?),
            };
            let (east, north) = g.to_grid(e.easting_m, e.northing_m)?;
            (e.easting_m, e.northing_m) = (east, north);
        }
        if has(Col::Time) {
            if !ctx.time_order(prev_t, e.time_s, line_no, offset)? {
                continue;
            }
            prev_t = Some(e.time_s);
        }
        epochs.push(e);
    }
    let (epochs, stats) = ctx.finish(epochs, "trajectory row after the header")?;
    Ok((Trajectory { crs: grid.map(|g| g.name()), gps_week: None, height_datum, epochs }, stats))
}

/// One row; for geographic input `easting_m`/`northing_m` hold lat/lon degrees until projected.
fn parse_row(
    line: &[u8],
    delim: u8,
    cols: &[Option<Col>],
    geographic: bool,
) -> std::result::Result<TrajectoryEpoch, Bad> {
    let nan = f64::NAN;
    let mut e = TrajectoryEpoch {
        time_s: nan,
        easting_m: nan,
        northing_m: nan,
        height_m: nan,
        heading_rad: nan,
        speed_mps: nan,
        sigma_e_m: nan,
        sigma_n_m: nan,
        source: TrajectorySource::External,
    };
    let mut n = 0;
    for field in line.split(|b| *b == delim) {
        if n >= cols.len() {
            n += 1;
            continue;
        }
        let col = cols[n];
        n += 1;
        let Some(col) = col else { continue };
        let f = trim(field);
        if col == Col::Source {
            if !f.is_empty() {
                let name = std::str::from_utf8(f).unwrap_or("");
                e.source = TrajectorySource::parse(name).ok_or_else(|| {
                    Bad::new("source dr, gnss, fused, reference, simulated or external", Some(f))
                })?;
            }
            continue;
        }
        let required = matches!(col, Col::Time | Col::X | Col::Y | Col::Lat | Col::Lon);
        if f.is_empty() {
            if required {
                return Err(Bad::new(COL_WHAT[col as usize], Some(f)));
            }
            continue;
        }
        let v = crate::text::f64_field(f, COL_WHAT[col as usize])?;
        match col {
            Col::Time => e.time_s = crate::text::gps_time_field(f, COL_WHAT[col as usize])?,
            Col::X if !geographic => e.easting_m = v,
            Col::Y if !geographic => e.northing_m = v,
            Col::Lat if geographic => {
                if v.abs() > 90.0 {
                    return Err(Bad::new("latitude within ±90°", Some(f)));
                }
                e.easting_m = v;
            }
            Col::Lon if geographic => {
                if v.abs() > 180.0 {
                    return Err(Bad::new("longitude within ±180°", Some(f)));
                }
                e.northing_m = v;
            }
            Col::Z => e.height_m = v,
            Col::HeadingDeg => e.heading_rad = v.to_radians(),
            Col::Speed => e.speed_mps = v,
            Col::SigmaE => e.sigma_e_m = v,
            Col::SigmaN => e.sigma_n_m = v,
            _ => {}
        }
    }
    if n != cols.len() {
        return Err(Bad {
            expected: format!("{} columns like the header", cols.len()).into(),
            found: Some(n.to_string()),
        });
    }
    Ok(e)
}

const COL_WHAT: [&str; 11] = [
    "time in seconds",
    "x/easting in metres",
    "y/northing in metres",
    "z/height in metres",
    "latitude in degrees",
    "longitude in degrees",
    "heading in degrees",
    "speed in m/s",
    "σ easting in metres",
    "σ northing in metres",
    "source",
];

fn trim(mut s: &[u8]) -> &[u8] {
    while let [b' ' | b'\t' | b'"', rest @ ..] = s {
        s = rest;
    }
    while let [rest @ .., b' ' | b'\t' | b'"'] = s {
        s = rest;
    }
    s
}

/// The trajectory CSV importer (a local frame: the CRS is set with `--crs` elsewhere).
pub struct TrajectoryCsvImporter;

impl Importer for TrajectoryCsvImporter {
    fn name(&self) -> &'static str {
        "traj-csv"
    }
    fn description(&self) -> &'static str {
        "trajectory CSV with a header: time, x/easting/e, y/northing/n, z/alt/height, or lat/lon (degrees)"
    }
    fn matches(&self, file_name: &str) -> bool {
        crate::discover::suffix_matches(file_name, ".csv")
    }
    fn import(&self, path: &Path, options: &ImportOptions) -> Result<(Imported, ImportReport)> {
        let data = read_file(path)?;
        let (t, stats) = parse_trajectory_csv(&data, path, None, options)?;
        Ok((Imported::Trajectory(t), stats.to_report()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str, crs: Option<&str>) -> Result<Trajectory> {
        Ok(parse_trajectory_csv(text.as_bytes(), Path::new("t.csv"), crs, &Default::default())?.0)
    }

    #[test]
    fn grid_columns_any_order_and_optional_ones() {
        let t = parse(
            "# trasse\nNorthing, Easting ,time,z\r\n5400000.5,500000.25,1.0,\n5400001.5,500001.25,2.0,301\n",
            None,
        )
        .unwrap();
        assert_eq!(t.crs, None);
        assert_eq!(t.epochs.len(), 2);
        assert_eq!(
            (t.epochs[0].easting_m, t.epochs[0].northing_m, t.epochs[0].time_s),
            (500000.25, 5400000.5, 1.0)
        );
        assert!(t.epochs[0].height_m.is_nan() && t.epochs[1].height_m == 301.0);
        assert_eq!(t.epochs[0].source, TrajectorySource::External);
    }

    #[test]
    fn trasse_own_csv_reads_back() {
        let traj = Trajectory {
            crs: Some("EPSG:25832".into()),
            gps_week: None,
            height_datum: trasse_core::HeightDatum::Orthometric,
            epochs: vec![TrajectoryEpoch {
                time_s: 1.0,
                easting_m: 500000.125,
                northing_m: 5400000.0,
                height_m: f64::NAN,
                heading_rad: std::f64::consts::FRAC_PI_2,
                speed_mps: 10.0,
                sigma_e_m: 0.5,
                sigma_n_m: f64::NAN,
                source: TrajectorySource::Fused,
            }],
        };
        let back = parse(&traj.to_csv(), Some("EPSG:25832")).unwrap();
        let e = back.epochs[0];
        assert_eq!(back.crs.as_deref(), Some("EPSG:25832"));
        assert_eq!(back.height_datum, trasse_core::HeightDatum::Orthometric, "the header names the datum");
        assert_eq!(parse("x,y,height\n1,2,3\n", None).unwrap().height_datum, HeightDatum::Unknown);
        assert_eq!(
            (e.easting_m, e.speed_mps, e.sigma_e_m, e.source),
            (500000.125, 10.0, 0.5, TrajectorySource::Fused)
        );
        assert!((e.heading_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-9 && e.sigma_n_m.is_nan());
    }

    #[test]
    fn lat_lon_are_projected_to_utm_by_default() {
        let t = parse("lat;lon\n48.78;9.18\n", None).unwrap();
        assert_eq!(t.crs.as_deref(), Some("EPSG:32632"));
        let t = parse("lat,lon\n48.78,9.18\n", Some("EPSG:25832")).unwrap();
        let e = t.epochs[0];
        assert!((e.easting_m - 513_223.539).abs() < 1e-3 && (e.northing_m - 5_403_015.518).abs() < 1e-3);
    }

    #[test]
    fn bad_rows_name_line_and_column() {
        let e = parse("x,y\n1,2\n3\n", None).unwrap_err().to_string();
        assert_eq!(e, "t.csv:3 (byte 8): expected 2 columns like the header, found 1");
        let e = parse("x,y\n1,nan\n", None).unwrap_err().to_string();
        assert!(e.contains("y/northing in metres, found nan"), "{e}");
        assert!(parse("a,b\n1,2\n", None).unwrap_err().to_string().contains("lat and lon"));
        assert!(parse("time,x,y\n2,0,0\n1,0,0\n", None).unwrap_err().to_string().contains("backward"));
        assert!(parse("x,e,y\n1,2,3\n", None).unwrap_err().to_string().contains("repeats"));
        assert!(parse("x,y\n", None).unwrap_err().to_string().contains("at least one"));
        assert!(parse("", None).is_err());
        assert!(parse("lat,lon\n95,9\n", None).unwrap_err().to_string().contains("±90"));
    }
}
