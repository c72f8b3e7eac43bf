//! Images of every shape: a 6-layer cube, a 2D array and a 3D image made, filled, mipmapped
//! (blits and the CPU chain) and read back layer by layer, under validation.

use crate::common;

use std::sync::Arc;

use ashlar::gpu::mips_cpu::{self, box_reduce3, decode, Encoding};
use ashlar::gpu::Readback;
use ashlar::gpu::{MipPath, Texture, TextureDesc};
use ashlar::gpu::{vk, Context, ImageKind};


fn upload(ctx: &Context, kind: ImageKind, w: u32, h: u32, n: u32, level0: &[u8], mipmaps: bool, cpu: bool) -> Arc<Texture> {
    let levels = [level0.to_vec()];
    let desc = TextureDesc {
        kind,
        width: w,
        height: h,
        depth_or_layers: n,
        format: vk::Format::R8G8B8A8_UNORM,
        levels: &levels,
        mipmaps,
        force_cpu_mips: cpu,
    };
    Texture::upload(ctx.device(), "shape test", &desc).unwrap()
}

/// Every (level, layer) read back in one submit: bytes[level][layer].
fn read_all(ctx: &Context, t: &Texture) -> Vec<Vec<Vec<u8>>> {
    let d = ctx.device();
    let desc = *t.image.desc();
    let backs: Vec<Vec<Readback>> = (0..desc.mip_levels)
        .map(|l| (0..desc.layers).map(|layer| Readback::layer(d, &t.image, l, layer, 4).unwrap()).collect())
        .collect();
    d.one_shot(|cmd| {
        for r in backs.iter().flatten() {
            // SAFETY: a recording buffer of this device, waited for while `t` and `r` live.
            unsafe { r.record(d, cmd, &t.image) };
        }
        Ok(())
    })
    .unwrap();
    backs.iter().map(|level| level.iter().map(|r| r.bytes().unwrap()).collect()).collect()
}

fn max_diff(a: &[u8], b: &[u8]) -> u8 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0)
}

#[test]
fn cube_faces_upload_mipmap_and_read_back_face_by_face() {
    let ctx = common::context(None);
    let size = 16u32;
    let faces: Vec<Vec<u8>> = (0..6).map(|f| common::noise(size, size, 10 + f)).collect();
    let level0 = faces.concat();
    for cpu in [false, true] {
        let t = upload(&ctx, ImageKind::Cube, size, size, 6, &level0, true, cpu);
        let desc = t.image.desc();
        assert_eq!((desc.layers, desc.mip_levels), (6, 5));
        assert_eq!(desc.view_type(), vk::ImageViewType::CUBE);
        assert_eq!(t.path, if cpu { MipPath::Cpu } else { MipPath::Blit });
        let back = read_all(&ctx, &t);
        for f in 0..6 {
            assert_eq!(back[0][f as usize], faces[f as usize], "face {f} level 0 round-trips exactly (cpu: {cpu})");
            // Level 1 of a POT face is the 2x2 box of level 0, within the blit chain's 1/255.
            let want = mips_cpu::chain(&faces[f as usize], size, size, Encoding::Unorm8, mips_cpu::box_reduce);
            assert!(max_diff(&back[1][f as usize], &want[0]) <= 1, "face {f} level 1 (cpu: {cpu})");
            // Faces stay apart: no level of face f looks like face f+1's.
            let other = mips_cpu::chain(&faces[(f as usize + 1) % 6], size, size, Encoding::Unorm8, mips_cpu::box_reduce);
            assert!(max_diff(&back[1][f as usize], &other[0]) > 8, "face {f} mixed with its neighbour");
        }
    }
    common::finish(ctx);
}

#[test]
fn array_layers_are_mipmapped_in_one_blit_each_level() {
    let ctx = common::context(None);
    let (w, h, layers) = (12u32, 5u32, 3u32);
    let data: Vec<Vec<u8>> = (0..layers).map(|l| common::noise(w, h, 40 + l)).collect();
    let t = upload(&ctx, ImageKind::D2Array, w, h, layers, &data.concat(), true, false);
    assert_eq!(t.image.desc().view_type(), vk::ImageViewType::TYPE_2D_ARRAY);
    let back = read_all(&ctx, &t);
    assert_eq!(back.len(), 4, "12x5 has levels 12x5, 6x2, 3x1, 1x1");
    for l in 0..layers as usize {
        assert_eq!(back[0][l], data[l]);
        // NPOT: the blit chain is the spec's LINEAR blit, level by level.
        let want = mips_cpu::chain(&data[l], w, h, Encoding::Unorm8, mips_cpu::blit_linear);
        for level in 1..4 {
            assert!(max_diff(&back[level][l], &want[level - 1]) <= 1, "layer {l} level {level}");
        }
    }
    common::finish(ctx);
}

#[test]
fn volume_levels_halve_depth_too() {
    let ctx = common::context(None);
    let (w, h, d) = (8u32, 8u32, 4u32);
    let level0 = common::noise(w * h, d, 77);
    for cpu in [false, true] {
        let t = upload(&ctx, ImageKind::D3, w, h, d, &level0, true, cpu);
        let desc = *t.image.desc();
        assert_eq!((desc.mip_levels, desc.layers), (4, 1));
        assert_eq!(desc.level_extent(2), vk::Extent3D { width: 2, height: 2, depth: 1 });
        let back = read_all(&ctx, &t);
        assert_eq!(back[0][0], level0, "the whole volume round-trips (cpu: {cpu})");
        // Halving in x, y and z is the 2x2x2 box; each level from the stored one above.
        let mut above = decode(&level0, Encoding::Unorm8);
        for l in 1..desc.mip_levels {
            let (s, e) = (desc.level_extent(l - 1), desc.level_extent(l));
            let want = mips_cpu::encode(&box_reduce3(&above, [s.width, s.height, s.depth], [e.width, e.height, e.depth]), Encoding::Unorm8);
            let got = &back[l as usize][0];
            assert_eq!(got.len(), (e.width * e.height * e.depth * 4) as usize);
            assert!(max_diff(got, &want) <= 1, "level {l} (cpu: {cpu}) off by {}", max_diff(got, &want));
            above = decode(got, Encoding::Unorm8);
        }
    }
    common::finish(ctx);
}

#[test]
fn shapes_vulkan_forbids_are_refused() {
    let ctx = common::context(None);
    let levels = [vec![0u8; 4 * 4 * 2 * 6]];
    let desc = TextureDesc { kind: ImageKind::Cube, width: 4, height: 2, depth_or_layers: 6, ..TextureDesc::d2(4, 2, vk::Format::R8G8B8A8_UNORM, &levels) };
    let e = Texture::upload(ctx.device(), "bad cube", &desc).err().expect("a non-square cube is refused").to_string();
    assert!(e.contains("square"), "{e}");
    let short = [vec![0u8; 4 * 4 * 4 * 5]];
    let desc = TextureDesc { kind: ImageKind::Cube, width: 4, height: 4, depth_or_layers: 6, ..TextureDesc::d2(4, 4, vk::Format::R8G8B8A8_UNORM, &short) };
    let e = Texture::upload(ctx.device(), "five faces", &desc).err().expect("five faces of bytes are refused").to_string();
    assert!(e.contains("level 0 has"), "{e}");
    common::finish(ctx);
}
