//! The serde types of Armature's RON scene format (version 2; version 1 files, without
//! `parent` and `animations`, still load). See [the format reference](crate::ron::format_reference).
//!
//! Values are validated while they are parsed (a zero quaternion, a negative radius, a
//! zero joint axis), so such errors carry the line and column of the value.

use serde::{Deserialize, Serialize};

mod animation;

pub use animation::{
    AnimationDef, ChannelDef, InterpolationDef, KeyValue, NodeRefDef, PropertyDef,
};

/// The newest format version this crate reads and writes. Version 2 added
/// [`NodeDef::parent`] and [`SceneFile::animations`]; the writer writes version 1 unless
/// the scene needs them.
pub const VERSION: u32 = 3;

/// The oldest format version this crate reads.
pub const OLDEST_VERSION: u32 = 1;

/// The deepest nesting of `children` the writer writes (root nodes are level 1); a
/// deeper scene is written flat, every node at the top level naming its `parent`. Well
/// under the RON reader's recursion limit, so every file the writer writes loads back.
pub const MAX_NESTING: usize = 16;

/// A whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// [`OLDEST_VERSION`] to [`VERSION`].
    pub version: u32,
    /// An optional scene name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The root nodes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub nodes: Vec<NodeDef>,
    /// Version 2: animation clips, bound to the nodes by name, path or position.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub animations: Vec<AnimationDef>,
    /// Version 3: meshes several nodes draw, written once (each an `Inline` mesh); a
    /// node draws one with `mesh: Shared(index)`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub meshes: Vec<MeshDef>,
}

/// Just the version, read before the rest so that a newer file gets a clear error.
#[derive(Deserialize)]
pub(crate) struct VersionProbe {
    pub(crate) version: Option<u32>,
}

/// A 3-vector of finite numbers, written `(x, y, z)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "(f32, f32, f32)", into = "(f32, f32, f32)")]
pub struct V3(pub [f32; 3]);

impl TryFrom<(f32, f32, f32)> for V3 {
    type Error = String;
    fn try_from((x, y, z): (f32, f32, f32)) -> Result<Self, String> {
        if x.is_finite() && y.is_finite() && z.is_finite() {
            Ok(V3([x, y, z]))
        } else {
            Err(format!("({x}, {y}, {z}) has a NaN or infinite component"))
        }
    }
}

impl Default for V3 {
    /// `(1, 0, 0)`, URDF's default axis.
    fn default() -> Self {
        V3([1.0, 0.0, 0.0])
    }
}

impl From<V3> for (f32, f32, f32) {
    fn from(v: V3) -> Self {
        (v.0[0], v.0[1], v.0[2])
    }
}

/// A node: a transform, components and children.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeDef {
    /// The node's name (joints are found by it, see [`JointDef::name`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Translation, default `(0, 0, 0)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translation: Option<V3>,
    /// Rotation, default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<Rotation>,
    /// Scale, default `(1, 1, 1)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<V3>,
    /// A full affine matrix, 16 numbers in column-major order (instead of
    /// translation/rotation/scale).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<Vec<f32>>,
    /// The mesh the node draws.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshDef>,
    /// The material of the node's mesh.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialDef>,
    /// A camera.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraDef>,
    /// A light.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub light: Option<LightDef>,
    /// The joint connecting this node (a link) to its parent. The node's transform is
    /// the joint's origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint: Option<JointDef>,
    /// A glTF file whose default scene is added below this node (path relative to the
    /// RON file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub include: Option<String>,
    /// Child nodes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub children: Vec<NodeDef>,
    /// Version 2, top-level nodes only: the position in the file's `nodes` list of the
    /// node this one is a child of (an earlier one). The flat form of deep scenes: a
    /// 10 000-deep chain is 10 000 top-level nodes, each naming the one before.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<usize>,
}

