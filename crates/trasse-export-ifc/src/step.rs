//! A small ISO 10303-21 ("STEP physical file", `.ifc`) writer and reader: entity
//! instances `#id=TYPE(arg,…);` with the parameter kinds IFC uses (references, reals,
//! integers, strings, enumerations, `$`, `*`, lists and typed values such as
//! `IFCLENGTHMEASURE(0.)`). Only what IFC alignments need; complex (multi-type)
//! instances are refused with an error naming the line.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;
use trasse_core::error::{Error, Location, Result};

/// One parameter of an entity instance.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `$`: not given.
    Null,
    /// `*`: derived.
    Derived,
    /// `#id`.
    Ref(u64),
    /// A REAL, written with a decimal point.
    Real(f64),
    /// An INTEGER.
    Int(i64),
    /// A STRING (decoded).
    Str(String),
    /// An enumeration `.NAME.` (booleans are `.T.`/`.F.`).
    Enum(String),
    /// An aggregate `( … )`.
    List(Vec<Value>),
    /// A typed value `TYPE(value)`, e.g. `IFCLENGTHMEASURE(2.5)`.
    Typed(String, Box<Value>),
}

impl Value {
    /// A list of references.
    pub fn refs(ids: &[u64]) -> Value {
        Value::List(ids.iter().map(|&i| Value::Ref(i)).collect())
    }
    /// A list of reals.
    pub fn reals(values: &[f64]) -> Value {
        Value::List(values.iter().map(|&v| Value::Real(v)).collect())
    }
    /// A string parameter.
    pub fn str(s: &str) -> Value {
        Value::Str(s.to_owned())
    }
    /// An enumeration parameter.
    pub fn en(s: &str) -> Value {
        Value::Enum(s.to_owned())
    }
    /// `IFCLENGTHMEASURE(v)`.
    pub fn length(v: f64) -> Value {
        Value::Typed("IFCLENGTHMEASURE".into(), Box::new(Value::Real(v)))
    }
    /// The number of a REAL or INTEGER (also inside a typed value).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Real(v) => Some(*v),
            Value::Int(i) => Some(*i as f64),
            Value::Typed(_, inner) => inner.as_f64(),
            _ => None,
        }
    }
    /// The id of a reference.
    pub fn as_ref_id(&self) -> Option<u64> {
        match self {
            Value::Ref(i) => Some(*i),
            _ => None,
        }
    }
    /// The text of a string (also inside a typed value).
    pub fn as_str(&self) -> Option<&str> {
        match self {
            Value::Str(s) => Some(s),
            Value::Typed(_, inner) => inner.as_str(),
            _ => None,
        }
    }
    /// The name of an enumeration.
    pub fn as_enum(&self) -> Option<&str> {
        match self {
            Value::Enum(s) => Some(s),
            _ => None,
        }
    }
    /// The items of a list.
    pub fn as_list(&self) -> Option<&[Value]> {
        match self {
            Value::List(v) => Some(v),
            _ => None,
        }
    }
}

/// Formats a REAL: shortest round-trip digits with the decimal point STEP requires
/// (`0.`, `2.5`, `1.E-05`).
pub fn fmt_real(v: f64) -> String {
    let v = if v == 0.0 { 0.0 } else { v }; // no "-0."
    let s = format!("{v:?}"); // "1.0", "2.5", "1e-5", "1.5e20"
    let (mantissa, exp) = match s.find('e') {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (&s[..], None),
    };
    let mut m = mantissa.to_owned();
    if !m.contains('.') {
        m.push('.');
    }
    if let Some(stripped) = m.strip_suffix(".0") {
        m = format!("{stripped}.");
    }
    match exp {
        Some(e) => format!("{m}E{e}"),
        None => m,
    }
}

