//! Joints whose zero position lies outside their limits (Panda's joint 4 has
//! `[−3.0718, −0.0698]`): the zero configuration a file describes is then impossible.
//!
//! The URDF importer keeps every joint at zero (link poses stay exactly the file's, as
//! inspect and convert need) and adds one warning per such joint ([`warning`]).
//! [`start_mid_range`] moves them where ROS's `joint_state_publisher` starts them, the
//! middle of their range, and takes those warnings back: what `render` and `view` do
//! before drawing (their summary says which joints it moved).
//!
//! ```
//! use armature_loader::joint_range::{start_mid_range, zero_outside_limits};
//! let urdf = r#"<robot name="r"><link name="a"/><link name="b"/>
//!   <joint name="j4" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
//!   <limit lower="-3" upper="-1" effort="1" velocity="1"/></joint></robot>"#;
//! let mut loaded = armature_loader::urdf::from_str(urdf, None, &Default::default())?.into_loaded();
//! assert_eq!(zero_outside_limits(&loaded.scene)[0].name, "j4");
//! assert_eq!(loaded.warnings.len(), 1);
//! let moved = start_mid_range(&mut loaded)?;
//! assert_eq!(moved, ["j4 = -2"]);
//! assert!(loaded.warnings.is_empty());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use armature_kinematics::{Joint, KinematicsError, set_joint_positions};
use armature_scenegraph::{NodeId, Scene};

use crate::Loaded;

/// A joint at zero whose limits exclude zero.
#[derive(Clone, Debug, PartialEq)]
pub struct OutsideZero {
    /// The joint's node.
    pub node: NodeId,
    /// The joint's name.
    pub name: String,
    /// Its lower limit.
    pub lower: f32,
    /// Its upper limit.
    pub upper: f32,
}

impl OutsideZero {
    /// The middle of the range, where `joint_state_publisher` starts the joint.
    pub fn middle(&self) -> f32 {
        0.5 * (self.lower + self.upper)
    }
}

/// Every settable 1-value joint (revolute, prismatic: not a mimic joint, which follows
/// its leader) standing at 0 with limits that exclude 0, in scene order.
pub fn zero_outside_limits(scene: &Scene) -> Vec<OutsideZero> {
    scene
        .iter::<Joint>()
        .filter(|(_, j)| j.kind().position_len() == 1 && j.mimic().is_none() && j.value() == 0.0)
        .filter_map(|(node, j)| {
            let l = j.limits()?;
            (l.lower > 0.0 || l.upper < 0.0).then(|| OutsideZero {
                node,
                name: j.name().to_owned(),
                lower: l.lower,
                upper: l.upper,
            })
        })
        .collect()
}

/// The warning the importer gives for such a joint (the one [`start_mid_range`] takes
/// back).
pub fn warning(j: &OutsideZero) -> String {
    format!(
        "joint {:?}: its zero lies outside its limits [{}, {}]; it is kept at 0 (render and view start it at the middle of its range, {}, as joint_state_publisher does)",
        j.name,
        j.lower,
        j.upper,
        j.middle()
    )
}

/// The warning a reader gives for a joint whose stated position (a RON `position`,
/// written from an MJCF qpos outside a joint's range, which MuJoCo allows) lies outside
/// its limits: the position is kept as written, as the URDF importer keeps a zero
/// outside the limits. Limits bound what is set (`set_joints`, the viewer's keys), not
/// what a file states.
pub fn position_warning(joint: &str, value: f32, lower: f32, upper: f32) -> String {
    format!(
        "joint {joint:?}: its position {value} lies outside its limits [{lower}, {upper}]; it is kept as written"
    )
}

/// Moves every joint of [`zero_outside_limits`] to the middle of its range (mimic joints
/// follow), updates the world matrices, and removes those joints' [`warning`]s from
/// `loaded.warnings`. Returns `name = middle` for each joint moved, in scene order.
///
/// # Errors
/// The joint setter's (a world matrix that would overflow); nothing is changed then.
pub fn start_mid_range(loaded: &mut Loaded) -> Result<Vec<String>, KinematicsError> {
    let outside = zero_outside_limits(&loaded.scene);
    if outside.is_empty() {
        return Ok(Vec::new());
    }
    let middles: Vec<[f32; 1]> = outside.iter().map(|j| [j.middle()]).collect();
    let values: Vec<(NodeId, &[f32])> = outside
        .iter()
        .zip(&middles)
        .map(|(j, m)| (j.node, &m[..]))
        .collect();
    set_joint_positions(&mut loaded.scene, &values)?;
    loaded.scene.update();
    let told: Vec<String> = outside.iter().map(warning).collect();
    loaded.warnings.retain(|w| !told.contains(w));
    Ok(outside
        .iter()
        .map(|j| format!("{} = {}", j.name, j.middle()))
        .collect())
}

/// What a summary line adds for the joints [`start_mid_range`] moved (its return value):
/// nothing when none, else `; its limits exclude 0, so it starts mid-range: j4 = -1.5`.
pub fn summary_note(moved: &[String]) -> String {
    match moved.len() {
        0 => String::new(),
        1 => format!(
            "; its limits exclude 0, so it starts mid-range: {}",
            moved[0]
        ),
        _ => format!(
            "; their limits exclude 0, so they start mid-range: {}",
            moved.join(", ")
        ),
    }
}
