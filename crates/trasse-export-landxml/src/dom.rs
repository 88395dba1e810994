//! A small element tree built from quick-xml events, with the byte offset of every
//! start tag so that errors can name the line (LandXML files are at most a few MB,
//! so a tree is simpler than interpreting the event stream on the fly).

use quick_xml::events::Event;
use quick_xml::Reader;
use std::path::{Path, PathBuf};
use trasse_core::error::{Error, Location, Result};

/// One XML element: local name (namespace prefixes dropped, so LandXML 1.1, 1.2 and
/// the InfraModel namespace read alike), attributes, concatenated text and children.
#[derive(Debug, Clone)]
pub(crate) struct Node {
    /// Local element name.
    pub name: String,
    /// Attributes by local name, in document order, values unescaped.
    pub attrs: Vec<(String, String)>,
    /// Text content (all text and CDATA children concatenated).
    pub text: String,
    /// Child elements in order.
    pub children: Vec<Node>,
    /// Byte offset of the start tag's `<` in the decoded text.
    pub offset: usize,
}

impl Node {
    /// The attribute of that local name.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }
    /// The first child of that name.
    pub fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }
    /// All children of that name.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
    /// All descendants (depth first, self excluded) of that name.
    pub fn descendants<'a>(&'a self, name: &str, out: &mut Vec<&'a Node>) {
        for c in &self.children {
            if c.name == name {
                out.push(c);
            }
            c.descendants(name, out);
        }
    }
}

/// Deepest element nesting read: the tree is built and dropped recursively, and a file
/// nested 200 000 deep overflowed the stack.
const MAX_DEPTH: usize = 256;

/// The decoded input text and what is needed to turn offsets into locations.
#[derive(Debug)]
pub(crate) struct Source {
    /// The file, when the input came from one.
    pub path: Option<PathBuf>,
    /// The text as UTF-8.
    pub text: String,
    /// Byte offset of each line start in `text`.
    line_starts: Vec<usize>,
    /// Added to a text offset to get the file's byte offset; `None` when the file was
    /// transcoded (Latin-1, UTF-16), where text offsets are not file offsets.
    file_offset_shift: Option<usize>,
}

