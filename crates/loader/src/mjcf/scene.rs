//! The Armature scene of a compiled model: the world node, one node per body (children
//! of their parent body's node, in MuJoCo's body order), then under each body one node
//! per geom and per site, and the geoms' meshes and colours.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use armature_kinematics::JointId;
use armature_scenegraph::shapes::Shape;
use armature_scenegraph::{
    Material, MaterialId, Mesh, MeshRef, NodeId, Primitive, Scene, Transform,
};
use glam::{Affine3A, Quat, Vec2, Vec3};

use super::MjcfError;
use super::model::{Compiled, GeomDef, GeomKind, Pose};
use super::read::Document;
use crate::meshes::{self, Frame, MeshError, MeshFormat};
use crate::trust::{ReadError, Session, TrustError};

/// Half-size of a plane MuJoCo draws as infinite (size 0).
const INFINITE_PLANE_HALF: f32 = 10.0;

/// A pose as a TRS transform (single precision, unit quaternion).
pub(crate) fn transform(p: &Pose) -> Transform {
    let q = p.quat.normalize();
    Transform::from_trs(
        p.pos.as_vec3(),
        Quat::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32).normalize(),
        Vec3::ONE,
    )
}

/// What the builder makes.
pub(crate) struct Built {
    pub(crate) scene: Scene,
    /// Each body's node, by body index.
    pub(crate) body_nodes: Vec<NodeId>,
    /// The MJCF joints that are Armature [`Joint`](armature_kinematics::Joint) components:
    /// (joint index, node).
    pub(crate) armature_joints: Vec<(usize, JointId)>,
    pub(crate) warnings: Vec<String>,
}

pub(crate) struct Builder<'a> {
    pub(crate) doc: &'a Document,
    pub(crate) model: &'a Compiled,
    pub(crate) session: &'a Session,
    /// Geom groups to draw (`None`: all).
    pub(crate) groups: Option<&'a [i32]>,
    /// Geometry is loaded (off: only the hierarchy).
    pub(crate) geometry: bool,
    scene: Scene,
    materials: HashMap<[u32; 4], MaterialId>,
    /// Mesh assets already read, by name: primitives in the mesh's frame.
    meshes: HashMap<String, Option<Vec<Primitive>>>,
    warnings: Vec<String>,
}

impl<'a> Builder<'a> {
    pub(crate) fn new(
        doc: &'a Document,
        model: &'a Compiled,
        session: &'a Session,
        groups: Option<&'a [i32]>,
    ) -> Self {
        let n = model.bodies.len() + model.geoms.len() + model.sites.len();
        Builder {
            doc,
            model,
            session,
            groups,
            geometry: true,
            scene: Scene::with_capacity(n),
            materials: HashMap::new(),
            meshes: HashMap::new(),
            warnings: Vec::new(),
        }
    }

    fn file(&self) -> String {
        self.doc.files[0].clone()
    }

    fn scene_error(&self, e: armature_scenegraph::SceneError) -> MjcfError {
        MjcfError::Invalid {
            file: self.file(),
            line: 0,
            element: "the scene".into(),
            message: e.to_string(),
        }
    }

    fn budget(&self, source: crate::trust::BudgetError) -> MjcfError {
        MjcfError::Budget {
            file: self.file(),
            source,
        }
    }

