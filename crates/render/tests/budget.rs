//! `budget::check_image_size`: the device's texture and buffer limits, free memory for a
//! software adapter, and the process's address-space limit, by hand.

use armature_render::budget::{HostMemory, check_image_size, host_bytes, render_bytes};
use armature_render::{RenderError, SizeLimit};

fn adapter(device_type: wgpu::DeviceType) -> wgpu::AdapterInfo {
    wgpu::AdapterInfo {
        name: "llvmpipe".into(),
        ..wgpu::AdapterInfo::new(device_type, wgpu::Backend::Vulkan)
    }
}

fn limit(e: RenderError) -> SizeLimit {
    match e {
        RenderError::ImageTooBig { limit, .. } => limit,
        other => panic!("{other}"),
    }
}

#[test]
fn render_bytes_counts_every_buffer() {
    // 10x10 with 4 samples: target, read-back, image (3 x 4 bytes), depth (4 x 4) and
    // the multisampled colour (4 x 4): 44 bytes a pixel.
    assert_eq!(render_bytes(10, 10, 4), 100 * 44);
    // One sample: no multisampled colour, depth of one sample: 16 bytes a pixel.
    assert_eq!(render_bytes(10, 10, 1), 100 * 16);
    assert_eq!(render_bytes(16384, 16384, 4), 16384 * 16384 * 44);
    assert_eq!(host_bytes(10, 10), 800);
}

#[test]
fn sizes_past_the_limits_are_typed_refusals() {
    let limits = wgpu::Limits {
        max_texture_dimension_2d: 16384,
        max_buffer_size: 256 << 20,
        ..wgpu::Limits::default()
    };
    let gpu = adapter(wgpu::DeviceType::DiscreteGpu);
    let cpu = adapter(wgpu::DeviceType::Cpu);
    let none = HostMemory::default();
    // The read-back of 8192 x 8192 x 4 bytes = 256 MiB fits exactly; one more row does not.
    assert!(check_image_size((8192, 8192), 4, &limits, &gpu, &none).is_ok());
    let e = check_image_size((8192, 8193), 4, &limits, &gpu, &none).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("257 MiB buffer") && text.contains("at most 256 MiB"),
        "{text}"
    );
    assert_eq!(
        limit(e),
        SizeLimit::Buffer {
            need: 8192 * 4 * 8193,
            max: 256 << 20
        }
    );
    let e = check_image_size((16385, 10), 1, &limits, &gpu, &none).unwrap_err();
    assert_eq!(limit(e), SizeLimit::Side { max: 16384 });
    // A software adapter draws in main memory: 1000 x 1000 x 44 bytes = 42 MiB.
    let need = render_bytes(1000, 1000, 4);
    let free = |available| HostMemory {
        available: Some(available),
        address_space: None,
    };
    assert!(check_image_size((1000, 1000), 4, &limits, &cpu, &free(need)).is_ok());
    let e = check_image_size((1000, 1000), 4, &limits, &cpu, &free(need - 1)).unwrap_err();
    assert!(e.to_string().contains("about 42 MiB"), "{e}");
    // A GPU's own memory is not main memory.
    assert!(check_image_size((1000, 1000), 4, &limits, &gpu, &free(1)).is_ok());
    // The address-space limit (ulimit -v) counts for both: all of it on a software
    // adapter, the read-back and the image (8 bytes a pixel) on a GPU.
    let space = |left| HostMemory {
        available: None,
        address_space: Some(left),
    };
    let e = check_image_size((1000, 1000), 4, &limits, &cpu, &space(need - 1)).unwrap_err();
    assert_eq!(
        limit(e),
        SizeLimit::AddressSpace {
            need,
            left: need - 1
        }
    );
    assert!(check_image_size((1000, 1000), 4, &limits, &gpu, &space(8_000_000)).is_ok());
    let e = check_image_size((1000, 1000), 4, &limits, &gpu, &space(7_999_999)).unwrap_err();
    assert!(e.to_string().contains("ulimit -v"), "{e}");
}

#[test]
fn the_process_limits_are_read() {
    // This process: the free memory is known on Linux; without `ulimit -v` no address
    // space limit is reported (the test runner sets none).
    let m = HostMemory::query();
    if std::path::Path::new("/proc/meminfo").exists() {
        assert!(m.available.is_some_and(|a| a > 0));
    }
}
