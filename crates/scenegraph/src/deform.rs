//! Deformation on the CPU: morph targets, then linear blend skinning — the reference the
//! renderer's vertex shader is tested against, and the positions physics, picking and
//! bounds need.
//!
//! For each vertex, in this order (glTF 2.0, §3.7.3):
//!
//! 1. **Morph**: `p = p₀ + Σₜ wₜ · Δpₜ` and `n = n₀ + Σₜ wₜ · Δnₜ` (the node's
//!    [`MorphWeights`], else the mesh's default weights, else zeros: [`node_weights`]).
//! 2. **Skin** (primitives with JOINTS_0/WEIGHTS_0 on a node with a [`SkinRef`]): the
//!    blended matrix `B = Σᵢ wᵢ · Jᵢ` over up to eight influences (JOINTS_0/WEIGHTS_0 and
//!    JOINTS_1/WEIGHTS_1), `Jᵢ` the joint matrices ([`Skin::joint_matrices`](crate::Skin::joint_matrices)); the
//!    position is `B · p` **in world space** (the mesh node's transform does not apply) and
//!    the normal `(B⁻¹)ᵀ · n` ([`armature_math::normal_matrix`]), normalised.
//!
//! Weights are used as the file gives them unless their sum is off from 1 by more than the
//! glTF validator's tolerance (2·10⁻⁷ per non-zero weight, `ACCESSOR_WEIGHTS_NON_NORMALIZED`),
//! in which case they are divided by their sum; a vertex whose weights are all zero is left
//! in its (morphed) bind position (`B` = identity), since the specification gives it no
//! place. Normalized integer weights (u8, u16) are decoded by the loader (`c / 255`,
//! `c / 65535`); joint indices are u8 or u16 in the file and `u16` here.
//!
//! With the `parallel` feature, primitives of 16 384 vertices or more are skinned on
//! rayon's pool by ranges of vertices (bit for bit the serial result; an error names the
//! first bad vertex, as serially). The library starts no threads of its own.
//!
//! ```
//! use armature_scenegraph::deform::{deform_primitive, DeformInput};
//! use armature_scenegraph::Primitive;
//! use glam::{Mat4, Vec3, Vec4};
//!
//! let mut p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
//! p.joints = vec![[0, 1, 0, 0]; 3];
//! p.weights = vec![Vec4::new(0.5, 0.5, 0.0, 0.0); 3];
//! let joints = [Mat4::IDENTITY, Mat4::from_translation(Vec3::Z * 2.0)];
//! let d = deform_primitive(&p, DeformInput { weights: &[], joints: Some(&joints) })?;
//! assert_eq!(d.positions[1], Vec3::new(1.0, 0.0, 1.0)); // halfway between the joints
//! # Ok::<(), armature_scenegraph::deform::DeformError>(())
//! ```

use armature_math::normal_matrix;
use glam::{Affine3A, Mat3A, Mat4, Vec3, Vec4};

use crate::mesh::{Aabb, Mesh, MeshRef, Primitive};
use crate::morph::MorphWeights;
use crate::skin::SkinRef;
use crate::{NodeId, Scene, SceneError};

/// The validator's tolerance on a vertex's weight sum, per non-zero weight.
pub const WEIGHT_SUM_TOLERANCE_PER_WEIGHT: f32 = 2e-7;

/// Why a primitive cannot be deformed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DeformError {
    /// A vertex names a joint the skin does not have.
    #[error("vertex {vertex} is bound to joint {joint}, but the skin has {joints} joints")]
    JointOutOfRange {
        /// The vertex.
        vertex: usize,
        /// The joint index.
        joint: u16,
        /// The skin's joint count.
        joints: usize,
    },
    /// A skinning attribute has another length than POSITION.
    #[error("{attribute} has {len} entries for {vertices} vertices")]
    AttributeLength {
        /// JOINTS_n or WEIGHTS_n.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// The vertex count.
        vertices: usize,
    },
    /// The node, its mesh or its skin is not there.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The node's mesh is not in the scene's assets.
    #[error("the node's mesh is not in the scene's assets")]
    MissingMesh,
    /// The node's skin is not in the scene's assets.
    #[error("the node's skin is not in the scene's assets")]
    MissingSkin,
}

