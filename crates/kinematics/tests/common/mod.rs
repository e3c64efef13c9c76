//! Checks shared by the kinematics integration tests.

use armature_kinematics::Jacobian;
use armature_scenegraph::glam::{Affine3A, Vec3};

/// Asserts that column `c` of `jac` matches the finite difference of the tip's pose: `p0`
/// at the base positions, `p1` with variable `c` moved by `h`. The linear part is the
/// translation's change over `h`; the angular part comes from R1·R0ᵀ ≈ I + [ω h]×.
pub(crate) fn assert_column_matches(
    jac: &Jacobian,
    c: usize,
    p0: Affine3A,
    p1: Affine3A,
    h: f32,
    tol: f32,
) {
    let lin = (Vec3::from(p1.translation) - Vec3::from(p0.translation)) / h;
    assert!(
        lin.abs_diff_eq(jac.linear(c), tol),
        "column {c}: {lin} vs {}",
        jac.linear(c)
    );
    let (_, r0, _) = p0.to_scale_rotation_translation();
    let (_, r1, _) = p1.to_scale_rotation_translation();
    let w = (r1 * r0.inverse()).to_scaled_axis() / h;
    assert!(
        w.abs_diff_eq(jac.angular(c), tol),
        "column {c}: {w} vs {}",
        jac.angular(c)
    );
}
