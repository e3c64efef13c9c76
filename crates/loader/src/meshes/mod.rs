//! Mesh files — STL (binary and ASCII), Wavefront OBJ and COLLADA (`.dae`) — as the
//! parts of one mesh: primitives, each with its placement inside the file and its own
//! material, when the file gives one.
//!
//! STL and OBJ are parsed by openrr's `mesh-loader` (what urdf-viz uses), COLLADA by
//! `dae-parser` (a typed COLLADA 1.4 document); this module walks the COLLADA scene
//! itself, so that node hierarchies and transforms, geometry instanced by several nodes,
//! `<instance_node>` and one material per `<triangles>`/`<polylist>` group are honoured
//! (mesh-loader's COLLADA reader keeps one material and one placement per geometry).
//!
//! # Frames
//!
//! A COLLADA file declares its up axis (`<up_axis>`) and its unit (`<unit meter>`) in
//! its root `<asset>`. [`Frame::Specification`] honours both, as the COLLADA
//! specification says (the result is y-up and in metres); it is used for a mesh file
//! opened on its own. [`Frame::Rviz`] keeps the unit's scale but ignores the up axis, as
//! RViz's mesh loader does since 1.13.23 (`buildMesh` decomposes assimp's root
//! transformation, drops its rotation and keeps its scaling and position,
//! ros-visualization/rviz#1685 and its fix-up): robot descriptions are authored and
//! checked against RViz, so every mesh inside a URDF or MJCF model is read this way, and
//! [`MeshRead::up_axis`] says what the file declared, for the URDF importer's
//! [`ColladaUpAxis`](crate::ColladaUpAxis) policy. Node transforms are honoured in both.
//!
//! # Trust
//!
//! The caller reads the file (through the trust policy's bounded read) and passes the
//! bytes. The only nested file any of these formats opens is an OBJ's `mtllib`, which
//! goes through the `open` callback (the trust policy, the size limits); COLLADA
//! references to other documents (`other.dae#node`) and texture images are never
//! followed. Everything a part holds is charged to the load's memory budget before it is
//! built, and the transient parse is checked against what is left of it.

mod collada;
pub mod parts;
mod standalone;
mod wavefront;

use std::path::Path;

use armature_scenegraph::{Material, Primitive};
use glam::{Affine3A, Vec3};

use crate::LoadError;
use crate::trust::{Budget, BudgetError};

pub use parts::{MeshParts, PartGeometry, PartSource};
pub(crate) use standalone::load as load_standalone;

/// The mesh file formats read here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, binary or ASCII (`.stl`).
    Stl,
    /// Wavefront OBJ (`.obj`), with its `.mtl` materials.
    Obj,
    /// COLLADA (`.dae`).
    Collada,
}

impl MeshFormat {
    /// The format of a file extension (case-insensitive), if it is a mesh format.
    pub fn from_extension(ext: &str) -> Option<MeshFormat> {
        match ext.to_ascii_lowercase().as_str() {
            "stl" => Some(MeshFormat::Stl),
            "obj" => Some(MeshFormat::Obj),
            "dae" => Some(MeshFormat::Collada),
            _ => None,
        }
    }

    /// The format's name in messages.
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Stl => "STL",
            MeshFormat::Obj => "OBJ",
            MeshFormat::Collada => "COLLADA",
        }
    }
}

/// How a COLLADA file's root `<up_axis>` and `<unit>` are read (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// Keep the unit's scale, ignore the up axis, as RViz does: the raw coordinates in
    /// metres (meshes inside a URDF).
    Rviz,
    /// Honour both, as the COLLADA specification says: y-up, metres (a mesh file
    /// opened on its own).
    Specification,
}

/// One part of a mesh file.
#[derive(Clone, Debug)]
pub struct MeshPart {
    /// The triangles (flat or smooth normals, as the file has them; `material` unset).
    pub primitive: Primitive,
    /// Where the part lies in the file's frame (COLLADA node transforms; identity
    /// for STL and OBJ).
    pub placement: Affine3A,
    /// The file's own material of the part, if it has one.
    pub material: Option<Material>,
}

/// A mesh file read: its parts and the problems that did not stop it.
#[derive(Clone, Debug, Default)]
pub struct MeshRead {
    /// The parts, in file order.
    pub parts: Vec<MeshPart>,
    /// Problems that did not stop the read (an unsupported transform, a texture not
    /// loaded, an external reference not followed).
    pub warnings: Vec<String>,
    /// The up axis a COLLADA file declares (`<up_axis>`, Y when absent); `None` for STL
    /// and OBJ, which declare none.
    pub up_axis: Option<UpAxis>,
}

