//! Rotation and transformation mathematics for scene graphs and robots, built on glam.
//!
//! glam's [`glam::Quat`], [`glam::Mat3`], [`glam::Mat3A`], [`glam::Mat4`] and
//! [`glam::Affine3A`] are the value types; these modules name the textbook operations,
//! add what glam leaves out and check what glam assumes. One topic a module:
//!
//! | module | topic |
//! |---|---|
//! | [`quat`] | quaternion algebra: Hamilton product, conjugate, norm, general inverse, pure quaternions, `q·v·q*` |
//! | [`axis_angle`] | axis–angle ↔ quaternion ↔ matrix, with the edge cases φ = 0, φ = π, drifted `w` |
//! | [`rotation`] | quaternion ↔ rotation matrix, rotation checks, nearest rotation (polar factor) |
//! | [`euler`] | Euler angles, all 12 orders intrinsic and extrinsic, radians and degrees, gimbal lock |
//! | [`interpolate`] | slerp, nlerp, Euler and matrix interpolation, angular-speed sampler |
//! | [`trackball`] | the virtual trackball: sphere mapping, outside modes, spinning, axis lock |
//! | [`rigid`] | rigid-body transforms, TR vs RT, the cheap inverse |
//! | [`classify`] | the hierarchy of transformations and what each preserves |
//! | [`normal`] | normal matrices `(M⁻¹)ᵀ` with fast paths and a defined singular case |
//! | [`matrix_stack`] | the OpenGL-style matrix stack, column-major export |
//! | [`projective`] | 2-D homogeneous points, lines, conics, the 2-D hierarchy |
//! | [`error`] | [`MathError`], the one error type |
//!
//! ```
//! use armature_math::{AxisAngle, EulerAngles, EulerOrder, MatrixStack};
//! use glam::{Quat, Vec3};
//! let q = AxisAngle::from_degrees(Vec3::Z, 90.0).unwrap().to_quat();
//! let e = EulerAngles::from_quat(q, EulerOrder::ALL[0]).unwrap(); // intrinsic X-Y-Z
//! assert!((e.to_degrees()[2] - 90.0).abs() < 1e-4);
//! let mut stack = MatrixStack::new();
//! stack.rotate(90.0, Vec3::Z).unwrap();
//! assert!(stack.top().abs_diff_eq(glam::Mat4::from_quat(q), 1e-6));
//! ```

pub mod axis_angle;
pub mod classify;
pub mod error;
pub mod euler;
pub mod flick;
pub mod interpolate;
pub mod matrix_stack;
pub mod normal;
pub mod projective;
pub mod quat;
pub mod rigid;
pub mod rotation;
pub mod trackball;

pub use axis_angle::AxisAngle;
pub use classify::{Classification, Preserved, TransformClass, classify_2d, classify_3d};
pub use error::MathError;
pub use euler::{Axis, EulerAngles, EulerOrder, Frame};
pub use interpolate::{
    Interpolation, VelocitySample, angular_velocity, euler_lerp, matrix_lerp, nlerp, slerp,
};
pub use matrix_stack::MatrixStack;
pub use normal::{LinearKind, NormalMatrix, detect_linear_kind, normal_matrix, normal_matrix_for};
pub use projective::{Conic, ConicKind, DualConic, HLine, HPoint, Hierarchy2d, cross_ratio};
pub use rigid::RigidTransform;
pub use rotation::{nearest_rotation, orthogonality_error, quat_from_matrix, rotation_matrix};
pub use trackball::{DragRotation, OutsideMode, Spin, Trackball};

/// Proptest strategies shared by the math tests.
#[cfg(test)]
pub(crate) mod test_strategies {
    use glam::Quat;
    use proptest::prelude::*;

    /// Unit quaternions, uniform enough: four components in [−1, 1], normalised, rejecting
    /// those too short to normalise accurately.
    pub(crate) fn unit_quat() -> impl Strategy<Value = Quat> {
        proptest::array::uniform4(-1.0f32..1.0).prop_filter_map("too short to normalise", |a| {
            let q = Quat::from_array(a);
            (q.length() > 0.1).then(|| q.normalize())
        })
    }
}
