//! Spawning many nodes in one call: a [`NodeBatch`] lists new nodes, each under an
//! existing node, an earlier node of the batch or the roots, and
//! [`Scene::spawn_batch`] checks them all and then spawns them all, or refuses and
//! changes nothing.
//!
//! The result is exactly that of spawning the nodes one by one in batch order with
//! [`Scene::spawn`] / [`Scene::spawn_named`]: the same ids, parents, child order and
//! locals. What a batch saves is the per-call work: the parents are looked up once per
//! batch entry without re-checking ids the batch made itself, each node's child list is
//! allocated at its final size, and the propagation order is invalidated once. Loaders
//! that build a whole file's hierarchy use it.

use crate::id::NodeKey;
use crate::node::{NONE, Node};
use crate::{NodeId, Result, Scene, SceneError, Transform};

/// Where a node of a [`NodeBatch`] goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BatchParent {
    /// A new last root.
    Root,
    /// The last child of a node already in the scene.
    Node(NodeId),
    /// The last child of the batch's node at this position (the value
    /// [`NodeBatch::push`] returned for it), which must come earlier in the batch.
    Earlier(usize),
}

/// One new node of a batch.
#[derive(Clone, Debug)]
struct BatchEntry<'a> {
    name: Option<&'a str>,
    parent: BatchParent,
    local: Transform,
}

/// New nodes to spawn together with [`Scene::spawn_batch`], in the order they are
/// spawned. Names are borrowed until the batch is spawned.
///
/// ```
/// use armature_scenegraph::{BatchParent, NodeBatch, Scene, Transform};
/// use glam::Vec3;
///
/// let mut scene = Scene::new();
/// let mut batch = NodeBatch::with_capacity(3);
/// let base = batch.push(Some("base"), BatchParent::Root, Transform::IDENTITY);
/// let arm = batch.push(
///     Some("arm"),
///     BatchParent::Earlier(base),
///     Transform::from_translation(Vec3::Y),
/// );
/// batch.push(None, BatchParent::Earlier(arm), Transform::from_translation(Vec3::Y));
/// let ids = scene.spawn_batch(batch)?;
/// assert_eq!(ids.len(), 3);
/// assert_eq!(scene.parent(ids[2])?, Some(ids[1]));
/// assert_eq!(scene.find_path("base/arm")?, ids[1]);
/// # Ok::<(), armature_scenegraph::SceneError>(())
/// ```
#[derive(Clone, Debug, Default)]
pub struct NodeBatch<'a> {
    entries: Vec<BatchEntry<'a>>,
}

impl<'a> NodeBatch<'a> {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty batch with room for `n` nodes.
    pub fn with_capacity(n: usize) -> Self {
        NodeBatch {
            entries: Vec::with_capacity(n),
        }
    }

    /// Adds a node (named, or unnamed for `None`) as the last child of `parent`; returns
    /// its position in the batch, which later entries name with [`BatchParent::Earlier`]
    /// and which indexes the ids [`Scene::spawn_batch`] returns. Nothing is checked until
    /// the batch is spawned.
    pub fn push(&mut self, name: Option<&'a str>, parent: BatchParent, local: Transform) -> usize {
        self.entries.push(BatchEntry {
            name,
            parent,
            local,
        });
        self.entries.len() - 1
    }

