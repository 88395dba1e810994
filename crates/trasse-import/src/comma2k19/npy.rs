//! NumPy `.npy` arrays of float64 as the comma2k19 segments store them, read with the
//! `npyz` crate and returned row-major whatever the file's order.

use std::path::Path;
use trasse_core::error::{Error, Location, Result};

/// A 1-D or 2-D float64 array in row-major (C) order.
#[derive(Debug, Clone, PartialEq)]
pub struct Array2 {
    /// Rows (the first dimension).
    pub rows: usize,
    /// Columns (1 for a 1-D array).
    pub cols: usize,
    /// `rows × cols` values, row after row.
    pub data: Vec<f64>,
}

impl Array2 {
    /// Row `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }
}

fn bad(path: &Path, expected: impl Into<String>, found: Option<String>) -> Error {
    Error::parse(Location::file(path), expected, found)
}

/// Reads a float64 `.npy` file.
pub fn read_f64(path: &Path) -> Result<Array2> {
    let bytes = trasse_core::input::read_input(path, trasse_core::input::InputKind::Log)?;
    parse_f64(&bytes, path)
}

/// Parses a float64 `.npy` array held in memory (`path` names it in errors).
pub fn parse_f64(bytes: &[u8], path: &Path) -> Result<Array2> {
    let (dict_start, header_end) = header_span(bytes)
        .ok_or_else(|| bad(path, "a NumPy .npy file (magic \\x93NUMPY, version 1–3, header length)", None))?;
    let header = &bytes[..header_end];
    // npyz parses the header dict with a backtracking grammar (py_literal/pest) that
    // takes exponential time on nested brackets or dicts with stray quotes (found by
    // fuzzing: ~300 bytes of `[[[…` ran for minutes, 761 bytes of `{'d}…` for 15 s).
    // A float64 array's header is one flat dict with one shape tuple, so anything
    // else is refused before npyz sees it.
    if !flat_header(&header[dict_start..]) {
        return Err(bad(path, "an .npy header dict {'descr': …, 'fortran_order': …, 'shape': (…)}", None));
    }
    // npyz multiplies the shape without overflow checks; refuse absurd shapes first.
    let data_len = bytes.len() - header_end;
    match shape_elements(header) {
        Some(n) if n.checked_mul(8).is_some_and(|b| b <= data_len as u64) => {}
        Some(n) => {
            return Err(bad(
                path,
                format!("{n} float64 values after the header"),
                Some(format!("{data_len} bytes")),
            ))
        }
        None => return Err(bad(path, "an .npy header with a shape tuple of at most 2 dimensions", None)),
    }
    let mut reader = bytes;
    let h = npyz::NpyHeader::from_reader(&mut reader)
        .map_err(|e| bad(path, "a readable .npy header", Some(e.to_string())))?;
    let descr = h.dtype().descr();
    if descr != "'<f8'" {
        return Err(bad(path, "float64 little-endian data (dtype '<f8')", Some(descr)));
    }
    let shape: Vec<usize> = h.shape().iter().map(|&d| d as usize).collect();
    let (rows, cols) = match shape.as_slice() {
        [n] => (*n, 1),
        [r, c] => (*r, *c),
        _ => return Err(bad(path, "a 1-D or 2-D array", Some(format!("shape {shape:?}")))),
    };
    let order = h.order();
    let flat: Vec<f64> = npyz::NpyFile::with_header(h, reader)
        .into_vec::<f64>()
        .map_err(|e| bad(path, format!("{} float64 values", rows * cols), Some(e.to_string())))?;
    let data = if order == npyz::Order::Fortran && cols > 1 {
        let mut out = vec![0.0; rows * cols];
        for c in 0..cols {
            for r in 0..rows {
                out[r * cols + c] = flat[c * rows + r];
            }
        }
        out
    } else {
        flat
    };
    Ok(Array2 { rows, cols, data })
}

/// Byte offsets where the header dict starts and where the data starts, from the
/// magic, version and header length.
fn header_span(b: &[u8]) -> Option<(usize, usize)> {
    if b.len() < 10 || &b[..6] != b"\x93NUMPY" {
        return None;
    }
    let (start, len): (usize, usize) = match b[6] {
        1 => (10, usize::from(u16::from_le_bytes([b[8], b[9]]))),
        2 | 3 if b.len() >= 12 => (12, u32::from_le_bytes([b[8], b[9], b[10], b[11]]) as usize),
        _ => return None,
    };
    let end = start.checked_add(len)?;
    (end <= b.len()).then_some((start, end))
}

