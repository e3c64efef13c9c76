//! The loader's error types: one variant per way a file can be rejected ([`LoadError`],
//! and the format-specific [`RonError`], [`UrdfError`] and `MjcfError` it wraps) or a scene cannot be
//! written ([`WriteError`]). They live together, apart from the format modules, because
//! they nest: a RON file that includes a glTF file reports the glTF file's [`LoadError`].
//!
//! Every message names what was wrong and where (the file, the glTF object by its JSON
//! path, the URI, the byte offset), so a person can find it in the file.

use std::path::PathBuf;

use armature_kinematics::KinematicsError;
use armature_scenegraph::SceneError;
use armature_scenegraph::camera::ProjectionError;
use armature_scenegraph::light::LightError;
use armature_scenegraph::mesh::MeshError;
use armature_scenegraph::shapes::ShapeError;

use crate::trust::{BudgetError, ReadError, TrustError};
#[cfg(feature = "urdf")]
use crate::xml_depth::TooDeep;

/// Why a file could not be loaded.
///
/// Loading never panics; every problem in the input is one of these. Problems that do not
/// stop the scene from loading (a missing texture, an unknown extension) are warnings in
/// [`Loaded::warnings`](crate::Loaded::warnings) instead.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// The file (or a buffer or image it names) could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file that could not be read.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file's extension names no format this loader reads.
    #[error(
        "unsupported file format {}: Armature reads .gltf, .glb, .ron, .urdf, .xacro, MJCF .xml and the mesh files .stl, .obj and .dae",
        quote_input(extension, QUOTED_INPUT_CHARS)
    )]
    UnsupportedFormat {
        /// The extension (without the dot), or an empty string when there is none.
        extension: String,
    },
    /// The path names a folder, not a file.
    #[error("{} is a folder, not a scene file: name a file in it (.gltf, .glb, .ron, .urdf, .xacro, .xml, .stl, .obj, .dae)", path.display())]
    IsAFolder {
        /// The folder.
        path: PathBuf,
    },
    /// The bytes are neither a binary glTF (`glTF` magic) nor a JSON object.
    #[error("not a glTF file: {reason}")]
    NotGltf {
        /// What was found instead.
        reason: String,
    },
    /// The glTF JSON is malformed or does not match the glTF schema.
    #[error("bad glTF JSON at line {line}, column {column}: {message}")]
    Json {
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// serde_json's description.
        message: String,
    },
    /// The asset declares a glTF version other than 2.x.
    #[error(
        "unsupported glTF version {}: only glTF 2.x is supported",
        quote_input(version, QUOTED_INPUT_CHARS)
    )]
    UnsupportedVersion {
        /// The `asset.version` string.
        version: String,
    },
    /// The file uses an extension listed in `extensionsRequired` that Armature cannot load.
    #[error("the file requires the extension {extension}, which Armature does not read: {reason}")]
    UnsupportedExtension {
        /// The extension's name.
        extension: String,
        /// Why it is not read ([`crate::gltf::extensions`]).
        reason: String,
    },
    /// A binary glTF container whose header or chunks are cut off or inconsistent.
    #[error("bad .glb container: {reason}")]
    Glb {
        /// What is wrong with the container.
        reason: String,
    },
    /// An index in the JSON points past the end of the array it refers to.
    #[error("index out of range at {path}: it refers to an object that does not exist")]
    IndexOutOfRange {
        /// The JSON path of the bad index, e.g. `meshes[0].primitives[0].material`.
        path: String,
    },
    /// The JSON breaks a rule of the glTF schema that was found while validating it.
    #[error("invalid glTF at {path}: {problem}")]
    Invalid {
        /// The JSON path of the problem.
        path: String,
        /// What is wrong there.
        problem: String,
    },
    /// A buffer's data is missing or shorter than its declared `byteLength`.
    #[error(
        "buffer {buffer} declares {declared} bytes but only {available} bytes of data are present"
    )]
    BufferTooShort {
        /// The buffer index.
        buffer: usize,
        /// `byteLength`.
        declared: u64,
        /// The bytes actually present.
        available: u64,
    },
    /// A buffer view or accessor reaches past the end of the data it reads.
    #[error(
        "{what} reaches past the end of its data: bytes {start}..{end} requested, {len} available"
    )]
    OutOfBounds {
        /// Which object, e.g. `bufferViews[3]` or `accessors[7]`.
        what: String,
        /// First byte requested.
        start: u64,
        /// One past the last byte requested.
        end: u64,
        /// Bytes available.
        len: u64,
    },
    /// A KHR_materials_variants variant asked for by name that the file does not have.
    #[error("no material variant {wanted:?}: {available}")]
    NoSuchVariant {
        /// The name asked for.
        wanted: String,
        /// What the file has.
        available: String,
    },
    /// An EXT_meshopt_compression buffer view that cannot be decoded (a bad extension
    /// object, a stream cut short or malformed, a size that does not match the view).
    #[error("bufferViews[{view}] (EXT_meshopt_compression): {reason}")]
    Meshopt {
        /// The buffer view's index.
        view: usize,
        /// What is wrong.
        reason: String,
    },
    /// An accessor cannot be read as what it is used for.
    #[error("bad accessor {accessor} ({usage}): {reason}")]
    BadAccessor {
        /// The accessor index.
        accessor: usize,
        /// What it is used for, e.g. `meshes[0].primitives[1].attributes.POSITION`.
        usage: String,
        /// What is wrong.
        reason: String,
    },
    /// A vertex index points past the last vertex of its primitive.
    #[error(
        "{primitive}: index {index} at position {at} is out of range, the primitive has {vertices} vertices"
    )]
    VertexIndexOutOfRange {
        /// The primitive, e.g. `meshes[2].primitives[0]`.
        primitive: String,
        /// The bad index value.
        index: u32,
        /// Where in the index list.
        at: usize,
        /// The number of vertices.
        vertices: usize,
    },
    /// A primitive's data is inconsistent (attribute lengths differ, no POSITION, …).
    #[error("{primitive}: {reason}")]
    BadPrimitive {
        /// The primitive, e.g. `meshes[2].primitives[0]`.
        primitive: String,
        /// What is wrong.
        reason: String,
    },
    /// A node is listed as a child of two nodes (or twice by one), which makes the
    /// hierarchy a graph instead of a tree.
    #[error("node {node} has two parents: it is a child of node {first} and of node {second}")]
    TwoParents {
        /// The node.
        node: usize,
        /// The first parent found.
        first: usize,
        /// The second parent found.
        second: usize,
    },
    /// Following `children` from a node leads back to it.
    #[error("the node hierarchy has a cycle through node {node}")]
    Cycle {
        /// A node on the cycle.
        node: usize,
    },
    /// A scene lists a node that is not a root (it has a parent), or lists it twice.
    #[error("scene {scene} lists node {node} as a root, but {reason}")]
    BadSceneRoot {
        /// The scene index.
        scene: usize,
        /// The node index.
        node: usize,
        /// Why it cannot be a root.
        reason: String,
    },
    /// A node's transform is unusable (NaN, zero quaternion, projective matrix).
    #[error("node {node} has an invalid transform: {reason}")]
    InvalidTransform {
        /// The node index.
        node: usize,
        /// What is wrong.
        reason: String,
        /// The scene graph's error, when the scene graph refused the transform.
        #[source]
        source: Option<SceneError>,
    },
    /// The requested scene does not exist.
    #[error("no scene {wanted}: the file has {available}")]
    NoSuchScene {
        /// What was asked for (an index or a quoted name).
        wanted: String,
        /// What the file has, e.g. `2 scenes ("a", "b")`.
        available: String,
    },
    /// An external URI that the trust rules refuse (absolute path, a scheme other than
    /// `data:`, or `..` leaving the root folder). See
    /// [`LoadOptions::allow_outside_root`](crate::LoadOptions::allow_outside_root).
    #[error("refused URI {}: {reason}", quote_input(uri, QUOTED_INPUT_CHARS))]
    UriRefused {
        /// The URI as written in the file.
        uri: String,
        /// Why it was refused.
        reason: String,
    },
    /// A URI that is not valid (bad percent-encoding, bad base64 in a data URI, …).
    #[error("bad URI {}: {reason}", quote_input(uri, QUOTED_INPUT_CHARS))]
    BadUri {
        /// The URI (data URIs shortened).
        uri: String,
        /// What is wrong.
        reason: String,
    },
    /// Loading from bytes, the file names an external resource but no folder was given
    /// to resolve it against.
    #[error(
        "the file refers to the external file {}, but it was loaded from bytes without a folder: use load() on the path, or LoadOptions::root",
        quote_input(uri, QUOTED_INPUT_CHARS)
    )]
    NoBaseFolder {
        /// The URI.
        uri: String,
    },
    /// A declared size exceeds a limit of [`Limits`](crate::Limits).
    #[error(
        "{what} is {size} {unit}, over the limit of {limit} (raise LoadOptions::limits to load it)"
    )]
    LimitExceeded {
        /// What was too large.
        what: String,
        /// Its size.
        size: u64,
        /// The limit.
        limit: u64,
        /// The unit of both numbers (`bytes`, `nodes`, `pixels`, …).
        unit: &'static str,
    },
    /// The load's memory budget
    /// ([`Limits::max_memory_bytes`](crate::Limits::max_memory_bytes)) would be
    /// exceeded; checked before the allocation.
    #[error(transparent)]
    Budget(#[from] BudgetError),
    /// A RON scene file could not be read (syntax, version, values, glTF references).
    #[error(transparent)]
    Ron(#[from] RonError),
    /// A URDF file could not be imported.
    #[cfg(feature = "urdf")]
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// A problem inside `file`, whose own message does not name it: what
    /// [`load`](crate::load) returns for such a problem (and a mesh file for a nested file
    /// it names). [`LoadError::cause`] is the problem itself.
    #[error("{}: {source}", file.display())]
    InFile {
        /// The file the problem is in (or the file that named the refused one).
        file: PathBuf,
        /// The problem.
        #[source]
        source: Box<LoadError>,
    },
    /// A xacro file could not be expanded (its message names the file and line).
    #[cfg(feature = "urdf")]
    #[error(transparent)]
    Xacro(#[from] XacroError),
    /// An MJCF model could not be loaded (boxed: it keeps the other variants small).
    #[cfg(feature = "mjcf")]
    #[error(transparent)]
    Mjcf(Box<MjcfError>),
}

#[cfg(feature = "mjcf")]
impl From<MjcfError> for LoadError {
    fn from(e: MjcfError) -> Self {
        LoadError::Mjcf(Box::new(e))
    }
}

/// Why an MJCF model could not be loaded, or a configuration not applied. Every message
/// is one line naming the file (and line) and the element.
#[cfg(feature = "mjcf")]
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

/// Shorthand for `Result<T, LoadError>`.
pub type Result<T, E = LoadError> = std::result::Result<T, E>;

impl From<TrustError> for LoadError {
    /// A refused reference is [`LoadError::UriRefused`], whatever the format.
    fn from(e: TrustError) -> Self {
        match e {
            TrustError::Bad { reference, reason } => LoadError::BadUri {
                uri: reference,
                reason,
            },
            TrustError::NoBaseFolder { reference } => LoadError::NoBaseFolder { uri: reference },
            other => LoadError::UriRefused {
                uri: other.reference().to_owned(),
                reason: match other {
                    TrustError::Refused { reason, .. } => reason,
                    e => e.to_string(),
                },
            },
        }
    }
}

impl From<ReadError> for LoadError {
    /// An unreadable file is [`LoadError::Io`], one over the size limit
    /// [`LoadError::LimitExceeded`].
    fn from(e: ReadError) -> Self {
        match e {
            ReadError::Io { path, source } => LoadError::Io { path, source },
            ReadError::TooLarge {
                what,
                path,
                size,
                limit,
            } => LoadError::LimitExceeded {
                what: format!("{what} {}", path.display()),
                size,
                limit,
                unit: "bytes",
            },
            e @ ReadError::NotAFile { .. } => LoadError::Io {
                path: e.path().to_owned(),
                source: std::io::Error::new(std::io::ErrorKind::InvalidInput, e.to_string()),
            },
        }
    }
}

impl LoadError {
    /// The problem itself: the error inside any [`LoadError::InFile`] (for matching on
    /// what went wrong, whichever file it is in).
    pub fn cause(&self) -> &LoadError {
        let mut e = self;
        while let LoadError::InFile { source, .. } = e {
            e = source;
        }
        e
    }

    /// The error naming `file`: as it is when its message names the file already, else
    /// wrapped in [`LoadError::InFile`].
    pub fn in_file(self, file: &std::path::Path) -> LoadError {
        if self.to_string().contains(&file.display().to_string()) {
            self
        } else {
            LoadError::InFile {
                file: file.to_owned(),
                source: Box::new(self),
            }
        }
    }

    /// An [`LoadError::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        LoadError::Io {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn limit(
        what: impl Into<String>,
        size: u64,
        limit: u64,
        unit: &'static str,
    ) -> Self {
        LoadError::LimitExceeded {
            what: what.into(),
            size,
            limit,
            unit,
        }
    }

    pub(crate) fn accessor(accessor: usize, usage: &str, reason: impl Into<String>) -> Self {
        LoadError::BadAccessor {
            accessor,
            usage: usage.to_owned(),
            reason: reason.into(),
        }
    }
}

/// Why a scene could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// EXT_meshopt_compression could not be written: meshoptimizer refused the data, or
    /// this build has no encoder (the `meshopt` cargo feature is off).
    #[error("cannot write EXT_meshopt_compression: {0}")]
    Meshopt(String),
    /// The output file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The output file's extension is neither `.gltf` nor `.glb`.
    #[error("cannot write {extension:?} files: use a .gltf or .glb file name")]
    UnsupportedFormat {
        /// The extension (without the dot).
        extension: String,
    },
    /// A mesh primitive is inconsistent (see `Primitive::validate`).
    #[error("mesh {} primitive {primitive}: {source}", .mesh.as_deref().map_or("(unnamed)".to_owned(), |n| format!("{n:?}")))]
    BadMesh {
        /// The mesh's name.
        mesh: Option<String>,
        /// The primitive's position in the mesh.
        primitive: usize,
        /// What is wrong.
        #[source]
        source: MeshError,
    },
    /// A texture could not be encoded as PNG.
    #[error("texture {} cannot be encoded: {reason}", .texture.as_deref().map_or("(unnamed)".to_owned(), |n| format!("{n:?}")))]
    Texture {
        /// The texture's name.
        texture: Option<String>,
        /// What went wrong.
        reason: String,
    },
    /// The binary data would exceed the 4 GiB that a .glb can hold.
    #[error(
        "the scene's binary data ({bytes} bytes) does not fit a .glb container (4 GiB at most)"
    )]
    TooLarge {
        /// The data's size.
        bytes: u64,
    },
}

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
        "{file}: unsupported scene format version {version}: this Armature reads versions 1 to {supported}"
    )]
    UnsupportedVersion {
        /// The file.
        file: String,
        /// The version found (`None`: the `version` field is missing).
        version: VersionFound,
        /// The newest version supported (every version from 1 up to it loads).
        supported: u32,
    },
    /// The file is not UTF-8 text.
    #[error("{file}: a RON scene file must be UTF-8 text: {source}")]
    NotUtf8 {
        /// The file (or `<bytes>`).
        file: String,
        /// Where the text stops being UTF-8.
        #[source]
        source: std::str::Utf8Error,
    },
    /// A value that parses but breaks a rule of the RON format (a joint without a name
    /// or mimicking an unknown joint, a matrix given together with a translation, a
    /// refused glTF path).
    #[error("{file}: node {node}: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// The node's path (`base/upper_arm`, or `#2` for an unnamed node).
        node: String,
        /// What is wrong.
        message: String,
    },
    /// An animation clip that cannot be bound to the file's nodes (an unknown node, a
    /// joint channel on a node without a movable joint, weights that do not fit the
    /// node's mesh, two channels for one property).
    #[error("{file}: animation {animation}: {message}")]
    Animation {
        /// The file.
        file: String,
        /// The clip's position and name (`0 "wave"`).
        animation: String,
        /// What is wrong, naming the channel.
        message: String,
    },
    /// The scene graph refused a node's transform or components (a non-unit quaternion,
    /// a projective matrix).
    #[error("{file}: node {node}: {source}")]
    Scene {
        /// The file.
        file: String,
        /// The node's path.
        node: String,
        /// The scene graph's error.
        #[source]
        source: SceneError,
    },
    /// A built-in shape with unusable dimensions (a negative radius, too few segments).
    #[error("{file}: node {node}: {source}")]
    Shape {
        /// The file.
        file: String,
        /// The node's path.
        node: String,
        /// What is wrong with the shape.
        #[source]
        source: ShapeError,
    },
    /// An inline mesh primitive is inconsistent (attribute lengths, indices out of range).
    #[error("{file}: node {node}: {source}")]
    Mesh {
        /// The file.
        file: String,
        /// The node's path (and the primitive's position).
        node: String,
        /// What is wrong with the primitive.
        #[source]
        source: MeshError,
    },
    /// A camera breaks a rule of [`Projection::validate`](armature_scenegraph::Projection::validate).
    #[error("{file}: node {node}: camera: {source}")]
    Camera {
        /// The file.
        file: String,
        /// The node's path.
        node: String,
        /// The broken rule.
        #[source]
        source: ProjectionError,
    },
    /// A light breaks a rule of [`Light::validate`](armature_scenegraph::Light::validate).
    #[error("{file}: node {node}: {source}")]
    Light {
        /// The file.
        file: String,
        /// The node's path.
        node: String,
        /// The broken rule.
        #[source]
        source: LightError,
    },
    /// A joint (or mimic relation) the kinematics refuse: a zero axis, bad limits, a
    /// position outside them, a mimic cycle.
    #[error("{file}: node {node}: {}", kinematics_message(source))]
    Kinematics {
        /// The file.
        file: String,
        /// The node's path (`(joints)` for a problem found once all joints exist).
        node: String,
        /// The kinematics' error.
        #[source]
        source: KinematicsError,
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
        source: Box<LoadError>,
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
    /// A path in the file that the trust rules refuse (absolute, `..` leaving the root,
    /// a link out of it, a URL). See
    /// [`LoadOptions::allow_outside_root`](crate::LoadOptions::allow_outside_root).
    #[error("{file}: node {node}: {source}")]
    Refused {
        /// The file.
        file: String,
        /// The node's path.
        node: String,
        /// The refused path and why.
        #[source]
        source: TrustError,
    },
    /// Building a node would exceed the load's memory budget.
    #[error("{file}: node {node}: {source}")]
    Budget {
        /// The file.
        file: String,
        /// The node's path.
        node: String,
        /// What needed how much of the budget.
        #[source]
        source: BudgetError,
    },
}

