//! The bytes the mesh shaders read, as `#[repr(C)]` structs laid out like std140.
//! `Renderer::new` checks each size against naga's reflection of the GLSL block.

use bytemuck::{Pod, Zeroable};
use glam::Mat4;

use super::ibl::GlossyLobes;
use crate::model::Combine;
use crate::model::{BumpMap, BumpMethod, Camera, Displacement, EnvMode, Light, Material, NormalMap, NormalSpace, ObjectEnvironment, Wrap};

/// `MAX_LIGHTS` in `shaders/frame.glsl`.
pub const MAX_LIGHTS: usize = crate::model::MAX_LIGHTS;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct LightUniform {
    pub direction: [f32; 4],
    pub color: [f32; 4],
}

/// `Frame` in `shaders/frame.glsl`: set 0, binding 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub ambient: [f32; 4],
    pub lights: [LightUniform; MAX_LIGHTS],
    pub counts: [u32; 4],
    /// Columns 0..2 take NDC (x, y, 1) to the world-space view ray, for the skybox.
    pub sky: [[f32; 4]; 4],
    /// xy: the target's size in pixels; z: adaptive tessellation's target edge length in
    /// pixels; w: its largest level.
    pub viewport: [f32; 4],
}

impl FrameUniforms {
    pub fn new(camera: &Camera, aspect: f32, ambient: [f32; 3], lights: &[Light]) -> Self {
        let mut u = FrameUniforms::zeroed();
        u.view_proj = camera.view_proj(aspect).to_cols_array_2d();
        u.eye = camera.eye.extend(1.0).to_array();
        u.ambient = [ambient[0], ambient[1], ambient[2], 0.0];
        for (slot, l) in u.lights.iter_mut().zip(lights) {
            slot.direction = l.direction.normalize().extend(0.0).to_array();
            slot.color = l.color.extend(1.0).to_array();
        }
        u.counts[0] = lights.len().min(MAX_LIGHTS) as u32;
        u.sky = sky_rays(camera, aspect).to_cols_array_2d();
        u
    }

    /// With the target's size in pixels, and adaptive tessellation's target edge length in
    /// pixels and largest level.
    pub fn with_viewport(mut self, width: u32, height: u32, edge_pixels: f32, max_level: f32) -> Self {
        self.viewport = [width as f32, height as f32, edge_pixels, max_level];
        self
    }
}

/// The matrix taking NDC (x, y, 1) to the view ray through that point, built from the camera's
/// basis rather than by inverting `view_proj`, whose near and far planes (fitted tightly to
/// the scene) would cost precision. NDC y points down the image (see `Camera::view_proj`).
fn sky_rays(camera: &Camera, aspect: f32) -> Mat4 {
    let forward = camera.forward();
    let right = forward.cross(camera.up).normalize_or(glam::Vec3::X);
    let up = right.cross(forward);
    let ty = (camera.fov_y.to_radians() * 0.5).tan();
    let tx = ty * aspect;
    Mat4::from_cols((right * tx).extend(0.0), (-up * ty).extend(0.0), forward.extend(0.0), glam::Vec4::W)
}

/// Texture-unit slots of a textured variant (`binding::MAX_UNITS` in `shaders/permutations.rs`).
pub const MAX_UNITS: usize = crate::model::MAX_UNITS;
// The model's limit is the shaders' slot count (shaders/permutations.rs).
const _: () = assert!(MAX_UNITS == super::shaders::binding::MAX_UNITS as usize);

/// `Material` in `shaders/material.glsl`: set 1, binding 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct MaterialUniforms {
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    pub specular: [f32; 4],
    pub uv: [[f32; 4]; MAX_UNITS],
    pub combine: [u32; MAX_UNITS],
    pub flags: [u32; 4],
    /// x: 0 none, 1 reflect, 2 refract, 3 fresnel, 4 position; y: 1 = glossy; z: 1 = irradiance;
    /// w: the glossy lobe's slot.
    pub env_mode: [u32; 4],
    /// x: ior, y: mix.
    pub env_params: [f32; 4],
    /// The normal map's x strength, y green sign, z 1 = object space.
    pub normal: [f32; 4],
    /// Displacement: x scale, y bias, z the level the vertex stage reads, w 1 = displaced.
    pub displacement: [f32; 4],
    /// rgb: Ke.
    pub emission: [f32; 4],
    /// Per unit: 0 the colour, 1 Ka, 2 Ks, 3 Ns, 4 Ke, 5 d.
    pub role: [u32; MAX_UNITS],
    /// Per unit, for scalar roles: 0 r, 1 g, 2 b, 3 a, 4 luminance.
    pub channel: [u32; MAX_UNITS],
    /// The solid texture, if any (see `render::solid`).
    pub solid: super::solid::SolidUniforms,
    /// The terrain, if any (see `render::terrain`).
    pub terrain: super::terrain::TerrainUniforms,
}

