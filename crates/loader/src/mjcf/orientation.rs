//! MJCF's orientation forms, turned into a unit quaternion exactly as MuJoCo's compiler
//! does (`ResolveOrientation` in `user_objects.cc`, `mjuu_frame2quat`, `mjuu_z2quat`),
//! in double precision. Quaternions here are glam's [`DQuat`] (stored x, y, z, w); MJCF
//! writes them `w x y z`.
//!
//! * `quat`: normalised; zero is an error.
//! * `axisangle`: the axis normalised, the angle in the compiler's unit.
//! * `euler`: three angles in the compiler's unit about the axes of `eulerseq`; a
//!   lower-case letter turns about the moving axis (`q = q·qᵢ`), an upper-case one about
//!   the fixed axis (`q = qᵢ·q`).
//! * `xyaxes`: x normalised, y made orthogonal to x (Gram-Schmidt) and normalised,
//!   z = x × y; the frame turned into a quaternion.
//! * `zaxis`: the smallest rotation taking +z to the axis; exactly −z is 180° about x.

use glam::{DQuat, DVec3};

/// MuJoCo's `mjEPS`.
pub(crate) const EPS: f64 = 1e-14;

/// The compiler settings orientations depend on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Angles {
    /// Angles in degrees (`<compiler angle="degree">`, the default).
    pub(crate) degree: bool,
    /// `eulerseq`: three of `xyzXYZ` (default `xyz`).
    pub(crate) eulerseq: [u8; 3],
}

impl Default for Angles {
    fn default() -> Self {
        Angles {
            degree: true,
            eulerseq: *b"xyz",
        }
    }
}

impl Angles {
    /// An angle written in the compiler's unit, in radians.
    pub(crate) fn radians(&self, a: f64) -> f64 {
        if self.degree {
            a / 180.0 * std::f64::consts::PI
        } else {
            a
        }
    }
}

/// One orientation as written on an element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Orientation {
    /// `quat="w x y z"`.
    Quat([f64; 4]),
    /// `axisangle="x y z a"`.
    AxisAngle([f64; 4]),
    /// `euler="a b c"`.
    Euler([f64; 3]),
    /// `xyaxes="x1 x2 x3 y1 y2 y3"`.
    XyAxes([f64; 6]),
    /// `zaxis="x y z"`.
    ZAxis([f64; 3]),
}

/// The attribute names of the orientation forms.
pub(crate) const ATTRIBUTES: [&str; 5] = ["quat", "axisangle", "euler", "xyaxes", "zaxis"];

/// Normalises like `mjuu_normvec`: returns the length; a vector shorter than `√mjEPS`
/// is left as it is, one within `mjEPS` of unit length too.
fn normvec(v: &mut [f64]) -> f64 {
    let n2: f64 = v.iter().map(|x| x * x).sum();
    if n2 < EPS {
        return 0.0;
    }
    let n = n2.sqrt();
    if (n - 1.0).abs() > EPS {
        for x in v.iter_mut() {
            *x /= n;
        }
    }
    n
}

/// `w x y z` → glam.
pub(crate) fn wxyz(q: [f64; 4]) -> DQuat {
    DQuat::from_xyzw(q[1], q[2], q[3], q[0])
}

/// A quaternion written `w x y z`, normalised (MuJoCo's `mju_normalize4`: one shorter
/// than 1e-15 becomes the identity). For joint positions (`qpos`).
pub(crate) fn normalize4(q: [f64; 4]) -> DQuat {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if n < 1e-15 {
        DQuat::IDENTITY
    } else {
        wxyz([q[0] / n, q[1] / n, q[2] / n, q[3] / n])
    }
}

