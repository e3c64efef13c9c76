//! Skins: the joints a skinned mesh is bound to, their inverse bind matrices, and the
//! joint matrices of a pose.
//!
//! A [`Skin`] lives once in [`Assets::skins`](crate::Assets::skins) and is used by any
//! number of mesh nodes through a [`SkinRef`] component. Per the glTF specification a
//! skinned vertex lands **in world space** at `Σᵢ wᵢ · world(jointᵢ) · inverseBindᵢ · v`:
//! the skinned mesh node's own transform (and its parents') does not move it. The matrix
//! `world(jointᵢ) · inverseBindᵢ` is the *joint matrix* ([`Skin::joint_matrices`]).
//!
//! [`SkinPoses`] keeps the joint matrices of every skin of a scene and recomputes, after
//! each [`Scene::update`], only those of skins with a joint inside the ranges the update
//! rewrote (the frame's [`changes_since`](crate::PropagatedFrame::changes_since)): a
//! frame in which one character moved recomputes that character's skin.
//!
//! ```
//! use armature_scenegraph::skin::{Skin, SkinJoint};
//! use armature_scenegraph::{Scene, Transform};
//! use glam::{Mat4, Vec3};
//!
//! let mut scene = Scene::new();
//! let joint = scene.spawn(None, Transform::from_translation(Vec3::X))?;
//! scene.update();
//! let skin = Skin::new(vec![joint], None);
//! let m = skin.joint_matrices(&scene)?;
//! assert_eq!(m[0], Mat4::from_translation(Vec3::X)); // identity inverse bind matrix
//! assert_eq!(skin.joints[0], SkinJoint::Node(joint));
//! # Ok::<(), armature_scenegraph::SceneError>(())
//! ```

use std::collections::HashMap;
use std::ops::Range;

use glam::{Affine3A, Mat3A, Mat4};

use crate::asset_id::SkinId;
use crate::{FrameChanges, FrameStamp, NodeId, Scene, SceneError};

/// Component: the node's mesh is skinned by this skin of
/// [`Assets::skins`](crate::Assets::skins).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SkinRef(pub SkinId);

/// One joint of a skin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SkinJoint {
    /// A node of the scene: its world matrix follows the pose.
    Node(NodeId),
    /// A joint that is not a node of the scene (a glTF joint outside the loaded scene):
    /// its world matrix is fixed, here.
    Fixed(Mat4),
}

/// A skin: joints, in the order the vertices' joint indices refer to them, one inverse
/// bind matrix each, and an optional skeleton root (informative: glTF does not use it to
/// compute anything).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Skin {
    /// The skin's name.
    pub name: Option<String>,
    /// The joints.
    pub joints: Vec<SkinJoint>,
    /// One inverse bind matrix per joint (a missing entry counts as the identity).
    pub inverse_bind: Vec<Mat4>,
    /// The skeleton root, if the file names one.
    pub skeleton: Option<NodeId>,
}

impl Skin {
    /// A skin of scene nodes; `inverse_bind` `None` means identity matrices.
    pub fn new(joints: Vec<NodeId>, inverse_bind: Option<Vec<Mat4>>) -> Skin {
        let n = joints.len();
        Skin {
            name: None,
            joints: joints.into_iter().map(SkinJoint::Node).collect(),
            inverse_bind: inverse_bind.unwrap_or_else(|| vec![Mat4::IDENTITY; n]),
            skeleton: None,
        }
    }

    /// The inverse bind matrix of joint `j` (identity past the end of the list).
    pub fn inverse_bind(&self, j: usize) -> Mat4 {
        self.inverse_bind.get(j).copied().unwrap_or(Mat4::IDENTITY)
    }

    /// The joint matrices of the scene's current (propagated) pose:
    /// `world(joints[j]) · inverse_bind[j]`.
    ///
    /// # Errors
    /// A joint node that is stale or not propagated yet (call [`Scene::update`] first).
    pub fn joint_matrices(&self, scene: &Scene) -> Result<Vec<Mat4>, SceneError> {
        self.joints
            .iter()
            .enumerate()
            .map(|(j, joint)| {
                let world = match joint {
                    SkinJoint::Node(id) => Mat4::from(scene.world(*id)?),
                    SkinJoint::Fixed(world) => *world,
                };
                Ok(world * self.inverse_bind(j))
            })
            .collect()
    }
}

