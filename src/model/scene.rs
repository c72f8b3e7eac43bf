//! A scene: what to draw, from where, under which lights, into what size of image.
//!
//! Comes from a TOML scene file (see [`crate::model::scene_file`]), a bare `.obj`, or the
//! built-in default (the seed's two-material cube).

use std::path::Path;

use glam::{Mat4, Vec3};

use super::camera::Camera;
use super::environment::{self, Environment, ObjectEnvironment};
use super::mesh::{Bounds, Mesh};
use super::{Material, TextureSource};
use super::normals::NormalMode;
use crate::asset::obj::{self, ObjOptions};
use crate::asset::AssetError;

#[derive(Clone, Debug, PartialEq)]
/// The image a scene renders to.
pub struct Output {
    /// Width and height in pixels.
    pub size: [u32; 2],
    /// 1 (no MSAA) or a multisample count, resolved to one sample.
    pub samples: u32,
    /// Linear RGB clear colour.
    pub background: [f32; 3],
}

impl Default for Output {
    fn default() -> Self {
        Self { size: [512, 512], samples: 4, background: [0.05, 0.05, 0.08] }
    }
}

/// An explicit camera; a scene without one is framed automatically.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSpec {
    /// Where the camera is.
    pub eye: Vec3,
    /// The point it looks at.
    pub target: Vec3,
    /// Which way is up in the image.
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_y: f32,
}

/// A directional light. `direction` is the way the light travels (towards the scene).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// The way the light travels.
    pub direction: Vec3,
    /// Linear RGB intensity.
    pub color: Vec3,
}

/// One placed mesh.
#[derive(Clone, Debug)]
pub struct Object {
    /// The scene file's `mesh` value, or the OBJ's stem.
    pub name: String,
    /// The mesh, in its own coordinates.
    pub mesh: Mesh,
    /// Its model matrix (T·R·S, see [`super::transform::Transform`]).
    pub transform: Mat4,
    /// How it looks up the scene's environment (`[object.environment]`); `None` shows none.
    pub environment: Option<ObjectEnvironment>,
    /// The scene file's `alpha`, which overrides every material's [`Material::alpha`].
    pub alpha: Option<super::AlphaMode>,
    /// A terrain's field and level of detail: with `Resolution::Auto`, `mesh` is a coarse
    /// stand-in the renderer replaces with the patches the camera needs.
    pub terrain: Option<std::sync::Arc<super::terrain::Terrain>>,
}

impl Object {
    /// A mesh at the origin, unrotated and unscaled, with no environment lookup.
    pub fn new(name: String, mesh: Mesh) -> Self {
        Self { name, mesh, transform: Mat4::IDENTITY, environment: None, alpha: None, terrain: None }
    }

    /// How `m` (one of this object's materials) is drawn: the object's override, or its own.
    pub fn alpha_of(&self, m: &Material) -> super::AlphaMode {
        self.alpha.unwrap_or(m.alpha)
    }

    /// The bounds of the placed mesh: of its transformed vertices, so as tight as they are.
    pub fn bounds(&self) -> Option<Bounds> {
        if self.transform == Mat4::IDENTITY {
            return self.mesh.bounds();
        }
        let mut it = self.mesh.positions.iter().map(|&p| self.transform.transform_point3(Vec3::from(p)));
        let first = it.next()?;
        Some(it.fold(Bounds { min: first, max: first }, |b, p| Bounds { min: b.min.min(p), max: b.max.max(p) }))
    }
}

#[derive(Clone, Debug)]
/// What to draw, from where, under which lights, into what size of image.
pub struct Scene {
    /// Image size, samples and background.
    pub output: Output,
    /// Ambient light, multiplied by each material's Ka.
    pub ambient: [f32; 3],
    /// An explicit camera; `None` frames the scene automatically.
    pub camera: Option<CameraSpec>,
    /// Empty means one white headlight along the camera's view.
    pub lights: Vec<Light>,
    /// The placed meshes; may be empty when the environment draws a skybox.
    pub objects: Vec<Object>,
    /// The cube-map environment (`[environment]`): a skybox and what objects reflect.
    pub environment: Option<Environment>,
    /// How the camera is framed when `camera` is `None`.
    pub framing: Framing,
}

