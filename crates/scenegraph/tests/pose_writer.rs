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
    /// The same, in increasing dense order (the writer streams, with gaps).
    WriteSorted(Vec<(usize, Trs)>),
    /// The first `values.len()` nodes in dense order, with no gap (the writer's gap-free
    /// run), stopping wherever the values end.
    WriteRun(Vec<Trs>),
    /// Dense indices `start..`: the first `split` values by `set`, the rest by one
    /// `set_range` (from `start` 0, the range continues the streamed run), stopping at the
    /// end of the order.
    WriteRange(usize, usize, Vec<Trs>),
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
        3 => proptest::collection::vec((i(), arb_trs()), 0..40).prop_map(Step::WriteSorted),
        3 => proptest::collection::vec(arb_trs(), 0..40).prop_map(Step::WriteRun),
        3 => (prop_oneof![Just(0usize), 0usize..60], 0usize..10, proptest::collection::vec(arb_trs(), 0..70))
            .prop_map(|(start, split, v)| Step::WriteRange(start, split, v)),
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
            Step::Write(_) | Step::WriteSorted(_) | Step::WriteRun(_) => {
                let generation = self.a.frame().order_generation();
                let sorted = matches!(step, Step::WriteSorted(_));
                let mut targets: Vec<(usize, NodeId, Trs)> = match step {
                    Step::WriteRun(values) => {
                        let frame = self.a.frame();
                        let ids: Vec<NodeId> = frame.ids().collect();
                        values
                            .into_iter()
                            .zip(ids)
                            .filter_map(|(v, ia)| {
                                let &(_, ib) = self.live.iter().find(|l| l.0 == ia)?;
                                Some((frame.index_of(ia)?, ib, v))
                            })
                            .collect()
                    }
                    Step::Write(writes) | Step::WriteSorted(writes) => writes
                        .into_iter()
                        .filter_map(|(i, v)| {
                            let (ia, ib) = self.pick(i)?;
                            Some((self.a.frame().index_of(ia)?, ib, v))
                        })
                        .collect(),
                    _ => unreachable!(),
                };
                if sorted {
                    // Stable: a node written twice keeps its last value last.
                    targets.sort_by_key(|t| t.0);
                }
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
            Step::WriteRange(start, split, values) => {
                let generation = self.a.frame().order_generation();
                let Some(mut w) = self.a.pose_writer(generation) else {
                    prop_assert!(!self.a.frame().is_complete());
                    return Ok(());
                };
                let len = w.len();
                let split = split.min(values.len());
                for (k, &(tr, r, s)) in values[..split].iter().enumerate() {
                    if start + k < len {
                        w.set(start + k, tr, r, s).unwrap();
                    }
                }
                let result = w.set_range(start + split, values[split..].iter().copied());
                if start + values.len() > len && split < values.len() {
                    // The range stops at the first index past the order.
                    let index = (start + split).max(len);
                    prop_assert_eq!(result, Err(SceneError::DenseIndexOutOfRange { index, len }));
                } else {
                    prop_assert_eq!(result, Ok(values.len() - split));
                }
                let written = values.len().min(len.saturating_sub(start));
                drop(w);
                let ids: Vec<NodeId> = self.a.frame().ids().collect();
                for (&(tr, r, s), ia) in values.iter().zip(ids.iter().skip(start)).take(written) {
                    let &(_, ib) = self.live.iter().find(|l| l.0 == *ia).unwrap();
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
    let generation = s.frame().order_generation();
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
    let generation = s.frame().order_generation();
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
    let generation = s.frame().order_generation();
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
    assert_ne!(s.frame().order_generation(), generation);
    assert!(s.pose_writer(generation).is_none());
    assert!(s.pose_writer(s.frame().order_generation()).is_some());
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
    let generation = s.frame().order_generation();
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
    let generation = s.frame().order_generation();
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

/// A writer that writes the first nodes in order, with no gap, and stops: what is left
/// to `update()` is exactly the part of the written nodes' subtrees after the last write
/// (found from the ancestors of the next node), nothing of other subtrees.
#[test]
fn a_gap_free_run_leaves_only_its_own_subtrees_to_update() {
    // Two roots with one child each; dense order r1, x, r2, y.
    let mut s = Scene::new();
    let r1 = s.spawn(None, Transform::IDENTITY).unwrap();
    let x = s
        .spawn(Some(r1), Transform::from_translation(Vec3::X))
        .unwrap();
    let r2 = s.spawn(None, Transform::IDENTITY).unwrap();
    let y = s
        .spawn(Some(r2), Transform::from_translation(Vec3::Y))
        .unwrap();
    s.update();
    let generation = s.frame().order_generation();
    let ids: Vec<_> = s.frame().ids().collect();
    assert_eq!(ids, [r1, x, r2, y]);
    let up = |v: f32| (Vec3::Z * v, Quat::IDENTITY, Vec3::ONE);

    // r1 and x: both streamed, their subtrees end before r2; update() adds nothing.
    let mut w = s.pose_writer(generation).unwrap();
    for (i, (t, r, sc)) in [(0, up(1.0)), (1, up(2.0))] {
        w.set(i, t, r, sc).unwrap();
    }
    drop(w);
    assert_eq!(s.world(x).unwrap().translation, glam_vec(0.0, 0.0, 3.0));
    let stats = s.update();
    assert_eq!(stats.recomputed, 2);
    assert_eq!(s.frame().changed_ranges(), std::slice::from_ref(&(0..2)));
    assert_eq!(s.world(y).unwrap().translation, glam_vec(0.0, 1.0, 0.0));

    // r1 alone: x (after the run, in r1's subtree) is left to update(), r2 and y are not.
    let (t, r, sc) = up(5.0);
    s.pose_writer(generation).unwrap().set(0, t, r, sc).unwrap();
    assert_eq!(s.world(x).unwrap().translation, glam_vec(0.0, 0.0, 3.0));
    let stats = s.update();
    assert_eq!(stats.recomputed, 2);
    assert_eq!(s.world(x).unwrap().translation, glam_vec(0.0, 0.0, 7.0));
    assert_eq!(s.world(y).unwrap().translation, glam_vec(0.0, 1.0, 0.0));
    let mut changed: Vec<_> = s.frame().changed_ranges().to_vec();
    changed.sort_by_key(|r| r.start);
    assert_eq!(changed, [0..1, 1..2]);
}

/// A gap-free run, then a gap, then a write that ends the stream before its own subtree:
/// the run's and the later write's subtrees both reach past it and are both finished by
/// `update()`, giving what `set_local` gives.
#[test]
fn a_run_a_gap_and_a_write_then_update() {
    let (mut s, ids) = chain(6);
    let (mut t, _) = chain(6);
    let generation = s.frame().order_generation();
    let values = [
        (0, Vec3::Y, 1.0),
        (1, Vec3::Z, 2.0),
        (3, Vec3::new(1.0, 2.0, 3.0), 0.5),
    ];
    let mut w = s.pose_writer(generation).unwrap();
    for &(i, tr, sc) in &values {
        w.set(i, tr, Quat::from_rotation_x(0.25), Vec3::splat(sc))
            .unwrap();
    }
    drop(w);
    let t_ids: Vec<_> = t.frame().ids().collect();
    for &(i, tr, sc) in &values {
        t.set_local(
            t_ids[i],
            Transform::from_trs(tr, Quat::from_rotation_x(0.25), Vec3::splat(sc)),
        )
        .unwrap();
    }
    // Nodes 0..=3 streamed (2 computed on the way), 4 and 5 wait for update().
    assert_eq!(s.update().recomputed, 6);
    t.update();
    for (a, b) in ids.iter().zip(&t_ids) {
        assert_eq!(s.world(*a).unwrap(), t.world(*b).unwrap());
        assert_eq!(s.normal_matrix(*a).unwrap(), t.normal_matrix(*b).unwrap());
    }
}

/// The fast check of `set` only lets through what the full validation accepts: for
/// non-finite components in every position, huge and tiny finite ones, and rotations at
/// and past the unit tolerance, `set` succeeds exactly when `set_local` does and stores
/// what it stores.
#[test]
fn set_accepts_exactly_what_set_local_accepts() {
    let mut values = Vec::new();
    let specials = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MAX,
        -f32::MAX,
        f32::MIN_POSITIVE / 4.0,
        -0.0,
    ];
    for k in 0..3 {
        for &v in &specials {
            let mut t = [0.5f32; 3];
            t[k] = v;
            let mut sc = [1.5f32; 3];
            sc[k] = v;
            let mut q = [0.0, 0.0, 0.0, 1.0];
            q[k] = v;
            values.push((Vec3::from(t), Quat::IDENTITY, Vec3::ONE));
            values.push((Vec3::ZERO, Quat::from_rotation_y(0.7), Vec3::from(sc)));
            values.push((Vec3::ZERO, Quat::from_array(q), Vec3::ONE));
        }
    }
    // Huge scale on a rotated frame (the composed matrix overflows for f32::MAX), and
    // rotations at the edges of the fast path's and validation's tolerances.
    values.push((
        Vec3::ZERO,
        Quat::from_rotation_z(0.8),
        Vec3::splat(f32::MAX),
    ));
    for len2 in [1.0 + 4.0 * f32::EPSILON, 1.0 + 1e-5, 1.0 + 2e-3, 1.0 + 3e-3] {
        values.push((
            Vec3::ZERO,
            Quat::from_xyzw(0.0, 0.0, 0.6, 0.8) * len2.sqrt(),
            Vec3::ONE,
        ));
    }
    for (tr, r, sc) in values {
        let (mut a, ids_a) = chain(2);
        let (mut b, ids_b) = chain(2);
        let generation = a.frame().order_generation();
        let written = a.pose_writer(generation).unwrap().set(1, tr, r, sc);
        let set = b.set_local(ids_b[1], Transform::from_trs(tr, r, sc));
        assert_eq!(
            written.is_ok(),
            set.is_ok(),
            "{tr} {r} {sc}: {written:?} {set:?}"
        );
        if let Err(e) = written {
            assert!(matches!(e, SceneError::InvalidTransform { .. }), "{e:?}");
        }
        let (la, lb) = (a.local(ids_a[1]).unwrap(), b.local(ids_b[1]).unwrap());
        assert_eq!(format!("{la:?}"), format!("{lb:?}"), "{tr} {r} {sc}");
        a.update();
        b.update();
        let (wa, wb) = (a.world(ids_a[1]).unwrap(), b.world(ids_b[1]).unwrap());
        assert_eq!(format!("{wa:?}"), format!("{wb:?}"), "{tr} {r} {sc}");
    }
}

/// The written-local mark lives beside the mirror and singular flags: the reference pass,
/// normals off and on again, and mirrored or singular written values keep both right.
#[test]
fn written_locals_and_flags_survive_every_pass() {
    let (mut s, ids) = chain(3);
    let generation = s.frame().order_generation();
    let mirror = (
        Vec3::Y,
        Quat::from_rotation_z(0.5),
        Vec3::new(-1.0, 2.0, 1.0),
    );
    let flat = (Vec3::X, Quat::IDENTITY, Vec3::new(1.0, 0.0, 1.0));
    let mut w = s.pose_writer(generation).unwrap();
    w.set(1, mirror.0, mirror.1, mirror.2).unwrap();
    w.set(2, flat.0, flat.1, flat.2).unwrap();
    drop(w);
    let expect = |s: &Scene| {
        assert_eq!(
            s.local(ids[1]).unwrap(),
            Transform::from_trs(mirror.0, mirror.1, mirror.2)
        );
        assert_eq!(
            s.local(ids[2]).unwrap(),
            Transform::from_trs(flat.0, flat.1, flat.2)
        );
        let frame = s.frame();
        assert!(frame.is_mirrored(1) && !frame.is_singular(1));
        // Mirrored parent times a flat local: singular (not mirrored).
        assert!(frame.is_singular(2) && !frame.is_mirrored(2));
        assert!(!frame.is_mirrored(0) && !frame.is_singular(0));
    };
    s.update();
    expect(&s);
    s.update_with_matrix_stack();
    expect(&s);
    s.set_compute_normals(false);
    s.set_local(ids[0], Transform::from_translation(Vec3::Z))
        .unwrap();
    s.update();
    expect(&s);
    s.set_compute_normals(true);
    s.update();
    expect(&s);
    // A rebuild copies them back into the nodes.
    s.spawn(Some(ids[2]), Transform::IDENTITY).unwrap();
    s.update();
    expect(&s);
}

#[test]
fn set_range_stops_at_the_first_bad_value_and_keeps_the_ones_before() {
    let (mut s, ids) = chain(5);
    let generation = s.frame().order_generation();
    let good = |x: f32| (Vec3::new(x, 0.0, 0.0), Quat::IDENTITY, Vec3::ONE);
    let bad = (Vec3::ZERO, Quat::from_xyzw(0.0, 0.0, 0.0, 2.0), Vec3::ONE);
    let mut w = s.pose_writer(generation).unwrap();
    match w.set_range(0, [good(1.0), good(2.0), bad, good(4.0)]) {
        Err(SceneError::InvalidTransform { node, .. }) => assert_eq!(node, Some(ids[2])),
        other => panic!("expected InvalidTransform for the third value, got {other:?}"),
    }
    drop(w);
    s.update();
    let x = |s: &Scene, i: usize| s.world(ids[i]).unwrap().translation.x;
    // Written: 1 and 2; the bad value and the one after it are not (the chain's own
    // locals are one unit along x each).
    assert_eq!([0, 1, 2, 3, 4].map(|i| x(&s, i)), [1.0, 3.0, 4.0, 5.0, 6.0]);

    // Past the end: the values inside the order are written, then the error names the
    // first index outside it.
    let generation = s.frame().order_generation();
    let mut w = s.pose_writer(generation).unwrap();
    assert_eq!(
        w.set_range(3, [good(0.5), good(0.5), good(0.5)]),
        Err(SceneError::DenseIndexOutOfRange { index: 5, len: 5 })
    );
    assert_eq!(w.set_range(5, std::iter::empty()), Ok(0));
    drop(w);
    s.update();
    assert_eq!([x(&s, 3), x(&s, 4)], [4.5, 5.0]);
}

#[test]
fn set_range_renormalises_nearly_unit_rotations_and_keeps_streaming() {
    let (mut s, ids) = chain(4);
    let (mut t, _) = chain(4);
    let q = Quat::from_xyzw(0.0, 0.0, 0.6, 0.8005);
    let values = [
        (Vec3::X, Quat::IDENTITY, Vec3::ONE),
        (Vec3::Y, q, Vec3::splat(2.0)),
        (Vec3::Z, Quat::from_rotation_x(0.3), Vec3::ONE),
        (Vec3::ONE, Quat::IDENTITY, Vec3::splat(0.5)),
    ];
    let generation = s.frame().order_generation();
    assert_eq!(
        s.pose_writer(generation)
            .unwrap()
            .set_range(0, values)
            .unwrap(),
        4
    );
    let generation = t.frame().order_generation();
    let mut w = t.pose_writer(generation).unwrap();
    for (i, &(tr, r, sc)) in values.iter().enumerate() {
        w.set(i, tr, r, sc).unwrap();
    }
    drop(w);
    // Every node was streamed as written: the update has nothing left to compute.
    assert_eq!(s.update().recomputed, t.update().recomputed);
    let tids: Vec<NodeId> = t.frame().ids().collect();
    for (a, b) in ids.iter().zip(&tids) {
        assert_eq!(s.local(*a).unwrap(), t.local(*b).unwrap());
        assert_eq!(s.world(*a).unwrap(), t.world(*b).unwrap());
        assert_eq!(s.normal_matrix(*a).unwrap(), t.normal_matrix(*b).unwrap());
    }
    let expected = Transform::from_trs(Vec3::Y, q, Vec3::splat(2.0))
        .validated()
        .unwrap();
    assert_eq!(s.local(ids[1]).unwrap(), expected);
}
