//! The R-tree of an existing layer after upserts, whether rebuilt or updated in place
//! (`rows::Index`): always what SQLite's own triggers would have made of the rows.

use super::*;

type Stored = Vec<(i64, f64, f64, f64, f64)>;

fn entries(c: &Connection, sql: &str) -> Stored {
    let mut st = c.prepare(sql).unwrap();
    st.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?)))
        .unwrap()
        .map(Result::unwrap)
        .collect()
}

/// The entries of `rtree_<t>_geom` and those the standard insert trigger makes of the
/// rows of `t` now in the file (through a scratch R-tree, so with SQLite's f32 rounding).
fn stored_and_expected(c: &Connection, t: &str) -> (Stored, Stored) {
    c.execute_batch(&format!(
        "CREATE VIRTUAL TABLE temp.expect USING rtree(id, minx, maxx, miny, maxy);
         INSERT INTO temp.expect SELECT fid, ST_MinX(geom), ST_MaxX(geom), ST_MinY(geom), ST_MaxY(geom)
           FROM \"{t}\" WHERE geom NOT NULL AND NOT ST_IsEmpty(geom);"
    ))
    .unwrap();
    let expected = entries(c, "SELECT * FROM temp.expect ORDER BY id");
    c.execute_batch("DROP TABLE temp.expect").unwrap();
    (entries(c, &format!("SELECT * FROM rtree_{t}_geom ORDER BY id")), expected)
}

fn check_indexes(path: &std::path::Path, step: &str) {
    let c = Connection::open(path).unwrap();
    blob::register_functions(&c).unwrap();
    for t in super::LAYERS {
        let (stored, expected) = stored_and_expected(&c, t);
        assert!(
            stored == expected,
            "{step}: rtree of {t}: {} entries, {} expected",
            stored.len(),
            expected.len()
        );
        assert_rtree_sound(&c, t, &format!("{step}: "), true);
    }
}

#[test]
fn rebuilt_and_updated_indexes_hold_what_the_triggers_would() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("net.gpkg");
    const IDS: [&str; 6] = ["d0", "d1", "d2", "d3", "d4", "d5"];
    // d0 creates the layers (packed); d1–d4 find at most four times their rows from
    // other drives (the R-trees are rebuilt); d5 finds more (updated in place).
    for (i, id) in IDS.iter().enumerate() {
        write_gpkg(&Drive::new(id, 5_400_000.0 + 700.0 * i as f64).input(), &path).unwrap();
        check_indexes(&path, id);
    }
    // Re-running d2 and d5 shorter and without a trajectory: their old entries leave
    // through the delete trigger (trajectory: 501 rows out, 2 505 kept) or with a rebuild
    // (alignment elements: 5 out, 3 in, 25 kept).
    for (id, i) in [("d5", 5), ("d2", 2)] {
        let mut d = Drive::new(id, 5_400_000.0 + 700.0 * i as f64);
        d.alignments[0].elements.truncate(3);
        d.alignments[0].profile = None;
        write_gpkg(&ExportInput { trajectory: None, ..d.input() }, &path).unwrap();
        check_indexes(&path, &format!("{id} again"));
    }
    let c = Connection::open(&path).unwrap();
    assert_eq!(rows_of(&c, "trajectory", "d5"), 0);
    assert_eq!(rows_of(&c, "trajectory", "d4"), 501);
    assert_eq!(rows_of(&c, "alignment_elements", "d2"), 3);
    // Re-running the only drive of a file rebuilds everything from nothing but its rows.
    let single = dir.path().join("one.gpkg");
    let d = Drive::new("d0", 5_400_000.0);
    write_gpkg(&d.input(), &single).unwrap();
    let first = dump(&single);
    write_gpkg(&d.input(), &single).unwrap();
    check_indexes(&single, "re-run");
    // Same rows, new fids (AUTOINCREMENT never reuses them).
    let strip = |rows: Vec<String>| -> Vec<String> {
        rows.into_iter()
            .map(|r| {
                r.split_once('|').map(|(t, rest)| format!("{}{rest}", &t[..t.find(':').unwrap()])).unwrap()
            })
            .collect()
    };
    assert_eq!(strip(dump(&single)), strip(first));
}
