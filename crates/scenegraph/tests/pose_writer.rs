//! The bulk pose writer against `set_local`: twin scenes, one written through
//! `PoseWriter` by dense index, one through `set_local`, must propagate to bit-identical
//! world matrices, normal matrices and flags (and both to the matrix-stack traversal),
//! through topology changes in between; bad values and stale orders change nothing.

use armature_scenegraph::glam::{Quat, Vec3};
use armature_scenegraph::{NodeId, Scene, SceneError, Transform};
use proptest::prelude::*;

type Trs = (Vec3, Quat, Vec3);

fn arb_trs() -> impl Strategy<Value = Trs> {
    let v = || -5.0f32..5.0;
    let s = || prop_oneof![4 => 0.5f32..2.0, 1 => -2.0f32..-0.5];
    (
        (v(), v(), v()),
        (v(), v(), v(), -3.2f32..3.2),
        (s(), s(), s()),
    )
        .prop_map(|((x, y, z), (ax, ay, az, angle), (sx, sy, sz))| {
            let axis = Vec3::new(ax, ay, az).try_normalize().unwrap_or(Vec3::Y);
            (
                Vec3::new(x, y, z),
                Quat::from_axis_angle(axis, angle),
                Vec3::new(sx, sy, sz),
            )
        })
}

#[derive(Clone, Debug)]
enum Step {
    /// Write these (node, value) pairs: twin A through one PoseWriter, twin B by set_local.
    Write(Vec<(usize, Trs)>),
    /// `set_local` on both (a matrix local on A takes over from a written one).
    SetLocal(usize, Trs, bool),
    Spawn(usize, Trs),
    Despawn(usize),
    Reparent(usize, usize),
    Update,
}

fn arb_step() -> impl Strategy<Value = Step> {
    let i = || 0usize..1000;
    prop_oneof![
        6 => proptest::collection::vec((i(), arb_trs()), 0..40).prop_map(Step::Write),
        2 => (i(), arb_trs(), any::<bool>()).prop_map(|(n, t, m)| Step::SetLocal(n, t, m)),
        1 => (i(), arb_trs()).prop_map(|(n, t)| Step::Spawn(n, t)),
        1 => i().prop_map(Step::Despawn),
        1 => (i(), i()).prop_map(|(a, b)| Step::Reparent(a, b)),
        4 => Just(Step::Update),
    ]
}

struct Twins {
    a: Scene,
    b: Scene,
    /// Live nodes, as (id in a, id in b).
    live: Vec<(NodeId, NodeId)>,
}

impl Twins {
    fn new(parents: &[usize], locals: &[Trs]) -> Twins {
        let mut t = Twins {
            a: Scene::new(),
            b: Scene::new(),
            live: Vec::new(),
        };
        for (k, (&p, l)) in parents.iter().zip(locals).enumerate() {
            t.spawn((k > 0).then(|| p % k), *l);
        }
        t
    }

    fn spawn(&mut self, parent: Option<usize>, (tr, r, s): Trs) {
        let p = parent.and_then(|i| self.pick(i));
        let local = Transform::from_trs(tr, r, s);
        let ia = self.a.spawn(p.map(|p| p.0), local).unwrap();
        let ib = self.b.spawn(p.map(|p| p.1), local).unwrap();
        self.live.push((ia, ib));
    }

    fn pick(&self, i: usize) -> Option<(NodeId, NodeId)> {
        (!self.live.is_empty()).then(|| self.live[i % self.live.len()])
    }

    fn step(&mut self, step: Step) -> Result<(), TestCaseError> {
        match step {
            Step::Write(writes) => {
                let generation = self.a.order_generation();
                let targets: Vec<(usize, NodeId, Trs)> = writes
                    .into_iter()
                    .filter_map(|(i, v)| {
                        let (ia, ib) = self.pick(i)?;
                        Some((self.a.frame().index_of(ia)?, ib, v))
                    })
                    .collect();
                let Some(mut w) = self.a.pose_writer(generation) else {
                    prop_assert!(!self.a.frame().is_complete());
                    return Ok(());
                };
                for &(i, _, (tr, r, s)) in &targets {
                    w.set(i, tr, r, s).unwrap();
                }
                drop(w);
                for &(_, ib, (tr, r, s)) in &targets {
                    self.b.set_local(ib, Transform::from_trs(tr, r, s)).unwrap();
                }
            }
            Step::SetLocal(i, (tr, r, s), matrix) => {
                let Some((ia, ib)) = self.pick(i) else {
                    return Ok(());
                };
                let mut local = Transform::from_trs(tr, r, s);
                if matrix {
                    local = Transform::Matrix(local.to_affine());
                }
                self.a.set_local(ia, local).unwrap();
                self.b.set_local(ib, local).unwrap();
            }
            Step::Spawn(p, v) => self.spawn(Some(p), v),
            Step::Despawn(i) => {
                if let Some((ia, ib)) = self.pick(i) {
                    self.a.despawn(ia).unwrap();
                    self.b.despawn(ib).unwrap();
                    self.live.retain(|&(x, _)| x != ia);
                }
            }
            Step::Reparent(c, p) => {
                if let (Some((ca, cb)), Some((pa, pb))) = (self.pick(c), self.pick(p)) {
                    let ra = self.a.set_parent(ca, Some(pa));
                    let rb = self.b.set_parent(cb, Some(pb));
                    prop_assert_eq!(ra.is_ok(), rb.is_ok());
                }
            }
            Step::Update => {
                self.a.update();
                self.b.update();
                self.check()?;
            }
        }
        self.check_locals()
    }

