//! `armature inspect FILE [--scene N] [--json] [--allow-outside-root] [--joints JSON]
//! [--animation A [--time T]]`.
//!
//! Loads a scene file and prints its hierarchy: a readable tree, or with `--json` one
//! JSON object on stdout (the machine interface documented in README.md, section
//! "armature inspect --json"). Warnings go to stderr as `warning: …` lines and into the
//! JSON's `warnings` array. With `--animation`, the pose is that of the animation at
//! `--time` (see [`pose`]); node morph weights and skin joint matrices are printed for the
//! pose shown, the rest pose without `--animation`.
//!
//! The output is built from [`NodeRow`]s, one per scene node in depth-first pre-order,
//! each carrying the node's source index from the loader's [`SourceMap`]; any format the
//! loader reads prints the same way. After the nodes come the file's meshes, materials and
//! textures ([`assets`]), animations and skins ([`pose`]), joints ([`joint_list`]) and
//! glTF extensions ([`extensions`]).
//!
//! **Bounds.** Every node that draws geometry has its world-space axis-aligned box
//! (`"bounds": {"min": [x, y, z], "max": [x, y, z]}` in `--json`, `bounds (…)…(…)` in the
//! tree), from [`node_world_bounds`], the function the renderer frames with: the mesh's
//! box transformed by the node's world matrix, or for a skinned or morphed mesh the box
//! of its deformed vertices. A node without a mesh (or whose mesh has no vertices) has
//! `"bounds": null`. The top-level `"bounds"` is the union of the nodes' boxes (`null`
//! when nothing is drawn). With `--animation`, all of these are those of the posed scene.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use armature_loader::{LoadOptions, Loaded, SceneSelection, SourceMap};
use armature_math::normal_matrix;
use armature_scenegraph::deform::node_world_bounds;
use armature_scenegraph::{Aabb, Camera, Light, LightKind, NodeId, Projection, Scene, Transform};
use glam::{Affine3A, Mat3A, Mat4};
use serde_json::{Value, json};

use super::CliError;

pub mod assets;
pub mod extensions;
pub mod joint_list;
pub mod pose;

/// Arguments of `armature inspect`.
#[derive(clap::Args)]
pub struct Args {
    /// The scene file (.gltf, .glb, .ron, .urdf, or a mesh file: .stl, .obj, .dae).
    pub file: PathBuf,
    /// Which scene of a glTF file (index or name); default: the file's default scene.
    #[arg(long)]
    pub scene: Option<String>,
    /// Print one JSON object instead of a tree.
    #[arg(long)]
    pub json: bool,
    /// Let the file name buffers and images outside its own folder (absolute paths,
    /// `file:` URIs, `..`). Off by default: files from others cannot read your files.
    #[arg(long)]
    pub allow_outside_root: bool,
    /// Joint positions to set before printing, as a JSON object of joint name →
    /// position: a number (radians or metres), `[x, y, z, qx, qy, qz, qw]` for a
    /// floating joint, `[x, y, θ]` for a planar one. Mimic joints follow their leaders.
    #[arg(long, value_name = "JSON")]
    pub joints: Option<String>,
    /// Show the pose of this animation: a non-negative integer is an animation index,
    /// anything else the name of the first animation so named.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub animation: Option<String>,
    /// Seconds into the animation given by --animation (default 0; may be negative, which
    /// holds the first keys; past the end holds the last).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub time: Option<String>,
    /// `--package NAME=DIR`, `--quiet`.
    #[command(flatten)]
    pub load: super::load_args::LoadArgs,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), CliError> {
    let opts = args.load.apply(LoadOptions {
        scene: args
            .scene
            .as_deref()
            .map(SceneSelection::parse)
            .unwrap_or_default(),
        allow_outside_root: args.allow_outside_root,
        ..Default::default()
    });
    let mut loaded = armature_loader::load(&args.file, &opts)?;
    if args.scene.is_some()
        && matches!(
            loaded.format,
            armature_loader::Format::Ron | armature_loader::Format::Urdf
        )
    {
        return Err(format!(
            "--scene applies to glTF files; {} is a {} file, which has no scenes",
            args.file.display(),
            loaded.format
        )
        .into());
    }
    // As for render and convert: with --json the warnings are the object's `warnings`
    // list and nothing goes to stderr.
    if !args.json {
        args.load.warn(&loaded.warnings);
    }
    if let Some(joints) = &args.joints {
        super::joints::apply_json(&mut loaded.scene, joints)?;
    }
    let posed = match (&args.animation, &args.time) {
        (Some(a), t) => Some(pose::apply(&mut loaded, a, t.as_deref())?),
        (None, Some(_)) => return Err("--time needs --animation (which animation to pose)".into()),
        (None, None) => None,
    };
    let rows = rows(&loaded.scene, &loaded.nodes, &loaded.meshes);
    if args.json {
        let mut v = to_json_without_nodes(&args.file, &loaded, &rows);
        if let Some(p) = &posed {
            v["animation"] = pose::pose_json(p);
        }
        return write_json_stdout(&v, &rows);
    }
    let text = {
        let mut t = to_tree(&args.file, &loaded, &rows);
        if let Some(p) = &posed {
            let _ = writeln!(t, "{}", pose::describe(p));
        }
        t
    };
    write_stdout(&text)
}

