//! Importing a glTF document: container detection, JSON parsing with positions,
//! schema validation, version and extension checks, and buffer resolution under the
//! trust rules and size limits.
//!
//! `gltf::import` is deliberately not used: it reads any path a file names. Buffers and
//! images are resolved here instead, through [`Resolver`].

use std::borrow::Cow;

use gltf::Document;
use gltf::json::validation;

use crate::error::{LoadError, Result};
use crate::gltf::extensions::{self, Support};
use crate::gltf::glb;
use crate::gltf::meshopt;
use crate::gltf::uri::Resolver;

/// A parsed and validated document with its binary chunk.
pub(crate) struct Imported<'a> {
    /// The validated document.
    pub document: Document,
    /// The `.glb` BIN chunk, if any.
    pub bin: Option<&'a [u8]>,
    /// `true` when the bytes were a `.glb` container.
    pub is_glb: bool,
}

/// Parses `.gltf` JSON or a `.glb` container and validates the document.
pub(crate) fn parse<'a>(bytes: &'a [u8], warnings: &mut Vec<String>) -> Result<Imported<'a>> {
    let (json, bin, is_glb) = if glb::is_glb(bytes) {
        let g = glb::parse(bytes)?;
        (g.json, g.bin, true)
    } else {
        let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        match body.iter().find(|b| !b.is_ascii_whitespace()) {
            Some(b'{') => {}
            Some(_) => {
                let what = if bytes.len() >= 4 {
                    format!("{:02X?}", &bytes[..4])
                } else {
                    format!("{bytes:02X?}")
                };
                return Err(LoadError::NotGltf {
                    reason: format!(
                        "it starts with the bytes {what}: neither the binary magic \"glTF\" nor a JSON object"
                    ),
                });
            }
            None => {
                return Err(LoadError::NotGltf {
                    reason: "the file is empty".into(),
                });
            }
        }
        (body, None, false)
    };
    let mut root = match gltf::json::Root::from_slice(json) {
        Ok(root) => root,
        // Only a parse that failed for want of a `node` pays for looking for channels
        // without a target node (serde stops at the first error in the text, so any other
        // problem lies after that channel).
        Err(e) => match missing_node(&e)
            .then(|| without_targetless_channels(json, warnings))
            .flatten()
        {
            Some(reparsed) => reparsed?,
            None => return Err(json_error(&e)),
        },
    };
    check_version(&root.asset.version)?;
    for ext in &root.extensions_required {
        if let Support::NotRead(why) = extensions::support(ext) {
            return Err(LoadError::UnsupportedExtension {
                extension: ext.clone(),
                reason: why.to_owned(),
            });
        }
    }
    for ext in &root.extensions_used {
        if let Support::NotRead(why) = extensions::support(ext) {
            warnings.push(format!(
                "extension {ext} is used by the file but not read ({why}); its data is ignored"
            ));
        }
    }
    crate::gltf::codecs::use_extension_sources(&mut root)?;
    precheck(&root)?;
    let mut errors = Vec::new();
    {
        use gltf::json::validation::Validate;
        root.validate(&root, gltf::json::Path::new, &mut |path, error| {
            errors.push((path(), error))
        });
    }
    // What the gltf crate refuses of the compression extensions this build reads.
    crate::gltf::codecs::drop_inapplicable(&root, &mut errors);
    // POSITION accessors must declare min/max, but many exporters omit them and nothing
    // here needs them (bounds are computed from the data): a warning, not an error.
    errors.retain(|(path, error)| {
        let p = path.as_str();
        // The gltf crate refuses every required extension it has no feature for
        // (KHR_mesh_quantization among them); which ones Armature reads was decided
        // above, from its own table.
        if p.starts_with("extensionsRequired[") && *error == validation::Error::Unsupported {
            return false;
        }
        let lenient = *error == validation::Error::Missing && (p.ends_with("\"POSITION\"].min") || p.ends_with("\"POSITION\"].max"));
        if lenient {
            warnings.push(format!("{p} is missing (required by glTF for POSITION accessors); bounds are computed from the data"));
        }
        !lenient
    });
    if !errors.is_empty() {
        return Err(validation_error(gltf::Error::Validation(errors)));
    }
    let document = Document::from_json_without_validation(root);
    Ok(Imported {
        document,
        bin,
        is_glb,
    })
}

