//! URDF robot import (feature `urdf`, on by default), through the `urdf-rs` crate.
//!
//! Every link becomes a node named after it, in a tree that follows the joints (each
//! link's children in the order their joints appear in the file). The joint that leads
//! to a link becomes a [`Joint`] component on the link's node — every URDF joint type,
//! fixed ones included, with its origin (`xyz`, `rpy` as URDF defines them: fixed-axis
//! roll about x, then pitch about y, then yaw about z), its unit axis (non-unit axes are
//! normalised), limits, velocity and effort limits, and mimic relations (multiplier 1 and
//! offset 0 when the attributes are missing). The node's local transform is
//! `origin · motion(q)` at `q = 0`. So the scene has exactly one node per link, and
//! [`Robot::from_scene`] on the root gives the robot's kinematics. Its position vector is
//! in depth-first link order, not in the file's joint order (Pinocchio's): set joints by
//! name ([`Robot::joint`]) to exchange configurations with other tools.
//!
//! Visual geometry is baked into one mesh per link (each `<visual>` one primitive, with
//! its origin applied): boxes, cylinders (URDF cylinders lie along z), spheres and
//! capsules become [`Shape`] meshes; mesh files are read by [`crate::meshes`] (`.stl`
//! binary or ASCII, Wavefront `.obj` with its materials, COLLADA `.dae` with its node
//! hierarchy, transforms and per-material colours) and `.gltf`/`.glb` files by this
//! crate's glTF loader. COLLADA meshes are read as RViz reads them (its mesh loader
//! since 1.13.23): the root `<unit>` scale is kept, the root `<up_axis>` rotation dropped
//! (robot descriptions are authored against RViz), node transforms are honoured;
//! [`LoadOptions::collada_up_axis`](crate::LoadOptions::collada_up_axis) `Honor` turns
//! each mesh from its declared up axis to z-up instead, and under the default one warning
//! counts the meshes that declare another axis than z and names `--collada-up-axis`. A
//! part with a material of its own keeps it; the URDF `<material>` colours the others
//! (as RViz). With [`LoadOptions::collision`](crate::LoadOptions::collision) each link
//! draws its collision geometry instead of its visuals.
//! Geometry that cannot be loaded (an unknown format, a malformed or missing file) is
//! skipped with a warning in [`Imported::warnings`] (the meshes of a package found
//! nowhere in one warning per package); a mesh
//! the trust rules refuse, or one over a limit or the memory budget, is an error
//! ([`UrdfError::Mesh`]). A link whose visual geometry all failed to load is drawn with its collision
//! geometry instead (when that loads), with a warning; otherwise collision geometry (unless
//! drawn) and inertia are not loaded, and collision meshes that fail to load are not told.
//!
//! Mesh files follow the trust policy every format shares. The trust root of a URDF is
//! its package: the nearest folder at or above the file's holding a `package.xml`, else
//! the file's folder. Every mesh must resolve, links followed, inside the root or inside
//! a folder the user named; absolute paths and `file://` URIs are refused unless
//! [`LoadOptions::allow_outside_root`](crate::LoadOptions::allow_outside_root) (in
//! [`UrdfOptions::load`]) is set. `package://NAME/path` resolves through
//! [`UrdfOptions::package_paths`] (and `load.package_paths`), then the folders of
//! `ROS_PACKAGE_PATH` — the user's own configuration, so trusted — then inside the root
//! only: the root itself when it is package `NAME` (by folder name or `package.xml`),
//! `root/NAME/path`, or `root/path` (description packages copied without their package
//! folder, such as example-robot-data's). It never walks above the root, and `path` may
//! not climb out of the package with `..`.
//!
//! The same [`Limits`](crate::Limits) apply to the URDF file, its STL meshes and its
//! glTF visuals (sizes checked before reading; XML nesting checked before parsing), and
//! one memory budget covers the links, the shapes, the meshes and every copy of a glTF
//! visual's meshes.
//!
//! [`Joint`]: armature_kinematics::Joint
//! [`Robot::from_scene`]: armature_kinematics::Robot::from_scene
//! [`Robot::joint`]: armature_kinematics::Robot::joint
//! [`Shape`]: armature_scenegraph::shapes::Shape

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use armature_kinematics::{self as kinematics, Joint, JointKind, KinematicsError, Robot};
use armature_scenegraph::shapes::Shape;
use armature_scenegraph::{
    Material, MaterialId, Mesh, MeshRef, NodeId, Primitive, Scene, SceneError, Transform,
};
use glam::{Affine3A, DQuat, EulerRot, Vec3};

use crate::meshes::{MeshParts, PartGeometry, PartSource};
use crate::mimic::{self, MimicFailure, PendingMimic};
use crate::trust::{Session, urdf_root_for_file, urdf_root_for_folder};
use crate::{Format, LoadOptions, Loaded, NodeSource, SourceMap};

