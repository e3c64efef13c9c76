//! The [`Scene`]: nodes in a slotmap, their components, and the propagation cache.

use slotmap::SlotMap;

use crate::component::{Component, Components, Query};
use crate::id::{NodeKey, SceneTag};
use crate::node::Node;
use crate::propagate::Propagation;
use crate::{NodeId, Result, SceneError};

/// A scene: a forest of nodes, each with an optional name, a local [`Transform`](crate::Transform), ordered
/// children and any number of typed components.
///
/// Nodes are addressed by [`NodeId`]s. Every operation that takes an id checks it and
/// returns a [`SceneError`] for a stale or foreign one; every operation that can be
/// rejected (a cycle, a NaN transform, a singular matrix to invert) leaves the scene
/// exactly as it was.
///
/// World matrices are computed by [`Scene::update`] (fast, incremental) and read with
/// [`Scene::world`]; [`Scene::compute_world`] gives a fresh value at any time by walking the
/// ancestors, and [`Scene::traverse`] is the matrix-stack traversal.
///
/// ```
/// use armature_scenegraph::{Scene, Transform};
/// use glam::{Quat, Vec3};
///
/// let mut scene = Scene::new();
/// let base = scene.spawn_named("base", None, Transform::IDENTITY)?;
/// let arm = scene.spawn_named(
///     "upper_arm",
///     Some(base),
///     Transform::from_translation(Vec3::new(0.0, 10.0, 0.0)),
/// )?;
/// let hand = scene.spawn_named("hand", Some(arm), Transform::from_translation(Vec3::Y * 5.0))?;
/// scene.set_local(arm, Transform::from_translation(Vec3::Y * 10.0).with_rotation(Quat::from_rotation_z(90f32.to_radians())))?;
/// scene.update();
/// let p = scene.world(hand)?.translation;
/// assert!(p.abs_diff_eq(glam::Vec3A::new(-5.0, 10.0, 0.0), 1e-5));
/// assert_eq!(scene.find_path("base/upper_arm/hand")?, hand);
/// # Ok::<(), armature_scenegraph::SceneError>(())
/// ```
pub struct Scene {
    pub(crate) tag: SceneTag,
    pub(crate) nodes: SlotMap<NodeKey, Node>,
    pub(crate) roots: Vec<NodeKey>,
    pub(crate) components: Components,
    pub(crate) prop: Propagation,
    /// The meshes, materials and textures that nodes refer to.
    pub assets: crate::Assets,
    /// Hull points of meshes asked for their exact bounds ([`crate::bounds`]).
    pub(crate) hulls: crate::bounds::HullCache,
    /// Triangle hierarchies of meshes that were picked ([`crate::pick`]).
    pub(crate) bvhs: crate::pick::BvhCache,
}

impl Default for Scene {
    fn default() -> Self {
        Self::new()
    }
}

impl Scene {
    /// An empty scene.
    pub fn new() -> Self {
        Scene {
            tag: SceneTag::fresh(),
            nodes: SlotMap::with_key(),
            roots: Vec::new(),
            components: Components::default(),
            prop: Propagation::default(),
            assets: crate::Assets::default(),
            hulls: crate::bounds::HullCache::default(),
            bvhs: crate::pick::BvhCache::default(),
        }
    }

    /// An empty scene with room for `n` nodes.
    pub fn with_capacity(n: usize) -> Self {
        let mut s = Self::new();
        s.nodes.reserve(n);
        s.prop.reserve(n);
        s
    }

    /// Resolves an id to the slot key, rejecting stale and foreign ids.
    #[inline]
    pub(crate) fn key(&self, id: NodeId) -> Result<NodeKey> {
        if id.scene != self.tag {
            return Err(SceneError::ForeignNode(id));
        }
        if self.nodes.contains_key(id.key) {
            Ok(id.key)
        } else {
            Err(SceneError::StaleNode(id))
        }
    }

    #[inline]
    pub(crate) fn id(&self, key: NodeKey) -> NodeId {
        NodeId {
            key,
            scene: self.tag,
        }
    }

    #[inline]
    pub(crate) fn node(&self, id: NodeId) -> Result<&Node> {
        let k = self.key(id)?;
        Ok(&self.nodes[k])
    }

    /// A number that tells this scene from every other scene made in this process. Caches
    /// keyed by asset or node ids, such as a renderer's GPU copies, compare it to notice
    /// that they are handed a different scene.
    pub fn instance_id(&self) -> u32 {
        self.tag.0
    }

    /// `true` if `id` names a live node of this scene.
    pub fn contains(&self, id: NodeId) -> bool {
        self.key(id).is_ok()
    }

