//! The `cubemaps` family's glossy series: a glossy sphere (reflect, mix 1) for Ns 1 to 1000 in
//! courtyard.exr and in a generated sky with a small bright sun, against the brute-force GGX
//! convolution of `glossy_reference.rs`, sweeping each lobe's face size and its sample count.
//!
//! The error is the issue's: the mean over the sphere's pixels and channels of
//! |render − reference| / (reference + 0.002) in linear light (the render's 8-bit sRGB
//! decoded), at an exposure that puts the reference's brightest pixel at 0.9, so nothing clips.
//! A pixel's reference is the convolution at the reflection, about the analytic sphere's normal,
//! of the ray through its centre (the render takes one sample a pixel too).

use std::collections::BTreeMap;
use std::sync::Arc;

use glam::{DVec3, Vec3};
use serde_json::json;

use super::cubemaps::{hit_sphere, Rays};
use super::glossy_reference::{sun_sky, Sky};
use super::timing::{interleaved, Spread};
use super::{Point, Progress};
use ashlar::color::{linear_to_srgb, srgb_to_linear};
use ashlar::gpu::Context;
use ashlar::model::{
    primitives, CameraSpec, EnvMode, Environment, EnvironmentImage, EnvironmentSource, Material, Object, ObjectEnvironment, Output, Scene, DEFAULT_AMBIENT,
};
use ashlar::render::{ggx_alpha, GlossyOptions, RenderOptions, Renderer, Target};
use crate::Result;

/// The brightest reference pixel after exposure.
const PEAK: f64 = 0.9;
/// The error's floor: |render − reference| / (reference + FLOOR).
pub(super) const FLOOR: f64 = 0.002;
const EYE: Vec3 = Vec3::new(0.0, 0.3, 3.2);
const FOV: f32 = 42.0;
/// The sphere's tessellation: fine enough that its interpolated normals are not the error.
const MESH: (u32, u32) = (192, 96);

struct Sizes {
    image: u32,
    ns: &'static [f32],
    faces: &'static [u32],
    samples: &'static [u32],
    reps: usize,
}

fn sizes(quick: bool) -> Sizes {
    match quick {
        true => Sizes { image: 96, ns: &[1.0, 20.0, 1000.0], faces: &[16, 64], samples: &[64], reps: 2 },
        false => Sizes { image: 160, ns: &[1.0, 5.0, 20.0, 100.0, 1000.0], faces: &[8, 16, 32, 64, 128], samples: &[64, 256, 4096], reps: 5 },
    }
}

/// Progress steps: a reference per (sky, Ns), then every timing sweep.
pub(super) fn steps(quick: bool) -> u64 {
    let s = sizes(quick);
    (2 * s.ns.len() + s.reps) as u64
}

/// One sky: its name, linear texels, and the environment made from them.
struct Subject {
    name: &'static str,
    image: Arc<EnvironmentImage>,
    sky: Sky,
}

/// A sphere pixel: its index and reflected direction.
struct Pixel {
    at: usize,
    r: DVec3,
}

fn scene(n: u32, env: Environment, ns: f32) -> Scene {
    let mut o = Object::new("glossy sphere".into(), primitives::sphere(MESH.0, MESH.1));
    o.environment = Some(ObjectEnvironment { glossy: true, ..ObjectEnvironment::new(EnvMode::Reflect) });
    let mut m = Material::white();
    m.shininess = ns;
    o.mesh.materials = vec![m];
    let camera = CameraSpec { eye: EYE, target: Vec3::ZERO, up: Vec3::Y, fov_y: FOV };
    let output = Output { size: [n, n], samples: 1, background: [0.0; 3] };
    Scene { output, ambient: DEFAULT_AMBIENT, camera: Some(camera), lights: Vec::new(), objects: vec![o], environment: Some(env), framing: Default::default() }
}

/// The pixels whose centre ray and its eight neighbours' meet the unit sphere, with the
/// centre ray's reflection about the exact normal.
fn sphere_pixels(rays: &Rays, n: usize) -> Vec<Pixel> {
    let hit = |x: i64, y: i64| {
        let d = rays.at(x as f64 + 0.5, y as f64 + 0.5);
        hit_sphere(rays.eye(), d).map(|p| {
            let p = p.normalize();
            d - 2.0 * d.dot(p) * p
        })
    };
    let mut out = Vec::new();
    for y in 0..n as i64 {
        for x in 0..n as i64 {
            if (-1..=1).all(|dy| (-1..=1).all(|dx| hit(x + dx, y + dy).is_some())) {
                out.push(Pixel { at: y as usize * n + x as usize, r: hit(x, y).expect("checked") });
            }
        }
    }
    out
}

/// The reference at each pixel, unscaled, in parallel over the pixels.
fn reference(sky: &Sky, pixels: &[Pixel], alpha: f64) -> Vec<DVec3> {
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
    let per = pixels.len().div_ceil(threads).max(1);
    let mut out = vec![DVec3::ZERO; pixels.len()];
    std::thread::scope(|s| {
        for (chunk, px) in out.chunks_mut(per).zip(pixels.chunks(per)) {
            s.spawn(move || chunk.iter_mut().zip(px).for_each(|(o, p)| *o = sky.convolve(p.r, alpha)));
        }
    });
    out
}

