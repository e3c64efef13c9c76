//! Helpers drawn over the model: each node's frame as red-green-blue axes ([`add_axes`],
//! RViz's TF display: x red, y green, z blue) and a ground grid under the model
//! ([`add_grid`]) — `armature render --axes --grid`, `armature view --axes --grid`.
//!
//! Both are ordinary scene nodes (unlit materials, so their colours read the same from any
//! side) added after the camera's framing box is taken, and removed again with
//! [`Overlay::remove`]. An axis triad is a child of its node, so it follows every pose;
//! its length is [`AXES_SPAN`] of the model's largest extent whatever the node's scale.
//! The grid lies in the XZ plane (the renderer's world is y-up) at the model's lowest
//! point, its lines on multiples of a round cell size (1, 2 or 5 × 10ⁿ, about a tenth of
//! the model), so they pass through the world's origin as RViz's grid does.

use armature_scenegraph::shapes::Shape;
use armature_scenegraph::{
    Aabb, Material, MaterialId, Mesh, MeshId, MeshRef, NodeId, Primitive, Scene, Topology,
    Transform,
};
use glam::{Affine3A, Vec3, Vec4};

use crate::error::{RenderError, Result};

/// The length of an axis, in units of the model's largest extent.
pub const AXES_SPAN: f32 = 0.1;

/// The grid's half-width, in units of the model's largest extent (before rounding out to
/// whole cells).
pub const GRID_SPAN: f32 = 1.5;

/// Nodes, a mesh and materials added to a scene, to be taken out again.
#[derive(Clone, Debug, PartialEq)]
pub struct Overlay {
    nodes: Vec<NodeId>,
    mesh: MeshId,
    materials: Vec<MaterialId>,
}

impl Overlay {
    /// The nodes added.
    pub fn nodes(&self) -> &[NodeId] {
        &self.nodes
    }

    /// Removes the nodes, the mesh and the materials, and propagates.
    ///
    /// # Errors
    /// A node is no longer in `scene`; the others are still removed.
    pub fn remove(self, scene: &mut Scene) -> Result<()> {
        let mut first_error = None;
        for n in self.nodes {
            if let Err(e) = scene.despawn(n) {
                first_error.get_or_insert(e);
            }
        }
        scene.assets.meshes.remove(self.mesh);
        for m in self.materials {
            scene.assets.materials.remove(m);
        }
        scene.update();
        first_error.map_or(Ok(()), |e| Err(e.into()))
    }
}

/// An unlit material of a linear colour.
fn unlit(scene: &mut Scene, name: &str, rgb: Vec3) -> MaterialId {
    scene.assets.materials.insert(Material {
        name: Some(name.into()),
        base_color: rgb.extend(1.0),
        unlit: true,
        ..Material::default()
    })
}

/// The largest side of `model`, checked finite (at least a thousandth, so a point or a
/// flat model still gets helpers of a visible size).
fn extent(model: &Aabb) -> Result<f32> {
    let e = (model.max - model.min).max_element();
    if !e.is_finite() || !model.min.is_finite() {
        return Err(RenderError::NonFiniteBounds);
    }
    Ok(e.max(1e-3))
}

/// Adds an axis triad to every node of `scene` (as a child named `axes`, the x axis red,
/// y green, z blue), each axis [`AXES_SPAN`] of `model`'s largest extent long and a
/// twentieth of that thick, and propagates. A node whose world scale is zero on some axis
/// (it draws flat) gets none.
///
/// # Errors
/// [`RenderError::NonFiniteBounds`]; the scene is unchanged then.
pub fn add_axes(scene: &mut Scene, model: &Aabb) -> Result<Overlay> {
    let length = AXES_SPAN * extent(model)?;
    let thick = length / 20.0;
    let mut primitives = Vec::new();
    let mut materials = Vec::new();
    for ((name, axis), rgba) in [
        ("axis x", Vec3::X),
        ("axis y", Vec3::Y),
        ("axis z", Vec3::Z),
    ]
    .into_iter()
    .zip(AXIS_COLOURS)
    {
        let size = Vec3::splat(thick) + axis * (length - thick);
        let Ok(mut p) = Shape::cuboid(size).primitive() else {
            return Err(RenderError::NonFiniteBounds);
        };
        // From the origin along the axis (the thick cross-section centred on it).
        p.bake(Affine3A::from_translation(
            axis * (length * 0.5 - thick * 0.5),
        ));
        let m = unlit(scene, name, rgba.truncate());
        p.material = Some(m);
        materials.push(m);
        primitives.push(p);
    }
    let mesh = scene.assets.meshes.insert(Mesh {
        name: Some("axes".into()),
        primitives,
        weights: Vec::new(),
    });
    let targets: Vec<NodeId> = scene.iter_pre_order().collect();
    let mut nodes = Vec::with_capacity(targets.len());
    for target in targets {
        let Ok(world) = scene.world(target) else {
            continue;
        };
        let (scale, _, _) = world.to_scale_rotation_translation();
        let inverse = scale.recip();
        if !inverse.is_finite() {
            continue;
        }
        let added = scene
            .spawn(Some(target), Transform::IDENTITY.with_scale(inverse))
            .and_then(|n| {
                scene.insert(n, MeshRef(mesh))?;
                scene.set_name(n, Some("axes"))?;
                Ok(n)
            });
        match added {
            Ok(n) => nodes.push(n),
            Err(e) => {
                let overlay = Overlay {
                    nodes,
                    mesh,
                    materials,
                };
                let _ = overlay.remove(scene);
                return Err(e.into());
            }
        }
    }
    scene.update();
    Ok(Overlay {
        nodes,
        mesh,
        materials,
    })
}

