//! Embedding: a host owns the device, the colour target and the depth buffer, draws a pass
//! of its own, and Armature draws over it with `Renderer::render_over`. The read-back
//! pixels show the host's clear, the host's geometry and Armature's scene, with depth
//! tested between them; unfit targets are refused before anything is drawn.

mod common;

use armature_render::pipeline::DEPTH_FORMAT;
use armature_render::readback::read_texture;
use armature_render::{
    Gpu, GpuOptions, RenderCamera, RenderError, Renderer, RendererOptions, ShadingMode,
};
use armature_scenegraph::shapes::Shape;
use armature_scenegraph::{MeshRef, Projection, Scene, Transform};
use glam::Vec3;
use image::RgbaImage;

const SIZE: u32 = 64;
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// The host's own geometry: a red rectangle over the left half of the frame at depth
/// 0.1 (near), drawn with depth writes.
const HOST_SHADER: &str = r"
@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    var corners = array<vec2<f32>, 6>(
        vec2(-1.0, -1.0), vec2(0.0, -1.0), vec2(0.0, 1.0),
        vec2(-1.0, -1.0), vec2(0.0, 1.0), vec2(-1.0, 1.0),
    );
    return vec4<f32>(corners[i], 0.1, 1.0);
}
@fragment
fn fs() -> @location(0) vec4<f32> {
    return vec4<f32>(1.0, 0.0, 0.0, 1.0);
}
";

/// The software adapter's device, or `None` (skipping) without one.
fn gpu() -> Option<Gpu> {
    match Gpu::new(&GpuOptions::software_vulkan()) {
        Ok(g) => Some(g),
        Err(e @ RenderError::NoAdapter { .. }) if !common::adapter_required() => {
            eprintln!("skipping: {e}");
            None
        }
        Err(e) => panic!("{e}"),
    }
}

/// What the host made: its colour target and depth buffer.
struct HostFrame {
    depth_format: wgpu::TextureFormat,
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
}

fn texture(gpu: &Gpu, format: wgpu::TextureFormat, size: u32, samples: u32) -> wgpu::Texture {
    gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("host"),
        size: wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    })
}

fn host_frame(gpu: &Gpu, depth_format: wgpu::TextureFormat) -> HostFrame {
    let color = texture(gpu, FORMAT, SIZE, 1);
    let depth = texture(gpu, depth_format, SIZE, 1);
    HostFrame {
        depth_format,
        color_view: color.create_view(&Default::default()),
        depth_view: depth.create_view(&Default::default()),
        color,
    }
}

/// The host's pass: clear to green and depth 1, then its red rectangle; submitted.
fn host_pass(gpu: &Gpu, frame: &HostFrame) {
    let device = &gpu.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("host"),
        source: wgpu::ShaderSource::Wgsl(HOST_SHADER.into()),
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("host"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: Some(wgpu::DepthStencilState {
            format: frame.depth_format,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(FORMAT.into())],
        }),
        multiview_mask: None,
        cache: None,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("host"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &frame.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::GREEN),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &frame.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.draw(0..6, 0..1);
    }
    gpu.queue.submit([encoder.finish()]);
}

/// A 2 × 2 × 2 cube at the origin and a camera on +z looking at it: the cube's +z face
/// (normal +z) fills the middle of the frame.
fn cube_scene() -> (Scene, RenderCamera) {
    let mut scene = Scene::new();
    let mesh = scene
        .assets
        .meshes
        .insert(Shape::cuboid(Vec3::splat(2.0)).mesh().unwrap());
    let node = scene.spawn(None, Transform::IDENTITY).unwrap();
    scene.insert(node, MeshRef(mesh)).unwrap();
    scene.update();
    let camera = RenderCamera::look_at(
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::ZERO,
        Projection::Perspective {
            yfov: 1.0,
            aspect_ratio: None,
            znear: 0.1,
            zfar: Some(100.0),
        },
    );
    (scene, camera)
}

fn normals_renderer(gpu: &Gpu, samples: u32) -> Renderer {
    let options = RendererOptions {
        samples,
        shading: ShadingMode::Normals,
        ..Default::default()
    };
    Renderer::with_options(&gpu.device, &gpu.queue, FORMAT, options).unwrap()
}

fn pixel(img: &RgbaImage, x: f32, y: f32) -> [u8; 4] {
    img.get_pixel(x as u32, y as u32).0
}

fn assert_near(got: [u8; 4], want: [u8; 4], what: &str) {
    let close = got.iter().zip(want).all(|(a, b)| a.abs_diff(b) <= 2);
    assert!(close, "{what}: got {got:?}, want {want:?}");
}

/// Green: the host's clear, where nothing was drawn.
const GREEN: [u8; 4] = [0, 255, 0, 255];
/// Red: the host's rectangle.
const RED: [u8; 4] = [255, 0, 0, 255];
/// The normals shading of the +z face: n·0.5 + 0.5 = (0.5, 0.5, 1) linear, stored sRGB:
/// 0.5 → 1.055·0.5^(1/2.4) − 0.055 = 0.7354 → 188.
const FACE_PLUS_Z: [u8; 4] = [188, 188, 255, 255];

