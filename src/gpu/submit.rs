//! One-shot submits: record a command buffer, submit it, wait on a fence. Staging uploads,
//! mip generation and readback all go through here.

use ash::vk;

use super::error::{GpuError, VkCheck};
use super::Device;

impl Device {
    /// Records `record` into a fresh primary command buffer, submits it and waits for it.
    pub fn one_shot<T>(
        &self,
        record: impl FnOnce(vk::CommandBuffer) -> Result<T, GpuError>,
    ) -> Result<T, GpuError> {
        let pool = self.command_pool.lock().map_err(|_| GpuError::Config("command pool lock poisoned".into()))?;
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(*pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        let cmd = unsafe { self.raw.allocate_command_buffers(&alloc) }.check("vkAllocateCommandBuffers")?[0];
        let fence = unsafe { self.raw.create_fence(&vk::FenceCreateInfo::default(), None) };
        let result = fence.check("vkCreateFence").and_then(|fence| {
            let r = self.record_submit_wait(cmd, fence, record);
            unsafe { self.raw.destroy_fence(fence, None) };
            r
        });
        unsafe { self.raw.free_command_buffers(*pool, &[cmd]) };
        result
    }

    fn record_submit_wait<T>(
        &self,
        cmd: vk::CommandBuffer,
        fence: vk::Fence,
        record: impl FnOnce(vk::CommandBuffer) -> Result<T, GpuError>,
    ) -> Result<T, GpuError> {
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        unsafe { self.raw.begin_command_buffer(cmd, &begin) }.check("vkBeginCommandBuffer")?;
        let value = record(cmd);
        // End the buffer even when recording failed, so it is never freed while recording.
        let ended = unsafe { self.raw.end_command_buffer(cmd) }.check("vkEndCommandBuffer");
        let value = value?;
        ended?;
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
        {
            let queue = self.queue.lock().map_err(|_| GpuError::Config("queue lock poisoned".into()))?;
            unsafe { self.raw.queue_submit2(*queue, &submit, fence) }.check("vkQueueSubmit2")?;
        }
        unsafe { self.raw.wait_for_fences(&[fence], true, u64::MAX) }.check("vkWaitForFences")?;
        Ok(value)
    }
}
