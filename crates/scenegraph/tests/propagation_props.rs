//! Property tests: random edit sequences against a simple reference model.
//!
//! The model is a plain parent/children list. After every operation the scene's topology
//! must equal the model's, and after every update the three ways of getting a world
//! matrix must agree: `update()` (dense, incremental, maybe parallel) equals the
//! matrix-stack traversal bit for bit, and both equal `compute_world` and an independent
//! float64 product of the locals along the path.

use std::collections::HashMap;

use armature_scenegraph::glam::{Affine3A, DMat4, Quat, Vec3};
use armature_scenegraph::{NodeId, Scene, Transform};
use proptest::prelude::*;

#[derive(Clone, Debug)]
enum Op {
    Spawn {
        parent: Option<usize>,
        t: Transform,
    },
    SetParent {
        child: usize,
        parent: Option<usize>,
    },
    SetParentInPlace {
        child: usize,
        parent: Option<usize>,
    },
    Despawn(usize),
    DespawnRecursive(usize),
    SetLocal(usize, Transform),
    /// TRS locals through a `PoseWriter` (matrix transforms in the list are skipped).
    BulkSet(Vec<(usize, Transform)>),
    SetWorld(usize, Transform),
    Reorder(usize, usize),
    Update,
    UseStale,
}

fn arb_transform() -> impl Strategy<Value = Transform> {
    let v = || -5.0f32..5.0;
    let s = || prop_oneof![4 => 0.5f32..2.0, 1 => -2.0f32..-0.5];
    (
        (v(), v(), v()),
        (v(), v(), v(), -3.2f32..3.2),
        (s(), s(), s()),
        any::<bool>(),
    )
        .prop_map(|((x, y, z), (ax, ay, az, angle), (sx, sy, sz), shear)| {
            let axis = Vec3::new(ax, ay, az).try_normalize().unwrap_or(Vec3::Y);
            let trs = Transform::from_trs(
                Vec3::new(x, y, z),
                Quat::from_axis_angle(axis, angle),
                Vec3::new(sx, sy, sz),
            );
            if shear {
                let mut m = trs.to_affine();
                m.matrix3.y_axis.x += 0.3;
                Transform::Matrix(m)
            } else {
                trs
            }
        })
}

fn arb_op() -> impl Strategy<Value = Op> {
    let i = || 0usize..1000;
    let oi = || proptest::option::weighted(0.8, 0usize..1000);
    prop_oneof![
        6 => (oi(), arb_transform()).prop_map(|(parent, t)| Op::Spawn { parent, t }),
        3 => (i(), oi()).prop_map(|(child, parent)| Op::SetParent { child, parent }),
        3 => (i(), oi()).prop_map(|(child, parent)| Op::SetParentInPlace { child, parent }),
        1 => i().prop_map(Op::Despawn),
        1 => i().prop_map(Op::DespawnRecursive),
        4 => (i(), arb_transform()).prop_map(|(n, t)| Op::SetLocal(n, t)),
        3 => proptest::collection::vec((i(), arb_transform()), 0..12).prop_map(Op::BulkSet),
        2 => (i(), arb_transform()).prop_map(|(n, t)| Op::SetWorld(n, t)),
        1 => (i(), i()).prop_map(|(n, k)| Op::Reorder(n, k)),
        3 => Just(Op::Update),
        1 => Just(Op::UseStale),
    ]
}

/// The reference model: who is whose parent, in which order.
#[derive(Default, Clone, PartialEq, Debug)]
struct Model {
    parent: HashMap<NodeId, Option<NodeId>>,
    children: HashMap<Option<NodeId>, Vec<NodeId>>,
    live: Vec<NodeId>,
}

impl Model {
    fn pick(&self, i: usize) -> Option<NodeId> {
        (!self.live.is_empty()).then(|| self.live[i % self.live.len()])
    }
    fn is_ancestor_or_self(&self, a: NodeId, mut n: NodeId) -> bool {
        loop {
            if n == a {
                return true;
            }
            match self.parent[&n] {
                Some(p) => n = p,
                None => return false,
            }
        }
    }
    fn link(&mut self, c: NodeId, p: Option<NodeId>, at: Option<usize>) {
        let list = self.children.entry(p).or_default();
        let at = at.unwrap_or(list.len()).min(list.len());
        list.insert(at, c);
        self.parent.insert(c, p);
    }
    fn unlink(&mut self, c: NodeId) -> usize {
        let p = self.parent[&c];
        let list = self.children.get_mut(&p).unwrap();
        let at = list.iter().position(|&x| x == c).unwrap();
        list.remove(at);
        at
    }
    fn remove_subtree(&mut self, n: NodeId) {
        let kids = self.children.remove(&Some(n)).unwrap_or_default();
        for k in kids {
            self.remove_subtree(k);
        }
        self.parent.remove(&n);
        self.live.retain(|&x| x != n);
    }
}

