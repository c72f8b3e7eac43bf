//! Render targets: ashlar's own (an sRGB colour image, a depth image and, with MSAA, a
//! multisampled image resolved into the single-sample one), or a host's colour image (and
//! optionally its depth image), entered and left in layouts the host names.
//!
//! The synchronization contract for a host's target is in the crate's `## Library` README
//! section and on [`HostTarget`].

use ash::vk;

use super::conv::TARGET_FORMATS;
use crate::gpu::image_barrier as transition;
use crate::gpu::{Access, Image, ImageDesc};
use crate::gpu::{Device, GpuError};

/// The colour format of ashlar's own targets, and of every image it reads back.
pub const COLOR_FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;
/// The depth format of the depth images ashlar makes.
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// A host's colour image (and optional depth image) to render into.
///
/// On every [`crate::Renderer::record`], ashlar's first command is a barrier from `entry`
/// (the layout the image is in, and the stages and accesses of the host's last use of it)
/// to `COLOR_ATTACHMENT_OPTIMAL` for `COLOR_ATTACHMENT_OUTPUT` /
/// `COLOR_ATTACHMENT_READ | COLOR_ATTACHMENT_WRITE`; its last is a barrier from there to
/// `exit` (the layout to leave it in, and the stages and accesses of the host's next use).
/// The image is cleared to the scene's background (load op CLEAR), so `entry.layout` may be
/// `UNDEFINED`.
#[derive(Clone, Copy, Debug)]
pub struct HostTarget {
    /// The colour image: one 2D layer, one level, `COLOR_ATTACHMENT` usage.
    pub image: vk::Image,
    /// A 2D view of it.
    pub view: vk::ImageView,
    /// One of R8G8B8A8 sRGB/UNORM, B8G8R8A8 sRGB/UNORM, R16G16B16A16_SFLOAT. Shaders write
    /// linear colour: sRGB formats encode it, the others store it as it is.
    pub format: vk::Format,
    /// Its size.
    pub extent: vk::Extent2D,
    /// Its sample count; pipelines are made to match. No resolve is done.
    pub samples: vk::SampleCountFlags,
    /// Where the image is on entry (see above).
    pub entry: Access,
    /// Where to leave it on exit (see above).
    pub exit: Access,
    /// A depth image of the same extent and samples; `None`: ashlar makes its own.
    pub depth: Option<HostDepth>,
}

/// A host's depth image, entered and left like the colour image, but for the
/// `EARLY_FRAGMENT_TESTS | LATE_FRAGMENT_TESTS` stages and depth-attachment accesses.
#[derive(Clone, Copy, Debug)]
pub struct HostDepth {
    /// The image, with `DEPTH_STENCIL_ATTACHMENT` usage.
    pub image: vk::Image,
    /// A 2D view of its depth aspect.
    pub view: vk::ImageView,
    /// Its format: must be `D32_SFLOAT`, the format ashlar's pipelines test depth in.
    pub format: vk::Format,
    /// Where it is on entry (its contents are cleared).
    pub entry: Access,
    /// Where to leave it.
    pub exit: Access,
}

/// Where a frame is drawn.
pub struct Target {
    /// The image drawn into (multisampled when `resolve` is set).
    color: Image,
    /// ashlar's single-sample image the MSAA samples are averaged into.
    resolve: Option<Image>,
    depth: Image,
    extent: vk::Extent2D,
    samples: vk::SampleCountFlags,
    /// Entry and exit of a host's colour and depth images; `None` for ashlar's own.
    host: Option<([Access; 2], Option<[Access; 2]>)>,
}

fn check_extent(device: &Device, width: u32, height: u32) -> Result<(), GpuError> {
    let limits = device.limits();
    let max = limits.max_image_dimension2_d.min(limits.max_framebuffer_width).min(limits.max_framebuffer_height);
    if width == 0 || height == 0 || width > max || height > max {
        return Err(GpuError::Unsupported(format!("image size {width}x{height} is outside this device's 1..={max}")));
    }
    Ok(())
}

fn check_samples(device: &Device, samples: u32) -> Result<vk::SampleCountFlags, GpuError> {
    let limits = device.limits();
    let flag = vk::SampleCountFlags::from_raw(samples);
    let supported = limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts;
    if samples.count_ones() != 1 || !supported.contains(flag) {
        return Err(GpuError::Unsupported(format!(
            "{samples}x MSAA is not supported by this device (color and depth sample counts {supported:?})"
        )));
    }
    Ok(flag)
}

impl Target {
    /// ashlar's own target: `width`×`height`, sRGB, `samples` MSAA resolved to one sample.
    pub fn new(device: &Device, width: u32, height: u32, samples: u32) -> Result<Self, GpuError> {
        check_extent(device, width, height)?;
        let flag = check_samples(device, samples)?;
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let single = Image::new(device, "ashlar target color", ImageDesc::d2(COLOR_FORMAT, width, height, usage))?;
        let (color, resolve) = if samples > 1 {
            let desc = ImageDesc::d2(COLOR_FORMAT, width, height, vk::ImageUsageFlags::COLOR_ATTACHMENT).with_samples(flag);
            (Image::new(device, &format!("ashlar target msaa x{samples}"), desc)?, Some(single))
        } else {
            (single, None)
        };
        let depth_desc = ImageDesc::d2(DEPTH_FORMAT, width, height, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT).with_samples(flag);
        let depth = Image::new(device, "ashlar target depth", depth_desc)?;
        Ok(Self { color, resolve, depth, extent: vk::Extent2D { width, height }, samples: flag, host: None })
    }

