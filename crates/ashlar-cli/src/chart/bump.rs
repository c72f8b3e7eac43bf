//! The `bump` family: one height field, every way the renderer has of showing it, from
//! shading tricks (derivative bumps, a generated normal map) through parallax occlusion at 8
//! to 64 layers to real displacement at 1 to 6 levels of subdivision and "adaptive".
//!
//! The scene is the procedural bump grid (`TextureSource::HeightBumps`: hemispheres of radius
//! 0.4 cell on a flat floor) on the 1.4 × 1.4 quad, seen 55° off its normal and lit from the
//! side, so the bumps' parallax, their raking shading and their silhouettes against the
//! background all show. Each point is measured twice:
//! - against the renderer itself at its best, displacement on a mesh subdivided
//!   [`REFERENCE_LEVELS`] times (a vertex per texel), rendered 4× the size and box-averaged
//!   (the reference; the y axis of the left panel);
//! - against a CPU ray-cast of the exact field (ray against 16 spheres and the floor in f64,
//!   exact normals, 4×4 rays a pixel), so the chart is not only the renderer measured
//!   against itself (right panel; `flip_raycast` in the JSON).
//!
//! The x value is the GPU draw of the prepared scene, every method's draws interleaved round
//! by round so a slow spell of the machine falls on all of them alike, as a ratio to "no map".

use std::time::{Duration, Instant};

use glam::{DVec3, Mat4, Vec3};
use image::RgbImage;
use serde_json::json;

use super::cubemaps::{supersample, Rays};
use super::plot::Second;
use ashlar::reference::downsample;
use super::{errors, median_ms, rgb, Family, Point, Progress};
use ashlar::color::srgb_to_linear;
use ashlar::gpu::Context;
use ashlar::model::{
    primitives, subdivide, BumpMap, BumpMethod, Camera, CameraSpec, Displacement, Light, Material, Object, Output, Scene, Subdivision, TextureSource,
    DEFAULT_AMBIENT,
};
use ashlar::render::{PreparedScene, RenderOptions, Renderer, Target};
use crate::{Error, Result};

/// Half the side of `primitives::quad`, in world units.
const HALF: f64 = 0.7;
const CELLS: u32 = 4;
/// A cell is 2·HALF / CELLS = 0.35 world units and a bump's top 0.4 cell: the world height
/// of a stored 1.0 (`height_bumps` stores h / 0.4).
const TOP: f32 = 0.14;
/// The height texture's side: the reference's 8 levels put a vertex on every texel.
const TEXELS: u32 = 256;
/// The light travels right (+x), slightly up the image and down: it rakes in from the left
/// at about 28° above the quad, so each bump has a lit and a dark flank.
const LIGHT: Vec3 = Vec3::new(1.0, 0.25, -0.55);
/// Linear; none of the quad's shades (0.1 in shadow to 1.0 lit) is this colour, so a
/// silhouette error shows as one.
const BACKGROUND: [f32; 3] = [0.25, 0.3, 0.4];
/// The camera's angle from the quad's normal: steep enough that parallax and silhouettes
/// matter, not so steep that the far bumps hide the floor.
const TILT_DEG: f32 = 55.0;
const DISTANCE: f32 = 2.4;
const FOV_Y: f32 = 40.0;
/// Subdivision of the reference: 2 · 4^8 = 131,072 triangles, 257 vertices a side for 256
/// texels. 8 is the model's limit, and it takes well under a second on lavapipe.
const REFERENCE_LEVELS: u32 = 8;
/// The reference is rendered this many times the size and box-averaged (16 samples a pixel).
const FACTOR: u32 = 4;
const LAYERS: [u32; 4] = [8, 16, 32, 64];
const LEVELS: [u32; 6] = [1, 2, 3, 4, 5, 6];

/// The right panel: FLIP against the ray-cast of the exact field.
pub const SECOND: Second = Second { key: "flip_raycast", y_desc: "FLIP mean vs CPU ray-cast of the exact field" };

struct Settings {
    image: u32,
    /// Interleaved rounds of draws: each method's time is the median of this many.
    rounds: usize,
}

