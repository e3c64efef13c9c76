//! Reading RON scene files.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use armature_kinematics::{self as kinematics, Joint, JointKind, KinematicsError};
use armature_scenegraph::shapes::Shape;
use armature_scenegraph::{
    AlphaMode, Camera, Component as SceneComponent, Light, LightKind, Material, MaterialId,
    MaterialRef, Mesh, MeshId, MeshRef, NodeId, Primitive, Projection, Scene, SceneError,
    Transform,
};
use glam::{Mat4, Quat, Vec2, Vec3, Vec4};

mod animation;
#[cfg(feature = "mesh-files")]
mod parts;

use super::error::{RonError, VersionFound, syntax};
use super::format::*;
use super::keys::{MaterialKey, ShapeKey};
use super::{GltfInclude, GltfMesh};
use crate::asset_copy::AssetCopier;
use crate::mimic::{self, MimicFailure, PendingMimic};
use crate::trust::budget::primitive_bytes;
use crate::trust::{BudgetError, Reference, Session, TrustError, classify_path};
use crate::{Format, LoadError, LoadOptions, Loaded, NodeSource, SourceMap};

fn ron_options() -> ::ron::Options {
    ::ron::Options::default().with_default_extension(::ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Loads a RON scene file. glTF files it names resolve relative to its folder, and must
/// lie inside the trust root (the file's folder unless [`LoadOptions::root`] says
/// otherwise). Its size is checked against the limits before it is read.
pub fn load(path: impl AsRef<Path>, opts: &LoadOptions) -> Result<Loaded, LoadError> {
    let path = path.as_ref();
    let base = crate::paths::base_folder(path);
    let session = Session::new(Some(base), opts);
    let bytes = session.read(path, "the RON file")?;
    let file = path.display().to_string();
    let text = utf8(&bytes, &file)?;
    parse(text, &file, Some(base), opts, &session)
}

/// Loads a RON scene from text. `base` is the folder glTF paths resolve against (`None`:
/// a file naming a glTF file is an error).
pub fn from_str(text: &str, base: Option<&Path>, opts: &LoadOptions) -> Result<Loaded, LoadError> {
    parse(text, "<string>", base, opts, &Session::new(base, opts))
}

/// Loads a RON scene from bytes, which must be UTF-8 text ([`RonError::NotUtf8`]
/// otherwise). `base` is as for [`from_str`].
pub(crate) fn from_bytes(
    bytes: &[u8],
    base: Option<&Path>,
    opts: &LoadOptions,
) -> Result<Loaded, LoadError> {
    let session = Session::new(base, opts);
    parse(utf8(bytes, "<bytes>")?, "<bytes>", base, opts, &session)
}

fn utf8<'a>(bytes: &'a [u8], file: &str) -> Result<&'a str, RonError> {
    std::str::from_utf8(bytes).map_err(|source| RonError::NotUtf8 {
        file: file.to_owned(),
        source,
    })
}

/// Parses the text into the format types (checking the version first).
pub(crate) fn parse_file(text: &str, file: &str) -> Result<SceneFile, RonError> {
    let opts = ron_options();
    match opts.from_str::<VersionProbe>(text) {
        Ok(VersionProbe { version: Some(v) }) if (OLDEST_VERSION..=VERSION).contains(&v) => {}
        Ok(VersionProbe { version }) => {
            return Err(RonError::UnsupportedVersion {
                file: file.to_owned(),
                version: version.map_or(VersionFound::Missing, VersionFound::Number),
                supported: VERSION,
            });
        }
        // A syntax error: report it from the full parse below, with the real message.
        Err(_) => {}
    }
    opts.from_str::<SceneFile>(text)
        .map_err(|e| syntax(file, e))
}

fn parse(
    text: &str,
    file: &str,
    base: Option<&Path>,
    opts: &LoadOptions,
    session: &Session,
) -> Result<Loaded, LoadError> {
    charge_parse(text, file, session)?;
    let mut def = parse_file(text, file)?;
    if !def.meshes.is_empty() && def.version < 3 {
        return Err(RonError::Invalid {
            file: file.to_owned(),
            node: "(meshes)".to_owned(),
            message: "shared `meshes` need `version: 3`".to_owned(),
        }
        .into());
    }
    let mut b = Builder {
        shared_defs: std::mem::take(&mut def.meshes),
        shared_meshes: HashMap::new(),
        file: file.to_owned(),
        base: base.map(Path::to_owned),
        opts,
        session,
        scene: Scene::new(),
        materials: HashMap::new(),
        shape_meshes: HashMap::new(),
        gltf_files: HashMap::new(),
        gltf_meshes: HashMap::new(),
        mimics: Vec::new(),
        joint_nodes: HashMap::new(),
        source: SourceMap::default(),
        paths: HashMap::new(),
        defined: Vec::new(),
        count: 0,
        warnings: Vec::new(),
    };
    b.top_level(&def)?;
    b.wire_mimics()?;
    kinematics::apply_joints(&mut b.scene).map_err(|e| b.kinematics_error("(joints)", e))?;
    b.scene.update();
    let animations = b.animations(&def)?;
    Ok(Loaded {
        animations,
        warnings: b.warnings,
        ..Loaded::new(b.scene, Format::Ron, b.source)
    })
}

