//! Options for loading: which scene, where external files may come from, size limits.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;

/// Which of a file's scenes to load.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum SceneSelection {
    /// The file's default scene: glTF's `scene` property, else scene 0. A file without
    /// scenes loads every root node.
    #[default]
    Default,
    /// The scene at this index.
    Index(usize),
    /// The first scene with this name.
    Name(String),
}

impl SceneSelection {
    /// Parses a command-line value: a number selects by index, anything else by name.
    ///
    /// ```
    /// use armature_loader::SceneSelection;
    /// assert_eq!(SceneSelection::parse("1"), SceneSelection::Index(1));
    /// assert_eq!(SceneSelection::parse("Lobby"), SceneSelection::Name("Lobby".into()));
    /// ```
    pub fn parse(s: &str) -> Self {
        match s.parse::<usize>() {
            Ok(i) => SceneSelection::Index(i),
            Err(_) => SceneSelection::Name(s.to_owned()),
        }
    }
}

/// How the COLLADA meshes of a URDF (or xacro) robot are turned, when they declare an up
/// axis (`<up_axis>`) other than URDF's z: the CLI's `--collada-up-axis rviz|honor`.
/// Both keep the file's `<unit>` scale; a mesh file opened on its own always honours
/// both (glTF's y-up, metres).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColladaUpAxis {
    /// Ignore the declared up axis and draw the raw coordinates, as RViz does (its mesh
    /// loader drops the root rotation since 1.13.23): what robot descriptions are checked
    /// against, and so what most of them need (the Kinova Mico meshes declare `Y_UP`
    /// precisely because RViz ignores it, kinova-ros#49).
    #[default]
    Rviz,
    /// Turn each mesh from its declared up axis to z-up, as the COLLADA specification,
    /// OpenSceneGraph (gepetto-viewer) and Blender do: what meshes exported y-up without
    /// that in mind need (example-robot-data's iCub).
    Honor,
}

impl std::str::FromStr for ColladaUpAxis {
    type Err = String;

    /// `rviz` or `honor` (the CLI's `--collada-up-axis` values); anything else is an
    /// error naming both.
    ///
    /// ```
    /// use armature_loader::ColladaUpAxis;
    /// assert_eq!("honor".parse::<ColladaUpAxis>(), Ok(ColladaUpAxis::Honor));
    /// assert!("z".parse::<ColladaUpAxis>().unwrap_err().contains("rviz or honor"));
    /// ```
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "rviz" => Ok(ColladaUpAxis::Rviz),
            "honor" => Ok(ColladaUpAxis::Honor),
            _ => Err(format!(
                "the COLLADA up-axis policy is rviz or honor (as --collada-up-axis), not {s:?}"
            )),
        }
    }
}

/// Upper bounds on what a file may make the loader allocate. Every declared size is
/// checked against these (and against the data actually present) before anything is
/// allocated, so a small hostile file cannot make the loader allocate gigabytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest file read, in every format: the file itself, each glTF buffer or image,
    /// each URDF mesh (STL, glTF). Checked from the file's size before it is read.
    pub max_file_bytes: u64,
    /// Largest single buffer (`byteLength`).
    pub max_buffer_bytes: u64,
    /// Largest sum of all buffers' `byteLength`.
    pub max_total_buffer_bytes: u64,
    /// Most nodes a file may have.
    pub max_nodes: usize,
    /// Largest image side, in pixels.
    pub max_image_dimension: u32,
    /// Most pixels of one image (width × height).
    pub max_image_pixels: u64,
    /// The memory budget of one load, in bytes: everything the file (and the files it
    /// names) makes Armature allocate — vertices and indices of shapes and meshes,
    /// instanced copies, nodes — is charged against it before it is allocated.
    pub max_memory_bytes: u64,
    /// Deepest XML element nesting of a URDF file (checked before it is parsed).
    pub max_xml_depth: usize,
}

