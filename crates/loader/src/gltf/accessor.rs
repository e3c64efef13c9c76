//! Reading accessors: strided and interleaved buffer views, sparse substitution,
//! normalized integers, and every component type, with each range checked before
//! anything is allocated.

use std::borrow::Cow;
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

use glam::Mat4;
use gltf::Accessor;
use gltf::accessor::{DataType, Dimensions};

use crate::error::{LoadError, Result};
use crate::gltf::document::Buffers;
use crate::options::Limits;
use crate::trust::Budget;

/// Reads accessors out of resolved buffers. What it decodes is checked against the
/// load's budget before it is allocated (the callers charge what they keep), and
/// [`Reader::shared_floats`] decodes an accessor once for the whole load.
pub struct Reader<'b, 'a> {
    buffers: &'b Buffers<'a>,
    limits: Limits,
    budget: &'b Budget,
    shared: RefCell<HashMap<usize, Rc<[f32]>>>,
    /// Accessors whose data was decoded from elsewhere (KHR_draco_mesh_compression), by
    /// index: read from here instead of their (absent) buffer view.
    decoded: &'b std::collections::BTreeMap<usize, Vec<u8>>,
}

/// No decoded accessors.
static NOTHING_DECODED: std::collections::BTreeMap<usize, Vec<u8>> =
    std::collections::BTreeMap::new();

/// `len` bytes at `start` of a sparse accessor's indices or values, bounds-checked.
fn sparse_slice(data: &[u8], start: u64, len: u64, what: impl FnOnce() -> String) -> Result<&[u8]> {
    let end = start.saturating_add(len);
    if end > data.len() as u64 {
        return Err(LoadError::OutOfBounds {
            what: what(),
            start,
            end,
            len: data.len() as u64,
        });
    }
    Ok(&data[start as usize..end as usize])
}

/// An accessor's elements, tightly packed (sparse values applied).
struct Packed<'b> {
    ty: DataType,
    normalized: bool,
    comps: usize,
    count: usize,
    bytes: Cow<'b, [u8]>,
}

/// The accessor's element type as glTF spells it (`SCALAR`, `VEC3`, `MAT4`), for messages.
fn dims(acc: &Accessor<'_>) -> &'static str {
    match acc.dimensions() {
        Dimensions::Scalar => "SCALAR",
        Dimensions::Vec2 => "VEC2",
        Dimensions::Vec3 => "VEC3",
        Dimensions::Vec4 => "VEC4",
        Dimensions::Mat2 => "MAT2",
        Dimensions::Mat3 => "MAT3",
        Dimensions::Mat4 => "MAT4",
    }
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
        Dimensions::Vec4 => 4,
        Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

/// Reads component `i` of an element as `f32`, applying glTF's normalization rules.
#[inline]
fn comp_f32(ty: DataType, normalized: bool, b: &[u8], i: usize) -> f32 {
    match ty {
        DataType::F32 => f32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]),
        DataType::U8 => {
            let v = b[i] as f32;
            if normalized { v / 255.0 } else { v }
        }
        DataType::I8 => {
            let v = b[i] as i8 as f32;
            if normalized { (v / 127.0).max(-1.0) } else { v }
        }
        DataType::U16 => {
            let v = u16::from_le_bytes([b[2 * i], b[2 * i + 1]]) as f32;
            if normalized { v / 65535.0 } else { v }
        }
        DataType::I16 => {
            let v = i16::from_le_bytes([b[2 * i], b[2 * i + 1]]) as f32;
            if normalized {
                (v / 32767.0).max(-1.0)
            } else {
                v
            }
        }
        DataType::U32 => {
            let v = u32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]);
            if normalized {
                (v as f64 / u32::MAX as f64) as f32
            } else {
                v as f32
            }
        }
    }
}

/// Reads component `i` of an element as an unsigned integer (`None` for floats and
/// signed types).
#[inline]
fn comp_u32(ty: DataType, b: &[u8], i: usize) -> Option<u32> {
    match ty {
        DataType::U8 => Some(b[i] as u32),
        DataType::U16 => Some(u16::from_le_bytes([b[2 * i], b[2 * i + 1]]) as u32),
        DataType::U32 => Some(u32::from_le_bytes([
            b[4 * i],
            b[4 * i + 1],
            b[4 * i + 2],
            b[4 * i + 3],
        ])),
        _ => None,
    }
}

impl<'b, 'a> Reader<'b, 'a> {
    /// A reader over resolved buffers, checking what it decodes against `budget`.
    pub fn new(buffers: &'b Buffers<'a>, limits: Limits, budget: &'b Budget) -> Self {
        Reader {
            buffers,
            limits,
            budget,
            shared: RefCell::new(HashMap::new()),
            decoded: &NOTHING_DECODED,
        }
    }