struct Builder<'a> {
    file: String,
    base: Option<PathBuf>,
    opts: &'a LoadOptions,
    /// The load's trust policy, limits and memory budget.
    session: &'a Session,
    scene: Scene,
    /// Materials by their definition, shared between nodes.
    materials: HashMap<MaterialKey, MaterialId>,
    /// Shape meshes by (shape, material).
    shape_meshes: HashMap<ShapeKey, MeshId>,
    /// Loaded glTF files by resolved path.
    gltf_files: HashMap<PathBuf, Loaded>,
    /// Copied glTF meshes by (file, index).
    gltf_meshes: HashMap<(PathBuf, usize), MeshId>,
    /// The file's shared meshes (`meshes`, version 3), and those built, by index.
    shared_defs: Vec<MeshDef>,
    shared_meshes: HashMap<usize, MeshId>,
    /// Mimic relations, with the follower's node path.
    mimics: Vec<PendingMimic<String>>,
    /// Joint name → node.
    joint_nodes: HashMap<String, NodeId>,
    source: SourceMap,
    /// Each node's path in messages ([`super::message_path`]).
    paths: HashMap<NodeId, String>,
    /// The file's node definitions in reading order (what an animation's node index
    /// refers to; included glTF nodes are not among them).
    defined: Vec<NodeId>,
    count: usize,
    warnings: Vec<String>,
}