/// The share of the process's address-space limit (`RLIMIT_AS`, `ulimit -v`) the default
/// memory budget may take: the rest is the program's own, the allocator's and the
/// transient parses' (a load that would pass the limit is refused, not aborted).
pub const ADDRESS_SPACE_SHARE: f64 = 0.6;

/// The process's soft address-space limit in bytes (`RLIMIT_AS`, set by `ulimit -v`), or
/// `None` when there is none or it is not known (read from `/proc/self/limits` on Linux).
pub fn address_space_limit() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    parse_address_space_limit(&limits)
}

/// The soft limit of the `Max address space` line of a `/proc/self/limits` text.
fn parse_address_space_limit(limits: &str) -> Option<u64> {
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft = line["Max address space".len()..]
        .split_whitespace()
        .next()?;
    soft.parse().ok()
}

/// [`ADDRESS_SPACE_SHARE`] of the address-space limit, when there is one.
pub fn address_space_budget() -> Option<u64> {
    address_space_limit().map(|l| (l as f64 * ADDRESS_SPACE_SHARE) as u64)
}

impl Default for Limits {
    /// 1 GiB files and buffers, 2 GiB of buffers in all, 16 million nodes, images up to
    /// 16384 pixels a side and 64 megapixels, a 2 GiB memory budget (at most
    /// [`ADDRESS_SPACE_SHARE`] of the process's address-space limit, when it has one:
    /// [`address_space_budget`]), XML nested 256 levels deep.
    fn default() -> Self {
        Limits {
            max_file_bytes: 1 << 30,
            max_buffer_bytes: 1 << 30,
            max_total_buffer_bytes: 2 << 30,
            max_nodes: 1 << 24,
            max_image_dimension: 16_384,
            max_image_pixels: 64 << 20,
            max_memory_bytes: address_space_budget().map_or(2 << 30, |b| b.min(2 << 30)),
            max_xml_depth: 256,
        }
    }
}