    /// Every reader sees the same locals (and fresh worlds) in both twins.
    fn check_locals(&self) -> Result<(), TestCaseError> {
        for &(ia, ib) in &self.live {
            prop_assert_eq!(self.a.local(ia).unwrap(), self.b.local(ib).unwrap());
            prop_assert_eq!(
                self.a.compute_world(ia).unwrap(),
                self.b.compute_world(ib).unwrap()
            );
        }
        Ok(())
    }

    /// Bit-identical propagation, and A's matrix-stack traversal agrees.
    fn check(&self) -> Result<(), TestCaseError> {
        let mut stack = std::collections::HashMap::new();
        self.a.traverse(|id, w, _| {
            stack.insert(id, *w);
        });
        for &(ia, ib) in &self.live {
            let wa = self.a.world(ia).unwrap();
            prop_assert_eq!(wa, self.b.world(ib).unwrap());
            prop_assert_eq!(wa, stack[&ia], "bulk-written worlds vs the matrix stack");
            prop_assert_eq!(
                self.a.normal_matrix(ia).unwrap(),
                self.b.normal_matrix(ib).unwrap()
            );
            prop_assert_eq!(
                self.a.is_mirrored(ia).unwrap(),
                self.b.is_mirrored(ib).unwrap()
            );
        }
        Ok(())
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]
    #[test]
    fn bulk_writes_match_set_local_bit_for_bit(
        parents in proptest::collection::vec(0usize..1000, 1..60),
        locals in proptest::collection::vec(arb_trs(), 60),
        steps in proptest::collection::vec(arb_step(), 1..40),
    ) {
        let mut t = Twins::new(&parents, &locals);
        t.a.update();
        t.b.update();
        for step in steps {
            t.step(step)?;
        }
        t.a.update();
        t.b.update();
        t.check()?;
        // The reference propagation of A gives the same bits as its dense pass did.
        let before: Vec<_> = t.live.iter().map(|&(ia, _)| t.a.world(ia).unwrap()).collect();
        t.a.update_with_matrix_stack();
        for (&(ia, _), w) in t.live.iter().zip(before) {
            prop_assert_eq!(t.a.world(ia).unwrap(), w);
        }
    }
}

fn chain(n: usize) -> (Scene, Vec<NodeId>) {
    let mut s = Scene::new();
    let mut ids = vec![s.spawn(None, Transform::IDENTITY).unwrap()];
    for _ in 1..n {
        let p = *ids.last().unwrap();
        ids.push(
            s.spawn(Some(p), Transform::from_translation(Vec3::X))
                .unwrap(),
        );
    }
    s.update();
    (s, ids)
}

#[test]
fn bad_values_and_indices_write_nothing() {
    let (mut s, ids) = chain(3);
    let generation = s.order_generation();
    let before: Vec<_> = ids.iter().map(|&id| s.local(id).unwrap()).collect();
    let mut w = s.pose_writer(generation).unwrap();
    assert_eq!(w.len(), 3);
    let bad = [
        (Vec3::NAN, Quat::IDENTITY, Vec3::ONE),
        (
            Vec3::ZERO,
            Quat::IDENTITY,
            Vec3::new(1.0, f32::INFINITY, 1.0),
        ),
        (Vec3::ZERO, Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), Vec3::ONE),
        (Vec3::ZERO, Quat::from_xyzw(0.0, 0.0, 0.0, 1.01), Vec3::ONE),
    ];
    for (t, r, sc) in bad {
        match w.set(1, t, r, sc) {
            Err(SceneError::InvalidTransform { node, .. }) => assert_eq!(node, Some(ids[1])),
            other => panic!("expected InvalidTransform, got {other:?}"),
        }
    }
    for index in [3, usize::MAX] {
        assert_eq!(
            w.set(index, Vec3::ZERO, Quat::IDENTITY, Vec3::ONE),
            Err(SceneError::DenseIndexOutOfRange { index, len: 3 })
        );
    }
    drop(w);
    let after: Vec<_> = ids.iter().map(|&id| s.local(id).unwrap()).collect();
    assert_eq!(before, after);
    assert_eq!(s.update().recomputed, 0, "nothing was marked");
}