impl Source {
    /// A source from already decoded text.
    pub fn new(path: Option<&Path>, text: String, file_offset_shift: Option<usize>) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Source { path: path.map(Path::to_path_buf), text, line_starts, file_offset_shift }
    }

    /// Decodes file bytes: strips a UTF-8 BOM, reads UTF-16 with a BOM, and accepts
    /// ISO-8859-1 / windows-1252 when the XML declaration says so and the bytes are
    /// not valid UTF-8 (InfraModel files declare ISO-8859-1).
    pub fn from_bytes(path: Option<&Path>, bytes: &[u8]) -> Result<Self> {
        let loc = |offset: usize| Location {
            path: path.map(Path::to_path_buf),
            line: None,
            byte_offset: Some(offset as u64),
        };
        if let Some(rest) = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]) {
            let text = std::str::from_utf8(rest).map_err(|e| {
                Error::parse(loc(3 + e.valid_up_to()), "UTF-8 text (the file starts with a UTF-8 BOM)", None)
            })?;
            return Ok(Source::new(path, text.to_owned(), Some(3)));
        }
        if bytes.len() >= 2 && (bytes[..2] == [0xFF, 0xFE] || bytes[..2] == [0xFE, 0xFF]) {
            let little = bytes[0] == 0xFF;
            let units = bytes[2..].chunks(2).map(|c| {
                let pair = [c[0], *c.get(1).unwrap_or(&0)];
                if little {
                    u16::from_le_bytes(pair)
                } else {
                    u16::from_be_bytes(pair)
                }
            });
            let text: std::result::Result<String, _> = char::decode_utf16(units).collect();
            let text = text
                .map_err(|_| Error::parse(loc(0), "valid UTF-16 text (the file has a UTF-16 BOM)", None))?;
            return Ok(Source::new(path, text, None));
        }
        match std::str::from_utf8(bytes) {
            Ok(text) => Ok(Source::new(path, text.to_owned(), Some(0))),
            Err(e) => {
                let declared = declared_encoding(bytes).unwrap_or_default().to_ascii_lowercase();
                let single_byte = ["iso-8859-1", "latin1", "latin-1", "iso_8859-1", "windows-1252", "cp1252"];
                if single_byte.contains(&declared.as_str()) {
                    Ok(Source::new(path, bytes.iter().map(|&b| windows_1252(b)).collect(), None))
                } else {
                    Err(Error::parse(
                        loc(e.valid_up_to()),
                        "UTF-8 text (or ISO-8859-1 / windows-1252 when declared)",
                        Some(if declared.is_empty() {
                            "an invalid UTF-8 byte".into()
                        } else {
                            format!("an invalid UTF-8 byte in a file declaring encoding \"{declared}\"")
                        }),
                    ))
                }
            }
        }
    }

    /// The location of a byte offset of the decoded text.
    pub fn location(&self, offset: usize) -> Location {
        let line = self.line_starts.partition_point(|&s| s <= offset);
        Location {
            path: self.path.clone(),
            line: Some(line as u64),
            byte_offset: self.file_offset_shift.map(|s| (offset + s) as u64),
        }
    }

    /// Parses the text into its root element.
    pub fn parse(&self) -> Result<Node> {
        let mut reader = Reader::from_str(&self.text);
        let mut stack: Vec<Node> = Vec::new();
        let mut root: Option<Node> = None;
        let xml_err = |reader: &Reader<&[u8]>, e: quick_xml::Error| {
            Error::parse(
                self.location(reader.error_position() as usize),
                "well-formed XML",
                Some(e.to_string()),
            )
        };
        loop {
            let offset = reader.buffer_position() as usize;
            let event = reader.read_event().map_err(|e| xml_err(&reader, e))?;
            match event {
                Event::Start(_) | Event::Empty(_) if root.is_some() => {
                    return Err(Error::parse(self.location(offset), "nothing after the root element", None));
                }
                Event::Start(_) if stack.len() >= MAX_DEPTH => {
                    return Err(Error::parse(
                        self.location(offset),
                        format!("elements nested at most {MAX_DEPTH} deep (LandXML needs about 10)"),
                        Some(format!("an element at depth {}", stack.len() + 1)),
                    ));
                }
                Event::Start(ref e) | Event::Empty(ref e) => {
                    let mut node = Node {
                        name: e.local_name().as_ref().to_owned(),
                        attrs: Vec::new(),
                        text: String::new(),
                        children: Vec::new(),
                        offset,
                    };
                    for a in e.attributes() {
                        let a = a.map_err(|err| {
                            Error::parse(
                                self.location(offset),
                                "well-formed attributes",
                                Some(err.to_string()),
                            )
                        })?;
                        let value = a
                            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                            .map_err(|err| xml_err(&reader, err))?;
                        node.attrs.push((a.key.local_name().as_ref().to_owned(), value.into_owned()));
                    }
                    if matches!(event, Event::Start(_)) {
                        stack.push(node);
                    } else {
                        attach(&mut stack, &mut root, node);
                    }
                }
                Event::End(_) => {
                    let node = stack.pop().expect("quick-xml checks end tags against start tags");
                    attach(&mut stack, &mut root, node);
                }
                Event::Text(t) => {
                    if let Some(top) = stack.last_mut() {
                        top.text.push_str(&t.xml10_content());
                    }
                }
                Event::CData(t) => {
                    if let Some(top) = stack.last_mut() {
                        top.text.push_str(&t.xml10_content());
                    }
                }
                Event::GeneralRef(r) => {
                    let resolved = match r.resolve_char_ref() {
                        Ok(Some(c)) => c.to_string(),
                        _ => quick_xml::escape::resolve_predefined_entity(&r.xml10_content())
                            .map(str::to_owned)
                            .ok_or_else(|| {
                                Error::parse(
                                    self.location(offset),
                                    "a predefined XML entity or character reference",
                                    Some(format!("&{};", r.xml10_content())),
                                )
                            })?,
                    };
                    if let Some(top) = stack.last_mut() {
                        top.text.push_str(&resolved);
                    }
                }
                Event::Eof => break,
                _ => {}
            }
        }
        if let Some(open) = stack.last() {
            return Err(Error::parse(
                self.location(self.text.len()),
                format!(
                    "</{}> (the document ends inside <{}> opened at line {})",
                    open.name,
                    open.name,
                    self.location(open.offset).line.unwrap_or(0)
                ),
                Some("the end of the file: truncated XML".into()),
            ));
        }
        root.ok_or_else(|| Error::parse(self.location(0), "an XML root element", Some("no element".into())))
    }
}

