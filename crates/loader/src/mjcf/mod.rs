//! MuJoCo MJCF models (feature `mjcf`, on by default): a file whose root element is
//! `<mujoco>` (`.mjcf`, or `.xml`, recognised by its root element) loads as an
//! articulated scene whose body poses are those of MuJoCo's `mj_kinematics`.
//!
//! **Structure.** The world body is the root node `world`; every `<body>` is one node
//! named by its name (`body<i>` when it has none), a child of its parent body's node, in
//! MuJoCo's body order (document pre-order). Under each body come its child bodies, then
//! one node per geom (named by its name, else `<body>/geom<k>`, `k` counting that body's
//! geoms from 0), then one per site (`<body>/site<k>`); geoms and sites often share a
//! body's name (MuJoCo's names are per kind), so look a body up as the node of that name
//! among its parent body's node's children. `<frame>` is not a node: its pose composes
//! onto the bodies, joints, geoms and sites inside it, and its `childclass` applies
//! inside it. `<include file>` is replaced by the included file's content, its path
//! relative to the main file's folder (nested includes too).
//!
//! **Compiler and defaults.** `<compiler angle="degree|radian" eulerseq= meshdir=
//! assetdir= autolimits=>` and `<default>` classes (nested classes inherit; an element
//! uses its own `class`, else the innermost body or frame `childclass` — a body's own
//! joints and geoms included — else `main`) are applied as MuJoCo's compiler applies
//! them. `angle` (default degree) applies to `euler`, the `axisangle` angle, hinge
//! `ref` and `range`, never to slide values or qpos.
//!
//! **Orientation.** `quat` (w x y z, normalised), `axisangle` (axis normalised),
//! `euler` (with `eulerseq`: lower case about the moving axes, upper case about the
//! fixed axes), `xyaxes` (y made orthogonal to x) and `zaxis` (−z is 180° about x), at
//! most one per element, each turned into a quaternion with MuJoCo's formulas in double
//! precision.
//!
//! **Joints and qpos.** Hinge, slide, ball and free joints (`<freejoint>` too), with
//! `pos`, `axis`, `ref` and `range` (`limited`, `autolimits`). qpos is MuJoCo's: bodies
//! in order, each body's joints in document order; hinge radians, slide metres, ball
//! `w x y z`, free `x y z w x y z`. [`MjcfModel::qpos0`] is MuJoCo's qpos0 (`ref` for
//! hinge and slide, the identity for a ball, the body's world pose for a free joint),
//! so at qpos0 every body sits where the XML puts it. [`set_qpos`] poses the scene at
//! any qpos and [`set_keyframe`] at a `<key>` (a short `qpos` completed from qpos0);
//! the library computes the poses in double precision exactly as `mj_kinematics` and
//! writes each body node's local transform. The model travels with the scene: it is
//! an [`MjcfModel`] component on the `world` node ([`model`]).
//!
//! **Armature joints.** Every MJCF joint, whatever its type and anchor, is also an
//! Armature joint (hinge: revolute when limited, else continuous; slide: prismatic;
//! ball: ball; free: floating), with the joint's `pos` as its
//! [anchor](armature_kinematics::Joint::anchor) and the qpos value(s) as its position
//! (quaternions in Armature's `x y z w` order): a body's first joint is the
//! [`Joint`](armature_kinematics::Joint) component of the body's node and its other
//! joints are [stacked](armature_kinematics::Joint::stacked) after it in document
//! order, composing as MuJoCo composes them, each named by a
//! [`JointId`] (node, index). So `--joints`, inspect's
//! joint list, the viewer's joint keys and Python's `set_joints` move every joint
//! exactly as qpos does. [`MjcfModel::joint_position`] and [`MjcfModel::qpos`] are the
//! one mapping between the two.
//!
//! **Up axis.** With [`LoadOptions::y_up`](crate::LoadOptions::y_up) the `world` node
//! is `Rx(−90°)` (MuJoCo is z-up, glTF y-up); bodies keep MuJoCo's poses under it.
//!
//! **Geometry.** Plane, sphere, capsule, ellipsoid, cylinder and box geoms (MuJoCo's
//! half-sizes, `fromto`) become shape meshes; mesh geoms read their STL or OBJ file
//! through [`crate::meshes`] with the mesh's `scale`, `refpos` and `refquat` (relative
//! to `meshdir`, else `assetdir`, under the main file's folder). Colours come from
//! `rgba`, else the `<material>`'s `rgba`, else MuJoCo's grey. Height fields and SDFs are
//! a warning; `<composite>`, `<replicate>`, `<attach>` and `<flexcomp>` are skipped with a
//! warning. Sites are nodes without geometry. All geom groups are drawn unless
//! [`LoadOptions::mjcf_groups`](crate::LoadOptions::mjcf_groups) names some.
//!
//! **Trust.** Every file (includes, meshes) resolves through the load's trust policy
//! (the main file's folder is the root), with the size limits, the XML nesting limit
//! across includes and one memory budget; a cycle of includes is an error. Every error
//! is one line naming the file, the line and the element ([`MjcfError`]).
//!
//! ```
//! use armature_loader::{LoadOptions, mjcf};
//!
//! let xml = r#"<mujoco>
//!   <worldbody>
//!     <body name="arm" pos="0 0 1">
//!       <joint name="shoulder" axis="0 1 0" pos="0 0 0.5"/>
//!       <geom type="capsule" fromto="0 0 0 1 0 0" size="0.05"/>
//!     </body>
//!   </worldbody>
//! </mujoco>"#;
//! let mut loaded = mjcf::from_str(xml, None, &LoadOptions::default())?;
//! assert_eq!(mjcf::model(&loaded.scene).unwrap().nq(), 1);
//! // Turn the shoulder by 90° about y (qpos is in radians whatever `angle` says).
//! mjcf::set_qpos(&mut loaded.scene, &[std::f64::consts::FRAC_PI_2])?;
//! loaded.scene.update();
//! let arm = mjcf::model(&loaded.scene).unwrap().body_node(1).unwrap();
//! let p = loaded.scene.world(arm)?.translation;
//! // The body origin swings about the anchor (0, 0, 1.5): from 0.5 below it to 0.5 in −x.
//! assert!((p - glam::Vec3A::new(-0.5, 0.0, 1.5)).length() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod defaults;
mod joints;
mod model;
mod orientation;
mod qpos;
mod read;
mod scene;
#[cfg(test)]
mod tests;
mod xml;

