//! Descriptor-set and pipeline layouts built from naga's reflection of the shaders, plus a pool
//! and descriptor writes. Because the layouts come from the SPIR-V's own interface, a binding
//! the Rust side forgets or mistypes is an error at layout creation, not a silent mismatch.

use std::collections::BTreeMap;

use ash::vk;

use super::buffer::Buffer;
use super::error::{GpuError, VkCheck};
use super::shader::{Binding, BindingKind, ShaderModule};
use super::Device;

pub struct PipelineLayout {
    device: Device,
    pub raw: vk::PipelineLayout,
    /// One layout per set number, 0..=max set used (gaps get an empty layout).
    pub set_layouts: Vec<vk::DescriptorSetLayout>,
    /// Every binding of every stage, merged, with the stages that use it.
    pub bindings: Vec<(Binding, vk::ShaderStageFlags)>,
    pub push_constant: Option<vk::PushConstantRange>,
}

impl PipelineLayout {
    pub fn from_shaders(device: &Device, modules: &[&ShaderModule]) -> Result<Self, GpuError> {
        let mut merged: BTreeMap<(u32, u32), (Binding, vk::ShaderStageFlags)> = BTreeMap::new();
        let mut push_size = 0u32;
        let mut push_stages = vk::ShaderStageFlags::empty();
        for m in modules {
            let stage = m.stage.flags();
            for b in m.reflection.bindings {
                let entry = merged.entry((b.set, b.binding)).or_insert((*b, vk::ShaderStageFlags::empty()));
                if entry.0.kind != b.kind {
                    return Err(GpuError::Interface(format!(
                        "set {} binding {} is {:?} in one stage and {:?} in another",
                        b.set, b.binding, entry.0.kind, b.kind
                    )));
                }
                entry.1 |= stage;
            }
            if m.reflection.push_constant_size > 0 {
                if push_size != 0 && push_size != m.reflection.push_constant_size {
                    return Err(GpuError::Interface("stages declare different push-constant blocks".into()));
                }
                push_size = m.reflection.push_constant_size;
                push_stages |= stage;
            }
        }
        if push_size > device.limits().max_push_constants_size {
            return Err(GpuError::Config(format!(
                "push constants of {push_size} bytes exceed the device's {}",
                device.limits().max_push_constants_size
            )));
        }
        let set_count = merged.keys().map(|(s, _)| s + 1).max().unwrap_or(0);
        let mut layout = Self {
            device: device.clone(),
            raw: vk::PipelineLayout::null(),
            set_layouts: Vec::new(),
            bindings: merged.into_values().collect(),
            push_constant: (push_size > 0)
                .then(|| vk::PushConstantRange::default().stage_flags(push_stages).offset(0).size(push_size)),
        };
        // From here Drop destroys whatever was created.
        for set in 0..set_count {
            let raw: Vec<_> = layout
                .bindings
                .iter()
                .filter(|(b, _)| b.set == set)
                .map(|(b, stages)| {
                    vk::DescriptorSetLayoutBinding::default()
                        .binding(b.binding)
                        .descriptor_type(b.kind.descriptor_type())
                        .descriptor_count(1)
                        .stage_flags(*stages)
                })
                .collect();
            let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&raw);
            // SAFETY: a valid device; the bindings come from the shaders' reflection.
            let l = unsafe { device.raw.create_descriptor_set_layout(&info, None) }
                .check("vkCreateDescriptorSetLayout")?;
            layout.set_layouts.push(l);
        }
        let ranges: Vec<_> = layout.push_constant.iter().copied().collect();
        let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&layout.set_layouts).push_constant_ranges(&ranges);
        // SAFETY: the set layouts were just created on this device.
        layout.raw = unsafe { device.raw.create_pipeline_layout(&info, None) }.check("vkCreatePipelineLayout")?;
        Ok(layout)
    }

    /// Fails unless (set, binding) is a uniform block of exactly `size` bytes: the check that
    /// a `#[repr(C)]` Rust struct matches the GLSL block naga laid out.
    pub fn expect_uniform(&self, set: u32, binding: u32, size: usize) -> Result<(), GpuError> {
        match self.bindings.iter().find(|(b, _)| b.set == set && b.binding == binding) {
            Some((Binding { kind: BindingKind::UniformBuffer { size: s }, .. }, _)) if *s as usize == size => Ok(()),
            Some((b, _)) => Err(GpuError::Interface(format!(
                "set {set} binding {binding} (`{}`) is {:?}, but the Rust side writes a {size}-byte uniform",
                b.name, b.kind
            ))),
            None => Err(GpuError::Interface(format!("no binding at set {set} binding {binding}"))),
        }
    }

    /// Fails unless the push-constant block is exactly `size` bytes.
    pub fn expect_push_constant(&self, size: usize) -> Result<(), GpuError> {
        match self.push_constant {
            Some(r) if r.size as usize == size => Ok(()),
            other => Err(GpuError::Interface(format!(
                "push-constant block is {} bytes, the Rust side pushes {size}",
                other.map(|r| r.size).unwrap_or(0)
            ))),
        }
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        // SAFETY: ashlar created these layouts and nothing in flight uses them when this runs.
        unsafe {
            if self.raw != vk::PipelineLayout::null() {
                self.device.raw.destroy_pipeline_layout(self.raw, None);
            }
            for l in &self.set_layouts {
                self.device.raw.destroy_descriptor_set_layout(*l, None);
            }
        }
    }
}