    /// The reader, reading the accessors in `decoded` (packed elements by accessor index,
    /// from a compression extension) from there.
    pub fn with_decoded(self, decoded: &'b std::collections::BTreeMap<usize, Vec<u8>>) -> Self {
        Reader { decoded, ..self }
    }

    /// Checks that `bytes` more for accessor `idx` fit in what is left of the budget.
    fn fits(&self, idx: usize, usage: &str, bytes: u64) -> Result<()> {
        self.budget
            .fits(|| format!("accessors[{idx}] ({usage})"), bytes)?;
        Ok(())
    }

    fn packed(&self, acc: &Accessor<'_>, usage: &str) -> Result<Packed<'b>> {
        let ty = acc.data_type();
        let dims = acc.dimensions();
        let comps = multiplicity(dims);
        let csize = comp_size(ty);
        if matches!(
            (dims, csize),
            (Dimensions::Mat2, 1) | (Dimensions::Mat3, 1 | 2)
        ) {
            return Err(LoadError::accessor(
                acc.index(),
                usage,
                "matrices of 8- or 16-bit components (with column padding) are not supported",
            ));
        }
        let elem = comps * csize;
        let mut bytes = match (self.decoded.get(&acc.index()), acc.view()) {
            (Some(decoded), _) => Cow::Borrowed(decoded.as_slice()),
            (None, Some(view)) => self.viewed(acc, &view, usage, elem)?,
            (None, None) => self.zeros(acc, usage, elem)?,
        };
        if let Some(sparse) = acc.sparse() {
            self.apply_sparse(acc, &sparse, usage, elem, &mut bytes)?;
        }
        Ok(Packed {
            ty,
            normalized: acc.normalized(),
            comps,
            count: acc.count(),
            bytes,
        })
    }

    /// The elements of an accessor with a buffer view, packed (borrowed when they are
    /// already, else copied out of the stride).
    fn viewed(
        &self,
        acc: &Accessor<'_>,
        view: &gltf::buffer::View<'_>,
        usage: &str,
        elem: usize,
    ) -> Result<Cow<'b, [u8]>> {
        let idx = acc.index();
        let count = acc.count();
        let data = self.buffers.view(view)?;
        let stride = view.stride().unwrap_or(elem);
        if stride < elem {
            return Err(LoadError::accessor(
                idx,
                usage,
                format!(
                    "bufferViews[{}].byteStride {stride} is smaller than one element ({elem} bytes)",
                    view.index()
                ),
            ));
        }
        let start = acc.offset() as u64;
        let span = if count == 0 {
            0
        } else {
            (stride as u64)
                .checked_mul(count as u64 - 1)
                .and_then(|s| s.checked_add(elem as u64))
                .unwrap_or(u64::MAX)
        };
        let end = start.saturating_add(span);
        if end > data.len() as u64 {
            return Err(LoadError::OutOfBounds {
                what: format!(
                    "accessors[{idx}] ({usage}) in bufferViews[{}]",
                    view.index()
                ),
                start,
                end,
                len: data.len() as u64,
            });
        }
        let data = &data[start as usize..end as usize];
        if stride == elem {
            return Ok(Cow::Borrowed(data));
        }
        let total = count * elem;
        self.fits(idx, usage, total as u64)?;
        let mut out = Vec::with_capacity(total);
        for i in 0..count {
            out.extend_from_slice(&data[i * stride..i * stride + elem]);
        }
        Ok(Cow::Owned(out))
    }

