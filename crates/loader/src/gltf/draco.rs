//! KHR_draco_mesh_compression: Draco-compressed primitives, decoded with `draco-core`
//! (pure Rust; see ARCHITECTURE.md, "Compressed glTF: the decoders") into the packed bytes
//! of the accessors they stand for, which the accessor `Reader` then
//! reads like any other accessor.
//!
//! What the extension says, and what is checked:
//! * a primitive's `extensions.KHR_draco_mesh_compression` names a `bufferView` holding
//!   the Draco bitstream, and `attributes`: for each glTF attribute it compresses, the
//!   Draco attribute's unique id. The decoded values are written in the glTF accessor's
//!   component type and normalisation (a `u16` normalised `TEXCOORD_0` stays `u16`); the
//!   decoded faces become the primitive's `indices` accessor, in its component type;
//! * attributes the extension does not name (a sparse attribute, which gltf-transform keeps
//!   outside the Draco data) and morph targets stay plain accessors, so the primitive must
//!   be decoded in its original vertex order (sequential, without deduplication) for them
//!   to line up: the accessor counts, which glTF requires to equal the decoded counts, are
//!   checked against what was decoded;
//! * the accessors' declared sizes are checked against the buffer limit and the load's
//!   memory budget before anything is decoded, and the decoder gets ceilings from them
//!   ([`draco_core::decode_limits::DecodeLimits`]) so that a bitstream claiming more points
//!   or faces than the accessors declare stops before it allocates; the decoder sees only
//!   the bytes of its buffer view;
//! * `TRIANGLES` and `TRIANGLE_STRIP` primitives are read, indexed or not, and `POINTS`
//!   primitives as Draco point clouds (`modes` says how each reads the decoded data);
//!   any other mode is an error naming the primitive.

use std::collections::BTreeMap;

use draco_core::decode_limits::DecodeLimits;
use draco_core::decoder_buffer::DecoderBuffer;
use draco_core::draco_types::DataType as DracoType;
use draco_core::geometry_attribute::PointAttribute;
use draco_core::geometry_indices::PointIndex;
use draco_core::mesh::Mesh as DracoMesh;
use draco_core::mesh_decoder::MeshDecoder;
use gltf::accessor::{DataType, Dimensions};
use serde_json::Value;

use crate::error::{LoadError, Result};
use crate::gltf::document::Buffers;
use crate::options::Limits;
use crate::trust::Budget;

mod modes;
use modes::Layout;

/// The extension's name.
pub const EXTENSION: &str = "KHR_draco_mesh_compression";

/// Decoded accessor data by accessor index: each accessor's elements tightly packed in
/// its own component type, as a buffer view would hold them.
pub(crate) type DecodedAccessors = BTreeMap<usize, Vec<u8>>;

/// What a primitive's extension object says.
struct Extension {
    view: usize,
    /// glTF attribute name → Draco unique id.
    attributes: Vec<(String, u32)>,
}

/// The JSON path of a primitive's extension object, for messages.
fn path(mesh: usize, prim: usize) -> String {
    format!("meshes[{mesh}].primitives[{prim}].extensions.{EXTENSION}")
}

fn invalid(path: &str, problem: impl Into<String>) -> LoadError {
    LoadError::Invalid {
        path: path.to_owned(),
        problem: problem.into(),
    }
}

/// Reads the extension object of a primitive, `None` when it has none.
fn extension(prim: &gltf::Primitive<'_>, path: &str, views: usize) -> Result<Option<Extension>> {
    let Some(ext) = prim.extensions().and_then(|e| e.get(EXTENSION)) else {
        return Ok(None);
    };
    let view = ext
        .get("bufferView")
        .and_then(Value::as_u64)
        .ok_or_else(|| invalid(path, "needs a \"bufferView\" (a non-negative integer)"))?;
    if view >= views as u64 {
        return Err(LoadError::IndexOutOfRange {
            path: format!("{path}.bufferView"),
        });
    }
    let Some(map) = ext.get("attributes").and_then(Value::as_object) else {
        return Err(invalid(path, "needs an \"attributes\" object"));
    };
    let mut attributes = Vec::with_capacity(map.len());
    for (name, id) in map {
        let id = id
            .as_u64()
            .filter(|&id| id <= u64::from(u32::MAX))
            .ok_or_else(|| {
                invalid(
                    &format!("{path}.attributes.{name}"),
                    "must be a Draco attribute id (a non-negative integer)",
                )
            })?;
        attributes.push((name.clone(), id as u32));
    }
    Ok(Some(Extension {
        view: view as usize,
        attributes,
    }))
}

