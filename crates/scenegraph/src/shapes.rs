//! Primitive meshes: box, sphere, cylinder, capsule, cone and plane.
//!
//! Every shape is generated as one indexed triangle [`Primitive`] with unit normals and
//! texture coordinates, centred at the origin, with counter-clockwise front faces seen
//! from outside (so the geometric normal of every triangle points outward, the way
//! glTF and back-face culling expect it).
//!
//! Round shapes have **+Y as their axis** (glTF's "up"): a cylinder of
//! height `h` spans `y ∈ [-h/2, h/2]`, a cone has its apex at `+h/2`. Loaders for
//! z-axis conventions (URDF cylinders) rotate them. Texture coordinates follow glTF: `u`
//! to the right, `v` down, `(0, 0)` at the top left.
//!
//! A [`Shape`] is also a component: a node built from a shape keeps its description so
//! that it can be saved again as that shape (the RON format does).
//!
//! ```
//! use armature_scenegraph::shapes::Shape;
//! use glam::Vec3;
//! let cube = Shape::cuboid(Vec3::new(1.0, 2.0, 3.0)).primitive()?;
//! assert_eq!(cube.positions.len(), 24);
//! assert_eq!(cube.element_count() / 3, 12);
//! let ball = Shape::Sphere { radius: 0.5, segments: 16, rings: 8 };
//! assert_eq!(ball.triangle_count(), 16 * 2 * (8 - 1));
//! # Ok::<(), armature_scenegraph::shapes::ShapeError>(())
//! ```

use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use crate::mesh::{Mesh, Primitive, Topology};

/// The most vertices one shape may have (its indices are `u32`; this keeps sizes sane).
/// Every count is computed with saturating arithmetic and checked against this before
/// anything is allocated, so huge segment counts are an error, never a wrapped count.
pub const MAX_VERTICES: usize = 1 << 24;

/// The bytes one generated vertex holds: position and normal (`Vec3`), uv (`Vec2`).
pub const BYTES_PER_VERTEX: u64 = 12 + 12 + 8;

/// A parametric primitive shape. Sizes are full extents (a box of size 1 spans −0.5..0.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// An axis-aligned box of the given full size along x, y and z; 24 vertices (4 per
    /// face, so each face has its own normal), 12 triangles.
    Box {
        /// Full extents.
        size: Vec3,
    },
    /// A UV sphere: `segments` slices around +Y, `rings` stacks from pole to pole.
    Sphere {
        /// Radius.
        radius: f32,
        /// Slices around the axis (≥ 3).
        segments: u32,
        /// Stacks from the north to the south pole (≥ 2).
        rings: u32,
    },
    /// A closed cylinder along Y.
    Cylinder {
        /// Radius.
        radius: f32,
        /// Full height along Y.
        height: f32,
        /// Slices around the axis (≥ 3).
        segments: u32,
    },
    /// A capsule along Y: a cylinder of `height` with a hemisphere of `radius` at each end
    /// (total length `height + 2·radius`).
    Capsule {
        /// Radius of the cylinder and the hemispheres.
        radius: f32,
        /// Length of the cylindrical part (distance of the hemisphere centres, ≥ 0).
        height: f32,
        /// Slices around the axis (≥ 3).
        segments: u32,
        /// Stacks per hemisphere (≥ 1).
        rings: u32,
    },
    /// A closed cone along Y with its apex at `+height/2` and its base at `−height/2`.
    Cone {
        /// Base radius.
        radius: f32,
        /// Full height along Y.
        height: f32,
        /// Slices around the axis (≥ 3).
        segments: u32,
    },
    /// A flat rectangle in the XZ plane facing +Y, subdivided into a grid.
    Plane {
        /// Full size along x and z.
        size: Vec2,
        /// Grid cells along each side (≥ 1).
        subdivisions: u32,
    },
}

