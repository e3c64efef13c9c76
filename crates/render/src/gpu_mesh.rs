//! Meshes on the GPU: one interleaved vertex buffer and one index buffer per primitive,
//! uploaded once per [`MeshId`] and shared by every node that draws the mesh; a primitive
//! with tangents (TANGENT, or MikkTSpace tangents made at load for its normal map) also
//! gets a tangent stream of its own (vertex buffer 2, drawn by the `*_tangent` vertex
//! shaders), so primitives without tangents keep their 48-byte vertices and pipelines.

use armature_scenegraph::{Mesh, MeshId, Primitive, Topology};
use bytemuck::{Pod, Zeroable};
use glam::{Vec2, Vec3, Vec4};
use wgpu::util::DeviceExt;

use crate::error::{RenderError, Result};

/// One interleaved vertex as the shader reads it (48 bytes).
///
/// A primitive without normals gets zero normals, which the shader replaces by the flat
/// normal of the triangle (glTF: "flat normals when NORMAL is missing"); one without
/// texture coordinates gets (0, 0); one without colours gets white.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Object-space position.
    pub position: [f32; 3],
    /// Object-space normal, or zero.
    pub normal: [f32; 3],
    /// Texture coordinates (set 0).
    pub uv: [f32; 2],
    /// Linear RGBA vertex colour.
    pub color: [f32; 4],
}

impl Vertex {
    /// The vertex buffer layout matching the shader's locations 0–3.
    pub const LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Vertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4],
    };
}

/// Interleaves a primitive's attributes (validated first).
pub fn interleave(p: &Primitive) -> Vec<Vertex> {
    let get = |v: &[Vec3], i: usize, d: Vec3| v.get(i).copied().unwrap_or(d);
    (0..p.positions.len())
        .map(|i| Vertex {
            position: p.positions[i].to_array(),
            normal: get(&p.normals, i, Vec3::ZERO).to_array(),
            uv: p.uvs.get(i).copied().unwrap_or(Vec2::ZERO).to_array(),
            color: p.colors.get(i).copied().unwrap_or(Vec4::ONE).to_array(),
        })
        .collect()
}

/// One primitive on the GPU.
#[derive(Debug)]
pub struct GpuPrimitive {
    /// Interleaved [`Vertex`] data.
    pub vertices: wgpu::Buffer,
    /// `u32` indices, or `None` to draw the vertices in order.
    pub indices: Option<wgpu::Buffer>,
    /// Vertices drawn per instance (indices, or vertices when not indexed).
    pub count: u32,
    /// Points, lines or triangles.
    pub topology: Topology,
    /// Bind group 3 of the deformed pipelines (counts, skinning influences, morph deltas),
    /// for primitives of meshes that are skinned or have morph targets.
    pub deform: Option<wgpu::BindGroup>,
    /// The tangent stream ([`tangent_stream`]), for primitives with tangents.
    pub tangents: Option<wgpu::Buffer>,
}

/// A primitive's counts as `vs_deformed` reads them.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PrimitiveDeform {
    /// Vertices.
    pub vertex_count: u32,
    /// Morph targets.
    pub target_count: u32,
    /// 1 when the primitive has skinning influences.
    pub skinned: u32,
    /// Morph delta entries per vertex and target ([`morph_stride`]).
    pub morph_stride: u32,
}

/// One vertex's skinning influences as `vs_deformed` reads them (64 bytes), weights
/// renormalised as [`armature_scenegraph::deform::influences`] does (all zero when the
/// vertex has no weight: it is then drawn unskinned).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SkinVertex {
    /// Joints of influences 1–4.
    pub joints0: [u32; 4],
    /// Weights of influences 1–4.
    pub weights0: [f32; 4],
    /// Joints of influences 5–8.
    pub joints1: [u32; 4],
    /// Weights of influences 5–8.
    pub weights1: [f32; 4],
}

/// The skinning influences of every vertex of `p` (empty when it is not skinned).
pub fn skin_vertices(p: &Primitive) -> Vec<SkinVertex> {
    if !p.is_skinned() {
        return Vec::new();
    }
    (0..p.positions.len())
        .map(|v| {
            let mut s = SkinVertex::default();
            if let Some(inf) = armature_scenegraph::deform::influences(p, v) {
                for (k, (j, w)) in inf.into_iter().enumerate() {
                    if k < 4 {
                        s.joints0[k] = j as u32;
                        s.weights0[k] = w;
                    } else {
                        s.joints1[k - 4] = j as u32;
                        s.weights1[k - 4] = w;
                    }
                }
            }
            s
        })
        .collect()
}