fn settings(quick: bool) -> Settings {
    match quick {
        true => Settings { image: 128, rounds: 5 },
        false => Settings { image: 384, rounds: 15 },
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Method {
    Flat,
    Derivatives,
    NormalMap,
    Parallax(u32),
    Levels(u32),
    Adaptive,
}

impl Method {
    fn all() -> Vec<Method> {
        let mut v = vec![Method::Flat, Method::Derivatives, Method::NormalMap];
        v.extend(LAYERS.map(Method::Parallax));
        v.extend(LEVELS.map(Method::Levels));
        v.push(Method::Adaptive);
        v
    }

    /// The series: one colour on the chart.
    fn series(self) -> &'static str {
        match self {
            Method::Flat => "no map",
            Method::Derivatives => "derivative bump",
            Method::NormalMap => "height to normal map",
            Method::Parallax(_) => "parallax occlusion",
            Method::Levels(_) => "displacement",
            Method::Adaptive => "displacement, adaptive",
        }
    }

    /// The point's label; the adaptive one is made from the render's report instead.
    fn label(self) -> String {
        match self {
            Method::Parallax(n) => format!("POM {n}"),
            Method::Levels(n) => format!("subdivide {n}"),
            m => m.series().to_string(),
        }
    }
}

/// Progress steps: the two references, each method, and the timing rounds.
pub fn steps(_quick: bool) -> u64 {
    2 + Method::all().len() as u64 + 1
}

fn camera() -> CameraSpec {
    let t = TILT_DEG.to_radians();
    // From below the quad's +y edge, looking at its centre: +y (the far edge) is up the image.
    CameraSpec { eye: Vec3::new(0.0, -t.sin(), t.cos()) * DISTANCE, target: Vec3::ZERO, up: Vec3::Y, fov_y: FOV_Y }
}

fn heights() -> TextureSource {
    TextureSource::HeightBumps { size: TEXELS, cells: CELLS }
}

/// The quad with the bump grid as `method` shows it, `size`² pixels, one sample.
fn scene(method: Method, size: u32) -> Result<Scene> {
    let mut mesh = primitives::quad();
    let mut m = Material::white();
    m.specular = [0.0; 3];
    let mut transform = Mat4::IDENTITY;
    match method {
        Method::Flat => {}
        // `derivatives` takes the world height of a stored 1.0.
        Method::Derivatives => m.bump_map = Some(BumpMap::new(heights(), TOP, BumpMethod::Derivatives)),
        // `normal_map` takes the height a stored 1.0 means per texel: TOP over a texel's width.
        Method::NormalMap => m.bump_map = Some(BumpMap::new(heights(), TOP / (2.0 * HALF as f32 / TEXELS as f32), BumpMethod::NormalMap)),
        Method::Parallax(layers) => {
            m.bump_map = Some(BumpMap::new(heights(), TOP, BumpMethod::ParallaxOcclusion { layers }));
            // Parallax occlusion takes the polygon as the field's top: lift it there.
            transform = Mat4::from_translation(Vec3::new(0.0, 0.0, TOP));
        }
        Method::Levels(n) => m.displacement = Some(Displacement::new(heights(), TOP, 0.0, Subdivision::Levels(n))),
        Method::Adaptive => m.displacement = Some(Displacement::new(heights(), TOP, 0.0, Subdivision::Adaptive)),
    }
    mesh.materials = vec![m];
    // The scene-file loader subdivides for `subdivide = N`; a caller building a Scene must.
    if let Method::Levels(n) = method {
        mesh = subdivide(&mesh, n).map_err(|e| Error::Usage(format!("bump chart: {e}")))?;
    }
    let mut o = Object::new("bumps".into(), mesh);
    o.transform = transform;
    Ok(Scene {
        output: Output { size: [size, size], samples: 1, background: BACKGROUND },
        ambient: DEFAULT_AMBIENT,
        camera: Some(camera()),
        lights: vec![Light { direction: LIGHT, color: Vec3::ONE }],
        objects: vec![o],
        environment: None,
        framing: Default::default(),
    })
}

/// The exact field's normal where a ray from `eye` along unit `d` first meets it: the floor
/// z = 0 inside the quad, or one of the hemispheres (centre on the floor at each cell's
/// middle, radius 0.4 cell; `bump_height` scaled to world units). The solid is the union of
/// the balls and the half-space below the floor, so its first hit is the nearest entry of any
/// of them: a ray that meets the floor inside a bump's footprint has entered the ball first.
fn hit(eye: DVec3, d: DVec3) -> Option<DVec3> {
    let cell = 2.0 * HALF / CELLS as f64;
    let r = 0.4 * cell;
    let mut best: Option<(f64, DVec3)> = None;
    if d.z < 0.0 {
        let t = -eye.z / d.z;
        let p = eye + d * t;
        if t > 0.0 && p.x.abs() <= HALF && p.y.abs() <= HALF {
            best = Some((t, DVec3::Z));
        }
    }
    for i in 0..CELLS {
        for j in 0..CELLS {
            let c = DVec3::new(-HALF + cell * (i as f64 + 0.5), -HALF + cell * (j as f64 + 0.5), 0.0);
            let oc = eye - c;
            let b = oc.dot(d);
            let disc = b * b - (oc.length_squared() - r * r);
            if disc < 0.0 {
                continue;
            }
            let t = -b - disc.sqrt();
            let p = eye + d * t;
            if t > 0.0 && p.z >= 0.0 && best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, (p - c) / r));
            }
        }
    }
    best.map(|(_, n)| n)
}