/// Why a shape cannot be generated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// A size is zero, negative, NaN or infinite.
    #[error("{shape}: {what} must be a finite number greater than 0, not {value}")]
    BadSize {
        /// The shape's kind.
        shape: &'static str,
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f32,
    },
    /// A segment or ring count below the minimum.
    #[error("{shape}: {what} must be at least {min}, not {value}")]
    TooFewSegments {
        /// The shape's kind.
        shape: &'static str,
        /// Which parameter.
        what: &'static str,
        /// The smallest allowed count.
        min: u32,
        /// The count given.
        value: u32,
    },
    /// The segment counts ask for more than [`MAX_VERTICES`] vertices.
    #[error(
        "{shape}: {vertices} vertices is more than the limit of {MAX_VERTICES} (shapes::MAX_VERTICES); use fewer segments"
    )]
    TooManyVertices {
        /// The shape's kind.
        shape: &'static str,
        /// How many vertices it would have (`u64::MAX` when that does not fit a `u64`).
        vertices: u64,
    },
}

fn positive(shape: &'static str, what: &'static str, value: f32) -> Result<(), ShapeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ShapeError::BadSize { shape, what, value })
    }
}

fn at_least(
    shape: &'static str,
    what: &'static str,
    value: u32,
    min: u32,
) -> Result<(), ShapeError> {
    if value >= min {
        Ok(())
    } else {
        Err(ShapeError::TooFewSegments {
            shape,
            what,
            min,
            value,
        })
    }
}

impl Shape {
    /// A box of the given full size.
    pub fn cuboid(size: Vec3) -> Self {
        Shape::Box { size }
    }

