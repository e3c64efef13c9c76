//! COLLADA (`.dae`) through `dae-parser`: the visual scene's node tree walked
//! (iteratively), each `<instance_geometry>` placed by its node's world transform, each
//! `<triangles>`/`<polylist>`/`<polygons>`/`<tristrips>`/`<trifans>` group one part with
//! the material its `<bind_material>` gives it. Lines are not drawn; controllers
//! (skins), cameras, lights and textures are not read.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;

use dae_parser::{
    ArrayElement, BindMaterial, ColorParam, Document, Effect, Geometry, GeometryElement, InputList,
    LocalMaps, Material as DaeMaterial, Node, Primitive as DaePrimitive, Profile, Semantic, Shader,
    Source, Transform as DaeTransform, UpAxis, Url, Vertices,
};
use glam::{Affine3A, Mat4, Quat, Vec3};

use super::{Frame, MeshError, MeshPart, MeshRead, charge_vertices, material, triangles};
use crate::trust::Budget;

/// Deepest chain of `<instance_node>` references followed (deeper: a cycle).
const MAX_INSTANCE_DEPTH: u32 = 32;

/// Most nodes visited, instances included (more: an exponential instance graph).
const MAX_NODE_VISITS: usize = 1 << 20;

/// Reads a COLLADA file's parts (see the module docs for `frame`).
pub(super) fn read(
    bytes: &[u8],
    path: &Path,
    frame: Frame,
    budget: &Budget,
    xml_depth: usize,
) -> Result<MeshRead, MeshError> {
    let malformed = |m: String| MeshError::Malformed(m);
    let text = std::str::from_utf8(bytes)
        .map_err(|e| malformed(format!("a COLLADA file must be UTF-8 text: {e}")))?;
    crate::xml_depth::check_depth(text, xml_depth).map_err(|e| malformed(e.to_string()))?;
    check_declared_sizes(text, budget, path)?;
    let doc = Document::from_str_lenient(&accept_1_4_0(text))?;
    let maps = doc.local_maps();
    let nodes = node_index(&doc);
    let root = match frame {
        Frame::Rviz => Affine3A::from_scale(Vec3::splat(unit_metres(&doc)?)),
        Frame::Specification => root_transform(&doc)?,
    };
    let mut walker = Walker {
        maps: &maps,
        budget,
        path,
        read: MeshRead::default(),
    };
    match doc.get_visual_scene() {
        Some(scene) => {
            let mut stack: Vec<(&Node, Affine3A, u32)> =
                scene.nodes.iter().rev().map(|n| (n, root, 0)).collect();
            let mut visits = 0;
            while let Some((node, parent, depth)) = stack.pop() {
                visits += 1;
                if visits > MAX_NODE_VISITS {
                    return Err(malformed(format!(
                        "the scene instances more than {MAX_NODE_VISITS} nodes"
                    )));
                }
                let world = parent * walker.local(node)?;
                for g in &node.instance_geometry {
                    let Some(geometry) =
                        walker.found(&g.url.val, maps.get_raw::<Geometry>(&g.url.val), "geometry")
                    else {
                        continue;
                    };
                    walker.geometry(geometry, world, g.data.bind_material.as_ref())?;
                }
                for inst in node.instance_node.iter().rev() {
                    if depth >= MAX_INSTANCE_DEPTH {
                        return Err(malformed(format!(
                            "<instance_node> references nest deeper than {MAX_INSTANCE_DEPTH} (a cycle?)"
                        )));
                    }
                    if let Some(n) =
                        walker.found(&inst.url.val, node_by_url(&nodes, &inst.url.val), "node")
                    {
                        stack.push((n, world, depth + 1));
                    }
                }
                for c in node.children.iter().rev() {
                    stack.push((c, world, depth));
                }
            }
        }
        None => {
            // No <scene>: nothing is instanced; draw each geometry once, unplaced.
            for geometry in doc.iter::<Geometry>() {
                walker.geometry(geometry, root, None)?;
            }
        }
    }
    let mut read = walker.read;
    read.up_axis = Some(match doc.asset.up_axis {
        UpAxis::XUp => super::UpAxis::X,
        UpAxis::YUp => super::UpAxis::Y,
        UpAxis::ZUp => super::UpAxis::Z,
    });
    if read.parts.len() > super::MERGE_ABOVE_PARTS {
        read.parts = super::merge_parts(read.parts)?;
    }
    Ok(read)
}

