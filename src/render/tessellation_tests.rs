//! The adaptive-displacement plumbing (gpu/ layer, with the renderer's shaders) on a real device (lavapipe has `tessellationShader`):
//! the feature, the embedded table's glslang-only stages, a pipeline layout across vertex,
//! tessellation and fragment stages, and a tessellated pipeline, all under validation.

use std::sync::Arc;

use ash::vk;

use crate::gpu::descriptors::{write_buffer, write_image, write_sampler, write_uniform, DescriptorPool, PipelineLayout};
use crate::gpu::pipeline::{DepthTest, GraphicsDesc, Pipeline, Tessellation, VertexStream};
use crate::gpu::shader::{BindingKind, EmbeddedShader, ImageDim, ShaderModule};
use crate::gpu::{
    Access, Buffer, Context, ContextOptions, GpuError, Image, ImageDesc, MemoryLocation, Readback, SamplerCache, SamplerInfo,
    ShaderCompiler, Validation, ValidationStats,
};

fn find(file: &str, variant: &str) -> &'static EmbeddedShader {
    super::shaders::find(file, variant).unwrap_or_else(|e| panic!("{e}"))
}

/// A validated context as the test script asks (the layer required under
/// `ASHLAR_REQUIRE_VALIDATION`). Unlike tests/common it sets no environment: other tests in
/// this binary may be inside the driver, reading it, and nothing here depends on thread count.
fn context() -> Context {
    let required = std::env::var_os("ASHLAR_REQUIRE_VALIDATION").is_some();
    let options = ContextOptions {
        validation: if required { Validation::Required } else { Validation::IfInstalled },
        ..ContextOptions::default()
    };
    Context::new(&options).expect("a Vulkan 1.3 device (install mesa-vulkan-drivers for lavapipe)")
}

/// Drops `ctx` and fails on anything the layer reported, destruction (leaks) included.
fn finish(ctx: Context) {
    let stats: Arc<ValidationStats> = ctx.validation().clone();
    drop(ctx);
    assert_eq!(stats.problems(), 0, "{:#?}", stats.messages());
}

const STREAMS: [VertexStream; 5] = [
    VertexStream { location: 0, format: vk::Format::R32G32B32_SFLOAT, stride: 12 },
    VertexStream { location: 1, format: vk::Format::R32G32B32_SFLOAT, stride: 12 },
    VertexStream { location: 2, format: vk::Format::R32G32_SFLOAT, stride: 8 },
    VertexStream { location: 3, format: vk::Format::R32G32_SFLOAT, stride: 8 },
    VertexStream { location: 4, format: vk::Format::R32G32B32_SFLOAT, stride: 12 },
];

/// The pipeline the tests draw patches with: `stages` are vertex, control, evaluation,
/// fragment.
fn patch_desc<'a>(stages: [&'a ShaderModule; 4], layout: &'a PipelineLayout, cull_mode: vk::CullModeFlags) -> GraphicsDesc<'a> {
    let [vertex, control, evaluation, fragment] = stages;
    GraphicsDesc {
        vertex,
        fragment,
        layout,
        streams: &STREAMS,
        color_format: crate::render::COLOR_FORMAT,
        depth_format: crate::render::DEPTH_FORMAT,
        samples: vk::SampleCountFlags::TYPE_1,
        cull_mode,
        depth: DepthTest::OPAQUE,
        blend: false,
        tessellation: Some(Tessellation { control, evaluation, patch_control_points: 3 }),
    }
}

#[test]
fn the_table_says_naga_has_no_tessellation_stages() {
    for file in ["tessellate.tesc", "tessellate.tese"] {
        let s = find(file, "default");
        assert!(s.spirv(ShaderCompiler::Glslang).is_some() && s.spirv(ShaderCompiler::Naga).is_none(), "{file}");
        assert!(s.glslang_only.is_some_and(|why| why.contains("naga")), "{file}: {:?}", s.glslang_only);
        match s.words(ShaderCompiler::Naga) {
            Err(GpuError::NoShaderBuild { file: f, compiler: ShaderCompiler::Naga, .. }) => assert_eq!(f, file),
            other => panic!("{file}: {other:?}"),
        }
        // Reflected from glslang's SPIR-V, not left empty.
        assert_eq!(s.reflection.push_constant_size, 128, "{file}");
        assert!(s.reflection.binding(0, 0).is_some(), "{file}: {:?}", s.reflection);
    }
    let vert = find("tessellate.vert", "default");
    assert!(vert.spirv(ShaderCompiler::Naga).is_some() && vert.glslang_only.is_none());
    // The evaluation stage samples the height field where mesh.frag's bump variant does.
    let tese = find("tessellate.tese", "default").reflection;
    let frag = find("mesh.frag", "units0_disp").reflection;
    for binding in [17, 18] {
        assert_eq!(tese.binding(1, binding).map(|b| b.kind), frag.binding(1, binding).map(|b| b.kind), "binding {binding}");
    }
    assert_eq!(tese.binding(1, 17).unwrap().kind, BindingKind::SampledImage(ImageDim::D2));
}

