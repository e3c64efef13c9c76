//! Reading a rendered texture back into an [`RgbaImage`]: the one implementation used by
//! [`HeadlessRenderer`](crate::HeadlessRenderer) and by the viewer's screenshots.

use image::RgbaImage;

use crate::error::{RenderError, Result};

/// Bytes per row of a readback buffer: `width * 4` rounded up to wgpu's copy alignment.
pub fn padded_row(width: u32) -> u32 {
    let a = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * 4).div_ceil(a) * a
}

/// A mappable buffer for reading back `width` × `height` textures of 4-byte texels
/// (RGBA8 or BGRA8, sRGB or not). Keep one to read the same target every frame.
pub struct Readback {
    buffer: wgpu::Buffer,
    size: (u32, u32),
}

impl Readback {
    /// A buffer for textures of `width` × `height`.
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Readback {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("armature readback"),
            size: padded_row(width) as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Readback {
            buffer,
            size: (width, height),
        }
    }

    /// The texture size this buffer reads.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Copies `texture` (of this size, with `COPY_SRC` usage) into the buffer, waits for the
    /// GPU and returns the pixels as RGBA (BGRA textures are swizzled; alpha is kept).
    ///
    /// # Errors
    /// [`RenderError::UnsupportedFormat`] for a texture that is not RGBA8/BGRA8,
    /// [`RenderError::Readback`] for a size mismatch or a failed copy or mapping,
    /// [`RenderError::Gpu`] when the device rejects the copy.
    pub fn read(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        texture: &wgpu::Texture,
    ) -> Result<RgbaImage> {
        use wgpu::TextureFormat as F;
        let bgra = match texture.format() {
            F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
            F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
            other => return Err(RenderError::UnsupportedFormat(other)),
        };
        let (w, h) = self.size;
        if (texture.width(), texture.height()) != (w, h) {
            return Err(RenderError::Readback(format!(
                "the texture is {}×{}, the readback buffer {w}×{h}",
                texture.width(),
                texture.height()
            )));
        }
        let row = padded_row(w);
        crate::renderer::scoped(device, "the image readback", || {
            let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("armature readback"),
            });
            encoder.copy_texture_to_buffer(
                texture.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.buffer,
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
            queue.submit([encoder.finish()]);
            Ok(())
        })?;
        let (tx, rx) = std::sync::mpsc::channel();
        self.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let pixels = {
            let data = self
                .buffer
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            unpad(&data, w, h, row, bgra)
        };
        self.buffer.unmap();
        RgbaImage::from_raw(w, h, pixels).ok_or_else(|| RenderError::Readback("short image".into()))
    }
}

/// The tightly packed RGBA pixels of a padded buffer of `row` bytes per row.
fn unpad(data: &[u8], w: u32, h: u32, row: u32, bgra: bool) -> Vec<u8> {
    let mut pixels = Vec::with_capacity(w as usize * h as usize * 4);
    for y in 0..h as usize {
        let line = &data[y * row as usize..][..w as usize * 4];
        if bgra {
            for px in line.chunks_exact(4) {
                pixels.extend_from_slice(&[px[2], px[1], px[0], px[3]]);
            }
        } else {
            pixels.extend_from_slice(line);
        }
    }
    pixels
}

/// Reads `texture` back once (a fresh buffer): see [`Readback::read`].
///
/// # Errors
/// As [`Readback::read`].
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<RgbaImage> {
    Readback::new(device, texture.width(), texture.height()).read(device, queue, texture)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_unpadded_and_bgra_swizzled() {
        // Two pixels per row padded to 256 bytes, two rows.
        let row = padded_row(2);
        assert_eq!(row, 256);
        let mut data = vec![0u8; 2 * row as usize];
        data[..8].copy_from_slice(&[1, 2, 3, 4, 5, 6, 7, 8]);
        data[256..264].copy_from_slice(&[9, 10, 11, 12, 13, 14, 15, 16]);
        assert_eq!(
            unpad(&data, 2, 2, row, false),
            [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]
        );
        assert_eq!(
            unpad(&data, 2, 2, row, true),
            [3, 2, 1, 4, 7, 6, 5, 8, 11, 10, 9, 12, 15, 14, 13, 16]
        );
    }
}