/// The quaternion of a frame whose axes are the columns `x`, `y`, `z`
/// (`mjuu_frame2quat`: the largest of the four components decides the formula).
pub(crate) fn frame2quat(x: [f64; 3], y: [f64; 3], z: [f64; 3]) -> DQuat {
    let m = [x, y, z]; // m[column][row]
    let mut q = [0.0; 4];
    if m[0][0] + m[1][1] + m[2][2] > 0.0 {
        q[0] = 0.5 * (1.0 + m[0][0] + m[1][1] + m[2][2]).sqrt();
        q[1] = 0.25 * (m[1][2] - m[2][1]) / q[0];
        q[2] = 0.25 * (m[2][0] - m[0][2]) / q[0];
        q[3] = 0.25 * (m[0][1] - m[1][0]) / q[0];
    } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
        q[1] = 0.5 * (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt();
        q[0] = 0.25 * (m[1][2] - m[2][1]) / q[1];
        q[2] = 0.25 * (m[1][0] + m[0][1]) / q[1];
        q[3] = 0.25 * (m[2][0] + m[0][2]) / q[1];
    } else if m[1][1] > m[2][2] {
        q[2] = 0.5 * (1.0 - m[0][0] + m[1][1] - m[2][2]).sqrt();
        q[0] = 0.25 * (m[2][0] - m[0][2]) / q[2];
        q[1] = 0.25 * (m[1][0] + m[0][1]) / q[2];
        q[3] = 0.25 * (m[2][1] + m[1][2]) / q[2];
    } else {
        q[3] = 0.5 * (1.0 - m[0][0] - m[1][1] + m[2][2]).sqrt();
        q[0] = 0.25 * (m[0][1] - m[1][0]) / q[3];
        q[1] = 0.25 * (m[2][0] + m[0][2]) / q[3];
        q[2] = 0.25 * (m[2][1] + m[1][2]) / q[3];
    }
    normvec(&mut q);
    wxyz(q)
}

/// The smallest rotation taking +z to `v` (`mjuu_z2quat`; `v` need not be unit):
/// exactly opposite to +z it is 180° about x.
pub(crate) fn z2quat(v: [f64; 3]) -> DQuat {
    // z × v
    let mut axis = [-v[1], v[0], 0.0];
    let s = normvec(&mut axis);
    if s < 1e-10 {
        axis = [1.0, 0.0, 0.0];
    }
    let ang = s.atan2(v[2]);
    let (sn, c) = (ang / 2.0).sin_cos();
    wxyz([c, axis[0] * sn, axis[1] * sn, axis[2] * sn])
}

/// The unit quaternion of an orientation form. `Err` says what is wrong, in MuJoCo's
/// words.
pub(crate) fn resolve(o: Orientation, angles: &Angles) -> Result<DQuat, String> {
    match o {
        Orientation::Quat(q) => {
            if q == [0.0; 4] {
                return Err("zero quaternion is not allowed".into());
            }
            let mut q = q;
            if normvec(&mut q) < EPS {
                return Err("quaternion too small".into());
            }
            Ok(wxyz(q))
        }
        Orientation::AxisAngle(aa) => {
            let mut axis = [aa[0], aa[1], aa[2]];
            let angle = angles.radians(aa[3]);
            if normvec(&mut axis) < EPS {
                return Err("axisangle too small".into());
            }
            let (s, c) = (angle / 2.0).sin_cos();
            Ok(wxyz([c, s * axis[0], s * axis[1], s * axis[2]]))
        }
        Orientation::XyAxes(a) => {
            let mut x = [a[0], a[1], a[2]];
            let mut y = [a[3], a[4], a[5]];
            if normvec(&mut x) < EPS {
                return Err("xaxis too small".into());
            }
            let d = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
            for i in 0..3 {
                y[i] -= x[i] * d;
            }
            if normvec(&mut y) < EPS {
                return Err("yaxis too small".into());
            }
            let z = DVec3::from(x).cross(DVec3::from(y));
            let mut z = z.to_array();
            if normvec(&mut z) < EPS {
                return Err("cross(xaxis, yaxis) too small".into());
            }
            Ok(frame2quat(x, y, z))
        }
        Orientation::ZAxis(z) => {
            let mut z = z;
            if normvec(&mut z) < EPS {
                return Err("zaxis too small".into());
            }
            Ok(z2quat(z))
        }
        Orientation::Euler(e) => {
            let mut q = DQuat::IDENTITY;
            for (i, &letter) in angles.eulerseq.iter().enumerate() {
                let a = angles.radians(e[i]);
                let (s, c) = (a / 2.0).sin_cos();
                let r = match letter.to_ascii_lowercase() {
                    b'x' => wxyz([c, s, 0.0, 0.0]),
                    b'y' => wxyz([c, 0.0, s, 0.0]),
                    b'z' => wxyz([c, 0.0, 0.0, s]),
                    _ => return Err("euler sequence can only contain x, y, z, X, Y, Z".into()),
                };
                q = if letter.is_ascii_lowercase() {
                    q * r
                } else {
                    r * q
                };
            }
            let mut v = [q.w, q.x, q.y, q.z];
            normvec(&mut v);
            Ok(wxyz(v))
        }
    }
}

