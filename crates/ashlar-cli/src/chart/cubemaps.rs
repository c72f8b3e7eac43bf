//! The `cubemaps` family: a mirror sphere in `courtyard.exr` against a CPU ray-traced
//! reference, sweeping the cube's face size, GPU against CPU conversion and the sphere mesh's
//! tessellation; and, seen from inside, the cube map drawn as a skybox against a unit cube
//! textured with the horizontal-cross atlas of the same faces.
//!
//! The references never touch ashlar's cube conversion: each pixel is the mean of 4×4
//! sub-pixel rays in f64 that meet the analytic unit sphere (or, from inside, go straight out),
//! reflect about the exact normal and read the decoded equirectangular image bilinearly at
//! [`equirect_uv`] of the ray, scaled by the same exposure, averaged in linear light and then
//! sRGB-encoded like a render.

use std::sync::Arc;
use std::time::Instant;

use glam::{DMat4, DVec3, DVec4, Vec3};
use image::RgbImage;
use serde_json::json;

use super::filters::measure;
use super::{median_ms, rgb, Family, Point, Progress};
use ashlar::asset::image::{TexelImage, Texels};
use ashlar::color::{linear_to_srgb, srgb_to_linear};
use ashlar::gpu::{format_supports, vk, Context};
use ashlar::model::cubemap::{direction, equirect_uv, face_of, faces_to_cross, RgbaF32, FACES};
use ashlar::model::{
    primitives, Camera, CameraSpec, DrawRange, EnvMode, Environment, EnvironmentImage, EnvironmentSource, GroupRange, Material, Mesh, Object,
    ObjectEnvironment, Output, Scene, Texture, TextureSource, TextureUnit, DEFAULT_AMBIENT,
};
use ashlar::render::{CubeReadback, CubeMade, CubeOptions, Frame, RenderOptions, Renderer, Target};
use crate::{Error, Result};

/// In stops. courtyard.exr's sky reaches a few units; at −1 it stays mostly below 1 so the
/// 8-bit sRGB target clips little (the clipped share of the masked reference is in the JSON).
const EXPOSURE: f32 = -2.0;
/// Linear clear colour; the sphere's measure never includes it (see `masked_errors`).
const BACKGROUND: [f32; 3] = [0.2, 0.2, 0.2];
/// The mirror sphere's camera: the unit sphere fills about 0.8 of the image's height.
const SPHERE_EYE: Vec3 = Vec3::new(0.0, 0.3, 3.2);
const SPHERE_FOV: f32 = 42.0;
/// The inside view looks at the +X/+Y/−Z corner, so three face borders cross the image.
const INSIDE_TARGET: Vec3 = Vec3::new(1.0, 0.6, -1.0);
const TESSELLATIONS: [(u32, u32); 4] = [(12, 6), (24, 12), (48, 24), (96, 48)];
/// Horizontal-cross cells (column, row) of the faces in layer order: issue 10, section 2.
const CROSS_CELLS: [(u32, u32); 6] = [(2, 1), (0, 1), (1, 0), (1, 2), (1, 1), (3, 1)];

struct Sizes {
    image: u32,
    gpu: &'static [u32],
    cpu: &'static [u32],
    /// Face size of the tessellation and inside-view series.
    fixed: u32,
    runs: usize,
    frames: usize,
}

fn sizes(quick: bool) -> Sizes {
    match quick {
        true => Sizes { image: 256, gpu: &[64, 128, 256], cpu: &[64, 128], fixed: 128, runs: 1, frames: 3 },
        false => Sizes { image: 256, gpu: &[64, 128, 256, 512, 1024, 2048], cpu: &[64, 128, 256, 512], fixed: 512, runs: 3, frames: 5 },
    }
}

/// Progress steps: two references, every point, and the baseline measured again, a sweep;
/// then the glossy series.
pub fn steps(quick: bool) -> u64 {
    let s = sizes(quick);
    (2 + s.gpu.len() + s.cpu.len() + TESSELLATIONS.len() + 2 + 1) as u64 * super::timing::sweeps(quick) as u64 + super::glossy::steps(quick)
}

