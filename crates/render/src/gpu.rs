//! Finding an adapter and opening a device, with errors that say what to install.

use crate::error::{RenderError, Result};

/// Which adapters to consider.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GpuOptions {
    /// The backends to search.
    pub backends: wgpu::Backends,
    /// Accept only a software (CPU) adapter, such as Mesa's lavapipe or llvmpipe: pixel
    /// output is then the same on every machine with the same Mesa version.
    pub software: bool,
}

impl GpuOptions {
    /// Any adapter of any backend, hardware preferred.
    pub fn any() -> Self {
        GpuOptions {
            backends: wgpu::Backends::all(),
            software: false,
        }
    }

    /// Any software (CPU) adapter of any backend: Mesa's Vulkan lavapipe when it is
    /// installed, else its OpenGL llvmpipe (what `--software` asks for). Among software
    /// adapters Vulkan is preferred, then the others in [`backend_rank`]'s order.
    pub fn software() -> Self {
        GpuOptions {
            backends: wgpu::Backends::all(),
            software: true,
        }
    }

    /// Mesa's software Vulkan driver (lavapipe) only: what golden-image tests pin.
    pub fn software_vulkan() -> Self {
        GpuOptions {
            backends: wgpu::Backends::VULKAN,
            software: true,
        }
    }
}

impl Default for GpuOptions {
    fn default() -> Self {
        Self::any()
    }
}

