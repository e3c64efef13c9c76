//! The glTF extensions a file uses and requires (`"extensions_used"` and
//! `"extensions_required"` in `--json`, each entry `{"name", "supported"}`; two lines of
//! the tree). `supported` means Armature reads the extension's data or may safely ignore
//! it ([`SUPPORTED_EXTENSIONS`](crate::gltf::document::SUPPORTED_EXTENSIONS));
//! a file requiring an unsupported one does not load at all. Formats other than glTF have
//! no extensions: both lists are empty.

use std::fmt::Write as _;

use crate::Loaded;
use crate::gltf::summary::GltfSummary;
use serde_json::{Value, json};

/// The extensions used and required, each with whether Armature supports it.
pub fn lists(loaded: &Loaded) -> [Vec<(String, bool)>; 2] {
    let with_support = |names: &[String]| -> Vec<(String, bool)> {
        names
            .iter()
            .map(|n| (n.clone(), GltfSummary::is_supported(n)))
            .collect()
    };
    match &loaded.gltf {
        Some(g) => [
            with_support(&g.extensions_used),
            with_support(&g.extensions_required),
        ],
        None => [Vec::new(), Vec::new()],
    }
}

fn to_json(list: &[(String, bool)]) -> Value {
    Value::Array(
        list.iter()
            .map(|(name, supported)| json!({"name": name, "supported": supported}))
            .collect(),
    )
}

/// `(extensions_used, extensions_required)` as JSON arrays.
pub fn json_pair(loaded: &Loaded) -> (Value, Value) {
    let [used, required] = lists(loaded);
    (to_json(&used), to_json(&required))
}

/// The tree's `extensions used: …` and `extensions required: …` lines (nothing for a
/// file that uses none).
pub fn describe(s: &mut String, loaded: &Loaded) {
    let [used, required] = lists(loaded);
    if used.is_empty() && required.is_empty() {
        return;
    }
    for (what, list) in [("used", used), ("required", required)] {
        let names: Vec<String> = list
            .iter()
            .map(|(n, ok)| format!("{n} ({})", if *ok { "supported" } else { "not supported" }))
            .collect();
        let _ = writeln!(
            s,
            "extensions {what}: {}",
            if names.is_empty() {
                "none".to_owned()
            } else {
                names.join(", ")
            }
        );
    }
}
