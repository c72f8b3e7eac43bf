//! `ashlar info`: each device, what it is, and the limits and format features later work needs.

use std::fmt::Write as _;

use ash::vk;

use super::adapter::Adapter;
use super::instance::Instance;

/// Formats the texture and target work uses; their blit and filter support decides mip paths.
pub const REPORTED_FORMATS: &[(vk::Format, &str)] = &[
    (vk::Format::R8G8B8A8_SRGB, "R8G8B8A8_SRGB"),
    (vk::Format::R8G8B8A8_UNORM, "R8G8B8A8_UNORM"),
    (vk::Format::R8G8B8_UNORM, "R8G8B8_UNORM"),
    (vk::Format::R16G16B16A16_SFLOAT, "R16G16B16A16_SFLOAT"),
    (vk::Format::R32G32B32A32_SFLOAT, "R32G32B32A32_SFLOAT"),
    (vk::Format::D32_SFLOAT, "D32_SFLOAT"),
];

fn samples(flags: vk::SampleCountFlags) -> String {
    [1u32, 2, 4, 8, 16, 32, 64]
        .iter()
        .filter(|&&n| flags.contains(vk::SampleCountFlags::from_raw(n)))
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

pub fn describe(instance: &Instance, adapters: &[Adapter], chosen: Option<usize>) -> String {
    let mut s = String::new();
    for a in adapters {
        let l = a.limits();
        let mark = if Some(a.index) == chosen { " (default)" } else { "" };
        writeln!(s, "[{}] {}{mark}", a.index, a.name).unwrap();
        writeln!(s, "    type:           {}", a.type_name()).unwrap();
        writeln!(s, "    driver:         {} {}", a.driver_name, a.driver_info).unwrap();
        writeln!(s, "    api version:    {}", super::instance::version_string(a.api_version)).unwrap();
        match &a.usable {
            Ok(_) => writeln!(s, "    usable:         yes").unwrap(),
            Err(why) => writeln!(s, "    usable:         no ({why})").unwrap(),
        }
        writeln!(
            s,
            "    max image dim:  2D {}, 3D {}, cube {}",
            l.max_image_dimension2_d, l.max_image_dimension3_d, l.max_image_dimension_cube
        )
        .unwrap();
        writeln!(
            s,
            "    anisotropy:     {}",
            if a.anisotropy { format!("up to {}", l.max_sampler_anisotropy) } else { "unsupported".into() }
        )
        .unwrap();
        writeln!(
            s,
            "    tessellation:   {}",
            if a.features.tessellation_shader {
                format!("up to level {}, {} control points (adaptive displacement)", l.max_tessellation_generation_level, l.max_tessellation_patch_size)
            } else {
                "unsupported (adaptive displacement falls back to CPU subdivision)".into()
            }
        )
        .unwrap();
        writeln!(
            s,
            "    MSAA samples:   color {} / depth {}",
            samples(l.framebuffer_color_sample_counts),
            samples(l.framebuffer_depth_sample_counts)
        )
        .unwrap();
        writeln!(
            s,
            "    per-stage:      {} sampled images, {} samplers",
            l.max_per_stage_descriptor_sampled_images, l.max_per_stage_descriptor_samplers
        )
        .unwrap();
        writeln!(s, "    formats (optimal tiling):").unwrap();
        for (format, name) in REPORTED_FORMATS {
            // SAFETY: the physical device was enumerated from this instance.
            let p = unsafe { instance.raw.get_physical_device_format_properties(a.raw, *format) };
            let f = p.optimal_tiling_features;
            let yes = |flag| if f.contains(flag) { "yes" } else { "no " };
            writeln!(
                s,
                "      {name:<20} blit src {} blit dst {} linear filter {} color attachment {}",
                yes(vk::FormatFeatureFlags::BLIT_SRC),
                yes(vk::FormatFeatureFlags::BLIT_DST),
                yes(vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR),
                yes(vk::FormatFeatureFlags::COLOR_ATTACHMENT),
            )
            .unwrap();
        }
    }
    s
}
