//! Picking: the nearest triangle a ray hits ([`Scene::pick`]), against the exact, posed
//! triangles the scene draws — what a game or an editor asks first after drawing ("what
//! is under the mouse?").
//!
//! * Every node with a [`MeshRef`] takes part; only triangle primitives can be hit
//!   (points and lines have no area). Both sides of a triangle count, whatever the
//!   material's culling.
//! * A rigid mesh is tested in its own space: the ray goes through the inverse of the
//!   node's world matrix (which keeps the ray's parameter, so distances stay world
//!   distances) into a bounding-volume hierarchy ([`MeshBvh`]) built over the mesh's
//!   triangles the first time the mesh is picked and kept in the scene, keyed by the
//!   mesh's asset revision (an edited mesh gets a new one). Each node is first tested
//!   against its world box, so a miss costs a box test per node.
//! * A skinned or morphed mesh is deformed into its current pose (the CPU deformation of
//!   [`crate::deform`], as of the last update) and its world-space triangles are tested
//!   one by one: a hierarchy over them would be stale at the next pose, and building it
//!   costs more than the one pass. So is a node whose world matrix is singular.
//! * Nodes whose geometry cannot be computed (a broken skin) are left out, as
//!   [`Scene::bounds`] leaves them out.
//!
//! ```
//! use armature_scenegraph::pick::Ray;
//! use armature_scenegraph::{Mesh, MeshRef, Primitive, Scene, Transform};
//! use glam::Vec3;
//!
//! let mut scene = Scene::new();
//! let quad = Primitive::triangles(
//!     vec![Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(-1.0, 1.0, 0.0)],
//!     vec![0, 1, 2, 0, 2, 3],
//! );
//! let mesh = scene.assets.meshes.insert(Mesh::from_primitive(None, quad));
//! let node = scene.spawn(None, Transform::from_translation(Vec3::new(0.0, 0.0, -5.0)))?;
//! scene.insert(node, MeshRef(mesh))?;
//! scene.update();
//!
//! let ray = Ray::new(Vec3::new(0.5, 0.25, 0.0), Vec3::NEG_Z)?;
//! let hit = scene.pick(&ray)?.expect("the quad is straight ahead");
//! assert_eq!((hit.node, hit.primitive, hit.triangle), (node, 0, 0));
//! assert!((hit.distance - 5.0).abs() < 1e-6);
//! assert!(hit.point.abs_diff_eq(Vec3::new(0.5, 0.25, -5.0), 1e-6));
//! assert!(hit.normal.abs_diff_eq(Vec3::Z, 1e-6));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};

use glam::{Affine3A, Vec3};

use crate::deform::{deformed_mesh, is_deformed};
use crate::mesh::{Aabb, Primitive, Topology};
use crate::{MeshId, MeshRef, NodeId, Scene, SceneError};

/// A half-line: the points `origin + t · direction` for `t ≥ 0`, `direction` a unit
/// vector (so `t` is a distance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where it starts.
    pub origin: Vec3,
    /// Its unit direction.
    pub direction: Vec3,
}

/// Why a ray query cannot be answered.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PickError {
    /// The ray's origin is not finite, or its direction is zero or not finite.
    #[error(
        "a ray needs a finite origin and a finite, non-zero direction (origin {origin}, direction {direction})"
    )]
    BadRay {
        /// The origin given.
        origin: Vec3,
        /// The direction given.
        direction: Vec3,
    },
    /// The scene has nodes that were not propagated (call [`Scene::update`] first).
    #[error(transparent)]
    Scene(#[from] SceneError),
}

impl Ray {
    /// A ray from `origin` along `direction` (any length; it is normalised).
    ///
    /// # Errors
    /// [`PickError::BadRay`].
    pub fn new(origin: Vec3, direction: Vec3) -> Result<Ray, PickError> {
        let unit = direction.normalize_or_zero();
        if !origin.is_finite() || unit == Vec3::ZERO || !unit.is_finite() {
            return Err(PickError::BadRay { origin, direction });
        }
        Ok(Ray {
            origin,
            direction: unit,
        })
    }