use std::collections::HashMap;
use std::path::Path;

use armature_kinematics::JointId;
use armature_scenegraph::{NodeId, Scene, Transform};

pub use crate::error::MjcfError;
pub use model::{JointType, Keyframe, MjcfBody, MjcfJoint};

use crate::trust::Session;
use crate::{Format, LoadError, LoadOptions, Loaded, NodeSource, SourceMap};

/// An MJCF model as compiled: bodies, joints in qpos order, qpos0 and keyframes, and the
/// scene nodes of the bodies. Loading puts it on the scene's `world` node, where
/// [`model`], [`set_qpos`] and [`set_keyframe`] find it.
#[derive(Clone, Debug)]
pub struct MjcfModel {
    compiled: model::Compiled,
    body_nodes: Vec<NodeId>,
    /// The joints that are Armature joints, with their ids.
    armature_joints: Vec<(usize, JointId)>,
    /// The qpos last set through [`set_qpos`] or [`set_keyframe`] (qpos0 at first).
    qpos: Vec<f64>,
    /// Reused pose buffers of [`set_qpos`] (local, world).
    scratch: (Vec<model::Pose>, Vec<model::Pose>),
}

impl MjcfModel {
    /// The model's name (`<mujoco model>`).
    pub fn name(&self) -> Option<&str> {
        self.compiled.name.as_deref()
    }

    /// The length of qpos.
    pub fn nq(&self) -> usize {
        self.compiled.qpos0.len()
    }

    /// MuJoCo's qpos0: where [`set_qpos`] leaves every body at its XML pose.
    pub fn qpos0(&self) -> &[f64] {
        &self.compiled.qpos0
    }

    /// The bodies in MuJoCo's order; body 0 is the world.
    pub fn bodies(&self) -> &[MjcfBody] {
        &self.compiled.bodies
    }

    /// The joints in qpos order.
    pub fn joints(&self) -> &[MjcfJoint] {
        &self.compiled.joints
    }

    /// The keyframes, each qpos completed from qpos0.
    pub fn keyframes(&self) -> &[Keyframe] {
        &self.compiled.keyframes
    }

