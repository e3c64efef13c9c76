//! Normal maps (`normalTexture`, its `scale`, the tangent stream) on lavapipe.
//!
//! Each case draws a flat quad twice: once with a constant tangent-space normal map that
//! tilts its normal, and once without a map but with the vertex normals set to the
//! world-space normal the map should produce (computed here by hand from the tangent
//! frame). The two must shade alike, in the lit image and in the normals view, whose
//! centre pixel is also decoded and compared with the hand-computed normal. Every case
//! also checks that the map changed the picture, so a renderer that ignores it fails.

mod common;

use armature_render::{HeadlessRenderer, RenderCamera, RendererOptions, ShadingMode};
use armature_scenegraph::mesh::MorphTarget;
use armature_scenegraph::{
    Material, Mesh, MeshRef, Primitive, Projection, Scene, Skin, SkinRef, Texture, TextureRef,
    Transform,
};
use glam::{Quat, Vec2, Vec3, Vec4};
use image::RgbaImage;

const W: u32 = 64;
const H: u32 = 64;

/// The tangent-space normal every map here holds: tilted in both x and y, so a wrong
/// tangent direction or a wrong bitangent sign each give another normal.
fn tilted() -> Vec3 {
    Vec3::new(0.45, -0.3, 0.84).normalize()
}

/// A 4×4 linear RGBA texture holding the tangent-space normal `n` (`(n + 1) / 2`).
fn normal_texture(n: Vec3) -> Texture {
    let c = ((n + Vec3::ONE) * 0.5 * 255.0).round();
    let texel = [c.x as u8, c.y as u8, c.z as u8, 255];
    Texture {
        name: Some("normal map".into()),
        width: 4,
        height: 4,
        rgba8: texel.repeat(16),
        mip_levels: Vec::new(),
        sampler: Default::default(),
        basis: None,
    }
}

/// The normal the texture really holds after 8-bit quantisation.
fn quantised(n: Vec3) -> Vec3 {
    let c = ((n + Vec3::ONE) * 0.5 * 255.0).round();
    (c / 255.0 * 2.0 - Vec3::ONE).normalize()
}

/// The quad [-1, 1]² in the xy plane facing +z. `mirrored_uv`: u runs against x (the
/// tangent is then −x and the bitangent sign −1, as MikkTSpace gives mirrored UVs).
/// Texture v runs down the image, so the bitangent (image up) is +y either way.
fn quad(mirrored_uv: bool) -> Primitive {
    let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
    let positions = corners.map(|(x, y)| Vec3::new(x, y, 0.0)).to_vec();
    let mut p = Primitive::triangles(positions, vec![0, 1, 2, 0, 2, 3]);
    p.normals = vec![Vec3::Z; 4];
    p.uvs = corners
        .map(|(x, y)| {
            let u = (x + 1.0) * 0.5;
            Vec2::new(if mirrored_uv { 1.0 - u } else { u }, (1.0 - y) * 0.5)
        })
        .to_vec();
    p.tangents = if mirrored_uv {
        vec![Vec4::new(-1.0, 0.0, 0.0, -1.0); 4]
    } else {
        vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 4]
    };
    p
}

fn plain_material() -> Material {
    Material {
        metallic: 0.0,
        roughness: 0.6,
        ..Material::from_color(Vec3::new(0.8, 0.8, 0.8))
    }
}

/// One node drawing `p` with `material` (a normal map holding `map` when given, with
/// `scale`), under `t`.
fn scene_with(mut p: Primitive, map: Option<(Vec3, f32)>, t: Transform) -> Scene {
    let mut scene = Scene::new();
    let mut material = plain_material();
    if let Some((n, scale)) = map {
        let texture = scene.assets.textures.insert(normal_texture(n));
        material.normal_texture = Some(TextureRef {
            texture,
            tex_coord: 0,
            transform: None,
        });
        material.normal_scale = scale;
    }
    p.material = Some(scene.assets.materials.insert(material));
    let mesh = scene.assets.meshes.insert(Mesh::from_primitive(None, p));
    let node = scene.spawn(None, t).unwrap();
    scene.insert(node, MeshRef(mesh)).unwrap();
    scene.update();
    scene
}

/// The reference: `p` without its map, its tangents and with every normal `n`.
fn reference(mut p: Primitive, n: Vec3, t: Transform) -> Scene {
    p.tangents.clear();
    p.normals = vec![n; p.positions.len()];
    scene_with(p, None, t)
}

