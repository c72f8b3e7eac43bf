//! The `terrain` family (issue 13 §4): what level of detail buys. Full grids of 65² to 2049²
//! vertices against auto LOD (the chunked quadtree of `model/terrain_lod.rs`) at `pixel_error`
//! 0.5 to 8, on two terrains: the seed's fractal noise and a DEM-like height map the code makes
//! (ridges, a winding valley and noise, written as a 16-bit PNG and loaded back as a scene's
//! height map is). Each point is drawn from the same camera, timed against the 65² grid of
//! its terrain in the same run, and measured by FLIP against the full-resolution grid (one
//! vertex per texel) rendered at 4× the size and box-averaged. The fields are 1025² (2¹⁰ + 1),
//! so the grids of 2ᵏ + 1 vertices and every LOD patch sit exactly on texels; the 2049² grid
//! samples the field bilinearly between them.
//!
//! The chart has two panels, both with log x: FLIP against the frame-time ratio, and FLIP
//! against the triangles drawn (skirts included for LOD), each series a line in sweep order.

use std::path::Path;
use std::sync::Arc;

use glam::Vec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::json;

use ashlar::reference::downsample;
use super::{errors, median_ms, rgb, Family, Point, Progress};
use ashlar::gpu::Context;
use ashlar::model::noise::{Interp, Noise};
use ashlar::model::terrain::{HeightField, Resolution, Terrain, TerrainColor, TerrainNormals, TerrainShading};
use ashlar::model::{CameraSpec, Light, Object, Output, Scene, TextureSource, DEFAULT_AMBIENT};
use ashlar::render::{Frame, RenderOptions, Renderer, Target};
use crate::{Error, Result};

const FACTOR: u32 = 4;
const FULL: [u32; 6] = [65, 129, 257, 513, 1025, 2049];
const FULL_QUICK: [u32; 3] = [33, 65, 129];
const LOD: [f32; 5] = [0.5, 1.0, 2.0, 4.0, 8.0];
const LOD_QUICK: [f32; 2] = [1.0, 4.0];
/// The grid every ratio is relative to (its terrain's own, in the same run).
const BASELINE: u32 = 65;
/// Terrain extent and height, world units.
const SIZE: [f32; 2] = [100.0, 100.0];
const HEIGHT_SCALE: f32 = 20.0;
const BACKGROUND: [f32; 3] = [0.55, 0.68, 0.85];

struct Settings {
    /// Texels a side of both fields.
    field: u32,
    /// The target.
    image: [u32; 2],
    /// Timed draws a point (the median is its time).
    frames: usize,
}

fn settings(quick: bool) -> Settings {
    match quick {
        true => Settings { field: 129, image: [96, 96], frames: 3 },
        false => Settings { field: 1025, image: [384, 216], frames: 7 },
    }
}

fn sweep(quick: bool) -> (&'static [u32], &'static [f32]) {
    if quick { (&FULL_QUICK, &LOD_QUICK) } else { (&FULL, &LOD) }
}

/// Progress steps: per terrain, its field, reference, grids and LOD points.
pub fn steps(quick: bool) -> u64 {
    let (full, lod) = sweep(quick);
    2 * (3 + full.len() + lod.len()) as u64
}

/// The patches `method = "tessellation"` starts from, a side.
const TESS_PATCHES: u32 = 65;

/// The seed's fractal noise: period 6, 7 octaves, quintic.
fn noise_field(side: u32) -> Result<HeightField> {
    let noise = Noise { octaves: 7, seed: 3, gain: 0.55, ..Noise::new(2, 6, Interp::Quintic) };
    HeightField::from_noise(&noise, side).map_err(Error::Usage)
}

