//! The format-dispatching entry points: [`load`] (a path, by extension) and
//! [`load_bytes`] (bytes, by content).

use std::path::Path;

use crate::error::{LoadError, Result};
use crate::loaded::{Format, Loaded};
use crate::options::LoadOptions;

/// Loads a scene file, choosing the format by the file's extension: `.gltf` and `.glb`
/// (glTF 2.0), `.ron` (Armature's scene format, [`crate::ron`]), `.urdf` (robots,
/// `crate::urdf`, feature `urdf`; imported with `UrdfOptions::for_load(opts)`: these
/// options' limits, trust rules and package folders) and the mesh files `.stl`, `.obj`
/// and `.dae` (feature `mesh-files`, on with `urdf`: one node drawing the file's mesh; COLLADA honours its
/// `<up_axis>` and `<unit>`, see `crate::meshes`), and `.xacro` (feature `urdf`:
/// expanded as ROS xacro does with [`LoadOptions::xacro_args`], see `crate::xacro`,
/// then imported as URDF). The
/// extension is case-insensitive; any other is [`LoadError::UnsupportedFormat`].
///
/// External files the scene names resolve relative to the file's folder (see
/// [`base_folder`](crate::base_folder)), under the trust rules of [`LoadOptions`].
///
/// Every error names the file: a problem whose message does not is
/// [`LoadError::InFile`] ([`LoadError::cause`] is the problem itself).
pub fn load(path: impl AsRef<Path>, opts: &LoadOptions) -> Result<Loaded> {
    let path = path.as_ref();
    load_by_extension(path, opts).map_err(|e| e.in_file(path))
}

fn load_by_extension(path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    load_format(path, opts).and_then(finite_worlds)
}

/// The loaded scene when every world matrix is finite; else the error naming the node
/// where the product of its (finite) locals overflows `f32` (a scale of 3e38 under a
/// scale of 10): finite in, finite out.
fn finite_worlds(loaded: Loaded) -> Result<Loaded> {
    let scene = &loaded.scene;
    let Some(bad) = scene
        .frame()
        .world_matrices()
        .iter()
        .position(|w| !w.is_finite())
    else {
        return Ok(loaded);
    };
    let Some(id) = scene.frame().ids().nth(bad) else {
        return Ok(loaded);
    };
    let source = scene.world(id).err();
    let culprit = match &source {
        Some(armature_scenegraph::SceneError::InvalidTransform { node: Some(n), .. }) => *n,
        _ => id,
    };
    let node = loaded
        .nodes
        .index_of(culprit)
        .or_else(|| loaded.nodes.index_of(id))
        .unwrap_or(0);
    Err(LoadError::InvalidTransform {
        node,
        reason: "its transforms are finite, but its world matrix (their product with its ancestors') overflows".to_owned(),
        source,
    })
}

fn load_format(path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    if path.is_dir() {
        return Err(LoadError::IsAFolder {
            path: path.to_owned(),
        });
    }
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    #[cfg(feature = "urdf")]
    if ext.eq_ignore_ascii_case("xacro") {
        return crate::xacro::load(path, opts);
    }
    #[cfg(feature = "mjcf")]
    if ext.eq_ignore_ascii_case("xml") {
        return load_xml(path, opts);
    }
    let format = Format::from_extension(ext).ok_or_else(|| LoadError::UnsupportedFormat {
        extension: ext.to_owned(),
    })?;
    match format {
        Format::Gltf | Format::Glb => crate::gltf::load(path, opts),
        Format::Ron => crate::ron::load(path, opts),
        #[cfg(feature = "urdf")]
        Format::Urdf => crate::urdf::load(path, &crate::urdf::UrdfOptions::for_load(opts))
            .map(crate::urdf::Imported::into_loaded)
            .map_err(Into::into),
        #[cfg(not(feature = "urdf"))]
        Format::Urdf => Err(LoadError::UnsupportedFormat {
            extension: "urdf (built without the `urdf` feature)".to_owned(),
        }),
        #[cfg(feature = "mesh-files")]
        Format::Stl | Format::Obj | Format::Collada => {
            let mesh = crate::meshes::MeshFormat::from_extension(ext).ok_or_else(|| {
                LoadError::UnsupportedFormat {
                    extension: ext.to_owned(),
                }
            })?;
            crate::meshes::load_standalone(path, mesh, opts)
        }
        #[cfg(not(feature = "mesh-files"))]
        Format::Stl | Format::Obj | Format::Collada => Err(LoadError::UnsupportedFormat {
            extension: format!("{ext} (built without the `mesh-files` feature)"),
        }),
        #[cfg(feature = "mjcf")]
        Format::Mjcf => crate::mjcf::load(path, opts),
        #[cfg(not(feature = "mjcf"))]
        Format::Mjcf => Err(LoadError::UnsupportedFormat {
            extension: format!("{ext} (built without the `mjcf` feature)"),
        }),
    }
}