fn comp_size(ty: DataType) -> usize {
    match ty {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

fn multiplicity(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 | Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// Below this many compressed bytes in all (and with fewer than two primitives) the
/// primitives are decoded on the calling thread: a pool's hand-off costs more than it wins.
const PARALLEL_MIN_BYTES: usize = 16 * 1024;

/// Decodes every Draco-compressed primitive of the document into the packed data of the
/// accessors it stands for. Each accessor's declared size is charged to `budget` (the
/// decoded data lives for the load) before its primitive is decoded.
///
/// The checks that need no decoded data (the extension object, the targets, the limits and
/// the budget) run first, in document order, on the calling thread; the primitives up to
/// the first that fails them are then decoded, in parallel on rayon's current pool when
/// there are at least two of them and [`PARALLEL_MIN_BYTES`] of compressed data, and their
/// results taken in document order. The result, data or error, is the serial one: the
/// error of the first failing primitive in document order (a decoding error of an earlier
/// primitive before a check error of a later one), the same decoded bytes either way.
/// (Only the budget differs after an error: a later primitive's checks may have been
/// charged when an earlier one then fails to decode; the load fails either way.)
pub(crate) fn decode_all(
    doc: &gltf::Document,
    buffers: &Buffers<'_>,
    limits: &Limits,
    budget: &Budget,
) -> Result<DecodedAccessors> {
    let views: Vec<gltf::buffer::View<'_>> = doc.views().collect();
    let mut jobs = Vec::new();
    let mut check_failed = None;
    'meshes: for mesh in doc.meshes() {
        for prim in mesh.primitives() {
            let path = path(mesh.index(), prim.index());
            match prepare(&prim, path, &views, buffers, limits, budget) {
                Ok(Some(job)) => jobs.push(job),
                Ok(None) => {}
                Err(e) => {
                    check_failed = Some(e);
                    break 'meshes;
                }
            }
        }
    }
    let mut out = DecodedAccessors::new();
    let compressed: usize = jobs.iter().map(|j| j.data.len()).sum();
    if jobs.len() >= 2 && compressed >= PARALLEL_MIN_BYTES && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        let decoded: Vec<Result<Vec<Decoded>>> = jobs.par_iter().map(Job::decode).collect();
        for (job, result) in jobs.iter().zip(decoded) {
            merge(&mut out, job, result?)?;
        }
    } else {
        for job in &jobs {
            merge(&mut out, job, job.decode()?)?;
        }
    }
    match check_failed {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// One decoded accessor of a primitive: its index and its packed bytes.
type Decoded = (usize, Vec<u8>);

/// Adds a primitive's decoded accessors to `out`; an accessor two primitives decode must
/// decode to the same bytes.
fn merge(out: &mut DecodedAccessors, job: &Job<'_, '_>, decoded: Vec<Decoded>) -> Result<()> {
    for ((index, bytes), t) in decoded.into_iter().zip(&job.targets) {
        match out.get(&index) {
            Some(earlier) if *earlier != bytes => {
                return Err(invalid(
                    &job.path,
                    format!(
                        "accessors[{index}] ({}) is decoded by two Draco primitives with different data",
                        t.name
                    ),
                ));
            }
            Some(_) => {}
            None => {
                out.insert(index, bytes);
            }
        }
    }
    Ok(())
}

/// One accessor the Draco data fills: its index, element layout and declared count.
struct Target<'a> {
    accessor: gltf::Accessor<'a>,
    draco_id: Option<u32>,
    name: String,
}

impl Target<'_> {
    fn bytes(&self) -> u64 {
        let a = &self.accessor;
        (a.count() as u64)
            .saturating_mul(multiplicity(a.dimensions()) as u64)
            .saturating_mul(comp_size(a.data_type()) as u64)
    }
}

/// The accessors a Draco primitive decodes into (its Draco attributes, then its indices
/// when it has them), its vertex count and its [`Layout`], after the checks that need no
/// data: a mode Draco data is read for, every Draco attribute one of the primitive's,
/// equal counts, whole triangles.
fn targets<'a>(
    prim: &gltf::Primitive<'a>,
    ext: &Extension,
    path: &str,
) -> Result<(Vec<Target<'a>>, u64, Layout)> {
    let layout = modes::layout(prim.mode(), prim.indices().is_some(), path)?;
    let mut targets = Vec::with_capacity(ext.attributes.len() + 1);
    for (name, id) in &ext.attributes {
        let Some(accessor) = prim
            .attributes()
            .find(|(s, _)| s.to_string() == *name)
            .map(|(_, a)| a)
        else {
            return Err(invalid(
                &format!("{path}.attributes.{name}"),
                "names an attribute the primitive does not have",
            ));
        };
        targets.push(Target {
            accessor,
            draco_id: Some(*id),
            name: name.clone(),
        });
    }
    // The vertex count: the Draco attributes' accessors' (all equal), else (no attribute
    // in the Draco data, only the faces) the POSITION accessor's.
    let points = match targets.first() {
        Some(t) => t.accessor.count() as u64,
        None => prim
            .get(&gltf::Semantic::Positions)
            .map_or(0, |a| a.count() as u64),
    };
    if let Some(t) = targets.iter().find(|t| t.accessor.count() as u64 != points) {
        return Err(invalid(
            path,
            format!(
                "the Draco attributes' accessors declare different counts ({} for {}, {points} for {})",
                t.accessor.count(),
                t.name,
                targets[0].name
            ),
        ));
    }
    if layout == Layout::Unindexed && points % 3 != 0 {
        return Err(invalid(
            path,
            format!(
                "the accessors of a non-indexed Draco primitive declare {points} vertices, not \
                 a whole number of decoded triangles (one vertex a corner)"
            ),
        ));
    }
    let Some(indices) = prim.indices() else {
        return Ok((targets, points, layout));
    };
    if indices.count() % 3 != 0 {
        return Err(invalid(
            path,
            format!(
                "the indices accessor's count {} is not a whole number of decoded triangles",
                indices.count()
            ),
        ));
    }
    targets.push(Target {
        accessor: indices,
        draco_id: None,
        name: "indices".to_owned(),
    });
    Ok((targets, points, layout))
}

