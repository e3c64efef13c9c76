//! Switching a URDF robot between its two kinds of link geometry while it is drawn: the
//! visuals, the collision geometry, or both at once (RViz's "Visual Enabled" /
//! "Collision Enabled", urdf-viz's collision key; `armature view`'s `C`).
//!
//! A scene holds the kind it was loaded with ([`LoadOptions::collision`]). A
//! [`GeometrySwitch`] remembers each link's mesh at load, takes the other kind's meshes
//! from a second load of the same file ([`GeometrySwitch::other_options`], which a viewer
//! runs on another thread so no frame waits for it) with [`GeometrySwitch::attach`], and
//! then [`GeometrySwitch::show`] points each link's [`MeshRef`] at the kind asked for:
//! nothing is loaded or rebuilt on a switch, and switching back restores the very meshes
//! of the load. With both shown, a link's mesh is its visual primitives followed by its
//! collision primitives in one translucent orange material ([`COLLISION_COLOR`]), so the
//! visuals stay visible inside.
//!
//! ```
//! use armature_loader::link_geometry::{GeometrySwitch, LinkGeometry};
//! use armature_loader::LoadOptions;
//! use armature_loader::urdf::{UrdfOptions, from_str};
//! let text = r#"<robot name="r"><link name="base">
//!   <visual><geometry><box size="1 1 1"/></geometry></visual>
//!   <collision><geometry><box size="4 4 4"/></geometry></collision></link></robot>"#;
//! let opts = LoadOptions::default();
//! let mut loaded = from_str(text, None, &UrdfOptions::for_load(&opts))?.into_loaded();
//! let mut switch = GeometrySwitch::new(&loaded, &opts).expect("a URDF robot");
//! // The other kind, as a viewer loads it in the background:
//! let other = switch.other_options(&opts);
//! let other = from_str(text, None, &UrdfOptions::for_load(&other))?.into_loaded();
//! switch.attach(&mut loaded.scene, &other)?;
//! switch.show(&mut loaded.scene, LinkGeometry::Collision)?;
//! assert_eq!(loaded.scene.bounds().unwrap().max.x, 2.0);
//! switch.show(&mut loaded.scene, switch.shown().next())?; // Both
//! assert_eq!(switch.shown(), LinkGeometry::Both);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use armature_scenegraph::{
    AlphaMode, Material, MaterialId, Mesh, MeshId, MeshRef, NodeId, Scene, SceneError,
};
use glam::{Vec3, Vec4};

use crate::asset_copy::AssetCopier;
use crate::{Format, LoadOptions, Loaded};

/// Which geometry of a robot's links is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LinkGeometry {
    /// The `<visual>` elements (what a load draws by default).
    #[default]
    Visual,
    /// The `<collision>` elements (what `--collision` draws).
    Collision,
    /// Both: the visuals, with the collision geometry over them, translucent.
    Both,
}

impl LinkGeometry {
    /// The kind a load with `opts` draws: collision with [`LoadOptions::collision`].
    pub fn loaded_by(opts: &LoadOptions) -> LinkGeometry {
        if opts.collision {
            LinkGeometry::Collision
        } else {
            LinkGeometry::Visual
        }
    }

    /// The next kind of a toggle key: visual → collision → both → visual.
    pub fn next(self) -> LinkGeometry {
        match self {
            LinkGeometry::Visual => LinkGeometry::Collision,
            LinkGeometry::Collision => LinkGeometry::Both,
            LinkGeometry::Both => LinkGeometry::Visual,
        }
    }

    /// Its name in messages and a window title: `visual`, `collision`, `visual + collision`.
    pub fn label(self) -> &'static str {
        match self {
            LinkGeometry::Visual => "visual",
            LinkGeometry::Collision => "collision",
            LinkGeometry::Both => "visual + collision",
        }
    }
}

/// Its [`LinkGeometry::label`].
impl std::fmt::Display for LinkGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// The colour of collision geometry drawn over the visuals (RGBA, alpha-blended): the
/// translucent orange urdf-viz and MoveIt use for collision shapes.
pub const COLLISION_COLOR: Vec4 = Vec4::new(1.0, 0.45, 0.1, 0.45);