/// What a primitive is deformed with.
#[derive(Clone, Copy, Debug, Default)]
pub struct DeformInput<'a> {
    /// Morph weights, one per target (missing ones count as zero).
    pub weights: &'a [f32],
    /// Joint matrices of the node's skin, or `None` for no skinning.
    pub joints: Option<&'a [Mat4]>,
}

/// A deformed primitive's positions and normals (normals empty when the primitive has
/// none). Skinned: world space; only morphed: the mesh's own space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Deformed {
    /// Positions, one per vertex.
    pub positions: Vec<Vec3>,
    /// Unit normals, one per vertex, or empty.
    pub normals: Vec<Vec3>,
    /// The positions are in world space (the primitive was skinned).
    pub world_space: bool,
}

/// The up to eight (joint, weight) influences of vertex `v`, renormalised as the
/// [module docs](self) say; `None` when all weights are zero.
pub fn influences(p: &Primitive, v: usize) -> Option<[(u16, f32); 8]> {
    let mut out = [(0u16, 0.0f32); 8];
    let sets = [(&p.joints, &p.weights), (&p.joints_1, &p.weights_1)];
    for (s, (joints, weights)) in sets.into_iter().enumerate() {
        if let (Some(j), Some(w)) = (joints.get(v), weights.get(v)) {
            for k in 0..4 {
                out[s * 4 + k] = (j[k], w[k]);
            }
        }
    }
    let sum: f32 = out.iter().map(|i| i.1).sum();
    let nonzero = out.iter().filter(|i| i.1 != 0.0).count();
    if nonzero == 0 || sum == 0.0 {
        return None;
    }
    if (sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE_PER_WEIGHT * nonzero as f32 {
        for i in &mut out {
            i.1 /= sum;
        }
    }
    Some(out)
}

/// The blended skinning matrix `Σ wᵢ · joints[jᵢ]` of vertex `v` (identity when its
/// weights are all zero). Influences of weight zero are skipped, so their joint index is
/// not checked.
///
/// # Errors
/// [`DeformError::JointOutOfRange`].
pub fn skin_matrix(p: &Primitive, v: usize, joints: &[Mat4]) -> Result<Mat4, DeformError> {
    let Some(inf) = influences(p, v) else {
        return Ok(Mat4::IDENTITY);
    };
    let mut m = Mat4::ZERO;
    for (j, w) in inf {
        if w == 0.0 {
            continue;
        }
        let joint = joints.get(j as usize).ok_or(DeformError::JointOutOfRange {
            vertex: v,
            joint: j,
            joints: joints.len(),
        })?;
        m += *joint * w;
    }
    Ok(m)
}

/// Morphed positions and normals (mesh space) of `p` with `weights`.
pub fn morph(p: &Primitive, weights: &[f32]) -> (Vec<Vec3>, Vec<Vec3>) {
    let mut pos = p.positions.clone();
    let mut nrm = p.normals.clone();
    for (t, &w) in p.morph_targets.iter().zip(weights) {
        if w == 0.0 {
            continue;
        }
        for (x, d) in pos.iter_mut().zip(&t.positions) {
            *x += *d * w;
        }
        for (x, d) in nrm.iter_mut().zip(&t.normals) {
            *x += *d * w;
        }
    }
    (pos, nrm)
}

/// `p` morphed, then skinned (see the [module docs](self)).
///
/// # Errors
/// [`DeformError::JointOutOfRange`], [`DeformError::AttributeLength`].
pub fn deform_primitive(p: &Primitive, input: DeformInput<'_>) -> Result<Deformed, DeformError> {
    let (mut positions, mut normals) = morph(p, input.weights);
    let skinned = input.joints.filter(|_| p.is_skinned());
    if let Some(joints) = skinned {
        let n = p.positions.len();
        for (attribute, len) in [
            ("JOINTS_0", p.joints.len()),
            ("WEIGHTS_0", p.weights.len()),
            ("JOINTS_1", p.joints_1.len()),
            ("WEIGHTS_1", p.weights_1.len()),
        ] {
            if len != 0 && len != n {
                return Err(DeformError::AttributeLength {
                    attribute,
                    len,
                    vertices: n,
                });
            }
        }
        if skin_parallel(&mut positions, &mut normals, p, joints).is_err() {
            // Report the first bad vertex, as the serial loop does (errors are rare).
            (positions, normals) = morph(p, input.weights);
            skin_range(0, &mut positions, &mut normals, p, joints)?;
        }
    } else {
        for nv in &mut normals {
            *nv = nv.normalize_or_zero();
        }
    }
    Ok(Deformed {
        positions,
        normals,
        world_space: skinned.is_some(),
    })
}

/// Skins vertices `first..first + positions.len()` in place (`normals`: the same vertices'
/// normals, or fewer).
fn skin_range(
    first: usize,
    positions: &mut [Vec3],
    normals: &mut [Vec3],
    p: &Primitive,
    joints: &[Mat4],
) -> Result<(), DeformError> {
    for (k, pos) in positions.iter_mut().enumerate() {
        let m = Affine3A::from_mat4(skin_matrix(p, first + k, joints)?);
        *pos = m.transform_point3(*pos);
        if let Some(nv) = normals.get_mut(k) {
            *nv = (normal_matrix(m.matrix3).matrix * *nv).normalize_or_zero();
        }
    }
    Ok(())
}

/// Meshes of fewer vertices are skinned on the calling thread.
#[cfg(feature = "parallel")]
const PARALLEL_MIN_VERTICES: usize = 16 * 1024;

/// [`skin_range`] over all vertices: on rayon's pool by ranges of vertices (at least
/// 2 048, four per thread) for large meshes with the `parallel` feature, bit for bit the
/// serial result (every vertex is computed alone). An error is some bad vertex, not
/// necessarily the first (the caller then reruns serially).
fn skin_parallel(
    positions: &mut [Vec3],
    normals: &mut [Vec3],
    p: &Primitive,
    joints: &[Mat4],
) -> Result<(), DeformError> {
    #[cfg(feature = "parallel")]
    {
        let n = positions.len();
        let threads = rayon::current_num_threads();
        let aligned = normals.len() == n || normals.is_empty();
        if n >= PARALLEL_MIN_VERTICES && threads > 1 && aligned {
            use rayon::prelude::*;
            let chunk = n.div_ceil(4 * threads).max(2048);
            if normals.is_empty() {
                return positions
                    .par_chunks_mut(chunk)
                    .enumerate()
                    .try_for_each(|(c, pos)| skin_range(c * chunk, pos, &mut [], p, joints));
            }
            return positions
                .par_chunks_mut(chunk)
                .zip(normals.par_chunks_mut(chunk))
                .enumerate()
                .try_for_each(|(c, (pos, nrm))| skin_range(c * chunk, pos, nrm, p, joints));
        }
    }
    skin_range(0, positions, normals, p, joints)
}

/// The morph weights `node` draws `mesh` with: its [`MorphWeights`], else the mesh's
/// default weights, else zeros (one per target).
pub fn node_weights(scene: &Scene, node: NodeId, mesh: &Mesh) -> Vec<f32> {
    if let Ok(w) = scene.get::<MorphWeights>(node) {
        return w.0.clone();
    }
    if !mesh.weights.is_empty() {
        return mesh.weights.clone();
    }
    vec![0.0; mesh.morph_target_count()]
}

/// `true` when `node` draws `mesh` deformed: the mesh has morph targets, or the node has
/// a [`SkinRef`] and some primitive is skinned.
pub fn is_deformed(scene: &Scene, node: NodeId, mesh: &Mesh) -> bool {
    mesh.morph_target_count() > 0
        || (scene.get::<SkinRef>(node).is_ok() && mesh.primitives.iter().any(|p| p.is_skinned()))
}

/// The joint matrices of `node`'s skin in the scene's propagated pose, or `None` when it
/// has no [`SkinRef`].
///
/// # Errors
/// [`DeformError::MissingSkin`], or a joint that is stale or not propagated.
pub fn node_joint_matrices(scene: &Scene, node: NodeId) -> Result<Option<Vec<Mat4>>, DeformError> {
    let Ok(SkinRef(id)) = scene.get::<SkinRef>(node) else {
        return Ok(None);
    };
    let skin = scene
        .assets
        .skins
        .get(*id)
        .ok_or(DeformError::MissingSkin)?;
    Ok(Some(skin.joint_matrices(scene)?))
}

/// The mesh `node` draws, deformed into its current pose: every primitive morphed and,
/// with a skin, skinned. Returns the mesh and the matrix that places it in the world: the
/// node's world matrix, or the identity when some primitive was skinned (skinned
/// positions are world positions). A mesh mixing skinned and unskinned primitives on a
/// skinned node gets the unskinned ones transformed by the node's world matrix here, so
/// the whole mesh is in world space.
///
/// # Errors
/// The node or its mesh is missing ([`SceneError`]), [`DeformError`]s of the primitives.
pub fn deformed_mesh(scene: &Scene, node: NodeId) -> Result<(Mesh, Affine3A), DeformError> {
    let MeshRef(mesh_id) = *scene.get::<MeshRef>(node)?;
    let mesh = scene
        .assets
        .meshes
        .get(mesh_id)
        .ok_or(DeformError::MissingMesh)?;
    let weights = node_weights(scene, node, mesh);
    let joints = node_joint_matrices(scene, node)?;
    let world = scene.world(node)?;
    let skinned = joints.is_some() && mesh.primitives.iter().any(|p| p.is_skinned());
    let mut out = mesh.clone();
    for (dst, src) in out.primitives.iter_mut().zip(&mesh.primitives) {
        let d = deform_primitive(
            src,
            DeformInput {
                weights: &weights,
                joints: joints.as_deref(),
            },
        )?;
        dst.positions = d.positions;
        dst.normals = d.normals;
        dst.tangents = deform_tangents(
            src,
            DeformInput {
                weights: &weights,
                joints: joints.as_deref(),
            },
        )?;
        if skinned && !d.world_space {
            let nm = normal_matrix(world.matrix3).matrix;
            for p in &mut dst.positions {
                *p = world.transform_point3(*p);
            }
            for n in &mut dst.normals {
                *n = (nm * *n).normalize_or_zero();
            }
            for t in &mut dst.tangents {
                *t = carry_tangent(world.matrix3, *t);
            }
        }
        dst.morph_targets.clear();
        dst.joints.clear();
        dst.weights.clear();
        dst.joints_1.clear();
        dst.weights_1.clear();
    }
    out.weights.clear();
    let placement = if skinned { Affine3A::IDENTITY } else { world };
    Ok((out, placement))
}

/// The exact world-space bounds of what `node` draws in the current pose:
/// [`Scene::node_bounds`] (every referenced vertex, deformed meshes posed), `None` where
/// that is `Ok(None)` or an error. [`Scene::node_culling_bounds`] is the cheaper
/// conservative box.
pub fn node_world_bounds(scene: &Scene, node: NodeId) -> Option<Aabb> {
    scene.node_bounds(node).ok().flatten()
}

/// The tangents of `p` (xyz, bitangent sign w) morphed by the targets' TANGENT deltas,
/// then, when skinned, carried by each vertex's blended matrix `B` as surface directions
/// (`B · t`, normalised), with `w` flipped where `B` mirrors (`(B⁻¹)ᵀ n × B t` then points
/// against `B b`): what the renderer's vertex shader does for normal maps. Empty when
/// `p` has no tangents.
///
/// # Errors
/// [`DeformError::JointOutOfRange`].
pub fn deform_tangents(p: &Primitive, input: DeformInput<'_>) -> Result<Vec<Vec4>, DeformError> {
    if p.tangents.len() != p.positions.len() {
        return Ok(Vec::new());
    }
    let mut out = p.tangents.clone();
    for (t, &w) in p.morph_targets.iter().zip(input.weights) {
        if w == 0.0 {
            continue;
        }
        for (x, d) in out.iter_mut().zip(&t.tangents) {
            *x += (*d * w).extend(0.0);
        }
    }
    match input.joints.filter(|_| p.is_skinned()) {
        Some(joints) => {
            for (v, t) in out.iter_mut().enumerate() {
                let m = Affine3A::from_mat4(skin_matrix(p, v, joints)?);
                *t = carry_tangent(m.matrix3, *t);
            }
        }
        None => {
            for t in &mut out {
                *t = t.truncate().normalize_or_zero().extend(t.w);
            }
        }
    }
    Ok(out)
}

/// A tangent carried by the linear map `m`: `m · t` normalised, `w` times the sign of
/// `det m`.
fn carry_tangent(m: Mat3A, t: Vec4) -> Vec4 {
    let dir = (m * t.truncate()).normalize_or_zero();
    let sign = if m.determinant() < 0.0 { -1.0 } else { 1.0 };
    dir.extend(t.w * sign)
}
