//! Bulk loading of a freshly created, empty SQLite R-tree (the GeoPackage spatial index,
//! GeoPackage 1.3 Annex F.3) by writing its shadow tables directly.
//!
//! Why: filled through the standard triggers, SQLite inserts one entry at a time
//! (Guttman's ChooseLeaf and node splits, every touched node blob rewritten per row);
//! for the 25 000 trajectory points of a 60-minute drive that was 40 % of the whole
//! GeoPackage export. A tree packed bottom-up with Sort-Tile-Recursive (Leutenegger,
//! Lopez & Edgington 1997, "STR: a simple and efficient algorithm for R-tree packing")
//! is built in one pass and is at least as good for queries.
//!
//! The layout written is the one of SQLite's `ext/rtree/rtree.c` (the format every
//! SQLite since 3.8 reads, checked by SQLite's own `rtreecheck()` in the tests):
//! - `<name>_node(nodeno INTEGER PRIMARY KEY, data BLOB)`: node 1 is the root; every
//!   blob has the node size the table was created with (`length(data)` of the empty
//!   root); bytes 0–1 of the root hold the tree depth (0: the root is a leaf), bytes
//!   2–3 of every node its cell count, then cells of an i64 id (child node or row id)
//!   and the box `minx, maxx, miny, maxy` as f32, all big-endian;
//! - `<name>_rowid(rowid INTEGER PRIMARY KEY, nodeno)`: the leaf holding each entry;
//! - `<name>_parent(nodeno INTEGER PRIMARY KEY, parentnode)`: every non-root node's parent.
//!
//! Coordinates are rounded outwards to f32 exactly as `rtreeValueDown`/`rtreeValueUp` do
//! when SQLite inserts an entry, so later trigger inserts and deletes see a tree SQLite
//! could have built itself.

use crate::sqlite::{in_chunks, q};
use rusqlite::{params, Connection};

/// Most cells SQLite puts in one node (`RTREE_MAXCELLS`).
const MAX_CELLS: usize = 51;
/// Bytes of a 2-D cell: i64 id and four f32.
const CELL_BYTES: usize = 8 + 4 * 4;

/// One entry of a 2-D R-tree: row id and `[minx, maxx, miny, maxy]`.
pub type Entry = (i64, [f64; 4]);

/// `d` as the largest f32 ≤ `d` (SQLite's `rtreeValueDown`).
fn round_down(d: f64) -> f32 {
    let f = d as f32;
    if f64::from(f) > d {
        let x = f.to_bits();
        f32::from_bits(if x & 0x8000_0000 != 0 { x.wrapping_add(1) } else { x.wrapping_sub(1) })
    } else {
        f
    }
}

/// `d` as the smallest f32 ≥ `d` (SQLite's `rtreeValueUp`).
fn round_up(d: f64) -> f32 {
    let f = d as f32;
    if f64::from(f) < d {
        let x = f.to_bits();
        f32::from_bits(if x & 0x8000_0000 != 0 { x.wrapping_sub(1) } else { x.wrapping_add(1) })
    } else {
        f
    }
}

/// A cell as stored: id and the f32 box.
#[derive(Clone, Copy)]
struct Cell {
    id: i64,
    bbox: [f32; 4],
}

impl Cell {
    fn center(&self, axis: usize) -> f32 {
        0.5 * (self.bbox[2 * axis] + self.bbox[2 * axis + 1])
    }
}

/// The box covering `cells` (f32 min/max, as SQLite's `cellUnion`).
fn union(cells: &[Cell]) -> [f32; 4] {
    cells.iter().fold([f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY], |b, c| {
        [b[0].min(c.bbox[0]), b[1].max(c.bbox[1]), b[2].min(c.bbox[2]), b[3].max(c.bbox[3])]
    })
}

/// Splits `n` items into `ceil(n / MAX_CELLS)` runs of nearly equal length (so no node
/// is left with a handful of cells), as `(start, end)` ranges.
fn runs(n: usize) -> impl Iterator<Item = (usize, usize)> {
    let k = n.div_ceil(MAX_CELLS).max(1);
    (0..k).map(move |i| (i * n / k, (i + 1) * n / k))
}

/// Orders `cells` for packing with STR: sorted by x centre into vertical slices of
/// whole nodes, each slice sorted by y centre.
fn str_order(cells: &mut [Cell]) {
    let nodes = cells.len().div_ceil(MAX_CELLS);
    let slices = (nodes as f64).sqrt().ceil().max(1.0) as usize;
    let per_slice = nodes.div_ceil(slices) * MAX_CELLS;
    cells.sort_by(|a, b| a.center(0).total_cmp(&b.center(0)));
    for s in cells.chunks_mut(per_slice.max(1)) {
        s.sort_by(|a, b| a.center(1).total_cmp(&b.center(1)));
    }
}

