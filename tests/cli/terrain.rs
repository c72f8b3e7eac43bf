//! Height-map terrains in scenes: what loads, what is refused (naming the file or key), and
//! where terrains are known to break (issue 13 §5): flat fields, a single spike, 16-bit
//! extremes, non-square and 2×2 maps, a camera below the surface, and the field's edges.

use crate::common;

use std::path::{Path, PathBuf};

use ashlar::model::Scene;
use ashlar::{Frame, RenderOptions, Renderer};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ashlar-terrain-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn png16(path: &Path, w: u32, h: u32, f: impl Fn(u32, u32) -> u16) {
    let img = image::ImageBuffer::<image::Luma<u16>, _>::from_fn(w, h, |x, y| image::Luma([f(x, y)]));
    img.save(path).unwrap();
}

fn scene(d: &Path, terrain: &str, extra: &str) -> Result<Scene, String> {
    let text = format!(
        "[output]\nsize = [96, 64]\nsamples = 1\nbackground = [1.0, 0.0, 1.0]\n[camera]\neye = [0.0, 12.0, 26.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [[object]]\nmesh = {{ terrain = {{ {terrain} }} }}\n{extra}\n"
    );
    std::fs::write(d.join("s.toml"), text).unwrap();
    Scene::load(&d.join("s.toml")).map_err(|e| e.to_string())
}

fn finite_and_drawn(f: &Frame) -> usize {
    f.rgba.chunks_exact(4).filter(|p| p[..3] != [255, 0, 255]).count()
}