impl From<&Material> for MaterialUniforms {
    fn from(m: &Material) -> Self {
        let [ar, ag, ab] = m.ambient;
        let [dr, dg, db] = m.diffuse;
        let [sr, sg, sb] = m.specular;
        let mut u = Self {
            ambient: [ar, ag, ab, 0.0],
            diffuse: [dr, dg, db, m.dissolve],
            specular: [sr, sg, sb, m.shininess],
            uv: [[1.0, 1.0, 0.0, 0.0]; MAX_UNITS],
            combine: [0; MAX_UNITS],
            flags: [m.unlit as u32, 0, m.units.len() as u32, 0],
            env_mode: [0; 4],
            env_params: [1.0, 0.0, 0.0, 0.0],
            normal: [1.0, 1.0, 0.0, 0.0],
            displacement: [0.0; 4],
            emission: [m.emission[0], m.emission[1], m.emission[2], 0.0],
            role: [0; MAX_UNITS],
            channel: [0; MAX_UNITS],
            solid: Zeroable::zeroed(),
            terrain: Zeroable::zeroed(),
        };
        for (i, unit) in m.units.iter().take(MAX_UNITS).enumerate() {
            let [ou, ov] = [0, 1].map(|a| wrap_offset(unit.uv_offset[a], unit.sampler.wrap[a]));
            u.uv[i] = [unit.uv_scale[0], unit.uv_scale[1], ou, ov];
            u.role[i] = unit.role.code();
            u.channel[i] = unit.channel.unwrap_or_default().code();
            u.combine[i] = match unit.combine {
                Combine::Modulate => 0,
                Combine::Decal => 1,
                Combine::Add => 2,
            };
        }
        u
    }
}

impl MaterialUniforms {
    /// With the normal map's strength, green sign and space; or a bump map's: its scale for
    /// derivative bumps (a normal map made from heights has strength 1, +y, tangent space).
    pub fn with_normal_map(mut self, n: Option<&NormalMap>, b: Option<&BumpMap>) -> Self {
        match (n, b) {
            (Some(n), _) => self.normal = [n.strength, n.green, (n.space == NormalSpace::Object) as u32 as f32, 0.0],
            (None, Some(b)) if b.method == BumpMethod::Derivatives => self.normal = [b.scale, 1.0, 0.0, 0.0],
            (None, Some(BumpMap { method: BumpMethod::ParallaxOcclusion { layers }, scale, .. })) => self.normal = [*scale, 1.0, 0.0, *layers as f32],
            _ => {}
        }
        self
    }

    /// With a displacement map: its scale, bias and the level the vertex stage reads, and the
    /// same scale for the derivative bumps that shade the displaced surface.
    pub fn with_displacement(mut self, d: &Displacement, level: f32) -> Self {
        self.normal = [d.scale, 1.0, 0.0, 0.0];
        self.displacement = [d.scale, d.bias, level, 1.0];
        self
    }

    /// With the object's environment lookup; `lobes` are the glossy lobes its environment
    /// prefiltered, of which a glossy material reads its own Ns's.
    pub fn with_environment(mut self, env: Option<&ObjectEnvironment>, shininess: f32, lobes: &GlossyLobes) -> Self {
        if let Some(e) = env {
            let mode = match e.mode {
                EnvMode::Reflect => 1,
                EnvMode::Refract => 2,
                EnvMode::Fresnel => 3,
                EnvMode::Position => 4,
            };
            self.env_mode = [mode, e.glossy as u32, e.irradiance as u32, lobes.slot(shininess)];
            self.env_params = [e.ior, e.mix, 0.0, 0.0];
        }
        self
    }
}

/// `Environment` in `shaders/environment.glsl`: set 2, binding 2.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct EnvironmentUniforms {
    /// Irradiance / π as 9 SH coefficients (RGB), written by the GPU when made; first, so the
    /// compute pass writes the buffer from offset 0 (aligned for any storage binding).
    pub sh: [[f32; 4]; 9],
    /// World direction to map direction.
    pub rotation: [[f32; 4]; 4],
    /// x: exposure scale, y: unused, z: 1 when the SH were made.
    pub params: [f32; 4],
}

/// A UV offset reduced by whole periods of its wrap mode (1 for repeat, 2 for mirror), which
/// samples the same texels: an offset of 1e6 in f32 would otherwise leave no fractional bits
/// for the interpolated UV (measured in `ashlar chart filters`: FLIP 0.02 at 1e5 before this).
pub fn wrap_offset(offset: f32, wrap: Wrap) -> f32 {
    match wrap {
        Wrap::Repeat => offset.rem_euclid(1.0),
        Wrap::Mirror => offset.rem_euclid(2.0),
        Wrap::Clamp => offset,
    }
}

/// `Object` push constants in `shaders/frame.glsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct ObjectPush {
    /// The model matrix, column-major.
    pub model: [[f32; 4]; 4],
    /// Its inverse transpose, for normals.
    pub normal_matrix: [[f32; 4]; 4],
}

impl ObjectPush {
    /// The push constants for an object placed by `model`.
    pub fn new(model: Mat4) -> Self {
        Self { model: model.to_cols_array_2d(), normal_matrix: model.inverse().transpose().to_cols_array_2d() }
    }
}

/// The screen-space length, in pixels, adaptive tessellation aims each edge at.
pub const TESS_EDGE_PIXELS: f32 = 8.0;
