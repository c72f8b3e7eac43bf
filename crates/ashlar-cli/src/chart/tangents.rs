//! The `tangents` family: the seed's tangent frame, the same made orthonormal per vertex
//! (Gram–Schmidt) and MikkTSpace, on a UV sphere and a torus from about 64 to 50,000
//! triangles, each carrying a normal map baked in MikkTSpace from an analytic bump.
//!
//! It tests the seed's own claim about its frame, "This leads to slight inaccuracy... We
//! ignore this since if the triangles are small, the error is small": every mesh gets its
//! own bake, against its own MikkTSpace frame, as a baker would make it (`tangent_bake.rs`),
//! and each method reads that map. The y values are the area-weighted mean angle between
//! the shaded normal (the shader's arithmetic, on the CPU) and the exact perturbed normal,
//! and the FLIP of a real render against an analytic ray-traced one; the x value is the CPU
//! time to build the frame.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use glam::{DVec3, Vec3};
use serde_json::json;

use super::cubemaps::{interior, masked_errors, supersample, Rays};
use super::filters::measure;
use super::tangent_bake::{angle_error, bake, Frames, NormalTexture};
use super::tangent_surfaces::Shape;
use super::{errors, median_ms, rgb, Family, Point, Progress};
use ashlar::asset::image::{TexelImage, Texels};
use ashlar::gpu::Context;
use ashlar::model::tangents::{mikktspace, seed_gram_schmidt, seed_tangents, TangentMethod};
use ashlar::model::{Camera, CameraSpec, Light, Material, Mesh, NormalMap, Object, Output, Scene, TextureSource, DEFAULT_AMBIENT};
use ashlar::render::{RenderOptions, Renderer, Target};
use crate::{Error, Result};

const METHODS: [TangentMethod; 3] = [TangentMethod::Seed, TangentMethod::SeedGramSchmidt, TangentMethod::MikkTSpace];
/// The light travels down, left and away: it comes from the upper right, in front.
const LIGHT: Vec3 = Vec3::new(-0.6, -0.5, -0.7);
/// Black, so a pixel the mesh covers (at least its ambient term) tells itself from one it
/// does not.
const BACKGROUND: [f32; 3] = [0.0; 3];
const DIFFUSE: f32 = 0.7;
const SPECULAR: f32 = 0.25;
const SHININESS: f32 = 24.0;

struct Settings {
    /// Mesh resolutions s: 2s × s quads, 4s² triangles.
    resolutions: &'static [u32],
    bake: u32,
    image: u32,
    samples: usize,
    runs: usize,
}

fn settings(quick: bool) -> Settings {
    match quick {
        true => Settings { resolutions: &[4, 11, 35], bake: 256, image: 128, samples: 20_000, runs: 3 },
        // 64, 144, 484, 1600, 4900, 15876 and 50176 triangles: log-spaced by about 3x.
        false => Settings { resolutions: &[4, 6, 11, 20, 35, 63, 112], bake: 1024, image: 320, samples: 200_000, runs: 9 },
    }
}

/// Progress steps: per shape its reference, and per mesh its bake and each method.
pub fn steps(quick: bool) -> u64 {
    (Shape::ALL.len() * (1 + settings(quick).resolutions.len() * (1 + METHODS.len()))) as u64
}

fn camera(shape: Shape) -> CameraSpec {
    let (eye, fov_y) = match shape {
        Shape::Sphere => (Vec3::new(0.0, 1.2, 3.2), 42.0),
        Shape::Torus => (Vec3::new(0.0, 2.6, 3.0), 46.0),
    };
    CameraSpec { eye, target: Vec3::ZERO, up: Vec3::Y, fov_y }
}

/// The mesh, white-ish Blinn-Phong, carrying `map` read with `method`'s frame.
fn scene(shape: Shape, mut mesh: Mesh, map: &NormalTexture, method: TangentMethod, image: u32) -> Scene {
    let texels = TexelImage { width: map.size, height: map.size, texels: Texels::Rgba32F(map.rgba32f()) };
    let source = TextureSource::Image { path: PathBuf::from(format!("baked {} normals", shape.name())), image: Arc::new(texels) };
    let mut normal_map = NormalMap::new(source);
    // Row 0 is v ≈ 0 already (see `NormalTexture`).
    normal_map.texture.flip_y = false;
    normal_map.tangents = method;
    let mut m = Material::white();
    m.ambient = [DIFFUSE; 3];
    m.diffuse = [DIFFUSE; 3];
    m.specular = [SPECULAR; 3];
    m.shininess = SHININESS;
    m.normal_map = Some(normal_map);
    mesh.materials = vec![m];
    Scene {
        output: Output { size: [image, image], samples: 1, background: BACKGROUND },
        ambient: DEFAULT_AMBIENT,
        camera: Some(camera(shape)),
        lights: vec![Light { direction: LIGHT, color: Vec3::ONE }],
        objects: vec![Object::new(shape.name().into(), mesh)],
        environment: None,
        framing: Default::default(),
    }
}

