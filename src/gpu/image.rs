//! Images of any shape (2D, 2D array, cube, 3D) with their memory and a matching view, the
//! layout each is in, and synchronization2 layout transitions.
//!
//! One [`ImageDesc`] drives everything: the image type, `CUBE_COMPATIBLE`, the layer count and
//! the view type all follow from its [`ImageKind`], as in wgpu-hal's texture descriptor.

use std::sync::Mutex;

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

use super::error::{GpuError, VkCheck};
use super::Device;

/// The shape of an image, which decides its Vulkan image type, flags and view type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ImageKind {
    /// One 2D layer.
    D2,
    /// `layers` 2D layers, viewed as a 2D array.
    D2Array,
    /// Six square 2D layers (+X, −X, +Y, −Y, +Z, −Z), `CUBE_COMPATIBLE`, viewed as a cube.
    Cube,
    /// A volume of `extent.depth` slices.
    D3,
}

/// Everything needed to create an image and its view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageDesc {
    /// The shape.
    pub kind: ImageKind,
    /// The texel format.
    pub format: vk::Format,
    /// Width, height and (for [`ImageKind::D3`] only) depth of level 0.
    pub extent: vk::Extent3D,
    /// Array layers: 1 for D2 and D3, 6 for a cube.
    pub layers: u32,
    /// Mip levels, 1 or more.
    pub mip_levels: u32,
    /// Samples per texel (1 unless a multisampled attachment).
    pub samples: vk::SampleCountFlags,
    /// How the image will be used.
    pub usage: vk::ImageUsageFlags,
}

/// Levels in a full chain down to 1×1×1 for a `w`×`h`×`d` image.
pub fn full_mip_count(w: u32, h: u32, d: u32) -> u32 {
    32 - w.max(h).max(d).max(1).leading_zeros()
}

impl ImageDesc {
    /// A single-level, single-sample 2D image.
    pub fn d2(format: vk::Format, width: u32, height: u32, usage: vk::ImageUsageFlags) -> Self {
        Self {
            kind: ImageKind::D2,
            format,
            extent: vk::Extent3D { width, height, depth: 1 },
            layers: 1,
            mip_levels: 1,
            samples: vk::SampleCountFlags::TYPE_1,
            usage,
        }
    }

    /// A 2D array of `layers` layers.
    pub fn d2_array(format: vk::Format, width: u32, height: u32, layers: u32, usage: vk::ImageUsageFlags) -> Self {
        Self { kind: ImageKind::D2Array, layers, ..Self::d2(format, width, height, usage) }
    }

    /// A cube of six `size`×`size` faces.
    pub fn cube(format: vk::Format, size: u32, usage: vk::ImageUsageFlags) -> Self {
        Self { kind: ImageKind::Cube, layers: 6, ..Self::d2(format, size, size, usage) }
    }

    /// A `width`×`height`×`depth` volume.
    pub fn d3(format: vk::Format, width: u32, height: u32, depth: u32, usage: vk::ImageUsageFlags) -> Self {
        Self { kind: ImageKind::D3, extent: vk::Extent3D { width, height, depth }, ..Self::d2(format, width, height, usage) }
    }

    /// With `levels` mip levels.
    pub fn with_mips(self, levels: u32) -> Self {
        Self { mip_levels: levels, ..self }
    }

    /// With every mip level down to 1×1×1.
    pub fn with_full_mips(self) -> Self {
        self.with_mips(full_mip_count(self.extent.width, self.extent.height, self.extent.depth))
    }

    /// With `samples` samples per texel.
    pub fn with_samples(self, samples: vk::SampleCountFlags) -> Self {
        Self { samples, ..self }
    }

    /// The size of mip `level`: each side `max(1, side >> level)`.
    pub fn level_extent(&self, level: u32) -> vk::Extent3D {
        let s = |d: u32| (d >> level).max(1);
        vk::Extent3D { width: s(self.extent.width), height: s(self.extent.height), depth: s(self.extent.depth) }
    }

    /// Texels in mip `level` across every layer.
    pub fn level_texels(&self, level: u32) -> u64 {
        let e = self.level_extent(level);
        e.width as u64 * e.height as u64 * e.depth as u64 * self.layers as u64
    }