/// Mean and 95th percentile of the relative error of `rgba` (8-bit sRGB) at `pixels`, and
/// the RMSE of its sRGB values (0..1) against the reference's.
pub(super) fn relative_error(rgba: &[u8], pixels: &[usize], reference: &[DVec3]) -> (f64, f64, f64) {
    let mut errs: Vec<f64> = Vec::with_capacity(pixels.len() * 3);
    let mut se = 0.0;
    for (&at, r) in pixels.iter().zip(reference) {
        for c in 0..3 {
            let code = rgba[at * 4 + c] as f32 / 255.0;
            let lin = srgb_to_linear(code) as f64;
            errs.push((lin - r[c]).abs() / (r[c] + FLOOR));
            se += (code as f64 - linear_to_srgb(r[c] as f32).clamp(0.0, 1.0) as f64).powi(2);
        }
    }
    if errs.is_empty() {
        return (0.0, 0.0, 0.0);
    }
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    let rmse = (se / errs.len() as f64).sqrt();
    errs.sort_by(f64::total_cmp);
    (mean, errs[(errs.len() * 95 / 100).min(errs.len() - 1)], rmse)
}

/// The error of the reference itself rounded to 8-bit sRGB: the least any 8-bit render has.
fn quantization_floor(reference: &[DVec3]) -> f64 {
    let rgba: Vec<u8> = reference.iter().flat_map(|v| [v.x, v.y, v.z, 1.0].map(|c| (linear_to_srgb(c as f32).clamp(0.0, 1.0) * 255.0).round() as u8)).collect();
    let at: Vec<usize> = (0..reference.len()).collect();
    relative_error(&rgba, &at, reference).0
}