    /// The elements of an accessor without a buffer view: all zeros (then usually
    /// sparse). Nothing in the file backs the declared count, so it is bounded by the
    /// buffer limit and checked against the budget before it is allocated.
    fn zeros(&self, acc: &Accessor<'_>, usage: &str, elem: usize) -> Result<Cow<'b, [u8]>> {
        let idx = acc.index();
        let total = (acc.count() as u64).saturating_mul(elem as u64);
        if total > self.limits.max_buffer_bytes {
            return Err(LoadError::limit(
                format!("accessors[{idx}] ({usage}) without a buffer view"),
                total,
                self.limits.max_buffer_bytes,
                "bytes",
            ));
        }
        self.fits(idx, usage, total)?;
        Ok(Cow::Owned(vec![0; total as usize]))
    }

    /// Substitutes an accessor's sparse values into its packed elements.
    fn apply_sparse(
        &self,
        acc: &Accessor<'_>,
        sparse: &gltf::accessor::sparse::Sparse<'_>,
        usage: &str,
        elem: usize,
        bytes: &mut Cow<'b, [u8]>,
    ) -> Result<()> {
        let idx = acc.index();
        let count = acc.count();
        let n = sparse.count();
        if n > count {
            return Err(LoadError::accessor(
                idx,
                usage,
                format!("sparse.count {n} exceeds the accessor's count {count}"),
            ));
        }
        let iv = sparse.indices();
        let isize = match iv.index_type() {
            gltf::accessor::sparse::IndexType::U8 => 1,
            gltf::accessor::sparse::IndexType::U16 => 2,
            gltf::accessor::sparse::IndexType::U32 => 4,
        };
        let idata = self.buffers.view(&iv.view())?;
        let ib = sparse_slice(idata, iv.offset() as u64, n as u64 * isize as u64, || {
            format!("accessors[{idx}].sparse.indices")
        })?;
        let vv = sparse.values();
        let vdata = self.buffers.view(&vv.view())?;
        let vb = sparse_slice(vdata, vv.offset() as u64, n as u64 * elem as u64, || {
            format!("accessors[{idx}].sparse.values")
        })?;
        if matches!(bytes, Cow::Borrowed(_)) {
            self.fits(idx, usage, bytes.len() as u64)?;
        }
        let out = bytes.to_mut();
        for k in 0..n {
            let target = match isize {
                1 => ib[k] as usize,
                2 => u16::from_le_bytes([ib[2 * k], ib[2 * k + 1]]) as usize,
                _ => u32::from_le_bytes([ib[4 * k], ib[4 * k + 1], ib[4 * k + 2], ib[4 * k + 3]])
                    as usize,
            };
            if target >= count {
                return Err(LoadError::accessor(
                    idx,
                    usage,
                    format!(
                        "sparse index {target} (entry {k}) is out of range for {count} elements"
                    ),
                ));
            }
            out[target * elem..(target + 1) * elem].copy_from_slice(&vb[k * elem..(k + 1) * elem]);
        }
        Ok(())
    }

    /// Charges `bytes` of decoded data the load keeps (`what` names it in the error).
    pub fn charge_copy(&self, what: &str, bytes: u64) -> Result<()> {
        self.budget.charge(|| what.to_owned(), bytes)?;
        Ok(())
    }

    /// An accessor's elements as flat floats (`comps` per element), decoded once per
    /// accessor for the whole load and shared (4 000 animation samplers reading one input
    /// accessor decode it once). The decoded floats are charged to the budget once.
    pub fn shared_floats(
        &self,
        acc: &Accessor<'_>,
        usage: &str,
        comps: usize,
    ) -> Result<Rc<[f32]>> {
        if multiplicity(acc.dimensions()) != comps {
            return Err(LoadError::accessor(
                acc.index(),
                usage,
                format!(
                    "expected {comps} component(s) per element, found {}",
                    dims(acc)
                ),
            ));
        }
        if let Some(v) = self.shared.borrow().get(&acc.index()) {
            return Ok(v.clone());
        }
        let p = self.packed(acc, usage)?;
        let floats = (p.count as u64).saturating_mul(comps as u64);
        self.budget.charge_items(
            || format!("accessors[{}] ({usage})", acc.index()),
            floats,
            4,
        )?;
        let (ty, normalized) = (p.ty, p.normalized);
        let v: Rc<[f32]> = p
            .bytes
            .chunks_exact(comps * comp_size(ty))
            .flat_map(|e| (0..comps).map(move |i| comp_f32(ty, normalized, e, i)))
            .collect();
        self.shared.borrow_mut().insert(acc.index(), v.clone());
        Ok(v)
    }

    /// Reads an accessor of `N` components per element as floats (integers are
    /// normalized when the accessor says so).
    pub fn floats<const N: usize>(&self, acc: &Accessor<'_>, usage: &str) -> Result<Vec<[f32; N]>> {
        let p = self.packed(acc, usage)?;
        if p.comps != N {
            return Err(LoadError::accessor(
                acc.index(),
                usage,
                format!("expected {N} components per element, found {}", dims(acc)),
            ));
        }
        let elem = N * comp_size(p.ty);
        self.fits(acc.index(), usage, (p.count * size_of::<[u32; N]>()) as u64)?;
        let mut out = Vec::with_capacity(p.count);
        for e in p.bytes.chunks_exact(elem) {
            out.push(std::array::from_fn(|i| comp_f32(p.ty, p.normalized, e, i)));
        }
        Ok(out)
    }

    /// Like [`Reader::floats`], but also accepts fewer components, filling the rest from
    /// `fill` (e.g. RGB colours get alpha 1).
    pub fn floats_padded<const N: usize>(
        &self,
        acc: &Accessor<'_>,
        usage: &str,
        min: usize,
        fill: [f32; N],
    ) -> Result<Vec<[f32; N]>> {
        let p = self.packed(acc, usage)?;
        if p.comps < min || p.comps > N {
            return Err(LoadError::accessor(
                acc.index(),
                usage,
                format!(
                    "expected {min} to {N} components per element, found {}",
                    dims(acc)
                ),
            ));
        }
        let elem = p.comps * comp_size(p.ty);
        self.fits(acc.index(), usage, (p.count * size_of::<[f32; N]>()) as u64)?;
        let mut out = Vec::with_capacity(p.count);
        for e in p.bytes.chunks_exact(elem) {
            out.push(std::array::from_fn(|i| {
                if i < p.comps {
                    comp_f32(p.ty, p.normalized, e, i)
                } else {
                    fill[i]
                }
            }));
        }
        Ok(out)
    }

    /// Reads an accessor of unsigned integers with `N` components (indices, joints).
    pub fn uints<const N: usize>(&self, acc: &Accessor<'_>, usage: &str) -> Result<Vec<[u32; N]>> {
        let p = self.packed(acc, usage)?;
        if p.comps != N {
            return Err(LoadError::accessor(
                acc.index(),
                usage,
                format!("expected {N} components per element, found {}", dims(acc)),
            ));
        }
        if p.normalized || !matches!(p.ty, DataType::U8 | DataType::U16 | DataType::U32) {
            return Err(LoadError::accessor(
                acc.index(),
                usage,
                format!(
                    "expected unsigned integers, found {:?}{}",
                    p.ty,
                    if p.normalized { " (normalized)" } else { "" }
                ),
            ));
        }
        let elem = N * comp_size(p.ty);
        self.fits(acc.index(), usage, (p.count * size_of::<[u32; N]>()) as u64)?;
        let mut out = Vec::with_capacity(p.count);
        for e in p.bytes.chunks_exact(elem) {
            out.push(std::array::from_fn(|i| comp_u32(p.ty, e, i).unwrap_or(0)));
        }
        Ok(out)
    }

    /// Reads a scalar unsigned-integer accessor (vertex indices).
    pub fn indices(&self, acc: &Accessor<'_>, usage: &str) -> Result<Vec<u32>> {
        Ok(self
            .uints::<1>(acc, usage)?
            .into_iter()
            .map(|[i]| i)
            .collect())
    }

    /// Reads a scalar float accessor (animation times, morph weights).
    pub fn scalars(&self, acc: &Accessor<'_>, usage: &str) -> Result<Vec<f32>> {
        Ok(self
            .floats::<1>(acc, usage)?
            .into_iter()
            .map(|[v]| v)
            .collect())
    }

    /// Reads a MAT4 accessor (column-major).
    pub fn mat4s(&self, acc: &Accessor<'_>, usage: &str) -> Result<Vec<Mat4>> {
        if acc.dimensions() != Dimensions::Mat4 {
            return Err(LoadError::accessor(
                acc.index(),
                usage,
                format!("expected MAT4, found {}", dims(acc)),
            ));
        }
        Ok(self
            .floats::<16>(acc, usage)?
            .iter()
            .map(Mat4::from_cols_array)
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// glTF 2.0 §3.11 "Animations" / §3.6.2.5: int8 `max(c / 127, −1)`, uint8 `c / 255`,
    /// int16 `max(c / 32767, −1)`, uint16 `c / 65535`, at both ends and in between.
    #[test]
    fn normalized_components_decode_as_the_specification_says() {
        let i8s = [-128i8, -127, -1, 0, 64, 127].map(|c| c as u8);
        let want = [-1.0, -1.0, -1.0 / 127.0, 0.0, 64.0 / 127.0, 1.0];
        for (i, w) in want.iter().enumerate() {
            assert_eq!(comp_f32(DataType::I8, true, &i8s, i), *w);
        }
        let u8s = [0u8, 51, 255];
        for (i, w) in [0.0, 0.2, 1.0].iter().enumerate() {
            assert_eq!(comp_f32(DataType::U8, true, &u8s, i), *w);
        }
        let i16s: Vec<u8> = [-32768i16, -32767, 16384, 32767]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        for (i, w) in [-1.0, -1.0, 16384.0 / 32767.0, 1.0].iter().enumerate() {
            assert_eq!(comp_f32(DataType::I16, true, &i16s, i), *w);
        }
        let u16s: Vec<u8> = [0u16, 13107, 65535]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        for (i, w) in [0.0, 0.2, 1.0].iter().enumerate() {
            assert_eq!(comp_f32(DataType::U16, true, &u16s, i), *w);
        }
        // Not normalized: the integer as it is.
        assert_eq!(comp_f32(DataType::I8, false, &i8s, 0), -128.0);
        assert_eq!(comp_f32(DataType::U16, false, &u16s, 2), 65535.0);
    }
}
