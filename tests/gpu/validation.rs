//! The validation plumbing itself: the messenger must count what the layer reports, or every
//! "zero validation errors" assertion elsewhere would be vacuous.

use crate::common;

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
    // SAFETY: a deliberately invalid create info, to provoke the layer.
    if let Ok(buffer) = unsafe { raw.create_buffer(&info, None) } {
        // SAFETY: the buffer was just created and never used.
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
    // SAFETY: a valid device; the sampler is leaked on purpose.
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
    use ashlar::gpu::Buffer;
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
        // SAFETY: both buffers are live; the missing barrier between the copies is the point of the test.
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

#[test]
fn objects_carry_their_debug_names_into_validation_messages() {
    use ashlar::gpu::Buffer;
    use ashlar::gpu::MemoryLocation;
    let ctx = common::context(None);
    if !common::layer_enabled(&ctx, "objects_carry_their_debug_names_into_validation_messages") {
        return;
    }
    let b = Buffer::new(ctx.device(), "ashlar named test buffer", 16, vk::BufferUsageFlags::VERTEX_BUFFER, MemoryLocation::GpuOnly).unwrap();
    let raw = b.raw();
    let region = [vk::BufferCopy::default().size(16)];
    let src = Buffer::new(ctx.device(), "ashlar named source", 16, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::GpuOnly).unwrap();
    // The destination lacks TRANSFER_DST usage: a VUID error about the named buffer.
    ctx.device()
        .one_shot(|cmd| {
            // SAFETY: both buffers are live; the missing usage flag is the point of the test.
            unsafe { ctx.device().raw().cmd_copy_buffer(cmd, src.raw(), raw, &region) };
            Ok(())
        })
        .unwrap();
    assert!(
        ctx.validation().messages().iter().any(|m| m.contains("ashlar named test buffer")),
        "{:?}",
        ctx.validation().messages()
    );
}

#[test]
fn drawing_and_reading_twice_track_layouts() {
    // The second draw starts from the TRANSFER_SRC the first read left; the second read from
    // COLOR_ATTACHMENT. Wrong barriers would show as validation errors or a different image.
    let ctx = common::context(None);
    let mut p = ashlar::render::Prepared::new(&ctx, &ashlar::model::Scene::builtin_default()).unwrap();
    p.draw().unwrap();
    let a = p.read().unwrap();
    let again = p.read().unwrap();
    p.draw().unwrap();
    let b = p.read().unwrap();
    assert_eq!(a, again);
    assert_eq!(a, b);
    drop(p);
    common::finish(ctx);
}
