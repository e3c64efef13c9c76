//! Writing scenes as RON.

mod animation;
#[cfg(feature = "mesh-files")]
mod parts;

#[cfg(feature = "mesh-files")]
pub use parts::reference_mesh_files;

use std::collections::{HashMap, HashSet};
use std::path::Path;

use armature_animation::Clip;
use armature_kinematics::{Joint, JointKind};
use armature_scenegraph::shapes::Shape;
use armature_scenegraph::{
    AlphaMode, Camera, Light, LightKind, Material, MaterialId, MaterialRef, MeshId, MeshRef,
    NodeId, Projection, Scene, Transform,
};
use glam::{Mat4, Quat, Vec3};

use super::error::RonError;
use super::format::*;
use super::{GltfInclude, GltfMesh};

/// A scene written as RON, with what could not be written faithfully.
#[derive(Clone, Debug, PartialEq)]
pub struct Saved {
    /// The RON text.
    pub text: String,
    /// Scene content the format cannot express (textures, vertex colours, skins, other
    /// components), one message each.
    pub warnings: Vec<String>,
}

/// Writes the scene as pretty, stable RON: nodes in hierarchy order, fields in a fixed
/// order, defaults left out, numbers in the shortest form that reads back to the same
/// `f32`.
///
/// A scene at most [`MAX_NESTING`] levels deep is written nested (`children`), as
/// version 1; a deeper one flat (every node at the top level, naming its `parent`), as
/// version 2. Either way the text loads back, however deep the scene: nothing here or
/// in the reader recurses once per level of the scene.
pub fn to_string(scene: &Scene) -> Result<Saved, RonError> {
    to_string_with_animations(scene, &[])
}

/// [`to_string`], and `clips` (bound to `scene`'s nodes, as a load returns them) as the
/// file's `animations`, in order; a file with animations is version 2. Each channel
/// names its node by its name when no other node has it, else by its path, else by its
/// position in the file. Channels that cannot be written (a target not in the scene,
/// morph weights of a mesh written without morph targets) are left out with a warning.
pub fn to_string_with_animations(scene: &Scene, clips: &[Clip]) -> Result<Saved, RonError> {
    // Meshes that several nodes draw inline are written once, in `meshes` (version 3).
    let mut uses: HashMap<MeshId, usize> = HashMap::new();
    for (_, m) in scene.iter::<MeshRef>() {
        *uses.entry(m.0).or_default() += 1;
    }
    let mut w = Writer {
        scene,
        warnings: Vec::new(),
        uses,
        shared: HashMap::new(),
        meshes: Vec::new(),
    };
    let defs = w.pre_order()?;
    let order: Vec<NodeId> = defs.iter().map(|d| d.id).collect();
    let animations = animation::animation_defs(scene, clips, &order, &mut w.warnings);
    let deepest = defs.iter().map(|d| d.depth).max().unwrap_or(0);
    let (version, nodes) = if deepest <= MAX_NESTING {
        (OLDEST_VERSION, nest(defs))
    } else {
        (2, flat(defs))
    };
    let version = if animations.is_empty() { version } else { 2 };
    let version = if w.meshes.is_empty() { version } else { 3 };
    let file = SceneFile {
        version,
        name: None,
        nodes,
        animations,
        meshes: std::mem::take(&mut w.meshes),
    };
    let config = ::ron::ser::PrettyConfig::new()
        .indentor("    ")
        .new_line("\n")
        .struct_names(false)
        .extensions(::ron::extensions::Extensions::IMPLICIT_SOME);
    let mut text =
        ::ron::ser::to_string_pretty(&file, config).map_err(|e| RonError::Save(e.to_string()))?;
    text.push('\n');
    Ok(Saved {
        text,
        warnings: w.warnings,
    })
}

/// Writes the scene to a `.ron` file (see [`to_string`]); returns the warnings.
pub fn save(scene: &Scene, path: impl AsRef<Path>) -> Result<Vec<String>, RonError> {
    save_with_animations(scene, &[], path)
}