/// Morph deltas of `p`, vertex-major: for vertex `v` and target `t`, entry `S (v T + t)`
/// is the position delta, the next the normal delta and, when [`morphs_tangents`], the
/// next the tangent delta (`T` = target count, `S` = [`morph_stride`]).
pub fn morph_deltas(p: &Primitive) -> Vec<[f32; 4]> {
    let t = p.morph_targets.len();
    let s = morph_stride(p) as usize;
    let mut out = vec![[0.0; 4]; p.positions.len() * t * s];
    for (ti, target) in p.morph_targets.iter().enumerate() {
        let attributes = [&target.positions, &target.normals, &target.tangents];
        for (k, deltas) in attributes.into_iter().take(s).enumerate() {
            for (v, d) in deltas.iter().enumerate().take(p.positions.len()) {
                out[(v * t + ti) * s + k] = d.extend(0.0).to_array();
            }
        }
    }
    out
}

/// Bytes of morph deltas per vertex and target of `p`.
fn morph_bytes_per_vertex_target(p: &Primitive) -> u64 {
    if morphs_tangents(p) {
        MORPH_BYTES_PER_VERTEX_TARGET + MORPH_TANGENT_BYTES_PER_VERTEX_TARGET
    } else {
        MORPH_BYTES_PER_VERTEX_TARGET
    }
}

/// Morph delta entries per vertex and target: 2 (position, normal), 3 with tangents.
pub fn morph_stride(p: &Primitive) -> u32 {
    if morphs_tangents(p) { 3 } else { 2 }
}

/// `true` when a mesh needs the deformed pipelines for some node: a primitive is skinned
/// or has morph targets.
pub fn is_deformable(mesh: &Mesh) -> bool {
    mesh.primitives
        .iter()
        .any(|p| p.is_skinned() || !p.morph_targets.is_empty())
}

/// A primitive's tangents as vertex buffer 2 reads them: xyz the tangent, w the
/// bitangent sign (±1), 16 bytes a vertex; empty for primitives that are not triangles or
/// have no (or inconsistent) tangents.
pub fn tangent_stream(p: &Primitive) -> Vec<[f32; 4]> {
    if !has_tangent_stream(p) {
        return Vec::new();
    }
    p.tangents.iter().map(|t| t.to_array()).collect()
}

/// `true` when `p` gets a tangent stream: triangles with one tangent per vertex.
pub fn has_tangent_stream(p: &Primitive) -> bool {
    p.topology == Topology::Triangles
        && !p.positions.is_empty()
        && p.tangents.len() == p.positions.len()
}

/// The layout of the tangent stream (vertex buffer 2, shader location 5).
pub const TANGENT_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 16,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![5 => Float32x4],
};

/// `true` when the morph deltas of `p` carry tangent deltas too (a third entry per vertex
/// and target): it has a tangent stream and some target displaces TANGENT.
pub fn morphs_tangents(p: &Primitive) -> bool {
    has_tangent_stream(p) && p.morph_targets.iter().any(|t| !t.tangents.is_empty())
}

/// The smallest storage buffer the renderer creates: bindings may not be empty, so an
/// unused skin or morph buffer holds one zeroed 64-byte entry.
pub const MIN_STORAGE_BYTES: u64 = 64;

/// Bytes per vertex and morph target of the morph deltas (position and normal, each as
/// four `f32`).
pub const MORPH_BYTES_PER_VERTEX_TARGET: u64 = 2 * 16;

/// Bytes per vertex and morph target that tangent deltas add ([`morphs_tangents`]).
pub const MORPH_TANGENT_BYTES_PER_VERTEX_TARGET: u64 = 16;

/// Bytes per vertex of the tangent stream ([`tangent_stream`]).
pub const TANGENT_BYTES_PER_VERTEX: u64 = 16;

/// The bytes [`GpuMesh::upload`] uploads for each primitive of `mesh` (in its order):
/// the vertex buffer (vertices × the 48-byte [`Vertex`]), the index buffer (indices × 4,
/// `u32`), the tangent stream at [`TANGENT_BYTES_PER_VERTEX`] a vertex for primitives
/// with tangents, and for a mesh that [`is_deformable`] the deformation buffers (the
/// 16-byte [`PrimitiveDeform`], skinning influences at 64 bytes a vertex
/// ([`SkinVertex`]), morph deltas at [`MORPH_BYTES_PER_VERTEX_TARGET`] a vertex and
/// target, plus [`MORPH_TANGENT_BYTES_PER_VERTEX_TARGET`] when [`morphs_tangents`], each
/// at least [`MIN_STORAGE_BYTES`]); 0 for an empty primitive, which is not uploaded. Once per
/// mesh, however many nodes draw it; linear in the primitives.
pub fn upload_bytes(mesh: &Mesh) -> Vec<u64> {
    let deformable = is_deformable(mesh);
    mesh.primitives
        .iter()
        .map(|p| primitive_upload_bytes(p, deformable))
        .collect()
}

