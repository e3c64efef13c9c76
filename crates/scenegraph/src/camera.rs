//! Cameras (glTF perspective and orthographic projections) as node components.
//!
//! A camera looks along its node's −Z axis with +Y up (glTF's convention); its view
//! matrix is the inverse of the node's world matrix.
//!
//! [`Projection::validate`] holds the rules a usable projection follows; every loader
//! checks cameras with it.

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

/// Why a [`Projection`] is unusable (see [`Projection::validate`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProjectionError {
    /// A perspective field of view outside 0 < yfov < π (or NaN).
    #[error("the vertical field of view yfov {yfov} must be between 0 and π radians")]
    FieldOfView {
        /// The field of view, radians.
        yfov: f32,
    },
    /// A perspective aspect ratio that is not a finite number above 0.
    #[error("the aspect ratio {aspect_ratio} must be a finite number above 0 (or left out)")]
    AspectRatio {
        /// The aspect ratio.
        aspect_ratio: f32,
    },
    /// A perspective near plane that is not a finite distance above 0.
    #[error("a perspective camera's znear {znear} must be a finite distance above 0")]
    PerspectiveNear {
        /// The near plane.
        znear: f32,
    },
    /// An orthographic near plane that is negative, NaN or infinite.
    #[error("an orthographic camera's znear {znear} must be a finite distance ≥ 0")]
    OrthographicNear {
        /// The near plane.
        znear: f32,
    },
    /// A far plane that is not finite or not beyond the near plane.
    #[error(
        "zfar {zfar} must be finite and greater than znear {znear} (a perspective camera leaves it out for an infinite far plane)"
    )]
    Far {
        /// The near plane.
        znear: f32,
        /// The far plane.
        zfar: f32,
    },
    /// An orthographic magnification that is zero, NaN or infinite.
    #[error("xmag {xmag} and ymag {ymag} must be finite and non-zero")]
    Magnification {
        /// Half the view's width.
        xmag: f32,
        /// Half the view's height.
        ymag: f32,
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
    /// Checks that the projection can make a projection matrix (glTF's rules, and
    /// finiteness).
    ///
    /// * Perspective: `0 < yfov < π`; `aspect_ratio`, when given, finite and `> 0`;
    ///   `znear` finite and `> 0`; `zfar`, when given, finite and `> znear`.
    /// * Orthographic: `xmag`, `ymag` finite and non-zero (negative mirrors the view);
    ///   `znear` finite and `≥ 0`; `zfar` finite and `> znear`.
    ///
    /// ```
    /// use armature_scenegraph::Projection;
    /// use armature_scenegraph::camera::ProjectionError;
    /// let p = Projection::Orthographic { xmag: 1.0, ymag: 1.0, znear: -1.0, zfar: 10.0 };
    /// assert_eq!(p.validate(), Err(ProjectionError::OrthographicNear { znear: -1.0 }));
    /// ```
    pub fn validate(&self) -> Result<(), ProjectionError> {
        match *self {
            Projection::Perspective {
                yfov,
                aspect_ratio,
                znear,
                zfar,
            } => {
                if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                    return Err(ProjectionError::FieldOfView { yfov });
                }
                if let Some(a) = aspect_ratio.filter(|&a| !(a > 0.0 && a.is_finite())) {
                    return Err(ProjectionError::AspectRatio { aspect_ratio: a });
                }
                if !(znear > 0.0 && znear.is_finite()) {
                    return Err(ProjectionError::PerspectiveNear { znear });
                }
                match zfar {
                    Some(f) if !(f > znear && f.is_finite()) => {
                        Err(ProjectionError::Far { znear, zfar: f })
                    }
                    _ => Ok(()),
                }
            }
            Projection::Orthographic {
                xmag,
                ymag,
                znear,
                zfar,
            } => {
                if !(xmag.is_finite() && ymag.is_finite() && xmag != 0.0 && ymag != 0.0) {
                    return Err(ProjectionError::Magnification { xmag, ymag });
                }
                if !(znear >= 0.0 && znear.is_finite()) {
                    return Err(ProjectionError::OrthographicNear { znear });
                }
                if !(zfar > znear && zfar.is_finite()) {
                    return Err(ProjectionError::Far { znear, zfar });
                }
                Ok(())
            }
        }
    }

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

