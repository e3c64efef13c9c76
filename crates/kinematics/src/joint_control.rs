//! Moving a robot's joints from a keyboard (as `armature view` does): one joint is
//! selected, keys select the next or previous one and move it by a step within its
//! limits; mimic joints follow their leaders. The readout names the joint and its
//! position (the viewer puts it in its title bar). No window here: a viewer feeds it keys.
//!
//! ```
//! use armature_kinematics::joint_control::{JointControl, JointKey};
//! use armature_kinematics::Joint;
//! use armature_scenegraph::{Scene, Transform};
//! use glam::Vec3;
//!
//! let mut scene = Scene::new();
//! let base = scene.spawn(None, Transform::IDENTITY)?;
//! let arm = scene.spawn(Some(base), Transform::IDENTITY)?;
//! scene.insert(arm, Joint::revolute("shoulder", Vec3::Z, -1.0, 1.0)?)?;
//! let mut keys = JointControl::new(&scene).expect("a movable joint");
//! keys.press(&mut scene, JointKey::Increase)?; // a 40th of the range: 0.05 rad
//! assert_eq!(keys.readout(&scene), "joint 1/1 shoulder = 0.050 rad [-1.000, 1.000]");
//! # Ok::<(), armature_kinematics::KinematicsError>(())
//! ```

use armature_scenegraph::Scene;

use crate::{Joint, JointId, JointKind, KinematicsError, get_joint};

/// Steps across a joint's whole range.
const STEPS_PER_RANGE: f32 = 40.0;

/// One step of a joint without limits (continuous), in radians: 5°.
const UNLIMITED_STEP: f32 = std::f32::consts::PI / 36.0;

/// A key's effect on the selected joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKey {
    /// Select the next joint (Tab).
    Next,
    /// Select the previous joint (Shift-Tab).
    Previous,
    /// Move the selected joint one step up (Up, `+`).
    Increase,
    /// Move the selected joint one step down (Down, `-`).
    Decrease,
}

/// The joints a keyboard can move: every 1-DoF joint (revolute, continuous,
/// prismatic) that mimics none, in depth-first order (a node's
/// [stacked](Joint::stacked) joints after its first), and which one is selected.
#[derive(Clone, Debug)]
pub struct JointControl {
    joints: Vec<JointId>,
    selected: usize,
}

impl JointControl {
    /// The scene's movable leader joints; `None` when it has none (not a robot).
    pub fn new(scene: &Scene) -> Option<Self> {
        let joints: Vec<JointId> = scene
            .iter_pre_order()
            .filter_map(|node| Some((node, scene.get::<Joint>(node).ok()?)))
            .flat_map(|(node, first)| {
                (0..).zip(first.joints()).filter_map(move |(index, j)| {
                    let keyed = j.mimic().is_none()
                        && matches!(
                            j.kind(),
                            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
                        );
                    keyed.then_some(JointId { node, index })
                })
            })
            .collect();
        (!joints.is_empty()).then_some(JointControl {
            joints,
            selected: 0,
        })
    }

    /// The selected joint.
    pub fn selected(&self) -> JointId {
        self.joints[self.selected]
    }

    /// Applies a key: selects another joint, or moves the selected one a step within
    /// its limits (mimic joints follow) and updates the scene's world matrices.
    pub fn press(&mut self, scene: &mut Scene, key: JointKey) -> Result<(), KinematicsError> {
        let n = self.joints.len();
        match key {
            JointKey::Next => self.selected = (self.selected + 1) % n,
            JointKey::Previous => self.selected = (self.selected + n - 1) % n,
            JointKey::Increase => self.step(scene, 1.0)?,
            JointKey::Decrease => self.step(scene, -1.0)?,
        }
        Ok(())
    }

    /// Moves the selected joint one step (`sign` ±1) within its limits.
    fn step(&self, scene: &mut Scene, sign: f32) -> Result<(), KinematicsError> {
        let id = self.selected();
        let Ok(joint) = get_joint(scene, id) else {
            return Ok(());
        };
        let q = joint.value();
        let next = match joint.limits() {
            Some(l) => {
                let step = (l.upper - l.lower) / STEPS_PER_RANGE;
                l.clamp(q + sign * step)
            }
            None => q + sign * UNLIMITED_STEP,
        };
        crate::set_joints(scene, &[(id, &[next])])?;
        scene.update();
        Ok(())
    }

