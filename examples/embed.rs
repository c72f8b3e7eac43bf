//! A minimal host engine, written with `ash` alone, that embeds ashlar.
//!
//! It creates its own instance (with the validation layer and a messenger of its own), device
//! (from `ashlar::DeviceRequirements`), colour image and command buffer; asks ashlar to record
//! the seed cube into that command buffer; submits it itself; reads its own image back; and
//! checks it against ashlar's golden with `ashlar_diff`. It exits non-zero on any validation
//! message from start to destruction, or on a golden mismatch.
//!
//! Run with `cargo run --release --example embed` (needs `vulkan-validationlayers`).

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use ash::{ext, vk};


const WIDTH: u32 = 320;
const HEIGHT: u32 = 200;
const FORMAT: vk::Format = vk::Format::R8G8B8A8_SRGB;

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes a valid callback-data pointer with a NUL-terminated message,
    // and `user` is the counter `messenger_info` was given, alive until after the instance.
    let (text, count) = unsafe { (CStr::from_ptr((*data).p_message).to_string_lossy(), &*(user as *const AtomicU32)) };
    eprintln!("host messenger [{severity:?}]: {text}");
    count.fetch_add(1, Ordering::SeqCst);
    vk::FALSE
}

/// Counts errors and warnings into `count`, which must outlive the instance.
fn messenger_info(count: &Arc<AtomicU32>) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .user_data(Arc::as_ptr(count) as *mut c_void)
        .message_severity(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING)
        .message_type(vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE)
        .pfn_user_callback(Some(on_message))
}

/// The host's instance, validation layer (required) and messenger.
pub struct HostInstance {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    debug: ext::debug_utils::Instance,
    messenger: vk::DebugUtilsMessengerEXT,
    /// Validation errors and warnings from creation to destruction (read it after the drop).
    pub problems: Arc<AtomicU32>,
}

impl HostInstance {
    pub fn new() -> Result<Self, String> {
        // SAFETY: loading libvulkan runs its initialisers; the documented way to use ash.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| format!("no Vulkan loader: {e}"))?;
        let layer = c"VK_LAYER_KHRONOS_validation";
        // SAFETY: a loader query with no preconditions.
        let layers = unsafe { entry.enumerate_instance_layer_properties() }.map_err(|e| e.to_string())?;
        if !layers.iter().any(|l| l.layer_name_as_c_str() == Ok(layer)) {
            return Err("VK_LAYER_KHRONOS_validation is not installed (apt-get install vulkan-validationlayers)".into());
        }
        let app = vk::ApplicationInfo::default().application_name(c"embed example").api_version(vk::API_VERSION_1_3);
        let layer_names = [layer.as_ptr()];
        let extensions = [ext::debug_utils::NAME.as_ptr(), ext::validation_features::NAME.as_ptr()];
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        let problems = Arc::new(AtomicU32::new(0));
        let mut creation_messenger = messenger_info(&problems);
        let info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layer_names)
            .enabled_extension_names(&extensions)
            .push_next(&mut creation_messenger)
            .push_next(&mut features);
        // SAFETY: every pointer in `info` refers to locals that outlive the call.
        let instance = unsafe { entry.create_instance(&info, None) }.map_err(|e| format!("vkCreateInstance: {e}"))?;
        let debug = ext::debug_utils::Instance::new(&entry, &instance);
        // SAFETY: the extension is enabled; `problems` outlives the instance (see the field).
        let messenger = unsafe { debug.create_debug_utils_messenger(&messenger_info(&problems), None) }.map_err(|e| e.to_string())?;
        Ok(Self { entry, instance, debug, messenger, problems })
    }

    /// The first physical device with a graphics queue that ashlar's requirements fit.
    pub fn pick(&self) -> Result<(vk::PhysicalDevice, u32, ashlar::Features), String> {
        let needs = ashlar::DeviceRequirements::default();
        // SAFETY: the instance is alive.
        for pd in unsafe { self.instance.enumerate_physical_devices() }.map_err(|e| e.to_string())? {
            // SAFETY: `pd` was just enumerated from this 1.3 instance.
            let (props, supported, families) = unsafe {
                (
                    self.instance.get_physical_device_properties(pd),
                    ashlar::Features::supported(&self.instance, pd),
                    self.instance.get_physical_device_queue_family_properties(pd),
                )
            };
            let graphics = families.iter().position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS));
            if props.api_version >= needs.api_version && needs.required.missing_from(&supported).is_empty() {
                if let Some(q) = graphics {
                    return Ok((pd, q as u32, supported));
                }
            }
        }
        Err("no device meets ashlar's requirements".into())
    }

    /// A device with `enabled` features (1.3 struct chained) and one queue of `family`.
    pub fn create_device(&self, pd: vk::PhysicalDevice, family: u32, enabled: &ashlar::Features) -> Result<ash::Device, String> {
        let priorities = [1.0];
        let queues = [vk::DeviceQueueCreateInfo::default().queue_family_index(family).queue_priorities(&priorities)];
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(enabled.dynamic_rendering)
            .synchronization2(enabled.synchronization2);
        let core = vk::PhysicalDeviceFeatures::default()
            .sampler_anisotropy(enabled.sampler_anisotropy)
            .tessellation_shader(enabled.tessellation_shader);
        let info = vk::DeviceCreateInfo::default().queue_create_infos(&queues).enabled_features(&core).push_next(&mut f13);
        // SAFETY: `pd` is of this instance and `info` points at live locals.
        unsafe { self.instance.create_device(pd, &info, None) }.map_err(|e| format!("vkCreateDevice: {e}"))
    }

    /// The host's objects as ashlar takes them.
    pub fn host_vulkan(&self, pd: vk::PhysicalDevice, device: &ash::Device, family: u32, enabled: ashlar::Features) -> ashlar::HostVulkan {
        ashlar::HostVulkan {
            entry: self.entry.clone(),
            instance: self.instance.clone(),
            instance_api_version: vk::API_VERSION_1_3,
            debug_utils: true,
            physical_device: pd,
            device: device.clone(),
            enabled,
            queue_family: family,
            queue_index: 0,
            queue_lock: None,
        }
    }
}

