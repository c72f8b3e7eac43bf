//! One-shot submits: record ashlar's reusable command buffer, submit it, wait on its fence.
//! Staging uploads, mip generation and readback all go through here. The command buffer and
//! fence are made once per device and reset for each use, not created per call.

use ash::vk;

use super::error::{GpuError, VkCheck};
use super::Device;

impl Device {
    /// Records `record` into the device's command buffer, submits it on ashlar's queue (holding
    /// the queue lock) and waits for it. Calls are serialised; `record` must not call back in.
    pub fn one_shot<T>(&self, record: impl FnOnce(vk::CommandBuffer) -> Result<T, GpuError>) -> Result<T, GpuError> {
        let slot = self.submit.lock().map_err(|_| GpuError::Poisoned { lock: "submit slot" })?;
        let (cmd, fence) = (slot.cmd, slot.fence);
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the slot lock is held and the previous use waited on the fence, so the buffer
        // is not pending; its pool allows resetting single buffers.
        unsafe {
            self.raw.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()).check("vkResetCommandBuffer")?;
            self.raw.begin_command_buffer(cmd, &begin).check("vkBeginCommandBuffer")?;
        }
        let value = record(cmd);
        // End the buffer even when recording failed, so it is never left recording.
        // SAFETY: the buffer is in the recording state.
        let ended = unsafe { self.raw.end_command_buffer(cmd) }.check("vkEndCommandBuffer");
        let value = value?;
        ended?;
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
        {
            let _queue = self.queue_lock.lock().map_err(|_| GpuError::Poisoned { lock: "queue" })?;
            // SAFETY: the queue lock is held; the buffer is executable and the fence unsignalled.
            unsafe { self.raw.queue_submit2(self.queue, &submit, fence) }.check("vkQueueSubmit2")?;
        }
        // SAFETY: the fence belongs to this device and was just submitted with.
        unsafe {
            self.raw.wait_for_fences(&[fence], true, u64::MAX).check("vkWaitForFences")?;
            self.raw.reset_fences(&[fence]).check("vkResetFences")?;
        }
        Ok(value)
    }
}
