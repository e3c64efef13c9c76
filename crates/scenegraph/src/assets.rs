//! Shared data that nodes refer to: meshes, materials and textures.
//!
//! A scene's [`Assets`] holds each mesh, material and texture once, in [`AssetMap`]s
//! (slotmaps with their own generational ids). Nodes refer to them through components
//! ([`MeshRef`](crate::mesh::MeshRef), [`MaterialRef`](crate::material::MaterialRef)), so
//! a mesh used by a thousand nodes is stored once.
//!
//! Every asset carries a **revision**: a number that changes with every mutable access to
//! it ([`AssetMap::get_mut`], `map[id] = …`, [`AssetMap::iter_mut`], …). A consumer that
//! keeps a copy of an asset (a renderer's GPU buffers) remembers the revision it copied and
//! copies again when [`AssetMap::revision`] differs; [`AssetMap::last_revision`] tells in
//! one comparison whether anything in the map changed at all.
//!
//! ```
//! use armature_scenegraph::{Assets, Mesh, Primitive};
//! use glam::Vec3;
//!
//! let mut assets = Assets::default();
//! let tri = Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]);
//! let id = assets.meshes.insert(Mesh::from_primitive(None, tri));
//! let seen = assets.meshes.revision(id).unwrap();
//! assert_eq!(assets.meshes.revision(id), Some(seen)); // reading changes nothing
//! assets.meshes[id].primitives[0].positions[1] = Vec3::Z;
//! assert_ne!(assets.meshes.revision(id), Some(seen)); // a write is noticed
//! ```

use std::ops::{Index, IndexMut};

use slotmap::{Key, SlotMap};

use crate::material::{Material, Texture};
use crate::mesh::Mesh;
use crate::skin::Skin;

pub use crate::asset_id::{MaterialId, MeshId, SkinId, TextureId};

/// The scene's meshes, materials and textures.
#[derive(Clone, Debug, Default)]
pub struct Assets {
    /// Meshes.
    pub meshes: AssetMap<MeshId, Mesh>,
    /// Materials.
    pub materials: AssetMap<MaterialId, Material>,
    /// Textures.
    pub textures: AssetMap<TextureId, Texture>,
    /// Skins (joints and inverse bind matrices of skinned meshes).
    pub skins: AssetMap<SkinId, Skin>,
}

#[derive(Clone, Debug)]
struct Entry<V> {
    value: V,
    revision: u64,
}

/// A slotmap of assets that records a revision per asset (see the [module docs](self)).
///
/// The API is the subset of [`SlotMap`]'s that asset code uses; every method that hands
/// out `&mut V` counts as a change of that asset, whether or not the caller writes.
#[derive(Clone, Debug)]
pub struct AssetMap<K: Key, V> {
    slots: SlotMap<K, Entry<V>>,
    /// The last revision handed out; every mutation (insert, remove, mutable access)
    /// takes the next one.
    clock: u64,
}

impl<K: Key, V> Default for AssetMap<K, V> {
    fn default() -> Self {
        AssetMap {
            slots: SlotMap::with_key(),
            clock: 0,
        }
    }
}

impl<K: Key, V> AssetMap<K, V> {
    /// An empty map.
    pub fn new() -> Self {
        Self::default()
    }

    #[inline]
    fn tick(&mut self) -> u64 {
        self.clock += 1;
        self.clock
    }

    /// Stores an asset and returns its new id.
    pub fn insert(&mut self, value: V) -> K {
        let revision = self.tick();
        self.slots.insert(Entry { value, revision })
    }

    /// Removes an asset, returning it if it was there.
    pub fn remove(&mut self, id: K) -> Option<V> {
        let removed = self.slots.remove(id)?;
        self.tick();
        Some(removed.value)
    }

    /// The asset, if `id` is in the map.
    pub fn get(&self, id: K) -> Option<&V> {
        self.slots.get(id).map(|e| &e.value)
    }

    /// The asset, mutably; counts as a change (its revision moves on).
    pub fn get_mut(&mut self, id: K) -> Option<&mut V> {
        if !self.slots.contains_key(id) {
            return None;
        }
        let revision = self.tick();
        let e = self.slots.get_mut(id)?;
        e.revision = revision;
        Some(&mut e.value)
    }

    /// `true` if `id` is in the map.
    pub fn contains_key(&self, id: K) -> bool {
        self.slots.contains_key(id)
    }