/// Parses `eulerseq`: exactly three of `x y z X Y Z`.
pub(crate) fn parse_eulerseq(s: &str) -> Result<[u8; 3], String> {
    let b = s.as_bytes();
    if b.len() != 3 || !b.iter().all(|c| b"xyzXYZ".contains(c)) {
        return Err(format!(
            "eulerseq {s:?} must be three of x, y, z (moving axes) or X, Y, Z (fixed axes)"
        ));
    }
    Ok([b[0], b[1], b[2]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_2, PI};

    fn close(a: DQuat, w: [f64; 4]) -> bool {
        let b = wxyz(w);
        // q and −q are the same rotation, but MuJoCo's formulas fix the sign: compare
        // exactly as computed.
        (a - b).length() < 1e-12
    }

    const DEG: Angles = Angles {
        degree: true,
        eulerseq: *b"xyz",
    };

    #[test]
    fn quat_is_normalised_and_zero_refused() {
        let q = resolve(Orientation::Quat([1.0, 0.0, -0.002, 0.0]), &DEG).unwrap();
        let n = (1.0f64 + 0.002 * 0.002).sqrt();
        assert!(close(q, [1.0 / n, 0.0, -0.002 / n, 0.0]));
        let q = resolve(Orientation::Quat([1.0, -1.0, 0.0, 0.0]), &DEG).unwrap();
        assert!(close(q, [FRAC_1_SQRT_2, -FRAC_1_SQRT_2, 0.0, 0.0]));
        assert!(resolve(Orientation::Quat([0.0; 4]), &DEG).is_err());
    }

    #[test]
    fn axisangle_normalises_the_axis_and_uses_the_unit() {
        // axis (0, 0, 2), 90 degrees: cos 45°, sin 45° about z.
        let q = resolve(Orientation::AxisAngle([0.0, 0.0, 2.0, 90.0]), &DEG).unwrap();
        assert!(close(q, [FRAC_1_SQRT_2, 0.0, 0.0, FRAC_1_SQRT_2]));
        let rad = Angles {
            degree: false,
            ..DEG
        };
        let q = resolve(Orientation::AxisAngle([1.0, 0.0, 0.0, PI]), &rad).unwrap();
        assert!(close(q, [(PI / 2.0).cos(), 1.0, 0.0, 0.0]));
        assert!(resolve(Orientation::AxisAngle([0.0, 0.0, 0.0, 1.0]), &DEG).is_err());
    }

    #[test]
    fn euler_intrinsic_extrinsic_and_mixed() {
        let h = FRAC_1_SQRT_2;
        // 90° about x then 90° about the moving y (intrinsic, q = qx·qy).
        let q = resolve(Orientation::Euler([90.0, 90.0, 0.0]), &DEG).unwrap();
        let qx = wxyz([h, h, 0.0, 0.0]);
        let qy = wxyz([h, 0.0, h, 0.0]);
        assert!(close(q, (qx * qy).to_array_wxyz()));
        // By hand: (h + h i)(h + h j) = 0.5 (1 + i + j + k).
        assert!(close(q, [0.5, 0.5, 0.5, 0.5]));
        // Extrinsic XYZ: q = qy·qx = 0.5 (1 + i + j − k).
        let ext = Angles {
            eulerseq: *b"XYZ",
            ..DEG
        };
        let q = resolve(Orientation::Euler([90.0, 90.0, 0.0]), &ext).unwrap();
        assert!(close(q, [0.5, 0.5, 0.5, -0.5]));
        // Mixed zXy in radians: q = qX · (qz) then · qy: ((qX·qz)·qy).
        let mixed = Angles {
            degree: false,
            eulerseq: *b"zXy",
        };
        let (a, b, c) = (0.3, -0.7, 1.1);
        let q = resolve(Orientation::Euler([a, b, c]), &mixed).unwrap();
        let expected =
            DQuat::from_rotation_x(b) * DQuat::from_rotation_z(a) * DQuat::from_rotation_y(c);
        assert!((q - expected).length() < 1e-12 || (q + expected).length() < 1e-12);
        assert!(
            resolve(
                Orientation::Euler([0.0; 3]),
                &Angles {
                    eulerseq: *b"xqz",
                    ..DEG
                }
            )
            .is_err()
        );
        // URDF's rpy is XYZ.
        let rpy = DQuat::from_euler(glam::EulerRot::ZYX, c, b, a);
        let q = resolve(
            Orientation::Euler([a, b, c]),
            &Angles {
                degree: false,
                eulerseq: *b"XYZ",
            },
        )
        .unwrap();
        assert!((q - rpy).length() < 1e-12 || (q + rpy).length() < 1e-12);
    }

    #[test]
    fn xyaxes_orthogonalises_y() {
        // x = (2, 0, 0), y = (1, 1, 0): y becomes (0, 1, 0): identity.
        let q = resolve(Orientation::XyAxes([2.0, 0.0, 0.0, 1.0, 1.0, 0.0]), &DEG).unwrap();
        assert!(close(q, [1.0, 0.0, 0.0, 0.0]));
        // x = (0, 1, 0), y = (-1, 0, 0): 90° about z.
        let q = resolve(Orientation::XyAxes([0.0, 1.0, 0.0, -1.0, 0.0, 0.0]), &DEG).unwrap();
        assert!(close(q, [FRAC_1_SQRT_2, 0.0, 0.0, FRAC_1_SQRT_2]));
        // x = (-1, 0, 0), y = (0, -1, 0): 180° about z (the q3 branch).
        let q = resolve(Orientation::XyAxes([-1.0, 0.0, 0.0, 0.0, -1.0, 0.0]), &DEG).unwrap();
        assert!(close(q, [0.0, 0.0, 0.0, 1.0]));
        assert!(resolve(Orientation::XyAxes([1.0, 0.0, 0.0, 2.0, 0.0, 0.0]), &DEG).is_err());
    }

    #[test]
    fn zaxis_smallest_rotation_and_minus_z() {
        assert!(close(
            resolve(Orientation::ZAxis([0.0, 0.0, 3.0]), &DEG).unwrap(),
            [1.0, 0.0, 0.0, 0.0]
        ));
        assert!(close(
            resolve(Orientation::ZAxis([0.0, 0.0, -1.0]), &DEG).unwrap(),
            [0.0, 1.0, 0.0, 0.0]
        ));
        // +z to +x: 90° about y.
        let q = resolve(Orientation::ZAxis([1.0, 0.0, 0.0]), &DEG).unwrap();
        assert!(close(q, [FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2, 0.0]));
        let q = z2quat([0.0, 1.0, 0.0]);
        assert!((q * DVec3::Z - DVec3::Y).length() < 1e-12);
        assert!((DQuat::from_rotation_x(-FRAC_PI_2) - q).length() < 1e-12);
        assert!(resolve(Orientation::ZAxis([0.0; 3]), &DEG).is_err());
    }

    #[test]
    fn eulerseq_parsing() {
        assert_eq!(parse_eulerseq("zXy").unwrap(), *b"zXy");
        assert!(parse_eulerseq("xy").is_err());
        assert!(parse_eulerseq("xyw").is_err());
    }

    trait Wxyz {
        fn to_array_wxyz(self) -> [f64; 4];
    }
    impl Wxyz for DQuat {
        fn to_array_wxyz(self) -> [f64; 4] {
            [self.w, self.x, self.y, self.z]
        }
    }
}
