//! The lecture's rotation and transformation mathematics, built on glam.
//!
//! One topic a module. glam's [`glam::Quat`], [`glam::Mat3A`], [`glam::Affine3A`] and
//! [`glam::Mat4`] are the value types; these modules add what the lecture teaches and glam
//! leaves out (normal matrices with a defined answer for singular input, and more).

pub mod axis_angle;
pub mod classify;
pub mod error;
pub mod euler;
pub mod interpolate;
pub mod matrix_stack;
pub mod normal;
pub mod quat;
pub mod rigid;
pub mod rotation;
pub mod trackball;

pub use axis_angle::AxisAngle;
pub use classify::{Classification, Preserved, TransformClass, classify_2d, classify_3d};
pub use error::MathError;
pub use euler::{Axis, EulerAngles, EulerOrder, Frame};
pub use matrix_stack::MatrixStack;
pub use normal::{NormalMatrix, normal_matrix};
pub use rigid::RigidTransform;
