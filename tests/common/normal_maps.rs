//! The normal-mapped quad the normal-map and stability tests share: the procedural bump grid
//! (exact normals) on a quad facing the camera, with its UVs turned on request.

use ashlar::model::{primitives, Light, NormalMap, Scene, TangentMethod, TextureSource};
use ashlar::Frame;
use glam::Vec3;

pub const N: u32 = 96;
/// The light travels right and into the screen: it comes from the left (−X), in front.
pub const LIGHT: [f32; 3] = [1.0, 0.0, -1.0];

/// The quad (±0.7 in XY, facing +Z) filling the view, white, with `map`, its UVs turned by
/// `quarter_turns` × 90° about the UV square's centre.
pub fn quad_scene(map: Option<NormalMap>, quarter_turns: u32) -> Scene {
    let mut mesh = primitives::quad();
    for uv in mesh.texcoords.as_mut().unwrap() {
        for _ in 0..quarter_turns {
            *uv = [1.0 - uv[1], uv[0]];
        }
    }
    mesh.materials[0].normal_map = map;
    mesh.materials[0].specular = [0.0; 3];
    let mut s = Scene::of_mesh("quad".into(), mesh);
    s.output.size = [N, N];
    s.output.samples = 1;
    s.camera = Some(ashlar::model::CameraSpec { eye: Vec3::new(0.0, 0.0, 2.0), target: Vec3::ZERO, up: Vec3::Y, fov_y: 38.0 });
    s.lights = vec![Light { direction: Vec3::from(LIGHT), color: Vec3::ONE }];
    s
}

pub fn bumps(method: TangentMethod) -> NormalMap {
    let mut n = NormalMap::new(TextureSource::NormalBumps { size: 256, cells: 4 });
    n.tangents = method;
    n
}

pub fn lin(v: u8) -> f64 {
    ashlar::color::srgb_to_linear(v as f32 / 255.0) as f64
}

/// The quad's (u, v) (unrotated) under pixel (x, y), if the pixel centre is on the quad.
pub fn quad_uv(x: u32, y: u32) -> Option<(f64, f64)> {
    let t = (19.0f64).to_radians().tan() * 2.0;
    let (px, py) = (((x as f64 + 0.5) / N as f64 * 2.0 - 1.0) * t, (1.0 - (y as f64 + 0.5) / N as f64 * 2.0) * t);
    let (u, v) = ((px / 0.7 + 1.0) / 2.0, (py / 0.7 + 1.0) / 2.0);
    ((0.02..0.98).contains(&u) && (0.02..0.98).contains(&v)).then_some((u, v))
}

pub fn mean_diff(a: &Frame, b: &Frame) -> f64 {
    a.rgba.iter().zip(&b.rgba).map(|(x, y)| x.abs_diff(*y) as f64).sum::<f64>() / a.rgba.len() as f64
}