/// How a scene without an explicit camera is framed: the 3/4 view of its bounds, turned so
/// that `up` (a model axis, +Y unless a Z-up file says otherwise) is up in the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framing {
    /// The model's up.
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_y: f32,
}

impl Default for Framing {
    fn default() -> Self {
        Self { up: Vec3::Y, fov_y: DEFAULT_FOV_Y }
    }
}

/// The most directional lights a scene has (the frame uniforms hold this many).
pub const MAX_LIGHTS: usize = 4;
/// The most texture units a material has (the material uniforms hold this many).
pub const MAX_UNITS: usize = 8;

/// The field of view of an automatic camera, degrees.
pub const DEFAULT_FOV_Y: f32 = 45.0;
/// The ambient light when a scene names none.
pub const DEFAULT_AMBIENT: [f32; 3] = [0.1; 3];

const BUILTIN_CUBE_OBJ: &str = include_str!("builtin/cube.obj");
const BUILTIN_CUBE_MTL: &str = include_str!("builtin/cube.mtl");

impl Scene {
    /// A scene of one mesh with every default: framed camera, headlight, 512², 4× MSAA.
    pub fn of_mesh(name: String, mesh: Mesh) -> Scene {
        Scene {
            output: Output::default(),
            ambient: DEFAULT_AMBIENT,
            camera: None,
            lights: Vec::new(),
            objects: vec![Object::new(name, mesh)],
            environment: None,
            framing: Framing::default(),
        }
    }

    /// The seed's two-material cube (red `Material`, orange `Material.001`), embedded.
    pub fn builtin_default() -> Scene {
        let path = Path::new("builtin/cube.obj");
        let file = obj::parse(path, BUILTIN_CUBE_OBJ.as_bytes(), &ObjOptions::default(), &|p| {
            Ok((p == Path::new("builtin/cube.mtl")).then(|| BUILTIN_CUBE_MTL.as_bytes().to_vec()))
        })
        .expect("the built-in cube parses");
        Scene::of_mesh("cube".into(), Mesh::from_obj(&file))
    }

    /// A `.toml` scene file or a bare `.obj`, reading only files inside its folder.
    pub fn load(path: &Path) -> Result<Scene, AssetError> {
        Self::load_with(path, &ObjOptions::default())
    }