/// Where the test looks: pixel centres projected from points on the cube's +z face, and
/// from a point beside the cube.
struct Probes {
    face_right: (f32, f32),
    face_left: (f32, f32),
    beside_right: (f32, f32),
}

fn probes(camera: &RenderCamera) -> Probes {
    let at = |p: Vec3| {
        let (x, y, depth) = camera.project(p, SIZE, SIZE).unwrap();
        (x, y, depth)
    };
    let (rx, ry, rd) = at(Vec3::new(0.5, 0.0, 1.0));
    let (lx, ly, ld) = at(Vec3::new(-0.5, 0.0, 1.0));
    let (bx, by, _) = at(Vec3::new(2.0, 0.0, 1.0));
    // The set-up this test relies on: the face points land on either side of the middle,
    // behind the host's rectangle (depth 0.1); the third point is off the cube.
    assert!(rx > 36.0 && lx < 28.0, "face probes at x {lx} and {rx}");
    assert!(
        rd > 0.1 && ld > 0.1,
        "the face lies behind depth 0.1: {ld}, {rd}"
    );
    let (cube_right, _, _) = at(Vec3::new(1.0, 0.0, 1.0));
    assert!(
        bx > cube_right + 2.0 && bx < SIZE as f32 - 1.0,
        "beside probe at {bx}"
    );
    Probes {
        face_right: (rx, ry),
        face_left: (lx, ly),
        beside_right: (bx, by),
    }
}

#[test]
fn armature_draws_over_the_hosts_pass_depth_tested_against_the_hosts_depth() {
    let Some(gpu) = gpu() else { return };
    let (scene, camera) = cube_scene();
    let p = probes(&camera);
    let frame = host_frame(&gpu, DEPTH_FORMAT);
    host_pass(&gpu, &frame);
    let mut renderer = normals_renderer(&gpu, 1);
    let stats = renderer
        .render_over(&scene, &camera, &frame.color_view, Some(&frame.depth_view))
        .unwrap();
    assert_eq!(stats.draw_calls, 1);
    let img = read_texture(&gpu.device, &gpu.queue, &frame.color).unwrap();

    // Right half: Armature's face over the host's clear, which survives beside the cube.
    assert_near(
        pixel(&img, p.face_right.0, p.face_right.1),
        FACE_PLUS_Z,
        "face, right",
    );
    assert_near(
        pixel(&img, p.beside_right.0, p.beside_right.1),
        GREEN,
        "beside the cube",
    );
    // Left half: the host's rectangle is nearer (0.1) than the face, so it stays in front.
    assert_near(
        pixel(&img, p.face_left.0, p.face_left.1),
        RED,
        "host rectangle over the face",
    );
    assert_near(pixel(&img, 2.0, 2.0), RED, "host rectangle, corner");
    // The top-right corner: nobody drew there.
    assert_near(
        pixel(&img, SIZE as f32 - 2.0, 2.0),
        GREEN,
        "host clear, corner",
    );
    // Every pixel is one of the three colours (no background was drawn, nothing blended).
    for px in img.pixels() {
        let known = [GREEN, RED, FACE_PLUS_Z]
            .iter()
            .any(|c| px.0.iter().zip(c).all(|(a, b)| a.abs_diff(*b) <= 2));
        assert!(known, "unexpected pixel {:?}", px.0);
    }
    // The next frame: the host moves the cube out of view, updates, draws its pass again.
    let mut scene = scene;
    let node = scene.roots().next().unwrap();
    scene
        .set_local(node, Transform::from_translation(Vec3::new(20.0, 0.0, 0.0)))
        .unwrap();
    scene.update();
    host_pass(&gpu, &frame);
    renderer
        .render_over(&scene, &camera, &frame.color_view, Some(&frame.depth_view))
        .unwrap();
    let next = read_texture(&gpu.device, &gpu.queue, &frame.color).unwrap();
    assert_near(
        pixel(&next, p.face_right.0, p.face_right.1),
        GREEN,
        "moved away, right",
    );
    assert_near(
        pixel(&next, p.face_left.0, p.face_left.1),
        RED,
        "moved away, left",
    );
}