    /// The point at distance `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.direction * t
    }
}

/// The nearest triangle a ray hits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The node that draws it.
    pub node: NodeId,
    /// The primitive's index in the node's mesh.
    pub primitive: usize,
    /// The triangle's index in the primitive (its vertices are indices `3·triangle ..
    /// 3·triangle + 3`, or those vertices of a primitive without indices).
    pub triangle: usize,
    /// The distance along the ray (world units).
    pub distance: f32,
    /// The point hit, in world space.
    pub point: Vec3,
    /// The triangle's unit normal in world space, on its front side (counter-clockwise
    /// winding, as drawn: a mirrored node's triangles are turned the way it draws them).
    pub normal: Vec3,
}

/// The triangle `k` of `p` as vertex indices; `None` past the end or out of range.
fn triangle(p: &Primitive, k: usize) -> Option<[usize; 3]> {
    let t = match &p.indices {
        Some(ix) => {
            let s = ix.get(3 * k..3 * k + 3)?;
            [s[0] as usize, s[1] as usize, s[2] as usize]
        }
        None => [3 * k, 3 * k + 1, 3 * k + 2],
    };
    t.iter().all(|&v| v < p.positions.len()).then_some(t)
}

/// The number of triangles of a triangle primitive.
fn triangle_count(p: &Primitive) -> usize {
    if p.topology != Topology::Triangles {
        return 0;
    }
    p.indices.as_ref().map_or(p.positions.len(), Vec::len) / 3
}

/// Möller–Trumbore: the ray parameter `t ≥ 0` where `o + t·d` crosses the triangle
/// (either side), or `None`. `d` need not be a unit vector.
pub(crate) fn ray_triangle(o: Vec3, d: Vec3, [a, b, c]: [Vec3; 3]) -> Option<f32> {
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t >= 0.0 && t.is_finite()).then_some(t)
}

/// The ray parameters where `o + t·d` enters and leaves `b` (slab test), if it does at
/// some `t ≥ 0`.
fn ray_box(o: Vec3, inv_d: Vec3, b: &Aabb) -> Option<(f32, f32)> {
    let t1 = (b.min - o) * inv_d;
    let t2 = (b.max - o) * inv_d;
    // NaN (0 · ∞ on a slab's plane) is dropped by min/max.
    let near = t1.min(t2).max_element().max(0.0);
    let far = t1.max(t2).min_element();
    (near <= far).then_some((near, far))
}

/// A bounding-volume hierarchy over one mesh's triangles, in the mesh's own space:
/// boxes split at the median of the triangles' centres along their longest side, at
/// most [`MeshBvh::LEAF`] triangles a leaf.
#[derive(Clone, Debug, Default)]
pub struct MeshBvh {
    nodes: Vec<BvhNode>,
    /// (primitive, triangle) of each leaf slot.
    triangles: Vec<(u32, u32)>,
}

#[derive(Clone, Copy, Debug)]
struct BvhNode {
    bounds: Aabb,
    /// A leaf: its first slot in `triangles`; an inner node: its second child (the first
    /// is the next node).
    start: u32,
    /// Triangles of a leaf; 0 for an inner node.
    count: u32,
}

impl MeshBvh {
    /// The most triangles in one leaf.
    pub const LEAF: usize = 4;

    /// The hierarchy of `mesh`'s triangle primitives (triangles with a vertex out of
    /// range or a non-finite position are left out).
    pub fn new(mesh: &crate::Mesh) -> MeshBvh {
        let mut items: Vec<(u32, u32, Aabb, Vec3)> = Vec::new();
        for (pi, p) in mesh.primitives.iter().enumerate() {
            for k in 0..triangle_count(p) {
                let Some(t) = triangle(p, k) else { continue };
                let v = t.map(|i| p.positions[i]);
                let Some(b) = Aabb::from_points(v) else {
                    continue;
                };
                if b.min.is_finite() && b.max.is_finite() {
                    items.push((pi as u32, k as u32, b, b.center()));
                }
            }
        }
        let mut bvh = MeshBvh {
            nodes: Vec::with_capacity(2 * items.len() / Self::LEAF + 1),
            triangles: Vec::with_capacity(items.len()),
        };
        if !items.is_empty() {
            bvh.build(&mut items);
        }
        bvh
    }