/// A COLLADA file's declared up axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpAxis {
    /// `X_UP`.
    X,
    /// `Y_UP` (COLLADA's default).
    Y,
    /// `Z_UP`, as URDF and ROS.
    Z,
}

impl UpAxis {
    /// The name the file writes: `X_UP`, `Y_UP`, `Z_UP`.
    pub fn name(self) -> &'static str {
        match self {
            UpAxis::X => "X_UP",
            UpAxis::Y => "Y_UP",
            UpAxis::Z => "Z_UP",
        }
    }

    /// The rotation from a file declaring this up axis to a z-up frame (URDF's), by the
    /// COLLADA specification's axes: Y_UP has +x right, +y up, +z toward the viewer
    /// (z-up: +x right, +z up, −y toward the viewer), so `(x, y, z) → (x, −z, y)`,
    /// `Rx(90°)`; X_UP has −y right, +x up, +z toward the viewer, so
    /// `(x, y, z) → (−y, −z, x)`; Z_UP is the identity.
    pub fn to_z_up(self) -> Affine3A {
        use std::f32::consts::FRAC_PI_2;
        match self {
            UpAxis::Z => Affine3A::IDENTITY,
            UpAxis::Y => Affine3A::from_rotation_x(FRAC_PI_2),
            // X up → Y up is Rz(90°): (x, y, z) → (−y, x, z); then Y up → Z up.
            UpAxis::X => {
                Affine3A::from_rotation_x(FRAC_PI_2) * Affine3A::from_rotation_z(FRAC_PI_2)
            }
        }
    }
}

/// Why a mesh file gave no parts.
#[derive(Debug)]
pub enum MeshError {
    /// The file is malformed or uses what is not supported: the message says what.
    Malformed(String),
    /// Over the memory budget.
    Budget(BudgetError),
    /// A nested file (OBJ `mtllib`) was refused by the trust rules or a limit.
    Refused(LoadError),
}

impl From<BudgetError> for MeshError {
    fn from(e: BudgetError) -> Self {
        MeshError::Budget(e)
    }
}

/// Opens a file an OBJ names (`mtllib`): the reference as written and the folder it is
/// relative to, to bytes — through the trust policy and the size limits.
pub type OpenNested<'a> = dyn FnMut(&str, &Path) -> Result<Vec<u8>, LoadError> + 'a;

/// What the parse of a file may hold at its peak, per byte of input (checked against
/// what is left of the budget, not kept): for STL the parser's vertices and faces and
/// the triangle list made from them, alive together (a 50-byte binary triangle becomes
/// about 84 bytes in each), an OBJ's tables (measured: a file of faces, `f 1 2 3` lines,
/// peaks at about 15 bytes per input byte in mesh-loader, one long polygon at about 20,
/// besides the triangles built from them), a COLLADA file's XML tree and typed
/// document (measured: a 2 MB UR5 `.dae` needs about 7 bytes per input byte).
fn parse_bytes_per_input_byte(format: MeshFormat) -> u64 {
    match format {
        MeshFormat::Stl => 4,
        MeshFormat::Obj => 20,
        MeshFormat::Collada => 24,
    }
}

/// The bytes one output vertex holds (position, normal) plus its index.
const VERTEX_BYTES: u64 = 12 + 12 + 4;

/// Reads a mesh file's bytes. `path` names it in messages and gives the folder of its
/// nested references; `xml_depth` bounds COLLADA's XML nesting (checked before it is
/// parsed: the parser recurses once per level).
pub fn read(
    bytes: &[u8],
    path: &Path,
    format: MeshFormat,
    frame: Frame,
    budget: &Budget,
    xml_depth: usize,
    open: &mut OpenNested<'_>,
) -> Result<MeshRead, MeshError> {
    let what = || format!("parsing {} mesh {}", format.name(), path.display());
    // Charged while the parse lives, so that the parts built from it (charged too) fit
    // beside it; given back when it is dropped.
    let parse = (bytes.len() as u64).saturating_mul(parse_bytes_per_input_byte(format));
    budget.charge(what, parse)?;
    let read = match format {
        MeshFormat::Stl => wavefront::stl(bytes, path, budget),
        MeshFormat::Obj => wavefront::obj(bytes, path, budget, open),
        MeshFormat::Collada => collada::read(bytes, path, frame, budget, xml_depth),
    };
    budget.refund(parse);
    read
}