#[test]
fn a_tessellated_pipeline_is_made_under_validation() {
    let ctx = context();
    let device = ctx.device();
    // The suite runs on lavapipe, which has it; a device without it fails here, not silently.
    assert!(device.supports_tessellation(), "{} has no tessellationShader", device.adapter().name);
    assert!(device.enabled_features().tessellation_shader);

    // A glslang-only stage asked of naga is a typed error, not a panic: the renderer's cue to
    // fall back to CPU subdivision.
    let tesc = find("tessellate.tesc", "default");
    assert!(matches!(ShaderModule::new(device, tesc, ShaderCompiler::Naga), Err(GpuError::NoShaderBuild { .. })));

    let module = |file, variant| ShaderModule::new(device, find(file, variant), ShaderCompiler::Glslang).unwrap();
    let vs = module("tessellate.vert", "default");
    let tcs = module("tessellate.tesc", "default");
    let tes = module("tessellate.tese", "default");
    let fs = module("mesh.frag", "units0_disp");
    let layout = PipelineLayout::from_shaders(device, &[&vs, &tcs, &tes, &fs]).unwrap();
    let stages_of = |set, binding| layout.bindings.iter().find(|(b, _)| b.set == set && b.binding == binding).map(|(_, s)| *s);
    use vk::ShaderStageFlags as S;
    // The frame block reaches every stage; the height texture both the evaluation and fragment
    // stages, merged into one descriptor.
    let frame = stages_of(0, 0).unwrap();
    assert!(frame.contains(S::VERTEX | S::TESSELLATION_CONTROL | S::TESSELLATION_EVALUATION), "{frame:?}");
    assert_eq!(stages_of(1, 17).unwrap(), S::TESSELLATION_EVALUATION | S::FRAGMENT);
    assert_eq!(stages_of(1, 18).unwrap(), S::TESSELLATION_EVALUATION | S::FRAGMENT);
    layout.expect_push_constant(std::mem::size_of::<crate::render::ObjectPush>()).unwrap();
    let push = layout.push_constant.unwrap().stage_flags;
    assert!(push.contains(S::VERTEX | S::TESSELLATION_CONTROL | S::TESSELLATION_EVALUATION | S::FRAGMENT), "{push:?}");

    let tessellation = Tessellation { control: &tcs, evaluation: &tes, patch_control_points: 3 };
    let desc = patch_desc([&vs, &tcs, &tes, &fs], &layout, vk::CullModeFlags::NONE);
    let pipeline = Pipeline::graphics(device, &ctx.pipeline_cache, &desc).unwrap();
    drop(pipeline);

    // Stages swapped, a patch size of zero, a layout made without the tessellation stages:
    // each refused before Vulkan sees it.
    let swapped = Tessellation { control: &tes, evaluation: &tcs, ..tessellation };
    let e = Pipeline::graphics(device, &ctx.pipeline_cache, &GraphicsDesc { tessellation: Some(swapped), ..desc }).err().unwrap();
    assert!(matches!(e, GpuError::Interface(_)), "{e}");
    let empty = Tessellation { patch_control_points: 0, ..tessellation };
    let e = Pipeline::graphics(device, &ctx.pipeline_cache, &GraphicsDesc { tessellation: Some(empty), ..desc }).err().unwrap();
    assert!(matches!(e, GpuError::Unsupported(_)), "{e}");
    let short = PipelineLayout::from_shaders(device, &[&vs, &fs]).unwrap();
    let e = Pipeline::graphics(device, &ctx.pipeline_cache, &GraphicsDesc { layout: &short, ..desc }).err().unwrap();
    assert!(e.to_string().contains("not in the pipeline layout"), "{e}");

    drop((layout, short, vs, tcs, tes, fs));
    assert_eq!(ctx.validation().problems(), 0, "{:#?}", ctx.validation().messages());
    finish(ctx);
}

const SIZE: u32 = 32;

