//! The joints of `inspect`: a note on each joint's node in the tree, and the top-level
//! `"joints"` list of `--json` (name, type, axis, limits, position, mimic, and the
//! parent and child node indices).

use armature_kinematics::{Joint, JointKind};
use armature_scenegraph::{NodeId, Scene};
use serde_json::{Value, json};

use super::NodeRow;

/// The JSON name of a joint type (URDF's words).
pub fn kind_name(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Fixed => "fixed",
        JointKind::Revolute => "revolute",
        JointKind::Continuous => "continuous",
        JointKind::Prismatic => "prismatic",
        JointKind::Floating => "floating",
        JointKind::Planar => "planar",
        JointKind::Ball => "ball",
    }
}

fn leader_name(scene: &Scene, leader: NodeId) -> Option<String> {
    scene.get::<Joint>(leader).ok().map(|j| j.name().to_owned())
}

/// Every joint, in the rows' (depth-first) order, a node's stacked joints (MJCF bodies
/// with several joints) after its first, each with the same parent and child: the
/// `"joints"` list of `--json`.
pub fn to_json(scene: &Scene, rows: &[NodeRow]) -> Value {
    let joints: Vec<Value> = rows
        .iter()
        .filter_map(|r| Some((r, scene.get::<Joint>(r.id).ok()?)))
        .flat_map(|(r, first)| first.joints().map(move |j| (r, j)))
        .map(|(r, j)| {
            let limits = j.limits();
            json!({
                "name": j.name(),
                "type": kind_name(j.kind()),
                "axis": j.axis().to_array(),
                "lower": limits.map(|l| l.lower),
                "upper": limits.map(|l| l.upper),
                "position": j.position(),
                "mimic": j.mimic().map(|m| json!({
                    "joint": leader_name(scene, m.leader),
                    "multiplier": m.multiplier,
                    "offset": m.offset,
                })),
                "parent": r.parent,
                "child": r.index,
            })
        })
        .collect();
    Value::Array(joints)
}

fn num(x: f32) -> String {
    format!("{}", (x * 1e5).round() / 1e5 + 0.0)
}

/// The tree's note on a node carrying a joint: `joint NAME (TYPE, axis (x, y, z),
/// [lower, upper], q …, mimics LEADER ×m +o)`, one such note per joint for a node with
/// stacked joints; `None` for a node without a joint.
pub fn describe(scene: &Scene, id: NodeId) -> Option<String> {
    let first = scene.get::<Joint>(id).ok()?;
    Some(first.joints().map(|j| describe_one(scene, j)).collect())
}

fn describe_one(scene: &Scene, j: &Joint) -> String {
    let mut parts = vec![kind_name(j.kind()).to_owned()];
    if j.kind().uses_axis() {
        let a = j.axis();
        parts.push(format!("axis ({}, {}, {})", num(a.x), num(a.y), num(a.z)));
    }
    if let Some(l) = j.limits() {
        parts.push(format!("[{}, {}]", num(l.lower), num(l.upper)));
    }
    if j.kind().is_movable() {
        let q: Vec<String> = j.position().iter().map(|&v| num(v)).collect();
        parts.push(format!("q {}", q.join(" ")));
    }
    if let Some(m) = j.mimic() {
        let leader = leader_name(scene, m.leader).unwrap_or_else(|| "?".into());
        parts.push(format!(
            "mimics {leader} ×{} {:+}",
            num(m.multiplier),
            (m.offset * 1e5).round() / 1e5 + 0.0
        ));
    }
    format!("  joint {:?} ({})", j.name(), parts.join(", "))
}