/// A rotation: a quaternion, Euler angles in degrees with an explicit order, or an axis
/// and an angle in degrees.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawRotation", into = "RawRotation")]
pub enum Rotation {
    /// `Quat(x, y, z, w)`: a unit quaternion. A length within 1e-3 of 1 is accepted and
    /// renormalised when loaded; any other length (zero included) is refused.
    Quat([f32; 4]),
    /// `Euler(order: YXZ, degrees: (a, b, c))`: the first angle about the first axis.
    Euler {
        /// The axis order (glam's names; `…Ex` for extrinsic).
        order: EulerOrder,
        /// The three angles in degrees.
        degrees: [f32; 3],
    },
    /// `AxisAngle(axis: (0, 1, 0), degrees: 30)`.
    AxisAngle {
        /// The axis (normalised when read; must not be zero).
        axis: [f32; 3],
        /// The angle in degrees, counter-clockwise looking down the axis.
        degrees: f32,
    },
}

#[derive(Serialize, Deserialize)]
#[serde(rename = "Rotation")]
pub(crate) enum RawRotation {
    Quat(f32, f32, f32, f32),
    Euler {
        order: EulerOrder,
        degrees: (f32, f32, f32),
    },
    AxisAngle {
        axis: (f32, f32, f32),
        degrees: f32,
    },
}

impl TryFrom<RawRotation> for Rotation {
    type Error = String;
    fn try_from(r: RawRotation) -> Result<Self, String> {
        match r {
            RawRotation::Quat(x, y, z, w) => {
                let q = [x, y, z, w];
                let len = q.iter().map(|v| v * v).sum::<f32>().sqrt();
                if !len.is_finite() || q.iter().any(|v| !v.is_finite()) {
                    return Err(format!(
                        "the quaternion ({x}, {y}, {z}, {w}) has a NaN or infinite component"
                    ));
                }
                if len < 1e-6 {
                    return Err("the quaternion is zero: no rotation is Quat(0, 0, 0, 1)".into());
                }
                // The scene graph's rule (`Transform::validated`): |len² − 1| ≤ 2e-3, that
                // is a length within about 1e-3 of 1; such a quaternion is renormalised.
                if (len * len - 1.0).abs() > 2e-3 {
                    return Err(format!(
                        "the quaternion ({x}, {y}, {z}, {w}) has length {len:.4}, not 1: a rotation must be a unit quaternion (within 1e-3; divide it by its length)"
                    ));
                }
                Ok(Rotation::Quat(q))
            }
            RawRotation::Euler {
                order,
                degrees: (a, b, c),
            } => {
                if !(a.is_finite() && b.is_finite() && c.is_finite()) {
                    return Err("Euler angles must be finite".into());
                }
                Ok(Rotation::Euler {
                    order,
                    degrees: [a, b, c],
                })
            }
            RawRotation::AxisAngle {
                axis: (x, y, z),
                degrees,
            } => {
                let l = (x * x + y * y + z * z).sqrt();
                if !l.is_finite() || l < 1e-6 || !degrees.is_finite() {
                    return Err(format!(
                        "the axis ({x}, {y}, {z}) must be finite and not zero, and the angle finite"
                    ));
                }
                Ok(Rotation::AxisAngle {
                    axis: [x, y, z],
                    degrees,
                })
            }
        }
    }
}

impl From<Rotation> for RawRotation {
    fn from(r: Rotation) -> Self {
        match r {
            Rotation::Quat([x, y, z, w]) => RawRotation::Quat(x, y, z, w),
            Rotation::Euler {
                order,
                degrees: [a, b, c],
            } => RawRotation::Euler {
                order,
                degrees: (a, b, c),
            },
            Rotation::AxisAngle {
                axis: [x, y, z],
                degrees,
            } => RawRotation::AxisAngle {
                axis: (x, y, z),
                degrees,
            },
        }
    }
}

macro_rules! euler_orders {
    ($($name:ident),* $(,)?) => {
        /// An Euler angle order, named as glam names them: `XYZ` is intrinsic (rotate
        /// about x, then about the new y, then about the new z), `XYZEx` extrinsic
        /// (about the fixed x, y, z axes in turn).
        #[allow(missing_docs, clippy::upper_case_acronyms)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
        pub enum EulerOrder { $($name),* }

        impl EulerOrder {
            /// glam's equivalent.
            pub fn to_glam(self) -> glam::EulerRot {
                match self { $(EulerOrder::$name => glam::EulerRot::$name),* }
            }
        }
    };
}