/// The attributes whose numbers dae-parser trusts before reading the data they describe:
/// `<float_array count>` (and the other arrays') is its allocation's capacity, and
/// `<accessor count stride offset>` are multiplied unchecked.
const SIZE_ATTRIBUTES: [&str; 3] = ["count", "stride", "offset"];

/// Checks every `count`, `stride` and `offset` attribute before dae-parser sees them: each
/// at most the file's length (an array of `count` elements needs at least that many bytes
/// of text; accessors index those arrays), so that its preallocation stays within a few
/// bytes per input byte and its `offset + stride × count` cannot overflow; each
/// `<vcount>`'s sum at most the file's length too (dae-parser adds it up in `u32`); the
/// declared array elements together are checked against what is left of the budget.
fn check_declared_sizes(text: &str, budget: &Budget, path: &Path) -> Result<(), MeshError> {
    let bytes = text.as_bytes();
    let most = bytes.len() as u64;
    let mut declared: u64 = 0;
    for (eq, _) in text.match_indices('=') {
        let name_end = bytes[..eq]
            .iter()
            .rposition(|b| !b.is_ascii_whitespace())
            .map_or(0, |i| i + 1);
        let name_start = bytes[..name_end]
            .iter()
            .rposition(|b| !(b.is_ascii_alphanumeric() || *b == b'_' || *b == b'-' || *b == b':'))
            .map_or(0, |i| i + 1);
        let name = &text[name_start..name_end];
        if !SIZE_ATTRIBUTES.contains(&name) {
            continue;
        }
        let rest = text[eq + 1..].trim_start();
        let Some(quote) = rest.chars().next().filter(|c| *c == '"' || *c == '\'') else {
            continue;
        };
        let value = rest[1..].split(quote).next().unwrap_or("");
        let digits = value.strip_prefix('+').unwrap_or(value);
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            continue; // Not a number: dae-parser refuses it.
        }
        let n = digits.parse::<u64>().unwrap_or(u64::MAX);
        if n > most {
            return Err(MeshError::Malformed(format!(
                "{name}=\"{}\" is larger than the file ({most} bytes)",
                crate::error::quote_input(digits, 24)
            )));
        }
        if name == "count" {
            declared = declared.saturating_add(n);
        }
    }
    // dae-parser sums a <vcount> in u32 (a panic when it wraps, in debug builds) and a
    // polygon list's corners are <p> entries: their sum is at most the file's length.
    let mut rest = text;
    while let Some(open) = rest.find("<vcount") {
        let after = &rest[open..];
        let Some(start) = after.find('>') else { break };
        let body = &after[start + 1..];
        let end = body.find('<').unwrap_or(body.len());
        let mut sum: u64 = 0;
        for n in body[..end].split_ascii_whitespace() {
            // Digits past u64 are over any file; anything else dae-parser refuses.
            let digits = n.bytes().all(|b| b.is_ascii_digit());
            let v = n
                .parse::<u64>()
                .unwrap_or(if digits { u64::MAX } else { 0 });
            sum = sum.saturating_add(v);
        }
        if sum > most {
            return Err(MeshError::Malformed(format!(
                "a <vcount> sums to {} corners, more than the file has bytes ({most})",
                if sum == u64::MAX {
                    "over 2⁶⁴".to_owned()
                } else {
                    sum.to_string()
                }
            )));
        }
        rest = &body[end..];
    }
    // Each declared element as its parser holds it (a float, or a name's `String`).
    budget.fits(
        || format!("the declared arrays of COLLADA mesh {}", path.display()),
        declared.saturating_mul(24),
    )?;
    Ok(())
}

/// dae-parser reads COLLADA 1.4.1 only; 1.4.0 files (Romeo's, Blender 2.49's) have the
/// same schema for everything read here, so they are read as 1.4.1.
fn accept_1_4_0(text: &str) -> Cow<'_, str> {
    let Some(start) = text.find("<COLLADA") else {
        return Cow::Borrowed(text);
    };
    let end = text[start..].find('>').map_or(text.len(), |e| start + e);
    match text[start..end].find("version=\"1.4.0\"") {
        Some(v) => {
            let at = start + v;
            let mut s = String::with_capacity(text.len());
            s.push_str(&text[..at]);
            s.push_str("version=\"1.4.1\"");
            s.push_str(&text[at + "version=\"1.4.0\"".len()..]);
            Cow::Owned(s)
        }
        None => Cow::Borrowed(text),
    }
}