/// The round cell size (1, 2 or 5 × 10ⁿ) nearest above a tenth of `extent`.
pub fn grid_cell(extent: f32) -> f32 {
    let want = extent / 10.0;
    let decade = 10f32.powf(want.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|&c| c >= want * 0.999)
        .unwrap_or(10.0 * decade)
}

/// Adds a ground grid under `model` (a root node named `grid` drawing grey lines in the
/// plane `y = model.min.y`, of [`grid_cell`] spacing, covering [`GRID_SPAN`] times the
/// model's extent each side of its centre) and propagates.
///
/// # Errors
/// [`RenderError::NonFiniteBounds`]; the scene is unchanged then.
pub fn add_grid(scene: &mut Scene, model: &Aabb) -> Result<Overlay> {
    let e = extent(model)?;
    let cell = grid_cell(e);
    let centre = model.center();
    let half = GRID_SPAN * e;
    // Whole cells, on multiples of `cell` from the world's origin.
    let (x0, x1) = (
        ((centre.x - half) / cell).floor() as i64,
        ((centre.x + half) / cell).ceil() as i64,
    );
    let (z0, z1) = (
        ((centre.z - half) / cell).floor() as i64,
        ((centre.z + half) / cell).ceil() as i64,
    );
    let mut positions = Vec::new();
    let (xa, xb, za, zb) = (
        x0 as f32 * cell,
        x1 as f32 * cell,
        z0 as f32 * cell,
        z1 as f32 * cell,
    );
    for i in x0..=x1 {
        let x = i as f32 * cell;
        positions.extend([Vec3::new(x, 0.0, za), Vec3::new(x, 0.0, zb)]);
    }
    for k in z0..=z1 {
        let z = k as f32 * cell;
        positions.extend([Vec3::new(xa, 0.0, z), Vec3::new(xb, 0.0, z)]);
    }
    let material = unlit(scene, "grid", Vec3::splat(0.18));
    let primitive = Primitive {
        topology: Topology::Lines,
        positions,
        material: Some(material),
        ..Primitive::default()
    };
    let mesh = scene.assets.meshes.insert(Mesh {
        name: Some("grid".into()),
        primitives: vec![primitive],
        weights: Vec::new(),
    });
    let placed = scene
        .spawn(None, Transform::from_translation(Vec3::Y * model.min.y))
        .and_then(|n| {
            scene.insert(n, MeshRef(mesh))?;
            scene.set_name(n, Some("grid"))?;
            Ok(n)
        });
    let node = match placed {
        Ok(n) => n,
        Err(err) => {
            scene.assets.meshes.remove(mesh);
            scene.assets.materials.remove(material);
            return Err(err.into());
        }
    };
    scene.update();
    Ok(Overlay {
        nodes: vec![node],
        mesh,
        materials: vec![material],
    })
}

/// Which helpers [`add_helpers`] adds (`--floor`, `--axes`, `--grid`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Extras {
    /// A floor under the model ([`crate::floor`]).
    pub floor: bool,
    /// Each node's axes ([`add_axes`]).
    pub axes: bool,
    /// A ground grid ([`add_grid`]).
    pub grid: bool,
}

impl Extras {
    /// Whether any is asked for.
    pub fn any(self) -> bool {
        self.floor || self.axes || self.grid
    }
}

/// What [`add_helpers`] put into a scene.
#[derive(Debug, Default)]
#[must_use = "the helpers stay in the scene until removed"]
pub struct Helpers {
    floor: Option<NodeId>,
    overlays: Vec<Overlay>,
}

impl Helpers {
    /// Takes them out of the scene again (and propagates).
    ///
    /// # Errors
    /// A helper's node was removed meanwhile.
    pub fn remove(self, scene: &mut Scene) -> Result<()> {
        for o in self.overlays.into_iter().rev() {
            o.remove(scene)?;
        }
        match self.floor {
            Some(f) => crate::floor::remove_floor(scene, f),
            None => Ok(()),
        }
    }
}