/// Whether joint matrices mirror: the sign of the determinant of their 3×3 part.
///
/// A skinned triangle's winding on screen follows the blended matrix of its vertices, which
/// mirrors exactly when the joint matrices it blends do (a blend of matrices that all
/// mirror mirrors, one of matrices that all keep handedness keeps it). The mesh node's own
/// world matrix plays no part (skinned vertices ignore it), so a renderer must choose the
/// front face from this sign, not from the node's mirror flag.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Handedness {
    /// The majority of the joint matrices have a negative determinant.
    pub mirrored: bool,
    /// Some joint matrices mirror and others do not: triangles blending both kinds may
    /// show their back face (no single winding is right for the whole mesh).
    pub mixed: bool,
}

impl Handedness {
    /// The handedness of `matrices` (not mirrored, not mixed when empty).
    pub fn of(matrices: &[Mat4]) -> Handedness {
        let negative = matrices
            .iter()
            .filter(|m| Mat3A::from_mat4(**m).determinant() < 0.0)
            .count();
        Handedness {
            mirrored: negative * 2 > matrices.len(),
            mixed: negative != 0 && negative != matrices.len(),
        }
    }
}

/// The joint matrices of one skin as [`SkinPoses`] keeps them.
#[derive(Clone, Debug, Default)]
struct PoseEntry {
    /// The skin.
    id: SkinId,
    /// The skin's asset revision they were computed for.
    revision: u64,
    /// The dense index of each joint (`None`: fixed, or not a node of the frame).
    dense: Vec<Option<usize>>,
    /// Per joint, what its inverse bind matrix is (for the affine product and the
    /// handedness without a determinant per joint), as of `revision`.
    bind: Vec<BindKind>,
    /// The joint matrices.
    matrices: Vec<Mat4>,
    handedness: Handedness,
    /// Joints whose node is stale or not propagated (their world counts as identity).
    missing: usize,
    /// Recomputed by the last [`SkinPoses::update`].
    changed: bool,
    /// To recompute in this update (`fresh`: new, or its skin was edited).
    pending: bool,
    fresh: bool,
    /// The last recomputation changed the handedness (or the entry was fresh).
    handedness_changed: bool,
}

/// Below this many joints to recompute, an update stays on the calling thread.
#[cfg(feature = "parallel")]
const PARALLEL_MIN_JOINTS: usize = 8 * 1024;

/// The joint matrices of every skin of a scene, recomputed only for skins whose joints
/// moved (see the [module docs](self)). Call [`SkinPoses::update`] once after each
/// [`Scene::update`]; skipping updates makes the next call recompute everything.
///
/// With the `parallel` feature, an update that recomputes many joints (a crowd) does so
/// on rayon's pool by ranges of skins, bit for bit the serial result (each skin's matrices
/// are computed alone); the entries are kept in a vector (and an id → entry map), so an
/// update allocates nothing once every skin has its entry.
#[derive(Clone, Debug, Default)]
pub struct SkinPoses {
    entries: Vec<PoseEntry>,
    index: HashMap<SkinId, usize>,
    seen: Option<FrameStamp>,
    seen_skins: Option<u64>,
}

/// What one [`SkinPoses::update`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SkinUpdate {
    /// Skins whose joint matrices were recomputed.
    pub recomputed: usize,
    /// Skins whose [`Handedness`] changed (or that are new).
    pub handedness_changed: usize,
}