/// Index checks the `gltf` crate's validation lacks: its POSITION hook indexes the
/// accessor array without checking (it would panic), and it does not check animation
/// channel targets, camera objects or image sources (its accessors would panic later).
/// All found by fuzzing.
fn precheck(root: &gltf::json::Root) -> Result<()> {
    let accessors = root.accessors.len();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= accessors {
                    let name = match semantic {
                        validation::Checked::Valid(s) => s.to_string(),
                        validation::Checked::Invalid => "?".to_owned(),
                    };
                    return Err(LoadError::IndexOutOfRange {
                        path: format!("meshes[{m}].primitives[{p}].attributes[\"{name}\"]"),
                    });
                }
            }
        }
    }
    // Nor that a camera's object matches its type, nor an image's source.
    for (i, cam) in root.cameras.iter().enumerate() {
        use gltf::json::camera::Type;
        let ok = match cam.type_ {
            validation::Checked::Valid(Type::Perspective) => cam.perspective.is_some(),
            validation::Checked::Valid(Type::Orthographic) => cam.orthographic.is_some(),
            validation::Checked::Invalid => true, // reported by the validation
        };
        if !ok {
            return Err(LoadError::Invalid {
                path: format!("cameras[{i}]"),
                problem: "the object named by \"type\" is missing".into(),
            });
        }
    }
    for (i, img) in root.images.iter().enumerate() {
        let problem = match (&img.uri, &img.buffer_view, &img.mime_type) {
            (Some(_), None, _) | (None, Some(_), Some(_)) => continue,
            (None, None, _) => "an image needs a uri or a bufferView",
            (Some(_), Some(_), _) => "an image has either a uri or a bufferView, not both",
            (None, Some(_), None) => "an image in a bufferView needs a mimeType",
        };
        return Err(LoadError::Invalid {
            path: format!("images[{i}]"),
            problem: problem.into(),
        });
    }
    // The gltf crate validates animation samplers but not channel targets.
    for (a, anim) in root.animations.iter().enumerate() {
        for (c, ch) in anim.channels.iter().enumerate() {
            if ch.target.node.value() >= root.nodes.len() {
                return Err(LoadError::IndexOutOfRange {
                    path: format!("animations[{a}].channels[{c}].target.node"),
                });
            }
            if matches!(ch.target.path, validation::Checked::Invalid) {
                return Err(LoadError::Invalid {
                    path: format!("animations[{a}].channels[{c}].target.path"),
                    problem: "must be translation, rotation, scale or weights".into(),
                });
            }
        }
    }
    Ok(())
}

/// The key under which [`parse`], when it removes channels without a target node,
/// records in an animation's `extras` the file indices of the channels it removed from
/// that animation (a JSON array of integers, increasing), so that later messages can name
/// channels by their index in the file ([`file_channel_index`]). The animation's own
/// `extras`, which the loader does not read, are replaced.
pub(crate) const DROPPED_CHANNELS_KEY: &str = "armature:dropped_channels";

/// The fallback for a document the `gltf` crate refused: glTF 2.0 makes an animation
/// channel's `target.node` optional (an extension may define the target), the `gltf`
/// crate requires it. When the JSON has channels whose `target` has no `node`, they are
/// removed (one warning each, naming the animation and the channel's index in the file),
/// the document is parsed again and `Some` of that result is returned; `None` when the
/// JSON has no such channel (or is not JSON at all), so the caller returns its original
/// error. Animations keep their indices, even one left without channels; the removed
/// channels' indices are recorded under [`DROPPED_CHANNELS_KEY`].
fn without_targetless_channels(
    json: &[u8],
    warnings: &mut Vec<String>,
) -> Option<Result<gltf::json::Root>> {
    use serde_json::Value;
    let mut value: Value = serde_json::from_slice(json).ok()?;
    let animations = value.get_mut("animations")?.as_array_mut()?;
    let mut dropped_warnings = Vec::new();
    for (a, anim) in animations.iter_mut().enumerate() {
        let Some(anim) = anim.as_object_mut() else {
            continue;
        };
        let name = match anim.get("name").and_then(Value::as_str) {
            Some(n) => format!("{n:?}"),
            None => "unnamed".to_owned(),
        };
        let Some(channels) = anim.get_mut("channels").and_then(Value::as_array_mut) else {
            continue;
        };
        let targetless = |ch: &Value| {
            ch.get("target")
                .and_then(Value::as_object)
                .is_some_and(|t| !t.contains_key("node"))
        };
        let dropped: Vec<usize> = (0..channels.len())
            .filter(|&c| targetless(&channels[c]))
            .collect();
        if dropped.is_empty() {
            continue;
        }
        channels.retain(|ch| !targetless(ch));
        for &c in &dropped {
            dropped_warnings.push(format!(
                "animation {a} ({name}): channel {c} has no target node; ignored"
            ));
        }
        anim.insert(
            "extras".to_owned(),
            serde_json::json!({ DROPPED_CHANNELS_KEY: dropped }),
        );
    }
    if dropped_warnings.is_empty() {
        return None;
    }
    let count = dropped_warnings.len();
    warnings.extend(dropped_warnings);
    // Serialising a `Value` cannot fail (its keys are strings).
    let bytes = serde_json::to_vec(&value).ok()?;
    Some(gltf::json::Root::from_slice(&bytes).map_err(|e| {
        // The re-serialised text has other lines and columns than the file's.
        let message = match json_error(&e) {
            LoadError::Json { message, .. } => message,
            other => return other,
        };
        LoadError::Invalid {
            path: "(document)".into(),
            problem: format!(
                "{message} (found after ignoring {count} animation channel(s) without a target node, so the file's line is not known)"
            ),
        }
    }))
}