impl Builder<'_> {
    fn invalid(&self, node: &str, message: impl Into<String>) -> RonError {
        RonError::Invalid {
            file: self.file.clone(),
            node: node.to_owned(),
            message: message.into(),
        }
    }

    fn scene_error(&self, node: &str, source: SceneError) -> RonError {
        RonError::Scene {
            file: self.file.clone(),
            node: node.to_owned(),
            source,
        }
    }

    fn budget_error(&self, node: &str, source: BudgetError) -> RonError {
        RonError::Budget {
            file: self.file.clone(),
            node: node.to_owned(),
            source,
        }
    }

    fn kinematics_error(&self, node: &str, source: KinematicsError) -> RonError {
        RonError::Kinematics {
            file: self.file.clone(),
            node: node.to_owned(),
            source,
        }
    }

    /// Adds a component to a node of the scene being built.
    fn insert<T: SceneComponent>(&mut self, id: NodeId, c: T, path: &str) -> Result<(), RonError> {
        match self.scene.insert(id, c) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.scene_error(path, e)),
        }
    }

    /// The file's top-level nodes, in order: roots, or (version 2) children of an
    /// earlier top-level node named by `parent`.
    fn top_level(&mut self, file: &SceneFile) -> Result<(), LoadError> {
        let mut top: Vec<(NodeId, usize)> = Vec::with_capacity(file.nodes.len());
        for (i, n) in file.nodes.iter().enumerate() {
            let fallback = format!("#{i}");
            let parent = match n.parent {
                None => None,
                Some(_) if file.version < 2 => {
                    return Err(self
                        .invalid(&fallback, "`parent` needs `version: 2`")
                        .into());
                }
                Some(p) => match top.get(p) {
                    Some(&(id, index)) if p < i => Some((id, index)),
                    _ => {
                        return Err(self
                            .invalid(
                                &fallback,
                                format!(
                                    "`parent: {p}` must name an earlier node of the top-level list (this is node {i})"
                                ),
                            )
                            .into());
                    }
                },
            };
            let id = self.node(n, parent.map(|p| p.0), parent.map(|p| p.1), &fallback)?;
            let index = self.source.source(id).map_or(usize::MAX, |s| s.index);
            top.push((id, index));
        }
        Ok(())
    }

    /// Builds the node `def` and its subtree under `parent`; `fallback` names it in
    /// messages when it has no name.
    fn node(
        &mut self,
        def: &NodeDef,
        parent: Option<NodeId>,
        parent_index: Option<usize>,
        fallback: &str,
    ) -> Result<NodeId, LoadError> {
        let path = self.node_path(def, parent, fallback);
        let transform = self.transform(def, &path)?;
        let (id, index) = self.spawn(def, parent, parent_index, transform, &path)?;
        self.defined.push(id);
        let material = match &def.material {
            Some(m) => Some(self.material(m, &path)?),
            None => None,
        };
        self.attach_mesh(id, def.mesh.as_ref(), material, &path)?;
        self.attach_camera_and_light(id, def, &path)?;
        if let Some(j) = &def.joint {
            self.attach_joint(id, j, def, transform, &path)?;
        }
        if let Some(file) = &def.include {
            self.include(id, index, file, &path)?;
        }
        for (i, c) in def.children.iter().enumerate() {
            if c.parent.is_some() {
                return Err(self
                    .invalid(
                        &path,
                        "`parent` is for top-level nodes; a nested node's parent is the node it is in",
                    )
                    .into());
            }
            self.node(c, Some(id), Some(index), &format!("#{i}"))?;
        }
        Ok(id)
    }

    /// The node's path in messages: `parent/name`, or the fallback `#i` for a node
    /// without a name.
    fn node_path(&self, def: &NodeDef, parent: Option<NodeId>, fallback: &str) -> String {
        let own = def.name.as_deref().unwrap_or(fallback);
        let parent = parent.and_then(|p| self.paths.get(&p)).map(String::as_str);
        super::message_path(parent, own)
    }

    /// Spawns the node and records where it came from; returns it and its source index.
    fn spawn(
        &mut self,
        def: &NodeDef,
        parent: Option<NodeId>,
        parent_index: Option<usize>,
        transform: Transform,
        path: &str,
    ) -> Result<(NodeId, usize), RonError> {
        self.session
            .budget
            .charge_nodes(|| "a node".to_owned(), 1)
            .map_err(|e| self.budget_error(path, e))?;
        let id = match &def.name {
            Some(n) => self.scene.spawn_named(n.clone(), parent, transform),
            None => self.scene.spawn(parent, transform),
        }
        .map_err(|e| self.scene_error(path, e))?;
        let index = self.count;
        self.count += 1;
        self.source.insert(id, NodeSource::new(index, parent_index));
        self.paths.insert(id, path.to_owned());
        Ok((id, index))
    }

    /// The node's mesh: a glTF file's mesh, inline data or a built-in shape (shared
    /// between nodes with the same shape and material), and its material.
    fn attach_mesh(
        &mut self,
        id: NodeId,
        mesh: Option<&MeshDef>,
        material: Option<MaterialId>,
        path: &str,
    ) -> Result<(), RonError> {
        match mesh {
            Some(MeshDef::Gltf { path: file, mesh }) => {
                let mesh_id = self.gltf_mesh(file, mesh, path)?;
                self.insert(id, MeshRef(mesh_id), path)?;
                let source = GltfMesh {
                    path: file.clone(),
                    mesh: mesh.clone(),
                };
                self.insert(id, source, path)?;
            }
            #[cfg(feature = "mesh-files")]
            Some(def @ (MeshDef::File { .. } | MeshDef::Parts(_))) => {
                let mesh_id = self.parts_mesh(id, def, path)?;
                self.insert(id, MeshRef(mesh_id), path)?;
            }
            #[cfg(not(feature = "mesh-files"))]
            Some(MeshDef::File { .. } | MeshDef::Parts(_)) => {
                return Err(self.invalid(
                    path,
                    "File and Parts meshes need the loader's `mesh-files` feature (on with `urdf`)",
                ));
            }
            Some(MeshDef::Inline { name, primitives }) => {
                let mesh_id = self.inline_mesh(name, primitives, path)?;
                self.insert(id, MeshRef(mesh_id), path)?;
            }
            Some(&MeshDef::Shared(i)) => {
                let mesh_id = match self.shared_meshes.get(&i) {
                    Some(&m) => m,
                    None => {
                        // Built once, then found above: the definition is not needed again.
                        let def = self.shared_defs.get_mut(i);
                        let def = def.map(|d| std::mem::replace(d, MeshDef::Shared(i)));
                        let Some(MeshDef::Inline { name, primitives }) = def else {
                            let n = self.shared_defs.len();
                            let e = format!(
                                "`Shared({i})` names no inline mesh of the file's `meshes` ({n} of them)"
                            );
                            return Err(self.invalid(path, e));
                        };
                        let m = self.inline_mesh(&name, &primitives, path)?;
                        self.shared_meshes.insert(i, m);
                        m
                    }
                };
                self.insert(id, MeshRef(mesh_id), path)?;
            }
            Some(shape_def) => {
                let (mesh_id, shape) = self.shape_mesh(shape_def, material, path)?;
                self.insert(id, MeshRef(mesh_id), path)?;
                self.insert(id, shape, path)?;
                // The material is baked into the shape's mesh.
                return Ok(());
            }
            None => {}
        }
        if let Some(m) = material {
            self.insert(id, MaterialRef(m), path)?;
        }
        Ok(())
    }

    /// An inline mesh's primitives, built (and charged) into a new scene mesh.
    fn inline_mesh(
        &mut self,
        name: &Option<String>,
        primitives: &[PrimitiveDef],
        path: &str,
    ) -> Result<MeshId, RonError> {
        let mut prims = Vec::with_capacity(primitives.len());
        for (i, p) in primitives.iter().enumerate() {
            prims.push(self.primitive(p, &format!("{path} (primitive {i})"))?);
        }
        let mesh = Mesh {
            name: name.clone(),
            primitives: prims,
            weights: Vec::new(),
        };
        Ok(self.scene.assets.meshes.insert(mesh))
    }

    /// The mesh of a built-in shape with `material`, made once per (shape, material).
    fn shape_mesh(
        &mut self,
        def: &MeshDef,
        material: Option<MaterialId>,
        path: &str,
    ) -> Result<(MeshId, Shape), RonError> {
        let (Some(shape), Some(key)) = (shape_of(def), ShapeKey::new(def, material)) else {
            return Err(self.invalid(path, "not a built-in shape"));
        };
        if let Some(&m) = self.shape_meshes.get(&key) {
            return Ok((m, shape));
        }
        let shape_error = |source| RonError::Shape {
            file: self.file.clone(),
            node: path.to_owned(),
            source,
        };
        // Validated (counts checked) and charged to the budget before anything is made.
        shape.validate().map_err(shape_error)?;
        self.session
            .budget
            .charge(|| format!("a {}", shape.kind_name()), shape.byte_size())
            .map_err(|e| self.budget_error(path, e))?;
        let mut mesh = shape.mesh().map_err(shape_error)?;
        for p in &mut mesh.primitives {
            p.material = material;
        }
        let m = self.scene.assets.meshes.insert(mesh);
        self.shape_meshes.insert(key, m);
        Ok((m, shape))
    }

    fn attach_camera_and_light(
        &mut self,
        id: NodeId,
        def: &NodeDef,
        path: &str,
    ) -> Result<(), RonError> {
        if let Some(c) = &def.camera {
            let cam = camera(c);
            cam.projection
                .validate()
                .map_err(|source| RonError::Camera {
                    file: self.file.clone(),
                    node: path.to_owned(),
                    source,
                })?;
            self.insert(id, cam, path)?;
        }
        if let Some(l) = &def.light {
            let light = light(l);
            light.validate().map_err(|source| RonError::Light {
                file: self.file.clone(),
                node: path.to_owned(),
                source,
            })?;
            self.insert(id, light, path)?;
        }
        Ok(())
    }

    /// The node's joint (its origin is the node's transform); a mimic relation waits
    /// for [`Builder::wire_mimics`].
    fn attach_joint(
        &mut self,
        id: NodeId,
        j: &JointDef,
        def: &NodeDef,
        origin: Transform,
        path: &str,
    ) -> Result<(), RonError> {
        let (joint, outside) = self.joint(j, def, origin, path)?;
        self.warnings.extend(outside);
        if self.joint_nodes.contains_key(joint.name()) {
            return Err(self.invalid(
                path,
                format!(
                    "a second joint named {:?}: joint names must be unique",
                    joint.name()
                ),
            ));
        }
        self.joint_nodes.insert(joint.name().to_owned(), id);
        if let Some(m) = &j.mimic {
            self.mimics.push(PendingMimic {
                follower: id,
                leader: m.joint.clone(),
                multiplier: m.multiplier,
                offset: m.offset,
                context: path.to_owned(),
            });
        }
        self.insert(id, joint, path)
    }

    fn transform(&self, def: &NodeDef, path: &str) -> Result<Transform, RonError> {
        if let Some(m) = &def.matrix {
            if def.translation.is_some() || def.rotation.is_some() || def.scale.is_some() {
                return Err(self.invalid(
                    path,
                    "give either `matrix` or translation/rotation/scale, not both",
                ));
            }
            if m.len() != 16 {
                return Err(self.invalid(
                    path,
                    format!(
                        "`matrix` needs 16 numbers (column-major 4×4), it has {}",
                        m.len()
                    ),
                ));
            }
            let mat = Mat4::from_cols_slice(m);
            return Transform::from_mat4(mat).map_err(|e| self.scene_error(path, e));
        }
        let translation = def.translation.map_or(Vec3::ZERO, |v| Vec3::from(v.0));
        let scale = def.scale.map_or(Vec3::ONE, |v| Vec3::from(v.0));
        let rotation = def.rotation.as_ref().map_or(Quat::IDENTITY, rotation);
        Transform::from_trs(translation, rotation, scale)
            .validated()
            .map_err(|e| self.scene_error(path, e))
    }

    fn material(&mut self, m: &MaterialDef, path: &str) -> Result<MaterialId, RonError> {
        let c = |v: f32, what: &str| -> Result<f32, RonError> {
            if v.is_finite() {
                Ok(v)
            } else {
                Err(self.invalid(path, format!("material {what} must be finite")))
            }
        };
        let (r, g, bl, a) = m.base_color;
        let mat = Material {
            name: m.name.clone(),
            base_color: Vec4::new(
                c(r, "base_color")?,
                c(g, "base_color")?,
                c(bl, "base_color")?,
                c(a, "base_color")?,
            ),
            metallic: c(m.metallic, "metallic")?,
            roughness: c(m.roughness, "roughness")?,
            emissive: Vec3::new(
                c(m.emissive.0, "emissive")?,
                c(m.emissive.1, "emissive")?,
                c(m.emissive.2, "emissive")?,
            ),
            emissive_strength: c(m.emissive_strength, "emissive_strength")?,
            alpha_mode: match m.alpha {
                AlphaDef::Opaque => AlphaMode::Opaque,
                AlphaDef::Mask(cutoff) => AlphaMode::Mask { cutoff },
                AlphaDef::Blend => AlphaMode::Blend,
            },
            double_sided: m.double_sided,
            unlit: m.unlit,
            ..Material::default()
        };
        let key = MaterialKey::new(m);
        if let Some(&id) = self.materials.get(&key) {
            return Ok(id);
        }
        let id = self.scene.assets.materials.insert(mat);
        self.materials.insert(key, id);
        Ok(id)
    }

    fn primitive(&mut self, p: &PrimitiveDef, path: &str) -> Result<Primitive, RonError> {
        let bytes = [
            (p.positions.len(), 12),
            (p.normals.len(), 12),
            (p.uvs.len(), 8),
            (p.indices.as_ref().map_or(0, Vec::len), 4),
        ]
        .iter()
        .fold(0u64, |sum, &(n, each)| {
            sum.saturating_add((n as u64).saturating_mul(each))
        });
        self.session
            .budget
            .charge(|| "an inline primitive".to_owned(), bytes)
            .map_err(|e| self.budget_error(path, e))?;
        let material = match &p.material {
            Some(m) => Some(self.material(m, path)?),
            None => None,
        };
        let prim = Primitive {
            positions: p
                .positions
                .iter()
                .map(|&(x, y, z)| Vec3::new(x, y, z))
                .collect(),
            normals: p
                .normals
                .iter()
                .map(|&(x, y, z)| Vec3::new(x, y, z))
                .collect(),
            uvs: p.uvs.iter().map(|&(u, v)| Vec2::new(u, v)).collect(),
            indices: p.indices.clone(),
            material,
            ..Default::default()
        };
        prim.validate().map_err(|source| RonError::Mesh {
            file: self.file.clone(),
            node: path.to_owned(),
            source,
        })?;
        Ok(prim)
    }

    /// The path to open for a glTF file the scene names, under the load's trust policy.
    fn checked_path(&self, file: &str, node: &str) -> Result<PathBuf, RonError> {
        let refused = |source| RonError::Refused {
            file: self.file.clone(),
            node: node.to_owned(),
            source,
        };
        let reference = classify_path(file).map_err(refused)?;
        if let Reference::Package { .. } = reference {
            return Err(refused(TrustError::Refused {
                reference: file.to_owned(),
                reason: "package:// paths are resolved in URDF files only; use a path relative to the RON file".into(),
            }));
        }
        self.session
            .policy
            .resolve(file, &reference, self.base.as_deref())
            .map_err(|e| match e {
                TrustError::NoBaseFolder { .. } => self.invalid(node, format!("the scene names the glTF file {file:?} but was read from a string without a folder: load it from its path")),
                e => refused(e),
            })
    }

    fn gltf_file(&mut self, file: &str, node: &str) -> Result<PathBuf, RonError> {
        let full = self.checked_path(file, node)?;
        if !self.gltf_files.contains_key(&full) {
            let loaded = crate::gltf::load_in(&full, self.opts, self.session).map_err(|e| {
                RonError::Gltf {
                    file: self.file.clone(),
                    node: node.to_owned(),
                    path: full.clone(),
                    source: Box::new(e),
                }
            })?;
            for w in &loaded.warnings {
                self.warnings.push(format!("{}: {w}", full.display()));
            }
            self.gltf_files.insert(full.clone(), loaded);
        }
        Ok(full)
    }

    /// The copy in this scene of mesh `key` of the glTF file `file`, made once per mesh.
    fn gltf_mesh(&mut self, file: &str, key: &GltfMeshKey, node: &str) -> Result<MeshId, RonError> {
        let full = self.gltf_file(file, node)?;
        let loaded = &self.gltf_files[&full];
        let index = mesh_position(loaded, key)
            .map_err(|problem| self.invalid(node, format!("{} {problem}", full.display())))?;
        if let Some(&m) = self.gltf_meshes.get(&(full.clone(), index)) {
            return Ok(m);
        }
        let src_id = loaded.meshes[index];
        let bytes = loaded.scene.assets.meshes.get(src_id).map_or(0, |m| {
            m.primitives
                .iter()
                .map(primitive_bytes)
                .fold(0, u64::saturating_add)
        });
        self.session
            .budget
            .charge(
                || format!("a copy of mesh {index} of {}", full.display()),
                bytes,
            )
            .map_err(|e| self.budget_error(node, e))?;
        let mut copier = AssetCopier::default();
        let m = copier.mesh(&loaded.scene, src_id, &mut self.scene);
        self.gltf_meshes.insert((full, index), m);
        Ok(m)
    }

    fn include(
        &mut self,
        at: NodeId,
        at_index: usize,
        file: &str,
        node: &str,
    ) -> Result<(), RonError> {
        let full = self.gltf_file(file, node)?;
        let loaded = self.gltf_files.remove(&full).expect("just loaded");
        if !loaded.skins.is_empty() || !loaded.animations.is_empty() {
            self.warnings.push(format!(
                "{}: skins and animations of included glTF files are not kept in the scene",
                full.display()
            ));
        }
        let copied = self.copy_scene(&loaded.scene, at, at_index, &full, node);
        self.gltf_files.insert(full, loaded);
        let include = GltfInclude {
            path: file.to_owned(),
            roots: copied?,
        };
        self.insert(at, include, node)
    }

    /// Copies every tree of `src` below `at` (iteratively: an included file's depth must
    /// not drive recursion), charging the nodes and meshes to the budget first; returns
    /// the copied roots.
    fn copy_scene(
        &mut self,
        src: &Scene,
        at: NodeId,
        at_index: usize,
        full: &Path,
        node: &str,
    ) -> Result<Vec<NodeId>, RonError> {
        let bytes = src.assets.meshes.values().fold(0u64, |sum, m| {
            m.primitives
                .iter()
                .map(primitive_bytes)
                .fold(sum, u64::saturating_add)
        });
        let budget = &self.session.budget;
        let what = || format!("the copy of {}", full.display());
        budget
            .charge_nodes(what, src.node_count() as u64)
            .and_then(|()| budget.charge(what, bytes))
            .map_err(|e| self.budget_error(node, e))?;
        let mut copier = AssetCopier::default();
        let mut roots = Vec::new();
        let mut stack: Vec<(NodeId, NodeId, usize)> = src
            .roots()
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
            .map(|r| (r, at, at_index))
            .collect();
        while let Some((n, parent, parent_index)) = stack.pop() {
            let (id, index) = self
                .copy_node(src, n, parent, parent_index, &mut copier)
                .map_err(|e| self.scene_error(node, e))?;
            if parent == at {
                roots.push(id);
            }
            let children: Vec<NodeId> = src
                .children(n)
                .map_err(|e| self.scene_error(node, e))?
                .collect();
            stack.extend(children.into_iter().rev().map(|c| (c, id, index)));
        }
        Ok(roots)
    }

    /// One node of an included scene, with its mesh, material, camera and light.
    fn copy_node(
        &mut self,
        src: &Scene,
        node: NodeId,
        parent: NodeId,
        parent_index: usize,
        copier: &mut AssetCopier,
    ) -> Result<(NodeId, usize), SceneError> {
        let local = src.local(node)?;
        let id = match src.name(node)? {
            Some(n) => self.scene.spawn_named(n, Some(parent), local),
            None => self.scene.spawn(Some(parent), local),
        }?;
        let index = self.count;
        self.count += 1;
        self.source
            .insert(id, NodeSource::new(index, Some(parent_index)));
        if let Ok(m) = src.get::<MeshRef>(node) {
            let m = copier.mesh(src, m.0, &mut self.scene);
            self.scene.insert(id, MeshRef(m))?;
        }
        if let Ok(m) = src.get::<MaterialRef>(node) {
            let m = copier.material(src, m.0, &mut self.scene);
            self.scene.insert(id, MaterialRef(m))?;
        }
        if let Ok(c) = src.get::<Camera>(node) {
            self.scene.insert(id, c.clone())?;
        }
        if let Ok(l) = src.get::<Light>(node) {
            self.scene.insert(id, l.clone())?;
        }
        Ok((id, index))
    }

    fn joint(
        &self,
        j: &JointDef,
        node: &NodeDef,
        origin: Transform,
        path: &str,
    ) -> Result<(Joint, Option<String>), RonError> {
        let name = j
            .name
            .clone()
            .or_else(|| node.name.clone())
            .ok_or_else(|| {
                self.invalid(
                    path,
                    "a joint needs a name: give the node or the joint a `name`",
                )
            })?;
        let kind = match j.kind {
            JointType::Fixed => JointKind::Fixed,
            JointType::Revolute => JointKind::Revolute,
            JointType::Continuous => JointKind::Continuous,
            JointType::Prismatic => JointKind::Prismatic,
            JointType::Floating => JointKind::Floating,
            JointType::Planar => JointKind::Planar,
            JointType::Ball => JointKind::Ball,
        };
        let bad = |e: KinematicsError| self.kinematics_error(path, e);
        let mut joint = Joint::new(name, kind, Vec3::from(j.axis.0))
            .map_err(bad)?
            .with_origin(origin)
            .map_err(bad)?;
        if let Some(a) = &j.anchor {
            joint = joint.with_anchor(Vec3::from(a.0)).map_err(bad)?;
        }
        if let Some((lower, upper)) = j.limits {
            joint = joint.with_limits(lower, upper).map_err(bad)?;
        }
        joint.set_velocity_limit(j.velocity);
        joint.set_effort_limit(j.effort);
        // A stated position outside the limits is state, not an error: it is kept and
        // told, as the URDF importer keeps a zero outside the limits (and MuJoCo a qpos
        // outside a range), so every pose the writer writes reads back.
        let mut outside = None;
        if let Some(p) = &j.position {
            match joint.set_position(&p.values()) {
                Err(KinematicsError::OutOfLimits {
                    value,
                    lower,
                    upper,
                    ..
                }) => {
                    joint.set_position_unchecked(&p.values()).map_err(bad)?;
                    outside = Some(crate::joint_range::position_warning(
                        joint.name(),
                        value,
                        lower,
                        upper,
                    ));
                }
                r => r.map_err(bad)?,
            }
        }
        if j.mimic.is_some() && kind.position_len() != 1 {
            return Err(self.invalid(
                path,
                format!("a {kind} joint cannot mimic another joint (only 1-DoF joints can)"),
            ));
        }
        Ok((joint, outside))
    }

    /// Points every mimicking joint at its leader, now that all joints exist.
    fn wire_mimics(&mut self) -> Result<(), RonError> {
        let pending = std::mem::take(&mut self.mimics);
        mimic::wire(&mut self.scene, &self.joint_nodes, pending).map_err(|(path, failure)| {
            match failure {
                MimicFailure::UnknownLeader { leader, known } => self.invalid(
                    &path,
                    format!(
                        "the joint mimics {leader:?}, but there is no joint of that name (joints: {known:?})"
                    ),
                ),
                MimicFailure::Kinematics(e) => self.kinematics_error(&path, e),
                MimicFailure::Scene(e) => self.scene_error(&path, e),
            }
        })
    }
}

