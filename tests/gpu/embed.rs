//! The library boundary as a host engine meets it: `examples/embed.rs` run end to end, and a
//! host device or target that ashlar cannot use refused with a typed error.

use crate::common;

#[path = "../../examples/embed.rs"]
mod embed;

use ashlar::gpu::vk;
use ashlar::{Context, ContextOptions, Features, GpuError, Target};

#[test]
fn the_embed_example_renders_the_golden_in_the_hosts_image() {
    common::setup();
    embed::run().unwrap();
}

#[test]
fn a_host_device_without_synchronization2_is_refused_by_name() {
    common::setup();
    let host = embed::HostInstance::new().unwrap();
    let (pd, family, supported) = host.pick().unwrap();
    let enabled = Features { synchronization2: false, ..ashlar::DeviceRequirements::default().to_enable(&supported) };
    let d = host.create_device(pd, family, &enabled).unwrap();
    // SAFETY: the handles are live and `enabled` is what the device was created with.
    let err = unsafe { Context::from_raw(host.host_vulkan(pd, &d, family, enabled), &ContextOptions::default()) }.err().expect("refused");
    assert!(matches!(err, GpuError::MissingRequirement(_)), "{err:?}");
    let text = err.to_string();
    assert!(text.contains("synchronization2") && !text.contains("dynamicRendering"), "{text}");
    // ashlar destroyed nothing of the host's: the device is still usable, then the host's to end.
    // SAFETY: nothing else uses the device.
    unsafe {
        d.device_wait_idle().unwrap();
        d.destroy_device(None);
    }
}

#[test]
fn a_host_queue_that_does_not_exist_is_refused() {
    common::setup();
    let host = embed::HostInstance::new().unwrap();
    let (pd, family, supported) = host.pick().unwrap();
    let enabled = ashlar::DeviceRequirements::default().to_enable(&supported);
    let d = host.create_device(pd, family, &enabled).unwrap();
    let mut raw = host.host_vulkan(pd, &d, family, enabled);
    raw.queue_index = 7;
    // SAFETY: every handle is live; the bad queue index is what is being tested.
    let err = unsafe { Context::from_raw(raw, &ContextOptions::default()) }.err().expect("refused");
    assert!(err.to_string().contains("queue 7"), "{err}");
    // SAFETY: nothing else uses the device.
    unsafe { d.destroy_device(None) };
}

#[test]
fn unsupported_target_formats_and_sample_counts_are_refused() {
    let ctx = common::context(None);
    let limits = ctx.device().limits();
    let base = ashlar::HostTarget {
        image: vk::Image::null(),
        view: vk::ImageView::null(),
        format: vk::Format::R5G6B5_UNORM_PACK16,
        extent: vk::Extent2D { width: 8, height: 8 },
        samples: vk::SampleCountFlags::TYPE_1,
        entry: ashlar::Access::UNDEFINED,
        exit: ashlar::Access::COLOR_ATTACHMENT,
        depth: None,
    };
    // SAFETY: each description is refused before any handle in it is used.
    let e = unsafe { Target::from_host(ctx.device(), &base) }.err().expect("format refused").to_string();
    assert!(e.contains("R5G6B5") && e.contains("R16G16B16A16_SFLOAT"), "{e}");
    let supported = limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts;
    let missing = [64u32, 32, 16, 8, 2].into_iter().map(vk::SampleCountFlags::from_raw).find(|s| !supported.contains(*s)).unwrap();
    let desc = ashlar::HostTarget { format: vk::Format::B8G8R8A8_UNORM, samples: missing, ..base };
    // SAFETY: as above.
    let e = unsafe { Target::from_host(ctx.device(), &desc) }.err().expect("samples refused").to_string();
    assert!(e.contains("MSAA is not supported"), "{e}");
    common::finish(ctx);
}


#[test]
fn a_float_host_target_gets_pipelines_of_its_own_format() {
    use ashlar::color::linear_to_srgb;
    use ashlar::gpu::{Image, ImageDesc, Readback};
    let ctx = common::context(None);
    let mut scene = ashlar::Scene::builtin_default();
    scene.output.samples = 1;
    scene.output.size = [96, 64];
    let (srgb, _) = ashlar::render(&ctx, &scene).unwrap();
    // A "host" image: made by ashlar here, but handed over by its raw handles as a host would.
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
    let host_image = Image::new(ctx.device(), "host float image", ImageDesc::d2(vk::Format::R16G16B16A16_SFLOAT, 96, 64, usage)).unwrap();
    let exit = ashlar::Access { layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL, stage: vk::PipelineStageFlags2::COPY, access: vk::AccessFlags2::TRANSFER_READ };
    let desc = ashlar::HostTarget {
        image: host_image.raw(),
        view: host_image.view(),
        format: vk::Format::R16G16B16A16_SFLOAT,
        extent: vk::Extent2D { width: 96, height: 64 },
        samples: vk::SampleCountFlags::TYPE_1,
        entry: ashlar::Access::UNDEFINED,
        exit,
        depth: None,
    };
    // SAFETY: the handles are live, described exactly, and outlive the target (dropped first).
    let target = unsafe { Target::from_host(ctx.device(), &desc) }.unwrap();
    let renderer = ashlar::Renderer::new(&ctx, Default::default());
    let prepared = renderer.prepare(&scene, &target).unwrap();
    renderer.draw(&prepared, &target).unwrap();
    // ashlar's own read refuses formats it does not read back; the host reads its image itself.
    assert!(renderer.read(&target).is_err());
    let bytes = Readback::read(ctx.device(), target.output(), 0, 0, 8).unwrap();
    // The float image holds linear colour; sRGB-encoded it is the sRGB target's image.
    let encoded: Vec<u8> = bytes
        .chunks_exact(2)
        .enumerate()
        .map(|(i, b)| {
            let v = common::half(u16::from_le_bytes([b[0], b[1]])).clamp(0.0, 1.0);
            let v = if i % 4 == 3 { v } else { linear_to_srgb(v) };
            (v * 255.0).round() as u8
        })
        .collect();
    let worst = encoded.iter().zip(&srgb.rgba).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
    assert!(worst <= 2, "the float target differs from the sRGB one by {worst}/255");
    drop(prepared);
    drop(target);
    drop(host_image);
    drop(renderer);
    common::finish(ctx);
}

#[test]
fn an_unknown_shader_variant_is_a_variant_naming_it() {
    let e = ashlar::render::embedded_spirv("mesh.frag", "units9", ashlar::ShaderCompiler::Glslang).unwrap_err();
    assert!(matches!(&e, GpuError::NoSuchShader { file, variant } if file == "mesh.frag" && variant == "units9"), "{e:?}");
}