/// [`upload_bytes`] of one primitive, `deformable` telling whether its mesh is.
fn primitive_upload_bytes(p: &Primitive, deformable: bool) -> u64 {
    use std::mem::size_of;
    let vertices = p.positions.len() as u64;
    if vertices == 0 || p.element_count() == 0 {
        return 0;
    }
    let mut bytes = vertices.saturating_mul(size_of::<Vertex>() as u64)
        + p.indices.as_ref().map_or(0, |i| i.len() as u64 * 4);
    if has_tangent_stream(p) {
        bytes += vertices * TANGENT_BYTES_PER_VERTEX;
    }
    if deformable {
        let skin = if p.is_skinned() {
            vertices * size_of::<SkinVertex>() as u64
        } else {
            0
        };
        let morph = vertices * p.morph_targets.len() as u64 * morph_bytes_per_vertex_target(p);
        bytes += size_of::<PrimitiveDeform>() as u64
            + skin.max(MIN_STORAGE_BYTES)
            + morph.max(MIN_STORAGE_BYTES);
    }
    bytes
}

fn deform_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    p: &Primitive,
    label: Option<&str>,
) -> wgpu::BindGroup {
    let info = PrimitiveDeform {
        vertex_count: p.positions.len() as u32,
        target_count: p.morph_targets.len() as u32,
        skinned: p.is_skinned() as u32,
        morph_stride: morph_stride(p),
    };
    let storage = |bytes: &[u8]| {
        // Bindings may not be empty: one zeroed entry stands for none.
        let zero = [0u8; MIN_STORAGE_BYTES as usize];
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label,
            contents: if bytes.is_empty() { &zero } else { bytes },
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    let info = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label,
        contents: bytemuck::bytes_of(&info),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let skin = storage(bytemuck::cast_slice(&skin_vertices(p)));
    let morph = storage(bytemuck::cast_slice(&morph_deltas(p)));
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label,
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: info.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: skin.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: morph.as_entire_binding(),
            },
        ],
    })
}

impl GpuPrimitive {
    /// Triangles (or lines, or points) drawn per instance.
    pub fn elements(&self) -> u32 {
        match self.topology {
            Topology::Triangles => self.count / 3,
            Topology::Lines => self.count / 2,
            Topology::Points => self.count,
        }
    }
}

/// A mesh on the GPU: its primitives in the mesh's order (`None` for an empty primitive).
#[derive(Debug)]
pub struct GpuMesh {
    /// The primitives.
    pub primitives: Vec<Option<GpuPrimitive>>,
}

/// A name for messages: the mesh's name, or `(unnamed)`.
pub(crate) fn mesh_label(_id: MeshId, mesh: &Mesh) -> String {
    match &mesh.name {
        Some(n) => format!("\"{n}\""),
        None => "(unnamed)".to_owned(),
    }
}

/// Checks that every primitive of `mesh` is consistent and that its vertex and index
/// buffers fit `limit` bytes (and its index count a `u32`).
///
/// # Errors
/// [`RenderError::InvalidMesh`], [`RenderError::MeshTooBig`].
pub fn check_fits(id: MeshId, mesh: &Mesh, limit: u64) -> Result<()> {
    for (index, p) in mesh.primitives.iter().enumerate() {
        p.validate().map_err(|source| RenderError::InvalidMesh {
            mesh: mesh_label(id, mesh),
            primitive: index,
            source,
        })?;
        let vbytes =
            (p.positions.len() as u64).saturating_mul(std::mem::size_of::<Vertex>() as u64);
        let ibytes = p
            .indices
            .as_ref()
            .map_or(0, |i| (i.len() as u64).saturating_mul(4));
        let mbytes = (p.positions.len() as u64)
            .saturating_mul(p.morph_targets.len() as u64)
            .saturating_mul(morph_bytes_per_vertex_target(p));
        let bytes = vbytes.max(ibytes).max(mbytes);
        if bytes > limit || p.element_count() > u32::MAX as usize {
            return Err(RenderError::MeshTooBig {
                mesh: mesh_label(id, mesh),
                primitive: index,
                bytes,
                limit,
            });
        }
    }
    Ok(())
}