fn snapshot(s: &Scene) -> Vec<(NodeId, Option<NodeId>, Transform)> {
    s.iter_pre_order()
        .map(|id| (id, s.parent(id).unwrap(), s.local(id).unwrap()))
        .collect()
}

fn dworld(s: &Scene, id: NodeId) -> DMat4 {
    let mut m = DMat4::IDENTITY;
    let mut path: Vec<NodeId> = s.ancestors(id).unwrap().collect();
    path.reverse();
    path.push(id);
    for n in path {
        m *= s.local(n).unwrap().to_mat4().as_dmat4();
    }
    m
}

fn close(a: &Affine3A, b: &DMat4, what: &str) -> Result<(), TestCaseError> {
    let a = armature_scenegraph::glam::Mat4::from(*a)
        .as_dmat4()
        .to_cols_array();
    let b = b.to_cols_array();
    let scale = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (x, y) in a.iter().zip(b.iter()) {
        prop_assert!((x - y).abs() <= 2e-4 * scale, "{what}: {a:?} vs {b:?}");
    }
    Ok(())
}

fn check_topology(s: &Scene, m: &Model) -> Result<(), TestCaseError> {
    prop_assert_eq!(s.node_count(), m.live.len());
    let roots: Vec<NodeId> = s.roots().collect();
    let none: Vec<NodeId> = Vec::new();
    prop_assert_eq!(&roots, m.children.get(&None).unwrap_or(&none));
    for &n in &m.live {
        prop_assert_eq!(s.parent(n).unwrap(), m.parent[&n]);
        let kids: Vec<NodeId> = s.children(n).unwrap().collect();
        prop_assert_eq!(&kids, m.children.get(&Some(n)).unwrap_or(&none));
        // No cycles: the ancestor walk ends within the node count.
        prop_assert!(s.ancestors(n).unwrap().take(m.live.len() + 1).count() <= m.live.len());
    }
    Ok(())
}

fn check_worlds(s: &Scene) -> Result<(), TestCaseError> {
    let mut traversed = HashMap::new();
    s.traverse(|id, w, depth| {
        traversed.insert(id, (*w, depth));
    });
    prop_assert_eq!(traversed.len(), s.node_count());
    for (id, (w, depth)) in traversed {
        prop_assert_eq!(
            s.world(id).unwrap(),
            w,
            "update() and the matrix stack differ bit-wise"
        );
        prop_assert_eq!(s.depth(id).unwrap(), depth);
        close(
            &s.compute_world(id).unwrap(),
            &dworld(s, id),
            "compute_world vs f64 path product",
        )?;
        close(&w, &dworld(s, id), "world vs f64 path product")?;
        let n = s.normal_matrix(id).unwrap();
        let expected = armature_scenegraph::math::normal_matrix(w.matrix3).matrix;
        prop_assert!(
            n.abs_diff_eq(
                expected,
                1e-6 * expected
                    .abs()
                    .to_cols_array()
                    .iter()
                    .fold(1.0, |a: f32, &b| a.max(b))
            )
        );
        prop_assert_eq!(s.is_mirrored(id).unwrap(), w.matrix3.determinant() < 0.0);
    }
    Ok(())
}