/// Writes to stdout; a closed pipe (`armature inspect … | head`) is not an error.
fn write_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(format!("cannot write to stdout: {e}").into())
        }
        _ => Ok(()),
    }
}

/// One node of the output.
#[derive(Clone, Debug)]
pub struct NodeRow {
    /// The scene node.
    pub id: NodeId,
    /// Its index in the file.
    pub index: usize,
    /// Its name.
    pub name: Option<String>,
    /// The parent's index in the file.
    pub parent: Option<usize>,
    /// Depth below its root (0 for roots).
    pub depth: usize,
    /// The local transform.
    pub local: Transform,
    /// The world matrix.
    pub world: Affine3A,
    /// `(world⁻¹)ᵀ` of the 3×3 part, `None` if singular.
    pub normal: Option<Mat3A>,
    /// Determinant of the world 3×3 (negative: mirrored).
    pub det: f32,
    /// The file's mesh index.
    pub mesh: Option<usize>,
    /// The file's skin index.
    pub skin: Option<usize>,
    /// The file's camera index.
    pub camera: Option<usize>,
    /// The file's light index.
    pub light: Option<usize>,
    /// The morph weights the node draws its mesh with; `None` without morph targets.
    pub weights: Option<Vec<f32>>,
    /// The world-space box of what the node draws ([`node_world_bounds`]); `None`
    /// without geometry.
    pub bounds: Option<Aabb>,
}

/// The scene's nodes in depth-first pre-order (roots in order, children in order),
/// with their source indices from `map`. Nodes `map` does not know get `usize::MAX`.
/// A node whose source names no mesh index (RON, URDF) but that draws a mesh gets the
/// mesh's position in `meshes` (the loader's mesh list).
pub fn rows(
    scene: &Scene,
    map: &SourceMap,
    meshes: &[armature::scenegraph::MeshId],
) -> Vec<NodeRow> {
    let mut out = Vec::with_capacity(scene.node_count());
    scene.traverse(|id, world, depth| {
        let src = map.source(id);
        let nm = normal_matrix(world.matrix3);
        out.push(NodeRow {
            id,
            index: src.map_or(usize::MAX, |s| s.index),
            name: scene.name(id).ok().flatten().map(str::to_owned),
            parent: scene
                .parent(id)
                .ok()
                .flatten()
                .and_then(|p| map.index_of(p)),
            depth,
            local: scene.local(id).unwrap_or_default(),
            world: *world,
            normal: (!nm.singular).then_some(nm.matrix),
            det: nm.determinant,
            mesh: src.and_then(|s| s.mesh).or_else(|| {
                let armature::scenegraph::MeshRef(m) = scene.get(id).ok()?;
                meshes.iter().position(|x| x == m)
            }),
            skin: src.and_then(|s| s.skin),
            camera: src.and_then(|s| s.camera),
            light: src.and_then(|s| s.light),
            weights: pose::node_weights(scene, id),
            bounds: node_world_bounds(scene, id),
        });
    });
    out
}

/// The JSON object of one node in `inspect --json`'s `"nodes"`.
fn node_json(r: &NodeRow) -> Value {
    json!({
        "index": r.index,
        "name": r.name,
        "parent": r.parent,
        "depth": r.depth,
        "local": r.local.to_mat4().to_cols_array(),
        "world": Mat4::from(r.world).to_cols_array(),
        "normal": r.normal.map(|n| n.to_cols_array()),
        "world_det": r.det,
        "mesh": r.mesh,
        "skin": r.skin,
        "camera": r.camera,
        "light": r.light,
        "weights": r.weights,
        "bounds": bounds_json(r.bounds),
    })
}

