//! A ground plane under the model (`armature render --floor`), to catch its shadow and
//! to show where it stands.
//!
//! The floor is a grey square in the XZ plane (the renderer's world is y-up) whose top
//! touches the lowest point of the model's bounds, centred under the model and
//! [`FLOOR_SPAN`] times its largest extent wide, so the shadow of a key light 40° high
//! lands on it from any orbit angle. It is added after the camera's framing box is taken,
//! so framing still fits the model, not the floor.

use armature_scenegraph::shapes::Shape;
use armature_scenegraph::{Aabb, Material, MeshRef, NodeId, Scene, Transform};
use glam::{Vec2, Vec3, Vec4};

use crate::error::{RenderError, Result};

/// The floor's side, in units of the model's largest extent.
pub const FLOOR_SPAN: f32 = 6.0;

/// The floor's linear base colour: the built-in robot scene's floor.
const FLOOR_COLOR: Vec4 = Vec4::new(0.35, 0.35, 0.33, 1.0);

/// Adds a floor under `model` (world-space bounds) to `scene` as a new root node named
/// `floor`, and propagates it.
///
/// # Errors
/// [`RenderError::NonFiniteBounds`]; the scene is unchanged then.
pub fn add_floor(scene: &mut Scene, model: &Aabb) -> Result<NodeId> {
    let extent = (model.max - model.min).max_element();
    if !extent.is_finite() || !model.min.is_finite() {
        return Err(RenderError::NonFiniteBounds);
    }
    // A point or a flat model still gets a floor of a visible size.
    let side = FLOOR_SPAN * extent.max(1e-3);
    let center = (model.min + model.max) * 0.5;
    let shape = Shape::Plane {
        size: Vec2::splat(side),
        subdivisions: 1,
    };
    let Ok(mut mesh) = shape.mesh() else {
        return Err(RenderError::NonFiniteBounds);
    };
    let material = scene.assets.materials.insert(Material {
        name: Some("floor".into()),
        base_color: FLOOR_COLOR,
        metallic: 0.0,
        roughness: 0.9,
        ..Material::default()
    });
    for p in &mut mesh.primitives {
        p.material = Some(material);
    }
    let mesh = scene.assets.meshes.insert(mesh);
    let at = Vec3::new(center.x, model.min.y, center.z);
    let node = scene.spawn(None, Transform::from_translation(at))?;
    scene.insert(node, MeshRef(mesh))?;
    scene.set_name(node, Some("floor"))?;
    scene.update();
    Ok(node)
}

/// Removes a floor [`add_floor`] added (its node, mesh and material) and propagates.
///
/// # Errors
/// `floor` is not a node of `scene`.
pub fn remove_floor(scene: &mut Scene, floor: NodeId) -> Result<()> {
    let MeshRef(mesh) = *scene.get::<MeshRef>(floor)?;
    scene.despawn(floor)?;
    if let Some(m) = scene.assets.meshes.remove(mesh) {
        for material in m.primitives.iter().filter_map(|p| p.material) {
            scene.assets.materials.remove(material);
        }
    }
    scene.update();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene_bounds;

    #[test]
    fn the_floor_touches_the_bottom_of_the_model_and_spans_it() {
        let mut scene = Scene::new();
        let model = Aabb {
            min: Vec3::new(1.0, -2.0, 3.0),
            max: Vec3::new(3.0, 2.0, 4.0),
        };
        let node = add_floor(&mut scene, &model).unwrap();
        let b = scene_bounds(&scene).unwrap();
        // Flat at the model's lowest y, centred under it, 6 × 4 = 24 wide.
        assert_eq!((b.min.y, b.max.y), (-2.0, -2.0));
        assert!((b.min.x - (2.0 - 12.0)).abs() < 1e-5, "{b:?}");
        assert!((b.max.x - (2.0 + 12.0)).abs() < 1e-5, "{b:?}");
        assert!((b.min.z - (3.5 - 12.0)).abs() < 1e-5, "{b:?}");
        assert!((b.max.z - (3.5 + 12.0)).abs() < 1e-5, "{b:?}");
        assert_eq!(scene.name(node).unwrap(), Some("floor"));
        remove_floor(&mut scene, node).unwrap();
        assert_eq!(scene.node_count(), 0);
        assert!(scene.assets.meshes.is_empty() && scene.assets.materials.is_empty());
    }

    #[test]
    fn non_finite_bounds_are_refused_and_nothing_is_added() {
        let mut scene = Scene::new();
        let model = Aabb {
            min: Vec3::splat(f32::NAN),
            max: Vec3::ONE,
        };
        assert!(add_floor(&mut scene, &model).is_err());
        assert_eq!(scene.node_count(), 0);
        assert!(scene.assets.meshes.is_empty());
    }
}
