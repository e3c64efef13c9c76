//! The small XML tree xacro works on (elements with ordered attributes, text, comments,
//! CDATA; each element knows its file and line), read with quick-xml and written as
//! ROS xacro writes it (minidom's `toprettyxml(indent="  ")` with xacro's own element
//! writer: attributes sorted, whitespace-only text dropped, an element holding only text
//! on one line).

use std::fmt::Write as _;

use quick_xml::events::Event;

/// One node of the tree.
#[derive(Clone, Debug)]
pub(crate) enum Node {
    Element(Element),
    Text(String),
    Comment(String),
    CData(String),
}

/// An element: its qualified name as written (`xacro:macro`), attributes in document
/// order, children, and where it was read (file index, 1-based line).
#[derive(Clone, Debug, Default)]
pub(crate) struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Node>,
    pub file: u32,
    pub line: u32,
}

impl Element {
    pub(crate) fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    pub(crate) fn set_attr(&mut self, name: &str, value: String) {
        match self.attrs.iter_mut().find(|(k, _)| k == name) {
            Some(slot) => slot.1 = value,
            None => self.attrs.push((name.to_owned(), value)),
        }
    }

    pub(crate) fn remove_attr(&mut self, name: &str) {
        self.attrs.retain(|(k, _)| k != name);
    }

    /// The number of nodes in this subtree (for the expansion budget).
    pub(crate) fn size(&self) -> u64 {
        1 + self
            .children
            .iter()
            .map(|c| match c {
                Node::Element(e) => e.size(),
                _ => 1,
            })
            .sum::<u64>()
    }
}

/// A parsed document: the nodes around the root (comments) and the root.
#[derive(Clone, Debug)]
pub(crate) struct Document {
    pub before: Vec<Node>,
    pub root: Element,
    pub after: Vec<Node>,
}

/// A parse error: 1-based line and a message.
#[derive(Debug)]
pub(crate) struct ParseError {
    pub line: u32,
    pub message: String,
}

/// Parses XML text. `file` is the index stored in every element; `max_depth` bounds the
/// nesting.
pub(crate) fn parse(text: &str, file: u32, max_depth: usize) -> Result<Document, ParseError> {
    let line_starts: Vec<usize> = std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect();
    let line_of =
        |pos: usize| -> u32 { (line_starts.partition_point(|&s| s <= pos)).max(1) as u32 };
    let mut reader = quick_xml::Reader::from_str(text);
    let config = reader.config_mut();
    config.check_end_names = true;
    config.check_comments = false;
    let mut tree = TreeBuilder {
        file,
        max_depth,
        stack: Vec::new(),
        before: Vec::new(),
        after: Vec::new(),
        root: None,
    };
    loop {
        let start = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let pos = reader.error_position() as usize;
            err(line_of(pos), format!("not well-formed XML: {e}"))
        })?;
        if matches!(event, Event::Eof) {
            break;
        }
        tree.event(event, line_of(start))?;
    }
    tree.finish()
}

fn err(line: u32, message: String) -> ParseError {
    ParseError { line, message }
}

/// The document read so far: the open elements, the nodes around the root, the root.
struct TreeBuilder {
    file: u32,
    max_depth: usize,
    stack: Vec<Element>,
    before: Vec<Node>,
    after: Vec<Node>,
    root: Option<Element>,
}

impl TreeBuilder {
    /// Takes one event read at `line` (any but `Eof`).
    fn event(&mut self, event: Event<'_>, line: u32) -> Result<(), ParseError> {
        match event {
            Event::Start(ref s) | Event::Empty(ref s) => {
                let el = element(s, self.file, line)?;
                self.open(el, matches!(event, Event::Empty(_)))
            }
            Event::End(_) => {
                let Some(el) = self.stack.pop() else {
                    return Err(err(line, "unexpected closing tag".into()));
                };
                self.close(el);
                Ok(())
            }
            Event::Text(t) => {
                let raw =
                    std::str::from_utf8(&t).map_err(|_| err(line, "text is not UTF-8".into()))?;
                let value =
                    unescape(&raw.replace("\r\n", "\n"), false).map_err(|m| err(line, m))?;
                if self.stack.is_empty() {
                    if !value.trim().is_empty() {
                        return Err(err(line, "text outside the root element".into()));
                    }
                    return Ok(());
                }
                push_text(&mut self.stack, value);
                Ok(())
            }
            Event::GeneralRef(r) => {
                let raw = std::str::from_utf8(&r)
                    .map_err(|_| err(line, "an entity name is not UTF-8".into()))?;
                let value = unescape(&format!("&{raw};"), false).map_err(|m| err(line, m))?;
                if self.stack.is_empty() {
                    return Err(err(line, "text outside the root element".into()));
                }
                push_text(&mut self.stack, value);
                Ok(())
            }
            Event::CData(c) => {
                let raw = std::str::from_utf8(&c)
                    .map_err(|_| err(line, "CDATA is not UTF-8".into()))?
                    .to_owned();
                self.push_node(Node::CData(raw));
                Ok(())
            }
            Event::Comment(c) => {
                let raw = std::str::from_utf8(&c)
                    .map_err(|_| err(line, "a comment is not UTF-8".into()))?
                    .to_owned();
                self.push_node(Node::Comment(raw));
                Ok(())
            }
            Event::Decl(_) | Event::PI(_) | Event::Eof => Ok(()),
            Event::DocType(_) => Err(err(
                line,
                "a DOCTYPE is not allowed in a xacro file (no entity definitions)".into(),
            )),
        }
    }