    /// The triangles it holds.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether it holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    fn build(&mut self, items: &mut [(u32, u32, Aabb, Vec3)]) {
        let bounds = items
            .iter()
            .map(|i| i.2)
            .reduce(Aabb::union)
            .unwrap_or(Aabb {
                min: Vec3::ZERO,
                max: Vec3::ZERO,
            });
        let at = self.nodes.len();
        if items.len() <= Self::LEAF {
            self.nodes.push(BvhNode {
                bounds,
                start: self.triangles.len() as u32,
                count: items.len() as u32,
            });
            self.triangles.extend(items.iter().map(|i| (i.0, i.1)));
            return;
        }
        let centres = Aabb::from_points(items.iter().map(|i| i.3)).unwrap_or(bounds);
        let axis = (centres.max - centres.min).max_position();
        let mid = items.len() / 2;
        items.select_nth_unstable_by(mid, |a, b| a.3[axis].total_cmp(&b.3[axis]));
        self.nodes.push(BvhNode {
            bounds,
            start: 0,
            count: 0,
        });
        let (left, right) = items.split_at_mut(mid);
        self.build(left);
        self.nodes[at].start = self.nodes.len() as u32;
        self.build(right);
    }

    /// The nearest (ray parameter, primitive, triangle) of `mesh` that `o + t·d` hits
    /// with `t < limit`, the mesh being the one this hierarchy was built from.
    fn nearest(
        &self,
        mesh: &crate::Mesh,
        o: Vec3,
        d: Vec3,
        mut limit: f32,
    ) -> Option<(f32, usize, usize)> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv_d = d.recip();
        let mut best = None;
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let n = self.nodes[i];
            match ray_box(o, inv_d, &n.bounds) {
                Some((near, _)) if near < limit => {}
                _ => continue,
            }
            if n.count == 0 {
                // Visit the nearer child first (pushed last).
                let (a, b) = (i + 1, n.start as usize);
                let da = ray_box(o, inv_d, &self.nodes[a].bounds).map_or(f32::INFINITY, |r| r.0);
                let db = ray_box(o, inv_d, &self.nodes[b].bounds).map_or(f32::INFINITY, |r| r.0);
                if da <= db {
                    stack.extend([b, a]);
                } else {
                    stack.extend([a, b]);
                }
                continue;
            }
            for &(pi, k) in &self.triangles[n.start as usize..(n.start + n.count) as usize] {
                let p = &mesh.primitives[pi as usize];
                let Some(t) = triangle(p, k as usize) else {
                    continue;
                };
                if let Some(t) = ray_triangle(o, d, t.map(|v| p.positions[v]))
                    && t < limit
                {
                    limit = t;
                    best = Some((t, pi as usize, k as usize));
                }
            }
        }
        best
    }
}

/// The scene's hierarchies per mesh, keyed by asset revision (see the [module docs](self)).
#[derive(Debug, Default)]
pub(crate) struct BvhCache {
    entries: Mutex<HashMap<MeshId, (u64, Arc<MeshBvh>)>>,
}

impl BvhCache {
    /// The hierarchy of mesh `id` at its current revision, built now if needed.
    fn get(&self, scene: &Scene, id: MeshId, mesh: &crate::Mesh) -> Option<Arc<MeshBvh>> {
        let revision = scene.assets.meshes.revision(id)?;
        {
            let mut map = self.entries.lock().unwrap_or_else(PoisonError::into_inner);
            if map.len() > 2 * scene.assets.meshes.len() + 16 {
                map.retain(|k, _| scene.assets.meshes.contains_key(*k));
            }
            if let Some((r, b)) = map.get(&id)
                && *r == revision
            {
                return Some(b.clone());
            }
        }
        // Built outside the lock; a concurrent builder just builds the same hierarchy.
        let bvh = Arc::new(MeshBvh::new(mesh));
        let mut map = self.entries.lock().unwrap_or_else(PoisonError::into_inner);
        map.insert(id, (revision, bvh.clone()));
        Some(bvh)
    }
}