/// The XML depth guard, format-neutral since COLLADA uses it too: [`crate::xml_depth`].
pub use crate::xml_depth as depth;
mod mesh_file;

pub use depth::TooDeep;

pub use crate::error::UrdfError;

/// Settings of the URDF importer.
#[derive(Clone, Debug)]
pub struct UrdfOptions {
    /// Folders of ROS packages by package name, for `package://NAME/…` mesh paths (a
    /// name here wins over the same name in [`LoadOptions::package_paths`]). A mesh
    /// whose package is found neither here, nor there, nor in `ROS_PACKAGE_PATH`, nor
    /// inside the root is skipped with a warning
    /// ([`TrustError::PackageNotFound`](crate::TrustError::PackageNotFound)'s message,
    /// which names `--package NAME=DIR`, the command line's way to set this).
    pub package_paths: HashMap<String, PathBuf>,
    /// Load visual geometry (default). Off: only links and joints, which is faster for
    /// kinematics.
    pub load_meshes: bool,
    /// Look packages up in the `ROS_PACKAGE_PATH` environment variable (default).
    pub use_ros_package_path: bool,
    /// Turn the robot from URDF's z-up (ROS) convention to glTF's y-up by giving each
    /// root link the local transform `Rx(−90°)`, for viewers that assume y-up. Off by
    /// default: link poses are then exactly those of the URDF (and of Pinocchio, ROS).
    pub y_up: bool,
    /// Limits, memory budget and trust rules for the URDF and every mesh it names (and
    /// more package folders, searched after [`UrdfOptions::package_paths`]).
    pub load: LoadOptions,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        UrdfOptions {
            package_paths: HashMap::new(),
            load_meshes: true,
            use_ros_package_path: true,
            y_up: false,
            load: LoadOptions::default(),
        }
    }
}

impl UrdfOptions {
    /// The options [`crate::load`] imports a `.urdf` with: `opts`' limits, trust rules,
    /// package folders and [`LoadOptions::y_up`], and `ROS_PACKAGE_PATH` unless
    /// [`LoadOptions::ignore_ros_package_path`] is set.
    pub fn for_load(opts: &LoadOptions) -> Self {
        UrdfOptions {
            use_ros_package_path: !opts.ignore_ros_package_path,
            y_up: opts.y_up,
            load: opts.clone(),
            ..UrdfOptions::default()
        }
    }

    /// The load session of a URDF whose trust root (unless `load.root` says otherwise)
    /// is `root`.
    fn session(&self, root: Option<&Path>) -> Session {
        let mut packages = self.load.package_paths.clone();
        packages.extend(self.package_paths.clone());
        Session::with_packages(root, &self.load, packages, self.use_ros_package_path)
    }
}

/// An imported robot.
pub struct Imported {
    /// The scene: one node per link, already propagated.
    pub scene: Scene,
    /// The robot's name (`<robot name>`).
    pub name: String,
    /// The root link's node (the first root when the file has several trees).
    pub root: NodeId,
    /// Every root link's node, in file order.
    pub roots: Vec<NodeId>,
    /// Link name → node.
    pub links: HashMap<String, NodeId>,
    /// Joint name → the node of its child link (where the [`Joint`] component is).
    pub joints: HashMap<String, NodeId>,
    /// Geometry that was skipped, and other problems that did not stop the import.
    pub warnings: Vec<String>,
}

impl std::fmt::Debug for Imported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Imported")
            .field("name", &self.name)
            .field("links", &self.links.len())
            .field("joints", &self.joints.len())
            .field("warnings", &self.warnings)
            .finish_non_exhaustive()
    }
}

impl Imported {
    /// The kinematic model of the robot (from its root link).
    pub fn robot(&self) -> Result<Robot, KinematicsError> {
        Robot::from_scene(&self.scene, self.root)
    }

    /// The import as a generic [`Loaded`] (what [`crate::load`] returns for `.urdf`).
    pub fn into_loaded(self) -> Loaded {
        let mut nodes = SourceMap::default();
        let mut index = HashMap::new();
        for (i, id) in self.scene.iter_pre_order().enumerate() {
            index.insert(id, i);
            let parent = self
                .scene
                .parent(id)
                .ok()
                .flatten()
                .and_then(|p| index.get(&p).copied());
            nodes.insert(id, NodeSource::new(i, parent));
        }
        Loaded {
            warnings: self.warnings,
            ..Loaded::new(self.scene, Format::Urdf, nodes)
        }
    }
}