/// The CPU ray-cast of the exact field: `shaders/blinn_phong.glsl` for the white,
/// specular-free material (Ka·ambient + Kd·max(n·l, 0)), each ray clamped to 1 as the 8-bit
/// target clamps, 4×4 rays a pixel averaged in linear light.
fn raycast(n: u32) -> RgbImage {
    let c = camera();
    // Near and far do not change a ray's direction: the framing's own are not needed.
    let rays = Rays::new(&Camera::looking_at(c.eye, c.target, c.up, c.fov_y, None), n);
    let l = -LIGHT.as_dvec3().normalize();
    let ambient = DEFAULT_AMBIENT[0] as f64;
    let shade = |eye: DVec3, d: DVec3| hit(eye, d).map(|nn| [(ambient + nn.dot(l).max(0.0)).min(1.0); 3]);
    rgb(&supersample(&rays, BACKGROUND.map(f64::from), &shade).0)
}

/// Mean |a − b| over every pixel and channel, in linear light (0..1).
fn mean_abs_linear(a: &RgbImage, b: &RgbImage) -> f64 {
    let lut: Vec<f64> = (0..=255u8).map(|v| srgb_to_linear(v as f32 / 255.0) as f64).collect();
    let sum: f64 = a.as_raw().iter().zip(b.as_raw()).map(|(&x, &y)| (lut[x as usize] - lut[y as usize]).abs()).sum();
    sum / a.as_raw().len().max(1) as f64
}

/// What the adaptive point really drew, from the render's report: tessellated, or how many
/// levels of CPU subdivision stood in for it (from the displaced triangle count).
fn adaptive_label(report: &[String], base_triangles: usize) -> String {
    if report.iter().any(|l| l.contains("+displacement (tessellated")) {
        return "adaptive (tessellated)".into();
    }
    let triangles = report.iter().find_map(|l| l.strip_prefix("displacement of bumps: ")?.split(' ').next()?.parse::<usize>().ok());
    match (triangles, report.iter().any(|l| l.contains("+displacement (subdivided)"))) {
        (Some(t), true) => {
            let levels = ((t / base_triangles.max(1)).max(1) as f64).log(4.0).round() as u32;
            format!("adaptive (fell back to {levels} levels)")
        }
        _ => "adaptive (pipeline not reported)".into(),
    }
}

struct Measured {
    method: Method,
    label: String,
    prepared: PreparedScene,
    image: RgbImage,
    report: Vec<String>,
    triangles: usize,
    times: Vec<Duration>,
}

