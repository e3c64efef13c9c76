//! Cameras: glTF perspective and orthographic projections as [`Camera`] components.

use armature_scenegraph::{Camera, Projection};

/// Converts a glTF camera; `Err` with a reason when its parameters are unusable (the
/// caller reports it as a warning and leaves the node without a camera).
pub fn convert(c: &gltf::Camera<'_>) -> Result<Camera, String> {
    let projection = match c.projection() {
        gltf::camera::Projection::Perspective(p) => {
            let (yfov, znear) = (p.yfov(), p.znear());
            if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                return Err(format!("yfov {yfov} is not between 0 and π"));
            }
            if !positive(znear) {
                return Err(format!("znear {znear} must be positive"));
            }
            if let Some(f) = p.zfar().filter(|&f| !positive(f - znear)) {
                return Err(format!("zfar {f} must be greater than znear {znear}"));
            }
            if let Some(a) = p.aspect_ratio().filter(|&a| !positive(a)) {
                return Err(format!("aspectRatio {a} must be positive"));
            }
            Projection::Perspective {
                yfov,
                aspect_ratio: p.aspect_ratio(),
                znear,
                zfar: p.zfar(),
            }
        }
        gltf::camera::Projection::Orthographic(o) => {
            let (xmag, ymag, znear, zfar) = (o.xmag(), o.ymag(), o.znear(), o.zfar());
            if !(xmag.is_finite() && ymag.is_finite() && xmag != 0.0 && ymag != 0.0) {
                return Err(format!(
                    "xmag {xmag} and ymag {ymag} must be finite and non-zero"
                ));
            }
            if !(znear >= 0.0 && zfar > znear && zfar.is_finite()) {
                return Err(format!(
                    "znear {znear} and zfar {zfar} must satisfy 0 ≤ znear < zfar"
                ));
            }
            Projection::Orthographic {
                xmag,
                ymag,
                znear,
                zfar,
            }
        }
    };
    Ok(Camera {
        name: c.name().map(str::to_owned),
        projection,
    })
}

/// `x > 0`, false for NaN.
pub(crate) fn positive(x: f32) -> bool {
    x > 0.0
}