/// The equirectangular source in linear light (8-bit sources linearised), for the reference.
struct Source {
    w: usize,
    h: usize,
    rgb: Vec<[f32; 3]>,
    scale: f64,
}

impl Source {
    fn new(env: &Environment) -> Result<Self> {
        let Some(EnvironmentImage::Equirect { image, hdr }) = env.image.as_deref() else {
            return Err(Error::Usage("the cubemaps chart needs a decoded equirectangular source".into()));
        };
        let lin = |v: f32| if *hdr { v } else { srgb_to_linear(v) };
        let rgb = image.texels.chunks_exact(4).map(|t| [lin(t[0]), lin(t[1]), lin(t[2])]).collect();
        Ok(Self { w: image.width as usize, h: image.height as usize, rgb, scale: env.exposure_scale() as f64 })
    }

    /// Bilinear at the direction's (u, v): longitude wraps, latitude clamps to the edge rows.
    fn at(&self, d: DVec3) -> [f64; 3] {
        let (u, v) = equirect_uv(d);
        let x = (u - u.floor()) * self.w as f64 - 0.5;
        let y = v * self.h as f64 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let mut out = [0.0; 3];
        for (dx, dy, wgt) in [(0, 0, (1.0 - fx) * (1.0 - fy)), (1, 0, fx * (1.0 - fy)), (0, 1, (1.0 - fx) * fy), (1, 1, fx * fy)] {
            let col = (x0 as i64 + dx).rem_euclid(self.w as i64) as usize;
            let row = (y0 as i64 + dy).clamp(0, self.h as i64 - 1) as usize;
            let p = self.rgb[row * self.w + col];
            for c in 0..3 {
                out[c] += wgt * p[c] as f64 * self.scale;
            }
        }
        out
    }
}

/// A camera's view rays in f64, as the rasteriser maps framebuffer positions (see `PlaneView`).
pub(super) struct Rays {
    inv: DMat4,
    eye: DVec3,
    size: f64,
}

impl Rays {
    pub(super) fn new(c: &Camera, size: u32) -> Self {
        let d = |v: Vec3| v.as_dvec3();
        let view = DMat4::look_at_rh(d(c.eye), d(c.target), d(c.up));
        let mut proj = DMat4::perspective_rh((c.fov_y as f64).to_radians(), 1.0, c.near as f64, c.far as f64);
        proj.y_axis.y = -proj.y_axis.y;
        Self { inv: (proj * view).inverse(), eye: d(c.eye), size: size as f64 }
    }

    /// The eye.
    pub(super) fn eye(&self) -> DVec3 {
        self.eye
    }

    /// The unit ray through framebuffer position (sx, sy), pixels from the top left.
    pub(super) fn at(&self, sx: f64, sy: f64) -> DVec3 {
        let far = self.inv * DVec4::new(sx / self.size * 2.0 - 1.0, sy / self.size * 2.0 - 1.0, 1.0, 1.0);
        (far.truncate() / far.w - self.eye).normalize()
    }

    /// The 4×4 sub-pixel rays of pixel (x, y), at the centres of a regular grid.
    fn sub(&self, x: usize, y: usize) -> impl Iterator<Item = DVec3> + '_ {
        (0..16).map(move |k| self.at(x as f64 + ((k % 4) as f64 + 0.5) / 4.0, y as f64 + ((k / 4) as f64 + 0.5) / 4.0))
    }
}