    /// The number of nodes in the batch.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// `true` when the batch has no nodes.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

/// A checked parent: a key already in the scene, or a batch position.
#[derive(Clone, Copy)]
enum Checked {
    Root,
    Scene(NodeKey),
    Batch(usize),
}

impl Scene {
    /// Spawns every node of `batch`, in batch order; returns their ids by batch position.
    ///
    /// All or nothing: every parent and every local transform is checked before anything
    /// changes, and a refused batch leaves the scene exactly as it was. The refusals are
    /// those of [`Scene::spawn`] — a stale or foreign parent id
    /// ([`SceneError::StaleNode`], [`SceneError::ForeignNode`]), an invalid transform
    /// ([`SceneError::InvalidTransform`], its reason naming the batch position) — and
    /// [`SceneError::BatchParent`] for an [`BatchParent::Earlier`] position that is not
    /// earlier in the batch. On success the scene is the one spawning the nodes one by one
    /// would have made: the same ids, parents, child order, names and (validated) locals.
    pub fn spawn_batch(&mut self, batch: NodeBatch<'_>) -> Result<Vec<NodeId>> {
        let mut entries = batch.entries;
        let n = entries.len();
        // Check everything first; count each batch node's children to size its list.
        let mut parents = Vec::with_capacity(n);
        let mut child_counts = vec![0u32; n];
        for (position, entry) in entries.iter_mut().enumerate() {
            let parent = match entry.parent {
                BatchParent::Root => Checked::Root,
                BatchParent::Node(id) => Checked::Scene(self.key(id)?),
                BatchParent::Earlier(p) if p < position => {
                    child_counts[p] += 1;
                    Checked::Batch(p)
                }
                BatchParent::Earlier(parent) => {
                    return Err(SceneError::BatchParent { position, parent });
                }
            };
            // Most batches hold values already checked (a loader's): those pass as they
            // are, without a round trip through `validated`'s result.
            if !entry.local.is_valid_as_is() {
                entry.local = entry.local.validated().map_err(|e| match e {
                    SceneError::InvalidTransform { node, reason } => SceneError::InvalidTransform {
                        node,
                        reason: format!("batch node {position}: {reason}"),
                    },
                    other => other,
                })?;
            }
            parents.push(parent);
        }
        // Nothing below can fail.
        self.nodes.reserve(n);
        let mut keys: Vec<NodeKey> = Vec::with_capacity(n);
        for ((entry, parent), &count) in entries.iter().zip(&parents).zip(&child_counts) {
            let parent = match *parent {
                Checked::Root => None,
                Checked::Scene(k) => Some(k),
                Checked::Batch(p) => Some(keys[p]),
            };
            let key = self.nodes.insert(Node {
                name: entry.name.map(compact_str::CompactString::from),
                parent,
                children: Vec::with_capacity(count as usize),
                local: entry.local,
                dense: NONE,
            });
            match parent {
                Some(p) => self.nodes[p].children.push(key),
                None => self.roots.push(key),
            }
            keys.push(key);
        }
        if n > 0 {
            self.prop.invalidate();
        }
        Ok(keys.into_iter().map(|k| self.id(k)).collect())
    }
}

#[cfg(test)]
mod tests {
    use glam::{Quat, Vec3};
    use proptest::prelude::*;

    use super::{BatchParent, NodeBatch};
    use crate::{NodeId, Scene, SceneError, Transform};

    /// Everything observable about a scene's nodes, with ids as (slot, generation) so
    /// two scenes compare: per node in slot order its id, name, parent, children and
    /// local; then the roots.
    type Shape = (
        Vec<(
            (u32, u32),
            Option<String>,
            Option<(u32, u32)>,
            Vec<(u32, u32)>,
            Transform,
        )>,
        Vec<(u32, u32)>,
    );

    fn shape(scene: &Scene) -> Shape {
        let ig = NodeId::index_and_generation;
        let nodes = scene
            .ids()
            .map(|id| {
                (
                    ig(id),
                    scene.name(id).unwrap().map(str::to_owned),
                    scene.parent(id).unwrap().map(ig),
                    scene.children(id).unwrap().map(ig).collect(),
                    scene.local(id).unwrap(),
                )
            })
            .collect();
        (nodes, scene.roots().map(ig).collect())
    }

    /// A scene with a few nodes and a freed slot (so spawning reuses slots).
    fn populated() -> (Scene, Vec<NodeId>) {
        let mut s = Scene::new();
        let a = s.spawn_named("a", None, Transform::IDENTITY).unwrap();
        let b = s
            .spawn(Some(a), Transform::from_translation(Vec3::X))
            .unwrap();
        let c = s.spawn_named("c", Some(a), Transform::IDENTITY).unwrap();
        let d = s.spawn(None, Transform::IDENTITY).unwrap();
        s.despawn(b).unwrap();
        (s, vec![a, c, d])
    }

    fn trs(i: usize) -> Transform {
        let f = i as f32;
        Transform::from_trs(
            Vec3::new(f, -f, 0.5 * f),
            Quat::from_rotation_y(0.1 * f),
            Vec3::splat(1.0 + 0.01 * f),
        )
    }

    /// The parent of the batch's node `i` by a rule: 0 root, 1 an existing node, else
    /// an earlier batch node.
    #[derive(Clone, Copy, Debug)]
    enum Rule {
        Root,
        Existing(usize),
        Earlier(usize),
    }

