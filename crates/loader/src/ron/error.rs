//! Errors of RON scene files.

use std::path::PathBuf;

/// Why a RON scene could not be read or written. Every message names the file, and for
/// syntax and value errors the line and column (1-based).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RonError {
    /// The text is not valid RON, or does not match the format (unknown field, missing
    /// field, wrong type, bad value).
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The file (or `<string>`).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was expected.
        message: String,
    },
    /// The file has no version or a version this crate does not read.
    #[error(
        "{file}: unsupported scene format version {version}: this Armature reads version {supported}"
    )]
    UnsupportedVersion {
        /// The file.
        file: String,
        /// The version found (`None`: the `version` field is missing).
        version: VersionFound,
        /// The version supported.
        supported: u32,
    },
    /// A value that parses but cannot be used (a shape with a negative radius, a joint
    /// that mimics an unknown joint, a matrix given together with a translation).
    #[error("{file}: node {node}: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// The node's path (`base/upper_arm`, or `#2` for an unnamed node).
        node: String,
        /// What is wrong.
        message: String,
    },
    /// A glTF file named by `Gltf(path:, …)` or `include:` could not be loaded.
    #[error("{file}: node {node}: cannot load glTF file {}: {source}", path.display())]
    Gltf {
        /// The RON file.
        file: String,
        /// The node's path.
        node: String,
        /// The glTF file, resolved.
        path: PathBuf,
        /// Why.
        #[source]
        source: Box<crate::LoadError>,
    },
    /// The RON file (or the output) could not be read or written.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        /// "read" or "write".
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The scene cannot be written as RON.
    #[error("cannot save the scene as RON: {0}")]
    Save(String),
}

/// The version a file declared.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VersionFound {
    /// No `version` field.
    Missing,
    /// This number.
    Number(u32),
}

impl std::fmt::Display for VersionFound {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            VersionFound::Missing => f.write_str("(missing: add `version: 1`)"),
            VersionFound::Number(n) => write!(f, "{n}"),
        }
    }
}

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
        other => other,
    }
}
