//! Images with their memory and a default view, and synchronization2 layout transitions.

use ash::vk;
use gpu_allocator::vulkan::Allocation;
use gpu_allocator::MemoryLocation;

use super::error::{GpuError, VkCheck};
use super::Device;

#[derive(Clone, Copy, Debug)]
pub struct ImageDesc {
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub usage: vk::ImageUsageFlags,
    pub samples: vk::SampleCountFlags,
    pub mip_levels: u32,
}

pub struct Image {
    device: Device,
    pub raw: vk::Image,
    pub view: vk::ImageView,
    allocation: Option<Allocation>,
    pub desc: ImageDesc,
    pub aspect: vk::ImageAspectFlags,
}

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
    pub fn new(device: &Device, name: &str, desc: ImageDesc) -> Result<Self, GpuError> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: desc.extent.width, height: desc.extent.height, depth: 1 })
            .mip_levels(desc.mip_levels)
            .array_layers(1)
            .samples(desc.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let raw = unsafe { device.raw.create_image(&info, None) }.check("vkCreateImage")?;
        let aspect = aspect_of(desc.format);
        let mut image = Self { device: device.clone(), raw, view: vk::ImageView::null(), allocation: None, desc, aspect };
        // From here `Drop` cleans up whatever was made, whichever step fails.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let a = device.allocate(name, requirements, MemoryLocation::GpuOnly, false)?;
        let bind = unsafe { device.raw.bind_image_memory(raw, a.memory(), a.offset()) };
        image.allocation = Some(a);
        bind.check("vkBindImageMemory")?;
        let view = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(desc.format)
            .subresource_range(image.range());
        image.view = unsafe { device.raw.create_image_view(&view, None) }.check("vkCreateImageView")?;
        Ok(image)
    }

    /// Every mip level and layer.
    pub fn range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange::default()
            .aspect_mask(self.aspect)
            .level_count(self.desc.mip_levels)
            .layer_count(1)
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        unsafe {
            if self.view != vk::ImageView::null() {
                self.device.raw.destroy_image_view(self.view, None);
            }
            self.device.raw.destroy_image(self.raw, None);
        }
        if let Some(a) = self.allocation.take() {
            self.device.free(a);
        }
    }
}

/// One side of a layout transition: the layout and the work that touches the image there.
#[derive(Clone, Copy, Debug)]
pub struct Access {
    pub layout: vk::ImageLayout,
    pub stage: vk::PipelineStageFlags2,
    pub access: vk::AccessFlags2,
}

impl Access {
    pub const UNDEFINED: Access =
        Access { layout: vk::ImageLayout::UNDEFINED, stage: vk::PipelineStageFlags2::NONE, access: vk::AccessFlags2::NONE };
    pub const COLOR_ATTACHMENT: Access = Access {
        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        stage: vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
        access: vk::AccessFlags2::from_raw(
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE.as_raw() | vk::AccessFlags2::COLOR_ATTACHMENT_READ.as_raw(),
        ),
    };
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
    pub const TRANSFER_SRC: Access = Access {
        layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        stage: vk::PipelineStageFlags2::TRANSFER,
        access: vk::AccessFlags2::TRANSFER_READ,
    };
    pub const TRANSFER_DST: Access = Access {
        layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
        stage: vk::PipelineStageFlags2::TRANSFER,
        access: vk::AccessFlags2::TRANSFER_WRITE,
    };
    pub const FRAGMENT_SAMPLED: Access = Access {
        layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        stage: vk::PipelineStageFlags2::FRAGMENT_SHADER,
        access: vk::AccessFlags2::SHADER_SAMPLED_READ,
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
    unsafe { device.raw.cmd_pipeline_barrier2(cmd, &dep) };
}
