//! Cameras (glTF perspective and orthographic projections) as node components.
//!
//! A camera looks along its node's −Z axis with +Y up (glTF's convention); its view
//! matrix is the inverse of the node's world matrix.

use glam::Mat4;
use glam::camera::rh::proj::directx;

/// A projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Perspective projection.
    Perspective {
        /// Vertical field of view in radians.
        yfov: f32,
        /// Width / height; `None`: use the viewport's.
        aspect_ratio: Option<f32>,
        /// Near plane distance (> 0).
        znear: f32,
        /// Far plane distance; `None`: infinite.
        zfar: Option<f32>,
    },
    /// Orthographic projection.
    Orthographic {
        /// Half the view's width.
        xmag: f32,
        /// Half the view's height.
        ymag: f32,
        /// Near plane distance.
        znear: f32,
        /// Far plane distance.
        zfar: f32,
    },
}

/// Component: a camera on a node.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// The camera's name.
    pub name: Option<String>,
    /// Its projection.
    pub projection: Projection,
}

impl Projection {
    /// The projection matrix for a right-handed view space into wgpu/Vulkan/D3D clip space
    /// (depth 0 at the near plane to 1 at the far plane). `viewport_aspect` is width /
    /// height and replaces a missing aspect ratio; an orthographic camera stretches `xmag`
    /// to the viewport so pixels stay square.
    pub fn matrix(&self, viewport_aspect: f32) -> Mat4 {
        match *self {
            Projection::Perspective {
                yfov,
                aspect_ratio,
                znear,
                zfar,
            } => {
                let aspect = aspect_ratio.unwrap_or(viewport_aspect);
                match zfar {
                    Some(f) => directx::perspective(yfov, aspect, znear, f),
                    None => directx::perspective_infinite(yfov, aspect, znear),
                }
            }
            Projection::Orthographic {
                xmag: _,
                ymag,
                znear,
                zfar,
            } => {
                let x = ymag * viewport_aspect;
                directx::orthographic(-x, x, -ymag, ymag, znear, zfar)
            }
        }
    }
}