/// Charges the parsed form of the text to the budget before it is parsed: at most one
/// node per struct with named fields or empty parentheses (`(name: …`, `()`), each the
/// size of a [`NodeDef`]. Tuples of numbers (vertices, vectors) are not counted, so
/// inline mesh data costs nothing extra; a small file of millions of `(),` is refused
/// before the parser allocates them.
///
/// Animation keyframe values are charged too: each number of a `values: [...]` list is
/// its own `KeyValue` (a vector and its heap block, [`KEY_VALUE_BYTES`]), so an 80 MB file of keyframes is refused before it is
/// parsed rather than exhausting memory.
fn charge_parse(text: &str, file: &str, session: &Session) -> Result<(), RonError> {
    let structs = count_structs(text.as_bytes());
    let keys = count_key_values(text.as_bytes());
    let refused = |source| RonError::Budget {
        file: file.to_owned(),
        node: "(the whole file)".to_owned(),
        source,
    };
    session
        .budget
        .charge_items(
            || format!("parsing {structs} nodes"),
            structs,
            std::mem::size_of::<NodeDef>() as u64,
        )
        .map_err(refused)?;
    session
        .budget
        .charge_items(
            || format!("parsing {keys} keyframe numbers"),
            keys,
            KEY_VALUE_BYTES,
        )
        .map_err(refused)
}