    /// The kind's name, as used in messages and file formats (`"box"`, `"sphere"`, …).
    pub fn kind_name(&self) -> &'static str {
        match self {
            Shape::Box { .. } => "box",
            Shape::Sphere { .. } => "sphere",
            Shape::Cylinder { .. } => "cylinder",
            Shape::Capsule { .. } => "capsule",
            Shape::Cone { .. } => "cone",
            Shape::Plane { .. } => "plane",
        }
    }

    /// Checks sizes and segment counts.
    pub fn validate(&self) -> Result<(), ShapeError> {
        let k = self.kind_name();
        match *self {
            Shape::Box { size } => {
                positive(k, "size.x", size.x)?;
                positive(k, "size.y", size.y)?;
                positive(k, "size.z", size.z)?;
            }
            Shape::Sphere {
                radius,
                segments,
                rings,
            } => {
                positive(k, "radius", radius)?;
                at_least(k, "segments", segments, 3)?;
                at_least(k, "rings", rings, 2)?;
            }
            Shape::Cylinder {
                radius,
                height,
                segments,
            }
            | Shape::Cone {
                radius,
                height,
                segments,
            } => {
                positive(k, "radius", radius)?;
                positive(k, "height", height)?;
                at_least(k, "segments", segments, 3)?;
            }
            Shape::Capsule {
                radius,
                height,
                segments,
                rings,
            } => {
                positive(k, "radius", radius)?;
                if !(height.is_finite() && height >= 0.0) {
                    return Err(ShapeError::BadSize {
                        shape: k,
                        what: "height (of the cylindrical part, may be 0)",
                        value: height,
                    });
                }
                at_least(k, "segments", segments, 3)?;
                at_least(k, "rings", rings, 1)?;
            }
            Shape::Plane { size, subdivisions } => {
                positive(k, "size.x", size.x)?;
                positive(k, "size.y (the extent along z)", size.y)?;
                at_least(k, "subdivisions", subdivisions, 1)?;
            }
        }
        let vertices = self.vertex_count();
        if vertices > MAX_VERTICES as u64 {
            return Err(ShapeError::TooManyVertices { shape: k, vertices });
        }
        Ok(())
    }

    /// How many vertices [`Shape::primitive`] generates; `u64::MAX` when the count does
    /// not fit a `u64` (the arithmetic saturates, it never wraps).
    pub fn vertex_count(&self) -> u64 {
        match *self {
            Shape::Box { .. } => 24,
            Shape::Sphere {
                segments, rings, ..
            } => (segments as u64 + 1).saturating_mul(rings as u64 + 1),
            Shape::Cylinder { segments, .. } => {
                // side rows, then two caps of a centre and a ring each
                let s = segments as u64;
                2 * (s + 1) + 2 * (s + 2)
            }
            Shape::Capsule {
                segments,
                rings,
                height,
                ..
            } => {
                let rows = if height > 0.0 {
                    2 * (rings as u64 + 1)
                } else {
                    2 * rings as u64 + 1
                };
                (segments as u64 + 1).saturating_mul(rows)
            }
            Shape::Cone { segments, .. } => {
                // one apex per slice, the side's base ring, the cap
                let s = segments as u64;
                s + (s + 1) + (s + 2)
            }
            Shape::Plane { subdivisions, .. } => {
                let w = subdivisions as u64 + 1;
                w.saturating_mul(w)
            }
        }
    }

    /// How many triangles [`Shape::primitive`] generates; `u64::MAX` when the count does
    /// not fit a `u64`. Counts below a shape's minimum (see [`Shape::validate`]) give the
    /// count of the nearest valid shape's formula, never a panic.
    pub fn triangle_count(&self) -> u64 {
        match *self {
            Shape::Box { .. } => 12,
            Shape::Sphere {
                segments, rings, ..
            } => (2 * segments as u64).saturating_mul((rings as u64).saturating_sub(1)),
            Shape::Cylinder { segments, .. } => 4 * segments as u64,
            Shape::Capsule {
                segments,
                rings,
                height,
                ..
            } => {
                let (s, r) = (segments as u64, rings as u64);
                if height > 0.0 {
                    (4 * r).saturating_mul(s)
                } else {
                    s.saturating_mul((4 * r).saturating_sub(2))
                }
            }
            Shape::Cone { segments, .. } => 2 * segments as u64,
            Shape::Plane { subdivisions, .. } => {
                let n = subdivisions as u64;
                (2 * n).saturating_mul(n)
            }
        }
    }

    /// How many indices [`Shape::primitive`] generates (three per triangle; saturating).
    pub fn index_count(&self) -> u64 {
        self.triangle_count().saturating_mul(3)
    }

    /// The bytes [`Shape::primitive`] allocates for its vertex and index arrays
    /// (saturating): what a loader charges against its memory budget before generating
    /// the shape.
    pub fn byte_size(&self) -> u64 {
        self.vertex_count()
            .saturating_mul(BYTES_PER_VERTEX)
            .saturating_add(self.index_count().saturating_mul(4))
    }

    /// Generates the shape as an indexed triangle list with normals and UVs.
    pub fn primitive(&self) -> Result<Primitive, ShapeError> {
        self.validate()?;
        // Validated: both counts are small enough to allocate exactly once.
        let mut b =
            Builder::with_capacity(self.vertex_count() as usize, self.index_count() as usize);
        match *self {
            Shape::Box { size } => b.cuboid(size * 0.5),
            Shape::Sphere {
                radius,
                segments,
                rings,
            } => b.sphere(radius, segments, rings),
            Shape::Cylinder {
                radius,
                height,
                segments,
            } => b.cylinder(radius, height, segments),
            Shape::Capsule {
                radius,
                height,
                segments,
                rings,
            } => b.capsule(radius, height, segments, rings),
            Shape::Cone {
                radius,
                height,
                segments,
            } => b.cone(radius, height, segments),
            Shape::Plane { size, subdivisions } => b.plane(size, subdivisions),
        }
        debug_assert_eq!(b.positions.len() as u64, self.vertex_count());
        debug_assert_eq!(b.indices.len() as u64, 3 * self.triangle_count());
        Ok(Primitive {
            topology: Topology::Triangles,
            positions: b.positions,
            normals: b.normals,
            uvs: b.uvs,
            indices: Some(b.indices),
            ..Default::default()
        })
    }

    /// A one-primitive mesh named after the shape's kind.
    pub fn mesh(&self) -> Result<Mesh, ShapeError> {
        Ok(Mesh::from_primitive(
            Some(self.kind_name().to_owned()),
            self.primitive()?,
        ))
    }
}

#[derive(Default)]
struct Builder {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    indices: Vec<u32>,
}

/// The unit direction at longitude `phi` around +Y (φ = 0 is +Z, φ = π/2 is +X).
fn radial(phi: f32) -> Vec3 {
    let (s, c) = phi.sin_cos();
    Vec3::new(s, 0.0, c)
}

impl Builder {
    fn with_capacity(vertices: usize, indices: usize) -> Self {
        Builder {
            positions: Vec::with_capacity(vertices),
            normals: Vec::with_capacity(vertices),
            uvs: Vec::with_capacity(vertices),
            indices: Vec::with_capacity(indices),
        }
    }

    fn vertex(&mut self, p: Vec3, n: Vec3, uv: Vec2) -> u32 {
        let i = self.positions.len() as u32;
        self.positions.push(p);
        self.normals.push(n);
        self.uvs.push(uv);
        i
    }