euler_orders!(
    ZYX, ZXY, YXZ, YZX, XYZ, XZY, ZYZ, ZXZ, YXY, YZY, XYX, XZX, ZYXEx, ZXYEx, YXZEx, YZXEx, XYZEx,
    XZYEx, ZYZEx, ZXZEx, YXYEx, YZYEx, XYXEx, XZXEx,
);

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

fn seg32() -> u32 {
    32
}
fn is_seg32(v: &u32) -> bool {
    *v == 32
}
fn rings16() -> u32 {
    16
}
fn is_rings16(v: &u32) -> bool {
    *v == 16
}
fn rings8() -> u32 {
    8
}
fn is_rings8(v: &u32) -> bool {
    *v == 8
}
fn one_u32() -> u32 {
    1
}
fn is_one_u32(v: &u32) -> bool {
    *v == 1
}

/// A mesh: a built-in primitive shape, a mesh of a glTF file, or mesh data written out.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum MeshDef {
    /// `Box(size: (x, y, z))`, full extents.
    Box {
        /// Full size.
        size: V3,
    },
    /// `Sphere(radius: r, segments: 32, rings: 16)`.
    Sphere {
        /// Radius.
        radius: f32,
        /// Slices around +Y.
        #[serde(default = "seg32", skip_serializing_if = "is_seg32")]
        segments: u32,
        /// Stacks pole to pole.
        #[serde(default = "rings16", skip_serializing_if = "is_rings16")]
        rings: u32,
    },
    /// `Cylinder(radius: r, height: h, segments: 32)`, along +Y.
    Cylinder {
        /// Radius.
        radius: f32,
        /// Full height.
        height: f32,
        /// Slices.
        #[serde(default = "seg32", skip_serializing_if = "is_seg32")]
        segments: u32,
    },
    /// `Capsule(radius: r, height: h, segments: 32, rings: 8)`: `height` is the
    /// cylindrical part.
    Capsule {
        /// Radius.
        radius: f32,
        /// Length of the cylindrical part.
        height: f32,
        /// Slices.
        #[serde(default = "seg32", skip_serializing_if = "is_seg32")]
        segments: u32,
        /// Stacks per hemisphere.
        #[serde(default = "rings8", skip_serializing_if = "is_rings8")]
        rings: u32,
    },
    /// `Cone(radius: r, height: h, segments: 32)`, apex at +Y.
    Cone {
        /// Base radius.
        radius: f32,
        /// Full height.
        height: f32,
        /// Slices.
        #[serde(default = "seg32", skip_serializing_if = "is_seg32")]
        segments: u32,
    },
    /// `Plane(size: (x, z), subdivisions: 1)`, facing +Y.
    Plane {
        /// Full size along x and z.
        size: (f32, f32),
        /// Grid cells per side.
        #[serde(default = "one_u32", skip_serializing_if = "is_one_u32")]
        subdivisions: u32,
    },
    /// `Gltf(path: "arm.glb", mesh: "forearm")`: a mesh of a glTF file, by name or
    /// index, with the file's materials.
    Gltf {
        /// The glTF file, relative to the RON file.
        path: String,
        /// The mesh's name or index in the file.
        mesh: GltfMeshKey,
    },
    /// Mesh data written out (what `save` writes for meshes with no other source).
    Inline {
        /// The mesh's name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Its primitives.
        primitives: Vec<PrimitiveDef>,
    },
    /// `Shared(3)`: the mesh at this index of the file's `meshes` (version 3), one mesh
    /// however many nodes draw it.
    Shared(usize),
    /// `File(path: "meshes/arm.dae")`: an STL, OBJ or COLLADA file, relative to the RON
    /// file (under the trust rules, like a glTF path), with its own materials. COLLADA is
    /// read as in URDF, as RViz reads it: its root `<unit>` is kept, its `<up_axis>` ignored.
    /// Needs the loader's `mesh-files` feature (on with `urdf`).
    File {
        /// The mesh file, relative to the RON file.
        path: String,
    },
    /// `Parts([(mesh: Box(size: (1, 1, 1)), matrix: [...]), (mesh: File(path: "a.stl"))])`:
    /// one mesh assembled from placed built-in shapes and mesh files (what a URDF link's
    /// visuals become). A part's mesh is a shape or a `File`.
    Parts(Vec<PartDef>),
}