    /// As [`Scene::load`]; `options` can allow files outside the scene's folder. Every
    /// texture file is decoded here (see [`Scene::decode_textures`]), so a bad image is an
    /// error of loading, before any GPU work.
    pub fn load_with(path: &Path, options: &ObjOptions) -> Result<Scene, AssetError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let mut scene = match ext.as_deref() {
            Some("obj") => Scene::of_mesh(object_name(path), load_mesh(path, options)?),
            Some("toml") => super::scene_file::load(path, options)?,
            _ => return Err(AssetError::new(path, None, "expected a scene file (.toml) or a Wavefront OBJ (.obj)")),
        };
        scene.decode_in(&crate::asset::AssetRoot::of_file(path, options))?;
        super::scene_memory::check(&scene, path, &options.budget)?;
        Ok(scene)
    }

    /// Decodes every texture file that a material's unit uses (each file once), replacing
    /// [`TextureSource::File`](crate::model::TextureSource::File) with
    /// [`TextureSource::Image`](crate::model::TextureSource::Image), and the environments:
    /// the scene's and each material's MTL `refl` (each source once). Images are refused
    /// above [`super::MAX_SIZE`] a side here, and above the device's limits at upload.
    ///
    /// A bad scene environment is an error; a bad `refl` is a warning and the material
    /// loses its environment, as MTL problems elsewhere fall back rather than fail.
    pub fn decode_textures(&mut self) -> Result<(), AssetError> {
        self.decode_in(&crate::asset::AssetRoot::anywhere())
    }

    /// As [`Scene::decode_textures`], each file opened through `root`'s policy (checked again
    /// on the opened handle, so a link swapped since the scene was parsed is refused).
    ///
    /// The budget is the scene's, not each file's: every texture is decoded against what the
    /// textures decoded before it left, so many images each under the budget cannot add up
    /// past it.
    fn decode_in(&mut self, scene_root: &crate::asset::AssetRoot) -> Result<(), AssetError> {
        let max = super::MAX_SIZE;
        let mut cache = std::collections::HashMap::new();
        let mut envs = environment::Cache::new();
        let root = &mut scene_root.clone();
        // What the scene's environment holds is not left for its textures.
        let mut env_bytes = 0;
        if let Some(e) = &mut self.environment {
            e.decode_with(max, max, &mut envs, root)?;
            env_bytes = e.image.as_deref().map_or(0, |i| i.held_bytes());
            root.budget.bytes = scene_root.budget.bytes.saturating_sub(env_bytes);
            root.budget.origin = "what the scene's environment left of the budget";
        }
        let mut failed = std::collections::HashSet::new();
        for o in &mut self.objects {
            for m in &mut o.mesh.materials {
                for u in &mut m.units {
                    u.texture.source.decode(max, &mut cache, root)?;
                    for l in &mut u.texture.levels {
                        l.decode(max, &mut cache, root)?;
                    }
                    root.budget.bytes = scene_root.budget.bytes.saturating_sub(decoded_bytes(&cache) + env_bytes);
                    root.budget.origin = "what the scene's earlier textures left of the budget";
                }
                resolve_alpha(m);
                // A normal map that does not decode is dropped with a warning, as the issue
                // asks of data maps: the material still renders, unperturbed.
                if let Some(n) = &mut m.normal_map {
                    if let Err(e) = n.texture.source.decode(max, &mut cache, root) {
                        log::warn!("{e}; the normal map of material `{}` is ignored", m.name);
                        m.normal_map = None;
                    }
                }
                if let Some(b) = m.bump_map.take() {
                    promote_bump(m, b, max, &mut cache, root);
                }
                super::map_convention::warn_if_green_disagrees(m);
                if let Some(d) = &mut m.displacement {
                    if let Err(e) = d.texture.source.decode(max, &mut cache, root) {
                        log::warn!("{e}; the displacement map of material `{}` is ignored", m.name);
                        m.displacement = None;
                    }
                }
                let Some(env) = &mut m.environment else { continue };
                // Each bad source is warned about once, however many materials share it.
                if failed.contains(&env.source) {
                    m.environment = None;
                } else if let Err(e) = env.decode_with(max, max, &mut envs, root) {
                    log::warn!("{e}; the `refl` environment of material `{}` is ignored", m.name);
                    failed.insert(env.source.clone());
                    m.environment = None;
                }
            }
        }
        Ok(())
    }

    /// The bounds of every placed object; `None` when there are no vertices.
    pub fn bounds(&self) -> Option<Bounds> {
        self.objects.iter().filter_map(Object::bounds).reduce(Bounds::union)
    }

    /// The output's width over height.
    pub fn aspect(&self) -> f32 {
        self.output.size[0] as f32 / self.output.size[1] as f32
    }

    /// The explicit camera, or one framing the scene's bounds from a 3/4 view.
    pub fn camera(&self) -> Camera {
        self.camera_for(self.aspect())
    }

    /// As [`Scene::camera`], framing for an image of `aspect` (width / height).
    pub fn camera_for(&self, aspect: f32) -> Camera {
        let bounds = self.bounds();
        match self.camera {
            Some(c) => Camera::looking_at(c.eye, c.target, c.up, c.fov_y, bounds),
            None => {
                let b = bounds.unwrap_or(Bounds { min: Vec3::splat(-1.0), max: Vec3::splat(1.0) });
                Camera::framing_up(b, self.framing.fov_y, aspect, self.framing.up)
            }
        }
    }

    /// The lights to shade with: the scene's, or a headlight along `camera`'s view.
    pub fn lights_for(&self, camera: &Camera) -> Vec<Light> {
        if self.lights.is_empty() {
            vec![Light { direction: camera.forward(), color: Vec3::ONE }]
        } else {
            self.lights.clone()
        }
    }
}