/// What one keyframe number holds once parsed: a `Vec<f32>` and its smallest heap block.
const KEY_VALUE_BYTES: u64 = 24 + 32;

/// How many numbers the `values: [...]` lists of a RON text hold (an upper bound: every
/// run of digits inside such a list counts, also in comments). Linear.
fn count_key_values(b: &[u8]) -> u64 {
    const KEY: &[u8] = b"values";
    let mut count = 0u64;
    let mut i = 0;
    while i + KEY.len() <= b.len() {
        if &b[i..i + KEY.len()] != KEY {
            i += 1;
            continue;
        }
        let mut j = i + KEY.len();
        while j < b.len() && b[j].is_ascii_whitespace() {
            j += 1;
        }
        if b.get(j) != Some(&b':') {
            i = j.max(i + 1);
            continue;
        }
        j += 1;
        while j < b.len() && b[j].is_ascii_whitespace() {
            j += 1;
        }
        if b.get(j) != Some(&b'[') {
            i = j;
            continue;
        }
        // To the matching `]`, counting the starts of digit runs.
        let mut depth = 0usize;
        let mut in_number = false;
        while j < b.len() {
            match b[j] {
                b'[' => depth += 1,
                b']' => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            let digit = b[j].is_ascii_alphanumeric() || b[j] == b'.';
            if digit && !in_number {
                count += 1;
            }
            in_number = digit;
            j += 1;
        }
        i = j;
    }
    count
}

/// How many `(` open an empty struct or one with a named field (an upper bound on the
/// nodes, materials, joints, … of a RON text). Linear; braces in strings and comments
/// count too (a bound either way).
fn count_structs(b: &[u8]) -> u64 {
    let mut count = 0u64;
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'(' {
            i += 1;
            continue;
        }
        i += 1;
        while i < b.len() && b[i].is_ascii_whitespace() {
            i += 1;
        }
        match b.get(i) {
            Some(b')') => count += 1,
            Some(c) if c.is_ascii_alphabetic() || *c == b'_' => {
                let mut j = i;
                while j < b.len() && (b[j].is_ascii_alphanumeric() || b[j] == b'_') {
                    j += 1;
                }
                while j < b.len() && b[j].is_ascii_whitespace() {
                    j += 1;
                }
                if b.get(j) == Some(&b':') {
                    count += 1;
                }
                i = j;
            }
            _ => {}
        }
    }
    count
}