/// The reference frame: each pixel the linear mean of `shade` over its 16 sub-rays (the
/// background where it returns `None`), sRGB-encoded; and how many sub-rays `shade` covered.
pub(super) fn supersample(rays: &Rays, background: [f64; 3], shade: &(dyn Fn(DVec3, DVec3) -> Option<[f64; 3]> + Sync)) -> (Frame, Vec<u8>) {
    let n = rays.size as usize;
    let mut rgba = vec![0u8; n * n * 4];
    let mut covered = vec![0u8; n * n];
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
    let per = n.div_ceil(threads).max(1);
    std::thread::scope(|s| {
        for (band, (px, cov)) in rgba.chunks_mut(per * n * 4).zip(covered.chunks_mut(per * n)).enumerate() {
            s.spawn(move || {
                for (i, (p, c)) in px.chunks_exact_mut(4).zip(cov.iter_mut()).enumerate() {
                    let (x, y) = (i % n, band * per + i / n);
                    let mut acc = [0.0f64; 3];
                    for d in rays.sub(x, y) {
                        let v = shade(rays.eye, d).inspect(|_| *c += 1).unwrap_or(background);
                        (0..3).for_each(|k| acc[k] += v[k]);
                    }
                    for k in 0..3 {
                        p[k] = (linear_to_srgb((acc[k] / 16.0) as f32).clamp(0.0, 1.0) * 255.0).round() as u8;
                    }
                    p[3] = 255;
                }
            });
        }
    });
    (Frame { width: n as u32, height: n as u32, rgba }, covered)
}

/// Where a ray from `eye` first meets the unit sphere at the origin.
pub(super) fn hit_sphere(eye: DVec3, d: DVec3) -> Option<DVec3> {
    let b = eye.dot(d);
    let disc = b * b - (eye.length_squared() - 1.0);
    (disc >= 0.0 && -b - disc.sqrt() > 0.0).then(|| eye + d * (-b - disc.sqrt()))
}

/// Pixels all of whose sub-rays met the sphere, shrunk by a pixel: the silhouette, where the
/// mesh's polygon and the analytic circle differ by construction, is left out.
pub(super) fn interior(covered: &[u8], n: usize) -> Vec<bool> {
    let full = |x: i64, y: i64| x >= 0 && y >= 0 && (x as usize) < n && (y as usize) < n && covered[y as usize * n + x as usize] == 16;
    (0..n * n).map(|i| (-1..=1).all(|dy| (-1..=1).all(|dx| full((i % n) as i64 + dx, (i / n) as i64 + dy)))).collect()
}

/// Pixels whose sub-rays select more than one cube face, grown by two pixels (a filter
/// footprint at the level a 90° view of these faces samples): the face borders.
fn borders(rays: &Rays) -> Vec<bool> {
    let n = rays.size as usize;
    let split: Vec<bool> = (0..n * n)
        .map(|i| {
            let mut faces = rays.sub(i % n, i / n).map(|d| face_of(d).0);
            let first = faces.next();
            faces.any(|f| Some(f) != first)
        })
        .collect();
    let near = |x: usize, y: usize| (-2i64..=2).any(|dy| (-2i64..=2).any(|dx| {
        let (a, b) = (x as i64 + dx, y as i64 + dy);
        a >= 0 && b >= 0 && (a as usize) < n && (b as usize) < n && split[b as usize * n + a as usize]
    }));
    (0..n * n).map(|i| near(i % n, i / n)).collect()
}

/// FLIP mean and RMSE (8-bit sRGB, 0..1) over the masked pixels. Outside the mask the
/// reference is replaced by the render, so FLIP's spatial filters carry no difference from
/// there (the silhouette) into the masked pixels.
pub(super) fn masked_errors(reference: &RgbImage, actual: &RgbImage, mask: &[bool]) -> (f64, f64) {
    let mut r = reference.clone();
    for ((p, a), &m) in r.pixels_mut().zip(actual.pixels()).zip(mask) {
        if !m {
            *p = *a;
        }
    }
    let (w, h) = r.dimensions();
    let map = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, r.as_raw()),
        nv_flip::FlipImageRgb8::with_data(w, h, actual.as_raw()),
        ashlar_diff::defaults::PPD,
    )
    .to_vec();
    let (mut flip, mut se, mut n) = (0.0f64, 0.0f64, 0usize);
    for ((e, (p, a)), &m) in map.iter().zip(r.pixels().zip(actual.pixels())).zip(mask) {
        if m {
            flip += *e as f64;
            se += (0..3).map(|c| ((p[c] as f64 - a[c] as f64) / 255.0).powi(2)).sum::<f64>();
            n += 1;
        }
    }
    if n == 0 {
        return (0.0, 0.0);
    }
    (flip / n as f64, (se / (3 * n) as f64).sqrt())
}