    /// A target over a host's images. Refuses a format or sample count ashlar cannot draw.
    ///
    /// # Safety
    /// The handles in `host` must be valid objects of `device`, described exactly by it, and
    /// must outlive the target and every command recorded with it; on each record the images
    /// must be in `entry` as described.
    pub unsafe fn from_host(device: &Device, host: &HostTarget) -> Result<Self, GpuError> {
        if !TARGET_FORMATS.contains(&host.format) {
            return Err(GpuError::Unsupported(format!(
                "target format {:?} is not supported; expected one of {TARGET_FORMATS:?}",
                host.format
            )));
        }
        // SAFETY: the physical device belongs to the device's instance.
        let props = unsafe { device.instance.raw.get_physical_device_format_properties(device.adapter.raw, host.format) };
        if !props.optimal_tiling_features.contains(vk::FormatFeatureFlags::COLOR_ATTACHMENT) {
            return Err(GpuError::Unsupported(format!("this device cannot render to {:?}", host.format)));
        }
        let vk::Extent2D { width, height } = host.extent;
        check_extent(device, width, height)?;
        let flag = check_samples(device, host.samples.as_raw())?;
        let desc = ImageDesc::d2(host.format, width, height, vk::ImageUsageFlags::COLOR_ATTACHMENT).with_samples(flag);
        // SAFETY: forwarded from the caller.
        let color = unsafe { Image::from_raw(device, host.image, host.view, desc, host.entry) }?;
        if let Some(d) = &host.depth {
            // Pipelines are made for DEPTH_FORMAT; another depth format would not match them.
            if d.format != DEPTH_FORMAT {
                return Err(GpuError::Unsupported(format!("host depth format {:?}: ashlar draws with {DEPTH_FORMAT:?} depth", d.format)));
            }
        }
        let depth = match &host.depth {
            // SAFETY: forwarded from the caller.
            Some(d) => unsafe {
                let desc = ImageDesc::d2(d.format, width, height, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT).with_samples(flag);
                Image::from_raw(device, d.image, d.view, desc, d.entry)
            }?,
            None => {
                let desc = ImageDesc::d2(DEPTH_FORMAT, width, height, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT).with_samples(flag);
                Image::new(device, "ashlar depth for host target", desc)?
            }
        };
        let depth_layouts = host.depth.map(|d| [d.entry, d.exit]);
        Ok(Self { color, resolve: None, depth, extent: host.extent, samples: flag, host: Some(([host.entry, host.exit], depth_layouts)) })
    }

    /// The single-sample image holding the frame: what [`crate::Renderer::read`] copies.
    pub fn output(&self) -> &Image {
        self.resolve.as_ref().unwrap_or(&self.color)
    }

    /// The colour format pipelines must be made for.
    pub fn format(&self) -> vk::Format {
        self.color.desc().format
    }

    /// The sample count pipelines must be made for.
    pub fn samples(&self) -> vk::SampleCountFlags {
        self.samples
    }

    /// Width and height.
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }

    /// Whether the images are a host's.
    pub fn is_host(&self) -> bool {
        self.host.is_some()
    }

    /// Moves every image into attachment layout and begins the pass, clearing to `clear`.
    pub(crate) fn begin(&self, device: &Device, cmd: vk::CommandBuffer, clear: [f32; 3]) {
        let color_from = self.host.map_or(self.color.state(), |h| h.0[0]);
        let depth_from = self.host.and_then(|h| h.1).map_or(self.depth.state(), |d| d[0]);
        let mut barriers = vec![
            (&self.color, self.color.range(), color_from, Access::COLOR_ATTACHMENT),
            (&self.depth, self.depth.range(), depth_from, Access::DEPTH_ATTACHMENT),
        ];
        if let Some(r) = &self.resolve {
            barriers.push((r, r.range(), r.state(), Access::COLOR_ATTACHMENT));
        }
        transition(device, cmd, &barriers);
        for (image, _, _, to) in &barriers {
            image.set_state(*to);
        }

        let clear_color = vk::ClearValue { color: vk::ClearColorValue { float32: [clear[0], clear[1], clear[2], 1.0] } };
        let mut color = vk::RenderingAttachmentInfo::default()
            .image_view(self.color.view())
            .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .clear_value(clear_color);
        color = match &self.resolve {
            // The multisampled samples are only needed until they are averaged into `resolve`.
            Some(r) => color
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                .resolve_image_view(r.view())
                .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL),
            None => color.store_op(vk::AttachmentStoreOp::STORE),
        };
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(self.depth.view())
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } });
        let colors = [color];
        let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent };
        let info = vk::RenderingInfo::default().render_area(area).layer_count(1).color_attachments(&colors).depth_attachment(&depth);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: self.extent.width as f32,
            height: self.extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: `cmd` is recording outside a pass; every image is in attachment layout.
        unsafe {
            device.raw.cmd_begin_rendering(cmd, &info);
            device.raw.cmd_set_viewport(cmd, 0, &[viewport]);
            device.raw.cmd_set_scissor(cmd, 0, &[area]);
        }
    }

    /// Ends the pass and, for a host's images, moves them to their exit layouts.
    pub(crate) fn end(&self, device: &Device, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is inside the pass `begin` started.
        unsafe { device.raw.cmd_end_rendering(cmd) };
        if let Some(([_, exit], depth)) = self.host {
            let mut barriers = vec![(&self.color, self.color.range(), Access::COLOR_ATTACHMENT, exit)];
            if let Some([_, depth_exit]) = depth {
                barriers.push((&self.depth, self.depth.range(), Access::DEPTH_ATTACHMENT, depth_exit));
            }
            transition(device, cmd, &barriers);
            for (image, _, _, to) in &barriers {
                image.set_state(*to);
            }
        }
    }
}
