//! The lecture's robots with hand-computed matrices.

use armature_scenegraph::glam::{Affine3A, Mat3, Quat, Vec3};
use armature_scenegraph::{NodeId, Scene, Transform, Visitor, Walk};

const BASE_HEIGHT: f32 = 10.0;
const UPPER_ARM: f32 = 5.0;
const LOWER_ARM: f32 = 4.0;

struct Robot {
    scene: Scene,
    base: NodeId,
    upper: NodeId,
    lower: NodeId,
    hand: NodeId,
}

/// glTranslate(pos); base; glTranslate(0,10,0); glRotate(α,0,1,0); upper arm;
/// glTranslate(0,5,0); glRotate(β,1,0,0); lower arm; glTranslate(4,0,0); hand.
fn robot(pos: Vec3, alpha_deg: f32, beta_deg: f32) -> Robot {
    let mut scene = Scene::new();
    let base = scene
        .spawn_named("base", None, Transform::from_translation(pos))
        .unwrap();
    let upper = scene
        .spawn_named(
            "upper_arm",
            Some(base),
            Transform::from_trs(
                Vec3::new(0.0, BASE_HEIGHT, 0.0),
                Quat::from_rotation_y(alpha_deg.to_radians()),
                Vec3::ONE,
            ),
        )
        .unwrap();
    let lower = scene
        .spawn_named(
            "lower_arm",
            Some(upper),
            Transform::from_trs(
                Vec3::new(0.0, UPPER_ARM, 0.0),
                Quat::from_rotation_x(beta_deg.to_radians()),
                Vec3::ONE,
            ),
        )
        .unwrap();
    let hand = scene
        .spawn_named(
            "hand",
            Some(lower),
            Transform::from_translation(Vec3::new(LOWER_ARM, 0.0, 0.0)),
        )
        .unwrap();
    scene.update();
    Robot {
        scene,
        base,
        upper,
        lower,
        hand,
    }
}

fn affine(cols: [[f32; 3]; 4]) -> Affine3A {
    Affine3A::from_cols_array(&cols.concat().try_into().unwrap())
}

fn assert_close(a: Affine3A, b: Affine3A) {
    assert!(a.abs_diff_eq(b, 1e-5), "\n{a:?}\n!=\n{b:?}");
}

#[test]
fn lecture_robot_at_rest() {
    let r = robot(Vec3::new(2.0, 0.0, 3.0), 0.0, 0.0);
    let s = &r.scene;
    assert_close(
        s.world(r.base).unwrap(),
        Affine3A::from_translation(Vec3::new(2.0, 0.0, 3.0)),
    );
    assert_close(
        s.world(r.upper).unwrap(),
        Affine3A::from_translation(Vec3::new(2.0, 10.0, 3.0)),
    );
    assert_close(
        s.world(r.lower).unwrap(),
        Affine3A::from_translation(Vec3::new(2.0, 15.0, 3.0)),
    );
    assert_close(
        s.world(r.hand).unwrap(),
        Affine3A::from_translation(Vec3::new(6.0, 15.0, 3.0)),
    );
}

#[test]
fn lecture_robot_alpha_90_beta_90() {
    let r = robot(Vec3::new(2.0, 0.0, 3.0), 90.0, 90.0);
    let s = &r.scene;
    // Ry(90): x → −z, z → x.
    assert_close(
        s.world(r.upper).unwrap(),
        affine([
            [0.0, 0.0, -1.0],
            [0.0, 1.0, 0.0],
            [1.0, 0.0, 0.0],
            [2.0, 10.0, 3.0],
        ]),
    );
    // Ry(90)·Rx(90): x → −z, y → x, z → −y.
    let rot = [[0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0]];
    assert_close(
        s.world(r.lower).unwrap(),
        affine([rot[0], rot[1], rot[2], [2.0, 15.0, 3.0]]),
    );
    // The hand sits 4 along the lower arm's x, which points along world −z.
    assert_close(
        s.world(r.hand).unwrap(),
        affine([rot[0], rot[1], rot[2], [2.0, 15.0, -1.0]]),
    );
    // Rigid: the normal matrix is the rotation itself.
    let n = s.normal_matrix(r.hand).unwrap();
    assert!(Mat3::from(n).abs_diff_eq(Mat3::from_cols_array_2d(&rot), 1e-6));
    assert!(!s.is_mirrored(r.hand).unwrap());
}

#[test]
fn lecture_robot_alpha_30_beta_minus_45() {
    let r = robot(Vec3::ZERO, 30.0, -45.0);
    let (c30, s30) = (30f32.to_radians().cos(), 30f32.to_radians().sin());
    let p = Vec3::from(r.scene.world(r.hand).unwrap().translation);
    // The x rotation does not move a point on the x axis: hand = (0,15,0) + Ry(30)·(4,0,0).
    assert!(
        p.abs_diff_eq(Vec3::new(4.0 * c30, 15.0, -4.0 * s30), 1e-5),
        "{p}"
    );
    // A point 1 up the lower arm's y: Ry(30)·Rx(−45)·(0,1,0) = Ry(30)·(0, cos45, −sin45).
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let q = r.scene.local_to_world_point(r.lower, Vec3::Y).unwrap();
    let expected = Vec3::new(0.0, 15.0, 0.0) + Vec3::new(-h * s30, h, -h * c30);
    assert!(q.abs_diff_eq(expected, 1e-5), "{q} vs {expected}");
}

