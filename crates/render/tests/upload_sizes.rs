//! `gpu_mesh::upload_bytes`: the bytes the renderer uploads per primitive, by hand from the
//! buffer layouts (48-byte vertices, u32 indices, 16 bytes of deformation counts, 64-byte
//! skin influences, 32 bytes of morph deltas a vertex and target, 64-byte empty buffers),
//! and linear in the primitives.

use armature_render::gpu_mesh::{
    MIN_STORAGE_BYTES, PrimitiveDeform, SkinVertex, Vertex, upload_bytes,
};
use armature_scenegraph::{Mesh, Primitive};
use glam::Vec3;

fn tri() -> Primitive {
    Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2])
}

#[test]
fn sizes_are_the_buffer_layouts() {
    assert_eq!(std::mem::size_of::<Vertex>(), 48);
    assert_eq!(std::mem::size_of::<SkinVertex>(), 64);
    assert_eq!(std::mem::size_of::<PrimitiveDeform>(), 16);
    assert_eq!(MIN_STORAGE_BYTES, 64);
    let plain = Mesh::from_primitive(None, tri());
    assert_eq!(upload_bytes(&plain), vec![3 * 48 + 3 * 4]);
    // Two morph targets: 16 of counts + 64 (empty skin buffer) + 3·2·32 of deltas; the
    // mesh's other primitive, without targets, gets the deformation buffers too.
    let mut morphed = tri();
    morphed.morph_targets = vec![Default::default(); 2];
    let mesh = Mesh {
        name: None,
        primitives: vec![morphed, tri(), Primitive::default()],
        weights: Vec::new(),
    };
    assert_eq!(
        upload_bytes(&mesh),
        vec![156 + 16 + 64 + 192, 156 + 16 + 64 + 64, 0]
    );
}

#[test]
fn many_parts_are_sized_in_linear_time() {
    // 2^16 primitives (the COLLADA file that took 37 s to inspect): one pass.
    let mut last = tri();
    last.morph_targets = vec![Default::default()];
    let mut primitives = vec![tri(); 1 << 16];
    primitives.push(last);
    let mesh = Mesh {
        name: None,
        primitives,
        weights: Vec::new(),
    };
    let sizes = upload_bytes(&mesh);
    assert_eq!(sizes.len(), (1 << 16) + 1);
    assert_eq!(sizes[0], 156 + 16 + 64 + 64);
    assert_eq!(sizes[1 << 16], 156 + 16 + 64 + 3 * 32);
}
