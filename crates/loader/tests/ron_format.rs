//! The RON scene format: loading, exact and stable round trips, glTF references and
//! includes, and every error path.

use std::path::Path;

use armature_kinematics::{Joint, JointKind, Robot};
use armature_loader::ron::{self, GltfInclude, GltfMesh, RonError};
use armature_loader::{LoadError, LoadOptions};
use armature_scenegraph::glam::{Affine3A, Quat, Vec2, Vec3};
use armature_scenegraph::shapes::Shape;
use armature_scenegraph::{
    Camera, Light, LightKind, Material, MeshRef, NodeId, Projection, Scene, Transform,
};
use proptest::prelude::*;

fn opts() -> LoadOptions {
    LoadOptions::default()
}

fn load_str(text: &str) -> Result<Scene, LoadError> {
    ron::from_str(text, None, &opts()).map(|l| l.scene)
}

fn ron_err(text: &str) -> RonError {
    match ron::from_str(text, None, &opts()) {
        Err(LoadError::Ron(e)) => e,
        Err(other) => panic!("not a RON error: {other}"),
        Ok(_) => panic!("loaded:\n{text}"),
    }
}

fn examples() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes")
}

/// Structural equality of two scenes: hierarchy, names, locals bit for bit, and every
/// component the RON format knows (meshes and materials by value).
fn assert_same(a: &Scene, b: &Scene) {
    let na: Vec<NodeId> = a.iter_pre_order().collect();
    let nb: Vec<NodeId> = b.iter_pre_order().collect();
    assert_eq!(na.len(), nb.len(), "node count");
    for (&x, &y) in na.iter().zip(&nb) {
        let path = a.path_of(x).unwrap();
        assert_eq!(a.name(x).unwrap(), b.name(y).unwrap());
        assert_eq!(a.depth(x).unwrap(), b.depth(y).unwrap(), "{path}");
        assert_eq!(a.local(x).unwrap(), b.local(y).unwrap(), "{path}: local");
        assert_eq!(
            a.get::<Shape>(x).ok(),
            b.get::<Shape>(y).ok(),
            "{path}: shape"
        );
        assert_eq!(
            a.get::<Camera>(x).ok(),
            b.get::<Camera>(y).ok(),
            "{path}: camera"
        );
        assert_eq!(
            a.get::<Light>(x).ok(),
            b.get::<Light>(y).ok(),
            "{path}: light"
        );
        assert_eq!(
            a.get::<GltfMesh>(x).ok(),
            b.get::<GltfMesh>(y).ok(),
            "{path}: gltf mesh"
        );
        match (a.get::<MeshRef>(x).ok(), b.get::<MeshRef>(y).ok()) {
            (None, None) => {}
            (Some(ma), Some(mb)) => {
                let (ma, mb) = (&a.assets.meshes[ma.0], &b.assets.meshes[mb.0]);
                assert_eq!(ma.name, mb.name, "{path}");
                assert_eq!(ma.primitives.len(), mb.primitives.len(), "{path}");
                for (pa, pb) in ma.primitives.iter().zip(&mb.primitives) {
                    assert_eq!(pa.positions, pb.positions, "{path}");
                    assert_eq!(pa.normals, pb.normals, "{path}");
                    assert_eq!(pa.uvs, pb.uvs, "{path}");
                    assert_eq!(pa.indices, pb.indices, "{path}");
                    let mat = |s: &Scene, m: Option<armature_scenegraph::MaterialId>| {
                        m.map(|m| s.assets.materials[m].clone())
                    };
                    assert_eq!(mat(a, pa.material), mat(b, pb.material), "{path}: material");
                }
            }
            other => panic!("{path}: mesh {other:?}"),
        }
        match (a.get::<Joint>(x).ok(), b.get::<Joint>(y).ok()) {
            (None, None) => {}
            (Some(ja), Some(jb)) => {
                assert_eq!(ja.name(), jb.name());
                assert_eq!(ja.kind(), jb.kind());
                assert_eq!(ja.axis(), jb.axis());
                assert_eq!(ja.origin(), jb.origin());
                assert_eq!(ja.position(), jb.position());
                assert_eq!(ja.limits(), jb.limits());
                assert_eq!(ja.velocity_limit(), jb.velocity_limit());
                assert_eq!(ja.effort_limit(), jb.effort_limit());
                let leader = |s: &Scene, j: &Joint| {
                    j.mimic().map(|m| {
                        (
                            s.get::<Joint>(m.leader).unwrap().name().to_owned(),
                            m.multiplier,
                            m.offset,
                        )
                    })
                };
                assert_eq!(leader(a, ja), leader(b, jb), "{path}: mimic");
            }
            other => panic!("{path}: joint {other:?}"),
        }
    }
}

fn round_trip(scene: &Scene) -> Scene {
    let saved = ron::to_string(scene).unwrap();
    let again = ron::from_str(&saved.text, None, &opts())
        .unwrap_or_else(|e| panic!("{e}\n{}", saved.text))
        .scene;
    assert_same(scene, &again);
    // Stable: the reloaded scene writes the same bytes.
    assert_eq!(ron::to_string(&again).unwrap().text, saved.text);
    again
}