fn camera(eye: Vec3, target: Vec3, fov_y: f32) -> CameraSpec {
    CameraSpec { eye, target, up: Vec3::Y, fov_y }
}

fn scene(size: u32, camera: CameraSpec, objects: Vec<Object>, environment: Option<Environment>) -> Scene {
    Scene { output: Output { size: [size, size], samples: 1, background: BACKGROUND }, ambient: DEFAULT_AMBIENT, camera: Some(camera), lights: Vec::new(), objects, environment, framing: Default::default() }
}

/// The mirror sphere of `mesh` in `env` at face size `face`, skybox off.
fn sphere_scene(size: u32, mesh: Mesh, env: &Environment, face: u32) -> Scene {
    let mut o = Object::new("sphere".into(), mesh);
    o.environment = Some(ObjectEnvironment::new(EnvMode::Reflect));
    let env = Environment { size: Some(face), skybox: false, ..env.clone() };
    scene(size, camera(SPHERE_EYE, Vec3::ZERO, SPHERE_FOV), vec![o], Some(env))
}

/// The unit cube seen from inside, each face a quad whose corners are the face's corner
/// directions and whose UVs are its cell of the horizontal cross: texel (s, t) of face F sits
/// at `direction(F, s, t)`, exactly as the cube map has it.
fn atlas_cube(cross: TexelImage) -> Mesh {
    let (mut positions, mut uvs, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for (face, (col, row)) in FACES.into_iter().zip(CROSS_CELLS) {
        let base = positions.len() as u32;
        for (s, t) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
            positions.push(direction(face, s, t).as_vec3().to_array());
            uvs.push([(col as f32 + s as f32) / 4.0, (row as f32 + t as f32) / 3.0]);
        }
        indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    let mut material = Material::white();
    material.unlit = true;
    // Rows from v = 0 and no flip: the cross's top row is v = 0, as its cells' UVs assume.
    let texture = Texture { flip_y: false, ..Texture::new(TextureSource::Image { path: "atlas".into(), image: Arc::new(cross) }) };
    material.units = vec![TextureUnit::new(texture)]; // LINEAR_MIPMAP_LINEAR, repeat
    let count = indices.len() as u32;
    Mesh {
        normals: positions.iter().map(|p| Vec3::from(*p).normalize().to_array()).collect(),
        positions,
        normals_from_file: true,
        texcoords: Some(uvs),
        indices,
        ranges: vec![DrawRange { first: 0, count, material: 0 }],
        groups: vec![GroupRange { object: "atlas".into(), group: String::new(), material: 0, first: 0, count: count / 3 }],
        materials: vec![material],
    }
}

/// The cross of `baked`'s level 0 with the exposure applied (a mesh has none of its own):
/// RGBA32F where the device filters it linearly, else sRGB-encoded 8-bit.
fn cross_texels(ctx: &Context, baked: &CubeReadback, scale: f32) -> (TexelImage, &'static str) {
    let RgbaF32 { width, height, texels } = faces_to_cross(&baked.levels[0].faces());
    let scaled = texels.chunks_exact(4).flat_map(|t| [t[0] * scale, t[1] * scale, t[2] * scale, t[3]]);
    if format_supports(ctx.device(), vk::Format::R32G32B32A32_SFLOAT, vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR) {
        return (TexelImage { width, height, texels: Texels::Rgba32F(scaled.collect()) }, "R32G32B32A32_SFLOAT");
    }
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let bytes = scaled.enumerate().map(|(i, v)| if i % 4 == 3 { q(v) } else { q(linear_to_srgb(v.clamp(0.0, 1.0))) }).collect();
    (TexelImage { width, height, texels: Texels::Rgba8(bytes) }, "R8G8B8A8_SRGB")
}

/// A measured point before the baseline is known.
struct Row {
    method: &'static str,
    params: serde_json::Value,
    make_ms: f64,
    frame_ms: f64,
    flip: f64,
    rmse: f64,
    extra: serde_json::Value,
}

/// Median time of making `env`'s cube at `face` (conversion and chain, as a render makes it),
/// and the last bake.
fn bake(renderer: &Renderer, env: &Environment, face: u32, cpu: bool, mipmaps: bool, runs: usize) -> Result<(f64, CubeReadback)> {
    let env = Environment { size: Some(face), ..env.clone() };
    let options = CubeOptions { cpu_conversion: cpu, cpu_mips: false, mipmaps };
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs.max(1) {
        let b = renderer.read_cube(&env, &options, false)?;
        times.push(b.time);
        last = Some(b);
    }
    Ok((median_ms(times), last.expect("at least one run")))
}

/// Runs the family: the mirror and inside series in whole sweeps, then the glossy series
/// (`glossy.rs`), which interleaves its own rounds.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let env = courtyard(ctx)?;
    let sweeps = (0..super::timing::sweeps(quick)).map(|_| mirror(ctx, &env, quick, progress)).collect::<Result<Vec<_>>>()?;
    let mut family = super::timing::merge(sweeps)?;
    let (glossy, measurements) = super::glossy::run(ctx, &env, quick, progress)?;
    family.points.extend(super::timing::collapse(glossy));
    if let (Some(m), serde_json::Value::Object(g)) = (family.measurements.as_object_mut(), measurements) {
        m.extend(g);
    }
    family.note.push_str(GLOSSY_NOTE);
    Ok(family)
}

