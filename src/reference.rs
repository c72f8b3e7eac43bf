//! Independent references the charts measure against, computed on the CPU in f64 and never
//! by the method under test:
//! - the receding checkerboard plane, each pixel the area average of the exact checks over
//!   its footprint (32×32 jittered stratified samples, exact texel lookup);
//! - the exact area-weighted downsample of a texture to any mip level, from level 0;
//! - a box-downsampled supersampled frame, for MSAA.
//!
//! Hand-written: no crate renders a textured plane exactly enough to rank filters by.
//!
//! Behind the `reference` feature (off by default): `ashlar chart` and the stability tests
//! share these, and an engine has no use for them.

use glam::{DMat4, DVec3, DVec4};

use crate::color::{linear_to_srgb, srgb_to_linear};
use crate::model::{
    primitives, Camera, CameraSpec, MagFilter, MinFilter, Object, Output, SamplerDesc, Scene, Texture, TextureSource, TextureUnit, DEFAULT_AMBIENT,
};
use crate::render::Frame;

/// The plane scene's background.
const BACKGROUND: [f32; 3] = [0.5, 0.6, 0.8];

/// The receding plane of `examples/receding-plane.toml`: a 20×20 plane at y = 0 with UVs 0..1
/// corner to corner, scaled by `uv_scale` and offset, showing the seed's 64² 8×8
/// checkerboard with repeat wrapping, unlit, over `background`.
#[derive(Clone, Copy, Debug)]
pub struct PlaneView {
    /// The camera the render used (after framing and near/far).
    pub camera: Camera,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// uv' = uv * scale + offset.
    pub uv_scale: f64,
    /// Added after scaling.
    pub uv_offset: [f64; 2],
    /// Linear RGB where no plane is hit.
    pub background: [f64; 3],
    /// Samples per pixel side (32 for the charts).
    pub samples: u32,
}

/// The seed's checkerboard (64², 8×8 patches) at texture coordinates `(u, v)`, repeat-wrapped:
/// 1.0 white, 0.0 black. Row i of the texture is v, column j is u, as uploaded.
fn checker(u: f64, v: f64) -> f64 {
    let (fu, fv) = (u - u.floor(), v - v.floor());
    let (i, j) = (((fv * 64.0) as u32).min(63), ((fu * 64.0) as u32).min(63));
    if (i / 8) % 2 != (j / 8) % 2 {
        1.0
    } else {
        0.0
    }
}

/// A deterministic jitter in [0, 1) for sample `k` of pixel `p` (a 64-bit mix, not a PRNG
/// stream, so every pixel is independent of the order it is computed in).
fn jitter(p: u64, k: u64) -> (f64, f64) {
    let mut x = p.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ k.wrapping_mul(0xD1B5_4A32_D192_ED03);
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    ((x >> 40) as f64 / (1u64 << 24) as f64, ((x >> 16) & 0xFF_FFFF) as f64 / (1u64 << 24) as f64)
}

