//! Descriptor-set and pipeline layouts built from naga's reflection of the shaders, plus a pool
//! and descriptor writes. Because the layouts come from the SPIR-V's own interface, a binding
//! the Rust side forgets or mistypes is an error at layout creation, not a silent mismatch.

use std::collections::BTreeMap;

use ash::vk;

use super::buffer::Buffer;
use super::error::{GpuError, VkCheck};
use super::shader::{Binding, BindingKind, Reflection, ShaderModule, ShaderStage};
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
    /// The layout of a pipeline made of `modules`, any stages (vertex, tessellation, fragment,
    /// compute); see [`merge_stages`] for what must agree between them.
    pub fn from_shaders(device: &Device, modules: &[&ShaderModule]) -> Result<Self, GpuError> {
        let stages: Vec<_> = modules.iter().map(|m| (m.stage, &m.reflection)).collect();
        let Merged { bindings, push_size, push_stages } = merge_stages(&stages)?;
        if push_size > device.limits().max_push_constants_size {
            return Err(GpuError::PushConstantsTooLarge { size: push_size, max: device.limits().max_push_constants_size });
        }
        let set_count = bindings.iter().map(|(b, _)| b.set + 1).max().unwrap_or(0);
        let mut layout = Self {
            device: device.clone(),
            raw: vk::PipelineLayout::null(),
            set_layouts: Vec::new(),
            bindings,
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

/// What the stages of one pipeline use together: each (set, binding) once, with every stage
/// that uses it, and the push-constant block's size and stages.
pub(crate) struct Merged {
    pub bindings: Vec<(Binding, vk::ShaderStageFlags)>,
    pub push_size: u32,
    pub push_stages: vk::ShaderStageFlags,
}

/// Merges the stages' reflections. A (set, binding) several stages use must be the same kind of
/// descriptor in each, a uniform block the same size (the count is one everywhere: build.rs
/// rejects descriptor arrays); push-constant blocks must be the same size; and no stage may come
/// twice. Tessellation stages' reflections are read from glslang's SPIR-V, the others' from
/// naga: this is where the two are checked against each other.
pub(crate) fn merge_stages(stages: &[(ShaderStage, &Reflection)]) -> Result<Merged, GpuError> {
    let mut merged: BTreeMap<(u32, u32), (Binding, vk::ShaderStageFlags, ShaderStage)> = BTreeMap::new();
    let mut push: Option<(u32, ShaderStage)> = None;
    let mut push_stages = vk::ShaderStageFlags::empty();
    let mut seen = vk::ShaderStageFlags::empty();
    for &(stage, reflection) in stages {
        let flag = stage.flags();
        if seen.contains(flag) {
            return Err(GpuError::Interface(format!("the {stage:?} stage is given twice")));
        }
        seen |= flag;
        for b in reflection.bindings {
            let entry = merged.entry((b.set, b.binding)).or_insert((*b, vk::ShaderStageFlags::empty(), stage));
            if entry.0.kind != b.kind {
                return Err(GpuError::Interface(format!(
                    "set {} binding {} is `{}` {:?} in the {:?} stage but `{}` {:?} in the {stage:?} stage",
                    b.set, b.binding, entry.0.name, entry.0.kind, entry.2, b.name, b.kind
                )));
            }
            entry.1 |= flag;
        }
        let size = reflection.push_constant_size;
        if size > 0 {
            match push {
                Some((first, first_stage)) if first != size => {
                    return Err(GpuError::Interface(format!(
                        "the push-constant block is {first} bytes in the {first_stage:?} stage but {size} in the {stage:?} stage"
                    )))
                }
                _ => push = Some((size, stage)),
            }
            push_stages |= flag;
        }
    }
    Ok(Merged {
        bindings: merged.into_values().map(|(b, flags, _)| (b, flags)).collect(),
        push_size: push.map_or(0, |p| p.0),
        push_stages,
    })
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
    write_buffer(device, set, binding, vk::DescriptorType::UNIFORM_BUFFER, buffer.raw, offset, range);
}

/// Points (set, binding), a uniform or storage buffer binding (`kind`), at `range` bytes of
/// `buffer` from `offset`. The set must be in no pending command buffer.
pub fn write_buffer(device: &Device, set: vk::DescriptorSet, binding: u32, kind: vk::DescriptorType, buffer: vk::Buffer, offset: u64, range: u64) {
    let info = [vk::DescriptorBufferInfo { buffer, offset, range }];
    let write = vk::WriteDescriptorSet::default().dst_set(set).dst_binding(binding).descriptor_type(kind).buffer_info(&info);
    // SAFETY: the caller's set is in no pending command buffer; `buffer` is live.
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

#[cfg(test)]
mod tests {
    use super::*;

    const FRAME: Binding = Binding { set: 0, binding: 0, name: "frame", kind: BindingKind::UniformBuffer { size: 320 } };
    const HEIGHTS: Binding = Binding { set: 1, binding: 17, name: "normal_tex", kind: BindingKind::SampledImage(super::super::shader::ImageDim::D2) };

    fn reflection(bindings: &'static [Binding], push_constant_size: u32) -> Reflection {
        Reflection { bindings, push_constant_size, vertex_inputs: &[] }
    }

    #[test]
    fn stages_sharing_a_binding_share_one_descriptor() {
        let (vs, tes, fs) = (reflection(&[FRAME], 128), reflection(&[FRAME, HEIGHTS], 128), reflection(&[HEIGHTS], 0));
        let m = merge_stages(&[(ShaderStage::Vertex, &vs), (ShaderStage::TessEval, &tes), (ShaderStage::Fragment, &fs)]).unwrap();
        use vk::ShaderStageFlags as S;
        assert_eq!(m.bindings, vec![(FRAME, S::VERTEX | S::TESSELLATION_EVALUATION), (HEIGHTS, S::TESSELLATION_EVALUATION | S::FRAGMENT)]);
        assert_eq!((m.push_size, m.push_stages), (128, S::VERTEX | S::TESSELLATION_EVALUATION));
    }

    #[test]
    fn stages_that_disagree_are_refused_by_name() {
        static SMALLER: [Binding; 1] = [Binding { kind: BindingKind::UniformBuffer { size: 304 }, ..FRAME }];
        static SAMPLER: [Binding; 1] = [Binding { name: "normal_samp", kind: BindingKind::Sampler, ..HEIGHTS }];
        let vs = reflection(&[FRAME], 128);
        let cases: [(Reflection, &str); 3] = [
            (reflection(&SMALLER, 128), "set 0 binding 0 is `frame` UniformBuffer { size: 320 } in the Vertex stage but `frame` UniformBuffer { size: 304 } in the TessControl stage"),
            (reflection(&[FRAME], 64), "push-constant block is 128 bytes in the Vertex stage but 64 in the TessControl stage"),
            (reflection(&[HEIGHTS], 0), ""),
        ];
        for (tcs, want) in &cases[..2] {
            let e = merge_stages(&[(ShaderStage::Vertex, &vs), (ShaderStage::TessControl, tcs)]).err().expect(want).to_string();
            assert!(e.contains(want), "{e}");
        }
        let (tes, fs) = (&cases[2].0, reflection(&SAMPLER, 0));
        let e = merge_stages(&[(ShaderStage::TessEval, tes), (ShaderStage::Fragment, &fs)]).err().expect("kinds differ").to_string();
        assert!(e.contains("set 1 binding 17") && e.contains("Sampler") && e.contains("TessEval"), "{e}");
        let e = merge_stages(&[(ShaderStage::Vertex, &vs), (ShaderStage::Vertex, &vs)]).err().expect("twice").to_string();
        assert!(e.contains("Vertex stage is given twice"), "{e}");
    }
}
