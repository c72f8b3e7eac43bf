//! The validation plumbing itself: the messenger must count what the layer reports, or every
//! "zero validation errors" assertion elsewhere would be vacuous.

mod common;

use ashlar::gpu::vk;

#[test]
fn messenger_counts_a_deliberate_error() {
    let ctx = common::context(None);
    if !common::layer_enabled(&ctx, "messenger_counts_a_deliberate_error") {
        return;
    }
    assert_eq!(ctx.validation().problems(), 0);
    // A zero-sized buffer breaks VUID-VkBufferCreateInfo-size-00912.
    let info = vk::BufferCreateInfo::default().size(0).usage(vk::BufferUsageFlags::VERTEX_BUFFER);
    let raw = ctx.device().raw();
    if let Ok(buffer) = unsafe { raw.create_buffer(&info, None) } {
        unsafe { raw.destroy_buffer(buffer, None) };
    }
    assert!(ctx.validation().errors() >= 1, "the layer's error was not counted");
    assert!(ctx.validation().messages().iter().any(|m| m.contains("00912")), "{:?}", ctx.validation().messages());
}

#[test]
fn leaked_object_is_reported_at_device_destruction() {
    let ctx = common::context(None);
    if !common::layer_enabled(&ctx, "leaked_object_is_reported_at_device_destruction") {
        return;
    }
    // Leak a sampler on purpose: destroying the device must report it.
    let info = vk::SamplerCreateInfo::default();
    let _leaked = unsafe { ctx.device().raw().create_sampler(&info, None) }.unwrap();
    let stats = ctx.validation().clone();
    assert_eq!(stats.problems(), 0);
    drop(ctx);
    assert!(stats.errors() >= 1, "the leak was not reported");
}

#[test]
fn a_render_leaves_nothing_behind() {
    let ctx = common::context(None);
    let (frame, _) = ashlar::render::render(&ctx, &ashlar::model::Scene::builtin_default()).unwrap();
    assert_eq!(frame.rgba.len(), 512 * 512 * 4);
    // finish() drops the context and asserts no leak or other report came out of it.
    common::finish(ctx);
}

#[test]
fn synchronization_validation_is_on() {
    use ashlar::gpu::buffer::Buffer;
    use ashlar::gpu::MemoryLocation;
    let ctx = common::context(None);
    if !common::layer_enabled(&ctx, "synchronization_validation_is_on") {
        return;
    }
    let d = ctx.device();
    let usage = vk::BufferUsageFlags::TRANSFER_SRC | vk::BufferUsageFlags::TRANSFER_DST;
    let src = Buffer::new(d, "src", 256, usage, MemoryLocation::GpuOnly).unwrap();
    let dst = Buffer::new(d, "dst", 256, usage, MemoryLocation::GpuOnly).unwrap();
    // Two writes to one buffer with no barrier between: a write-after-write hazard.
    d.one_shot(|cmd| {
        let region = [vk::BufferCopy::default().size(256)];
        unsafe {
            d.raw().cmd_copy_buffer(cmd, src.raw(), dst.raw(), &region);
            d.raw().cmd_copy_buffer(cmd, src.raw(), dst.raw(), &region);
        }
        Ok(())
    })
    .unwrap();
    assert!(
        ctx.validation().messages().iter().any(|m| m.contains("SYNC-HAZARD")),
        "no synchronization hazard reported: {:?}",
        ctx.validation().messages()
    );
}