/// Imports a URDF file; mesh paths resolve relative to its folder (see the module docs).
///
/// Its size is checked against [`Limits::max_file_bytes`](crate::Limits::max_file_bytes)
/// before it is read.
pub fn load(path: impl AsRef<Path>, opts: &UrdfOptions) -> Result<Imported, UrdfError> {
    let path = path.as_ref();
    let session = opts.session(Some(&urdf_root_for_file(path)));
    let bytes = session.read(path, "the URDF file")?;
    let file = path.display().to_string();
    let text = utf8(&bytes, &file)?;
    import(
        text,
        &file,
        Some(crate::paths::base_folder(path)),
        opts,
        &session,
    )
}

/// Imports URDF text; `base` is the folder relative mesh paths resolve against.
pub fn from_str(
    text: &str,
    base: Option<&Path>,
    opts: &UrdfOptions,
) -> Result<Imported, UrdfError> {
    let session = opts.session(base.map(urdf_root_for_folder).as_deref());
    import(text, "<string>", base, opts, &session)
}

/// Imports URDF bytes, which must be UTF-8 text ([`UrdfError::NotUtf8`] otherwise);
/// `base` is as for [`from_str`].
pub fn from_bytes(
    bytes: &[u8],
    base: Option<&Path>,
    opts: &UrdfOptions,
) -> Result<Imported, UrdfError> {
    if bytes.len() as u64 > opts.load.limits.max_file_bytes {
        return Err(UrdfError::Read(crate::trust::ReadError::TooLarge {
            what: "the URDF text".into(),
            path: PathBuf::from("<bytes>"),
            size: bytes.len() as u64,
            limit: opts.load.limits.max_file_bytes,
        }));
    }
    let session = opts.session(base.map(urdf_root_for_folder).as_deref());
    import(utf8(bytes, "<bytes>")?, "<bytes>", base, opts, &session)
}

fn utf8<'a>(bytes: &'a [u8], file: &str) -> Result<&'a str, UrdfError> {
    std::str::from_utf8(bytes).map_err(|source| UrdfError::NotUtf8 {
        file: file.to_owned(),
        source,
    })
}

/// A URDF pose as a transform: translation `xyz`, rotation `Rz(yaw)·Ry(pitch)·Rx(roll)`
/// (computed in double precision).
pub fn pose_transform(xyz: [f64; 3], rpy: [f64; 3]) -> Transform {
    let q = DQuat::from_euler(EulerRot::ZYX, rpy[2], rpy[1], rpy[0]).normalize();
    Transform::from_trs(
        Vec3::new(xyz[0] as f32, xyz[1] as f32, xyz[2] as f32),
        q.as_quat().normalize(),
        Vec3::ONE,
    )
}

fn pose(p: &urdf_rs::Pose) -> Transform {
    pose_transform(p.xyz.0, p.rpy.0)
}

fn import(
    text: &str,
    file: &str,
    base: Option<&Path>,
    opts: &UrdfOptions,
    session: &Session,
) -> Result<Imported, UrdfError> {
    // urdf-rs recurses once per nesting level: bound the depth before handing it over.
    depth::check_depth(text, opts.load.limits.max_xml_depth).map_err(|source| {
        UrdfError::TooDeep {
            file: file.to_owned(),
            source,
        }
    })?;
    let text = strip_empty_textures(text);
    let robot = urdf_rs::read_from_string(&text).map_err(|source| UrdfError::Parse {
        file: file.to_owned(),
        source,
    })?;
    let tree = LinkTree::new(&robot, file)?;
    let mut b = Builder {
        file: file.to_owned(),
        base: base.map(Path::to_owned),
        opts,
        session,
        robot: &robot,
        scene: Scene::with_capacity(robot.links.len()),
        materials: HashMap::new(),
        mesh_cache: HashMap::new(),
        links: HashMap::new(),
        joints: HashMap::new(),
        root_nodes: Vec::new(),
        warnings: Vec::new(),
        up_axes: HashMap::new(),
        skipped: Skipped::default(),
        quiet_failures: false,
    };
    b.spawn_links(&tree)?;
    b.skipped
        .summarise(opts.load.collada_up_axis, &mut b.warnings);
    b.wire_mimics()?;
    kinematics::apply_joints(&mut b.scene).map_err(|e| b.kinematics_error(e))?;
    b.scene.update();
    let outside = crate::joint_range::zero_outside_limits(&b.scene);
    b.warnings
        .extend(outside.iter().map(crate::joint_range::warning));
    Ok(Imported {
        scene: b.scene,
        name: robot.name.clone(),
        root: b.root_nodes[0],
        roots: b.root_nodes,
        links: b.links,
        joints: b.joints,
        warnings: b.warnings,
    })
}