#[test]
fn without_the_hosts_depth_the_scene_is_drawn_on_top_of_the_hosts_pixels() {
    let Some(gpu) = gpu() else { return };
    let (scene, camera) = cube_scene();
    let p = probes(&camera);
    let frame = host_frame(&gpu, DEPTH_FORMAT);
    host_pass(&gpu, &frame);
    let mut renderer = normals_renderer(&gpu, 1);
    renderer
        .render_over(&scene, &camera, &frame.color_view, None)
        .unwrap();
    let img = read_texture(&gpu.device, &gpu.queue, &frame.color).unwrap();
    assert_near(
        pixel(&img, p.face_left.0, p.face_left.1),
        FACE_PLUS_Z,
        "face over the host",
    );
    assert_near(
        pixel(&img, p.face_right.0, p.face_right.1),
        FACE_PLUS_Z,
        "face, right",
    );
    assert_near(pixel(&img, 2.0, 2.0), RED, "host rectangle, corner");
    assert_near(
        pixel(&img, p.beside_right.0, p.beside_right.1),
        GREEN,
        "beside the cube",
    );
}

#[test]
fn unfit_targets_are_refused_before_anything_is_drawn() {
    let Some(gpu) = gpu() else { return };
    let (scene, camera) = cube_scene();
    let frame = host_frame(&gpu, DEPTH_FORMAT);
    host_pass(&gpu, &frame);
    let before = read_texture(&gpu.device, &gpu.queue, &frame.color).unwrap();

    let refused = |r: Result<armature_render::FrameStats, RenderError>, needle: &str| match r {
        Err(RenderError::IncompatibleTarget(reason)) => {
            assert!(reason.contains(needle), "{reason:?} names {needle:?}")
        }
        other => panic!("expected IncompatibleTarget({needle}), got {other:?}"),
    };
    // A multisampling renderer.
    let mut msaa = normals_renderer(&gpu, 4);
    refused(
        msaa.render_over(&scene, &camera, &frame.color_view, Some(&frame.depth_view)),
        "samples: 1",
    );
    let mut renderer = normals_renderer(&gpu, 1);
    // A depth buffer of another size.
    let small = texture(&gpu, DEPTH_FORMAT, SIZE / 2, 1).create_view(&Default::default());
    refused(
        renderer.render_over(&scene, &camera, &frame.color_view, Some(&small)),
        "32x32",
    );
    // A depth buffer of another format.
    let d24 =
        texture(&gpu, wgpu::TextureFormat::Depth24Plus, SIZE, 1).create_view(&Default::default());
    refused(
        renderer.render_over(&scene, &camera, &frame.color_view, Some(&d24)),
        "Depth24Plus",
    );
    // A target of another format.
    let other =
        texture(&gpu, wgpu::TextureFormat::Rgba16Float, SIZE, 1).create_view(&Default::default());
    refused(
        renderer.render_over(&scene, &camera, &other, Some(&frame.depth_view)),
        "Rgba16Float",
    );
    // Nothing was drawn into the host's target.
    let after = read_texture(&gpu.device, &gpu.queue, &frame.color).unwrap();
    assert_eq!(after.as_raw(), before.as_raw());
}

/// The host keeps its own depth format: the renderer is made for it
/// (`RendererOptions::depth_format`) and depth-tests against the host's buffer as with
/// the default `Depth32Float`; a format without depth is refused when the renderer is made.
#[test]
fn the_host_chooses_its_depth_format() {
    let Some(gpu) = gpu() else { return };
    let (scene, camera) = cube_scene();
    let p = probes(&camera);
    for depth in [
        wgpu::TextureFormat::Depth24Plus,
        wgpu::TextureFormat::Depth24PlusStencil8,
        wgpu::TextureFormat::Depth16Unorm,
    ] {
        let frame = host_frame(&gpu, depth);
        host_pass(&gpu, &frame);
        let options = RendererOptions {
            samples: 1,
            shading: ShadingMode::Normals,
            depth_format: depth,
            ..Default::default()
        };
        let mut renderer =
            Renderer::with_options(&gpu.device, &gpu.queue, FORMAT, options).unwrap();
        renderer
            .render_over(&scene, &camera, &frame.color_view, Some(&frame.depth_view))
            .unwrap();
        let img = read_texture(&gpu.device, &gpu.queue, &frame.color).unwrap();
        let what = format!("{depth:?}");
        assert_near(
            pixel(&img, p.face_right.0, p.face_right.1),
            FACE_PLUS_Z,
            &what,
        );
        assert_near(pixel(&img, p.face_left.0, p.face_left.1), RED, &what);
        // Its own depth buffer (a plain render) is of that format too.
        let own = texture(&gpu, FORMAT, SIZE, 1);
        renderer
            .render(&scene, &camera, &own.create_view(&Default::default()))
            .unwrap();
        let img = read_texture(&gpu.device, &gpu.queue, &own).unwrap();
        assert_near(
            pixel(&img, p.face_left.0, p.face_left.1),
            FACE_PLUS_Z,
            &what,
        );
    }
    let options = RendererOptions {
        samples: 1,
        depth_format: wgpu::TextureFormat::Rgba8Unorm,
        ..Default::default()
    };
    let e = Renderer::with_options(&gpu.device, &gpu.queue, FORMAT, options)
        .err()
        .unwrap();
    assert!(matches!(e, RenderError::IncompatibleTarget(_)), "{e}");
}