/// The file index of the mesh `key` names in a loaded glTF file; `Err` says what the
/// file has instead (to follow the file's name in a message).
fn mesh_position(loaded: &Loaded, key: &GltfMeshKey) -> Result<usize, String> {
    let name_of = |m: MeshId| {
        loaded
            .scene
            .assets
            .meshes
            .get(m)
            .and_then(|m| m.name.as_deref())
    };
    match key {
        GltfMeshKey::Index(i) if *i < loaded.meshes.len() => Ok(*i),
        GltfMeshKey::Index(i) => Err(format!(
            "has {} meshes, there is no mesh {i}",
            loaded.meshes.len()
        )),
        GltfMeshKey::Name(n) => loaded
            .meshes
            .iter()
            .position(|&m| name_of(m) == Some(n.as_str()))
            .ok_or_else(|| {
                let names: Vec<String> = loaded
                    .meshes
                    .iter()
                    .enumerate()
                    .map(|(i, &m)| match name_of(m) {
                        Some(n) => format!("{n:?}"),
                        None => format!("#{i}"),
                    })
                    .collect();
                format!(
                    "has no mesh named {n:?}; its meshes are {}",
                    names.join(", ")
                )
            }),
    }
}

/// The scene-graph shape of a shape variant.
pub(crate) fn shape_of(def: &MeshDef) -> Option<Shape> {
    Some(match *def {
        MeshDef::Box { size } => Shape::Box {
            size: Vec3::from(size.0),
        },
        MeshDef::Sphere {
            radius,
            segments,
            rings,
        } => Shape::Sphere {
            radius,
            segments,
            rings,
        },
        MeshDef::Cylinder {
            radius,
            height,
            segments,
        } => Shape::Cylinder {
            radius,
            height,
            segments,
        },
        MeshDef::Capsule {
            radius,
            height,
            segments,
            rings,
        } => Shape::Capsule {
            radius,
            height,
            segments,
            rings,
        },
        MeshDef::Cone {
            radius,
            height,
            segments,
        } => Shape::Cone {
            radius,
            height,
            segments,
        },
        MeshDef::Plane { size, subdivisions } => Shape::Plane {
            size: Vec2::new(size.0, size.1),
            subdivisions,
        },
        MeshDef::Gltf { .. }
        | MeshDef::Inline { .. }
        | MeshDef::Shared(_)
        | MeshDef::File { .. }
        | MeshDef::Parts(_) => return None,
    })
}