    fn tri(&mut self, a: u32, b: u32, c: u32) {
        self.indices.extend_from_slice(&[a, b, c]);
    }

    /// Rows of `cols + 1` vertices (the seam duplicated for UVs); consecutive rows are
    /// joined by quads whose first row is above the second. `first_pole`/`last_pole`
    /// drop the triangles that collapse at a pole.
    fn grid(&mut self, first_row: u32, rows: u32, cols: u32, first_pole: bool, last_pole: bool) {
        let w = cols + 1;
        for i in 0..rows - 1 {
            for j in 0..cols {
                let a = first_row + i * w + j;
                let b = a + w;
                let c = b + 1;
                let d = a + 1;
                if !(last_pole && i == rows - 2) {
                    self.tri(a, b, c);
                }
                if !(first_pole && i == 0) {
                    self.tri(a, c, d);
                }
            }
        }
    }

    fn cuboid(&mut self, h: Vec3) {
        // (normal, right, up) with right × up = normal, so (0, 1, 2) is counter-clockwise.
        let faces = [
            (Vec3::X, -Vec3::Z, Vec3::Y),
            (-Vec3::X, Vec3::Z, Vec3::Y),
            (Vec3::Y, Vec3::X, -Vec3::Z),
            (-Vec3::Y, Vec3::X, Vec3::Z),
            (Vec3::Z, Vec3::X, Vec3::Y),
            (-Vec3::Z, -Vec3::X, Vec3::Y),
        ];
        for (n, r, u) in faces {
            let (c, r, u) = (n * h, r * h, u * h);
            let base = self.positions.len() as u32;
            self.vertex(c - r - u, n, Vec2::new(0.0, 1.0));
            self.vertex(c + r - u, n, Vec2::new(1.0, 1.0));
            self.vertex(c + r + u, n, Vec2::new(1.0, 0.0));
            self.vertex(c - r + u, n, Vec2::new(0.0, 0.0));
            self.tri(base, base + 1, base + 2);
            self.tri(base, base + 2, base + 3);
        }
    }

    fn sphere(&mut self, radius: f32, segments: u32, rings: u32) {
        for i in 0..=rings {
            let v = i as f32 / rings as f32;
            let (st, ct) = (v * PI).sin_cos();
            for j in 0..=segments {
                let u = j as f32 / segments as f32;
                let n = radial(u * TAU) * st + Vec3::Y * ct;
                self.vertex(n * radius, n, Vec2::new(u, v));
            }
        }
        self.grid(0, rings + 1, segments, true, true);
    }

    fn ring(&mut self, radius: f32, y: f32, segments: u32, normal: impl Fn(Vec3) -> Vec3, v: f32) {
        for j in 0..=segments {
            let u = j as f32 / segments as f32;
            let d = radial(u * TAU);
            self.vertex(d * radius + Vec3::Y * y, normal(d), Vec2::new(u, v));
        }
    }

    /// A flat disc at height `y` facing `+Y` (`up`) or `−Y`.
    fn cap(&mut self, radius: f32, y: f32, segments: u32, up: bool) {
        let n = if up { Vec3::Y } else { -Vec3::Y };
        let centre = self.vertex(Vec3::Y * y, n, Vec2::splat(0.5));
        let first = self.positions.len() as u32;
        for j in 0..=segments {
            let d = radial(j as f32 / segments as f32 * TAU);
            // Seen from outside the disc's texture is not mirrored.
            let uv = Vec2::new(0.5 + 0.5 * d.x, 0.5 + if up { 0.5 } else { -0.5 } * d.z);
            self.vertex(d * radius + Vec3::Y * y, n, uv);
        }
        for j in 0..segments {
            let (a, b) = (first + j, first + j + 1);
            if up {
                self.tri(centre, a, b);
            } else {
                self.tri(centre, b, a);
            }
        }
    }

    fn cylinder(&mut self, radius: f32, height: f32, segments: u32) {
        let h = height * 0.5;
        self.ring(radius, h, segments, |d| d, 0.0);
        self.ring(radius, -h, segments, |d| d, 1.0);
        self.grid(0, 2, segments, false, false);
        self.cap(radius, h, segments, true);
        self.cap(radius, -h, segments, false);
    }