/// A packed node: its cells and, once numbered, its node number.
struct Node {
    cells: Vec<Cell>,
    nodeno: i64,
}

/// Writes `entries` into the empty R-tree `name` (created by `CREATE VIRTUAL TABLE …
/// USING rtree(id, minx, maxx, miny, maxy)` and not yet written to). Entries must have
/// distinct ids and `min ≤ max` on both axes.
pub fn bulk_load(conn: &Connection, name: &str, entries: &[Entry]) -> rusqlite::Result<()> {
    if entries.is_empty() {
        return Ok(());
    }
    let quoted = |suffix: &str| q(&format!("{name}_{suffix}"));
    let node_bytes: usize =
        conn.query_row(&format!("SELECT length(data) FROM {} WHERE nodeno = 1", quoted("node")), [], |r| {
            r.get::<_, i64>(0)
        })? as usize;
    let capacity = node_bytes.saturating_sub(4) / CELL_BYTES;
    if capacity < MAX_CELLS {
        return Err(rusqlite::Error::InvalidParameterName(format!(
            "R-tree {name}: nodes of {node_bytes} bytes hold fewer than {MAX_CELLS} cells"
        )));
    }
    let mut level: Vec<Cell> = entries
        .iter()
        .map(|&(id, b)| Cell {
            id,
            bbox: [round_down(b[0]), round_up(b[1]), round_down(b[2]), round_up(b[3])],
        })
        .collect();
    // Levels from the leaves up; the last holds the root alone.
    let mut levels: Vec<Vec<Node>> = Vec::new();
    loop {
        str_order(&mut level);
        let nodes: Vec<Node> =
            runs(level.len()).map(|(a, b)| Node { cells: level[a..b].to_vec(), nodeno: 0 }).collect();
        let root = nodes.len() == 1;
        levels.push(nodes);
        if root {
            break;
        }
        // Number this level's nodes now (the root is 1, the others from 2 on) so that
        // the parent cells can point at them.
        let first = 2 + levels[..levels.len() - 1].iter().map(Vec::len).sum::<usize>() as i64;
        let last = levels.len() - 1;
        for (i, n) in levels[last].iter_mut().enumerate() {
            n.nodeno = first + i as i64;
        }
        level = levels[last].iter().map(|n| Cell { id: n.nodeno, bbox: union(&n.cells) }).collect();
    }
    let depth = levels.len() - 1;
    levels[depth][0].nodeno = 1;

    let mut write_node =
        conn.prepare(&format!("INSERT OR REPLACE INTO {} (nodeno, data) VALUES (?1, ?2)", quoted("node")))?;
    let mut blob = vec![0u8; node_bytes];
    // (entry or child node, its node) for the `_rowid` and `_parent` tables.
    let (mut rowids, mut parents) = (Vec::with_capacity(entries.len()), Vec::new());
    for (height, nodes) in levels.iter().enumerate() {
        for node in nodes {
            blob.fill(0);
            if node.nodeno == 1 {
                blob[0..2].copy_from_slice(&(depth as u16).to_be_bytes());
            }
            blob[2..4].copy_from_slice(&(node.cells.len() as u16).to_be_bytes());
            for (i, c) in node.cells.iter().enumerate() {
                let at = 4 + i * CELL_BYTES;
                blob[at..at + 8].copy_from_slice(&c.id.to_be_bytes());
                for (k, v) in c.bbox.iter().enumerate() {
                    blob[at + 8 + 4 * k..at + 12 + 4 * k].copy_from_slice(&v.to_bits().to_be_bytes());
                }
                if height == 0 { &mut rowids } else { &mut parents }.push((c.id, node.nodeno));
            }
            write_node.execute(params![node.nodeno, blob])?;
        }
    }
    insert_pairs(conn, &quoted("rowid"), "rowid, nodeno", &rowids)?;
    insert_pairs(conn, &quoted("parent"), "nodeno, parentnode", &parents)
}

/// Entries per `INSERT OR REPLACE INTO rtree VALUES (…), …` statement.
const ENTRIES_PER_INSERT: usize = 100;

