//! ECS-style component storage: one typed map per component type, keyed by node.
//!
//! Any `'static + Send + Sync` type is a component. Each type gets its own
//! [`slotmap::SecondaryMap`] keyed by the node's slot, so a lookup is an index and a
//! generation check, and despawning a node removes its components from every map.

use std::any::{Any, TypeId, type_name};
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use slotmap::SecondaryMap;

use crate::id::NodeKey;

/// Marker for types that can be stored on nodes. Implemented for every
/// `'static + Send + Sync` type; there is nothing to derive.
pub trait Component: Any + Send + Sync {}
impl<T: Any + Send + Sync> Component for T {}

trait Storage: Send + Sync {
    fn remove_node(&mut self, key: NodeKey);
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
    fn type_name(&self) -> &'static str;
    fn contains(&self, key: NodeKey) -> bool;
}

impl<T: Component> Storage for SecondaryMap<NodeKey, T> {
    fn remove_node(&mut self, key: NodeKey) {
        self.remove(key);
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
    fn type_name(&self) -> &'static str {
        type_name::<T>()
    }
    fn contains(&self, key: NodeKey) -> bool {
        self.contains_key(key)
    }
}

/// All component maps of a scene (opaque; reached through [`Scene`](crate::Scene)'s
/// methods).
#[doc(hidden)]
#[derive(Default)]
pub struct Components {
    maps: HashMap<TypeId, Box<dyn Storage>, BuildHasherDefault<TypeIdHasher>>,
}

/// A hasher for [`TypeId`] keys: a `TypeId` already is a hash of the type, so its bits
/// are used as they are (every component access looks its map up by `TypeId`; SipHash
/// would cost more than the rest of the lookup).
#[derive(Default)]
struct TypeIdHasher(u64);

impl Hasher for TypeIdHasher {
    fn write(&mut self, bytes: &[u8]) {
        // Not used by `TypeId` today; an FNV-1a fold keeps any other input well spread.
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }

    fn write_u64(&mut self, n: u64) {
        self.0 ^= n;
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

impl Components {
    pub(crate) fn map<T: Component>(&self) -> Option<&SecondaryMap<NodeKey, T>> {
        self.maps
            .get(&TypeId::of::<T>())
            .and_then(|s| s.as_any().downcast_ref())
    }

    pub(crate) fn map_mut<T: Component>(&mut self) -> Option<&mut SecondaryMap<NodeKey, T>> {
        self.maps
            .get_mut(&TypeId::of::<T>())
            .and_then(|s| s.as_any_mut().downcast_mut())
    }

    pub(crate) fn map_or_insert<T: Component>(&mut self) -> &mut SecondaryMap<NodeKey, T> {
        self.maps
            .entry(TypeId::of::<T>())
            .or_insert_with(|| Box::new(SecondaryMap::<NodeKey, T>::new()))
            .as_any_mut()
            .downcast_mut()
            .expect("component map keyed by its own TypeId")
    }

    pub(crate) fn remove_node(&mut self, key: NodeKey) {
        for s in self.maps.values_mut() {
            s.remove_node(key);
        }
    }

    /// Type names of the components a node has, sorted, for tree dumps.
    pub(crate) fn names_of(&self, key: NodeKey) -> Vec<&'static str> {
        let mut v: Vec<_> = self
            .maps
            .values()
            .filter(|s| s.contains(key))
            .map(|s| s.type_name())
            .collect();
        v.sort_unstable();
        v
    }
}

/// A component type (or several, as a tuple) that [`Scene::query`](crate::Scene::query)
/// can fetch together.
///
/// Implemented for `&T`, `Option<&T>` and tuples of up to four of those. The first
/// non-optional element drives the iteration (only nodes having it are visited), so put
/// the rarest component first.
pub trait Query {
    /// What one node yields.
    type Item<'a>;
    /// Fetches the item for one node, or `None` when a required component is missing.
    #[doc(hidden)]
    fn fetch(c: &Components, key: NodeKey) -> Option<Self::Item<'_>>;
    /// The keys to visit, if this query restricts them.
    #[doc(hidden)]
    fn driver(c: &Components) -> Option<Box<dyn Iterator<Item = NodeKey> + '_>>;
    /// `true` when the query can be answered at all (all required maps exist).
    #[doc(hidden)]
    fn possible(c: &Components) -> bool;
}

impl<T: Component> Query for &T {
    type Item<'a> = &'a T;
    fn fetch(c: &Components, key: NodeKey) -> Option<&T> {
        c.map::<T>()?.get(key)
    }
    fn driver(c: &Components) -> Option<Box<dyn Iterator<Item = NodeKey> + '_>> {
        Some(match c.map::<T>() {
            Some(m) => Box::new(m.keys()),
            None => Box::new(std::iter::empty()),
        })
    }
    fn possible(c: &Components) -> bool {
        c.map::<T>().is_some()
    }
}

impl<T: Component> Query for Option<&T> {
    type Item<'a> = Option<&'a T>;
    fn fetch(c: &Components, key: NodeKey) -> Option<Option<&T>> {
        Some(c.map::<T>().and_then(|m| m.get(key)))
    }
    fn driver(_: &Components) -> Option<Box<dyn Iterator<Item = NodeKey> + '_>> {
        None
    }
    fn possible(_: &Components) -> bool {
        true
    }
}

macro_rules! tuple_query {
    ($($name:ident),+) => {
        impl<$($name: Query),+> Query for ($($name,)+) {
            type Item<'a> = ($($name::Item<'a>,)+);
            fn fetch(c: &Components, key: NodeKey) -> Option<Self::Item<'_>> {
                Some(($($name::fetch(c, key)?,)+))
            }
            fn driver(c: &Components) -> Option<Box<dyn Iterator<Item = NodeKey> + '_>> {
                None$(.or_else(|| $name::driver(c)))+
            }
            fn possible(c: &Components) -> bool {
                true $(&& $name::possible(c))+
            }
        }
    };
}
tuple_query!(A);
tuple_query!(A, B);
tuple_query!(A, B, C);
tuple_query!(A, B, C, D);