    fn capsule(&mut self, radius: f32, height: f32, segments: u32, rings: u32) {
        let h = height * 0.5;
        let total = height + 2.0 * radius;
        let mut rows = 0;
        let mut row = |b: &mut Self, theta: f32, centre: f32| {
            let (st, ct) = theta.sin_cos();
            for j in 0..=segments {
                let u = j as f32 / segments as f32;
                let n = radial(u * TAU) * st + Vec3::Y * ct;
                let p = n * radius + Vec3::Y * centre;
                b.vertex(p, n, Vec2::new(u, (h + radius - p.y) / total));
            }
            rows += 1;
        };
        for i in 0..=rings {
            row(self, i as f32 / rings as f32 * PI * 0.5, h);
        }
        let start = if height > 0.0 { 0 } else { 1 };
        for i in start..=rings {
            row(self, PI * 0.5 + i as f32 / rings as f32 * PI * 0.5, -h);
        }
        self.grid(0, rows, segments, true, true);
    }

    fn cone(&mut self, radius: f32, height: f32, segments: u32) {
        let h = height * 0.5;
        let slope = |d: Vec3| (d * height + Vec3::Y * radius).normalize();
        let apex0 = self.positions.len() as u32;
        for j in 0..segments {
            let u = (j as f32 + 0.5) / segments as f32;
            self.vertex(Vec3::Y * h, slope(radial(u * TAU)), Vec2::new(u, 0.0));
        }
        let base0 = self.positions.len() as u32;
        self.ring(radius, -h, segments, slope, 1.0);
        for j in 0..segments {
            self.tri(apex0 + j, base0 + j, base0 + j + 1);
        }
        self.cap(radius, -h, segments, false);
    }