fn run(ops: Vec<Op>) -> Result<(), TestCaseError> {
    let mut s = Scene::new();
    let mut m = Model::default();
    let mut stale: Vec<NodeId> = Vec::new();
    for op in ops {
        let before = snapshot(&s);
        let rejected = match op {
            Op::Spawn { parent, t } => {
                let p = parent.and_then(|i| m.pick(i));
                let id = s.spawn(p, t).unwrap();
                m.live.push(id);
                m.link(id, p, None);
                false
            }
            Op::SetParent { child, parent } | Op::SetParentInPlace { child, parent } => {
                let in_place = matches!(op, Op::SetParentInPlace { .. });
                let Some(c) = m.pick(child) else { continue };
                let p = parent.and_then(|i| m.pick(i));
                let world_before = s.compute_world(c).unwrap();
                let r = if in_place {
                    s.set_parent_in_place(c, p)
                } else {
                    s.set_parent(c, p)
                };
                let cycle = p.is_some_and(|p| m.is_ancestor_or_self(c, p));
                prop_assert_eq!(r.is_err(), cycle, "{:?}", r);
                if r.is_ok() {
                    m.unlink(c);
                    m.link(c, p, None);
                    if in_place {
                        let after = s.compute_world(c).unwrap();
                        close(
                            &after,
                            &Mat4Ext::d(&world_before),
                            "world kept by set_parent_in_place",
                        )?;
                    }
                }
                r.is_err()
            }
            Op::Despawn(i) => {
                let Some(n) = m.pick(i) else { continue };
                let kids = m.children.get(&Some(n)).cloned().unwrap_or_default();
                let worlds: Vec<_> = kids.iter().map(|&k| s.compute_world(k).unwrap()).collect();
                s.despawn(n).unwrap();
                let p = m.parent[&n];
                let at = m.unlink(n);
                for (j, &k) in kids.iter().enumerate() {
                    m.link(k, p, Some(at + j));
                }
                m.children.remove(&Some(n));
                m.parent.remove(&n);
                m.live.retain(|&x| x != n);
                for (k, w) in kids.iter().zip(worlds) {
                    close(
                        &s.compute_world(*k).unwrap(),
                        &Mat4Ext::d(&w),
                        "despawn keeps children's world",
                    )?;
                }
                stale.push(n);
                false
            }
            Op::DespawnRecursive(i) => {
                let Some(n) = m.pick(i) else { continue };
                let before_count = m.live.len();
                m.unlink(n);
                m.remove_subtree(n);
                prop_assert_eq!(s.despawn_recursive(n).unwrap(), before_count - m.live.len());
                stale.push(n);
                false
            }
            Op::SetLocal(i, t) => {
                let Some(n) = m.pick(i) else { continue };
                s.set_local(n, t).unwrap();
                false
            }
            Op::BulkSet(writes) => {
                let targets: Vec<(usize, Transform)> = writes
                    .into_iter()
                    .filter(|(_, t)| !t.is_matrix())
                    .filter_map(|(i, t)| Some((s.frame().index_of(m.pick(i)?)?, t)))
                    .collect();
                let generation = s.frame().order_generation();
                let Some(mut w) = s.pose_writer(generation) else {
                    // Only a changed topology refuses the writer.
                    prop_assert!(!s.frame().is_complete());
                    continue;
                };
                for &(i, t) in &targets {
                    let (tr, r, sc) = t.to_trs();
                    w.set(i, tr, r, sc).unwrap();
                }
                drop(w);
                for (i, t) in targets.iter().rev() {
                    // The last write of a node wins, and reads back as written.
                    let id = s.frame().node_id(*i).unwrap();
                    if targets.iter().rev().find(|(j, _)| j == i).map(|x| x.1) == Some(*t) {
                        prop_assert_eq!(s.local(id).unwrap(), t.validated().unwrap());
                    }
                }
                false
            }
            Op::SetWorld(i, t) => {
                let Some(n) = m.pick(i) else { continue };
                let target = t.to_affine();
                match s.set_world(n, target) {
                    Ok(()) => {
                        close(
                            &s.compute_world(n).unwrap(),
                            &Mat4Ext::d(&target),
                            "set_world reaches the target",
                        )?;
                        false
                    }
                    Err(_) => true,
                }
            }
            Op::Reorder(i, k) => {
                let Some(n) = m.pick(i) else { continue };
                let len = m.children[&m.parent[&n]].len();
                s.set_sibling_index(n, k % len).unwrap();
                let at = m.unlink(n);
                let _ = at;
                let p = m.parent[&n];
                m.link(n, p, Some(k % len));
                false
            }
            Op::Update => {
                s.update();
                check_worlds(&s)?;
                false
            }
            Op::UseStale => {
                if let Some(&n) = stale.last() {
                    prop_assert!(s.local(n).is_err());
                    prop_assert!(s.set_local(n, Transform::IDENTITY).is_err());
                    prop_assert!(s.set_parent(n, None).is_err());
                    prop_assert!(s.despawn(n).is_err());
                    prop_assert!(s.world(n).is_err());
                }
                true
            }
        };
        if rejected {
            prop_assert_eq!(
                snapshot(&s),
                before,
                "a rejected operation changed the scene"
            );
        }
        check_topology(&s, &m)?;
    }
    s.update();
    check_worlds(&s)
}

trait Mat4Ext {
    fn d(&self) -> DMat4;
}
impl Mat4Ext for Affine3A {
    fn d(&self) -> DMat4 {
        armature_scenegraph::glam::Mat4::from(*self).as_dmat4()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
    #[test]
    fn random_edit_sequences_match_the_model(ops in proptest::collection::vec(arb_op(), 1..80)) {
        run(ops)?;
    }
}
