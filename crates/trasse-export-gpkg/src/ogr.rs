//! The OGR back end (feature `gdal`, system libgdal): the same tables as the GeoPackage
//! back end, written through any OGR vector driver.
//!
//! File targets are written under a temporary sibling name and renamed into place, so a
//! failed export leaves nothing behind; the target is replaced as a whole (no upsert, no
//! QGIS styles — those are features of the rusqlite GeoPackage writer). Connection
//! strings (`PG:…`, `MySQL:…`) are opened in update mode and written in one dataset
//! transaction, replacing the layers (`OVERWRITE=YES`).

use crate::blob;
use crate::layers::build_tables;
use crate::model::{ColumnType, GeometryType, Table, Value};
use crate::sqlite::Srs;
use gdal::spatial_ref::{AxisMappingStrategy, SpatialRef};
use gdal::vector::{Defn, Feature, FieldDefn, LayerOptions, OGRFieldType, OGRwkbGeometryType};
use gdal::{Dataset, DatasetOptions, DriverManager, GdalOpenFlags};
use std::path::{Path, PathBuf};
use trasse_core::registry::ExportInput;
use trasse_core::{Error, Result};

fn ogr_err<'a>(target: &'a str, driver: &str) -> impl Fn(gdal::errors::GdalError) -> Error + 'a {
    let driver = driver.to_string();
    move |e| Error::io(target, std::io::Error::other(format!("OGR driver {driver}: {e}")))
}

/// A data source name that is not a file path (`PG:dbname=…`, `MySQL:…`).
fn is_connection_string(target: &str) -> bool {
    target
        .split_once(':')
        .is_some_and(|(scheme, _)| scheme.len() > 1 && scheme.chars().all(|c| c.is_ascii_alphabetic()))
}

/// Temporary sibling of `path` that keeps its extension (drivers check it: GPKG warns on
/// another extension, Shapefile and FlatGeobuf treat a name without one as a directory).
fn temp_sibling(path: &Path) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let name = match path.extension() {
        Some(ext) => format!(".{stem}.tmp{}.{}", std::process::id(), ext.to_string_lossy()),
        None => format!(".{stem}.tmp{}", std::process::id()),
    };
    path.with_file_name(name)
}

fn remove_any(path: &Path) {
    if path.is_dir() {
        let _ = std::fs::remove_dir_all(path);
    } else {
        let _ = std::fs::remove_file(path);
    }
}

fn write_table(
    ds: &mut Dataset,
    t: &Table,
    srs: Option<&SpatialRef>,
    overwrite: bool,
) -> gdal::errors::Result<()> {
    let ty = match t.geometry {
        Some(GeometryType::Point) if t.z > 0 => OGRwkbGeometryType::wkbPoint25D,
        Some(GeometryType::Point) => OGRwkbGeometryType::wkbPoint,
        Some(GeometryType::LineString) => OGRwkbGeometryType::wkbLineString,
        None => OGRwkbGeometryType::wkbNone,
    };
    let options: &[&str] = if overwrite { &["OVERWRITE=YES"] } else { &[] };
    let layer = ds.create_layer(LayerOptions {
        name: t.name,
        srs: if t.geometry.is_some() { srs } else { None },
        ty,
        options: Some(options),
    })?;
    for c in &t.columns {
        let ty = match c.ty {
            ColumnType::Integer => OGRFieldType::OFTInteger64,
            ColumnType::Real => OGRFieldType::OFTReal,
            ColumnType::Text => OGRFieldType::OFTString,
        };
        FieldDefn::new(c.name, ty)?.add_to_layer(&layer)?;
    }
    let defn = Defn::from_layer(&layer);
    for row in &t.rows {
        let mut f = Feature::new(&defn)?;
        if let Some(g) = &row.geometry {
            f.set_geometry(gdal::vector::Geometry::from_wkb(&blob::wkb(g))?)?;
        }
        // By index: drivers may launder names (Shapefile cuts them to 10 characters).
        for (i, v) in row.values.iter().enumerate() {
            match v {
                Value::Null => f.set_field_null(i)?,
                Value::Integer(x) => f.set_field_integer64(i, *x)?,
                Value::Real(x) => f.set_field_double(i, *x)?,
                Value::Text(s) => f.set_field_string(i, s)?,
            }
        }
        f.create(&layer)?;
    }
    Ok(())
}