/// One part of a [`MeshDef::Parts`] mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartDef {
    /// A built-in shape or a `File`.
    pub mesh: MeshDef,
    /// Where the part lies in the node's frame: 16 numbers, column-major; none: identity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrix: Option<Vec<f32>>,
    /// The part's material (a file's parts with a material of their own keep theirs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialDef>,
}

/// A glTF mesh by name or by index.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(untagged)]
pub enum GltfMeshKey {
    /// The mesh's index in the file's `meshes`.
    Index(usize),
    /// The mesh's name.
    Name(String),
}

impl std::fmt::Display for GltfMeshKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GltfMeshKey::Index(i) => write!(f, "#{i}"),
            GltfMeshKey::Name(n) => write!(f, "{n:?}"),
        }
    }
}

/// One triangle list of an inline mesh.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrimitiveDef {
    /// Vertex positions.
    pub positions: Vec<(f32, f32, f32)>,
    /// Unit normals (empty or one per position).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub normals: Vec<(f32, f32, f32)>,
    /// Texture coordinates (empty or one per position).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub uvs: Vec<(f32, f32)>,
    /// Triangle indices; none: the positions in order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub indices: Option<Vec<u32>>,
    /// The primitive's material.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialDef>,
}

/// A metallic-roughness material. Defaults: white, metallic 0, roughness 0.5 (a matte
/// plastic, not glTF's all-metal default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialDef {
    /// The material's name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Linear RGBA base colour.
    #[serde(default = "white", skip_serializing_if = "is_white")]
    pub base_color: (f32, f32, f32, f32),
    /// Metalness 0–1.
    #[serde(default, skip_serializing_if = "is_default")]
    pub metallic: f32,
    /// Perceptual roughness 0–1.
    #[serde(default = "half", skip_serializing_if = "is_half")]
    pub roughness: f32,
    /// Linear emissive colour.
    #[serde(default, skip_serializing_if = "is_default")]
    pub emissive: (f32, f32, f32),
    /// Emissive strength multiplier.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub emissive_strength: f32,
    /// Alpha handling.
    #[serde(default, skip_serializing_if = "is_default")]
    pub alpha: AlphaDef,
    /// Draw both faces.
    #[serde(default, skip_serializing_if = "is_default")]
    pub double_sided: bool,
    /// Ignore lighting.
    #[serde(default, skip_serializing_if = "is_default")]
    pub unlit: bool,
}

impl Default for MaterialDef {
    fn default() -> Self {
        MaterialDef {
            name: None,
            base_color: white(),
            metallic: 0.0,
            roughness: 0.5,
            emissive: (0.0, 0.0, 0.0),
            emissive_strength: 1.0,
            alpha: AlphaDef::Opaque,
            double_sided: false,
            unlit: false,
        }
    }
}

fn white() -> (f32, f32, f32, f32) {
    (1.0, 1.0, 1.0, 1.0)
}
fn is_white(c: &(f32, f32, f32, f32)) -> bool {
    *c == white()
}
fn half() -> f32 {
    0.5
}
fn is_half(v: &f32) -> bool {
    *v == 0.5
}
fn one() -> f32 {
    1.0
}
fn is_one(v: &f32) -> bool {
    *v == 1.0
}

/// Alpha handling of a material.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum AlphaDef {
    /// Alpha ignored.
    #[default]
    Opaque,
    /// Discard below the cutoff.
    Mask(f32),
    /// Blend.
    Blend,
}

/// A camera (angles in radians).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum CameraDef {
    /// `Perspective(yfov: 0.8, znear: 0.1, zfar: 100.0)`.
    Perspective {
        /// The camera's name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Vertical field of view, radians.
        yfov: f32,
        /// Width / height; none: the viewport's.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        aspect_ratio: Option<f32>,
        /// Near plane.
        znear: f32,
        /// Far plane; none: infinite.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        zfar: Option<f32>,
    },
    /// `Orthographic(xmag: 1, ymag: 1, znear: 0.1, zfar: 100)`.
    Orthographic {
        /// The camera's name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Half width.
        xmag: f32,
        /// Half height.
        ymag: f32,
        /// Near plane.
        znear: f32,
        /// Far plane.
        zfar: f32,
    },
}

