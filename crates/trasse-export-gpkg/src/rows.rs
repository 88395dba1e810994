//! One drive's rows of one table into the open GeoPackage transaction: many rows per
//! `INSERT`, the R-tree bulk-loaded for a new layer, rebuilt or updated in place for an
//! existing one, and the layer's extent in `gpkg_contents`.

use crate::blob;
use crate::model::{Table, Value};
use crate::rtree;
use crate::sqlite::{in_chunks, q, rtree_table_sql, rtree_triggers_sql, sql_err, Srs, GEOMETRY_COLUMN};
use rusqlite::{params, Connection, OptionalExtension};
use std::path::Path;
use trasse_core::Result;

/// Rows per `INSERT … VALUES (…), (…), …` statement: one statement per row would pay
/// SQLite's per-statement costs (statement journal, AUTOINCREMENT bookkeeping, VDBE
/// start-up) 70 000 times for a 60-minute drive; 64 rows × ≤ 17 columns stays far below
/// SQLite's limit of 32 766 bound parameters.
const ROWS_PER_INSERT: usize = 64;

/// `INSERT INTO t (names) VALUES (?, …), …` for `rows` rows of `width` values.
fn insert_sql(table: &str, names: &[String], rows: usize) -> String {
    let width = names.len();
    let one = format!("({})", vec!["?"; width].join(", "));
    let values = vec![one; rows].join(", ");
    format!("INSERT INTO {} ({}) VALUES {values}", q(table), names.join(", "))
}

/// Binds one row's geometry (when the table has a geometry column) and values from
/// parameter `first` on, without copying them (SQLite copies what it keeps).
fn bind_row(
    st: &mut rusqlite::Statement<'_>,
    first: usize,
    row: &crate::model::Row,
    geometry_column: bool,
    srs_id: i32,
    blob: &mut Vec<u8>,
) -> rusqlite::Result<usize> {
    let mut i = first;
    if geometry_column {
        match &row.geometry {
            Some(g) => {
                blob.clear();
                blob::encode_into(g, srs_id, blob);
                st.raw_bind_parameter(i, blob.as_slice())?;
            }
            None => st.raw_bind_parameter(i, rusqlite::types::Null)?,
        }
        i += 1;
    }
    for v in &row.values {
        match v {
            Value::Null => st.raw_bind_parameter(i, rusqlite::types::Null)?,
            Value::Integer(x) => st.raw_bind_parameter(i, x)?,
            Value::Real(x) => st.raw_bind_parameter(i, x)?,
            Value::Text(s) => st.raw_bind_parameter(i, &**s)?,
        }
        i += 1;
    }
    Ok(i)
}

/// An existing layer's R-tree is rebuilt (packed anew from every row) instead of updated
/// entry by entry when the other drives' rows are at most this many times the entries
/// the upsert changes (the drive's old rows out, its new rows in). Measured (perf, the
/// 60-minute drive's 25 000 trajectory points): SQLite deletes an entry through the
/// trigger in ~8 µs and inserts one in ~5 µs (a tree descent, node blobs rewritten, the
/// delete's condense step); reading a row's blob and packing costs < 1 µs per entry.
/// Re-running a drive into its own GeoPackage (`trasse convert` into the same
/// directory) replaces every entry: updated in place, that export took 0.3 s more than
/// a fresh one.
const REBUILD_FACTOR: i64 = 4;

/// How the R-tree of a layer takes the drive's new rows.
enum Index {
    /// No geometry, or no R-tree maintained by triggers: rows only.
    None,
    /// A layer `ensure_table` has just created: packed, triggers created afterwards.
    New,
    /// An existing layer, rebuilt: its insert and delete triggers (their own SQL) set
    /// aside, the R-tree dropped and re-created from its own SQL, packed from the other
    /// drives' rows and the new ones.
    Rebuild { insert: String, delete: Option<String>, create: String },
    /// An existing layer updated in place: the old rows' entries leave through the
    /// delete trigger, the new ones go in directly while the insert trigger is set aside.
    Update { insert: String },
}

/// `sql` without whitespace, quotes or case, to recognise the standard R-tree definition.
fn normalized(sql: &str) -> String {
    sql.chars().filter(|c| !c.is_whitespace() && *c != '"').flat_map(char::to_lowercase).collect()
}