/// Runs the family.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let s = settings(quick);
    let renderer = Renderer::new(ctx, RenderOptions::default());

    let t = Instant::now();
    let big = scene(Method::Levels(REFERENCE_LEVELS), s.image * FACTOR)?;
    let reference_triangles = big.objects[0].mesh.triangle_count();
    let (frame, _, reference_report) = renderer.render_reported(&big)?;
    drop(big);
    let reference = rgb(&downsample(&frame, FACTOR).0);
    let reference_ms = t.elapsed().as_secs_f64() * 1e3;
    if !reference_report.iter().any(|l| l.contains("+displacement (subdivided)")) {
        return Err(Error::Usage(format!("bump chart: the reference did not draw displaced: {reference_report:?}")));
    }
    progress.step("bump", &format!("reference: {REFERENCE_LEVELS} levels at {FACTOR}x"));
    let t = Instant::now();
    let exact = raycast(s.image);
    let raycast_ms = t.elapsed().as_secs_f64() * 1e3;
    progress.step("bump", "CPU ray-cast");

    // Every scene prepared and drawn once (the first draw JITs the shaders on lavapipe) and
    // read back, then timed together below.
    let target = Target::new(ctx.device(), s.image, s.image, 1)?;
    let base_triangles = primitives::quad().triangle_count();
    let mut measured = Vec::new();
    for method in Method::all() {
        let scene = scene(method, s.image)?;
        let triangles = scene.objects[0].mesh.triangle_count();
        let prepared = renderer.prepare(&scene, &target)?;
        renderer.draw(&prepared, &target)?;
        let image = rgb(&renderer.read(&target)?);
        let report = prepared.report();
        let label = match method {
            Method::Adaptive => adaptive_label(&report, base_triangles),
            m => m.label(),
        };
        progress.step("bump", &label);
        measured.push(Measured { method, label, prepared, image, report, triangles, times: Vec::new() });
    }
    for _ in 0..s.rounds {
        for m in &mut measured {
            m.times.push(renderer.draw(&m.prepared, &target)?);
        }
    }
    progress.step("bump", "timing rounds");

    let ms: Vec<f64> = measured.iter_mut().map(|m| median_ms(std::mem::take(&mut m.times))).collect();
    let baseline = ms[0].max(1e-6);
    let mut points = Vec::new();
    for (m, &time_ms) in measured.iter().zip(&ms) {
        let (flip, rmse) = errors(&reference, &m.image);
        let (flip_raycast, rmse_raycast) = errors(&exact, &m.image);
        let mut params = json!({ "label": m.label });
        match m.method {
            Method::Parallax(n) => params["layers"] = json!(n),
            Method::Levels(n) => params["levels"] = json!(n),
            _ => {}
        }
        points.push(Point {
            spread: Default::default(),
            method: m.method.series().into(),
            params,
            time_ms,
            ratio: time_ms / baseline,
            flip,
            rmse,
            extra: json!({
                "mean_abs_linear": mean_abs_linear(&reference, &m.image),
                "flip_raycast": flip_raycast,
                "rmse_raycast": rmse_raycast,
                "mean_abs_linear_raycast": mean_abs_linear(&exact, &m.image),
                "triangles": m.triangles,
                "pipelines": m.report.first().cloned().unwrap_or_default(),
                "report": m.report,
            }),
        });
    }
    drop(measured);
    let (ref_flip, ref_rmse) = errors(&exact, &reference);
    Ok(Family {
        name: "bump".into(),
        title: "Bump, normal, parallax occlusion and displacement mapping of one height field".into(),
        note: format!(
            "The procedural bump grid ({CELLS}x{CELLS} hemispheres of radius 0.4 cell, a {TEXELS}^2 8-bit height texture) on the \
             1.4 x 1.4 quad, bump tops {TOP} world units, white and specular-free, lit by one directional light raking in from \
             the left at about 28 degrees, seen {TILT_DEG} degrees off the quad's normal, {i}x{i}, one sample. Methods: no map; \
             derivative bump (Mikkelsen 2010); the height field turned into a normal map at load; parallax occlusion at \
             {LAYERS:?} layers (the quad lifted to the bumps' top, since it takes the polygon as the field's top); displacement \
             on the quad subdivided {LEVELS:?} times on the CPU; and displacement with subdivide = \"adaptive\", labelled by the \
             pipeline the render reported. Left: FLIP against the same scene displaced on a mesh subdivided {REFERENCE_LEVELS} \
             times ({reference_triangles} triangles, a vertex a texel), rendered at {FACTOR}x the size and box-averaged in linear \
             light. Right: FLIP against a CPU ray-cast of the exact field (rays against the spheres and the floor in f64, exact \
             normals, the same Blinn-Phong light, 4x4 rays a pixel); that reference and the renderer's own differ by FLIP \
             {ref_flip:.3}. Both over the whole image, silhouettes included; the JSON also has the RMSE and the mean absolute \
             difference in linear light against each. x: GPU draw of the prepared scene (submit to fence), median of {r} \
             rounds in which every method draws once, as a ratio to no map.",
            i = s.image,
            r = s.rounds,
        ),
        reference: format!("displacement at {REFERENCE_LEVELS} levels, {FACTOR}x supersampled; and a CPU ray-cast of the exact field"),
        baseline: "no map".into(),
        device: ctx.adapter().name.clone(),
        quick,
        points,
        measurements: json!({
            "image": s.image,
            "rounds": s.rounds,
            "reference": { "levels": REFERENCE_LEVELS, "factor": FACTOR, "triangles": reference_triangles, "ms": reference_ms, "report": reference_report },
            "raycast": { "rays_per_pixel": 16, "ms": raycast_ms },
            "reference_vs_raycast": { "flip": ref_flip, "rmse": ref_rmse, "mean_abs_linear": mean_abs_linear(&exact, &reference) },
        }),
        conclusions: Vec::new(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ray_cast_meets_bump_tops_flanks_and_floor_where_the_height_function_says() {
        let cell = 2.0 * HALF / CELLS as f64;
        let down = DVec3::new(0.0, 0.0, -1.0);
        // Straight down onto a cell's centre: the top, facing up.
        let c = -HALF + 0.5 * cell;
        assert!((hit(DVec3::new(c, c, 5.0), down).unwrap() - DVec3::Z).length() < 1e-9);
        // Onto a flank: the normal is the height function's exact one.
        let (u, v) = (0.5 / CELLS as f64 + 0.08 / CELLS as f64, 0.5 / CELLS as f64);
        let n = hit(DVec3::new(-HALF + u * 2.0 * HALF, -HALF + v * 2.0 * HALF, 5.0), down).unwrap();
        let want = DVec3::from(ashlar::model::normal_map::bump_normal(u, v, CELLS));
        assert!((n - want).length() < 1e-9, "{n} vs {want}");
        // Between bumps the floor; off the quad nothing.
        assert_eq!(hit(DVec3::new(-HALF + 0.02, 0.0, 5.0), down), Some(DVec3::Z));
        assert_eq!(hit(DVec3::new(HALF + 0.01, 0.0, 5.0), down), None);
        // A grazing ray along the floor meets the first bump's side, not the floor behind it.
        let n = hit(DVec3::new(-2.0, c, 0.01), DVec3::X).unwrap();
        assert!(n.x < -0.99, "{n}");
    }

    #[test]
    fn the_adaptive_label_says_what_the_report_says() {
        let fell_back = ["pipelines: units0+displacement (subdivided)".to_string(), "displacement of bumps: 8192 triangles, 0 shared positions; ...".into()];
        assert_eq!(adaptive_label(&fell_back, 2), "adaptive (fell back to 6 levels)");
        assert_eq!(adaptive_label(&["pipelines: units0+displacement (tessellated, edges of 8 px)".to_string()], 2), "adaptive (tessellated)");
        assert_eq!(adaptive_label(&["pipelines: units0".to_string()], 2), "adaptive (pipeline not reported)");
    }
}
