//! The `mips` family: the blit chain, the CPU box chain and a CPU Lanczos-3 chain against the
//! exact area-weighted downsample (f64 accumulation, each level straight from level 0), on a
//! photo-like image and a high-frequency pattern, at POT and NPOT sizes; and the receding
//! plane drawn with each chain against the `filters` reference.

use std::time::{Duration, Instant};

use ash::vk;
use image::imageops::FilterType;
use serde_json::json;

use super::filters::{measure, plane_reference, plane_scene};
use ashlar::reference::exact_level;
use super::{errors, median_ms, rgb, Family, Point, Progress};
use ashlar::gpu::mips_cpu::{self, decode, encode, level_count, level_size, Encoding};
use ashlar::gpu::{Context, Readback, Texture, TextureDesc};
use ashlar::model::{MinFilter, TextureSource};
use ashlar::render::{Frame, RenderOptions, Renderer, Target};
use crate::Result;

const METHODS: [&str; 3] = ["blit", "cpu-box", "cpu-lanczos3"];

/// Progress steps.
pub fn steps(_quick: bool) -> u64 {
    (4 * METHODS.len() + METHODS.len() + 1) as u64
}

/// A photo-like image: smooth value noise summed over octaves (each half the amplitude of
/// the one before, as in the seed's N(t)), tinted per channel, so it has detail at every scale.
fn photo(w: u32, h: u32) -> Vec<u8> {
    let lattice = |x: i64, y: i64, c: u64| {
        let mut k = (x as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (y as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F) ^ c.wrapping_mul(0x1656_67B1_9E37_79F9);
        k ^= k >> 33;
        k = k.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
        k ^= k >> 33;
        (k >> 11) as f64 / (1u64 << 53) as f64
    };
    let smooth = |x: f64, y: f64, c: u64| {
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
        let (x0, y0) = (x0 as i64, y0 as i64);
        let top = lattice(x0, y0, c) * (1.0 - sx) + lattice(x0 + 1, y0, c) * sx;
        let bottom = lattice(x0, y0 + 1, c) * (1.0 - sx) + lattice(x0 + 1, y0 + 1, c) * sx;
        top * (1.0 - sy) + bottom * sy
    };
    let mut out = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            for c in 0..3u64 {
                let (mut v, mut amp, mut freq, mut total) = (0.0, 1.0, 4.0 / w.max(h) as f64, 0.0);
                for _ in 0..8 {
                    v += amp * smooth(x as f64 * freq, y as f64 * freq, c);
                    total += amp;
                    amp *= 0.5;
                    freq *= 2.0;
                }
                out.push(((v / total).clamp(0.0, 1.0) * 255.0).round() as u8);
            }
            out.push(255);
        }
    }
    out
}

/// A high-frequency pattern: a one-texel checkerboard crossed with three-texel stripes.
fn pattern(w: u32, h: u32) -> Vec<u8> {
    (0..w * h)
        .flat_map(|i| {
            let (x, y) = (i % w, i / w);
            let c: u8 = if (x + y) % 2 == 0 { 230 } else { 20 };
            let s = if (x / 3) % 2 == 0 { 0 } else { 60 };
            [c, c.saturating_add(s), 255 - c, 255]
        })
        .collect()
}

/// Every level after 0, resized from level 0 with Lanczos-3 in linear light.
fn lanczos_chain(level0: &[u8], w: u32, h: u32) -> Vec<Vec<u8>> {
    let linear = decode(level0, Encoding::Srgb8);
    let img = image::Rgba32FImage::from_raw(w, h, linear).expect("level 0 size");
    (1..level_count(w, h))
        .map(|l| {
            let r = image::imageops::resize(&img, level_size(w, l), level_size(h, l), FilterType::Lanczos3);
            encode(r.as_raw(), Encoding::Srgb8)
        })
        .collect()
}

