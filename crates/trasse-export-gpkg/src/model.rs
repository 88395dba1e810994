//! Format-neutral tables: what the GeoPackage writer (rusqlite) and the OGR writer
//! (feature `gdal`) both write, so the two back ends cannot drift apart.

use std::sync::Arc;

/// SQL/OGR type of an attribute column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    /// 64-bit integer.
    Integer,
    /// Double.
    Real,
    /// UTF-8 text.
    Text,
}

impl ColumnType {
    /// The GeoPackage column type.
    pub fn sql(self) -> &'static str {
        match self {
            ColumnType::Integer => "INTEGER",
            ColumnType::Real => "REAL",
            ColumnType::Text => "TEXT",
        }
    }
}

/// An attribute column, with what `gpkg_data_columns` says of it (QGIS shows the
/// title as the field's alias).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// Column name.
    pub name: &'static str,
    /// Column type.
    pub ty: ColumnType,
    /// Short human title with the unit, e.g. `radius, m`.
    pub title: &'static str,
    /// One sentence: what the value is, its unit and convention.
    pub description: &'static str,
}

/// `(name, type, title with unit, description)` of a column, as [`Table::new`] takes them.
pub type ColumnSpec = (&'static str, ColumnType, &'static str, &'static str);

/// The documentation of the `drive_id` column every table starts with.
pub const DRIVE_ID_COLUMN: Column = Column {
    name: "drive_id",
    ty: ColumnType::Text,
    title: "drive",
    description: "Identifier of the drive the row was recovered from (an upsert replaces a drive's rows)",
};

/// The documentation of the geometry column of a layer.
pub const GEOMETRY_TITLE: &str = "geometry";

/// Geometry type of a layer (2D, or points with heights: see [`Table::z`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeometryType {
    /// Points.
    Point,
    /// Line strings.
    LineString,
}

impl GeometryType {
    /// The GeoPackage / OGC geometry type name.
    pub fn name(self) -> &'static str {
        match self {
            GeometryType::Point => "POINT",
            GeometryType::LineString => "LINESTRING",
        }
    }
}

/// A geometry in the layer's CRS (easting, northing; longitude, latitude in WGS84).
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// One point.
    Point(f64, f64),
    /// One point with its height, m.
    PointZ(f64, f64, f64),
    /// A polyline of at least two points.
    LineString(Vec<(f64, f64)>),
}

impl Geometry {
    /// `(min_x, min_y, max_x, max_y)`.
    pub fn envelope(&self) -> (f64, f64, f64, f64) {
        match self {
            Geometry::Point(x, y) | Geometry::PointZ(x, y, _) => (*x, *y, *x, *y),
            Geometry::LineString(pts) => pts.iter().fold(
                (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
                |(a, b, c, d), &(x, y)| (a.min(x), b.min(y), c.max(x), d.max(y)),
            ),
        }
    }
}

/// An attribute value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Unknown or not applicable.
    Null,
    /// Integer.
    Integer(i64),
    /// Finite real.
    Real(f64),
    /// Text, shared: a 60-minute drive repeats its drive id (and the trajectory source)
    /// in 70 000 rows, which then cost one string, not 70 000.
    Text(Arc<str>),
}

impl Value {
    /// A real, `Null` when not finite (SQLite and most OGR formats cannot hold NaN/inf).
    pub fn real(x: f64) -> Self {
        if x.is_finite() {
            Value::Real(x)
        } else {
            Value::Null
        }
    }
    /// An optional real.
    pub fn opt_real(x: Option<f64>) -> Self {
        x.map_or(Value::Null, Value::real)
    }
    /// Text.
    pub fn text(s: impl AsRef<str>) -> Self {
        Value::Text(Arc::from(s.as_ref()))
    }
    /// Optional text.
    pub fn opt_text(s: Option<impl AsRef<str>>) -> Self {
        s.map_or(Value::Null, Value::text)
    }
}

/// One row: its geometry (for feature tables) and the values in column order.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Geometry, for tables with a geometry column.
    pub geometry: Option<Geometry>,
    /// Values, one per column.
    pub values: Vec<Value>,
}

/// A layer (with geometry) or an attribute table (without).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Table name.
    pub name: &'static str,
    /// One sentence for `gpkg_contents.description`.
    pub description: &'static str,
    /// Geometry type, `None` for an attribute table.
    pub geometry: Option<GeometryType>,
    /// The attribute columns; the first is always `drive_id`.
    pub columns: Vec<Column>,
    /// The rows of this drive.
    pub rows: Vec<Row>,
    /// `gpkg_geometry_columns.z`: 0 no heights, 1 every geometry has one, 2 some do.
    pub z: u8,
    /// Geometries in WGS84 longitude/latitude (EPSG:4326) rather than the drive's CRS.
    pub wgs84: bool,
    /// The drive id of the last row pushed, shared by the next rows of the same drive.
    drive_id: Option<Arc<str>>,
}

impl Table {
    /// An empty table with `drive_id` as first column followed by `columns`.
    pub fn new(
        name: &'static str,
        description: &'static str,
        geometry: Option<GeometryType>,
        columns: &[ColumnSpec],
    ) -> Self {
        let mut cols = vec![DRIVE_ID_COLUMN];
        cols.extend(columns.iter().map(|&(name, ty, title, description)| Column {
            name,
            ty,
            title,
            description,
        }));
        Table {
            name,
            description,
            geometry,
            columns: cols,
            rows: Vec::new(),
            z: 0,
            wgs84: false,
            drive_id: None,
        }
    }

    /// The `srs_id` of this table's geometries when the drive's layers are in `drive_srs_id`.
    pub fn srs_id(&self, drive_srs_id: i32) -> i32 {
        if self.wgs84 {
            4326
        } else {
            drive_srs_id
        }
    }

    /// Appends a row; `values` excludes the leading `drive_id`.
    pub fn push(&mut self, drive_id: &str, geometry: Option<Geometry>, values: Vec<Value>) {
        debug_assert_eq!(values.len() + 1, self.columns.len(), "table {}", self.name);
        let mut v = Vec::with_capacity(values.len() + 1);
        let id = match &self.drive_id {
            Some(id) if **id == *drive_id => id.clone(),
            _ => self.drive_id.insert(Arc::from(drive_id)).clone(),
        };
        v.push(Value::Text(id));
        v.extend(values);
        self.rows.push(Row { geometry, values: v });
    }
}