/// A DEM-like height in [0, 1] before normalising, at (u, v) in [0, 1]²: ridged crests (1 −
/// |sin|, sharpened) in three directions, a smooth valley winding across, and fine noise.
fn dem_height(noise: &Noise, u: f64, v: f64) -> f64 {
    use std::f64::consts::PI;
    let ridges = [(0.35f64, 3.0f64, 0.0f64, 0.5f64), (1.2, 5.0, 1.3, 0.3), (2.3, 9.0, 2.1, 0.2)];
    // Warped a little by the noise, so crests wander as eroded ones do.
    let w = noise.fractal([u * 4.0 + 17.0, v * 4.0 + 5.0, 0.0]) - 0.5;
    let mut r = 0.0;
    for (angle, freq, phase, amp) in ridges {
        let t = u * angle.cos() + v * angle.sin();
        r += amp * (1.0 - (PI * freq * t + phase + 1.5 * w).sin().abs()).powi(2);
    }
    let centre = 0.5 + 0.18 * (2.0 * PI * 1.3 * u).sin();
    let valley = (-((v - centre) / 0.1).powi(2)).exp();
    let detail = noise.fractal([u * 12.0, v * 12.0, 0.0]) - 0.5;
    0.7 * r * (1.0 - 0.8 * valley) + 0.2 * (1.0 - valley) + 0.25 * detail
}

/// The DEM-like field, `side`² texels, normalised to [0, 1] (split over the CPU's threads).
pub(crate) fn dem_field(side: u32) -> HeightField {
    let noise = Noise { octaves: 5, seed: 11, ..Noise::new(2, 64, Interp::Quintic) };
    let n = side as usize;
    let mut values = vec![0.0f32; n * n];
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get()).max(1);
    let band = n.div_ceil(threads).max(1);
    std::thread::scope(|s| {
        for (b, rows) in values.chunks_mut(band * n).enumerate() {
            let noise = &noise;
            s.spawn(move || {
                for (k, out) in rows.iter_mut().enumerate() {
                    let (i, j) = (k % n, b * band + k / n);
                    let d = (side - 1).max(1) as f64;
                    *out = dem_height(noise, i as f64 / d, j as f64 / d) as f32;
                }
            });
        }
    });
    let (lo, hi) = values.iter().fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let span = (hi - lo).max(1e-12);
    for v in &mut values {
        *v = (*v - lo) / span;
    }
    HeightField { width: side, height: side, values: Arc::new(values) }
}

/// `field` as a 16-bit greyscale PNG.
fn write_png16(field: &HeightField, path: &Path) -> Result<()> {
    let data: Vec<u16> = field.values.iter().map(|v| (v.clamp(0.0, 1.0) * 65535.0).round() as u16).collect();
    let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(field.width, field.height, data).ok_or_else(|| Error::Usage("height map size".into()))?;
    img.save(path).map_err(|e| Error::Usage(format!("writing {}: {e}", path.display())))
}

