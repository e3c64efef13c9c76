//! What an [`Inspection`](super::Inspection) says about animations, morph weights and
//! skins, and about the clip a scene was posed with ([`Loaded::pose`]).

use std::fmt::Write as _;

use crate::Loaded;
use crate::pose::PoseInfo;
use armature_scenegraph::{MeshRef, MorphWeights, NodeId, Scene};
use glam::Mat4;
use serde_json::{Value, json};

/// One line for the readable tree about the clip the scene was posed with.
pub fn describe(p: &PoseInfo) -> String {
    format!(
        "posed by animation {} {} at t = {} s (of {} s)",
        p.index,
        p.name
            .as_deref()
            .map_or("(unnamed)".to_owned(), |n| format!("{n:?}")),
        p.time,
        super::fmt_x(p.duration)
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

/// One skin's object of the top-level `"skins"` array, without its joint matrices
/// (`"joint_matrices": null`, filled by the caller).
fn skin_head(index: usize, skin: &crate::Skin) -> Value {
    json!({
        "index": index,
        "name": skin.name,
        "joints": skin.joints,
        "joint_matrices": null,
    })
}

/// A skin's joint matrices in the pose shown; the scene is propagated, so a failure
/// would be a stale id, reported as identity rather than aborting the output.
fn joint_matrices(loaded: &Loaded, skin: &crate::Skin) -> Vec<Mat4> {
    skin.joint_matrices(&loaded.scene)
        .unwrap_or_else(|_| vec![Mat4::IDENTITY; skin.joints.len()])
}

/// The top-level `"skins"` array: every skin in file order with its joint matrices in
/// the pose shown (a joint outside the scene posed through its own parent chain, see
/// [`Loaded::pose_unloaded_joints`]).
pub fn skins_json(loaded: &Loaded) -> Value {
    let skins: Vec<Value> = loaded
        .skins
        .iter()
        .enumerate()
        .map(|(index, skin)| {
            let mut v = skin_head(index, skin);
            v["joint_matrices"] = joint_matrices(loaded, skin)
                .iter()
                .map(Mat4::to_cols_array)
                .collect::<Vec<_>>()
                .into();
            v
        })
        .collect();
    Value::Array(skins)
}

/// Writes [`skins_json`]'s text, one joint matrix at a time (a skin of a million joints
/// holds its matrices, 64 bytes each, not a JSON value per number).
pub(crate) fn write_skins(out: &mut impl std::io::Write, loaded: &Loaded) -> std::io::Result<()> {
    out.write_all(b"[")?;
    for (index, skin) in loaded.skins.iter().enumerate() {
        if index > 0 {
            out.write_all(b",")?;
        }
        let Value::Object(head) = skin_head(index, skin) else {
            continue;
        };
        out.write_all(b"{")?;
        for (i, (key, value)) in head.iter().enumerate() {
            if i > 0 {
                out.write_all(b",")?;
            }
            serde_json::to_writer(&mut *out, key)?;
            out.write_all(b":")?;
            if key != "joint_matrices" {
                crate::json::write(&mut *out, value)?;
                continue;
            }
            out.write_all(b"[")?;
            for (j, m) in joint_matrices(loaded, skin).iter().enumerate() {
                if j > 0 {
                    out.write_all(b",")?;
                }
                // As `to_json` writes an f32: its shortest form (`crate::json`).
                let shortest = m
                    .to_cols_array()
                    .map(|x| crate::json::shortest_f32(x.into()));
                serde_json::to_writer(&mut *out, &shortest)?;
            }
            out.write_all(b"]")?;
        }
        out.write_all(b"}")?;
    }
    out.write_all(b"]")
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
            // gltf-transform's counts are the file's (the loaded clip may have fewer
            // channels: those of nodes outside the scene); other formats: the clip's.
            let file = loaded
                .gltf
                .as_ref()
                .and_then(|g| g.stats.animations.get(index));
            json!({
                "index": index,
                "name": (!c.name().is_empty()).then(|| c.name()),
                "duration": c.duration(),
                "channel_count": file.map_or(channels.len(), |f| f.channels),
                "sampler_count": file.map_or(channels.len(), |f| f.samplers),
                "keyframe_count": file.map_or_else(
                    || c.channels().iter().map(|ch| ch.sampler().times().len() as u64).sum(),
                    |f| f.keyframes,
                ),
                "size_bytes": file.map(|f| f.bytes),
                "loaded_channel_count": channels.len(),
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
                super::fmt_x(c.duration()),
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
