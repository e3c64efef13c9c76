//! An OpenGL-style (fixed-function `GL_MODELVIEW`) matrix stack.
//!
//! The top of the stack is the current matrix `M`. Every transformation command
//! multiplies **on the right**: `translate` sets `M ← M·T`, `rotate` sets `M ← M·R`,
//! `scale` sets `M ← M·S`, `mult_matrix(A)` sets `M ← M·A`. So the commands act on the
//! geometry in the *reverse* of the order they are written: after
//! `scale(S); translate(T); rotate(R);` a point is transformed as `p' = S·T·R·p`, rotated
//! first ("the geometry walks backwards through the program and collects the
//! transformations"). `push` duplicates the top, `pop` discards it and restores the one
//! below; `pop` on a stack holding only its base matrix is
//! [`MathError::StackUnderflow`], and the stack is left unchanged.
//!
//! [`MatrixStack::to_gl_array`] exports the top matrix in **column-major** order, the
//! order of `glLoadMatrixf`/`glGetFloatv(GL_MODELVIEW_MATRIX)`: the 16 floats are the four
//! columns one after the other, so a translation's `tx, ty, tz` are elements 12, 13, 14
//! (not 3, 7, 11 as C's row-major reading of the printed matrix would suggest).
//!
//! ```
//! use armature_math::MatrixStack;
//! use glam::Vec3;
//! let mut s = MatrixStack::new();
//! s.translate(Vec3::new(5.0, 0.0, 0.0)); // base
//! s.push();
//! s.rotate(90.0, Vec3::Y).unwrap(); // left arm, relative to the base
//! s.pop().unwrap();
//! assert_eq!(s.to_gl_array()[12..15], [5.0, 0.0, 0.0]);
//! assert!(s.pop().is_err()); // only the base entry left
//! ```

use glam::{Mat4, Vec3};

use super::axis_angle::unit_axis;
use super::error::{MathError, ensure_finite};

/// A stack of 4×4 matrices that is never empty; the last entry is the current matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct MatrixStack {
    entries: Vec<Mat4>,
}

impl Default for MatrixStack {
    fn default() -> Self {
        Self::new()
    }
}

impl MatrixStack {
    /// A stack holding one identity matrix (OpenGL's initial state).
    #[must_use]
    pub fn new() -> Self {
        Self {
            entries: vec![Mat4::IDENTITY],
        }
    }

    /// The current (top) matrix.
    #[must_use]
    pub fn top(&self) -> Mat4 {
        // Never empty: `pop` refuses to remove the last entry.
        self.entries.last().copied().unwrap_or(Mat4::IDENTITY)
    }

    fn top_mut(&mut self) -> &mut Mat4 {
        if self.entries.is_empty() {
            self.entries.push(Mat4::IDENTITY);
        }
        let last = self.entries.len() - 1;
        &mut self.entries[last]
    }

    /// The number of entries (1 for a fresh stack).
    #[must_use]
    pub fn depth(&self) -> usize {
        self.entries.len()
    }

    /// All entries, bottom first; the last one is [`MatrixStack::top`].
    #[must_use]
    pub fn entries(&self) -> &[Mat4] {
        &self.entries
    }

    /// `glLoadIdentity`: `M ← I`.
    pub fn load_identity(&mut self) {
        *self.top_mut() = Mat4::IDENTITY;
    }

    /// `glLoadMatrix`: `M ← m`.
    pub fn load_matrix(&mut self, m: Mat4) {
        *self.top_mut() = m;
    }

    /// `glLoadMatrixf` with a column-major array (OpenGL order, see the module docs).
    pub fn load_gl_array(&mut self, m: &[f32; 16]) {
        self.load_matrix(Mat4::from_cols_array(m));
    }

    /// `glMultMatrix`: `M ← M·m` (on the right).
    pub fn mult_matrix(&mut self, m: Mat4) {
        let top = self.top_mut();
        *top *= m;
    }

    /// `glMultMatrixf` with a column-major array.
    pub fn mult_gl_array(&mut self, m: &[f32; 16]) {
        self.mult_matrix(Mat4::from_cols_array(m));
    }