/// Where the height field is read: by the evaluation stage and by the fragment stage.
const HEIGHTS_SAMPLED: Access = Access {
    layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
    stage: vk::PipelineStageFlags2::from_raw(
        vk::PipelineStageFlags2::TESSELLATION_EVALUATION_SHADER.as_raw() | vk::PipelineStageFlags2::FRAGMENT_SHADER.as_raw(),
    ),
    access: vk::AccessFlags2::SHADER_SAMPLED_READ,
};

fn bytes_of(floats: &[f32]) -> Vec<u8> {
    floats.iter().flat_map(|f| f.to_le_bytes()).collect()
}

/// Draws one patch with corners `ndc` (z 0.5, identity transforms, no displacement) through
/// `pipeline`, onto white, and returns how many pixels it covered.
fn covered_pixels(ctx: &Context, layout: &PipelineLayout, pipeline: &Pipeline, ndc: [[f32; 2]; 3]) -> usize {
    let device = ctx.device();
    let attach = |name, format, usage| Image::new(device, name, ImageDesc::d2(format, SIZE, SIZE, usage)).unwrap();
    let color = attach("test color", crate::render::COLOR_FORMAT, vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC);
    let depth = attach("test depth", crate::render::DEPTH_FORMAT, vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT);
    let heights = Image::new(device, "test heights", ImageDesc::d2(vk::Format::R8_UNORM, 1, 1, vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST)).unwrap();
    let samplers = SamplerCache::new(device);
    let sampler = samplers.get(&SamplerInfo::default(), "test sampler").unwrap();

    // Every binding the four stages use, filled: the frame with identity view_proj and its
    // last member, viewport, set to (size, size, 4 px edges, level 64); the material zero
    // (displacement off), the heights one texel.
    let pool = DescriptorPool::new(device, layout, &[(0, 1), (1, 1)]).unwrap();
    let sets = [pool.allocate(layout, 0).unwrap(), pool.allocate(layout, 1).unwrap()];
    let identity = [1.0f32, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let mut uniforms = Vec::new();
    for (b, _) in &layout.bindings {
        let set = sets[b.set as usize];
        match b.kind {
            BindingKind::UniformBuffer { size } => {
                let mut data = vec![0u8; size as usize];
                if b.set == 0 {
                    data[..64].copy_from_slice(&bytes_of(&identity));
                    data[size as usize - 16..].copy_from_slice(&bytes_of(&[SIZE as f32, SIZE as f32, 4.0, 64.0]));
                }
                let buf = Buffer::with_data(device, b.name, &data, vk::BufferUsageFlags::UNIFORM_BUFFER, MemoryLocation::CpuToGpu).unwrap();
                write_uniform(device, set, b.binding, &buf, 0, size as u64);
                uniforms.push(buf);
            }
            BindingKind::SampledImage(ImageDim::D2) => {
                write_image(device, set, b.binding, vk::DescriptorType::SAMPLED_IMAGE, heights.view(), vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
            }
            BindingKind::Sampler => write_sampler(device, set, b.binding, sampler),
            BindingKind::StorageBuffer => {
                // The seam flags: one patch, no seams.
                let buf = Buffer::with_data(device, b.name, &[0u8; 4], vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::CpuToGpu).unwrap();
                write_buffer(device, set, b.binding, vk::DescriptorType::STORAGE_BUFFER, buf.raw(), 0, 4);
                uniforms.push(buf);
            }
            other => panic!("the test fills no {other:?} (set {} binding {})", b.set, b.binding),
        }
    }
    let corner = |f: &dyn Fn(usize) -> Vec<f32>| (0..3).flat_map(f).collect::<Vec<f32>>();
    let streams = [
        corner(&|i| vec![ndc[i][0], ndc[i][1], 0.5]),
        corner(&|_| vec![0.0, 0.0, 1.0]),
        corner(&|i| vec![ndc[i][0], ndc[i][1]]),
        corner(&|i| vec![ndc[i][0], ndc[i][1]]),
        corner(&|_| vec![0.0, 0.0, 1.0]),
    ];
    let vertex_buffers: Vec<Buffer> = streams
        .iter()
        .map(|s| Buffer::with_data(device, "test stream", &bytes_of(s), vk::BufferUsageFlags::VERTEX_BUFFER, MemoryLocation::CpuToGpu).unwrap())
        .collect();
    let push = bytes_of(&[identity, identity].concat());
    let readback = Readback::new(device, &color).unwrap();
    let raw = device.raw();
    device
        .one_shot(|cmd| {
            heights.transition_to(cmd, Access::TRANSFER_DST);
            let clear = vk::ClearColorValue { float32: [0.5; 4] };
            // SAFETY: `cmd` is recording outside rendering; the image is in TRANSFER_DST.
            unsafe { raw.cmd_clear_color_image(cmd, heights.raw(), vk::ImageLayout::TRANSFER_DST_OPTIMAL, &clear, &[heights.range()]) };
            heights.transition_to(cmd, HEIGHTS_SAMPLED);
            color.transition_to(cmd, Access::COLOR_ATTACHMENT);
            depth.transition_to(cmd, Access::DEPTH_ATTACHMENT);
            let color_attachment = [vk::RenderingAttachmentInfo::default()
                .image_view(color.view())
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: [1.0; 4] } })];
            let depth_attachment = vk::RenderingAttachmentInfo::default()
                .image_view(depth.view())
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::DONT_CARE)
                .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } });
            let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: vk::Extent2D { width: SIZE, height: SIZE } };
            let rendering = vk::RenderingInfo::default()
                .render_area(area)
                .layer_count(1)
                .color_attachments(&color_attachment)
                .depth_attachment(&depth_attachment);
            let viewport = vk::Viewport { x: 0.0, y: 0.0, width: SIZE as f32, height: SIZE as f32, min_depth: 0.0, max_depth: 1.0 };
            let buffers: Vec<vk::Buffer> = vertex_buffers.iter().map(|b| b.raw()).collect();
            let push_range = layout.push_constant.unwrap();
            // SAFETY: `cmd` is recording; every handle bound is alive until `one_shot` has
            // waited, the attachments are in the layouts named, and the sets were fully written.
            unsafe {
                raw.cmd_begin_rendering(cmd, &rendering);
                raw.cmd_set_viewport(cmd, 0, &[viewport]);
                raw.cmd_set_scissor(cmd, 0, &[area]);
                raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
                raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout.raw, 0, &sets, &[]);
                raw.cmd_push_constants(cmd, layout.raw, push_range.stage_flags, 0, &push);
                raw.cmd_bind_vertex_buffers(cmd, 0, &buffers, &[0; 5]);
                raw.cmd_draw(cmd, 3, 1, 0, 0);
                raw.cmd_end_rendering(cmd);
                readback.record(device, cmd, &color);
            }
            Ok(())
        })
        .unwrap();
    let texels = readback.bytes().unwrap();
    texels.chunks_exact(4).filter(|t| t[..3] != [255, 255, 255]).count()
}