/// A Draco primitive that passed the checks needing no decoded data, ready to decode
/// (on any thread: it holds no budget).
struct Job<'a, 'b> {
    path: String,
    targets: Vec<Target<'a>>,
    points: u64,
    faces: u64,
    layout: Layout,
    /// The Draco bitstream (the buffer view's bytes).
    data: &'b [u8],
    /// Attribute-less indexed data with its point count patched in.
    patched: Option<Vec<u8>>,
    ceilings: DecodeLimits,
    has_attributes: bool,
}

/// The checks of a primitive that need no decoded data, and its budget charge, in
/// document order; `None` for a primitive without the extension.
fn prepare<'a, 'b>(
    prim: &gltf::Primitive<'a>,
    path: String,
    views: &[gltf::buffer::View<'_>],
    buffers: &'b Buffers<'_>,
    limits: &Limits,
    budget: &Budget,
) -> Result<Option<Job<'a, 'b>>> {
    let Some(ext) = extension(prim, &path, views.len())? else {
        return Ok(None);
    };
    let (targets, points, layout) = targets(prim, &ext, &path)?;
    // Declared sizes against the limits and the budget, before any decoding.
    let mut total = 0u64;
    for t in &targets {
        let bytes = t.bytes();
        if bytes > limits.max_buffer_bytes {
            return Err(LoadError::limit(
                format!(
                    "{path}: the {} accessor (accessors[{}])",
                    t.name,
                    t.accessor.index()
                ),
                bytes,
                limits.max_buffer_bytes,
                "bytes",
            ));
        }
        total = total.saturating_add(bytes);
    }
    budget.charge(|| format!("{path} (decoded Draco data)"), total)?;
    let data = buffers.view(&views[ext.view])?;
    let faces = match layout {
        Layout::Indexed => targets.last().map_or(0, |t| t.accessor.count() as u64 / 3),
        Layout::Unindexed => points / 3,
        Layout::Points => 0,
    };
    modes::check_geometry(layout, data, &path)?;
    // Every value Draco decodes is at most 8 bytes (a 64-bit type) a component.
    let components: u64 = targets
        .iter()
        .filter(|t| t.draco_id.is_some())
        .map(|t| points.saturating_mul(multiplicity(t.accessor.dimensions()) as u64))
        .fold(0, u64::saturating_add);
    let mut ceilings = DecodeLimits::default();
    ceilings.max_points = points;
    ceilings.max_faces = faces;
    ceilings.max_decoded_bytes = components.saturating_mul(8);
    let patched = if ext.attributes.is_empty() && layout == Layout::Indexed {
        with_point_count(data, points)
    } else {
        None
    };
    Ok(Some(Job {
        path,
        targets,
        points,
        faces,
        layout,
        data,
        patched,
        ceilings,
        has_attributes: !ext.attributes.is_empty(),
    }))
}

impl Job<'_, '_> {
    /// Decodes the bitstream and packs each target accessor's bytes, in target order.
    fn decode(&self) -> Result<Vec<Decoded>> {
        let (path, points, layout) = (self.path.as_str(), self.points, self.layout);
        let data = self.patched.as_deref().unwrap_or(self.data);
        let mesh = decode_mesh(data, self.ceilings, path)?;
        if layout != Layout::Unindexed && mesh.num_points() as u64 != points && self.has_attributes
        {
            return Err(invalid(
                path,
                format!(
                    "the Draco data decodes to {} vertices but the attribute accessors declare {points}",
                    mesh.num_points()
                ),
            ));
        }
        if mesh.num_faces() as u64 != self.faces {
            return Err(invalid(
                path,
                modes::faces_mismatch(layout, mesh.num_faces(), self.faces),
            ));
        }
        // The decoded faces' corners, for a primitive that un-indexes them.
        let corners: Vec<u32> = match layout {
            Layout::Unindexed => mesh.faces().iter().flatten().map(|c| c.0).collect(),
            Layout::Indexed | Layout::Points => Vec::new(),
        };
        let mut out = Vec::with_capacity(self.targets.len());
        for t in &self.targets {
            let bytes = match t.draco_id {
                Some(id) => attribute_bytes(&mesh, id, &t.accessor, path, &t.name)?,
                None => index_bytes(&mesh, &t.accessor, points, path)?,
            };
            let bytes = match layout {
                Layout::Unindexed => {
                    let elem =
                        multiplicity(t.accessor.dimensions()) * comp_size(t.accessor.data_type());
                    modes::unindex(&bytes, elem, &corners)
                        .ok_or_else(|| invalid(path, modes::corner_outside(mesh.num_points())))?
                }
                Layout::Indexed | Layout::Points => bytes,
            };
            out.push((t.accessor.index(), bytes));
        }
        Ok(out)
    }
}

/// A Draco mesh with no attributes (gltf-transform writes one for a primitive whose only
/// attributes are sparse, which stay outside the Draco data) is encoded with a point
/// count of 0, and `draco-core` refuses faces that name points past that count (Google's
/// decoder does not check). For a sequential mesh where the count only bounds the indices
/// (entropy-coded, or raw and one byte wide), the copy of `data` returned here declares
/// the primitive's `points` instead; `None` for any other stream, decoded as it is.
fn with_point_count(data: &[u8], points: u64) -> Option<Vec<u8>> {
    // "DRACO", major, minor, geometry type (1: mesh), method (0: sequential), flags.
    let header = data.get(..11)?;
    let (major, minor) = (header[5], header[6]);
    let flags = u16::from_le_bytes([header[9], header[10]]);
    if &header[..5] != b"DRACO"
        || (major, minor) < (2, 2)
        || header[7] != 1
        || header[8] != 0
        || flags & 0x8000 != 0
    {
        return None;
    }
    let (_faces, faces_len) = varint(&data[11..])?;
    let at = 11 + faces_len;
    let (declared, points_len) = varint(&data[at..])?;
    // The connectivity method follows: 0 is entropy-coded indices, whose decoding the
    // count does not change; 1 is raw indices, whose width it picks (one byte below 256
    // points, which is what a count of 0 gave the encoder).
    let method = *data.get(at + points_len)?;
    if declared != 0 || points == 0 || !(method == 0 || (method == 1 && points < 256)) {
        return None;
    }
    let mut out = Vec::with_capacity(data.len() + 10);
    out.extend_from_slice(&data[..at]);
    let mut v = points;
    loop {
        let byte = (v & 0x7F) as u8;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            break;
        }
        out.push(byte | 0x80);
    }
    out.extend_from_slice(&data[at + points_len..]);
    Some(out)
}

