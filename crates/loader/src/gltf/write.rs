//! Writing a [`Scene`] as glTF 2.0: `.glb`, `.gltf` with a `.bin` beside it, or a single
//! self-contained `.gltf` (data URI).
//!
//! Written: the hierarchy (nodes in depth-first pre-order, roots as scene 0), names,
//! local transforms (TRS as TRS, a matrix as `matrix`), meshes (positions, normals,
//! tangents, texture coordinates, colours, indices, morph targets and default weights),
//! materials with their textures (re-encoded as PNG) and samplers,
//! KHR_texture_transform, KHR_materials_unlit, KHR_materials_emissive_strength, cameras,
//! KHR_lights_punctual lights, node morph weights ([`MorphWeights`]), skins (joints,
//! inverse bind matrices, skeleton, the JOINTS_n/WEIGHTS_n attributes and each node's
//! [`SkinRef`](armature_scenegraph::SkinRef); see `write/skin.rs`) and, with
//! [`export_with_animations`], animations (one sampler per channel, all floats; a
//! channel whose node is not in the scene, a joint-position channel, a weights channel
//! that does not fit its node's mesh and a clip left without channels are not written,
//! each with a warning naming it). Loading the result gives the same world matrices, and
//! the same poses at every animation time.
//!
//! Not written (reported in [`Export::warnings`]): skins with a joint outside the scene,
//! joints (glTF has none: the node keeps the joint's current pose) and other components. A per-node
//! material override ([`MaterialRef`]) has no glTF equivalent; it is written as a copy of
//! the node's mesh (sharing the accessors) with the override on every primitive.

use std::collections::HashMap;
use std::path::Path;

use armature_scenegraph::material::{Filter, Sampler, Wrap};
use armature_scenegraph::{
    AlphaMode, Camera, Light, LightKind, Material, MaterialId, MaterialRef, Mesh, MeshId, MeshRef,
    NodeId, Primitive, Projection, Scene, TextureId, TextureRef, Topology, Transform,
};
use glam::{Quat, Vec3};
use serde_json::{Map, Value, json};

use crate::error::WriteError;
use crate::gltf::glb;
use armature_animation::Clip;
use armature_scenegraph::MorphWeights;

mod animation;
#[cfg(feature = "meshopt")]
mod meshopt;
mod skin;

/// A scene converted to glTF: the JSON document and its binary buffer.
#[derive(Clone, Debug)]
pub struct Export {
    /// The glTF JSON. Buffer 0 has no `uri` yet; the `to_*`/`write_*` methods set it.
    pub json: Value,
    /// The contents of buffer 0.
    pub bin: Vec<u8>,
    /// What could not be written faithfully.
    pub warnings: Vec<String>,
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;

/// The document being built: the binary buffer with its views and accessors, and every
/// top-level array, filled section by section (materials, meshes, nodes).
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    warnings: Vec<String>,
    extensions: std::collections::BTreeSet<&'static str>,
    texture_index: HashMap<TextureId, usize>,
    textures: Vec<Value>,
    images: Vec<Value>,
    samplers: Vec<Sampler>,
    material_index: HashMap<MaterialId, usize>,
    materials: Vec<Value>,
    mesh_index: HashMap<MeshId, usize>,
    meshes: Vec<Value>,
    /// Copies of meshes with a node's material override, by (mesh, material).
    mesh_variants: HashMap<(usize, usize), usize>,
    nodes: Vec<Value>,
    cameras: Vec<Value>,
    lights: Vec<Value>,
    /// The joints glTF cannot hold, and how many of them are movable: one warning.
    joints_dropped: (usize, usize),
    animations: Vec<Value>,
    skin_index: HashMap<armature_scenegraph::SkinId, usize>,
    skins: Vec<Value>,
}

