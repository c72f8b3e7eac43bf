//! The TOML scene file. Every key is known: an unknown one is an error naming it and its line.
//!
//! ```toml
//! ambient = [0.1, 0.1, 0.1]       # optional
//! [output]
//! size = [512, 512]
//! samples = 4
//! background = [0.05, 0.05, 0.08] # linear RGB
//! [camera]
//! eye = [3.0, 2.5, 4.0]           # with target, or neither: automatic framing with up, fov_y
//! target = [0.0, 0.0, 0.0]
//! up = [0.0, 1.0, 0.0]            # optional; [0.0, 0.0, 1.0] frames a Z-up model
//! fov_y = 45.0
//! [[light]]
//! direction = [-0.4, -1.0, -0.6]  # the way the light travels
//! color = [1.0, 1.0, 1.0]
//! [environment]                   # optional: a cube map, see `model::environment`
//! source = "courtyard.exr"        # equirectangular (2:1), relative to the scene file
//!                                 # or { faces = ["px.png", "nx.png", "py.png", "ny.png", "pz.png", "nz.png"] }
//!                                 # or { cross = "cross.png" } (4:3 or 3:4) or { test_pattern = 64 }
//! size = 512                      # face size, for an equirectangular source only
//! skybox = true                   # draw it behind the scene
//! exposure = 0.0                  # stops
//! rotate_y = 0.0                  # degrees
//! [[object]]                      # at least one, unless the environment draws a skybox
//! mesh = "cube.obj"               # relative to the scene file, or quad, plane, cube, sphere, cylinder,
//!                                 # or { terrain = {...} } with [object.terrain_texture]: see `terrain.rs`
//! unlit = false                   # true: Kd and the textures only
//! alpha = "blend"                 # opaque, cutout or blend: over MTL `d` (< 1 blends) and `map_d`
//!                                 # (hard masks cut out, soft ones blend)
//! normals = "auto"                # auto (vn, else `s` groups, else 30° creases), flat, smooth
//!                                 # or { crease_angle = 45.0 } (degrees, 0..=180); see `model::normals`
//! translate = [0.0, 0.0, 0.0]     # the model matrix is T·R·S
//! rotate = [0.0, 45.0, 0.0]       # degrees about world X, then Y, then Z (R = Rz·Ry·Rx),
//!                                 # or { axis = [0.0, 1.0, 0.0], degrees = 45.0 }
//! scale = 1.0                     # or [sx, sy, sz]; never zero
//! [[object.texture]]              # unit 0; more [[object.texture]] are units 1, 2, ...
//! source = "brick.gif"            # or { checkerboard = { size = 64, rows = 8, cols = 8 } }
//!                                 # or { color = [r, g, b, a] }, or fractal noise made on the GPU:
//!                                 # { noise = { dims = 2, size = 256, period = 16, octaves = 5,
//!                                 #   interp = "smoothstep", seed = 1, lacunarity = 2.0, gain = 0.5 } }
//! flip_y = true                   # default: true for files, false for procedural sources
//! mag_filter = "NEAREST"          # NEAREST, LINEAR (or lower case)
//! min_filter = "LINEAR_MIPMAP_LINEAR" # NEAREST, LINEAR, {NEAREST,LINEAR}_MIPMAP_{NEAREST,LINEAR}
//! anisotropy = 8                  # 1..16, clamped to the device; LINEAR_MIPMAP_* filters only
//! wrap = ["repeat", "clamp"]      # u, v[, w]; or one of repeat, clamp, mirror for all axes
//! uv_scale = [4.0, 4.0]           # uv' = uv * scale + offset
//! uv_offset = [0.0, 0.0]
//! combine = "modulate"            # modulate, decal, add
//! lod_bias = 0.0                  # also min_lod, max_lod
//! color_space = "srgb"            # srgb (colour maps) or linear (data maps)
//! levels = ["l1.png", "l2.png"]   # optional: each mip level as its own image
//! role = "color"                  # what it scales: color (combined), or ambient, specular,
//!                                 # shininess, emission, alpha (multiplied; MTL's map_Ka...map_d)
//! channel = "luminance"           # shininess and alpha: r, g, b, a or luminance
//! [object.environment]            # look up the scene's environment (or the MTL's refl)
//! mode = "reflect"                # reflect, refract, fresnel or position
//! ior = 1.5
//! mix = 1.0                       # 0..=1: 1 shows only the environment
//! glossy = false                  # blur by the material's Ns
//! irradiance = false              # diffuse light from the environment (9 SH coefficients)
//! [object.normal_map]             # on every material of the mesh; see `maps.rs`
//! source = "normal.png"           # or { normal_bumps = { size = 256, cells = 4 } }, or { color = [...] }
//! y = "+y"                        # +y (OpenGL, Blender, glTF) or -y (DirectX)
//! strength = 1.0
//! tangents = "mikktspace"         # or "seed" (the seed's formula)
//! space = "tangent"               # or "object"
//! [object.bump_map]               # a height field (red channel); see `model::bump_map`
//! source = "heights.png"          # or { height_bumps = { size = 256, cells = 4 } }
//! scale = 1.0                     # derivatives: world height of 1.0; normal_map: per texel
//! method = "derivatives"          # or "normal_map" (made on the GPU at load), or
//!                                 # "parallax_occlusion" (scale: world depth of a stored 0)
//! layers = 32                     # parallax occlusion's march steps, 8..=64
//! [object.displacement]           # the geometry moves along the normal; see `model::displacement`
//! source = "heights.png"          # or { height_bumps = { size = 256, cells = 4 } }
//! scale = 1.0                     # world distance of a stored 1.0
//! bias = 0.0                      # world distance added to every height
//! subdivide = "adaptive"          # hardware tessellation, or N: N levels of midpoint subdivision
//!                                 # on the CPU (0..=8, at most 16M triangles)
//! [object.solid]                  # a solid (3D) texture: wood, marble or noise; see `solid.rs`
//! pattern = "wood"
//! ```