/// A LEB128 varint at the start of `b`: its value and length (at most 10 bytes).
fn varint(b: &[u8]) -> Option<(u64, usize)> {
    let mut v = 0u64;
    for (i, &byte) in b.iter().take(10).enumerate() {
        v |= u64::from(byte & 0x7F) << (7 * i);
        if byte & 0x80 == 0 {
            return Some((v, i + 1));
        }
    }
    None
}

/// Decodes a Draco bitstream under `limits`. The decoder's own errors are reported in its
/// words (they name what in the stream is wrong); a panic inside it, which it is not
/// meant to have, is reported as corrupt data rather than unwinding into the caller.
fn decode_mesh(data: &[u8], limits: DecodeLimits, path: &str) -> Result<DracoMesh> {
    let decoded = std::panic::catch_unwind(|| {
        let mut buffer = DecoderBuffer::new(data).with_limits(limits);
        let mut mesh = DracoMesh::new();
        MeshDecoder::new()
            .decode(&mut buffer, &mut mesh)
            .map(|()| mesh)
    });
    match decoded {
        Ok(Ok(mesh)) => Ok(mesh),
        Ok(Err(e)) => Err(invalid(
            path,
            format!(
                "the Draco data does not decode: {}",
                one_line(&e.to_string())
            ),
        )),
        Err(_) => Err(invalid(
            path,
            "the Draco data does not decode: it is corrupt (the decoder stopped)",
        )),
    }
}