    /// Builds the scene with the bodies at `locals` (their qpos0 poses).
    pub(crate) fn build(mut self, locals: &[Pose]) -> Result<Built, MjcfError> {
        let m = self.model;
        let count = (m.bodies.len() + m.geoms.len() + m.sites.len()) as u64;
        self.session
            .budget
            .charge_nodes(|| "the nodes of the bodies, geoms and sites".into(), count)
            .map_err(|e| self.budget(e))?;
        let mut body_nodes = Vec::with_capacity(m.bodies.len());
        for (i, b) in m.bodies.iter().enumerate() {
            let parent = b.parent.map(|p| body_nodes[p]);
            let node = self
                .scene
                .spawn_named(b.name.clone(), parent, transform(&locals[i]))
                .map_err(|e| self.scene_error(e))?;
            body_nodes.push(node);
        }
        let mut armature_joints = Vec::new();
        for (i, b) in m.bodies.iter().enumerate() {
            let Some(joint) = super::joints::armature_joint(b, &m.joints[b.joints.clone()]) else {
                continue;
            };
            let count = joint.joint_count();
            self.scene
                .insert(body_nodes[i], joint)
                .map_err(|e| self.scene_error(e))?;
            for k in 0..count {
                armature_joints.push((b.joints.start + k, JointId::new(body_nodes[i], k)));
            }
        }
        let mut counts = vec![(0usize, 0usize); m.bodies.len()];
        for g in &m.geoms {
            let k = counts[g.body].0;
            counts[g.body].0 += 1;
            let name = g
                .name
                .clone()
                .unwrap_or_else(|| format!("{}/geom{k}", m.bodies[g.body].name));
            let node = self
                .scene
                .spawn_named(name.clone(), Some(body_nodes[g.body]), transform(&g.pose))
                .map_err(|e| self.scene_error(e))?;
            let drawn = self.groups.is_none_or(|gs| gs.contains(&g.group));
            if self.geometry && drawn {
                self.draw(g, &name, node)?;
            }
        }
        for s in &m.sites {
            let k = counts[s.body].1;
            counts[s.body].1 += 1;
            let name = s
                .name
                .clone()
                .unwrap_or_else(|| format!("{}/site{k}", m.bodies[s.body].name));
            self.scene
                .spawn_named(name, Some(body_nodes[s.body]), transform(&s.pose))
                .map_err(|e| self.scene_error(e))?;
        }
        Ok(Built {
            scene: self.scene,
            body_nodes,
            armature_joints,
            warnings: self.warnings,
        })
    }

    fn where_(&self, g: &GeomDef) -> String {
        format!("{}:{}", self.doc.files[g.file], g.line)
    }

    /// The mesh of one geom, on its node.
    fn draw(&mut self, g: &GeomDef, name: &str, node: NodeId) -> Result<(), MjcfError> {
        let what = format!("{}: geom {name:?}", self.where_(g));
        let s = g.size;
        let along_z = Affine3A::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let (shape, fix) = match &g.kind {
            GeomKind::Sphere => (sphere(s[0] as f32), Affine3A::IDENTITY),
            GeomKind::Ellipsoid => (
                sphere(1.0),
                Affine3A::from_scale(Vec3::new(s[0] as f32, s[1] as f32, s[2] as f32)),
            ),
            GeomKind::Capsule => (
                Shape::Capsule {
                    radius: s[0] as f32,
                    height: 2.0 * s[1] as f32,
                    segments: 32,
                    rings: 8,
                },
                along_z,
            ),
            GeomKind::Cylinder => (
                Shape::Cylinder {
                    radius: s[0] as f32,
                    height: 2.0 * s[1] as f32,
                    segments: 32,
                },
                along_z,
            ),
            GeomKind::Box => (
                Shape::Box {
                    size: 2.0 * Vec3::new(s[0] as f32, s[1] as f32, s[2] as f32),
                },
                Affine3A::IDENTITY,
            ),
            GeomKind::Plane => {
                let half = |v: f64| {
                    if v > 0.0 {
                        v as f32
                    } else {
                        INFINITE_PLANE_HALF
                    }
                };
                (
                    Shape::Plane {
                        size: 2.0 * Vec2::new(half(s[0]), half(s[1])),
                        subdivisions: 1,
                    },
                    along_z,
                )
            }
            GeomKind::Mesh(mesh) => {
                let Some(prims) = self.mesh(mesh, &what)? else {
                    return Ok(());
                };
                let material = self.material(g, &what);
                let mut primitives = Vec::with_capacity(prims.len());
                for p in &prims {
                    self.session
                        .budget
                        .charge_primitive(|| format!("{what}: a copy of mesh {mesh:?}"), p)
                        .map_err(|e| self.budget(e))?;
                    let mut p = p.clone();
                    p.material = Some(material);
                    primitives.push(p);
                }
                return self.attach(node, name, primitives);
            }
            GeomKind::Hfield => {
                self.warnings
                    .push(format!("{what}: height fields are not drawn; skipped"));
                return Ok(());
            }
            GeomKind::Sdf => {
                self.warnings
                    .push(format!("{what}: SDF geoms are not drawn; skipped"));
                return Ok(());
            }
        };
        if let Some(m) = &g.fitted_mesh {
            self.warnings.push(format!(
                "{what}: a {} fitted to mesh {m:?} is drawn with the geom's own size",
                shape.kind_name()
            ));
        }
        if let Err(e) = shape.validate() {
            self.warnings.push(format!("{what}: {e}; skipped"));
            return Ok(());
        }
        self.session
            .budget
            .charge(
                || format!("{what}: a {}", shape.kind_name()),
                shape.byte_size(),
            )
            .map_err(|e| self.budget(e))?;
        let mut p = match shape.primitive() {
            Ok(p) => p,
            Err(e) => {
                self.warnings.push(format!("{what}: {e}; skipped"));
                return Ok(());
            }
        };
        p.bake(fix);
        p.material = Some(self.material(g, &what));
        self.attach(node, name, vec![p])
    }