/// Why a switch could not be made; the scene is unchanged then.
#[derive(Debug, thiserror::Error)]
pub enum LinkGeometryError {
    /// The kind asked for needs the other kind's meshes, which are not attached yet.
    #[error("the {0} geometry is not loaded yet")]
    NotAttached(LinkGeometry),
    /// The second load does not have the same links as the first (the file changed in
    /// between?).
    #[error(
        "the second load of the robot has other links than the first ({found} nodes, expected {expected}; was the file changed?)"
    )]
    OtherLinks {
        /// The nodes the first load has.
        expected: usize,
        /// The nodes the second load has.
        found: usize,
    },
    /// The scene refused a node (the switch was made for another scene, or a link was
    /// despawned).
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// One link's meshes: as loaded, of the other kind (once attached), and both in one.
#[derive(Clone, Debug)]
struct LinkMeshes {
    node: NodeId,
    name: Option<String>,
    loaded: Option<MeshId>,
    other: Option<MeshId>,
    both: Option<MeshId>,
}

/// A robot's links with both kinds of geometry, to switch between (see the
/// [module docs](self)).
#[derive(Clone, Debug)]
pub struct GeometrySwitch {
    links: Vec<LinkMeshes>,
    loaded: LinkGeometry,
    shown: LinkGeometry,
    attached: bool,
}

impl GeometrySwitch {
    /// Remembers the links of `loaded`, a URDF robot (or xacro) loaded with `opts`, and
    /// their meshes. Make it before anything else is added to the scene (a grid, axes).
    /// `None` for other formats: only URDF links have the two kinds.
    pub fn new(loaded: &Loaded, opts: &LoadOptions) -> Option<GeometrySwitch> {
        if loaded.format != Format::Urdf {
            return None;
        }
        let scene = &loaded.scene;
        let links = scene
            .iter_pre_order()
            .map(|node| LinkMeshes {
                node,
                name: scene.name(node).ok().flatten().map(str::to_owned),
                loaded: scene.get::<MeshRef>(node).ok().map(|m| m.0),
                other: None,
                both: None,
            })
            .collect();
        let kind = LinkGeometry::loaded_by(opts);
        Some(GeometrySwitch {
            links,
            loaded: kind,
            shown: kind,
            attached: false,
        })
    }

    /// The kind drawn now.
    pub fn shown(&self) -> LinkGeometry {
        self.shown
    }

    /// Whether the other kind's meshes are attached, so that every kind can be shown.
    pub fn is_attached(&self) -> bool {
        self.attached
    }

    /// Whether showing `which` needs [`GeometrySwitch::attach`] first.
    pub fn needs_other(&self, which: LinkGeometry) -> bool {
        which != self.loaded && !self.attached
    }

    /// The options of the second load, which draws the other kind: `opts` (those of the
    /// first load) with [`LoadOptions::collision`] turned over.
    pub fn other_options(&self, opts: &LoadOptions) -> LoadOptions {
        LoadOptions {
            collision: self.loaded == LinkGeometry::Visual,
            ..opts.clone()
        }
    }

    /// Takes the other kind's meshes from `other` (the same file loaded with
    /// [`GeometrySwitch::other_options`]) into `scene`'s assets, with their materials and
    /// textures, and makes each link's combined mesh. Links are matched in hierarchy
    /// order, by name. Shows nothing new yet.
    ///
    /// # Errors
    /// [`LinkGeometryError::OtherLinks`] when `other`'s hierarchy is not the one loaded
    /// first; nothing is added to `scene` then.
    pub fn attach(&mut self, scene: &mut Scene, other: &Loaded) -> Result<(), LinkGeometryError> {
        let others: Vec<NodeId> = other.scene.iter_pre_order().collect();
        let same = others.len() == self.links.len()
            && others
                .iter()
                .zip(&self.links)
                .all(|(&n, l)| other.scene.name(n).ok().flatten() == l.name.as_deref());
        if !same {
            return Err(LinkGeometryError::OtherLinks {
                expected: self.links.len(),
                found: others.len(),
            });
        }
        for l in &self.links {
            if !scene.contains(l.node) {
                return Err(SceneError::StaleNode(l.node).into());
            }
        }
        let tint = scene.assets.materials.insert(collision_material());
        let mut copier = AssetCopier::default();
        for (l, &n) in self.links.iter_mut().zip(&others) {
            l.other = other
                .scene
                .get::<MeshRef>(n)
                .ok()
                .map(|m| copier.mesh(&other.scene, m.0, scene));
            let (visual, collision) = match self.loaded {
                LinkGeometry::Collision => (l.other, l.loaded),
                _ => (l.loaded, l.other),
            };
            l.both = combined(scene, visual, collision, tint);
        }
        self.attached = true;
        Ok(())
    }