/// Bytes the decoded images hold.
fn decoded_bytes(cache: &std::collections::HashMap<std::path::PathBuf, std::sync::Arc<crate::asset::image::TexelImage>>) -> u64 {
    use crate::asset::image::Texels;
    cache.values().map(|i| match &i.texels {
        Texels::Rgba8(v) => v.len() as u64,
        Texels::Rgba32F(v) => v.len() as u64 * 4,
    }).sum()
}

/// A bump map whose texels look like a tangent-space normal map (mean blue above 0.7, mean
/// red and green within 0.1 of 0.5) is used as one, as many exporters mean it; a real height
/// field stays a bump map. One that does not decode is dropped with a warning.
fn promote_bump(
    m: &mut super::Material,
    mut bump: super::BumpMap,
    max: u32,
    cache: &mut std::collections::HashMap<std::path::PathBuf, std::sync::Arc<crate::asset::image::TexelImage>>,
    root: &crate::asset::AssetRoot,
) {
    let what = bump.texture.source.path().map(|p| p.display().to_string()).unwrap_or_default();
    if let Err(e) = bump.texture.source.decode(max, cache, root) {
        log::warn!("{e}; the bump map of material `{}` is ignored", m.name);
        return;
    }
    if let super::TextureSource::Image { image, .. } = &bump.texture.source {
        let mean = |c: usize| -> f64 {
            match &image.texels {
                crate::asset::image::Texels::Rgba8(t) => t.chunks_exact(4).map(|p| p[c] as f64 / 255.0).sum::<f64>() / (t.len() / 4).max(1) as f64,
                crate::asset::image::Texels::Rgba32F(t) => t.chunks_exact(4).map(|p| p[c] as f64).sum::<f64>() / (t.len() / 4).max(1) as f64,
            }
        };
        let (r, g, b) = (mean(0), mean(1), mean(2));
        if b > 0.7 && (r - 0.5).abs() < 0.1 && (g - 0.5).abs() < 0.1 {
            if m.normal_map.is_none() {
                log::info!("material `{}`: its bump map {what} holds a tangent-space normal map (mean rgb {r:.2} {g:.2} {b:.2}); used as one", m.name);
                let mut n = super::NormalMap::new(bump.texture.source.clone());
                n.texture = bump.texture;
                m.normal_map = Some(n);
            }
            return;
        }
    }
    m.bump_map = Some(bump);
}

/// A bare OBJ's object is named by its file name, as a scene's object is by its `mesh` value,
/// so reports read "material chrome of chrome.obj" either way.
fn object_name(path: &Path) -> String {
    path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "object".into())
}

/// Loads an OBJ into a mesh. Missing MTL files and textures are warnings (grey), not errors.
pub fn load_mesh(path: &Path, options: &ObjOptions) -> Result<Mesh, AssetError> {
    load_mesh_with(path, options, NormalMode::Auto)
}

/// As [`load_mesh`], with normals made as `normals` says (see [`Mesh::from_obj_with`]).
pub fn load_mesh_with(path: &Path, options: &ObjOptions, normals: NormalMode) -> Result<Mesh, AssetError> {
    let mesh = Mesh::from_obj_owned_with(obj::load(path, options)?, normals);
    if mesh.triangle_count() == 0 {
        return Err(AssetError::new(path, None, "the OBJ has no faces to draw"));
    }
    Ok(mesh)
}

/// Picks the channel of each scalar map whose `-imfchan` did not say, and whether an opaque
/// material's `map_d` cuts out or blends, from its decoded texels.
fn resolve_alpha(m: &mut Material) {
    use super::material_maps::{classify, default_channel, AlphaMode, UnitRole};
    for u in &mut m.units {
        let TextureSource::Image { image, path } = &u.texture.source else { continue };
        if !matches!(u.role, UnitRole::Shininess | UnitRole::Alpha) {
            continue;
        }
        let channel = *u.channel.get_or_insert_with(|| default_channel(image));
        if u.role == UnitRole::Alpha && m.alpha == AlphaMode::Cutout && classify(image, channel) == AlphaMode::Blend {
            log::info!("material `{}`: map_d {} has soft edges; blended rather than cut out", m.name, path.display());
            m.alpha = AlphaMode::Blend;
        }
    }
}