    fn attach(
        &mut self,
        node: NodeId,
        name: &str,
        primitives: Vec<Primitive>,
    ) -> Result<(), MjcfError> {
        let mesh = Mesh {
            name: Some(name.to_owned()),
            primitives,
            weights: Vec::new(),
        };
        let id = self.scene.assets.meshes.insert(mesh);
        self.scene
            .insert(node, MeshRef(id))
            .map_err(|e| self.scene_error(e))?;
        Ok(())
    }

    /// The geom's colour: its `rgba` when written, else its material's, else MuJoCo's
    /// grey.
    fn material(&mut self, g: &GeomDef, what: &str) -> MaterialId {
        let mut rgba = g.rgba;
        if !g.rgba_set
            && let Some(name) = &g.material
        {
            match self.model.materials.get(name) {
                Some(c) => rgba = *c,
                None => self.warnings.push(format!(
                    "{what}: material {name:?} is not defined; grey is used"
                )),
            }
        }
        let key = rgba.map(f32::to_bits);
        if let Some(&id) = self.materials.get(&key) {
            return id;
        }
        let mut mat = Material::from_color(Vec3::new(rgba[0], rgba[1], rgba[2]));
        mat.base_color.w = rgba[3];
        if rgba[3] < 1.0 {
            mat.alpha_mode = armature_scenegraph::AlphaMode::Blend;
        }
        mat.name = g.material.clone();
        let id = self.scene.assets.materials.insert(mat);
        self.materials.insert(key, id);
        id
    }

    /// The primitives of mesh asset `name` in the geom frame (`scale`, `refpos` and
    /// `refquat` applied as MuJoCo applies them); `None` (with a warning) when it cannot
    /// be read. A file the trust rules refuse, or over a limit or the budget, is an
    /// error.
    fn mesh(&mut self, name: &str, what: &str) -> Result<Option<Vec<Primitive>>, MjcfError> {
        if let Some(done) = self.meshes.get(name) {
            return Ok(done.clone());
        }
        let read = self.read_mesh(name, what)?;
        self.meshes.insert(name.to_owned(), read.clone());
        Ok(read)
    }

