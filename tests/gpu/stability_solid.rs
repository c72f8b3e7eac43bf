//! Where solid textures are known to break (the stability list of `tests/stability.rs`, solid
//! part; the noise itself is in `tests/stability_noise.rs`): octaves far finer than a pixel,
//! objects with no extent along an axis, and a stored volume read at the object's bounds
//! (`tests/solid.rs` measures that one against the f64 reference, pixel by pixel).

use crate::common;

use ashlar::model::{Scene, SolidStorage};
use ashlar::{Frame, RenderOptions, Renderer};

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ashlar-stability-solid-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scene(name: &str, size: u32, body: &str, object: &str, camera: &str) -> Scene {
    let d = dir(name);
    let text = format!("[output]\nsize = [{size}, {size}]\nsamples = 1\n{camera}\n[[object]]\n{object}\nunlit = true\n[object.solid]\n{body}\n");
    std::fs::write(d.join("s.toml"), text).unwrap();
    Scene::load(&d.join("s.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn rgb(f: &Frame) -> image::RgbImage {
    image::RgbImage::from_raw(f.width, f.height, f.rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()).unwrap()
}

/// RMSE in linear light, 0..1.
fn rmse(a: &Frame, b: &Frame) -> f64 {
    let lin = |v: u8| {
        let c = v as f64 / 255.0;
        if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
    };
    let n = a.rgba.len() / 4 * 3;
    let sum: f64 = a.rgba.chunks_exact(4).zip(b.rgba.chunks_exact(4)).map(|(p, q)| (0..3).map(|c| (lin(p[c]) - lin(q[c])).powi(2)).sum::<f64>()).sum();
    (sum / n as f64).sqrt()
}

fn flip(a: &Frame, b: &Frame) -> f64 {
    ashlar_diff::flip(&rgb(a), &rgb(b), ashlar_diff::defaults::PPD, &[]).0.mean
}

/// 16 octaves of noise on a plane receding to the horizon: most octaves are far below a pixel
/// over most of the image. Unfaded they alias, folding their energy into false coarse
/// patterns (moiré and, in motion, shimmer); faded to their mean below the footprint (the
/// default `band_limit`) the image is closer to what an average over each pixel shows. Both
/// are measured against the unfaded render at 8× the size box-averaged (64 samples a pixel).
///
/// With the default gain ½ the octaves below a pixel carry little energy (octave 6 has 1/64 of
/// octave 0's amplitude) and the two differ little; gain 0.85 makes them matter. Measured on
/// lavapipe: RMSE 0.0196 band-limited against 0.0263 unfaded, FLIP 0.0234 against 0.0289.
/// The fade band was chosen here: fading from 1 to 2 cells of footprint gave RMSE 0.0196, from
/// ½ to 1 0.0195 (but FLIP 0.0248), from 1 to 3 0.0198. A first version, footprint taken as
/// the longer screen derivative and fading from ½ to 1 cell, was worse than no fading (FLIP
/// 0.0333 against 0.0263, gain ½, 16-sample reference): at a grazing view the long side of
/// the footprint faded detail the short side still resolves.
#[test]
fn octaves_below_the_pixel_fade_rather_than_alias() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let camera = "[camera]\neye = [0.0, 0.25, 9.5]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 50.0";
    let object = "mesh = \"plane\"";
    let body = |limit: bool| format!("pattern = \"noise\"\ncolors = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]\nnoise = {{ octaves = 16, scale = 24.0, period = 256, gain = 0.85 }}\nband_limit = {limit}");
    let big = scene("ref", 768, &body(false), object, camera);
    let (reference, _) = renderer.render(&big).unwrap();
    let (reference, _) = ashlar::reference::downsample(&reference, 8);
    let (faded, _) = renderer.render(&scene("faded", 96, &body(true), object, camera)).unwrap();
    let (aliased, _) = renderer.render(&scene("aliased", 96, &body(false), object, camera)).unwrap();
    let (f, a) = (flip(&reference, &faded), flip(&reference, &aliased));
    let (rf, ra) = (rmse(&reference, &faded), rmse(&reference, &aliased));
    eprintln!("16 octaves against the 64-sample reference: band-limited FLIP {f:.4} RMSE {rf:.4}, unfaded FLIP {a:.4} RMSE {ra:.4}");
    assert!(rf < 0.85 * ra && f < 0.9 * a, "band limiting should be closer to the pixel average: RMSE {rf} against {ra}, FLIP {f} against {a}");
    common::finish(ctx);
}

/// Objects with no extent along x, y or z (a quad turned each way): the pattern space divides
/// by the longest half-extent only, a stored volume holds one voxel along the flat axis, and
/// the stored render matches the procedural one. 192 px over the quad keeps the 128 voxels
/// near magnification; at 96 px trilinear minification of the obliquely seen quads blurred
/// their bands (FLIP up to 0.04), which is filtering, not the flat axis.
#[test]
fn flat_objects_along_each_axis_keep_their_pattern() {
    let ctx = common::context(None);
    let renderer = Renderer::new(&ctx, RenderOptions::default());
    let camera = "[camera]\neye = [1.3, 1.1, 1.6]\ntarget = [0.0, 0.0, 0.0]";
    for (axis, rotate, voxels) in [("z", "[0.0, 0.0, 0.0]", "128x128x1"), ("x", "[0.0, 90.0, 0.0]", "1x128x128"), ("y", "[90.0, 0.0, 0.0]", "128x1x128")] {
        let body = "pattern = \"marble\"\nring_scale = 1.0\nturbulence = 0.5\nnoise = { octaves = 3 }";
        // The quad's own vertices are flat in z; turning the *mesh data* is what moves the
        // flat axis, so bake the rotation into an OBJ rather than the transform.
        let d = dir(&format!("flat-{axis}"));
        let r: [f32; 3] = serde_json::from_str(rotate).unwrap();
        let m = glam::Mat4::from_euler(glam::EulerRot::ZYX, r[2].to_radians(), r[1].to_radians(), r[0].to_radians());
        let mut obj = String::new();
        for p in [[-0.7f32, -0.7, 0.0], [0.7, -0.7, 0.0], [0.7, 0.7, 0.0], [-0.7, 0.7, 0.0]] {
            let q = m.transform_point3(glam::Vec3::from(p));
            obj.push_str(&format!("v {} {} {}\n", q.x, q.y, q.z));
        }
        obj.push_str("f 1 2 3 4\n");
        std::fs::write(d.join("flat.obj"), obj).unwrap();
        let object = "mesh = \"flat.obj\"";
        let mut procedural = scene(&format!("flat-{axis}"), 192, body, object, camera);
        procedural.objects[0].mesh.materials[0].unlit = true;
        let mut stored = procedural.clone();
        stored.objects[0].mesh.materials[0].solid.as_mut().unwrap().storage = SolidStorage::Voxels { resolution: 128 };
        let (a, _) = renderer.render(&procedural).unwrap();
        let (b, _, report) = renderer.render_reported(&stored).unwrap();
        assert!(report.iter().any(|l| l.contains(&format!("3D image {voxels} "))), "{axis}: {report:?}");
        let drawn = a.rgba.chunks_exact(4).filter(|p| p[..3] != a.rgba[..3]).count();
        assert!(drawn > 1000, "{axis}: the quad covers {drawn} pixels");
        let worst = a.rgba.iter().zip(&b.rgba).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
        let f = flip(&a, &b);
        eprintln!("flat along {axis}: stored against procedural max {worst} steps, FLIP {f:.4}");
        assert!(f < 0.01, "{axis}: FLIP {f}, max {worst}");
    }
    common::finish(ctx);
}
