//! Turning the `ron` crate's errors into [`RonError`]s (the type lives with the loader's
//! other errors).
//!
//! The `ron` crate and serde word their errors in Rust's terms: the Rust names of the
//! serde types the format is read into (``Expected opening `(` for struct `NodeDef` ``,
//! ``Expected struct `SceneFile` but found `Scene` ``, `data did not match any variant of
//! untagged enum PositionDef`), and Rust API paths (`ron::Options::recursion_limit`).
//! [`syntax`] rewords every message in the format's own vocabulary (`a node`, `the scene
//! file`, see [the format reference](crate::ron::format_reference)); what is accepted does not change.

pub use crate::error::{RonError, VersionFound};

/// Turns ron's error into [`RonError::Syntax`], worded in the format's vocabulary, with
/// the line and column where ron found it.
pub(crate) fn syntax(file: &str, e: ::ron::error::SpannedError) -> RonError {
    RonError::Syntax {
        file: file.to_owned(),
        line: e.span.start.line,
        column: e.span.start.col,
        message: message(&e.code),
    }
}

/// ron's error in the format's words.
fn message(code: &::ron::Error) -> String {
    use ::ron::Error as E;
    // What the file wrote, quoted (at most 80 characters of it).
    let q = |found: &str| crate::error::quote_input(found, crate::error::QUOTED_INPUT_CHARS);
    let outer_name = |o: &Option<String>| match o.as_deref() {
        Some(o) => format!(" in {}", noun(o)),
        None => String::new(),
    };
    let list = |names: &[&str]| {
        names
            .iter()
            .map(|n| format!("{n:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match code {
        E::NoSuchStructField {
            expected,
            found,
            outer,
        } => {
            format!(
                "unknown field {}{}, expected one of {}",
                q(found),
                outer_name(outer),
                list(expected)
            )
        }
        E::MissingStructField { field, outer } => {
            format!("missing field {field:?}{}", outer_name(outer))
        }
        E::DuplicateStructField { field, outer } => {
            format!("field {field:?} given twice{}", outer_name(outer))
        }
        E::NoSuchEnumVariant {
            expected,
            found,
            outer,
        } => {
            format!(
                "unknown variant {}{}, expected one of {}",
                q(found),
                outer_name(outer),
                list(expected)
            )
        }
        // The name before a `(` is the Rust type's name when given at all; the format
        // writes its structures without one.
        E::ExpectedDifferentStructName { expected, found } => format!(
            "unexpected name `{}` before the `(` of {}: the format writes it without a name, as `(…)`",
            crate::error::quote_input(found, crate::error::QUOTED_INPUT_CHARS).trim_matches('"'),
            noun(expected)
        ),
        E::ExpectedNamedStructLike("") => "expected opening `(`, with no name before it".to_owned(),
        E::ExpectedNamedStructLike(name) => format!("expected opening `(` for {}", noun(name)),
        E::ExpectedStructName(name) => {
            format!("expected a name before the `(` of {}", noun(name))
        }
        E::ExpectedStructLikeEnd => "expected closing `)`".to_owned(),
        E::SuggestRawIdentifier(found) => format!("expected a name but found {}", q(found)),
        E::InvalidIdentifier(found) => format!("{} is not a valid name", q(found)),
        E::ExceededRecursionLimit => "the file nests values too deeply for the RON reader \
             (deep node hierarchies can be written flat, each top-level node naming its \
             `parent`)"
            .to_owned(),
        E::UnclosedLineComment => "unclosed line comment".to_owned(),
        E::ExpectedRawValue => "expected a value".to_owned(),
        E::InvalidValueForType { expected, found } => {
            format!(
                "expected {} but found {}",
                serde_words(expected),
                cut(found)
            )
        }
        E::ExpectedDifferentLength { expected, found } => {
            let found = match found {
                0 => "no elements".to_owned(),
                1 => "one element".to_owned(),
                n => format!("{n} elements"),
            };
            format!("expected {} but found {found}", serde_words(expected))
        }
        // serde's messages, and the format's own (a bad quaternion, bad keyframes),
        // which are sentences already.
        E::Message(m) => cut(&serde_words(m)),
        // ron's messages without names in them (`Expected comma`).
        other => lowercase_first(&other.to_string()),
    }
}

/// `text` cut after 160 characters (then `…`): serde's and ron's descriptions of what
/// was found quote the file's strings whole.
fn cut(text: &str) -> String {
    const MOST: usize = 160;
    match text.char_indices().nth(MOST) {
        None => text.to_owned(),
        Some((at, _)) => format!("{}…", &text[..at]),
    }
}

/// The format's noun (with its article) for the Rust name of one of its serde types, as
/// ron and serde name them in messages; a name that is not one of them (there is none
/// today) is quoted as it is.
fn noun(rust_name: &str) -> String {
    let rust_name = rust_name.trim_start_matches("r#");
    match rust_name {
        "SceneFile" | "VersionProbe" => "the scene file",
        "NodeDef" => "a node",
        "MeshDef" => "a mesh",
        "PartDef" => "a mesh part",
        "PrimitiveDef" => "a primitive",
        "GltfMeshKey" => "a glTF mesh (its name or index)",
        "MaterialDef" => "a material",
        "AlphaDef" => "an alpha mode",
        "CameraDef" => "a camera",
        "LightDef" => "a light",
        "JointDef" => "a joint",
        "JointType" => "a joint type",
        "MimicDef" => "a mimic relation",
        "PositionDef" => "a joint position",
        "Rotation" | "RawRotation" => "a rotation",
        "EulerOrder" => "an Euler angle order",
        "V3" => "a vector (x, y, z)",
        "AnimationDef" => "an animation",
        "ChannelDef" | "RawChannel" => "an animation channel",
        "NodeRefDef" => "a channel's node (a name, a path or a position)",
        "PropertyDef" => "a channel's property",
        "InterpolationDef" => "an interpolation",
        "KeyValue" => "a key value",
        other => return format!("`{other}`"),
    }
    .to_owned()
}

/// serde's wording of what was expected, in the format's words: `struct NodeDef` is `a
/// node`, `tuple variant RawRotation::Quat with 4 elements` is ```Quat(…)` with 4
/// elements``, `data did not match any variant of untagged enum PositionDef` says what
/// the value may be, and a remaining Rust type name of the format is its noun.
fn serde_words(text: &str) -> String {
    if let Some(name) = text
        .strip_prefix("data did not match any variant of untagged enum ")
        .map(str::trim)
    {
        return match name {
            "PositionDef" => "a joint position is a number or a list of numbers".to_owned(),
            "GltfMeshKey" => {
                "a glTF mesh is named by its name (a string) or its index (a number)".to_owned()
            }
            "NodeRefDef" => "a channel's node is a name or path (a string) or a position in the file (a whole number)".to_owned(),
            other => format!("the value is none of the forms {} can take", noun(other)),
        };
    }
    // Word by word: a serde phrase (`struct X`, `enum X`, `tuple struct X`, `unit struct
    // X`, `struct variant X::V`, `tuple variant X::V`, `newtype variant X::V`) becomes
    // the noun of X or the variant as written in a file; a bare Rust name of the format
    // becomes its noun.
    let words: Vec<&str> = text.split(' ').collect();
    let mut out: Vec<String> = Vec::with_capacity(words.len());
    let mut i = 0;
    while i < words.len() {
        let w = words[i];
        let next = words.get(i + 1).copied();
        let after = words.get(i + 2).copied();
        // `tuple struct X`, `unit struct X`, `struct variant X::V`, …
        let (kind_len, name) = match (w, next, after) {
            ("tuple" | "unit" | "newtype", Some("struct" | "variant"), Some(n)) => (2, Some(n)),
            ("struct", Some("variant"), Some(n)) => (2, Some(n)),
            ("struct" | "enum", Some(n), _) => (1, Some(n)),
            _ => (0, None),
        };
        if let Some(name) = name {
            let (bare, tail) = split_punctuation(name);
            if let Some((ty, variant)) = bare.split_once("::") {
                if is_format_type(ty) {
                    out.push(format!("`{variant}(…)`{tail}"));
                    i += kind_len + 1;
                    continue;
                }
            } else if is_format_type(bare) {
                out.push(format!("{}{tail}", noun(bare)));
                i += kind_len + 1;
                continue;
            }
        }
        let (bare, tail) = split_punctuation(w);
        let bare_name = bare.trim_matches('`');
        if is_format_type(bare_name) && !is_also_a_word_of_the_format(bare_name) {
            out.push(format!("{}{tail}", noun(bare_name)));
        } else {
            out.push(w.to_owned());
        }
        i += 1;
    }
    out.join(" ")
}

/// A word without the punctuation that ends it (`NodeDef,` is `NodeDef` and `,`).
fn split_punctuation(word: &str) -> (&str, &str) {
    let end = word.trim_end_matches([',', '.', ';', ':', ')']).len();
    word.split_at(end)
}

/// Whether `name` is the Rust name of one of the format's serde types.
fn is_format_type(name: &str) -> bool {
    !noun(name).starts_with('`')
}

/// Rust type names that are also written in files (`Rotation` is a channel property),
/// so that they are only translated where serde says they are a type (`enum Rotation`).
fn is_also_a_word_of_the_format(name: &str) -> bool {
    name == "Rotation"
}

/// `Expected …` as `expected …`, like the loader's other messages (which start lower
/// case after the `file:line:column: ` prefix).
fn lowercase_first(s: &str) -> String {
    let word = s.split(' ').next().unwrap_or_default();
    let mut chars = word.chars();
    // Only a capitalised word, not an acronym or a name (`URDF`, `NaN`).
    let capitalised = chars.next().is_some_and(|c| c.is_ascii_uppercase())
        && chars.clone().next().is_some()
        && chars.all(|c| c.is_ascii_lowercase());
    if capitalised {
        let mut out = s.to_owned();
        out[..1].make_ascii_lowercase();
        out
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_phrases_become_the_format_s_words() {
        assert_eq!(serde_words("struct NodeDef"), "a node");
        assert_eq!(
            serde_words("tuple variant RawRotation::Quat with 4 elements"),
            "`Quat(…)` with 4 elements"
        );
        assert_eq!(
            serde_words("invalid type: integer `3`, expected struct MimicDef"),
            "invalid type: integer `3`, expected a mimic relation"
        );
        assert_eq!(serde_words("a tuple of size 3"), "a tuple of size 3");
        // `Rotation` is also a channel property, written in files.
        assert_eq!(
            serde_words("expected one of `Translation`, `Rotation`"),
            "expected one of `Translation`, `Rotation`"
        );
        assert_eq!(serde_words("enum Rotation"), "a rotation");
    }

    #[test]
    fn only_capitalised_words_are_lowercased() {
        assert_eq!(lowercase_first("Expected comma"), "expected comma");
        assert_eq!(lowercase_first("NaN is not allowed"), "NaN is not allowed");
        assert_eq!(lowercase_first("(1, 2) is bad"), "(1, 2) is bad");
    }
}