/// Levels 1.. of one method, and the time it took to make and upload them.
fn chain(ctx: &Context, method: &str, level0: &[u8], w: u32, h: u32) -> Result<(Vec<Vec<u8>>, Duration)> {
    let d = ctx.device();
    let t = Instant::now();
    let cpu = match method {
        "cpu-box" => Some(mips_cpu::chain(level0, w, h, Encoding::Srgb8, mips_cpu::box_reduce)),
        "cpu-lanczos3" => Some(lanczos_chain(level0, w, h)),
        _ => None,
    };
    let mut levels = vec![level0.to_vec()];
    let mipmaps = cpu.is_none();
    levels.extend(cpu.unwrap_or_default());
    let desc = TextureDesc { mipmaps, ..TextureDesc::d2(w, h, vk::Format::R8G8B8A8_SRGB, &levels) };
    let tex = Texture::upload(d, method, &desc)?;
    let elapsed = t.elapsed();
    let read = (1..tex.image.desc().mip_levels).map(|l| Readback::read(d, &tex.image, l, 0, 4)).collect::<std::result::Result<Vec<_>, _>>()?;
    Ok((read, elapsed))
}

fn to_rgb(bytes: &[u8], w: u32, h: u32) -> image::RgbImage {
    super::rgb(&Frame { width: w, height: h, rgba: bytes.to_vec() })
}