/// Appends a finished node to its parent, or makes it the root.
fn attach(stack: &mut [Node], root: &mut Option<Node>, node: Node) {
    match stack.last_mut() {
        Some(parent) => parent.children.push(node),
        None => *root = Some(node),
    }
}

/// The `encoding` of the XML declaration, when there is one.
fn declared_encoding(bytes: &[u8]) -> Option<String> {
    let head = &bytes[..bytes.len().min(200)];
    let head: String = head.iter().map(|&b| b as char).collect();
    let decl = head.strip_prefix("<?xml")?;
    let decl = &decl[..decl.find("?>")?];
    let at = decl.find("encoding")?;
    let rest = decl[at + "encoding".len()..].trim_start().strip_prefix('=')?.trim_start();
    let quote = rest.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let rest = &rest[1..];
    Some(rest[..rest.find(quote)?].to_owned())
}

/// A windows-1252 byte as a char (a superset of ISO-8859-1's printable characters:
/// 0x80–0x9F are the windows-1252 letters rather than C1 controls).
fn windows_1252(b: u8) -> char {
    const HIGH: [char; 32] = [
        '€', '\u{81}', '‚', 'ƒ', '„', '…', '†', '‡', 'ˆ', '‰', 'Š', '‹', 'Œ', '\u{8D}', 'Ž', '\u{8F}',
        '\u{90}', '‘', '’', '“', '”', '•', '–', '—', '˜', '™', 'š', '›', 'œ', '\u{9D}', 'ž', 'Ÿ',
    ];
    match b {
        0x80..=0x9F => HIGH[(b - 0x80) as usize],
        _ => b as char,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_namespaced_tree_with_lines() {
        let src = Source::new(
            None,
            "<?xml version=\"1.0\"?>\n<a:LandXML xmlns:a=\"x\">\n <Units x=\"1 &amp; 2\"/>\n <P>1 &lt; 2</P>\n</a:LandXML>"
                .into(),
            Some(0),
        );
        let root = src.parse().unwrap();
        assert_eq!(root.name, "LandXML");
        assert_eq!(root.children[0].attr("x"), Some("1 & 2"));
        assert_eq!(root.children[1].text, "1 < 2");
        assert_eq!(src.location(root.children[1].offset).line, Some(4));
    }

    #[test]
    fn truncated_xml_names_the_open_element() {
        let src =
            Source::new(Some(Path::new("t.xml")), "<LandXML>\n<Alignments>\n<Alignment>".into(), Some(0));
        let e = src.parse().unwrap_err().to_string();
        assert!(e.starts_with("t.xml:3"), "{e}");
        assert!(e.contains("truncated") && e.contains("<Alignment>"), "{e}");
    }

    #[test]
    fn utf16_with_bom_is_decoded() {
        let mut bytes = vec![0xFF, 0xFE];
        bytes.extend("<a n=\"é\"/>".encode_utf16().flat_map(u16::to_le_bytes));
        let src = Source::from_bytes(None, &bytes).unwrap();
        assert_eq!(src.parse().unwrap().attr("n"), Some("é"));
        assert_eq!(src.location(0).byte_offset, None, "offsets of transcoded text are not file offsets");
    }

    #[test]
    fn latin1_declared_file_is_transcoded() {
        let bytes = b"<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?><a n=\"M\xe4ki\"/>";
        let src = Source::from_bytes(None, bytes).unwrap();
        assert_eq!(src.parse().unwrap().attr("n"), Some("Mäki"));
        let bad = b"<?xml version=\"1.0\"?><a n=\"M\xe4ki\"/>";
        let e = Source::from_bytes(Some(Path::new("b.xml")), bad).unwrap_err().to_string();
        assert!(e.contains("b.xml (byte 28)"), "{e}");
    }
}
