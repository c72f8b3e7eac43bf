//! The offscreen render target: an sRGB colour image, a depth image and, with MSAA, a
//! multisampled colour image resolved into the single-sample one at the end of the pass.

use ash::vk;

use crate::gpu::image::{transition, Access, Image, ImageDesc};
use crate::gpu::{Device, GpuError};

pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

pub struct RenderTarget {
    /// Single-sample result: what is read back.
    pub output: Image,
    /// The multisampled image drawn into, when samples > 1.
    pub msaa: Option<Image>,
    pub depth: Image,
    pub extent: vk::Extent2D,
    pub samples: vk::SampleCountFlags,
}

impl RenderTarget {
    pub fn new(device: &Device, width: u32, height: u32, samples: u32) -> Result<Self, GpuError> {
        let limits = device.limits();
        let max = limits.max_image_dimension2_d.min(limits.max_framebuffer_width).min(limits.max_framebuffer_height);
        if width == 0 || height == 0 || width > max || height > max {
            return Err(GpuError::Unsupported(format!("image size {width}x{height} is outside this device's 1..={max}")));
        }
        let flag = vk::SampleCountFlags::from_raw(samples);
        let supported = limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts;
        if samples.count_ones() != 1 || !supported.contains(flag) {
            return Err(GpuError::Unsupported(format!(
                "{samples}x MSAA is not supported by this device (color and depth sample counts {:?})",
                supported
            )));
        }
        let extent = vk::Extent2D { width, height };
        let desc = |format, usage, samples| ImageDesc { format, extent, usage, samples, mip_levels: 1 };
        let output = Image::new(
            device,
            "target color",
            desc(
                COLOR_FORMAT,
                vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
                vk::SampleCountFlags::TYPE_1,
            ),
        )?;
        let msaa = if samples > 1 {
            Some(Image::new(device, "target msaa", desc(COLOR_FORMAT, vk::ImageUsageFlags::COLOR_ATTACHMENT, flag))?)
        } else {
            None
        };
        let depth = Image::new(device, "target depth", desc(DEPTH_FORMAT, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT, flag))?;
        Ok(Self { output, msaa, depth, extent, samples: flag })
    }

    /// Moves every image into attachment layout (discarding old contents) and begins the pass.
    pub fn begin(&self, device: &Device, cmd: vk::CommandBuffer, clear: [f32; 3]) {
        let mut barriers = vec![
            (&self.output, self.output.range(), Access::UNDEFINED, Access::COLOR_ATTACHMENT),
            (&self.depth, self.depth.range(), Access::UNDEFINED, Access::DEPTH_ATTACHMENT),
        ];
        if let Some(m) = &self.msaa {
            barriers.push((m, m.range(), Access::UNDEFINED, Access::COLOR_ATTACHMENT));
        }
        transition(device, cmd, &barriers);

        let clear_color = vk::ClearValue { color: vk::ClearColorValue { float32: [clear[0], clear[1], clear[2], 1.0] } };
        let mut color = vk::RenderingAttachmentInfo::default()
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .clear_value(clear_color);
        color = match &self.msaa {
            // The multisampled samples are only needed until they are averaged into `output`.
            Some(m) => color
                .image_view(m.view)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                .resolve_image_view(self.output.view)
                .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL),
            None => color.image_view(self.output.view).store_op(vk::AttachmentStoreOp::STORE),
        };
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(self.depth.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } });
        let colors = [color];
        let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent };
        let info = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colors)
            .depth_attachment(&depth);
        unsafe {
            device.raw.cmd_begin_rendering(cmd, &info);
            let viewport = vk::Viewport {
                x: 0.0,
                y: 0.0,
                width: self.extent.width as f32,
                height: self.extent.height as f32,
                min_depth: 0.0,
                max_depth: 1.0,
            };
            device.raw.cmd_set_viewport(cmd, 0, &[viewport]);
            device.raw.cmd_set_scissor(cmd, 0, &[area]);
        }
    }

    pub fn end(&self, device: &Device, cmd: vk::CommandBuffer) {
        unsafe { device.raw.cmd_end_rendering(cmd) };
    }
}