/// Encodes a string for STEP: `'` doubled, `\` doubled, non-ASCII as `\X2\…\X0\`.
pub fn encode_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('\'');
    let mut wide: Vec<u16> = Vec::new();
    let flush = |wide: &mut Vec<u16>, out: &mut String| {
        if !wide.is_empty() {
            out.push_str("\\X2\\");
            for u in wide.iter() {
                let _ = write!(out, "{u:04X}");
            }
            out.push_str("\\X0\\");
            wide.clear();
        }
    };
    for c in s.chars() {
        if c.is_ascii() && !c.is_ascii_control() {
            flush(&mut wide, &mut out);
            match c {
                '\'' => out.push_str("''"),
                '\\' => out.push_str("\\\\"),
                _ => out.push(c),
            }
        } else {
            let mut buf = [0u16; 2];
            wide.extend_from_slice(c.encode_utf16(&mut buf));
        }
    }
    flush(&mut wide, &mut out);
    out.push('\'');
    out
}

fn write_value(out: &mut String, v: &Value) {
    match v {
        Value::Null => out.push('$'),
        Value::Derived => out.push('*'),
        Value::Ref(i) => {
            let _ = write!(out, "#{i}");
        }
        Value::Real(x) => out.push_str(&fmt_real(*x)),
        Value::Int(i) => {
            let _ = write!(out, "{i}");
        }
        Value::Str(s) => out.push_str(&encode_str(s)),
        Value::Enum(e) => {
            let _ = write!(out, ".{e}.");
        }
        Value::List(items) => {
            out.push('(');
            for (k, item) in items.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                write_value(out, item);
            }
            out.push(')');
        }
        Value::Typed(t, inner) => {
            out.push_str(t);
            out.push('(');
            write_value(out, inner);
            out.push(')');
        }
    }
}

/// Entity instances being written, numbered `#1, #2, …` in creation order.
#[derive(Debug, Default)]
pub struct StepWriter {
    body: String,
    next_id: u64,
}

impl StepWriter {
    /// An empty DATA section.
    pub fn new() -> Self {
        StepWriter { body: String::new(), next_id: 1 }
    }

    /// Adds `#id=TYPE(args);` and returns its id.
    pub fn add(&mut self, ty: &str, args: Vec<Value>) -> u64 {
        let id = self.next_id;
        self.next_id += 1;
        let _ = write!(self.body, "#{id}={ty}(");
        for (k, a) in args.iter().enumerate() {
            if k > 0 {
                self.body.push(',');
            }
            write_value(&mut self.body, a);
        }
        self.body.push_str(");\n");
        id
    }

    /// The whole file: header (description, name, time stamp, schema) and data.
    pub fn finish(self, file_name: &str, time_stamp: &str, application: &str, schema: &str) -> String {
        let mut s = String::with_capacity(self.body.len() + 512);
        s.push_str("ISO-10303-21;\nHEADER;\n");
        s.push_str("FILE_DESCRIPTION(('ViewDefinition [Alignment-basedView]'),'2;1');\n");
        let _ = writeln!(
            s,
            "FILE_NAME({},{},(''),(''),{},{},'');",
            encode_str(file_name),
            encode_str(time_stamp),
            encode_str(application),
            encode_str(application)
        );
        let _ = writeln!(s, "FILE_SCHEMA(({}));", encode_str(schema));
        s.push_str("ENDSEC;\nDATA;\n");
        s.push_str(&self.body);
        s.push_str("ENDSEC;\nEND-ISO-10303-21;\n");
        s
    }
}

/// One entity instance read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Entity {
    /// Upper-case type name, e.g. `IFCALIGNMENT`.
    pub ty: String,
    /// The parameters.
    pub args: Vec<Value>,
    /// 1-based line where the instance starts.
    pub line: u64,
}

/// A parsed STEP file: its schema names and entity instances by id.
#[derive(Debug, Default)]
pub struct StepFile {
    /// `FILE_SCHEMA` names, e.g. `IFC4X3_ADD2`.
    pub schemas: Vec<String>,
    /// Instances by id.
    pub entities: HashMap<u64, Entity>,
}

impl StepFile {
    /// Instances of a type (upper-case name), in id order.
    pub fn of_type<'a>(&'a self, ty: &str) -> Vec<(u64, &'a Entity)> {
        let mut v: Vec<(u64, &Entity)> =
            self.entities.iter().filter(|(_, e)| e.ty == ty).map(|(&i, e)| (i, e)).collect();
        v.sort_by_key(|(i, _)| *i);
        v
    }
}

/// How deep lists and typed values may nest. IFC needs about three levels (a list of
/// lists of typed values); the bound keeps a hostile `#1=A((((((…` from overflowing
/// the stack of the recursive [`Parser::value`].
pub const MAX_NESTING: usize = 64;