    /// `glTranslate`: `M ← M·T(t)`. Non-finite components propagate into the matrix, as
    /// in OpenGL.
    pub fn translate(&mut self, t: Vec3) {
        self.mult_matrix(Mat4::from_translation(t));
    }

    /// `glRotate`: `M ← M·R`, a right-handed rotation by `angle_degrees` (degrees, as in
    /// OpenGL) about `axis` (normalised here, as OpenGL does).
    ///
    /// # Errors
    /// [`MathError::DegenerateAxis`] for a zero/non-finite axis and
    /// [`MathError::NonFinite`] for a non-finite angle; the stack is unchanged then.
    pub fn rotate(&mut self, angle_degrees: f32, axis: Vec3) -> Result<(), MathError> {
        ensure_finite("rotation angle", &[angle_degrees])?;
        let axis = unit_axis(axis)?;
        self.mult_matrix(Mat4::from_axis_angle(axis, angle_degrees.to_radians()));
        Ok(())
    }

    /// `glScale`: `M ← M·S(s)`.
    pub fn scale(&mut self, s: Vec3) {
        self.mult_matrix(Mat4::from_scale(s));
    }

    /// `glPushMatrix`: duplicates the top.
    pub fn push(&mut self) {
        let top = self.top();
        self.entries.push(top);
    }

    /// `glPopMatrix`: removes the top and returns it; the entry below becomes current.
    ///
    /// # Errors
    /// [`MathError::StackUnderflow`] when only the base entry is left (it is kept).
    pub fn pop(&mut self) -> Result<Mat4, MathError> {
        if self.entries.len() <= 1 {
            return Err(MathError::StackUnderflow);
        }
        self.entries.pop().ok_or(MathError::StackUnderflow)
    }

    /// The top matrix as 16 floats in OpenGL's **column-major** order (columns one after
    /// the other; translation in elements 12, 13, 14), ready for `glLoadMatrixf` or a
    /// uniform upload without transposing.
    #[must_use]
    pub fn to_gl_array(&self) -> [f32; 16] {
        self.top().to_cols_array()
    }