/// The kinematics' message for a joint a file defines, with an axis or a position
/// written as the messages write vectors, `(0, 0, 0)` (the kinematics' own messages
/// print them as Rust debug output, `[0.0, 0.0, 0.0]`).
fn kinematics_message(e: &KinematicsError) -> String {
    match e {
        KinematicsError::BadAxis {
            joint,
            axis: [x, y, z],
        } => format!(
            "joint {joint:?}: the axis ({x}, {y}, {z}) cannot be normalised (zero length or NaN)"
        ),
        KinematicsError::BadPosition {
            joint,
            values,
            reason,
        } => {
            let values: Vec<String> = values.iter().map(f32::to_string).collect();
            format!(
                "joint {joint:?}: position ({}) is not valid: {reason}",
                values.join(", ")
            )
        }
        other => other.to_string(),
    }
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

/// Why a URDF file could not be imported.
#[cfg(feature = "urdf")]
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    #[error("{file}: a URDF file must be UTF-8 text: {source}")]
    NotUtf8 {
        /// The file (or `<bytes>`).
        file: String,
        /// Where the text stops being UTF-8.
        #[source]
        source: std::str::Utf8Error,
    },
    /// The XML is malformed or does not follow the URDF schema. The message is the XML
    /// reader's, without the prefixes that name its error types (`custom: `,
    /// `ParseFloatError: `, …).
    #[error("{file}: not a valid URDF: {}", urdf_parse_message(source))]
    Parse {
        /// The file.
        file: String,
        /// urdf-rs's error.
        #[source]
        source: urdf_rs::UrdfError,
    },
    /// The links and joints do not form a tree.
    #[error("{file}: {message}")]
    Structure {
        /// The file.
        file: String,
        /// What is wrong (unknown link, two parents, cycle, no root).
        message: String,
    },
    /// A joint that URDF import cannot represent (a spherical joint, a mimic of a joint
    /// that does not exist).
    #[error("{file}: joint {}: {message}", quote_input(joint, QUOTED_INPUT_CHARS))]
    Joint {
        /// The file.
        file: String,
        /// The joint's name.
        joint: String,
        /// What is wrong.
        message: String,
    },
    /// A joint or mimic relation the kinematics refuse: a zero axis, bad limits, a mimic
    /// of a multi-DoF joint, a mimic cycle. The kinematics' message names the joint.
    #[error("{file}: {}", kinematics_message(source))]
    Kinematics {
        /// The file.
        file: String,
        /// The kinematics' error.
        #[source]
        source: KinematicsError,
    },
    /// The scene graph refused a link's node or component.
    #[error("{file}: link {}: {source}", quote_input(link, QUOTED_INPUT_CHARS))]
    Scene {
        /// The file.
        file: String,
        /// The link's name.
        link: String,
        /// The scene graph's error.
        #[source]
        source: SceneError,
    },
    /// The file is over the size limit or not a regular file.
    #[error(transparent)]
    Read(ReadError),
    /// The XML nests elements deeper than
    /// [`Limits::max_xml_depth`](crate::Limits::max_xml_depth) (checked before parsing:
    /// the XML parser recurses once per level).
    #[error("{file}: {source}")]
    TooDeep {
        /// The file.
        file: String,
        /// The depth limit and where it was reached.
        #[source]
        source: TooDeep,
    },
    /// A mesh file a link names was refused by the trust rules, is over a limit, or
    /// would exceed the memory budget. (A mesh that is missing or in an unsupported
    /// format is a warning instead.)
    #[error(
        "{file}: link {}: mesh {}: {source}",
        quote_input(link, QUOTED_INPUT_CHARS),
        quote_input(mesh, QUOTED_INPUT_CHARS)
    )]
    Mesh {
        /// The file.
        file: String,
        /// The link's name.
        link: String,
        /// The mesh's file name, as written.
        mesh: String,
        /// Why.
        #[source]
        source: Box<LoadError>,
    },
    /// Building a link's node or geometry would exceed the load's memory budget.
    #[error("{file}: link {}: {source}", quote_input(link, QUOTED_INPUT_CHARS))]
    Budget {
        /// The file.
        file: String,
        /// The link's name.
        link: String,
        /// What needed how much of the budget.
        #[source]
        source: BudgetError,
    },
}