/// An adapter with its open device and queue.
#[derive(Debug)]
pub struct Gpu {
    /// The instance the adapter came from (needed to make window surfaces).
    pub instance: wgpu::Instance,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

/// How an adapter is ranked (lower is better): by its device type (hardware first),
/// then by its backend ([`backend_rank`]).
fn rank(info: &wgpu::AdapterInfo) -> (u8, u8) {
    (device_rank(info.device_type), backend_rank(info.backend))
}

/// The order of backends among adapters of one device type: Vulkan, Metal, DirectX 12,
/// then OpenGL (which wgpu supports least completely), then the rest.
fn backend_rank(backend: wgpu::Backend) -> u8 {
    match backend {
        wgpu::Backend::Vulkan => 0,
        wgpu::Backend::Metal => 1,
        wgpu::Backend::Dx12 => 2,
        wgpu::Backend::Gl => 3,
        _ => 4,
    }
}

fn device_rank(device_type: wgpu::DeviceType) -> u8 {
    match device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

/// The backends of `backends` in words ("Vulkan, Metal"), for messages.
fn backend_names(backends: wgpu::Backends) -> String {
    use wgpu::Backends as B;
    let names = [
        (B::VULKAN, "Vulkan"),
        (B::METAL, "Metal"),
        (B::DX12, "DirectX 12"),
        (B::GL, "OpenGL"),
        (B::BROWSER_WEBGPU, "WebGPU"),
    ];
    let listed: Vec<&str> = names
        .iter()
        .filter(|(b, _)| backends.contains(*b))
        .map(|&(_, name)| name)
        .collect();
    if listed.is_empty() {
        "none".to_owned()
    } else {
        listed.join(", ")
    }
}

/// A device type in words, for messages.
fn device_type_name(t: wgpu::DeviceType) -> &'static str {
    match t {
        wgpu::DeviceType::Cpu => "software",
        wgpu::DeviceType::IntegratedGpu => "integrated GPU",
        wgpu::DeviceType::DiscreteGpu => "discrete GPU",
        wgpu::DeviceType::VirtualGpu => "virtual GPU",
        wgpu::DeviceType::Other => "other",
    }
}

/// Picks the best adapter `options` allow from `instance`.
///
/// # Errors
/// [`RenderError::NoAdapter`] naming what was found, with the advice to install Mesa's
/// software drivers.
pub fn pick_adapter(instance: &wgpu::Instance, options: &GpuOptions) -> Result<wgpu::Adapter> {
    let adapters = pollster::block_on(instance.enumerate_adapters(options.backends));
    let mut found = Vec::new();
    let mut best: Option<((u8, u8), wgpu::Adapter)> = None;
    for a in adapters {
        let info = a.get_info();
        found.push(format!(
            "{} ({}, {})",
            info.name,
            info.backend,
            device_type_name(info.device_type)
        ));
        if options.software && info.device_type != wgpu::DeviceType::Cpu {
            continue;
        }
        let r = rank(&info);
        if best.as_ref().is_none_or(|(b, _)| r < *b) {
            best = Some((r, a));
        }
    }
    best.map(|(_, a)| a).ok_or_else(|| RenderError::NoAdapter {
        backends: format!(
            "{}{}",
            backend_names(options.backends),
            if options.software {
                ", software only"
            } else {
                ""
            }
        ),
        found: if found.is_empty() {
            String::new()
        } else {
            format!(", found only: {}", found.join(", "))
        },
    })
}

impl Gpu {
    /// Opens the best adapter `options` allow, with the adapter's own limits and the
    /// optional features the renderer uses when present (`POLYGON_MODE_LINE`, texture
    /// compression).
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`], [`RenderError::RequestDevice`].
    pub fn new(options: &GpuOptions) -> Result<Gpu> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: options.backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        Self::with_instance(instance, options)
    }

    /// As [`Gpu::new`] with an instance made by the caller (e.g. with a display handle).
    ///
    /// # Errors
    /// As [`Gpu::new`].
    pub fn with_instance(instance: wgpu::Instance, options: &GpuOptions) -> Result<Gpu> {
        let adapter = pick_adapter(&instance, options)?;
        let (device, queue) = open_device(&adapter)?;
        Ok(Gpu {
            instance,
            adapter,
            device,
            queue,
        })
    }
}

/// Opens a device on `adapter` with its limits, and `POLYGON_MODE_LINE` and the texture
/// compression features ([`crate::basis::COMPRESSION_FEATURES`]) when available.
///
/// # Errors
/// [`RenderError::RequestDevice`].
pub fn open_device(adapter: &wgpu::Adapter) -> Result<(wgpu::Device, wgpu::Queue)> {
    let features = adapter.features()
        & (wgpu::Features::POLYGON_MODE_LINE | crate::basis::COMPRESSION_FEATURES);
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("armature"),
        required_features: features,
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .map_err(|e| RenderError::RequestDevice {
        adapter: adapter.get_info().name,
        reason: e.to_string(),
    })
}

#[cfg(test)]
mod names {
    use super::{backend_names, device_type_name};

    #[test]
    fn backends_and_device_types_read_as_words() {
        assert_eq!(backend_names(wgpu::Backends::VULKAN), "Vulkan");
        assert_eq!(
            backend_names(wgpu::Backends::VULKAN | wgpu::Backends::GL),
            "Vulkan, OpenGL"
        );
        assert_eq!(backend_names(wgpu::Backends::empty()), "none");
        assert_eq!(device_type_name(wgpu::DeviceType::Cpu), "software");
        assert_eq!(format!("{}", wgpu::Backend::Vulkan), "vulkan");
    }

    /// Issue 21: `--software` takes whichever software adapter exists; with both, Mesa's
    /// Vulkan lavapipe wins over its OpenGL llvmpipe, and hardware over either.
    #[test]
    fn software_prefers_vulkan_and_accepts_gl() {
        use wgpu::{Backend, DeviceType};
        let key = |t, b| (super::device_rank(t), super::backend_rank(b));
        assert!(key(DeviceType::Cpu, Backend::Vulkan) < key(DeviceType::Cpu, Backend::Gl));
        assert!(
            key(DeviceType::IntegratedGpu, Backend::Gl) < key(DeviceType::Cpu, Backend::Vulkan)
        );
        assert!(
            key(DeviceType::DiscreteGpu, Backend::Vulkan)
                < key(DeviceType::DiscreteGpu, Backend::Gl)
        );
        let software = super::GpuOptions::software();
        assert!(software.software);
        assert!(
            software
                .backends
                .contains(wgpu::Backends::VULKAN | wgpu::Backends::GL)
        );
    }
}