/// Writes the scene and `clips` to a `.ron` file (see [`to_string_with_animations`]);
/// returns the warnings.
pub fn save_with_animations(
    scene: &Scene,
    clips: &[Clip],
    path: impl AsRef<Path>,
) -> Result<Vec<String>, RonError> {
    let saved = to_string_with_animations(scene, clips)?;
    std::fs::write(path.as_ref(), saved.text).map_err(|source| RonError::Io {
        action: "write",
        path: path.as_ref().to_owned(),
        source,
    })?;
    Ok(saved.warnings)
}

struct Writer<'a> {
    scene: &'a Scene,
    warnings: Vec<String>,
    /// How many nodes draw each mesh.
    uses: HashMap<MeshId, usize>,
    /// Meshes drawn by several nodes, by their index in `meshes`.
    shared: HashMap<MeshId, usize>,
    /// The file's shared meshes (`meshes`).
    meshes: Vec<MeshDef>,
}

/// One written node, in pre-order, before it is nested or flattened.
struct Written {
    /// The scene's node.
    id: NodeId,
    /// The node, without children.
    def: NodeDef,
    /// Its parent's position in the pre-order.
    parent: Option<usize>,
    /// 1 for a root.
    depth: usize,
}

/// The nested form: each node moved into its parent's `children` (in reverse pre-order,
/// so every child is complete before it moves; no recursion).
fn nest(defs: Vec<Written>) -> Vec<NodeDef> {
    let parents: Vec<Option<usize>> = defs.iter().map(|d| d.parent).collect();
    let mut slots: Vec<Option<NodeDef>> = defs.into_iter().map(|d| Some(d.def)).collect();
    let mut roots = Vec::new();
    for i in (0..slots.len()).rev() {
        let Some(mut def) = slots[i].take() else {
            continue;
        };
        // Children arrived last first.
        def.children.reverse();
        match parents[i].and_then(|p| slots[p].as_mut()) {
            Some(parent) => parent.children.push(def),
            None => roots.push(def),
        }
    }
    roots.reverse();
    roots
}

/// The flat form: every node at the top level, naming its parent's position.
fn flat(defs: Vec<Written>) -> Vec<NodeDef> {
    defs.into_iter()
        .map(|w| NodeDef {
            parent: w.parent,
            ..w.def
        })
        .collect()
}

fn v3(v: Vec3) -> V3 {
    V3(v.to_array())
}

