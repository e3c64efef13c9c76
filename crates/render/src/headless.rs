//! [`HeadlessRenderer`]: owns a device and an offscreen target, returns images.

use std::sync::{Arc, Mutex};

use armature_scenegraph::Scene;
use image::RgbaImage;

use crate::camera::RenderCamera;
use crate::error::{RenderError, Result};
use crate::gpu::{Gpu, GpuOptions};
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
    readback: wgpu::Buffer,
    lost: Arc<Mutex<Option<String>>>,
}

/// Bytes per row of the readback buffer: `width * 4` rounded up to wgpu's copy alignment.
fn padded_row(width: u32) -> u32 {
    let a = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * 4).div_ceil(a) * a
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

    /// As [`HeadlessRenderer::new`] on an opened device.
    ///
    /// # Errors
    /// [`RenderError::InvalidSize`], [`RenderError::Gpu`].
    pub fn from_gpu(gpu: Gpu, width: u32, height: u32, options: RendererOptions) -> Result<Self> {
        let lost = Arc::new(Mutex::new(None));
        let flag = lost.clone();
        gpu.device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut g) = flag.lock() {
                *g = Some(format!("{reason:?}: {message}"));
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
        })
    }

    fn make_target(
        device: &wgpu::Device,
        width: u32,
        height: u32,
    ) -> Result<(wgpu::Texture, wgpu::TextureView, wgpu::Buffer)> {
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
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("armature readback"),
            size: padded_row(width) as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok((target, view, readback))
    }

    /// The image size.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Changes the image size.
    ///
    /// # Errors
    /// [`RenderError::InvalidSize`].
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        if (width, height) != self.size {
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
        let (w, h) = self.size;
        let row = padded_row(w);
        let device = self.gpu.device.clone();
        crate::renderer::scoped(&device, "the image readback", || {
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("armature readback"),
            });
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.target,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(row),
                        rows_per_image: Some(h),
                    },
                },
                wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
            );
            self.gpu.queue.submit([encoder.finish()]);
            Ok(())
        })?;
        let (tx, rx) = std::sync::mpsc::channel();
        self.readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| self.lost_or(RenderError::Readback(e.to_string())))?;
        let mut pixels = Vec::with_capacity(w as usize * h as usize * 4);
        {
            let data = self
                .readback
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for y in 0..h as usize {
                let start = y * row as usize;
                pixels.extend_from_slice(&data[start..start + w as usize * 4]);
            }
        }
        self.readback.unmap();
        let img = RgbaImage::from_raw(w, h, pixels)
            .ok_or_else(|| RenderError::Readback("short image".into()))?;
        Ok((img, stats))
    }
}