/// urdf-rs's message for a parse error, on one line and without the prefixes its XML
/// reader (serde-xml-rs) puts before the message of each of its error variants: they
/// name Rust error types (`custom: unknown variant …`, `ParseFloatError: invalid float
/// literal`), which tell a user nothing.
#[cfg(feature = "urdf")]
fn urdf_parse_message(e: &urdf_rs::UrdfError) -> String {
    /// serde-xml-rs's prefixes, and what (if anything) says the same in words.
    const PREFIXES: &[(&str, &str)] = &[
        ("custom: ", ""),
        ("IO error: ", ""),
        ("FromUtf8Error: ", "the text is not UTF-8: "),
        ("ParseIntError: ", "a value is not an integer: "),
        ("ParseFloatError: ", "a value is not a number: "),
        ("ParseBoolError: ", "a value is not true or false: "),
        ("Syntax: ", "XML syntax: "),
        ("Writer: ", ""),
    ];
    let text = e.to_string();
    let mut rest = text.trim();
    let mut out = String::new();
    // The prefixes can nest (a custom error wrapping another error's text).
    while let Some((prefix, words)) = PREFIXES.iter().find(|(p, _)| rest.starts_with(p)) {
        rest = rest[prefix.len()..].trim_start();
        if !out.ends_with(words) {
            out.push_str(words);
        }
    }
    out.push_str(rest);
    out.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(feature = "urdf")]
