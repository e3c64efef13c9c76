//! What an image costs before it is drawn: the memory a headless render needs
//! ([`render_bytes`]) and the check that the device and the process can hold it
//! ([`check_image_size`]): each side within the device's largest texture, the read-back
//! buffer within its largest buffer, and the memory in main memory within what the system
//! has free (`MemAvailable`) and what the process may still map (its address-space limit,
//! `RLIMIT_AS`, as `ulimit -v` sets it). [`HeadlessRenderer`](crate::HeadlessRenderer)
//! checks this before it allocates, so an image too large is a
//! [`RenderError::ImageTooBig`], not an allocation failure inside the driver.

use crate::error::{RenderError, Result, SizeLimit};

/// Bytes of memory a headless render of `width`×`height` pixels with `samples` per pixel
/// needs at the least: the target, the read-back buffer and the image read back (4 bytes a
/// pixel each), the depth buffer (4 bytes a sample) and, with more than one sample, the
/// multisampled colour buffer (4 bytes a sample).
pub fn render_bytes(width: u32, height: u32, samples: u32) -> u64 {
    let pixels = u64::from(width) * u64::from(height);
    let samples = u64::from(samples.max(1));
    let msaa = if samples > 1 { 4 * samples } else { 0 };
    pixels * (3 * 4 + 4 * samples + msaa)
}

/// The part of [`render_bytes`] that is in main memory whatever the adapter: the
/// read-back buffer and the image read back.
pub fn host_bytes(width: u32, height: u32) -> u64 {
    u64::from(width) * u64::from(height) * 8
}

/// What the process may still allocate in main memory, where the system says.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HostMemory {
    /// Free memory (`MemAvailable` of `/proc/meminfo`).
    pub available: Option<u64>,
    /// Address space left under the process's `RLIMIT_AS` (its limit less its current
    /// virtual size); `None` when unlimited or unknown.
    pub address_space: Option<u64>,
}

impl HostMemory {
    /// Reads `/proc/meminfo` and `/proc/self/{limits,status}` (Linux; elsewhere nothing
    /// is known and nothing is refused up front).
    pub fn query() -> Self {
        HostMemory {
            available: read_kib("/proc/meminfo", "MemAvailable:").map(|k| k * 1024),
            address_space: address_space_left(),
        }
    }
}

/// The number of kibibytes on the line of `file` starting with `key`.
fn read_kib(file: &str, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(file).ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    line[key.len()..].split_whitespace().next()?.parse().ok()
}

/// `RLIMIT_AS`'s soft limit less the process's `VmSize`.
fn address_space_left() -> Option<u64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft: u64 = line["Max address space".len()..]
        .split_whitespace()
        .next()?
        .parse()
        .ok()?; // "unlimited" does not parse: no limit
    let used = read_kib("/proc/self/status", "VmSize:").map_or(0, |k| k * 1024);
    Some(soft.saturating_sub(used))
}

/// Checks that a device with `limits` (adapter `adapter`) can draw a `width`×`height`
/// image with `samples` per pixel within `memory` (see the [module docs](self)). A
/// software adapter draws in main memory, so all of [`render_bytes`] counts against free
/// memory and the address space; on a GPU, the [`host_bytes`] count against the address
/// space.
///
/// # Errors
/// [`RenderError::ImageTooBig`] saying which limit the size exceeds.
pub fn check_image_size(
    (width, height): (u32, u32),
    samples: u32,
    limits: &wgpu::Limits,
    adapter: &wgpu::AdapterInfo,
    memory: &HostMemory,
) -> Result<()> {
    let too_big = |limit| RenderError::ImageTooBig {
        width,
        height,
        samples,
        adapter: adapter.name.clone(),
        limit,
    };
    let max = limits.max_texture_dimension_2d;
    if width > max || height > max {
        return Err(too_big(SizeLimit::Side { max }));
    }
    let align = u64::from(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let readback = (u64::from(width) * 4).div_ceil(align) * align * u64::from(height);
    if readback > limits.max_buffer_size {
        return Err(too_big(SizeLimit::Buffer {
            need: readback,
            max: limits.max_buffer_size,
        }));
    }
    let software = adapter.device_type == wgpu::DeviceType::Cpu;
    let need = render_bytes(width, height, samples);
    if let Some(free) = memory.available.filter(|&free| software && need > free) {
        return Err(too_big(SizeLimit::Memory { need, free }));
    }
    let mapped = if software {
        need
    } else {
        host_bytes(width, height)
    };
    if let Some(left) = memory.address_space.filter(|&left| mapped > left) {
        return Err(too_big(SizeLimit::AddressSpace { need: mapped, left }));
    }
    Ok(())
}