#[test]
fn a_patch_is_drawn_whole_and_with_its_own_winding() {
    let ctx = context();
    let device = ctx.device();
    assert!(device.supports_tessellation(), "{} has no tessellationShader", device.adapter().name);
    let module = |file, variant| ShaderModule::new(device, find(file, variant), ShaderCompiler::Glslang).unwrap();
    let (vs, tcs, tes, fs) = (module("tessellate.vert", "default"), module("tessellate.tesc", "default"), module("tessellate.tese", "default"), module("mesh.frag", "units0_disp"));
    let layout = PipelineLayout::from_shaders(device, &[&vs, &tcs, &tes, &fs]).unwrap();
    let pipeline = |cull_mode| Pipeline::graphics(device, &ctx.pipeline_cache, &patch_desc([&vs, &tcs, &tes, &fs], &layout, cull_mode)).unwrap();
    // Top left, bottom left, bottom right of the target: positive area by Vulkan's formula
    // (y down), so front-facing under the pipelines' counter-clockwise front face.
    let corners = [[-0.8, -0.8], [-0.8, 0.8], [0.8, 0.8]];
    let (keep_front, keep_back) = (pipeline(vk::CullModeFlags::BACK), pipeline(vk::CullModeFlags::FRONT));
    let drawn = covered_pixels(&ctx, &layout, &keep_front, corners);
    // Half of a 25.6-pixel square: the tessellated patch covers it all, with no holes.
    let expected = 0.5 * (0.8 * SIZE as f32).powi(2);
    assert!((drawn as f32 - expected).abs() < 0.1 * expected, "{drawn} pixels drawn, about {expected} expected");
    assert_eq!(covered_pixels(&ctx, &layout, &keep_back, corners), 0, "the generated triangles face the other way");
    // Off screen, even with the reach of a displacement, it is culled before it is cut.
    assert_eq!(covered_pixels(&ctx, &layout, &keep_front, corners.map(|[x, y]| [x + 3.0, y])), 0);
    drop((keep_front, keep_back, layout, vs, tcs, tes, fs));
    assert_eq!(ctx.validation().problems(), 0, "{:#?}", ctx.validation().messages());
    finish(ctx);
}