    /// The joints that are Armature joints (so `--joints`, inspect's joint list, the
    /// viewer's joint keys and Python see them), in qpos order, as (index into
    /// [`MjcfModel::joints`], its [`JointId`]: the body node and the joint's place among
    /// the body's joints). Every joint of a body is one, whatever its type and anchor
    /// (hinge: revolute or continuous, slide: prismatic, ball: ball, free: floating;
    /// the Armature position is the qpos value, quaternions in Armature's `x y z w`
    /// order, see [`MjcfModel::joint_position`]): the body's first joint is its node's
    /// [`Joint`](armature_kinematics::Joint) component, the others are
    /// [stacked](armature_kinematics::Joint::stacked) after it in document order. Only a
    /// free joint below another body (which MuJoCo refuses) is left out.
    pub fn armature_joints(&self) -> &[(usize, JointId)] {
        &self.armature_joints
    }

    /// The Armature joint of MJCF joint `joint` (an index into [`MjcfModel::joints`]),
    /// when it is one (see [`MjcfModel::armature_joints`]).
    pub fn joint_id(&self, joint: usize) -> Option<JointId> {
        self.armature_joints
            .iter()
            .find(|&&(j, _)| j == joint)
            .map(|&(_, id)| id)
    }

    /// The body node carrying MJCF joint `joint`, when it is an Armature joint (see
    /// [`MjcfModel::joint_id`], which also says which of the node's joints it is).
    pub fn joint_node(&self, joint: usize) -> Option<NodeId> {
        self.joint_id(joint).map(|id| id.node)
    }

    /// The Armature position of MJCF joint `joint` at `qpos` (the one mapping from
    /// qpos to joint positions: hinge and slide `[q]`, ball `[qx, qy, qz, qw]` from
    /// qpos `w x y z`, free `[x, y, z, qx, qy, qz, qw]` from `x y z w qx qy qz`,
    /// quaternions normalised). `None` for an index out of range or a short qpos.
    pub fn joint_position(&self, joint: usize, qpos: &[f64]) -> Option<Vec<f32>> {
        let j = self.compiled.joints.get(joint)?;
        let q = qpos.get(j.qpos_adr..j.qpos_adr + j.kind.nq())?;
        let (p, n) = joints::position_of_qpos(j.kind, q);
        Some(p[..n].to_vec())
    }

    /// The Armature joint name of every MJCF joint, in qpos order (the joint's name,
    /// else `<body>/joint<k>`).
    pub fn joint_names(&self) -> Vec<String> {
        self.compiled
            .joints
            .iter()
            .enumerate()
            .map(|(ji, j)| {
                let b = &self.compiled.bodies[j.body];
                joints::joint_name(j, b, ji - b.joints.start)
            })
            .collect()
    }

    /// A name for each qpos entry: the joint's name for hinge and slide, and
    /// `NAME[w]`, `NAME[x]`, … for the components of ball (`w x y z`) and free
    /// (`x y z qw qx qy qz`) joints.
    pub fn qpos_names(&self) -> Vec<String> {
        let mut out = Vec::with_capacity(self.nq());
        for (j, name) in self.compiled.joints.iter().zip(self.joint_names()) {
            let parts: &[&str] = match j.kind {
                JointType::Hinge | JointType::Slide => &[],
                JointType::Ball => &["w", "x", "y", "z"],
                JointType::Free => &["x", "y", "z", "qw", "qx", "qy", "qz"],
            };
            if parts.is_empty() {
                out.push(name);
            } else {
                out.extend(parts.iter().map(|p| format!("{name}[{p}]")));
            }
        }
        out
    }

    /// The scene's current qpos: the one last set with [`set_qpos`] or
    /// [`set_keyframe`] (qpos0 after loading), with the values of the Armature joints
    /// that `--joints`, the viewer or Python moved since read back from their
    /// [`Joint`](armature_kinematics::Joint)s (the inverse of
    /// [`MjcfModel::joint_position`], in single precision).
    pub fn qpos(&self, scene: &Scene) -> Vec<f64> {
        let mut q = self.qpos.clone();
        q.resize(self.nq(), 0.0);
        for &(ji, id) in &self.armature_joints {
            let j = &self.compiled.joints[ji];
            if let Ok(joint) = armature_kinematics::get_joint(scene, id) {
                let (a, n) = (j.qpos_adr, j.kind.nq());
                // A joint not moved since keeps the qpos's double-precision values.
                let (stored, len) = joints::position_of_qpos(j.kind, &q[a..a + n]);
                if joint.position() != &stored[..len] {
                    joints::qpos_of_position(j.kind, joint.position(), &mut q[a..a + n]);
                }
            }
        }
        q
    }