    /// A start tag (`empty`: `<x/>`, closed at once).
    fn open(&mut self, el: Element, empty: bool) -> Result<(), ParseError> {
        if self.root.is_some() && self.stack.is_empty() {
            return Err(err(
                el.line,
                "junk after the document's root element".into(),
            ));
        }
        if empty {
            self.close(el);
        } else {
            if self.stack.len() >= self.max_depth {
                let max_depth = self.max_depth;
                return Err(err(
                    el.line,
                    format!("elements are nested more than {max_depth} levels deep"),
                ));
            }
            self.stack.push(el);
        }
        Ok(())
    }

    /// A finished element: its parent's child, or the root.
    fn close(&mut self, el: Element) {
        match self.stack.last_mut() {
            Some(parent) => parent.children.push(Node::Element(el)),
            None => self.root = Some(el),
        }
    }

    /// A comment or CDATA: inside the open element, or before or after the root.
    fn push_node(&mut self, node: Node) {
        match self.stack.last_mut() {
            Some(parent) => parent.children.push(node),
            None if self.root.is_none() => self.before.push(node),
            None => self.after.push(node),
        }
    }

    fn finish(self) -> Result<Document, ParseError> {
        if let Some(open) = self.stack.last() {
            return Err(ParseError {
                line: open.line,
                message: format!("not well-formed XML: <{}> is never closed", open.name),
            });
        }
        let root = self.root.ok_or(ParseError {
            line: 1,
            message: "not well-formed XML: no root element".into(),
        })?;
        Ok(Document {
            before: self.before,
            root,
            after: self.after,
        })
    }
}

/// A start tag's element: its name and unescaped attributes, no children yet.
fn element(
    s: &quick_xml::events::BytesStart<'_>,
    file: u32,
    line: u32,
) -> Result<Element, ParseError> {
    let name = std::str::from_utf8(s.name().as_ref())
        .map_err(|_| err(line, "an element name is not UTF-8".into()))?
        .to_owned();
    let mut attrs: Vec<(String, String)> = Vec::new();
    for a in s.attributes().with_checks(true) {
        let a = a.map_err(|e| err(line, format!("bad attribute in <{name}>: {e}")))?;
        let key = std::str::from_utf8(a.key.as_ref())
            .map_err(|_| err(line, "an attribute name is not UTF-8".into()))?
            .to_owned();
        let raw = std::str::from_utf8(&a.value)
            .map_err(|_| err(line, "an attribute value is not UTF-8".into()))?;
        let value = unescape(raw, true).map_err(|m| err(line, m))?;
        attrs.push((key, value));
    }
    Ok(Element {
        name,
        attrs,
        children: Vec::new(),
        file,
        line,
    })
}

fn push_text(stack: &mut [Element], value: String) {
    if let Some(parent) = stack.last_mut() {
        if let Some(Node::Text(prev)) = parent.children.last_mut() {
            prev.push_str(&value);
        } else {
            parent.children.push(Node::Text(value));
        }
    }
}