/// The parser's error in words (it has no `Display`).
fn dae_error(e: dae_parser::Error) -> String {
    match e {
        dae_parser::Error::Minidom(e) => e.to_string(),
        dae_parser::Error::Other(s) => s.to_owned(),
        dae_parser::Error::Str(s) => s,
    }
}

trait Lenient {
    fn from_str_lenient(text: &str) -> Result<Document, MeshError>;
}

impl Lenient for Document {
    fn from_str_lenient(text: &str) -> Result<Document, MeshError> {
        Document::try_from(text.as_bytes()).map_err(|e| {
            MeshError::Malformed(format!("not a valid COLLADA 1.4 file: {}", dae_error(e)))
        })
    }
}

/// The root `<asset>`'s unit in metres (`<unit meter>`, 1 when absent).
fn unit_metres(doc: &Document) -> Result<f32, MeshError> {
    let unit = doc.asset.unit.meter;
    if !(unit.is_finite() && unit > 0.0) {
        return Err(MeshError::Malformed(format!(
            "<unit meter=\"{unit}\">: the unit must be a positive number of metres"
        )));
    }
    Ok(unit)
}

/// The root `<asset>`'s unit and up axis as a transform to y-up metres.
fn root_transform(doc: &Document) -> Result<Affine3A, MeshError> {
    let unit = unit_metres(doc)?;
    let up = match doc.asset.up_axis {
        UpAxis::YUp => Affine3A::IDENTITY,
        // Z up → Y up: (x, y, z) → (x, z, −y).
        UpAxis::ZUp => Affine3A::from_rotation_x(-std::f32::consts::FRAC_PI_2),
        // X up → Y up: (x, y, z) → (−y, x, z).
        UpAxis::XUp => Affine3A::from_rotation_z(std::f32::consts::FRAC_PI_2),
    };
    Ok(up * Affine3A::from_scale(Vec3::splat(unit)))
}

struct Walker<'a, 'd> {
    maps: &'a LocalMaps<'d>,
    budget: &'a Budget,
    path: &'a Path,
    read: MeshRead,
}