impl GpuMesh {
    /// Validates and uploads every primitive of `mesh`; with `deform_layout`, a mesh that
    /// [`is_deformable`] also gets each primitive's deformation data (bind group 3).
    ///
    /// # Errors
    /// [`RenderError::InvalidMesh`] for inconsistent data, [`RenderError::MeshTooBig`] when a
    /// buffer would exceed the device's `max_buffer_size` (or the index count `u32::MAX`).
    pub fn upload(
        device: &wgpu::Device,
        id: MeshId,
        mesh: &Mesh,
        deform_layout: Option<&wgpu::BindGroupLayout>,
    ) -> Result<GpuMesh> {
        let deform_layout = deform_layout.filter(|_| is_deformable(mesh));
        check_fits(id, mesh, device.limits().max_buffer_size)?;
        let mut primitives = Vec::with_capacity(mesh.primitives.len());
        for p in &mesh.primitives {
            let count = p.element_count();
            if p.positions.is_empty() || count == 0 {
                primitives.push(None);
                continue;
            }
            let label = mesh.name.as_deref();
            let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label,
                contents: bytemuck::cast_slice(&interleave(p)),
                usage: wgpu::BufferUsages::VERTEX,
            });
            let indices = p.indices.as_ref().map(|i| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label,
                    contents: bytemuck::cast_slice(i),
                    usage: wgpu::BufferUsages::INDEX,
                })
            });
            let tangents = has_tangent_stream(p).then(|| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label,
                    contents: bytemuck::cast_slice(&tangent_stream(p)),
                    usage: wgpu::BufferUsages::VERTEX,
                })
            });
            primitives.push(Some(GpuPrimitive {
                vertices,
                indices,
                count: count as u32,
                topology: p.topology,
                deform: deform_layout.map(|l| deform_bind_group(device, l, p, label)),
                tangents,
            }));
        }
        Ok(GpuMesh { primitives })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleave_fills_missing_attributes() {
        let mut p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
        p.colors = vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 3];
        let v = interleave(&p);
        assert_eq!(std::mem::size_of::<Vertex>(), 48);
        assert_eq!(v[1].position, [1.0, 0.0, 0.0]);
        assert_eq!(v[1].normal, [0.0; 3]);
        assert_eq!(v[1].uv, [0.0; 2]);
        assert_eq!(v[2].color, [1.0, 0.0, 0.0, 1.0]);
        p.colors.clear();
        assert_eq!(interleave(&p)[0].color, [1.0; 4]);
    }

    #[test]
    fn tangents_get_their_own_stream_and_morph_deltas_a_third_entry() {
        use armature_scenegraph::mesh::MorphTarget;
        let mut p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
        let plain = primitive_upload_bytes(&p, false);
        assert!(!has_tangent_stream(&p));
        p.tangents = vec![Vec4::new(1.0, 0.0, 0.0, -1.0); 3];
        assert_eq!(tangent_stream(&p)[2], [1.0, 0.0, 0.0, -1.0]);
        assert_eq!(primitive_upload_bytes(&p, false), plain + 3 * 16);
        // Targets without TANGENT deltas keep two entries per vertex and target.
        p.morph_targets = vec![MorphTarget {
            positions: vec![Vec3::Z; 3],
            normals: Vec::new(),
            tangents: Vec::new(),
        }];
        assert_eq!(morph_stride(&p), 2);
        assert_eq!(morph_deltas(&p).len(), 3 * 2);
        p.morph_targets.push(MorphTarget {
            positions: Vec::new(),
            normals: vec![Vec3::X; 3],
            tangents: vec![Vec3::new(0.0, 2.0, 0.0); 3],
        });
        assert_eq!(morph_stride(&p), 3);
        let d = morph_deltas(&p);
        assert_eq!(d.len(), 3 * 2 * 3);
        // Vertex 1, target 0: position Z; target 1: normal X, tangent 2Y.
        assert_eq!(d[3 * 2], [0.0, 0.0, 1.0, 0.0]);
        assert_eq!(d[(2 + 1) * 3 + 1], [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(d[(2 + 1) * 3 + 2], [0.0, 2.0, 0.0, 0.0]);
        assert_eq!(
            primitive_upload_bytes(&p, true),
            plain + 3 * 16 + 16 + MIN_STORAGE_BYTES + 3 * 2 * 48
        );
        // Lines have no tangent frame.
        p.topology = Topology::Lines;
        assert!(!has_tangent_stream(&p));
        assert_eq!(morph_stride(&p), 2);
    }

    #[test]
    fn meshes_larger_than_the_buffer_limit_are_refused_with_advice() {
        let mesh = Mesh::from_primitive(
            Some("big".into()),
            Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]),
        );
        let id = armature_scenegraph::Assets::default()
            .meshes
            .insert(mesh.clone());
        assert!(check_fits(id, &mesh, 3 * 48).is_ok());
        let err = check_fits(id, &mesh, 100).unwrap_err();
        assert!(
            matches!(
                err,
                RenderError::MeshTooBig {
                    bytes: 144,
                    limit: 100,
                    primitive: 0,
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("split the mesh"), "{err}");
    }
}
