//! A small element tree read with quick-xml: names, attributes, children and the line
//! each element starts on (for messages). Text, comments, processing instructions and
//! the document type are dropped; no entity other than XML's five predefined ones is
//! expanded and nothing outside the text is ever fetched. The tree is built iteratively
//! and its nesting is bounded before an element is pushed, so hostile input cannot
//! overflow the stack.

use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};

/// One XML element.
#[derive(Clone, Debug)]
pub(crate) struct Element {
    /// The tag name.
    pub(crate) name: String,
    /// Attributes in document order.
    pub(crate) attrs: Vec<(String, String)>,
    /// Child elements in document order.
    pub(crate) children: Vec<Element>,
    /// The 1-based line of its start tag.
    pub(crate) line: usize,
    /// Which file it came from (an index into the model's file list).
    pub(crate) file: usize,
}

impl Element {
    /// The attribute's value, if present.
    pub(crate) fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// Counts lines up to a byte offset, moving forward only.
struct Lines<'a> {
    text: &'a [u8],
    pos: usize,
    line: usize,
}

impl Lines<'_> {
    fn at(&mut self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        if end > self.pos {
            self.line += self.text[self.pos..end]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            self.pos = end;
        }
        self.line
    }
}

/// Parses `text` into its root element. `Err` is a message with the line.
pub(crate) fn parse(text: &str, file: usize, max_depth: usize) -> Result<Element, String> {
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut lines = Lines {
        text: text.as_bytes(),
        pos: 0,
        line: 1,
    };
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let start = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let line = lines.at(reader.error_position() as usize);
            format!("line {line}: malformed XML: {e}")
        })?;
        match event {
            Event::Start(e) | Event::Empty(e) if root.is_some() => {
                let _ = e;
                let line = lines.at(start);
                return Err(format!(
                    "line {line}: a second root element (an XML file has one)"
                ));
            }
            Event::Start(e) => {
                if stack.len() >= max_depth {
                    let line = lines.at(start);
                    return Err(format!(
                        "line {line}: elements nested deeper than {max_depth} levels"
                    ));
                }
                let line = lines.at(start);
                stack.push(element(&e, line, file)?);
            }
            Event::Empty(e) => {
                let line = lines.at(start);
                let el = element(&e, line, file)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::End(_) => {
                let Some(el) = stack.pop() else {
                    return Err("an end tag without a start tag".into());
                };
                match stack.last_mut() {
                    Some(parent) => parent.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !stack.is_empty() {
        return Err(format!(
            "the file ends inside <{}> (line {})",
            stack[stack.len() - 1].name,
            stack[stack.len() - 1].line
        ));
    }
    root.ok_or_else(|| "no root element".to_owned())
}

fn element(e: &BytesStart<'_>, line: usize, file: usize) -> Result<Element, String> {
    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| format!("line {line}: <{name}>: bad attribute: {err}"))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a
            .normalized_value(quick_xml::XmlVersion::Implicit1_0)
            .map_err(|err| format!("line {line}: <{name} {key}>: {err}"))?
            .into_owned();
        if attrs.iter().any(|(k, _)| *k == key) {
            return Err(format!(
                "line {line}: <{name}>: attribute {key:?} is given twice"
            ));
        }
        attrs.push((key, value));
    }
    Ok(Element {
        name,
        attrs,
        children: Vec::new(),
        line,
        file,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_attributes_and_lines() {
        let root = parse(
            "<?xml version=\"1.0\"?>\n<!-- c -->\n<mujoco model=\"m &amp; n\">\n  <body name='a'>\n    <geom/>\n  </body>\n</mujoco>",
            0,
            16,
        )
        .unwrap();
        assert_eq!(root.name, "mujoco");
        assert_eq!(root.attr("model"), Some("m & n"));
        assert_eq!(root.line, 3);
        let body = &root.children[0];
        assert_eq!((body.name.as_str(), body.line), ("body", 4));
        assert_eq!(body.children[0].line, 5);
    }

    #[test]
    fn hostile_input_is_an_error() {
        let deep = "<a>".repeat(100) + &"</a>".repeat(100);
        assert!(parse(&deep, 0, 50).unwrap_err().contains("deeper than 50"));
        assert!(parse(&deep, 0, 200).is_ok());
        for bad in [
            "<a><b></a>",
            "<a>",
            "",
            "<a/><b/>",
            "<a x='1' x='2'/>",
            "<a x=1/>",
        ] {
            assert!(parse(bad, 0, 16).is_err(), "{bad}");
        }
    }
}