/// The vertex data one group reads: the index list, its stride, and the offsets and
/// sources of positions and normals.
struct Inputs<'d> {
    stride: usize,
    position: (usize, &'d Source),
    normal: Option<(usize, &'d Source)>,
}

impl<'d> Walker<'_, 'd> {
    /// The element `found` by the `#id` `url`, with a warning when it is missing; a
    /// reference to another document is not followed (warning).
    fn found<T: ?Sized>(&mut self, url: &Url, found: Option<&'d T>, what: &str) -> Option<&'d T> {
        match url {
            Url::Fragment(_) => {
                if found.is_none() {
                    self.read
                        .warnings
                        .push(format!("the {what} {url} does not exist; skipped"));
                }
                found
            }
            Url::Other(u) => {
                self.read.warnings.push(format!(
                    "the {what} {} is in another file, which is not opened; skipped",
                    q(u)
                ));
                None
            }
        }
    }

    /// A node's transforms, composed in document order.
    fn local(&mut self, node: &Node) -> Result<Affine3A, MeshError> {
        let mut m = Affine3A::IDENTITY;
        for t in &node.transforms {
            let step = match t {
                DaeTransform::Translate(v) => Affine3A::from_translation(Vec3::from(*v.0)),
                DaeTransform::Scale(v) => Affine3A::from_scale(Vec3::from(*v.0)),
                DaeTransform::Rotate(r) => {
                    let [x, y, z, deg] = *r.0;
                    let axis = Vec3::new(x, y, z).normalize_or_zero();
                    if axis == Vec3::ZERO {
                        Affine3A::IDENTITY
                    } else {
                        Affine3A::from_quat(Quat::from_axis_angle(axis, deg.to_radians()))
                    }
                }
                // Written row by row.
                DaeTransform::Matrix(mat) => {
                    Affine3A::from_mat4(Mat4::from_cols_array(&mat.0).transpose())
                }
                DaeTransform::LookAt(l) => {
                    let v = *l.0;
                    let eye = Vec3::new(v[0], v[1], v[2]);
                    let at = Vec3::new(v[3], v[4], v[5]);
                    let up = Vec3::new(v[6], v[7], v[8]);
                    // The node at `eye`, its −z towards `at`, its +y towards `up`.
                    let forward = (at - eye).normalize_or_zero();
                    let right = forward.cross(up).normalize_or_zero();
                    let up = right.cross(forward);
                    Affine3A::from_mat3_translation(glam::Mat3::from_cols(right, up, -forward), eye)
                }
                DaeTransform::Skew(_) => {
                    self.read.warnings.push(format!(
                        "node {}: <skew> is not supported; ignored",
                        q(node.id.as_deref().or(node.name.as_deref()).unwrap_or(""))
                    ));
                    Affine3A::IDENTITY
                }
            };
            m *= step;
        }
        if !m.is_finite() {
            return Err(MeshError::Malformed(format!(
                "node {} has a non-finite transform",
                q(node.id.as_deref().or(node.name.as_deref()).unwrap_or(""))
            )));
        }
        Ok(m)
    }

    /// One instance of a geometry: a part per triangle group.
    fn geometry(
        &mut self,
        geometry: &'d Geometry,
        placement: Affine3A,
        binding: Option<&'d BindMaterial>,
    ) -> Result<(), MeshError> {
        let GeometryElement::Mesh(mesh) = &geometry.element else {
            return Ok(());
        };
        let vertices = mesh.vertices.as_ref();
        for group in &mesh.elements {
            let Some((inputs, triangles)) = self.group(group, vertices)? else {
                continue;
            };
            let primitive = self.build(&inputs, &triangles)?;
            let material = symbol(group).and_then(|symbol| self.material(symbol, binding));
            self.read.parts.push(MeshPart {
                primitive,
                placement,
                material,
            });
        }
        Ok(())
    }

    /// A group's inputs and its triangles as triples of index-tuple starts into its
    /// index list (`None`: lines, or a group without positions).
    #[allow(clippy::type_complexity)]
    fn group(
        &mut self,
        group: &'d DaePrimitive,
        vertices: Option<&'d Vertices>,
    ) -> Result<Option<(Inputs<'d>, Vec<(&'d [u32], [usize; 3])>)>, MeshError> {
        let (list, tris): (&InputList, Vec<(&[u32], [usize; 3])>) = match group {
            DaePrimitive::Triangles(g) => {
                let idx = g.data.prim.as_deref().unwrap_or(&[]);
                let n = tuples(idx, g.inputs.stride);
                (
                    &g.inputs,
                    (0..n / 3)
                        .map(|t| (idx, [3 * t, 3 * t + 1, 3 * t + 2]))
                        .collect(),
                )
            }
            DaePrimitive::PolyList(g) => {
                let idx = &*g.data.prim;
                let mut out = Vec::new();
                let mut start = 0usize;
                let held = tuples(idx, g.inputs.stride);
                for &vc in g.data.vcount.iter() {
                    let vc = vc as usize;
                    // Checked before any triangle of the polygon is made: a <vcount>
                    // summing past <p> (or wrapping) is refused, not expanded.
                    if vc > held - start {
                        return Err(MeshError::Malformed(format!(
                            "<polylist> <vcount> needs more than the {held} vertices its <p> holds"
                        )));
                    }
                    for k in 1..vc.saturating_sub(1) {
                        out.push((idx, [start, start + k, start + k + 1]));
                    }
                    start = start.saturating_add(vc);
                }
                (&g.inputs, out)
            }
            DaePrimitive::Polygons(g) => {
                let mut out = Vec::new();
                for poly in &g.data.0 {
                    let n = tuples(&poly.verts, g.inputs.stride);
                    for k in 1..n.saturating_sub(1) {
                        out.push((&*poly.verts, [0, k, k + 1]));
                    }
                }
                (&g.inputs, out)
            }
            DaePrimitive::TriStrips(g) => {
                let mut out = Vec::new();
                for strip in &g.data.prim {
                    let n = tuples(strip, g.inputs.stride);
                    for k in 0..n.saturating_sub(2) {
                        let t = if k % 2 == 0 {
                            [k, k + 1, k + 2]
                        } else {
                            [k + 1, k, k + 2]
                        };
                        out.push((&**strip, t));
                    }
                }
                (&g.inputs, out)
            }
            DaePrimitive::TriFans(g) => {
                let mut out = Vec::new();
                for fan in &g.data.prim {
                    let n = tuples(fan, g.inputs.stride);
                    for k in 1..n.saturating_sub(1) {
                        out.push((&**fan, [0, k, k + 1]));
                    }
                }
                (&g.inputs, out)
            }
            DaePrimitive::Lines(_) | DaePrimitive::LineStrips(_) => return Ok(None),
        };
        let mut position = None;
        let mut normal = None;
        for input in list.iter() {
            let offset = input.offset as usize;
            match input.input.semantic {
                Semantic::Vertex => {
                    let Some(v) = vertices else { continue };
                    for vi in &v.inputs {
                        let source = || self.maps.get_raw::<Source>(&vi.source);
                        match vi.semantic {
                            Semantic::Position => position = source().map(|s| (offset, s)),
                            Semantic::Normal if normal.is_none() => {
                                normal = source().map(|s| (offset, s));
                            }
                            _ => {}
                        }
                    }
                }
                Semantic::Position => {
                    position = self
                        .maps
                        .get_raw::<Source>(&input.input.source)
                        .map(|s| (offset, s));
                }
                Semantic::Normal => {
                    normal = self
                        .maps
                        .get_raw::<Source>(&input.input.source)
                        .map(|s| (offset, s));
                }
                _ => {}
            }
        }
        let Some(position) = position else {
            self.read
                .warnings
                .push("a triangle group has no positions; skipped".into());
            return Ok(None);
        };
        let inputs = Inputs {
            stride: list.stride.max(1),
            position,
            normal,
        };
        Ok(Some((inputs, tris)))
    }

    /// The triangles of one group as a primitive (every index checked).
    fn build(
        &mut self,
        inputs: &Inputs<'_>,
        tris: &[(&[u32], [usize; 3])],
    ) -> Result<armature_scenegraph::Primitive, MeshError> {
        let corners = tris.len().saturating_mul(3);
        charge_vertices(self.budget, self.path, corners)?;
        let mut positions = Vec::with_capacity(corners);
        let mut normals = inputs.normal.map(|_| Vec::with_capacity(corners));
        for (idx, t) in tris {
            for &tuple in t {
                positions.push(vec3_at(idx, tuple, inputs.stride, inputs.position)?);
                if let (Some(n), Some(src)) = (normals.as_mut(), inputs.normal) {
                    n.push(vec3_at(idx, tuple, inputs.stride, src)?);
                }
            }
        }
        triangles(positions, normals).map_err(MeshError::Malformed)
    }

    /// The material a group's symbol is bound to (by `<bind_material>`, else a library
    /// material of that id), as its diffuse colour.
    fn material(
        &mut self,
        symbol: &str,
        binding: Option<&'d BindMaterial>,
    ) -> Option<armature_scenegraph::Material> {
        let bound = binding.and_then(|b| {
            b.instance_material
                .iter()
                .find(|m| m.symbol == symbol)
                .and_then(|m| self.maps.get(&m.target))
        });
        let mat: &DaeMaterial = bound.or_else(|| self.maps.get_str::<DaeMaterial>(symbol))?;
        let effect: &Effect = self.maps.get(&mat.instance_effect.url)?;
        let rgba = effect_color(effect)?;
        let name = mat.name.clone().or_else(|| mat.id.clone());
        Some(material(name, rgba))
    }
}