/// The links and joints as a checked forest: every link has at most one parent joint,
/// every joint names existing links, names are unique, and there is a root.
struct LinkTree<'r> {
    /// Link name → its position in the file.
    link_index: HashMap<&'r str, usize>,
    /// The joint leading to each link (`None` for a root).
    parent_joint: Vec<Option<usize>>,
    /// The joints leaving each link, in document order.
    child_joints: Vec<Vec<usize>>,
    /// The root links, in file order.
    roots: Vec<usize>,
}

impl<'r> LinkTree<'r> {
    fn new(robot: &'r urdf_rs::Robot, file: &str) -> Result<Self, UrdfError> {
        let structure = |message: String| UrdfError::Structure {
            file: file.to_owned(),
            message,
        };
        let link_index: HashMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        if link_index.len() != robot.links.len() {
            return Err(structure("two links have the same name".into()));
        }
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        let mut joint_names = HashMap::new();
        for (ji, j) in robot.joints.iter().enumerate() {
            if joint_names.insert(j.name.as_str(), ji).is_some() {
                return Err(structure(format!("two joints are named {}", q(&j.name))));
            }
            let p = *link_index.get(j.parent.link.as_str()).ok_or_else(|| {
                structure(format!(
                    "joint {} names the parent link {}, which does not exist",
                    q(&j.name),
                    q(&j.parent.link)
                ))
            })?;
            let c = *link_index.get(j.child.link.as_str()).ok_or_else(|| {
                structure(format!(
                    "joint {} names the child link {}, which does not exist",
                    q(&j.name),
                    q(&j.child.link)
                ))
            })?;
            if let Some(other) = parent_joint[c] {
                return Err(structure(format!(
                    "link {} is the child of two joints, {} and {}",
                    q(&j.child.link),
                    q(&robot.joints[other].name),
                    q(&j.name)
                )));
            }
            parent_joint[c] = Some(ji);
            child_joints[p].push(ji);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        if roots.is_empty() {
            return Err(structure(
                "no root link: every link is a child of a joint, so the joints form a cycle".into(),
            ));
        }
        Ok(LinkTree {
            link_index,
            parent_joint,
            child_joints,
            roots,
        })
    }
}

struct Builder<'a> {
    file: String,
    base: Option<PathBuf>,
    opts: &'a UrdfOptions,
    /// The load's trust policy, limits and memory budget.
    session: &'a Session,
    robot: &'a urdf_rs::Robot,
    scene: Scene,
    /// Materials by name and colour (bits), shared between links.
    materials: HashMap<(String, Option<[u64; 4]>), MaterialId>,
    /// Mesh files already read (STL, OBJ, COLLADA), by canonical path: their primitives
    /// (materials already in the scene) and placements inside the file.
    mesh_cache: HashMap<PathBuf, Vec<(Primitive, Affine3A)>>,
    /// Link name → node.
    links: HashMap<String, NodeId>,
    /// Joint name → the node of its child link.
    joints: HashMap<String, NodeId>,
    /// The root links' nodes, in file order.
    root_nodes: Vec<NodeId>,
    warnings: Vec<String>,
    /// The up axis each COLLADA file read declares, by canonical path.
    up_axes: HashMap<PathBuf, crate::meshes::UpAxis>,
    /// What is told once for the whole robot rather than per mesh.
    skipped: Skipped,
    /// Meshes that fail to load are not told (the collision geometry tried for a link
    /// whose visuals all failed: it is drawn only when it loads).
    quiet_failures: bool,
}

/// What the import tells in one line each at the end instead of once per mesh: the
/// meshes of each package that was found nowhere, and the COLLADA meshes whose declared
/// up axis is not URDF's z (by axis).
#[derive(Default)]
struct Skipped {
    /// Package name → how many meshes of it were skipped.
    packages: std::collections::BTreeMap<String, usize>,
    /// Declared up axis (not z) → how many drawn meshes declare it.
    up_axes: std::collections::BTreeMap<&'static str, usize>,
}

impl Skipped {
    /// The summary lines, added to `warnings`.
    fn summarise(&self, policy: crate::ColladaUpAxis, warnings: &mut Vec<String>) {
        for (name, &n) in &self.packages {
            let meshes = if n == 1 {
                "1 mesh"
            } else {
                &format!("{n} meshes")
            };
            warnings.push(format!(
                "{meshes} of package `{name}` not found: pass --package {name}=DIR or set ROS_PACKAGE_PATH"
            ));
        }
        if policy == crate::ColladaUpAxis::Rviz {
            for (axis, &n) in &self.up_axes {
                let (meshes, verb) = if n == 1 {
                    ("1 COLLADA mesh", "declares")
                } else {
                    (&*format!("{n} COLLADA meshes"), "declare")
                };
                warnings.push(format!(
                    "{meshes} {verb} {axis}, ignored as RViz ignores it (raw coordinates); if the robot looks broken apart, try --collada-up-axis honor"
                ));
            }
        }
    }
}