/// `true` for serde's error for an object without a `node` field.
fn missing_node(e: &serde_json::Error) -> bool {
    e.classify() == serde_json::error::Category::Data
        && e.to_string().starts_with("missing field `node`")
}

/// The file's index of channel `index` of an animation, given the animation's `extras`
/// (where [`parse`] records the channels without a target node it removed): `index` itself
/// for an animation nothing was removed from.
pub(crate) fn file_channel_index(extras: &gltf::json::Extras, index: usize) -> usize {
    let Some(raw) = extras else {
        return index;
    };
    // Cheap for the usual extras, which do not name the key.
    if !raw.get().contains(DROPPED_CHANNELS_KEY) {
        return index;
    }
    let Ok(serde_json::Value::Object(map)) = serde_json::from_str(raw.get()) else {
        return index;
    };
    let Some(dropped) = map.get(DROPPED_CHANNELS_KEY).and_then(|d| d.as_array()) else {
        return index;
    };
    // `dropped` is increasing: each removed channel at or before the running file index
    // moves it one further.
    let mut file = index;
    for d in dropped.iter().filter_map(serde_json::Value::as_u64) {
        if d as usize <= file {
            file += 1;
        }
    }
    file
}

fn check_version(version: &str) -> Result<()> {
    let major = version.split('.').next().unwrap_or("");
    if major == "2" {
        Ok(())
    } else {
        Err(LoadError::UnsupportedVersion {
            version: version.to_owned(),
        })
    }
}

fn json_error(e: &serde_json::Error) -> LoadError {
    use serde_json::error::Category;
    let message = e.to_string();
    // serde_json appends " at line L column C"; the variant carries them separately.
    let message = match message.rfind(" at line ") {
        Some(i) => message[..i].to_owned(),
        None => message,
    };
    // Only the root object has an `asset` field.
    if e.classify() == Category::Data && message.contains("missing field `asset`") {
        return LoadError::NotGltf {
            reason: "it is JSON but has no \"asset\" object, which every glTF file has".into(),
        };
    }
    LoadError::Json {
        line: e.line(),
        column: e.column(),
        message,
    }
}

fn validation_error(e: gltf::Error) -> LoadError {
    match e {
        gltf::Error::Validation(list) => {
            let Some((path, err)) = list.into_iter().next() else {
                return LoadError::Invalid {
                    path: "(document)".into(),
                    problem: "validation failed".into(),
                };
            };
            let path = path.to_string();
            match err {
                validation::Error::IndexOutOfBounds => LoadError::IndexOutOfRange { path },
                validation::Error::Missing => LoadError::Invalid {
                    path,
                    problem: "a required property is missing".into(),
                },
                validation::Error::Invalid => LoadError::Invalid {
                    path,
                    problem: "the value is not allowed here".into(),
                },
                validation::Error::Oversize => LoadError::Invalid {
                    path,
                    problem: "the value is too large for this machine".into(),
                },
                validation::Error::Unsupported => LoadError::Invalid {
                    path,
                    problem: "not supported".into(),
                },
            }
        }
        other => LoadError::Invalid {
            path: "(document)".into(),
            problem: other.to_string(),
        },
    }
}