fn camera() -> RenderCamera {
    RenderCamera::look_at(
        Vec3::new(0.3, 0.4, 3.0),
        Vec3::ZERO,
        Projection::Perspective {
            yfov: 0.9,
            aspect_ratio: None,
            znear: 0.1,
            zfar: Some(20.0),
        },
    )
}

struct Renderers {
    lit: HeadlessRenderer,
    normals: HeadlessRenderer,
}

fn renderers() -> Option<Renderers> {
    let normals = RendererOptions {
        shading: ShadingMode::Normals,
        ..common::exact()
    };
    Some(Renderers {
        lit: common::software(W, H, common::exact())?,
        normals: common::software(W, H, normals)?,
    })
}

fn draw(r: &mut HeadlessRenderer, scene: &Scene) -> RgbaImage {
    let (img, stats) = r.render_with_stats(scene, &camera()).unwrap();
    assert!(stats.warnings.is_empty(), "{:?}", stats.warnings);
    img
}

/// The world-space normal the normals view shows at the image centre.
fn centre_normal(img: &RgbaImage) -> Vec3 {
    let p = img.get_pixel(W / 2, H / 2).0;
    let linear = armature_render::srgb8_to_linear([p[0], p[1], p[2]]);
    (linear.truncate() * 2.0 - Vec3::ONE).normalize()
}

/// Draws `mapped` and `expected` in both modes and checks that they agree, that the
/// centre normal is `want`, and that `flat` (the quad without its map) looks different.
fn check(
    r: &mut Renderers,
    name: &str,
    mapped: &Scene,
    expected: &Scene,
    flat: &Scene,
    want: Vec3,
) {
    let a = draw(&mut r.lit, mapped);
    let b = draw(&mut r.lit, expected);
    let c = draw(&mut r.lit, flat);
    let diff = common::differing_fraction(&a, &b, 3);
    if diff > 0.01 {
        let out = std::env::temp_dir();
        a.save(out.join(format!("{name}_mapped.png"))).ok();
        b.save(out.join(format!("{name}_expected.png"))).ok();
    }
    assert!(
        diff <= 0.01,
        "{name}: {:.2} % of the lit pixels differ from the tilted-normal quad",
        diff * 100.0
    );
    assert!(
        common::differing_fraction(&a, &c, 8) > 0.2,
        "{name}: the normal map changed nothing"
    );
    let na = draw(&mut r.normals, mapped);
    let nb = draw(&mut r.normals, expected);
    assert!(
        common::differing_fraction(&na, &nb, 3) <= 0.01,
        "{name}: the normals views differ"
    );
    let got = centre_normal(&na);
    assert!(
        got.angle_between(want) < 0.03,
        "{name}: the centre normal is {got}, expected {want}"
    );
}

#[test]
fn a_tilted_normal_map_shades_like_the_tilted_normal() {
    let Some(mut r) = renderers() else { return };
    let n = quantised(tilted());
    // Tangent +x, bitangent +y, normal +z: the map's normal as it is.
    let t = Transform::IDENTITY;
    check(
        &mut r,
        "plain",
        &scene_with(quad(false), Some((tilted(), 1.0)), t),
        &reference(quad(false), n, t),
        &reference(quad(false), Vec3::Z, t),
        n,
    );
}

#[test]
fn mirrored_uvs_flip_the_tangent_and_the_bitangent_sign() {
    let Some(mut r) = renderers() else { return };
    let n = quantised(tilted());
    // Tangent −x with w = −1: the bitangent n × t · w is still +y.
    let want = Vec3::new(-n.x, n.y, n.z);
    let t = Transform::IDENTITY;
    check(
        &mut r,
        "mirrored_uv",
        &scene_with(quad(true), Some((tilted(), 1.0)), t),
        &reference(quad(true), want, t),
        &reference(quad(true), Vec3::Z, t),
        want,
    );
}

#[test]
fn the_scale_multiplies_the_maps_x_and_y() {
    let Some(mut r) = renderers() else { return };
    let n = quantised(tilted());
    let want = Vec3::new(0.4 * n.x, 0.4 * n.y, n.z).normalize();
    let t = Transform::IDENTITY;
    check(
        &mut r,
        "scale",
        &scene_with(quad(false), Some((tilted(), 0.4)), t),
        &reference(quad(false), want, t),
        &reference(quad(false), Vec3::Z, t),
        want,
    );
}

/// A rotation with a mirror (x scaled by −1): tangents follow the matrix, and the mirror
/// flips the bitangent (N·n × M·t points against M·b).
fn mirrored_node() -> Transform {
    Transform::from_scale(Vec3::new(-1.0, 1.0, 1.0))
        .with_rotation(Quat::from_rotation_y(0.35) * Quat::from_rotation_x(-0.2))
}

