//! MikkTSpace tangents for primitives that need them: glTF asks a client to compute
//! tangents with MikkTSpace when a normal-mapped primitive has no `TANGENT` (glTF 2.0
//! §3.7.2.1, "When tangents are not specified, client implementations SHOULD calculate
//! tangents using default MikkTSpace algorithms with the specified vertex positions,
//! normals, and texture coordinates associated with the normal texture").
//!
//! The algorithm is `bevy_mikktspace` (a safe-Rust port of Mikkelsen's reference code,
//! byte-identical to it on x86; the older `mikktspace` crate is unsafe C-style code, last
//! released in 2021). It works per face corner; a vertex shared by corners whose tangent
//! spaces differ (a UV seam not split in the file) keeps the last corner's, the same
//! simplification engines make for indexed meshes.

use armature_scenegraph::{Primitive, Topology};
use glam::{Vec2, Vec3, Vec4};

/// Why tangents could not be generated for a primitive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TangentsSkipped {
    /// Not a triangle list.
    NotTriangles,
    /// No normals.
    NoNormals,
    /// No texture coordinates for the normal texture's set.
    NoTexCoords,
}

impl std::fmt::Display for TangentsSkipped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TangentsSkipped::NotTriangles => "it is not a triangle list",
            TangentsSkipped::NoNormals => "it has no normals",
            TangentsSkipped::NoTexCoords => "it has no texture coordinates",
        })
    }
}

struct Faces<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    uvs: &'a [Vec2],
    indices: Option<&'a [u32]>,
    out: Vec<Vec4>,
}

impl Faces<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        let corner = face * 3 + vert;
        self.indices.map_or(corner, |i| i[corner] as usize)
    }
}

impl bevy_mikktspace::Geometry for Faces<'_> {
    fn num_faces(&self) -> usize {
        self.indices.map_or(self.positions.len(), <[u32]>::len) / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.vertex(face, vert)].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals[self.vertex(face, vert)].to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.vertex(face, vert)].to_array()
    }

    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        let v = self.vertex(face, vert);
        if let Some(ts) = tangent_space {
            self.out[v] = Vec4::from_array(ts.tangent_encoded());
        }
    }
}

/// Computes `p.tangents` with MikkTSpace from its positions, normals and `uvs` (the
/// normal texture's coordinate set; the primitive's own `uvs` are set 0). A vertex no
/// face gives a tangent (unreferenced, or only in degenerate faces) gets `(1, 0, 0, 1)`.
/// The primitive must be valid (indices in range, attribute lengths equal).
///
/// # Errors
/// When the primitive is not a triangle list or lacks normals or coordinates; `p` is
/// then unchanged.
pub fn generate(p: &mut Primitive, uvs: &[Vec2]) -> Result<(), TangentsSkipped> {
    if p.topology != Topology::Triangles {
        return Err(TangentsSkipped::NotTriangles);
    }
    let n = p.positions.len();
    if p.normals.len() != n {
        return Err(TangentsSkipped::NoNormals);
    }
    if uvs.len() != n {
        return Err(TangentsSkipped::NoTexCoords);
    }
    let mut faces = Faces {
        positions: &p.positions,
        normals: &p.normals,
        uvs,
        indices: p.indices.as_deref(),
        out: vec![Vec4::new(1.0, 0.0, 0.0, 1.0); n],
    };
    // The crate's error type has no variants: generation cannot fail.
    let _ = bevy_mikktspace::generate_tangents(&mut faces);
    p.tangents = faces.out;
    Ok(())
}