/// The data of every buffer, each exactly `byteLength` bytes long (a meshopt fallback
/// buffer: empty, never read), and the decoded data of the compressed buffer views.
pub struct Buffers<'a> {
    data: Vec<Cow<'a, [u8]>>,
    /// Which buffers are meshopt fallbacks (no data to read).
    fallback: Vec<bool>,
    /// EXT_meshopt_compression views by view index, decoded: the views' words (4-byte
    /// aligned for the filters), one after another in one allocation, ...
    decoded: Vec<u32>,
    /// ... and, by view index, where each decoded view's words start in it and its
    /// `byteLength` (`None` for a view that is not decoded; empty without any).
    decoded_at: Vec<Option<(usize, usize)>>,
}

impl<'a> Buffers<'a> {
    /// Loads every buffer: the `.glb` BIN chunk, data URIs, external files. Sizes are
    /// checked against the limits before anything is read or decoded, and the data
    /// present must cover `byteLength`.
    pub fn resolve(doc: &Document, bin: Option<&'a [u8]>, resolver: &Resolver<'_>) -> Result<Self> {
        let limits = &resolver.options.limits;
        let mut total = 0u64;
        for b in doc.buffers() {
            let len = b.length() as u64;
            if len > limits.max_buffer_bytes {
                return Err(LoadError::limit(
                    format!("buffer {}", b.index()),
                    len,
                    limits.max_buffer_bytes,
                    "bytes",
                ));
            }
            total = total.saturating_add(len);
        }
        if total > limits.max_total_buffer_bytes {
            return Err(LoadError::limit(
                "the buffers together",
                total,
                limits.max_total_buffer_bytes,
                "bytes",
            ));
        }
        let mut data = Vec::with_capacity(doc.buffers().len());
        let mut fallback = Vec::with_capacity(doc.buffers().len());
        for b in doc.buffers() {
            let declared = b.length() as u64;
            let is_fallback = meshopt::is_fallback(&b);
            fallback.push(is_fallback);
            if is_fallback
                && matches!(b.source(), gltf::buffer::Source::Bin)
                && (bin.is_none() || b.index() != 0)
            {
                // A meshopt fallback with no data: its views are decoded, never read.
                data.push(Cow::Borrowed(&[][..]));
                continue;
            }
            let bytes: Cow<'a, [u8]> = match b.source() {
                gltf::buffer::Source::Bin => {
                    match bin {
                        Some(bin) if b.index() == 0 => Cow::Borrowed(bin),
                        Some(_) => {
                            return Err(LoadError::Invalid {
                            path: format!("buffers[{}]", b.index()),
                            problem: "only buffer 0 may refer to the .glb BIN chunk; this one has no uri".into(),
                        });
                        }
                        None => {
                            return Err(LoadError::BufferTooShort {
                                buffer: b.index(),
                                declared,
                                available: 0,
                            });
                        }
                    }
                }
                gltf::buffer::Source::Uri(uri) => {
                    let max = limits.max_file_bytes;
                    let what = format!("buffer {}", b.index());
                    Cow::Owned(resolver.read(uri, max, &what)?)
                }
            };
            if (bytes.len() as u64) < declared {
                return Err(LoadError::BufferTooShort {
                    buffer: b.index(),
                    declared,
                    available: bytes.len() as u64,
                });
            }
            let bytes = match bytes {
                Cow::Borrowed(s) => Cow::Borrowed(&s[..declared as usize]),
                Cow::Owned(mut v) => {
                    v.truncate(declared as usize);
                    Cow::Owned(v)
                }
            };
            data.push(bytes);
        }
        let mut buffers = Buffers {
            data,
            fallback,
            decoded: Vec::new(),
            decoded_at: Vec::new(),
        };
        buffers.decode_meshopt(doc, resolver)?;
        Ok(buffers)
    }

    /// Decodes every EXT_meshopt_compression view, each checked against the limits and
    /// charged to the budget before it is allocated. (Without the `meshopt` feature the
    /// views are read from their buffer, which then must hold real data: a fallback
    /// buffer without any refuses them in [`Buffers::view`].)
    ///
    /// The checks run first, view by view in document order, up to the first that fails;
    /// then the views before it are decoded straight into one allocation (no zeroing, no
    /// copy), in parallel on rayon's current pool when there is enough to decode, and the
    /// first decoding error in view order is returned before the check error: the serial
    /// result either way (`meshopt::decode_all`).
    fn decode_meshopt(&mut self, doc: &Document, resolver: &Resolver<'_>) -> Result<()> {
        let mut jobs = Vec::new();
        let mut check_failed = None;
        for view in doc.views() {
            match self.check_meshopt(&view, resolver) {
                Ok(Some(job)) => jobs.push(job),
                Ok(None) => {}
                Err(e) => {
                    check_failed = Some(e);
                    break;
                }
            }
        }
        if !jobs.is_empty() {
            #[cfg(feature = "meshopt")]
            {
                let (words, at) = meshopt::decode_all(&jobs, |c| {
                    let source = &self.data[c.buffer];
                    &source[c.offset as usize..(c.offset + c.length) as usize]
                })?;
                self.decoded = words;
                self.decoded_at = vec![None; doc.views().len()];
                for ((view, _), place) in jobs.iter().zip(at) {
                    self.decoded_at[*view] = Some(place);
                }
            }
        }
        check_failed.map_or(Ok(()), Err)
    }

    /// The checks of one view before it is decoded: its extension, its decoded size
    /// against its `byteLength`, the limits and the budget (charged), its compressed range
    /// against its buffer. `None` for a view that is not compressed, or when this build
    /// has no decoder.
    fn check_meshopt(
        &self,
        view: &gltf::buffer::View<'_>,
        resolver: &Resolver<'_>,
    ) -> Result<Option<(usize, meshopt::Compressed)>> {
        let Some(c) = meshopt::parse(view, self.data.len())? else {
            return Ok(None);
        };
        let i = view.index();
        let decoded = c.decoded_len();
        if decoded != view.length() as u64 {
            return Err(LoadError::Meshopt {
                view: i,
                reason: format!(
                    "count × byteStride is {} × {} = {decoded} bytes, but the view's byteLength is {}",
                    c.count,
                    c.stride,
                    view.length()
                ),
            });
        }
        if !cfg!(feature = "meshopt") {
            return Ok(None);
        }
        let limits = &resolver.options.limits;
        if decoded > limits.max_buffer_bytes {
            return Err(LoadError::limit(
                format!(
                    "bufferViews[{i}] decoded ({meshopt_name})",
                    meshopt_name = meshopt::NAME
                ),
                decoded,
                limits.max_buffer_bytes,
                "bytes",
            ));
        }
        resolver.session.budget.charge(
            || format!("bufferViews[{i}] decoded ({})", meshopt::NAME),
            decoded,
        )?;
        let buffer = self.data.get(c.buffer).map(|d| &**d).unwrap_or(&[]);
        let end = c.offset.saturating_add(c.length);
        if end > buffer.len() as u64 {
            return Err(LoadError::OutOfBounds {
                what: format!("bufferViews[{i}].extensions.{}", meshopt::NAME),
                start: c.offset,
                end,
                len: buffer.len() as u64,
            });
        }
        Ok(Some((i, c)))
    }

    /// `true` when buffer view `index` was stored EXT_meshopt_compression-compressed
    /// and decoded.
    pub fn is_decoded(&self, index: usize) -> bool {
        self.decoded_at.get(index).is_some_and(Option::is_some)
    }

    /// The bytes of a buffer view, checked against its buffer.
    pub fn view(&self, view: &gltf::buffer::View<'_>) -> Result<&[u8]> {
        if let Some(&Some((start, len))) = self.decoded_at.get(view.index()) {
            let bytes: &[u8] = bytemuck::cast_slice(&self.decoded[start..]);
            return Ok(&bytes[..len.min(bytes.len())]);
        }
        if self
            .fallback
            .get(view.buffer().index())
            .copied()
            .unwrap_or(false)
            && self
                .data
                .get(view.buffer().index())
                .is_some_and(|d| d.is_empty())
        {
            return Err(LoadError::Meshopt {
                view: view.index(),
                reason: format!(
                    "its data lies in buffers[{}], a fallback buffer without data, and {}",
                    view.buffer().index(),
                    if cfg!(feature = "meshopt") {
                        "the view is not compressed"
                    } else {
                        "this build has no meshopt decoder (the `meshopt` cargo feature is off)"
                    }
                ),
            });
        }
        let buffer = self
            .data
            .get(view.buffer().index())
            .map(|c| &**c)
            .unwrap_or(&[]);
        let start = view.offset() as u64;
        let end = start.saturating_add(view.length() as u64);
        if end > buffer.len() as u64 {
            return Err(LoadError::OutOfBounds {
                what: format!("bufferViews[{}]", view.index()),
                start,
                end,
                len: buffer.len() as u64,
            });
        }
        Ok(&buffer[start as usize..end as usize])
    }
}