    /// Shows `which`: points each link's [`MeshRef`] at its mesh of that kind (removing
    /// it from a link without one). Switching to the kind loaded first needs nothing
    /// attached and restores the load's meshes.
    ///
    /// # Errors
    /// [`LinkGeometryError::NotAttached`] for the other kind before
    /// [`GeometrySwitch::attach`]; a [`SceneError`] when a link's node is gone. The scene is
    /// unchanged then.
    pub fn show(
        &mut self,
        scene: &mut Scene,
        which: LinkGeometry,
    ) -> Result<(), LinkGeometryError> {
        if self.needs_other(which) {
            return Err(LinkGeometryError::NotAttached(which));
        }
        if let Some(l) = self.links.iter().find(|l| !scene.contains(l.node)) {
            return Err(SceneError::StaleNode(l.node).into());
        }
        for l in &self.links {
            let mesh = match which {
                _ if which == self.loaded => l.loaded,
                LinkGeometry::Both => l.both,
                _ => l.other,
            };
            match mesh {
                Some(m) => drop(scene.insert(l.node, MeshRef(m))?),
                None => drop(scene.remove::<MeshRef>(l.node)?),
            }
        }
        self.shown = which;
        Ok(())
    }
}

/// What a press of the toggle key (or a finished background load) did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Toggled {
    /// This kind is drawn now.
    Shown(LinkGeometry),
    /// The other kind is being loaded (on another thread); this kind is drawn when it is
    /// ready ([`GeometryToggle::poll`]).
    Loading(LinkGeometry),
    /// The other kind could not be loaded (the message, one line); the loaded kind stays.
    Failed(String),
}

/// The line a viewer prints: `showing the collision geometry`, `loading the collision
/// geometry (shown when ready)`, `cannot load the other geometry: …`.
impl std::fmt::Display for Toggled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Toggled::Shown(k) => write!(f, "showing the {k} geometry"),
            Toggled::Loading(k) => write!(f, "loading the {k} geometry (shown when ready)"),
            Toggled::Failed(e) => write!(f, "cannot load the other geometry: {e}"),
        }
    }
}

/// What the toggle key says for a scene that is not a URDF robot.
pub const NOT_A_ROBOT: &str =
    "C switches a URDF robot between visual, collision and both; this scene is not a URDF robot";

/// The viewer's collision key, without a window: each [`GeometryToggle::press`] moves
/// to the next [`LinkGeometry`]; the first press that needs the other kind starts its
/// load on a thread of its own and returns at once, and [`GeometryToggle::poll`] (once
/// a frame) attaches it and shows the kind asked for when the load is done. Presses
/// during the load choose the kind shown once it is done. A failed load is told once;
/// later presses say it again without retrying.
#[derive(Debug)]
pub struct GeometryToggle {
    switch: GeometrySwitch,
    path: std::path::PathBuf,
    opts: LoadOptions,
    pending: Option<(
        LinkGeometry,
        std::sync::mpsc::Receiver<crate::Result<Loaded>>,
    )>,
    failed: Option<String>,
}

impl GeometryToggle {
    /// The toggle of a robot loaded from `path` with `opts` (see [`GeometrySwitch::new`]:
    /// `None` unless it is a URDF robot).
    pub fn new(loaded: &Loaded, path: &std::path::Path, opts: &LoadOptions) -> Option<Self> {
        Some(GeometryToggle {
            switch: GeometrySwitch::new(loaded, opts)?,
            path: path.to_owned(),
            opts: opts.clone(),
            pending: None,
            failed: None,
        })
    }

    /// The kind drawn now.
    pub fn shown(&self) -> LinkGeometry {
        self.switch.shown()
    }

    /// A window title's part: empty for the visuals, else ` — collision` (or what is
    /// being loaded: ` — loading visual + collision…`).
    pub fn status(&self) -> String {
        match (&self.pending, self.shown()) {
            (Some((wanted, _)), _) => format!(" — loading {wanted}…"),
            (None, LinkGeometry::Visual) => String::new(),
            (None, k) => format!(" — {k}"),
        }
    }

    /// Whether the other kind is being loaded.
    pub fn is_loading(&self) -> bool {
        self.pending.is_some()
    }