/// `{"min": [x, y, z], "max": [x, y, z]}`, or `null`.
fn bounds_json(b: Option<Aabb>) -> Value {
    b.map_or(
        Value::Null,
        |b| json!({"min": b.min.to_array(), "max": b.max.to_array()}),
    )
}

/// The scene's world-space box: the union of the nodes' boxes.
pub fn scene_bounds(rows: &[NodeRow]) -> Option<Aabb> {
    rows.iter().filter_map(|r| r.bounds).reduce(Aabb::union)
}

/// The JSON object of `inspect --json`, whole (what [`write_json`] writes, as one value).
#[cfg(test)]
pub fn to_json(file: &Path, loaded: &Loaded, rows: &[NodeRow]) -> Value {
    let mut v = to_json_without_nodes(file, loaded, rows);
    v["nodes"] = Value::Array(rows.iter().map(node_json).collect());
    v
}

/// [`to_json`] with `"nodes": null` in its place, for [`write_json`] to stream.
fn to_json_without_nodes(file: &Path, loaded: &Loaded, rows: &[NodeRow]) -> Value {
    let (extensions_used, extensions_required) = extensions::json_pair(loaded);
    json!({
        "file": file.display().to_string(),
        "format": format!("{:?}", loaded.format).to_lowercase(),
        "node_count": loaded.nodes.source_len(),
        "scene_count": loaded.scenes.len(),
        "scene": loaded.scene_index,
        "nodes": null,
        "unreachable": loaded.unreachable,
        "warnings": loaded.warnings,
        "skins": pose::skins_json(loaded),
        "joints": joint_list::to_json(&loaded.scene, rows),
        "bounds": bounds_json(scene_bounds(rows)),
        "meshes": assets::meshes_json(&assets::meshes(loaded)),
        "materials": assets::materials_json(loaded),
        "textures": assets::textures_json(&assets::textures(loaded)),
        "animations": pose::animations_json(loaded),
        "extensions_used": extensions_used,
        "extensions_required": extensions_required,
    })
}

/// Writes `v` (from [`to_json_without_nodes`]) with the rows' node objects in place of
/// its `"nodes"`, made and written one at a time: memory stays that of one node's
/// object, not of the whole output (which is about 1 KB per node). The text is the
/// same as `format!("{}\n", to_json(…))`.
fn write_json(out: &mut impl std::io::Write, v: &Value, rows: &[NodeRow]) -> std::io::Result<()> {
    let Value::Object(map) = v else {
        return serde_json::to_writer(&mut *out, v).map_err(std::io::Error::other);
    };
    out.write_all(b"{")?;
    for (i, (key, value)) in map.iter().enumerate() {
        if i > 0 {
            out.write_all(b",")?;
        }
        serde_json::to_writer(&mut *out, key)?;
        out.write_all(b":")?;
        if key == "nodes" {
            out.write_all(b"[")?;
            for (n, r) in rows.iter().enumerate() {
                if n > 0 {
                    out.write_all(b",")?;
                }
                serde_json::to_writer(&mut *out, &node_json(r))?;
            }
            out.write_all(b"]")?;
        } else {
            serde_json::to_writer(&mut *out, value)?;
        }
    }
    out.write_all(b"}\n")
}

/// [`write_json`] to stdout (buffered); a closed pipe is not an error.
fn write_json_stdout(v: &Value, rows: &[NodeRow]) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    match write_json(&mut out, v, rows).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(format!("cannot write to stdout: {e}").into())
        }
        _ => Ok(()),
    }
}

fn fmt_v(v: &[f32]) -> String {
    let parts: Vec<String> = v
        .iter()
        .map(|x| format!("{}", (x * 1e5).round() / 1e5 + 0.0))
        .collect();
    format!("({})", parts.join(", "))
}

fn transform_text(t: &Transform) -> String {
    match *t {
        Transform::Trs {
            translation,
            rotation,
            scale,
        } => format!(
            "T{} R{} S{}",
            fmt_v(&translation.to_array()),
            fmt_v(&rotation.to_array()),
            fmt_v(&scale.to_array())
        ),
        Transform::Matrix(m) => {
            let (t, r, s) = t.to_trs();
            let exact = !Transform::fit(m, 1e-5).is_matrix();
            format!(
                "matrix{} T{} R{} S{}",
                if exact { " =" } else { " (has shear) ≈" },
                fmt_v(&t.to_array()),
                fmt_v(&r.to_array()),
                fmt_v(&s.to_array())
            )
        }
    }
}

