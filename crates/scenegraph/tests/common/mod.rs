//! What the parallel-write tests share: a seeded random forest and the state a writer
//! leaves, compared bit for bit.

// Each test file uses only some of these.
#![allow(dead_code)]

use armature_scenegraph::glam::{Quat, Vec3};
use armature_scenegraph::{NodeId, Scene, Transform};

/// One node's pose: translation, rotation, scale.
pub(crate) type Row = (Vec3, Quat, Vec3);
/// Every node's local, world, normal matrix and mirror flag, in dense order.
pub(crate) type State = Vec<(Transform, [f32; 12], [f32; 9], bool)>;

/// A deterministic generator (xorshift), so a case's seed names its whole scene.
pub(crate) struct Rng(pub(crate) u64);
impl Rng {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    pub(crate) fn f(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next() >> 40) as f32 / (1u64 << 24) as f32)
    }
    pub(crate) fn row(&mut self) -> Row {
        let axis = Vec3::new(self.f(-1.0, 1.0), self.f(-1.0, 1.0), self.f(-1.0, 1.0))
            .try_normalize()
            .unwrap_or(Vec3::Z);
        let s = Vec3::new(self.f(0.5, 1.5), self.f(0.5, 1.5), self.f(-1.5, 1.5));
        (
            Vec3::new(self.f(-1.0, 1.0), self.f(-1.0, 1.0), self.f(-1.0, 1.0)),
            Quat::from_axis_angle(axis, self.f(-3.0, 3.0)),
            s,
        )
    }
}

/// A random forest of `n` nodes: node `i`'s parent is one of the `width` nodes before it
/// (0: a new root now and then), so the shape runs from chains (`width` 1) to bushes.
pub(crate) fn scene(seed: u64, n: usize, width: usize) -> (Scene, Vec<NodeId>) {
    let mut rng = Rng(seed | 1);
    let mut s = Scene::new();
    let mut ids: Vec<NodeId> = Vec::with_capacity(n);
    for i in 0..n {
        let parent = if i == 0 || rng.next().is_multiple_of(5000) {
            None
        } else {
            let back = (rng.next() as usize % width.min(i)) + 1;
            Some(ids[i - back])
        };
        let (t, r, sc) = rng.row();
        ids.push(s.spawn(parent, Transform::from_trs(t, r, sc)).unwrap());
    }
    s.update();
    (s, ids)
}

/// What a writer left: every local, world, normal matrix and mirror flag, in dense order.
pub(crate) fn state(s: &Scene) -> State {
    let frame = s.frame();
    (0..frame.len())
        .map(|i| {
            let id = frame.node_id(i).unwrap();
            (
                s.local(id).unwrap(),
                s.world(id).unwrap().to_cols_array(),
                s.normal_matrix(id).unwrap().to_cols_array(),
                s.is_mirrored(id).unwrap(),
            )
        })
        .collect()
}
