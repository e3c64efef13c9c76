//! Cameras: glTF perspective and orthographic projections as [`Camera`] components.

use armature_scenegraph::camera::ProjectionError;
use armature_scenegraph::{Camera, Projection};

/// Converts a glTF camera; `Err` when its parameters break a rule of
/// [`Projection::validate`] (the caller reports it as a warning and leaves the node
/// without a camera).
pub fn convert(c: &gltf::Camera<'_>) -> Result<Camera, ProjectionError> {
    let projection = match c.projection() {
        gltf::camera::Projection::Perspective(p) => Projection::Perspective {
            yfov: p.yfov(),
            aspect_ratio: p.aspect_ratio(),
            znear: p.znear(),
            zfar: p.zfar(),
        },
        gltf::camera::Projection::Orthographic(o) => Projection::Orthographic {
            xmag: o.xmag(),
            ymag: o.ymag(),
            znear: o.znear(),
            zfar: o.zfar(),
        },
    };
    projection.validate()?;
    Ok(Camera {
        name: c.name().map(str::to_owned),
        projection,
    })
}