impl Drop for HostInstance {
    fn drop(&mut self) {
        // SAFETY: every device made from the instance is destroyed before this runs.
        unsafe {
            self.debug.destroy_debug_utils_messenger(self.messenger, None);
            self.instance.destroy_instance(None);
        }
    }
}

/// A memory type of `bits` with `flags`.
fn memory_type(instance: &ash::Instance, pd: vk::PhysicalDevice, bits: u32, flags: vk::MemoryPropertyFlags) -> Result<u32, String> {
    // SAFETY: `pd` is of this instance.
    let props = unsafe { instance.get_physical_device_memory_properties(pd) };
    (0..props.memory_type_count)
        .find(|&i| bits & (1 << i) != 0 && props.memory_types[i as usize].property_flags.contains(flags))
        .ok_or_else(|| format!("no memory type with {flags:?}"))
}

/// The host's colour image and readback buffer, with their memory.
struct HostImage {
    image: vk::Image,
    view: vk::ImageView,
    image_memory: vk::DeviceMemory,
    buffer: vk::Buffer,
    buffer_memory: vk::DeviceMemory,
}

impl HostImage {
    fn new(host: &HostInstance, pd: vk::PhysicalDevice, d: &ash::Device) -> Result<Self, String> {
        let e = |r: vk::Result| r.to_string();
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(FORMAT)
            .extent(vk::Extent3D { width: WIDTH, height: HEIGHT, depth: 1 })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .usage(vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC);
        let size = (WIDTH * HEIGHT * 4) as u64;
        // SAFETY: plain object creation on a live device; each handle is used only after it
        // is bound, and destroyed in `destroy`.
        unsafe {
            let image = d.create_image(&info, None).map_err(e)?;
            let req = d.get_image_memory_requirements(image);
            let alloc = vk::MemoryAllocateInfo::default()
                .allocation_size(req.size)
                .memory_type_index(memory_type(&host.instance, pd, req.memory_type_bits, vk::MemoryPropertyFlags::DEVICE_LOCAL)?);
            let image_memory = d.allocate_memory(&alloc, None).map_err(e)?;
            d.bind_image_memory(image, image_memory, 0).map_err(e)?;
            let range = vk::ImageSubresourceRange::default().aspect_mask(vk::ImageAspectFlags::COLOR).level_count(1).layer_count(1);
            let view_info = vk::ImageViewCreateInfo::default().image(image).view_type(vk::ImageViewType::TYPE_2D).format(FORMAT).subresource_range(range);
            let view = d.create_image_view(&view_info, None).map_err(e)?;
            let buffer = d.create_buffer(&vk::BufferCreateInfo::default().size(size).usage(vk::BufferUsageFlags::TRANSFER_DST), None).map_err(e)?;
            let req = d.get_buffer_memory_requirements(buffer);
            let host_visible = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
            let alloc = vk::MemoryAllocateInfo::default()
                .allocation_size(req.size)
                .memory_type_index(memory_type(&host.instance, pd, req.memory_type_bits, host_visible)?);
            let buffer_memory = d.allocate_memory(&alloc, None).map_err(e)?;
            d.bind_buffer_memory(buffer, buffer_memory, 0).map_err(e)?;
            Ok(Self { image, view, image_memory, buffer, buffer_memory })
        }
    }