const GLOSSY_NOTE: &str = " The glossy panels: a glossy sphere (reflect, mix 1, 192x96 mesh, one sample a pixel) for Ns 1, 5, 20, 100 and \
     1000 in courtyard.exr and in a generated sky with a small bright sun (1.25 degrees, 100 times the horizon), against \
     a brute-force f64 convolution of the equirectangular texels with the GGX lobe of alpha = sqrt(2/(Ns+2)) weighted by \
     n.l (N = V = R, as the prefilter assumes). Error: the mean over the sphere's pixels and channels of |render - \
     reference| / (reference + 0.002) in linear light, at an exposure putting the reference's brightest pixel at 0.9. \
     Each Ns sweeps its lobe's face size (at the default samples) and its sample count (at the default face); time is \
     the scene's upload (environment conversion and prefilter) and one draw, median of interleaved rounds.";

/// courtyard.exr decoded at the exposure of the mirror series.
fn courtyard(ctx: &Context) -> Result<Environment> {
    let path = crate::fixtures::path("courtyard.exr")?;
    let mut env = Environment::new(EnvironmentSource::Equirect(path));
    env.exposure = EXPOSURE;
    env.decode(ctx.device().limits().max_image_dimension_cube, ashlar::model::MAX_SIZE).map_err(|e| Error::Usage(format!("the cubemaps chart reads courtyard.exr: {e}")))?;
    Ok(env)
}