    /// The key was pressed: shows the next kind, or starts loading what it needs.
    pub fn press(&mut self, scene: &mut Scene) -> Toggled {
        if let Some(e) = &self.failed {
            return Toggled::Failed(e.clone());
        }
        if let Some((wanted, _)) = &mut self.pending {
            *wanted = wanted.next();
            return Toggled::Loading(*wanted);
        }
        let next = self.switch.shown().next();
        if self.switch.needs_other(next) {
            let (tx, rx) = std::sync::mpsc::channel();
            let (path, opts) = (self.path.clone(), self.switch.other_options(&self.opts));
            std::thread::spawn(move || drop(tx.send(crate::load(&path, &opts))));
            self.pending = Some((next, rx));
            return Toggled::Loading(next);
        }
        self.show(scene, next)
    }

    /// Once a frame: when the background load is done, attaches it and shows the kind
    /// asked for (`Some` then); `None` while it runs or when none was started.
    pub fn poll(&mut self, scene: &mut Scene) -> Option<Toggled> {
        let (wanted, rx) = self.pending.as_ref()?;
        let result = match rx.try_recv() {
            Ok(r) => r.map_err(|e| e.to_string()),
            Err(std::sync::mpsc::TryRecvError::Empty) => return None,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                Err("the loading thread stopped".to_owned())
            }
        };
        let wanted = *wanted;
        self.pending = None;
        let attached =
            result.and_then(|other| self.switch.attach(scene, &other).map_err(|e| e.to_string()));
        Some(match attached {
            Ok(()) => self.show(scene, wanted),
            Err(e) => {
                self.failed = Some(e.clone());
                Toggled::Failed(e)
            }
        })
    }

    /// Blocks until a background load is done, then as [`GeometryToggle::poll`] (for
    /// tests and scripts; a viewer polls).
    pub fn wait(&mut self, scene: &mut Scene) -> Option<Toggled> {
        while self.pending.is_some() {
            if let Some(t) = self.poll(scene) {
                return Some(t);
            }
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        None
    }

    fn show(&mut self, scene: &mut Scene, which: LinkGeometry) -> Toggled {
        match self.switch.show(scene, which) {
            Ok(()) => Toggled::Shown(which),
            Err(e) => Toggled::Failed(e.to_string()),
        }
    }
}

/// The material of collision geometry drawn over the visuals.
fn collision_material() -> Material {
    let mut m = Material::from_color(Vec3::new(
        COLLISION_COLOR.x,
        COLLISION_COLOR.y,
        COLLISION_COLOR.z,
    ));
    m.base_color.w = COLLISION_COLOR.w;
    m.alpha_mode = AlphaMode::Blend;
    m.double_sided = true;
    m.name = Some("collision (over the visuals)".to_owned());
    m
}

/// One mesh of the visual primitives followed by the collision ones in `tint`; the one
/// that exists when only one does, `None` when neither does.
fn combined(
    scene: &mut Scene,
    visual: Option<MeshId>,
    collision: Option<MeshId>,
    tint: MaterialId,
) -> Option<MeshId> {
    let (v, c) = match (visual, collision) {
        (Some(v), Some(c)) => (v, c),
        (Some(v), None) => return Some(v),
        (None, c) => {
            let c = c?;
            let mut mesh = scene.assets.meshes.get(c).cloned()?;
            for p in &mut mesh.primitives {
                p.material = Some(tint);
            }
            return Some(scene.assets.meshes.insert(mesh));
        }
    };
    let mut mesh: Mesh = scene.assets.meshes.get(v).cloned()?;
    let extra = scene.assets.meshes.get(c)?.primitives.clone();
    mesh.primitives.extend(extra.into_iter().map(|mut p| {
        p.material = Some(tint);
        p
    }));
    mesh.name = mesh.name.map(|n| format!("{n} (visual + collision)"));
    Some(scene.assets.meshes.insert(mesh))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_toggle_cycles_through_the_three_kinds() {
        let mut k = LinkGeometry::Visual;
        let mut seen = Vec::new();
        for _ in 0..6 {
            seen.push(k);
            k = k.next();
        }
        use LinkGeometry::*;
        assert_eq!(seen, [Visual, Collision, Both, Visual, Collision, Both]);
        let opts = LoadOptions {
            collision: true,
            ..LoadOptions::default()
        };
        assert_eq!(LinkGeometry::loaded_by(&opts), Collision);
        assert_eq!(LinkGeometry::loaded_by(&LoadOptions::default()), Visual);
        assert_eq!(Both.label(), "visual + collision");
    }
}