    /// Refuses shapes Vulkan forbids or ashlar does not model, naming the rule.
    pub fn validate(&self) -> Result<(), GpuError> {
        let vk::Extent3D { width, height, depth } = self.extent;
        let bad = |why: String| Err(GpuError::Unsupported(format!("image {width}x{height}x{depth}: {why}")));
        if width == 0 || height == 0 || depth == 0 {
            return bad("every side must be at least 1".into());
        }
        if self.kind != ImageKind::D3 && depth != 1 {
            return bad("only a 3D image has depth".into());
        }
        match self.kind {
            ImageKind::D2 | ImageKind::D3 if self.layers != 1 => return bad(format!("{:?} has 1 layer, not {}", self.kind, self.layers)),
            ImageKind::D2Array if self.layers == 0 => return bad("an array needs at least one layer".into()),
            ImageKind::Cube if self.layers != 6 => return bad(format!("a cube has 6 layers, not {}", self.layers)),
            ImageKind::Cube if width != height => return bad("cube faces must be square".into()),
            _ => {}
        }
        let full = full_mip_count(width, height, depth);
        if self.mip_levels == 0 || self.mip_levels > full {
            return bad(format!("{} mip levels; expected 1..={full}", self.mip_levels));
        }
        if self.samples != vk::SampleCountFlags::TYPE_1 && (self.kind != ImageKind::D2 || self.mip_levels != 1) {
            return bad("only single-level 2D images can be multisampled".into());
        }
        Ok(())
    }

    /// The limit on each side that this kind of image has on `device`.
    fn max_side(&self, limits: &vk::PhysicalDeviceLimits) -> u32 {
        match self.kind {
            ImageKind::D2 | ImageKind::D2Array => limits.max_image_dimension2_d,
            ImageKind::Cube => limits.max_image_dimension_cube,
            ImageKind::D3 => limits.max_image_dimension3_d,
        }
    }

    fn image_type(&self) -> vk::ImageType {
        match self.kind {
            ImageKind::D3 => vk::ImageType::TYPE_3D,
            _ => vk::ImageType::TYPE_2D,
        }
    }

    fn flags(&self) -> vk::ImageCreateFlags {
        match self.kind {
            ImageKind::Cube => vk::ImageCreateFlags::CUBE_COMPATIBLE,
            _ => vk::ImageCreateFlags::empty(),
        }
    }

    /// The view type that shows the whole image.
    pub fn view_type(&self) -> vk::ImageViewType {
        match self.kind {
            ImageKind::D2 => vk::ImageViewType::TYPE_2D,
            ImageKind::D2Array => vk::ImageViewType::TYPE_2D_ARRAY,
            ImageKind::Cube => vk::ImageViewType::CUBE,
            ImageKind::D3 => vk::ImageViewType::TYPE_3D,
        }
    }
}

/// An image, its memory when ashlar allocated it, and a view of every level and layer.
///
/// It tracks the [`Access`] it was last left in by recorded commands (in recording order), so
/// that a later barrier starts from the right layout and waits for the right work.
pub struct Image {
    device: Device,
    raw: vk::Image,
    view: vk::ImageView,
    allocation: Option<Allocation>,
    desc: ImageDesc,
    aspect: vk::ImageAspectFlags,
    state: Mutex<Access>,
    /// False for a host's image: ashlar destroys neither it nor its view.
    owned: bool,
}