#[test]
fn the_example_robot_loads_with_hand_computed_poses() {
    let loaded = ron::load(examples().join("robot.ron"), &opts()).unwrap();
    let s = &loaded.scene;
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let hand = s.find_by_name("hand").unwrap();
    // α = 30°, β = −45°: the hand at (4 cos α, 15, −4 sin α) from the base.
    let a = 30f32.to_radians();
    let p = Vec3::from(s.world(hand).unwrap().translation);
    assert!(
        p.abs_diff_eq(Vec3::new(4.0 * a.cos(), 15.0, -4.0 * a.sin()), 1e-5),
        "{p}"
    );
    let robot = Robot::from_scene(s, s.find_by_name("base").unwrap()).unwrap();
    assert_eq!(robot.joints().len(), 2);
    assert_eq!(
        robot.positions(),
        &[30f32.to_radians(), (-45f32).to_radians()]
    );
    assert_eq!(
        s.get::<Joint>(s.find_by_name("upper_arm").unwrap())
            .unwrap()
            .velocity_limit(),
        Some(2.0)
    );
    // Materials are shared between nodes with equal definitions.
    let orange: Vec<_> = s
        .assets
        .materials
        .values()
        .filter(|m| m.name.as_deref() == Some("orange"))
        .collect();
    assert_eq!(orange.len(), 1);
    let shoulder = s.find_by_name("shoulder").unwrap();
    assert_eq!(
        s.get::<Shape>(shoulder).unwrap(),
        &Shape::Sphere {
            radius: 1.1,
            segments: 32,
            rings: 16
        }
    );
    assert!(matches!(
        s.get::<Camera>(s.find_by_name("camera").unwrap())
            .unwrap()
            .projection,
        Projection::Perspective {
            zfar: Some(200.0),
            ..
        }
    ));
    assert_eq!(
        s.get::<Light>(s.find_by_name("sun").unwrap()).unwrap().kind,
        LightKind::Directional
    );
    round_trip(s);
}

#[test]
fn the_two_arm_robot_rotates_each_arm_relative_to_the_base() {
    let s = ron::load(examples().join("two_arm_robot.ron"), &opts())
        .unwrap()
        .scene;
    let base = s.world(s.find_by_name("base").unwrap()).unwrap();
    let left = s.world(s.find_by_name("left_upper_arm").unwrap()).unwrap();
    let right = s.world(s.find_by_name("right_upper_arm").unwrap()).unwrap();
    let up = Affine3A::from_translation(Vec3::Y * 10.0);
    assert!(left.abs_diff_eq(
        base * up * Affine3A::from_rotation_y(75f32.to_radians()),
        1e-5
    ));
    assert!(right.abs_diff_eq(
        base * up * Affine3A::from_rotation_y((-75f32).to_radians()),
        1e-5
    ));
    round_trip(&s);
}

