//! `inspect --animation A --time T`: choosing a clip, posing the scene with it, and what
//! is printed about animations, morph weights and skins.
//!
//! The pose is [`Loaded::pose`]'s (see [`armature_loader::pose`]).

use std::fmt::Write as _;

use armature_loader::{Loaded, PoseError, PoseInfo};
use armature_scenegraph::{MeshRef, MorphWeights, NodeId, Scene};
use glam::Mat4;
use serde_json::{Value, json};

use super::CliError;

/// One line for the readable tree about the clip the scene was posed with.
pub fn describe(p: &PoseInfo) -> String {
    format!(
        "posed by animation {} {} at t = {} s (of {} s)",
        p.index,
        p.name
            .as_deref()
            .map_or("(unnamed)".to_owned(), |n| format!("{n:?}")),
        p.time,
        p.duration
    )
}

/// The top-level `"animation"` object of the JSON output.
pub fn pose_json(p: &PoseInfo) -> Value {
    json!({
        "index": p.index,
        "name": p.name,
        "time": p.time,
        "duration": p.duration,
    })
}

/// A [`PoseError`] as the CLI's one line about `--animation` or `--time`.
pub fn flag_error(e: PoseError) -> CliError {
    match e {
        PoseError::NoAnimations => "--animation: the file has no animations".into(),
        PoseError::NonFiniteTime(_) => format!("--time: {e}").into(),
        PoseError::NoSuchIndex { .. } | PoseError::NoSuchName { .. } => format!("--{e}").into(),
        e => e.to_string().into(),
    }
}

/// Finds the clip `selector` names (an index, else the first clip of that name).
pub fn choose(loaded: &Loaded, selector: &str) -> Result<usize, CliError> {
    loaded.find_animation(selector).map_err(flag_error)
}

/// Parses `--time` (default 0): a finite number of seconds (finite as an `f32` too).
pub fn parse_time(time: Option<&str>) -> Result<f64, CliError> {
    let Some(text) = time else { return Ok(0.0) };
    match text.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && (t as f32).is_finite() => Ok(t),
        _ => Err(format!("--time {text:?}: expected a finite number of seconds").into()),
    }
}

/// Poses `loaded` with the clip `selector` names at `time` ([`Loaded::pose`]).
///
/// # Errors
/// No animations, an unknown or out-of-range selector, a time that is not a finite
/// number, or a clip the player refuses; the message is one line.
pub fn apply(
    loaded: &mut Loaded,
    selector: &str,
    time: Option<&str>,
) -> Result<PoseInfo, CliError> {
    let index = choose(loaded, selector)?;
    let t = parse_time(time)?;
    loaded.pose(index, t).map_err(flag_error)
}

/// The morph weights a node draws with: its [`MorphWeights`], else its mesh's default
/// weights, else zeros (one per target of the mesh's first primitive with targets);
/// `None` when it has no mesh with morph targets.
pub fn node_weights(scene: &Scene, id: NodeId) -> Option<Vec<f32>> {
    let MeshRef(mesh_id) = scene.get::<MeshRef>(id).ok()?;
    let mesh = scene.assets.meshes.get(*mesh_id)?;
    let targets = mesh
        .primitives
        .iter()
        .map(|p| p.morph_targets.len())
        .find(|&n| n > 0)?;
    if let Ok(MorphWeights(w)) = scene.get::<MorphWeights>(id) {
        return Some(w.clone());
    }
    Some(if mesh.weights.is_empty() {
        vec![0.0; targets]
    } else {
        mesh.weights.clone()
    })
}

/// The top-level `"skins"` array: every skin in file order with its joint matrices in
/// the pose shown (a joint outside the scene posed by [`apply`] through its own parent
/// chain, see [`Loaded::pose_unloaded_joints`]).
pub fn skins_json(loaded: &Loaded) -> Value {
    let skins: Vec<Value> = loaded
        .skins
        .iter()
        .enumerate()
        .map(|(index, skin)| {
            // The scene is propagated, so joint nodes have world matrices; a failure would
            // be a stale id, reported as identity rather than aborting the output.
            let matrices: Vec<[f32; 16]> = skin
                .joint_matrices(&loaded.scene)
                .unwrap_or_else(|_| vec![Mat4::IDENTITY; skin.joints.len()])
                .iter()
                .map(Mat4::to_cols_array)
                .collect();
            json!({
                "index": index,
                "name": skin.name,
                "joints": skin.joints,
                "joint_matrices": matrices,
            })
        })
        .collect();
    Value::Array(skins)
}

/// The top-level `"animations"` array: every clip in file order with its name (`null`
/// when unnamed), duration in seconds, channel count and channels (the target node's file
/// index, `null` when it is not loaded, and the animated property: `"translation"`,
/// `"rotation"`, `"scale"`, `"weights"` or `"joint position"`).
pub fn animations_json(loaded: &Loaded) -> Value {
    let clips: Vec<Value> = loaded
        .animations
        .iter()
        .enumerate()
        .map(|(index, c)| {
            let channels: Vec<Value> = c
                .channels()
                .iter()
                .map(|ch| {
                    json!({
                        "node": loaded.nodes.index_of(ch.target()),
                        "path": ch.property().name(),
                    })
                })
                .collect();
            json!({
                "index": index,
                "name": (!c.name().is_empty()).then(|| c.name()),
                "duration": c.duration(),
                "channel_count": channels.len(),
                "channels": channels,
            })
        })
        .collect();
    Value::Array(clips)
}

/// The readable tree's lists of clips (name, duration, channel count, then the first
/// channels' targets on a line of their own) and skins; nothing
/// for a file without either.
pub fn list_clips_and_skins(s: &mut String, loaded: &Loaded) {
    if !loaded.animations.is_empty() {
        let _ = writeln!(s, "animations:");
        for (i, c) in loaded.animations.iter().enumerate() {
            let name = match c.name() {
                "" => "(unnamed)".to_owned(),
                n => format!("{n:?}"),
            };
            // The channel targets, the first few: `node 2 rotation, node 3 weights, …`.
            const SHOWN: usize = 6;
            let mut targets: Vec<String> = c
                .channels()
                .iter()
                .take(SHOWN)
                .map(|ch| match loaded.nodes.index_of(ch.target()) {
                    Some(n) => format!("node {n} {}", ch.property().name()),
                    None => format!("(unloaded node) {}", ch.property().name()),
                })
                .collect();
            if c.channels().len() > SHOWN {
                targets.push("…".to_owned());
            }
            let _ = writeln!(
                s,
                "  [{i}] {name}  {} s, {} channel{}",
                c.duration(),
                c.channels().len(),
                if c.channels().len() == 1 { "" } else { "s" },
            );
            if !targets.is_empty() {
                let _ = writeln!(s, "      targets: {}", targets.join(", "));
            }
        }
    }
    if !loaded.skins.is_empty() {
        let _ = writeln!(s, "skins:");
        for (i, skin) in loaded.skins.iter().enumerate() {
            let name = skin
                .name
                .as_deref()
                .map_or("(unnamed)".to_owned(), |n| format!("{n:?}"));
            let _ = writeln!(s, "  [{i}] {name}  joints {:?}", skin.joints);
        }
    }
}