#[test]
fn moving_a_joint_moves_only_its_subtree() {
    let mut r = robot(Vec3::ZERO, 0.0, 0.0);
    let lower_local = r.scene.local(r.lower).unwrap();
    r.scene
        .set_local(
            r.lower,
            lower_local.with_rotation(Quat::from_rotation_x(90f32.to_radians())),
        )
        .unwrap();
    let stats = r.scene.update();
    assert_eq!(stats.recomputed, 2, "lower arm and hand");
    assert!(!stats.rebuilt);
    assert_close(
        r.scene.world(r.upper).unwrap(),
        Affine3A::from_translation(Vec3::new(0.0, 10.0, 0.0)),
    );
    // x is untouched by a rotation about x: the hand stays at (4,15,0), but its y is now z.
    let w = r.scene.world(r.hand).unwrap();
    assert_close(
        w,
        affine([
            [1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, -1.0, 0.0],
            [4.0, 15.0, 0.0],
        ]),
    );
    assert_eq!(r.scene.update().recomputed, 0, "nothing moved");
}

/// The lecture's two-armed robot: Translate(5,0,0); base; Rotate(75,y); left arm;
/// Rotate(−75,y); right arm — the wrong first attempt — versus the matrix stack.
#[test]
fn two_armed_robot_right_arm_is_relative_to_the_base() {
    let mut scene = Scene::new();
    let base = scene
        .spawn_named(
            "base",
            None,
            Transform::from_translation(Vec3::new(5.0, 0.0, 0.0)),
        )
        .unwrap();
    let left = scene
        .spawn_named(
            "left_arm",
            Some(base),
            Transform::from_rotation(Quat::from_rotation_y(75f32.to_radians())),
        )
        .unwrap();
    let right = scene
        .spawn_named(
            "right_arm",
            Some(base),
            Transform::from_rotation(Quat::from_rotation_y(-75f32.to_radians())),
        )
        .unwrap();
    scene.update();

    let (c, s) = (75f32.to_radians().cos(), 75f32.to_radians().sin());
    // Ry(θ)·x = (cos θ, 0, −sin θ).
    let right_world = scene.world(right).unwrap();
    assert!(Vec3::from(right_world.matrix3.x_axis).abs_diff_eq(Vec3::new(c, 0.0, s), 1e-6));
    let left_world = scene.world(left).unwrap();
    assert!(Vec3::from(left_world.matrix3.x_axis).abs_diff_eq(Vec3::new(c, 0.0, -s), 1e-6));

    // The wrong attempt: without push/pop the right arm's rotation is applied after the
    // left arm's, so the two cancel and the right arm ends up unrotated.
    let wrong = Affine3A::from_translation(Vec3::new(5.0, 0.0, 0.0))
        * Affine3A::from_rotation_y(75f32.to_radians())
        * Affine3A::from_rotation_y(-75f32.to_radians());
    assert!(Vec3::from(wrong.matrix3.x_axis).abs_diff_eq(Vec3::X, 1e-6));
    assert!(!wrong.abs_diff_eq(right_world, 0.1));

    // The traversal's leave events pop back to the base's matrix between the arms.
    struct Check {
        base_world: Option<Affine3A>,
        tops_after_leave: Vec<Affine3A>,
        stack: Vec<Affine3A>,
    }
    impl Visitor for Check {
        fn enter(&mut self, _: NodeId, world: &Affine3A, depth: usize) -> Walk {
            if depth == 0 {
                self.base_world = Some(*world);
            }
            self.stack.push(*world);
            Walk::Continue
        }
        fn leave(&mut self, _: NodeId, _: &Affine3A, _: usize) {
            self.stack.pop();
            if let Some(top) = self.stack.last() {
                self.tops_after_leave.push(*top);
            }
        }
    }
    let mut v = Check {
        base_world: None,
        tops_after_leave: vec![],
        stack: vec![],
    };
    scene.traverse_with(&mut v);
    assert_eq!(v.tops_after_leave, vec![v.base_world.unwrap(); 2]);
}

#[test]
fn non_uniform_scale_normal_matrix_and_mirror_flag() {
    let mut scene = Scene::new();
    let parent = scene
        .spawn(None, Transform::from_scale(Vec3::new(2.0, 1.0, 1.0)))
        .unwrap();
    let child = scene
        .spawn(
            Some(parent),
            Transform::from_rotation(Quat::from_rotation_z(45f32.to_radians())),
        )
        .unwrap();
    let mirrored = scene
        .spawn(None, Transform::from_scale(Vec3::new(-1.0, 1.0, 1.0)))
        .unwrap();
    let flat = scene
        .spawn(None, Transform::from_scale(Vec3::new(1.0, 1.0, 0.0)))
        .unwrap();
    scene.update();
    let w = scene.world(child).unwrap();
    let n = scene.normal_matrix(child).unwrap();
    // N = (M⁻¹)ᵀ: a tangent t and normal nrm stay perpendicular after mapping.
    let (t, nrm) = (Vec3::X, Vec3::Y);
    assert!(w.transform_vector3(t).dot(n.mul_vec3(nrm)).abs() < 1e-6);
    assert!(
        w.transform_vector3(t).dot(w.transform_vector3(nrm)).abs() > 0.5,
        "M itself is wrong for normals"
    );
    assert!(scene.is_mirrored(mirrored).unwrap());
    assert!(!scene.is_mirrored(child).unwrap());
    assert!(scene.normal_matrix(flat).unwrap().is_finite());
    assert!(scene.is_singular(flat).unwrap());
    assert!(!scene.is_singular(child).unwrap() && !scene.is_singular(mirrored).unwrap());
    scene.set_compute_normals(false);
    scene.update();
    assert!(scene.is_singular(flat).unwrap(), "also answered on request");
}