    /// The point `p` transformed by the top matrix (with the perspective divide).
    #[must_use]
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.top().project_point3(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;
    use proptest::prelude::*;

    /// `glTranslate`'s matrix, written out column by column.
    fn t_by_hand(x: f32, y: f32, z: f32) -> Mat4 {
        Mat4::from_cols(Vec4::X, Vec4::Y, Vec4::Z, Vec4::new(x, y, z, 1.0))
    }

    /// The matrix of the OpenGL specification's glRotate, entry by entry (row-major as
    /// printed in the spec, transposed into glam's columns).
    fn gl_rotate_by_hand(angle_deg: f32, axis: Vec3) -> Mat4 {
        let Vec3 { x, y, z } = axis.normalize();
        let (s, c) = angle_deg.to_radians().sin_cos();
        let k = 1.0 - c;
        Mat4::from_cols_array_2d(&[
            [x * x * k + c, y * x * k + z * s, x * z * k - y * s, 0.0],
            [x * y * k - z * s, y * y * k + c, y * z * k + x * s, 0.0],
            [x * z * k + y * s, y * z * k - x * s, z * z * k + c, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ])
    }

    fn assert_stack(s: &MatrixStack, expected: &[Mat4], step: &str) {
        assert_eq!(s.depth(), expected.len(), "{step}: depth");
        for (i, (got, want)) in s.entries().iter().zip(expected).enumerate() {
            assert!(
                got.abs_diff_eq(*want, 1e-5),
                "{step}: entry {i}\n{got}\n!=\n{want}"
            );
        }
        assert!(
            s.top().abs_diff_eq(*expected.last().unwrap(), 1e-5),
            "{step}: top"
        );
    }

    /// A worked example and its state table:
    ///
    /// | command          | current        | stack (bottom → top)               |
    /// |------------------|----------------|------------------------------------|
    /// | glLoadIdentity   | I              | I                                  |
    /// | glMultMatrix(M1) | M1             | M1                                 |
    /// | glTranslate(T)   | M1·T           | M1·T                               |
    /// | glPushMatrix     | M1·T           | M1·T, M1·T                         |
    /// | glRotate(R)      | M1·T·R         | M1·T, M1·T·R                       |
    /// | glPushMatrix     | M1·T·R         | M1·T, M1·T·R, M1·T·R               |
    /// | glMultMatrix(M2) | M1·T·R·M2      | M1·T, M1·T·R, M1·T·R·M2            |
    /// | glPopMatrix      | M1·T·R         | M1·T, M1·T·R                       |
    /// | glScale(S)       | M1·T·R·S       | M1·T, M1·T·R·S                     |
    /// | glPopMatrix      | M1·T           | M1·T                               |
    #[test]
    fn lecture_example_sequence() {
        // Concrete matrices: M1 and M2 arbitrary (non-commuting, with projective parts),
        // T = translate(1, 2, 3), R = rotate(90°, z), S = scale(2, 3, 4).
        let m1 = Mat4::from_cols_array(&[
            1.0, 0.5, 0.0, 0.0, //
            0.0, 2.0, 0.1, 0.0, //
            0.3, 0.0, 1.0, 0.0, //
            4.0, 5.0, 6.0, 1.0,
        ]);
        let m2 = Mat4::from_cols_array(&[
            0.0, 1.0, 0.0, 0.2, //
            -1.0, 0.0, 0.0, 0.0, //
            0.0, 0.0, 3.0, 0.0, //
            0.5, 0.0, -1.0, 1.0,
        ]);
        let t = t_by_hand(1.0, 2.0, 3.0);
        // 90° about z: x → y, y → −x.
        let r = Mat4::from_cols(Vec4::Y, -Vec4::X, Vec4::Z, Vec4::W);
        let s = Mat4::from_diagonal(Vec4::new(2.0, 3.0, 4.0, 1.0));
        let (m1t, m1tr) = (m1 * t, m1 * t * r);

        let mut st = MatrixStack::new();
        st.load_matrix(m2); // garbage before glLoadIdentity
        st.load_identity();
        assert_stack(&st, &[Mat4::IDENTITY], "load_identity");
        st.mult_matrix(m1);
        assert_stack(&st, &[m1], "·M1");
        st.translate(Vec3::new(1.0, 2.0, 3.0));
        assert_stack(&st, &[m1t], "·T");
        st.push();
        assert_stack(&st, &[m1t, m1t], "push");
        st.rotate(90.0, Vec3::Z).unwrap();
        assert_stack(&st, &[m1t, m1tr], "·R");
        st.push();
        assert_stack(&st, &[m1t, m1tr, m1tr], "push");
        st.mult_matrix(m2);
        assert_stack(&st, &[m1t, m1tr, m1tr * m2], "·M2");
        let popped = st.pop().unwrap();
        assert!(popped.abs_diff_eq(m1tr * m2, 1e-5));
        assert_stack(&st, &[m1t, m1tr], "pop");
        st.scale(Vec3::new(2.0, 3.0, 4.0));
        assert_stack(&st, &[m1t, m1tr * s], "·S");
        st.pop().unwrap();
        assert_stack(&st, &[m1t], "pop");
        // One more pop: typed error, stack unchanged.
        assert_eq!(st.pop(), Err(MathError::StackUnderflow));
        assert_stack(&st, &[m1t], "underflow");
    }

    #[test]
    fn code_order_is_reverse_of_application() {
        // glScalef(1.5,1,1); glTranslatef(.2,0,0); glRotatef(30,0,0,1): p' = S·T·R·p.
        let mut st = MatrixStack::new();
        st.scale(Vec3::new(1.5, 1.0, 1.0));
        st.translate(Vec3::new(0.2, 0.0, 0.0));
        st.rotate(30.0, Vec3::Z).unwrap();
        // x → rotate (cos 30°, sin 30°) → translate +0.2 → scale x by 1.5.
        let c = 30f32.to_radians().cos();
        let expected = Vec3::new(1.5 * (c + 0.2), 0.5, 0.0);
        assert!(st.transform_point(Vec3::X).abs_diff_eq(expected, 1e-6));
    }

    #[test]
    fn lecture_robot_arms() {
        // Base at Translate(5,0,0); both arms rotated relative to the base, thanks to
        // push/pop (without them the right arm would be relative to the left one).
        let mut st = MatrixStack::new();
        st.translate(Vec3::new(5.0, 0.0, 0.0));
        let base = st.top();
        st.push();
        st.rotate(75.0, Vec3::Y).unwrap();
        let left = st.top();
        st.pop().unwrap();
        st.push();
        st.rotate(-75.0, Vec3::Y).unwrap();
        let right = st.top();
        st.pop().unwrap();
        assert_eq!(st.top(), base);
        assert!(left.abs_diff_eq(base * gl_rotate_by_hand(75.0, Vec3::Y), 1e-6));
        assert!(right.abs_diff_eq(base * gl_rotate_by_hand(-75.0, Vec3::Y), 1e-6));
        // The first (wrong) attempt: Rotate(−75) right after Rotate(75) gives the base.
        let mut wrong = MatrixStack::new();
        wrong.translate(Vec3::new(5.0, 0.0, 0.0));
        wrong.rotate(75.0, Vec3::Y).unwrap();
        wrong.rotate(-75.0, Vec3::Y).unwrap();
        assert!(wrong.top().abs_diff_eq(base, 1e-6));
        assert!(!wrong.top().abs_diff_eq(right, 1e-2));
    }

    #[test]
    fn column_major_export() {
        let mut st = MatrixStack::new();
        st.translate(Vec3::new(7.0, 8.0, 9.0));
        // The lecture's GLfloat array: columns one after the other.
        #[rustfmt::skip]
        let expected = [
            1.0, 0.0, 0.0, 0.0,
            0.0, 1.0, 0.0, 0.0,
            0.0, 0.0, 1.0, 0.0,
            7.0, 8.0, 9.0, 1.0,
        ];
        assert_eq!(st.to_gl_array(), expected);
        // Round trip through the GL array functions.
        let mut other = MatrixStack::new();
        other.load_gl_array(&expected);
        assert_eq!(other.top(), st.top());
        other.mult_gl_array(&expected);
        assert_eq!(other.to_gl_array()[12..15], [14.0, 16.0, 18.0]);
        // A non-symmetric matrix: element 1 is row 1 of column 0.
        let mut st = MatrixStack::new();
        st.rotate(90.0, Vec3::Z).unwrap();
        let a = st.to_gl_array();
        assert!((a[1] - 1.0).abs() < 1e-6 && (a[4] + 1.0).abs() < 1e-6);
    }

    #[test]
    fn bad_rotate_leaves_stack_unchanged() {
        let mut st = MatrixStack::new();
        st.translate(Vec3::ONE);
        let before = st.clone();
        assert!(matches!(
            st.rotate(30.0, Vec3::ZERO),
            Err(MathError::DegenerateAxis { .. })
        ));
        assert!(matches!(
            st.rotate(f32::NAN, Vec3::X),
            Err(MathError::NonFinite { .. })
        ));
        assert_eq!(st, before);
        assert_eq!(MatrixStack::default(), MatrixStack::new());
        assert_eq!(MatrixStack::new().pop(), Err(MathError::StackUnderflow));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1000))]