fn white3() -> (f32, f32, f32) {
    (1.0, 1.0, 1.0)
}
fn is_white3(c: &(f32, f32, f32)) -> bool {
    *c == white3()
}

/// A punctual light (angles in radians).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum LightDef {
    /// Along the node's −Z, intensity in lux.
    Directional {
        /// The light's name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Linear RGB colour.
        #[serde(default = "white3", skip_serializing_if = "is_white3")]
        color: (f32, f32, f32),
        /// Intensity.
        #[serde(default = "one", skip_serializing_if = "is_one")]
        intensity: f32,
    },
    /// From the node's origin, intensity in candela.
    Point {
        /// The light's name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Linear RGB colour.
        #[serde(default = "white3", skip_serializing_if = "is_white3")]
        color: (f32, f32, f32),
        /// Intensity.
        #[serde(default = "one", skip_serializing_if = "is_one")]
        intensity: f32,
        /// Range; none: infinite.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        range: Option<f32>,
    },
    /// A cone along the node's −Z.
    Spot {
        /// The light's name.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        name: Option<String>,
        /// Linear RGB colour.
        #[serde(default = "white3", skip_serializing_if = "is_white3")]
        color: (f32, f32, f32),
        /// Intensity.
        #[serde(default = "one", skip_serializing_if = "is_one")]
        intensity: f32,
        /// Range; none: infinite.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        range: Option<f32>,
        /// Where the falloff starts, radians.
        #[serde(default, skip_serializing_if = "is_default")]
        inner_cone_angle: f32,
        /// Where the light ends, radians.
        #[serde(default = "quarter_pi", skip_serializing_if = "is_quarter_pi")]
        outer_cone_angle: f32,
    },
}

fn quarter_pi() -> f32 {
    std::f32::consts::FRAC_PI_4
}
fn is_quarter_pi(v: &f32) -> bool {
    *v == quarter_pi()
}

/// The joint kinds, as URDF names them.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointType {
    #[default]
    Fixed,
    Revolute,
    Continuous,
    Prismatic,
    Floating,
    Planar,
    /// A ball (spherical) joint: position `[qx, qy, qz, qw]`, about its `anchor`.
    Ball,
}

fn x_axis() -> V3 {
    V3([1.0, 0.0, 0.0])
}
fn is_x_axis(v: &V3) -> bool {
    *v == x_axis()
}

/// A joint position: one number, or a list for floating (7) and planar (3) joints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PositionDef {
    /// A 1-DoF position.
    One(f32),
    /// Several values.
    Many(Vec<f32>),
}

impl Default for PositionDef {
    fn default() -> Self {
        PositionDef::One(0.0)
    }
}

impl PositionDef {
    /// The values as a slice-able vector.
    pub fn values(&self) -> Vec<f32> {
        match self {
            PositionDef::One(v) => vec![*v],
            PositionDef::Many(v) => v.clone(),
        }
    }
}

/// A joint (the node's transform is its origin). Positions and limits in radians or
/// scene units.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointDef {
    /// The joint's name; default: the node's name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The kind.
    #[serde(rename = "type")]
    pub kind: JointType,
    /// The axis (or plane normal), default `(1, 0, 0)` as in URDF.
    #[serde(default = "x_axis", skip_serializing_if = "is_x_axis")]
    pub axis: V3,
    /// The point of the joint frame rotations turn about (MuJoCo's joint `pos`); default
    /// zero, the joint frame's origin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anchor: Option<V3>,
    /// `(lower, upper)` position limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<(f32, f32)>,
    /// Velocity limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<f32>,
    /// Effort limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort: Option<f32>,
    /// The position: a number, or `[x, y, z, qx, qy, qz, qw]` / `[x, y, θ]`. Default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<PositionDef>,
    /// Follow another joint: `q = multiplier · q_joint + offset`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mimic: Option<MimicDef>,
}

fn is_one_f(v: &f32) -> bool {
    *v == 1.0
}

/// A mimic relation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MimicDef {
    /// The leader joint's name.
    pub joint: String,
    /// Default 1.
    #[serde(default = "one", skip_serializing_if = "is_one_f")]
    pub multiplier: f32,
    /// Default 0.
    #[serde(default, skip_serializing_if = "is_default")]
    pub offset: f32,
}