/// One sweep of the mirror-sphere and inside-view series in `env` (courtyard.exr, decoded).
fn mirror(ctx: &Context, env: &Environment, quick: bool, progress: &Progress) -> Result<Family> {
    let started = Instant::now();
    let sz = sizes(quick);
    let n = sz.image;
    let source = Source::new(env)?;
    let background = BACKGROUND.map(f64::from);

    // The mirror sphere's reference and its mask.
    let t = Instant::now();
    let sphere_cam = scene(n, camera(SPHERE_EYE, Vec3::ZERO, SPHERE_FOV), vec![Object::new("s".into(), primitives::sphere(48, 24))], None).camera_for(1.0);
    let sphere_rays = Rays::new(&sphere_cam, n);
    let (sphere_ref, covered) = supersample(&sphere_rays, background, &|eye, d| {
        hit_sphere(eye, d).map(|p| {
            let nrm = p.normalize();
            source.at(d - 2.0 * d.dot(nrm) * nrm)
        })
    });
    let mask = interior(&covered, n as usize);
    let sphere_ref_ms = t.elapsed().as_secs_f64() * 1e3;
    let sphere_ref = rgb(&sphere_ref);
    let masked = mask.iter().filter(|&&m| m).count();
    let clipped = sphere_ref.pixels().zip(&mask).filter(|(p, &m)| m && p.0.contains(&255)).count();
    progress.step("cubemaps", "mirror sphere reference");

    let gpu = Renderer::new(ctx, RenderOptions::default());
    let cpu = Renderer::new(ctx, RenderOptions { cpu_cubemap: true, ..RenderOptions::default() });
    let target = Target::new(ctx.device(), n, n, 1)?;
    // One untimed bake: the conversion pipeline compiles, and lavapipe JITs it, on first use.
    bake(&gpu, &env, 16, false, true, 1)?;

    let mut rows: Vec<Row> = Vec::new();
    let mut gpu_make = std::collections::BTreeMap::new();
    let mut frames_of = std::collections::BTreeMap::new();
    let mut sphere_point = |renderer: &Renderer, face: u32, cpu_conv: bool, mesh: (u32, u32), make: Option<f64>| -> Result<Row> {
        let (make_ms, made) = match make {
            Some(ms) => (ms, if cpu_conv { CubeMade::CpuConverted } else { CubeMade::GpuConverted }),
            None => bake(&gpu, &env, face, cpu_conv, true, sz.runs).map(|(ms, b)| (ms, b.made))?,
        };
        let scene = sphere_scene(n, primitives::sphere(mesh.0, mesh.1), &env, face);
        let (frame, frame_ms) = measure(renderer, &target, &scene, sz.frames)?;
        let img = rgb(&frame);
        let (flip, rmse) = masked_errors(&sphere_ref, &img, &mask);
        frames_of.insert((face, cpu_conv, mesh), img);
        Ok(Row {
            method: "",
            params: json!({}),
            make_ms,
            frame_ms,
            flip,
            rmse,
            extra: json!({ "face": face, "made": format!("{made:?}"), "conversion_ms": make_ms, "frame_ms": frame_ms, "triangles": 2 * mesh.0 * mesh.1 }),
        })
    };
    for &face in sz.gpu {
        let r = sphere_point(&gpu, face, false, (48, 24), None)?;
        gpu_make.insert(face, r.make_ms);
        rows.push(Row { method: "GPU conversion", params: json!({ "subject": "mirror sphere", "face": face, "label": format!("GPU {face}") }), ..r });
        progress.step("cubemaps", &format!("GPU conversion {face}"));
    }
    for &face in sz.cpu {
        let r = sphere_point(&cpu, face, true, (48, 24), None)?;
        rows.push(Row { method: "CPU conversion", params: json!({ "subject": "mirror sphere", "face": face, "label": format!("CPU {face}") }), ..r });
        progress.step("cubemaps", &format!("CPU conversion {face}"));
    }
    for (seg, rings) in TESSELLATIONS {
        let make = gpu_make.get(&sz.fixed).copied();
        let r = sphere_point(&gpu, sz.fixed, false, (seg, rings), make)?;
        rows.push(Row { method: "tessellation", params: json!({ "subject": "mirror sphere", "face": sz.fixed, "mesh": format!("{seg}x{rings}"), "label": format!("{seg}x{rings}") }), ..r });
        progress.step("cubemaps", &format!("sphere {seg}x{rings}"));
    }
    // The baseline, GPU conversion at the smallest face, measured again last; the faster kept.
    let again = sphere_point(&gpu, sz.gpu[0], false, (48, 24), None)?;
    if let Some(first) = rows.first_mut() {
        first.make_ms = first.make_ms.min(again.make_ms);
        first.frame_ms = first.frame_ms.min(again.frame_ms);
        first.extra["conversion_ms"] = json!(first.make_ms);
        first.extra["frame_ms"] = json!(first.frame_ms);
    }
    progress.step("cubemaps", "baseline again");
    // GPU and CPU conversion drawn at the same face size, against each other.
    let agreement: Vec<_> = sz
        .cpu
        .iter()
        .map(|&face| {
            let (a, b) = (&frames_of[&(face, false, (48, 24))], &frames_of[&(face, true, (48, 24))]);
            let (flip, rmse) = masked_errors(a, b, &mask);
            json!({ "face": face, "flip_gpu_vs_cpu": flip, "rmse_gpu_vs_cpu": rmse })
        })
        .collect();

    // Inside the cube: the cube map as a skybox against the 2D atlas on a unit cube.
    let t = Instant::now();
    let inside = camera(Vec3::ZERO, INSIDE_TARGET, 90.0);
    let inside_rays = Rays::new(&scene(n, inside, Vec::new(), None).camera_for(1.0), n);
    let (inside_ref, _) = supersample(&inside_rays, background, &|_, d| Some(source.at(d)));
    let inside_ref = rgb(&inside_ref);
    let border = borders(&inside_rays);
    let inner: Vec<bool> = border.iter().map(|b| !b).collect();
    let inside_ref_ms = t.elapsed().as_secs_f64() * 1e3;
    progress.step("cubemaps", "inside reference");
    let everywhere = vec![true; (n * n) as usize];
    let inside_row = |method: &'static str, label: &str, scene: &Scene, make_ms: f64, extra: serde_json::Value| -> Result<Row> {
        let (frame, frame_ms) = measure(&gpu, &target, scene, sz.frames)?;
        let img = rgb(&frame);
        let (flip, rmse) = masked_errors(&inside_ref, &img, &everywhere);
        let (border_flip, border_rmse) = masked_errors(&inside_ref, &img, &border);
        let (inner_flip, inner_rmse) = masked_errors(&inside_ref, &img, &inner);
        let mut extra = extra;
        extra.as_object_mut().expect("an object").extend([
            ("conversion_ms".to_string(), json!(make_ms)),
            ("frame_ms".into(), json!(frame_ms)),
            ("border_flip".into(), json!(border_flip)),
            ("border_rmse".into(), json!(border_rmse)),
            ("interior_flip".into(), json!(inner_flip)),
            ("interior_rmse".into(), json!(inner_rmse)),
        ]);
        Ok(Row { method, params: json!({ "subject": "inside view", "face": sz.fixed, "label": label }), make_ms, frame_ms, flip, rmse, extra })
    };
    let sky_env = Environment { size: Some(sz.fixed), skybox: true, ..env.clone() };
    let sky_make = match gpu_make.get(&sz.fixed) {
        Some(&ms) => ms,
        None => bake(&gpu, &env, sz.fixed, false, true, sz.runs)?.0,
    };
    let sky = inside_row("cube map, inside", "cube map", &scene(n, inside, Vec::new(), Some(sky_env)), sky_make, json!({ "view": "skybox" }))?;
    rows.push(sky);
    progress.step("cubemaps", "skybox inside");
    // The atlas: conversion (level 0 only), the cross, and its upload with a blit chain.
    let (convert_ms, baked) = bake(&gpu, &env, sz.fixed, false, false, sz.runs)?;
    let t = Instant::now();
    let (cross, format) = cross_texels(ctx, &baked, env.exposure_scale());
    let cross_ms = t.elapsed().as_secs_f64() * 1e3;
    let atlas = scene(n, inside, vec![Object::new("atlas".into(), atlas_cube(cross))], None);
    let uploads = (0..sz.runs.max(1)).map(|_| gpu.prepare(&atlas, &target).map(|p| p.timings.upload)).collect::<ashlar::Result<Vec<_>>>()?;
    let upload_ms = median_ms(uploads);
    let extra = json!({ "view": "atlas", "texture_format": format, "level0_conversion_ms": convert_ms, "cross_ms": cross_ms, "upload_ms": upload_ms });
    rows.push(inside_row("2D atlas, inside", "atlas", &atlas, convert_ms + cross_ms + upload_ms, extra)?);
    progress.step("cubemaps", "atlas inside");

    let baseline = (rows[0].make_ms + rows[0].frame_ms).max(1e-6);
    let points = rows
        .into_iter()
        .map(|r| Point {
            spread: Default::default(),
            method: r.method.into(),
            params: r.params,
            time_ms: r.make_ms + r.frame_ms,
            ratio: (r.make_ms + r.frame_ms) / baseline,
            flip: r.flip,
            rmse: r.rmse,
            extra: r.extra,
        })
        .collect();
    Ok(Family {
        name: "cubemaps".into(),
        title: "Cube maps: mirror sphere and atlas against a ray-traced reference".into(),
        note: format!(
            "A mirror sphere (unit sphere, reflect, mix 1, skybox off) in courtyard.exr (1024x512, CC0) at exposure {EXPOSURE} \
             stops, {n}x{n}, no MSAA, against a CPU reference whose every pixel averages 4x4 sub-pixel rays in f64 that meet \
             the analytic sphere, reflect about its exact normal and read the equirectangular image bilinearly along the \
             reflected direction (never through ashlar's cube conversion), in linear light, then sRGB-encoded. Errors are \
             FLIP mean and RMSE of the 8-bit images over the {masked} pixels wholly on the analytic sphere, shrunk by one \
             pixel to skip the silhouette. Series: face size (GPU compute conversion, 48x24 mesh), the CPU reference \
             conversion at the sizes it finishes in reasonable time, and the mesh's tessellation at face {fixed}. Time is \
             making the cube (conversion and blit chain, staging to end of submit, median of {runs}) plus the median of \
             {frames} draws, as a ratio to the GPU conversion at face {first}. On lavapipe the GPU is the CPU, so GPU \
             against CPU is two CPU paths. The two 'inside' points are a 90-degree view from the cube's centre towards the \
             +X/+Y/-Z corner, against the equirectangular image read along each of 4x4 sub-pixel view rays: the cube map \
             drawn as the skybox, and a unit cube whose faces are textured from the horizontal-cross atlas of the same \
             level-0 faces (LINEAR_MIPMAP_LINEAR, blit chain); its time adds the cross and its upload. The atlas's error \
             concentrates at the face borders, where bilinear taps and mip levels mix a face with the cross cell beside it \
             (another face or the empty corner) instead of its true neighbour: compare border_flip with interior_flip in \
             the JSON (border: pixels within two of a face change). The inside points have their own subject and \
             reference, so read the Pareto front within each subject: across them it only says the skybox view is easier.",
            fixed = sz.fixed,
            runs = sz.runs,
            frames = sz.frames,
            first = sz.gpu[0],
        ),
        reference: "CPU ray trace of the analytic sphere (or view rays), 4x4 rays a pixel, bilinear equirectangular lookup in f64".into(),
        baseline: format!("GPU conversion at face {}", sz.gpu[0]),
        device: ctx.adapter().name.clone(),
        quick,
        points,
        measurements: json!({
            "exposure_stops": EXPOSURE,
            "masked_pixels": masked,
            "masked_reference_pixels_clipped": clipped,
            "sphere_reference_ms": sphere_ref_ms,
            "inside_reference_ms": inside_ref_ms,
            "inside_border_pixels": border.iter().filter(|&&b| b).count(),
            "gpu_vs_cpu_conversion": agreement,
            "family_wall_s": started.elapsed().as_secs_f64(),
        }),
        conclusions: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ashlar::model::cubemap::CubeFaces;

    #[test]
    fn cross_cells_hold_each_face_as_faces_to_cross_lays_it_out() {
        // Each face a constant of its layer number: the cell the mesh maps must hold it.
        let cube = CubeFaces { size: 2, faces: std::array::from_fn(|l| vec![l as f32; 16]) };
        let cross = faces_to_cross(&cube);
        for (layer, (col, row)) in CROSS_CELLS.into_iter().enumerate() {
            let at = (((row * 2) * cross.width + col * 2) * 4) as usize;
            assert_eq!(cross.texels[at], layer as f32, "layer {layer} at cell ({col}, {row})");
        }
    }

    #[test]
    fn reflected_reference_ray_at_the_sphere_centre_looks_back() {
        let eye = DVec3::new(0.0, 0.0, 3.0);
        let d = DVec3::new(0.0, 0.0, -1.0);
        let p = hit_sphere(eye, d).unwrap();
        assert!((p - DVec3::Z).length() < 1e-12);
        let n = p.normalize();
        assert!((d - 2.0 * d.dot(n) * n - DVec3::Z).length() < 1e-12);
        assert!(hit_sphere(eye, DVec3::new(0.0, 0.5, -1.0).normalize()).is_none());
    }
}