/// A pool sized for `count` sets of each listed set number of one pipeline layout.
pub struct DescriptorPool {
    device: Device,
    pub raw: vk::DescriptorPool,
}

impl DescriptorPool {
    pub fn new(device: &Device, layout: &PipelineLayout, sets: &[(u32, u32)]) -> Result<Self, GpuError> {
        let mut sizes: BTreeMap<i32, u32> = BTreeMap::new();
        for &(set, count) in sets {
            for (b, _) in layout.bindings.iter().filter(|(b, _)| b.set == set) {
                *sizes.entry(b.kind.descriptor_type().as_raw()).or_default() += count;
            }
        }
        let sizes: Vec<_> = sizes
            .into_iter()
            .map(|(ty, n)| vk::DescriptorPoolSize { ty: vk::DescriptorType::from_raw(ty), descriptor_count: n })
            .collect();
        let max_sets = sets.iter().map(|s| s.1).sum::<u32>().max(1);
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(max_sets).pool_sizes(&sizes);
        // SAFETY: a valid device and create info.
        let raw = unsafe { device.raw.create_descriptor_pool(&info, None) }.check("vkCreateDescriptorPool")?;
        Ok(Self { device: device.clone(), raw })
    }

    /// Allocates one set of layout `set` of `layout`. Sets are freed with the pool.
    pub fn allocate(&self, layout: &PipelineLayout, set: u32) -> Result<vk::DescriptorSet, GpuError> {
        let layouts = [*layout
            .set_layouts
            .get(set as usize)
            .ok_or_else(|| GpuError::Interface(format!("the pipeline layout has no set {set}")))?];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.raw).set_layouts(&layouts);
        // SAFETY: the pool and layout belong to this device; the pool was sized for the sets asked of it.
        Ok(unsafe { self.device.raw.allocate_descriptor_sets(&info) }.check("vkAllocateDescriptorSets")?[0])
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        // SAFETY: ashlar created the pool; every submit using its sets was waited for.
        unsafe { self.device.raw.destroy_descriptor_pool(self.raw, None) };
    }
}

/// Points (set, binding) at `range` bytes of `buffer` from `offset`.
pub fn write_uniform(device: &Device, set: vk::DescriptorSet, binding: u32, buffer: &Buffer, offset: u64, range: u64) {
    let info = [vk::DescriptorBufferInfo { buffer: buffer.raw, offset, range }];
    let write = vk::WriteDescriptorSet::default()
        .dst_set(set)
        .dst_binding(binding)
        .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
        .buffer_info(&info);
    // SAFETY: the set was just allocated and is not in use by any pending command buffer.
    unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
}

/// Points (set, binding) at an image view in `layout`: a sampled image (texture2D,
/// textureCube) or, in `GENERAL`, a storage image.
pub fn write_image(device: &Device, set: vk::DescriptorSet, binding: u32, kind: vk::DescriptorType, view: vk::ImageView, layout: vk::ImageLayout) {
    let info = [vk::DescriptorImageInfo { sampler: vk::Sampler::null(), image_view: view, image_layout: layout }];
    let write = vk::WriteDescriptorSet::default().dst_set(set).dst_binding(binding).descriptor_type(kind).image_info(&info);
    // SAFETY: the set is not in use by any pending command buffer (callers write sets right
    // after allocating them), and the view outlives the set (its owner keeps both).
    unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
}

/// Points (set, binding) at a separate sampler.
pub fn write_sampler(device: &Device, set: vk::DescriptorSet, binding: u32, sampler: vk::Sampler) {
    let info = [vk::DescriptorImageInfo { sampler, image_view: vk::ImageView::null(), image_layout: vk::ImageLayout::UNDEFINED }];
    let write = vk::WriteDescriptorSet::default().dst_set(set).dst_binding(binding).descriptor_type(vk::DescriptorType::SAMPLER).image_info(&info);
    // SAFETY: as for `write_image`; the sampler cache outlives every set.
    unsafe { device.raw.update_descriptor_sets(&[write], &[]) };
}
