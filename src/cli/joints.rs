//! `--joints JSON`: setting joint positions by name from the command line.

use armature_kinematics as kinematics;
use armature_scenegraph::Scene;
use serde_json::Value;

use super::CliError;

/// Sets joint positions from a JSON object of joint name → position (a number, or an
/// array for floating and planar joints), checked against the limits; mimic joints
/// follow. Updates the scene's world matrices. The scene is unchanged on error.
pub fn apply_json(scene: &mut Scene, json: &str) -> Result<(), CliError> {
    let value: Value =
        serde_json::from_str(json).map_err(|e| format!("--joints is not valid JSON: {e}"))?;
    let Value::Object(map) = value else {
        return Err(
            "--joints must be a JSON object of joint name → position, e.g. '{\"elbow\": 0.5}'"
                .into(),
        );
    };
    // Resolve the names here; the values are checked by the bulk setter.
    let mut writes = Vec::with_capacity(map.len());
    for (name, v) in &map {
        // Any joint by name, a node's stacked joints (MJCF) included.
        let node = kinematics::find_joint_id(scene, name)
            .filter(|&id| kinematics::get_joint(scene, id).is_ok_and(|j| j.kind().is_movable()))
            .filter(|&id| kinematics::get_joint(scene, id).is_ok_and(|j| j.mimic().is_none()))
            .ok_or_else(|| format!("--joints: {}", kinematics::unsettable_joint(scene, name)))?;
        let values: Vec<f32> = match v {
            Value::Number(n) => vec![n.as_f64().unwrap_or(f64::NAN) as f32],
            Value::Array(a) => a
                .iter()
                .map(|x| x.as_f64().map(|f| f as f32))
                .collect::<Option<_>>()
                .ok_or_else(|| format!("--joints: {name:?}: the array must hold numbers only"))?,
            other => {
                return Err(format!(
                    "--joints: {name:?}: expected a number or an array of numbers, got {other}"
                )
                .into());
            }
        };
        writes.push((node, values));
    }
    let values: Vec<(kinematics::JointId, &[f32])> =
        writes.iter().map(|(n, v)| (*n, v.as_slice())).collect();
    // All or nothing: the library checks every joint and value before it writes.
    kinematics::set_joints(scene, &values).map_err(|e| format!("--joints: {e}"))?;
    scene.update();
    Ok(())
}