/// Writes every table in one transaction where the driver has them (GPKG, SQLite, PG),
/// else feature by feature.
fn write_all(ds: &mut Dataset, tables: &[Table], srs: &Srs, overwrite: bool) -> gdal::errors::Result<()> {
    let epsg = |id: i32| -> gdal::errors::Result<Option<SpatialRef>> {
        if id <= 0 {
            return Ok(None);
        }
        let mut s = SpatialRef::from_epsg(id as u32)?;
        s.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
        Ok(Some(s))
    };
    // The drive's CRS, and WGS84 longitude/latitude for the ADAS points.
    let (sref, wgs84) = (epsg(srs.id)?, epsg(4326)?);
    let of = |t: &Table| if t.wgs84 { wgs84.as_ref() } else { sref.as_ref() };
    if let Ok(mut tx) = ds.start_transaction() {
        for t in tables {
            write_table(&mut tx, t, of(t), overwrite)?;
        }
        return tx.commit();
    }
    tables.iter().try_for_each(|t| write_table(ds, t, of(t), overwrite))
}

/// Writes the drive's tables (see the crate docs) to `path` with the OGR driver
/// `driver_name` (`GPKG`, `ESRI Shapefile`, `FlatGeobuf`, `PostgreSQL`, … as `ogrinfo
/// --formats` names them). Formats that hold one layer per file (Shapefile, FlatGeobuf)
/// need a directory path; single-layer formats such as GeoJSON fail with the driver's
/// message (use the `geojson` exporter for web maps).
pub fn export_ogr(input: &ExportInput<'_>, path: &Path, driver_name: &str) -> Result<()> {
    let tables = build_tables(input)?;
    let srs = Srs::of(input)?;
    let target = path.to_string_lossy().into_owned();
    let err = ogr_err(&target, driver_name);
    if is_connection_string(&target) {
        let mut ds = Dataset::open_ex(
            path,
            DatasetOptions {
                open_flags: GdalOpenFlags::GDAL_OF_UPDATE | GdalOpenFlags::GDAL_OF_VECTOR,
                allowed_drivers: Some(&[driver_name]),
                ..Default::default()
            },
        )
        .map_err(&err)?;
        write_all(&mut ds, &tables, &srs, true).map_err(&err)?;
        return ds.close().map_err(&err);
    }
    let driver = DriverManager::get_driver_by_name(driver_name).map_err(&err)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let tmp = temp_sibling(path);
    let written = (|| {
        let mut ds = driver.create_vector_only(&tmp)?;
        write_all(&mut ds, &tables, &srs, false)?;
        ds.close()
    })();
    if let Err(e) = written {
        remove_any(&tmp);
        return Err(err(e));
    }
    // A directory target cannot be renamed over; replace it (the new one is complete).
    if path.is_dir() {
        std::fs::remove_dir_all(path).map_err(|e| Error::io(path, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        remove_any(&tmp);
        Error::io(path, e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert!(is_connection_string("PG:dbname=roads"));
        assert!(!is_connection_string("/tmp/a:b.gpkg") && !is_connection_string("C:/x.gpkg"));
        assert_eq!(
            temp_sibling(Path::new("/o/d1.gpkg")),
            PathBuf::from(format!("/o/.d1.tmp{}.gpkg", std::process::id()))
        );
        assert_eq!(
            temp_sibling(Path::new("/o/shp")),
            PathBuf::from(format!("/o/.shp.tmp{}", std::process::id()))
        );
    }
}
