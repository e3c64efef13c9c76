//! World bounds: the **exact** box around every vertex a node draws, in world space, and a
//! cheaper **conservative** box for culling.
//!
//! * [`Scene::bounds`] and [`Scene::node_bounds`] are exact: the box of every vertex the
//!   primitives' indices reference (all vertices of a non-indexed primitive), transformed
//!   by the node's world matrix; skinned and morphed meshes count in their current pose
//!   (morph weights, joint matrices of the last update: [`crate::deform`]). They equal what
//!   three.js's `Box3.setFromObject(object, true)`, trimesh and `gltf-transform inspect`
//!   compute (gltf-transform ignores skins and morph targets). A rotated mesh's exact box
//!   is usually smaller than its local box transformed.
//! * [`Scene::culling_bounds`] and [`Scene::node_culling_bounds`] are the conservative
//!   boxes: the mesh's local box (of all its positions) with its eight corners transformed
//!   (for deformed meshes the box of the deformed vertices). They always contain the exact
//!   box, cost eight points per node, and are what the renderer's shadow map encloses.
//!
//! Exact bounds cost no more than needed: a mesh asked for often
//! ([`HULL_AFTER_REQUESTS`] times: other nodes using it, or the same node again after it
//! moved) gets its [`HullPoints`] computed once and kept in the scene, keyed by the
//! mesh's asset revision (so an edited mesh is recomputed): the distinct referenced positions minus those strictly inside the convex
//! hull of their extreme points, which can never be extreme under an affine map. Every
//! later box of that mesh transforms only those points.
//!
//! ```
//! use armature_scenegraph::{Mesh, MeshRef, Primitive, Scene, Transform};
//! use glam::{Quat, Vec3};
//!
//! let mut scene = Scene::new();
//! // A unit triangle in the xy plane, rotated 45° about z.
//! let tri = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
//! let mesh = scene.assets.meshes.insert(Mesh::from_primitive(None, tri));
//! let node = scene.spawn(None, Transform::from_rotation(Quat::from_rotation_z(45f32.to_radians())))?;
//! scene.insert(node, MeshRef(mesh))?;
//! scene.update();
//! let exact = scene.node_bounds(node)?.unwrap();
//! let culling = scene.node_culling_bounds(node).unwrap();
//! let h = 0.5f32.sqrt();
//! assert!(exact.max.abs_diff_eq(Vec3::new(h, h, 0.0), 1e-6)); // the vertices themselves
//! assert!(culling.max.abs_diff_eq(Vec3::new(h, 2.0 * h, 0.0), 1e-6)); // the rotated square
//! assert_eq!(scene.bounds(), Some(exact));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use glam::{Affine3A, Vec3, Vec3A};

use crate::deform::{self, DeformError, is_deformed, node_joint_matrices, node_weights};
use crate::mesh::{Aabb, Mesh, MeshRef};
use crate::{MeshId, NodeId, Scene};

/// The points of a mesh that can be extreme under an affine map: its distinct referenced
/// positions, less those strictly inside the convex hull of their extreme points in 26
/// directions (see the [module docs](self)). The box of these points under any affine
/// matrix is the box of all the mesh's referenced positions under it.
///
/// ```
/// use armature_scenegraph::bounds::HullPoints;
/// use glam::{Affine3A, Quat, Vec3};
///
/// // A cube's corners and a 3×3×3 grid of points inside it: the inner points are dropped.
/// let corner = |i: usize| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2) as f32);
/// let inner = |i: usize| {
///     Vec3::new((i % 3) as f32, (i / 3 % 3) as f32, (i / 9) as f32) * 0.3 + Vec3::new(0.2, 0.25, 0.3)
/// };
/// let pts: Vec<Vec3> = (0..8).map(corner).chain((0..27).map(inner)).collect();
/// let hull = HullPoints::from_points(pts);
/// assert_eq!(hull.len(), 8);
/// let m = Affine3A::from_quat(Quat::from_rotation_z(0.3));
/// let b = hull.transformed_bounds(&m).unwrap();
/// assert!((b.max.z - 1.0).abs() < 1e-6);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HullPoints {
    points: Vec<Vec3A>,
    finite: bool,
}

impl HullPoints {
    /// The hull points of every vertex the mesh's primitives reference.
    pub fn from_mesh(mesh: &Mesh) -> HullPoints {
        let mut points = Vec::new();
        for p in &mesh.primitives {
            for_each_referenced(&p.positions, p.indices.as_deref(), |_, v| {
                points.push(Vec3A::from(v));
            });
        }
        Self::reduce(points)
    }

