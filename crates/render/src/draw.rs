//! Draw groups: the scene's drawable nodes bucketed by (mesh primitive, material, mirrored).
//!
//! Each group is one instanced draw call, whatever its number of nodes. A group lists the
//! dense indices of its nodes (into [`crate::instances::InstanceBuffer`]); all groups'
//! lists are concatenated in one small `u32` vertex buffer read per instance.
//!
//! The list is rebuilt only when something it depends on changed: the scene's dense order
//! (a spawn, despawn or re-parent), the set of nodes with [`MeshRef`] / [`MaterialRef`] /
//! [`SkinRef`] or their values (checked each frame by one pass over the components, no
//! allocation), or a node's mirror state.
//!
//! Deformed nodes (skinned or morphed, [`crate::deform`]) form their own groups
//! ([`DrawKey::deformed`]), whose lists hold deformation record indices instead of dense
//! indices; their `mirrored` is the handedness of their joint matrices when skinned.

use std::collections::BTreeMap;

use std::collections::HashMap;

use armature_scenegraph::{MaterialId, MaterialRef, MeshId, MeshRef, NodeId, Scene, SkinRef};

use crate::deform::DeformedNode;

/// What a draw call draws: one primitive of one mesh with one material, front faces wound
/// counter-clockwise (`mirrored == false`) or clockwise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct DrawKey {
    /// The mesh.
    pub mesh: MeshId,
    /// The primitive's index in the mesh.
    pub primitive: u32,
    /// The material (the node's [`MaterialRef`], else the primitive's), or `None` for the
    /// default material.
    pub material: Option<MaterialId>,
    /// The nodes' world matrices (skinned nodes: their joint matrices) have a negative
    /// determinant.
    pub mirrored: bool,
    /// The nodes are deformed: drawn by `vs_deformed`, listed by record index.
    pub deformed: bool,
}

/// One instanced draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawGroup {
    /// What is drawn.
    pub key: DrawKey,
    /// The group's first entry in [`DrawList::nodes`].
    pub first: u32,
    /// How many nodes (instances).
    pub count: u32,
}

/// Every draw of a frame.
#[derive(Debug, Default)]
pub struct DrawList {
    /// The groups, in key order.
    pub groups: Vec<DrawGroup>,
    /// The dense node indices of all groups, concatenated.
    pub nodes: Vec<u32>,
    /// Nodes skipped because their mesh is not in `scene.assets.meshes`.
    pub missing_meshes: usize,
    mesh_refs: Vec<(NodeId, MeshId)>,
    material_refs: Vec<(NodeId, MaterialId)>,
    skin_refs: Vec<(NodeId, SkinRef)>,
    generation: u64,
}

impl DrawList {
    /// Buckets the drawable nodes of a propagated scene. `mirrored(dense)` tells whether a
    /// node's world matrix mirrors.
    pub fn build(scene: &Scene, mirrored: impl Fn(usize) -> bool) -> DrawList {
        Self::build_deformed(scene, mirrored, &HashMap::new())
    }

