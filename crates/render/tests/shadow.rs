//! The model's shadow ([`RendererOptions::shadows`]): a box floating over a floor, lit by
//! a directional light slanted 45°, seen from straight above. With shadows the floor where
//! the light's ray through the box lands is darker; the floor far from it, and the box's
//! own lit top, are unchanged; without a directional light nothing changes.

mod common;

use armature_render::{RenderCamera, RendererOptions};
use armature_scenegraph::{Projection, Scene};
use glam::Vec3;

/// A 1 m box centred 2 m above a 10 m floor; the sun travels along (1, −1, 0)/√2, so the
/// box's shadow covers x ∈ [1, 3], z ∈ [−0.5, 0.5] of the floor.
fn scene(light: &str) -> Scene {
    let text = format!(
        r#"(
    version: 2,
    nodes: [
        (name: "floor", mesh: Plane(size: (10, 10)),
         material: (name: "floor", base_color: (0.5, 0.5, 0.5, 1), roughness: 1)),
        (name: "box", translation: (0, 2, 0), mesh: Box(size: (1, 1, 1)),
         material: (name: "box", base_color: (0.8, 0.2, 0.1, 1), roughness: 1)),
        (name: "tilt", rotation: AxisAngle(axis: (0, 0, 1), degrees: 45), children: [
            (name: "sun", rotation: AxisAngle(axis: (1, 0, 0), degrees: -90), {light}),
        ]),
    ],
)"#
    );
    let mut scene = armature_loader::ron::from_str(&text, None, &Default::default())
        .expect("the test scene loads")
        .scene;
    scene.update();
    scene
}

fn top_camera() -> RenderCamera {
    RenderCamera::look_at(
        Vec3::new(0.0, 10.0, 0.0),
        Vec3::ZERO,
        Projection::Orthographic {
            xmag: 6.0,
            ymag: 6.0,
            znear: 0.1,
            zfar: 20.0,
        },
    )
}

const SIZE: u32 = 96;

/// The pixel showing world point `p`.
fn pixel(img: &image::RgbaImage, p: Vec3) -> [u8; 4] {
    let (x, y, _) = top_camera().project(p, SIZE, SIZE).unwrap();
    img.get_pixel(x as u32, y as u32).0
}

fn luma(p: [u8; 4]) -> u32 {
    p[0] as u32 + p[1] as u32 + p[2] as u32
}

fn render(scene: &Scene, shadows: bool) -> Option<(image::RgbaImage, usize)> {
    let mut r = common::software(
        SIZE,
        SIZE,
        RendererOptions {
            shadows,
            ..common::exact()
        },
    )?;
    let (img, stats) = r.render_with_stats(scene, &top_camera()).unwrap();
    Some((img, stats.shadow_draw_calls))
}

#[test]
fn the_shadow_darkens_the_floor_under_the_model_and_nothing_far_from_it() {
    let s = scene("light: Directional(intensity: 2)");
    let Some((plain, none)) = render(&s, false) else {
        return;
    };
    let (shadowed, casters) = render(&s, true).unwrap();
    assert_eq!(none, 0, "no shadow pass without shadows");
    assert_eq!(casters, 2, "floor and box cast (one draw each)");
    let under = Vec3::new(2.0, 0.0, 0.0);
    let far = Vec3::new(-4.0, 0.0, -4.0);
    let top = Vec3::new(0.0, 2.5, 0.0);
    // Lit floor: 0.5 · (2 · cos 45° + ambient 0.08) ≈ 0.75 linear; in shadow only the
    // ambient, 0.04 linear (sRGB ≈ 56).
    let (lit, dark) = (pixel(&plain, under), pixel(&shadowed, under));
    assert!(luma(lit) > 3 * 200, "{lit:?}");
    assert!(luma(dark) < 3 * 70, "{dark:?}");
    assert_eq!(
        pixel(&plain, far),
        pixel(&shadowed, far),
        "far from the box"
    );
    assert_eq!(
        pixel(&plain, top),
        pixel(&shadowed, top),
        "the box's lit top"
    );
    // Just outside the shadow's edge (x = 3, with the filter's blur): lit as before.
    let beside = Vec3::new(2.0, 0.0, 1.5);
    assert_eq!(pixel(&plain, beside), pixel(&shadowed, beside));
}

#[test]
fn without_a_directional_light_there_is_no_shadow() {
    let s = scene("light: Point(intensity: 40)");
    let Some((plain, _)) = render(&s, false) else {
        return;
    };
    let (shadowed, casters) = render(&s, true).unwrap();
    assert_eq!(casters, 0);
    assert_eq!(plain.as_raw(), shadowed.as_raw());
}