impl PlaneView {
    /// The reference frame, sRGB-encoded like ashlar's renders.
    pub fn render(&self) -> Frame {
        let aspect = self.width as f64 / self.height as f64;
        let c = &self.camera;
        let d = |v: glam::Vec3| DVec3::new(v.x as f64, v.y as f64, v.z as f64);
        let view = DMat4::look_at_rh(d(c.eye), d(c.target), d(c.up));
        let mut proj = DMat4::perspective_rh((c.fov_y as f64).to_radians(), aspect, c.near as f64, c.far as f64);
        proj.y_axis.y = -proj.y_axis.y;
        let inv = (proj * view).inverse();
        let eye = d(c.eye);
        let (w, h, n) = (self.width as usize, self.height as usize, self.samples.max(1) as u64);
        let mut rgba = vec![0u8; w * h * 4];
        let rows: Vec<(usize, &mut [u8])> = rgba.chunks_mut(w * 4).enumerate().collect();
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).max(1);
        let per = rows.len().div_ceil(threads).max(1);
        let mut rows = rows;
        std::thread::scope(|s| {
            while !rows.is_empty() {
                let chunk: Vec<(usize, &mut [u8])> = rows.drain(..per.min(rows.len())).collect();
                s.spawn(move || {
                    for (y, row) in chunk {
                        for x in 0..w {
                            let mut acc = [0.0f64; 3];
                            for k in 0..n * n {
                                let (jx, jy) = jitter((y * w + x) as u64, k);
                                let sx = x as f64 + ((k % n) as f64 + jx) / n as f64;
                                let sy = y as f64 + ((k / n) as f64 + jy) / n as f64;
                                let ndc = DVec4::new(sx / w as f64 * 2.0 - 1.0, sy / h as f64 * 2.0 - 1.0, 1.0, 1.0);
                                let far = inv * ndc;
                                let dir = (far.truncate() / far.w - eye).normalize();
                                let c = self.shade(eye, dir);
                                for i in 0..3 {
                                    acc[i] += c[i];
                                }
                            }
                            for i in 0..3 {
                                let v = acc[i] / (n * n) as f64;
                                row[x * 4 + i] = (linear_to_srgb(v as f32).clamp(0.0, 1.0) * 255.0).round() as u8;
                            }
                            row[x * 4 + 3] = 255;
                        }
                    }
                });
            }
        });
        Frame { width: self.width, height: self.height, rgba }
    }

    /// Linear colour along one ray: the checks where it meets the plane, else the background.
    fn shade(&self, eye: DVec3, dir: DVec3) -> [f64; 3] {
        if dir.y.abs() < 1e-15 {
            return self.background;
        }
        let t = -eye.y / dir.y;
        if t <= 0.0 {
            return self.background;
        }
        let p = eye + dir * t;
        if p.x.abs() > 10.0 || p.z.abs() > 10.0 {
            return self.background;
        }
        // The plane's UVs: (-10, 10) → (0, 0), (10, 10) → (1, 0), (10, -10) → (1, 1).
        let u = (p.x + 10.0) / 20.0 * self.uv_scale + self.uv_offset[0];
        let v = (10.0 - p.z) / 20.0 * self.uv_scale + self.uv_offset[1];
        [checker(u, v); 3]
    }

    /// The framebuffer row of the plane's far edge (z = −10): where the far field starts.
    pub fn far_edge_row(&self) -> u32 {
        let aspect = self.width as f32 / self.height as f32;
        let clip = self.camera.view_proj(aspect) * glam::Vec4::new(0.0, 0.0, -10.0, 1.0);
        let ndc_y = (clip.y / clip.w) as f64;
        (((ndc_y + 1.0) * 0.5 * self.height as f64).floor().max(0.0) as u32).min(self.height - 1)
    }
}

/// Each texel of level `level` as the exact area-weighted average of level 0 (linear RGBA f32,
/// `w`×`h`), accumulated in f64: the reference every chain is measured against.
pub fn exact_level(level0: &[f32], w: u32, h: u32, level: u32) -> Vec<f32> {
    let (dw, dh) = ((w >> level).max(1), (h >> level).max(1));
    crate::gpu::mips_cpu::box_reduce(level0, w, h, dw, dh)
}

/// `frame` (sRGB, `factor`× the size) box-averaged in linear light down by `factor`, with the
/// mask of pixels whose samples were not all equal (the edges).
pub fn downsample(frame: &Frame, factor: u32) -> (Frame, Vec<bool>) {
    let (w, h) = (frame.width / factor, frame.height / factor);
    let mut rgba = vec![0u8; (w * h * 4) as usize];
    let mut edges = vec![false; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0.0f64; 3];
            let first = ((y * factor * frame.width + x * factor) * 4) as usize;
            let mut uniform = true;
            for sy in 0..factor {
                for sx in 0..factor {
                    let at = (((y * factor + sy) * frame.width + x * factor + sx) * 4) as usize;
                    for c in 0..3 {
                        acc[c] += srgb_to_linear(frame.rgba[at + c] as f32 / 255.0) as f64;
                    }
                    uniform &= frame.rgba[at..at + 3] == frame.rgba[first..first + 3];
                }
            }
            let o = ((y * w + x) * 4) as usize;
            for c in 0..3 {
                let v = acc[c] / (factor * factor) as f64;
                rgba[o + c] = (linear_to_srgb(v as f32).clamp(0.0, 1.0) * 255.0).round() as u8;
            }
            rgba[o + 3] = 255;
            edges[(y * w + x) as usize] = !uniform;
        }
    }
    (Frame { width: w, height: h, rgba }, edges)
}