impl Builder {
    /// Appends bytes as a new buffer view (4-byte aligned) and returns its index.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// Writes float vectors as an accessor; `bounds` adds min/max (required for POSITION).
    fn floats<const N: usize>(&mut self, data: &[[f32; N]], bounds: bool) -> usize {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let view = self.view(&bytes, Some(ARRAY_BUFFER));
        let ty = match N {
            1 => "SCALAR",
            2 => "VEC2",
            3 => "VEC3",
            _ => "VEC4",
        };
        let mut a =
            json!({"bufferView": view, "componentType": FLOAT, "count": data.len(), "type": ty});
        if bounds && !data.is_empty() {
            let mut min = [f32::INFINITY; N];
            let mut max = [f32::NEG_INFINITY; N];
            for v in data {
                for i in 0..N {
                    min[i] = min[i].min(v[i]);
                    max[i] = max[i].max(v[i]);
                }
            }
            a["min"] = json!(min.as_slice());
            a["max"] = json!(max.as_slice());
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// Writes vertex indices as u16 when they fit (below the restart value), else u32.
    fn indices(&mut self, idx: &[u32]) -> usize {
        let max = idx.iter().copied().max().unwrap_or(0);
        let (bytes, ct): (Vec<u8>, u32) = if max < u16::MAX as u32 {
            (
                idx.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect(),
                UNSIGNED_SHORT,
            )
        } else {
            (
                idx.iter().flat_map(|i| i.to_le_bytes()).collect(),
                UNSIGNED_INT,
            )
        };
        let view = self.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
        self.accessors.push(
            json!({"bufferView": view, "componentType": ct, "count": idx.len(), "type": "SCALAR"}),
        );
        self.accessors.len() - 1
    }

    /// Every material of the scene's assets, with its textures (re-encoded as PNG).
    fn write_materials(&mut self, scene: &Scene) -> Result<(), WriteError> {
        for (mid, m) in &scene.assets.materials {
            let mat = self.material(scene, m)?;
            self.material_index.insert(mid, self.materials.len());
            self.materials.push(mat);
        }
        Ok(())
    }

    /// One material's JSON.
    fn material(&mut self, scene: &Scene, m: &Material) -> Result<Value, WriteError> {
        let mut pbr = json!({
            "baseColorFactor": m.base_color.to_array(),
            "metallicFactor": m.metallic,
            "roughnessFactor": m.roughness,
        });
        if let Some(r) = &m.base_color_texture {
            pbr["baseColorTexture"] = self.texture_info(scene, r)?;
        }
        if let Some(r) = &m.metallic_roughness_texture {
            pbr["metallicRoughnessTexture"] = self.texture_info(scene, r)?;
        }
        let mut mat = json!({"pbrMetallicRoughness": pbr});
        if let Some(n) = &m.name {
            mat["name"] = json!(n);
        }
        if let Some(r) = &m.normal_texture {
            let mut info = self.texture_info(scene, r)?;
            info["scale"] = json!(m.normal_scale);
            mat["normalTexture"] = info;
        }
        if let Some(r) = &m.occlusion_texture {
            let mut info = self.texture_info(scene, r)?;
            info["strength"] = json!(m.occlusion_strength);
            mat["occlusionTexture"] = info;
        }
        if let Some(r) = &m.emissive_texture {
            mat["emissiveTexture"] = self.texture_info(scene, r)?;
        }
        if m.emissive != Vec3::ZERO {
            mat["emissiveFactor"] = json!(v3(m.emissive));
        }
        match m.alpha_mode {
            AlphaMode::Opaque => {}
            AlphaMode::Mask { cutoff } => {
                mat["alphaMode"] = json!("MASK");
                mat["alphaCutoff"] = json!(cutoff);
            }
            AlphaMode::Blend => mat["alphaMode"] = json!("BLEND"),
        }
        if m.double_sided {
            mat["doubleSided"] = json!(true);
        }
        let mut ext = Map::new();
        if m.unlit {
            self.extensions.insert("KHR_materials_unlit");
            ext.insert("KHR_materials_unlit".into(), json!({}));
        }
        if m.emissive_strength != 1.0 {
            self.extensions.insert("KHR_materials_emissive_strength");
            ext.insert(
                "KHR_materials_emissive_strength".into(),
                json!({"emissiveStrength": m.emissive_strength}),
            );
        }
        if !ext.is_empty() {
            mat["extensions"] = Value::Object(ext);
        }
        Ok(mat)
    }

    /// A material's texture reference (`textureInfo`), writing the texture on first use.
    fn texture_info(&mut self, scene: &Scene, r: &TextureRef) -> Result<Value, WriteError> {
        let t = self.texture(scene, r.texture)?;
        let mut info = json!({"index": t});
        if r.tex_coord != 0 {
            info["texCoord"] = json!(r.tex_coord);
        }
        if let Some(tt) = r.transform {
            self.extensions.insert("KHR_texture_transform");
            info["extensions"] = json!({"KHR_texture_transform": {
                "offset": tt.offset.to_array(), "rotation": tt.rotation, "scale": tt.scale.to_array()
            }});
        }
        Ok(info)
    }

    /// The glTF texture index of a texture asset: its image (as PNG) and sampler are
    /// written once.
    fn texture(&mut self, scene: &Scene, id: TextureId) -> Result<usize, WriteError> {
        if let Some(&t) = self.texture_index.get(&id) {
            return Ok(t);
        }
        let tex = scene
            .assets
            .textures
            .get(id)
            .ok_or_else(|| WriteError::Texture {
                texture: None,
                reason: "the material refers to a texture that is not in scene.assets".into(),
            })?;
        let png = encode_png(tex)?;
        let view = self.view(&png, None);
        let mut img = json!({"bufferView": view, "mimeType": "image/png"});
        if let Some(n) = &tex.name {
            img["name"] = json!(n);
        }
        self.images.push(img);
        let s = match self.samplers.iter().position(|s| *s == tex.sampler) {
            Some(s) => s,
            None => {
                self.samplers.push(tex.sampler);
                self.samplers.len() - 1
            }
        };
        self.textures
            .push(json!({"sampler": s, "source": self.images.len() - 1}));
        self.texture_index.insert(id, self.textures.len() - 1);
        Ok(self.textures.len() - 1)
    }

    /// Every mesh of the scene's assets that has a drawable primitive.
    fn write_meshes(&mut self, scene: &Scene) -> Result<(), WriteError> {
        for (id, mesh) in &scene.assets.meshes {
            let mut prims = Vec::new();
            for (pi, p) in mesh.primitives.iter().enumerate() {
                if let Some(prim) = self.primitive(mesh, pi, p)? {
                    prims.push(prim);
                }
            }
            if prims.is_empty() {
                self.warnings.push(format!(
                    "mesh {} has no drawable primitive and was left out",
                    mesh.name
                        .as_deref()
                        .map_or("(unnamed)".to_owned(), |n| format!("{n:?}"))
                ));
                continue;
            }
            let mut m = json!({"primitives": prims});
            if let Some(n) = &mesh.name {
                m["name"] = json!(n);
            }
            if !mesh.weights.is_empty() {
                m["weights"] = json!(mesh.weights);
            }
            self.mesh_index.insert(id, self.meshes.len());
            self.meshes.push(m);
        }
        Ok(())
    }

    /// One primitive's JSON, its data appended to the buffer; `None` (with a warning)
    /// for an empty primitive.
    fn primitive(
        &mut self,
        mesh: &Mesh,
        pi: usize,
        p: &Primitive,
    ) -> Result<Option<Value>, WriteError> {
        p.validate().map_err(|source| WriteError::BadMesh {
            mesh: mesh.name.clone(),
            primitive: pi,
            source,
        })?;
        if p.positions.is_empty() || p.indices.as_ref().is_some_and(Vec::is_empty) {
            self.warnings.push(format!(
                "mesh {} primitive {pi} is empty and was left out",
                mesh.name
                    .as_deref()
                    .map_or("(unnamed)".to_owned(), |n| format!("{n:?}"))
            ));
            return Ok(None);
        }
        let mut attrs = Map::new();
        let pos: Vec<[f32; 3]> = p.positions.iter().map(|v| v.to_array()).collect();
        attrs.insert("POSITION".into(), json!(self.floats(&pos, true)));
        if !p.normals.is_empty() {
            let n: Vec<[f32; 3]> = p.normals.iter().map(|v| v.to_array()).collect();
            attrs.insert("NORMAL".into(), json!(self.floats(&n, false)));
        }
        if !p.tangents.is_empty() {
            let t: Vec<[f32; 4]> = p.tangents.iter().map(|v| v.to_array()).collect();
            attrs.insert("TANGENT".into(), json!(self.floats(&t, false)));
        }
        if !p.uvs.is_empty() {
            let t: Vec<[f32; 2]> = p.uvs.iter().map(|v| v.to_array()).collect();
            attrs.insert("TEXCOORD_0".into(), json!(self.floats(&t, false)));
        }
        if !p.colors.is_empty() {
            let c: Vec<[f32; 4]> = p.colors.iter().map(|v| v.to_array()).collect();
            attrs.insert("COLOR_0".into(), json!(self.floats(&c, false)));
        }
        self.skin_attributes(p, &mut attrs);
        let mut prim = json!({"attributes": attrs, "mode": match p.topology {
            Topology::Points => 0,
            Topology::Lines => 1,
            Topology::Triangles => 4,
        }});
        if let Some(idx) = &p.indices {
            prim["indices"] = json!(self.indices(idx));
        }
        if let Some(m) = p.material.and_then(|m| self.material_index.get(&m)) {
            prim["material"] = json!(m);
        }
        if !p.morph_targets.is_empty() {
            prim["targets"] = json!(self.morph_targets(p));
        }
        Ok(Some(prim))
    }

    /// A primitive's morph targets (position, normal and tangent displacements).
    fn morph_targets(&mut self, p: &Primitive) -> Vec<Value> {
        p.morph_targets
            .iter()
            .map(|t| {
                let mut o = Map::new();
                for (name, v, bounds) in [
                    ("POSITION", &t.positions, true),
                    ("NORMAL", &t.normals, false),
                    ("TANGENT", &t.tangents, false),
                ] {
                    if !v.is_empty() {
                        let a: Vec<[f32; 3]> = v.iter().map(|x| x.to_array()).collect();
                        o.insert(name.into(), json!(self.floats(&a, bounds)));
                    }
                }
                Value::Object(o)
            })
            .collect()
    }

    /// Every node, in depth-first pre-order (`index` gives each node's position).
    fn write_nodes(&mut self, scene: &Scene, order: &[NodeId], index: &HashMap<NodeId, usize>) {
        for &id in order {
            let node = self.node(scene, id, index);
            self.nodes.push(node);
        }
    }

    /// One node's JSON: name, children, transform, mesh, camera and light.
    fn node(&mut self, scene: &Scene, id: NodeId, index: &HashMap<NodeId, usize>) -> Value {
        let i = index[&id];
        let mut n = Map::new();
        if let Ok(Some(name)) = scene.name(id) {
            n.insert("name".into(), json!(name));
        }
        let children: Vec<usize> = scene
            .children(id)
            .map(|c| c.map(|c| index[&c]).collect())
            .unwrap_or_default();
        if !children.is_empty() {
            n.insert("children".into(), json!(children));
        }
        self.node_transform(&mut n, scene.local(id).unwrap_or_default(), i);
        self.node_mesh(&mut n, scene, id, i);
        self.node_weights(&mut n, scene, id, i);
        self.node_skin(&mut n, scene, id, i);
        if let Ok(j) = scene.get::<armature_kinematics::Joint>(id) {
            self.joints_dropped.0 += 1;
            self.joints_dropped.1 += usize::from(j.kind().is_movable());
        }
        if let Ok(c) = scene.get::<Camera>(id) {
            n.insert("camera".into(), json!(self.cameras.len()));
            self.cameras.push(camera_json(c));
        }
        if let Ok(l) = scene.get::<Light>(id) {
            self.extensions.insert("KHR_lights_punctual");
            n.insert(
                "extensions".into(),
                json!({"KHR_lights_punctual": {"light": self.lights.len()}}),
            );
            self.lights.push(light_json(l));
        }
        Value::Object(n)
    }

    /// A node's local transform: TRS as TRS (defaults left out), a matrix as `matrix`.
    fn node_transform(&mut self, n: &mut Map<String, Value>, local: Transform, i: usize) {
        match local {
            Transform::Trs {
                translation,
                rotation,
                scale,
            } => {
                if translation != Vec3::ZERO {
                    n.insert("translation".into(), json!(v3(translation)));
                }
                if rotation != Quat::IDENTITY {
                    n.insert("rotation".into(), json!(rotation.normalize().to_array()));
                }
                if scale != Vec3::ONE {
                    n.insert("scale".into(), json!(v3(scale)));
                }
            }
            Transform::Matrix(m) => {
                if Transform::fit(m, 1e-4).is_matrix() {
                    self.warnings.push(format!(
                        "node {i}: its matrix has shear, which glTF forbids (\"decomposable to TRS\"); it was written anyway so the world matrices stay exact"
                    ));
                }
                n.insert("matrix".into(), json!(glam::Mat4::from(m).to_cols_array()));
            }
        }
    }

    /// A node's mesh. glTF has no per-node material: a node whose MaterialRef overrides
    /// its mesh's materials gets a copy of the mesh (sharing the accessors) with the
    /// override on every primitive, one copy per (mesh, material) pair.
    fn node_mesh(&mut self, n: &mut Map<String, Value>, scene: &Scene, id: NodeId, i: usize) {
        let override_material = scene
            .get::<MaterialRef>(id)
            .ok()
            .map(|MaterialRef(m)| self.material_index.get(m).copied());
        let Ok(MeshRef(mid)) = scene.get::<MeshRef>(id) else {
            if override_material.is_some() {
                self.warnings.push(format!(
                    "node {i}: it has a material override (MaterialRef) but no mesh; the override was not written"
                ));
            }
            return;
        };
        match (self.mesh_index.get(mid).copied(), override_material) {
            (Some(mi), Some(Some(mat))) => {
                let variant = self.mesh_variant(mi, mat);
                n.insert("mesh".into(), json!(variant));
            }
            (Some(mi), override_material) => {
                if override_material == Some(None) {
                    self.warnings.push(format!(
                        "node {i}: its material override names a material that is not in scene.assets; the mesh's own materials were written"
                    ));
                }
                n.insert("mesh".into(), json!(mi));
            }
            (None, _) => self.warnings.push(format!(
                "node {i}: its mesh was not written (empty or missing)"
            )),
        }
    }

    /// A node's morph weights ([`MorphWeights`]) as its `weights`, when its written mesh
    /// has that many morph targets; otherwise a warning.
    fn node_weights(&mut self, n: &mut Map<String, Value>, scene: &Scene, id: NodeId, i: usize) {
        let Ok(MorphWeights(w)) = scene.get::<MorphWeights>(id) else {
            return;
        };
        let targets = self.written_targets(scene, id);
        if targets == w.len() && targets > 0 {
            n.insert("weights".into(), json!(w));
        } else {
            self.warnings.push(format!(
                "node {i}: its {} morph weights are not written: its written mesh has {targets} morph targets",
                w.len()
            ));
        }
    }

    /// The copy of mesh `mi` with material `mat` on every primitive, made once.
    fn mesh_variant(&mut self, mi: usize, mat: usize) -> usize {
        if let Some(&v) = self.mesh_variants.get(&(mi, mat)) {
            return v;
        }
        let mut copy = self.meshes[mi].clone();
        if let Some(prims) = copy["primitives"].as_array_mut() {
            for prim in prims {
                prim["material"] = json!(mat);
            }
        }
        self.meshes.push(copy);
        let v = self.meshes.len() - 1;
        self.mesh_variants.insert((mi, mat), v);
        v
    }

    /// The finished document: scene 0 with `roots`, every non-empty array, buffer 0
    /// (padded to 4 bytes) and the extensions used.
    fn finish(mut self, roots: Vec<usize>) -> Export {
        if let (joints @ 1.., movable) = self.joints_dropped {
            let (n, verb) = if joints == 1 {
                ("joint", "is")
            } else {
                ("joints", "are")
            };
            let of = if movable > 0 {
                format!(" ({movable} movable)")
            } else {
                String::new()
            };
            self.warnings.push(format!(
                "{joints} {n}{of} {verb} not written (glTF has no joints): each node keeps its joint's current pose as a fixed transform"
            ));
        }
        let mut doc = json!({
            "asset": {"version": "2.0", "generator": concat!("Armature ", env!("CARGO_PKG_VERSION"))},
            "scene": 0,
            "scenes": [{"nodes": roots}],
        });
        let mut put = |key: &str, v: Vec<Value>| {
            if !v.is_empty() {
                doc[key] = Value::Array(v);
            }
        };
        put("nodes", self.nodes);
        put("meshes", self.meshes);
        put("materials", self.materials);
        put("textures", self.textures);
        put("images", self.images);
        put("samplers", self.samplers.iter().map(sampler_json).collect());
        put("cameras", self.cameras);
        put("skins", self.skins);
        put("animations", self.animations);
        put("accessors", self.accessors);
        put("bufferViews", self.views);
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        if !self.bin.is_empty() {
            doc["buffers"] = json!([{"byteLength": self.bin.len()}]);
        }
        if !self.lights.is_empty() {
            doc["extensions"] = json!({"KHR_lights_punctual": {"lights": self.lights}});
        }
        if !self.extensions.is_empty() {
            doc["extensionsUsed"] = json!(self.extensions.iter().collect::<Vec<_>>());
        }
        Export {
            // f32s (accessor bounds, transforms, factors) in their shortest form.
            json: crate::json::shortened(doc),
            bin: self.bin,
            warnings: self.warnings,
        }
    }
}

fn v3(v: Vec3) -> [f32; 3] {
    v.to_array()
}

/// Converts a scene to a glTF document and binary buffer: materials (with their
/// textures), then meshes, then nodes in depth-first pre-order with the roots as scene 0.
pub fn export(scene: &Scene) -> Result<Export, WriteError> {
    export_with_animations(scene, &[])
}

/// [`export`], and `clips` (bound to `scene`'s nodes, as a load returns them) as the
/// document's animations, in order.
pub fn export_with_animations(scene: &Scene, clips: &[Clip]) -> Result<Export, WriteError> {
    let mut b = Builder::default();
    b.write_materials(scene)?;
    b.write_meshes(scene)?;
    let order: Vec<NodeId> = scene.iter_pre_order().collect();
    let index: HashMap<NodeId, usize> = order.iter().enumerate().map(|(i, &n)| (n, i)).collect();
    b.write_skins(scene, &index);
    b.write_nodes(scene, &order, &index);
    b.write_animations(scene, clips, &index);
    let roots = scene.roots().map(|r| index[&r]).collect();
    Ok(b.finish(roots))
}

fn camera_json(c: &Camera) -> Value {
    let mut v = match c.projection {
        Projection::Perspective {
            yfov,
            aspect_ratio,
            znear,
            zfar,
        } => {
            let mut p = json!({"yfov": yfov, "znear": znear});
            if let Some(a) = aspect_ratio {
                p["aspectRatio"] = json!(a);
            }
            if let Some(f) = zfar {
                p["zfar"] = json!(f);
            }
            json!({"type": "perspective", "perspective": p})
        }
        Projection::Orthographic {
            xmag,
            ymag,
            znear,
            zfar,
        } => {
            json!({"type": "orthographic", "orthographic": {"xmag": xmag, "ymag": ymag, "znear": znear, "zfar": zfar}})
        }
    };
    if let Some(n) = &c.name {
        v["name"] = json!(n);
    }
    v
}

fn light_json(l: &Light) -> Value {
    let mut v = json!({"color": v3(l.color), "intensity": l.intensity});
    match l.kind {
        LightKind::Directional => v["type"] = json!("directional"),
        LightKind::Point => v["type"] = json!("point"),
        LightKind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            v["type"] = json!("spot");
            v["spot"] =
                json!({"innerConeAngle": inner_cone_angle, "outerConeAngle": outer_cone_angle});
        }
    }
    if let (Some(r), false) = (l.range, l.kind == LightKind::Directional) {
        v["range"] = json!(r);
    }
    if let Some(n) = &l.name {
        v["name"] = json!(n);
    }
    v
}

fn sampler_json(s: &Sampler) -> Value {
    let wrap = |w: Wrap| match w {
        Wrap::Repeat => 10497,
        Wrap::MirroredRepeat => 33648,
        Wrap::ClampToEdge => 33071,
    };
    let mag = match s.mag_filter {
        Filter::Nearest => 9728,
        Filter::Linear => 9729,
    };
    let min = match (s.min_filter, s.mipmaps) {
        (Filter::Nearest, false) => 9728,
        (Filter::Linear, false) => 9729,
        (Filter::Nearest, true) => 9986,
        (Filter::Linear, true) => 9987,
    };
    json!({"magFilter": mag, "minFilter": min, "wrapS": wrap(s.wrap_u), "wrapT": wrap(s.wrap_v)})
}

fn encode_png(t: &armature_scenegraph::Texture) -> Result<Vec<u8>, WriteError> {
    let err = |reason: String| WriteError::Texture {
        texture: t.name.clone(),
        reason,
    };
    if t.rgba8.len() as u64 != t.width as u64 * t.height as u64 * 4 || t.width == 0 || t.height == 0
    {
        return Err(err(format!(
            "{} bytes of pixels for {}×{} RGBA8",
            t.rgba8.len(),
            t.width,
            t.height
        )));
    }
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(&t.rgba8, t.width, t.height, image::ExtendedColorType::Rgba8)
        .map_err(|e| err(e.to_string()))?;
    Ok(out)
}

use image::ImageEncoder as _;

impl Export {
    /// The binary glTF container.
    pub fn to_glb(&self) -> Result<Vec<u8>, WriteError> {
        let json = serde_json::to_vec(&self.json).expect("a serde_json::Value always serialises");
        let bin = (!self.bin.is_empty()).then_some(self.bin.as_slice());
        glb::build(&json, bin).ok_or(WriteError::TooLarge {
            bytes: (json.len() + self.bin.len()) as u64,
        })
    }