/// A `.xml` file, by its root element: `<mujoco>` is MJCF, `<robot>` URDF.
#[cfg(feature = "mjcf")]
fn load_xml(path: &Path, opts: &LoadOptions) -> Result<Loaded> {
    use std::io::Read as _;
    let mut head = Vec::with_capacity(4096);
    std::fs::File::open(path)
        .and_then(|f| f.take(64 << 10).read_to_end(&mut head))
        .map_err(|e| LoadError::io(path, e))?;
    match crate::mjcf::root_element(&head).as_deref() {
        Some("mujoco") => crate::mjcf::load(path, opts),
        Some("robot") => crate::urdf::load(path, &crate::urdf::UrdfOptions::for_load(opts))
            .map(crate::urdf::Imported::into_loaded)
            .map_err(Into::into),
        root => Err(LoadError::UnsupportedFormat {
            extension: match root {
                Some(r) => format!(
                    "xml with the root element <{r}> (a .xml file loads as MJCF when its root is <mujoco>, as URDF when it is <robot>)"
                ),
                None => "xml without a root element".to_owned(),
            },
        }),
    }
}

/// Loads a scene from bytes, recognising the format by its content (binary glTF magic,
/// or a JSON object for glTF).
///
/// External files the scene names resolve against [`LoadOptions::root`]; without one,
/// a file naming external files fails with [`LoadError::NoBaseFolder`] (data URIs and
/// `.glb` chunks need no folder).
///
/// Never panics, whatever the bytes: every problem is a [`LoadError`].
pub fn load_bytes(bytes: &[u8], opts: &LoadOptions) -> Result<Loaded> {
    let format = sniff(bytes).ok_or_else(|| LoadError::NotGltf {
        reason: describe_start(bytes),
    })?;
    load_bytes_as(bytes, format, opts.root.as_deref(), opts)
}

/// Loads bytes of a known format. `base` is the folder relative URIs resolve against.
/// A scene whose world matrices overflow is refused, naming the node.
pub fn load_bytes_as(
    bytes: &[u8],
    format: Format,
    base: Option<&Path>,
    opts: &LoadOptions,
) -> Result<Loaded> {
    load_bytes_format(bytes, format, base, opts).and_then(finite_worlds)
}

fn load_bytes_format(
    bytes: &[u8],
    format: Format,
    base: Option<&Path>,
    opts: &LoadOptions,
) -> Result<Loaded> {
    match format {
        Format::Gltf | Format::Glb => crate::gltf::load_from_slice(bytes, base, opts),
        Format::Ron => crate::ron::from_bytes(bytes, base, opts),
        #[cfg(feature = "urdf")]
        Format::Urdf => {
            crate::urdf::from_bytes(bytes, base, &crate::urdf::UrdfOptions::for_load(opts))
                .map(crate::urdf::Imported::into_loaded)
                .map_err(Into::into)
        }
        #[cfg(not(feature = "urdf"))]
        Format::Urdf => Err(LoadError::UnsupportedFormat {
            extension: "urdf (built without the `urdf` feature)".to_owned(),
        }),
        Format::Stl | Format::Obj | Format::Collada => Err(LoadError::UnsupportedFormat {
            extension: format!(
                "{format} from bytes (mesh files open from their path: load(\"part.dae\"))"
            ),
        }),
        #[cfg(feature = "mjcf")]
        Format::Mjcf => {
            let text = std::str::from_utf8(bytes).map_err(|e| crate::mjcf::MjcfError::Invalid {
                file: "<bytes>".into(),
                line: 0,
                element: "the file".into(),
                message: format!("not UTF-8 text: {e}"),
            })?;
            let mut o = opts.clone();
            if o.root.is_none() {
                o.root = base.map(Path::to_owned);
            }
            crate::mjcf::from_str(text, base, &o)
        }
        #[cfg(not(feature = "mjcf"))]
        Format::Mjcf => Err(LoadError::UnsupportedFormat {
            extension: "mjcf (built without the `mjcf` feature)".to_owned(),
        }),
    }
}

/// The format of some bytes, judged by their start.
pub fn sniff(bytes: &[u8]) -> Option<Format> {
    if crate::gltf::glb::is_glb(bytes) {
        return Some(Format::Glb);
    }
    let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match body.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{') => Some(Format::Gltf),
        #[cfg(feature = "mjcf")]
        Some(b'<') if crate::mjcf::is_mjcf(body) => Some(Format::Mjcf),
        _ => None,
    }
}

fn describe_start(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "the data is empty".into();
    }
    let head = &bytes[..bytes.len().min(4)];
    format!(
        "it starts with the bytes {head:02X?}: neither the binary magic \"glTF\" nor a JSON object"
    )
}