#[test]
fn a_minimal_file_is_short_and_defaults_apply() {
    let s = load_str("(version: 1, nodes: [(name: \"a\", mesh: Sphere(radius: 1))])").unwrap();
    let a = s.find_by_name("a").unwrap();
    assert_eq!(s.local(a).unwrap(), Transform::IDENTITY);
    assert_eq!(
        s.get::<Shape>(a).unwrap(),
        &Shape::Sphere {
            radius: 1.0,
            segments: 32,
            rings: 16
        }
    );
    assert!(load_str("(version: 1)").unwrap().is_empty());
    // Rotation forms agree.
    let s = load_str(
        "(version: 1, nodes: [
            (name: \"q\", rotation: Quat(0, 0.38268343, 0, 0.9238795)),
            (name: \"e\", rotation: Euler(order: YXZ, degrees: (45, 0, 0))),
            (name: \"a\", rotation: AxisAngle(axis: (0, 2, 0), degrees: 45)),
            (name: \"m\", matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 1,2,3,1]),
        ])",
    )
    .unwrap();
    let r = |n: &str| s.local(s.find_by_name(n).unwrap()).unwrap().to_affine();
    assert!(r("q").abs_diff_eq(r("e"), 1e-6) && r("e").abs_diff_eq(r("a"), 1e-6));
    assert!(r("e").abs_diff_eq(Affine3A::from_rotation_y(45f32.to_radians()), 1e-6));
    assert_eq!(
        s.local(s.find_by_name("m").unwrap()).unwrap(),
        Transform::Matrix(Affine3A::from_translation(Vec3::new(1.0, 2.0, 3.0)))
    );
}

/// A scene with every kind of content the format has, built in code.
fn everything() -> Scene {
    let mut s = Scene::new();
    let root = s
        .spawn_named(
            "root",
            None,
            Transform::from_trs(
                Vec3::new(1.0, 2.0, 3.0),
                Quat::from_rotation_z(0.3),
                Vec3::splat(2.0),
            ),
        )
        .unwrap();
    let shear =
        Affine3A::from_cols_array(&[1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 1.0, 0.1, 0.2, 0.3]);
    let m = s.spawn(Some(root), Transform::Matrix(shear)).unwrap();
    let mat = s.assets.materials.insert(Material {
        name: Some("red".into()),
        emissive: Vec3::new(0.1, 0.0, 0.0),
        double_sided: true,
        ..Material::from_color(Vec3::new(0.8, 0.1, 0.1))
    });
    for (i, shape) in [
        Shape::cuboid(Vec3::new(1.0, 2.0, 3.0)),
        Shape::Sphere {
            radius: 0.5,
            segments: 7,
            rings: 5,
        },
        Shape::Cylinder {
            radius: 0.5,
            height: 2.0,
            segments: 32,
        },
        Shape::Capsule {
            radius: 0.25,
            height: 1.0,
            segments: 9,
            rings: 3,
        },
        Shape::Cone {
            radius: 1.0,
            height: 1.5,
            segments: 12,
        },
        Shape::Plane {
            size: Vec2::new(3.0, 4.0),
            subdivisions: 2,
        },
    ]
    .into_iter()
    .enumerate()
    {
        let n = s
            .spawn_named(
                format!("shape{i}"),
                Some(m),
                Transform::from_translation(Vec3::X * i as f32),
            )
            .unwrap();
        let mut mesh = shape.mesh().unwrap();
        if i % 2 == 0 {
            mesh.primitives[0].material = Some(mat);
        }
        let id = s.assets.meshes.insert(mesh);
        s.insert(n, MeshRef(id)).unwrap();
        s.insert(n, shape).unwrap();
    }
    // A mesh with no shape: written inline.
    let tri = s
        .spawn_named("triangle", Some(root), Transform::IDENTITY)
        .unwrap();
    let mut p = armature_scenegraph::Primitive::triangles(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        vec![0, 1, 2],
    );
    p.normals = vec![Vec3::Z; 3];
    p.material = Some(mat);
    let id = s
        .assets
        .meshes
        .insert(armature_scenegraph::Mesh::from_primitive(
            Some("tri".into()),
            p,
        ));
    s.insert(tri, MeshRef(id)).unwrap();
    // Camera and lights.
    let cam = s
        .spawn_named(
            "cam",
            Some(root),
            Transform::from_translation(Vec3::Z * 5.0),
        )
        .unwrap();
    s.insert(
        cam,
        Camera {
            name: Some("main".into()),
            projection: Projection::Perspective {
                yfov: 0.7,
                aspect_ratio: Some(1.5),
                znear: 0.05,
                zfar: None,
            },
        },
    )
    .unwrap();
    let ortho = s
        .spawn_named("ortho", Some(root), Transform::IDENTITY)
        .unwrap();
    s.insert(
        ortho,
        Camera {
            name: None,
            projection: Projection::Orthographic {
                xmag: 2.0,
                ymag: 1.0,
                znear: 0.1,
                zfar: 10.0,
            },
        },
    )
    .unwrap();
    let spot = s
        .spawn_named("spot", Some(root), Transform::IDENTITY)
        .unwrap();
    s.insert(
        spot,
        Light {
            name: None,
            color: Vec3::new(1.0, 0.9, 0.8),
            intensity: 40.0,
            range: Some(12.0),
            kind: LightKind::Spot {
                inner_cone_angle: 0.1,
                outer_cone_angle: 0.6,
            },
        },
    )
    .unwrap();
    let point = s
        .spawn_named("point", Some(root), Transform::IDENTITY)
        .unwrap();
    s.insert(
        point,
        Light {
            name: Some("bulb".into()),
            color: Vec3::ONE,
            intensity: 5.0,
            range: None,
            kind: LightKind::Point,
        },
    )
    .unwrap();
    // Joints of every kind, with a mimic (listed before its leader) and positions.
    let arm = s
        .spawn_named("arm", Some(root), Transform::IDENTITY)
        .unwrap();
    let follower = s
        .spawn_named("follower", Some(arm), Transform::IDENTITY)
        .unwrap();
    let leader = s
        .spawn_named("leader", Some(arm), Transform::IDENTITY)
        .unwrap();
    let mut lj = Joint::revolute("leader_joint", Vec3::new(1.0, 2.0, 2.0), -1.0, 1.5)
        .unwrap()
        .with_origin(Transform::from_trs(
            Vec3::Y,
            Quat::from_rotation_x(0.2),
            Vec3::ONE,
        ))
        .unwrap()
        .with_velocity_limit(3.0)
        .with_effort_limit(7.5);
    lj.set_position(&[0.25]).unwrap();
    s.insert(leader, lj).unwrap();
    s.insert(
        follower,
        Joint::prismatic("follower", Vec3::Z, -0.5, 0.5)
            .unwrap()
            .with_mimic(leader, -1.5, 0.01)
            .unwrap(),
    )
    .unwrap();
    let free = s
        .spawn_named("free", Some(leader), Transform::IDENTITY)
        .unwrap();
    let mut fj = Joint::floating("free");
    let q = Quat::from_rotation_y(0.4);
    fj.set_position(&[0.1, 0.2, 0.3, q.x, q.y, q.z, q.w])
        .unwrap();
    s.insert(free, fj).unwrap();
    let plane = s
        .spawn_named("plane", Some(free), Transform::IDENTITY)
        .unwrap();
    let mut pj = Joint::planar("planar", Vec3::Z)
        .unwrap()
        .with_origin(Transform::from_translation(Vec3::X))
        .unwrap();
    pj.set_position(&[0.5, -0.5, 1.0]).unwrap();
    s.insert(plane, pj).unwrap();
    let c = s
        .spawn_named("wheel", Some(plane), Transform::IDENTITY)
        .unwrap();
    s.insert(c, Joint::continuous("wheel", Vec3::Y).unwrap())
        .unwrap();
    let fixed = s.spawn_named("tool", Some(c), Transform::IDENTITY).unwrap();
    s.insert(
        fixed,
        Joint::fixed("tool_joint")
            .with_origin(Transform::from_translation(Vec3::Z))
            .unwrap(),
    )
    .unwrap();
    armature_kinematics::apply_joints(&mut s).unwrap();
    s.update();
    s
}

#[test]
fn everything_round_trips_exactly_and_stably() {
    let s = everything();
    let again = round_trip(&s);
    let saved = ron::to_string(&s).unwrap();
    assert!(saved.warnings.is_empty(), "{:?}", saved.warnings);
    assert_eq!(
        ron::to_string(&s).unwrap().text,
        saved.text,
        "same scene, same bytes"
    );
    // World matrices agree too (the mimic joint followed its leader on load).
    for (x, y) in s.iter_pre_order().zip(again.iter_pre_order()) {
        assert_eq!(s.world(x).unwrap(), again.world(y).unwrap());
    }
    // Identical shape+material combinations share one mesh after loading.
    assert_eq!(again.assets.meshes.len(), s.assets.meshes.len());
    let kinds: Vec<JointKind> = again
        .iter_pre_order()
        .filter_map(|n| again.get::<Joint>(n).ok().map(Joint::kind))
        .collect();
    assert_eq!(kinds.len(), 6);
}

#[test]
fn content_ron_cannot_express_is_reported() {
    let mut s = Scene::new();
    let n = s.spawn(None, Transform::IDENTITY).unwrap();
    let mut p = armature_scenegraph::Primitive::triangles(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        vec![0, 1, 2],
    );
    p.colors = vec![armature_scenegraph::glam::Vec4::ONE; 3];
    let id = s
        .assets
        .meshes
        .insert(armature_scenegraph::Mesh::from_primitive(None, p));
    s.insert(n, MeshRef(id)).unwrap();
    let saved = ron::to_string(&s).unwrap();
    assert!(
        saved.warnings.iter().any(|w| w.contains("vertex colours")),
        "{:?}",
        saved.warnings
    );
}

#[test]
fn syntax_errors_carry_line_column_and_what_was_expected() {
    let e = ron_err(
        "(\n    version: 1,\n    nodes: [(\n        name: \"a\",\n        rotaton: Quat(0, 0, 0, 1),\n    )],\n)",
    );
    let msg = e.to_string();
    match e {
        RonError::Syntax { line, column, .. } => assert_eq!((line, column), (5, 9), "{msg}"),
        other => panic!("{other:?}"),
    }
    assert!(msg.starts_with("<string>:5:9: unknown field \"rotaton\" in a node, expected one of \"name\", \"translation\", \"rotation\""), "{msg}");
    let e = ron_err("(version: 1, nodes: [(mesh: Blob(size: 1))])").to_string();
    assert!(
        e.contains("unknown variant \"Blob\"") && e.contains("\"Box\""),
        "{e}"
    );
    let e = ron_err("(version: 1, nodes: [(joint: (axis: (0, 1, 0)))])").to_string();
    assert!(e.contains("missing field \"type\""), "{e}");
    let e = ron_err("(version: 1, nodes: [(translation: (1, 2))])").to_string();
    assert!(e.starts_with("<string>:1:"), "{e}");
    let e = ron_err("(version: 1, nodes: [(rotation: Quat(0, 0, 0, 0))])").to_string();
    assert!(e.contains("quaternion is zero"), "{e}");
    let e = ron_err("(version: 1, nodes: [(translation: (NaN, 0, 0))])").to_string();
    assert!(e.contains("NaN"), "{e}");
    let e = ron_err("(version: 1, nodes: [(name: \"x\",").to_string();
    assert!(e.starts_with("<string>:1:"), "{e}");
}

#[test]
fn versions_are_checked() {
    let e = ron_err("(version: 4, nodes: [(newfield: 1)])");
    assert!(
        matches!(e, RonError::UnsupportedVersion { supported: 3, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("version 4"), "{e}");
    assert!(e.to_string().contains("versions 1 to 3"), "{e}");
    // Shared meshes (issue 21) need version 3, and name an inline mesh of `meshes`.
    let e = ron_err("(version: 2, meshes: [Box(size: (1, 1, 1))], nodes: [])").to_string();
    assert!(e.contains("need `version: 3`"), "{e}");
    let e = ron_err("(version: 3, meshes: [Box(size: (1, 1, 1))], nodes: [(mesh: Shared(0))])");
    assert!(e.to_string().contains("names no inline mesh"), "{e}");
    let e = ron_err("(version: 3, nodes: [(mesh: Shared(2))])");
    assert!(e.to_string().contains("`Shared(2)`"), "{e}");
    let e = ron_err("(version: 0, nodes: [])");
    assert!(matches!(e, RonError::UnsupportedVersion { .. }), "{e}");
    let e = ron_err("(nodes: [])");
    assert!(e.to_string().contains("missing: add `version: 1`"), "{e}");
}

/// Which kind of [`RonError`] a value error is, with its source checked to be the error
/// type of the layer that refused it.
#[derive(Debug, PartialEq, Eq)]
enum Kind {
    Invalid,
    Scene,
    Shape,
    Mesh,
    Camera,
    Light,
    Kinematics,
    Other,
}

impl Kind {
    fn of(e: &RonError) -> Kind {
        use std::error::Error;
        let source_is = |check: fn(&(dyn Error + 'static)) -> bool| e.source().is_some_and(check);
        match e {
            RonError::Invalid { .. } => Kind::Invalid,
            RonError::Scene { .. } if source_is(|s| s.is::<armature_scenegraph::SceneError>()) => {
                Kind::Scene
            }
            RonError::Shape { .. }
                if source_is(|s| s.is::<armature_scenegraph::shapes::ShapeError>()) =>
            {
                Kind::Shape
            }
            RonError::Mesh { .. }
                if source_is(|s| s.is::<armature_scenegraph::mesh::MeshError>()) =>
            {
                Kind::Mesh
            }
            RonError::Camera { .. }
                if source_is(|s| s.is::<armature_scenegraph::camera::ProjectionError>()) =>
            {
                Kind::Camera
            }
            RonError::Light { .. }
                if source_is(|s| s.is::<armature_scenegraph::light::LightError>()) =>
            {
                Kind::Light
            }
            RonError::Kinematics { .. }
                if source_is(|s| s.is::<armature_kinematics::KinematicsError>()) =>
            {
                Kind::Kinematics
            }
            _ => Kind::Other,
        }
    }
}

#[test]
fn invalid_values_name_the_node() {
    let cases = [
        (
            "(version: 1, nodes: [(name: \"b\", mesh: Sphere(radius: -1))])",
            "node b: sphere: radius must be",
            Kind::Shape,
        ),
        (
            "(version: 1, nodes: [(name: \"m\", matrix: [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], translation: (1, 0, 0))])",
            "either `matrix`",
            Kind::Invalid,
        ),
        (
            "(version: 1, nodes: [(name: \"m\", matrix: [1, 2, 3])])",
            "needs 16 numbers",
            Kind::Invalid,
        ),
        (
            "(version: 1, nodes: [(name: \"m\", matrix: [1,0,0,0.5, 0,1,0,0, 0,0,1,0, 0,0,0,1])])",
            "last row",
            Kind::Scene,
        ),
        (
            "(version: 1, nodes: [(name: \"j\", joint: (type: Revolute, axis: (0, 0, 0)))])",
            "cannot be normalised",
            Kind::Kinematics,
        ),
        (
            "(version: 1, nodes: [(name: \"j\", joint: (type: Revolute, limits: (1, -1)))])",
            "lower limit is above",
            Kind::Kinematics,
        ),
        (
            "(version: 1, nodes: [(name: \"j\", joint: (type: Floating, position: [1, 2]))])",
            "takes 7 position value(s), got 2",
            Kind::Kinematics,
        ),
        (
            "(version: 1, nodes: [(name: \"j\", joint: (type: Revolute, mimic: (joint: \"ghost\")))])",
            "mimics \"ghost\"",
            Kind::Invalid,
        ),
        (
            "(version: 1, nodes: [(name: \"j\", joint: (type: Planar, mimic: (joint: \"j\")))])",
            "cannot mimic",
            Kind::Invalid,
        ),
        (
            "(version: 1, nodes: [(joint: (type: Revolute))])",
            "needs a name",
            Kind::Invalid,
        ),
        (
            "(version: 1, nodes: [(name: \"a\", joint: (type: Fixed)), (name: \"a\", joint: (type: Fixed))])",
            "second joint named",
            Kind::Invalid,
        ),
        (
            "(version: 1, nodes: [(camera: Perspective(yfov: 4, znear: 0.1))])",
            "yfov",
            Kind::Camera,
        ),
        (
            "(version: 1, nodes: [(light: Spot(inner_cone_angle: 1, outer_cone_angle: 0.5))])",
            "cone angles",
            Kind::Light,
        ),
        (
            "(version: 1, nodes: [(mesh: Inline(primitives: [(positions: [(0,0,0)], indices: [0, 1, 2])]))])",
            "out of range",
            Kind::Mesh,
        ),
        (
            "(version: 1, nodes: [(name: \"g\", mesh: Gltf(path: \"arm.glb\", mesh: 0))])",
            "without a folder",
            Kind::Invalid,
        ),
    ];
    for (text, needle, kind) in cases {
        let e = ron_err(text);
        assert_eq!(Kind::of(&e), kind, "{text}: {e:?}");
        assert!(
            e.to_string().contains(needle),
            "{text}: {e} should contain {needle:?}"
        );
    }
}

#[test]
fn garbage_never_panics() {
    for text in [
        "",
        "(",
        ")",
        "(version: 1, nodes: [(children: [(children: [(",
        "\u{0}",
        "(version: -1)",
        "[1, 2]",
        "(version: 1, nodes: 5)",
    ] {
        assert!(load_str(text).is_err(), "{text:?}");
    }
}

/// A glTF file written next to a RON file in a temporary folder.
fn gltf_fixture(dir: &Path) {
    let mut s = Scene::new();
    let a = s
        .spawn_named("gripper", None, Transform::from_translation(Vec3::X))
        .unwrap();
    let b = s
        .spawn_named("finger", Some(a), Transform::from_translation(Vec3::Y))
        .unwrap();
    for (n, name, shape) in [
        (a, "palm", Shape::cuboid(Vec3::ONE)),
        (
            b,
            "forearm",
            Shape::Cylinder {
                radius: 0.1,
                height: 1.0,
                segments: 8,
            },
        ),
    ] {
        let mut mesh = shape.mesh().unwrap();
        mesh.name = Some(name.into());
        let mat = s
            .assets
            .materials
            .insert(Material::from_color(Vec3::new(0.2, 0.4, 0.6)));
        mesh.primitives[0].material = Some(mat);
        let id = s.assets.meshes.insert(mesh);
        s.insert(n, MeshRef(id)).unwrap();
    }
    s.update();
    armature_loader::gltf::write::write(&s, dir.join("parts.glb")).unwrap();
}

#[test]
fn gltf_meshes_and_subtrees_are_referenced_relative_to_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    gltf_fixture(tmp.path());
    let text = r#"(
        version: 1,
        nodes: [
            (name: "by_name", mesh: Gltf(path: "parts.glb", mesh: "forearm")),
            (name: "by_index", mesh: Gltf(path: "parts.glb", mesh: 0)),
            (name: "holder", translation: (0, 0, 5), include: "parts.glb", children: [(name: "own_child")]),
        ],
    )"#;
    let file = tmp.path().join("scene.ron");
    std::fs::write(&file, text).unwrap();
    let loaded = armature_loader::load(&file, &opts()).unwrap();
    let s = &loaded.scene;
    let by_name = s.find_by_name("by_name").unwrap();
    let mesh = &s.assets.meshes[s.get::<MeshRef>(by_name).unwrap().0];
    assert_eq!(mesh.name.as_deref(), Some("forearm"));
    let mat = &s.assets.materials[mesh.primitives[0].material.unwrap()];
    assert_eq!(mat.base_color.z, 0.6, "the glTF material comes along");
    let by_index = s.find_by_name("by_index").unwrap();
    assert_eq!(
        s.assets.meshes[s.get::<MeshRef>(by_index).unwrap().0]
            .name
            .as_deref(),
        Some("palm")
    );
    // The included subtree sits under the holder, before its own children.
    let finger = s.find_path("holder/gripper/finger").unwrap();
    assert_eq!(
        Vec3::from(s.world(finger).unwrap().translation),
        Vec3::new(1.0, 1.0, 5.0)
    );
    assert_eq!(
        s.get::<GltfInclude>(s.find_by_name("holder").unwrap())
            .unwrap()
            .roots
            .len(),
        1
    );
    // Saving writes the references back, not the data.
    let saved = ron::to_string(s).unwrap().text;
    assert!(saved.contains("include: \"parts.glb\""), "{saved}");
    assert!(
        saved.contains("mesh: Gltf(") && !saved.contains("Inline"),
        "{saved}"
    );
    assert!(
        !saved.contains("\"finger\""),
        "included nodes are not copied:\n{saved}"
    );
    std::fs::write(tmp.path().join("again.ron"), &saved).unwrap();
    let again = armature_loader::load(tmp.path().join("again.ron"), &opts()).unwrap();
    assert_same(s, &again.scene);

    // A missing glTF file, an unknown mesh and a path leaving the folder are errors.
    let bad = [
        (
            r#"(version: 1, nodes: [(name: "x", mesh: Gltf(path: "nope.glb", mesh: 0))])"#,
            "cannot load glTF file",
        ),
        (
            r#"(version: 1, nodes: [(name: "x", mesh: Gltf(path: "parts.glb", mesh: "wrist"))])"#,
            "no mesh named \"wrist\"; its meshes are \"palm\", \"forearm\"",
        ),
        (
            r#"(version: 1, nodes: [(name: "x", mesh: Gltf(path: "parts.glb", mesh: 9))])"#,
            "there is no mesh 9",
        ),
        (
            r#"(version: 1, nodes: [(name: "x", include: "../parts.glb")])"#,
            "refused \"../parts.glb\": `..` leads outside the root folder",
        ),
        (
            r#"(version: 1, nodes: [(name: "x", include: "missing.gltf")])"#,
            "node x: cannot load glTF file",
        ),
    ];
    for (text, needle) in bad {
        std::fs::write(&file, text).unwrap();
        let e = armature_loader::load(&file, &opts())
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{e} should contain {needle:?}");
        assert!(e.contains("scene.ron"), "{e} names the file");
    }
}

fn arb_transform() -> impl Strategy<Value = Transform> {
    let t = prop::array::uniform3(-100.0f32..100.0);
    let r = prop::array::uniform4(-1.0f32..1.0);
    let s = prop::array::uniform3(0.1f32..4.0);
    let trs = (t, r, s).prop_filter_map("zero quaternion", |(t, r, s)| {
        let q = Quat::from_array(r);
        (q.length() > 0.1).then(|| Transform::from_trs(Vec3::from(t), q.normalize(), Vec3::from(s)))
    });
    let mat = prop::array::uniform12(-10.0f32..10.0)
        .prop_map(|m| Transform::Matrix(Affine3A::from_cols_array(&m)));
    prop_oneof![4 => trs, 1 => mat, 1 => Just(Transform::IDENTITY)]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Random trees of random transforms, shapes and joints survive save → load exactly.
    #[test]
    fn random_scenes_round_trip(nodes in prop::collection::vec((arb_transform(), 0usize..8, prop::option::of(0.01f32..5.0), 0u8..4, -1.0f32..1.0), 1..24)) {
        let mut s = Scene::new();
        let mut ids: Vec<NodeId> = Vec::new();
        for (i, (t, parent, size, joint, q)) in nodes.into_iter().enumerate() {
            let parent = if ids.is_empty() || parent == 0 { None } else { Some(ids[parent % ids.len()]) };
            let n = s.spawn_named(format!("n{i}"), parent, t.validated().unwrap()).unwrap();
            ids.push(n);
            if let Some(size) = size {
                let shape = Shape::Sphere { radius: size, segments: 5, rings: 3 };
                let m = s.assets.meshes.insert(shape.mesh().unwrap());
                s.insert(n, MeshRef(m)).unwrap();
                s.insert(n, shape).unwrap();
            }
            if joint > 0 && parent.is_some() {
                let kind = [JointKind::Revolute, JointKind::Prismatic, JointKind::Continuous][joint as usize - 1];
                let mut j = Joint::new(format!("j{i}"), kind, Vec3::new(q, 1.0, 0.5)).unwrap().with_origin(s.local(n).unwrap()).unwrap();
                j.set_position(&[q]).unwrap();
                s.insert(n, j).unwrap();
            }
        }
        armature_kinematics::apply_joints(&mut s).unwrap();
        s.update();
        round_trip(&s);
    }
}

#[test]
fn the_documented_example_parses() {
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/ron-format.md"))
            .unwrap();
    let start = doc.find("```ron\n").unwrap() + 7;
    let end = start + doc[start..].find("```").unwrap();
    // The example's glTF include names a file that does not exist here.
    let text: String = doc[start..end]
        .lines()
        .filter(|l| !l.trim_start().starts_with("include:"))
        .map(|l| format!("{l}\n"))
        .collect();
    let loaded =
        armature_loader::ron::from_str(&text, None, &opts()).unwrap_or_else(|e| panic!("{e}"));
    let s = &loaded.scene;
    let arm = s.find_path("base/upper_arm").unwrap();
    assert_eq!(s.get::<Joint>(arm).unwrap().name(), "shoulder");
    assert_eq!(s.get::<Joint>(arm).unwrap().position(), &[0.5]);
    let lamp = s.find_path("base/lamp").unwrap();
    assert!(s.get::<Light>(lamp).is_ok());
    // Its clip: the shoulder joint by the node's name, the lamp by its path.
    let swing = &loaded.animations[0];
    assert_eq!((swing.name(), swing.duration()), ("swing", 2.0));
    let targets: Vec<_> = swing.channels().iter().map(|c| c.target()).collect();
    assert_eq!(targets, [arm, lamp]);

    // The Animations section's example, inside a file with its node.
    let section = doc.find("## Animations").unwrap();
    let start = section + doc[section..].find("```ron\n").unwrap() + 7;
    let end = start + doc[start..].find("```").unwrap();
    let file = format!(
        "(version: 2, nodes: [(name: \"upper_arm\", joint: (type: Revolute, limits: (-1, 1)))],\n{})",
        &doc[start..end]
    );
    let loaded =
        armature_loader::ron::from_str(&file, None, &opts()).unwrap_or_else(|e| panic!("{e}"));
    let wave = &loaded.animations[0];
    assert_eq!((wave.name(), wave.duration()), ("wave", 4.0));
    assert_eq!(
        wave.channels()[0].sampler().values(),
        &[0.0, 0.6, 0.0, -0.6, 0.0]
    );
}

#[test]
fn cameras_follow_the_scene_graph_rules_that_gltf_files_follow() {
    // The rules that only the glTF loader used to check.
    let e = ron_err(
        "(version: 1, nodes: [(camera: Orthographic(xmag: 1, ymag: 1, znear: -0.5, zfar: 10))])",
    );
    assert_eq!(Kind::of(&e), Kind::Camera, "{e:?}");
    assert!(e.to_string().contains("znear -0.5"), "{e}");
    let e = ron_err(
        "(version: 1, nodes: [(camera: Perspective(yfov: 1, aspect_ratio: 0, znear: 0.1))])",
    );
    assert_eq!(Kind::of(&e), Kind::Camera, "{e:?}");
    assert!(e.to_string().contains("aspect ratio 0"), "{e}");
    // An orthographic near plane of 0 is allowed.
    let scene = load_str(
        "(version: 1, nodes: [(name: \"c\", camera: Orthographic(xmag: 2, ymag: 1, znear: 0, zfar: 10))])",
    )
    .unwrap();
    let c = scene.find_by_name("c").unwrap();
    assert_eq!(
        scene.get::<Camera>(c).unwrap().projection,
        Projection::Orthographic {
            xmag: 2.0,
            ymag: 1.0,
            znear: 0.0,
            zfar: 10.0
        }
    );
    let e = ron_err("(version: 1, nodes: [(light: Point(intensity: 1, range: 0))])");
    assert_eq!(Kind::of(&e), Kind::Light, "{e:?}");
}

#[test]
fn a_mimic_cycle_is_a_kinematics_error_with_its_source() {
    let e = ron_err(
        "(version: 1, nodes: [(name: \"a\", joint: (type: Revolute, mimic: (joint: \"b\")), children: [(name: \"b\", joint: (type: Revolute, mimic: (joint: \"a\")))])])",
    );
    assert_eq!(Kind::of(&e), Kind::Kinematics, "{e:?}");
    let source = std::error::Error::source(&e)
        .and_then(|s| s.downcast_ref::<armature_kinematics::KinematicsError>())
        .expect("the kinematics error is the source");
    assert!(source.to_string().contains("cycle"), "{source}");
}

#[test]
fn invalid_utf8_is_a_ron_error_not_a_gltf_one() {
    let bytes = b"(version: 1, nodes: [(name: \"\xFF\")])";
    let e = armature_loader::load_bytes_as(bytes, armature_loader::Format::Ron, None, &opts())
        .unwrap_err();
    match &e {
        LoadError::Ron(RonError::NotUtf8 { source, .. }) => {
            assert_eq!(source.valid_up_to(), 29, "{e}")
        }
        other => panic!("{other:?}"),
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.ron");
    std::fs::write(&path, bytes).unwrap();
    let e = ron::load(&path, &opts()).unwrap_err();
    assert!(
        matches!(&e, LoadError::Ron(RonError::NotUtf8 { file, .. }) if file.ends_with("bad.ron")),
        "{e:?}"
    );
}

#[test]
fn a_nearly_unit_quaternion_is_renormalised_and_a_non_unit_one_refused() {
    // Length 1.0005: within 1e-3 of 1, so accepted and stored as a unit quaternion.
    let scene =
        load_str("(version: 1, nodes: [(name: \"q\", rotation: Quat(0, 0, 0.6003, 0.8004))])")
            .unwrap();
    let q = scene.find_by_name("q").unwrap();
    let r = scene.local(q).unwrap().to_trs().1;
    assert!((r.length() - 1.0).abs() < 1e-6, "{r}");
    assert!((r.z - 0.6).abs() < 1e-6 && (r.w - 0.8).abs() < 1e-6, "{r}");
    // Length 1.01 and 0.5: refused, with where and how long.
    for (text, len) in [
        (
            "(version: 1, nodes: [(\n  rotation: Quat(0, 0, 0.606, 0.808))])",
            "1.01",
        ),
        (
            "(version: 1, nodes: [(\n  rotation: Quat(0, 0, 0, 0.5))])",
            "0.5",
        ),
    ] {
        let e = ron_err(text);
        let msg = e.to_string();
        assert!(
            matches!(e, RonError::Syntax { line: 2, .. }),
            "{text}: {e:?}"
        );
        assert!(msg.contains(&format!("length {len}")), "{msg}");
    }
}

#[test]
fn a_ron_file_naming_itself_as_a_gltf_file_is_an_error_not_a_recursion() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("self.ron");
    std::fs::write(
        &path,
        "(version: 1, nodes: [(name: \"loop\", include: \"self.ron\")])",
    )
    .unwrap();
    let e = ron::load(&path, &opts()).unwrap_err();
    match &e {
        LoadError::Ron(RonError::Gltf { source, .. }) => {
            assert!(matches!(**source, LoadError::NotGltf { .. }), "{source:?}")
        }
        other => panic!("{other:?}"),
    }
}