/// Most rows of other drives with which an existing layer's R-tree is still rebuilt
/// when the upsert removes `old` rows and writes `new`.
fn rebuild_limit(old: i64, new: usize) -> i64 {
    REBUILD_FACTOR * (old + new as i64)
}

/// Chooses the [`Index`] mode of `t` (R-tree `r`) for the upsert of its rows;
/// `many_others`: the other drives' rows exceed [`rebuild_limit`].
fn index_mode(
    tx: &Connection,
    t: &Table,
    r: &str,
    many_others: bool,
    created: bool,
) -> rusqlite::Result<Index> {
    if t.geometry.is_none() {
        return Ok(Index::None);
    }
    if created {
        return Ok(Index::New);
    }
    let sql_of = |kind: &str, name: &str| -> rusqlite::Result<Option<String>> {
        tx.query_row(
            "SELECT sql FROM sqlite_master WHERE type = ?1 AND name = ?2",
            params![kind, name],
            |row| row.get(0),
        )
        .optional()
    };
    let trigger = |suffix: &str| -> rusqlite::Result<Option<String>> {
        let name = format!("{r}_{suffix}");
        tx.query_row(
            "SELECT sql FROM sqlite_master WHERE type = 'trigger' AND name = ?1 AND tbl_name = ?2",
            params![name, t.name],
            |row| row.get(0),
        )
        .optional()
    };
    let Some(insert) = trigger("insert")? else { return Ok(Index::None) };
    // Only the 2-D float R-tree of the standard is packed by `rtree::bulk_load`.
    let create = sql_of("table", r)?.filter(|c| normalized(c) == normalized(&rtree_table_sql(t.name)));
    let Some(create) = create else { return Ok(Index::Update { insert }) };
    if many_others {
        return Ok(Index::Update { insert });
    }
    Ok(Index::Rebuild { insert, delete: trigger("delete")?, create })
}

/// The R-tree entries of the rows of `t` now in the table (what its insert trigger
/// indexed: the non-empty geometries).
fn entries_in_table(tx: &Connection, t: &str) -> rusqlite::Result<Vec<rtree::Entry>> {
    let mut st =
        tx.prepare(&format!("SELECT fid, {GEOMETRY_COLUMN} FROM {} WHERE {GEOMETRY_COLUMN} NOT NULL", q(t)))?;
    let mut rows = st.raw_query();
    let mut out = Vec::new();
    while let Some(row) = rows.next()? {
        if let rusqlite::types::ValueRef::Blob(b) = row.get_ref(1)? {
            if let Some(e) = blob::envelope(b) {
                out.push((row.get(0)?, e));
            }
        }
    }
    Ok(out)
}