/// Every node with an id, in the node library and the visual scenes, at any depth
/// (`<instance_node>` may name any of them).
fn node_index(doc: &Document) -> HashMap<&str, &Node> {
    let mut stack: Vec<&Node> = doc.iter::<Node>().collect();
    for scene in doc.iter::<dae_parser::VisualScene>() {
        stack.extend(&scene.nodes);
    }
    let mut map = HashMap::new();
    while let Some(n) = stack.pop() {
        if let Some(id) = &n.id {
            map.entry(id.as_str()).or_insert(n);
        }
        stack.extend(&n.children);
    }
    map
}

fn node_by_url<'d>(nodes: &HashMap<&str, &'d Node>, url: &Url) -> Option<&'d Node> {
    match url {
        Url::Fragment(id) => nodes.get(id.as_str()).copied(),
        Url::Other(_) => None,
    }
}

/// The material symbol of a group.
fn symbol(group: &DaePrimitive) -> Option<&str> {
    match group {
        DaePrimitive::Lines(g) => g.material.as_deref(),
        DaePrimitive::LineStrips(g) => g.material.as_deref(),
        DaePrimitive::Polygons(g) => g.material.as_deref(),
        DaePrimitive::PolyList(g) => g.material.as_deref(),
        DaePrimitive::Triangles(g) => g.material.as_deref(),
        DaePrimitive::TriFans(g) => g.material.as_deref(),
        DaePrimitive::TriStrips(g) => g.material.as_deref(),
    }
}