/// Whether the header text has the shape of a plain array's header dict — printable
/// ASCII, one `{…}`, one `(…)`, no list, at most the 8 quotes of the three keys and the
/// dtype — so that npyz's grammar never meets the inputs it backtracks on.
fn flat_header(text: &[u8]) -> bool {
    let count = |c: u8| text.iter().filter(|b| **b == c).count();
    text.len() <= 4096
        && text.iter().all(|b| (0x20..0x7f).contains(b) || *b == b'\n')
        && count(b'{') == 1
        && count(b'}') == 1
        && count(b'(') == 1
        && count(b')') == 1
        && count(b'[') + count(b']') == 0
        && count(b'\'') + count(b'"') <= 8
}

/// The element count of the header's `'shape': (…)` tuple, with overflow checks.
fn shape_elements(header: &[u8]) -> Option<u64> {
    let at = memchr::memmem::find(header, b"'shape'")?;
    let rest = &header[at..];
    let open = memchr::memchr(b'(', rest)?;
    let close = open + memchr::memchr(b')', &rest[open..])?;
    let mut n: u64 = 1;
    let mut dims = 0;
    for part in rest[open + 1..close].split(|b| *b == b',') {
        let t: Vec<u8> = part.iter().copied().filter(|b| !b.is_ascii_whitespace()).collect();
        if t.is_empty() {
            continue;
        }
        if t.len() > 18 || !t.iter().all(u8::is_ascii_digit) {
            return None;
        }
        let d: u64 = std::str::from_utf8(&t).ok()?.parse().ok()?;
        n = n.checked_mul(d)?;
        dims += 1;
    }
    (dims <= 2).then_some(n)
}

/// Encodes a row-major float64 array as `.npy` version 1 (C order), for tests.
pub fn encode_f64(rows: usize, cols: Option<usize>, data: &[f64], fortran: bool) -> Vec<u8> {
    let shape = match cols {
        None => format!("({rows},)"),
        Some(c) => format!("({rows}, {c})"),
    };
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    let c = cols.unwrap_or(1);
    let order: Vec<f64> = if fortran {
        (0..c).flat_map(|j| (0..rows).map(move |i| data[i * c + j])).collect()
    } else {
        data.to_vec()
    };
    for v in order {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_and_fortran_order_give_the_same_rows() {
        let data = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        for fortran in [false, true] {
            let a = parse_f64(&encode_f64(3, Some(2), &data, fortran), Path::new("v")).unwrap();
            assert_eq!((a.rows, a.cols), (3, 2));
            assert_eq!(a.row(1), &[3.0, 4.0], "fortran {fortran}");
        }
        let a = parse_f64(&encode_f64(2, None, &[7.0, 8.0], false), Path::new("t")).unwrap();
        assert_eq!((a.rows, a.cols, a.data), (2, 1, vec![7.0, 8.0]));
    }

    #[test]
    fn truncated_and_absurd_arrays_are_errors() {
        let mut b = encode_f64(3, Some(2), &[0.0; 6], false);
        b.truncate(b.len() - 4);
        let e = parse_f64(&b, Path::new("value")).unwrap_err().to_string();
        assert!(e.contains("6 float64 values"), "{e}");
        let b = encode_f64(1, None, &[0.0], false);
        let s = String::from_utf8_lossy(&b).replace("(1,)", "(99999999999999999,)").into_bytes();
        assert!(parse_f64(&s, Path::new("v")).is_err());
        assert!(parse_f64(b"\x93NUMPY", Path::new("v")).is_err());
        // Nested brackets made npyz's header grammar backtrack for minutes (fuzzing).
        let mut nested = b"\x93NUMPY\x01\x00\x2c\x01{'descr': ".to_vec();
        nested.extend(std::iter::repeat_n(b'[', 280));
        nested.extend(std::iter::repeat_n(b' ', 300 - nested.len() + 10));
        let e = parse_f64(&nested, Path::new("v")).unwrap_err().to_string();
        assert!(e.contains("header dict"), "{e}");
        assert!(parse_f64(b"", Path::new("v")).is_err());
    }
}