    /// The scene node of body `index` (0: the world node).
    pub fn body_node(&self, index: usize) -> Option<NodeId> {
        self.body_nodes.get(index).copied()
    }

    /// A keyframe by name, else (for a non-negative integer) by index.
    ///
    /// # Errors
    /// [`MjcfError::Pose`] naming the keyframes there are.
    pub fn keyframe(&self, key: &str) -> Result<&Keyframe, MjcfError> {
        let keys = &self.compiled.keyframes;
        if let Some(k) = keys.iter().find(|k| k.name.as_deref() == Some(key)) {
            return Ok(k);
        }
        if let Ok(i) = key.trim().parse::<usize>()
            && let Some(k) = keys.get(i)
        {
            return Ok(k);
        }
        Err(MjcfError::Pose(format!(
            "keyframe {key:?}: {}",
            self.keyframes_available()
        )))
    }

    /// The keyframes there are, for a message about an unknown one: "the model's
    /// keyframes are 0 \"home\", 1" (index, and name where it has one), or "the model has
    /// no keyframes".
    pub fn keyframes_available(&self) -> String {
        let names: Vec<String> = self
            .compiled
            .keyframes
            .iter()
            .enumerate()
            .map(|(i, k)| match &k.name {
                Some(n) => format!("{i} {n:?}"),
                None => i.to_string(),
            })
            .collect();
        if names.is_empty() {
            "the model has no keyframes".to_owned()
        } else {
            format!("the model's keyframes are {}", names.join(", "))
        }
    }

    /// Every body's world pose at `qpos` as a column-major 4×4 matrix (MuJoCo's
    /// `xmat | xpos`), in double precision, body 0 the world.
    ///
    /// # Errors
    /// [`MjcfError::Pose`] for a qpos of the wrong length or with a non-finite value.
    pub fn world_poses(&self, qpos: &[f64]) -> Result<Vec<glam::DMat4>, MjcfError> {
        qpos::check(qpos, self.nq())?;
        let (mut local, mut world) = (Vec::new(), Vec::new());
        qpos::poses(
            &self.compiled.bodies,
            &self.compiled.joints,
            &self.compiled.qpos0,
            qpos,
            &mut local,
            &mut world,
        );
        Ok(world
            .iter()
            .map(|p| glam::DMat4::from_rotation_translation(p.quat, p.pos))
            .collect())
    }

    /// Writes the body nodes' local transforms for `qpos` into `scene` (the scene this
    /// model was loaded into); call [`Scene::update`] for world matrices. Checked
    /// before anything is written: on error the scene is unchanged.
    ///
    /// # Errors
    /// [`MjcfError::Pose`] for a qpos of the wrong length or with a non-finite value.
    pub fn apply(&self, scene: &mut Scene, qpos: &[f64]) -> Result<(), MjcfError> {
        let mut scratch = (Vec::new(), Vec::new());
        self.apply_with(scene, qpos, &mut scratch)
    }

    fn apply_with(
        &self,
        scene: &mut Scene,
        qpos: &[f64],
        (local, world): &mut (Vec<model::Pose>, Vec<model::Pose>),
    ) -> Result<(), MjcfError> {
        qpos::check(qpos, self.nq())?;
        if let Some(&stale) = self.body_nodes.iter().find(|&&n| !scene.contains(n)) {
            return Err(MjcfError::Pose(format!(
                "the scene does not hold this model's body nodes (node {stale:?} is missing)"
            )));
        }
        qpos::poses(
            &self.compiled.bodies,
            &self.compiled.joints,
            &self.compiled.qpos0,
            qpos,
            local,
            world,
        );
        for (i, &node) in self.body_nodes.iter().enumerate().skip(1) {
            scene
                .set_local(node, scene::transform(&local[i]))
                .map_err(|e| {
                    MjcfError::Pose(format!("body {:?}: {e}", self.compiled.bodies[i].name))
                })?;
        }
        // The Armature joints show the same configuration (MuJoCo's qpos may lie
        // outside a joint's range: stored as given, as MuJoCo keeps it).
        for &(ji, id) in &self.armature_joints {
            let j = &self.compiled.joints[ji];
            let a = j.qpos_adr;
            let (position, n) = joints::position_of_qpos(j.kind, &qpos[a..a + j.kind.nq()]);
            if let Ok(joint) = scene.get_mut::<armature_kinematics::Joint>(id.node) {
                let _ = joint.set_position_of_unchecked(id.index, &position[..n]);
            }
        }
        Ok(())
    }
}