    /// As [`DrawList::build`], with the deformed nodes (their record and winding) in
    /// groups of their own.
    pub fn build_deformed(
        scene: &Scene,
        mirrored: impl Fn(usize) -> bool,
        deformed: &HashMap<NodeId, DeformedNode>,
    ) -> DrawList {
        let mut buckets: BTreeMap<DrawKey, Vec<u32>> = BTreeMap::new();
        let mut missing_meshes = 0;
        for (id, (mesh_ref, material_ref)) in scene.query::<(&MeshRef, Option<&MaterialRef>)>() {
            let material_override = material_ref.map(|m| m.0);
            let Some(dense) = scene.frame().index_of(id) else {
                continue;
            };
            let Some(mesh) = scene.assets.meshes.get(mesh_ref.0) else {
                missing_meshes += 1;
                continue;
            };
            let d = deformed.get(&id);
            let (mirrored, entry) = match d {
                Some(d) => (d.mirrored, d.record),
                None => (mirrored(dense), dense as u32),
            };
            for (p, prim) in mesh.primitives.iter().enumerate() {
                let material = material_override
                    .or(prim.material)
                    .filter(|m| scene.assets.materials.contains_key(*m));
                let key = DrawKey {
                    mesh: mesh_ref.0,
                    primitive: p as u32,
                    material,
                    mirrored,
                    deformed: d.is_some(),
                };
                buckets.entry(key).or_default().push(entry);
            }
        }
        let mut groups = Vec::with_capacity(buckets.len());
        let mut nodes = Vec::with_capacity(buckets.values().map(Vec::len).sum());
        for (key, mut list) in buckets {
            list.sort_unstable();
            groups.push(DrawGroup {
                key,
                first: nodes.len() as u32,
                count: list.len() as u32,
            });
            nodes.extend_from_slice(&list);
        }
        DrawList {
            groups,
            nodes,
            missing_meshes,
            mesh_refs: scene.iter::<MeshRef>().map(|(id, m)| (id, m.0)).collect(),
            material_refs: scene
                .iter::<MaterialRef>()
                .map(|(id, m)| (id, m.0))
                .collect(),
            skin_refs: scene.iter::<SkinRef>().map(|(id, s)| (id, *s)).collect(),
            generation: scene.frame().order_generation(),
        }
    }

    /// `true` when the scene's drawables are still those this list was built from: one
    /// linear pass over each of the two component maps, without lookups.
    pub fn is_current(&self, scene: &Scene) -> bool {
        fn same<'a, T: PartialEq + 'a>(
            expected: &[(NodeId, T)],
            actual: impl Iterator<Item = (NodeId, &'a T)>,
        ) -> bool {
            let mut e = expected.iter();
            for (id, v) in actual {
                match e.next() {
                    Some((eid, ev)) if *eid == id && ev == v => {}
                    _ => return false,
                }
            }
            e.next().is_none()
        }
        self.generation == scene.frame().order_generation()
            && same(
                &self.mesh_refs,
                scene.iter::<MeshRef>().map(|(id, m)| (id, &m.0)),
            )
            && same(
                &self.material_refs,
                scene.iter::<MaterialRef>().map(|(id, m)| (id, &m.0)),
            )
            && same(&self.skin_refs, scene.iter::<SkinRef>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use armature_scenegraph::{Material, Mesh, Primitive, Transform};
    use glam::Vec3;

    fn tri() -> Mesh {
        Mesh::from_primitive(
            None,
            Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]),
        )
    }

    #[test]
    fn groups_are_distinct_mesh_material_pairs() {
        let mut scene = Scene::new();
        let a = scene.assets.meshes.insert(tri());
        let b = scene.assets.meshes.insert(tri());
        let red = scene.assets.materials.insert(Material::from_color(Vec3::X));
        let mut spawn = |mesh, mat: Option<MaterialId>, x: f32| {
            let n = scene
                .spawn(None, Transform::from_translation(Vec3::X * x))
                .unwrap();
            scene.insert(n, MeshRef(mesh)).unwrap();
            if let Some(m) = mat {
                scene.insert(n, MaterialRef(m)).unwrap();
            }
        };
        spawn(a, None, 0.0);
        spawn(a, None, 1.0);
        spawn(a, Some(red), 2.0);
        spawn(b, Some(red), 3.0);
        spawn(b, Some(red), 4.0);
        scene.update();
        let list = DrawList::build(&scene, |_| false);
        assert_eq!(list.groups.len(), 3);
        assert_eq!(list.groups.iter().map(|g| g.count).sum::<u32>(), 5);
        assert!(list.is_current(&scene));
        let n = scene.frame().ids().next().unwrap();
        scene.insert(n, MaterialRef(red)).unwrap();
        assert!(!list.is_current(&scene));
        let list = DrawList::build(&scene, |_| false);
        assert_eq!(list.groups.len(), 3);
        assert!(list.is_current(&scene));
    }
}