/// Replaces the drive's rows of `t` and refreshes its `gpkg_contents` entry, keeping the
/// layer's R-tree in step by the cheapest of the ways of [`Index`].
pub(crate) fn replace_rows(
    tx: &Connection,
    t: &Table,
    srs: &Srs,
    drive_id: &str,
    path: &Path,
    created: bool,
) -> Result<()> {
    let err = sql_err(path);
    let r = format!("rtree_{}_{}", t.name, GEOMETRY_COLUMN);
    let old: i64 = tx
        .query_row(&format!("SELECT count(*) FROM {} WHERE drive_id = ?1", q(t.name)), [drive_id], |row| {
            row.get(0)
        })
        .map_err(&err)?;
    // The other drives' rows, counted only as far as the choices below need: whether
    // there are any, and (for an existing layer) whether more than a rebuild is worth.
    let cap = if t.geometry.is_some() && !created { rebuild_limit(old, t.rows.len()) } else { 0 };
    let others: i64 = tx
        .query_row(
            &format!("SELECT count(*) FROM (SELECT 1 FROM {} WHERE drive_id IS NOT ?1 LIMIT ?2)", q(t.name)),
            params![drive_id, cap + 1],
            |row| row.get(0),
        )
        .map_err(&err)?;
    let mode = index_mode(tx, t, &r, others > cap, created).map_err(&err)?;
    let drop_trigger =
        |suffix: &str| tx.execute(&format!("DROP TRIGGER {}", q(&format!("{r}_{suffix}"))), []);
    // The triggers are set aside and re-created from their own SQL inside the
    // transaction, so no reader ever sees the table without them. An insert trigger ran a
    // statement and five SQL functions per row.
    if let Index::Rebuild { .. } | Index::Update { .. } = &mode {
        drop_trigger("insert").map_err(&err)?;
    }
    if let Index::Rebuild { delete: Some(_), .. } = &mode {
        drop_trigger("delete").map_err(&err)?;
    }
    let mut entries: Vec<rtree::Entry> = Vec::new();
    if others == 0 {
        // Without a WHERE clause (and without a delete trigger) SQLite empties the table
        // and its indexes page by page instead of deleting and rebalancing row by row.
        tx.execute(&format!("DELETE FROM {}", q(t.name)), []).map_err(&err)?;
    } else if old > 0 {
        tx.execute(&format!("DELETE FROM {} WHERE drive_id = ?1", q(t.name)), [drive_id]).map_err(&err)?;
    }
    if let Index::Rebuild { create, .. } = &mode {
        tx.execute(&format!("DROP TABLE {}", q(&r)), []).map_err(&err)?;
        tx.execute(create, []).map_err(&err)?;
        entries = entries_in_table(tx, t.name).map_err(&err)?;
    }
    let mut names: Vec<String> = t.columns.iter().map(|c| q(c.name)).collect();
    if t.geometry.is_some() {
        names.insert(0, GEOMETRY_COLUMN.to_string());
    }
    let mut blob = Vec::with_capacity(64);
    let collect = !matches!(mode, Index::None);
    entries.reserve(if collect { t.rows.len() } else { 0 });
    let sql = |rows: usize| insert_sql(t.name, &names, rows);
    in_chunks(tx, &t.rows, ROWS_PER_INSERT, sql, &err, |st, chunk| {
        let mut at = 1;
        // The rows of one statement get consecutive fids ending at the last inserted one.
        let mut envelopes = Vec::new();
        for row in chunk {
            at = bind_row(st, at, row, t.geometry.is_some(), t.srs_id(srs.id), &mut blob).map_err(&err)?;
            if collect {
                // What the insert trigger would index: non-empty geometries, by ST_MinX… of the blob.
                envelopes.push(row.geometry.as_ref().and_then(|_| blob::envelope(&blob)));
            }
        }
        st.raw_execute().map_err(&err)?;
        if collect {
            let last = tx.last_insert_rowid();
            let first = last - chunk.len() as i64 + 1;
            entries.extend(envelopes.into_iter().zip(first..).filter_map(|(e, fid)| Some((fid, e?))));
        }
        Ok(())
    })?;
    match &mode {
        Index::None => {}
        Index::New => {
            rtree::bulk_load(tx, &r, &entries).map_err(&err)?;
            tx.execute_batch(&rtree_triggers_sql(t.name)).map_err(&err)?;
        }
        Index::Rebuild { insert, delete, .. } => {
            rtree::bulk_load(tx, &r, &entries).map_err(&err)?;
            tx.execute_batch(insert).map_err(&err)?;
            if let Some(d) = delete {
                tx.execute_batch(d).map_err(&err)?;
            }
        }
        Index::Update { insert } => {
            rtree::insert(tx, &r, &entries).map_err(&err)?;
            tx.execute_batch(insert).map_err(&err)?;
        }
    }
    let now = "strftime('%Y-%m-%dT%H:%M:%fZ','now')";
    if t.geometry.is_some() {
        // The layer's extent is its R-tree's: the union of the root's cells (one row
        // read), not `min(minx) … FROM rtree` — four scans of every drive's entries,
        // which made each upsert into a network database slower than the last.
        let e = rtree::extent(tx, &r).map_err(&err)?;
        tx.execute(
            &format!(
                "UPDATE gpkg_contents SET last_change = {now}, min_x = ?2, max_x = ?3, min_y = ?4, max_y = ?5 \
                 WHERE table_name = ?1"
            ),
            params![t.name, e.map(|e| e[0]), e.map(|e| e[1]), e.map(|e| e[2]), e.map(|e| e[3])],
        )
        .map_err(&err)?;
    } else {
        tx.execute(&format!("UPDATE gpkg_contents SET last_change = {now} WHERE table_name = ?1"), [t.name])
            .map_err(&err)?;
    }
    Ok(())
}
