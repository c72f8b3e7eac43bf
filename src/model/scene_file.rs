//! The TOML scene file. Every key is known: an unknown one is an error naming it and its line.
//!
//! ```toml
//! ambient = [0.1, 0.1, 0.1]       # optional
//! [output]
//! size = [512, 512]
//! samples = 4
//! background = [0.05, 0.05, 0.08] # linear RGB
//! [camera]
//! eye = [3.0, 2.5, 4.0]
//! target = [0.0, 0.0, 0.0]
//! up = [0.0, 1.0, 0.0]            # optional
//! fov_y = 45.0
//! [[light]]
//! direction = [-0.4, -1.0, -0.6]  # the way the light travels
//! color = [1.0, 1.0, 1.0]
//! [[object]]
//! mesh = "cube.obj"               # relative to the scene file
//! ```

use std::path::Path;

use glam::Vec3;
use serde::Deserialize;
use toml::Spanned;

use super::scene::{load_mesh, CameraSpec, Light, Object, Output, Scene, DEFAULT_AMBIENT, DEFAULT_FOV_Y};
use crate::asset::obj::ObjOptions;
use crate::asset::paths::AssetRoot;
use crate::asset::AssetError;

/// The largest image side accepted from a scene file; the device limit is checked at render.
pub const MAX_SIZE: u32 = 16384;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    ambient: Option<Spanned<[f32; 3]>>,
    #[serde(default)]
    output: OutputTable,
    camera: Option<CameraTable>,
    #[serde(default)]
    light: Vec<LightTable>,
    #[serde(default)]
    object: Vec<ObjectTable>,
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
struct CameraTable {
    eye: Spanned<[f32; 3]>,
    target: Spanned<[f32; 3]>,
    up: Option<Spanned<[f32; 3]>>,
    fov_y: Option<Spanned<f32>>,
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
    mesh: Spanned<String>,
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
        if x.length_squared() == 0.0 {
            return self.err(v.span(), format!("`{key}` must not be zero"));
        }
        Ok(x)
    }
}

pub fn load(path: &Path, options: &ObjOptions) -> Result<Scene, AssetError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| AssetError::new(path, None, format!("cannot read scene file: {e}")))?;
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
    let camera = match &file.camera {
        None => None,
        Some(c) => {
            let fov_y = match &c.fov_y {
                Some(f) if !(f.get_ref().is_finite() && *f.get_ref() > 0.0 && *f.get_ref() < 180.0) => {
                    return cx.err(f.span(), "`fov_y` must be a number of degrees between 0 and 180");
                }
                Some(f) => *f.get_ref(),
                None => DEFAULT_FOV_Y,
            };
            let eye = cx.vec3("eye", &c.eye)?;
            let target = cx.vec3("target", &c.target)?;
            if eye == target {
                return cx.err(c.target.span(), "`target` must differ from `eye`");
            }
            let up = match &c.up {
                Some(u) => cx.nonzero("up", u)?,
                None => Vec3::Y,
            };
            Some(CameraSpec { eye, target, up, fov_y })
        }
    };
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
    if file.object.is_empty() {
        return Err(AssetError::new(path, None, "the scene has no [[object]]: expected at least one with `mesh = \"file.obj\"`"));
    }
    let root = AssetRoot::of_file(path, options.allow_outside_assets);
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut objects = Vec::new();
    for o in &file.object {
        let mesh_path = match root.resolve(dir, o.mesh.get_ref()) {
            Ok(p) => p,
            Err(e) => return cx.err(o.mesh.span(), format!("`mesh`: {e}")),
        };
        if !mesh_path.is_file() {
            return cx.err(o.mesh.span(), format!("mesh file {} not found", mesh_path.display()));
        }
        let name = o.mesh.get_ref().clone();
        objects.push(Object { name, mesh: load_mesh(&mesh_path, options)? });
    }
    Ok(Scene { output, ambient, camera, lights, objects })
}