/// One configuration to time and measure.
struct Config {
    subject: usize,
    ns: f32,
    /// `None`: the defaults; else the face (min = max) and the samples.
    sweep: Option<(&'static str, u32, u32)>,
}

/// A (sky, Ns)'s reference at the sphere's pixels (exposure applied), its exposure in stops
/// and its 8-bit floor.
type Reference = (Vec<DVec3>, f32, f64);

/// The references of every (sky, Ns), keyed by (sky index, Ns bits), and for each how long it
/// took and how far its blocked sum is from every texel's at 8 pixels.
fn references(subjects: &[Subject], ns: &[f32], pixels: &[Pixel], progress: &Progress) -> (BTreeMap<(usize, u32), Reference>, Vec<serde_json::Value>) {
    let mut refs = BTreeMap::new();
    let mut checks = Vec::new();
    for (si, s) in subjects.iter().enumerate() {
        for &ns in ns {
            let alpha = ggx_alpha(ns) as f64;
            let t = std::time::Instant::now();
            let raw = reference(&s.sky, pixels, alpha);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let peak = raw.iter().map(|v| v.max_element()).fold(0.0, f64::max).max(1e-9);
            let stops = (PEAK / peak).log2() as f32;
            let scale = stops.exp2() as f64;
            let worst = (0..8)
                .map(|k| {
                    let i = k * pixels.len() / 8;
                    let (a, b) = (raw[i] * scale, s.sky.convolve_exact(pixels[i].r, alpha) * scale);
                    ((a - b).abs() / (b + FLOOR)).max_element()
                })
                .fold(0.0, f64::max);
            let scaled: Vec<DVec3> = raw.into_iter().map(|v| v * scale).collect();
            let floor = quantization_floor(&scaled);
            checks.push(json!({ "sky": s.name, "ns": ns, "reference_ms": ms, "blocked_vs_every_texel_max": worst, "exposure_stops": stops, "error_of_the_reference_in_8_bits": floor }));
            refs.insert((si, ns.to_bits()), (scaled, stops, floor));
            progress.step("cubemaps", &format!("glossy reference {} Ns {ns}", s.name));
        }
    }
    (refs, checks)
}

/// Every configuration: per (sky, Ns) the defaults, the face sweep and the sample sweep.
fn configs(subjects: usize, sz: &Sizes) -> Vec<Config> {
    let default = GlossyOptions::default();
    let mut out = Vec::new();
    for subject in 0..subjects {
        for &ns in sz.ns {
            out.push(Config { subject, ns, sweep: None });
            out.extend(sz.faces.iter().map(|&face| Config { subject, ns, sweep: Some(("face", face, default.samples)) }));
            let face = default.face(ggx_alpha(ns), 256);
            out.extend(sz.samples.iter().map(|&samples| Config { subject, ns, sweep: Some(("samples", face, samples)) }));
        }
    }
    out
}

/// The renderer options of a configuration.
fn options_of(c: &Config) -> RenderOptions {
    let glossy = match c.sweep {
        None => GlossyOptions::default(),
        Some((_, face, samples)) => GlossyOptions { samples, min_face: face, max_face: face, ..GlossyOptions::default() },
    };
    RenderOptions { glossy, ..RenderOptions::default() }
}

/// The series' points and what the references cost and how well they converged.
pub(super) fn run(ctx: &Context, courtyard: &Environment, quick: bool, progress: &Progress) -> Result<(Vec<Point>, serde_json::Value)> {
    let sz = sizes(quick);
    let n = sz.image;
    let Some(EnvironmentImage::Equirect { image, hdr: true }) = courtyard.image.as_deref() else {
        return Err(crate::Error::Usage("the glossy series needs courtyard.exr decoded".into()));
    };
    let sun = sun_sky(1024, 512);
    let subjects = [
        Subject { name: "courtyard.exr", sky: Sky::from_rgba(image, 1.0), image: courtyard.image.clone().expect("decoded") },
        Subject { name: "generated sun", sky: Sky::from_rgba(&sun, 1.0), image: Arc::new(EnvironmentImage::Equirect { image: sun, hdr: true }) },
    ];
    let probe = scene(n, Environment::new(EnvironmentSource::Equirect("sky".into())), 1.0);
    let pixels = sphere_pixels(&Rays::new(&probe.camera_for(1.0), n), n as usize);
    let at: Vec<usize> = pixels.iter().map(|p| p.at).collect();
    let (refs, checks) = references(&subjects, sz.ns, &pixels, progress);
    let configs = configs(subjects.len(), &sz);
    let target = Target::new(ctx.device(), n, n, 1)?;
    let renderers: Vec<Renderer> = configs.iter().map(|c| Renderer::new(ctx, options_of(c))).collect();
    let scenes: Vec<Scene> = configs
        .iter()
        .map(|c| {
            let s = &subjects[c.subject];
            let env = Environment { size: Some(256), skybox: false, exposure: refs[&(c.subject, c.ns.to_bits())].1, image: Some(s.image.clone()), ..Environment::new(EnvironmentSource::Equirect(s.name.into())) };
            scene(n, env, c.ns)
        })
        .collect();
    let mut frames: Vec<Option<Vec<u8>>> = vec![None; configs.len()];
    let mut made: Vec<String> = vec![String::new(); configs.len()];
    let spreads = interleaved(sz.reps, configs.len(), progress, "cubemaps", |i| {
        let (renderer, scene) = (&renderers[i], &scenes[i]);
        let prepared = renderer.prepare(scene, &target)?;
        let draw = renderer.draw(&prepared, &target)?;
        if frames[i].is_none() {
            frames[i] = Some(renderer.read(&target)?.rgba);
            made[i] = prepared.report().iter().find(|l| l.contains("glossy")).cloned().unwrap_or_default();
        }
        Ok((prepared.timings.upload + draw).as_secs_f64() * 1e3)
    })?;
    let points = configs
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let (reference, stops, floor) = &refs[&(c.subject, c.ns.to_bits())];
            let errors = relative_error(frames[i].as_deref().unwrap_or_default(), &at, reference);
            let mut p = point(c, subjects[c.subject].name, &spreads[i], errors, *stops, &made[i]);
            p.extra["error_of_the_reference_in_8_bits"] = json!(floor);
            p
        })
        .collect();
    let measurements = json!({
        "glossy_error": "mean over the sphere's pixels and channels of |render - reference| / (reference + 0.002), linear light",
        "glossy_references": checks,
        "glossy_sphere_pixels": pixels.len(),
        "glossy_defaults": format!("{:?}", GlossyOptions::default()),
    });
    Ok((points, measurements))
}

/// A configuration's point: its sweep, face and samples, times and errors.
fn point(c: &Config, sky: &str, spread: &Spread, (mean, p95, rmse): (f64, f64, f64), stops: f32, made: &str) -> Point {
    let default = GlossyOptions::default();
    let (kind, face, samples) = c.sweep.unwrap_or(("default", default.face(ggx_alpha(c.ns), 256), default.samples));
    // The series (colour) says the Ns; the tooltip says everything.
    let label = match kind {
        "default" => format!("default {face}² {samples}"),
        _ => format!("{face}² {samples}"),
    };
    Point {
        method: format!("glossy Ns {}", c.ns),
        params: json!({
            "panel": format!("glossy sphere, {sky}"),
            "subject": format!("glossy sphere, {sky}, Ns {}", c.ns),
            "metric": "mean relative error",
            "baseline": "glossy Ns 1 default, courtyard.exr",
            "ns": c.ns, "alpha": ggx_alpha(c.ns), "face": face, "samples": samples, "sweep": kind,
            "label": label,
        }),
        time_ms: spread.median(),
        ratio: spread.median_ratio(),
        flip: mean,
        rmse,
        spread: spread.clone(),
        extra: json!({ "relative_error_mean": mean, "relative_error_p95": p95, "exposure_stops": stops, "made": made }),
    }
}