    /// The hull points of `points`.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> HullPoints {
        Self::reduce(points.into_iter().map(Vec3A::from).collect())
    }

    /// The points kept.
    pub fn points(&self) -> &[Vec3A] {
        &self.points
    }

    /// How many points are kept.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// `true` when there is no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The box of the points under `m`; `None` without points or when a point or the
    /// result is not finite.
    pub fn transformed_bounds(&self, m: &Affine3A) -> Option<Aabb> {
        if !self.finite {
            return None;
        }
        let mut acc = BoxAcc::new();
        for p in &self.points {
            acc.add(m.transform_point3a(*p));
        }
        acc.finish()
    }

    fn reduce(mut points: Vec<Vec3A>) -> HullPoints {
        if !points.iter().all(|p| p.is_finite()) {
            return HullPoints {
                points,
                finite: false,
            };
        }
        // The interior filter first (it is linear), then distinct positions among the
        // survivors (glTF repeats a position per normal or uv seam): sorting only what
        // is left.
        if points.len() > SMALL {
            drop_interior(&mut points);
        }
        let bits = |p: &Vec3A| p.to_array().map(f32::to_bits);
        points.sort_unstable_by_key(bits);
        points.dedup_by_key(|p| bits(p));
        HullPoints {
            points,
            finite: true,
        }
    }
}

/// Below this many points the interior filter costs more than it saves.
const SMALL: usize = 32;