/// Checks `desc` against what the device says of its format, type, usage and flags
/// (`vkGetPhysicalDeviceImageFormatProperties`): extent, levels, layers, samples and
/// `maxResourceSize`, with the size multiplied out in u128, so an image past them is refused
/// here, by name, rather than reported by the validation layer or failing as out-of-memory.
fn check_format_limits(device: &Device, name: &str, desc: &ImageDesc) -> Result<(), GpuError> {
    // SAFETY: the physical device belongs to the instance the device was made from, and both
    // outlive this call.
    let props = unsafe {
        device.instance.raw.get_physical_device_image_format_properties(
            device.adapter.raw,
            desc.format,
            desc.image_type(),
            vk::ImageTiling::OPTIMAL,
            desc.usage,
            desc.flags(),
        )
    }
    .map_err(|e| GpuError::Unsupported(format!("{name}: this device cannot make {:?} {:?} images with usage {:?} ({e:?})", desc.format, desc.kind, desc.usage)))?;
    let e = desc.extent;
    let m = props.max_extent;
    if e.width > m.width || e.height > m.height || e.depth > m.depth {
        return Err(GpuError::Unsupported(format!(
            "{name}: {}x{}x{} exceeds this device's {}x{}x{} for {:?} images",
            e.width, e.height, e.depth, m.width, m.height, m.depth, desc.format
        )));
    }
    if desc.mip_levels > props.max_mip_levels || desc.layers > props.max_array_layers || !props.sample_counts.contains(desc.samples) {
        return Err(GpuError::Unsupported(format!(
            "{name}: {} levels, {} layers at {:?} exceed this device's {} levels, {} layers, {:?} for {:?}",
            desc.mip_levels, desc.layers, desc.samples, props.max_mip_levels, props.max_array_layers, props.sample_counts, desc.format
        )));
    }
    // The base level's bytes × layers × samples, × 4/3 for a full chain: a lower bound on the
    // driver's own figure, enough to refuse what cannot fit.
    let texel = texel_bytes(desc.format) as u128;
    let base = e.width as u128 * e.height as u128 * e.depth as u128 * texel * desc.layers as u128 * desc.samples.as_raw() as u128;
    let bytes = if desc.mip_levels > 1 { base * 4 / 3 } else { base };
    if bytes > props.max_resource_size as u128 {
        return Err(GpuError::Unsupported(format!(
            "{name}: {}x{}x{} × {} layers of {:?} is {bytes} bytes, above this device's maxResourceSize of {} bytes",
            e.width, e.height, e.depth, desc.layers, desc.format, props.max_resource_size
        )));
    }
    Ok(())
}

/// Bytes per texel of the formats ashlar creates (a lower bound of 1 for any other).
fn texel_bytes(format: vk::Format) -> u32 {
    match format {
        vk::Format::R32G32B32A32_SFLOAT => 16,
        vk::Format::R16G16B16A16_SFLOAT | vk::Format::D32_SFLOAT_S8_UINT => 8,
        vk::Format::R8G8B8A8_SRGB
        | vk::Format::R8G8B8A8_UNORM
        | vk::Format::B8G8R8A8_SRGB
        | vk::Format::B8G8R8A8_UNORM
        | vk::Format::R32_SFLOAT
        | vk::Format::D32_SFLOAT
        | vk::Format::D24_UNORM_S8_UINT
        | vk::Format::X8_D24_UNORM_PACK32 => 4,
        vk::Format::R16_SFLOAT | vk::Format::D16_UNORM | vk::Format::R8G8_UNORM => 2,
        _ => 1,
    }
}

/// The aspects a format has: depth, depth and stencil, or colour.
pub fn aspect_of(format: vk::Format) -> vk::ImageAspectFlags {
    match format {
        vk::Format::D16_UNORM | vk::Format::D32_SFLOAT | vk::Format::X8_D24_UNORM_PACK32 => vk::ImageAspectFlags::DEPTH,
        vk::Format::D16_UNORM_S8_UINT | vk::Format::D24_UNORM_S8_UINT | vk::Format::D32_SFLOAT_S8_UINT => {
            vk::ImageAspectFlags::DEPTH | vk::ImageAspectFlags::STENCIL
        }
        _ => vk::ImageAspectFlags::COLOR,
    }
}