/// Runs the family.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let runs = if quick { 3 } else { 5 };
    let (pot, npot) = if quick { (64, [45, 27]) } else { (512, [300, 180]) };
    let images: Vec<(&str, u32, u32, Vec<u8>)> = vec![
        ("photo", pot, pot, photo(pot, pot)),
        ("photo", npot[0], npot[1], photo(npot[0], npot[1])),
        ("pattern", pot, pot, pattern(pot, pot)),
        ("pattern", npot[0], npot[1], pattern(npot[0], npot[1])),
    ];
    let mut raw = Vec::new();
    let mut baselines = Vec::new();
    for (name, w, h, level0) in &images {
        let (w, h) = (*w, *h);
        let linear = decode(level0, Encoding::Srgb8);
        let reference: Vec<Vec<u8>> = (1..level_count(w, h)).map(|l| encode(&exact_level(&linear, w, h, l), Encoding::Srgb8)).collect();
        let levels0 = [level0.clone()];
        Texture::upload(ctx.device(), "warm-up", &TextureDesc::d2(w, h, vk::Format::R8G8B8A8_SRGB, &levels0))?;
        let base = median_ms(
            (0..runs)
                .map(|_| {
                    let t = Instant::now();
                    Texture::upload(ctx.device(), "level 0", &TextureDesc::d2(w, h, vk::Format::R8G8B8A8_SRGB, &levels0)).map(|_| t.elapsed())
                })
                .collect::<std::result::Result<Vec<_>, _>>()?,
        );
        baselines.push(json!({ "image": name, "size": [w, h], "level0_upload_ms": base }));
        let mut level1 = Vec::new();
        for method in METHODS {
            // One untimed run first: lavapipe compiles its blit and copy code on first use.
            let (mut levels, _) = chain(ctx, method, level0, w, h)?;
            let mut times = Vec::new();
            for _ in 0..runs {
                let (l, t) = chain(ctx, method, level0, w, h)?;
                times.push(t);
                levels = l;
            }
            let ms = median_ms(times);
            let mut per_level = Vec::new();
            let (mut flips, mut rmses) = (Vec::new(), Vec::new());
            for (i, (got, want)) in levels.iter().zip(&reference).enumerate() {
                let l = i as u32 + 1;
                let (lw, lh) = (level_size(w, l), level_size(h, l));
                let (flip, rmse) = errors(&to_rgb(want, lw, lh), &to_rgb(got, lw, lh));
                let max = got.iter().zip(want).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
                per_level.push(json!({ "level": l, "size": [lw, lh], "flip": flip, "rmse": rmse, "max_diff_255": max }));
                // FLIP's filters need some pixels; tiny levels count in the RMSE only.
                if lw.min(lh) >= 8 {
                    flips.push(flip);
                }
                rmses.push(rmse);
            }
            let mean = |v: &[f64]| if v.is_empty() { 0.0 } else { v.iter().sum::<f64>() / v.len() as f64 };
            level1.push((method, levels.first().cloned().unwrap_or_default()));
            raw.push(Point {
                spread: Default::default(),
                method: method.into(),
                params: json!({ "image": name, "size": format!("{w}x{h}") }),
                time_ms: ms,
                ratio: ms / base.max(1e-6),
                flip: mean(&flips),
                rmse: mean(&rmses),
                extra: json!({ "levels": per_level }),
            });
            progress.step("mips", &format!("{method} {name} {w}x{h}"));
        }
        // Blit against CPU box at level 1: the number the tests hold to 1/255 for even sizes.
        let (blit, cpu) = (&level1[0].1, &level1[1].1);
        let max = blit.iter().zip(cpu).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
        if let Some(p) = raw.iter_mut().rev().find(|p| p.method == "blit") {
            p.extra["level1_max_diff_vs_cpu_box_255"] = json!(max);
            p.extra["even_size"] = json!(w % 2 == 0 && h % 2 == 0);
        }
    }

    // The receding plane drawn with each chain, trilinear, against the filters reference.
    let size = if quick { [192, 120] } else { [768, 480] };
    let base_scene = plane_scene(size, MinFilter::LinearMipmapLinear, 1.0, [0.0; 2]);
    let (reference, _) = plane_reference(&base_scene, [0.0; 2]);
    progress.step("mips", "plane reference");
    let reference = rgb(&reference);
    let renderer = Renderer::new(ctx, RenderOptions::default());
    let target = Target::new(ctx.device(), size[0], size[1], 1)?;
    let board = ashlar::model::checkerboard(64, 8, 8);
    let mut plane = Vec::new();
    for method in METHODS {
        let mut scene = base_scene.clone();
        if method != "blit" {
            let levels = match method {
                "cpu-box" => mips_cpu::chain(&board, 64, 64, Encoding::Srgb8, mips_cpu::box_reduce),
                _ => lanczos_chain(&board, 64, 64),
            };
            for m in &mut scene.objects[0].mesh.materials {
                m.units[0].texture.levels = levels
                    .iter()
                    .enumerate()
                    .map(|(i, rgba)| TextureSource::Texels { width: level_size(64, i as u32 + 1), height: level_size(64, i as u32 + 1), rgba: rgba.clone() })
                    .collect();
            }
        }
        let (frame, ms) = measure(&renderer, &target, &scene, if quick { 1 } else { 5 })?;
        let (flip, rmse) = errors(&reference, &rgb(&frame));
        plane.push(json!({ "method": method, "flip": flip, "rmse": rmse, "frame_ms": ms }));
        progress.step("mips", &format!("plane with {method}"));
    }
    Ok(Family {
        name: "mips".into(),
        title: "Mip chains against the exact area-weighted downsample".into(),
        note: format!(
            "Three ways to make a mip chain: vkCmdBlitImage level by level (LINEAR), the CPU box chain (each level the exact \
             average of the stored level above) and a CPU Lanczos-3 resize of level 0 to each level (image crate, in linear \
             light). Each is measured against the exact area-weighted downsample of level 0 to every level (f64 accumulation), \
             on a photo-like fractal-noise image and a one-texel pattern, at {pot}x{pot} and {}x{}; the y value is the mean \
             FLIP over levels of at least 8x8 (every level's FLIP, RMSE and max difference are in the JSON). Time is making and \
             uploading the whole chain, as a ratio to uploading level 0 alone. The receding plane drawn with each chain under \
             LINEAR_MIPMAP_LINEAR is compared with the filters reference in the JSON's `plane`.",
            npot[0], npot[1]
        ),
        reference: "exact area-weighted downsample of level 0 in f64".into(),
        baseline: "uploading level 0 alone".into(),
        device: ctx.adapter().name.clone(),
        quick,
        points: raw,
        measurements: json!({ "baselines": baselines, "plane": plane }),
        conclusions: Vec::new(),
    })
}
