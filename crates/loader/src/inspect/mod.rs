//! A loaded file described for people and tools: what `armature inspect` prints, as a
//! library call ([`Inspection`]): the node hierarchy with transforms, world and normal
//! matrices and bounds, the file's meshes, materials and textures ([`assets`], with
//! `gltf-transform inspect`'s statistics), animations and skins ([`clips`]), joints
//! ([`joints`]) and glTF extensions ([`extensions`]); as one JSON document
//! ([`Inspection::to_json`], streamed by [`Inspection::write_json`]) or a readable tree
//! ([`Inspection::to_tree`]).
//!
//! The output is built from [`NodeRow`]s, one per scene node in depth-first pre-order,
//! each carrying the node's source index from the loader's [`SourceMap`]; any format the
//! loader reads prints the same way. With a pose ([`Loaded::pose`]) the document has an
//! `"animation"` block, and node morph weights, skin joint matrices and bounds are those
//! of the pose.
//!
//! **Bounds.** Every node that draws geometry has its world-space axis-aligned box
//! (`"bounds": {"min": [x, y, z], "max": [x, y, z]}` in JSON, `bounds (…)…(…)` in the
//! tree), from [`node_world_bounds`], the function the renderer frames with. A node
//! without a mesh (or whose mesh has no vertices) has `"bounds": null`. The top-level
//! `"bounds"` is the union of the nodes' boxes (`null` when nothing is drawn).
//!
//! ```
//! use armature_loader::{inspect::Inspection, load_bytes, LoadOptions};
//! let gltf = br#"{"asset": {"version": "2.0", "generator": "hand"},
//!   "scenes": [{"nodes": [0]}], "nodes": [{"name": "root", "translation": [1, 2, 3]}]}"#;
//! let loaded = load_bytes(gltf, &LoadOptions::default())?;
//! let doc = Inspection::new("x.gltf", &loaded).to_json();
//! assert_eq!(doc["nodes"][0]["name"], "root");
//! assert_eq!(doc["generator"], "hand");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt::Write as _;

use armature_math::normal_matrix;
use armature_scenegraph::deform::node_world_bounds;
use armature_scenegraph::{Aabb, Camera, Light, LightKind, NodeId, Projection, Scene, Transform};
use glam::{Affine3A, Mat3A, Mat4};
pub use serde_json::Value;
use serde_json::json;

use crate::pose::PoseInfo;
use crate::{Loaded, SourceMap};

pub mod assets;
pub mod clips;
pub mod extensions;
pub mod joints;

use assets::{MeshInfo, TextureInfo, UploadBytes};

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
    meshes: &[armature_scenegraph::MeshId],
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
                let armature_scenegraph::MeshRef(m) = scene.get(id).ok()?;
                meshes.iter().position(|x| x == m)
            }),
            skin: src.and_then(|s| s.skin),
            camera: src.and_then(|s| s.camera),
            light: src.and_then(|s| s.light),
            weights: clips::node_weights(scene, id),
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

/// A loaded file described (see the [module docs](self)): made once, printed as JSON or
/// as a tree. The statistics of meshes and textures are computed when it is made.
pub struct Inspection<'a> {
    file: String,
    loaded: &'a Loaded,
    rows: Vec<NodeRow>,
    meshes: Vec<MeshInfo>,
    textures: Vec<TextureInfo>,
    pose: Option<PoseInfo>,
}

impl<'a> Inspection<'a> {
    /// `loaded` as it stands (rest pose, or posed), named `file` in the output, without
    /// GPU sizes (`"gpu_bytes": null`; see [`Inspection::with_upload_bytes`]).
    pub fn new(file: impl Into<String>, loaded: &'a Loaded) -> Self {
        Self::with_upload_bytes(file, loaded, None)
    }

    /// [`Inspection::new`] with the renderer's upload size of each primitive
    /// (`armature_render::gpu_mesh::upload_bytes`; the facade's `armature::inspect`
    /// passes it), or `None` for `"gpu_bytes": null`.
    pub fn with_upload_bytes(
        file: impl Into<String>,
        loaded: &'a Loaded,
        upload: Option<UploadBytes>,
    ) -> Self {
        Inspection {
            file: file.into(),
            loaded,
            rows: rows(&loaded.scene, &loaded.nodes, &loaded.meshes),
            meshes: assets::meshes(loaded, upload),
            textures: assets::textures(loaded),
            pose: None,
        }
    }

    /// The document says the scene is posed by `pose` (the `"animation"` block; make the
    /// inspection after [`Loaded::pose`]).
    pub fn posed(mut self, pose: Option<PoseInfo>) -> Self {
        self.pose = pose;
        self
    }

    /// The nodes, in depth-first pre-order.
    pub fn rows(&self) -> &[NodeRow] {
        &self.rows
    }

    /// The meshes' statistics.
    pub fn meshes(&self) -> &[MeshInfo] {
        &self.meshes
    }

    /// The textures' statistics.
    pub fn textures(&self) -> &[TextureInfo] {
        &self.textures
    }

