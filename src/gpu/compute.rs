//! Compute pipelines: a shader module, the layout naga's reflection gives it, and dispatches
//! sized to cover a grid of invocations.

use ash::vk;

use super::descriptors::PipelineLayout;
use super::error::GpuError;
use super::pipeline::PipelineCache;
use super::shader::ShaderModule;
use super::Device;

/// A compute pipeline with its layout and module.
pub struct ComputePipeline {
    device: Device,
    /// The pipeline.
    pub raw: vk::Pipeline,
    /// Its layout, from the shader's reflection.
    pub layout: PipelineLayout,
    _module: ShaderModule,
}

impl ComputePipeline {
    /// Makes the pipeline of `module`'s `main`, labelled `name`.
    pub fn new(device: &Device, cache: &PipelineCache, module: ShaderModule, name: &str) -> Result<Self, GpuError> {
        let layout = PipelineLayout::from_shaders(device, &[&module])?;
        let stage = vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::COMPUTE).module(module.raw).name(c"main");
        let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout.raw);
        // SAFETY: the module and layout are alive for the call and belong to this device.
        let raw = unsafe { device.raw.create_compute_pipelines(cache.raw, &[info], None) }
            .map_err(|(_, e)| GpuError::Vk { call: "vkCreateComputePipelines", result: e })?[0];
        device.set_name(raw, name);
        device.set_name(layout.raw, &format!("{name} layout"));
        device.set_name(module.raw, &format!("{name} shader"));
        Ok(Self { device: device.clone(), raw, layout, _module: module })
    }

    /// Records binding the pipeline and `sets` (from set 0), pushing `push`, and dispatching
    /// enough `local`-sized workgroups to cover `grid` invocations.
    ///
    /// # Safety
    /// `cmd` must be recording, outside a render pass; the sets must match the layout and
    /// outlive the command buffer's execution, as must the pipeline.
    pub unsafe fn dispatch(&self, cmd: vk::CommandBuffer, sets: &[vk::DescriptorSet], push: &[u8], grid: [u32; 3], local: [u32; 3]) {
        let raw = &self.device.raw;
        let groups = [0, 1, 2].map(|i| grid[i].div_ceil(local[i]).max(1));
        // SAFETY: forwarded from the caller.
        unsafe {
            raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.raw);
            if !sets.is_empty() {
                raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.layout.raw, 0, sets, &[]);
            }
            if let Some(range) = self.layout.push_constant {
                raw.cmd_push_constants(cmd, self.layout.raw, range.stage_flags, 0, push);
            }
            raw.cmd_dispatch(cmd, groups[0], groups[1], groups[2]);
        }
    }
}

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        // SAFETY: ashlar created the pipeline; every submit using it was waited for.
        unsafe { self.device.raw.destroy_pipeline(self.raw, None) };
    }
}