    fn resolve(rule: Rule, i: usize, existing: &[NodeId]) -> BatchParent {
        match rule {
            Rule::Root => BatchParent::Root,
            Rule::Existing(e) => BatchParent::Node(existing[e % existing.len()]),
            Rule::Earlier(_) if i == 0 => BatchParent::Root,
            Rule::Earlier(p) => BatchParent::Earlier(p % i),
        }
    }

    /// Spawns the same nodes one by one and as a batch on twin scenes; returns both
    /// scenes and both id lists.
    fn both(rules: &[Rule], names: &[Option<String>]) -> (Scene, Vec<NodeId>, Scene, Vec<NodeId>) {
        let (mut one, existing1) = populated();
        let mut ids1 = Vec::new();
        for (i, &rule) in rules.iter().enumerate() {
            let parent = match resolve(rule, i, &existing1) {
                BatchParent::Root => None,
                BatchParent::Node(id) => Some(id),
                BatchParent::Earlier(p) => Some(ids1[p]),
            };
            let id = match &names[i] {
                Some(n) => one.spawn_named(n.as_str(), parent, trs(i)),
                None => one.spawn(parent, trs(i)),
            }
            .unwrap();
            ids1.push(id);
        }
        let (mut two, existing2) = populated();
        let mut batch = NodeBatch::new();
        for (i, &rule) in rules.iter().enumerate() {
            let at = batch.push(names[i].as_deref(), resolve(rule, i, &existing2), trs(i));
            assert_eq!(at, i);
        }
        assert_eq!(batch.len(), rules.len());
        let ids2 = two.spawn_batch(batch).unwrap();
        (one, ids1, two, ids2)
    }

    #[test]
    fn a_batch_equals_spawning_one_by_one() {
        let rules = [
            Rule::Root,
            Rule::Earlier(0),
            Rule::Existing(0),
            Rule::Earlier(1),
            Rule::Earlier(0),
            Rule::Existing(2),
            Rule::Root,
            Rule::Earlier(3),
        ];
        let names: Vec<Option<String>> = (0..rules.len())
            .map(|i| (i % 3 != 1).then(|| format!("n{i}")))
            .collect();
        let (one, ids1, two, ids2) = both(&rules, &names);
        let ig = NodeId::index_and_generation;
        assert_eq!(
            ids1.iter().map(|&i| ig(i)).collect::<Vec<_>>(),
            ids2.iter().map(|&i| ig(i)).collect::<Vec<_>>()
        );
        assert_eq!(shape(&one), shape(&two));
        // Hand-checked: the freed slot 2 (b's) is reused first, by batch node 0.
        assert_eq!(ig(ids2[0]).0, 2);
        assert_eq!(two.parent(ids2[3]).unwrap(), Some(ids2[1]));
        assert_eq!(
            two.children(ids2[0]).unwrap().collect::<Vec<_>>(),
            vec![ids2[1], ids2[4]]
        );
        assert_eq!(two.find_path("a/n2").unwrap(), ids2[2]);
        assert_eq!(two.local(ids2[7]).unwrap(), trs(7));
        // The batch's nodes propagate like any others.
        let mut two = two;
        two.update();
        let w = two.world(ids2[3]).unwrap();
        let expected = trs(0).to_affine() * trs(1).to_affine() * trs(3).to_affine();
        assert!(w.abs_diff_eq(expected, 1e-4), "{w:?} vs {expected:?}");
    }

    #[test]
    fn an_empty_batch_spawns_nothing() {
        let (mut s, _) = populated();
        let before = shape(&s);
        assert_eq!(s.spawn_batch(NodeBatch::new()).unwrap(), vec![]);
        assert_eq!(shape(&s), before);
    }

