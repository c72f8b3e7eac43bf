//! Meshes and helpers for the baking tests: an analytic bumpy sphere with exact normals on
//! the built-in sphere's (u, v) layout, OBJ writing, and running bake-normals and render.

use std::f64::consts::PI;
use std::path::Path;

use ashlar_tools::obj_write::{obj_text, ObjWrite};
use ashlar::model::{primitives, Mesh};

/// Bump height at (u, v) of the built-in sphere's layout: lon = 2πu, lat = (v − ½)π; zero
/// at the poles (cos² lat), so the pole fans stay smooth.
pub fn bump(u: f64, v: f64, amplitude: f64) -> f64 {
    let (lon, lat) = (2.0 * PI * u, (v - 0.5) * PI);
    amplitude * lat.cos().powi(2) * (6.0 * lon).sin() * (5.0 * lat).sin()
}

/// The bumpy sphere's point: the built-in sphere's direction times 1 + bump.
pub fn point(u: f64, v: f64, amplitude: f64) -> [f64; 3] {
    let (lon, lat) = (2.0 * PI * u, (v - 0.5) * PI);
    let r = 1.0 + bump(u, v, amplitude);
    [-lat.cos() * lon.cos() * r, lat.sin() * r, lat.cos() * lon.sin() * r]
}

/// The exact outward normal by central differences of the point in (u, v), in f64; the
/// radial direction at the poles, where ∂P/∂u vanishes.
pub fn normal(u: f64, v: f64, amplitude: f64) -> [f64; 3] {
    let h = 1e-6;
    let d = |a: [f64; 3], b: [f64; 3]| [0, 1, 2].map(|k| (a[k] - b[k]) / (2.0 * h));
    let du = d(point(u + h, v, amplitude), point(u - h, v, amplitude));
    let dv = d(point(u, v + h, amplitude), point(u, v - h, amplitude));
    // The sphere's u runs clockwise seen from +y (x = −cos, z = +sin): ∂u × ∂v points in.
    let c = [dv[1] * du[2] - dv[2] * du[1], dv[2] * du[0] - dv[0] * du[2], dv[0] * du[1] - dv[1] * du[0]];
    let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    let p = point(u, v, amplitude);
    let outward = if p[0] * c[0] + p[1] * c[1] + p[2] * c[2] < 0.0 { -1.0 } else { 1.0 };
    if l < 1e-9 {
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        return p.map(|x| x / r);
    }
    c.map(|x| outward * x / l)
}

/// The built-in sphere at `slices` × `stacks`, each vertex moved onto the bumpy sphere with
/// its exact normal; `amplitude` 0 is the plain sphere.
pub fn bumpy_sphere(slices: u32, stacks: u32, amplitude: f64) -> Mesh {
    let mut m = primitives::sphere(slices, stacks);
    let uvs = m.texcoords.clone().unwrap();
    for (i, t) in uvs.iter().enumerate() {
        let (u, v) = (t[0] as f64, t[1] as f64);
        m.positions[i] = point(u, v, amplitude).map(|x| x as f32);
        m.normals[i] = normal(u, v, amplitude).map(|x| x as f32);
    }
    m
}

/// Writes `mesh` as OBJ (v welded, vt, vn) with no materials.
pub fn write_obj(path: &Path, mesh: &Mesh) {
    let text = obj_text(mesh, &ObjWrite { texcoords: true, normals: true, weld_positions: true, ..Default::default() });
    std::fs::write(path, text).unwrap();
}

/// Runs `ashlar bake-normals` in `dir`; returns (success, stdout, stderr).
pub fn bake(dir: &Path, args: &[&str]) -> (bool, String, String) {
    let mut all = vec!["bake-normals"];
    all.extend_from_slice(args);
    let o = super::ashlar(dir, &all);
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// The `no hit: N texels` figure bake-normals printed.
pub fn no_hit(stdout: &str) -> usize {
    let line = stdout.lines().find(|l| l.starts_with("no hit: ")).unwrap_or_else(|| panic!("no `no hit` line in {stdout:?}"));
    line["no hit: ".len()..].trim_end_matches(" texels").parse().unwrap()
}

/// The scene that draws `mesh` (an OBJ in the same folder) lit from the upper left, with
/// `map` as its normal map if given, read in `tangents`.
pub fn scene(mesh: &str, map: Option<(&str, &str)>, size: u32, eye: [f32; 3]) -> String {
    let mut s = format!(
        "[output]\nsize = [{size}, {size}]\n[camera]\neye = {eye:?}\ntarget = [0.0, 0.0, 0.0]\nfov_y = 40.0\n\
         [[light]]\ndirection = [0.6, -0.5, -0.6]\ncolor = [1.0, 1.0, 1.0]\n[[object]]\nmesh = \"{mesh}\"\n"
    );
    if let Some((png, tangents)) = map {
        s.push_str(&format!("[object.normal_map]\nsource = \"{png}\"\ntangents = \"{tangents}\"\n"));
    }
    s
}

/// Renders `toml` (written to `dir/name.toml`) to `dir/name.png` and loads it.
pub fn render(dir: &Path, name: &str, toml: &str) -> image::RgbImage {
    std::fs::write(dir.join(format!("{name}.toml")), toml).unwrap();
    let out = format!("{name}.png");
    let o = super::ashlar(dir, &["render", &format!("{name}.toml"), "-o", &out]);
    assert!(o.status.success(), "render {name}: {}", String::from_utf8_lossy(&o.stderr));
    image::open(dir.join(out)).unwrap().to_rgb8()
}

/// FLIP mean between two images.
pub fn flip(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    ashlar_diff::flip(a, b, ashlar_diff::defaults::PPD, &[]).0.mean
}
