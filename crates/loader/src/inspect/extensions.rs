//! The glTF extensions a file uses and requires (`"extensions_used"` and
//! `"extensions_required"` in `--json`; two lines of the tree). Each entry is
//! `{"name", "supported", "status", "reason"}`: `status` is `"read"`, `"ignored"` (used,
//! not read: the file loads without its data) or `"unreadable"` (required, not read: such a
//! file fails to load, so a loaded file shows it only where a caller inspects what it would
//! refuse), from [`crate::gltf::extensions`]; `reason` says why it is not read (`null`
//! when it is); `supported` is `status == "read"`. Formats other than glTF have no
//! extensions: both lists are empty.

use std::fmt::Write as _;

use crate::Loaded;
use crate::gltf::extensions::{self, Status};
use serde_json::{Value, json};

/// One extension of a file, as the inspect document lists it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExtensionEntry {
    /// The extension's name.
    pub name: String,
    /// What it means for this file's load.
    pub status: Status,
    /// Why it is not read (`None` when it is).
    pub reason: Option<&'static str>,
}

/// The extensions used and required, each with what the load did with it.
pub fn lists(loaded: &Loaded) -> [Vec<ExtensionEntry>; 2] {
    let Some(g) = &loaded.gltf else {
        return [Vec::new(), Vec::new()];
    };
    let entry = |name: &String| {
        let (status, reason) =
            extensions::status(name, g.extensions_required.iter().any(|r| r == name));
        ExtensionEntry {
            name: name.clone(),
            status,
            reason,
        }
    };
    [
        g.extensions_used.iter().map(entry).collect(),
        g.extensions_required.iter().map(entry).collect(),
    ]
}

fn to_json(list: &[ExtensionEntry]) -> Value {
    Value::Array(
        list.iter()
            .map(|e| {
                json!({
                    "name": e.name,
                    "supported": e.status == Status::Read,
                    "status": e.status.as_str(),
                    "reason": e.reason,
                })
            })
            .collect(),
    )
}

/// `(extensions_used, extensions_required)` as JSON arrays.
pub fn json_pair(loaded: &Loaded) -> (Value, Value) {
    let [used, required] = lists(loaded);
    (to_json(&used), to_json(&required))
}

/// The tree's `extensions used: …` and `extensions required: …` lines (nothing for a
/// file that uses none): `NAME (read)`, `NAME (ignored: REASON)`.
pub fn describe(s: &mut String, loaded: &Loaded) {
    let [used, required] = lists(loaded);
    if used.is_empty() && required.is_empty() {
        return;
    }
    for (what, list) in [("used", used), ("required", required)] {
        let names: Vec<String> = list
            .iter()
            .map(|e| match e.reason {
                None => format!("{} ({})", e.name, e.status),
                Some(why) => format!("{} ({}: {why})", e.name, e.status),
            })
            .collect();
        let _ = writeln!(
            s,
            "extensions {what}: {}",
            if names.is_empty() {
                "none".to_owned()
            } else {
                names.join("; ")
            }
        );
    }
}

/// The `"variants"` array: the file's KHR_materials_variants, each
/// `{"name", "active"}` (`active`: the variant the scene shows now); empty without any.
pub fn variants_json(loaded: &Loaded) -> Value {
    let Some(v) = loaded.gltf.as_ref().and_then(|g| g.variants.as_ref()) else {
        return Value::Array(Vec::new());
    };
    Value::Array(
        v.names
            .iter()
            .enumerate()
            .map(|(i, n)| json!({"name": n, "active": v.active == Some(i)}))
            .collect(),
    )
}

/// The tree's `material variants: …` line (nothing for a file without any).
pub fn describe_variants(s: &mut String, loaded: &Loaded) {
    let Some(v) = loaded.gltf.as_ref().and_then(|g| g.variants.as_ref()) else {
        return;
    };
    let names: Vec<String> = v
        .names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            if v.active == Some(i) {
                format!("{n:?} (shown)")
            } else {
                format!("{n:?}")
            }
        })
        .collect();
    let _ = writeln!(s, "material variants: {}", names.join(", "));
}
