//! Mesh data: vertex attributes and indices per primitive, shared between nodes.
//!
//! A [`Mesh`] lives once in the scene's [`Assets`](crate::assets::Assets) and is referenced
//! by any number of nodes through a [`MeshRef`] component, so a mesh used by several nodes
//! is stored (and uploaded to a GPU) once and drawn instanced.

use glam::{Vec2, Vec3, Vec4};

use crate::asset_id::{MaterialId, MeshId};

/// Component: the node draws this mesh with its world matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MeshRef(pub MeshId);

/// How a primitive's vertices form shapes. glTF's strips, fans and loops are converted
/// to these lists by the loader.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Topology {
    /// One point per vertex.
    Points,
    /// One line per pair of vertices.
    Lines,
    /// One triangle per three vertices, counter-clockwise front faces.
    #[default]
    Triangles,
}

/// The topology in words, for messages: `points`, `lines`, `triangles`.
impl std::fmt::Display for Topology {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Topology::Points => "points",
            Topology::Lines => "lines",
            Topology::Triangles => "triangles",
        })
    }
}

/// Displacements of one morph target (empty vectors: the attribute is not displaced).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MorphTarget {
    /// Position displacements, one per vertex.
    pub positions: Vec<Vec3>,
    /// Normal displacements, one per vertex.
    pub normals: Vec<Vec3>,
    /// Tangent displacements (xyz), one per vertex.
    pub tangents: Vec<Vec3>,
}

/// One drawable part of a mesh, with one material.
///
/// Every non-empty attribute has exactly one entry per position ([`Primitive::validate`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Primitive {
    /// Points, lines or triangles.
    pub topology: Topology,
    /// Vertex positions (required).
    pub positions: Vec<Vec3>,
    /// Unit normals, or empty.
    pub normals: Vec<Vec3>,
    /// Tangents (xyz) with the bitangent sign in w, or empty.
    pub tangents: Vec<Vec4>,
    /// Texture coordinates set 0, or empty.
    pub uvs: Vec<Vec2>,
    /// Linear RGBA vertex colours, or empty.
    pub colors: Vec<Vec4>,
    /// Skinning joint indices (JOINTS_0), or empty.
    pub joints: Vec<[u16; 4]>,
    /// Skinning weights (WEIGHTS_0), or empty.
    pub weights: Vec<Vec4>,
    /// Joint indices of influences 5–8 (JOINTS_1), or empty.
    pub joints_1: Vec<[u16; 4]>,
    /// Weights of influences 5–8 (WEIGHTS_1), or empty.
    pub weights_1: Vec<Vec4>,
    /// Vertex indices; `None` draws the vertices in order.
    pub indices: Option<Vec<u32>>,
    /// The material, or `None` for the default material.
    pub material: Option<MaterialId>,
    /// Morph targets.
    pub morph_targets: Vec<MorphTarget>,
}

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Aabb {
    /// The box around `points`, or `None` if there are none (or a coordinate is NaN).
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Option<Aabb> {
        let mut it = points.into_iter();
        let first = it.next()?;
        let (min, max) = it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
        (min.is_finite() && max.is_finite()).then_some(Aabb { min, max })
    }

    /// The union of two boxes.
    pub fn union(self, other: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The centre.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }

    /// The box around this box transformed by `m`.
    pub fn transformed(&self, m: &glam::Affine3A) -> Aabb {
        Aabb::from_points(self.corners().map(|c| m.transform_point3(c))).unwrap_or(*self)
    }
}

/// Why a primitive's data is inconsistent.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum MeshError {
    /// An attribute has a different number of entries than `positions`.
    #[error("attribute {attribute} has {len} entries but the primitive has {vertices} positions")]
    AttributeLength {
        /// Which attribute.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// The number of positions.
        vertices: usize,
    },
    /// An index points past the last vertex.
    #[error(
        "index {index} at position {at} is out of range: the primitive has {vertices} vertices"
    )]
    IndexOutOfRange {
        /// The bad index.
        index: u32,
        /// Where in the index list.
        at: usize,
        /// The number of vertices.
        vertices: usize,
    },
    /// The number of indices (or vertices) does not fit the topology.
    #[error("{count} elements do not make whole {topology}")]
    Incomplete {
        /// The topology.
        topology: Topology,
        /// The element count.
        count: usize,
    },
}

impl Primitive {
    /// A triangle list from positions and indices, without other attributes.
    pub fn triangles(positions: Vec<Vec3>, indices: Vec<u32>) -> Self {
        Primitive {
            positions,
            indices: Some(indices),
            ..Default::default()
        }
    }

    /// The number of vertices drawn (indices, or positions when not indexed).
    pub fn element_count(&self) -> usize {
        self.indices.as_ref().map_or(self.positions.len(), Vec::len)
    }