/// The readable tree of `inspect` without `--json`.
pub fn to_tree(file: &Path, loaded: &Loaded, rows: &[NodeRow]) -> String {
    let mut s = String::new();
    let scene = match loaded.scene_index {
        Some(i) => {
            let name = loaded.scenes[i]
                .name
                .as_deref()
                .map(|n| format!(" {n:?}"))
                .unwrap_or_default();
            format!("scene {i}{name} of {}", loaded.scenes.len())
        }
        None => "no scenes, all root nodes".to_owned(),
    };
    let _ = writeln!(
        s,
        "{} ({}, {scene}, {} of {} nodes, {} meshes, {} materials)",
        file.display(),
        loaded.format,
        rows.len(),
        loaded.nodes.source_len(),
        loaded.meshes.len(),
        loaded.materials.len()
    );
    // `open[d]`: at depth d a later sibling follows, so draw a vertical bar there.
    let mut open: Vec<bool> = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let last = !rows[i + 1..]
            .iter()
            .take_while(|n| n.depth >= r.depth)
            .any(|n| n.depth == r.depth);
        open.truncate(r.depth);
        let mut line: String = open
            .iter()
            .map(|&o| if o { "│  " } else { "   " })
            .collect();
        line.push_str(if last { "└─ " } else { "├─ " });
        open.push(!last);
        let _ = write!(
            line,
            "[{}] {}",
            r.index,
            r.name.as_deref().unwrap_or("(unnamed)")
        );
        if let Some(m) = r.mesh {
            let _ = write!(line, "  mesh {m}");
        }
        if let Some(k) = r.skin {
            let _ = write!(line, "  skin {k}");
        }
        if let Ok(c) = loaded.scene.get::<Camera>(r.id) {
            let kind = match c.projection {
                Projection::Perspective { .. } => "perspective",
                Projection::Orthographic { .. } => "orthographic",
            };
            let _ = write!(line, "  camera {} ({kind})", r.camera.unwrap_or(0));
        }
        if let Ok(l) = loaded.scene.get::<Light>(r.id) {
            let kind = match l.kind {
                LightKind::Directional => "directional",
                LightKind::Point => "point",
                LightKind::Spot { .. } => "spot",
            };
            let _ = write!(line, "  light {} ({kind})", r.light.unwrap_or(0));
        }
        if r.det < 0.0 {
            line.push_str("  mirrored");
        }
        if let Some(j) = joint_list::describe(&loaded.scene, r.id) {
            line.push_str(&j);
        }
        let _ = write!(line, "  {}", transform_text(&r.local));
        if let Some(b) = r.bounds {
            let _ = write!(line, "  {}", bounds_text(&b));
        }
        let _ = writeln!(s, "{line}");
    }
    if !loaded.unreachable.is_empty() {
        let _ = writeln!(
            s,
            "unreachable nodes (in no scene, not loaded): {:?}",
            loaded.unreachable
        );
    }
    let _ = writeln!(
        s,
        "scene {}",
        scene_bounds(rows).map_or("bounds: nothing is drawn".to_owned(), |b| bounds_text(&b))
    );
    assets::describe(
        &mut s,
        loaded,
        &assets::meshes(loaded),
        &assets::textures(loaded),
    );
    pose::list_clips_and_skins(&mut s, loaded);
    extensions::describe(&mut s, loaded);
    s
}

/// `bounds (min x, y, z)…(max x, y, z)`.
fn bounds_text(b: &Aabb) -> String {
    format!(
        "bounds {}…{}",
        fmt_v(&b.min.to_array()),
        fmt_v(&b.max.to_array())
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streamed_json_is_the_same_text_as_the_whole_value() {
        let gltf = br#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],
            "nodes":[{"name":"a","children":[1],"scale":[1e30,1e30,1e30]},
                     {"name":"b","scale":[1e30,1e30,1e30],"children":[2]},{"translation":[0.1,2,3]}]}"#;
        let loaded = armature_loader::load_bytes(gltf, &LoadOptions::default()).unwrap();
        let rows = rows(&loaded.scene, &loaded.nodes, &loaded.meshes);
        let file = Path::new("x.gltf");
        let whole = format!("{}\n", to_json(file, &loaded, &rows));
        let mut streamed = Vec::new();
        let v = to_json_without_nodes(file, &loaded, &rows);
        write_json(&mut streamed, &v, &rows).unwrap();
        assert_eq!(String::from_utf8(streamed).unwrap(), whole);
        assert!(whole.contains("\"name\":\"b\""), "{whole}");
    }
}