impl Builder<'_> {
    fn scene_error(&self, link: &str, source: SceneError) -> UrdfError {
        UrdfError::Scene {
            file: self.file.clone(),
            link: link.to_owned(),
            source,
        }
    }

    fn budget_error(&self, link: &str, source: crate::trust::BudgetError) -> UrdfError {
        UrdfError::Budget {
            file: self.file.clone(),
            link: link.to_owned(),
            source,
        }
    }

    fn kinematics_error(&self, source: KinematicsError) -> UrdfError {
        UrdfError::Kinematics {
            file: self.file.clone(),
            source,
        }
    }

    /// Spawns every link reachable from a root, depth-first (iteratively: deep trees
    /// must not overflow the stack), children in the order of their joints.
    fn spawn_links(&mut self, tree: &LinkTree<'_>) -> Result<(), UrdfError> {
        let mut visited = 0;
        for &r in &tree.roots {
            let mut stack: Vec<(usize, Option<NodeId>)> = vec![(r, None)];
            while let Some((l, parent)) = stack.pop() {
                visited += 1;
                let node = self.spawn_link(l, parent, tree.parent_joint[l])?;
                let robot = self.robot;
                for &cj in tree.child_joints[l].iter().rev() {
                    let child = tree.link_index[robot.joints[cj].child.link.as_str()];
                    stack.push((child, Some(node)));
                }
            }
        }
        if visited != self.robot.links.len() {
            return Err(UrdfError::Structure {
                file: self.file.clone(),
                message: "some links are not reachable from a root: the joints form a cycle".into(),
            });
        }
        Ok(())
    }

    /// One link's node, with the joint that leads to it and its visual geometry.
    fn spawn_link(
        &mut self,
        l: usize,
        parent: Option<NodeId>,
        parent_joint: Option<usize>,
    ) -> Result<NodeId, UrdfError> {
        let robot = self.robot;
        let link = &robot.links[l];
        self.session
            .budget
            .charge_nodes(|| format!("the node of link {:?}", link.name), 1)
            .map_err(|source| self.budget_error(&link.name, source))?;
        let local = if parent.is_none() && self.opts.y_up {
            Transform::from_rotation(glam::Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2))
        } else {
            Transform::IDENTITY
        };
        let node = self
            .scene
            .spawn_named(link.name.clone(), parent, local)
            .map_err(|e| self.scene_error(&link.name, e))?;
        if parent.is_none() {
            self.root_nodes.push(node);
        }
        self.links.insert(link.name.clone(), node);
        if let Some(ji) = parent_joint {
            let joint = self.joint(&robot.joints[ji])?;
            self.joints.insert(robot.joints[ji].name.clone(), node);
            self.scene
                .insert(node, joint)
                .map_err(|e| self.scene_error(&link.name, e))?;
        }
        if self.opts.load_meshes {
            self.visuals(link, node)?;
        }
        Ok(node)
    }

    /// Mimic relations, by joint name (the multiplier defaults to 1, the offset to 0).
    fn wire_mimics(&mut self) -> Result<(), UrdfError> {
        let robot = self.robot;
        let pending = robot
            .joints
            .iter()
            .filter_map(|j| {
                let m = j.mimic.as_ref()?;
                Some(PendingMimic {
                    follower: self.joints[&j.name],
                    leader: m.joint.clone(),
                    multiplier: m.multiplier.unwrap_or(1.0) as f32,
                    offset: m.offset.unwrap_or(0.0) as f32,
                    context: j.name.clone(),
                })
            })
            .collect();
        mimic::wire(&mut self.scene, &self.joints, pending).map_err(
            |(joint, failure)| match failure {
                MimicFailure::UnknownLeader { leader, .. } => UrdfError::Joint {
                    file: self.file.clone(),
                    joint,
                    message: format!(
                        "it mimics {}, which is not a joint of this robot",
                        q(&leader)
                    ),
                },
                MimicFailure::Kinematics(e) => self.kinematics_error(e),
                MimicFailure::Scene(source) => UrdfError::Scene {
                    file: self.file.clone(),
                    link: robot
                        .joints
                        .iter()
                        .find(|j| j.name == joint)
                        .map_or(joint.clone(), |j| j.child.link.clone()),
                    source,
                },
            },
        )
    }

    fn joint(&self, j: &urdf_rs::Joint) -> Result<Joint, UrdfError> {
        use urdf_rs::JointType as T;
        let err = |message: String| UrdfError::Joint {
            file: self.file.clone(),
            joint: j.name.clone(),
            message,
        };
        let refused = |source| UrdfError::Kinematics {
            file: self.file.clone(),
            source,
        };
        let kind = match j.joint_type {
            T::Fixed => JointKind::Fixed,
            T::Revolute => JointKind::Revolute,
            T::Continuous => JointKind::Continuous,
            T::Prismatic => JointKind::Prismatic,
            T::Floating => JointKind::Floating,
            T::Planar => JointKind::Planar,
            T::Spherical => {
                return Err(err(
                    "spherical joints are not part of URDF (urdfdom rejects them) and are not supported".into(),
                ));
            }
        };
        let a = j.axis.xyz.0;
        let axis = Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
        // Normalise in double precision (Romeo's axes are 0.9999997 long).
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let axis = if kind.uses_axis() && n > 0.0 {
            Vec3::new((a[0] / n) as f32, (a[1] / n) as f32, (a[2] / n) as f32)
        } else {
            axis
        };
        let mut joint = Joint::new(j.name.clone(), kind, axis)
            .map_err(refused)?
            .with_origin(pose(&j.origin))
            .map_err(refused)?;
        if kind.can_have_limits() {
            joint = joint
                .with_limits(j.limit.lower as f32, j.limit.upper as f32)
                .map_err(refused)?;
        }
        if kind.is_movable() {
            let finite = |v: f64| (v.is_finite()).then_some(v as f32);
            joint.set_velocity_limit(finite(j.limit.velocity));
            joint.set_effort_limit(finite(j.limit.effort));
        }
        Ok(joint)
    }

    fn material(&mut self, m: Option<&urdf_rs::Material>, link: &str) -> Option<MaterialId> {
        let m = m?;
        // A reference to a robot-level material by name, or an inline definition.
        let def = match (&m.color, &m.texture) {
            (None, None) => self
                .robot
                .materials
                .iter()
                .find(|r| r.name == m.name)
                .unwrap_or(m),
            _ => m,
        };
        if def.texture.is_some() {
            self.warnings.push(format!(
                "link {link:?}: material {:?} has a texture, which is not loaded (its colour is used)",
                def.name
            ));
        }
        let key = (
            def.name.clone(),
            def.color.as_ref().map(|c| c.rgba.0.map(f64::to_bits)),
        );
        if let Some(&id) = self.materials.get(&key) {
            return Some(id);
        }
        let rgba = def.color.as_ref().map_or([1.0; 4], |c| c.rgba.0);
        let mut mat =
            Material::from_color(Vec3::new(rgba[0] as f32, rgba[1] as f32, rgba[2] as f32));
        mat.base_color.w = rgba[3] as f32;
        if rgba[3] < 1.0 {
            mat.alpha_mode = armature_scenegraph::AlphaMode::Blend;
        }
        mat.name = (!def.name.is_empty()).then(|| def.name.clone());
        let id = self.scene.assets.materials.insert(mat);
        self.materials.insert(key, id);
        Some(id)
    }

    fn visuals(&mut self, link: &urdf_rs::Link, node: NodeId) -> Result<(), UrdfError> {
        let mut primitives = Vec::new();
        // Where the mesh comes from, part by part (`None` once a part cannot be named).
        let mut sources = Some(Vec::new());
        // What is drawn: the visual elements, or with `collision` the collision ones.
        let drawn: Vec<(
            &urdf_rs::Pose,
            &urdf_rs::Geometry,
            Option<&urdf_rs::Material>,
        )> = if self.opts.load.collision {
            let c = link.collision.iter();
            c.map(|c| (&c.origin, &c.geometry, None)).collect()
        } else {
            let v = link.visual.iter();
            v.map(|v| (&v.origin, &v.geometry, v.material.as_ref()))
                .collect()
        };
        let kind = if self.opts.load.collision {
            "collision"
        } else {
            "visual"
        };
        for (vi, (origin, geometry, material)) in drawn.into_iter().enumerate() {
            let origin = pose(origin).to_affine();
            let material = self.material(material, &link.name);
            let what = format!("link {:?} {kind} {vi}", link.name);
            let (prims, fix) = self.geometry(geometry, &link.name, &what)?;
            let m = origin * fix;
            if !prims.is_empty() {
                self.record_part(&mut sources, geometry, m, material);
            }
            for (mut p, local) in prims {
                p.bake(m * local);
                // As RViz: a part with a material of its own (COLLADA, OBJ, glTF) keeps
                // it; the URDF's material colours the others.
                if p.material.is_none() {
                    p.material = material;
                }
                primitives.push(p);
            }
        }
        // A link whose visual geometry all failed to load (typically COLLADA) is drawn with
        // its collision geometry, when that loads, so the robot is not invisible; what
        // fails to load of it is not drawn, so not told either.
        let fallback = !self.opts.load.collision && !link.visual.is_empty();
        if primitives.is_empty() && fallback && !link.collision.is_empty() {
            self.quiet_failures = true;
            for (ci, c) in link.collision.iter().enumerate() {
                let what = format!("link {:?} collision {ci}", link.name);
                let (prims, fix) = self.geometry(&c.geometry, &link.name, &what)?;
                let m = pose(&c.origin).to_affine() * fix;
                if !prims.is_empty() {
                    self.record_part(&mut sources, &c.geometry, m, None);
                }
                for (mut p, local) in prims {
                    p.bake(m * local);
                    primitives.push(p);
                }
            }
            self.quiet_failures = false;
            if !primitives.is_empty() {
                self.warnings.push(format!(
                    "link {:?}: no visual geometry could be loaded; its collision geometry is drawn instead",
                    link.name
                ));
            }
        }
        if !primitives.is_empty() {
            let mesh = Mesh {
                name: Some(link.name.clone()),
                primitives,
                weights: Vec::new(),
            };
            let id = self.scene.assets.meshes.insert(mesh);
            self.scene
                .insert(node, MeshRef(id))
                .map_err(|e| self.scene_error(&link.name, e))?;
            if let Some(parts) = sources.filter(|s| !s.is_empty()) {
                self.scene
                    .insert(node, MeshParts(parts))
                    .map_err(|e| self.scene_error(&link.name, e))?;
            }
        }
        Ok(())
    }

    /// Records where one loaded `<geometry>` came from (placed by `placement`): a shape,
    /// or an STL/OBJ/COLLADA file; a glTF visual cannot be named part by part, so the
    /// link keeps no [`MeshParts`].
    fn record_part(
        &self,
        sources: &mut Option<Vec<PartSource>>,
        geometry: &urdf_rs::Geometry,
        placement: Affine3A,
        material: Option<MaterialId>,
    ) {
        let Some(list) = sources.as_mut() else {
            return;
        };
        let geometry = match (shape_of(geometry), geometry) {
            (Some((shape, _)), _) => Some(PartGeometry::Shape(shape)),
            (None, urdf_rs::Geometry::Mesh { filename, .. }) => self
                .session
                .policy
                .resolve_path(filename, self.base.as_deref())
                .ok()
                .filter(|p| {
                    p.extension()
                        .and_then(|e| e.to_str())
                        .and_then(crate::meshes::MeshFormat::from_extension)
                        .is_some()
                })
                .map(|path| PartGeometry::File {
                    path,
                    written: None,
                }),
            (None, _) => None,
        };
        match geometry {
            Some(geometry) => list.push(PartSource {
                placement,
                geometry,
                material,
            }),
            None => *sources = None,
        }
    }

    /// The primitives of one `<geometry>` (each with its own placement) and the fix-up
    /// from Armature's shape frame to URDF's.
    fn geometry(
        &mut self,
        geometry: &urdf_rs::Geometry,
        link: &str,
        what: &str,
    ) -> Result<(Vec<(Primitive, Affine3A)>, Affine3A), UrdfError> {
        let Some((shape, fix)) = shape_of(geometry) else {
            let urdf_rs::Geometry::Mesh { filename, scale } = geometry else {
                return Ok((Vec::new(), Affine3A::IDENTITY));
            };
            let (prims, up) = self.mesh_file(filename, link, what)?;
            let up = up.filter(|&u| u != crate::meshes::UpAxis::Z && !prims.is_empty());
            let turn = match (up, self.opts.load.collada_up_axis) {
                (Some(u), crate::ColladaUpAxis::Honor) => u.to_z_up(),
                _ => Affine3A::IDENTITY,
            };
            if let Some(u) = up {
                *self.skipped.up_axes.entry(u.name()).or_default() += 1;
            }
            return Ok((prims, mesh_scale(scale) * turn));
        };
        Ok((self.shape(shape, link, what)?, fix))
    }

    /// A shape's primitive, charged to the budget first; an invalid shape is skipped
    /// with a warning.
    fn shape(
        &mut self,
        s: Shape,
        link: &str,
        what: &str,
    ) -> Result<Vec<(Primitive, Affine3A)>, UrdfError> {
        if let Err(e) = s.validate() {
            self.warnings.push(format!("{what}: {e}; skipped"));
            return Ok(Vec::new());
        }
        self.session
            .budget
            .charge(|| format!("{what}: a {}", s.kind_name()), s.byte_size())
            .map_err(|source| self.budget_error(link, source))?;
        match s.primitive() {
            Ok(p) => Ok(vec![(p, Affine3A::IDENTITY)]),
            Err(e) => {
                self.warnings.push(format!("{what}: {e}; skipped"));
                Ok(Vec::new())
            }
        }
    }

    /// The primitives of a mesh file, each with its transform inside the file. A file
    /// that cannot be found or read is skipped with a warning; one the trust rules
    /// refuse, or over a limit or the budget, is an error.
    fn mesh_file(
        &mut self,
        filename: &str,
        link: &str,
        what: &str,
    ) -> Result<mesh_file::Found, UrdfError> {
        let mut files = mesh_file::MeshFiles {
            session: self.session,
            options: &self.opts.load,
            mesh_cache: &mut self.mesh_cache,
            scene: &mut self.scene,
            warnings: &mut self.warnings,
            up_axes: &mut self.up_axes,
        };
        match files.load(filename, self.base.as_deref()) {
            Ok(found) => Ok(found),
            Err(mesh_file::Failure::Skip(reason)) => {
                if !self.quiet_failures {
                    self.warnings.push(format!("{what}: {reason}; skipped"));
                }
                Ok((Vec::new(), None))
            }
            Err(mesh_file::Failure::NoPackage(name)) => {
                if !self.quiet_failures {
                    *self.skipped.packages.entry(name).or_default() += 1;
                }
                Ok((Vec::new(), None))
            }
            Err(mesh_file::Failure::Refuse(source)) => Err(UrdfError::Mesh {
                file: self.file.clone(),
                link: link.to_owned(),
                mesh: filename.to_owned(),
                source: Box::new(source),
            }),
        }
    }
}