impl Image {
    /// Creates the image, binds device-local memory and makes its view; `name` labels both
    /// for the validation layer and debuggers.
    pub fn new(device: &Device, name: &str, desc: ImageDesc) -> Result<Self, GpuError> {
        desc.validate()?;
        let max = desc.max_side(device.limits());
        let e = desc.extent;
        if e.width.max(e.height).max(e.depth) > max {
            return Err(GpuError::Unsupported(format!(
                "{name}: {}x{}x{} exceeds this device's {max} per side for {:?} images",
                e.width, e.height, e.depth, desc.kind
            )));
        }
        check_format_limits(device, name, &desc)?;
        let info = vk::ImageCreateInfo::default()
            .flags(desc.flags())
            .image_type(desc.image_type())
            .format(desc.format)
            .extent(desc.extent)
            .mip_levels(desc.mip_levels)
            .array_layers(desc.layers)
            .samples(desc.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: `info` is fully initialised and validated above; the device is alive.
        let raw = unsafe { device.raw.create_image(&info, None) }.check("vkCreateImage")?;
        let aspect = aspect_of(desc.format);
        let mut image = Self {
            device: device.clone(),
            raw,
            view: vk::ImageView::null(),
            allocation: None,
            desc,
            aspect,
            state: Mutex::new(Access::UNDEFINED),
            owned: true,
        };
        // From here `Drop` cleans up whatever was made, whichever step fails.
        // SAFETY: `raw` was just created on this device.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let a = device.allocate(name, requirements, MemoryLocation::GpuOnly, false)?;
        // SAFETY: the allocation satisfies `requirements` and is not bound to anything else.
        let bind = unsafe { device.raw.bind_image_memory(raw, a.memory(), a.offset()) };
        image.allocation = Some(a);
        bind.check("vkBindImageMemory")?;
        let view = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(desc.view_type())
            .format(desc.format)
            .subresource_range(image.range());
        // SAFETY: the image is bound to memory and the range lies inside it.
        image.view = unsafe { device.raw.create_image_view(&view, None) }.check("vkCreateImageView")?;
        device.set_name(raw, name);
        device.set_name(image.view, &format!("{name} view"));
        Ok(image)
    }

    /// Wraps a host's image and view without taking ownership: ashlar never destroys them.
    ///
    /// # Safety
    /// `raw` and `view` must be valid handles created on `device`'s `VkDevice`, described
    /// exactly by `desc` (`view` must show every level and layer), currently in `current`, and
    /// must outlive the returned value and every command recorded with it.
    pub unsafe fn from_raw(device: &Device, raw: vk::Image, view: vk::ImageView, desc: ImageDesc, current: Access) -> Result<Self, GpuError> {
        desc.validate()?;
        Ok(Self {
            device: device.clone(),
            raw,
            view,
            allocation: None,
            aspect: aspect_of(desc.format),
            desc,
            state: Mutex::new(current),
            owned: false,
        })
    }

    /// The `VkImage`.
    pub fn raw(&self) -> vk::Image {
        self.raw
    }

    /// The view of every level and layer.
    pub fn view(&self) -> vk::ImageView {
        self.view
    }

    /// The description it was made from.
    pub fn desc(&self) -> &ImageDesc {
        &self.desc
    }

    /// Colour, depth, or depth and stencil.
    pub fn aspect(&self) -> vk::ImageAspectFlags {
        self.aspect
    }

    /// Every mip level and layer.
    pub fn range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect)
            .level_count(self.desc.mip_levels)
            .layer_count(self.desc.layers)
    }

    /// One mip level, every layer.
    pub fn level_range(&self, level: u32) -> vk::ImageSubresourceRange {
        self.range().base_mip_level(level).level_count(1)
    }

    /// One mip level, `count` layers from `first`, for copies and blits.
    pub fn layers(&self, level: u32, first: u32, count: u32) -> vk::ImageSubresourceLayers {
        vk::ImageSubresourceLayers::default().aspect_mask(self.aspect).mip_level(level).base_array_layer(first).layer_count(count)
    }

    /// The access the last recorded command left the whole image in.
    pub fn state(&self) -> Access {
        self.state.lock().map(|s| *s).unwrap_or(Access::UNDEFINED)
    }

    /// Records that the whole image is now in `to` (after a caller-recorded barrier).
    pub(crate) fn set_state(&self, to: Access) {
        if let Ok(mut s) = self.state.lock() {
            *s = to;
        }
    }

    /// Records one barrier moving the whole image from its tracked state to `to`.
    pub(crate) fn transition_to(&self, cmd: vk::CommandBuffer, to: Access) {
        let from = self.state();
        transition(&self.device, cmd, &[(self, self.range(), from, to)]);
        self.set_state(to);
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        if self.owned {
            // SAFETY: ashlar created both handles and the device is idle for them: an image is
            // dropped only after the submits that use it completed (every submit waits).
            unsafe {
                if self.view != vk::ImageView::null() {
                    self.device.raw.destroy_image_view(self.view, None);
                }
                self.device.raw.destroy_image(self.raw, None);
            }
        }
        if let Some(a) = self.allocation.take() {
            self.device.free(a);
        }
    }
}

/// One side of a layout transition: the layout and the work that touches the image there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Access {
    /// The image layout.
    pub layout: vk::ImageLayout,
    /// The pipeline stages that read or write the image in this layout.
    pub stage: vk::PipelineStageFlags2,
    /// The memory accesses those stages make.
    pub access: vk::AccessFlags2,
}

