//! A linear pre-check of XML element nesting, format-neutral: run before URDF text is
//! handed to urdf-rs and COLLADA text to dae-parser (whose parsers, trees and
//! deserializers recurse once per nesting level, so a small file of 20 000 nested
//! elements would overflow the stack).
//!
//! The scan counts start and end tags and skips what cannot hold elements: comments,
//! CDATA sections, processing instructions, the DOCTYPE (with its internal subset), and
//! attribute values (which may contain `>` and `<`-free text, quoted with `'` or `"`).
//! It does not validate the XML: malformed text is left for urdf-rs to report, and an
//! unterminated construct simply ends the scan.

/// The text nests elements deeper than the limit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "XML elements are nested {limit} levels deep at line {line}, the most allowed (raise LoadOptions::limits.max_xml_depth to load it)"
)]
pub struct TooDeep {
    /// The limit that was reached.
    pub limit: usize,
    /// The 1-based line of the start tag that went past it.
    pub line: usize,
}

/// Checks that no element of `text` is nested more than `limit` levels deep (the root
/// element is level 1). Linear in the length of the text, no recursion.
pub fn check_depth(text: &str, limit: usize) -> Result<(), TooDeep> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut depth = 0usize;
    while let Some(off) = find(b, i, b"<") {
        i = off;
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_past(b, i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_past(b, i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_past(b, i + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            i = skip_declaration(b, i + 2);
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_past(b, i + 2, b">");
        } else {
            let (end, self_closing) = tag_end(b, i + 1);
            if !self_closing {
                depth += 1;
                if depth > limit {
                    let line = 1 + b[..i].iter().filter(|&&c| c == b'\n').count();
                    return Err(TooDeep { limit, line });
                }
            }
            i = end;
        }
    }
    Ok(())
}

/// The first position at or after `from` where `needle` starts.
fn find(b: &[u8], from: usize, needle: &[u8]) -> Option<usize> {
    if from >= b.len() {
        return None;
    }
    b[from..]
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|p| p + from)
}

/// The position just past the next `needle` at or after `from` (the end of the text
/// when there is none).
fn skip_past(b: &[u8], from: usize, needle: &[u8]) -> usize {
    find(b, from, needle).map_or(b.len(), |p| p + needle.len())
}

/// Past a start tag's closing `>`, skipping quoted attribute values; and whether the tag
/// closes itself (`/>`).
fn tag_end(b: &[u8], mut i: usize) -> (usize, bool) {
    let mut quote = None;
    while i < b.len() {
        let c = b[i];
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == b'"' || c == b'\'' => quote = Some(c),
            None if c == b'>' => return (i + 1, i > 0 && b[i - 1] == b'/'),
            None => {}
        }
        i += 1;
    }
    (b.len(), true)
}

/// Past a `<!…>` declaration (DOCTYPE, ENTITY, …), with its `[…]` internal subset,
/// quoted strings and comments.
fn skip_declaration(b: &[u8], mut i: usize) -> usize {
    let mut brackets = 0usize;
    let mut quote = None;
    while i < b.len() {
        let c = b[i];
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None => match c {
                b'"' | b'\'' => quote = Some(c),
                b'[' => brackets += 1,
                b']' => brackets = brackets.saturating_sub(1),
                b'<' if b[i..].starts_with(b"<!--") => {
                    i = skip_past(b, i + 4, b"-->");
                    continue;
                }
                b'>' if brackets == 0 => return i + 1,
                _ => {}
            },
        }
        i += 1;
    }
    b.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nested(depth: usize) -> String {
        let mut s = String::from("<robot name='r'>");
        for _ in 1..depth {
            s.push_str("<a>");
        }
        for _ in 1..depth {
            s.push_str("</a>");
        }
        s.push_str("</robot>");
        s
    }

    #[test]
    fn counts_nesting_levels() {
        assert_eq!(check_depth(&nested(10), 10), Ok(()));
        assert_eq!(
            check_depth(&nested(11), 10),
            Err(TooDeep { limit: 10, line: 1 })
        );
        // 20 000 levels in 140 KB: refused, linearly.
        let deep = nested(20_000);
        assert!(deep.len() < 160_000);
        assert!(check_depth(&deep, 256).is_err());
        // Siblings do not add up.
        let wide = format!(
            "<robot>{}</robot>",
            "<link name='a'/><b></b>".repeat(10_000)
        );
        assert_eq!(check_depth(&wide, 2), Ok(()));
        assert!(check_depth(&wide, 1).is_err());
    }

    #[test]
    fn the_line_of_the_offending_tag_is_reported() {
        let text = "<?xml version='1.0'?>\n<robot>\n <link>\n  <visual>\n";
        assert_eq!(check_depth(text, 2), Err(TooDeep { limit: 2, line: 4 }));
    }

    #[test]
    fn comments_cdata_pis_and_attributes_hold_no_tags() {
        let hidden = "<a><b><c><d>";
        for text in [
            format!("<robot><!-- {hidden} --></robot>"),
            format!("<robot><![CDATA[{hidden}]]></robot>"),
            format!("<?pi {hidden} ?><robot/>"),
            format!("<robot name=\"{}\"></robot>", "x>y/>z'q"),
            format!("<robot name='{}'></robot>", "x>y\"/>"),
            format!("<!DOCTYPE robot [ <!ENTITY e '{hidden}'> <!-- ]> {hidden} --> ]><robot/>"),
        ] {
            assert_eq!(check_depth(&text, 1), Ok(()), "{text}");
        }
        // A `/` inside a quoted value does not make the tag self-closing.
        assert!(check_depth("<robot><link a='/>'></link></robot>", 1).is_err());
        // A self-closing tag with an attribute ending in '/' outside quotes.
        assert_eq!(check_depth("<robot><link name='x'/></robot>", 2), Ok(()));
    }

    #[test]
    fn malformed_text_does_not_panic() {
        for text in [
            "",
            "<",
            "<!--",
            "<![CDATA[",
            "<?",
            "<!DOCTYPE [",
            "</",
            "<a b='",
            "<a",
            "</a></a>",
            "\u{e9}<\u{e9}>",
        ] {
            assert_eq!(check_depth(text, 1), Ok(()), "{text:?}");
        }
        assert!(check_depth("<a><b>", 1).is_err());
    }
}