/// A height ramp (the seed's terrain texture), 256 × 1: sand, grass, rock, snow.
fn write_ramp(path: &Path) -> Result<()> {
    let stops: [(f32, [f32; 3]); 5] = [(0.0, [194.0, 178.0, 128.0]), (0.2, [86.0, 140.0, 60.0]), (0.55, [60.0, 100.0, 45.0]), (0.75, [120.0, 110.0, 100.0]), (1.0, [245.0, 245.0, 250.0])];
    let img = image::RgbImage::from_fn(256, 1, |x, _| {
        let t = x as f32 / 255.0;
        let k = stops.iter().rposition(|s| s.0 <= t).unwrap_or(0).min(stops.len() - 2);
        let (a, b) = (stops[k], stops[k + 1]);
        let f = ((t - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
        image::Rgb([0, 1, 2].map(|c| (a.1[c] + (b.1[c] - a.1[c]) * f).round() as u8))
    });
    img.save(path).map_err(|e| Error::Usage(format!("writing {}: {e}", path.display())))
}

/// One scene of the sweep: `base`'s field as a grid of `resolution`, or auto LOD at
/// `pixel_error`, coloured by the ramp, from the chart's camera.
fn scene(base: &Terrain, ramp: &Path, resolution: Resolution, pixel_error: f32, image: [u32; 2]) -> Scene {
    scene_of(Terrain { resolution, pixel_error, ..base.clone() }, ramp, image)
}

/// `method = "tessellation"` from 65² flat patches.
fn tessellated(base: &Terrain, ramp: &Path, image: [u32; 2]) -> Scene {
    scene_of(Terrain { resolution: Resolution::Fixed(TESS_PATCHES), tessellated: true, ..base.clone() }, ramp, image)
}

fn scene_of(t: Terrain, ramp: &Path, image: [u32; 2]) -> Scene {
    let n = match t.resolution {
        Resolution::Fixed(n) => n,
        Resolution::Auto => 65,
    };
    let mut mesh = if t.tessellated {
        let (mut m, d) = t.tessellation_patches(n);
        m.materials[0].displacement = Some(d);
        m
    } else {
        t.grid(n, n)
    };
    mesh.materials[0].terrain = Some(TerrainShading {
        color: Some(TerrainColor::Ramp(TextureSource::File(ramp.to_path_buf()))),
        detail: None,
        field: t.field.clone(),
        size: t.size,
        height_scale: t.height_scale,
        normals: t.normals,
    });
    let mut object = Object::new("terrain".into(), mesh);
    object.terrain = Some(Arc::new(t));
    Scene {
        output: Output { size: image, samples: 1, background: BACKGROUND },
        ambient: DEFAULT_AMBIENT,
        camera: Some(CameraSpec { eye: Vec3::new(-30.0, 26.0, 62.0), target: Vec3::new(4.0, 0.0, 0.0), up: Vec3::Y, fov_y: 45.0 }),
        lights: vec![Light { direction: Vec3::new(-0.6, -0.55, -0.5).normalize(), color: Vec3::new(1.0, 0.96, 0.9) }],
        objects: vec![object],
        environment: None,
        framing: Default::default(),
    }
}

/// What a prepared terrain drew, from the render report.
#[derive(Clone, Copy, Debug, Default)]
struct Drawn {
    vertices: u64,
    triangles: u64,
    bytes: u64,
    patches: Option<u64>,
    max_error_px: Option<f64>,
}

/// The numbers of `terrain NAME: V vertices, T triangles, B bytes ...` and, for LOD, `...
/// level of detail: P patches drawn ... largest projected error E px`.
fn drawn(report: &[String]) -> Drawn {
    let nums = |s: &str| -> Vec<f64> { s.split(|c: char| !(c.is_ascii_digit() || c == '.')).filter_map(|w| w.parse().ok()).collect() };
    let mut d = Drawn::default();
    for line in report.iter().filter(|l| l.starts_with("terrain ")) {
        if let Some((_, rest)) = line.split_once("level of detail: ") {
            let n = nums(rest);
            d.patches = n.first().map(|&p| p as u64);
            d.max_error_px = rest.split_once("largest projected error ").and_then(|(_, e)| nums(e).first().copied());
        } else if let Some((_, rest)) = line.split_once(": ") {
            if let [v, t, b, ..] = nums(rest)[..] {
                (d.vertices, d.triangles, d.bytes) = (v as u64, t as u64, b as u64);
            }
        }
    }
    d
}

/// As `filters::measure`, with what the terrain drew.
fn measure(renderer: &Renderer, target: &Target, scene: &Scene, frames: usize) -> Result<(Frame, f64, Drawn)> {
    let prepared = renderer.prepare(scene, target)?;
    let d = drawn(&prepared.report());
    renderer.draw(&prepared, target)?; // the first draw JITs the shaders on lavapipe
    let times = (0..frames).map(|_| renderer.draw(&prepared, target)).collect::<ashlar::Result<Vec<_>>>()?;
    Ok((renderer.read(target)?, median_ms(times), d))
}

/// 8 192 as "8.2k", 8 386 560 as "8.39M".
fn count(n: u64) -> String {
    match n {
        n if n >= 1_000_000 => format!("{:.2}M", n as f64 / 1e6),
        n if n >= 10_000 => format!("{:.0}k", n as f64 / 1e3),
        n if n >= 1_000 => format!("{:.1}k", n as f64 / 1e3),
        n => n.to_string(),
    }
}

/// One terrain's points: the reference, every grid and every LOD point, ratios to its 65².
fn sweep_terrain(renderer: &Renderer, ctx: &Context, quick: bool, name: &str, base: &Terrain, ramp: &Path, progress: &Progress) -> Result<Vec<Point>> {
    let s = settings(quick);
    let (full, lod) = sweep(quick);
    let side = base.field.width;
    let [w, h] = s.image;
    let (big, _) = renderer.render(&scene(base, ramp, Resolution::Fixed(side), 1.0, [w * FACTOR, h * FACTOR]))?;
    let reference = rgb(&downsample(&big, FACTOR).0);
    progress.step("terrain", &format!("{name}: {side}² reference at {FACTOR}x"));
    let target = Target::new(ctx.device(), w, h, 1)?;
    let mut points = Vec::new();
    for &n in full {
        let (frame, ms, d) = measure(renderer, &target, &scene(base, ramp, Resolution::Fixed(n), 1.0, s.image), s.frames)?;
        let (flip, rmse) = errors(&reference, &rgb(&frame));
        points.push(Point {
            spread: Default::default(),
            method: format!("full grid ({name})"),
            params: json!({ "label": count(d.triangles), "terrain": name, "resolution": n }),
            time_ms: ms,
            ratio: 0.0,
            flip,
            rmse,
            extra: json!({ "triangles": d.triangles, "vertices": d.vertices, "bytes": d.bytes }),
        });
        progress.step("terrain", &format!("{name}: {n}² grid"));
    }
    for &p in lod {
        let (frame, ms, d) = measure(renderer, &target, &scene(base, ramp, Resolution::Auto, p, s.image), s.frames)?;
        let (flip, rmse) = errors(&reference, &rgb(&frame));
        points.push(Point {
            spread: Default::default(),
            method: format!("auto LOD ({name})"),
            params: json!({ "label": count(d.triangles), "terrain": name, "pixel_error": p }),
            time_ms: ms,
            ratio: 0.0,
            flip,
            rmse,
            extra: json!({
                "triangles": d.triangles, "vertices": d.vertices, "bytes": d.bytes,
                "patches": d.patches, "max_error_px": d.max_error_px,
            }),
        });
        progress.step("terrain", &format!("{name}: LOD at {p} px"));
    }
    // Hardware tessellation, where the device has it: edges of TESS_EDGE_PIXELS on screen.
    if renderer.tessellation_available() {
        let (frame, ms, d) = measure(renderer, &target, &tessellated(base, ramp, s.image), s.frames)?;
        let (flip, rmse) = errors(&reference, &rgb(&frame));
        points.push(Point {
            spread: Default::default(),
            method: format!("tessellation ({name})"),
            params: json!({ "label": format!("{TESS_PATCHES}² patches"), "terrain": name, "patches": TESS_PATCHES }),
            time_ms: ms,
            ratio: 0.0,
            flip,
            rmse,
            extra: json!({ "triangles": d.triangles, "vertices": d.vertices, "bytes": d.bytes, "note": "triangles are the patches; the tessellator's own are not counted" }),
        });
    }
    progress.step("terrain", &format!("{name}: tessellation"));
    let base_ms = match points.iter().find(|p| p.params["resolution"] == BASELINE) {
        Some(b) => b.time_ms,
        None => measure(renderer, &target, &scene(base, ramp, Resolution::Fixed(BASELINE), 1.0, s.image), s.frames)?.1,
    }
    .max(1e-6);
    for p in &mut points {
        p.ratio = p.time_ms / base_ms;
    }
    Ok(points)
}

/// A folder for the chart's generated files, removed when dropped.
struct Scratch(std::path::PathBuf);

impl Scratch {
    fn new() -> Result<Self> {
        let dir = std::env::temp_dir().join(format!("ashlar-chart-terrain-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|source| Error::Io { path: dir.clone(), source })?;
        Ok(Self(dir))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs the family.
pub fn run(ctx: &Context, quick: bool, progress: &Progress) -> Result<Family> {
    let s = settings(quick);
    let dir = Scratch::new()?;
    let ramp = dir.0.join("ramp.png");
    write_ramp(&ramp)?;
    let renderer = Renderer::new(ctx, RenderOptions::default());
    let terrain = |source: &str, field: HeightField| Terrain {
        source: source.into(),
        field,
        size: SIZE,
        height_scale: HEIGHT_SCALE,
        resolution: Resolution::Auto,
        normals: TerrainNormals::Central,
        pixel_error: 1.0,
        skirts: true,
        tessellated: false,
    };
    let noise = terrain("noise", noise_field(s.field)?);
    progress.step("terrain", &format!("noise: {}² field", s.field));
    let mut points = sweep_terrain(&renderer, ctx, quick, "noise", &noise, &ramp, progress)?;
    drop(noise);
    let dem_path = dir.0.join("dem.png");
    write_png16(&dem_field(s.field), &dem_path)?;
    let dem = terrain("dem", HeightField::from_heights(ashlar::asset::heightmap::load(&dem_path)?));
    progress.step("terrain", &format!("dem: {}² field", s.field));
    points.extend(sweep_terrain(&renderer, ctx, quick, "dem", &dem, &ramp, progress)?);
    let (full, lod) = sweep(quick);
    let [w, h] = s.image;
    Ok(Family {
        name: "terrain".into(),
        title: "Terrain: full grids against level of detail".into(),
        note: format!(
            "Two {f}² height fields over 100 x 100 units at height_scale {HEIGHT_SCALE}: the seed's fractal noise (period 6, 7 octaves, \
             quintic) and a DEM-like map the code makes (ridged crests, a winding valley and noise, written as a 16-bit PNG and \
             loaded back), coloured by a height ramp, central-difference normals from the field, drawn at {w}x{h}, one sample, from \
             the camera of examples/terrain.toml. Full grids of {full:?} vertices a side against auto LOD (32-quad patches with \
             skirts, frustum culling) at pixel_error {lod:?}. The error is FLIP against the full-resolution grid ({f}², one vertex \
             per texel) rendered at {FACTOR}x the size and box-averaged; the ramp and normals come from the field texture, so what \
             differs is geometry (silhouettes, and where each texel lands). Each point is labelled with its triangles (LOD's skirts \
             included); time is the median of {frames} draws as a ratio to its terrain's {BASELINE}² grid in the same run (left), \
             and the right panel puts the triangles on x (for tessellation, the 65² patch grid's: the tessellator's own \
             triangles are not counted). Tessellation (method = \"tessellation\") raises 65² flat patches by the field in the \
             evaluation stage, cut to edges of 8 px on screen; it is charted where the device has tessellationShader.",
            f = s.field,
            frames = s.frames,
        ),
        reference: format!("full-resolution grid (one vertex per texel) at {FACTOR}x the size, box-averaged"),
        baseline: format!("{BASELINE}² full grid of the same terrain"),
        device: ctx.adapter().name.clone(),
        quick,
        points,
        measurements: json!({ "field": s.field, "image": s.image, "frames": s.frames }),
        conclusions: Vec::new(),
    })
}

// The chart: two log-x panels, frame-time ratio and triangles.

const CHART: (u32, u32) = (1400, 640);

fn colour(i: usize) -> RGBColor {
    [RGBColor(31, 119, 180), RGBColor(255, 127, 14), RGBColor(44, 160, 44), RGBColor(214, 39, 40)][i % 4]
}

fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    super::plot::log_range(values, 1.5, 0.1..10.0)
}

fn tick(v: &f64) -> String {
    match *v {
        v if v >= 1e6 => format!("{}M", v / 1e6),
        v if v >= 1e4 => format!("{}k", v / 1e3),
        v => super::plot::sig3(v, 6),
    }
}

fn triangles(p: &Point) -> f64 {
    p.extra.get("triangles").and_then(|t| t.as_f64()).unwrap_or(0.0)
}

/// A label for the right panel: the grid's side or LOD's pixel error.
fn setting(p: &Point) -> String {
    match (p.params.get("resolution"), p.params.get("pixel_error")) {
        (Some(r), _) => format!("{r}²"),
        (_, Some(e)) => format!("{e} px"),
        _ => String::new(),
    }
}

fn panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, f: &Family, x_desc: &str, x: &dyn Fn(&Point) -> f64, label: &dyn Fn(&Point) -> String, legend: bool) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let xr = log_range(f.points.iter().map(x));
    let y_max = (f.points.iter().map(|p| p.flip).fold(0.0f64, f64::max) * 1.15).max(1e-3);
    let mut chart = ChartBuilder::on(area).margin(14).x_label_area_size(44).y_label_area_size(64).build_cartesian_2d(xr.clone().log_scale(), 0.0..y_max).map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("FLIP mean vs reference")
        .label_style(("sans-serif", 13))
        .x_label_formatter(&tick)
        .light_line_style(WHITE)
        .draw()
        .map_err(e)?;
    for (si, name) in super::plot::methods(f).iter().enumerate() {
        let c = colour(si);
        let pts: Vec<&Point> = f.points.iter().filter(|p| p.method == *name).collect();
        let xy: Vec<(f64, f64)> = pts.iter().map(|p| (x(p).max(xr.start), p.flip)).collect();
        let lod = name.starts_with("auto LOD");
        chart
            .draw_series(LineSeries::new(xy.clone(), c.stroke_width(if lod { 1 } else { 2 })))
            .map_err(e)?
            .label(*name)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 18, y)], c.stroke_width(2)));
        if lod {
            chart.draw_series(xy.iter().map(|&(x, y)| TriangleMarker::new((x, y), 6, c.filled()))).map_err(e)?;
        } else {
            chart.draw_series(xy.iter().map(|&(x, y)| Circle::new((x, y), 4, c.filled()))).map_err(e)?;
        }
        for (p, &(x, y)) in pts.iter().zip(&xy) {
            super::overlay::tip(p, chart.backend_coord(&(x, y)), "FLIP mean vs reference");
            let style = ("sans-serif", 10).into_font().color(&RGBColor(70, 70, 70));
            chart.draw_series(std::iter::once(EmptyElement::at((x, y)) + Text::new(label(p), (6, if lod { 4 } else { -12 }), style))).map_err(e)?;
        }
    }
    if legend {
        super::plot::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Family) -> std::result::Result<(), String>