struct Parser<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: u64,
    path: Option<&'a Path>,
    /// Lists and typed values currently open (bounded by [`MAX_NESTING`]).
    depth: usize,
}

impl<'a> Parser<'a> {
    fn loc(&self) -> Location {
        Location { path: self.path.map(Path::to_path_buf), line: Some(self.line), byte_offset: None }
    }

    fn err(&self, expected: &str) -> Error {
        let found = self.bytes[self.pos.min(self.bytes.len())..]
            .iter()
            .take(30)
            .map(|&b| b as char)
            .take_while(|&c| c != '\n')
            .collect::<String>();
        Error::parse(
            self.loc(),
            expected,
            Some(if found.is_empty() { "end of file".into() } else { format!("\"{found}\"") }),
        )
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    /// Skips white space and `/* … */` comments, counting lines.
    fn skip_ws(&mut self) -> Result<()> {
        loop {
            match self.peek() {
                Some(b'\n') => {
                    self.line += 1;
                    self.pos += 1;
                }
                Some(b' ' | b'\t' | b'\r') => self.pos += 1,
                Some(b'/') if self.bytes.get(self.pos + 1) == Some(&b'*') => {
                    self.pos += 2;
                    loop {
                        match self.peek() {
                            None => return Err(self.err("the end of a /* comment */")),
                            Some(b'*') if self.bytes.get(self.pos + 1) == Some(&b'/') => {
                                self.pos += 2;
                                break;
                            }
                            Some(b'\n') => {
                                self.line += 1;
                                self.pos += 1;
                            }
                            _ => self.pos += 1,
                        }
                    }
                }
                _ => return Ok(()),
            }
        }
    }

    fn expect(&mut self, c: u8) -> Result<()> {
        self.skip_ws()?;
        if self.peek() == Some(c) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err(&format!("'{}'", c as char)))
        }
    }

    fn keyword(&mut self) -> String {
        let start = self.pos;
        while let Some(c) = self.peek() {
            if c.is_ascii_alphanumeric() || c == b'_' || c == b'-' {
                self.pos += 1;
            } else {
                break;
            }
        }
        String::from_utf8_lossy(&self.bytes[start..self.pos]).to_ascii_uppercase()
    }

    fn digits(&mut self) -> &'a [u8] {
        let start = self.pos;
        while self.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.pos += 1;
        }
        &self.bytes[start..self.pos]
    }

    /// One parameter; lists and typed values recurse, at most [`MAX_NESTING`] deep.
    fn value(&mut self) -> Result<Value> {
        self.depth += 1;
        let v = self.value_inner();
        self.depth -= 1;
        v
    }

    /// Refuses to open a list or typed value deeper than [`MAX_NESTING`].
    fn check_depth(&self) -> Result<()> {
        if self.depth > MAX_NESTING {
            return Err(Error::parse(
                self.loc(),
                format!("parameters nested at most {MAX_NESTING} levels deep"),
                Some(format!("lists or typed values nested deeper than {MAX_NESTING} levels")),
            ));
        }
        Ok(())
    }

    fn value_inner(&mut self) -> Result<Value> {
        self.skip_ws()?;
        match self.peek() {
            Some(b'$') => {
                self.pos += 1;
                Ok(Value::Null)
            }
            Some(b'*') => {
                self.pos += 1;
                Ok(Value::Derived)
            }
            Some(b'#') => {
                self.pos += 1;
                let d = self.digits();
                std::str::from_utf8(d)
                    .ok()
                    .and_then(|s| s.parse().ok())
                    .map(Value::Ref)
                    .ok_or_else(|| self.err("an instance number after '#'"))
            }
            Some(b'\'') => self.string(),
            Some(b'.') => {
                self.pos += 1;
                let name = self.keyword();
                if self.peek() != Some(b'.') || name.is_empty() {
                    return Err(self.err("an enumeration .NAME."));
                }
                self.pos += 1;
                Ok(Value::Enum(name))
            }
            Some(b'(') => {
                self.check_depth()?;
                self.pos += 1;
                let mut items = Vec::new();
                self.skip_ws()?;
                if self.peek() == Some(b')') {
                    self.pos += 1;
                    return Ok(Value::List(items));
                }
                loop {
                    items.push(self.value()?);
                    self.skip_ws()?;
                    match self.peek() {
                        Some(b',') => self.pos += 1,
                        Some(b')') => {
                            self.pos += 1;
                            return Ok(Value::List(items));
                        }
                        _ => return Err(self.err("',' or ')' in a list")),
                    }
                }
            }
            Some(b'"') => {
                // Binary: keep as a string of hex digits.
                self.pos += 1;
                let start = self.pos;
                while self.peek().is_some_and(|c| c != b'"') {
                    self.pos += 1;
                }
                let s = String::from_utf8_lossy(&self.bytes[start..self.pos]).into_owned();
                self.expect(b'"')?;
                Ok(Value::Str(s))
            }
            Some(c) if c == b'-' || c == b'+' || c.is_ascii_digit() => self.number(),
            Some(c) if c.is_ascii_alphabetic() => {
                self.check_depth()?;
                let ty = self.keyword();
                self.expect(b'(')?;
                let inner = self.value()?;
                self.expect(b')')?;
                Ok(Value::Typed(ty, Box::new(inner)))
            }
            _ => Err(self.err("a parameter ($, *, #id, number, 'string', .ENUM., list or TYPE(value))")),
        }
    }

    fn number(&mut self) -> Result<Value> {
        let start = self.pos;
        if matches!(self.peek(), Some(b'-' | b'+')) {
            self.pos += 1;
        }
        self.digits();
        let mut real = false;
        if self.peek() == Some(b'.') {
            real = true;
            self.pos += 1;
            self.digits();
        }
        if matches!(self.peek(), Some(b'E' | b'e')) {
            real = true;
            self.pos += 1;
            if matches!(self.peek(), Some(b'-' | b'+')) {
                self.pos += 1;
            }
            self.digits();
        }
        let text = std::str::from_utf8(&self.bytes[start..self.pos]).unwrap_or("");
        if real {
            // Rust does not parse "1." or "1.E-5": add the missing zero.
            let fixed = text.replacen(".E", ".0E", 1).replacen(".e", ".0e", 1);
            let fixed = if fixed.ends_with('.') { format!("{fixed}0") } else { fixed };
            fixed.parse().map(Value::Real).map_err(|_| self.err("a REAL number"))
        } else {
            text.parse().map(Value::Int).map_err(|_| self.err("an INTEGER"))
        }
    }

    fn string(&mut self) -> Result<Value> {
        self.pos += 1; // opening quote
        let mut raw = Vec::new();
        loop {
            match self.peek() {
                None => return Err(self.err("the closing ' of a string")),
                Some(b'\'') if self.bytes.get(self.pos + 1) == Some(&b'\'') => {
                    raw.push(b'\'');
                    self.pos += 2;
                }
                Some(b'\'') => {
                    self.pos += 1;
                    break;
                }
                Some(c) => {
                    if c == b'\n' {
                        self.line += 1;
                    }
                    raw.push(c);
                    self.pos += 1;
                }
            }
        }
        Ok(Value::Str(decode_str(&raw)))
    }
}

