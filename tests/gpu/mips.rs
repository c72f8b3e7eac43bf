//! Mip chains on lavapipe: every level read back and checked against CPU references, under
//! validation (synchronization validation included).

use crate::common;

use std::sync::Arc;

use ashlar::gpu::mips_cpu::{self, blit_linear, box_reduce, decode, level_count, level_size, Encoding};
use ashlar::gpu::Readback;
use ashlar::gpu::{MipPath, Texture, TextureDesc};
use ashlar::gpu::{vk, Context};
use ashlar::model::checkerboard;


fn upload(ctx: &Context, w: u32, h: u32, format: vk::Format, level0: Vec<u8>, force_cpu: bool) -> Arc<Texture> {
    let levels = [level0];
    let desc = TextureDesc { mipmaps: true, force_cpu_mips: force_cpu, ..TextureDesc::d2(w, h, format, &levels) };
    Texture::upload(ctx.device(), "test", &desc).unwrap()
}

/// Reads every level back (from the tracked SHADER_READ_ONLY; the image stays in TRANSFER_SRC).
fn read_levels(ctx: &Context, t: &Texture) -> Vec<Vec<u8>> {
    let d = ctx.device();
    let backs: Vec<Readback> = (0..t.image.desc().mip_levels).map(|l| Readback::level(d, &t.image, l, 4).unwrap()).collect();
    d.one_shot(|cmd| {
        for r in &backs {
            // SAFETY: a recording buffer of this device, waited for while `t` and `r` live.
            unsafe { r.record(d, cmd, &t.image) };
        }
        Ok(())
    })
    .unwrap();
    backs.iter().map(|r| r.bytes().unwrap()).collect()
}