/// The MJCF model of a scene loaded from MJCF (the [`MjcfModel`] on its `world` node).
pub fn model(scene: &Scene) -> Option<&MjcfModel> {
    scene.iter::<MjcfModel>().next().map(|(_, m)| m)
}

/// Poses a scene loaded from MJCF at MuJoCo's `qpos` (nq numbers: hinge radians, slide
/// metres, ball `w x y z`, free `x y z w x y z`; quaternions need not be unit): writes
/// every body node's local transform. Call [`Scene::update`] afterwards for world
/// matrices. On error the scene is unchanged.
///
/// # Errors
/// [`MjcfError::NoModel`] for a scene not loaded from MJCF; [`MjcfError::Pose`] for a
/// qpos of the wrong length or with a non-finite value.
pub fn set_qpos(scene: &mut Scene, qpos: &[f64]) -> Result<(), MjcfError> {
    let (node, mut model) = take(scene)?;
    let mut scratch = std::mem::take(&mut model.scratch);
    let result = model.apply_with(scene, qpos, &mut scratch);
    model.scratch = scratch;
    if result.is_ok() {
        model.qpos.clear();
        model.qpos.extend_from_slice(qpos);
    }
    put_back(scene, node, model);
    result
}

/// Poses a scene loaded from MJCF at one of its keyframes, by name or index (see
/// [`MjcfModel::keyframe`]). On error the scene is unchanged.
///
/// # Errors
/// As [`set_qpos`], and [`MjcfError::Pose`] for an unknown keyframe.
pub fn set_keyframe(scene: &mut Scene, key: &str) -> Result<(), MjcfError> {
    let (node, mut model) = take(scene)?;
    let result = model
        .keyframe(key)
        .map(|k| k.qpos.clone())
        .and_then(|q| model.apply(scene, &q).map(|()| q));
    if let Ok(q) = &result {
        model.qpos.clone_from(q);
    }
    put_back(scene, node, model);
    result.map(|_| ())
}

fn take(scene: &mut Scene) -> Result<(NodeId, MjcfModel), MjcfError> {
    let node = scene
        .iter::<MjcfModel>()
        .next()
        .map(|(n, _)| n)
        .ok_or(MjcfError::NoModel)?;
    let model = scene
        .remove::<MjcfModel>(node)
        .ok()
        .flatten()
        .ok_or(MjcfError::NoModel)?;
    Ok((node, model))
}

fn put_back(scene: &mut Scene, node: NodeId, model: MjcfModel) {
    // The node held the model a moment ago, so it is alive.
    let _ = scene.insert(node, model);
}

/// `true` when the first element of `bytes` (after an XML declaration, comments and a
/// document type) is `<mujoco`.
pub fn is_mjcf(bytes: &[u8]) -> bool {
    root_element(bytes).as_deref() == Some("mujoco")
}