    /// Every vertex attribute the type holds, by its glTF name (`POSITION`, `NORMAL`,
    /// `TANGENT`, `TEXCOORD_0`, `COLOR_0`, `JOINTS_0`, `WEIGHTS_0`, `JOINTS_1`,
    /// `WEIGHTS_1`), with how many values this primitive has for it (0: absent).
    ///
    /// ```
    /// use armature_scenegraph::Primitive;
    /// use glam::Vec3;
    /// let p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
    /// let present: Vec<&str> =
    ///     p.attribute_lengths().iter().filter(|a| a.1 > 0).map(|a| a.0).collect();
    /// assert_eq!(present, ["POSITION"]);
    /// ```
    pub fn attribute_lengths(&self) -> [(&'static str, usize); 9] {
        [
            ("POSITION", self.positions.len()),
            ("NORMAL", self.normals.len()),
            ("TANGENT", self.tangents.len()),
            ("TEXCOORD_0", self.uvs.len()),
            ("COLOR_0", self.colors.len()),
            ("JOINTS_0", self.joints.len()),
            ("WEIGHTS_0", self.weights.len()),
            ("JOINTS_1", self.joints_1.len()),
            ("WEIGHTS_1", self.weights_1.len()),
        ]
    }

    /// Checks attribute lengths, index ranges and whole primitives.
    pub fn validate(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        let check = |attribute, len: usize| {
            if len != 0 && len != n {
                Err(MeshError::AttributeLength {
                    attribute,
                    len,
                    vertices: n,
                })
            } else {
                Ok(())
            }
        };
        for (attribute, len) in self.attribute_lengths() {
            check(attribute, len)?;
        }
        for t in &self.morph_targets {
            check("morph target POSITION", t.positions.len())?;
            check("morph target NORMAL", t.normals.len())?;
            check("morph target TANGENT", t.tangents.len())?;
        }
        if let Some(idx) = &self.indices
            && let Some((at, &index)) = idx.iter().enumerate().find(|&(_, &i)| i as usize >= n)
        {
            return Err(MeshError::IndexOutOfRange {
                index,
                at,
                vertices: n,
            });
        }
        let count = self.element_count();
        let per = match self.topology {
            Topology::Points => 1,
            Topology::Lines => 2,
            Topology::Triangles => 3,
        };
        if !count.is_multiple_of(per) {
            return Err(MeshError::Incomplete {
                topology: self.topology,
                count,
            });
        }
        Ok(())
    }

    /// The bounding box of the positions.
    pub fn bounds(&self) -> Option<Aabb> {
        Aabb::from_points(self.positions.iter().copied())
    }

    /// `true` when the primitive has skinning influences (JOINTS_0 and WEIGHTS_0).
    pub fn is_skinned(&self) -> bool {
        !self.joints.is_empty() && !self.weights.is_empty()
    }

    /// Replaces the primitive by a non-indexed one with one face normal per triangle
    /// (glTF: "flat normals when NORMAL is missing"). Other attributes are unrolled too.
    /// Does nothing for points and lines.
    pub fn generate_flat_normals(&mut self) {
        if self.topology != Topology::Triangles {
            return;
        }
        let order: Vec<u32> = match self.indices.take() {
            Some(i) => i,
            None => (0..self.positions.len() as u32).collect(),
        };
        fn unroll<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            if !v.is_empty() {
                *v = order.iter().map(|&i| v[i as usize]).collect();
            }
        }
        unroll(&mut self.positions, &order);
        unroll(&mut self.tangents, &order);
        unroll(&mut self.uvs, &order);
        unroll(&mut self.colors, &order);
        unroll(&mut self.joints, &order);
        unroll(&mut self.weights, &order);
        unroll(&mut self.joints_1, &order);
        unroll(&mut self.weights_1, &order);
        for t in &mut self.morph_targets {
            unroll(&mut t.positions, &order);
            unroll(&mut t.normals, &order);
            unroll(&mut t.tangents, &order);
        }
        self.normals = self
            .positions
            .chunks(3)
            .flat_map(|tri| {
                let n = match tri {
                    [a, b, c] => (*b - *a).cross(*c - *a).normalize_or_zero(),
                    _ => Vec3::ZERO,
                };
                [n; 3]
            })
            .take(self.positions.len())
            .collect();
    }
}

/// A mesh: a list of primitives, each with its own material.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// The mesh's name.
    pub name: Option<String>,
    /// Its primitives.
    pub primitives: Vec<Primitive>,
    /// Default morph target weights.
    pub weights: Vec<f32>,
}

impl Mesh {
    /// A mesh of one primitive.
    pub fn from_primitive(name: Option<String>, primitive: Primitive) -> Self {
        Mesh {
            name,
            primitives: vec![primitive],
            weights: Vec::new(),
        }
    }

    /// The number of morph targets (the most of any primitive).
    pub fn morph_target_count(&self) -> usize {
        self.primitives
            .iter()
            .map(|p| p.morph_targets.len())
            .max()
            .unwrap_or(0)
    }

    /// The bounding box of all primitives.
    pub fn bounds(&self) -> Option<Aabb> {
        self.primitives
            .iter()
            .filter_map(Primitive::bounds)
            .reduce(Aabb::union)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_normals_of_a_ccw_triangle_point_up() {
        let mut p = Primitive::triangles(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
            vec![0, 1, 2, 0, 2, 3],
        );
        p.generate_flat_normals();
        assert_eq!(p.positions.len(), 6);
        assert!(p.indices.is_none());
        assert_eq!(&p.normals[..3], &[Vec3::Z; 3]);
        assert_eq!(&p.normals[3..], &[Vec3::X; 3]);
        p.validate().unwrap();
    }

    #[test]
    fn validation_catches_bad_data() {
        let mut p = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 3]);
        assert!(matches!(
            p.validate(),
            Err(MeshError::IndexOutOfRange {
                index: 3,
                at: 2,
                ..
            })
        ));
        p.indices = Some(vec![0, 1]);
        assert!(matches!(p.validate(), Err(MeshError::Incomplete { .. })));
        p.indices = None;
        p.normals = vec![Vec3::Z];
        assert!(matches!(
            p.validate(),
            Err(MeshError::AttributeLength {
                attribute: "NORMAL",
                ..
            })
        ));
    }

    #[test]
    fn bounds_transform() {
        let b = Aabb {
            min: Vec3::splat(-1.0),
            max: Vec3::splat(1.0),
        };
        let t = b.transformed(&glam::Affine3A::from_translation(Vec3::X * 2.0));
        assert_eq!(t.min, Vec3::new(1.0, -1.0, -1.0));
    }
}