/// The number of index tuples in an index list.
fn tuples(idx: &[u32], stride: usize) -> usize {
    idx.len() / stride.max(1)
}

/// The diffuse colour (emission for a constant shader) of an effect's common profile,
/// with its transparency folded into alpha (`A_ONE` opaque mode).
fn effect_color(effect: &Effect) -> Option<[f32; 4]> {
    let common = effect.profile.iter().find_map(|p| match p {
        Profile::Common(c) => Some(c),
        _ => None,
    })?;
    let shader = common.technique.data.shaders.first()?;
    let (color, transparency) = match shader {
        Shader::Blinn(s) => (s.diffuse.as_deref(), s.transparency.as_deref()),
        Shader::Phong(s) => (s.diffuse.as_deref(), s.transparency.as_deref()),
        Shader::Lambert(s) => (s.diffuse.as_deref(), s.transparency.as_deref()),
        Shader::Constant(s) => (s.emission.as_deref(), s.transparency.as_deref()),
    };
    let ColorParam::Color(c) = color? else {
        // A texture: its image is not loaded; the default material is used.
        return None;
    };
    let mut rgba = **c;
    if let Some(dae_parser::FloatParam::Float(t)) = transparency {
        // Exporters disagree on whether 1 means opaque or clear; only an explicit
        // partial transparency below 1 is taken as opacity.
        if t.is_finite() && (0.0..1.0).contains(t) && *t > 0.0 {
            rgba[3] *= *t;
        }
    }
    rgba.iter()
        .all(|v| v.is_finite())
        .then(|| rgba.map(|v| v.clamp(0.0, 1.0)))
}

/// The xyz of the index tuple `tuple` of `idx` (stride `stride`) read from `source`'s
/// element at that tuple's `offset`.
fn vec3_at(
    idx: &[u32],
    tuple: usize,
    stride: usize,
    (offset, source): (usize, &Source),
) -> Result<Vec3, MeshError> {
    let bad = |what: String| MeshError::Malformed(what);
    let at = tuple
        .checked_mul(stride)
        .and_then(|i| i.checked_add(offset))
        .ok_or_else(|| bad("an index list is too long".into()))?;
    let element =
        *idx.get(at)
            .ok_or_else(|| bad(format!("the index list ends before index {at}")))? as usize;
    let Some(ArrayElement::Float(array)) = &source.array else {
        return Err(bad(format!(
            "source {} has no float array",
            q(source.id.as_deref().unwrap_or(""))
        )));
    };
    let acc = &source.accessor;
    if element >= acc.count {
        return Err(bad(format!(
            "index {element} is past the {} elements of source {}",
            acc.count,
            q(source.id.as_deref().unwrap_or(""))
        )));
    }
    let start = element
        .checked_mul(acc.stride.max(1))
        .and_then(|i| i.checked_add(acc.offset))
        .ok_or_else(|| bad("an accessor index overflows".into()))?;
    let v = array
        .val
        .get(start..start.saturating_add(3))
        .filter(|v| v.len() == 3)
        .ok_or_else(|| {
            bad(format!(
                "element {element} of source {} is past the end of its array",
                q(source.id.as_deref().unwrap_or(""))
            ))
        })?;
    let v = Vec3::new(v[0], v[1], v[2]);
    if !v.is_finite() {
        return Err(bad("a vertex is not finite".into()));
    }
    Ok(v)
}

/// An id from the file as messages quote it (at most 80 characters of it).
fn q(id: &str) -> String {
    crate::error::quote_input(id, crate::error::QUOTED_INPUT_CHARS)
}