/// The built-in shape of a `<geometry>` (`None` for a mesh) and the fix-up from
/// Armature's shape frame to URDF's.
fn shape_of(geometry: &urdf_rs::Geometry) -> Option<(Shape, Affine3A)> {
    // Armature's shapes lie along +Y, URDF's along +Z: Rx(90°) maps y to z.
    let along_z = Affine3A::from_rotation_x(std::f32::consts::FRAC_PI_2);
    Some(match geometry {
        urdf_rs::Geometry::Box { size } => (
            Shape::Box {
                size: Vec3::new(size[0] as f32, size[1] as f32, size[2] as f32),
            },
            Affine3A::IDENTITY,
        ),
        urdf_rs::Geometry::Sphere { radius } => (
            Shape::Sphere {
                radius: *radius as f32,
                segments: 32,
                rings: 16,
            },
            Affine3A::IDENTITY,
        ),
        urdf_rs::Geometry::Cylinder { radius, length } => (
            Shape::Cylinder {
                radius: *radius as f32,
                height: *length as f32,
                segments: 32,
            },
            along_z,
        ),
        urdf_rs::Geometry::Capsule { radius, length } => (
            Shape::Capsule {
                radius: *radius as f32,
                height: *length as f32,
                segments: 32,
                rings: 8,
            },
            along_z,
        ),
        urdf_rs::Geometry::Mesh { .. } => return None,
    })
}