/// A message on one line, at most 200 characters.
fn one_line(s: &str) -> String {
    let s = s.split_whitespace().collect::<Vec<_>>().join(" ");
    match s.char_indices().nth(200) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s,
    }
}

/// Size in bytes of one component of a Draco data type, `None` for types glTF cannot
/// hold.
fn draco_size(ty: DracoType) -> Option<usize> {
    Some(match ty {
        DracoType::Int8 | DracoType::Uint8 | DracoType::Bool => 1,
        DracoType::Int16 | DracoType::Uint16 => 2,
        DracoType::Int32 | DracoType::Uint32 | DracoType::Float32 => 4,
        DracoType::Int64 | DracoType::Uint64 | DracoType::Float64 => 8,
        _ => return None,
    })
}

/// One component of a Draco value as a float (integers as their value).
fn draco_value(ty: DracoType, b: &[u8]) -> f64 {
    let le = |n: usize| -> [u8; 8] {
        let mut a = [0u8; 8];
        a[..n].copy_from_slice(&b[..n]);
        a
    };
    match ty {
        DracoType::Int8 => f64::from(b[0] as i8),
        DracoType::Uint8 | DracoType::Bool => f64::from(b[0]),
        DracoType::Int16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
        DracoType::Uint16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
        DracoType::Int32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        DracoType::Uint32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        DracoType::Float32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        DracoType::Int64 => i64::from_le_bytes(le(8)) as f64,
        DracoType::Uint64 => u64::from_le_bytes(le(8)) as f64,
        DracoType::Float64 => f64::from_le_bytes(le(8)),
        _ => 0.0,
    }
}

/// The Draco integer type of the same width and signedness as a glTF component type.
fn same_type(draco: DracoType, gltf: DataType) -> bool {
    matches!(
        (draco, gltf),
        (DracoType::Int8, DataType::I8)
            | (DracoType::Uint8, DataType::U8)
            | (DracoType::Int16, DataType::I16)
            | (DracoType::Uint16, DataType::U16)
            | (DracoType::Uint32, DataType::U32)
            | (DracoType::Float32, DataType::F32)
    )
}

/// Writes `v` as one component of glTF type `ty`: floats as they are; integers rounded
/// and clamped to the type, a normalised integer target taking a float source in its
/// normalised range (`v · max`).
fn put(out: &mut Vec<u8>, ty: DataType, normalized: bool, source_float: bool, v: f64) {
    let int = |max: f64, min: f64| {
        let v = if normalized && source_float {
            v * max
        } else {
            v
        };
        v.round().clamp(min, max)
    };
    match ty {
        DataType::F32 => out.extend_from_slice(&(v as f32).to_le_bytes()),
        DataType::I8 => out.push(int(127.0, -128.0) as i8 as u8),
        DataType::U8 => out.push(int(255.0, 0.0) as u8),
        DataType::I16 => out.extend_from_slice(&(int(32767.0, -32768.0) as i16).to_le_bytes()),
        DataType::U16 => out.extend_from_slice(&(int(65535.0, 0.0) as u16).to_le_bytes()),
        DataType::U32 => {
            out.extend_from_slice(&(int(f64::from(u32::MAX), 0.0) as u32).to_le_bytes())
        }
    }
}