/// The name of the first element in `bytes` (looking at most 64 KiB in).
pub(crate) fn root_element(bytes: &[u8]) -> Option<String> {
    let head = &bytes[..bytes.len().min(64 << 10)];
    let mut s = head.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(head);
    loop {
        let i = s.iter().position(|b| !b.is_ascii_whitespace())?;
        s = &s[i..];
        if s.starts_with(b"<?") {
            s = &s[find(s, b"?>")? + 2..];
        } else if s.starts_with(b"<!--") {
            s = &s[find(s, b"-->")? + 3..];
        } else if s.starts_with(b"<!") {
            s = &s[find(s, b">")? + 1..];
        } else if s.starts_with(b"<") {
            let name: Vec<u8> = s[1..]
                .iter()
                .take_while(|b| !b.is_ascii_whitespace() && **b != b'>' && **b != b'/')
                .copied()
                .collect();
            return String::from_utf8(name).ok();
        } else {
            return None;
        }
    }
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// Loads an MJCF file (see the module docs). Its folder is the trust root and the folder
/// includes and meshes resolve against.
///
/// # Errors
/// [`LoadError::Mjcf`] for what is wrong with the model, the read errors for the file.
pub fn load(path: impl AsRef<Path>, opts: &LoadOptions) -> Result<Loaded, LoadError> {
    let path = path.as_ref();
    let dir = crate::paths::base_folder(path);
    let session = Session::new(Some(dir), opts);
    let bytes = session.read(path, "the MJCF file")?;
    let name = path.display().to_string();
    let text = std::str::from_utf8(&bytes).map_err(|e| MjcfError::Invalid {
        file: name.clone(),
        line: 0,
        element: "the file".into(),
        message: format!("not UTF-8 text: {e}"),
    })?;
    let own = path.canonicalize().ok();
    import(text, &name, Some(dir), own, opts, &session)
}

/// Loads MJCF text; `base` is the folder includes and meshes resolve against (and the
/// trust root unless [`LoadOptions::root`] says otherwise).
///
/// # Errors
/// As [`load`].
pub fn from_str(text: &str, base: Option<&Path>, opts: &LoadOptions) -> Result<Loaded, LoadError> {
    if text.len() as u64 > opts.limits.max_file_bytes {
        return Err(LoadError::limit(
            "the MJCF text",
            text.len() as u64,
            opts.limits.max_file_bytes,
            "bytes",
        ));
    }
    let session = Session::new(base, opts);
    import(text, "<string>", base, None, opts, &session)
}

fn import(
    text: &str,
    name: &str,
    dir: Option<&Path>,
    own: Option<std::path::PathBuf>,
    opts: &LoadOptions,
    session: &Session,
) -> Result<Loaded, LoadError> {
    let doc = read::document(text, name, dir, own, session)?;
    let compiled = model::compile(&doc)?;
    let (mut local, mut world) = (Vec::new(), Vec::new());
    qpos::poses(
        &compiled.bodies,
        &compiled.joints,
        &compiled.qpos0,
        &compiled.qpos0,
        &mut local,
        &mut world,
    );
    let builder = scene::Builder::new(&doc, &compiled, session, opts.mjcf_groups.as_deref());
    let built = builder.build(&local)?;
    let mut warnings = compiled.warnings.clone();
    warnings.extend(built.warnings);
    let mut scene = built.scene;
    let world_node = built.body_nodes[0];
    let model = MjcfModel {
        qpos: compiled.qpos0.clone(),
        compiled,
        body_nodes: built.body_nodes,
        armature_joints: built.armature_joints,
        scratch: (Vec::new(), Vec::new()),
    };
    scene
        .insert(world_node, model)
        .map_err(|e| MjcfError::Pose(e.to_string()))?;
    if opts.y_up {
        // MuJoCo is z-up: the world node turns the model upright (+y up), as a URDF's
        // root links are turned (`LoadOptions::y_up`); body poses relative to the world
        // node stay MuJoCo's.
        let upright =
            Transform::from_rotation(glam::Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2));
        scene
            .set_local(world_node, upright)
            .map_err(|e| MjcfError::Pose(e.to_string()))?;
    }
    scene.update();
    Ok(into_loaded(scene, warnings))
}

fn into_loaded(scene: Scene, warnings: Vec<String>) -> Loaded {
    let mut nodes = SourceMap::default();
    let mut index = HashMap::new();
    for (i, id) in scene.iter_pre_order().enumerate() {
        index.insert(id, i);
        let parent = scene
            .parent(id)
            .ok()
            .flatten()
            .and_then(|p| index.get(&p).copied());
        nodes.insert(id, NodeSource::new(i, parent));
    }
    let meshes = scene.assets.meshes.keys().collect();
    let materials = scene.assets.materials.keys().collect();
    Loaded {
        scene,
        format: Format::Mjcf,
        scenes: Vec::new(),
        default_scene: None,
        scene_index: None,
        nodes,
        unreachable: Vec::new(),
        meshes,
        materials,
        textures: Vec::new(),
        skins: Vec::new(),
        unloaded_rig: None,
        animations: Vec::new(),
        warnings,
        gltf: None,
    }
}