        #[test]
        fn rotate_matches_gl_spec(angle in -360.0f32..360.0, x in -1.0f32..1.0, y in -1.0f32..1.0, z in -1.0f32..1.0) {
            let axis = Vec3::new(x, y, z);
            prop_assume!(axis.length() > 0.1);
            let mut st = MatrixStack::new();
            st.rotate(angle, axis * 3.0).unwrap(); // unnormalised axis, as glRotate allows
            prop_assert!(st.top().abs_diff_eq(gl_rotate_by_hand(angle, axis), 1e-5));
        }

        #[test]
        fn push_pop_restores(ops in proptest::collection::vec((0u8..4, -2.0f32..2.0), 0..20)) {
            let mut st = MatrixStack::new();
            st.translate(Vec3::new(1.0, 2.0, 3.0));
            let before = st.clone();
            st.push();
            for (op, v) in ops {
                match op {
                    0 => st.translate(Vec3::splat(v)),
                    1 => st.rotate(v * 90.0, Vec3::new(1.0, v, 0.5)).unwrap(),
                    2 => st.scale(Vec3::new(v, 1.0, 2.0)),
                    _ => st.push(),
                }
            }
            while st.depth() > 1 {
                st.pop().unwrap();
            }
            prop_assert_eq!(st, before);
        }
    }
}
