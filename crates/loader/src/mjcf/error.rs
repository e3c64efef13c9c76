//! [`MjcfError`]: why an MJCF model could not be loaded or posed.

use crate::trust::{BudgetError, TrustError};

/// Why an MJCF model could not be loaded, or a configuration not applied. Every message
/// is one line naming the file (and line) and the element.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MjcfError {
    /// The file, or an element in it, is not valid MJCF (or not what MuJoCo accepts):
    /// malformed XML, an unknown joint type, a quaternion of three numbers, a missing
    /// or cyclic include, an unknown class, …
    #[error("{file}:{line}: {element}: {message}")]
    Invalid {
        /// The file, as named to the loader (an included file by its path).
        file: String,
        /// The 1-based line of the element (0 when unknown).
        line: usize,
        /// The element, e.g. `<joint name="hip">`.
        element: String,
        /// What is wrong.
        message: String,
    },
    /// A file the model names (an include, a mesh) is refused by the trust rules.
    #[error("{file}:{line}: {element}: {source}")]
    Refused {
        /// The file naming it.
        file: String,
        /// The line of the element.
        line: usize,
        /// The element naming the file.
        element: String,
        /// The trust rule that refused it.
        source: Box<TrustError>,
    },
    /// The load's memory budget would be exceeded.
    #[error("{file}: {source}")]
    Budget {
        /// The model file.
        file: String,
        /// What did not fit.
        source: BudgetError,
    },
    /// A configuration that does not fit the model (`set_qpos`, `keyframe`).
    #[error("{0}")]
    Pose(String),
    /// The scene holds no MJCF model (it was not loaded from MJCF).
    #[error("the scene was not loaded from an MJCF model (no MjcfModel on a root node)")]
    NoModel,
}
