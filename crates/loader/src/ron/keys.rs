//! Bit-exact identities of RON definitions, so that equal definitions share one asset:
//! two nodes with the same material definition get one material, the same built-in
//! shape with the same material one mesh. Floats compare by their bits (`-0.0` and
//! `0.0` stay apart, as `save` must write them back).

use armature_scenegraph::MaterialId;

use super::format::{AlphaDef, MaterialDef, MeshDef};

/// The identity of a built-in shape definition together with its material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct ShapeKey {
    /// Which shape (the variant's position).
    kind: u8,
    /// Its sizes (radius, height, extents), as bits; unused ones are 0.
    sizes: [u32; 3],
    /// Its segment, ring and subdivision counts; unused ones are 0.
    counts: [u32; 2],
    /// The material its primitives use.
    material: Option<MaterialId>,
}

impl ShapeKey {
    /// The key of a shape variant; `None` for `Gltf` and `Inline` meshes.
    pub(crate) fn new(def: &MeshDef, material: Option<MaterialId>) -> Option<Self> {
        let b = f32::to_bits;
        let (kind, sizes, counts) = match *def {
            MeshDef::Box { size } => (0, size.0.map(b), [0, 0]),
            MeshDef::Sphere {
                radius,
                segments,
                rings,
            } => (1, [b(radius), 0, 0], [segments, rings]),
            MeshDef::Cylinder {
                radius,
                height,
                segments,
            } => (2, [b(radius), b(height), 0], [segments, 0]),
            MeshDef::Capsule {
                radius,
                height,
                segments,
                rings,
            } => (3, [b(radius), b(height), 0], [segments, rings]),
            MeshDef::Cone {
                radius,
                height,
                segments,
            } => (4, [b(radius), b(height), 0], [segments, 0]),
            MeshDef::Plane { size, subdivisions } => {
                (5, [b(size.0), b(size.1), 0], [subdivisions, 0])
            }
            MeshDef::Gltf { .. }
            | MeshDef::Inline { .. }
            | MeshDef::Shared(_)
            | MeshDef::File { .. }
            | MeshDef::Parts(_) => return None,
        };
        Some(ShapeKey {
            kind,
            sizes,
            counts,
            material,
        })
    }
}

/// The identity of a material definition.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct MaterialKey {
    name: Option<String>,
    /// base colour (4), metallic, roughness, emissive (3), emissive strength, as bits.
    factors: [u32; 10],
    /// 0 opaque, 1 mask (with the cutoff's bits), 2 blend.
    alpha: (u8, u32),
    double_sided: bool,
    unlit: bool,
}

impl MaterialKey {
    /// The key of a material definition.
    pub(crate) fn new(m: &MaterialDef) -> Self {
        let (r, g, bl, a) = m.base_color;
        let (er, eg, eb) = m.emissive;
        let factors = [
            r,
            g,
            bl,
            a,
            m.metallic,
            m.roughness,
            er,
            eg,
            eb,
            m.emissive_strength,
        ]
        .map(f32::to_bits);
        let alpha = match m.alpha {
            AlphaDef::Opaque => (0, 0),
            AlphaDef::Mask(cutoff) => (1, cutoff.to_bits()),
            AlphaDef::Blend => (2, 0),
        };
        MaterialKey {
            name: m.name.clone(),
            factors,
            alpha,
            double_sided: m.double_sided,
            unlit: m.unlit,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ron::format::V3;

    #[test]
    fn equal_shapes_share_a_key_and_different_ones_do_not() {
        let a = MeshDef::Box {
            size: V3([1.0, 2.0, 3.0]),
        };
        let b = MeshDef::Box {
            size: V3([1.0, 2.0, 3.0]),
        };
        assert_eq!(ShapeKey::new(&a, None), ShapeKey::new(&b, None));
        let c = MeshDef::Box {
            size: V3([1.0, 2.0, -0.0]),
        };
        let d = MeshDef::Box {
            size: V3([1.0, 2.0, 0.0]),
        };
        assert_ne!(ShapeKey::new(&c, None), ShapeKey::new(&d, None));
        // A sphere and a cylinder with the same numbers are different shapes.
        let s = MeshDef::Sphere {
            radius: 1.0,
            segments: 8,
            rings: 0,
        };
        let y = MeshDef::Cylinder {
            radius: 1.0,
            height: 0.0,
            segments: 8,
        };
        assert_ne!(ShapeKey::new(&s, None), ShapeKey::new(&y, None));
    }

    #[test]
    fn materials_differ_by_any_field() {
        let base = MaterialDef::default();
        assert_eq!(MaterialKey::new(&base), MaterialKey::new(&base.clone()));
        let mut masked = base.clone();
        masked.alpha = AlphaDef::Mask(0.5);
        assert_ne!(MaterialKey::new(&base), MaterialKey::new(&masked));
        let mut other = masked.clone();
        other.alpha = AlphaDef::Mask(0.25);
        assert_ne!(MaterialKey::new(&masked), MaterialKey::new(&other));
        let mut named = base.clone();
        named.name = Some("steel".into());
        assert_ne!(MaterialKey::new(&base), MaterialKey::new(&named));
        let mut glowing = base.clone();
        glowing.emissive = (0.0, 0.0, 1.0);
        assert_ne!(MaterialKey::new(&base), MaterialKey::new(&glowing));
    }
}