    /// The number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// `true` when the scene has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Every node id, in slot order (not hierarchy order; see [`Scene::iter_pre_order`]).
    pub fn ids(&self) -> impl ExactSizeIterator<Item = NodeId> + '_ {
        self.nodes.keys().map(|k| self.id(k))
    }

    /// The node's name, if it has one.
    pub fn name(&self, id: NodeId) -> Result<Option<&str>> {
        Ok(self.node(id)?.name.as_deref())
    }

    /// Sets or clears the node's name.
    pub fn set_name(&mut self, id: NodeId, name: Option<impl Into<String>>) -> Result<()> {
        let k = self.key(id)?;
        self.nodes[k].name = name.map(|n| n.into().into());
        Ok(())
    }

    // ----- components -------------------------------------------------------------------

    /// Attaches a component to a node, returning the one of the same type it replaces.
    ///
    /// ```
    /// # use armature_scenegraph::{Scene, Transform};
    /// struct Health(u32);
    /// let mut scene = Scene::new();
    /// let n = scene.spawn(None, Transform::IDENTITY)?;
    /// scene.insert(n, Health(3))?;
    /// scene.get_mut::<Health>(n)?.0 -= 1;
    /// assert_eq!(scene.get::<Health>(n)?.0, 2);
    /// # Ok::<(), armature_scenegraph::SceneError>(())
    /// ```
    pub fn insert<T: Component>(&mut self, id: NodeId, component: T) -> Result<Option<T>> {
        let k = self.key(id)?;
        Ok(self.components.map_or_insert::<T>().insert(k, component))
    }

    /// The node's component of type `T`; [`SceneError::MissingComponent`] if it has none.
    pub fn get<T: Component>(&self, id: NodeId) -> Result<&T> {
        let k = self.key(id)?;
        self.components
            .map::<T>()
            .and_then(|m| m.get(k))
            .ok_or(SceneError::MissingComponent {
                node: id,
                component: std::any::type_name::<T>(),
            })
    }

    /// The node's component of type `T`, mutably.
    pub fn get_mut<T: Component>(&mut self, id: NodeId) -> Result<&mut T> {
        let k = self.key(id)?;
        self.components
            .map_mut::<T>()
            .and_then(|m| m.get_mut(k))
            .ok_or(SceneError::MissingComponent {
                node: id,
                component: std::any::type_name::<T>(),
            })
    }

    /// `true` if the node has a component of type `T`.
    pub fn has<T: Component>(&self, id: NodeId) -> Result<bool> {
        let k = self.key(id)?;
        Ok(self
            .components
            .map::<T>()
            .is_some_and(|m| m.contains_key(k)))
    }

    /// Removes and returns the node's component of type `T`, if it had one.
    pub fn remove<T: Component>(&mut self, id: NodeId) -> Result<Option<T>> {
        let k = self.key(id)?;
        Ok(self.components.map_mut::<T>().and_then(|m| m.remove(k)))
    }

    /// Every node having a `T`, with it.
    pub fn iter<T: Component>(&self) -> impl Iterator<Item = (NodeId, &T)> + '_ {
        let tag = self.tag;
        self.components
            .map::<T>()
            .into_iter()
            .flat_map(|m| m.iter())
            .map(move |(key, c)| (NodeId { key, scene: tag }, c))
    }

    /// Every node having a `T`, with it, mutably.
    pub fn iter_mut<T: Component>(&mut self) -> impl Iterator<Item = (NodeId, &mut T)> + '_ {
        let tag = self.tag;
        self.components
            .map_mut::<T>()
            .into_iter()
            .flat_map(|m| m.iter_mut())
            .map(move |(key, c)| (NodeId { key, scene: tag }, c))
    }

    /// Every node having all the components of `Q`, which is `&T`, `Option<&T>` or a tuple
    /// of those.
    ///
    /// ```
    /// # use armature_scenegraph::{Scene, Transform};
    /// struct Mesh(&'static str);
    /// struct Material(&'static str);
    /// let mut scene = Scene::new();
    /// let a = scene.spawn(None, Transform::IDENTITY)?;
    /// let b = scene.spawn(None, Transform::IDENTITY)?;
    /// scene.insert(a, Mesh("cube"))?;
    /// scene.insert(a, Material("red"))?;
    /// scene.insert(b, Mesh("sphere"))?;
    /// let drawn: Vec<_> = scene
    ///     .query::<(&Mesh, &Material)>()
    ///     .map(|(_, (mesh, mat))| (mesh.0, mat.0))
    ///     .collect();
    /// assert_eq!(drawn, [("cube", "red")]);
    /// # Ok::<(), armature_scenegraph::SceneError>(())
    /// ```
    pub fn query<Q: Query>(&self) -> impl Iterator<Item = (NodeId, Q::Item<'_>)> + '_ {
        let tag = self.tag;
        let comps = &self.components;
        let keys: Box<dyn Iterator<Item = NodeKey> + '_> = if !Q::possible(comps) {
            Box::new(std::iter::empty())
        } else {
            Q::driver(comps).unwrap_or_else(|| Box::new(self.nodes.keys()))
        };
        keys.filter_map(move |key| {
            Q::fetch(comps, key).map(|item| (NodeId { key, scene: tag }, item))
        })
    }

    /// The type names of the components on a node (for debugging and tree dumps).
    pub fn component_names(&self, id: NodeId) -> Result<Vec<&'static str>> {
        let k = self.key(id)?;
        Ok(self.components.names_of(k))
    }
}