#[cfg(test)]
mod tests {
    use super::*;

    fn perspective(
        yfov: f32,
        aspect_ratio: Option<f32>,
        znear: f32,
        zfar: Option<f32>,
    ) -> Projection {
        Projection::Perspective {
            yfov,
            aspect_ratio,
            znear,
            zfar,
        }
    }

    fn ortho(xmag: f32, ymag: f32, znear: f32, zfar: f32) -> Projection {
        Projection::Orthographic {
            xmag,
            ymag,
            znear,
            zfar,
        }
    }

    #[test]
    fn usable_projections_pass() {
        assert_eq!(
            perspective(0.8, Some(1.5), 0.1, Some(100.0)).validate(),
            Ok(())
        );
        assert_eq!(perspective(3.1, None, 1e-6, None).validate(), Ok(()));
        assert_eq!(ortho(2.0, 1.0, 0.0, 10.0).validate(), Ok(()));
        // A negative magnification mirrors the view; it is allowed.
        assert_eq!(ortho(-2.0, 1.0, 0.5, 10.0).validate(), Ok(()));
    }

    #[test]
    fn perspective_field_of_view_is_inside_zero_to_pi() {
        for yfov in [
            0.0,
            -0.5,
            std::f32::consts::PI,
            4.0,
            f32::NAN,
            f32::INFINITY,
        ] {
            let e = perspective(yfov, None, 0.1, None).validate().unwrap_err();
            assert!(
                matches!(e, ProjectionError::FieldOfView { yfov: y } if y.to_bits() == yfov.to_bits()),
                "{yfov}: {e:?}"
            );
        }
    }

    #[test]
    fn perspective_aspect_ratio_is_positive_and_finite() {
        for a in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let e = perspective(0.8, Some(a), 0.1, None).validate().unwrap_err();
            assert!(
                matches!(e, ProjectionError::AspectRatio { .. }),
                "{a}: {e:?}"
            );
        }
    }

    #[test]
    fn perspective_near_plane_is_positive_and_finite() {
        for z in [0.0, -0.1, f32::NAN, f32::INFINITY] {
            let e = perspective(0.8, None, z, None).validate().unwrap_err();
            assert!(
                matches!(e, ProjectionError::PerspectiveNear { .. }),
                "{z}: {e:?}"
            );
        }
    }

    #[test]
    fn far_plane_is_finite_and_beyond_the_near_plane() {
        for f in [0.1, 0.05, f32::NAN, f32::INFINITY] {
            let e = perspective(0.8, None, 0.1, Some(f)).validate().unwrap_err();
            assert!(
                matches!(e, ProjectionError::Far { znear: 0.1, .. }),
                "{f}: {e:?}"
            );
            let e = ortho(1.0, 1.0, 0.1, f).validate().unwrap_err();
            assert!(
                matches!(e, ProjectionError::Far { znear: 0.1, .. }),
                "{f}: {e:?}"
            );
        }
    }

    #[test]
    fn orthographic_near_plane_may_be_zero_but_not_negative() {
        assert_eq!(ortho(1.0, 1.0, 0.0, 1.0).validate(), Ok(()));
        for z in [-0.1, f32::NAN, f32::NEG_INFINITY] {
            let e = ortho(1.0, 1.0, z, 1.0).validate().unwrap_err();
            assert!(
                matches!(e, ProjectionError::OrthographicNear { .. }),
                "{z}: {e:?}"
            );
        }
    }

    #[test]
    fn orthographic_magnification_is_finite_and_non_zero() {
        for (x, y) in [
            (0.0, 1.0),
            (1.0, 0.0),
            (f32::NAN, 1.0),
            (1.0, f32::INFINITY),
        ] {
            let e = ortho(x, y, 0.0, 1.0).validate().unwrap_err();
            assert!(
                matches!(e, ProjectionError::Magnification { .. }),
                "{x} {y}: {e:?}"
            );
        }
    }
}