/// Resolves the predefined entities and character references; in attribute values also
/// normalises whitespace (tab, newline, carriage return become spaces) as XML requires.
fn unescape(raw: &str, attribute: bool) -> Result<String, String> {
    if attribute {
        // Line ends are normalised first: `\r\n` is one space.
        let normalized = raw.replace("\r\n", "\n");
        return unescape_inner(&normalized, true);
    }
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..]
            .find(';')
            .ok_or_else(|| format!("an unterminated entity reference in {raw:?}"))?;
        out.push_str(&entity(&rest[i + 1..i + end])?);
        rest = &rest[i + end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

fn unescape_inner(raw: &str, attribute: bool) -> Result<String, String> {
    let mut out = String::with_capacity(raw.len());
    let mut chars = raw.char_indices();
    while let Some((i, c)) = chars.next() {
        match c {
            '&' => {
                let end = raw[i..]
                    .find(';')
                    .ok_or_else(|| format!("an unterminated entity reference in {raw:?}"))?;
                out.push_str(&entity(&raw[i + 1..i + end])?);
                for _ in 0..end {
                    chars.next();
                }
            }
            '\t' | '\n' | '\r' if attribute => out.push(' '),
            c => out.push(c),
        }
    }
    Ok(out)
}

fn entity(name: &str) -> Result<String, String> {
    Ok(match name {
        "lt" => "<".into(),
        "gt" => ">".into(),
        "amp" => "&".into(),
        "quot" => "\"".into(),
        "apos" => "'".into(),
        _ => {
            let code = if let Some(hex) = name.strip_prefix("#x") {
                u32::from_str_radix(hex, 16).ok()
            } else if let Some(dec) = name.strip_prefix('#') {
                dec.parse().ok()
            } else {
                return Err(format!("undefined entity &{name};"));
            };
            code.and_then(char::from_u32)
                .filter(|c| *c != '\0')
                .ok_or_else(|| format!("invalid character reference &{name};"))?
                .to_string()
        }
    })
}

/// minidom's `_write_data`.
fn write_data(out: &mut String, s: &str) {
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '"' => out.push_str("&quot;"),
            '>' => out.push_str("&gt;"),
            c => out.push(c),
        }
    }
}

/// Writes a document as xacro prints it (`doc.toprettyxml(indent='  ')`), `banner`
/// comments first.
pub(crate) fn write_document(doc: &Document, banner: &[String]) -> String {
    let mut out = String::from("<?xml version=\"1.0\" ?>\n");
    for b in banner {
        let _ = writeln!(out, "<!--{b}-->");
    }
    for n in &doc.before {
        write_node(&mut out, n, "");
    }
    write_element(&mut out, &doc.root, "");
    for n in &doc.after {
        write_node(&mut out, n, "");
    }
    out
}

fn write_node(out: &mut String, node: &Node, indent: &str) {
    match node {
        Node::Element(e) => write_element(out, e, indent),
        Node::Text(t) => {
            let mut s = String::new();
            write_data(&mut s, t);
            let _ = writeln!(out, "{indent}{s}");
        }
        Node::Comment(c) => {
            let _ = writeln!(out, "{indent}<!--{c}-->");
        }
        Node::CData(c) => {
            let _ = writeln!(out, "<![CDATA[{c}]]>");
        }
    }
}

fn write_element(out: &mut String, e: &Element, indent: &str) {
    out.push_str(indent);
    out.push('<');
    out.push_str(&e.name);
    let mut attrs: Vec<&(String, String)> = e.attrs.iter().collect();
    attrs.sort_by(|a, b| a.0.cmp(&b.0));
    for (k, v) in attrs {
        let _ = write!(out, " {k}=\"");
        write_data(out, v);
        out.push('"');
    }
    if e.children.is_empty() {
        out.push_str("/>\n");
        return;
    }
    if let [Node::Text(t)] = e.children.as_slice() {
        out.push('>');
        write_data(out, t);
        let _ = writeln!(out, "</{}>", e.name);
        return;
    }
    out.push_str(">\n");
    let inner = format!("{indent}  ");
    for c in &e.children {
        if let Node::Text(t) = c
            && t.chars().all(char::is_whitespace)
        {
            continue;
        }
        write_node(out, c, &inner);
    }
    let _ = writeln!(out, "{indent}</{}>", e.name);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_and_writes_as_xacro_prints() {
        let doc = parse(
            "<?xml version=\"1.0\"?>\n<!-- c -->\n<robot b=\"2\" a=\"x&amp;y\n z\">\n  <link name=\"l\"/>\n  <t>text &lt;here&gt;</t>\n</robot>\n",
            0,
            64,
        )
        .unwrap();
        assert_eq!(doc.root.line, 3);
        assert_eq!(doc.root.attr("a"), Some("x&y  z"));
        let Node::Element(link) = &doc.root.children[1] else {
            panic!()
        };
        assert_eq!((link.name.as_str(), link.line), ("link", 5));
        assert_eq!(
            write_document(&doc, &[]),
            "<?xml version=\"1.0\" ?>\n<!-- c -->\n<robot a=\"x&amp;y  z\" b=\"2\">\n  <link name=\"l\"/>\n  <t>text &lt;here&gt;</t>\n</robot>\n"
        );
    }

    #[test]
    fn refuses_malformed_xml_with_its_line() {
        let e = parse("<a>\n<b>\n</a>", 0, 64).unwrap_err();
        assert_eq!(e.line, 3, "{}", e.message);
        assert!(parse("<a>", 0, 64).is_err());
        assert!(parse("<a/><b/>", 0, 64).is_err());
        assert!(parse("<!DOCTYPE a [<!ENTITY x \"y\">]><a>&x;</a>", 0, 64).is_err());
        let deep = "<a>".repeat(100) + &"</a>".repeat(100);
        assert!(parse(&deep, 0, 64).unwrap_err().message.contains("nested"));
    }
}