use std::path::Path;

use glam::Vec3;
use serde::Deserialize;
use toml::Spanned;

use super::normals::{NormalMode, NormalsSpec};
use super::primitives;
use super::transform::{Rotation, Transform};
use super::texture::{ColorSpace, Texture, TextureSource, TextureUnit};
use super::material_maps::{AlphaMode, Channel, UnitRole};
use super::scene::{load_mesh_with, Light, Object, Output, Scene, DEFAULT_AMBIENT, MAX_LIGHTS, MAX_UNITS};
use crate::asset::obj::ObjOptions;
use crate::asset::AssetRoot;
use crate::asset::AssetError;

mod camera;
mod env;
mod maps;
mod materials;
mod solid;
mod terrain;
mod untagged;

/// The largest image side accepted from a scene file; the device limit is checked at render.
pub const MAX_SIZE: u32 = 16384;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    ambient: Option<Spanned<[f32; 3]>>,
    #[serde(default)]
    output: OutputTable,
    camera: Option<camera::CameraTable>,
    #[serde(default)]
    light: Vec<LightTable>,
    #[serde(default)]
    object: Vec<ObjectTable>,
    environment: Option<env::EnvironmentTable>,
}


#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct OutputTable {
    size: Option<Spanned<[u32; 2]>>,
    samples: Option<Spanned<u32>>,
    background: Option<Spanned<[f32; 3]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightTable {
    direction: Spanned<[f32; 3]>,
    color: Option<Spanned<[f32; 3]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectTable {
    mesh: Spanned<terrain::MeshSpec>,
    /// A terrain's ramp or layers and detail; see `terrain.rs`.
    terrain_texture: Option<Spanned<terrain::TerrainTextureTable>>,
    /// Colour = Kd and the texture units, without lighting.
    #[serde(default)]
    unlit: bool,
    normals: Option<Spanned<NormalsSpec>>,
    /// Texture units 0..N; they replace the units of every material of the mesh.
    #[serde(default)]
    texture: Vec<Spanned<TextureTable>>,
    translate: Option<Spanned<[f32; 3]>>,
    rotate: Option<Spanned<RotateSpec>>,
    scale: Option<Spanned<ScaleSpec>>,
    environment: Option<Spanned<env::ObjectEnvTable>>,
    normal_map: Option<Spanned<maps::NormalMapTable>>,
    bump_map: Option<Spanned<maps::BumpMapTable>>,
    displacement: Option<Spanned<maps::DisplacementTable>>,
    /// "opaque", "cutout" or "blend" for every material, over what MTL `d` and `map_d` say.
    alpha: Option<Spanned<String>>,
    /// Per-material overrides, `[object.materials."stone"]`; see `materials.rs`.
    #[serde(default)]
    materials: std::collections::BTreeMap<String, Spanned<materials::MaterialTable>>,
    /// A solid (3D) texture on every material; see `solid.rs`.
    solid: Option<Spanned<solid::SolidTable>>,
}

/// Deserialized in `untagged.rs`, so a mistake inside the table is named.
enum RotateSpec {
    Euler([f32; 3]),
    Axis(AxisTable),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct AxisTable {
    axis: [f32; 3],
    degrees: f32,
}

#[derive(Deserialize)]
#[serde(untagged, expecting = "`scale` must be a number or [sx, sy, sz]")]
enum ScaleSpec {
    Uniform(f32),
    PerAxis([f32; 3]),
}

/// Deserialized in `untagged.rs`, so a mistake inside the table is named.
pub(super) enum SourceSpec {
    Path(String),
    Table(SourceTable),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SourceTable {
    checkerboard: Option<CheckerTable>,
    /// Linear RGBA.
    color: Option<[f32; 4]>,
    normal_bumps: Option<maps::BumpsTable>,
    height_bumps: Option<maps::BumpsTable>,
    noise: Option<solid::NoiseTable>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckerTable {
    size: u32,
    rows: u32,
    cols: u32,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum WrapSpec {
    Both(String),
    /// u, v and optionally w.
    PerAxis(Vec<String>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TextureTable {
    source: SourceSpec,
    flip_y: Option<bool>,
    mag_filter: Option<String>,
    min_filter: Option<String>,
    anisotropy: Option<f32>,
    wrap: Option<WrapSpec>,
    uv_scale: Option<[f32; 2]>,
    uv_offset: Option<[f32; 2]>,
    combine: Option<String>,
    lod_bias: Option<f32>,
    min_lod: Option<f32>,
    max_lod: Option<f32>,
    color_space: Option<String>,
    /// What the unit scales: color (the default), ambient, specular, shininess, emission, alpha.
    role: Option<String>,
    /// The channel a shininess or alpha unit reads: r, g, b, a or luminance.
    channel: Option<String>,
    /// Mip levels 1.. as their own images (the seed's `level` parameter).
    #[serde(default)]
    levels: Vec<SourceSpec>,
}

struct Ctx<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Ctx<'_> {
    fn line(&self, offset: usize) -> usize {
        self.text[..offset.min(self.text.len())].matches('\n').count() + 1
    }
    fn err<T>(&self, span: std::ops::Range<usize>, msg: impl Into<String>) -> Result<T, AssetError> {
        Err(AssetError::new(self.path, Some(self.line(span.start)), msg))
    }
    fn vec3(&self, key: &str, v: &Spanned<[f32; 3]>) -> Result<Vec3, AssetError> {
        if v.get_ref().iter().any(|x| !x.is_finite()) {
            return self.err(v.span(), format!("`{key}` must be three finite numbers"));
        }
        Ok(Vec3::from(*v.get_ref()))
    }
    fn nonzero(&self, key: &str, v: &Spanned<[f32; 3]>) -> Result<Vec3, AssetError> {
        let x = self.vec3(key, v)?;
        if x == Vec3::ZERO {
            return self.err(v.span(), format!("`{key}` must not be zero"));
        }
        // A direction: rescaled so that a tiny one (1e-30) does not underflow when normalised.
        Ok(crate::model::transform::unit(x))
    }
}

impl Ctx<'_> {
    fn source(&self, root: &AssetRoot, dir: &Path, span: &std::ops::Range<usize>, s: &SourceSpec) -> Result<TextureSource, AssetError> {
        match s {
            SourceSpec::Path(p) => {
                let resolved = root.resolve(dir, p).or_else(|e| self.err(span.clone(), format!("texture `source`: {e}")))?;
                if let Some(why) = crate::asset::unreadable(&resolved) {
                    return self.err(span.clone(), format!("texture file {} {why}", resolved.display()));
                }
                Ok(TextureSource::File(resolved))
            }
            SourceSpec::Table(t) => match t {
                SourceTable { checkerboard: None, color: None, normal_bumps: Some(b), height_bumps: None, noise: None } => self.bumps(span, b),
                SourceTable { checkerboard: None, color: None, normal_bumps: None, height_bumps: Some(b), noise: None } => self.height_bumps(span, b),
                SourceTable { checkerboard: None, color: None, normal_bumps: None, height_bumps: None, noise: Some(n) } => self.noise_source(span, n),
                SourceTable { checkerboard: Some(c), color: None, normal_bumps: None, height_bumps: None, noise: None } => {
                    if c.size == 0 || c.size > MAX_SIZE || c.rows == 0 || c.cols == 0 {
                        return self.err(span.clone(), "`checkerboard` needs size in 1..=16384 and rows, cols >= 1");
                    }
                    Ok(TextureSource::Checkerboard { size: c.size, rows: c.rows, cols: c.cols })
                }
                SourceTable { checkerboard: None, color: Some(c), normal_bumps: None, height_bumps: None, noise: None } => {
                    if c.iter().any(|x| !x.is_finite()) {
                        return self.err(span.clone(), "`color` must be four finite numbers");
                    }
                    Ok(TextureSource::Solid(*c))
                }
                _ => self.err(
                    span.clone(),
                    "texture `source` must be a file name, or one of { checkerboard = {...} }, { color = [r, g, b, a] }, { normal_bumps = {...} }, { height_bumps = {...} }, { noise = {...} }",
                ),
            },
        }
    }

    fn unit(&self, root: &AssetRoot, dir: &Path, t: &Spanned<TextureTable>) -> Result<TextureUnit, AssetError> {
        let span = t.span();
        let t = t.get_ref();
        let err = |msg: String| AssetError::new(self.path, Some(self.line(span.start)), msg);
        let bad = |msg: String| Err::<TextureUnit, _>(err(msg));
        let mut texture = Texture::new(self.source(root, dir, &span, &t.source)?);
        for l in &t.levels {
            texture.levels.push(self.source(root, dir, &span, l)?);
        }
        if let Some(f) = t.flip_y {
            texture.flip_y = f;
        }
        match t.color_space.as_deref().map(str::to_ascii_lowercase).as_deref() {
            None | Some("srgb") => {}
            Some("linear") => texture.color_space = ColorSpace::Linear,
            Some(other) => return bad(format!("unknown color_space `{other}`; expected srgb or linear")),
        }
        let mut unit = TextureUnit::new(texture);
        if let Some(r) = &t.role {
            unit.role = r.parse::<UnitRole>().map_err(err)?;
            // Shininess and alpha are data unless the file says otherwise.
            if !unit.role.is_color() && t.color_space.is_none() {
                unit.texture.color_space = ColorSpace::Linear;
            }
        }
        if let Some(c) = &t.channel {
            unit.channel = Some(c.parse::<Channel>().map_err(err)?);
        }
        if let Some(m) = &t.mag_filter {
            unit.sampler.mag = m.parse().map_err(err)?;
        }
        if let Some(m) = &t.min_filter {
            unit.sampler.min = m.parse().map_err(err)?;
        }
        match &t.wrap {
            None => {}
            Some(WrapSpec::Both(w)) => unit.sampler.wrap = [w.parse().map_err(err)?; 3],
            Some(WrapSpec::PerAxis(axes)) => {
                let parsed = axes.iter().map(|a| a.parse()).collect::<Result<Vec<_>, _>>().map_err(err)?;
                unit.sampler.wrap = match parsed[..] {
                    [u, v] => [u, v, u],
                    [u, v, w] => [u, v, w],
                    _ => return bad(format!("`wrap` takes 2 or 3 modes (u, v[, w]), got {}", parsed.len())),
                };
            }
        }
        if let Some(a) = t.anisotropy {
            if !(1.0..=16.0).contains(&a) {
                return bad(format!("`anisotropy` must be 1..16, got {a}"));
            }
            unit.sampler.anisotropy = a;
        }
        let finite = |name: &str, v: &[f32]| match v.iter().all(|x| x.is_finite()) {
            true => Ok(()),
            false => Err(err(format!("`{name}` must be finite"))),
        };
        if let Some(s) = t.uv_scale {
            finite("uv_scale", &s)?;
            unit.uv_scale = s;
        }
        if let Some(o) = t.uv_offset {
            finite("uv_offset", &o)?;
            unit.uv_offset = o;
        }
        if let Some(c) = &t.combine {
            unit.combine = c.parse().map_err(err)?;
        }
        for (name, v, slot) in [("lod_bias", t.lod_bias, 0), ("min_lod", t.min_lod, 1)] {
            if let Some(v) = v {
                finite(name, &[v])?;
                if slot == 0 { unit.sampler.lod_bias = v } else { unit.sampler.min_lod = v }
            }
        }
        if let Some(v) = t.max_lod {
            finite("max_lod", &[v])?;
            unit.sampler.max_lod = Some(v);
        }
        Ok(unit)
    }
}

impl Ctx<'_> {
    /// `translate`, `rotate` and `scale` as the model matrix; the error names the key's line.
    fn transform(&self, o: &ObjectTable) -> Result<glam::Mat4, AssetError> {
        let mut t = Transform::default();
        let mut span = o.mesh.span();
        if let Some(v) = &o.translate {
            t.translate = *v.get_ref();
            span = v.span();
        }
        if let Some(r) = &o.rotate {
            t.rotate = match r.get_ref() {
                RotateSpec::Euler(d) => Rotation::Euler(*d),
                RotateSpec::Axis(a) => Rotation::AxisAngle { axis: a.axis, degrees: a.degrees },
            };
            span = r.span();
        }
        if let Some(s) = &o.scale {
            t.scale = match s.get_ref() {
                ScaleSpec::Uniform(u) => [*u; 3],
                ScaleSpec::PerAxis(v) => *v,
            };
            span = s.span();
        }
        match t.validate() {
            Ok(()) => Ok(t.matrix()),
            Err(why) => self.err(span, why),
        }
    }
}


/// The largest scene file read.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

pub fn load(path: &Path, options: &ObjOptions) -> Result<Scene, AssetError> {
    let bytes = crate::asset::open_regular(path)
        .and_then(|f| {
            // Scene files are written by hand or by scripts; a larger one is a mistake, and
            // TOML's tables cost many times their text.
            let mut b = Vec::new();
            std::io::Read::read_to_end(&mut std::io::Read::take(f, MAX_SCENE_BYTES + 1), &mut b)?;
            if b.len() as u64 > MAX_SCENE_BYTES {
                return Err(std::io::Error::other(format!("it is larger than {} MiB, the most a scene file may be", MAX_SCENE_BYTES >> 20)));
            }
            Ok(b)
        })
        .map_err(|e| AssetError::new(path, None, format!("cannot read scene file: {e}")))?;
    if let Some(log) = &options.reads {
        log.note(path);
    }
    let text = String::from_utf8(bytes).map_err(|e| AssetError::new(path, None, format!("cannot read scene file: not UTF-8 text ({e})")))?;
    let cx = Ctx { path, text: &text };
    let file: File = toml::from_str(&text).map_err(|e| {
        let line = e.span().map(|s| cx.line(s.start));
        AssetError::new(path, line, e.message().trim().to_string())
    })?;

    let mut output = Output::default();
    if let Some(size) = &file.output.size {
        let [w, h] = *size.get_ref();
        if !(1..=MAX_SIZE).contains(&w) || !(1..=MAX_SIZE).contains(&h) {
            return cx.err(size.span(), format!("`size` must be two integers in 1..={MAX_SIZE}, got [{w}, {h}]"));
        }
        output.size = [w, h];
    }
    if let Some(s) = &file.output.samples {
        if !matches!(*s.get_ref(), 1 | 2 | 4 | 8) {
            return cx.err(s.span(), format!("`samples` must be 1, 2, 4 or 8, got {}", s.get_ref()));
        }
        output.samples = *s.get_ref();
    }
    if let Some(bg) = &file.output.background {
        output.background = cx.vec3("background", bg)?.to_array();
    }
    let (camera, framing) = match &file.camera {
        None => (None, super::scene::Framing::default()),
        Some(c) => cx.camera(c)?,
    };
    if let Some(l) = file.light.get(MAX_LIGHTS) {
        return cx.err(l.direction.span(), format!("this is [[light]] number {}; a scene has at most {MAX_LIGHTS} lights", MAX_LIGHTS + 1));
    }
    let lights = file
        .light
        .iter()
        .map(|l| {
            Ok(Light {
                direction: cx.nonzero("direction", &l.direction)?,
                color: match &l.color {
                    Some(c) => cx.vec3("color", c)?,
                    None => Vec3::ONE,
                },
            })
        })
        .collect::<Result<Vec<_>, AssetError>>()?;
    let ambient = match &file.ambient {
        Some(a) => cx.vec3("ambient", a)?.to_array(),
        None => DEFAULT_AMBIENT,
    };
    let root = AssetRoot::of_file(path, options);
    let dir = path.parent().unwrap_or(Path::new(""));
    let environment = file.environment.as_ref().map(|e| cx.environment(&root, dir, e)).transpose()?;
    if file.object.is_empty() && !environment.as_ref().is_some_and(|e| e.skybox) {
        return Err(AssetError::new(
            path,
            None,
            "the scene has no [[object]]: expected at least one with `mesh = \"file.obj\"`, or an [environment] with `skybox = true`",
        ));
    }
    let mut objects = Vec::new();
    for o in &file.object {
        let normals = match &o.normals {
            Some(n) => n.get_ref().mode().or_else(|e| cx.err(n.span(), e))?,
            None => NormalMode::Auto,
        };
        let (name, terrain) = match o.mesh.get_ref() {
            terrain::MeshSpec::Name(n) => {
                if let Some(t) = &o.terrain_texture {
                    return cx.err(t.span(), "[object.terrain_texture] is for `mesh = { terrain = {...} }`");
                }
                (n.clone(), None)
            }
            terrain::MeshSpec::Terrain { terrain } => ("terrain".to_string(), Some(cx.terrain(&root, dir, o.mesh.span(), terrain, o.terrain_texture.as_ref())?)),
        };
        let mut mesh = match (terrain.as_ref().map(|(m, _)| m.clone()), primitives::by_name(&name)) {
            (Some(m), _) => m,
            (None, Some(m)) => m.with_normals(normals),
            (None, None) => {
                let mesh_path = match root.resolve(dir, &name) {
                    Ok(p) => p,
                    Err(e) => return cx.err(o.mesh.span(), format!("`mesh`: {e}")),
                };
                if let Some(why) = crate::asset::unreadable(&mesh_path) {
                    return cx.err(o.mesh.span(), format!("mesh file {} {why} (built-ins: {})", mesh_path.display(), primitives::NAMES.join(", ")));
                }
                load_mesh_with(&mesh_path, options, normals)?
            }
        };
        if let Some(t) = o.texture.get(MAX_UNITS) {
            return cx.err(t.span(), format!("this is [[object.texture]] number {}; an object has at most {MAX_UNITS} texture units", MAX_UNITS + 1));
        }
        let units = o.texture.iter().map(|t| cx.unit(&root, dir, t)).collect::<Result<Vec<_>, _>>()?;
        let normal_map = o.normal_map.as_ref().map(|t| cx.normal_map(&root, dir, t)).transpose()?;
        let bump_map = o.bump_map.as_ref().map(|t| cx.bump_map(&root, dir, t)).transpose()?;
        let displacement = o.displacement.as_ref().map(|t| cx.displacement(&root, dir, t, mesh.indices.len() / 3)).transpose()?;
        let solid = o.solid.as_ref().map(|t| cx.solid(&root, dir, t)).transpose()?;
        for m in &mut mesh.materials {
            if !o.texture.is_empty() {
                // The scene's units replace the MTL's units of the roles they have (a scene
                // that only adds a specular map keeps map_Kd); the colour units come first.
                m.units.retain(|u| !units.iter().any(|s| s.role == u.role));
                m.units.splice(0..0, units.iter().cloned());
                m.units.sort_by_key(|u| u.role != UnitRole::Color);
                if units.iter().any(|u| u.role == UnitRole::Alpha) && m.alpha == AlphaMode::Opaque {
                    m.alpha = AlphaMode::Cutout;
                }
            }
            m.unlit |= o.unlit;
            if normal_map.is_some() {
                m.normal_map = normal_map.clone();
            }
            if bump_map.is_some() {
                m.bump_map = bump_map.clone();
            }
            if displacement.is_some() {
                m.displacement = displacement.clone();
            }
            if solid.is_some() {
                m.solid = solid.clone();
            }
        }
        cx.material_overrides(&root, dir, &mut mesh, &o.materials, &name)?;
        // `subdivide = N` refines the whole mesh once, here (its limits were checked above);
        // "adaptive" waits for the device, which may fall back to levels of its own.
        if let Some(crate::model::Subdivision::Levels(n)) = displacement.as_ref().map(|d| d.subdivide) {
            mesh = crate::model::subdivide(&mesh, n).map_err(|e| AssetError::new(path, None, format!("`{name}`: {e}")))?;
        }
        let transform = cx.transform(o)?;
        let object_env = match &o.environment {
            None => None,
            // An MTL refl is the material's own environment, so the scene need not have one.
            Some(t) if environment.is_none() && !mesh.materials.iter().any(|m| m.environment.is_some()) => {
                return cx.err(t.span(), "[object.environment] needs the scene's [environment] (or an MTL `refl` on the mesh's materials)");
            }
            Some(t) => Some(cx.object_environment(t.get_ref())?),
        };
        let alpha = match &o.alpha {
            Some(a) => Some(a.get_ref().parse::<AlphaMode>().or_else(|e| cx.err(a.span(), e))?),
            None => None,
        };
        objects.push(Object { name, mesh, transform, environment: object_env, alpha, terrain: terrain.map(|(_, t)| t) });
    }
    Ok(Scene { output, ambient, camera, lights, objects, environment, framing })
}