    fn read_mesh(&mut self, name: &str, what: &str) -> Result<Option<Vec<Primitive>>, MjcfError> {
        let Some(asset) = self.model.meshes.get(name) else {
            self.warnings
                .push(format!("{what}: mesh {name:?} is not defined; skipped"));
            return Ok(None);
        };
        let file_name = self.doc.files[asset.file_index].clone();
        let refused = |source: TrustError| MjcfError::Refused {
            file: file_name.clone(),
            line: asset.line,
            element: asset.element.clone(),
            source: Box::new(source),
        };
        let Some(file) = &asset.file else {
            let why = if asset.inline {
                "inline vertex meshes are not drawn"
            } else {
                "it names no file"
            };
            self.warnings
                .push(format!("{what}: mesh {name:?}: {why}; skipped"));
            return Ok(None);
        };
        let written = match &self.model.meshdir {
            Some(dir) if !is_absolute(file) && !dir.is_empty() => {
                format!("{}/{file}", dir.trim_end_matches(['/', '\\']))
            }
            _ => file.clone(),
        };
        let path: PathBuf = self
            .session
            .policy
            .resolve_path(&written, self.doc.main_dir.as_deref())
            .map_err(refused)?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let format = match MeshFormat::from_extension(&ext) {
            Some(f @ (MeshFormat::Stl | MeshFormat::Obj)) => f,
            _ => {
                self.warnings.push(format!(
                    "{what}: mesh file {} is not STL or OBJ; skipped",
                    path.display()
                ));
                return Ok(None);
            }
        };
        let bytes = match self.session.read(&path, &format!("{} mesh", format.name())) {
            Ok(b) => b,
            Err(ReadError::Io { source, .. }) => {
                self.warnings.push(format!(
                    "{what}: cannot read mesh file {}: {source}; skipped",
                    path.display()
                ));
                return Ok(None);
            }
            Err(e) => {
                return Err(MjcfError::Invalid {
                    file: file_name.clone(),
                    line: asset.line,
                    element: asset.element.clone(),
                    message: e.to_string(),
                });
            }
        };
        let session = self.session;
        let mut open = |written: &str, base: &Path| -> Result<Vec<u8>, crate::LoadError> {
            let nested = session.policy.resolve_path(written, Some(base))?;
            Ok(session.read(&nested, "material library")?)
        };
        let read = meshes::read(
            &bytes,
            &path,
            format,
            Frame::Rviz,
            &session.budget,
            session.limits.max_xml_depth,
            &mut open,
        );
        let read = match read {
            Ok(r) => r,
            Err(MeshError::Malformed(m)) => {
                self.warnings.push(format!(
                    "{what}: cannot read {} mesh {}: {m}; skipped",
                    format.name(),
                    path.display()
                ));
                return Ok(None);
            }
            Err(MeshError::Budget(b)) => return Err(self.budget(b)),
            Err(MeshError::Refused(e)) => {
                return Err(MjcfError::Invalid {
                    file: file_name.clone(),
                    line: asset.line,
                    element: asset.element.clone(),
                    message: e.to_string(),
                });
            }
        };
        // MuJoCo: v' = scale ⊙ (R(refquat)ᵀ (v − refpos)).
        let rq = super::orientation::normalize4(asset.refquat).conjugate();
        let r = Quat::from_xyzw(rq.x as f32, rq.y as f32, rq.z as f32, rq.w as f32);
        let s = asset.scale;
        let m = Affine3A::from_scale(Vec3::new(s[0] as f32, s[1] as f32, s[2] as f32))
            * Affine3A::from_quat(r)
            * Affine3A::from_translation(-Vec3::new(
                asset.refpos[0] as f32,
                asset.refpos[1] as f32,
                asset.refpos[2] as f32,
            ));
        let mut out = Vec::with_capacity(read.parts.len());
        for part in read.parts {
            let mut p = part.primitive;
            p.bake(m * part.placement);
            out.push(p);
        }
        Ok(Some(out))
    }
}

fn sphere(radius: f32) -> Shape {
    Shape::Sphere {
        radius,
        segments: 32,
        rings: 16,
    }
}

fn is_absolute(p: &str) -> bool {
    p.starts_with('/') || p.starts_with('\\') || p.get(1..2) == Some(":")
}