/// Generates the tangents of every primitive of `mesh` (file mesh `index`) whose material
/// has a normal texture and which has no `TANGENT`; a primitive that cannot have them is
/// drawn without its normal map, with a warning.
pub(crate) fn for_normal_maps(
    mesh: &mut armature_scenegraph::Mesh,
    index: usize,
    materials: &armature_scenegraph::Assets,
    warnings: &mut Vec<String>,
) {
    for (i, p) in mesh.primitives.iter_mut().enumerate() {
        let Some(normal_map) = p
            .material
            .and_then(|m| materials.materials.get(m))
            .and_then(|m| m.normal_texture.as_ref())
        else {
            continue;
        };
        if !p.tangents.is_empty() {
            continue;
        }
        let result = if normal_map.tex_coord == 0 {
            let uvs = std::mem::take(&mut p.uvs);
            let r = generate(p, &uvs);
            p.uvs = uvs;
            r
        } else {
            Err(TangentsSkipped::NoTexCoords)
        };
        if let Err(why) = result {
            warnings.push(format!(
                "meshes[{index}].primitives[{i}]: no MikkTSpace tangents for its normal texture \
                 (TEXCOORD_{}): {why}; it is drawn without the normal map",
                normal_map.tex_coord
            ));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit quad in the xy plane facing +z (corners (0,0), (1,0), (1,1), (0,1)) with
    /// the given texture coordinates at its corners. By hand: the tangent is dP/du, and
    /// w is +1 when N × T points along dP/dv (glTF's bitangent is cross(N, T) × w).
    fn quad(uvs: [[f32; 2]; 4]) -> Primitive {
        Primitive {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            normals: vec![Vec3::Z; 4],
            uvs: uvs.iter().map(|&u| Vec2::from_array(u)).collect(),
            indices: Some(vec![0, 1, 2, 0, 2, 3]),
            ..Default::default()
        }
    }

    #[test]
    fn quad_tangents_by_hand() {
        // u grows along +x, v along +y: dP/du = +x (T), dP/dv = +y; N × T = z × x = +y
        // equals dP/dv, so w = +1.
        let mut p = quad([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        let uvs = p.uvs.clone();
        generate(&mut p, &uvs).unwrap();
        for t in &p.tangents {
            assert!(t.truncate().abs_diff_eq(Vec3::X, 1e-6), "{t}");
            assert_eq!(t.w, 1.0);
        }
        // v grows along −y (the image's rows downwards): dP/dv = −y, N × T = +y, so the
        // bitangent sign is −1.
        let mut p = quad([[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]);
        let uvs = p.uvs.clone();
        generate(&mut p, &uvs).unwrap();
        for t in &p.tangents {
            assert!(t.truncate().abs_diff_eq(Vec3::X, 1e-6), "{t}");
            assert_eq!(t.w, -1.0);
        }
        // u along +y, v along −x: T = +y, N × T = z × y = −x = dP/dv, w = +1.
        let mut p = quad([[0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
        let uvs = p.uvs.clone();
        generate(&mut p, &uvs).unwrap();
        for t in &p.tangents {
            assert!(t.truncate().abs_diff_eq(Vec3::Y, 1e-6), "{t}");
            assert_eq!(t.w, 1.0);
        }
    }

    /// A sheared parallelogram: T is dP/du orthogonalised against N (Gram–Schmidt), here
    /// with u along (2, 1, 0) in the plane: T = (2, 1, 0) / √5.
    #[test]
    fn sheared_uvs_give_the_projected_tangent() {
        let mut p = Primitive {
            positions: vec![
                Vec3::ZERO,
                Vec3::new(2.0, 1.0, 0.0),
                Vec3::new(2.0, 2.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            normals: vec![Vec3::Z; 4],
            uvs: vec![
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
                Vec2::new(0.0, 1.0),
            ],
            indices: Some(vec![0, 1, 2, 0, 2, 3]),
            ..Default::default()
        };
        let uvs = p.uvs.clone();
        generate(&mut p, &uvs).unwrap();
        let want = Vec3::new(2.0, 1.0, 0.0).normalize();
        for t in &p.tangents {
            assert!(t.truncate().abs_diff_eq(want, 1e-5), "{t} against {want}");
            assert_eq!(t.w, 1.0);
        }
    }

    #[test]
    fn what_cannot_have_tangents_is_left_alone() {
        let mut p = quad([[0.0; 2]; 4]);
        p.normals.clear();
        let uvs = p.uvs.clone();
        assert_eq!(generate(&mut p, &uvs), Err(TangentsSkipped::NoNormals));
        assert!(p.tangents.is_empty());
        let mut p = quad([[0.0; 2]; 4]);
        assert_eq!(generate(&mut p, &[]), Err(TangentsSkipped::NoTexCoords));
        p.topology = Topology::Lines;
        let uvs = p.uvs.clone();
        assert_eq!(generate(&mut p, &uvs), Err(TangentsSkipped::NotTriangles));
    }
}