/// `shaders/blinn_phong.glsl` in f64, linear RGB (the material is grey, so one channel).
fn blinn_phong(n: DVec3, p: DVec3, eye: DVec3) -> f64 {
    let l = -LIGHT.as_dvec3().normalize();
    let v = (eye - p).normalize();
    let ndotl = n.dot(l).max(0.0);
    let h = (l + v).normalize();
    let spec = if ndotl > 0.0 { n.dot(h).max(0.0).powf(SHININESS.max(1.0) as f64) } else { 0.0 };
    DIFFUSE as f64 * DEFAULT_AMBIENT[0] as f64 + DIFFUSE as f64 * ndotl + SPECULAR as f64 * spec
}

/// The analytic render of `shape` with its exact perturbed normals, 4×4 rays a pixel, and
/// the pixels wholly on the surface (shrunk by one: the silhouette is left out).
fn reference(shape: Shape, n: u32) -> (image::RgbImage, Vec<bool>) {
    // Near and far do not change a ray's direction, so the framing's own are not needed.
    let c = camera(shape);
    let camera = Camera::looking_at(c.eye, c.target, c.up, c.fov_y, None);
    let rays = Rays::new(&camera, n);
    let eye = camera.eye.as_dvec3();
    let shade = |origin: DVec3, d: DVec3| {
        let p = shape.hit(origin, d)?;
        let (u, v) = shape.uv_of(p);
        Some([blinn_phong(shape.perturbed(u, v), p, eye); 3])
    };
    let (frame, covered) = supersample(&rays, BACKGROUND.map(f64::from), &shade);
    (rgb(&frame), interior(&covered, n as usize))
}

/// Pixels the render covers, with all eight neighbours (so no silhouette pixel counts).
fn covered(img: &image::RgbImage) -> Vec<bool> {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let on = |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h && img.get_pixel(x as u32, y as u32).0 != [0, 0, 0];
    (0..w * h).map(|i| (-1..=1).all(|dy| (-1..=1).all(|dx| on(i % w + dx, i / w + dy)))).collect()
}