/// A mesh's `scale` attribute as a transform.
fn mesh_scale(scale: &Option<urdf_rs::Vec3>) -> Affine3A {
    Affine3A::from_scale(scale.map_or(Vec3::ONE, |s| {
        Vec3::new(s[0] as f32, s[1] as f32, s[2] as f32)
    }))
}

/// Removes `<texture/>` elements without a `filename` (iCub's files have them; urdfdom
/// ignores them, urdf-rs rejects them).
fn strip_empty_textures(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains("<texture") {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find("<texture") {
        out.push_str(&rest[..i]);
        let tail = &rest[i..];
        match tail.find('>') {
            Some(end) if tail[..end].ends_with('/') && !tail[..end].contains("filename") => {
                rest = &tail[end + 1..];
            }
            Some(end) => {
                out.push_str(&tail[..=end]);
                rest = &tail[end + 1..];
            }
            None => {
                out.push_str(tail);
                rest = "";
            }
        }
    }
    out.push_str(rest);
    std::borrow::Cow::Owned(out)
}

/// Resolves a URDF mesh file name (`package://`, relative to the URDF's folder
/// `urdf_dir`, or — when the trust rules are lifted — absolute or `file://`) under the
/// trust rules of the module docs: the trust root is the package holding `urdf_dir`
/// (else `urdf_dir`). The returned path is canonical when the file exists. `Err` says
/// why the name is refused or not found.
pub fn resolve_package(
    filename: &str,
    urdf_dir: Option<&Path>,
    opts: &UrdfOptions,
) -> Result<PathBuf, String> {
    let session = opts.session(urdf_dir.map(urdf_root_for_folder).as_deref());
    session
        .policy
        .resolve_path(filename, urdf_dir)
        .map_err(|e| e.to_string())
}

/// A name from the file as messages quote it (at most 80 characters of it).
fn q(name: &str) -> String {
    crate::error::quote_input(name, crate::error::QUOTED_INPUT_CHARS)
}