/// How to load a file.
///
/// The defaults are safe for files from untrusted sources: every file a load opens
/// (glTF buffers and images, RON meshes and includes, URDF meshes) must resolve, links
/// followed, inside the trust root — the loaded file's folder, or for a URDF its package
/// (the nearest folder above it holding a `package.xml`) — or inside a folder the user
/// named ([`LoadOptions::package_paths`], `ROS_PACKAGE_PATH`); no network access ever
/// happens; sizes are limited by [`Limits`].
///
/// ```
/// use armature_loader::{LoadOptions, SceneSelection};
/// let opts = LoadOptions::default().with_scene(SceneSelection::Index(1));
/// assert!(!opts.allow_outside_root);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Which scene to load.
    pub scene: SceneSelection,
    /// The trust root: the folder every file the load opens must stay inside. `None`:
    /// the folder of the loaded file (for a URDF, its package: the nearest folder above
    /// it holding a `package.xml`, else its folder).
    /// When loading from bytes it is also the folder relative URIs resolve against (the
    /// base folder passed to [`load_bytes`](crate::load_bytes) takes precedence for that).
    pub root: Option<PathBuf>,
    /// Lift the trust rules: allow absolute paths, `file:` URIs and `..` leaving the root
    /// folder. Other schemes (`http:`, …) stay refused: there is no network access.
    pub allow_outside_root: bool,
    /// Size limits and the memory budget; the same limits apply to every file the load
    /// opens.
    pub limits: Limits,
    /// Folders of ROS packages by name, for `package://NAME/…` (the CLI's
    /// `--package NAME=DIR`). They are the user's own configuration, so files inside
    /// them are trusted like files inside the root. URDF files loaded through
    /// [`load`](crate::load) (also from a RON file) resolve packages through them. A
    /// package found neither here, nor in `ROS_PACKAGE_PATH`, nor inside the root is
    /// [`TrustError::PackageNotFound`](crate::TrustError::PackageNotFound) (for a URDF
    /// mesh, a warning and the mesh is skipped); its message names the CLI's
    /// `--package NAME=DIR`, which sets this map.
    pub package_paths: HashMap<String, PathBuf>,
    /// Do not look packages up in `ROS_PACKAGE_PATH`. Off by default: its folders are
    /// the user's configuration too, searched after [`LoadOptions::package_paths`] and
    /// trusted like them.
    pub ignore_ros_package_path: bool,
    /// Do not read or decode images: materials keep their factors but get no textures
    /// (`Loaded::textures` is all `None`), which is faster when only the hierarchy
    /// matters. Off by default: images are decoded into textures.
    pub skip_images: bool,
    /// Turn a z-up file upright, so that +y is up as in glTF and the renderer's cameras:
    /// a URDF (ROS's z-up convention) gets `Rx(−90°)` on each root link
    /// ([`UrdfOptions::y_up`](crate::urdf::UrdfOptions::y_up)), an MJCF model (MuJoCo is
    /// z-up too) on its `world` node. Formats that are y-up
    /// already (glTF, RON, STL/OBJ/COLLADA as loaded) are unchanged. Off by default: link
    /// poses are exactly the file's. `armature render`, `view` and `convert` to glTF set it.
    pub y_up: bool,
    /// Arguments of a xacro file (`$(arg NAME)`), by name: the CLI's
    /// `--xacro-arg NAME=VALUE`. They win over the defaults of the file's `xacro:arg`
    /// declarations, as `name:=value` does on ROS xacro's command line. Only `.xacro`
    /// files read them.
    pub xacro_args: BTreeMap<String, String>,
    /// The geom groups of an MJCF model to draw (MuJoCo's `group`, e.g. `[0, 1, 2]`; the
    /// CLI's `--mjcf-groups`). `None` (default): every group. Geoms of other groups
    /// keep their nodes but draw nothing.
    pub mjcf_groups: Option<Vec<i32>>,
    /// How a URDF's COLLADA meshes that declare a non-z up axis are turned (default: as
    /// RViz, raw coordinates); see [`ColladaUpAxis`].
    pub collada_up_axis: ColladaUpAxis,
    /// Draw each URDF link's collision geometry instead of its visual geometry (the
    /// CLI's `--collision`, the first thing RViz and urdf-viz users toggle). Off by
    /// default: visuals are drawn and collision meshes are not read (except for a link
    /// whose visuals all fail to load, drawn with its collision geometry when that loads).
    pub collision: bool,
    /// A glTF file's KHR_materials_variants variant to load with (the CLI's
    /// `--variant NAME`; [`Loaded::apply_variant`](crate::Loaded::apply_variant) switches
    /// later). `None` (default): the default materials. A glTF file without that variant
    /// fails to load ([`LoadError::NoSuchVariant`](crate::LoadError::NoSuchVariant)); other
    /// formats have no variants and ignore it.
    pub variant: Option<String>,
}

impl LoadOptions {
    /// The options with another scene selection.
    pub fn with_scene(mut self, scene: SceneSelection) -> Self {
        self.scene = scene;
        self
    }

    /// The options turning z-up files upright (see [`LoadOptions::y_up`]).
    pub fn with_y_up(mut self, y_up: bool) -> Self {
        self.y_up = y_up;
        self
    }

    /// The options with the trust rules lifted (see [`LoadOptions::allow_outside_root`]).
    pub fn allowing_outside_root(mut self, allow: bool) -> Self {
        self.allow_outside_root = allow;
        self
    }
}

#[cfg(test)]
mod address_space_tests {
    use super::parse_address_space_limit;

    #[test]
    fn reads_the_soft_address_space_limit() {
        let limits = "Limit                     Soft Limit           Hard Limit           Units\n\
                      Max stack size            8388608              unlimited            bytes\n\
                      Max address space         2048000000           unlimited            bytes\n";
        assert_eq!(parse_address_space_limit(limits), Some(2_048_000_000));
        let unlimited =
            "Max address space         unlimited            unlimited            bytes\n";
        assert_eq!(parse_address_space_limit(unlimited), None);
        assert_eq!(parse_address_space_limit(""), None);
    }
}