/// Adds what `extras` asks for around `model` (the box the camera frames): each node's
/// axes first (so the floor and the grid get none), then the floor and the grid.
///
/// # Errors
/// Bounds that are not finite; the scene is unchanged then.
pub fn add_helpers(scene: &mut Scene, model: &Aabb, extras: Extras) -> Result<Helpers> {
    fn fill(scene: &mut Scene, model: &Aabb, extras: Extras, helpers: &mut Helpers) -> Result<()> {
        if extras.axes {
            helpers.overlays.push(add_axes(scene, model)?);
        }
        if extras.floor {
            helpers.floor = Some(crate::floor::add_floor(scene, model)?);
        }
        if extras.grid {
            helpers.overlays.push(add_grid(scene, model)?);
        }
        Ok(())
    }
    let mut helpers = Helpers::default();
    match fill(scene, model, extras, &mut helpers) {
        Ok(()) => Ok(helpers),
        Err(e) => {
            helpers.remove(scene)?;
            Err(e)
        }
    }
}

/// The linear colours of the x, y and z axes (red, green, blue).
pub const AXIS_COLOURS: [Vec4; 3] = [
    Vec4::new(0.9, 0.05, 0.05, 1.0),
    Vec4::new(0.05, 0.8, 0.05, 1.0),
    Vec4::new(0.05, 0.15, 0.95, 1.0),
];

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    fn model() -> Aabb {
        Aabb {
            min: Vec3::new(-1.0, -2.0, 0.0),
            max: Vec3::new(1.0, 8.0, 1.0),
        }
    }

    #[test]
    fn round_cells() {
        assert_eq!(grid_cell(10.0), 1.0);
        assert_eq!(grid_cell(1.5), 0.2);
        assert!((grid_cell(0.37) - 0.05).abs() < 1e-7);
        assert_eq!(grid_cell(30.0), 5.0);
        assert_eq!(grid_cell(100.0), 10.0);
    }

    #[test]
    fn axes_follow_each_node_at_one_length_whatever_its_scale() {
        let mut scene = Scene::new();
        let root = scene
            .spawn(
                None,
                Transform::from_translation(Vec3::new(1.0, 2.0, 3.0))
                    .with_rotation(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2))
                    .with_scale(Vec3::splat(0.01)),
            )
            .unwrap();
        let child = scene
            .spawn(Some(root), Transform::from_translation(Vec3::X * 100.0))
            .unwrap();
        scene.update();
        let overlay = add_axes(&mut scene, &model()).unwrap();
        assert_eq!(overlay.nodes().len(), 2);
        assert_eq!(scene.node_count(), 4);
        // The model is 10 high: axes 1 long. The root is turned 90° about z, so its
        // x axis (red) points along world +Y from (1, 2, 3).
        let axes = overlay.nodes()[0];
        assert_eq!(scene.parent(axes).unwrap(), Some(root));
        let b = scene.node_bounds(axes).unwrap().unwrap();
        // From half a thickness behind the origin to one length less that.
        assert!((b.max.y - (2.0 + 0.975)).abs() < 1e-4, "{b:?}");
        assert!((b.max.z - (3.0 + 0.975)).abs() < 1e-4, "{b:?}");
        assert!((b.min.x - (1.0 - 0.975)).abs() < 1e-4, "{b:?}");
        let x_axis = &scene.assets.meshes.get(overlay.mesh).unwrap().primitives[0];
        let m = scene
            .assets
            .materials
            .get(x_axis.material.unwrap())
            .unwrap();
        assert_eq!(m.base_color, AXIS_COLOURS[0]);
        // The child sits at 100 × 0.01 = 1 along the root's x, i.e. (1, 3, 3).
        let b = scene.node_bounds(overlay.nodes()[1]).unwrap().unwrap();
        assert!((b.min.y - (3.0 - 0.025)).abs() < 1e-4, "{b:?}");
        assert_eq!(scene.parent(overlay.nodes()[1]).unwrap(), Some(child));
        overlay.remove(&mut scene).unwrap();
        assert_eq!(scene.node_count(), 2);
        assert!(scene.assets.meshes.is_empty() && scene.assets.materials.is_empty());
    }

    #[test]
    fn the_grid_lies_under_the_model_on_round_lines() {
        let mut scene = Scene::new();
        let overlay = add_grid(&mut scene, &model()).unwrap();
        let b = scene.bounds().unwrap();
        // Cell 1 (extent 10); half-width 15 around (0, 3, 0.5), out to whole cells.
        assert_eq!((b.min.y, b.max.y), (-2.0, -2.0));
        assert_eq!((b.min.x, b.max.x), (-15.0, 15.0));
        assert_eq!((b.min.z, b.max.z), (-15.0, 16.0));
        let mesh = scene.assets.meshes.get(overlay.mesh).unwrap();
        let p = &mesh.primitives[0];
        assert_eq!(p.topology, Topology::Lines);
        // 31 lines across x, 32 across z, two points each.
        assert_eq!(p.positions.len(), 2 * (31 + 32));
        assert!(
            p.positions
                .iter()
                .all(|v| v.x.fract() == 0.0 && v.z.fract() == 0.0)
        );
        overlay.remove(&mut scene).unwrap();
        assert_eq!(scene.node_count(), 0);
        let bad = Aabb {
            min: Vec3::NAN,
            max: Vec3::ONE,
        };
        assert!(add_grid(&mut scene, &bad).is_err() && add_axes(&mut scene, &bad).is_err());
        assert!(scene.assets.meshes.is_empty() && scene.assets.materials.is_empty());
    }
}