impl SkinPoses {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Brings the joint matrices up to date with the scene's last propagation: every skin
    /// after a rebuilt order, a missed update, another scene or a change of the skins
    /// themselves; otherwise only skins with a joint in a rewritten range.
    pub fn update(&mut self, scene: &Scene) -> SkinUpdate {
        let frame = scene.frame();
        let skins = &scene.assets.skins;
        let skins_changed = self.seen_skins != Some(skins.last_revision());
        let changes = frame.changes_since(self.seen);
        let everything = matches!(changes, FrameChanges::Everything);
        if skins_changed || everything {
            self.entries.retain(|e| skins.contains_key(e.id));
            self.index.clear();
            let ids = self.entries.iter().enumerate().map(|(i, e)| (e.id, i));
            self.index.extend(ids);
        }
        let mut pending_joints = 0usize;
        for (id, skin) in skins.iter() {
            let revision = skins.revision(id).unwrap_or(0);
            let i = match self.index.get(&id) {
                Some(&i) => i,
                None => {
                    self.entries.push(PoseEntry {
                        id,
                        ..PoseEntry::default()
                    });
                    self.index.insert(id, self.entries.len() - 1);
                    self.entries.len() - 1
                }
            };
            let entry = &mut self.entries[i];
            let fresh = entry.revision != revision || entry.dense.len() != skin.joints.len();
            let moved = match changes {
                FrameChanges::Everything => true,
                FrameChanges::Ranges(ranges) => {
                    !fresh && entry.dense.iter().flatten().any(|&d| in_ranges(d, ranges))
                }
            };
            entry.changed = false;
            entry.pending = fresh || moved;
            entry.fresh = fresh;
            if fresh {
                entry.bind.clear();
                entry
                    .bind
                    .extend((0..skin.joints.len()).map(|j| BindKind::of(&skin.inverse_bind(j))));
            }
            if fresh || everything {
                entry.revision = revision;
                entry.dense.clear();
                entry.dense.extend(skin.joints.iter().map(|j| match j {
                    SkinJoint::Node(n) => frame.index_of(*n),
                    SkinJoint::Fixed(_) => None,
                }));
            }
            if entry.pending {
                pending_joints += skin.joints.len();
            }
        }
        let work = |entry: &mut PoseEntry| {
            if let (true, Some(skin)) = (entry.pending, skins.get(entry.id)) {
                let before = entry.handedness;
                recompute(entry, skin, &frame);
                entry.handedness_changed = entry.fresh || before != entry.handedness;
            }
        };
        #[cfg(feature = "parallel")]
        if pending_joints >= PARALLEL_MIN_JOINTS && rayon::current_num_threads() > 1 {
            use rayon::prelude::*;
            // Ranges of skins of about 2 048 joints or more, at least four per thread.
            let per_skin = pending_joints.div_ceil(self.entries.len().max(1)).max(1);
            let target = pending_joints
                .div_ceil(4 * rayon::current_num_threads())
                .max(2048);
            self.entries
                .par_iter_mut()
                .with_min_len((target / per_skin).max(1))
                .for_each(work);
        } else {
            self.entries.iter_mut().for_each(work);
        }
        #[cfg(not(feature = "parallel"))]
        {
            let _ = pending_joints;
            self.entries.iter_mut().for_each(work);
        }
        let mut report = SkinUpdate::default();
        for e in self.entries.iter().filter(|e| e.pending) {
            report.recomputed += 1;
            report.handedness_changed += usize::from(e.handedness_changed);
        }
        self.seen = Some(frame.stamp());
        self.seen_skins = Some(skins.last_revision());
        report
    }

    /// The joint matrices of `skin` as of the last update.
    pub fn matrices(&self, skin: SkinId) -> Option<&[Mat4]> {
        self.entry(skin).map(|e| e.matrices.as_slice())
    }

    /// Whether the last update recomputed the joint matrices of `skin`.
    pub fn changed(&self, skin: SkinId) -> bool {
        self.entry(skin).is_some_and(|e| e.changed)
    }

    /// The handedness of `skin`'s joint matrices.
    pub fn handedness(&self, skin: SkinId) -> Handedness {
        self.entry(skin).map(|e| e.handedness).unwrap_or_default()
    }

    /// How many joints of `skin` are nodes that are stale or not in the frame (drawn as
    /// if their world matrix were the identity).
    pub fn missing_joints(&self, skin: SkinId) -> usize {
        self.entry(skin).map_or(0, |e| e.missing)
    }

    /// Forgets everything: the next update recomputes every skin.
    pub fn invalidate(&mut self) {
        self.entries.clear();
        self.index.clear();
        self.seen = None;
        self.seen_skins = None;
    }
}

impl SkinPoses {
    fn entry(&self, skin: SkinId) -> Option<&PoseEntry> {
        self.index.get(&skin).and_then(|&i| self.entries.get(i))
    }
}

