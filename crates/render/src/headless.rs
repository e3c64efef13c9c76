//! [`HeadlessRenderer`]: owns a device and an offscreen target, returns images.

use std::sync::{Arc, Mutex};

use armature_scenegraph::Scene;
use image::RgbaImage;

use crate::camera::RenderCamera;
use crate::error::{RenderError, Result};
use crate::gpu::{Gpu, GpuOptions};
use crate::readback::Readback;
use crate::renderer::{FrameStats, Renderer, RendererOptions};

/// The offscreen target's format.
pub const HEADLESS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A renderer with its own device and an offscreen image target.
///
/// ```no_run
/// use armature_render::{GpuOptions, HeadlessRenderer, RenderCamera, RendererOptions};
/// # let mut scene = armature_scenegraph::Scene::new();
/// scene.update();
/// let mut r = HeadlessRenderer::new(&GpuOptions::any(), 640, 480, RendererOptions::default())?;
/// let camera = RenderCamera::default_for(&scene, 640.0 / 480.0);
/// r.render(&scene, &camera)?.save("out.png").expect("writable");
/// # Ok::<(), armature_render::RenderError>(())
/// ```
pub struct HeadlessRenderer {
    gpu: Gpu,
    renderer: Renderer,
    size: (u32, u32),
    target: wgpu::Texture,
    view: wgpu::TextureView,
    readback: Readback,
    lost: Arc<Mutex<Option<String>>>,
    samples: u32,
}

impl HeadlessRenderer {
    /// Opens an adapter allowed by `gpu` and makes a `width` × `height` target.
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] (with advice), [`RenderError::RequestDevice`],
    /// [`RenderError::InvalidSize`].
    pub fn new(
        gpu: &GpuOptions,
        width: u32,
        height: u32,
        options: RendererOptions,
    ) -> Result<Self> {
        Self::from_gpu(Gpu::new(gpu)?, width, height, options)
    }

    /// As [`HeadlessRenderer::new`] on an opened device. The size is checked first
    /// against the device's limits and the memory the process may use
    /// ([`check_image_size`](crate::budget::check_image_size)).
    ///
    /// # Errors
    /// [`RenderError::InvalidSize`], [`RenderError::ImageTooBig`], [`RenderError::Gpu`].
    pub fn from_gpu(gpu: Gpu, width: u32, height: u32, options: RendererOptions) -> Result<Self> {
        let samples = options.samples;
        Self::check(&gpu, (width, height), samples)?;
        let lost = Arc::new(Mutex::new(None));
        let flag = lost.clone();
        gpu.device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut g) = flag.lock() {
                *g = Some(if reason == wgpu::DeviceLostReason::Destroyed {
                    format!("destroyed: {message}")
                } else {
                    message
                });
            }
        });
        let mut renderer =
            Renderer::with_options(&gpu.device, &gpu.queue, HEADLESS_FORMAT, options)?;
        renderer.watch_device_lost(lost.clone());
        let (target, view, readback) = Self::make_target(&gpu.device, width, height)?;
        Ok(HeadlessRenderer {
            gpu,
            renderer,
            size: (width, height),
            target,
            view,
            readback,
            lost,
            samples,
        })
    }

    fn check(gpu: &Gpu, size: (u32, u32), samples: u32) -> Result<()> {
        crate::budget::check_image_size(
            size,
            samples,
            &gpu.device.limits(),
            &gpu.adapter.get_info(),
            &crate::budget::HostMemory::query(),
        )
    }

    fn make_target(
        device: &wgpu::Device,
        width: u32,
        height: u32,
    ) -> Result<(wgpu::Texture, wgpu::TextureView, Readback)> {
        let max = device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::InvalidSize { width, height, max });
        }
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("armature headless target"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: HEADLESS_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = target.create_view(&wgpu::TextureViewDescriptor::default());
        Ok((target, view, Readback::new(device, width, height)))
    }

    /// The image size.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Changes the image size.
    ///
    /// # Errors
    /// [`RenderError::InvalidSize`], [`RenderError::ImageTooBig`].
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        if (width, height) != self.size {
            Self::check(&self.gpu, (width, height), self.samples)?;
            let (t, v, b) = Self::make_target(&self.gpu.device, width, height)?;
            (self.target, self.view, self.readback) = (t, v, b);
            self.size = (width, height);
        }
        Ok(())
    }

    /// The adapter in use.
    pub fn adapter_info(&self) -> wgpu::AdapterInfo {
        self.gpu.adapter.get_info()
    }

    /// The renderer (for options, stats and caches).
    pub fn renderer(&mut self) -> &mut Renderer {
        &mut self.renderer
    }

    /// The device, adapter and queue.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// Draws `scene` and reads the image back.
    ///
    /// # Errors
    /// As [`Renderer::render`], and [`RenderError::Readback`].
    pub fn render(&mut self, scene: &Scene, camera: &RenderCamera) -> Result<RgbaImage> {
        self.render_with_stats(scene, camera).map(|(img, _)| img)
    }

    /// Draws `scene` without reading it back (waits for the GPU to finish): for timing.
    ///
    /// # Errors
    /// As [`Renderer::render`].
    pub fn render_only(&mut self, scene: &Scene, camera: &RenderCamera) -> Result<FrameStats> {
        let stats = self.renderer.render(scene, camera, &self.view)?;
        self.wait()?;
        Ok(stats)
    }

    fn wait(&self) -> Result<()> {
        self.gpu
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| self.lost_or(RenderError::Readback(e.to_string())))?;
        Ok(())
    }

    fn lost_or(&self, e: RenderError) -> RenderError {
        match self.lost.lock().ok().and_then(|g| g.clone()) {
            Some(reason) => RenderError::DeviceLost(reason),
            None => e,
        }
    }

    /// Draws `scene`, reads the image back and returns it with the frame's statistics.
    ///
    /// # Errors
    /// As [`HeadlessRenderer::render`].
    pub fn render_with_stats(
        &mut self,
        scene: &Scene,
        camera: &RenderCamera,
    ) -> Result<(RgbaImage, FrameStats)> {
        let stats = self.renderer.render(scene, camera, &self.view)?;
        let img = self
            .readback
            .read(&self.gpu.device, &self.gpu.queue, &self.target)
            .map_err(|e| match e {
                RenderError::Readback(_) => self.lost_or(e),
                other => other,
            })?;
        Ok((img, stats))
    }
}