fn max_diff(a: &[u8], b: &[u8]) -> u8 {
    a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

fn enc_of(format: vk::Format) -> Encoding {
    if format == vk::Format::R8G8B8A8_SRGB { Encoding::Srgb8 } else { Encoding::Unorm8 }
}

#[test]
fn checkerboard_texels_read_back_exactly() {
    let ctx = common::context(None);
    let texels = checkerboard(64, 8, 8);
    let levels = [texels.clone()];
    let desc = TextureDesc::d2(64, 64, vk::Format::R8G8B8A8_UNORM, &levels);
    let t = Texture::upload(ctx.device(), "checker", &desc).unwrap();
    assert_eq!(t.path, MipPath::None);
    let back = &read_levels(&ctx, &t)[0];
    // The seed's loop, texel by texel.
    for i in 0..64usize {
        for j in 0..64usize {
            let c = if (i / 8) % 2 != (j / 8) % 2 { 255 } else { 0 };
            assert_eq!(&back[4 * (i * 64 + j)..][..4], &[c, c, c, 255], "texel ({i}, {j})");
        }
    }
    common::finish(ctx);
}

#[test]
fn srgb_mips_filter_in_linear_light() {
    // A 1-texel black/white checkerboard: its first mip is ~sRGB 188, not 128.
    let ctx = common::context(None);
    let t = upload(&ctx, 2, 2, vk::Format::R8G8B8A8_SRGB, checkerboard(2, 2, 2), false);
    assert_eq!(t.path, MipPath::Blit);
    let l1 = &read_levels(&ctx, &t)[1];
    assert!((186..=190).contains(&l1[0]), "sRGB level 1 is {:?}", &l1[..4]);
    let t = upload(&ctx, 2, 2, vk::Format::R8G8B8A8_UNORM, checkerboard(2, 2, 2), false);
    let l1 = &read_levels(&ctx, &t)[1];
    assert!((126..=129).contains(&l1[0]), "UNORM level 1 is {:?}", &l1[..4]);
    common::finish(ctx);
}

#[test]
fn pot_levels_are_box_averages() {
    let ctx = common::context(None);
    for format in [vk::Format::R8G8B8A8_UNORM, vk::Format::R8G8B8A8_SRGB] {
        let (w, h) = (64, 32);
        let t = upload(&ctx, w, h, format, common::noise(w, h, 1), false);
        let levels = read_levels(&ctx, &t);
        assert_eq!(levels.len() as u32, level_count(w, h));
        let enc = enc_of(format);
        for l in 1..levels.len() as u32 {
            let above = decode(&levels[l as usize - 1], enc);
            let want = mips_cpu::encode(
                &box_reduce(&above, level_size(w, l - 1), level_size(h, l - 1), level_size(w, l), level_size(h, l)),
                enc,
            );
            let d = max_diff(&levels[l as usize], &want);
            assert!(d <= 1, "{format:?} level {l}: {d}/255 from the 2x2 box average");
        }
    }
    common::finish(ctx);
}

#[test]
fn npot_levels_match_the_specified_blit() {
    let ctx = common::context(None);
    for (w, h) in [(37, 23), (5, 3), (1, 100), (100, 1), (129, 64)] {
        for format in [vk::Format::R8G8B8A8_UNORM, vk::Format::R8G8B8A8_SRGB] {
            let t = upload(&ctx, w, h, format, common::noise(w, h, w * 7 + h), false);
            let levels = read_levels(&ctx, &t);
            let enc = enc_of(format);
            let mut worst_box = 0u8;
            for l in 1..levels.len() as u32 {
                let (pw, ph, dw, dh) = (level_size(w, l - 1), level_size(h, l - 1), level_size(w, l), level_size(h, l));
                let above = decode(&levels[l as usize - 1], enc);
                let blit = mips_cpu::encode(&blit_linear(&above, pw, ph, dw, dh), enc);
                let d = max_diff(&levels[l as usize], &blit);
                assert!(d <= 1, "{w}x{h} {format:?} level {l}: {d}/255 from the Vulkan blit definition");
                let boxed = mips_cpu::encode(&box_reduce(&above, pw, ph, dw, dh), enc);
                worst_box = worst_box.max(max_diff(&levels[l as usize], &boxed));
            }
            // Reported, not asserted: how far a blit chain is from a true area-weighted box.
            eprintln!("NPOT {w}x{h} {format:?}: max error against an area-weighted box filter {worst_box}/255");
        }
    }
    common::finish(ctx);
}

/// The brick texture of the examples, as a real image.
fn brick() -> (u32, u32, Vec<u8>) {
    let img = image::open(common::manifest_dir().join("examples/brick.gif")).unwrap().to_rgba8();
    (img.width(), img.height(), img.into_raw())
}

#[test]
fn forced_cpu_chain_matches_the_blit_chain_on_pot() {
    let ctx = common::context(None);
    let (bw, bh, brick) = brick();
    let inputs = [("brick", bw, bh, brick), ("checkerboard", 64, 64, checkerboard(64, 8, 8)), ("noise", 32, 32, common::noise(32, 32, 9))];
    for (name, w, h, data) in inputs {
        for format in [vk::Format::R8G8B8A8_UNORM, vk::Format::R8G8B8A8_SRGB] {
            let gpu = upload(&ctx, w, h, format, data.clone(), false);
            let cpu = upload(&ctx, w, h, format, data.clone(), true);
            assert_eq!((gpu.path, cpu.path), (MipPath::Blit, MipPath::Cpu));
            let (gl, cl) = (read_levels(&ctx, &gpu), read_levels(&ctx, &cpu));
            // One step from the same level 0: the two filters agree within 1/255.
            let first = max_diff(&gl[1], &cl[1]);
            assert!(first <= 1, "{name} {format:?}: level 1 differs by {first}/255");
            let drift: Vec<String> = gl
                .iter()
                .zip(&cl)
                .map(|(a, b)| {
                    let mean = a.iter().zip(b).map(|(x, y)| *x as f64 - *y as f64).sum::<f64>() / a.len() as f64;
                    format!("{}/{mean:+.2}", max_diff(a, b))
                })
                .collect();
            // Reported: lavapipe's blit rounds each of its two lerps half-up, so every level
            // sits ~+0.25/255 above the exact box average, and the chain drifts by that much a
            // level. Bounded here so that a worse drift is caught.
            eprintln!("{name} {format:?}: CPU vs blit chain, max/mean (blit - cpu) per level: {}", drift.join(" "));
            let worst = gl.iter().zip(&cl).map(|(a, b)| max_diff(a, b)).max().unwrap();
            assert!(worst <= 3, "{name} {format:?}: chains drift apart by {worst}/255");
        }
    }
    common::finish(ctx);
}

#[test]
fn float_images_load_as_float_and_blit() {
    use ashlar::asset::image::{load, Texels};
    let img = load(&common::asset("hdri/city.exr"), 16384).unwrap();
    let Texels::Rgba32F(data) = &img.texels else { panic!("EXR must decode to f32") };
    assert!(data.iter().any(|&v| v > 1.0), "HDR values above 1 survive");
    let ctx = common::context(None);
    let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
    let levels = [bytes.clone()];
    let desc = TextureDesc { mipmaps: true, ..TextureDesc::d2(img.width, img.height, vk::Format::R32G32B32A32_SFLOAT, &levels) };
    let t = Texture::upload(ctx.device(), "hdr", &desc).unwrap();
    assert_eq!(t.path, MipPath::Blit);
    let d = ctx.device();
    let r = Readback::level(d, &t.image, 0, 16).unwrap();
    d.one_shot(|cmd| {
        // SAFETY: a recording buffer of this device, waited for while `t` and `r` live.
        unsafe { r.record(d, cmd, &t.image) };
        Ok(())
    })
    .unwrap();
    assert_eq!(r.bytes().unwrap(), bytes, "level 0 round-trips exactly");
    common::finish(ctx);
}