/// Decodes the STEP escapes `\\`, `\X\HH`, `\X2\HHHH…\X0\`, `\X4\HHHHHHHH…\X0\`, `\S\c`;
/// other bytes are taken as UTF-8 (lossy).
fn decode_str(raw: &[u8]) -> String {
    let mut out = String::new();
    let mut plain: Vec<u8> = Vec::new();
    let mut i = 0;
    let hex = |s: &[u8]| std::str::from_utf8(s).ok().and_then(|h| u32::from_str_radix(h, 16).ok());
    while i < raw.len() {
        let rest = &raw[i..];
        if rest.starts_with(b"\\\\") {
            plain.push(b'\\');
            i += 2;
        } else if rest.starts_with(b"\\X2\\") || rest.starts_with(b"\\X4\\") {
            let width = if rest[2] == b'2' { 4 } else { 8 };
            out.push_str(&String::from_utf8_lossy(&plain));
            plain.clear();
            i += 4;
            let mut units: Vec<u32> = Vec::new();
            while i + width <= raw.len() && !raw[i..].starts_with(b"\\X0\\") {
                match hex(&raw[i..i + width]) {
                    Some(u) => units.push(u),
                    None => break,
                }
                i += width;
            }
            if raw[i..].starts_with(b"\\X0\\") {
                i += 4;
            }
            if width == 4 {
                let u16s: Vec<u16> = units.iter().map(|&u| u as u16).collect();
                out.push_str(&String::from_utf16_lossy(&u16s));
            } else {
                out.extend(units.iter().filter_map(|&u| char::from_u32(u)));
            }
        } else if rest.starts_with(b"\\X\\") && rest.len() >= 5 {
            out.push_str(&String::from_utf8_lossy(&plain));
            plain.clear();
            if let Some(c) = hex(&rest[3..5]).and_then(char::from_u32) {
                out.push(c);
            }
            i += 5;
        } else if rest.starts_with(b"\\S\\") && rest.len() >= 4 {
            out.push_str(&String::from_utf8_lossy(&plain));
            plain.clear();
            out.extend(char::from_u32(u32::from(rest[3]) + 128));
            i += 4;
        } else {
            plain.push(raw[i]);
            i += 1;
        }
    }
    out.push_str(&String::from_utf8_lossy(&plain));
    out
}

