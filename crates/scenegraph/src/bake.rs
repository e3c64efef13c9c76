//! Baking a transform into a primitive's vertices ([`Primitive::bake`]) and reversing its
//! winding ([`Primitive::flip_winding`]): what loaders do to place a mesh file's parts
//! (a URDF `<mesh scale>` or visual origin, a RON part's placement) inside one mesh.
//!
//! ```
//! use armature_scenegraph::Primitive;
//! use glam::{Affine3A, Vec3};
//!
//! // A mirror in x keeps the triangle facing +z: the winding is reversed with it.
//! let mut p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
//! p.normals = vec![Vec3::Z; 3];
//! p.bake(Affine3A::from_scale(Vec3::new(-2.0, 1.0, 1.0)));
//! assert_eq!(p.positions[1], Vec3::new(-2.0, 0.0, 0.0));
//! assert_eq!(p.indices, Some(vec![0, 2, 1]));
//! assert_eq!(p.normals[0], Vec3::Z);
//! ```

use armature_math::normal_matrix;
use glam::{Affine3A, Vec3, Vec3A};

use crate::mesh::{Primitive, Topology};

impl Primitive {
    /// Transforms the primitive's vertices by `m`: positions by `m`, normals by its normal
    /// matrix (renormalised), tangents by its linear part (renormalised, the bitangent sign
    /// flipped when `m` mirrors), morph target displacements likewise (normal and tangent
    /// displacements by the same matrices, not renormalised). When `m` mirrors, the
    /// triangles' winding is reversed ([`Primitive::flip_winding`]) so they keep facing
    /// the way their normals do. A singular `m` (a zero mesh scale) flattens the mesh;
    /// normals then go through the cofactor matrix ([`normal_matrix`]), so those across
    /// the flattened axis survive and the others become zero, never NaN.
    pub fn bake(&mut self, m: Affine3A) {
        if m == Affine3A::IDENTITY {
            return;
        }
        let nm = normal_matrix(m.matrix3);
        let (n, mirrored) = (nm.matrix, nm.determinant < 0.0);
        let normal = |v: Vec3| Vec3::from(n * Vec3A::from(v));
        for v in &mut self.positions {
            *v = m.transform_point3(*v);
        }
        for v in &mut self.normals {
            *v = normal(*v).normalize_or_zero();
        }
        for t in &mut self.tangents {
            let xyz = m.transform_vector3(t.truncate()).normalize_or_zero();
            let w = if mirrored { -t.w } else { t.w };
            *t = xyz.extend(w);
        }
        for target in &mut self.morph_targets {
            for d in &mut target.positions {
                *d = m.transform_vector3(*d);
            }
            for d in &mut target.normals {
                *d = normal(*d);
            }
            for d in &mut target.tangents {
                *d = m.transform_vector3(*d);
            }
        }
        if mirrored {
            self.flip_winding();
        }
    }

    /// Reverses the winding of every triangle: the second and third index of each
    /// triangle swap, or, for a non-indexed primitive, the second and third vertex of each
    /// triangle with all their attributes. Points and lines have no winding and are left
    /// as they are; an incomplete last triangle is left as it is.
    pub fn flip_winding(&mut self) {
        if self.topology != Topology::Triangles {
            return;
        }
        if let Some(idx) = &mut self.indices {
            for t in idx.chunks_exact_mut(3) {
                t.swap(1, 2);
            }
            return;
        }
        fn swap<T>(v: &mut [T]) {
            for t in v.chunks_exact_mut(3) {
                t.swap(1, 2);
            }
        }
        swap(&mut self.positions);
        swap(&mut self.normals);
        swap(&mut self.tangents);
        swap(&mut self.uvs);
        swap(&mut self.colors);
        swap(&mut self.joints);
        swap(&mut self.weights);
        swap(&mut self.joints_1);
        swap(&mut self.weights_1);
        for t in &mut self.morph_targets {
            swap(&mut t.positions);
            swap(&mut t.normals);
            swap(&mut t.tangents);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec2, Vec4};

    fn face_normal(p: &Primitive, t: usize) -> Vec3 {
        let i = |k: usize| match &p.indices {
            Some(idx) => idx[3 * t + k] as usize,
            None => 3 * t + k,
        };
        let (a, b, c) = (p.positions[i(0)], p.positions[i(1)], p.positions[i(2)]);
        (b - a).cross(c - a).normalize()
    }

    #[test]
    fn a_mirror_reverses_indexed_and_non_indexed_triangles_alike() {
        let tri = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
        let mirror = Affine3A::from_scale_rotation_translation(
            Vec3::new(1.0, -1.0, 1.0),
            Quat::from_rotation_x(0.4),
            Vec3::Z,
        );
        let mut indexed = Primitive::triangles(tri.clone(), vec![0, 1, 2]);
        let mut plain = Primitive::triangles(tri.clone(), vec![]);
        plain.indices = None;
        plain.uvs = vec![Vec2::ZERO, Vec2::X, Vec2::Y];
        for p in [&mut indexed, &mut plain] {
            p.normals = vec![Vec3::Z; 3];
            p.bake(mirror);
            // The winding's face normal still agrees with the (transformed) vertex normals.
            let f = face_normal(p, 0);
            assert!(f.dot(p.normals[0]) > 0.999, "{f} vs {}", p.normals[0]);
        }
        assert_eq!(indexed.indices, Some(vec![0, 2, 1]));
        // The non-indexed triangle's vertices swapped with their attributes.
        assert_eq!(plain.uvs, vec![Vec2::ZERO, Vec2::Y, Vec2::X]);
        assert_eq!(plain.positions[1], mirror.transform_point3(Vec3::Y));
    }

    #[test]
    fn lines_and_points_keep_their_order_and_rotations_keep_the_winding() {
        let mut lines = Primitive::triangles(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
            vec![0, 1, 2, 3],
        );
        lines.topology = Topology::Lines;
        lines.bake(Affine3A::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        assert_eq!(lines.indices, Some(vec![0, 1, 2, 3]));
        let mut tri = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
        tri.tangents = vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 3];
        tri.bake(Affine3A::from_quat(Quat::from_rotation_z(1.0)));
        assert_eq!(tri.indices, Some(vec![0, 1, 2]));
        assert_eq!(tri.tangents[0].w, 1.0);
        tri.bake(Affine3A::from_scale(Vec3::new(1.0, 1.0, -1.0)));
        assert_eq!(tri.tangents[0].w, -1.0);
    }

    #[test]
    fn a_zero_scale_flattens_without_nan() {
        let mut p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
        p.normals = vec![Vec3::Z, Vec3::X, Vec3::Y];
        p.bake(Affine3A::from_scale(Vec3::new(1.0, 1.0, 0.0)));
        assert!(p.normals.iter().all(|n| n.is_finite()));
        assert_eq!(p.normals[0], Vec3::Z);
        assert_eq!(p.normals[1], Vec3::ZERO);
    }
}