impl Access {
    /// Nothing has touched the image: contents are discarded on the next transition.
    pub const UNDEFINED: Access =
        Access { layout: vk::ImageLayout::UNDEFINED, stage: vk::PipelineStageFlags2::NONE, access: vk::AccessFlags2::NONE };
    /// Drawn into as a colour attachment.
    pub const COLOR_ATTACHMENT: Access = Access {
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        stage: vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE.as_raw() | vk::AccessFlags2::COLOR_ATTACHMENT_READ.as_raw(),
        ),
    };
    /// Depth-tested and written.
    pub const DEPTH_ATTACHMENT: Access = Access {
        layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
        stage: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS.as_raw() | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS.as_raw(),
        ),
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
                | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ.as_raw(),
        ),
    };
    /// The source of a copy or blit.
    pub const TRANSFER_SRC: Access = Access {
        layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        stage: vk::PipelineStageFlags2::TRANSFER,
        access: vk::AccessFlags2::TRANSFER_READ,
    };
    /// The destination of a copy or blit.
    pub const TRANSFER_DST: Access = Access {
        layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        stage: vk::PipelineStageFlags2::TRANSFER,
        access: vk::AccessFlags2::TRANSFER_WRITE,
    };
    /// Sampled by fragment shaders.
    pub const FRAGMENT_SAMPLED: Access = Access {
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
        access: vk::AccessFlags2::SHADER_SAMPLED_READ,
    };
    /// Sampled by fragment and compute shaders: where uploaded textures are left, since a
    /// compute pass (cube-map conversion, prefiltering) may read them before any draw.
    pub const SHADER_SAMPLED: Access = Access {
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        stage: vk::PipelineStageFlags2::from_raw(
            vk::PipelineStageFlags2::FRAGMENT_SHADER.as_raw() | vk::PipelineStageFlags2::COMPUTE_SHADER.as_raw(),
        ),
        access: vk::AccessFlags2::SHADER_SAMPLED_READ,
    };
    /// Written as a storage image by compute shaders.
    pub const COMPUTE_WRITE: Access = Access {
        layout: vk::ImageLayout::GENERAL,
        stage: vk::PipelineStageFlags2::COMPUTE_SHADER,
        access: vk::AccessFlags2::SHADER_STORAGE_WRITE,
    };
}

/// Records one barrier per `(image, range, from, to)`, in a single `vkCmdPipelineBarrier2`.
pub fn transition(
    device: &Device,
    cmd: vk::CommandBuffer,
    barriers: &[(&Image, vk::ImageSubresourceRange, Access, Access)],
) {
    let raw: Vec<vk::ImageMemoryBarrier2> = barriers
        .iter()
        .map(|(image, range, from, to)| {
            vk::ImageMemoryBarrier2::default()
                .image(image.raw)
                .subresource_range(*range)
                .old_layout(from.layout)
                .new_layout(to.layout)
                .src_stage_mask(from.stage)
                .src_access_mask(from.access)
                .dst_stage_mask(to.stage)
                .dst_access_mask(to.access)
                .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        })
        .collect();
    let dep = vk::DependencyInfo::default().image_memory_barriers(&raw);
    // SAFETY: `cmd` is in the recording state (every caller records into a begun buffer) and
    // each barrier names an image of this device with a range inside it.
    unsafe { device.raw.cmd_pipeline_barrier2(cmd, &dep) };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_validated() {
        let u = vk::ImageUsageFlags::SAMPLED;
        let f = vk::Format::R8G8B8A8_UNORM;
        assert!(ImageDesc::cube(f, 16, u).with_full_mips().validate().is_ok());
        assert_eq!(ImageDesc::cube(f, 16, u).with_full_mips().mip_levels, 5);
        let mut c = ImageDesc::cube(f, 16, u);
        c.extent.height = 8;
        assert!(c.validate().unwrap_err().to_string().contains("square"));
        assert!(ImageDesc::d3(f, 8, 4, 32, u).with_full_mips().validate().is_ok());
        assert_eq!(ImageDesc::d3(f, 8, 4, 32, u).with_full_mips().mip_levels, 6);
        assert_eq!(ImageDesc::d3(f, 8, 4, 32, u).level_extent(3), vk::Extent3D { width: 1, height: 1, depth: 4 });
        assert!(ImageDesc::d2(f, 4, 4, u).with_mips(4).validate().is_err());
        assert!(ImageDesc::d2_array(f, 4, 4, 3, u).with_samples(vk::SampleCountFlags::TYPE_4).validate().is_err());
        assert_eq!(ImageDesc::cube(f, 4, u).view_type(), vk::ImageViewType::CUBE);
    }
}