/// `examples/receding-plane.toml`, built in code so the chart needs no file: the 20×20 plane,
/// the seed's 64² 8×8 checkerboard at 16× repeat, unlit, from (0, 0.6, 9.5).
pub fn plane_scene(size: [u32; 2], min: MinFilter, anisotropy: f32, uv_offset: [f32; 2]) -> Scene {
    let mut mesh = primitives::plane();
    let mut unit = TextureUnit::new(Texture::new(TextureSource::Checkerboard { size: 64, rows: 8, cols: 8 }));
    unit.sampler = SamplerDesc { mag: MagFilter::Linear, min, anisotropy, ..Default::default() };
    unit.uv_scale = [16.0, 16.0];
    unit.uv_offset = uv_offset;
    for m in &mut mesh.materials {
        m.units = vec![unit.clone()];
        m.unlit = true;
    }
    Scene {
        output: Output { size, samples: 1, background: BACKGROUND },
        ambient: DEFAULT_AMBIENT,
        camera: Some(CameraSpec { eye: glam::Vec3::new(0.0, 0.6, 9.5), target: glam::Vec3::ZERO, up: glam::Vec3::Y, fov_y: 45.0 }),
        lights: Vec::new(),
        objects: vec![Object::new("plane".into(), mesh)],
        environment: None,
        framing: Default::default(),
    }
}

/// The CPU reference of a plane scene.
pub fn plane_reference(scene: &Scene, uv_offset: [f32; 2]) -> (Frame, PlaneView) {
    let [w, h] = scene.output.size;
    let view = PlaneView {
        camera: scene.camera_for(w as f32 / h as f32),
        width: w,
        height: h,
        uv_scale: 16.0,
        uv_offset: uv_offset.map(f64::from),
        background: BACKGROUND.map(f64::from),
        samples: 32,
    };
    (view.render(), view)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checker_matches_the_seed_loop() {
        let t = crate::model::checkerboard(64, 8, 8);
        for (i, j) in [(0u32, 0u32), (0, 8), (8, 8), (63, 1), (17, 40)] {
            let want = if t[((i * 64 + j) * 4) as usize] == 255 { 1.0 } else { 0.0 };
            let (u, v) = ((j as f64 + 0.5) / 64.0, (i as f64 + 0.5) / 64.0);
            assert_eq!(checker(u, v), want, "texel ({i}, {j})");
            assert_eq!(checker(u + 3.0, v - 2.0), want, "repeat wrapping");
        }
    }

    #[test]
    fn downsample_marks_edges_only() {
        // 2x2 pixels of 2x2 samples: the left column uniform, the right one split.
        let px = |v: u8| [v, v, v, 255];
        let rows = [[px(0), px(0), px(0), px(255)], [px(0), px(0), px(255), px(255)], [px(9), px(9), px(9), px(9)], [px(9), px(9), px(9), px(9)]];
        let rgba: Vec<u8> = rows.iter().flatten().flatten().copied().collect();
        let (f, edges) = downsample(&Frame { width: 4, height: 4, rgba }, 2);
        assert_eq!(edges, [false, true, false, false]);
        assert_eq!(f.rgba[0], 0);
        assert!((220..=230).contains(&f.rgba[4]), "three of four samples white: {}", f.rgba[4]);
    }
}