/// Inserts (or replaces) `entries` into the R-tree `name` through SQLite, as the
/// GeoPackage insert trigger does for one row, many per statement.
pub fn insert(conn: &Connection, name: &str, entries: &[Entry]) -> rusqlite::Result<()> {
    let table = q(name);
    let sql = |rows: usize| {
        format!("INSERT OR REPLACE INTO {table} VALUES {}", vec!["(?, ?, ?, ?, ?)"; rows].join(", "))
    };
    in_chunks(
        conn,
        entries,
        ENTRIES_PER_INSERT,
        sql,
        |e| e,
        |st, chunk| {
            for (i, (id, b)) in chunk.iter().enumerate() {
                st.raw_bind_parameter(5 * i + 1, id)?;
                for (k, v) in b.iter().enumerate() {
                    st.raw_bind_parameter(5 * i + 2 + k, v)?;
                }
            }
            st.raw_execute().map(|_| ())
        },
    )
}

/// The box `[minx, maxx, miny, maxy]` of every entry of the R-tree `name`, `None` when
/// it is empty: the union of the root node's cells. SQLite keeps every parent cell the
/// exact union of its children's (inserts enlarge them, deletes recompute them), so this
/// equals `min(minx)`, `max(maxx)`, … over all entries — read from one row instead of a
/// scan of the whole index.
pub fn extent(conn: &Connection, name: &str) -> rusqlite::Result<Option<[f64; 4]>> {
    let table = q(&format!("{name}_node"));
    let root: Vec<u8> =
        conn.query_row(&format!("SELECT data FROM {table} WHERE nodeno = 1"), [], |r| r.get(0))?;
    let cells = root.get(2..4).map_or(0, |b| usize::from(u16::from_be_bytes([b[0], b[1]])));
    let f = |at: usize| root.get(at..at + 4).map(|b| f64::from(f32::from_be_bytes([b[0], b[1], b[2], b[3]])));
    let mut e: Option<[f64; 4]> = None;
    for i in 0..cells {
        let at = 4 + i * CELL_BYTES + 8;
        let (Some(x0), Some(x1), Some(y0), Some(y1)) = (f(at), f(at + 4), f(at + 8), f(at + 12)) else {
            return Err(rusqlite::Error::InvalidColumnType(
                0,
                format!("{name} root node"),
                rusqlite::types::Type::Blob,
            ));
        };
        e = Some(match e {
            None => [x0, x1, y0, y1],
            Some(b) => [b[0].min(x0), b[1].max(x1), b[2].min(y0), b[3].max(y1)],
        });
    }
    Ok(e)
}

/// Pairs per `INSERT … VALUES (?, ?), …` statement (a statement per row costs more
/// than the row).
const PAIRS_PER_INSERT: usize = 200;

