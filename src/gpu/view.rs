//! Extra views of an image: what a pass needs beside the image's own whole view, such as a 2D
//! array view of one level of a cube, which a compute shader writes as a storage image (naga
//! reads no `imageCube`, and a cube view cannot be a storage image on every device).

use ash::vk;

use super::error::{GpuError, VkCheck};
use super::image::Image;
use super::Device;

/// A view of part of an image, destroyed on drop. It must not outlive its image.
pub struct View {
    device: Device,
    raw: vk::ImageView,
}

impl View {
    /// A `view_type` view of `range` of `image`.
    pub fn new(device: &Device, image: &Image, view_type: vk::ImageViewType, range: vk::ImageSubresourceRange, name: &str) -> Result<Self, GpuError> {
        let info = vk::ImageViewCreateInfo::default().image(image.raw()).view_type(view_type).format(image.desc().format).subresource_range(range);
        // SAFETY: the image is alive and bound to memory; `range` is the caller's part of it.
        let raw = unsafe { device.raw.create_image_view(&info, None) }.check("vkCreateImageView")?;
        device.set_name(raw, name);
        Ok(Self { device: device.clone(), raw })
    }

    /// The 2D-array view of one mip level of every layer: the storage target of a compute
    /// pass that writes a cube's faces.
    pub fn level_array(device: &Device, image: &Image, level: u32, name: &str) -> Result<Self, GpuError> {
        Self::new(device, image, vk::ImageViewType::TYPE_2D_ARRAY, image.level_range(level), name)
    }

    /// A view of every level and layer of `image` with `components` as its swizzle: a
    /// one-channel image shown as grey is (R, R, R, ONE).
    pub fn swizzled(device: &Device, image: &Image, components: vk::ComponentMapping, name: &str) -> Result<Self, GpuError> {
        let info = vk::ImageViewCreateInfo::default()
            .image(image.raw())
            .view_type(image.desc().view_type())
            .format(image.desc().format)
            .components(components)
            .subresource_range(image.range());
        // SAFETY: the image is alive and bound to memory; the range is all of it.
        let raw = unsafe { device.raw.create_image_view(&info, None) }.check("vkCreateImageView")?;
        device.set_name(raw, name);
        Ok(Self { device: device.clone(), raw })
    }

    /// The `VkImageView`.
    pub fn raw(&self) -> vk::ImageView {
        self.raw
    }
}

impl Drop for View {
    fn drop(&mut self) {
        // SAFETY: ashlar created the view, and every submit that used it was waited for (or
        // the host's command buffer completed, per `PendingUpload`).
        unsafe { self.device.raw.destroy_image_view(self.raw, None) };
    }
}