/// The values of Draco attribute `id`, point by point, packed as `accessor` declares
/// them.
fn attribute_bytes(
    mesh: &DracoMesh,
    id: u32,
    accessor: &gltf::Accessor<'_>,
    path: &str,
    name: &str,
) -> Result<Vec<u8>> {
    let here = || format!("{path}.attributes.{name}");
    let attribute: &PointAttribute = mesh.attribute_by_unique_id(id).ok_or_else(|| {
        invalid(
            &here(),
            format!("the Draco data has no attribute with id {id}"),
        )
    })?;
    let comps = multiplicity(accessor.dimensions());
    if usize::from(attribute.num_components()) != comps {
        return Err(invalid(
            &here(),
            format!(
                "the Draco attribute has {} components but accessors[{}] has {comps}",
                attribute.num_components(),
                accessor.index()
            ),
        ));
    }
    let ty = attribute.data_type();
    let Some(size) = draco_size(ty) else {
        return Err(invalid(
            &here(),
            format!("the Draco attribute's data type {ty:?} has no glTF counterpart"),
        ));
    };
    let stride = usize::try_from(attribute.byte_stride())
        .ok()
        .filter(|&s| s >= size * comps)
        .unwrap_or(size * comps);
    let data = attribute.buffer().data();
    let target = accessor.data_type();
    let normalized = accessor.normalized();
    let source_float = matches!(ty, DracoType::Float32 | DracoType::Float64);
    let elem = comps * comp_size(target);
    let points = mesh.num_points();
    let value_bytes = size * comps;
    let outside = |p: usize| {
        invalid(
            &here(),
            format!("the Draco data maps vertex {p} to a value it does not hold"),
        )
    };
    // The common case (what gltf-transform writes: dequantised floats into a float
    // accessor, or integers of the accessor's own type, one value a point in point order):
    // the values already are the accessor's packed bytes.
    if same_type(ty, target) && stride == value_bytes && attribute.is_mapping_identity() {
        let len = points * value_bytes;
        return match data.get(..len) {
            Some(bytes) => Ok(bytes.to_vec()),
            None => Err(outside(data.len() / value_bytes)),
        };
    }
    let mut out = Vec::with_capacity(points * elem);
    for p in 0..points {
        let value = attribute.mapped_index(PointIndex(p as u32)).0 as usize;
        let at = value
            .checked_mul(stride)
            .filter(|&s| s.saturating_add(value_bytes) <= data.len())
            .ok_or_else(|| outside(p))?;
        let bytes = &data[at..at + value_bytes];
        if same_type(ty, target) {
            out.extend_from_slice(bytes);
        } else {
            for c in 0..comps {
                let v = draco_value(ty, &bytes[c * size..]);
                put(&mut out, target, normalized, source_float, v);
            }
        }
    }
    Ok(out)
}

/// The decoded faces as the indices accessor's component type.
/// `accessor_vertices` is the primitive's vertex count, which every index stays below.
fn index_bytes(
    mesh: &DracoMesh,
    accessor: &gltf::Accessor<'_>,
    accessor_vertices: u64,
    path: &str,
) -> Result<Vec<u8>> {
    let ty = accessor.data_type();
    let max = match ty {
        DataType::U8 => u64::from(u8::MAX),
        DataType::U16 => u64::from(u16::MAX),
        DataType::U32 => u64::from(u32::MAX),
        other => {
            return Err(invalid(
                &format!("{path} (indices, accessors[{}])", accessor.index()),
                format!("indices must be unsigned integers, found {other:?}"),
            ));
        }
    };
    let points = accessor_vertices;
    // Every corner below the vertex count and the index type's maximum, checked before
    // any is written (the first offending one named, triangle by triangle).
    let bound = points.min(max.saturating_add(1));
    if let Some((f, i)) = mesh.faces().iter().enumerate().find_map(|(f, face)| {
        face.iter()
            .map(|c| u64::from(c.0))
            .find(|&i| i >= bound)
            .map(|i| (f, i))
    }) {
        return Err(invalid(
            path,
            format!(
                "decoded triangle {f} uses vertex {i}, outside the {points} vertices or the {ty:?} index type"
            ),
        ));
    }
    let corners = mesh.faces().iter().flatten().map(|c| c.0);
    Ok(match ty {
        DataType::U8 => corners.map(|i| i as u8).collect(),
        DataType::U16 => corners.flat_map(|i| (i as u16).to_le_bytes()).collect(),
        _ => corners.flat_map(u32::to_le_bytes).collect(),
    })
}