where
    DB::ErrorType: 'static,
{
    let label = |p: &Point| p.params.get("label").and_then(|l| l.as_str()).unwrap_or_default().to_string();
    super::plot::two_panels(root, f, |left, right| {
        panel(left, f, &format!("frame time / {} (log)", f.baseline), &|p: &Point| p.ratio, &label, true)?;
        panel(right, f, "triangles drawn (log)", &triangles, &setting, false)
    })
}

/// The chart as SVG text.
pub fn svg(f: &Family) -> Result<String> {
    super::plot::svg_of(f, CHART, |root| draw(root, f))
}

/// The chart as PNG bytes.
pub fn png(f: &Family) -> Result<Vec<u8>> {
    super::plot::png_of(f, CHART, |root| draw(root, f))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_report_lines_give_the_counts() {
        let report = [
            "pipelines: x".to_string(),
            "terrain terrain level of detail: 12 patches drawn (3 culled by the frustum), 25000 triangles (600 in skirts) of 2000000 in the full 1025x1025 grid; largest projected error 0.93 px (limit 1)".into(),
            "terrain terrain: 13000 vertices, 25000 triangles, 716000 bytes of vertex and index buffers uploaded".into(),
        ];
        let d = super::drawn(&report);
        assert_eq!((d.vertices, d.triangles, d.bytes, d.patches), (13000, 25000, 716000, Some(12)));
        assert_eq!(d.max_error_px, Some(0.93));
        assert_eq!(super::count(8192), "8.2k");
        assert_eq!(super::count(8_386_560), "8.39M");
    }

    #[test]
    fn the_dem_field_spans_zero_to_one() {
        let f = super::dem_field(33);
        let (lo, hi) = f.values.iter().fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        assert_eq!((lo, hi), (0.0, 1.0));
    }
}