#[test]
fn bad_terrains_name_the_file_or_key() {
    let d = dir("bad");
    std::fs::write(d.join("not-an-image.png"), b"hello").unwrap();
    png16(&d.join("thin.png"), 1, 8, |_, _| 0);
    png16(&d.join("ok.png"), 4, 4, |x, y| (x * 1000 + y) as u16);
    let cases = [
        ("height = \"not-an-image.png\", size = [10.0, 10.0], height_scale = 1.0", "", "not-an-image.png"),
        ("height = \"thin.png\", size = [10.0, 10.0], height_scale = 1.0", "", "the height map is 1x8"),
        ("height = \"missing.png\", size = [10.0, 10.0], height_scale = 1.0", "", "missing.png not found"),
        ("height = \"ok.png\", size = [0.0, 10.0], height_scale = 1.0", "", "terrain `size` must be two finite numbers above 0"),
        ("height = \"ok.png\", size = [10.0, -1.0], height_scale = 1.0", "", "terrain `size` must be two finite numbers above 0"),
        ("height = \"ok.png\", size = [10.0, 10.0], height_scale = nan", "", "terrain `height_scale` must be finite"),
        ("height = \"ok.png\", size = [10.0, 10.0], height_scale = 1.0, resolution = 1", "", "terrain `resolution` must be 2..=8193"),
        ("height = \"ok.png\", size = [10.0, 10.0], height_scale = 1.0, resolution = 8194", "", "terrain `resolution` must be 2..=8193"),
        ("height = \"ok.png\", size = [10.0, 10.0], height_scale = 1.0, normals = \"fancy\"", "", "unknown terrain `normals`"),
        (
            "height = \"ok.png\", size = [10.0, 10.0], height_scale = 1.0",
            "[object.terrain_texture]\nlayers = [{ source = { color = [1.0, 1.0, 1.0, 1.0] } }, { source = { color = [1.0, 1.0, 1.0, 1.0] } }, { source = { color = [1.0, 1.0, 1.0, 1.0] } }, { source = { color = [1.0, 1.0, 1.0, 1.0] } }, { source = { color = [1.0, 1.0, 1.0, 1.0] } }]",
            "`layers` takes 1 to 4 layers",
        ),
        ("height = { noise = { dims = 3 } }, size = [10.0, 10.0], height_scale = 1.0", "", "a terrain's noise is 2D"),
    ];
    for (terrain, extra, want) in cases {
        let err = scene(&d, terrain, extra).unwrap_err();
        assert!(err.contains(want), "{terrain} {extra}: {err}");
        assert!(err.contains("s.toml") || err.contains(".png"), "names the file: {err}");
    }
    // The CLI: exit 2, the key named, and no partial output.
    std::fs::write(d.join("bad.toml"), "[[object]]\nmesh = { terrain = { height = \"ok.png\", size = [10.0, 10.0], height_scale = nan } }\n").unwrap();
    let o = common::ashlar(&d, &["render", "bad.toml", "-o", "out.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("height_scale"));
    assert!(!d.join("out.png").exists());
}

#[test]
fn sixteen_bit_extremes_place_the_grid_exactly() {
    let d = dir("extremes");
    // 0 and 65535 alternate, with a ramp between: the grid's y is v / 65535 · height_scale.
    png16(&d.join("h.png"), 5, 3, |x, y| [0u16, 65535, 1, 65534, 32768][((x + y) % 5) as usize]);
    let s = scene(&d, "height = \"h.png\", size = [8.0, 4.0], height_scale = 10.0, resolution = 5", "").unwrap();
    let t = s.objects[0].terrain.clone().unwrap();
    assert_eq!((t.field.width, t.field.height), (5, 3), "non-square kept");
    // resolution 5 on a 5x3 field: a 5x5 grid, rows sampled bilinearly between the 3 texel rows.
    let m = &s.objects[0].mesh;
    assert_eq!(m.positions.len(), 25);
    for (k, p) in m.positions.iter().enumerate().filter(|(k, _)| (k / 5) % 2 == 0) {
        let (i, row) = ((k % 5) as u32, (k / 5) as u32 / 2);
        let v = [0u16, 65535, 1, 65534, 32768][((i + row) % 5) as usize];
        assert_eq!(p[1], (v as f32 / 65535.0) * 10.0, "grid point ({i}, {row}) at y = v/65535 · 10");
        assert_eq!(p[0], -4.0 + i as f32 * 2.0);
    }
    let b = m.bounds().unwrap();
    assert_eq!((b.min.y, b.max.y), (0.0, 10.0), "0 and 65535 reach the ends exactly");
}

#[test]
fn degenerate_fields_render_finite_and_lit() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let d = dir("degenerate");
    png16(&d.join("flat.png"), 9, 9, |_, _| 20000);
    png16(&d.join("spike.png"), 9, 9, |x, y| if (x, y) == (4, 4) { 65535 } else { 0 });
    png16(&d.join("tiny.png"), 2, 2, |x, y| ((x + y) * 20000) as u16);
    png16(&d.join("wide.png"), 17, 3, |x, _| (x * 3000) as u16);
    for (name, file, res) in [("flat", "flat.png", "9"), ("spike", "spike.png", "9"), ("2x2", "tiny.png", "2"), ("non-square", "wide.png", "17")] {
        let s = scene(&d, &format!("height = \"{file}\", size = [20.0, 20.0], height_scale = 6.0, resolution = {res}"), "").unwrap();
        let (f, _) = renderer.render(&s).unwrap();
        assert!(finite_and_drawn(&f) > 200, "{name}: the terrain shows ({} pixels)", finite_and_drawn(&f));
        if name == "flat" {
            // A flat field's normals are exactly up and the headlight is directional (Ks 0):
            // one colour over the whole terrain, away from the MSAA-free silhouette.
            let drawn: Vec<&[u8]> = f.rgba.chunks_exact(4).filter(|p| p[..3] != [255, 0, 255]).collect();
            let (lo, hi) = drawn.iter().fold((255u8, 0u8), |(lo, hi), p| (lo.min(p[1]), hi.max(p[1])));
            eprintln!("flat: green {lo}..{hi}");
            assert!(hi - lo <= 1, "flat: green spread {lo}..{hi}");
        }
    }
    // A camera below the surface sees the underside (two-sided), finite.
    let mut s = scene(&d, "height = \"flat.png\", size = [20.0, 20.0], height_scale = 6.0, resolution = 9", "").unwrap();
    s.camera = Some(ashlar::model::CameraSpec { eye: glam::Vec3::new(0.0, -3.0, 5.0), target: glam::Vec3::new(0.0, 0.0, 0.0), up: glam::Vec3::Y, fov_y: 60.0 });
    let (f, _) = renderer.render(&s).unwrap();
    assert!(finite_and_drawn(&f) > 200, "from below: {} pixels", finite_and_drawn(&f));
    common::finish(ctx);
}

/// The field's edges: bright left columns (an eighth of the field) and a dark remainder. The
/// texture coordinate puts the terrain's edges on the outermost texel centres, so bilinear
/// filtering at level 0 never reaches past them, and the field sampler clamps. Seen from above,
/// magnified at the right edge (a texel covers several pixels) and minified as a whole: the
/// right edge is the dark value exactly, the left the bright one. The CPU side (normals
/// one-sided at the edges, bilinear heights clamped) is in `model::terrain`'s unit tests.
#[test]
fn the_edges_clamp_and_never_wrap() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let d = dir("edges");
    png16(&d.join("edge.png"), 64, 64, |x, _| if x < 8 { 65535 } else { 0 });
    image::RgbImage::from_raw(2, 1, vec![0, 0, 0, 255, 255, 255]).unwrap().save(d.join("ramp.png")).unwrap();
    let base = scene(&d, "height = \"edge.png\", size = [20.0, 20.0], height_scale = 0.001, resolution = 64", "unlit = true\n[object.terrain_texture]\nramp = \"ramp.png\"").unwrap();
    for (label, eye, target) in [("whole", glam::Vec3::new(0.0, 300.0, 0.0), glam::Vec3::ZERO), ("right edge", glam::Vec3::new(9.0, 4.0, 0.0), glam::Vec3::new(9.0, 0.0, 0.0))] {
        let mut s = base.clone();
        s.camera = Some(ashlar::model::CameraSpec { eye, target, up: glam::Vec3::NEG_Z, fov_y: 20.0 });
        let (f, _) = renderer.render(&s).unwrap();
        let (w, h) = (f.width as usize, f.height as usize);
        let px = |x: usize, y: usize| &f.rgba[(y * w + x) * 4..][..3];
        let drawn = |x: usize| (0..h).any(|y| px(x, y) != [255, 0, 255]);
        let right = (0..w).rev().find(|&x| drawn(x)).unwrap();
        let column = |x: usize| {
            let ys: Vec<usize> = (0..h).filter(|&y| px(x, y) != [255, 0, 255]).collect();
            ys.iter().map(|&y| px(x, y)[0] as f64).sum::<f64>() / ys.len() as f64
        };
        let r = column(right);
        eprintln!("{label}: right edge column {right}: {r:.1}");
        assert!(r == 0.0, "{label}: the right edge is the dark value exactly: {r}");
        if label == "whole" {
            let left = (0..w).find(|&x| drawn(x)).unwrap();
            assert!(right - left > 6, "the terrain spans {left}..{right}");
            assert!(column(left) > 40.0, "the bright left columns show: {}", column(left));
        }
    }
    common::finish(ctx);
}