impl Writer<'_> {
    fn err(&self, node: NodeId, e: impl std::fmt::Display) -> RonError {
        RonError::Save(format!(
            "node {}: {e}",
            self.scene.path_of(node).unwrap_or_default()
        ))
    }

    /// Every written node in pre-order (included glTF subtrees left out: the include is
    /// written instead), iteratively.
    fn pre_order(&mut self) -> Result<Vec<Written>, RonError> {
        let mut out: Vec<Written> = Vec::with_capacity(self.scene.node_count());
        // Each node's path in messages, by pre-order position.
        let mut paths: Vec<String> = Vec::with_capacity(self.scene.node_count());
        let mut stack: Vec<(NodeId, Option<usize>, usize, usize)> = self
            .scene
            .roots()
            .enumerate()
            .map(|(i, r)| (r, None, 1, i))
            .collect();
        stack.reverse();
        while let Some((id, parent, depth, position)) = stack.pop() {
            let own = match self.scene.name(id) {
                Ok(Some(n)) => n.to_owned(),
                _ => format!("#{position}"),
            };
            let path = super::message_path(parent.map(|p| paths[p].as_str()), &own);
            let (def, children) = self.node(id, &path)?;
            let at = out.len();
            out.push(Written {
                id,
                def,
                parent,
                depth,
            });
            paths.push(path);
            stack.extend(
                children
                    .into_iter()
                    .enumerate()
                    .rev()
                    .map(|(i, c)| (c, Some(at), depth + 1, i)),
            );
        }
        Ok(out)
    }

    /// The node without its children, and the children to write.
    fn node(&mut self, id: NodeId, path: &str) -> Result<(NodeDef, Vec<NodeId>), RonError> {
        let s = self.scene;
        let e = |e: armature_scenegraph::SceneError| RonError::Save(format!("node {path}: {e}"));
        let mut def = NodeDef {
            name: s.name(id).map_err(e)?.map(str::to_owned),
            ..Default::default()
        };
        let mut joint = s.get::<Joint>(id).ok();
        if let Some(j) = joint.filter(|j| j.joint_count() > 1) {
            // RON holds one joint per node: a node carrying stacked joints (an MJCF body
            // with several) is written welded at its current pose.
            let names: Vec<&str> = j.joints().map(Joint::name).collect();
            self.warnings.push(format!(
                "node {path}: RON holds one joint per node; its joints {} are written as its current pose",
                names.join(", ")
            ));
            joint = None;
        }
        let transform = match joint {
            Some(j) => j.origin(),
            None => s.local(id).map_err(e)?,
        };
        match transform {
            Transform::Trs {
                translation,
                rotation,
                scale,
            } => {
                def.translation = (translation != Vec3::ZERO).then(|| v3(translation));
                def.rotation =
                    (rotation != Quat::IDENTITY).then(|| Rotation::Quat(rotation.to_array()));
                def.scale = (scale != Vec3::ONE).then(|| v3(scale));
            }
            Transform::Matrix(m) => def.matrix = Some(Mat4::from(m).to_cols_array().to_vec()),
        }

        // Mesh and material.
        let mesh_ref = s.get::<MeshRef>(id).ok().copied();
        let material_ref = s.get::<MaterialRef>(id).ok().copied();
        if let Ok(shape) = s.get::<Shape>(id) {
            def.mesh = Some(shape_def(shape));
            let mat = mesh_ref
                .and_then(|m| s.assets.meshes.get(m.0))
                .and_then(|m| m.primitives.first())
                .and_then(|p| p.material);
            if let Some(m) = material_ref.map(|m| m.0).or(mat) {
                def.material = Some(self.material(m, path));
            }
        } else if let Ok(g) = s.get::<GltfMesh>(id) {
            def.mesh = Some(MeshDef::Gltf {
                path: g.path.clone(),
                mesh: g.mesh.clone(),
            });
            if let Some(m) = material_ref {
                def.material = Some(self.material(m.0, path));
            }
        } else if let Some(parts) = self.parts_def(id, path) {
            def.mesh = Some(parts);
        } else if let Some(m) = mesh_ref {
            def.mesh = Some(self.inline_or_shared(m, path)?);
            if let Some(m) = material_ref {
                def.material = Some(self.material(m.0, path));
            }
        } else if let Some(m) = material_ref {
            def.material = Some(self.material(m.0, path));
        }
        if let Ok(c) = s.get::<Camera>(id) {
            def.camera = Some(camera_def(c));
        }
        if let Ok(l) = s.get::<Light>(id) {
            def.light = Some(light_def(l));
        }
        if let Some(j) = joint {
            def.joint = Some(self.joint(id, j, def.name.as_deref())?);
        }
        let mut skip = HashSet::new();
        if let Ok(inc) = s.get::<GltfInclude>(id) {
            def.include = Some(inc.path.clone());
            skip.extend(inc.roots.iter().copied());
        }
        let children: Vec<NodeId> = s
            .children(id)
            .map_err(e)?
            .filter(|c| !skip.contains(c))
            .collect();
        Ok((def, children))
    }

    /// `Parts([...])` for a URDF link's visuals (see `parts.rs`).
    fn parts_def(&mut self, id: NodeId, path: &str) -> Option<MeshDef> {
        #[cfg(feature = "mesh-files")]
        return self.mesh_parts(id, path);
        #[cfg(not(feature = "mesh-files"))]
        {
            let _ = (id, path);
            None
        }
    }

    fn material(&mut self, id: MaterialId, path: &str) -> MaterialDef {
        let Some(m) = self.scene.assets.materials.get(id) else {
            self.warnings.push(format!(
                "node {path}: its material no longer exists; written as the default"
            ));
            return MaterialDef::default();
        };
        let d = Material::default();
        let lost: Vec<&str> = [
            (m.base_color_texture.is_some(), "base colour texture"),
            (
                m.metallic_roughness_texture.is_some(),
                "metallic-roughness texture",
            ),
            (m.normal_texture.is_some(), "normal texture"),
            (m.occlusion_texture.is_some(), "occlusion texture"),
            (m.emissive_texture.is_some(), "emissive texture"),
            (m.normal_scale != d.normal_scale, "normal scale"),
            (
                m.occlusion_strength != d.occlusion_strength,
                "occlusion strength",
            ),
        ]
        .into_iter()
        .filter_map(|(lost, what)| lost.then_some(what))
        .collect();
        if !lost.is_empty() {
            self.warnings.push(format!(
                "node {path}: material {:?}: the RON format has no {} (left out)",
                m.name.as_deref().unwrap_or(""),
                lost.join(", ")
            ));
        }
        MaterialDef {
            name: m.name.clone(),
            base_color: m.base_color.into(),
            metallic: m.metallic,
            roughness: m.roughness,
            emissive: m.emissive.into(),
            emissive_strength: m.emissive_strength,
            alpha: match m.alpha_mode {
                AlphaMode::Opaque => AlphaDef::Opaque,
                AlphaMode::Mask { cutoff } => AlphaDef::Mask(cutoff),
                AlphaMode::Blend => AlphaDef::Blend,
            },
            double_sided: m.double_sided,
            unlit: m.unlit,
        }
    }

    /// The mesh inline, or when several nodes draw it `Shared(i)` (written once, at the
    /// first use).
    fn inline_or_shared(&mut self, m: MeshRef, path: &str) -> Result<MeshDef, RonError> {
        if self.uses.get(&m.0).copied().unwrap_or(0) < 2 {
            return self.inline(m, path);
        }
        if let Some(&i) = self.shared.get(&m.0) {
            return Ok(MeshDef::Shared(i));
        }
        let def = self.inline(m, path)?;
        self.meshes.push(def);
        self.shared.insert(m.0, self.meshes.len() - 1);
        Ok(MeshDef::Shared(self.meshes.len() - 1))
    }

    fn inline(&mut self, m: MeshRef, path: &str) -> Result<MeshDef, RonError> {
        let Some(mesh) = self.scene.assets.meshes.get(m.0) else {
            return Err(RonError::Save(format!(
                "node {path}: its mesh no longer exists"
            )));
        };
        let mut primitives = Vec::new();
        for (i, p) in mesh.primitives.iter().enumerate() {
            if p.topology != armature_scenegraph::Topology::Triangles {
                self.warnings.push(format!(
                    "node {path}: primitive {i} is {}, not triangles: left out",
                    p.topology
                ));
                continue;
            }
            let mut lost = Vec::new();
            if !p.tangents.is_empty() {
                lost.push("tangents");
            }
            if !p.colors.is_empty() {
                lost.push("vertex colours");
            }
            if !p.joints.is_empty() || !p.weights.is_empty() {
                lost.push("skinning weights");
            }
            if !p.morph_targets.is_empty() {
                lost.push("morph targets");
            }
            if !lost.is_empty() {
                self.warnings.push(format!(
                    "node {path}: primitive {i}: the RON format has no {} (left out)",
                    lost.join(", ")
                ));
            }
            primitives.push(PrimitiveDef {
                positions: p.positions.iter().map(|v| (v.x, v.y, v.z)).collect(),
                normals: p.normals.iter().map(|v| (v.x, v.y, v.z)).collect(),
                uvs: p.uvs.iter().map(|v| (v.x, v.y)).collect(),
                indices: p.indices.clone(),
                material: p.material.map(|mat| self.material(mat, path)),
            });
        }
        Ok(MeshDef::Inline {
            name: mesh.name.clone(),
            primitives,
        })
    }

    fn joint(
        &mut self,
        id: NodeId,
        j: &Joint,
        node_name: Option<&str>,
    ) -> Result<JointDef, RonError> {
        let kind = match j.kind() {
            JointKind::Fixed => JointType::Fixed,
            JointKind::Revolute => JointType::Revolute,
            JointKind::Continuous => JointType::Continuous,
            JointKind::Prismatic => JointType::Prismatic,
            JointKind::Floating => JointType::Floating,
            JointKind::Planar => JointType::Planar,
            JointKind::Ball => JointType::Ball,
        };
        let mimic = match j.mimic() {
            Some(m) => {
                let leader = self
                    .scene
                    .get::<Joint>(m.leader)
                    .map_err(|_| self.err(id, "its mimic leader has no joint (despawned?)"))?;
                Some(MimicDef {
                    joint: leader.name().to_owned(),
                    multiplier: m.multiplier,
                    offset: m.offset,
                })
            }
            None => None,
        };
        let position = j.position();
        let position = if mimic.is_some() || position == Joint::neutral_position(j.kind()) {
            None
        } else if position.len() == 1 {
            Some(PositionDef::One(position[0]))
        } else {
            Some(PositionDef::Many(position.to_vec()))
        };
        Ok(JointDef {
            name: (Some(j.name()) != node_name).then(|| j.name().to_owned()),
            kind,
            axis: if j.kind().uses_axis() {
                V3(j.axis().to_array())
            } else {
                V3([1.0, 0.0, 0.0])
            },
            anchor: (j.anchor() != Vec3::ZERO).then(|| V3(j.anchor().to_array())),
            limits: j.limits().map(|l| (l.lower, l.upper)),
            velocity: j.velocity_limit(),
            effort: j.effort_limit(),
            position,
            mimic,
        })
    }
}