/// The quaternion of a rotation.
pub(crate) fn rotation(r: &Rotation) -> Quat {
    match *r {
        Rotation::Quat([x, y, z, w]) => Quat::from_xyzw(x, y, z, w),
        Rotation::Euler {
            order,
            degrees: [a, b, c],
        } => Quat::from_euler(
            order.to_glam(),
            a.to_radians(),
            b.to_radians(),
            c.to_radians(),
        ),
        Rotation::AxisAngle { axis, degrees } => {
            Quat::from_axis_angle(Vec3::from(axis).normalize(), degrees.to_radians())
        }
    }
}

/// The camera of a definition (not yet validated).
fn camera(c: &CameraDef) -> Camera {
    match c {
        CameraDef::Perspective {
            name,
            yfov,
            aspect_ratio,
            znear,
            zfar,
        } => Camera {
            name: name.clone(),
            projection: Projection::Perspective {
                yfov: *yfov,
                aspect_ratio: *aspect_ratio,
                znear: *znear,
                zfar: *zfar,
            },
        },
        CameraDef::Orthographic {
            name,
            xmag,
            ymag,
            znear,
            zfar,
        } => Camera {
            name: name.clone(),
            projection: Projection::Orthographic {
                xmag: *xmag,
                ymag: *ymag,
                znear: *znear,
                zfar: *zfar,
            },
        },
    }
}

/// The light of a definition (not yet validated).
fn light(l: &LightDef) -> Light {
    let (name, color, intensity, range, kind) = match l {
        LightDef::Directional {
            name,
            color,
            intensity,
        } => (name, color, *intensity, None, LightKind::Directional),
        LightDef::Point {
            name,
            color,
            intensity,
            range,
        } => (name, color, *intensity, *range, LightKind::Point),
        LightDef::Spot {
            name,
            color,
            intensity,
            range,
            inner_cone_angle,
            outer_cone_angle,
        } => (
            name,
            color,
            *intensity,
            *range,
            LightKind::Spot {
                inner_cone_angle: *inner_cone_angle,
                outer_cone_angle: *outer_cone_angle,
            },
        ),
    };
    Light {
        name: name.clone(),
        color: Vec3::new(color.0, color.1, color.2),
        intensity,
        range,
        kind,
    }
}