    /// A single `.gltf` JSON text with the buffer embedded as a base64 data URI.
    pub fn to_gltf_embedded(&self) -> String {
        use base64::Engine;
        let mut doc = self.json.clone();
        if !self.bin.is_empty() {
            let b64 = base64::engine::general_purpose::STANDARD.encode(&self.bin);
            doc["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{b64}"));
        }
        serde_json::to_string_pretty(&doc).expect("a serde_json::Value always serialises")
    }

    /// Writes `path` (`.gltf`) and, beside it, `<stem>.bin` with the binary data.
    pub fn write_gltf(&self, path: &Path) -> Result<(), WriteError> {
        let mut doc = self.json.clone();
        if !self.bin.is_empty() {
            let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
            let bin_name = format!("{stem}.bin");
            let uri = percent_encoding::utf8_percent_encode(&bin_name, URI_UNSAFE).to_string();
            doc["buffers"][0]["uri"] = json!(uri);
            let bin_path = path.with_file_name(&bin_name);
            std::fs::write(&bin_path, &self.bin).map_err(|source| WriteError::Io {
                path: bin_path,
                source,
            })?;
        }
        let text =
            serde_json::to_string_pretty(&doc).expect("a serde_json::Value always serialises");
        std::fs::write(path, text).map_err(|source| WriteError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Writes a `.glb` file.
    pub fn write_glb(&self, path: &Path) -> Result<(), WriteError> {
        let bytes = self.to_glb()?;
        std::fs::write(path, bytes).map_err(|source| WriteError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// Characters percent-encoded in a written URI: everything but RFC 3986's unreserved set.
const URI_UNSAFE: &percent_encoding::AsciiSet = &percent_encoding::NON_ALPHANUMERIC
    .remove(b'-')
    .remove(b'.')
    .remove(b'_')
    .remove(b'~');

/// Writes a scene to `path`, as `.glb` or `.gltf` (+ `.bin`) by its extension. Returns
/// the warnings of [`export`].
pub fn write(scene: &Scene, path: impl AsRef<Path>) -> Result<Vec<String>, WriteError> {
    write_with_animations(scene, &[], path)
}

/// [`write()`](fn@write) with `clips` as the document's animations ([`export_with_animations`]).
pub fn write_with_animations(
    scene: &Scene,
    clips: &[Clip],
    path: impl AsRef<Path>,
) -> Result<Vec<String>, WriteError> {
    write_compressed(scene, clips, path, false)
}

/// [`write_with_animations`], with the geometry and animation data EXT_meshopt_compression
/// compressed when `meshopt` ([`Export::compress_meshopt`]).
///
/// # Errors
/// Those of [`write_with_animations`]; [`WriteError::Meshopt`] when `meshopt` is asked
/// of a build without the `meshopt` feature.
pub fn write_compressed(
    scene: &Scene,
    clips: &[Clip],
    path: impl AsRef<Path>,
    meshopt: bool,
) -> Result<Vec<String>, WriteError> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let e = match ext.as_str() {
        "glb" | "gltf" => export_with_animations(scene, clips)?,
        _ => return Err(WriteError::UnsupportedFormat { extension: ext }),
    };
    #[cfg(feature = "meshopt")]
    let mut e = e;
    if meshopt {
        #[cfg(feature = "meshopt")]
        e.compress_meshopt()?;
        #[cfg(not(feature = "meshopt"))]
        return Err(WriteError::Meshopt(
            "this build has no meshopt encoder (the `meshopt` cargo feature is off)".into(),
        ));
    }
    if ext == "glb" {
        e.write_glb(path)?;
    } else {
        e.write_gltf(path)?;
    }
    Ok(e.warnings)
}