    fn destroy(&self, d: &ash::Device) {
        // SAFETY: the device is idle and ashlar holds none of these handles any more.
        unsafe {
            d.destroy_image_view(self.view, None);
            d.destroy_image(self.image, None);
            d.free_memory(self.image_memory, None);
            d.destroy_buffer(self.buffer, None);
            d.free_memory(self.buffer_memory, None);
        }
    }
}

/// The host's side of one frame: ashlar's uploads and pass, then the host's copy to its
/// buffer, in one command buffer the host submits.
fn frame(host: &HostInstance, pd: vk::PhysicalDevice, family: u32, enabled: ashlar::Features, d: &ash::Device, img: &HostImage, cmd: vk::CommandBuffer) -> Result<(), String> {
    let e = |r: vk::Result| r.to_string();
    // SAFETY: the handles are the host's own, alive for the whole context's life.
    let ctx = unsafe { ashlar::Context::from_raw(host.host_vulkan(pd, d, family, enabled), &ashlar::ContextOptions::default()) }
        .map_err(|e| e.to_string())?;
    // After ashlar's pass, the host copies the image: that is the exit access it asks for.
    let exit = ashlar::Access {
        layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        stage: vk::PipelineStageFlags2::COPY,
        access: vk::AccessFlags2::TRANSFER_READ,
    };
    let target_desc = ashlar::HostTarget {
        image: img.image,
        view: img.view,
        format: FORMAT,
        extent: vk::Extent2D { width: WIDTH, height: HEIGHT },
        samples: vk::SampleCountFlags::TYPE_1,
        entry: ashlar::Access::UNDEFINED,
        exit,
        depth: None,
    };
    // SAFETY: the image and view are the host's, described exactly, and outlive the target.
    let target = unsafe { ashlar::Target::from_host(ctx.device(), &target_desc) }.map_err(|e| e.to_string())?;
    let renderer = ashlar::Renderer::new(&ctx, ashlar::RenderOptions::default());
    let mut scene = ashlar::Scene::builtin_default();
    scene.output.samples = 1;
    // SAFETY: `cmd` is the host's primary buffer of `family`, begun below before any use.
    unsafe { d.begin_command_buffer(cmd, &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT)) }.map_err(e)?;
    // SAFETY: `cmd` is recording, for ashlar's queue family, and executes before nothing else.
    let (prepared, pending) = unsafe { renderer.prepare_recorded(&scene, &target, cmd) }.map_err(|e| e.to_string())?;
    // SAFETY: as above; scene and target outlive the submit below, which is waited for.
    unsafe { renderer.record(cmd, &prepared, &target) }.map_err(|e| e.to_string())?;
    let region = vk::BufferImageCopy::default()
        .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1))
        .image_extent(vk::Extent3D { width: WIDTH, height: HEIGHT, depth: 1 });
    let to_host = [vk::BufferMemoryBarrier2::default()
        .buffer(img.buffer)
        .size(vk::WHOLE_SIZE)
        .src_stage_mask(vk::PipelineStageFlags2::COPY)
        .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
        .dst_stage_mask(vk::PipelineStageFlags2::HOST)
        .dst_access_mask(vk::AccessFlags2::HOST_READ)];
    // SAFETY: ashlar's last barrier left the image in TRANSFER_SRC for COPY reads.
    unsafe {
        d.cmd_copy_image_to_buffer(cmd, img.image, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, img.buffer, &[region]);
        d.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().buffer_memory_barriers(&to_host));
        d.end_command_buffer(cmd).map_err(e)?;
        let fence = d.create_fence(&vk::FenceCreateInfo::default(), None).map_err(e)?;
        let queue = d.get_device_queue(family, 0);
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = [vk::SubmitInfo2::default().command_buffer_infos(&cmds)];
        // The host shares ashlar's queue, so it holds ashlar's queue lock while submitting.
        let lock = ctx.device().queue_lock();
        let submitted = {
            let _guard = lock.lock().map_err(|_| "queue lock poisoned")?;
            d.queue_submit2(queue, &submit, fence)
        };
        let waited = submitted.and_then(|_| d.wait_for_fences(&[fence], true, u64::MAX));
        d.destroy_fence(fence, None);
        waited.map_err(e)?;
        // SAFETY: the submit that read the staging memory has completed.
        pending.complete();
    }
    drop(prepared);
    drop(target);
    drop(renderer);
    drop(ctx);
    Ok(())
}