fn in_ranges(d: usize, ranges: &[Range<usize>]) -> bool {
    ranges.iter().any(|r| r.contains(&d))
}

/// What an inverse bind matrix is, for [`recompute`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum BindKind {
    /// Affine (last row exactly `0 0 0 1`, finite), determinant of its 3×3 part > 0.
    Keeps,
    /// Affine, determinant < 0: it flips the joint's handedness.
    Mirrors,
    /// Affine, determinant 0: the joint matrix is flat (mirrors neither way).
    Flat,
    /// Not affine (or not finite): the joint matrix is a full `Mat4` product, its
    /// handedness a determinant.
    General,
}

impl BindKind {
    fn of(m: &Mat4) -> BindKind {
        let affine = m.row(3) == glam::Vec4::W && m.is_finite();
        if !affine {
            return BindKind::General;
        }
        let det = Mat3A::from_mat4(*m).determinant();
        if det > 0.0 {
            BindKind::Keeps
        } else if det < 0.0 {
            BindKind::Mirrors
        } else {
            BindKind::Flat
        }
    }
}

/// Recomputes `entry`'s joint matrices and handedness from the frame's world matrices.
///
/// A joint matrix whose inverse bind matrix is affine (glTF's are: a skin's inverse bind
/// matrices are rigid or scaled transforms) is the product of two [`Affine3A`]s (36
/// multiplies instead of the 64 of `Mat4 · Mat4`), bit for bit the `Mat4` product (the
/// terms it leaves out are `± 0` times finite numbers; only the sign of a zero can
/// differ, and `-0.0 == 0.0`). Its handedness is the world matrix's mirror flag, which
/// propagation stored (the sign of the determinant of the world matrix, without a
/// determinant per joint here), combined with the inverse bind matrix's (computed once per
/// skin revision): `det(W · B) = det(W) · det(B)`. A joint whose world matrix propagation
/// flags singular counts as not mirroring (its determinant is zero up to rounding, so its
/// sign says nothing). Other joints (fixed joints, general inverse bind matrices) take the
/// `Mat4` product and its determinant.
fn recompute(entry: &mut PoseEntry, skin: &Skin, frame: &crate::PropagatedFrame<'_>) {
    let worlds = frame.world_matrices();
    // The stored flags are current exactly when the normals are (else a flag lookup
    // would compute the whole normal matrix: a determinant is cheaper then).
    let flags = frame.normal_matrices().is_some();
    entry.matrices.clear();
    entry.missing = 0;
    let mut negative = 0usize;
    for (j, joint) in skin.joints.iter().enumerate() {
        let ibm = skin.inverse_bind(j);
        let kind = entry.bind.get(j).copied().unwrap_or(BindKind::General);
        let (world, dense) = match (joint, entry.dense[j]) {
            (SkinJoint::Fixed(w), _) => {
                let m = *w * ibm;
                negative += usize::from(Mat3A::from_mat4(m).determinant() < 0.0);
                entry.matrices.push(m);
                continue;
            }
            (SkinJoint::Node(_), Some(d)) => match worlds.get(d) {
                Some(&w) => (w, Some(d)),
                None => (Affine3A::IDENTITY, None),
            },
            (SkinJoint::Node(_), None) => {
                entry.missing += 1;
                (Affine3A::IDENTITY, None)
            }
        };
        let (m, mirrors) = match (kind, dense) {
            (BindKind::General, _) => {
                let m = Mat4::from(world) * ibm;
                (m, Mat3A::from_mat4(m).determinant() < 0.0)
            }
            (kind, dense) => {
                let m = Mat4::from(world * Affine3A::from_mat4(ibm));
                let mirrors = match (dense, flags) {
                    (Some(d), true) => {
                        let world_mirrors = frame.is_mirrored(d);
                        match kind {
                            BindKind::Keeps => world_mirrors,
                            BindKind::Mirrors => !world_mirrors && !frame.is_singular(d),
                            _ => false,
                        }
                    }
                    // No stored flag (the identity, or normals off): the determinant.
                    _ => Mat3A::from_mat4(m).determinant() < 0.0,
                };
                (m, mirrors)
            }
        };
        negative += usize::from(mirrors);
        entry.matrices.push(m);
    }
    let n = entry.matrices.len();
    entry.handedness = Handedness {
        mirrored: negative * 2 > n,
        mixed: negative != 0 && negative != n,
    };
    entry.changed = true;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Transform;
    use glam::{Quat, Vec3};

    fn chain() -> (Scene, NodeId, NodeId, NodeId, SkinId, SkinId) {
        let mut scene = Scene::new();
        let a = scene.spawn(None, Transform::IDENTITY).unwrap();
        let b = scene
            .spawn(Some(a), Transform::from_translation(Vec3::Y))
            .unwrap();
        let other = scene
            .spawn(None, Transform::from_translation(Vec3::Z))
            .unwrap();
        let ibm = vec![Mat4::IDENTITY, Mat4::from_translation(-Vec3::Y)];
        let s1 = scene.assets.skins.insert(Skin::new(vec![a, b], Some(ibm)));
        let s2 = scene.assets.skins.insert(Skin::new(vec![other], None));
        scene.update();
        (scene, a, b, other, s1, s2)
    }

    #[test]
    fn joint_matrices_are_world_times_inverse_bind() {
        let (mut scene, a, _, _, s1, _) = chain();
        scene
            .set_local(a, Transform::from_rotation(Quat::from_rotation_z(0.5)))
            .unwrap();
        scene.update();
        let m = scene.assets.skins[s1].joint_matrices(&scene).unwrap();
        let r = Mat4::from_quat(Quat::from_rotation_z(0.5));
        assert!(m[0].abs_diff_eq(r, 1e-6));
        // world(b) = R · T(y); inverse bind T(-y): the joint matrix is R.
        assert!(m[1].abs_diff_eq(r, 1e-6));
    }

    #[test]
    fn only_skins_whose_joints_moved_are_recomputed() {
        let (mut scene, a, _, other, s1, s2) = chain();
        let mut poses = SkinPoses::new();
        let first = poses.update(&scene);
        assert_eq!(first.recomputed, 2);
        assert_eq!(poses.update(&scene).recomputed, 0, "nothing moved");
        scene
            .set_local(other, Transform::from_translation(Vec3::X))
            .unwrap();
        scene.update();
        assert_eq!(poses.update(&scene).recomputed, 1);
        assert!(poses.changed(s2) && !poses.changed(s1));
        assert_eq!(
            poses.matrices(s2).unwrap()[0],
            Mat4::from_translation(Vec3::X)
        );
        scene
            .set_local(a, Transform::from_scale(Vec3::new(-1.0, 1.0, 1.0)))
            .unwrap();
        scene.update();
        let u = poses.update(&scene);
        assert_eq!((u.recomputed, u.handedness_changed), (1, 1));
        assert!(poses.handedness(s1).mirrored && !poses.handedness(s1).mixed);
        // An edit of the skin itself is noticed through its revision.
        scene.assets.skins[s2].inverse_bind[0] = Mat4::from_translation(Vec3::Y);
        poses.update(&scene);
        assert_eq!(
            poses.matrices(s2).unwrap()[0],
            Mat4::from_translation(Vec3::X + Vec3::Y)
        );
    }

    #[test]
    fn mixed_handedness_is_reported() {
        let m = [Mat4::IDENTITY, Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0))];
        assert_eq!(
            Handedness::of(&m),
            Handedness {
                mirrored: false,
                mixed: true
            }
        );
    }

    #[test]
    fn fixed_and_despawned_joints() {
        let (mut scene, _, _, other, _, s2) = chain();
        let fixed = Mat4::from_translation(Vec3::ONE);
        let s3 = scene.assets.skins.insert(Skin {
            joints: vec![SkinJoint::Fixed(fixed)],
            ..Default::default()
        });
        scene.despawn(other).unwrap();
        scene.update();
        let mut poses = SkinPoses::new();
        poses.update(&scene);
        assert_eq!(poses.matrices(s3).unwrap()[0], fixed);
        assert_eq!(poses.missing_joints(s2), 1);
        assert!(scene.assets.skins[s2].joint_matrices(&scene).is_err());
    }

    /// A crowd's update recomputed on two threads (by ranges of skins) gives the serial
    /// matrices and report bit for bit.
    #[test]
    fn many_skins_on_two_threads_match_one() {
        let mut scene = Scene::new();
        for c in 0..200 {
            let mut joints = vec![
                scene
                    .spawn(None, Transform::from_translation(Vec3::X * c as f32))
                    .unwrap(),
            ];
            for j in 1..50 {
                let parent = joints[(j - 1) / 3];
                let local =
                    Transform::from_trs(Vec3::Y, Quat::from_rotation_z(0.01 * j as f32), Vec3::ONE);
                joints.push(scene.spawn(Some(parent), local).unwrap());
            }
            let ibm = joints
                .iter()
                .map(|_| Mat4::from_translation(-Vec3::Y))
                .collect();
            scene.assets.skins.insert(Skin::new(joints, Some(ibm)));
        }
        scene.update();
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        let (mut one, mut two) = (SkinPoses::new(), SkinPoses::new());
        let r1 = pool(1).install(|| one.update(&scene));
        let r2 = pool(2).install(|| two.update(&scene));
        assert_eq!(r1, r2);
        assert_eq!(r1.recomputed, 200);
        for (id, skin) in scene.assets.skins.iter() {
            assert_eq!(one.matrices(id), two.matrices(id));
            assert_eq!(
                one.matrices(id).unwrap(),
                skin.joint_matrices(&scene).unwrap().as_slice()
            );
        }
    }

    /// A skeleton in a mirroring parent: every joint's world matrix mirrors (propagation's
    /// flag), and the joint matrices' handedness follows the flag combined with the
    /// inverse bind matrices' own: a mirrored bind matrix on a mirrored skeleton keeps
    /// handedness, one on a plain skeleton mirrors, a mix is mixed; each case agrees
    /// with the determinants of the `Mat4` path.
    #[test]
    fn a_mirrored_skeletons_handedness_comes_from_the_flags() {
        let mut scene = Scene::new();
        let flip = Transform::from_scale(Vec3::new(-1.0, 1.0, 1.0));
        let mirror = scene.spawn(None, flip).unwrap();
        let plain = scene.spawn(None, Transform::IDENTITY).unwrap();
        let bone = |scene: &mut Scene, parent| {
            let local = Transform::from_trs(Vec3::Y, Quat::from_rotation_x(0.3), Vec3::ONE);
            scene.spawn(Some(parent), local).unwrap()
        };
        let m1 = bone(&mut scene, mirror);
        let m2 = bone(&mut scene, m1);
        let p1 = bone(&mut scene, plain);
        let p2 = bone(&mut scene, p1);
        let ibm_flip =
            Mat4::from_scale(Vec3::new(1.0, -1.0, 1.0)) * Mat4::from_translation(-Vec3::Y);
        let ibm = Mat4::from_translation(-Vec3::Y);
        let skins = &mut scene.assets.skins;
        let mirrored = skins.insert(Skin::new(vec![m1, m2], Some(vec![ibm, ibm])));
        let undone = skins.insert(Skin::new(vec![m1, m2], Some(vec![ibm_flip, ibm_flip])));
        let flipped = skins.insert(Skin::new(vec![p1, p2], Some(vec![ibm_flip, ibm_flip])));
        let mixed = skins.insert(Skin::new(vec![p1, m2, p2], Some(vec![ibm; 3])));
        let plain_skin = skins.insert(Skin::new(vec![p1, p2], None));
        scene.update();
        let frame = scene.frame();
        assert!(frame.is_mirrored(frame.index_of(m2).unwrap()));
        assert!(!frame.is_mirrored(frame.index_of(p2).unwrap()));
        let mut poses = SkinPoses::new();
        poses.update(&scene);
        let h = |mirrored, mixed| Handedness { mirrored, mixed };
        for (skin, expected) in [
            (mirrored, h(true, false)),
            (undone, h(false, false)),
            (flipped, h(true, false)),
            (mixed, h(false, true)),
            (plain_skin, h(false, false)),
        ] {
            assert_eq!(poses.handedness(skin), expected);
            let old = scene.assets.skins[skin].joint_matrices(&scene).unwrap();
            assert_eq!(Handedness::of(&old), expected);
            assert_eq!(poses.matrices(skin).unwrap(), old.as_slice());
        }
        // With normals off there are no stored flags: the determinants decide, alike.
        scene.set_compute_normals(false);
        scene.set_local(p1, flip).unwrap();
        scene.update();
        poses.update(&scene);
        assert_eq!(poses.handedness(flipped), h(false, false));
        assert_eq!(poses.handedness(plain_skin), h(true, false));
    }

    /// A projective inverse bind matrix (not affine) takes the full `Mat4` product.
    #[test]
    fn a_general_inverse_bind_matrix_takes_the_mat4_product() {
        let mut scene = Scene::new();
        let a = scene
            .spawn(None, Transform::from_translation(Vec3::X))
            .unwrap();
        let mut ibm = Mat4::from_scale(Vec3::new(1.0, 1.0, -1.0));
        ibm.x_axis.w = 0.5;
        let s = scene
            .assets
            .skins
            .insert(Skin::new(vec![a], Some(vec![ibm])));
        scene.update();
        let mut poses = SkinPoses::new();
        poses.update(&scene);
        let expected = Mat4::from_translation(Vec3::X) * ibm;
        assert_eq!(poses.matrices(s).unwrap(), &[expected]);
        assert_eq!(poses.matrices(s).unwrap()[0].x_axis.w, 0.5);
        assert!(poses.handedness(s).mirrored);
    }

    mod affine_product {
        use super::*;
        use proptest::prelude::*;

        fn transform() -> impl Strategy<Value = (Vec3, Quat, Vec3)> {
            let v = || -4.0f32..4.0;
            let scale = || prop_oneof![0.25f32..3.0, -3.0f32..-0.25];
            (
                (v(), v(), v()),
                (v(), v(), v(), 0.1f32..3.0),
                (scale(), scale(), scale()),
            )
                .prop_map(|((x, y, z), (ax, ay, az, angle), (sx, sy, sz))| {
                    let axis = Vec3::new(ax, ay, az).try_normalize().unwrap_or(Vec3::Z);
                    (
                        Vec3::new(x, y, z),
                        Quat::from_axis_angle(axis, angle),
                        Vec3::new(sx, sy, sz),
                    )
                })
        }

        proptest! {
            #![proptest_config(ProptestConfig::with_cases(64))]
            /// Random chains with mirroring scales and random affine inverse bind
            /// matrices: `SkinPoses` (affine products, handedness from the flags) gives
            /// the `Mat4` path's matrices (`Skin::joint_matrices`) bit for bit (as floats
            /// compare) and its handedness, on pools of one and two threads.
            #[test]
            fn affine_joint_matrices_are_the_mat4_ones(
                locals in proptest::collection::vec(transform(), 1..24),
                binds in proptest::collection::vec(transform(), 24),
                skins in 1usize..8,
            ) {
                let mut scene = Scene::new();
                let mut ids: Vec<NodeId> = Vec::new();
                for (k, &(t, r, s)) in locals.iter().enumerate() {
                    let parent = (k > 0).then(|| ids[(k - 1) / 2]);
                    ids.push(scene.spawn(parent, Transform::from_trs(t, r, s)).unwrap());
                }
                let mut skin_ids = Vec::new();
                for k in 0..skins {
                    // Different joint subsets and orders per skin.
                    let joints: Vec<NodeId> =
                        ids.iter().copied().skip(k % ids.len()).chain(ids.iter().copied().take(k)).collect();
                    let ibm = binds
                        .iter()
                        .cycle()
                        .skip(k)
                        .take(joints.len())
                        .map(|&(t, r, s)| Mat4::from_scale_rotation_translation(s, r, t))
                        .collect();
                    skin_ids.push(scene.assets.skins.insert(Skin::new(joints, Some(ibm))));
                }
                scene.update();
                let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
                for threads in [1, 2] {
                    let mut poses = SkinPoses::new();
                    pool(threads).install(|| poses.update(&scene));
                    for &id in &skin_ids {
                        let old = scene.assets.skins[id].joint_matrices(&scene).unwrap();
                        prop_assert_eq!(poses.matrices(id).unwrap(), old.as_slice());
                        prop_assert_eq!(poses.handedness(id), Handedness::of(&old));
                    }
                }
            }
        }
    }
}