    fn plane(&mut self, size: Vec2, n: u32) {
        for i in 0..=n {
            let u = i as f32 / n as f32;
            for j in 0..=n {
                let v = j as f32 / n as f32;
                let p = Vec3::new((u - 0.5) * size.x, 0.0, (v - 0.5) * size.y);
                self.vertex(p, Vec3::Y, Vec2::new(u, v));
            }
        }
        let w = n + 1;
        for i in 0..n {
            for j in 0..n {
                let a = i * w + j;
                let (b, c, d) = (a + 1, a + w + 1, a + w);
                self.tri(a, b, c);
                self.tri(a, c, d);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_shapes() -> Vec<Shape> {
        vec![
            Shape::cuboid(Vec3::new(1.0, 2.0, 3.0)),
            Shape::Sphere {
                radius: 1.5,
                segments: 12,
                rings: 7,
            },
            Shape::Cylinder {
                radius: 0.5,
                height: 2.0,
                segments: 10,
            },
            Shape::Capsule {
                radius: 0.5,
                height: 1.0,
                segments: 9,
                rings: 4,
            },
            Shape::Capsule {
                radius: 0.5,
                height: 0.0,
                segments: 9,
                rings: 4,
            },
            Shape::Cone {
                radius: 1.0,
                height: 2.0,
                segments: 11,
            },
            Shape::Plane {
                size: Vec2::new(2.0, 3.0),
                subdivisions: 4,
            },
        ]
    }

    /// The point the shape's outward normals point away from (for a plane: below it).
    fn inside(shape: &Shape, p: Vec3) -> Vec3 {
        match *shape {
            Shape::Capsule { height, .. } => Vec3::Y * p.y.clamp(-height * 0.5, height * 0.5),
            Shape::Plane { .. } => Vec3::new(p.x, -1.0, p.z),
            _ => Vec3::ZERO,
        }
    }

    #[test]
    fn counts_match_the_formulas() {
        for s in all_shapes() {
            let p = s.primitive().unwrap();
            p.validate().unwrap();
            assert_eq!(p.positions.len() as u64, s.vertex_count(), "{s:?}");
            assert_eq!(p.element_count() as u64, 3 * s.triangle_count(), "{s:?}");
            assert_eq!(p.normals.len(), p.positions.len());
            assert_eq!(p.uvs.len(), p.positions.len());
        }
        // Hand-counted values.
        assert_eq!(Shape::cuboid(Vec3::ONE).triangle_count(), 12);
        assert_eq!(
            Shape::Sphere {
                radius: 1.0,
                segments: 4,
                rings: 2
            }
            .triangle_count(),
            8
        );
        assert_eq!(
            Shape::Cylinder {
                radius: 1.0,
                height: 1.0,
                segments: 3
            }
            .triangle_count(),
            12
        );
        assert_eq!(
            Shape::Cone {
                radius: 1.0,
                height: 1.0,
                segments: 3
            }
            .triangle_count(),
            6
        );
        assert_eq!(
            Shape::Plane {
                size: Vec2::ONE,
                subdivisions: 3
            }
            .triangle_count(),
            18
        );
    }

    #[test]
    fn faces_are_counter_clockwise_and_normals_point_outward() {
        for s in all_shapes() {
            let p = s.primitive().unwrap();
            for n in &p.normals {
                assert!(
                    (n.length() - 1.0).abs() < 1e-5,
                    "{s:?}: normal {n} not unit"
                );
            }
            for (i, &pos) in p.positions.iter().enumerate() {
                let out = pos - inside(&s, pos);
                assert!(
                    p.normals[i].dot(out) > 0.0,
                    "{s:?}: vertex {i} normal points inward"
                );
            }
            for t in p.indices.as_ref().unwrap().chunks(3) {
                let [a, b, c] = [0, 1, 2].map(|k| p.positions[t[k] as usize]);
                let face = (b - a).cross(c - a);
                assert!(face.length() > 1e-7, "{s:?}: degenerate triangle {t:?}");
                let centroid = (a + b + c) / 3.0;
                assert!(
                    face.dot(centroid - inside(&s, centroid)) > 0.0,
                    "{s:?}: triangle {t:?} is clockwise"
                );
                let avg = t.iter().map(|&k| p.normals[k as usize]).sum::<Vec3>();
                assert!(
                    face.dot(avg) > 0.0,
                    "{s:?}: triangle {t:?} disagrees with its normals"
                );
            }
        }
    }

    #[test]
    fn sizes_are_full_extents() {
        let b = Shape::cuboid(Vec3::new(1.0, 2.0, 3.0))
            .primitive()
            .unwrap()
            .bounds()
            .unwrap();
        assert_eq!(b.min, Vec3::new(-0.5, -1.0, -1.5));
        assert_eq!(b.max, Vec3::new(0.5, 1.0, 1.5));
        let c = Shape::Capsule {
            radius: 0.5,
            height: 1.0,
            segments: 8,
            rings: 3,
        }
        .primitive()
        .unwrap();
        let b = c.bounds().unwrap();
        assert!(
            (b.max.y - 1.0).abs() < 1e-6 && (b.min.y + 1.0).abs() < 1e-6,
            "{b:?}"
        );
        let cone = Shape::Cone {
            radius: 2.0,
            height: 4.0,
            segments: 8,
        }
        .primitive()
        .unwrap();
        let b = cone.bounds().unwrap();
        assert_eq!((b.min.y, b.max.y), (-2.0, 2.0));
        let s = Shape::Sphere {
            radius: 2.0,
            segments: 8,
            rings: 4,
        }
        .primitive()
        .unwrap();
        for p in &s.positions {
            assert!((p.length() - 2.0).abs() < 1e-5);
        }
    }

    #[test]
    fn huge_counts_are_errors_before_allocation_and_never_wrap() {
        let max = u32::MAX;
        let huge = [
            Shape::Plane {
                size: Vec2::ONE,
                subdivisions: max,
            },
            Shape::Sphere {
                radius: 1.0,
                segments: max,
                rings: max,
            },
            Shape::Capsule {
                radius: 1.0,
                height: 1.0,
                segments: max,
                rings: max,
            },
            Shape::Capsule {
                radius: 1.0,
                height: 0.0,
                segments: max,
                rings: max,
            },
        ];
        for s in huge {
            // (2³²)² does not fit a u64: the count saturates instead of wrapping to 0.
            assert_eq!(s.vertex_count(), u64::MAX, "{s:?}");
            assert_eq!(s.triangle_count(), u64::MAX, "{s:?}");
            assert_eq!(s.byte_size(), u64::MAX, "{s:?}");
            match s.primitive() {
                Err(ShapeError::TooManyVertices { shape, vertices }) => {
                    assert_eq!(shape, s.kind_name());
                    assert_eq!(vertices, u64::MAX);
                }
                other => panic!("{s:?}: {other:?}"),
            }
            let msg = s.validate().unwrap_err().to_string();
            assert!(
                msg.contains("16777216") && msg.contains("MAX_VERTICES"),
                "{msg}"
            );
        }
        // Counts that fit are exact: 2(2³²) + 2(2³² + 1) for a cylinder.
        let c = Shape::Cylinder {
            radius: 1.0,
            height: 1.0,
            segments: max,
        };
        assert_eq!(c.vertex_count(), 4 * (1u64 << 32) + 2);
        assert!(matches!(
            c.validate(),
            Err(ShapeError::TooManyVertices { vertices, .. }) if vertices == 4 * (1u64 << 32) + 2
        ));
        let cone = Shape::Cone {
            radius: 1.0,
            height: 1.0,
            segments: max,
        };
        assert_eq!(cone.vertex_count(), 3 * (max as u64) + 3);
        assert!(cone.validate().is_err());
    }

    #[test]
    fn the_vertex_limit_is_inclusive() {
        // 4096² = 2²⁴ vertices exactly: allowed (only validated here, not generated).
        let at = Shape::Plane {
            size: Vec2::ONE,
            subdivisions: 4095,
        };
        assert_eq!(at.vertex_count(), MAX_VERTICES as u64);
        at.validate().unwrap();
        assert_eq!(
            at.byte_size(),
            (MAX_VERTICES as u64) * BYTES_PER_VERTEX + 2 * 4095 * 4095 * 3 * 4
        );
        let over = Shape::Plane {
            size: Vec2::ONE,
            subdivisions: 4096,
        };
        assert_eq!(over.vertex_count(), 4097 * 4097);
        assert!(matches!(
            over.validate(),
            Err(ShapeError::TooManyVertices {
                vertices: 16_785_409,
                ..
            })
        ));
    }

    #[test]
    fn byte_size_is_what_the_primitive_allocates() {
        // Hand-counted: a 4×2 sphere has 5·3 = 15 vertices and 2·4·1 = 8 triangles.
        let s = Shape::Sphere {
            radius: 1.0,
            segments: 4,
            rings: 2,
        };
        assert_eq!(s.byte_size(), 15 * 32 + 8 * 3 * 4);
        for s in all_shapes() {
            let p = s.primitive().unwrap();
            let actual = p.positions.len() * 12
                + p.normals.len() * 12
                + p.uvs.len() * 8
                + p.indices.as_ref().unwrap().len() * 4;
            assert_eq!(s.byte_size(), actual as u64, "{s:?}");
            assert_eq!(s.index_count(), p.element_count() as u64, "{s:?}");
        }
    }

    #[test]
    fn counts_of_invalid_shapes_do_not_panic() {
        let s = Shape::Sphere {
            radius: 1.0,
            segments: 3,
            rings: 0,
        };
        assert_eq!(s.triangle_count(), 0);
        assert!(s.validate().is_err());
        let c = Shape::Capsule {
            radius: 1.0,
            height: 0.0,
            segments: 3,
            rings: 0,
        };
        assert_eq!(c.triangle_count(), 0);
        assert!(c.validate().is_err());
    }

    #[test]
    fn bad_parameters_are_errors() {
        let bad = [
            Shape::cuboid(Vec3::new(1.0, 0.0, 1.0)),
            Shape::cuboid(Vec3::new(1.0, f32::NAN, 1.0)),
            Shape::Sphere {
                radius: -1.0,
                segments: 8,
                rings: 4,
            },
            Shape::Sphere {
                radius: 1.0,
                segments: 2,
                rings: 4,
            },
            Shape::Sphere {
                radius: 1.0,
                segments: 8,
                rings: 1,
            },
            Shape::Cylinder {
                radius: 1.0,
                height: f32::INFINITY,
                segments: 8,
            },
            Shape::Capsule {
                radius: 1.0,
                height: -0.1,
                segments: 8,
                rings: 2,
            },
            Shape::Capsule {
                radius: 1.0,
                height: 1.0,
                segments: 8,
                rings: 0,
            },
            Shape::Cone {
                radius: 1.0,
                height: 1.0,
                segments: 0,
            },
            Shape::Plane {
                size: Vec2::ONE,
                subdivisions: 0,
            },
            Shape::Sphere {
                radius: 1.0,
                segments: 100_000,
                rings: 100_000,
            },
        ];
        for s in bad {
            let e = s.primitive().unwrap_err();
            assert!(e.to_string().starts_with(s.kind_name()), "{e}");
        }
    }
}