    /// The whole JSON document, as `armature inspect --json` prints it (the README's
    /// section "armature inspect --json" lists the fields).
    pub fn to_json(&self) -> Value {
        let mut v = self.head();
        v["nodes"] = Value::Array(self.rows.iter().map(node_json).collect());
        v["skins"] = clips::skins_json(self.loaded);
        // f32s in their shortest form (0.04, not 0.03999999910593033).
        crate::json::shortened(v)
    }

    /// The document with `"nodes"` and `"skins"` null, for [`Inspection::write_json`]
    /// to stream.
    fn head(&self) -> Value {
        let loaded = self.loaded;
        let rows = &self.rows;
        let (extensions_used, extensions_required) = extensions::json_pair(loaded);
        let mesh_rows: Vec<usize> = rows.iter().filter_map(|r| r.mesh).collect();
        let (render, upload, naive) = assets::scene_vertex_counts(loaded, &self.meshes, &mesh_rows);
        let stats = loaded.gltf.as_ref().map(|g| &g.stats);
        let mut v = json!({
            "file": self.file,
            "format": format!("{:?}", loaded.format).to_lowercase(),
            "node_count": loaded.nodes.source_len(),
            "scene_count": loaded.scenes.len(),
            "scene": loaded.scene_index,
            "nodes": null,
            "unreachable": loaded.unreachable,
            "warnings": loaded.warnings,
            "skins": null,
            "joints": joints::to_json(&loaded.scene, rows),
            "bounds": bounds_json(scene_bounds(rows)),
            "render_vertex_count": render,
            "upload_vertex_count": upload,
            "upload_naive_vertex_count": naive,
            "generator": stats.and_then(|s| s.generator.clone()),
            "copyright": stats.and_then(|s| s.copyright.clone()),
            "meshes": assets::meshes_json(&self.meshes),
            "materials": assets::materials_json(loaded),
            "textures": assets::textures_json(&self.textures),
            "animations": clips::animations_json(loaded),
            "extensions_used": extensions_used,
            "extensions_required": extensions_required,
            "variants": extensions::variants_json(loaded),
        });
        if let Some(p) = &self.pose {
            v["animation"] = clips::pose_json(p);
        }
        v
    }

    /// Writes [`Inspection::to_json`]'s text and a newline, the nodes and the skins' joint
    /// matrices made and written one at a time: memory stays that of one node's object
    /// and one skin's matrices, not of the whole output (about 1 KB per node).
    ///
    /// # Errors
    /// Writing to `out` failed.
    pub fn write_json(&self, out: &mut impl std::io::Write) -> std::io::Result<()> {
        let map = match self.head() {
            Value::Object(map) => map,
            other => return crate::json::write(&mut *out, &other),
        };
        out.write_all(b"{")?;
        for (i, (key, value)) in map.iter().enumerate() {
            if i > 0 {
                out.write_all(b",")?;
            }
            serde_json::to_writer(&mut *out, key)?;
            out.write_all(b":")?;
            match key.as_str() {
                "nodes" => {
                    out.write_all(b"[")?;
                    for (n, r) in self.rows.iter().enumerate() {
                        if n > 0 {
                            out.write_all(b",")?;
                        }
                        crate::json::write(&mut *out, &node_json(r))?;
                    }
                    out.write_all(b"]")?;
                }
                "skins" => clips::write_skins(out, self.loaded)?,
                _ => crate::json::write(&mut *out, value)?,
            }
        }
        out.write_all(b"}\n")
    }
}

/// `1 mesh`, `2 meshes`: a count and its noun, singular for exactly one (for the lines
/// the CLI and the tree print).
///
/// ```
/// use armature_loader::inspect::count;
/// assert_eq!(count(1, "draw call", "draw calls"), "1 draw call");
/// assert_eq!(count(0, "mesh", "meshes"), "0 meshes");
/// ```
pub fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// `(x, y, z)` rounded to 5 decimals (in `f64`: a finite `f32` above ~3.4e33 would
/// overflow to `inf` scaled by 1e5 in `f32`).
fn fmt_v(v: &[f32]) -> String {
    let mut out = String::with_capacity(2 + 12 * v.len());
    out.push('(');
    for (i, &x) in v.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        push_x(&mut out, x);
    }
    out.push(')');
    out
}

/// One number of the tree rounded to 5 decimals (`4.2`, not the `4.1999974` of a clip
/// whose last key is that `f32`), as [`fmt_v`] rounds each coordinate.
pub(crate) fn fmt_x(x: f32) -> String {
    let mut out = String::new();
    push_x(&mut out, x);
    out
}

/// [`fmt_x`] appended to `out`.
fn push_x(out: &mut String, x: f32) {
    let r = ((f64::from(x) * 1e5).round() / 1e5) as f32;
    let _ = write!(out, "{}", if r.is_finite() { r + 0.0 } else { x });
}

/// Deepest level the tree indents (3 characters a level); deeper nodes show their depth
/// as a number instead (`[depth 40]`), so a 30 000-deep file prints lines of bounded width.
pub const MAX_INDENT_DEPTH: usize = 32;