/// Inserts `pairs` into `table (columns)`, many rows per statement.
fn insert_pairs(conn: &Connection, table: &str, columns: &str, pairs: &[(i64, i64)]) -> rusqlite::Result<()> {
    let sql =
        |rows: usize| format!("INSERT INTO {table} ({columns}) VALUES {}", vec!["(?, ?)"; rows].join(", "));
    in_chunks(
        conn,
        pairs,
        PAIRS_PER_INSERT,
        sql,
        |e| e,
        |st, chunk| {
            for (i, (a, b)) in chunk.iter().enumerate() {
                st.raw_bind_parameter(2 * i + 1, a)?;
                st.raw_bind_parameter(2 * i + 2, b)?;
            }
            st.raw_execute().map(|_| ())
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rtree(conn: &Connection) {
        conn.execute_batch("CREATE VIRTUAL TABLE r USING rtree(id, minx, maxx, miny, maxy)").unwrap();
    }

    fn check(conn: &Connection) -> String {
        conn.query_row("SELECT rtreecheck('r')", [], |r| r.get(0)).unwrap()
    }

    /// The ids of the entries whose box meets `[x0, x1] × [y0, y1]`, sorted.
    fn query(conn: &Connection, q: [f64; 4]) -> Vec<i64> {
        let mut st = conn
            .prepare(
                "SELECT id FROM r WHERE maxx >= ?1 AND minx <= ?2 AND maxy >= ?3 AND miny <= ?4 ORDER BY id",
            )
            .unwrap();
        st.query_map(params![q[0], q[1], q[2], q[3]], |r| r.get(0)).unwrap().map(Result::unwrap).collect()
    }

    #[test]
    fn rounding_is_outwards_like_sqlite() {
        for d in [0.1, -0.1, 513_223.539, -5_403_015.518, 1e-50, -1e-50, 0.0, 3.0] {
            assert!(f64::from(round_down(d)) <= d && f64::from(round_up(d)) >= d, "{d}");
        }
        assert_eq!(round_down(3.0), 3.0);
        assert_eq!(round_up(3.0), 3.0);
    }

    #[test]
    fn packed_tree_passes_rtreecheck_and_answers_like_sqlite_built_one() {
        // Points along a winding road and some boxes; 3 levels (> 51² entries).
        let entries: Vec<Entry> = (0..3000)
            .map(|i| {
                let t = i as f64 * 0.01;
                let (x, y) = (513_000.0 + 800.0 * t.cos() + 3.0 * t, 5_403_000.0 + 600.0 * (1.7 * t).sin());
                let w = if i % 7 == 0 { 25.0 } else { 0.0 };
                (i as i64 + 1, [x, x + w, y, y + 0.5 * w])
            })
            .collect();
        let packed = Connection::open_in_memory().unwrap();
        rtree(&packed);
        bulk_load(&packed, "r", &entries).unwrap();
        assert_eq!(check(&packed), "ok");
        let depth: Vec<u8> =
            packed.query_row("SELECT data FROM r_node WHERE nodeno = 1", [], |r| r.get(0)).unwrap();
        assert_eq!(u16::from_be_bytes([depth[0], depth[1]]), 2);
        let one_by_one = Connection::open_in_memory().unwrap();
        rtree(&one_by_one);
        let mut ins = one_by_one.prepare("INSERT INTO r VALUES (?1, ?2, ?3, ?4, ?5)").unwrap();
        for (id, b) in &entries {
            ins.execute(params![id, b[0], b[1], b[2], b[3]]).unwrap();
        }
        let stored = |c: &Connection| -> Vec<(i64, f64, f64, f64, f64)> {
            let mut st = c.prepare("SELECT * FROM r ORDER BY id").unwrap();
            st.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?)))
                .unwrap()
                .map(Result::unwrap)
                .collect()
        };
        assert_eq!(stored(&packed), stored(&one_by_one), "same f32 boxes");
        for q in [
            [513_500.0, 513_700.0, 5_403_100.0, 5_403_400.0],
            [512_000.0, 515_000.0, 5_402_000.0, 5_404_000.0],
            [513_800.5, 513_801.0, 5_403_000.0, 5_403_001.0],
            [0.0, 1.0, 0.0, 1.0],
        ] {
            assert_eq!(query(&packed, q), query(&one_by_one, q), "{q:?}");
        }
        assert_eq!(extent(&packed, "r").unwrap(), Some(scanned_extent(&packed)));
        assert_eq!(extent(&one_by_one, "r").unwrap(), Some(scanned_extent(&one_by_one)));
        // SQLite keeps maintaining the packed tree: deletes and inserts stay consistent.
        packed.execute("DELETE FROM r WHERE id % 3 = 0", []).unwrap();
        packed.execute("INSERT INTO r VALUES (100000, 1.0, 2.0, 3.0, 4.0)", []).unwrap();
        assert_eq!(check(&packed), "ok");
        assert_eq!(extent(&packed, "r").unwrap(), Some(scanned_extent(&packed)));
        // Deleting the entries at the edges shrinks the extent to the rest, exactly.
        packed.execute("DELETE FROM r WHERE id = 100000 OR minx < 512500.0 OR maxy > 5403500.0", []).unwrap();
        assert_eq!(extent(&packed, "r").unwrap(), Some(scanned_extent(&packed)));
        packed.execute("DELETE FROM r", []).unwrap();
        assert_eq!(extent(&packed, "r").unwrap(), None);
        // An emptied tree takes new entries again.
        packed.execute("INSERT INTO r VALUES (1, 0.0, 1.0, 0.0, 1.0)", []).unwrap();
        assert_eq!(query(&packed, [0.0, 0.5, 0.0, 0.5]), [1]);
        assert_eq!(extent(&packed, "r").unwrap(), Some([0.0, 1.0, 0.0, 1.0]));
        assert_eq!(check(&packed), "ok");
    }

    /// `[min(minx), max(maxx), min(miny), max(maxy)]` by scanning every entry.
    fn scanned_extent(c: &Connection) -> [f64; 4] {
        c.query_row("SELECT min(minx), max(maxx), min(miny), max(maxy) FROM r", [], |r| {
            Ok([r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?])
        })
        .unwrap()
    }

    #[test]
    fn a_few_entries_make_a_leaf_root() {
        let c = Connection::open_in_memory().unwrap();
        rtree(&c);
        bulk_load(&c, "r", &[(7, [1.0, 2.0, 3.0, 4.0]), (9, [-1.0, -1.0, 0.5, 0.5])]).unwrap();
        bulk_load(&Connection::open_in_memory().unwrap(), "r", &[]).unwrap();
        assert_eq!(check(&c), "ok");
        assert_eq!(query(&c, [-2.0, 0.0, 0.0, 1.0]), [9]);
    }
}