    /// `joint I/N NAME = Q rad [LOWER, UPPER]` (metres for a prismatic joint).
    pub fn readout(&self, scene: &Scene) -> String {
        let Ok(j) = get_joint(scene, self.selected()) else {
            return String::new();
        };
        let unit = if j.kind() == JointKind::Prismatic {
            "m"
        } else {
            "rad"
        };
        let limits = j
            .limits()
            .map(|l| format!(" [{:.3}, {:.3}]", l.lower, l.upper))
            .unwrap_or_default();
        format!(
            "joint {}/{} {} = {:.3} {unit}{limits}",
            self.selected + 1,
            self.joints.len(),
            j.name(),
            j.value()
        )
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::find_joint;
    use armature_scenegraph::Transform;

    /// a -> b (j1: revolute about z, ±1) -> c (j2: prismatic along x, [0, 0.4]) -> d (m:
    /// revolute, mimics j1 × −2).
    fn arm() -> Scene {
        let mut s = Scene::new();
        let a = s.spawn_named("a", None, Transform::IDENTITY).unwrap();
        let b = s.spawn_named("b", Some(a), Transform::IDENTITY).unwrap();
        let c = s.spawn_named("c", Some(b), Transform::IDENTITY).unwrap();
        let d = s.spawn_named("d", Some(c), Transform::IDENTITY).unwrap();
        s.insert(b, Joint::revolute("j1", Vec3::Z, -1.0, 1.0).unwrap())
            .unwrap();
        s.insert(c, Joint::prismatic("j2", Vec3::X, 0.0, 0.4).unwrap())
            .unwrap();
        let m = Joint::revolute("m", Vec3::Z, -3.0, 3.0)
            .unwrap()
            .with_mimic(b, -2.0, 0.0)
            .unwrap();
        s.insert(d, m).unwrap();
        s.update();
        s
    }

    fn value(scene: &Scene, name: &str) -> f32 {
        let id = find_joint(scene, name).unwrap();
        scene.get::<Joint>(id).unwrap().value()
    }

    #[test]
    fn keys_select_move_within_limits_and_mimics_follow() {
        let mut scene = arm();
        let mut c = JointControl::new(&scene).unwrap();
        // The mimic joint is not selectable: two joints.
        assert_eq!(
            c.readout(&scene),
            "joint 1/2 j1 = 0.000 rad [-1.000, 1.000]"
        );
        c.press(&mut scene, JointKey::Increase).unwrap();
        // A step is a 40th of the range: 2 / 40.
        assert!((value(&scene, "j1") - 0.05).abs() < 1e-6);
        assert!((value(&scene, "m") + 0.1).abs() < 1e-6, "the mimic follows");
        for _ in 0..100 {
            c.press(&mut scene, JointKey::Increase).unwrap();
        }
        assert_eq!(value(&scene, "j1"), 1.0, "held at the upper limit");
        c.press(&mut scene, JointKey::Next).unwrap();
        c.press(&mut scene, JointKey::Decrease).unwrap();
        assert_eq!(value(&scene, "j2"), 0.0, "held at the lower limit");
        c.press(&mut scene, JointKey::Increase).unwrap();
        assert_eq!(c.readout(&scene), "joint 2/2 j2 = 0.010 m [0.000, 0.400]");
        // The world matrices follow: c lies 0.01 along b's x axis, turned 1 rad about z.
        let cnode = scene.find_by_name("c").unwrap();
        let t = scene.world(cnode).unwrap().translation;
        let want = glam::Vec3A::new(1f32.cos(), 1f32.sin(), 0.0) * 0.01;
        assert!((t - want).length() < 1e-6, "{t}");
        c.press(&mut scene, JointKey::Next).unwrap();
        assert!(c.readout(&scene).starts_with("joint 1/2 j1"));
        c.press(&mut scene, JointKey::Previous).unwrap();
        assert!(c.readout(&scene).starts_with("joint 2/2 j2"));
    }

    #[test]
    fn stacked_joints_have_keys_of_their_own() {
        let mut s = Scene::new();
        let hip = s.spawn_named("hip", None, Transform::IDENTITY).unwrap();
        let joints = Joint::revolute("hx", Vec3::X, -1.0, 1.0)
            .unwrap()
            .with_stacked(Joint::revolute("hz", Vec3::Z, -2.0, 2.0).unwrap())
            .unwrap();
        s.insert(hip, joints).unwrap();
        s.update();
        let mut c = JointControl::new(&s).unwrap();
        c.press(&mut s, JointKey::Next).unwrap();
        assert_eq!(c.readout(&s), "joint 2/2 hz = 0.000 rad [-2.000, 2.000]");
        assert_eq!(
            c.selected(),
            JointId {
                node: hip,
                index: 1
            }
        );
        c.press(&mut s, JointKey::Increase).unwrap(); // a 40th of 4 rad
        assert_eq!(c.readout(&s), "joint 2/2 hz = 0.100 rad [-2.000, 2.000]");
        // The node turned 0.1 rad about z; hx stayed at 0.
        let x = s.world(hip).unwrap().transform_vector3a(glam::Vec3A::X);
        let want = glam::Vec3A::new(0.1f32.cos(), 0.1f32.sin(), 0.0);
        assert!((x - want).length() < 1e-6, "{x}");
        assert_eq!(value(&s, "hx"), 0.0);
    }

    #[test]
    fn a_scene_without_joints_has_no_control() {
        let scene = Scene::new();
        assert!(JointControl::new(&scene).is_none());
    }
}