/// Parses a STEP file's text; `path` only names it in errors.
pub fn parse(text: &str, path: Option<&Path>) -> Result<StepFile> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut p = Parser { bytes: text.as_bytes(), pos: 0, line: 1, path, depth: 0 };
    p.skip_ws()?;
    if p.keyword() != "ISO-10303-21" {
        return Err(p.err("ISO-10303-21; (the first line of a STEP/IFC file)"));
    }
    p.expect(b';')?;
    let mut file = StepFile::default();
    loop {
        p.skip_ws()?;
        let section = p.keyword();
        match section.as_str() {
            "HEADER" => {
                p.expect(b';')?;
                loop {
                    p.skip_ws()?;
                    let name = p.keyword();
                    if name == "ENDSEC" {
                        p.expect(b';')?;
                        break;
                    }
                    if name.is_empty() {
                        return Err(p.err("a header entry or ENDSEC;"));
                    }
                    p.expect(b'(')?;
                    let mut args = Vec::new();
                    loop {
                        args.push(p.value()?);
                        p.skip_ws()?;
                        match p.peek() {
                            Some(b',') => p.pos += 1,
                            Some(b')') => {
                                p.pos += 1;
                                break;
                            }
                            _ => return Err(p.err("',' or ')' in a header entry")),
                        }
                    }
                    p.expect(b';')?;
                    if name == "FILE_SCHEMA" {
                        if let Some(list) = args.first().and_then(Value::as_list) {
                            file.schemas =
                                list.iter().filter_map(|v| v.as_str().map(str::to_owned)).collect();
                        }
                    }
                }
            }
            "DATA" => {
                // `DATA;` or `DATA('name',(…));` (several data sections in edition 3).
                p.skip_ws()?;
                if p.peek() == Some(b'(') {
                    p.value()?;
                }
                p.expect(b';')?;
                loop {
                    p.skip_ws()?;
                    if p.peek() != Some(b'#') {
                        if p.keyword() == "ENDSEC" {
                            p.expect(b';')?;
                            break;
                        }
                        return Err(p.err("an entity instance #id=… or ENDSEC;"));
                    }
                    let line = p.line;
                    let Value::Ref(id) = p.value()? else { unreachable!("'#' parses as a reference") };
                    p.expect(b'=')?;
                    p.skip_ws()?;
                    if p.peek() == Some(b'(') {
                        return Err(
                            p.err("a simple entity instance TYPE(…) (complex instances are not supported)")
                        );
                    }
                    let ty = p.keyword();
                    if ty.is_empty() {
                        return Err(p.err("an entity type name"));
                    }
                    let args = match p.value()? {
                        Value::List(a) => a,
                        _ => return Err(p.err("the parameter list of an entity instance")),
                    };
                    p.expect(b';')?;
                    if file.entities.insert(id, Entity { ty, args, line }).is_some() {
                        return Err(Error::parse(
                            Location {
                                path: path.map(Path::to_path_buf),
                                line: Some(line),
                                byte_offset: None,
                            },
                            format!("a unique instance number (#{id} appears twice)"),
                            None,
                        ));
                    }
                }
            }
            "END-ISO-10303-21" => {
                p.expect(b';')?;
                return Ok(file);
            }
            _ => return Err(p.err("HEADER;, DATA; or END-ISO-10303-21;")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reals_have_a_decimal_point_and_round_trip() {
        assert_eq!(fmt_real(0.0), "0.");
        assert_eq!(fmt_real(-0.0), "0.");
        assert_eq!(fmt_real(1.0), "1.");
        assert_eq!(fmt_real(2.5), "2.5");
        assert_eq!(fmt_real(1e-5), "1.E-5");
        assert_eq!(fmt_real(-1.5e20), "-1.5E20");
        for v in [0.1, 1.0 / 3.0, 5_400_000.123_456_789, -575.969, 1e-300] {
            let mut w = StepWriter::new();
            w.add("X", vec![Value::Real(v)]);
            let f = parse(&w.finish("f", "t", "a", "S"), None).unwrap();
            assert_eq!(f.entities[&1].args[0], Value::Real(v));
        }
    }

    #[test]
    fn strings_round_trip_with_quotes_backslashes_and_umlauts() {
        let s = "Mainbrücke 'A1' \\ 北";
        let enc = encode_str(s);
        assert_eq!(enc, "'Mainbr\\X2\\00FC\\X0\\cke ''A1'' \\\\ \\X2\\5317\\X0\\'");
        let mut w = StepWriter::new();
        w.add(
            "X",
            vec![Value::str(s), Value::Null, Value::en("T"), Value::length(3.0), Value::refs(&[1, 2])],
        );
        let f = parse(&w.finish("f", "t", "a", "IFC4X3_ADD2"), None).unwrap();
        assert_eq!(f.schemas, vec!["IFC4X3_ADD2".to_string()]);
        let e = &f.entities[&1];
        assert_eq!(e.args[0].as_str(), Some(s));
        assert_eq!(e.args[2].as_enum(), Some("T"));
        assert_eq!(e.args[3].as_f64(), Some(3.0));
        assert_eq!(e.args[4], Value::refs(&[1, 2]));
    }

    #[test]
    fn errors_name_the_line() {
        let text = "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=IFCX(1.,2.);\n#2=IFCY(1.,,2.);\nENDSEC;\nEND-ISO-10303-21;\n";
        let e = parse(text, Some(Path::new("bad.ifc"))).unwrap_err().to_string();
        assert!(e.starts_with("bad.ifc:6: expected a parameter"), "{e}");
        let e = parse("ISO-10303-21;\nDATA;\n#1=IFCX(1.);\n#1=IFCX(2.);\nENDSEC;\n", None).unwrap_err();
        assert!(e.to_string().contains("#1 appears twice"), "{e}");
        let e = parse("hello", Some(Path::new("x.ifc"))).unwrap_err().to_string();
        assert!(e.starts_with("x.ifc:1: expected ISO-10303-21;"), "{e}");
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_stack_overflow() {
        let n = 200_000;
        for (open, close) in [("(", ")"), ("IFCX(", ")")] {
            let text = format!(
                "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=IFCX(1.);\n#2=A({}1.{});\nENDSEC;\nEND-ISO-10303-21;\n",
                open.repeat(n),
                close.repeat(n)
            );
            let e = parse(&text, Some(Path::new("deep.ifc"))).unwrap_err().to_string();
            assert!(e.starts_with("deep.ifc:6: expected parameters nested at most 64 levels deep"), "{e}");
            assert!(e.contains("nested deeper than 64 levels"), "{e}");
        }
        // 64 levels (the entity's own list included) still parse.
        let text = format!(
            "ISO-10303-21;\nDATA;\n#1=A({}1.{});\nENDSEC;\nEND-ISO-10303-21;\n",
            "(".repeat(MAX_NESTING - 1),
            ")".repeat(MAX_NESTING - 1)
        );
        let f = parse(&text, None).unwrap();
        let mut v = &f.entities[&1].args[0];
        let mut levels = 1;
        while let Value::List(items) = v {
            levels += 1;
            v = &items[0];
        }
        assert_eq!((levels, v), (MAX_NESTING, &Value::Real(1.0)));
    }
}