/// Runs the whole example; `Err` says what went wrong.
pub fn run() -> Result<(), String> {
    let host = HostInstance::new()?;
    let problems = host.problems.clone();
    let result = {
        let (pd, family, supported) = host.pick()?;
        let enabled = ashlar::DeviceRequirements::default().to_enable(&supported);
        let d = host.create_device(pd, family, &enabled)?;
        let img = HostImage::new(&host, pd, &d)?;
        let pool_info = vk::CommandPoolCreateInfo::default().queue_family_index(family);
        // SAFETY: plain creation on a live device; destroyed below.
        let pool = unsafe { d.create_command_pool(&pool_info, None) }.map_err(|e| e.to_string())?;
        let alloc = vk::CommandBufferAllocateInfo::default().command_pool(pool).command_buffer_count(1);
        // SAFETY: as above.
        let cmd = unsafe { d.allocate_command_buffers(&alloc) }.map_err(|e| e.to_string())?[0];
        let drawn = frame(&host, pd, family, enabled, &d, &img, cmd);
        let pixels = drawn.map(|()| {
            let size = (WIDTH * HEIGHT * 4) as u64;
            // SAFETY: host-visible, coherent memory the finished submit wrote; unmapped after.
            unsafe {
                let p = d.map_memory(img.buffer_memory, 0, size, vk::MemoryMapFlags::empty()).map_err(|e| e.to_string())?;
                let bytes = std::slice::from_raw_parts(p as *const u8, size as usize).to_vec();
                d.unmap_memory(img.buffer_memory);
                Ok::<_, String>(bytes)
            }
        });
        // SAFETY: the device is idle (the frame's submit was waited for); ashlar's context,
        // dropped in `frame`, destroyed only its own objects.
        unsafe {
            let _ = d.device_wait_idle();
            d.destroy_command_pool(pool, None);
            img.destroy(&d);
            d.destroy_device(None);
        }
        drop(host);
        pixels.and_then(|p| p)
    };
    let problems = problems.load(Ordering::SeqCst);
    if problems > 0 {
        return Err(format!("the host's messenger saw {problems} validation message(s)"));
    }
    let rgba = result?;
    let rgb: Vec<u8> = rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    let actual = image::RgbImage::from_raw(WIDTH, HEIGHT, rgb).ok_or("frame size")?;
    let golden = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/cube-1x-320x200.png");
    let expected = ashlar_diff::load(&golden, [0, 0, 0]).map_err(|e| e.to_string())?;
    let (flip, abs) = ashlar_diff::golden_check(&expected, &actual).map_err(|e| e.to_string())?;
    if !(flip.passed && abs.passed) {
        return Err(format!("the host's image differs from {}: {}; {}", golden.display(), flip.line(), abs.line()));
    }
    println!("embed: {}x{} frame matches {} ({})", WIDTH, HEIGHT, golden.display(), flip.line());
    Ok(())
}

#[allow(dead_code)]
fn main() {
    if let Err(e) = run() {
        eprintln!("embed: {e}");
        std::process::exit(1);
    }
}