/// Runs the family.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let s = settings(quick);
    let renderer = Renderer::new(ctx, RenderOptions::default());
    let target = Target::new(ctx.device(), s.image, s.image, 1)?;
    let mut points = Vec::new();
    let mut references = Vec::new();
    for shape in Shape::ALL {
        let t = Instant::now();
        let (reference, on_surface) = reference(shape, s.image);
        references.push(json!({ "shape": shape.name(), "ms": t.elapsed().as_secs_f64() * 1e3, "pixels_on_surface": on_surface.iter().filter(|&&m| m).count() }));
        progress.step("tangents", &format!("{} reference", shape.name()));
        for &res in s.resolutions {
            let mesh = shape.mesh(res);
            let uvs = mesh.texcoords.clone().unwrap_or_default();
            let (p, n, i) = (&mesh.positions, &mesh.normals, &mesh.indices);
            // The three methods interleaved, so a slow spell of the machine falls on all alike.
            let mut times = [Vec::new(), Vec::new(), Vec::new()];
            let (mut seed, mut gs, mut mk) = (None, None, None);
            for _ in 0..s.runs {
                let t = Instant::now();
                seed = Some(seed_tangents(p, n, &uvs, i));
                times[0].push(t.elapsed());
                let t = Instant::now();
                gs = Some(seed_gram_schmidt(p, n, &uvs, i));
                times[1].push(t.elapsed());
                let t = Instant::now();
                mk = Some(mikktspace(p, n, &uvs, i).map_err(Error::Usage)?);
                times[2].push(t.elapsed());
            }
            let (Some(seed), Some(gs), Some(mk)) = (seed, gs, mk) else { return Err(Error::Usage("no timing runs".into())) };
            let ms = times.map(median_ms);
            let t = Instant::now();
            let map = bake(shape, &mk, s.bake);
            let bake_ms = t.elapsed().as_secs_f64() * 1e3;
            let map8 = map.rgba8();
            progress.step("tangents", &format!("{} {} triangles: bake", shape.name(), i.len() / 3));
            for (k, method) in METHODS.into_iter().enumerate() {
                let (frames, vertices) = match method {
                    TangentMethod::MikkTSpace => (Frames::Mikk(&mk), mk.positions.len()),
                    _ => {
                        let f = if method == TangentMethod::Seed { &seed } else { &gs };
                        (Frames::Seed { positions: p, normals: n, uvs: &uvs, indices: i, t: &f.tangents, b: &f.bitangents }, p.len())
                    }
                };
                let angle = angle_error(shape, &frames, &map, s.samples);
                let angle8 = angle_error(shape, &frames, &map8, s.samples);
                let (frame, frame_ms) = measure(&renderer, &target, &scene(shape, mesh.clone(), &map, method, s.image), 0)?;
                let img = rgb(&frame);
                let gpu_on = covered(&img);
                let mask: Vec<bool> = on_surface.iter().zip(&gpu_on).map(|(a, b)| *a && *b).collect();
                let (flip, rmse) = masked_errors(&reference, &img, &mask);
                let (flip_whole, _) = errors(&reference, &img);
                points.push(Point {
                    spread: Default::default(),
                    method: method.name().into(),
                    params: json!({ "shape": shape.name(), "triangles": i.len() / 3, "resolution": format!("{}x{}", 2 * res, res) }),
                    time_ms: ms[k],
                    ratio: ms[k] / ms[0].max(1e-9),
                    flip,
                    rmse,
                    extra: json!({
                        "angle_mean_deg": angle.mean,
                        "angle_p95_deg": angle.p95,
                        "angle_max_deg": angle.max,
                        "angle_mean_deg_rgba8": angle8.mean,
                        "angle_samples": angle.samples,
                        "vertices": vertices,
                        "flip_whole_image": flip_whole,
                        "flip_pixels": mask.iter().filter(|&&m| m).count(),
                        "bake_ms": bake_ms,
                        "frame_ms": frame_ms,
                    }),
                });
                progress.step("tangents", &format!("{} {} triangles: {}", shape.name(), i.len() / 3, method.name()));
            }
        }
    }
    Ok(Family {
        name: "tangents".into(),
        title: "Tangent frames: seed, seed + Gram-Schmidt and MikkTSpace".into(),
        note: format!(
            "A UV sphere and a torus (R 1, r 0.4) at 2s x s quads, s = {:?} (4s^2 triangles), each with its own {b}x{b} RGBA32F \
             tangent-space normal map baked on the CPU against that mesh's MikkTSpace frame (per texel: the covering UV \
             triangle, the interpolated unnormalised T, sign and N, B = sign N x T, and the exact perturbed normal written in \
             that frame) from the bump h = A sin(2 pi k u) sin^2(pi m v) along the exact normal of the analytic surface (Blinn's \
             perturbed normal from the surface gradient, which needs no tangent frame). Each method reads the same map. \
             Left: the area-weighted mean angle between the normal the shader makes (normal_map.glsl replicated on the CPU in \
             f64, bilinear texels) and the exact one, over about {} stratified samples a mesh (8-bit storage of the same map: \
             angle_mean_deg_rgba8). Right: FLIP of a {i}x{i} render on the device against a CPU ray-traced render of the analytic \
             surface with exact normals and the same Blinn-Phong light (4x4 rays a pixel), over the pixels both cover, away \
             from the silhouette; it includes the facets' parallax and shading error, alike for every method on one mesh. x: CPU \
             time to build the frame (median of {} runs): seed_tangents, seed_gram_schmidt (the seed's means, then T made \
             orthogonal to N and unit, B = sign(B . N x T) N x T), mikktspace (bevy_mikktspace and the vertex re-split).",
            s.resolutions,
            s.samples,
            s.runs,
            b = s.bake,
            i = s.image,
        ),
        reference: "exact perturbed normal of the analytic surface; CPU ray-traced analytic render for FLIP".into(),
        baseline: "seed_tangents on the same mesh".into(),
        device: ctx.adapter().name.clone(),
        quick,
        points,
        measurements: json!({ "references": references, "bake_size": s.bake, "image": s.image }),
        conclusions: Vec::new(),
    })
}