/// Cracks between patches of different levels: the background is a marker colour and the
/// camera looks down across the terrain at a grazing angle, so the terrain, a single sheet with
/// nothing under it, fills the view and any hole shows the marker. Inside the silhouette of
/// the full-resolution grid (eroded by the pixel error plus one, where a coarser horizon may
/// legitimately sit lower) no marker pixel may appear, at any `pixel_error`. With skirts
/// removed (`skirts = false`, a debugging key) the same views must show cracks: the test can fail.
#[test]
fn no_cracks_at_any_pixel_error_and_cracks_without_skirts() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let d = dir("cracks");
    // Ridges of several wavelengths: patch levels differ across the view.
    png16(&d.join("ridges.png"), 257, 257, |x, y| {
        let (u, v) = (x as f64 / 256.0, y as f64 / 256.0);
        let h = 0.5 + 0.22 * (u * 9.0).sin() * (v * 7.0).cos() + 0.12 * (u * 31.0 + v * 17.0).sin() + 0.06 * (u * 83.0).cos() * (v * 61.0).sin();
        (h.clamp(0.0, 1.0) * 65535.0) as u16
    });
    let view = |terrain: &str| -> Frame {
        let mut s = scene(&d, terrain, "").unwrap();
        s.output.size = [384, 256];
        s.camera = Some(ashlar::model::CameraSpec { eye: glam::Vec3::new(-6.0, 16.0, 34.0), target: glam::Vec3::new(4.0, 2.0, -18.0), up: glam::Vec3::Y, fov_y: 50.0 });
        renderer.render(&s).unwrap().0
    };
    let field = "height = \"ridges.png\", size = [100.0, 100.0], height_scale = 14.0";
    let full = view(&format!("{field}, resolution = 257"));
    let (w, h) = (full.width as i64, full.height as i64);
    let marker = |f: &Frame, x: i64, y: i64| f.rgba[((y * w + x) * 4) as usize..][..3] == [255, 0, 255];
    let mut inside_total = 0;
    for (pixel_error, skirts) in [(0.5f32, true), (1.0, true), (4.0, true), (16.0, true), (16.0, false), (4.0, false)] {
        let lod = view(&format!("{field}, pixel_error = {pixel_error}, skirts = {skirts}"));
        let r = pixel_error.ceil() as i64 + 1;
        // Inside: every pixel within r of it is terrain in the full-resolution render.
        let inside = |x: i64, y: i64| (-r..=r).all(|dy| (-r..=r).all(|dx| {
            let (a, b) = (x + dx, y + dy);
            a >= 0 && b >= 0 && a < w && b < h && !marker(&full, a, b)
        }));
        let (mut cracks, mut n) = (0, 0);
        for y in 0..h {
            for x in 0..w {
                if inside(x, y) {
                    n += 1;
                    cracks += marker(&lod, x, y) as usize;
                }
            }
        }
        eprintln!("pixel_error {pixel_error}, skirts {skirts}: {cracks} marker pixels of {n} inside");
        assert!(n > (w * h / 6) as usize, "the terrain fills most of the view: {n}");
        inside_total += n;
        if skirts {
            assert_eq!(cracks, 0, "pixel_error {pixel_error}: cracks show through");
        } else {
            // Measured 13 and 19 marker pixels at 4 and 16 px: the test can fail.
            assert!(cracks > 0, "pixel_error {pixel_error} without skirts must crack (else this test could not fail)");
        }
    }
    assert!(inside_total > 0);
    // Tessellation's edge levels depend on each edge's two ends alone, so patches agree on
    // their shared edges: no cracks either (inside the full grid's silhouette eroded by the
    // 8 px edge length plus one, where the cut surface may sit lower), and near the full grid.
    let tess = view(&format!("{field}, method = \"tessellation\", resolution = 65"));
    let r = 9;
    let inside = |x: i64, y: i64| (-r..=r).all(|dy| (-r..=r).all(|dx| {
        let (a, b) = (x + dx, y + dy);
        a >= 0 && b >= 0 && a < w && b < h && !marker(&full, a, b)
    }));
    let cracks = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).filter(|&(x, y)| inside(x, y) && marker(&tess, x, y)).count();
    let rgb = |f: &Frame| image::RgbImage::from_raw(f.width, f.height, f.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()).unwrap();
    let flip = ashlar_diff::flip(&rgb(&full), &rgb(&tess), ashlar_diff::defaults::PPD, &[]).0.mean;
    eprintln!("tessellation from 65² patches: {cracks} marker pixels inside, FLIP {flip:.4} against the full grid");
    assert_eq!(cracks, 0, "tessellation shows through");
    // Measured 0.024 (33² patches: 0.138, their 8 px edges too coarse for these ridges).
    assert!(flip < 0.05, "tessellation against the full grid: FLIP {flip}");
    common::finish(ctx);
}