#[test]
fn nearly_unit_rotations_are_renormalised_as_set_local_does() {
    let (mut s, ids) = chain(2);
    let q = Quat::from_xyzw(0.0, 0.0, 0.6, 0.8005);
    let generation = s.order_generation();
    s.pose_writer(generation)
        .unwrap()
        .set(1, Vec3::ONE, q, Vec3::ONE)
        .unwrap();
    let expected = Transform::from_trs(Vec3::ONE, q, Vec3::ONE)
        .validated()
        .unwrap();
    assert_eq!(s.local(ids[1]).unwrap(), expected);
    assert_ne!(expected, Transform::from_trs(Vec3::ONE, q, Vec3::ONE));
}

#[test]
fn a_changed_order_refuses_the_writer_and_written_locals_survive_the_rebuild() {
    let (mut s, ids) = chain(3);
    let generation = s.order_generation();
    let v = (
        Vec3::new(1.0, 2.0, 3.0),
        Quat::from_rotation_y(0.5),
        Vec3::splat(2.0),
    );
    s.pose_writer(generation)
        .unwrap()
        .set(2, v.0, v.1, v.2)
        .unwrap();
    // A spawn changes the topology: no writer until an update rebuilt the order.
    let extra = s.spawn(Some(ids[0]), Transform::IDENTITY).unwrap();
    assert!(s.pose_writer(generation).is_none());
    s.update();
    assert_ne!(s.order_generation(), generation);
    assert!(s.pose_writer(generation).is_none());
    assert!(s.pose_writer(s.order_generation()).is_some());
    let written = Transform::from_trs(v.0, v.1, v.2);
    assert_eq!(s.local(ids[2]).unwrap(), written);
    // World of the written leaf: identity root, X, then the written local.
    let expected = Transform::from_translation(Vec3::X).to_affine() * written.to_affine();
    assert!(s.world(ids[2]).unwrap().abs_diff_eq(expected, 1e-6));
    // Despawning a written node merges its local into its children, as for set_local.
    let g = s
        .spawn(Some(ids[2]), Transform::from_translation(Vec3::Y))
        .unwrap();
    s.update();
    let w_g = s.world(g).unwrap();
    s.despawn(ids[2]).unwrap();
    s.update();
    assert!(s.world(g).unwrap().abs_diff_eq(w_g, 1e-5));
    assert!(s.contains(extra));
}

#[test]
fn written_and_set_nodes_mix_in_one_update() {
    let (mut s, ids) = chain(6);
    let generation = s.order_generation();
    let mut w = s.pose_writer(generation).unwrap();
    w.set(4, Vec3::Z, Quat::IDENTITY, Vec3::ONE).unwrap();
    drop(w);
    s.set_local(ids[1], Transform::from_translation(Vec3::Y))
        .unwrap();
    s.update();
    // Chain: identity, Y (set), X, X, Z (written), X.
    let p = s.world(ids[5]).unwrap().translation;
    assert_eq!(p, glam_vec(3.0, 1.0, 1.0));
    // set_local on a written node takes over again.
    s.set_local(ids[4], Transform::IDENTITY).unwrap();
    s.update();
    assert_eq!(
        s.world(ids[5]).unwrap().translation,
        glam_vec(3.0, 1.0, 0.0)
    );
}

fn glam_vec(x: f32, y: f32, z: f32) -> armature_scenegraph::glam::Vec3A {
    armature_scenegraph::glam::Vec3A::new(x, y, z)
}

/// Streaming: writes in dense order on a clean scene are propagated as they are written;
/// the descendants of a streamed node that come after the last write are left to
/// `update()`, which reports everything as changed.
#[test]
fn streamed_writes_and_their_descendants() {
    let (mut s, ids) = chain(5);
    let generation = s.order_generation();
    let mut w = s.pose_writer(generation).unwrap();
    w.set(1, Vec3::Y, Quat::IDENTITY, Vec3::ONE).unwrap();
    drop(w);
    // Node 1 is already propagated (its parent was final); node 4 is not yet.
    assert_eq!(
        s.world(ids[1]).unwrap().translation,
        glam_vec(0.0, 1.0, 0.0)
    );
    assert_eq!(
        s.world(ids[4]).unwrap().translation,
        glam_vec(4.0, 0.0, 0.0)
    );
    let stats = s.update();
    assert_eq!(stats.recomputed, 5);
    assert_eq!(
        s.world(ids[4]).unwrap().translation,
        glam_vec(3.0, 1.0, 0.0)
    );
    assert_eq!(
        s.frame().changed_ranges().iter().map(|r| r.end).max(),
        Some(5)
    );
    // Every node in order: all of it streamed, update() recomputes nothing more.
    let mut w = s.pose_writer(generation).unwrap();
    for i in 0..5 {
        w.set(i, Vec3::Z, Quat::IDENTITY, Vec3::ONE).unwrap();
    }
    drop(w);
    assert_eq!(
        s.world(ids[4]).unwrap().translation,
        glam_vec(0.0, 0.0, 5.0)
    );
    assert_eq!(s.update().recomputed, 5);
    assert_eq!(s.frame().changed_ranges(), std::slice::from_ref(&(0..5)));
    assert_eq!(
        s.world(ids[4]).unwrap().translation,
        glam_vec(0.0, 0.0, 5.0)
    );
}