/// The unit front-side normal of the triangle `[a, b, c]` placed by `m`.
fn world_normal(m: &Affine3A, [a, b, c]: [Vec3; 3]) -> Vec3 {
    let (a, b, c) = (
        m.transform_point3(a),
        m.transform_point3(b),
        m.transform_point3(c),
    );
    let n = (b - a).cross(c - a);
    // A mirroring matrix turns the winding; the renderer draws such triangles the other
    // way round, so their front is the other side.
    let sign = if m.matrix3.determinant() < 0.0 {
        -1.0
    } else {
        1.0
    };
    (n * sign).normalize_or_zero()
}

impl Scene {
    /// The nearest triangle `ray` hits among everything the scene draws, in the pose of
    /// the last [`Scene::update`] (see the [module docs](crate::pick)); `None` when it
    /// hits nothing.
    ///
    /// # Errors
    /// [`PickError::Scene`] with [`SceneError::NotPropagated`] when a drawn node was not
    /// propagated yet.
    pub fn pick(&self, ray: &Ray) -> Result<Option<Hit>, PickError> {
        let mut best: Option<Hit> = None;
        for (node, &MeshRef(id)) in self.iter::<MeshRef>() {
            let world = self.world(node)?;
            let Some(mesh) = self.assets.meshes.get(id) else {
                continue;
            };
            let limit = best.map_or(f32::INFINITY, |b| b.distance);
            let Some(bounds) = self.node_culling_bounds(node) else {
                continue;
            };
            match ray_box(ray.origin, ray.direction.recip(), &bounds) {
                Some((near, _)) if near <= limit => {}
                _ => continue,
            }
            let det = world.matrix3.determinant();
            let rigid = !is_deformed(self, node, mesh) && det.abs() > f32::MIN_POSITIVE;
            let found = if rigid {
                self.pick_rigid(node, id, mesh, &world, ray, limit)
            } else {
                pick_deformed(self, node, ray, limit)
            };
            if let Some(hit) = found {
                best = Some(hit);
            }
        }
        Ok(best)
    }

    /// A rigid mesh's nearest hit nearer than `limit`, through its cached hierarchy.
    fn pick_rigid(
        &self,
        node: NodeId,
        id: MeshId,
        mesh: &crate::Mesh,
        world: &Affine3A,
        ray: &Ray,
        limit: f32,
    ) -> Option<Hit> {
        let bvh = self.bvhs.get(self, id, mesh)?;
        let inv = world.inverse();
        // An affine map keeps the ray's parameter: t in mesh space is t in the world.
        let (o, d) = (
            inv.transform_point3(ray.origin),
            inv.transform_vector3(ray.direction),
        );
        if !o.is_finite() || !d.is_finite() {
            return None;
        }
        let (t, pi, k) = bvh.nearest(mesh, o, d, limit)?;
        let p = &mesh.primitives[pi];
        let tri = triangle(p, k)?.map(|v| p.positions[v]);
        Some(Hit {
            node,
            primitive: pi,
            triangle: k,
            distance: t,
            point: ray.at(t),
            normal: world_normal(world, tri),
        })
    }
}