/// Above this many parts, a file's parts are merged into one per material
/// ([`merge_parts`]): a COLLADA file instancing one node a million times (through
/// `<instance_node>` doubling at every level) would otherwise give a mesh of a million
/// primitives, each its own GPU buffers and draw call.
const MERGE_ABOVE_PARTS: usize = 256;

/// The parts merged into one per material, each part's placement baked into its
/// vertices (the merged part's placement is the identity). Refused when a merged part
/// would have more than 2³² vertices.
fn merge_parts(parts: Vec<MeshPart>) -> Result<Vec<MeshPart>, MeshError> {
    type Key = Option<(Option<String>, [u32; 4])>;
    let mut merged: Vec<MeshPart> = Vec::new();
    let mut index: std::collections::HashMap<Key, usize> = std::collections::HashMap::new();
    for part in parts {
        let key = part
            .material
            .as_ref()
            .map(|m| (m.name.clone(), m.base_color.to_array().map(f32::to_bits)));
        let mut p = part.primitive;
        p.bake(part.placement);
        let at = *index.entry(key).or_insert_with(|| {
            merged.push(MeshPart {
                primitive: Primitive {
                    indices: Some(Vec::new()),
                    ..Default::default()
                },
                placement: Affine3A::IDENTITY,
                material: part.material.clone(),
            });
            merged.len() - 1
        });
        let into = &mut merged[at].primitive;
        let base = u32::try_from(into.positions.len())
            .ok()
            .filter(|b| {
                b.checked_add(p.positions.len() as u32).is_some()
                    && p.positions.len() <= u32::MAX as usize
            })
            .ok_or_else(|| {
                MeshError::Malformed("the merged parts have more than 2³² vertices".into())
            })?;
        let own: Vec<u32> = p
            .indices
            .take()
            .unwrap_or_else(|| (0..p.positions.len() as u32).collect());
        let indices = into.indices.get_or_insert_with(Vec::new);
        indices.extend(own.iter().map(|i| i + base));
        into.positions.append(&mut p.positions);
        into.normals.append(&mut p.normals);
    }
    Ok(merged)
}

/// Charges a triangle list of `vertices` corners, before it is built.
fn charge_vertices(budget: &Budget, path: &Path, vertices: usize) -> Result<(), BudgetError> {
    budget.charge_items(
        || format!("{vertices} vertices of mesh {}", path.display()),
        vertices as u64,
        VERTEX_BYTES,
    )
}

/// A triangle-list primitive from corner positions (three per triangle) and, when the
/// file has them, one normal per corner. A corner's normal is the file's where it is
/// finite, non-zero and on the side the winding faces (the glTF convention), else the
/// triangle's flat normal (binary STL files often store zero normals).
fn triangles(positions: Vec<Vec3>, normals: Option<Vec<Vec3>>) -> Result<Primitive, String> {
    let count = u32::try_from(positions.len()).map_err(|_| "more than 2³² vertices")?;
    let stored = normals.filter(|n| n.len() == positions.len());
    let mut out = Vec::with_capacity(positions.len());
    for (t, tri) in positions.chunks_exact(3).enumerate() {
        let flat = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize_or_zero();
        for k in 0..3 {
            let n = stored
                .as_ref()
                .map(|s| s[3 * t + k].normalize_or_zero())
                .filter(|n| n.is_finite() && (flat == Vec3::ZERO || n.dot(flat) > 0.0))
                .filter(|n| *n != Vec3::ZERO)
                .unwrap_or(flat);
            out.push(n);
        }
    }
    Ok(Primitive {
        positions,
        normals: out,
        indices: Some((0..count).collect()),
        ..Default::default()
    })
}

/// A material of a mesh file: its name and linear RGBA base colour (translucent when
/// alpha < 1).
fn material(name: Option<String>, rgba: [f32; 4]) -> Material {
    let mut m = Material::from_color(Vec3::new(rgba[0], rgba[1], rgba[2]));
    m.base_color.w = rgba[3];
    if rgba[3] < 1.0 {
        m.alpha_mode = armature_scenegraph::AlphaMode::Blend;
    }
    m.name = name.filter(|n| !n.is_empty());
    m
}

#[cfg(test)]
mod tests;