    /// How many assets the map holds.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// `true` when the map holds nothing.
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// The ids, in slot order.
    pub fn keys(&self) -> impl Iterator<Item = K> + '_ {
        self.slots.keys()
    }

    /// The assets, in slot order.
    pub fn values(&self) -> impl Iterator<Item = &V> + '_ {
        self.slots.values().map(|e| &e.value)
    }

    /// Ids and assets, in slot order.
    pub fn iter(&self) -> impl Iterator<Item = (K, &V)> + '_ {
        self.slots.iter().map(|(k, e)| (k, &e.value))
    }

    /// Ids and assets, mutably; counts as a change of every asset.
    pub fn iter_mut(&mut self) -> impl Iterator<Item = (K, &mut V)> + '_ {
        let revision = self.tick();
        self.slots.iter_mut().map(move |(k, e)| {
            e.revision = revision;
            (k, &mut e.value)
        })
    }

    /// The assets, mutably; counts as a change of every asset.
    pub fn values_mut(&mut self) -> impl Iterator<Item = &mut V> + '_ {
        self.iter_mut().map(|(_, v)| v)
    }

    /// The asset's revision: it differs from every earlier value after any mutable access
    /// to the asset. `None` if `id` is not in the map.
    pub fn revision(&self, id: K) -> Option<u64> {
        self.slots.get(id).map(|e| e.revision)
    }

    /// The newest revision in the map: it moves on with every insert, remove and mutable
    /// access, so an unchanged value means nothing in the map changed.
    pub fn last_revision(&self) -> u64 {
        self.clock
    }
}

impl<K: Key, V> Index<K> for AssetMap<K, V> {
    type Output = V;

    /// The asset; panics if `id` is not in the map (use [`AssetMap::get`] for ids that
    /// may be stale).
    fn index(&self, id: K) -> &V {
        &self.slots[id].value
    }
}

impl<K: Key, V> IndexMut<K> for AssetMap<K, V> {
    /// The asset, mutably (a change, as [`AssetMap::get_mut`]); panics if `id` is not in
    /// the map.
    fn index_mut(&mut self, id: K) -> &mut V {
        let revision = self.tick();
        let e = &mut self.slots[id];
        e.revision = revision;
        &mut e.value
    }
}

impl<'a, K: Key, V> IntoIterator for &'a AssetMap<K, V> {
    type Item = (K, &'a V);
    type IntoIter = Box<dyn Iterator<Item = (K, &'a V)> + 'a>;

    fn into_iter(self) -> Self::IntoIter {
        Box::new(self.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Material, Primitive};
    use glam::Vec3;

    fn tri() -> Mesh {
        Mesh::from_primitive(
            None,
            Primitive::triangles(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![0, 1, 2]),
        )
    }

    #[test]
    fn every_mutable_access_moves_the_revision_on_and_reads_do_not() {
        let mut assets = Assets::default();
        let a = assets.meshes.insert(tri());
        let b = assets.meshes.insert(tri());
        let (ra, rb) = (
            assets.meshes.revision(a).unwrap(),
            assets.meshes.revision(b).unwrap(),
        );
        assert_ne!(ra, rb);
        let last = assets.meshes.last_revision();
        let _ = (
            &assets.meshes[a],
            assets.meshes.get(b),
            assets.meshes.iter().count(),
        );
        assert_eq!(assets.meshes.revision(a), Some(ra));
        assert_eq!(assets.meshes.last_revision(), last);

        assets.meshes.get_mut(a).unwrap().name = Some("a".into());
        let ra2 = assets.meshes.revision(a).unwrap();
        assert!(ra2 > ra && ra2 > rb);
        assert_eq!(assets.meshes.revision(b), Some(rb), "b was not touched");

        assets.meshes[b].name = Some("b".into());
        assert!(assets.meshes.revision(b).unwrap() > ra2);

        let before = assets.meshes.last_revision();
        for m in assets.meshes.values_mut() {
            m.name = None;
        }
        assert!(assets.meshes.revision(a).unwrap() > before);
        assert!(assets.meshes.revision(b).unwrap() > before);

        let before = assets.meshes.last_revision();
        assert!(assets.meshes.remove(a).is_some());
        assert!(assets.meshes.last_revision() > before);
        assert_eq!(assets.meshes.revision(a), None);
        assert!(assets.meshes.get_mut(a).is_none());
        assert_eq!(assets.meshes.len(), 1);
    }

    #[test]
    fn maps_are_independent() {
        let mut assets = Assets::default();
        let m = assets.materials.insert(Material::from_color(Vec3::X));
        let mesh_clock = assets.meshes.last_revision();
        assets.materials[m].metallic = 1.0;
        assert_eq!(assets.meshes.last_revision(), mesh_clock);
        assert_eq!(assets.materials.revision(m), Some(2));
    }
}