fn shape_def(s: &Shape) -> MeshDef {
    match *s {
        Shape::Box { size } => MeshDef::Box { size: v3(size) },
        Shape::Sphere {
            radius,
            segments,
            rings,
        } => MeshDef::Sphere {
            radius,
            segments,
            rings,
        },
        Shape::Cylinder {
            radius,
            height,
            segments,
        } => MeshDef::Cylinder {
            radius,
            height,
            segments,
        },
        Shape::Capsule {
            radius,
            height,
            segments,
            rings,
        } => MeshDef::Capsule {
            radius,
            height,
            segments,
            rings,
        },
        Shape::Cone {
            radius,
            height,
            segments,
        } => MeshDef::Cone {
            radius,
            height,
            segments,
        },
        Shape::Plane { size, subdivisions } => MeshDef::Plane {
            size: (size.x, size.y),
            subdivisions,
        },
    }
}

fn camera_def(c: &Camera) -> CameraDef {
    match c.projection {
        Projection::Perspective {
            yfov,
            aspect_ratio,
            znear,
            zfar,
        } => CameraDef::Perspective {
            name: c.name.clone(),
            yfov,
            aspect_ratio,
            znear,
            zfar,
        },
        Projection::Orthographic {
            xmag,
            ymag,
            znear,
            zfar,
        } => CameraDef::Orthographic {
            name: c.name.clone(),
            xmag,
            ymag,
            znear,
            zfar,
        },
    }
}

fn light_def(l: &Light) -> LightDef {
    let color = (l.color.x, l.color.y, l.color.z);
    match l.kind {
        LightKind::Directional => LightDef::Directional {
            name: l.name.clone(),
            color,
            intensity: l.intensity,
        },
        LightKind::Point => LightDef::Point {
            name: l.name.clone(),
            color,
            intensity: l.intensity,
            range: l.range,
        },
        LightKind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => LightDef::Spot {
            name: l.name.clone(),
            color,
            intensity: l.intensity,
            range: l.range,
            inner_cone_angle,
            outer_cone_angle,
        },
    }
}
