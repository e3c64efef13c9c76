//! Drawing into a host's frame ([`Renderer::render_over`]): how a frame treats the
//! target's contents, and the checks of the host's colour target and depth buffer made
//! before anything is recorded.
//!
//! [`Renderer::render_over`]: crate::Renderer::render_over

use crate::error::{RenderError, Result};
use crate::renderer::RendererOptions;

/// What a frame does with the target's contents.
#[derive(Clone, Copy)]
pub(crate) enum Load<'a> {
    /// Clear the colour to the background and use Armature's own cleared depth buffer
    /// ([`Renderer::render`](crate::Renderer::render)).
    Clear,
    /// Keep the colour; depth-test against (and write) the host's depth buffer when given,
    /// else against a cleared depth buffer of Armature's.
    Over {
        /// The host's depth buffer.
        depth: Option<&'a wgpu::TextureView>,
    },
}

impl<'a> Load<'a> {
    /// The colour attachment's load operation; `clear` is the background as stored.
    pub(crate) fn color(self, clear: wgpu::Color) -> wgpu::LoadOp<wgpu::Color> {
        match self {
            Load::Clear => wgpu::LoadOp::Clear(clear),
            Load::Over { .. } => wgpu::LoadOp::Load,
        }
    }

    /// The depth attachment: the host's, loaded and stored, or `own`, cleared to 1 and
    /// discarded after the pass.
    pub(crate) fn depth(
        self,
        own: &'a wgpu::TextureView,
    ) -> wgpu::RenderPassDepthStencilAttachment<'a> {
        let (view, load, store) = match self {
            Load::Over { depth: Some(host) } => (host, wgpu::LoadOp::Load, wgpu::StoreOp::Store),
            _ => (own, wgpu::LoadOp::Clear(1.0), wgpu::StoreOp::Discard),
        };
        wgpu::RenderPassDepthStencilAttachment {
            view,
            depth_ops: Some(wgpu::Operations { load, store }),
            stencil_ops: None,
        }
    }
}

/// Checks that Armature can draw over `target` (and test against `depth`): one sample per
/// pixel on both sides, the renderer's colour format (sRGB or not), render-attachment
/// usage, and a depth buffer of the target's size in the renderer's
/// [`RendererOptions::depth_format`] (default
/// [`DEPTH_FORMAT`](crate::pipeline::DEPTH_FORMAT)).
pub(crate) fn check_over(
    options: &RendererOptions,
    format: wgpu::TextureFormat,
    target: &wgpu::TextureView,
    depth: Option<&wgpu::TextureView>,
) -> Result<()> {
    let samples = options.samples;
    let refuse = |reason: String| Err(RenderError::IncompatibleTarget(reason));
    if samples != 1 {
        return refuse(format!(
            "the renderer draws with {samples} samples per pixel; create it with \
             RendererOptions {{ samples: 1, .. }} to draw over a host's target"
        ));
    }
    let color = target.texture();
    if color.sample_count() != 1 {
        return refuse(format!(
            "the target has {} samples per pixel; draw over the resolved (single-sample) texture",
            color.sample_count()
        ));
    }
    if color.format().remove_srgb_suffix() != format.remove_srgb_suffix() {
        return refuse(format!(
            "the target is {:?} but the renderer was made for {:?}",
            color.format(),
            format
        ));
    }
    if !color
        .usage()
        .contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
    {
        return refuse("the target lacks TextureUsages::RENDER_ATTACHMENT".into());
    }
    let Some(depth) = depth else {
        return Ok(());
    };
    let d = depth.texture();
    if d.format() != options.depth_format {
        return refuse(format!(
            "the depth buffer is {:?} but the renderer was made for {:?} \
             (RendererOptions::depth_format)",
            d.format(),
            options.depth_format
        ));
    }
    if d.sample_count() != 1 {
        return refuse(format!(
            "the depth buffer has {} samples per pixel, the target 1",
            d.sample_count()
        ));
    }
    if (d.width(), d.height()) != (color.width(), color.height()) {
        return refuse(format!(
            "the depth buffer is {}x{}, the target {}x{}",
            d.width(),
            d.height(),
            color.width(),
            color.height()
        ));
    }
    if !d.usage().contains(wgpu::TextureUsages::RENDER_ATTACHMENT) {
        return refuse("the depth buffer lacks TextureUsages::RENDER_ATTACHMENT".into());
    }
    Ok(())
}