/// A deformed (or singularly placed) mesh's nearest hit nearer than `limit`: its posed
/// triangles in world space, one by one.
fn pick_deformed(scene: &Scene, node: NodeId, ray: &Ray, mut limit: f32) -> Option<Hit> {
    let (posed, placement) = deformed_mesh(scene, node).ok()?;
    let mut best = None;
    for (pi, p) in posed.primitives.iter().enumerate() {
        for k in 0..triangle_count(p) {
            let Some(t) = triangle(p, k) else { continue };
            let tri = t.map(|v| placement.transform_point3(p.positions[v]));
            if let Some(t) = ray_triangle(ray.origin, ray.direction, tri)
                && t < limit
            {
                limit = t;
                best = Some(Hit {
                    node,
                    primitive: pi,
                    triangle: k,
                    distance: t,
                    point: ray.at(t),
                    normal: world_normal(&Affine3A::IDENTITY, tri),
                });
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Mesh, Transform};
    use glam::Quat;
    use proptest::prelude::*;

    #[test]
    fn rays_are_checked() {
        assert!(Ray::new(Vec3::ZERO, Vec3::ZERO).is_err());
        assert!(Ray::new(Vec3::NAN, Vec3::X).is_err());
        assert!(Ray::new(Vec3::ZERO, Vec3::new(f32::INFINITY, 0.0, 0.0)).is_err());
        let r = Ray::new(Vec3::ZERO, Vec3::new(0.0, 3.0, 4.0)).unwrap();
        assert_eq!(r.direction, Vec3::new(0.0, 0.6, 0.8));
    }

    #[test]
    fn the_triangle_test_is_exact_on_a_hand_computed_case() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        // From (0.25, 0.25, 2) straight down: t = 2; from behind (the back side) too.
        assert_eq!(
            ray_triangle(Vec3::new(0.25, 0.25, 2.0), Vec3::NEG_Z, tri),
            Some(2.0)
        );
        assert_eq!(
            ray_triangle(Vec3::new(0.25, 0.25, -1.0), Vec3::Z, tri),
            Some(1.0)
        );
        // Outside the triangle, parallel to it, or behind the origin: no hit.
        assert_eq!(
            ray_triangle(Vec3::new(0.6, 0.6, 2.0), Vec3::NEG_Z, tri),
            None
        );
        assert_eq!(ray_triangle(Vec3::new(0.0, 0.0, 1.0), Vec3::X, tri), None);
        assert_eq!(ray_triangle(Vec3::new(0.25, 0.25, 2.0), Vec3::Z, tri), None);
    }

    fn unit_quad() -> Primitive {
        Primitive::triangles(
            vec![
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(1.0, -1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(-1.0, 1.0, 0.0),
            ],
            vec![0, 1, 2, 0, 2, 3],
        )
    }

    #[test]
    fn the_nearest_of_two_nodes_wins_and_scale_keeps_world_distances() {
        let mut scene = Scene::new();
        let mesh = scene
            .assets
            .meshes
            .insert(Mesh::from_primitive(None, unit_quad()));
        let far = scene
            .spawn(
                None,
                Transform::from_translation(Vec3::new(0.0, 0.0, -10.0)),
            )
            .unwrap();
        // Scaled by 3 and mirrored in x: still a plane at z = −4, three times as large.
        let near = scene
            .spawn(
                None,
                Transform::from_translation(Vec3::new(0.0, 0.0, -4.0))
                    .with_scale(Vec3::new(-3.0, 3.0, 3.0)),
            )
            .unwrap();
        for n in [far, near] {
            scene.insert(n, MeshRef(mesh)).unwrap();
        }
        scene.update();
        let ray = Ray::new(Vec3::new(2.5, 0.5, 0.0), Vec3::NEG_Z).unwrap();
        let hit = scene.pick(&ray).unwrap().unwrap();
        assert_eq!(hit.node, near);
        assert!((hit.distance - 4.0).abs() < 1e-5);
        assert!(hit.point.abs_diff_eq(Vec3::new(2.5, 0.5, -4.0), 1e-5));
        // Mirrored: drawn clockwise, so its front still faces +Z.
        assert!(hit.normal.abs_diff_eq(Vec3::Z, 1e-6), "{}", hit.normal);
        // (2.5, 0.5) is x = −2.5/3 in the mirrored quad's space: triangle 1 (0, 2, 3).
        assert_eq!(hit.triangle, 1);
        // Past the small quad's edge but inside the large one: still the near one; beyond
        // both: nothing; pointing away: nothing.
        let ray = Ray::new(Vec3::new(0.9, 0.9, 0.0), Vec3::NEG_Z).unwrap();
        assert_eq!(scene.pick(&ray).unwrap().unwrap().node, near);
        let ray = Ray::new(Vec3::new(3.5, 0.0, 0.0), Vec3::NEG_Z).unwrap();
        assert_eq!(scene.pick(&ray).unwrap(), None);
        let ray = Ray::new(Vec3::ZERO, Vec3::Z).unwrap();
        assert_eq!(scene.pick(&ray).unwrap(), None);
    }

    #[test]
    fn an_edited_mesh_gets_a_new_hierarchy_and_unpropagated_nodes_are_an_error() {
        let mut scene = Scene::new();
        let mesh = scene
            .assets
            .meshes
            .insert(Mesh::from_primitive(None, unit_quad()));
        let n = scene.spawn(None, Transform::IDENTITY).unwrap();
        scene.insert(n, MeshRef(mesh)).unwrap();
        scene.update();
        let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z).unwrap();
        assert!((scene.pick(&ray).unwrap().unwrap().distance - 5.0).abs() < 1e-6);
        for p in &mut scene.assets.meshes.get_mut(mesh).unwrap().primitives[0].positions {
            p.z = 2.0;
        }
        scene.update();
        assert!((scene.pick(&ray).unwrap().unwrap().distance - 3.0).abs() < 1e-6);
        let fresh = scene.spawn(None, Transform::IDENTITY).unwrap();
        scene.insert(fresh, MeshRef(mesh)).unwrap();
        assert!(matches!(
            scene.pick(&ray),
            Err(PickError::Scene(SceneError::NotPropagated(_)))
        ));
    }

    #[test]
    fn a_morphed_mesh_is_hit_where_it_is_drawn() {
        let mut scene = Scene::new();
        let mut quad = unit_quad();
        quad.morph_targets = vec![crate::mesh::MorphTarget {
            positions: vec![Vec3::new(0.0, 0.0, 2.0); 4],
            ..Default::default()
        }];
        let mut m = Mesh::from_primitive(None, quad);
        m.weights = vec![0.5];
        let mesh = scene.assets.meshes.insert(m);
        let n = scene.spawn(None, Transform::IDENTITY).unwrap();
        scene.insert(n, MeshRef(mesh)).unwrap();
        scene.update();
        // Weight 0.5 of +2: the quad is drawn at z = 1.
        let ray = Ray::new(Vec3::new(0.2, 0.3, 5.0), Vec3::NEG_Z).unwrap();
        let hit = scene.pick(&ray).unwrap().unwrap();
        assert!((hit.distance - 4.0).abs() < 1e-6, "{hit:?}");
        assert!(hit.normal.abs_diff_eq(Vec3::Z, 1e-6));
    }

    /// Every triangle of the scene in world space, posed, by brute force through the
    /// deformation code: (node, primitive, triangle, vertices).
    fn world_triangles(scene: &Scene) -> Vec<(NodeId, usize, usize, [Vec3; 3])> {
        let mut out = Vec::new();
        for (node, _) in scene.iter::<MeshRef>() {
            let (mesh, placement) = deformed_mesh(scene, node).unwrap();
            for (pi, p) in mesh.primitives.iter().enumerate() {
                for k in 0..triangle_count(p) {
                    let t = triangle(p, k).unwrap();
                    out.push((
                        node,
                        pi,
                        k,
                        t.map(|v| placement.transform_point3(p.positions[v])),
                    ));
                }
            }
        }
        out
    }

    /// A scene of `shapes` random boxes and spheres (some skinned to a moved joint),
    /// placed, rotated and scaled at random, in a chain and side by side.
    fn random_scene(seed: &[(Vec3, Vec3, Vec3, bool)]) -> Scene {
        use crate::shapes::Shape;
        let mut scene = Scene::new();
        let shapes = [
            Shape::cuboid(Vec3::new(1.0, 0.5, 2.0)),
            Shape::Sphere {
                radius: 0.7,
                segments: 9,
                rings: 6,
            },
        ];
        let mut parent = None;
        for (i, &(t, euler, scale, skinned)) in seed.iter().enumerate() {
            let mut mesh = shapes[i % 2].mesh().unwrap();
            let local = Transform::from_translation(t)
                .with_rotation(Quat::from_euler(
                    glam::EulerRot::XYZ,
                    euler.x,
                    euler.y,
                    euler.z,
                ))
                .with_scale(scale);
            let node = scene
                .spawn(if i % 3 == 2 { None } else { parent }, local)
                .unwrap();
            if skinned {
                // Every vertex bound to one joint, moved up by 1 and turned about x.
                let joint = scene
                    .spawn(
                        None,
                        Transform::from_translation(Vec3::Y)
                            .with_rotation(Quat::from_rotation_x(0.4)),
                    )
                    .unwrap();
                for p in &mut mesh.primitives {
                    p.joints = vec![[0, 0, 0, 0]; p.positions.len()];
                    p.weights = vec![glam::Vec4::X; p.positions.len()];
                }
                let skin = scene
                    .assets
                    .skins
                    .insert(crate::Skin::new(vec![joint], None));
                scene.insert(node, crate::SkinRef(skin)).unwrap();
            }
            let id = scene.assets.meshes.insert(mesh);
            scene.insert(node, MeshRef(id)).unwrap();
            parent = Some(node);
        }
        scene.update();
        scene
    }

    fn v3(r: std::ops::Range<f32>) -> impl Strategy<Value = Vec3> {
        (r.clone(), r.clone(), r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn picking_equals_brute_force_and_hits_lie_on_ray_and_triangle(
            seed in prop::collection::vec(
                (v3(-2.0..2.0), v3(-3.0..3.0), v3(0.3..2.0), prop::bool::weighted(0.3)),
                1..6,
            ),
            origin in v3(-6.0..6.0),
            toward in v3(-1.5..1.5),
        ) {
            let scene = random_scene(&seed);
            let Ok(ray) = Ray::new(origin, toward - origin) else { return Ok(()) };
            let hit = scene.pick(&ray).unwrap();
            let tris = world_triangles(&scene);
            let brute = tris
                .iter()
                .filter_map(|&(n, p, k, v)| ray_triangle(ray.origin, ray.direction, v).map(|t| (t, n, p, k, v)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            match (hit, brute) {
                (None, None) => {}
                (Some(h), Some((t, ..))) => {
                    prop_assert!((h.distance - t).abs() <= 1e-4 * (1.0 + t), "{} vs {t}", h.distance);
                    // On the ray.
                    prop_assert!(h.point.abs_diff_eq(ray.at(h.distance), 1e-5));
                    // On the triangle it names: in its plane, inside its edges.
                    let &(_, _, _, [a, b, c]) = tris
                        .iter()
                        .find(|x| (x.0, x.1, x.2) == (h.node, h.primitive, h.triangle))
                        .unwrap();
                    let n = (b - a).cross(c - a);
                    let scale = (b - a).length().max((c - a).length()).max(1.0);
                    prop_assert!((h.point - a).dot(n.normalize()).abs() < 1e-4 * scale);
                    let area = n.length();
                    let w = [
                        (c - b).cross(h.point - b).dot(n) / (area * area),
                        (a - c).cross(h.point - c).dot(n) / (area * area),
                        (b - a).cross(h.point - a).dot(n) / (area * area),
                    ];
                    prop_assert!(w.iter().all(|&x| x > -1e-3), "{w:?}");
                    prop_assert!((h.normal.length() - 1.0).abs() < 1e-4);
                    prop_assert!(h.normal.cross(n.normalize()).length() < 1e-3);
                }
                (h, b) => prop_assert!(false, "pick {h:?}, brute force {:?}", b.map(|b| b.0)),
            }
        }
    }
}