/// For each row, whether no later sibling follows it (one backward pass).
fn last_siblings(rows: &[NodeRow]) -> Vec<bool> {
    // `seen[d]`: a row at depth d follows, with no shallower row in between.
    let mut seen: Vec<bool> = Vec::new();
    let mut last = vec![true; rows.len()];
    for (i, r) in rows.iter().enumerate().rev() {
        seen.truncate(r.depth + 1);
        seen.resize(r.depth + 1, false);
        last[i] = !seen[r.depth];
        seen[r.depth] = true;
    }
    last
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

impl Inspection<'_> {
    /// The readable tree `armature inspect` prints without `--json`.
    pub fn to_tree(&self) -> String {
        let (file, loaded, rows) = (&self.file, self.loaded, &self.rows[..]);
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
            "{} ({}, {scene}, {} of {}, {}, {})",
            file,
            loaded.format,
            rows.len(),
            count(loaded.nodes.source_len(), "node", "nodes"),
            count(loaded.meshes.len(), "mesh", "meshes"),
            count(loaded.materials.len(), "material", "materials")
        );
        // `open[d]`: at depth d a later sibling follows, so draw a vertical bar there.
        let mut open: Vec<bool> = Vec::new();
        let lasts = last_siblings(rows);
        for (r, &last) in rows.iter().zip(&lasts) {
            open.truncate(r.depth);
            // Straight into the text: no line of its own to copy.
            let line = &mut s;
            for &o in open.iter().take(MAX_INDENT_DEPTH) {
                line.push_str(if o { "│  " } else { "   " });
            }
            if r.depth > MAX_INDENT_DEPTH {
                let _ = write!(line, "[depth {}] ", r.depth);
            }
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
            if let Some(j) = joints::describe(&loaded.scene, r.id) {
                line.push_str(&j);
            }
            let _ = write!(line, "  {}", transform_text(&r.local));
            if let Some(b) = r.bounds {
                let _ = write!(line, "  {}", bounds_text(&b));
            }
            line.push('\n');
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
        assets::describe(&mut s, loaded, &self.meshes, &self.textures);
        clips::list_clips_and_skins(&mut s, loaded);
        extensions::describe(&mut s, loaded);
        extensions::describe_variants(&mut s, loaded);
        if let Some(p) = &self.pose {
            let _ = writeln!(s, "{}", clips::describe(p));
        }
        s
    }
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
    fn large_values_print_finite_and_deep_trees_keep_their_width() {
        assert_eq!(
            fmt_v(&[1e35, -3e38, 0.123_456_7]),
            format!("({}, {}, 0.12346)", 1e35f32, -3e38f32)
        );
        assert!(!fmt_v(&[f32::MAX]).contains("inf"));
        // A chain of 100 nodes: depth 99 is shown as a number, the line stays short.
        let mut nodes = Vec::new();
        for i in 0..100 {
            nodes.push(if i < 99 {
                format!("{{\"children\":[{}]}}", i + 1)
            } else {
                "{}".to_owned()
            });
        }
        let gltf = format!(
            "{{\"asset\":{{\"version\":\"2.0\"}},\"scenes\":[{{\"nodes\":[0]}}],\"nodes\":[{}]}}",
            nodes.join(",")
        );
        let loaded = crate::load_bytes(gltf.as_bytes(), &crate::LoadOptions::default()).unwrap();
        let tree = Inspection::new("deep.gltf", &loaded).to_tree();
        let line = tree.lines().find(|l| l.contains("[99] ")).unwrap();
        assert!(line.contains("[depth 99] └─ [99]"), "{line}");
        assert!(line.chars().count() < 3 * MAX_INDENT_DEPTH + 120, "{line}");
        // Siblings: only the last of each parent's children gets └─.
        let rows = rows(&loaded.scene, &loaded.nodes, &loaded.meshes);
        assert!(last_siblings(&rows).iter().all(|&l| l));
    }

    #[test]
    fn streamed_json_is_the_same_text_as_the_whole_value() {
        let gltf = br#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],
            "nodes":[{"name":"a","children":[1],"scale":[1e18,1e18,1e18]},
                     {"name":"b","scale":[1e18,1e18,1e18],"children":[2]},{"translation":[0.1,2,3]}]}"#;
        let loaded = crate::load_bytes(gltf, &crate::LoadOptions::default()).unwrap();
        let inspection = Inspection::new("x.gltf", &loaded);
        let whole = format!("{}\n", inspection.to_json());
        let mut streamed = Vec::new();
        inspection.write_json(&mut streamed).unwrap();
        assert_eq!(String::from_utf8(streamed).unwrap(), whole);
        assert!(whole.contains("\"name\":\"b\""), "{whole}");
        // Issue 21: the f32 0.1 is written 0.1 (not its widened 0.10000000149011612).
        assert!(whole.contains(",0.1,2.0,3.0,1.0]"), "{whole}");
        assert!(!whole.contains("0.10000000149011612"), "{whole}");
    }
}