/// Skirts pass for the surface beside them (issue 22 §6), on `examples/terrain.toml` (noise,
/// ramp and a tiled detail texture) at `pixel_error = 8`. A skirt's pixels are those that
/// change when skirts are removed; against the full grid and against the LOD surface beside
/// them:
/// - each is within what moving the full grid by the pixel error can do: every channel inside
///   the range the full-grid render takes within that radius (plus 3/255 for rounding);
/// - each is shaded like the LOD surface within 2 px of it (away from the background): a skirt
///   that took its own texture derivatives (vertical, or edge-on, so its mip is not the
///   surface's) showed as a lighter or darker line;
/// - few hang below the terrain's edge (2 px or more outside the full grid's silhouette).
///
/// Measured before the fix (skirts with their own derivatives, each hanging by its side's
/// worst error): 303 skirt pixels, 5 unlike the full grid, 6 unlike the surface beside them,
/// 45 below the edge. Now (the surface's derivatives; each vertex hangs by the gap its drawn
/// neighbour leaves there): 247, 0, 0 and 10 (sides whose neighbour is finer, where the
/// bound is the patch's own edge error in the segment).
#[test]
fn skirts_pass_for_the_surface_beside_them() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let d = dir("skirts");
    let examples = common::manifest_dir().join("examples");
    for f in ["terrain-ramp.png", "terrain-detail.png"] {
        std::fs::copy(examples.join(f), d.join(f)).unwrap();
    }
    let view = |extra: &str| -> Frame {
        let text = format!(
            "[output]\nsize = [640, 360]\nbackground = [1.0, 0.0, 1.0]\n[camera]\neye = [-30.0, 26.0, 62.0]\ntarget = [4.0, 0.0, 0.0]\nfov_y = 45.0\n\
             [[light]]\ndirection = [-0.6, -0.55, -0.5]\ncolor = [1.0, 0.96, 0.9]\n[[object]]\n\
             mesh = {{ terrain = {{ height = {{ noise = {{ dims = 2, size = 512, period = 6, octaves = 7, interp = \"quintic\", seed = 3, gain = 0.55 }} }}, size = [100.0, 100.0], height_scale = 22.0, normals = \"sobel\", {extra} }} }}\n\
             [object.terrain_texture]\nramp = \"terrain-ramp.png\"\ndetail = {{ source = \"terrain-detail.png\", uv_scale = [48.0, 48.0] }}\n"
        );
        std::fs::write(d.join("s.toml"), text).unwrap();
        renderer.render(&Scene::load(&d.join("s.toml")).unwrap()).unwrap().0
    };
    let pixel_error = 8.0f32;
    let full = view("resolution = 512");
    let lod = view(&format!("pixel_error = {pixel_error}"));
    let bare = view(&format!("pixel_error = {pixel_error}, skirts = false"));
    let (w, h) = (full.width as i64, full.height as i64);
    let px = |f: &Frame, x: i64, y: i64| -> [i64; 3] { std::array::from_fn(|c| f.rgba[((y * w + x) * 4) as usize + c] as i64) };
    let background = |f: &Frame, x: i64, y: i64| px(f, x, y) == [255, 0, 255];
    let square = |x: i64, y: i64, r: i64| {
        let (x0, x1, y0, y1) = ((x - r).max(0), (x + r).min(w - 1), (y - r).max(0), (y + r).min(h - 1));
        (y0..=y1).flat_map(move |b| (x0..=x1).map(move |a| (a, b)))
    };
    let near = |x: i64, y: i64, r: i64| square(x, y, r).filter(move |&(a, b)| (a - x) * (a - x) + (b - y) * (b - y) <= r * r);
    // How far `p` is outside the range of the colours at `points`, worst channel.
    let beyond = |p: [i64; 3], points: &mut dyn Iterator<Item = [i64; 3]>| -> Option<i64> {
        let (mut lo, mut hi) = ([i64::MAX; 3], [i64::MIN; 3]);
        for q in points {
            for c in 0..3 {
                lo[c] = lo[c].min(q[c]);
                hi[c] = hi[c].max(q[c]);
            }
        }
        (lo[0] <= hi[0]).then(|| (0..3).map(|c| (lo[c] - p[c]).max(p[c] - hi[c])).max().unwrap())
    };
    let r = pixel_error.ceil() as i64;
    let (mut skirt, mut unlike_full, mut unlike_beside, mut below) = (0, 0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let p = px(&lod, x, y);
            if p == px(&bare, x, y) {
                continue;
            }
            skirt += 1;
            if beyond(p, &mut near(x, y, r).map(|(a, b)| px(&full, a, b))).unwrap() > 3 {
                unlike_full += 1;
            }
            if square(x, y, 1).all(|(a, b)| background(&full, a, b)) {
                below += 1;
            }
            if square(x, y, 2).any(|(a, b)| background(&lod, a, b)) {
                continue;
            }
            let mut beside = square(x, y, 2).filter(|&(a, b)| px(&lod, a, b) == px(&bare, a, b)).map(|(a, b)| px(&lod, a, b));
            if beyond(p, &mut beside).is_some_and(|b| b > 4) {
                unlike_beside += 1;
            }
        }
    }
    eprintln!("{skirt} pixels show a skirt: {unlike_full} unlike the full grid within {r} px, {unlike_beside} unlike the surface beside them, {below} below the terrain's edge");
    assert!(skirt > 100, "the view must show skirts for this test to mean anything: {skirt} pixels");
    assert_eq!(unlike_full, 0, "skirts unlike the full grid within the pixel error");
    assert_eq!(unlike_beside, 0, "skirts shaded unlike the surface beside them");
    assert!(below <= 16, "{below} skirt pixels below the terrain's edge");
    common::finish(ctx);
}

/// The layered terrain under the courtyard's irradiance (sand, grass by slope, rock, snow),
/// against its golden; the noise terrain with a ramp and detail is `examples/terrain.toml`'s.
#[test]
fn a_layered_terrain_under_the_courtyard_matches_its_golden() {
    let ctx = common::context(None);
    let scene = Scene::load(&common::asset("hdri/courtyard-terrain.toml")).unwrap();
    let (frame, _, report) = Renderer::new(&ctx, RenderOptions::default()).render_reported(&scene).unwrap();
    assert!(report.iter().any(|l| l.contains("+terrain (layers)")), "{report:?}");
    common::golden::check("courtyard-terrain", &frame);
    common::finish(ctx);
}