/// The 13 direction pairs whose extreme points span the inner polytope: the axes, the
/// face diagonals and the body diagonals of a cube.
const DIRECTIONS: [[f32; 3]; 13] = [
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
    [0.0, 1.0, 1.0],
    [0.0, 1.0, -1.0],
    [1.0, 1.0, 1.0],
    [1.0, 1.0, -1.0],
    [1.0, -1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

/// Removes the points strictly inside (by a margin far above rounding) some tetrahedron
/// made of the extreme points' centroid and three extreme points (Akl–Toussaint). Such a
/// tetrahedron lies inside the convex hull of the other points, so a point strictly inside
/// it is never extreme in any direction: dropping it changes no box under any affine map,
/// not even by rounding, since the margin exceeds the error of transforming a point.
fn drop_interior(points: &mut Vec<Vec3A>) {
    let scale = points
        .iter()
        .fold(0.0f32, |s, p| s.max(p.abs().max_element()));
    if scale == 0.0 {
        return;
    }
    let mut ext: Vec<usize> = Vec::with_capacity(26);
    for d in DIRECTIONS {
        let d = Vec3A::from(d);
        let (mut lo, mut hi) = (0usize, 0usize);
        let (mut lo_v, mut hi_v) = (f32::INFINITY, f32::NEG_INFINITY);
        for (i, p) in points.iter().enumerate() {
            let s = d.dot(*p);
            if s < lo_v {
                (lo, lo_v) = (i, s);
            }
            if s > hi_v {
                (hi, hi_v) = (i, s);
            }
        }
        ext.extend([lo, hi]);
    }
    ext.sort_unstable();
    ext.dedup();
    let e: Vec<Vec3A> = ext.iter().map(|&i| points[i]).collect();
    if e.len() < 4 {
        return;
    }
    let c = e.iter().copied().sum::<Vec3A>() / e.len() as f32;
    let tol = scale * 1e-6;
    let margin = scale * 1e-5;
    // Tetrahedra (c, a, b, d) over the triangles of extreme points that support them all
    // (hull faces): as planes (unit outward normal, offset), four a tetrahedron.
    let mut tets: Vec<(f32, [(Vec3A, f32); 4])> = Vec::new();
    for i in 0..e.len() {
        for j in i + 1..e.len() {
            for k in j + 1..e.len() {
                let (a, b, d) = (e[i], e[j], e[k]);
                let n = (b - a).cross(d - a);
                let len = n.length();
                if len <= scale * scale * 1e-9 {
                    continue;
                }
                let n = n / len;
                let off = n.dot(a);
                let (mut below, mut above) = (true, true);
                for q in &e {
                    let side = n.dot(*q) - off;
                    below &= side <= tol;
                    above &= side >= -tol;
                }
                let face = below || above;
                if face && let Some(t) = tetrahedron(c, a, b, d) {
                    // Six times the volume: the face's doubled area times the apex's height.
                    tets.push((len * (n.dot(c) - off).abs(), t));
                }
            }
        }
    }
    if tets.is_empty() {
        return;
    }
    // Largest first: most interior points are found inside one of the first few.
    tets.sort_unstable_by(|a, b| b.0.total_cmp(&a.0));
    let tets: Vec<[(Vec3A, f32); 4]> = tets.into_iter().map(|(_, t)| t).collect();
    points.retain(|p| {
        !tets
            .iter()
            .any(|t| t.iter().all(|(n, off)| n.dot(*p) - off < -margin))
    });
}

/// The four outward face planes of the tetrahedron `(c, a, b, d)`, or `None` when it is
/// flat.
fn tetrahedron(c: Vec3A, a: Vec3A, b: Vec3A, d: Vec3A) -> Option<[(Vec3A, f32); 4]> {
    let verts = [c, a, b, d];
    let mut out = [(Vec3A::ZERO, 0.0); 4];
    for (f, slot) in out.iter_mut().enumerate() {
        // The face opposite vertex f.
        let [p, q, r]: [Vec3A; 3] = {
            let mut v = [Vec3A::ZERO; 3];
            let mut n = 0;
            for (i, x) in verts.iter().enumerate() {
                if i != f {
                    v[n] = *x;
                    n += 1;
                }
            }
            v
        };
        let mut n = (q - p).cross(r - p).try_normalize()?;
        if n.dot(verts[f] - p) > 0.0 {
            n = -n;
        }
        *slot = (n, n.dot(p));
    }
    // Flat: the opposite vertex lies on a face's plane.
    let flat = out
        .iter()
        .zip(verts)
        .any(|((n, off), v)| (n.dot(v) - off).abs() < f32::EPSILON * v.abs().max_element());
    (!flat).then_some(out)
}

/// Calls `f` with the index and value of each position the indices reference, once each
/// and in index order (every position when there are no indices); indices out of range
/// are skipped.
fn for_each_referenced(
    positions: &[Vec3],
    indices: Option<&[u32]>,
    mut f: impl FnMut(usize, Vec3),
) {
    match indices {
        None => positions.iter().enumerate().for_each(|(i, v)| f(i, *v)),
        Some(indices) => {
            let mut used = vec![false; positions.len()];
            for &i in indices {
                if let Some(u) = used.get_mut(i as usize) {
                    *u = true;
                }
            }
            for (i, (v, u)) in positions.iter().zip(used).enumerate() {
                if u {
                    f(i, *v);
                }
            }
        }
    }
}

/// A running box.
struct BoxAcc {
    lo: Vec3A,
    hi: Vec3A,
    any: bool,
    finite: bool,
}

impl BoxAcc {
    fn new() -> Self {
        BoxAcc {
            lo: Vec3A::splat(f32::INFINITY),
            hi: Vec3A::splat(f32::NEG_INFINITY),
            any: false,
            finite: true,
        }
    }

    #[inline]
    fn add(&mut self, p: Vec3A) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
        self.any = true;
    }

    fn add_checked(&mut self, p: Vec3A) {
        self.finite &= p.is_finite();
        self.add(p);
    }

    fn finish(self) -> Option<Aabb> {
        (self.any && self.finite && self.lo.is_finite() && self.hi.is_finite()).then(|| Aabb {
            min: self.lo.into(),
            max: self.hi.into(),
        })
    }
}

/// The scene's cache of [`HullPoints`] per mesh (see the [module docs](self)).
#[derive(Debug, Default)]
pub(crate) struct HullCache {
    entries: Mutex<HashMap<MeshId, Entry>>,
}

#[derive(Debug)]
enum Entry {
    /// Asked for this many times at this revision, each answered by a direct pass; no
    /// hull kept yet.
    Seen(u64, u32),
    /// The hull points of this revision.
    Hull(u64, Arc<HullPoints>),
}

/// How many direct passes over a mesh's vertices answer its requests (per mesh revision)
/// before its [`HullPoints`] are built and kept. Building them costs tens of direct passes
/// (`cargo bench -p armature-loader --bench bounds`), so a mesh asked for a few times
/// (a one-off `inspect`, a mesh drawn by two nodes) is cheapest without them; one asked
/// for again and again (framing every frame, a Python loop, a mesh instanced many times)
/// pays for them after this many requests, and every later box transforms only the
/// hull points. Both paths give the same box to the bit.
pub const HULL_AFTER_REQUESTS: u32 = 16;

impl HullCache {
    /// The hull points of `mesh` once it has been asked for [`HULL_AFTER_REQUESTS`] times
    /// at this revision, else `None` (and the request is counted).
    fn get(&self, scene: &Scene, id: MeshId, mesh: &Mesh) -> Option<Arc<HullPoints>> {
        let revision = scene.assets.meshes.revision(id)?;
        let mut map = self.entries.lock().unwrap_or_else(PoisonError::into_inner);
        if map.len() > 2 * scene.assets.meshes.len() + 16 {
            map.retain(|k, _| scene.assets.meshes.contains_key(*k));
        }
        match map.get_mut(&id) {
            Some(Entry::Hull(r, h)) if *r == revision => return Some(h.clone()),
            Some(Entry::Seen(r, n)) if *r == revision && *n + 1 >= HULL_AFTER_REQUESTS => {}
            Some(Entry::Seen(r, n)) if *r == revision => {
                *n += 1;
                return None;
            }
            _ => {
                map.insert(id, Entry::Seen(revision, 1));
                return None;
            }
        }
        drop(map);
        // Built outside the lock; a concurrent builder just builds the same points.
        let hull = Arc::new(HullPoints::from_mesh(mesh));
        let mut map = self.entries.lock().unwrap_or_else(PoisonError::into_inner);
        map.insert(id, Entry::Hull(revision, hull.clone()));
        Some(hull)
    }
}

impl Scene {
    /// The exact world box of what `node` draws (see the [module docs](crate::bounds)):
    /// every referenced vertex of its mesh under its world matrix of the last update,
    /// skinned and morphed meshes posed. `Ok(None)` when the node draws nothing (no
    /// [`MeshRef`], a mesh without vertices, or non-finite positions).
    ///
    /// # Errors
    /// A stale or foreign id, a node not propagated yet ([`crate::SceneError`] inside
    /// [`DeformError::Scene`]), a mesh or skin missing from the assets, a vertex bound to a
    /// joint its skin lacks.
    pub fn node_bounds(&self, node: NodeId) -> Result<Option<Aabb>, DeformError> {
        let world = self.world(node)?;
        let Ok(&MeshRef(id)) = self.get::<MeshRef>(node) else {
            return Ok(None);
        };
        let mesh = self.assets.meshes.get(id).ok_or(DeformError::MissingMesh)?;
        if is_deformed(self, node, mesh) {
            return deformed_bounds(self, node, mesh, &world);
        }
        if let Some(hull) = self.hulls.get(self, id, mesh) {
            return Ok(hull.transformed_bounds(&world));
        }
        let mut acc = BoxAcc::new();
        for p in &mesh.primitives {
            for_each_referenced(&p.positions, p.indices.as_deref(), |_, v| {
                acc.add_checked(world.transform_point3a(v.into()));
            });
        }
        Ok(acc.finish())
    }

    /// The exact world box of everything the scene draws: the union of
    /// [`Scene::node_bounds`] over the nodes with a [`MeshRef`] (nodes whose box cannot be
    /// computed — not propagated, a broken skin — are left out); `None` when nothing is
    /// drawn.
    pub fn bounds(&self) -> Option<Aabb> {
        self.iter::<MeshRef>()
            .filter_map(|(id, _)| self.node_bounds(id).ok().flatten())
            .reduce(Aabb::union)
    }

    /// The conservative world box of what `node` draws: its mesh's local box with the
    /// corners transformed by the node's world matrix (a deformed mesh: the box of its
    /// deformed vertices, transformed the same way). Contains [`Scene::node_bounds`].
    /// `None` without a mesh, for a stale id or before propagation.
    pub fn node_culling_bounds(&self, node: NodeId) -> Option<Aabb> {
        let MeshRef(mesh_id) = *self.get::<MeshRef>(node).ok()?;
        let mesh = self.assets.meshes.get(mesh_id)?;
        let world = self.world(node).ok()?;
        if !is_deformed(self, node, mesh) {
            return Some(mesh.bounds()?.transformed(&world));
        }
        let (deformed, placement) = deform::deformed_mesh(self, node).ok()?;
        Some(deformed.bounds()?.transformed(&placement))
    }

    /// The union of [`Scene::node_culling_bounds`] over the drawn nodes: the box a shadow
    /// map or a culling pass can use. Contains [`Scene::bounds`].
    pub fn culling_bounds(&self) -> Option<Aabb> {
        self.iter::<MeshRef>()
            .filter_map(|(id, _)| self.node_culling_bounds(id))
            .reduce(Aabb::union)
    }
}

/// The exact box of a morphed or skinned node: positions morphed with the node's weights,
/// skinned with its joint matrices (world space) or else placed by its world matrix.
fn deformed_bounds(
    scene: &Scene,
    node: NodeId,
    mesh: &Mesh,
    world: &Affine3A,
) -> Result<Option<Aabb>, DeformError> {
    let weights = node_weights(scene, node, mesh);
    let joints = node_joint_matrices(scene, node)?;
    let mut acc = BoxAcc::new();
    for p in &mesh.primitives {
        let mut pos = p.positions.clone();
        for (t, &w) in p.morph_targets.iter().zip(&weights) {
            if w != 0.0 {
                for (x, d) in pos.iter_mut().zip(&t.positions) {
                    *x += *d * w;
                }
            }
        }
        let skin = joints.as_deref().filter(|_| p.is_skinned());
        let mut err = None;
        for_each_referenced(&pos, p.indices.as_deref(), |i, x| {
            let q = match skin {
                Some(j) => match deform::skin_matrix(p, i, j) {
                    Ok(m) => Affine3A::from_mat4(m).transform_point3a(x.into()),
                    Err(e) => {
                        err.get_or_insert(e);
                        return;
                    }
                },
                None => world.transform_point3a(x.into()),
            };
            acc.add_checked(q);
        });
        if let Some(e) = err {
            return Err(e);
        }
    }
    Ok(acc.finish())
}
