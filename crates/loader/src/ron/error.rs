//! Turning the `ron` crate's errors into [`RonError`]s (the type lives with the loader's
//! other errors).

pub use crate::error::{RonError, VersionFound};

/// Turns ron's error into [`RonError::Syntax`] with friendlier wording for the common
/// mistakes.
pub(crate) fn syntax(file: &str, e: ::ron::error::SpannedError) -> RonError {
    use ::ron::Error as E;
    let outer_name = |o: &Option<String>| match o.as_deref() {
        Some(o) => format!(" in {}", friendly(o)),
        None => String::new(),
    };
    let list = |names: &[&str]| {
        names
            .iter()
            .map(|n| format!("{n:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let message = match &e.code {
        E::NoSuchStructField {
            expected,
            found,
            outer,
        } => {
            format!(
                "unknown field {found:?}{}, expected one of {}",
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
                "unknown variant {found:?}{}, expected one of {}",
                outer_name(outer),
                list(expected)
            )
        }
        other => other.to_string(),
    };
    RonError::Syntax {
        file: file.to_owned(),
        line: e.span.start.line,
        column: e.span.start.col,
        message,
    }
}

fn friendly(rust_name: &str) -> &str {
    match rust_name {
        "SceneFile" => "the scene",
        "NodeDef" => "a node",
        "MaterialDef" => "a material",
        "JointDef" => "a joint",
        "MimicDef" => "a mimic relation",
        "PrimitiveDef" => "a primitive",
        "MeshDef" => "a mesh",
        "CameraDef" => "a camera",
        "LightDef" => "a light",
        "Rotation" | "RawRotation" => "a rotation",
        "AnimationDef" => "an animation",
        "ChannelDef" => "an animation channel",
        other => other,
    }
}