impl From<ReadError> for UrdfError {
    /// An unreadable file is [`UrdfError::Io`], one over the limit [`UrdfError::Read`].
    fn from(e: ReadError) -> Self {
        match e {
            ReadError::Io { path, source } => UrdfError::Io { path, source },
            other => UrdfError::Read(other),
        }
    }
}

/// The most characters of a file's text an error message quotes.
pub(crate) const QUOTED_INPUT_CHARS: usize = 80;

/// `text` quoted as `{:?}` does, but at most `max_chars` characters of it (then `…` and
/// the length of the whole): a message never echoes a 100 MB line or a run of NUL bytes
/// back whole.
pub(crate) fn quote_input(text: &str, max_chars: usize) -> String {
    match text.char_indices().nth(max_chars) {
        None => format!("{text:?}"),
        Some((cut, _)) => format!("{:?}… ({} bytes)", &text[..cut], text.len()),
    }
}

/// A dependency's message on one line: line breaks, tabs and other control characters
/// (which XML and OBJ parsers copy from the file) become spaces, runs of spaces one, and
/// the whole is cut after 240 characters. A refusal is one line.
#[cfg_attr(not(feature = "mesh-files"), allow(dead_code))]
pub(crate) fn one_line(message: &str) -> String {
    const MOST: usize = 240;
    let mut out = String::with_capacity(message.len().min(MOST + 4));
    let mut space = false;
    for (n, c) in message.chars().enumerate() {
        if n >= MOST {
            out.push('…');
            break;
        }
        if c.is_whitespace() || c.is_control() {
            if !space && !out.is_empty() {
                out.push(' ');
            }
            space = true;
        } else {
            out.push(c);
            space = false;
        }
    }
    out.truncate(out.trim_end().len());
    out
}