#[test]
fn a_mirroring_node_keeps_the_tangent_frame_right_handed() {
    let Some(mut r) = renderers() else { return };
    let n = quantised(tilted());
    let t = mirrored_node();
    // The reference's object-space normal is the map's normal in the quad's own frame;
    // the renderer carries it to the world by the node's normal matrix.
    let world = t.to_affine().matrix3 * Vec3::new(n.x, n.y, n.z);
    check(
        &mut r,
        "mirrored_node",
        &scene_with(quad(false), Some((tilted(), 1.0)), t),
        &reference(quad(false), n, t),
        &reference(quad(false), Vec3::Z, t),
        world.normalize(),
    );
}

#[test]
fn skinned_tangents_follow_the_joint_matrices() {
    let Some(mut r) = renderers() else { return };
    let n = quantised(tilted());
    let joint = mirrored_node();
    // Skinned to one joint: drawn as the static quad under the joint's transform.
    let skinned = |mut p: Primitive, map: Option<(Vec3, f32)>| {
        p.joints = vec![[0; 4]; 4];
        p.weights = vec![Vec4::X; 4];
        let mut scene = scene_with(p, map, Transform::IDENTITY);
        let node = scene.iter::<MeshRef>().next().unwrap().0;
        let j = scene.spawn(None, joint).unwrap();
        let skin = scene.assets.skins.insert(Skin::new(vec![j], None));
        scene.insert(node, SkinRef(skin)).unwrap();
        scene.update();
        scene
    };
    let mapped = skinned(quad(false), Some((tilted(), 1.0)));
    let world = (joint.to_affine().matrix3 * n).normalize();
    check(
        &mut r,
        "skinned",
        &mapped,
        &reference(quad(false), n, joint),
        &reference(quad(false), Vec3::Z, joint),
        world,
    );
    draw(&mut r.lit, &mapped);
    assert!(r.lit.renderer().last_stats().deformed_nodes > 0);
}

#[test]
fn morph_targets_move_the_tangents() {
    let Some(mut r) = renderers() else { return };
    let n = quantised(tilted());
    // One target turning the tangent from +x to +y, at full weight: the bitangent
    // n × t is then −x, so the map's (x, y, z) lands on (−y, x, z).
    let mut p = quad(false);
    p.morph_targets = vec![MorphTarget {
        positions: vec![Vec3::ZERO; 4],
        normals: Vec::new(),
        tangents: vec![Vec3::new(-1.0, 1.0, 0.0); 4],
    }];
    let mut mapped = scene_with(p, Some((tilted(), 1.0)), Transform::IDENTITY);
    let mesh = mapped.iter::<MeshRef>().next().unwrap().1.0;
    mapped.assets.meshes[mesh].weights = vec![1.0];
    let want = Vec3::new(-n.y, n.x, n.z);
    let t = Transform::IDENTITY;
    check(
        &mut r,
        "morphed",
        &mapped,
        &reference(quad(false), want, t),
        &reference(quad(false), Vec3::Z, t),
        want,
    );
    draw(&mut r.lit, &mapped);
    assert!(r.lit.renderer().last_stats().deformed_nodes > 0);
}

#[test]
fn tangents_without_a_normal_map_change_nothing() {
    let Some(mut r) = renderers() else { return };
    let t = mirrored_node();
    let with = scene_with(quad(false), None, t);
    let without = reference(quad(false), Vec3::Z, t);
    let a = draw(&mut r.lit, &with);
    let b = draw(&mut r.lit, &without);
    assert_eq!(a, b, "a tangent stream alone changed the picture");
    assert_eq!(r.lit.renderer().last_stats().draw_calls, 1);
}

#[test]
fn double_sided_back_faces_turn_the_whole_tangent_frame() {
    let Some(mut r) = renderers() else { return };
    let n = quantised(tilted());
    // Seen from behind (turned half a turn about y), a double-sided quad shows the mapped
    // normal turned around, as its geometric twin does.
    let t = Transform::from_rotation(Quat::from_rotation_y(std::f32::consts::PI));
    let double = |mut s: Scene| {
        for (_, m) in s.assets.materials.iter_mut() {
            m.double_sided = true;
        }
        s
    };
    let world = t.to_affine().matrix3 * n;
    check(
        &mut r,
        "back_face",
        &double(scene_with(quad(false), Some((tilted(), 1.0)), t)),
        &double(reference(quad(false), n, t)),
        &double(reference(quad(false), Vec3::Z, t)),
        -world,
    );
}