    #[test]
    fn a_refused_batch_leaves_the_scene_unchanged() {
        let (mut s, existing) = populated();
        let before = shape(&s);
        let mut other = Scene::new();
        let foreign = other.spawn(None, Transform::IDENTITY).unwrap();
        let stale = {
            let id = s.spawn(None, Transform::IDENTITY).unwrap();
            s.despawn(id).unwrap();
            id
        };
        let before_stale = shape(&s);
        assert_eq!(
            before, before_stale,
            "a spawn and despawn leave no node behind"
        );
        let nan = Transform::from_translation(Vec3::new(f32::NAN, 0.0, 0.0));
        let cases: Vec<(BatchParent, Transform, &str)> = vec![
            (BatchParent::Node(stale), Transform::IDENTITY, "stale"),
            (BatchParent::Node(foreign), Transform::IDENTITY, "foreign"),
            (BatchParent::Earlier(2), Transform::IDENTITY, "itself"),
            (BatchParent::Earlier(7), Transform::IDENTITY, "later"),
            (BatchParent::Root, nan, "nan"),
        ];
        for (parent, local, what) in cases {
            let mut batch = NodeBatch::new();
            batch.push(Some("ok"), BatchParent::Root, Transform::IDENTITY);
            batch.push(None, BatchParent::Node(existing[0]), Transform::IDENTITY);
            batch.push(Some("bad"), parent, local);
            batch.push(None, BatchParent::Earlier(0), Transform::IDENTITY);
            let err = s.spawn_batch(batch).unwrap_err();
            match (what, &err) {
                ("stale", SceneError::StaleNode(id)) => assert_eq!(*id, stale),
                ("foreign", SceneError::ForeignNode(id)) => assert_eq!(*id, foreign),
                ("itself", SceneError::BatchParent { position, parent }) => {
                    assert_eq!((*position, *parent), (2, 2))
                }
                ("later", SceneError::BatchParent { position, parent }) => {
                    assert_eq!((*position, *parent), (2, 7))
                }
                ("nan", SceneError::InvalidTransform { node: None, reason }) => {
                    assert!(reason.starts_with("batch node 2: "), "{reason}")
                }
                _ => panic!("{what}: unexpected {err:?}"),
            }
            assert_eq!(shape(&s), before_stale, "{what}");
        }
        // The next spawn gets the id it would have got without the refusals.
        let (mut twin, _) = populated();
        let t = twin.spawn(None, Transform::IDENTITY).unwrap();
        twin.despawn(t).unwrap();
        let a = s.spawn(None, Transform::IDENTITY).unwrap();
        let b = twin.spawn(None, Transform::IDENTITY).unwrap();
        assert_eq!(a.index_and_generation(), b.index_and_generation());
    }

    #[test]
    fn a_nearly_unit_rotation_is_renormalised_as_spawn_does() {
        let q = Quat::from_xyzw(0.0, 0.0, 0.0, 1.0005);
        let local = Transform::from_trs(Vec3::ZERO, q, Vec3::ONE);
        let mut a = Scene::new();
        let one = a.spawn(None, local).unwrap();
        let mut b = Scene::new();
        let mut batch = NodeBatch::new();
        batch.push(None, BatchParent::Root, local);
        let two = b.spawn_batch(batch).unwrap()[0];
        assert_eq!(a.local(one).unwrap(), b.local(two).unwrap());
        assert_ne!(b.local(two).unwrap(), local, "renormalised");
    }

    fn rule() -> impl Strategy<Value = Rule> {
        prop_oneof![
            1 => Just(Rule::Root),
            1 => (0usize..3).prop_map(Rule::Existing),
            4 => (0usize..1000).prop_map(Rule::Earlier),
        ]
    }

    proptest! {
        /// Any forest spawned as a batch equals the same nodes spawned one by one.
        #[test]
        fn batch_and_one_by_one_agree(
            spec in proptest::collection::vec((rule(), proptest::option::of("[a-z]{1,3}")), 0..60)
        ) {
            let rules: Vec<Rule> = spec.iter().map(|(r, _)| *r).collect();
            let names: Vec<Option<String>> = spec.iter().map(|(_, n)| n.clone()).collect();
            let (one, ids1, two, ids2) = both(&rules, &names);
            let ig = NodeId::index_and_generation;
            prop_assert_eq!(
                ids1.iter().map(|&i| ig(i)).collect::<Vec<_>>(),
                ids2.iter().map(|&i| ig(i)).collect::<Vec<_>>()
            );
            prop_assert_eq!(shape(&one), shape(&two));
        }

        /// A batch with one bad entry anywhere changes nothing.
        #[test]
        fn a_bad_entry_anywhere_changes_nothing(
            rules in proptest::collection::vec(rule(), 1..30),
            bad_at in 0usize..30,
        ) {
            let (mut s, existing) = populated();
            let before = shape(&s);
            let bad_at = bad_at % rules.len();
            let mut batch = NodeBatch::new();
            for (i, &r) in rules.iter().enumerate() {
                let parent = if i == bad_at { BatchParent::Earlier(i) } else { resolve(r, i, &existing) };
                batch.push(None, parent, trs(i));
            }
            let err = s.spawn_batch(batch).unwrap_err();
            prop_assert_eq!(err, SceneError::BatchParent { position: bad_at, parent: bad_at });
            prop_assert_eq!(shape(&s), before);
        }
    }
}