/// Why a xacro file could not be expanded: the file and line of the element being
/// processed, and what went wrong (naming the property, macro or argument involved,
/// and the macro being expanded). Also `crate::xacro::XacroError`.
#[cfg(feature = "urdf")]
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}:{line}: {message}", file.display())]
pub struct XacroError {
    /// The xacro (or included) file.
    pub file: PathBuf,
    /// The 1-based line of the element (0 when unknown).
    pub line: u32,
    /// What is wrong.
    pub message: String,
}

#[cfg(test)]
mod quote_tests {
    use super::quote_input;

    /// Found by the `load_collada` fuzz target: an XML error quoting the file across a
    /// line break made a two-line refusal.
    #[test]
    fn dependency_messages_are_put_on_one_line() {
        use super::one_line;
        let xml = "ill-formed document: expected `</up_axis>`, but `</up_\">s>\n    <polylist count=\"1\">` was found";
        let line = one_line(xml);
        assert!(!line.contains('\n'), "{line}");
        assert_eq!(
            line,
            "ill-formed document: expected `</up_axis>`, but `</up_\">s> <polylist count=\"1\">` was found"
        );
        assert_eq!(one_line("a\0\0\tb\r\n"), "a b");
        assert_eq!(one_line(&"x".repeat(1000)).chars().count(), 241);
    }

    #[test]
    fn quotes_short_text_whole_and_long_text_cut() {
        assert_eq!(quote_input("joint_1", 80), "\"joint_1\"");
        assert_eq!(quote_input(&"x".repeat(100), 4), "\"xxxx\"… (100 bytes)");
        // Cut on a character boundary.
        assert_eq!(quote_input("ééé", 2), "\"éé\"… (6 bytes)");
        let nul = "\0".repeat(1 << 20);
        assert!(quote_input(&nul, 80).len() < 600);
    }
}
